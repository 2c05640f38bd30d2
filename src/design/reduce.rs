//! The critical-speed chart's reduction along speed: for each (stiffness,
//! damping) cell, the first grid speed at which a group's largest growth rate is
//! positive, and the narrow windows before it (a negative local maximum of a
//! group's growth rate, where an instability may open and close between two
//! grid speeds). `design` refines both in f64.
//!
//! Two ways to the same reduction:
//! - [`mapped`]: the mapper's tiles of the whole volume (z slices of stiffness x
//!   damping, on any backend; the GPU writes its compact output). Every point of
//!   the volume is evaluated, though a cell's points above its first unstable
//!   speed are never read.
//! - [`sign_first`] (the CPU): each cell's first unstable speed from the
//!   sign-only path ([`crate::cpu::sign::sign_row`], no roots; the f64 roots
//!   where it is undecided), then the field kernel marching each cell along
//!   speed, from the lowest speed up to that one only. Where the field and the
//!   sign disagree (a growth rate within rounding of zero) the field decides, as
//!   in [`mapped`]: a cell whose field is not yet positive there is marched on
//!   over the whole speed axis. The growth rates differ from [`mapped`]'s only
//!   in rounding (the kernel's warm starts follow speed instead of stiffness):
//!   in f64 that has given the same first unstable speed and the same windows
//!   in every cell tested (tests/design.rs, and 65 536 of 65 536 in the
//!   default chart, `huntmap bench --design`). In f32 the first unstable
//!   speeds agree too, but the growth rate has local maxima at the level of
//!   its rounding, and which of those show as windows depends on the march's
//!   order (a review found 48 of the default chart's 65 536 cells); the windows only
//!   bracket the f64 refinement, which found the same chart both ways.

use super::{chunked, DesignRequest};
use crate::cpu::real::Real;
use crate::cpu::sign::{sign_row, Sign};
use crate::cpu::stability::P_SPEED;
use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::model::{Param, Params};
use crate::run::map_grid;
use crate::tiles::{check_axis_ends, cpu_tile_checked, to_point, MapOptions, Precision, TileAt};

/// Windows kept per cell (the earliest ones).
const MAX_WINDOWS: usize = 8;

/// One cell's reduction along speed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Column {
    /// The first speed index where a group's growth rate is positive.
    pub first: Option<usize>,
    /// (speed index of a negative local maximum of the growth rate, group slot),
    /// before `first`; and at `first`, each group still stable there whose growth
    /// rate is still rising (its maximum may be there, unseen).
    pub windows: Vec<(usize, usize)>,
}

/// A cell's reduction while it is marched along speed.
#[derive(Debug, Clone)]
struct State {
    column: Column,
    /// The growth rates of the last two speeds, per slot.
    last2: [[f32; 2]; 2],
}

impl Default for State {
    fn default() -> Self {
        State {
            column: Column::default(),
            last2: [[f32::NEG_INFINITY; 2]; 2],
        }
    }
}

impl State {
    /// Takes the largest growth rate of each group slot at speed index `iz`
    /// (called for iz = 0, 1, ... until `first` is set).
    fn step(&mut self, iz: usize, growth: &[f32]) {
        let c = &mut self.column;
        for (s, &g) in growth.iter().enumerate() {
            let [a, b] = self.last2[s];
            if iz >= 2 && b < 0.0 && b >= a && b >= g && c.windows.len() < MAX_WINDOWS {
                c.windows.push((iz - 1, s));
            }
            self.last2[s] = [b, g];
        }
        if growth.iter().any(|&g| g > 0.0) {
            c.first = Some(iz);
            // a group still stable here but still rising may peak at this speed
            // (a window opening and closing about it, below the onset of the
            // group that is unstable here): recorded at iz, for the refinement
            // to search up to the next speed
            for (s, &g) in growth.iter().enumerate() {
                let b = self.last2[s][0];
                if iz >= 1 && g < 0.0 && g >= b && c.windows.len() < MAX_WINDOWS {
                    c.windows.push((iz, s));
                }
            }
        }
    }
}

/// The reduction of every cell (k = iy * nx + ix), and how many points of the
/// volume the field kernel evaluated (each point once for all groups).
#[derive(Debug, Clone, PartialEq)]
pub struct Reduction {
    pub columns: Vec<Column>,
    pub points: u64,
    /// Cells marched on over the whole speed axis because the field was not
    /// yet positive where the plan said (0 for the mapped path).
    pub remarched: usize,
    /// Points whose kernel roots failed their checks and were recomputed by
    /// the f64 reference (per point and group).
    pub recomputed: u64,
    /// What evaluated the field: the mapper's backend ("cpu-f64", "gpu-f64
    /// (...)", ...), or "cpu-f64 along speed" / "cpu-f32 along speed".
    pub backend: String,
}

