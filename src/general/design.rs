//! `huntmap design` for a vehicle of members and elements (issue #16 item 6): over
//! two member or element properties (`--x '*primary-longitudinal.stiffness:1e6:1e8:24:log'`),
//! the lowest critical speed of each cell (or, with `--min-damping PCT`, the lowest
//! speed at which a physical mode's damping ratio falls below PCT per cent),
//! refined in f64; the nominal optimum (the cell with the highest lowest speed) and
//! the robust optimum (the cell whose worst lowest speed over its tolerance box is
//! highest), each with its sensitivity (the lowest speed with each axis moved by
//! its tolerance) and the mode that limits it, named by its mode shape; the chart
//! (PNG/SVG), a CSV of every cell and a JSON sidecar.
//!
//! Lowest critical (or margin) speed of a cell: whether the design fails (see
//! [`Criterion`]: a physical mode unstable, every eigenvalue of the state matrix as
//! `huntmap report`; or a mode's damping ratio below the margin) is computed at the
//! `--speed` axis's samples from the lowest up, until the first sample where it
//! fails; the change between it and the sample below is refined by bisection to
//! adjacent f64 speeds. A window narrower than the sample spacing can be missed (as
//! in every sampled search): refine `--speed` where one is suspected.

use super::analysis::spectrum;
use super::boundary::{speed_to_file_units, vehicle_at};
use super::file::GeneralVehicle;
use super::map::{GAxis, GeneralMap, Target};
use super::sign;
use crate::error::{Error, Result};
use crate::figures::SpeedUnit;
use crate::model::Units;
use crate::output::{bytes_file, check_distinct, check_output_path, commit_all, json_file};
use rayon::prelude::*;
use std::path::PathBuf;

mod chart;
pub(crate) mod criterion;
mod output;

pub use chart::chart;
pub use criterion::{damping_ratio, governing_at, Criterion, Governing};
pub use output::{sidecar, summary, to_csv};

/// `huntmap design` for a vehicle of members and elements.
#[derive(Debug, Clone)]
pub struct GeneralDesignArgs {
    pub vehicle: GeneralVehicle,
    pub vehicle_source: String,
    /// `--x` and `--y`: NAME.KEY:START:END:COUNT[:log] of members or elements.
    pub x: String,
    pub y: String,
    /// `--speed speed:START:END:COUNT[:log]` in the run's units.
    pub speed: String,
    /// `--fixed NAME=VALUE` (not speed).
    pub fixed: Vec<String>,
    pub units: Units,
    /// Tolerance of x and y as fractions (0.05 for 5 %).
    pub tolerance: (f64, f64),
    /// `--min-damping PCT` as a fraction: the minimum damping ratio of every
    /// physical mode; 0 the critical speed.
    pub min_damping: f64,
    pub png: Option<PathBuf>,
    pub svg: Option<PathBuf>,
    pub csv: Option<PathBuf>,
    /// float32 lowest critical speed, shape (ny, nx), NaN where none in range; JSON sidecar beside it.
    pub field: Option<PathBuf>,
    pub speed_unit: SpeedUnit,
}

/// The lowest critical (or, with a damping margin, margin) speed of one cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cell {
    /// Speed (the run's units) and the frequency (Hz) of the mode that goes unstable
    /// (with a margin: whose damping ratio falls below it).
    Critical(f64, f64),
    /// The criterion holds at every sample of the speed axis.
    Stable,
    /// The criterion fails already at the lowest speed.
    UnstableAtStart,
}

impl Cell {
    /// The speed ordering designs: stable over the range best, unstable at the
    /// start worst.
    pub fn score(self) -> f64 {
        match self {
            Cell::Critical(s, _) => s,
            Cell::Stable => f64::INFINITY,
            Cell::UnstableAtStart => f64::NEG_INFINITY,
        }
    }
    pub fn status(self) -> &'static str {
        match self {
            Cell::Critical(..) => "critical",
            Cell::Stable => "stable over the speed range",
            Cell::UnstableAtStart => "unstable at the lowest speed",
        }
    }
    pub fn speed(self) -> Option<f64> {
        match self {
            Cell::Critical(s, _) => Some(s),
            _ => None,
        }
    }
}

