//! What a design run writes and prints: the chart, the CSV, the field with its
//! sidecar, and the summary; every speed in the run's units, every design value
//! named by its axis and in its unit.

use super::optimum::{Margin, Optimum, Sensitivity, WorstCase};
use super::{Design, DesignRequest, Governing};
use crate::boundary::Tracer;
use crate::closed_form as cf;
use crate::error::Result;
use crate::grid::Axis;
use crate::model::{Group, Units, Vehicle, FT};
use crate::render::{palette, Anchor, ColorBar, Figure, LineStyle, Note, Panel, Raster, Swatch};
use std::fmt::Write;

/// Everything found about the best designs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Analysis {
    pub nominal: Optimum,
    pub nominal_worst: WorstCase,
    pub nominal_sensitivity: Sensitivity,
    pub nominal_margin: Option<Margin>,
    /// None where no tolerance box fits inside the chart's bounds.
    pub robust: Option<Robust>,
}

/// The robust optimum and what it holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Robust {
    pub optimum: Optimum,
    pub worst: WorstCase,
    pub sensitivity: Sensitivity,
    pub margin: Option<Margin>,
}

/// Finds the nominal and the robust optimum and what each holds.
pub fn analyse(req: &DesignRequest, d: &Design) -> Result<Analysis> {
    let nominal = super::optimum(req, d)?;
    let robust = match super::robust_optimum(req, d)? {
        Some((optimum, worst)) => Some(Robust {
            optimum,
            worst,
            sensitivity: super::sensitivity(req, &optimum)?,
            margin: super::margin(req, &optimum)?,
        }),
        None => None,
    };
    Ok(Analysis {
        nominal,
        nominal_worst: super::worst_case(req, nominal.eps2, nominal.g)?,
        nominal_sensitivity: super::sensitivity(req, &nominal)?,
        nominal_margin: super::margin(req, &nominal)?,
        robust,
    })
}

/// A speed in ft/s in the run's units.
pub(super) fn user_speed(req: &DesignRequest, ft_s: f64) -> f64 {
    ft_s / (req.units.length() / FT)
}

/// The design values in the axes' own units.
pub(super) fn user_xy(req: &DesignRequest, x: f64, y: f64) -> (f64, f64) {
    let v = &req.vehicle;
    (
        req.stiffness.quantity.from_model(x, v, req.units),
        req.damping.quantity.from_model(y, v, req.units),
    )
}

/// "eps2 = 0.364404, g = 0.6032" / "k2 = 342801 N/m, c2 = 19047.6 N s/m".
fn named(req: &DesignRequest, x: f64, y: f64) -> String {
    let (ux, uy) = user_xy(req, x, y);
    let unit = |a: &Axis| match a.quantity.unit(req.units) {
        "-" => String::new(),
        u => format!(" {u}"),
    };
    format!(
        "{} = {}{}, {} = {}{}",
        req.stiffness.quantity.name(),
        sig(ux, 6),
        unit(&req.stiffness),
        req.damping.quantity.name(),
        sig(uy, 5),
        unit(&req.damping)
    )
}

/// `x` to `n` significant digits, without an exponent in the usual range.
fn sig(x: f64, n: usize) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let e = x.abs().log10().floor() as i32;
    if !(-4..9).contains(&e) {
        return format!("{:.*e}", n - 1, x);
    }
    let d = (n as i32 - 1 - e).max(0) as usize;
    format!("{x:.d$}")
}

/// Whether a lowest critical (or margin) speed, ft/s, is at or below the speed
/// axis's first speed: the criterion fails there already, and the value is the
/// onset refined below the range (searched down to a hundredth of its first
/// speed), or the first speed itself where none was found.
pub fn fails_at_lowest_speed(req: &DesignRequest, ft_s: f64) -> bool {
    user_speed(req, ft_s) <= req.speed.start * (1.0 + 1e-12)
}

/// Whether such a value is an onset found below the range (not the first
/// speed kept, where the search below found none).
pub fn below_speed_range(req: &DesignRequest, ft_s: f64) -> bool {
    user_speed(req, ft_s) < req.speed.start * (1.0 - 1e-12)
}

