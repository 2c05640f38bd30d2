//! Axis titles, units and the text naming a plane's fixed parameters.

use super::*;
use crate::model::PARAMS;

/// Axis title with unit (and the log scale named).
pub fn axis_title(q: Quantity, units: Units, log: bool) -> String {
    let name = q.title();
    let unit = match q.unit(units) {
        "-" => "[-]".to_string(),
        u => format!("[{u}]"),
    };
    format!("{name} {unit}{}", if log { ", log scale" } else { "" })
}

pub fn axis_spec(a: &Axis, units: Units) -> AxisSpec {
    AxisSpec {
        title: axis_title(a.quantity, units, a.log),
        lo: a.start,
        hi: a.end,
        log: a.log,
    }
}

pub(crate) fn short_name(p: Param) -> &'static str {
    p.spec().symbol
}

/// "g = 0.5, κ = 1, ε₂~ = 0.6539, ...": every model parameter that is not an axis.
pub fn fixed_text(vehicle: &Vehicle, grid: &Grid, group: Group) -> Result<String> {
    let base = grid.base_params(vehicle, group)?;
    let on_axis: Vec<Param> = grid.axes.iter().map(|a| a.quantity.param()).collect();
    let mut parts = Vec::new();
    for p in PARAMS.iter().filter(|s| s.in_fixed_text).map(|s| s.param) {
        if on_axis.contains(&p) {
            continue;
        }
        let v = base.get(p);
        parts.push(if p == Param::Speed {
            let fixed = grid
                .fixed
                .iter()
                .find(|(q, _)| *q == Quantity::Speed)
                .map(|f| f.1);
            format!(
                "V = {} {}",
                fmt_value(fixed.unwrap_or(v)),
                Quantity::Speed.unit(grid.units)
            )
        } else {
            format!("{} = {}", short_name(p), fmt_value(v))
        });
    }
    Ok(parts.join(", "))
}

pub(crate) fn fmt_value(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e-3 && x.abs() < 1e4 {
        let s = format!("{x:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{x:.3e}")
    }
}

pub(crate) fn groups_text(groups: &[Group]) -> String {
    match groups {
        [g] => format!("{} group", g.name()),
        _ => "lateral and yaw groups".into(),
    }
}
