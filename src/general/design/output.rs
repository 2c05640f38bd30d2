//! The design's text summary, CSV of every cell and JSON sidecar.

use super::{Cell, Detail, GeneralDesign, Governing, Optimum};
use crate::general::analysis::Source;
use crate::general::boundary::{axis_unit, column, titled};
use crate::general::picture::fmt_value;
use serde_json::{json, Value};

/// zeta_min in per cent, for text.
pub(super) fn pct(d: &GeneralDesign) -> String {
    fmt_value(100.0 * d.criterion.min_damping)
}

/// What a cell's value is: "lowest critical speed", or with a margin "lowest
/// speed with a damping ratio below 2 %".
pub(super) fn what(d: &GeneralDesign) -> String {
    if d.criterion.margin() {
        format!("lowest speed with a damping ratio below {} %", pct(d))
    } else {
        "lowest critical speed".into()
    }
}

/// The name of a cell's speed in the CSV and the sidecar.
pub(super) fn speed_key(d: &GeneralDesign) -> &'static str {
    if d.criterion.margin() {
        "margin_speed"
    } else {
        "critical_speed"
    }
}

/// A cell's status in the CSV and the sidecar.
fn status(c: Cell, d: &GeneralDesign) -> &'static str {
    if !d.criterion.margin() {
        return c.status();
    }
    match c {
        Cell::Critical(..) => "margin",
        Cell::Stable => "margin held over the speed range",
        Cell::UnstableAtStart => "below the margin at the lowest speed",
    }
}

fn cell_text(c: Cell, d: &GeneralDesign) -> String {
    let u = d.map.units.speed_unit();
    match c {
        Cell::Critical(s, f) => format!("{s:.3} {u} ({f:.3} Hz)"),
        Cell::Stable if d.criterion.margin() => format!(
            "none up to {} {u} (every mode damped at least {} % over the range)",
            fmt_value(d.speed.end),
            pct(d)
        ),
        Cell::Stable => format!(
            "none up to {} {u} (stable over the range)",
            fmt_value(d.speed.end)
        ),
        Cell::UnstableAtStart if d.criterion.margin() => format!(
            "at or below {} {u} (a damping ratio below {} % at the lowest speed)",
            fmt_value(d.speed.start),
            pct(d)
        ),
        Cell::UnstableAtStart => format!(
            "at or below {} {u} (unstable at the lowest speed)",
            fmt_value(d.speed.start)
        ),
    }
}

/// "wheelset front-leading, lateral (7.226 Hz) at 265.851 m/s" (with a margin, the
/// mode's damping ratio there too).
fn governing_text(g: &Option<Governing>, d: &GeneralDesign) -> String {
    match g {
        Some(g) if d.criterion.margin() => format!(
            "{} at {:.3} {}, damping ratio {:.3} %",
            g.described(),
            g.speed,
            d.map.units.speed_unit(),
            100.0 * g.damping_ratio
        ),
        Some(g) => format!(
            "{} at {:.3} {}",
            g.described(),
            g.speed,
            d.map.units.speed_unit()
        ),
        None => "none (the criterion holds over the whole speed range)".into(),
    }
}

/// The limiting mode's and the sensitivity's lines of a reported design.
fn detail_text(o: &mut String, d: &GeneralDesign, opt: &Optimum, det: &Detail) {
    use std::fmt::Write;
    let (ax, ay) = (&d.map.axes[0], &d.map.axes[1]);
    let _ = writeln!(
        o,
        "  limiting mode (named by the member and coordinate with the largest share of its kinetic energy): {}",
        governing_text(&det.governing, d)
    );
    if opt.worst != opt.cell || opt.worst_at != (opt.x, opt.y) {
        let _ = writeln!(
            o,
            "  limiting mode of the worst case in its box: {}",
            governing_text(&det.worst_governing, d)
        );
    }
    let parts: Vec<String> = det
        .sensitivity
        .iter()
        .map(|s| {
            format!(
                "{} x {}: {}",
                if s.axis == 0 { &ax.name } else { &ay.name },
                fmt_value(s.factor),
                match &s.cell {
                    Ok(c) => cell_text(*c, d),
                    Err(e) => format!("not a vehicle ({e})"),
                }
            )
        })
        .collect();
    let _ = writeln!(
        o,
        "  sensitivity ({} with each axis moved by its tolerance): {}",
        what(d),
        parts.join(", ")
    );
}

