//! `huntmap design`: the speed x stiffness x damping volume reduced along speed to
//! the lowest critical speed (or, with a damping margin, the lowest speed at which
//! a mode's damping ratio falls below it) at each (stiffness, damping), refined in
//! f64, charted, and searched for the best nominal and the best robust design.
//!
//! - [`scan`]: the criterion along speed at one design point;
//! - [`optimum`]: the nominal and robust optima, worst cases and sensitivities;
//! - [`chart`]: the chart, the CSV and the printed summary;
//! - [`files`]: the field, its sidecar and the CSV, written together.

pub mod chart;
pub mod files;
pub mod optimum;
pub mod reduce;
pub mod scan;

pub use chart::{
    analyse, chart, fails_at_lowest_speed, paper_routes, summary, to_csv, Analysis, Robust,
};
pub use files::{sidecar, write_outputs};
pub use optimum::{
    margin, optimum, robust_optimum, sensitivity, worst_case, Margin, Optimum, Sensitivity,
    WorstCase,
};
pub use scan::Criterion;

use crate::critical::{critical_values, Sweep};
use crate::error::{Error, Result};
use crate::grid::{Axis, Grid, Quantity};
use crate::model::{Group, Param, Params, Units, Vehicle};
use crate::modes::{Label, ModeSel};
use crate::tiles::MapOptions;
use rayon::prelude::*;

/// The instability that sets the lowest critical speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Governing {
    BodyLateral,
    BodyYaw,
    WheelsetsInPhase,
    WheelsetsInAntiphase,
    /// A root that is no oscillatory constituent (a divergence).
    Other,
    /// No crossing was found in the cell's bracket: the value is the grid's first
    /// failing speed, with no mode or frequency.
    NotRefined,
    /// Stable over the whole speed range.
    None,
}

impl Governing {
    pub fn name(self) -> &'static str {
        match self {
            Governing::BodyLateral => "body lateral",
            Governing::BodyYaw => "body yaw",
            Governing::WheelsetsInPhase => "wheelsets in phase",
            Governing::WheelsetsInAntiphase => "wheelsets in antiphase",
            Governing::Other => "other (divergence)",
            Governing::NotRefined => "not refined",
            Governing::None => "stable over the range",
        }
    }
    /// The mode group and the body/wheelset label, as the maps name them.
    pub fn group_and_mode(self) -> Option<(Group, Label)> {
        match self {
            Governing::BodyLateral => Some((Group::Lateral, Label::Body)),
            Governing::BodyYaw => Some((Group::Yaw, Label::Body)),
            Governing::WheelsetsInPhase => Some((Group::Lateral, Label::Wheelset)),
            Governing::WheelsetsInAntiphase => Some((Group::Yaw, Label::Wheelset)),
            _ => None,
        }
    }
    /// "wheelsets in antiphase (yaw group, wheelset mode)".
    pub fn described(self) -> String {
        match self.group_and_mode() {
            Some((g, l)) => format!("{} ({} group, {} mode)", self.name(), g.name(), l.name()),
            None if self == Governing::NotRefined => {
                "not refined (no crossing found below the first failing grid speed, which is the value given)".into()
            }
            None => self.name().to_string(),
        }
    }
    pub fn of(group: Group, label: Label) -> Governing {
        match (group, label) {
            (Group::Lateral, Label::Body) => Governing::BodyLateral,
            (Group::Yaw, Label::Body) => Governing::BodyYaw,
            (Group::Lateral, Label::Wheelset) => Governing::WheelsetsInPhase,
            (Group::Yaw, Label::Wheelset) => Governing::WheelsetsInAntiphase,
            _ => Governing::Other,
        }
    }
}

/// One (stiffness, damping) cell of the chart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cell {
    /// Lowest critical speed, ft/s; None where stable over the whole range.
    pub speed_ft_s: Option<f64>,
    pub frequency_hz: f64,
    pub governing: Governing,
    /// Refined in f64 (false: the grid's estimate, where no crossing was found in
    /// the bracket).
    pub refined: bool,
}

/// The lowest onset of instability over `groups` for speeds in [lo, hi] (non-
/// dimensional), exact: (v, nu, group, label).
pub fn lowest_onset(
    base: &[Params],
    groups: &[Group],
    lo: f64,
    hi: f64,
    samples: usize,
) -> Result<Option<(f64, f64, Governing)>> {
    lowest_onset_of(base, groups, lo, hi, samples, ModeSel::LeastStable)
}

