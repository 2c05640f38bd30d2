//! `huntmap design`: the speed x stiffness x damping volume reduced along speed to
//! the lowest critical speed at each (stiffness, damping), refined in f64, charted,
//! and searched for the best design.

use crate::boundary::Tracer;
use crate::closed_form as cf;
use crate::cpu::stability::OUT_WIDTH;
use crate::critical::{critical_values, Sweep};
use crate::error::{Error, Result};
use crate::grid::{Axis, Grid, Quantity};
use crate::map::{map_grid, MapOptions};
use crate::model::{Group, Param, Params, Units, Vehicle};
use crate::modes::{Label, ModeSel};
use crate::render::{palette, ColorBar, Figure, LineStyle, Panel, Raster, Swatch};
use rayon::prelude::*;
use std::fmt::Write;

/// The instability that sets the lowest critical speed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Governing {
    BodyLateral,
    BodyYaw,
    WheelsetsInPhase,
    WheelsetsInAntiphase,
    /// A root that is no oscillatory constituent (a divergence).
    Other,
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
            Governing::None => "stable over the range",
        }
    }
    fn of(group: Group, label: Label) -> Governing {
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
    let mut best: Option<(f64, f64, Governing)> = None;
    for (p, g) in base.iter().zip(groups) {
        let sweep = Sweep::new(Param::Speed, lo, hi, samples, true)?;
        if let Some(c) = critical_values(p, &sweep, ModeSel::LeastStable)?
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
}

pub struct Design {
    pub grid: Grid,
    pub cells: Vec<Cell>,
    pub nx: usize,
    pub ny: usize,
    /// Cells whose bracket held no crossing (kept at the grid estimate).
    pub unrefined: usize,
    pub seconds_map: f64,
    pub seconds_refine: f64,
}

/// Working memory of a design over `nx` x `ny` cells, bytes: the per-cell
/// reduction state (first unstable speed, the last two growth rates of each
/// group, the windows found) and the refined cells, held twice while they are
/// collected; the map's tiles are bounded apart from this.
pub fn memory_estimate(nx: usize, ny: usize) -> u64 {
    let per_cell = std::mem::size_of::<Option<usize>>()
        + std::mem::size_of::<[[f32; 2]; 2]>()
        + std::mem::size_of::<Vec<(usize, usize)>>()
        + 2 * std::mem::size_of::<Result<Cell>>();
    (nx as u64) * (ny as u64) * per_cell as u64 + (64 << 20)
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
    ) || req.speed.quantity != Quantity::Speed
    {
        return Err(Error::Request(
            "--damping must be a g (hysteretic), eta or c2 (viscous) axis and --speed a speed axis"
                .into(),
        ));
    }
    let grid = Grid::new(
        vec![req.stiffness, req.damping, req.speed],
        vec![(Quantity::Kappa, req.kappa)],
        req.units,
    )?;
    let v = &req.vehicle;
    let (nx, ny) = (grid.nx(), grid.ny());
    crate::output::check_memory(
        &format!("a design over {nx} x {ny} (stiffness x damping) cells"),
        memory_estimate(nx, ny),
    )?;
    let speeds = grid.model_values(2, v)?;
    // per column: the first unstable speed index, and the negative local maxima of
    // each group's growth rate before it (a narrow window of instability between
    // two grid speeds shows as one)
    let slots = req.groups.len();
    let mut first: Vec<Option<usize>> = vec![None; nx * ny];
    let mut last2 = vec![[[f32::NEG_INFINITY; 2]; 2]; nx * ny];
    let mut windows: Vec<Vec<(usize, usize)>> = vec![Vec::new(); nx * ny];
    let t0 = std::time::Instant::now();
    map_grid(v, &grid, &req.groups, &req.options, |t| {
        let n = t.rows * t.nx;
        for i in 0..n {
            let k = t.row0 * nx + i;
            if first[k].is_some() {
                continue;
            }
            for s in 0..slots {
                let gval = t.data[(s * n + i) * OUT_WIDTH];
                let [a, b] = last2[k][s];
                if t.iz >= 2 && b < 0.0 && b >= a && b >= gval && windows[k].len() < 8 {
                    windows[k].push((t.iz - 1, s));
                }
                last2[k][s] = [b, gval];
            }
            if (0..slots).any(|s| t.data[(s * n + i) * OUT_WIDTH] > 0.0) {
                first[k] = Some(t.iz);
            }
        }
        Ok(())
    })?;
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
    let bar = crate::output::progress((nx * ny) as u64, "cells refined", req.options.quiet);
    let cells: Vec<Result<Cell>> = (0..nx * ny)
        .into_par_iter()
        .map(|k| {
            crate::output::check_interrupt()?;
            bar.inc(1);
            let (ix, iy) = (k % nx, k / nx);
            let at: Vec<Params> = bases
                .iter()
                .map(|b| b.with(Param::Eps2, xs[ix]).with(damping, ys[iy]))
                .collect();
            // narrow windows before the first unstable grid speed: the earliest wins
            for &(iw, s) in &windows[k] {
                let (lo, hi) = (speeds[iw - 1], speeds[iw + 1]);
                if let Some((vc, nu, gov)) =
                    lowest_onset(&at[s..s + 1], &req.groups[s..s + 1], lo, hi, 3)?
                {
                    return Ok(Cell {
                        speed_ft_s: Some(v.speed_ft_s(vc)),
                        frequency_hz: v.hz(nu),
                        governing: gov,
                        refined: true,
                    });
                }
            }
            let Some(iz) = first[k] else {
                return Ok(Cell {
                    speed_ft_s: None,
                    frequency_hz: 0.0,
                    governing: Governing::None,
                    refined: true,
                });
            };
            // the bracket: the last stable and the first unstable speed
            let (lo, hi, samples) = if iz == 0 {
                (speeds[0] / 100.0, speeds[0], 64)
            } else {
                (speeds[iz - 1], speeds[iz], 2)
            };
            match lowest_onset(&at, &req.groups, lo, hi, samples)? {
                Some((vc, nu, gov)) => Ok(Cell {
                    speed_ft_s: Some(v.speed_ft_s(vc)),
                    frequency_hz: v.hz(nu),
                    governing: gov,
                    refined: true,
                }),
                None => Ok(Cell {
                    speed_ft_s: Some(v.speed_ft_s(hi)),
                    frequency_hz: 0.0,
                    governing: Governing::Other,
                    refined: false,
                }),
            }
        })
        .collect();
    let cells: Vec<Cell> = cells.into_iter().collect::<Result<_>>()?;
    let unrefined = cells.iter().filter(|c| !c.refined).count();
    Ok(Design {
        grid,
        cells,
        nx,
        ny,
        unrefined,
        seconds_map,
        seconds_refine: t1.elapsed().as_secs_f64(),
    })
}