/// The reduction from the mapper's tiles of the whole volume.
pub fn mapped(req: &DesignRequest, grid: &Grid) -> Result<Reduction> {
    let nx = grid.nx();
    let slots = req.groups.len();
    let mut states = vec![State::default(); nx * grid.ny()];
    let mut growth = [0.0f32; 2];
    // only the largest growth rates are read: a GPU writes its compact output
    let options = MapOptions {
        compact: true,
        ..req.options.clone()
    };
    let summary = map_grid(&req.vehicle, grid, &req.groups, &options, |t| {
        for i in 0..t.len() {
            let c = &mut states[t.row0 * nx + i];
            if c.column.first.is_some() {
                continue;
            }
            for (s, g) in growth.iter_mut().enumerate().take(slots) {
                *g = t.at(s, i).growth;
            }
            c.step(t.iz, &growth[..slots]);
        }
        Ok(())
    })?;
    Ok(Reduction {
        columns: states.into_iter().map(|s| s.column).collect(),
        points: summary.points_computed,
        remarched: 0,
        recomputed: summary.recomputed_points,
        backend: summary.backend,
    })
}

/// The first index of `speeds` at which `p` is unstable: the sign-only path,
/// the f64 roots where it is undecided (a point whose roots fail counts as
/// stable here; this only plans how far the field is marched).
fn first_unstable(p: &Params, speeds: &[f64]) -> Option<usize> {
    const CHUNK: usize = 64;
    let point = to_point::<f64>(p);
    let mut signs = [Sign::Undecided; CHUNK];
    for (c, xs) in speeds.chunks(CHUNK).enumerate() {
        let out = &mut signs[..xs.len()];
        sign_row(&point, P_SPEED, xs, out);
        for (i, (sign, &x)) in out.iter().zip(xs).enumerate() {
            let unstable = match sign {
                Sign::Stable => false,
                Sign::Unstable => true,
                Sign::Undecided => p
                    .with(Param::Speed, x)
                    .modes()
                    .is_ok_and(|m| m.least_stable().is_some_and(|m| m.s.re > 0.0)),
            };
            if unstable {
                return Some(c * CHUNK + i);
            }
        }
    }
    None
}

/// One field tile of the march along speed: the cells (ix, iy) for each iy of
/// `iys` at one stiffness ix, the speeds `0..len`.
struct Span {
    ix: usize,
    iys: Vec<usize>,
    len: usize,
}

/// The reduction with the sign-only path first (see the module doc), on the
/// CPU in the request's precision.
pub fn sign_first(req: &DesignRequest, grid: &Grid) -> Result<Reduction> {
    match req.options.cpu_precision {
        Precision::F64 => sign_first_in::<f64>(req, grid),
        Precision::F32 => sign_first_in::<f32>(req, grid),
    }
}

/// The axes' model values and each group's base parameters.
struct Volume {
    xs: Vec<f64>,
    ys: Vec<f64>,
    speeds: Vec<f64>,
    bases: Vec<Params>,
    damping: Param,
}

impl Volume {
    /// The volume, refused as the mapper refuses a grid: one or two groups, no
    /// empty axis, every axis's ends valid parameter sets.
    fn new(req: &DesignRequest, grid: &Grid) -> Result<Volume> {
        let v = &req.vehicle;
        if req.groups.is_empty() || req.groups.len() > 2 || grid.axes.len() != 3 {
            return Err(Error::Request(
                "a design volume: three axes, one or two mode groups".into(),
            ));
        }
        let bases: Vec<Params> = req
            .groups
            .iter()
            .map(|g| grid.base_params(v, *g))
            .collect::<Result<_>>()?;
        for b in &bases {
            check_axis_ends(v, grid, b)?;
        }
        Ok(Volume {
            xs: grid.model_values(0, v)?,
            ys: grid.model_values(1, v)?,
            speeds: grid.model_values(2, v)?,
            bases,
            damping: req.damping.quantity.param(),
        })
    }
}

/// Each cell's first unstable speed index over the groups (k = iy * nx + ix),
/// by the sign alone (the f64 roots where it is undecided).
pub fn plan(req: &DesignRequest, grid: &Grid) -> Result<Vec<Option<usize>>> {
    let vol = Volume::new(req, grid)?;
    let (nx, ny, nz) = (grid.nx(), grid.ny(), grid.nz());
    chunked(nx * ny, req.options.quiet, "cells signed", |k| {
        let (ix, iy) = (k % nx, k / nx);
        let mut first: Option<usize> = None;
        for b in &vol.bases {
            let p = b
                .with(Param::Eps2, vol.xs[ix])
                .with(vol.damping, vol.ys[iy]);
            // a later group matters only below an earlier group's first
            if let Some(i) = first_unstable(&p, &vol.speeds[..first.unwrap_or(nz)]) {
                first = Some(i);
            }
        }
        Ok(first)
    })
}

fn sign_first_in<T: Real>(req: &DesignRequest, grid: &Grid) -> Result<Reduction> {
    let planned = plan(req, grid)?;
    march_to_plan::<T>(req, grid, &planned)
}