/// The lines `huntmap design` prints.
pub fn summary(d: &GeneralDesign) -> String {
    use std::fmt::Write;
    let (ax, ay) = (&d.map.axes[0], &d.map.axes[1]);
    let u = d.map.units.speed_unit();
    let crit = d
        .cells
        .iter()
        .filter(|c| matches!(c, Cell::Critical(..)))
        .count();
    let stable = d.cells.iter().filter(|c| **c == Cell::Stable).count();
    let at_start = d.cells.len() - crit - stable;
    let mut o = String::new();
    let counts = if d.criterion.margin() {
        format!("{crit} cells with a margin speed, {stable} where every mode keeps the margin over the range, {at_start} below it at the lowest speed")
    } else {
        format!("{crit} cells with a critical speed, {stable} stable over the range, {at_start} unstable at the lowest speed")
    };
    let _ = writeln!(
        o,
        "design chart of vehicle {} (members and elements, CPU f64): {} x {} cells of {} x {}, {}{} over speed {}-{} {u} ({} samples, refined by bisection to f64) in {:.1} s; {counts}",
        d.map.vehicle.name,
        d.nx,
        d.ny,
        ax.name,
        ay.name,
        what(d),
        if d.criterion.margin() {
            " (of every physical mode, damping ratio -Re s/|s|; free rigid-body modes at s = 0 left out)"
        } else {
            ""
        },
        fmt_value(d.speed.start),
        fmt_value(d.speed.end),
        d.speed.count,
        d.seconds
    );
    let xy = |x: f64, y: f64| {
        format!(
            "{} = {} {}, {} = {} {}",
            ax.name,
            fmt_value(x),
            axis_unit(&d.map, ax),
            ay.name,
            fmt_value(y),
            axis_unit(&d.map, ay)
        )
    };
    let n = &d.nominal;
    let _ = writeln!(
        o,
        "nominal optimum: {}: {} {}",
        xy(n.x, n.y),
        what(d),
        cell_text(n.cell, d)
    );
    let tol = format!(
        "+-{} % x +-{} %",
        fmt_value(100.0 * d.tolerance.0),
        fmt_value(100.0 * d.tolerance.1)
    );
    if n.worst != n.cell || n.worst_at != (n.x, n.y) {
        let _ = writeln!(
            o,
            "  worst inside its tolerance box ({tol}): {} at {}",
            cell_text(n.worst, d),
            xy(n.worst_at.0, n.worst_at.1)
        );
    }
    detail_text(&mut o, d, n, &d.nominal_detail);
    match &d.robust {
        Some(r) => {
            let _ = writeln!(
                o,
                "robust optimum (tolerance {tol}: of the {} cells of the best boxes of chart cells {}, the highest worst case over its box's cells, corners and edge midpoints): {}: {} {}; worst inside its box {} at {}",
                super::CANDIDATES,
                if d.nominal_box_in_chart {
                    "and the nominal optimum"
                } else {
                    "(not the nominal optimum: its box leaves the chart)"
                },
                xy(r.x, r.y),
                what(d),
                cell_text(r.cell, d),
                cell_text(r.worst, d),
                xy(r.worst_at.0, r.worst_at.1)
            );
            if let Some(det) = &d.robust_detail {
                detail_text(&mut o, d, r, det);
            }
            if !d.nominal_box_in_chart && n.worst.score() > r.worst.score() {
                let _ = writeln!(
                    o,
                    "  note: the nominal optimum's worst case, {}, is higher, but its box leaves the chart, where only the box's corners and edge midpoints were computed, not its cells: extend the axes past the nominal optimum by the tolerance to compare the two over whole boxes",
                    cell_text(n.worst, d)
                );
            }
        }
        None => {
            let _ = writeln!(
                o,
                "robust optimum: none (no cell's tolerance box {tol} fits inside the chart; widen the axes or lower --tolerance)"
            );
        }
    }
    o
}