/// The best design inside the grid's bounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Optimum {
    pub eps2: f64,
    /// The damping axis's model value: g, or eta for a viscous damper.
    pub g: f64,
    /// None: stable over the whole speed range there.
    pub speed_ft_s: Option<f64>,
    pub governing: Governing,
}

/// Lowest critical speed over the speed range at (eps2, g), exact.
fn objective(
    v: &Vehicle,
    req: &DesignRequest,
    bases: &[Params],
    eps2: f64,
    g: f64,
) -> Result<(f64, Governing, bool)> {
    let lo = req.speed.quantity.to_model(req.speed.start, v, req.units)?;
    let hi = req.speed.quantity.to_model(req.speed.end, v, req.units)?;
    let at: Vec<Params> = bases
        .iter()
        .map(|b| {
            b.with(Param::Eps2, eps2)
                .with(req.damping.quantity.param(), g)
        })
        .collect();
    Ok(match lowest_onset(&at, &req.groups, lo, hi, 400)? {
        Some((vc, _, gov)) => (vc, gov, false),
        None => (hi, Governing::None, true),
    })
}

/// Pattern search in (ln eps2, g) from the chart's best cell.
pub fn optimum(req: &DesignRequest, d: &Design) -> Result<Optimum> {
    let v = &req.vehicle;
    let xs = d.grid.model_values(0, v)?;
    let ys = d.grid.model_values(1, v)?;
    let bases: Vec<Params> = req
        .groups
        .iter()
        .map(|g| d.grid.base_params(v, *g))
        .collect::<Result<_>>()?;
    let score = |c: &Cell| c.speed_ft_s.unwrap_or(f64::INFINITY);
    let k = (0..d.cells.len())
        .max_by(|a, b| score(&d.cells[*a]).total_cmp(&score(&d.cells[*b])))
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
    let (xlo, xhi) = (xs[0].ln(), xs[d.nx - 1].ln());
    let (ylo, yhi) = (ys[0], ys[d.ny - 1]);
    let mut x = xs[ix].ln();
    let mut y = ys[iy];
    let (mut best, mut gov, _) = objective(v, req, &bases, x.exp(), y)?;
    let (mut hx, mut hy) = ((xhi - xlo) / d.nx as f64, (yhi - ylo) / d.ny as f64);
    for _ in 0..60 {
        let mut moved = false;
        for (dx, dy) in [(hx, 0.0), (-hx, 0.0), (0.0, hy), (0.0, -hy)] {
            let (nx_, ny_) = ((x + dx).clamp(xlo, xhi), (y + dy).clamp(ylo, yhi));
            let (val, g2, stable) = objective(v, req, &bases, nx_.exp(), ny_)?;
            if stable {
                return Ok(Optimum {
                    eps2: nx_.exp(),
                    g: ny_,
                    speed_ft_s: None,
                    governing: Governing::None,
                });
            }
            if val > best {
                (best, gov, x, y, moved) = (val, g2, nx_, ny_, true);
            }
        }
        if !moved {
            hx *= 0.5;
            hy *= 0.5;
            if hx < 1e-9 && hy < 1e-9 {
                break;
            }
        }
    }
    Ok(Optimum {
        eps2: x.exp(),
        g: y,
        speed_ft_s: Some(v.speed_ft_s(best)),
        governing: gov,
    })
}