fn speed_text(req: &DesignRequest, s: Option<f64>) -> String {
    let fails = if req.min_damping == 0.0 {
        "unstable"
    } else {
        "below the margin"
    };
    match s {
        Some(s) if below_speed_range(req, s) => format!(
            "{:.2} {} (below the speed range: {fails} at its lowest speed, {} {})",
            user_speed(req, s),
            req.speed_unit(),
            req.speed.start,
            req.speed_unit()
        ),
        Some(s) if fails_at_lowest_speed(req, s) => format!(
            "{:.2} {} (the speed range's lowest speed: {fails} there already, and down to a hundredth of it)",
            user_speed(req, s),
            req.speed_unit(),
        ),
        Some(s) => format!("{:.2} {}", user_speed(req, s), req.speed_unit()),
        None => format!(
            "none below {} {} (holds over the whole range)",
            req.speed.end,
            req.speed_unit()
        ),
    }
}

pub(super) fn what(req: &DesignRequest) -> String {
    if req.min_damping == 0.0 {
        "lowest critical speed".into()
    } else {
        format!(
            "lowest speed with a damping ratio below {} %",
            req.min_damping * 100.0
        )
    }
}

/// The printed summary of the designs (after the volume's line).
pub fn summary(req: &DesignRequest, a: &Analysis) -> String {
    let mut o = String::new();
    let [tx, ty] = req.tolerance;
    let (sx, sy) = (req.stiffness.quantity.name(), req.damping.quantity.name());
    let block = |o: &mut String,
                 title: &str,
                 opt: &Optimum,
                 w: &WorstCase,
                 s: &Sensitivity,
                 m: &Option<Margin>| {
        // what limits, where something does (nothing where the criterion holds
        // over the whole range)
        let limited = |s: Option<f64>, g: Governing| match s {
            Some(_) => format!(", limited by {}", g.described()),
            None => String::new(),
        };
        let _ = writeln!(
            o,
            "{title}: {}: {} {}{}",
            named(req, opt.eps2, opt.g),
            what(req),
            speed_text(req, opt.speed_ft_s),
            limited(opt.speed_ft_s, opt.governing)
        );
        let _ = writeln!(
            o,
            "  worst case in its box ({sx} +/-{} %, {sy} +/-{} %): {} at {}{} ({} exact evaluations)",
            tx * 100.0,
            ty * 100.0,
            speed_text(req, w.speed_ft_s),
            named(req, w.eps2, w.g),
            limited(w.speed_ft_s, w.governing),
            w.evaluations
        );
        let names = [sx, sx, sy, sy];
        let parts: Vec<String> = (0..4)
            .map(|i| {
                let f = if i < 2 {
                    s.factors[i].0
                } else {
                    s.factors[i].1
                };
                format!(
                    "{} x {}: {}",
                    names[i],
                    sig(f, 4),
                    match s.speed_ft_s[i] {
                        Some(v) => format!("{:.2} {}", user_speed(req, v), req.speed_unit()),
                        None => "none in range".into(),
                    }
                )
            })
            .collect();
        let _ = writeln!(o, "  sensitivity: {}", parts.join(", "));
        match m {
            Some(m) => {
                let _ = writeln!(
                    o,
                    "  largest {} below it: {:.3e} at {:.2} {}, {}{}",
                    if req.min_damping == 0.0 {
                        "growth rate (non-dimensional)"
                    } else {
                        "damping shortfall zeta_min - zeta"
                    },
                    m.value,
                    user_speed(req, m.speed_ft_s),
                    req.speed_unit(),
                    m.governing.described(),
                    if m.value > -1e-4 {
                        ": on the edge of a closing window there"
                    } else {
                        ""
                    }
                );
            }
            None => {
                let _ = writeln!(o, "  no local maximum of the growth rate below it");
            }
        }
    };
    block(
        &mut o,
        "nominal optimum (the best single point in the bounds)",
        &a.nominal,
        &a.nominal_worst,
        &a.nominal_sensitivity,
        &a.nominal_margin,
    );
    match &a.robust {
        Some(r) => block(
            &mut o,
            "robust optimum (the best worst case over the tolerance box)",
            &r.optimum,
            &r.worst,
            &r.sensitivity,
            &r.margin,
        ),
        None => {
            let _ = writeln!(
                o,
                "robust optimum: none (no tolerance box {sx} +/-{} % x {sy} +/-{} % fits inside the chart's bounds; widen the axes or lower --tolerance)",
                tx * 100.0,
                ty * 100.0
            );
        }
    }
    o
}