/// [`lowest_onset`] in a bracket known to hold an onset (the last stable and the
/// first unstable grid speed); where the least stable mode's growth rate holds
/// no crossing there, the body's and the wheelsets' modes are searched apart.
/// The least stable mode can change across the bracket: at eps2 = 0 the body,
/// free of the wheelsets, has a neutral root at s = 0 at every speed, and the
/// wheelsets' hunting at 83.86 ft/s (g = 0.5) is the onset of the wheelset mode
/// only.
pub fn bracketed_onset(
    base: &[Params],
    groups: &[Group],
    lo: f64,
    hi: f64,
    samples: usize,
) -> Result<Option<(f64, f64, Governing)>> {
    if let Some(o) = lowest_onset(base, groups, lo, hi, samples)? {
        return Ok(Some(o));
    }
    let mut best: Option<(f64, f64, Governing)> = None;
    for sel in [ModeSel::Body, ModeSel::Wheelset] {
        if let Some(o) = lowest_onset_of(base, groups, lo, hi, samples, sel)? {
            if best.is_none_or(|b| o.0 < b.0) {
                best = Some(o);
            }
        }
    }
    Ok(best)
}

fn lowest_onset_of(
    base: &[Params],
    groups: &[Group],
    lo: f64,
    hi: f64,
    samples: usize,
    sel: ModeSel,
) -> Result<Option<(f64, f64, Governing)>> {
    let mut best: Option<(f64, f64, Governing)> = None;
    for (p, g) in base.iter().zip(groups) {
        let sweep = Sweep::new(Param::Speed, lo, hi, samples, true)?;
        if let Some(c) = critical_values(p, &sweep, sel)?
            .into_iter()
            .find(|c| c.onset)
        {
            if best.is_none_or(|b| c.value < b.0) {
                let at = p.with(Param::Speed, c.value);
                let s = crate::characteristic::C64::new(0.0, c.nu);
                let label = at
                    .modes()?
                    .modes
                    .iter()
                    .min_by(|a, b| (a.s - s).norm().total_cmp(&(b.s - s).norm()))
                    .map_or(Label::Other, |m| m.label);
                best = Some((c.value, c.nu, Governing::of(*g, label)));
            }
        }
    }
    Ok(best)
}

/// The fewest speeds along the speed axis that the reduction samples: a coarser
/// `--speed` axis has each of its intervals split equally (its own speeds kept)
/// up to at least this many. A window of instability is found from a local
/// maximum of the sampled growth rate; with too few samples there is none to
/// show it (8 speeds over 1-250 ft/s stepped over a yaw window at 44.6-52.9
/// ft/s at eps2 = 0.4, g = 0.5: the growth rate fell from 36.6 to 72.1 ft/s).
pub const MIN_SPEEDS: usize = 256;

/// The speed axis the reduction samples: `axis`, or with each interval split
/// equally so that it has at least [`MIN_SPEEDS`] points.
pub fn sampled_speed_axis(axis: &Axis) -> Axis {
    if axis.count >= MIN_SPEEDS || axis.count < 2 {
        return *axis;
    }
    let m = (MIN_SPEEDS - 1).div_ceil(axis.count - 1);
    Axis {
        count: (axis.count - 1) * m + 1,
        ..*axis
    }
}

/// What `huntmap design` asks for.
#[derive(Debug, Clone)]
pub struct DesignRequest {
    pub vehicle: Vehicle,
    /// x: eps2 or k2.
    pub stiffness: Axis,
    /// y: g.
    pub damping: Axis,
    /// z: speed (ft/s or m/s as `units`).
    pub speed: Axis,
    pub kappa: f64,
    pub groups: Vec<Group>,
    pub units: Units,
    pub options: MapOptions,
    /// Minimum damping ratio of every mode, a fraction (`--min-damping PCT` / 100);
    /// 0: the critical speed (growth rate > 0).
    pub min_damping: f64,
    /// Relative tolerance of the stiffness and the damping axis, fractions
    /// (`--tolerance PCT` / 100): the box the robust optimum holds over.
    pub tolerance: [f64; 2],
}

impl DesignRequest {
    pub fn criterion(&self) -> Criterion {
        Criterion {
            min_damping: self.min_damping,
        }
    }
    /// A speed in the run's units from a non-dimensional one.
    pub fn speed_user(&self, v: f64) -> f64 {
        Quantity::Speed.from_model(v, &self.vehicle, self.units)
    }
    /// The unit of speed of the run.
    pub fn speed_unit(&self) -> &'static str {
        Quantity::Speed.unit(self.units)
    }
}