/// The largest growth rate below the optimum's critical speed and where it is
/// (speed in ft/s): near zero, the optimum sits on the edge of a closing window of
/// instability, and a design a little away from it loses it.
pub fn margin(req: &DesignRequest, opt: &Optimum) -> Result<(f64, f64)> {
    let v = &req.vehicle;
    let lo = req.speed.quantity.to_model(req.speed.start, v, req.units)?;
    let hi = match opt.speed_ft_s {
        Some(s) => v.v_from_ft_s(s) * (1.0 - 1e-6),
        None => req.speed.quantity.to_model(req.speed.end, v, req.units)?,
    };
    let mut worst = (f64::NEG_INFINITY, 0.0);
    for g in &req.groups {
        let mut p = v.params(*g, lo).with(req.damping.quantity.param(), opt.g);
        (p.eps2, p.kappa) = (opt.eps2, req.kappa);
        for i in 0..4000 {
            let x = lo * (hi / lo).powf(i as f64 / 3999.0);
            if let Some(m) = p.with(Param::Speed, x).modes()?.least_stable() {
                if m.s.re > worst.0 {
                    worst = (m.s.re, v.speed_ft_s(x));
                }
            }
        }
    }
    Ok(worst)
}

/// The paper's two design routes, as its closed forms give them, ft/s.
pub fn paper_routes(v: &Vehicle) -> String {
    let mut o = String::new();
    let lat = v.params(Group::Lateral, 1.0);
    let yaw = v.params(Group::Yaw, 1.0);
    let _ = writeln!(
        o,
        "paper, stiff suspension (eq. 33, eps2 -> infinity, kappa = 1, an approximation): {:.1} ft/s lateral, {:.1} ft/s yaw",
        v.speed_ft_s(cf::eq33_speed(&lat)),
        v.speed_ft_s(cf::eq33_speed(&yaw))
    );
    match cf::eq21_min_damping(&lat) {
        Some(g) => {
            let _ = writeln!(
                o,
                "paper, flexible damped suspension (inequality 21): g >= {g:.3} at the vehicle's eps2 = {} keeps the body stable at all speeds (kappa = 0); the wheelsets then limit, eq. 32 isolated wheelset {:.1} ft/s (an approximation)",
                v.nd.eps2,
                v.speed_ft_s(cf::eq32_isolated_wheelset(&lat))
            );
        }
        None => {
            let _ = writeln!(o, "paper, flexible damped suspension (inequality 21): needs eps2~ > eps2, not met by this vehicle");
        }
    }
    o
}