/// The paper's two design routes, as its closed forms give them, in the run's
/// units.
pub fn paper_routes(v: &Vehicle, units: Units) -> String {
    let mut o = String::new();
    let lat = v.params(Group::Lateral, 1.0);
    let yaw = v.params(Group::Yaw, 1.0);
    let u = units.speed_unit();
    let sp = |x: f64| x * v.v0 / units.length();
    if v.nd.alpha <= 0.0 {
        let _ = writeln!(
            o,
            "paper's design routes (eqs. 21, 32, 33): {}",
            crate::closed_form::not_defined(v.nd.alpha)
        );
        return o;
    }
    let _ = writeln!(
        o,
        "paper, stiff suspension (eq. 33, eps2 -> infinity, kappa = 1, an approximation): {:.1} {u} lateral, {:.1} {u} yaw",
        sp(cf::eq33_speed(&lat)),
        sp(cf::eq33_speed(&yaw))
    );
    match cf::eq21_min_damping(&lat) {
        Some(g) => {
            let _ = writeln!(
                o,
                "paper, flexible damped suspension (inequality 21): g >= {g:.3} at the vehicle's eps2 = {} keeps the body stable at all speeds (kappa = 0); the wheelsets then limit, eq. 32 isolated wheelset {:.1} {u} (an approximation)",
                v.nd.eps2,
                sp(cf::eq32_isolated_wheelset(&lat))
            );
        }
        None => {
            let _ = writeln!(o, "paper, flexible damped suspension (inequality 21): needs eps2~ > eps2, not met by this vehicle");
        }
    }
    o
}

/// The CSV column of a quantity: its name, with its unit where it has one
/// (`k2_N_m`, as every other CSV names it: [`crate::sweep::column_name`]).
fn column(a: &Axis, units: Units) -> String {
    crate::sweep::column_name(a.quantity, units)
}

