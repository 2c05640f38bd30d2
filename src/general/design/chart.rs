//! The design chart ([`chart`]): lowest critical (or margin) speed coloured,
//! iso-speed contours refined in f64, the optima with their tolerance boxes.

use super::output::pct;
use super::{Cell, Criterion, GeneralDesign, Optimum};
use crate::boundary::Tracer;
use crate::error::Result;
use crate::figures::SpeedUnit;
use crate::general::map::{GAxis, GeneralMap, Target};
use crate::general::picture::{axis_spec, fmt_value, own_value};
use crate::render::{palette, ColorBar, Figure, LineStyle, Panel, Raster, Swatch};
use rayon::prelude::*;

/// The design chart: lowest critical speed coloured, iso-speed contours, the
/// optima with their tolerance boxes.
pub fn chart(d: &GeneralDesign, size: (u32, u32), speed_unit: SpeedUnit) -> Result<Figure> {
    let m = &d.map;
    let f = speed_unit.factor(m.units);
    let u = if f != 1.0 {
        "km/h"
    } else {
        m.units.speed_unit()
    };
    let (xa, _) = axis_spec(m, 0, speed_unit);
    let (ya, _) = axis_spec(m, 1, speed_unit);
    let mut p = Panel::new("", xa, ya);
    let field: Vec<Option<f64>> = d.cells.iter().map(|c| c.speed().map(|s| s * f)).collect();
    let smax = field
        .iter()
        .flatten()
        .fold(0.0f64, |a, &s| a.max(s))
        .max(1e-9);
    let stops = palette::SEQUENTIAL.to_vec();
    let mut hatch = Vec::with_capacity(d.cells.len());
    let rgb = d
        .cells
        .iter()
        .zip(&field)
        .map(|(c, s)| {
            hatch.push(u8::from(*c == Cell::UnstableAtStart) * 3);
            match (c, s) {
                (_, Some(s)) => crate::render::interpolate(&stops, s / smax),
                (Cell::Stable, _) => [255, 255, 255],
                _ => [150, 150, 150],
            }
        })
        .collect();
    p.raster = Some(Raster {
        nx: d.nx,
        ny: d.ny,
        rgb,
        hatch: Some(hatch),
    });
    let step = nice_step(smax);
    let margin = d.criterion.margin();
    p.colorbar = Some(ColorBar {
        title: if margin {
            format!("lowest speed with\nζ < {} % [{u}]", pct(d))
        } else {
            format!("lowest critical\nspeed [{u}]")
        },
        stops,
        ticks: (0..)
            .map(|i| i as f64 * step)
            .take_while(|&s| s <= smax * (1.0 + 1e-9))
            .map(|s| (2.0 * s / smax - 1.0, fmt_value(s)))
            .collect(),
    });
    let (ax, ay) = (&m.axes[0], &m.axes[1]);
    // iso-speed contours on the cells' refined values, linear between cell centres
    let at = |a: &GAxis, t: f64| {
        let i = t.floor().clamp(0.0, (a.count - 2) as f64) as usize;
        let w = t - i as f64;
        let (p0, p1) = (a.value(i), a.value(i + 1));
        if a.log {
            p0 * (p1 / p0).powf(w)
        } else {
            p0 + w * (p1 - p0)
        }
    };
    let contour = LineStyle::solid(palette::BLACK, 1);
    let mut level = step;
    let mut any = false;
    while level < smax {
        // the contour of lowest critical speed L is the stability boundary at speed L:
        // its vertices refined there by Brent on the largest growth rate
        let mut at_level = m.clone();
        for fx in at_level.fixed.iter_mut().filter(|fx| fx.1 == Target::Speed) {
            fx.2 = level / f;
        }
        let value = |i: usize| match d.cells[i] {
            Cell::Critical(s, _) => (s * f - level) as f32,
            Cell::Stable => 1e30,
            Cell::UnstableAtStart => -1e30,
        };
        let mut tr = Tracer::new(d.nx);
        for iy in 0..d.ny {
            let row: Vec<f32> = (0..d.nx).map(|ix| value(iy * d.nx + ix)).collect();
            tr.push_row(iy, &row);
        }
        let (lines, ends) = tr.finish();
        for line in lines {
            let pts: Vec<(f64, f64)> = line
                .par_iter()
                .map(|e| {
                    let (a, b) = ends[e];
                    let t = (a / (a - b)) as f64;
                    let (ix, iy) = (e.ix as f64, e.iy as f64);
                    let (tx, ty) = if e.vertical {
                        (ix, iy + t)
                    } else {
                        (ix + t, iy)
                    };
                    let guess = (at(ax, tx), at(ay, ty));
                    if margin {
                        margin_vertex(&at_level, e, d.criterion).unwrap_or(guess)
                    } else {
                        refined_vertex(&at_level, e, level / f).unwrap_or(guess)
                    }
                })
                .collect();
            if pts.len() > 1 {
                any = true;
                p.lines.push((pts, contour));
            }
        }
        level += step;
    }
    let mut legend: Vec<(String, Swatch)> = Vec::new();
    if any && margin {
        legend.push((
            format!("lowest speed with ζ < {} % every {} {u} (= where the least damped mode has ζ = {} % at that speed, refined in f64)", pct(d), fmt_value(step), pct(d)),
            Swatch::Line(contour),
        ));
    } else if any {
        legend.push((
            format!("lowest critical speed every {} {u} (= the stability boundary at that speed, refined in f64)", fmt_value(step)),
            Swatch::Line(contour),
        ));
    }
    if d.cells.contains(&Cell::Stable) {
        legend.push((
            if margin {
                format!("ζ >= {} % up to {} {u}", pct(d), fmt_value(d.speed.end * f))
            } else {
                format!("stable up to {} {u}", fmt_value(d.speed.end * f))
            },
            Swatch::Patch(plotters::style::RGBColor(255, 255, 255)),
        ));
    }
    if d.cells.contains(&Cell::UnstableAtStart) {
        legend.push((
            if margin {
                format!("ζ < {} % at {} {u}", pct(d), fmt_value(d.speed.start * f))
            } else {
                format!("unstable at {} {u}", fmt_value(d.speed.start * f))
            },
            Swatch::Hatch(3),
        ));
    }
    let boxed = |o: &Optimum| -> Vec<(f64, f64)> {
        let (tx, ty) = d.tolerance;
        let (x0, x1) = (o.x * (1.0 - tx), o.x * (1.0 + tx));
        let (y0, y1) = (o.y * (1.0 - ty), o.y * (1.0 + ty));
        vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
    };
    let speed = |c: Cell| match c {
        Cell::Critical(s, _) => format!("{} {u}", fmt_value(s * f)),
        Cell::Stable => format!("> {} {u}", fmt_value(d.speed.end * f)),
        Cell::UnstableAtStart => format!("< {} {u}", fmt_value(d.speed.start * f)),
    };
    let n = &d.nominal;
    p.markers.push(((n.x, n.y), String::new(), palette::BLUE));
    legend.push((
        format!("nominal optimum: {}", speed(n.cell)),
        Swatch::Marker(palette::BLUE),
    ));
    // the nominal optimum's tolerance box, dashed, where it is not the robust one's
    if d.robust.is_none_or(|r| (r.x, r.y) != (n.x, n.y)) {
        p.lines
            .push((boxed(n), LineStyle::dashed(palette::BLUE, 2)));
        legend.push((
            format!("nominal optimum's tolerance box: worst {}", speed(n.worst)),
            Swatch::Line(LineStyle::dashed(palette::BLUE, 2)),
        ));
    }
    if let Some(r) = &d.robust {
        p.markers
            .push(((r.x, r.y), String::new(), palette::VERMILLION));
        p.lines
            .push((boxed(r), LineStyle::solid(palette::VERMILLION, 3)));
        legend.push((
            format!(
                "robust optimum: {}, worst in its tolerance box {}",
                speed(r.cell),
                speed(r.worst)
            ),
            Swatch::Line(LineStyle::solid(palette::VERMILLION, 3)),
        ));
    }
    if let (Some(x), Some(y)) = (own_value(m, &ax.target), own_value(m, &ay.target)) {
        p.markers.push(((x, y), String::new(), palette::GREEN));
        legend.push((
            format!("vehicle {}: its own values", m.vehicle.name),
            Swatch::Marker(palette::GREEN),
        ));
    }
    p.legend = legend;
    let fixed: Vec<String> = crate::general::picture::fixed_text(m, speed_unit)
        .split(", ")
        .filter(|s| !s.starts_with("speed"))
        .map(String::from)
        .collect();
    let title = format!(
        "Design chart: vehicle {}, {} over {} x {}{}",
        m.vehicle.name,
        if margin {
            format!("margin speed (ζ < {} %)", pct(d))
        } else {
            "lowest critical speed".to_string()
        },
        ax.name,
        ay.name,
        if fixed.is_empty() {
            String::new()
        } else {
            format!("; {}", fixed.join(", "))
        }
    );
    Ok(Figure {
        title,
        width: size.0,
        height: size.1,
        panels: vec![p],
    })
}