/// CSV of the reduced field.
pub fn to_csv(req: &DesignRequest, d: &Design) -> Result<String> {
    let (sq, dq) = (req.stiffness.quantity, req.damping.quantity);
    let mut o = format!(
        "{},{},lowest_critical_speed_{},frequency_hz,governing,stable_over_range,refined\n",
        sq.name(),
        dq.name(),
        if req.units == Units::Si {
            "m_s"
        } else {
            "ft_s"
        }
    );
    let xs = d.grid.axes[0].values();
    let ys = d.grid.axes[1].values();
    let per = req.units.length() / crate::model::FT;
    for (k, c) in d.cells.iter().enumerate() {
        let (ix, iy) = (k % d.nx, k / d.nx);
        let speed = c.speed_ft_s.map_or(-1.0, |s| s / per);
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{}",
            xs[ix],
            ys[iy],
            speed,
            c.frequency_hz,
            c.governing.name(),
            c.speed_ft_s.is_none(),
            c.refined
        );
    }
    Ok(o)
}

/// Hatch pattern of a governing instability (0: none).
fn hatch_of(g: Governing) -> u8 {
    match g {
        Governing::BodyLateral => 0,
        Governing::BodyYaw => 1,
        Governing::WheelsetsInPhase => 2,
        Governing::WheelsetsInAntiphase => 3,
        Governing::Other => 4,
        Governing::None => 0,
    }
}

/// The design chart.
pub fn chart(req: &DesignRequest, d: &Design, opt: &Optimum) -> Result<Figure> {
    let v = &req.vehicle;
    let smax = d
        .cells
        .iter()
        .filter_map(|c| c.speed_ft_s)
        .fold(0.0f64, f64::max)
        .max(1.0);
    let stops = palette::SEQUENTIAL.to_vec();
    let mut rgb = Vec::with_capacity(d.cells.len());
    let mut hatch = Vec::with_capacity(d.cells.len());
    for c in &d.cells {
        match c.speed_ft_s {
            Some(s) => {
                rgb.push(crate::render::interpolate(&stops, s / smax));
                hatch.push(hatch_of(c.governing));
            }
            None => {
                rgb.push([255, 255, 255]);
                hatch.push(0);
            }
        }
    }
    let mut p = Panel::new(
        "",
        crate::figures::axis_spec(&d.grid.axes[0], req.units),
        crate::figures::axis_spec(&d.grid.axes[1], req.units),
    );
    p.raster = Some(Raster {
        nx: d.nx,
        ny: d.ny,
        rgb,
        hatch: Some(hatch),
    });
    p.colorbar = Some(ColorBar {
        title: "V crit [ft/s]".into(),
        stops: stops.clone(),
        ticks: [0.0, 0.25, 0.5, 0.75, 1.0]
            .iter()
            .map(|&t| (2.0 * t - 1.0, format!("{:.0}", t * smax)))
            .collect(),
    });
    // iso-speed contours, traced on the reduced field
    let step = if smax > 150.0 { 50.0 } else { 20.0 };
    let (ax, ay) = (&d.grid.axes[0], &d.grid.axes[1]);
    let at = |a: &Axis, i: f64| {
        let t = i / (a.count - 1) as f64;
        if a.log {
            a.start * (a.end / a.start).powf(t)
        } else {
            a.start + t * (a.end - a.start)
        }
    };
    let mut level = step;
    while level < smax {
        let mut tr = Tracer::new(d.nx);
        for iy in 0..d.ny {
            let row: Vec<f32> = (0..d.nx)
                .map(|ix| (d.cells[iy * d.nx + ix].speed_ft_s.unwrap_or(1e9) - level) as f32)
                .collect();
            tr.push_row(iy, &row);
        }
        let (lines, ends) = tr.finish();
        for line in lines {
            let pts: Vec<(f64, f64)> = line
                .iter()
                .map(|e| {
                    let (va, vb) = ends[e];
                    let t = (va as f64 / (va as f64 - vb as f64)).clamp(0.0, 1.0);
                    if e.vertical {
                        (at(ax, e.ix as f64), at(ay, e.iy as f64 + t))
                    } else {
                        (at(ax, e.ix as f64 + t), at(ay, e.iy as f64))
                    }
                })
                .collect();
            // label the longer contours once, at their middle
            if pts.len() > d.nx.min(d.ny) / 2 {
                let mid = pts[pts.len() / 2];
                p.markers
                    .push((mid, format!("{level:.0} ft/s"), palette::BLACK));
            }
            p.lines.push((pts, LineStyle::solid(palette::BLACK, 1)));
        }
        level += step;
    }
    if let Some(s) = opt.speed_ft_s {
        p.markers.push((
            (opt.eps2, opt.g),
            format!("optimum {s:.1} ft/s"),
            palette::VERMILLION,
        ));
    }
    p.legend = vec![
        (
            "body lateral governs (no hatching)".into(),
            Swatch::Hatch(0),
        ),
        ("body yaw governs".into(), Swatch::Hatch(1)),
        ("wheelsets in phase govern".into(), Swatch::Hatch(2)),
        ("wheelsets in antiphase govern".into(), Swatch::Hatch(3)),
        (
            "stable over the whole speed range".into(),
            Swatch::Patch(plotters::style::RGBColor(255, 255, 255)),
        ),
        (
            "iso-speed contour".into(),
            Swatch::Line(LineStyle::solid(palette::BLACK, 1)),
        ),
    ];
    Ok(Figure {
        title: format!(
            "Design chart: lowest critical speed over {}-{} {}; vehicle {}, {}, κ = {}",
            req.speed.start,
            req.speed.end,
            req.speed.quantity.unit(req.units),
            v.name,
            match req.groups.as_slice() {
                [g] => format!("{} group", g.name()),
                _ => "both groups".into(),
            },
            req.kappa
        ),
        width: 1600,
        height: 1200,
        panels: vec![p],
    })
}

