//! The best designs: the nominal optimum (the best point) and the robust optimum
//! (the best worst case over a tolerance box around the design), the worst case
//! inside a box and where it occurs, and the sensitivity to each axis.
//!
//! Design points are model values: x the stiffness eps2, y the damping (g, or eta
//! for a viscous damper). Every evaluation is exact: the criterion scanned along
//! speed ([`super::scan`]) at 200 speeds of the speed axis's range per group, its
//! first failure refined to 1e-12.

use super::scan::{self, Near};
use super::{Design, DesignRequest, Governing};
use crate::error::Result;
use crate::grid::{Grid, Quantity};
use crate::model::{Param, Params};
use rayon::prelude::*;
use std::sync::Mutex;

/// Speeds per group of one exact evaluation.
const SAMPLES: usize = 200;
/// Samples per side of a tolerance box before the local searches.
const BOX_SAMPLES: usize = 5;

/// A design point and what it achieves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Optimum {
    /// Stiffness, model value (eps2).
    pub eps2: f64,
    /// The damping axis's model value: g, or eta for a viscous damper.
    pub g: f64,
    /// Lowest critical (or damping-margin) speed, ft/s; None: the criterion holds
    /// over the whole speed range there.
    pub speed_ft_s: Option<f64>,
    pub governing: Governing,
}

/// The worst case inside a tolerance box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorstCase {
    /// The lowest critical (or margin) speed in the box, ft/s; None: none in range.
    pub speed_ft_s: Option<f64>,
    /// Where it occurs (model values).
    pub eps2: f64,
    pub g: f64,
    pub governing: Governing,
    /// Exact evaluations spent on the box.
    pub evaluations: usize,
}

/// The lowest critical (or margin) speed with each axis moved by its tolerance:
/// stiffness x (1 - t), x (1 + t), damping x (1 - t), x (1 + t).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensitivity {
    pub factors: [(f64, f64); 4],
    pub speed_ft_s: [Option<f64>; 4],
    pub governing: [Governing; 4],
}

/// The closest approach to failure below a design's lowest critical speed: the
/// largest local maximum of the growth rate (or of the damping shortfall), where,
/// and which mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Margin {
    pub value: f64,
    pub speed_ft_s: f64,
    pub governing: Governing,
}

/// One exact evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Eval {
    /// Onset speed, non-dimensional; the range's end where none.
    v: f64,
    stable: bool,
    governing: Governing,
    near: Option<Near>,
}

/// What every evaluation needs.
struct Ctx<'a> {
    req: &'a DesignRequest,
    bases: Vec<Params>,
    speeds: Vec<f64>,
    hi: f64,
    damping: Param,
}