/// CSV of every cell: `<x>_<unit>,<y>_<unit>,critical_speed_<unit>,frequency_hz,status`
/// (`margin_speed_<unit>` with a damping margin).
pub fn to_csv(d: &GeneralDesign) -> String {
    let (ax, ay) = (&d.map.axes[0], &d.map.axes[1]);
    let u = d.map.units.speed_unit();
    let mut o = format!(
        "{},{},{},frequency_hz,status\n",
        column(&ax.name, axis_unit(&d.map, ax)),
        column(&ay.name, axis_unit(&d.map, ay)),
        column(speed_key(d), u)
    );
    for (i, c) in d.cells.iter().enumerate() {
        let (x, y) = (ax.value(i % d.nx), ay.value(i / d.nx));
        match c {
            Cell::Critical(s, f) => o.push_str(&format!("{x},{y},{s},{f},{}\n", status(*c, d))),
            _ => o.push_str(&format!("{x},{y},,,{}\n", status(*c, d))),
        }
    }
    o
}

fn cell_json(c: Cell, d: &GeneralDesign) -> Value {
    let mut v = match c {
        Cell::Critical(_, f) => json!({"frequency_hz": f, "status": status(c, d)}),
        _ => json!({"frequency_hz": null, "status": status(c, d)}),
    };
    v[speed_key(d)] = json!(c.speed());
    v
}

fn source_name(s: Source) -> &'static str {
    match s {
        Source::Real => "real state matrix",
        Source::Hysteretic => "complex state matrix, Im s > 0",
        Source::Static => "zero-frequency (real) state matrix",
    }
}

/// The limiting mode: its name, eigenvalue and mode shape (as `huntmap report --json`).
fn governing_json(g: &Option<Governing>, d: &GeneralDesign) -> Value {
    let Some(g) = g else {
        return Value::Null;
    };
    json!({
        "described": g.described(),
        "member": g.member,
        "kind": g.kind,
        "coordinate": g.coordinate,
        "at_speed": g.speed,
        "speed_unit": d.map.units.speed_unit(),
        "frequency_hz": g.frequency_hz,
        "damping_ratio": g.damping_ratio,
        "eigenvalue": {"re_per_s": g.s.re, "im_rad_per_s": g.s.im},
        "eigenvalue_source": source_name(g.source),
        "eigenvector_residual": g.residual,
        "mode_shape": crate::general::report::mode_shape_json(&g.mode_shape),
    })
}

fn optimum_json(d: &GeneralDesign, o: &Optimum, det: Option<&Detail>) -> Value {
    let (ax, ay) = (&d.map.axes[0], &d.map.axes[1]);
    let mut v = cell_json(o.cell, d);
    v["x"] = json!(o.x);
    v["y"] = json!(o.y);
    v["worst_in_box"] = cell_json(o.worst, d);
    v["worst_in_box"]["x"] = json!(o.worst_at.0);
    v["worst_in_box"]["y"] = json!(o.worst_at.1);
    if let Some(det) = det {
        v["governing"] = governing_json(&det.governing, d);
        v["worst_in_box"]["governing"] = governing_json(&det.worst_governing, d);
        v["sensitivity"] = json!(det
            .sensitivity
            .iter()
            .map(|s| {
                let mut e = match &s.cell {
                    Ok(c) => cell_json(*c, d),
                    Err(why) => {
                        let mut e = json!({"frequency_hz": null, "status": format!("not a vehicle: {why}")});
                        e[speed_key(d)] = Value::Null;
                        e
                    }
                };
                e["axis"] = json!(if s.axis == 0 { &ax.name } else { &ay.name });
                e["factor"] = json!(s.factor);
                e["x"] = json!(s.x);
                e["y"] = json!(s.y);
                e["governing"] = governing_json(&s.governing, d);
                e
            })
            .collect::<Vec<_>>());
    }
    v
}