/// Writes the requested outputs of a design run; each file is complete or absent.
pub fn write_outputs(
    req: &DesignRequest,
    d: &Design,
    opt: &Optimum,
    png: Option<&std::path::Path>,
    field: Option<&std::path::Path>,
    csv: Option<&std::path::Path>,
) -> Result<()> {
    use crate::output::{
        bytes_file, check_output_path, commit_all, json_file, sidecar_path, NpyWriter,
    };
    let mut files = Vec::new();
    for (p, flag) in [(png, "--png"), (field, "--field"), (csv, "--csv")] {
        if let Some(p) = p {
            check_output_path(p, flag)?;
        }
    }
    if let Some(f) = field {
        let per = req.units.length() / crate::model::FT;
        let values: Vec<f32> = d
            .cells
            .iter()
            .map(|c| c.speed_ft_s.map_or(-1.0, |s| (s / per) as f32))
            .collect();
        let mut w = NpyWriter::create(f, &[d.ny, d.nx])?;
        w.write(&values)?;
        files.push(w.into_file()?);
        let json = serde_json::json!({
            "field": "lowest critical speed over the speed axis, in the units of the speed axis; -1 where stable over the whole speed range",
            "dtype": "float32",
            "order": "C",
            "shape": [d.ny, d.nx],
            "axes": d.grid.axes_json(),
            "fixed": d.grid.fixed_json(),
            "groups": req.groups.iter().map(|g| g.name()).collect::<Vec<_>>(),
            "units": req.units.name(),
            "vehicle": req.vehicle.name,
            "refinement": "each cell refined along speed in f64 (Brent, then Newton on D) to 1e-12 relative; cells whose bracket held no crossing keep the grid speed",
            "unrefined_cells": d.unrefined,
            "optimum": {"eps2": opt.eps2, "g": opt.g, "lowest_critical_speed_ft_s": opt.speed_ft_s, "governing": opt.governing.name()},
        });
        files.push(json_file(&sidecar_path(f), &json)?);
    }
    if let Some(c) = csv {
        files.push(bytes_file(c, to_csv(req, d)?.as_bytes())?);
    }
    if let Some(p) = png {
        files.push(bytes_file(
            p,
            &crate::render::render(&chart(req, d, opt)?)?,
        )?);
    }
    // all outputs or none
    commit_all(files)
}
