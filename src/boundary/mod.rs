//! Stability boundaries: the grid's sign changes traced into ordered polylines
//! (marching squares, streamed row by row so tiles join seamlessly), each vertex
//! then moved onto the exact critical condition Re D = Im D = 0 in f64.

use crate::characteristic::C64;
use crate::critical::{
    brent, is_real_root, newton_on_determinant, static_crossing, static_in_bracket,
};
use crate::error::Result;
use crate::grid::Grid;
use crate::kernel::OutPoint;
use crate::model::{Group, Params, Vehicle};
use crate::modes::{Label, ModeSel};
use crate::tiles::Tile;
use rayon::prelude::*;

mod export;
mod trace;

pub use export::*;
use trace::ABSENT_F;
pub use trace::{Edge, Tracer};

/// Which growth rate's sign a curve separates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FieldKind {
    /// The largest growth rate of the group.
    LeastStable,
    /// The body constituent's growth rate.
    Body,
    /// The wheelset constituent's growth rate.
    Wheelset,
}

impl FieldKind {
    pub const ALL: [FieldKind; 3] = [FieldKind::LeastStable, FieldKind::Body, FieldKind::Wheelset];

    /// This growth rate of a kernel output point.
    fn of(self, o: &OutPoint) -> f32 {
        match self {
            FieldKind::LeastStable => o.growth,
            FieldKind::Body => o.body,
            FieldKind::Wheelset => o.wheelset,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            FieldKind::LeastStable => "least_stable",
            FieldKind::Body => "body",
            FieldKind::Wheelset => "wheelset",
        }
    }

    fn sel(self) -> ModeSel {
        match self {
            FieldKind::LeastStable => ModeSel::LeastStable,
            FieldKind::Body => ModeSel::Body,
            FieldKind::Wheelset => ModeSel::Wheelset,
        }
    }
}

/// A refined boundary point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vertex {
    /// Axis values in the user's units.
    pub x: f64,
    pub y: f64,
    /// Non-dimensional model values.
    pub x_nd: f64,
    pub y_nd: f64,
    /// Critical frequency, non-dimensional and Hz.
    pub nu: f64,
    pub frequency_hz: f64,
    /// Label of the root on the imaginary axis.
    pub mode: Label,
    /// "+x", "-x", "+y" or "-y": the direction in which the field is unstable.
    pub unstable_side: &'static str,
    /// Refined by bisection of the growth rate, not Newton on D.
    pub fallback: bool,
    /// |D(i nu)| relative to the size of its terms.
    pub residual: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    pub group: Group,
    pub field: FieldKind,
    /// z slice index and value (user units, non-dimensional) of a three-axis grid.
    pub z: Option<(usize, f64, f64)>,
    pub closed: bool,
    pub vertices: Vec<Vertex>,
}

#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize)]
pub struct BoundaryStats {
    pub vertices: usize,
    /// Vertices refined by Newton's method on D.
    pub newton: usize,
    /// Vertices that took the bisection fallback.
    pub fallback: usize,
    /// Sign changes that are no crossing (a constituent's label changes there):
    /// dropped, splitting their curve.
    pub dropped: usize,
}

/// Relative residual a refined vertex must meet.
pub const RESIDUAL_TOL: f64 = 1e-10;

/// Traces every field of every group over a mapped grid, slice by slice.
pub struct Boundaries<'a> {
    vehicle: &'a Vehicle,
    grid: &'a Grid,
    groups: Vec<Group>,
    xs: Vec<f64>,
    ys: Vec<f64>,
    zs: Vec<f64>,
    tracers: Vec<Tracer>,
    iz: usize,
    pub curves: Vec<Curve>,
    pub stats: BoundaryStats,
    /// No progress bar for the refinement.
    pub quiet: bool,
}