/// A design and its robustness.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Optimum {
    pub ix: usize,
    pub iy: usize,
    pub x: f64,
    pub y: f64,
    pub cell: Cell,
    /// The worst lowest critical speed inside its tolerance box (the chart's cells
    /// inside it and the box's corners and edge midpoints, computed) and where it is.
    pub worst: Cell,
    pub worst_at: (f64, f64),
}

/// The lowest critical (or margin) speed with one axis moved by its tolerance.
#[derive(Debug, Clone, PartialEq)]
pub struct SensitivityEntry {
    /// 0: x, 1: y.
    pub axis: usize,
    /// The axis value's factor, 1 - tolerance or 1 + tolerance.
    pub factor: f64,
    /// The design evaluated.
    pub x: f64,
    pub y: f64,
    /// Err: not a vehicle there (the property's rule, e.g. a negative value), the reason.
    pub cell: std::result::Result<Cell, String>,
    pub governing: Option<Governing>,
}

/// What limits a reported design and how it responds to its tolerances.
#[derive(Debug, Clone, PartialEq)]
pub struct Detail {
    /// The mode that limits at the design's lowest speed (None: the criterion holds
    /// over the whole range).
    pub governing: Option<Governing>,
    /// The same at the worst case inside the box.
    pub worst_governing: Option<Governing>,
    /// x (1 - tx), x (1 + tx), y (1 - ty), y (1 + ty).
    pub sensitivity: Vec<SensitivityEntry>,
}

/// The chart's cells and optima.
#[derive(Debug, Clone)]
pub struct GeneralDesign {
    /// x and y axes, the vehicle with the fixed values set (speed fixed at the start).
    pub map: GeneralMap,
    pub speed: GAxis,
    pub nx: usize,
    pub ny: usize,
    /// x fastest.
    pub cells: Vec<Cell>,
    pub nominal: Optimum,
    /// None where no cell's tolerance box fits inside the chart.
    pub robust: Option<Optimum>,
    /// Whether the nominal optimum's tolerance box fits inside the chart, which
    /// makes it one of the robust optimum's candidates.
    pub nominal_box_in_chart: bool,
    pub nominal_detail: Detail,
    pub robust_detail: Option<Detail>,
    pub tolerance: (f64, f64),
    pub criterion: Criterion,
    pub seconds: f64,
}

/// The lowest critical speed of a vehicle over speeds (run units, ascending),
/// `to_file` converting one to the file's length unit per second.
pub fn lowest_critical(
    v: &GeneralVehicle,
    speeds: &[f64],
    to_file: impl Fn(f64) -> f64,
) -> Result<Cell> {
    lowest_speed(v, speeds, to_file, Criterion { min_damping: 0.0 })
}

/// The lowest speed at which the design fails criterion `c` ([`Criterion`]) over
/// speeds (run units, ascending), `to_file` converting one to the file's length
/// unit per second.
pub fn lowest_speed(
    v: &GeneralVehicle,
    speeds: &[f64],
    to_file: impl Fn(f64) -> f64,
    c: Criterion,
) -> Result<Cell> {
    onset(v, speeds, to_file, c).map(|o| o.0)
}

/// The cell and the speed (run units) at which its limiting mode is taken: the
/// upper end of the refined bracket (where the design fails), the lowest speed
/// where it fails from there, None where it holds over the range.
fn onset(
    v: &GeneralVehicle,
    speeds: &[f64],
    to_file: impl Fn(f64) -> f64,
    c: Criterion,
) -> Result<(Cell, Option<f64>)> {
    onset_with(v, speeds, to_file, c, true).map(|(cell, at, _)| (cell, at))
}

/// How [`lowest_speed_with`] decided whether the design fails at each speed it
/// tried.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Decisions {
    /// By the sign kernel (the number of unstable eigenvalues, no spectrum).
    pub sign: usize,
    /// By the spectrum (`analysis::spectrum`): with a damping margin, where the
    /// sign kernel cannot take the vehicle or `use_sign` is false, and where the
    /// sign kernel is undecided.
    pub spectrum: usize,
}