/// The stability boundary's crossing of grid edge `e` at the speed of map `m`
/// (fixed): Brent on the largest growth rate along the edge, where the ends
/// differ in sign at that speed (else None: a window of instability between them).
fn refined_vertex(m: &GeneralMap, e: &crate::boundary::Edge, _speed: f64) -> Option<(f64, f64)> {
    let (ix, iy) = (e.ix as usize, e.iy as usize);
    let (ax, ay) = (&m.axes[0], &m.axes[1]);
    let mut p = vec![ax.value(ix), ay.value(iy)];
    let k = usize::from(e.vertical);
    let (a, b) = if e.vertical {
        (ay.value(iy), ay.value(iy + 1))
    } else {
        (ax.value(ix), ax.value(ix + 1))
    };
    p[k] = a;
    let ga = crate::general::boundary::growth_at(m, &p).ok()?.0;
    p[k] = b;
    let gb = crate::general::boundary::growth_at(m, &p).ok()?.0;
    if (ga > 0.0) == (gb > 0.0) {
        return None;
    }
    p[k] = crate::general::boundary::refine(m, &p, k, (a, ga), (b, gb)).ok()?;
    Some((p[0], p[1]))
}

/// The margin's contour crossing of grid edge `e` at the speed of map `m` (fixed):
/// Brent on the damping shortfall zeta_min - zeta of the least damped mode along
/// the edge (in ln on a log axis), where the ends differ in its sign.
fn margin_vertex(m: &GeneralMap, e: &crate::boundary::Edge, c: Criterion) -> Option<(f64, f64)> {
    let (ix, iy) = (e.ix as usize, e.iy as usize);
    let (ax, ay) = (&m.axes[0], &m.axes[1]);
    let k = usize::from(e.vertical);
    let (a, b) = if e.vertical {
        (ay.value(iy), ay.value(iy + 1))
    } else {
        (ax.value(ix), ax.value(ix + 1))
    };
    let log = m.axes[k].log;
    let to = |x: f64| if log { x.ln() } else { x };
    let from = |u: f64| if log { u.exp() } else { u };
    let base = [ax.value(ix), ay.value(iy)];
    let short = |x: f64| -> Option<f64> {
        let mut p = base;
        p[k] = x;
        let (v, speed) = crate::general::boundary::vehicle_at(m, &p).ok()?;
        Some(c.shortfall(&crate::general::analysis::spectrum(&v, speed).ok()?))
    };
    let (fa, fb) = (short(a)?, short(b)?);
    if (fa > 0.0) == (fb > 0.0) {
        return None;
    }
    let failed = std::cell::Cell::new(false);
    let u = crate::critical::brent(
        |u| {
            short(from(u).clamp(a.min(b), a.max(b))).unwrap_or_else(|| {
                failed.set(true);
                f64::NAN
            })
        },
        to(a),
        to(b),
        fa,
        fb,
    );
    if failed.get() {
        return None;
    }
    let mut p = base;
    p[k] = from(u).clamp(a.min(b), a.max(b));
    Some((p[0], p[1]))
}

fn nice_step(smax: f64) -> f64 {
    let raw = smax / 6.0;
    let p = 10f64.powf(raw.log10().floor());
    let r = raw / p;
    p * if r < 1.5 {
        1.0
    } else if r < 3.5 {
        2.0
    } else if r < 7.5 {
        5.0
    } else {
        10.0
    }
}