/// The reduction from the field marched along speed in each cell up to
/// `planned[k]` (None: the whole axis) and on over the whole axis where the
/// field is not yet positive there. Any plan gives the same reduction; a good
/// one (the sign's) marches least. Public for tests of the fallback.
#[doc(hidden)]
pub fn march_to_plan<T: Real>(
    req: &DesignRequest,
    grid: &Grid,
    planned: &[Option<usize>],
) -> Result<Reduction> {
    let v = &req.vehicle;
    let (nx, ny, nz) = (grid.nx(), grid.ny(), grid.nz());
    let Volume {
        xs,
        ys,
        speeds,
        bases,
        damping,
    } = Volume::new(req, grid)?;
    if planned.len() != nx * ny {
        return Err(Error::Request(format!(
            "a plan of {} cells for a chart of {nx} x {ny}",
            planned.len()
        )));
    }
    let quiet = req.options.quiet;
    let mut rho_b = [0.0; 2];
    for (r, g) in rho_b.iter_mut().zip(&req.groups) {
        *r = v.rho_b(*g);
    }
    let block =
        crate::cpu::lanes::lanes(crate::cpu::lanes::detected(), std::mem::size_of::<T>()).max(8);
    let spans = |cells: Vec<(usize, usize)>| -> Vec<Span> {
        // per stiffness, the cells sorted by how far they are marched, in blocks
        // of the kernel's rows so that a block's rows end close together
        let mut by_ix: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nx];
        for (k, len) in cells {
            by_ix[k % nx].push((len, k / nx));
        }
        let mut out = Vec::new();
        for (ix, mut cells) in by_ix.into_iter().enumerate() {
            cells.sort_unstable_by(|a, b| b.cmp(a));
            for chunk in cells.chunks(block) {
                out.push(Span {
                    ix,
                    iys: chunk.iter().map(|c| c.1).collect(),
                    len: chunk[0].0,
                });
            }
        }
        out
    };
    // per span: each cell's reduction and how far its field was marched, and
    // the points recomputed by the f64 reference
    type Marched = (Vec<(usize, Column, usize)>, u64);
    let march = |spans: &[Span], what: &str| -> Result<Vec<Marched>> {
        let slots = req.groups.len();
        chunked(spans.len(), quiet, what, |t| {
            let span = &spans[t];
            let base = bases[0].with(Param::Eps2, xs[span.ix]);
            let ys_t: Vec<f64> = span.iys.iter().map(|&iy| ys[iy]).collect();
            let at = TileAt {
                base: &base,
                rho_b,
                x_param: Param::Speed,
                y_param: Some(damping),
                xs: &speeds[..span.len],
                ys: &ys_t,
            };
            let (data, fixed) = cpu_tile_checked::<T>(&at, slots)?;
            let rows = span.iys.len();
            let mut growth = [0.0f32; 2];
            let cells = span
                .iys
                .iter()
                .enumerate()
                .map(|(r, &iy)| {
                    let mut c = State::default();
                    for iz in 0..span.len {
                        for (s, g) in growth.iter_mut().enumerate().take(slots) {
                            *g = data[(s * rows + r) * span.len + iz].growth;
                        }
                        c.step(iz, &growth[..slots]);
                        if c.column.first.is_some() {
                            break;
                        }
                    }
                    (iy * nx + span.ix, c.column, span.len)
                })
                .collect();
            Ok((cells, fixed))
        })
    };
    let first_spans = spans(
        planned
            .iter()
            .enumerate()
            .map(|(k, f)| (k, f.map_or(nz, |i| (i + 1).min(nz))))
            .collect(),
    );
    // points of the volume the spans march (each once for all groups)
    let marched =
        |spans: &[Span]| -> u64 { spans.iter().map(|s| (s.iys.len() * s.len) as u64).sum() };
    let mut points = marched(&first_spans);
    let mut columns = vec![Column::default(); nx * ny];
    let mut again = Vec::new();
    let mut recomputed = 0;
    for (cells, fixed) in march(&first_spans, "blocks of cells mapped along speed")? {
        recomputed += fixed;
        for (k, c, len) in cells {
            if c.first.is_none() && len < nz {
                // the field is not positive where the sign said unstable
                // (within rounding of zero): the field decides, over the whole axis
                again.push(k);
            }
            columns[k] = c;
        }
    }
    if !again.is_empty() {
        let spans = spans(again.iter().map(|&k| (k, nz)).collect());
        points += marched(&spans);
        for (cells, fixed) in march(&spans, "blocks of cells mapped on over the whole axis")? {
            recomputed += fixed;
            for (k, c, _) in cells {
                columns[k] = c;
            }
        }
    }
    let bits = 8 * std::mem::size_of::<T>();
    Ok(Reduction {
        remarched: again.len(),
        columns,
        points,
        recomputed,
        backend: format!("cpu-f{bits} along speed"),
    })
}