/// Estimated bytes a design run holds at once: per (stiffness, damping) cell the
/// reduction state, the refined cell, the chart's raster and the field, and the CSV
/// text when written.
pub fn memory_estimate(req: &DesignRequest, csv: bool) -> u64 {
    let cells = req.stiffness.count as u64 * req.damping.count as u64;
    // first unstable index 16, last two growth rates 16, window list 24, refined
    // cells twice (results, then cells) 88, raster 4, field 4; CSV ~110 per row
    cells * (152 + if csv { 110 } else { 0 })
}

/// Refuses, before any work, a design volume whose estimate exceeds the memory
/// available (or 2^40 bytes where that is unknown).
pub fn check_memory(req: &DesignRequest, csv: bool) -> Result<()> {
    let need = memory_estimate(req, csv);
    let have = crate::output::available_memory().unwrap_or(1 << 40);
    if need > have {
        return Err(Error::Request(format!(
            "--stiffness x --damping: {} x {} cells need about {} of memory (estimated{}), more than the {} available; use fewer points",
            req.stiffness.count,
            req.damping.count,
            crate::output::human_bytes(need),
            if csv { ", with the CSV" } else { "" },
            crate::output::human_bytes(have)
        )));
    }
    Ok(())
}

/// Cells refined per step between interrupt checks and progress updates (some
/// 0.05 s of work on two cores for a critical-speed chart of 512 speeds).
const CHUNK: usize = 128;

fn progress_bar(total: usize, what: &str) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::with_draw_target(
        Some(total as u64),
        indicatif::ProgressDrawTarget::hidden(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "{{bar:40}} {{pos}}/{{len}} {what}, {{elapsed}} elapsed, about {{eta}} left"
        ))
        .unwrap(),
    );
    bar
}

/// Runs `f` over 0..n in parallel, CHUNK at a time: checks for an interrupt and
/// updates a progress bar (shown after a second unless quiet) between chunks.
fn chunked<T: Send>(
    n: usize,
    quiet: bool,
    what: &str,
    f: impl Fn(usize) -> Result<T> + Sync + Send,
) -> Result<Vec<T>> {
    let bar = progress_bar(n, what);
    let start = std::time::Instant::now();
    let mut shown = false;
    let mut out = Vec::with_capacity(n);
    for c0 in (0..n).step_by(CHUNK) {
        crate::output::check_interrupt()?;
        let part: Vec<Result<T>> = (c0..(c0 + CHUNK).min(n)).into_par_iter().map(&f).collect();
        for r in part {
            out.push(r?);
        }
        bar.inc((CHUNK.min(n - c0)) as u64);
        if !quiet && !shown && start.elapsed().as_secs_f64() > 1.0 {
            bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
            shown = true;
        }
    }
    bar.finish_and_clear();
    Ok(out)
}

pub struct Design {
    pub grid: Grid,
    pub cells: Vec<Cell>,
    pub nx: usize,
    pub ny: usize,
    /// Cells whose bracket held no crossing (kept at the grid estimate).
    pub unrefined: usize,
    pub seconds_map: f64,
    /// Points of the volume the field kernel evaluated (each once for all
    /// groups): all of them where the mapper ran, on the CPU each cell's up to
    /// its first unstable speed ([`reduce`]), none for the damping margin.
    pub points_mapped: u64,
    /// Speeds the reduction sampled along the speed axis: the axis's count, or
    /// more where it has fewer than [`MIN_SPEEDS`] ([`sampled_speed_axis`]).
    pub speed_samples: usize,
    pub seconds_refine: f64,
}

impl Design {
    /// Cells where the criterion holds over the whole speed range (no critical or
    /// margin speed in range).
    pub fn stable_cells(&self) -> usize {
        self.cells.iter().filter(|c| c.speed_ft_s.is_none()).count()
    }
    /// Cells where the criterion fails at the speed axis's first speed already
    /// ([`fails_at_lowest_speed`]).
    pub fn failing_at_lowest_speed(&self, req: &DesignRequest) -> usize {
        self.cells
            .iter()
            .filter(|c| c.speed_ft_s.is_some_and(|s| fails_at_lowest_speed(req, s)))
            .count()
    }
    /// Of those, the cells whose onset was found below the range
    /// ([`chart::below_speed_range`]); the others keep the first speed.
    pub fn onset_below_speed_range(&self, req: &DesignRequest) -> usize {
        self.cells
            .iter()
            .filter(|c| {
                c.speed_ft_s
                    .is_some_and(|s| chart::below_speed_range(req, s))
            })
            .count()
    }
}