/// [`lowest_speed`], with the sign kernel allowed (`use_sign`, what `huntmap
/// design` does) or not (the spectrum at every speed tried), and how each speed
/// was decided. The two give the same cell (tests/general_design.rs).
pub fn lowest_speed_with(
    v: &GeneralVehicle,
    speeds: &[f64],
    to_file: impl Fn(f64) -> f64,
    c: Criterion,
    use_sign: bool,
) -> Result<(Cell, Decisions)> {
    onset_with(v, speeds, to_file, c, use_sign).map(|(cell, _, d)| (cell, d))
}

/// [`onset`], and how each speed was decided. Without a damping margin only the
/// sign of the growth rates matters: where the vehicle has no loss factors (the
/// sign kernel takes real state matrices only) whether the design fails at a speed
/// is the sign kernel's count of eigenvalues with Re s > 0 above 0
/// ([`sign::at_speed`]: the vehicle's own characteristic polynomial and its Routh
/// array, no spectrum), and the spectrum's count where the sign kernel is
/// undecided (near the boundary, a free rigid-body mode at s = 0). A decided
/// count and the spectrum's ([`Criterion::fails`]: Re s above 16 eps max |s|)
/// agree; the limiting mode is taken from the spectrum as before.
fn onset_with(
    v: &GeneralVehicle,
    speeds: &[f64],
    to_file: impl Fn(f64) -> f64,
    c: Criterion,
    use_sign: bool,
) -> Result<(Cell, Option<f64>, Decisions)> {
    let tables = if use_sign && !c.margin() {
        sign::vehicle_tables(v)
    } else {
        None
    };
    let mut work = tables.as_ref().map(|_| sign::Work::default());
    let mut d = Decisions::default();
    // Some(true/false): decided; None: undecided (the spectrum decides)
    let mut by_sign = |s: f64| -> Option<bool> {
        let (t, w) = (tables.as_ref()?, work.as_mut()?);
        let k = sign::at_speed(t, 1.0 / to_file(s), w);
        (k != sign::UNDECIDED).then_some(k > 0)
    };
    let by_spectrum = |s: f64| -> Result<bool> { Ok(c.fails(&spectrum(v, to_file(s))?)) };
    let mut fails = |s: f64, try_sign: bool, d: &mut Decisions| -> Result<(bool, bool)> {
        if try_sign {
            if let Some(f) = by_sign(s) {
                d.sign += 1;
                return Ok((f, true));
            }
        }
        d.spectrum += 1;
        Ok((by_spectrum(s)?, false))
    };
    if fails(speeds[0], true, &mut d)?.0 {
        return Ok((Cell::UnstableAtStart, Some(speeds[0]), d));
    }
    for k in 1..speeds.len() {
        if !fails(speeds[k], true, &mut d)?.0 {
            continue;
        }
        let (mut lo, mut hi) = (speeds[k - 1], speeds[k]);
        // the sign kernel is undecided in a narrow band about the crossing: once
        // it has been undecided at a midpoint, the rest of the bisection, converging
        // on the crossing, goes by the spectrum alone (a choice of cost only: the
        // decisions are the same)
        let mut try_sign = true;
        for _ in 0..200 {
            let m = 0.5 * (lo + hi);
            if m <= lo || m >= hi {
                break;
            }
            let (f, decided) = fails(m, try_sign, &mut d)?;
            try_sign &= decided;
            if f {
                hi = m;
            } else {
                lo = m;
            }
        }
        let modes = spectrum(v, to_file(hi))?;
        let f = c
            .limiting(&modes)
            .map_or(0.0, |m| m.s.im.abs() / (2.0 * std::f64::consts::PI));
        debug_assert!(c.fails(&modes));
        return Ok((Cell::Critical(0.5 * (lo + hi), f), Some(hi), d));
    }
    Ok((Cell::Stable, None, d))
}