impl<'a> Boundaries<'a> {
    pub fn new(vehicle: &'a Vehicle, grid: &'a Grid, groups: &[Group]) -> Result<Boundaries<'a>> {
        if grid.axes.len() < 2 {
            return Err(crate::Error::Request(
                "boundaries need a two- or three-axis grid (--x and --y)".into(),
            ));
        }
        let zs = if grid.axes.len() > 2 {
            grid.model_values(2, vehicle)?
        } else {
            vec![]
        };
        Ok(Boundaries {
            vehicle,
            grid,
            groups: groups.to_vec(),
            xs: grid.model_values(0, vehicle)?,
            ys: grid.model_values(1, vehicle)?,
            zs,
            tracers: Vec::new(),
            iz: 0,
            curves: Vec::new(),
            stats: BoundaryStats::default(),
            quiet: false,
        })
    }

    fn fresh_tracers(&self) -> Vec<Tracer> {
        (0..self.groups.len() * FieldKind::ALL.len())
            .map(|_| Tracer::new(self.grid.nx()))
            .collect()
    }

    /// Feeds one mapped tile (tiles in map order).
    pub fn push_tile(&mut self, tile: &Tile) -> Result<()> {
        if self.tracers.is_empty() {
            self.tracers = self.fresh_tracers();
            self.iz = tile.iz;
        }
        let nx = tile.nx;
        let mut row = vec![0.0f32; nx];
        for (slot, _) in self.groups.iter().enumerate() {
            for (k, field) in FieldKind::ALL.iter().enumerate() {
                let t = &mut self.tracers[slot * FieldKind::ALL.len() + k];
                for r in 0..tile.rows {
                    for (cell, o) in row.iter_mut().zip(tile.row(slot, r)) {
                        *cell = field.of(o);
                    }
                    t.push_row(tile.row0 + r, &row);
                }
            }
        }
        if tile.row0 + tile.rows == self.grid.ny() {
            self.finish_slice()?;
        }
        Ok(())
    }

    fn finish_slice(&mut self) -> Result<()> {
        let tracers = std::mem::take(&mut self.tracers);
        let iz = self.iz;
        for (t_index, t) in tracers.into_iter().enumerate() {
            let slot = t_index / FieldKind::ALL.len();
            let field = FieldKind::ALL[t_index % FieldKind::ALL.len()];
            let group = self.groups[slot];
            let (lines, ends) = t.finish();
            let bar = crate::output::progress(
                lines.iter().map(|l| l.len() as u64).sum(),
                "boundary vertices refined",
                self.quiet,
            );
            let mut base = self.grid.base_params(self.vehicle, group)?;
            let z = if let Some(za) = self.grid.axes.get(2) {
                base = base.with(za.quantity.param(), self.zs[iz]);
                Some((iz, za.value(iz), self.zs[iz]))
            } else {
                None
            };
            for line in lines {
                crate::output::check_interrupt()?;
                bar.inc(line.len() as u64);
                let closed = line.len() > 2 && line.first() == line.last();
                let edges: &[Edge] = if closed {
                    &line[..line.len() - 1]
                } else {
                    &line
                };
                let refined: Vec<Option<Vertex>> = edges
                    .par_iter()
                    .map(|e| self.refine(&base, field, *e, ends[e]))
                    .collect();
                self.stats.vertices += refined.iter().filter(|v| v.is_some()).count();
                for v in refined.iter().flatten() {
                    if v.fallback {
                        self.stats.fallback += 1;
                    } else {
                        self.stats.newton += 1;
                    }
                }
                self.stats.dropped += refined.iter().filter(|v| v.is_none()).count();
                for (piece, piece_closed) in split_at_drops(refined, closed) {
                    if piece.is_empty() {
                        continue;
                    }
                    self.curves.push(Curve {
                        group,
                        field,
                        z,
                        closed: piece_closed,
                        vertices: piece,
                    });
                }
            }
        }
        Ok(())
    }

    /// Moves one edge crossing onto the exact boundary.
    fn refine(
        &self,
        base: &Params,
        field: FieldKind,
        e: Edge,
        (va, vb): (f32, f32),
    ) -> Option<Vertex> {
        let (ix, iy) = (e.ix as usize, e.iy as usize);
        let (xp, yp) = (
            self.grid.axes[0].quantity.param(),
            self.grid.axes[1].quantity.param(),
        );
        // the edge runs along `param` from `a` to `b`, the other axis fixed
        let (param, a, b, at, axis_i, side) = if e.vertical {
            let p = base.with(xp, self.xs[ix]);
            (
                yp,
                self.ys[iy],
                self.ys[iy + 1],
                p,
                1,
                if vb > 0.0 { "+y" } else { "-y" },
            )
        } else {
            let p = base.with(yp, self.ys[iy]);
            (
                xp,
                self.xs[ix],
                self.xs[ix + 1],
                p,
                0,
                if vb > 0.0 { "+x" } else { "-x" },
            )
        };
        let log = self.grid.axes[axis_i].log;
        // initial estimate: linear interpolation of the grid's growth rates
        let x0 = if va != ABSENT_F && vb != ABSENT_F && va != vb {
            let t = (va as f64 / (va as f64 - vb as f64)).clamp(0.0, 1.0);
            if log {
                (a.ln() + t * (b.ln() - a.ln())).exp()
            } else {
                a + t * (b - a)
            }
        } else {
            0.5 * (a + b)
        };
        let sel = field.sel();
        let growth = |x: f64| -> Option<(f64, f64)> {
            let m = at.with(param, x).modes().ok()?;
            m.select(sel).map(|m| (m.s.re, m.s.im))
        };
        let inside = |x: f64| x >= a.min(b) * (1.0 - 1e-14) && x <= a.max(b) * (1.0 + 1e-14);
        let mut result: Option<(f64, f64, bool)> = None;
        if let Some((_, nu0)) = growth(x0) {
            if nu0 > 0.0 {
                if let Some((x, nu)) = newton_on_determinant(&at, param, x0, nu0) {
                    // the crossing must be the selected mode's, inside the edge
                    let ok = inside(x)
                        && growth(x).is_some_and(|(re, im)| {
                            re.abs() <= 1e-7 * (re * re + im * im).sqrt()
                                && (im - nu).abs() <= 1e-6 * nu
                        });
                    if ok {
                        result = Some((x, nu, false));
                    }
                }
            }
        }
        if result.is_none() {
            // bisection of the growth rate along the edge, in f64
            let (mut a, mut b) = (a, b);
            let (mut ga, mut gb) = (growth(a)?, growth(b)?);
            if (ga.0 > 0.0) == (gb.0 > 0.0) {
                return None;
            }
            // a growth rate of exactly 0 at the end counted stable (a root s = 0
            // on a sample: alpha = 0) is the crossing only where the growth rate
            // just inside is positive; else the crossing lies inside the edge
            // (Brent would return the end itself: a sample at alpha = 0 took the
            // place of a body crossing at alpha = 0.007)
            let h = 1e-9 * (b - a);
            if ga.0 == 0.0 {
                let gi = growth(a + h)?;
                if gi.0 < 0.0 {
                    (a, ga) = (a + h, gi);
                }
            } else if gb.0 == 0.0 {
                let gi = growth(b - h)?;
                if gi.0 < 0.0 {
                    (b, gb) = (b - h, gi);
                }
            }
            let x = brent(|x| growth(x).map_or(f64::NAN, |g| g.0), a, b, ga.0, gb.0);
            let (re, im) = growth(x)?;
            if is_real_root(C64::new(re, im)) {
                // a real root crossing s = 0 (a divergence, alpha <= 0): the root
                // of the static determinant P0(0), as the one-axis critical
                // values take it (README "How it computes")
                let c = static_crossing(&at, param, x, vb > 0.0)?;
                if !(inside(c.value) && c.residual < RESIDUAL_TOL) {
                    return None;
                }
                return Some(self.vertex(e, c.value, 0.0, Label::Other, side, false, c.residual));
            }
            if re.abs() > 1e-8 * (re * re + im * im).sqrt() || im <= 0.0 {
                // a static crossing where the growth rate jumps (loss factor),
                // else no zero here: the constituent's label changes across the edge
                let c = static_in_bracket(&at, param, x, (a.min(b), a.max(b)), vb > 0.0)?;
                if !(c.residual < RESIDUAL_TOL) {
                    return None;
                }
                return Some(self.vertex(e, c.value, 0.0, Label::Other, side, false, c.residual));
            }
            let (x, nu) = match newton_on_determinant(&at, param, x, im) {
                Some((xn, nun)) if inside(xn) && (xn - x).abs() <= 1e-6 * x.abs() => (xn, nun),
                _ => (x, im),
            };
            result = Some((x, nu, true));
        }
        let (x, nu, fallback) = result?;
        let p = at.with(param, x);
        let s = C64::new(0.0, nu);
        let residual = p.char_poly().relative_residual(s);
        if !(residual < RESIDUAL_TOL) {
            return None;
        }
        // label of the root on the axis
        let modes = p.modes().ok()?;
        let mode = modes
            .modes
            .iter()
            .min_by(|u, w| (u.s - s).norm().total_cmp(&(w.s - s).norm()))
            .map_or(Label::Other, |m| m.label);
        Some(self.vertex(e, x, nu, mode, side, fallback, residual))
    }

    /// The vertex at `x` along edge `e` (the other axis at the edge's value).
    #[allow(clippy::too_many_arguments)]
    fn vertex(
        &self,
        e: Edge,
        x: f64,
        nu: f64,
        mode: Label,
        side: &'static str,
        fallback: bool,
        residual: f64,
    ) -> Vertex {
        let (ix, iy) = (e.ix as usize, e.iy as usize);
        let (x_nd, y_nd) = if e.vertical {
            (self.xs[ix], x)
        } else {
            (x, self.ys[iy])
        };
        let units = self.grid.units;
        Vertex {
            x: self.grid.axes[0]
                .quantity
                .from_model(x_nd, self.vehicle, units),
            y: self.grid.axes[1]
                .quantity
                .from_model(y_nd, self.vehicle, units),
            x_nd,
            y_nd,
            nu,
            frequency_hz: self.vehicle.hz(nu),
            mode,
            unstable_side: side,
            fallback,
            residual,
        }
    }
}