/// The JSON sidecar: request, columns with units, optima.
pub fn sidecar(d: &GeneralDesign, source: &str) -> Value {
    let (ax, ay) = (&d.map.axes[0], &d.map.axes[1]);
    let u = d.map.units.speed_unit();
    let mut head = crate::general::boundary::axes_json(&d.map);
    // speed is the reduced axis, not a fixed value
    if let Some(f) = head["fixed"].as_object_mut() {
        f.remove("speed");
    }
    head["vehicle"] = json!({"name": d.map.vehicle.name, "source": source});
    head["model"] = json!("members and elements (docs/GENERAL_MODEL.md), CPU f64");
    head["quantity"] = if d.criterion.margin() {
        json!(format!("{} [{u}]: the lowest speed of the --speed axis at which a physical mode's damping ratio -Re s/|s| is below {} % (free rigid-body modes at s = 0 left out), refined by bisection to f64; NaN in the field where none is in range", what(d), pct(d)))
    } else {
        json!(format!("lowest critical speed [{u}]: the lowest speed of the --speed axis at which a physical mode is unstable, refined by bisection to f64; NaN in the field where none is in range"))
    };
    head["criterion"] = if d.criterion.margin() {
        json!({"kind": "damping margin: a mode's damping ratio -Re s/|s| falls below min_damping_ratio", "min_damping_ratio": d.criterion.min_damping})
    } else {
        json!({"kind": "critical speed: the largest growth rate reaches 0", "min_damping_ratio": 0.0})
    };
    // the speed axis the field was reduced along, without role and numpy axis
    // (as the 3 x 3 model's design sidecar)
    head["reduced_along"] = crate::general::boundary::axis_schema(&d.speed, u, None);
    head["shape"] = json!([d.ny, d.nx]);
    head["columns"] = if d.criterion.margin() {
        json!({
            "x": titled(&ax.name, axis_unit(&d.map, ax)),
            "y": titled(&ay.name, axis_unit(&d.map, ay)),
            "margin_speed": format!("{} [{u}]", what(d)),
            "frequency_hz": "frequency of the least damped mode there [Hz]",
            "status": "margin, margin held over the speed range, or below the margin at the lowest speed",
        })
    } else {
        json!({
            "x": titled(&ax.name, axis_unit(&d.map, ax)),
            "y": titled(&ay.name, axis_unit(&d.map, ay)),
            "critical_speed": format!("lowest critical speed [{u}]"),
            "frequency_hz": "frequency of the mode that goes unstable there [Hz]",
            "status": "critical, stable over the speed range, or unstable at the lowest speed",
        })
    };
    head["tolerance_fraction"] = json!([d.tolerance.0, d.tolerance.1]);
    head["nominal_optimum"] = optimum_json(d, &d.nominal, Some(&d.nominal_detail));
    head["robust_optimum"] = d.robust.as_ref().map_or(Value::Null, |r| {
        optimum_json(d, r, d.robust_detail.as_ref())
    });
    head["nominal_box_in_chart"] = json!(d.nominal_box_in_chart);
    head["governing_rule"] = json!("the limiting mode at the design's lowest speed (the upper end of its refined bracket): the largest growth rate (with a margin: the least damped mode), named by the member and coordinate holding the largest share of its kinetic energy (mass times |lateral amplitude|^2 or yaw inertia times |yaw amplitude|^2 of the eigenvector); its mode shape normalised as huntmap report normalises mode shapes");
    head
}
