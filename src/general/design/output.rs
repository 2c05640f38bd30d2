//! The design's text summary, CSV of every cell and JSON sidecar.

use super::{speed_unit_name, Cell, GeneralDesign, Optimum};
use crate::general::boundary::{axis_unit, column, titled};
use crate::general::picture::fmt_value;
use serde_json::{json, Value};

fn cell_text(c: Cell, d: &GeneralDesign) -> String {
    let u = speed_unit_name(d.map.units);
    match c {
        Cell::Critical(s, f) => format!("{s:.3} {u} ({f:.3} Hz)"),
        Cell::Stable => format!(
            "none up to {} {u} (stable over the range)",
            fmt_value(d.speed.end)
        ),
        Cell::UnstableAtStart => format!(
            "at or below {} {u} (unstable at the lowest speed)",
            fmt_value(d.speed.start)
        ),
    }
}

/// The lines `huntmap design` prints.
pub fn summary(d: &GeneralDesign) -> String {
    use std::fmt::Write;
    let (ax, ay) = (&d.map.axes[0], &d.map.axes[1]);
    let u = speed_unit_name(d.map.units);
    let crit = d
        .cells
        .iter()
        .filter(|c| matches!(c, Cell::Critical(..)))
        .count();
    let stable = d.cells.iter().filter(|c| **c == Cell::Stable).count();
    let at_start = d.cells.len() - crit - stable;
    let mut o = String::new();
    let _ = writeln!(
        o,
        "design chart of vehicle {} (members and elements, CPU f64): {} x {} cells of {} x {}, lowest critical speed over speed {}-{} {u} ({} samples, refined by bisection to f64) in {:.1} s; {crit} cells with a critical speed, {stable} stable over the range, {at_start} unstable at the lowest speed",
        d.map.vehicle.name,
        d.nx,
        d.ny,
        ax.name,
        ay.name,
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
        "nominal optimum: {}: lowest critical speed {}",
        xy(n.x, n.y),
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
    match &d.robust {
        Some(r) => {
            let _ = writeln!(
                o,
                "robust optimum (tolerance {tol}: chosen on the chart's cells inside each box; the worst case also over the box's corners and edge midpoints): {}: lowest critical speed {}; worst inside its box {} at {}",
                xy(r.x, r.y),
                cell_text(r.cell, d),
                cell_text(r.worst, d),
                xy(r.worst_at.0, r.worst_at.1)
            );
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

/// CSV of every cell: `<x>_<unit>,<y>_<unit>,critical_speed_<unit>,frequency_hz,status`.
pub fn to_csv(d: &GeneralDesign) -> String {
    let (ax, ay) = (&d.map.axes[0], &d.map.axes[1]);
    let u = speed_unit_name(d.map.units);
    let mut o = format!(
        "{},{},{},frequency_hz,status\n",
        column(&ax.name, axis_unit(&d.map, ax)),
        column(&ay.name, axis_unit(&d.map, ay)),
        column("critical_speed", u)
    );
    for (i, c) in d.cells.iter().enumerate() {
        let (x, y) = (ax.value(i % d.nx), ay.value(i / d.nx));
        match c {
            Cell::Critical(s, f) => o.push_str(&format!("{x},{y},{s},{f},{}\n", c.status())),
            _ => o.push_str(&format!("{x},{y},,,{}\n", c.status())),
        }
    }
    o
}

fn cell_json(c: Cell) -> Value {
    match c {
        Cell::Critical(s, f) => {
            json!({"critical_speed": s, "frequency_hz": f, "status": c.status()})
        }
        _ => json!({"critical_speed": null, "frequency_hz": null, "status": c.status()}),
    }
}

fn optimum_json(d: &GeneralDesign, o: &Optimum) -> Value {
    let mut v = cell_json(o.cell);
    v["x"] = json!(o.x);
    v["y"] = json!(o.y);
    v["worst_in_box"] = cell_json(o.worst);
    v["worst_in_box"]["x"] = json!(o.worst_at.0);
    v["worst_in_box"]["y"] = json!(o.worst_at.1);
    let _ = d;
    v
}

/// The JSON sidecar: request, columns with units, optima.
pub fn sidecar(d: &GeneralDesign, source: &str) -> Value {
    let (ax, ay) = (&d.map.axes[0], &d.map.axes[1]);
    let u = speed_unit_name(d.map.units);
    let mut head = crate::general::boundary::axes_json(&d.map);
    // speed is the reduced axis, not a fixed value
    head["fixed"] = json!(head["fixed"]
        .as_array()
        .map(|a| a
            .iter()
            .filter(|f| f["name"] != "speed")
            .cloned()
            .collect::<Vec<_>>())
        .unwrap_or_default());
    head["vehicle"] = json!({"name": d.map.vehicle.name, "source": source});
    head["model"] = json!("members and elements (docs/GENERAL_MODEL.md), CPU f64");
    head["quantity"] = json!(format!("lowest critical speed [{u}]: the lowest speed of the --speed axis at which a physical mode is unstable, refined by bisection to f64; NaN in the field where none is in range"));
    head["speed"] = json!({"start": d.speed.start, "end": d.speed.end, "count": d.speed.count, "log": d.speed.log, "unit": u});
    head["shape"] = json!([d.ny, d.nx]);
    head["columns"] = json!({
        "x": titled(&ax.name, axis_unit(&d.map, ax)),
        "y": titled(&ay.name, axis_unit(&d.map, ay)),
        "critical_speed": format!("lowest critical speed [{u}]"),
        "frequency_hz": "frequency of the mode that goes unstable there [Hz]",
        "status": "critical, stable over the speed range, or unstable at the lowest speed",
    });
    head["tolerance_fraction"] = json!([d.tolerance.0, d.tolerance.1]);
    head["nominal_optimum"] = optimum_json(d, &d.nominal);
    head["robust_optimum"] = d
        .robust
        .as_ref()
        .map_or(Value::Null, |r| optimum_json(d, r));
    head
}