/// Maps the volume and reduces it along speed.
pub fn design(req: &DesignRequest) -> Result<Design> {
    if req.stiffness.quantity != Quantity::Eps2 && req.stiffness.quantity != Quantity::K2 {
        return Err(Error::Request(
            "--stiffness must be an eps2 or k2 axis".into(),
        ));
    }
    if !matches!(
        req.damping.quantity,
        Quantity::G | Quantity::Eta | Quantity::C2
    ) {
        return Err(Error::Request(format!(
            "--damping must be a g (hysteretic), eta or c2 (viscous) axis, got {}",
            req.damping.quantity.name()
        )));
    }
    if req.speed.quantity != Quantity::Speed {
        return Err(Error::Request(format!(
            "--speed must be a speed axis (START:END:COUNT[:log] or speed:START:END:COUNT[:log]), got {}",
            req.speed.quantity.name()
        )));
    }
    if req.groups.is_empty() || req.groups.len() > 2 {
        return Err(Error::Request("one or two mode groups".into()));
    }
    for (axis, flag) in [
        (&req.stiffness, "--stiffness"),
        (&req.damping, "--damping"),
        (&req.speed, "--speed"),
    ] {
        axis.validate(flag).map_err(|e| {
            let e = e.to_string();
            Error::Request(if e.starts_with(flag) {
                e
            } else {
                format!("{flag}: {e}")
            })
        })?;
    }
    if !(req.min_damping.is_finite() && (0.0..1.0).contains(&req.min_damping)) {
        return Err(Error::Request(format!(
            "--min-damping: must be a damping ratio in per cent, 0 <= PCT < 100, got {}",
            crate::error::num(req.min_damping * 100.0)
        )));
    }
    for (t, flag) in req.tolerance.iter().zip(["stiffness", "damping"]) {
        if !(t.is_finite() && (0.0..0.5).contains(t)) {
            return Err(Error::Request(format!(
                "--tolerance: the {flag} tolerance must be 0 <= PCT < 50 per cent, got {}",
                crate::error::num(t * 100.0)
            )));
        }
    }
    let grid = Grid::new(
        vec![req.stiffness, req.damping, req.speed],
        vec![(Quantity::Kappa, req.kappa)],
        req.units,
    )?;
    check_memory(req, false)?;
    // the volume the reduction samples (the speed axis split where it is coarse)
    let sampled = Grid::new(
        vec![req.stiffness, req.damping, sampled_speed_axis(&req.speed)],
        vec![(Quantity::Kappa, req.kappa)],
        req.units,
    )?;
    if req.min_damping > 0.0 {
        return design_margin(req, grid, &sampled);
    }
    let v = &req.vehicle;
    let (nx, ny) = (grid.nx(), grid.ny());
    let speeds = sampled.model_values(2, v)?;
    // per cell: the first unstable speed index, and the negative local maxima of
    // each group's growth rate before it (a narrow window of instability between
    // two grid speeds shows as one)
    let t0 = std::time::Instant::now();
    let reduction = if crate::tiles::runs_on_cpu(&req.options) {
        reduce::sign_first(req, &sampled)?
    } else {
        reduce::mapped(req, &sampled)?
    };
    let seconds_map = t0.elapsed().as_secs_f64();
    let t1 = std::time::Instant::now();
    let xs = grid.model_values(0, v)?;
    let ys = grid.model_values(1, v)?;
    let bases: Vec<Params> = req
        .groups
        .iter()
        .map(|g| grid.base_params(v, *g))
        .collect::<Result<_>>()?;
    let damping = req.damping.quantity.param();
    let cells: Vec<Cell> = chunked(nx * ny, req.options.quiet, "cells refined", |k| {
        let (ix, iy) = (k % nx, k / nx);
        let at: Vec<Params> = bases
            .iter()
            .map(|b| b.with(Param::Eps2, xs[ix]).with(damping, ys[iy]))
            .collect();
        let column = &reduction.columns[k];
        // the lowest onset over the narrow windows (before the first unstable
        // grid speed, or at it for a group still rising there) and the bracket
        // of the first unstable grid speed: none of them may be skipped, as a
        // window's onset may lie above the first unstable group's
        let nz = speeds.len();
        let mut best: Option<(f64, f64, Governing)> = None;
        for &(iw, s) in &column.windows {
            let (lo, hi) = (speeds[iw - 1], speeds[(iw + 1).min(nz - 1)]);
            if best.is_some_and(|b| b.0 <= lo) {
                continue;
            }
            let found = lowest_onset(&at[s..s + 1], &req.groups[s..s + 1], lo, hi, 3)?;
            if let Some(o) = found {
                if best.is_none_or(|b| o.0 < b.0) {
                    best = Some(o);
                }
            }
        }
        let cell = |(vc, nu, gov): (f64, f64, Governing)| Cell {
            speed_ft_s: Some(v.speed_ft_s(vc)),
            frequency_hz: v.hz(nu),
            governing: gov,
            refined: true,
        };
        let Some(iz) = column.first else {
            return Ok(best.map_or(
                Cell {
                    speed_ft_s: None,
                    frequency_hz: 0.0,
                    governing: Governing::None,
                    refined: true,
                },
                cell,
            ));
        };
        // the bracket: the last stable and the first unstable speed
        let (lo, hi, samples) = if iz == 0 {
            // unstable at the first speed already: the onset below it, sampled
            // as finely as the range (a window below it is found too)
            (speeds[0] / 100.0, speeds[0], MIN_SPEEDS)
        } else {
            (speeds[iz - 1], speeds[iz], 2)
        };
        if let Some(b) = best.filter(|b| b.0 <= lo) {
            return Ok(cell(b));
        }
        match bracketed_onset(&at, &req.groups, lo, hi, samples)? {
            Some(o) => Ok(cell(match best {
                Some(b) if b.0 < o.0 => b,
                _ => o,
            })),
            None => Ok(match best {
                Some(b) => cell(b),
                None => Cell {
                    speed_ft_s: Some(v.speed_ft_s(hi)),
                    frequency_hz: f64::NAN,
                    governing: Governing::NotRefined,
                    refined: false,
                },
            }),
        }
    })?;
    let unrefined = cells.iter().filter(|c| !c.refined).count();
    Ok(Design {
        grid,
        cells,
        nx,
        ny,
        unrefined,
        seconds_map,
        points_mapped: reduction.points,
        speed_samples: speeds.len(),
        seconds_refine: t1.elapsed().as_secs_f64(),
    })
}