/// Splits a refined polyline where vertices were dropped.
fn split_at_drops(refined: Vec<Option<Vertex>>, closed: bool) -> Vec<(Vec<Vertex>, bool)> {
    if closed {
        if refined.iter().all(|v| v.is_some()) {
            let mut v: Vec<Vertex> = refined.into_iter().flatten().collect();
            v.push(v[0]);
            return vec![(v, true)];
        }
        // open it at the first drop, so the pieces run in order
        let k = refined.iter().position(|v| v.is_none()).unwrap();
        let rotated: Vec<Option<Vertex>> = refined[k..]
            .iter()
            .chain(refined[..k].iter())
            .copied()
            .collect();
        return split_at_drops(rotated, false);
    }
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for v in refined {
        match v {
            Some(v) => cur.push(v),
            None => {
                if !cur.is_empty() {
                    out.push((std::mem::take(&mut cur), false));
                }
            }
        }
    }
    if !cur.is_empty() {
        out.push((cur, false));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Traces f on an n x n grid over [-1, 1]^2.
    fn trace(n: usize, f: impl Fn(f64, f64) -> f64) -> Vec<Vec<Edge>> {
        let mut t = Tracer::new(n);
        for iy in 0..n {
            let row: Vec<f32> = (0..n)
                .map(|ix| {
                    let x = -1.0 + 2.0 * ix as f64 / (n - 1) as f64;
                    let y = -1.0 + 2.0 * iy as f64 / (n - 1) as f64;
                    f(x, y) as f32
                })
                .collect();
            t.push_row(iy, &row);
        }
        t.finish().0
    }

    /// Midpoint of an edge in index coordinates.
    fn mid(e: &Edge) -> (f64, f64) {
        if e.vertical {
            (e.ix as f64, e.iy as f64 + 0.5)
        } else {
            (e.ix as f64 + 0.5, e.iy as f64)
        }
    }

    fn signed_area(line: &[Edge]) -> f64 {
        line.windows(2)
            .map(|w| {
                let (a, b) = (mid(&w[0]), mid(&w[1]));
                a.0 * b.1 - b.0 * a.1
            })
            .sum::<f64>()
            / 2.0
    }

    /// Consecutive edges belong to one cell: the curve never jumps.
    fn steps_are_within_a_cell(line: &[Edge]) -> bool {
        line.windows(2).all(|w| {
            let (a, b) = (mid(&w[0]), mid(&w[1]));
            (a.0 - b.0).abs() <= 1.0 && (a.1 - b.1).abs() <= 1.0 && w[0] != w[1]
        })
    }

    #[test]
    fn an_unstable_disc_is_one_closed_counter_clockwise_curve() {
        let lines = trace(41, |x, y| 0.25 - x * x - y * y);
        assert_eq!(lines.len(), 1);
        let l = &lines[0];
        assert_eq!(l.first(), l.last());
        assert!(
            signed_area(l) > 0.0,
            "unstable on the left: counter-clockwise"
        );
        assert!(steps_are_within_a_cell(l));
        // area close to the disc's, pi r^2 in index units (r = 0.5 * 20 cells)
        let want = std::f64::consts::PI * 10.0 * 10.0;
        assert!((signed_area(l) - want).abs() < 0.05 * want);
    }

    #[test]
    fn a_stable_disc_is_clockwise_and_a_band_gives_two_open_curves() {
        let lines = trace(41, |x, y| x * x + y * y - 0.25);
        assert_eq!(lines.len(), 1);
        assert!(signed_area(&lines[0]) < 0.0);
        // an unstable band |y| < 0.2: two open curves from border to border
        let lines = trace(41, |_, y| 0.04 - y * y);
        assert_eq!(lines.len(), 2);
        for l in &lines {
            assert_ne!(l.first(), l.last());
            assert!(steps_are_within_a_cell(l));
            let (a, b) = (mid(l.first().unwrap()), mid(l.last().unwrap()));
            // ends on the left and right borders
            assert!(
                (a.0 == 0.0 && b.0 == 40.0) || (a.0 == 40.0 && b.0 == 0.0),
                "{a:?} {b:?}"
            );
        }
    }

    #[test]
    fn saddles_follow_the_centre_value() {
        // f = x y + c: the zero set is the hyperbola x y = -c, in quadrants II and IV
        // for c > 0 and I and III for c < 0. On an even grid the origin is inside a
        // saddle cell whose centre value is c: the rule must give the same topology.
        for (c, want) in [(0.001, [2, 4]), (-0.001, [1, 3])] {
            let lines = trace(10, |x, y| x * y + c);
            let mut quadrants: Vec<u8> = lines
                .iter()
                .map(|l| {
                    assert!(steps_are_within_a_cell(l));
                    // the mean of the two ends on the border lies in the quadrant
                    let (a, b) = (mid(l.first().unwrap()), mid(l.last().unwrap()));
                    let (x, y) = (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1));
                    match (x > 4.5, y > 4.5) {
                        (true, true) => 1,
                        (false, true) => 2,
                        (false, false) => 3,
                        (true, false) => 4,
                    }
                })
                .collect();
            quadrants.sort();
            assert_eq!(quadrants, want, "c = {c}");
        }
    }
}