impl<'a> Ctx<'a> {
    fn new(req: &'a DesignRequest) -> Result<Ctx<'a>> {
        let v = &req.vehicle;
        let grid = Grid::new(
            vec![req.stiffness, req.damping, req.speed],
            vec![(Quantity::Kappa, req.kappa)],
            req.units,
        )?;
        let bases = req
            .groups
            .iter()
            .map(|g| grid.base_params(v, *g))
            .collect::<Result<_>>()?;
        let lo = req.speed.quantity.to_model(req.speed.start, v, req.units)?;
        let hi = req.speed.quantity.to_model(req.speed.end, v, req.units)?;
        let speeds = (0..SAMPLES)
            .map(|i| {
                if i + 1 == SAMPLES {
                    hi
                } else {
                    lo + (hi - lo) * i as f64 / (SAMPLES - 1) as f64
                }
            })
            .collect();
        Ok(Ctx {
            req,
            bases,
            speeds,
            hi,
            damping: req.damping.quantity.param(),
        })
    }

    fn eval(&self, x: f64, y: f64) -> Result<Eval> {
        // about a millisecond of work each: the searches stop promptly on a signal
        crate::output::check_interrupt()?;
        let at: Vec<Params> = self
            .bases
            .iter()
            .map(|b| b.with(Param::Eps2, x).with(self.damping, y))
            .collect();
        let s = scan::scan(&at, &self.req.groups, self.req.criterion(), &self.speeds)?;
        Ok(match s.onset {
            Some(o) => Eval {
                v: o.v,
                stable: false,
                governing: o.governing,
                near: s.near,
            },
            None => Eval {
                v: self.hi,
                stable: true,
                governing: Governing::None,
                near: s.near,
            },
        })
    }

    fn speed_ft_s(&self, e: &Eval) -> Option<f64> {
        (!e.stable).then(|| self.req.vehicle.speed_ft_s(e.v))
    }
}

/// Pattern search maximising `f` over the rectangle [lo, hi] from `start` (value
/// `f0`; `f` is also given the best so far): the four neighbours at the current
/// step in parallel, the step halved
/// where none improves, until it is below `min_step` (relative to the first) or
/// `stop` holds.
#[allow(clippy::too_many_arguments)]
fn pattern(
    f: &(dyn Fn(f64, f64, f64) -> Result<f64> + Sync),
    start: (f64, f64),
    f0: f64,
    step: (f64, f64),
    lo: (f64, f64),
    hi: (f64, f64),
    min_step: f64,
    stop: &dyn Fn(f64) -> bool,
) -> Result<((f64, f64), f64)> {
    let (mut p, mut best) = (start, f0);
    let (mut hx, mut hy) = step;
    let mut scale = 1.0;
    for _ in 0..200 {
        crate::output::check_interrupt()?;
        if stop(best) {
            break;
        }
        let cands: Vec<(f64, f64)> = [(hx, 0.0), (-hx, 0.0), (0.0, hy), (0.0, -hy)]
            .iter()
            .map(|&(dx, dy)| ((p.0 + dx).clamp(lo.0, hi.0), (p.1 + dy).clamp(lo.1, hi.1)))
            .filter(|c| *c != p)
            .collect();
        let vals: Vec<Result<f64>> = cands.par_iter().map(|c| f(c.0, c.1, best)).collect();
        let mut moved = false;
        for (c, v) in cands.into_iter().zip(vals) {
            let v = v?;
            if v > best {
                (best, p, moved) = (v, c, true);
            }
        }
        if !moved {
            hx *= 0.5;
            hy *= 0.5;
            scale *= 0.5;
            if scale < min_step {
                break;
            }
        }
    }
    Ok((p, best))
}

/// The worst case inside the box x (1 +/- tx), y (1 +/- ty) around (x, y): the
/// box sampled 5 x 5, then two local searches: down the lowest critical speed from
/// the lowest sample, and up the closest approach to a window (see [`Margin`])
/// from the closest sample, until a window opens, then down again from there.
pub fn worst_case(req: &DesignRequest, x: f64, y: f64) -> Result<WorstCase> {
    let ctx = Ctx::new(req)?;
    worst_in(&ctx, x, y, f64::NEG_INFINITY)
}

/// The worst case; the searches stop early once a speed (ft/s) at or below
/// `enough` is found (the caller only needs to know the box is no better).
fn worst_in(ctx: &Ctx, x: f64, y: f64, enough: f64) -> Result<WorstCase> {
    let [tx, ty] = ctx.req.tolerance;
    let seen: Mutex<Vec<((f64, f64), Eval)>> = Mutex::new(Vec::new());
    let at = |a: f64, b: f64| (x * (1.0 + tx * a), y * (1.0 + ty * b));
    let eval = |a: f64, b: f64| -> Result<Eval> {
        let (px, py) = at(a, b);
        let e = ctx.eval(px, py)?;
        seen.lock().unwrap().push(((px, py), e));
        Ok(e)
    };
    let side = |t: f64, c: f64| if t * c == 0.0 { 1 } else { BOX_SAMPLES };
    let (na, nb) = (side(tx, x), side(ty, y));
    let coord = |i: usize, n: usize| {
        if n == 1 {
            0.0
        } else {
            -1.0 + 2.0 * i as f64 / (n - 1) as f64
        }
    };
    let grid: Vec<(f64, f64)> = (0..nb)
        .flat_map(|j| (0..na).map(move |i| (coord(i, na), coord(j, nb))))
        .collect();
    let evals: Vec<Eval> = grid
        .par_iter()
        .map(|&(a, b)| eval(a, b))
        .collect::<Result<_>>()?;
    let step = (
        if na > 1 { 2.0 / (na - 1) as f64 } else { 0.0 },
        if nb > 1 { 2.0 / (nb - 1) as f64 } else { 0.0 },
    );
    let low = |e: &Eval| ctx.speed_ft_s(e).unwrap_or(f64::INFINITY) <= enough;
    let beaten = || seen.lock().unwrap().iter().any(|(_, e)| low(e));
    if na * nb > 1 && !beaten() {
        let down = |a: f64, b: f64, _: f64| eval(a, b).map(|e| -e.v);
        // down from the lowest sample
        let k = (0..evals.len())
            .min_by(|&i, &j| evals[i].v.total_cmp(&evals[j].v))
            .unwrap();
        pattern(
            &down,
            grid[k],
            -evals[k].v,
            step,
            (-1.0, -1.0),
            (1.0, 1.0),
            1e-6,
            &|_| beaten(),
        )?;
        // up the closest approach to a window, from the closest sample
        if let Some(k) = (0..evals.len())
            .filter(|&i| evals[i].near.is_some() && !beaten())
            .max_by(|&i, &j| {
                let (a, b) = (evals[i].near.unwrap().value, evals[j].near.unwrap().value);
                a.total_cmp(&b)
            })
        {
            let near = evals[k].near.unwrap();
            // a window has opened where the onset falls to near the window's speed
            let opened = |e: &Eval| e.v <= near.v * 1.05;
            let up = |a: f64, b: f64, _: f64| {
                eval(a, b).map(|e| {
                    if opened(&e) {
                        f64::INFINITY
                    } else {
                        e.near.map_or(f64::NEG_INFINITY, |n| n.value)
                    }
                })
            };
            let (p, score) = pattern(
                &up,
                grid[k],
                near.value,
                step,
                (-1.0, -1.0),
                (1.0, 1.0),
                1e-6,
                &|s| s == f64::INFINITY || beaten(),
            )?;
            if score == f64::INFINITY && !beaten() {
                let e = eval(p.0, p.1)?;
                pattern(
                    &down,
                    p,
                    -e.v,
                    step,
                    (-1.0, -1.0),
                    (1.0, 1.0),
                    1e-6,
                    &|_| beaten(),
                )?;
            }
        }
    }
    let seen = seen.into_inner().unwrap();
    let n = seen.len();
    let (p, e) = seen
        .into_iter()
        .min_by(|a, b| a.1.v.total_cmp(&b.1.v))
        .unwrap();
    Ok(WorstCase {
        speed_ft_s: ctx.speed_ft_s(&e),
        eps2: p.0,
        g: p.1,
        governing: e.governing,
        evaluations: n,
    })
}

/// Axis transform of the searches: ln for a log axis.
fn to_s(log: bool, v: f64) -> f64 {
    if log {
        v.ln()
    } else {
        v
    }
}
fn from_s(log: bool, s: f64) -> f64 {
    if log {
        s.exp()
    } else {
        s
    }
}

/// Pattern search in (stiffness, damping) from the chart's best cell on the exact
/// lowest critical (or margin) speed: the nominal optimum.
pub fn optimum(req: &DesignRequest, d: &Design) -> Result<Optimum> {
    let ctx = Ctx::new(req)?;
    let v = &req.vehicle;
    let xs = d.grid.model_values(0, v)?;
    let ys = d.grid.model_values(1, v)?;
    let score = |k: usize| d.cells[k].speed_ft_s.unwrap_or(f64::INFINITY);
    let k = (0..d.cells.len())
        .max_by(|a, b| score(*a).total_cmp(&score(*b)))
        .unwrap();
    let (ix, iy) = (k % d.nx, k / d.nx);
    if d.cells[k].speed_ft_s.is_none() {
        return Ok(Optimum {
            eps2: xs[ix],
            g: ys[iy],
            speed_ft_s: None,
            governing: Governing::None,
        });
    }
    let (lx, ly) = (req.stiffness.log, req.damping.log);
    let lo = (to_s(lx, xs[0]), to_s(ly, ys[0]));
    let hi = (to_s(lx, xs[d.nx - 1]), to_s(ly, ys[d.ny - 1]));
    let step = ((hi.0 - lo.0) / d.nx as f64, (hi.1 - lo.1) / d.ny as f64);
    let f = |a: f64, b: f64, _: f64| {
        ctx.eval(from_s(lx, a), from_s(ly, b))
            .map(|e| if e.stable { f64::INFINITY } else { e.v })
    };
    let start = (to_s(lx, xs[ix]), to_s(ly, ys[iy]));
    let f0 = f(start.0, start.1, 0.0)?;
    let (p, _) = pattern(&f, start, f0, step, lo, hi, 1e-8, &|s| s == f64::INFINITY)?;
    let (x, y) = (from_s(lx, p.0), from_s(ly, p.1));
    let e = ctx.eval(x, y)?;
    Ok(Optimum {
        eps2: x,
        g: y,
        speed_ft_s: ctx.speed_ft_s(&e),
        governing: e.governing,
    })
}

/// The chart's estimate of each cell's worst case over its tolerance box (the
/// lowest cell value inside it; infinite where stable; None where the box leaves
/// the chart).
fn box_minima(req: &DesignRequest, d: &Design) -> Result<Vec<Option<f64>>> {
    let v = &req.vehicle;
    let xs = d.grid.model_values(0, v)?;
    let ys = d.grid.model_values(1, v)?;
    let [tx, ty] = req.tolerance;
    // index ranges of each coordinate's box along its axis
    let range = |vals: &[f64], t: f64, i: usize| -> Option<(usize, usize)> {
        let (a, b) = (vals[i] * (1.0 - t), vals[i] * (1.0 + t));
        let eps = 1e-12 * vals[vals.len() - 1].abs();
        if a < vals[0] - eps || b > vals[vals.len() - 1] + eps {
            return None;
        }
        let i0 = vals.partition_point(|&w| w < a - eps);
        let i1 = vals.partition_point(|&w| w <= b + eps);
        Some((i0, i1.max(i0 + 1)))
    };
    let val = |k: usize| d.cells[k].speed_ft_s.unwrap_or(f64::INFINITY);
    let mut out = vec![None; d.cells.len()];
    for iy in 0..d.ny {
        let Some((y0, y1)) = range(&ys, ty, iy) else {
            continue;
        };
        for ix in 0..d.nx {
            let Some((x0, x1)) = range(&xs, tx, ix) else {
                continue;
            };
            let mut m = f64::INFINITY;
            for jy in y0..y1 {
                for jx in x0..x1 {
                    m = m.min(val(jy * d.nx + jx));
                }
            }
            out[iy * d.nx + ix] = Some(m);
        }
    }
    Ok(out)
}

/// The centres whose tolerance box x (1 +/- t) lies inside [a, b] (0 <= a < b):
/// [a / (1 - t), b / (1 + t)], None where that is empty.
fn centres(a: f64, b: f64, t: f64) -> Option<(f64, f64)> {
    let (lo, hi) = (a / (1.0 - t), b / (1.0 + t));
    // within rounding of a box that just fits: its one centre
    (lo <= hi * (1.0 + 1e-12)).then_some((lo, hi.max(lo)))
}

/// The robust optimum: the design whose worst case over its tolerance box (kept
/// inside the chart's bounds) is highest. Starts from the three best cells of the
/// chart's own box minima (apart by more than a box), or where no cell's box fits
/// but a box fits inside the bounds, from the middle of the centres whose box
/// fits; then pattern search on the exact worst case ([`worst_case`]). Returns
/// the design and its worst case; None where no tolerance box fits inside the
/// chart's bounds at all.
pub fn robust_optimum(req: &DesignRequest, d: &Design) -> Result<Option<(Optimum, WorstCase)>> {
    let ctx = Ctx::new(req)?;
    let v = &req.vehicle;
    let xs = d.grid.model_values(0, v)?;
    let ys = d.grid.model_values(1, v)?;
    let [tx, ty] = req.tolerance;
    let (lx, ly) = (req.stiffness.log, req.damping.log);
    // the centres whose box lies inside the bounds
    let (Some((cx0, cx1)), Some((cy0, cy1))) = (
        centres(xs[0], xs[d.nx - 1], tx),
        centres(ys[0], ys[d.ny - 1], ty),
    ) else {
        return Ok(None);
    };
    let minima = box_minima(req, d)?;
    let mut order: Vec<usize> = (0..minima.len()).filter(|&k| minima[k].is_some()).collect();
    order.sort_by(|&a, &b| minima[b].unwrap().total_cmp(&minima[a].unwrap()));
    let mut starts: Vec<(f64, f64)> = Vec::new();
    for &k in &order {
        let (x, y) = (xs[k % d.nx], ys[k / d.nx]);
        let apart = starts.iter().all(|&(sx, sy)| {
            (x / sx).ln().abs() > 2.0 * tx || (y - sy).abs() > 2.0 * ty * y.abs().max(sy.abs())
        });
        if apart {
            starts.push((x, y));
        }
        if starts.len() == 3 {
            break;
        }
    }
    if starts.is_empty() {
        // no cell's box fits, though a box does: the middle of the centres
        let mid = |log: bool, a: f64, b: f64| from_s(log, 0.5 * (to_s(log, a) + to_s(log, b)));
        starts.push((mid(lx, cx0, cx1), mid(ly, cy0, cy1)));
    }
    let worsts: Vec<WorstCase> = starts
        .par_iter()
        .map(|&(x, y)| worst_in(&ctx, x, y, f64::NEG_INFINITY))
        .collect::<Result<_>>()?;
    let value = |w: &WorstCase| w.speed_ft_s.unwrap_or(f64::INFINITY);
    let b = (0..starts.len())
        .max_by(|&i, &j| value(&worsts[i]).total_cmp(&value(&worsts[j])))
        .unwrap();
    // the centre keeps its box inside the bounds
    let lo = (to_s(lx, cx0), to_s(ly, cy0));
    let hi = (to_s(lx, cx1), to_s(ly, cy1));
    let step = (
        (to_s(lx, xs[d.nx - 1]) - to_s(lx, xs[0])) / d.nx as f64,
        (to_s(ly, ys[d.ny - 1]) - to_s(ly, ys[0])) / d.ny as f64,
    );
    let found: Mutex<Vec<((f64, f64), WorstCase)>> = Mutex::new(Vec::new());
    let f = |a: f64, b: f64, best: f64| -> Result<f64> {
        let (x, y) = (from_s(lx, a), from_s(ly, b));
        let w = worst_in(&ctx, x, y, best)?;
        found.lock().unwrap().push(((x, y), w));
        Ok(value(&w))
    };
    let start = (to_s(lx, starts[b].0), to_s(ly, starts[b].1));
    let (p, _) = pattern(
        &f,
        start,
        value(&worsts[b]),
        step,
        lo,
        hi,
        1.0 / 64.0,
        &|s| s == f64::INFINITY,
    )?;
    let (x, y) = (from_s(lx, p.0), from_s(ly, p.1));
    let w = found
        .into_inner()
        .unwrap()
        .into_iter()
        .filter(|(q, _)| *q == (x, y))
        .map(|(_, w)| w)
        .min_by(|a, b| value(a).total_cmp(&value(b)))
        .unwrap_or(worsts[b]);
    let e = ctx.eval(x, y)?;
    Ok(Some((
        Optimum {
            eps2: x,
            g: y,
            speed_ft_s: ctx.speed_ft_s(&e),
            governing: e.governing,
        },
        w,
    )))
}

/// The lowest critical (or margin) speed at each axis moved by its tolerance.
pub fn sensitivity(req: &DesignRequest, opt: &Optimum) -> Result<Sensitivity> {
    let ctx = Ctx::new(req)?;
    let [tx, ty] = req.tolerance;
    let factors = [
        (1.0 - tx, 1.0),
        (1.0 + tx, 1.0),
        (1.0, 1.0 - ty),
        (1.0, 1.0 + ty),
    ];
    let evals: Vec<Eval> = factors
        .par_iter()
        .map(|(fx, fy)| ctx.eval(opt.eps2 * fx, opt.g * fy))
        .collect::<Result<_>>()?;
    Ok(Sensitivity {
        factors,
        speed_ft_s: [0, 1, 2, 3].map(|i| ctx.speed_ft_s(&evals[i])),
        governing: [0, 1, 2, 3].map(|i| evals[i].governing),
    })
}

/// The closest approach to failure below the design's lowest critical (or margin)
/// speed: the largest local maximum along speed of the growth rate (or of the
/// damping shortfall zeta_min - zeta), where it is, and the mode it belongs to
/// (group and body/wheelset label, as the maps name them). Near zero: the design
/// sits on the edge of a closing window, and a design a little away from it loses
/// it. None: no local maximum below.
pub fn margin(req: &DesignRequest, opt: &Optimum) -> Result<Option<Margin>> {
    let ctx = Ctx::new(req)?;
    let e = ctx.eval(opt.eps2, opt.g)?;
    Ok(e.near.map(|n| Margin {
        value: n.value,
        speed_ft_s: req.vehicle.speed_ft_s(n.v),
        governing: n.governing,
    }))
}