/// The damping-margin chart: every cell scanned along the speed axis in f64 (the
/// mapping kernel gives the largest growth rate only, not every mode's damping).
fn design_margin(req: &DesignRequest, grid: Grid, sampled: &Grid) -> Result<Design> {
    let v = &req.vehicle;
    let (nx, ny) = (grid.nx(), grid.ny());
    let speeds = sampled.model_values(2, v)?;
    let xs = grid.model_values(0, v)?;
    let ys = grid.model_values(1, v)?;
    let bases: Vec<Params> = req
        .groups
        .iter()
        .map(|g| grid.base_params(v, *g))
        .collect::<Result<_>>()?;
    let damping = req.damping.quantity.param();
    let c = req.criterion();
    let t0 = std::time::Instant::now();
    let cells = chunked(nx * ny, req.options.quiet, "cells scanned", |k| {
        let (ix, iy) = (k % nx, k / nx);
        let at: Vec<Params> = bases
            .iter()
            .map(|b| b.with(Param::Eps2, xs[ix]).with(damping, ys[iy]))
            .collect();
        let s = scan::scan(&at, &req.groups, c, &speeds)?;
        Ok(match s.onset {
            Some(o) => Cell {
                speed_ft_s: Some(v.speed_ft_s(o.v)),
                frequency_hz: v.hz(o.nu),
                governing: o.governing,
                refined: o.refined,
            },
            None => Cell {
                speed_ft_s: None,
                frequency_hz: 0.0,
                governing: Governing::None,
                refined: true,
            },
        })
    })?;
    let unrefined = cells.iter().filter(|c| !c.refined).count();
    Ok(Design {
        grid,
        cells,
        nx,
        ny,
        unrefined,
        seconds_map: 0.0,
        points_mapped: 0,
        speed_samples: speeds.len(),
        seconds_refine: t0.elapsed().as_secs_f64(),
    })
}

/// Parses `--tolerance`: `PCT` for both axes or `STIFFNESS_PCT,DAMPING_PCT`, in per
/// cent; returns fractions.
pub fn parse_tolerance(spec: &str) -> Result<[f64; 2]> {
    let bad = |why: &str| {
        Error::Request(format!(
            "--tolerance {spec}: {why} (expected PCT or STIFFNESS_PCT,DAMPING_PCT, e.g. 5 or 5,10)"
        ))
    };
    let parts: Vec<&str> = spec.split(',').collect();
    if parts.len() > 2 {
        return Err(bad("has more than two values"));
    }
    let mut t = [0.0; 2];
    for (i, part) in parts.iter().enumerate() {
        let x: f64 = part
            .trim()
            .parse()
            .map_err(|_| bad(&format!("`{part}` is not a number")))?;
        if !(x.is_finite() && (0.0..50.0).contains(&x)) {
            return Err(bad(&format!(
                "{} must be 0 <= PCT < 50",
                crate::error::num(x)
            )));
        }
        t[i] = x / 100.0;
    }
    if parts.len() == 1 {
        t[1] = t[0];
    }
    Ok(t)
}