/// Parses `--tolerance PCT` or `X_PCT,Y_PCT` as fractions.
pub fn parse_tolerance(s: &str) -> Result<(f64, f64)> {
    let bad = || {
        Error::Request(format!(
            "--tolerance {s}: expected PCT or X_PCT,Y_PCT, each from 0 to 50 per cent"
        ))
    };
    let p: Vec<f64> = s
        .split(',')
        .map(|t| {
            t.trim()
                .parse::<f64>()
                .ok()
                .filter(|x| (0.0..=50.0).contains(x))
        })
        .collect::<Option<Vec<_>>>()
        .ok_or_else(bad)?;
    match p[..] {
        [a] => Ok((a / 100.0, a / 100.0)),
        [a, b] => Ok((a / 100.0, b / 100.0)),
        _ => Err(bad()),
    }
}

fn design_axis(v: &GeneralVehicle, s: &str, flag: &str) -> Result<GAxis> {
    let a = GAxis::parse(v, s, flag)?;
    if a.target == Target::Speed {
        return Err(Error::Request(format!(
            "{flag} {s}: a design axis is a member or element property (NAME.KEY), not speed; speed is --speed"
        )));
    }
    Ok(a)
}

/// Checks the request and every output, then computes the chart.
pub fn design(args: &GeneralDesignArgs) -> Result<GeneralDesign> {
    let start = std::time::Instant::now();
    let v = &args.vehicle;
    let crit = Criterion::new(args.min_damping)?;
    let ax = design_axis(v, &args.x, "--x")?;
    let ay = design_axis(v, &args.y, "--y")?;
    let sp = GAxis::parse(v, &crate::grid::speed_spec(&args.speed), "--speed")
        .map_err(|e| crate::grid::speed_error(e, &args.speed))?;
    if sp.target != Target::Speed {
        return Err(Error::Request(format!(
            "--speed {}: the reduced axis is speed (START:END:COUNT[:log] or speed:START:END:COUNT[:log])",
            args.speed
        )));
    }
    if args
        .fixed
        .iter()
        .any(|f| f.split('=').next() == Some("speed"))
    {
        return Err(Error::Request(
            "--fixed speed=...: speed is the design's reduced axis (--speed), not a fixed value"
                .into(),
        ));
    }
    let mut fixed = args.fixed.clone();
    fixed.push(format!("speed={}", sp.start));
    let map = GeneralMap::new(
        v.clone(),
        &[args.x.clone(), args.y.clone()],
        &fixed,
        args.units,
    )?;
    let (nx, ny) = (ax.count, ay.count);
    if nx * ny > 1 << 20 {
        return Err(Error::Request(format!(
            "a {nx} x {ny} design chart: at most {} cells",
            1 << 20
        )));
    }
    let speeds: Vec<f64> = (0..sp.count).map(|k| sp.value(k)).collect();
    let cells: Vec<Cell> = (0..nx * ny)
        .collect::<Vec<_>>()
        .chunks(256)
        .map(|chunk| {
            crate::output::check_interrupt()?;
            chunk
                .par_iter()
                .map(|&i| {
                    let (x, y) = (ax.value(i % nx), ay.value(i / nx));
                    let (vv, _) = vehicle_at(&map, &[x, y])?;
                    lowest_speed(&vv, &speeds, |s| speed_to_file_units(&map, s), crit).map_err(
                        |e| match e {
                            Error::Numerical(msg) => Error::Numerical(format!(
                                "design cell {} = {}, {} = {}: {msg}",
                                ax.name,
                                crate::error::num(x),
                                ay.name,
                                crate::error::num(y)
                            )),
                            e => e,
                        },
                    )
                })
                .collect::<Result<Vec<_>>>()
        })
        .collect::<Result<Vec<Vec<_>>>>()?
        .concat();
    let (mut nominal, robust) = optima(&ax, &ay, &cells, args.tolerance);
    // the box's perimeter off the grid too: corners and edge midpoints
    let to_file = |s: f64| speed_to_file_units(&map, s);
    let perimeter = |o: &mut Optimum| -> Result<()> {
        let (tx, ty) = args.tolerance;
        for (fx, fy) in [
            (-1.0, -1.0),
            (0.0, -1.0),
            (1.0, -1.0),
            (1.0, 0.0),
            (1.0, 1.0),
            (0.0, 1.0),
            (-1.0, 1.0),
            (-1.0, 0.0),
        ] {
            let (x, y) = (o.x * (1.0 + fx * tx), o.y * (1.0 + fy * ty));
            if (fx == 0.0 || tx == 0.0) && (fy == 0.0 || ty == 0.0) {
                continue;
            }
            // outside the axes' ranges the properties may break their rules: skip
            let Ok((vv, _)) = vehicle_at(&map, &[x, y]) else {
                continue;
            };
            let c = lowest_speed(&vv, &speeds, to_file, crit)?;
            if c.score() < o.worst.score() {
                o.worst = c;
                o.worst_at = (x, y);
            }
        }
        Ok(())
    };
    perimeter(&mut nominal)?;
    let nominal_box_in_chart =
        tolerance_box(&ax, &ay, nominal.ix, nominal.iy, args.tolerance).is_some();
    // the robust optimum: of the best candidates by their boxes of chart cells (and
    // the nominal optimum where its box fits), the one whose worst case over its
    // box's cells, corners and edge midpoints is highest (ties: the first)
    let robust = match robust {
        None => None,
        Some(_) => {
            let mut cands = robust_candidates(&ax, &ay, &cells, args.tolerance, CANDIDATES);
            cands.par_iter_mut().try_for_each(perimeter)?;
            if nominal_box_in_chart
                && !cands
                    .iter()
                    .any(|c| (c.ix, c.iy) == (nominal.ix, nominal.iy))
            {
                cands.push(nominal);
            }
            let mut best = 0;
            let key = |o: &Optimum| (o.worst.score(), o.cell.score());
            for i in 1..cands.len() {
                if key(&cands[i]) > key(&cands[best]) {
                    best = i;
                }
            }
            cands.get(best).copied()
        }
    };
    let detail = |o: &Optimum| -> Result<Detail> {
        let (tx, ty) = args.tolerance;
        let sensitivity = [(0, 1.0 - tx), (0, 1.0 + tx), (1, 1.0 - ty), (1, 1.0 + ty)]
            .par_iter()
            .map(|&(axis, factor)| {
                let (x, y) = if axis == 0 {
                    (o.x * factor, o.y)
                } else {
                    (o.x, o.y * factor)
                };
                let (cell, governing) = match vehicle_at(&map, &[x, y]) {
                    Ok((vv, _)) => {
                        let (c, at) = onset(&vv, &speeds, to_file, crit)?;
                        (Ok(c), limiting_mode(&vv, at, &map, crit)?)
                    }
                    Err(e) => (Err(e.to_string()), None),
                };
                Ok(SensitivityEntry {
                    axis,
                    factor,
                    x,
                    y,
                    cell,
                    governing,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let governing_of = |x: f64, y: f64| -> Result<Option<Governing>> {
            let (vv, _) = vehicle_at(&map, &[x, y])?;
            let (_, at) = onset(&vv, &speeds, to_file, crit)?;
            limiting_mode(&vv, at, &map, crit)
        };
        Ok(Detail {
            governing: governing_of(o.x, o.y)?,
            worst_governing: governing_of(o.worst_at.0, o.worst_at.1)?,
            sensitivity,
        })
    };
    let nominal_detail = detail(&nominal)?;
    let robust_detail = robust.as_ref().map(detail).transpose()?;
    Ok(GeneralDesign {
        map,
        speed: sp,
        nx,
        ny,
        cells,
        nominal,
        robust,
        nominal_box_in_chart,
        nominal_detail,
        robust_detail,
        tolerance: args.tolerance,
        criterion: crit,
        seconds: start.elapsed().as_secs_f64(),
    })
}

/// The limiting mode at speed `at` (run units; None: no speed, no mode).
fn limiting_mode(
    v: &GeneralVehicle,
    at: Option<f64>,
    map: &GeneralMap,
    c: Criterion,
) -> Result<Option<Governing>> {
    match at {
        Some(s) => governing_at(v, speed_to_file_units(map, s), s, c),
        None => Ok(None),
    }
}

/// The cells of the tolerance box of cell (ix, iy): every cell whose axis values lie
/// within value x (1 -+ tolerance); None where the box reaches past the chart.
pub fn tolerance_box(
    ax: &GAxis,
    ay: &GAxis,
    ix: usize,
    iy: usize,
    tol: (f64, f64),
) -> Option<(
    std::ops::RangeInclusive<usize>,
    std::ops::RangeInclusive<usize>,
)> {
    let range = |a: &GAxis, i: usize, t: f64| {
        let x = a.value(i);
        let (lo, hi) = (
            (x * (1.0 - t)).min(x * (1.0 + t)),
            (x * (1.0 - t)).max(x * (1.0 + t)),
        );
        // a relative slack of 1e-12 keeps the cells at the box's edge inside it
        let slack = 1e-12 * x.abs();
        if lo < a.start.min(a.end) - slack || hi > a.start.max(a.end) + slack {
            return None;
        }
        let inside: Vec<usize> = (0..a.count)
            .filter(|&k| {
                let v = a.value(k);
                v >= lo - slack && v <= hi + slack
            })
            .collect();
        Some(inside[0]..=inside[inside.len() - 1])
    };
    Some((range(ax, ix, tol.0)?, range(ay, iy, tol.1)?))
}

/// Cells whose worst case over the box's corners and edge midpoints is computed
/// for the robust optimum: the best by their boxes of chart cells.
pub const CANDIDATES: usize = 8;

/// Each cell's worst case over its tolerance box of chart cells and where (None:
/// the box reaches past the chart).
fn box_worsts(
    ax: &GAxis,
    ay: &GAxis,
    cells: &[Cell],
    tol: (f64, f64),
) -> Vec<Option<(Cell, (f64, f64))>> {
    let nx = ax.count;
    let worst = |ix: usize, iy: usize| -> Option<(Cell, (f64, f64))> {
        let (rx, ry) = tolerance_box(ax, ay, ix, iy, tol)?;
        let mut w: Option<(Cell, (f64, f64))> = None;
        for j in ry {
            for i in rx.clone() {
                let c = cells[j * nx + i];
                if w.is_none_or(|(wc, _)| c.score() < wc.score()) {
                    w = Some((c, (ax.value(i), ay.value(j))));
                }
            }
        }
        w
    };
    (0..cells.len()).map(|i| worst(i % nx, i / nx)).collect()
}

fn make_optimum(
    ax: &GAxis,
    ay: &GAxis,
    cells: &[Cell],
    i: usize,
    w: Option<(Cell, (f64, f64))>,
) -> Optimum {
    let nx = ax.count;
    let (ix, iy) = (i % nx, i / nx);
    let (wc, wat) = w.unwrap_or((cells[i], (ax.value(ix), ay.value(iy))));
    Optimum {
        ix,
        iy,
        x: ax.value(ix),
        y: ay.value(iy),
        cell: cells[i],
        worst: wc,
        worst_at: wat,
    }
}

/// The `k` cells with the highest worst case over their boxes of chart cells
/// (ties: the higher cell, then the first), best first; the first is
/// [`optima`]'s robust optimum.
pub fn robust_candidates(
    ax: &GAxis,
    ay: &GAxis,
    cells: &[Cell],
    tol: (f64, f64),
    k: usize,
) -> Vec<Optimum> {
    let worsts = box_worsts(ax, ay, cells, tol);
    let mut order: Vec<usize> = (0..cells.len()).filter(|&i| worsts[i].is_some()).collect();
    let key = |i: usize| (worsts[i].expect("a box").0.score(), cells[i].score());
    // stable: equal keys keep the first cell first
    order.sort_by(|&a, &b| key(b).partial_cmp(&key(a)).expect("scores are not NaN"));
    order
        .into_iter()
        .take(k)
        .map(|i| make_optimum(ax, ay, cells, i, worsts[i]))
        .collect()
}

/// The nominal optimum (highest lowest critical speed; ties: the better worst case,
/// then the first cell) and the robust one (highest worst case inside the box of
/// chart cells).
pub fn optima(
    ax: &GAxis,
    ay: &GAxis,
    cells: &[Cell],
    tol: (f64, f64),
) -> (Optimum, Option<Optimum>) {
    let worsts = box_worsts(ax, ay, cells, tol);
    let make = |i: usize, w: Option<(Cell, (f64, f64))>| make_optimum(ax, ay, cells, i, w);
    let key = |i: usize| {
        (
            cells[i].score(),
            worsts[i].map_or(f64::NEG_INFINITY, |w| w.0.score()),
        )
    };
    let mut best = 0;
    for i in 1..cells.len() {
        if key(i) > key(best) {
            best = i;
        }
    }
    let nominal = make(best, worsts[best]);
    let mut rbest: Option<usize> = None;
    for i in 0..cells.len() {
        if let Some(w) = worsts[i] {
            let k = (w.0.score(), cells[i].score());
            if rbest.is_none_or(|b| {
                let wb = worsts[b].expect("a box");
                k > (wb.0.score(), cells[b].score())
            }) {
                rbest = Some(i);
            }
        }
    }
    (nominal, rbest.map(|i| make(i, worsts[i])))
}

/// Checks outputs, computes the chart, writes every output (all or none) and
/// returns the design and the text to print.
pub fn run_general_design(args: &GeneralDesignArgs) -> Result<(GeneralDesign, String)> {
    let mut outs = Vec::new();
    for (p, flag) in [
        (&args.png, "--png"),
        (&args.svg, "--svg"),
        (&args.csv, "--csv"),
        (&args.field, "--field"),
    ] {
        if let Some(p) = p {
            check_output_path(p, flag)?;
            outs.push((flag.to_string(), p.clone()));
        }
    }
    let sidecar_path = args.field.as_ref().map(|f| crate::output::sidecar_path(f));
    if let Some(s) = &sidecar_path {
        check_output_path(s, "--field's sidecar")?;
        outs.push(("--field's sidecar".to_string(), s.clone()));
    }
    let inputs = vec![("--vehicle".to_string(), PathBuf::from(&args.vehicle_source))];
    check_distinct(&outs, &inputs)?;
    let d = design(args)?;
    crate::output::check_interrupt()?;
    let mut files = Vec::new();
    if args.png.is_some() || args.svg.is_some() {
        let fig = chart(&d, crate::map::PNG_SIZE, args.speed_unit)?;
        if let Some(p) = &args.png {
            files.push(bytes_file(p, &crate::render::render(&fig)?)?);
        }
        if let Some(p) = &args.svg {
            files.push(bytes_file(p, crate::render::render_svg(&fig)?.as_bytes())?);
        }
    }
    if let Some(p) = &args.csv {
        files.push(bytes_file(p, to_csv(&d).as_bytes())?);
    }
    if let (Some(p), Some(s)) = (&args.field, &sidecar_path) {
        let mut w = crate::output::NpyWriter::create(p, &[d.ny, d.nx])?;
        let vals: Vec<f32> = d
            .cells
            .iter()
            .map(|c| c.speed().map_or(f32::NAN, |s| s as f32))
            .collect();
        w.write(&vals)?;
        files.push(w.into_file()?);
        files.push(json_file(s, &sidecar(&d, &args.vehicle_source))?);
    }
    crate::output::check_interrupt()?;
    commit_all(files)?;
    let mut text = summary(&d);
    for (p, what) in [
        (&args.png, "png"),
        (&args.svg, "svg"),
        (&args.csv, "csv"),
        (&args.field, "field"),
    ] {
        if let Some(p) = p {
            text.push_str(&format!("{what}: {}\n", p.display()));
        }
    }
    if let Some(s) = &sidecar_path {
        text.push_str(&format!("sidecar: {}\n", s.display()));
    }
    Ok((d, text))
}