/// CSV of the reduced field.
pub fn to_csv(req: &DesignRequest, d: &Design) -> Result<String> {
    let mut o = format!(
        "{},{},lowest_{}_speed_{},frequency_hz,governing,stable_over_range,refined,fails_at_lowest_speed\n",
        column(&req.stiffness, req.units),
        column(&req.damping, req.units),
        if req.min_damping == 0.0 {
            "critical"
        } else {
            "margin"
        },
        if req.units == Units::Si {
            "m_s"
        } else {
            "ft_s"
        }
    );
    let xs = d.grid.axes[0].values();
    let ys = d.grid.axes[1].values();
    for (k, c) in d.cells.iter().enumerate() {
        let (ix, iy) = (k % d.nx, k / d.nx);
        let speed = c.speed_ft_s.map_or(-1.0, |s| user_speed(req, s));
        let _ = writeln!(
            o,
            "{},{},{},{},{},{},{},{}",
            xs[ix],
            ys[iy],
            speed,
            c.frequency_hz,
            c.governing.name(),
            c.speed_ft_s.is_none(),
            c.refined,
            c.speed_ft_s.is_some_and(|s| fails_at_lowest_speed(req, s))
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
        Governing::Other | Governing::NotRefined => 4,
        Governing::None => 0,
    }
}

/// The tolerance box around a design, in the axes' units, as a closed polyline.
fn box_outline(req: &DesignRequest, x: f64, y: f64) -> Vec<(f64, f64)> {
    let [tx, ty] = req.tolerance;
    let (ux, uy) = user_xy(req, x, y);
    let (x0, x1, y0, y1) = (
        ux * (1.0 - tx),
        ux * (1.0 + tx),
        uy * (1.0 - ty),
        uy * (1.0 + ty),
    );
    vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
}

/// The design chart.
pub fn chart(req: &DesignRequest, d: &Design, a: &Analysis) -> Result<Figure> {
    let v = &req.vehicle;
    let unit = req.speed_unit();
    // the field in the run's units
    let field: Vec<Option<f64>> = d
        .cells
        .iter()
        .map(|c| c.speed_ft_s.map(|s| user_speed(req, s)))
        .collect();
    let smax = field
        .iter()
        .flatten()
        .fold(0.0f64, |m, &s| m.max(s))
        .max(1e-9);
    let stops = palette::SEQUENTIAL.to_vec();
    let mut rgb = Vec::with_capacity(d.cells.len());
    let mut hatch = Vec::with_capacity(d.cells.len());
    for (c, s) in d.cells.iter().zip(&field) {
        match s {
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
    let short = if req.min_damping == 0.0 {
        "V crit".to_string()
    } else {
        format!("V (ζ < {} %)", req.min_damping * 100.0)
    };
    p.colorbar = Some(ColorBar {
        title: format!("{short} [{unit}]"),
        stops: stops.clone(),
        ticks: (0..)
            .map(|i| i as f64 * nice_step(smax))
            .take_while(|&s| s <= smax * (1.0 + 1e-9))
            .map(|s| (2.0 * s / smax - 1.0, sig_round(s)))
            .collect(),
    });
    // the marked designs, in the axes' units
    let nominal = user_xy(req, a.nominal.eps2, a.nominal.g);
    p.lines.push((
        box_outline(req, a.nominal.eps2, a.nominal.g),
        LineStyle::dashed(palette::BLUE, 2),
    ));
    if let Some(r) = &a.robust {
        p.lines.push((
            box_outline(req, r.optimum.eps2, r.optimum.g),
            LineStyle::solid(palette::VERMILLION, 3),
        ));
    }
    let fmt = |s: Option<f64>| match s {
        Some(s) => format!("{:.1} {unit}", user_speed(req, s)),
        None => "none in range".into(),
    };
    // iso-speed contours, traced on the reduced field, labelled where they do not
    // crowd each other, other contours or the marked designs, with a gap in the
    // line at the label
    let step = nice_step(smax);
    let (ax, ay) = (&d.grid.axes[0], &d.grid.axes[1]);
    let at = |a: &Axis, i: f64| {
        let t = i / (a.count - 1) as f64;
        if a.log {
            a.start * (a.end / a.start).powf(t)
        } else {
            a.start + t * (a.end - a.start)
        }
    };
    let (xs, ys) = (p.x.clone(), p.y.clone());
    let frac = |q: (f64, f64)| (xs.fraction(q.0), ys.fraction(q.1));
    let unfrac = |f: (f64, f64)| {
        let back = |a: &crate::render::AxisSpec, t: f64| {
            if a.log {
                a.lo * (a.hi / a.lo).powf(t)
            } else {
                a.lo + t * (a.hi - a.lo)
            }
        };
        (back(&xs, f.0), back(&ys, f.1))
    };
    // half sizes of a label in axis fractions (a 1600 x 1200 figure's plot area is
    // about 1200 x 950 pixels; 16-pixel text, about 9 pixels a character)
    let half = |text: &str| (4.5 * text.chars().count() as f64 / 1200.0 + 0.006, 0.014);
    // the marked designs: a dot each, the text beside it (never on it)
    let mut taken: Vec<((f64, f64), (f64, f64))> = Vec::new();
    let robust = a.robust.as_ref().map(|r| {
        (
            user_xy(req, r.optimum.eps2, r.optimum.g),
            format!(
                "robust {}, worst in box {}",
                fmt(r.optimum.speed_ft_s),
                fmt(r.worst.speed_ft_s)
            ),
            palette::VERMILLION,
            true,
        )
    });
    for (q, text, colour, up) in robust.into_iter().chain([(
        nominal,
        format!(
            "nominal {}, worst in box {}",
            fmt(a.nominal.speed_ft_s),
            fmt(a.nominal_worst.speed_ft_s)
        ),
        palette::BLUE,
        false,
    )]) {
        p.markers.push((q, String::new(), colour));
        let f = frac(q);
        let (hx, hy) = half(&text);
        let dx = if f.0 + 2.0 * hx + 0.02 < 1.0 {
            hx + 0.02
        } else {
            -hx - 0.02
        };
        let dy = if up { 0.03 } else { -0.03 };
        let c = (f.0 + dx, (f.1 + dy).clamp(hy, 1.0 - hy));
        taken.push((f, (0.012, 0.012)));
        taken.push((c, (hx, hy)));
        p.notes.push(centred(unfrac(c), text, palette::BLACK));
    }
    // every contour first, so that a label can keep clear of the others
    let mut contours: Vec<(f64, Vec<(f64, f64)>)> = Vec::new();
    let mut level = step;
    while level < smax {
        let mut tr = Tracer::new(d.nx);
        for iy in 0..d.ny {
            let row: Vec<f32> = (0..d.nx)
                .map(|ix| (field[iy * d.nx + ix].unwrap_or(1e30) - level) as f32)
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
            contours.push((level, pts));
        }
        level += step;
    }
    let fracs: Vec<Vec<(f64, f64)>> = contours
        .iter()
        .map(|(_, pts)| pts.iter().map(|&q| frac(q)).collect())
        .collect();
    let style = LineStyle::solid(palette::BLACK, 1);
    for (li, (level, pts)) in contours.iter().enumerate() {
        let text = format!("{} {unit}", sig_round(*level));
        let colour = if level / smax < 0.45 {
            plotters::style::RGBColor(255, 255, 255)
        } else {
            palette::BLACK
        };
        let (hx, hy) = half(&text);
        let overlap = |c: (f64, f64), o: &((f64, f64), (f64, f64))| {
            let (dx, dy) = ((c.0 - o.0 .0).abs(), (c.1 - o.0 .1).abs());
            (dx / (hx + o.1 .0)).max(dy / (hy + o.1 .1))
        };
        // another contour through the label's box
        let crossed = |c: (f64, f64)| {
            fracs.iter().enumerate().any(|(lj, f)| {
                lj != li
                    && f.iter()
                        .any(|q| (q.0 - c.0).abs() < hx && (q.1 - c.1).abs() < hy)
            })
        };
        // candidate places along the line: the one farthest from every label and
        // marker placed so far, if it overlaps none and no other contour crosses it
        let mut best: Option<(usize, f64)> = None;
        if pts.len() >= 8 {
            for i in (pts.len() / 10..pts.len() - pts.len() / 10).step_by((pts.len() / 24).max(1)) {
                let c = fracs[li][i];
                if !(hx..1.0 - hx).contains(&c.0) || !(hy..1.0 - hy).contains(&c.1) {
                    continue;
                }
                let clear = taken
                    .iter()
                    .map(|o| overlap(c, o))
                    .fold(f64::INFINITY, f64::min);
                if clear > 1.0 && best.is_none_or(|b| clear > b.1) && !crossed(c) {
                    best = Some((i, clear));
                }
            }
        }
        match best {
            Some((i, _)) => {
                let c = fracs[li][i];
                taken.push((c, (hx, hy)));
                p.notes.push(centred(pts[i], text.clone(), colour));
                // the line with a gap where the label sits
                let mut piece = Vec::new();
                for (q, f) in pts.iter().zip(&fracs[li]) {
                    if (f.0 - c.0).abs() < hx + 0.004 && (f.1 - c.1).abs() < hy + 0.004 {
                        if piece.len() > 1 {
                            p.lines.push((std::mem::take(&mut piece), style));
                        }
                        piece.clear();
                    } else {
                        piece.push(*q);
                    }
                }
                if piece.len() > 1 {
                    p.lines.push((piece, style));
                }
            }
            None => p.lines.push((pts.clone(), style)),
        }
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
            "criterion holds over the whole speed range".into(),
            Swatch::Patch(plotters::style::RGBColor(255, 255, 255)),
        ),
        (
            format!("iso-speed contour [{unit}]"),
            Swatch::Line(LineStyle::solid(palette::BLACK, 1)),
        ),
        (
            "nominal optimum, its tolerance box (dashed)".into(),
            Swatch::Marker(palette::BLUE),
        ),
        (
            match a.robust {
                Some(_) => format!(
                    "robust optimum, its tolerance box ±{} % x ±{} %",
                    req.tolerance[0] * 100.0,
                    req.tolerance[1] * 100.0
                ),
                None => format!(
                    "robust optimum: none (no ±{} % x ±{} % box fits)",
                    req.tolerance[0] * 100.0,
                    req.tolerance[1] * 100.0
                ),
            },
            Swatch::Marker(palette::VERMILLION),
        ),
    ];
    let groups = match req.groups.as_slice() {
        [g] => format!("{} group", g.name()),
        _ => "both groups".into(),
    };
    let range = format!("{}-{} {}", req.speed.start, req.speed.end, unit);
    let what = what(req);
    let (width, height) = (1600, 1200);
    // the first title that fits the figure's width (it is drawn on one line, at
    // 30 pixels of a 1600-pixel figure: a long vehicle name, a margin or metric
    // ranges overflowed both edges)
    let titles = [
        format!(
            "Design chart (huntmap, not in the paper): {what} over {range}; vehicle {}, {groups}, κ = {}",
            v.name, req.kappa
        ),
        format!(
            "Design chart (huntmap): {what} over {range}; {}, {groups}, κ = {}",
            v.name, req.kappa
        ),
        format!("{what} over {range}; {}, {groups}, κ = {}", v.name, req.kappa),
        format!("{what} over {range}; κ = {}", req.kappa),
    ];
    let room = width as f32 - 2.0 * TITLE_MARGIN;
    let title = titles
        .iter()
        .find(|t| text_width(t, TITLE_PX) <= room)
        .unwrap_or(&titles[titles.len() - 1])
        .clone();
    Ok(Figure {
        title,
        width,
        height,
        panels: vec![p],
    })
}

/// The figure title's text size and the room kept clear at each edge, pixels of
/// the 1600-pixel-wide chart (the renderer draws a title at 30).
const TITLE_PX: f32 = 30.0;
const TITLE_MARGIN: f32 = 8.0;

/// The width in pixels of `text` in the embedded font at `px`, laid out as the
/// renderer lays it out (ab_glyph's advances and kerning).
pub fn text_width(text: &str, px: f32) -> f32 {
    use ab_glyph::{Font, FontRef, PxScale, ScaleFont};
    let Ok(font) = FontRef::try_from_slice(crate::render::FONT) else {
        return 0.0;
    };
    let f = font.as_scaled(PxScale::from(px));
    let mut w = 0.0;
    let mut prev = None;
    for ch in text.chars() {
        let id = f.glyph_id(ch);
        if let Some(p) = prev {
            w += f.kern(p, id);
        }
        w += f.h_advance(id);
        prev = Some(id);
    }
    w
}

/// A round contour step: about four to eight contours below `smax`.
fn nice_step(smax: f64) -> f64 {
    let raw = smax / 6.0;
    let p = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * p)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * p)
}

/// A tick or contour value without noise digits.
fn sig_round(x: f64) -> String {
    let s = format!("{:.3}", x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if x.abs() >= 10.0 {
        format!("{x:.0}")
    } else {
        s.to_string()
    }
}

/// A contour or marker label centred on its point, without a dot, a little
/// smaller than the tick labels.
fn centred(at: (f64, f64), text: String, color: plotters::style::RGBColor) -> Note {
    Note::new(at, text, color, Anchor::Center).size(16.0 / 18.0)
}
