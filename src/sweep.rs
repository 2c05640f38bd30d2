//! One-axis sweeps: the critical values along the single axis of a `huntmap map`
//! grid (`--x speed:1:60:400 --boundary one.csv`), where a two-axis grid would trace
//! curves. Each crossing is found and refined in f64 by [`crate::critical`] (sign
//! changes and maximised negative local maxima on the axis's own samples, Brent,
//! then Newton on Re D = Im D = 0), for each group and each growth rate the
//! two-axis boundaries trace: the least stable mode, the body and the wheelset
//! constituent.

use crate::critical::{critical_values, Sweep};
use crate::error::Result;
use crate::grid::{Grid, Quantity};
use crate::model::{Group, Units, Vehicle};
use crate::modes::{Label, ModeSel};

/// One critical value along the axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisCritical {
    pub group: Group,
    /// Whose growth rate changes sign.
    pub field: ModeSel,
    /// The axis value in the user's units (speed in ft/s or m/s, k2, c2, ...).
    pub value: f64,
    /// The model's non-dimensional value (speed as v = V/V0).
    pub value_nd: f64,
    pub frequency_hz: f64,
    /// Non-dimensional critical frequency.
    pub nu: f64,
    /// Label of the mode on the imaginary axis there.
    pub mode: Label,
    /// True where the mode becomes unstable as the axis value rises.
    pub onset: bool,
    /// |D(i nu)| relative to the size of its terms.
    pub residual: f64,
    /// Refined by Newton on D (else Brent on the growth rate alone).
    pub newton: bool,
}

/// The field names of the two-axis boundaries, so both outputs read alike.
pub fn field_name(sel: ModeSel) -> &'static str {
    match sel {
        ModeSel::LeastStable => "least_stable",
        ModeSel::Body => "body",
        ModeSel::Wheelset => "wheelset",
    }
}

/// "unstable above" or "stable above" the critical value.
pub fn onset_name(onset: bool) -> &'static str {
    if onset {
        "unstable above"
    } else {
        "stable above"
    }
}

/// A CSV column name carrying the unit: `speed_m_s`, `k2_lbf_ft`, `eps2`.
pub fn column_name(q: Quantity, units: Units) -> String {
    match q.unit(units) {
        "-" => q.name().to_string(),
        u => format!("{}_{}", q.name(), u.replace(['/', ' '], "_")),
    }
}

/// The column of the model's value: `eps2` for k2, `eta` for c2, `speed_nd`
/// (V/V0) for speed, `<name>_nd` otherwise.
pub fn nd_column_name(q: Quantity) -> String {
    match q {
        Quantity::K2 => "eps2".into(),
        Quantity::C2 => "eta".into(),
        _ => format!("{}_nd", q.name()),
    }
}

/// The critical values along the grid's one axis, per group (in the order given),
/// then per field (least stable, body, wheelset), ascending along the axis.
pub fn axis_criticals(
    vehicle: &Vehicle,
    grid: &Grid,
    groups: &[Group],
) -> Result<Vec<AxisCritical>> {
    let axis = &grid.axes[0];
    let q = axis.quantity;
    let param = q.param();
    let lo = q.to_model(axis.start, vehicle, grid.units)?;
    let hi = q.to_model(axis.end, vehicle, grid.units)?;
    let sweep = Sweep::new(param, lo, hi, axis.count, axis.log)?;
    let mut out = Vec::new();
    for &group in groups {
        let base = grid.base_params(vehicle, group)?;
        for sel in [ModeSel::LeastStable, ModeSel::Body, ModeSel::Wheelset] {
            for c in critical_values(&base, &sweep, sel)? {
                let mode = base
                    .with(param, c.value)
                    .modes()
                    .ok()
                    .and_then(|m| m.select(sel).map(|m| m.label))
                    .unwrap_or(Label::Other);
                out.push(AxisCritical {
                    group,
                    field: sel,
                    value: q.from_model(c.value, vehicle, grid.units),
                    value_nd: c.value,
                    frequency_hz: vehicle.hz(c.nu),
                    nu: c.nu,
                    mode,
                    onset: c.onset,
                    residual: c.residual,
                    newton: c.newton,
                });
            }
        }
    }
    Ok(out)
}

/// CSV, one row per critical value:
/// `group,field,<axis>_<unit>,<model value>,frequency_hz,nu,mode,onset,refined_by,residual`.
pub fn to_csv(grid: &Grid, crits: &[AxisCritical]) -> String {
    let q = grid.axes[0].quantity;
    let col = column_name(q, grid.units);
    let nd = nd_column_name(q);
    let mut o = format!("group,field,{col},{nd},frequency_hz,nu,mode,onset,refined_by,residual\n");
    for c in crits {
        o.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{:e}\n",
            c.group.name(),
            field_name(c.field),
            c.value,
            c.value_nd,
            c.frequency_hz,
            c.nu,
            c.mode.name(),
            onset_name(c.onset),
            if c.newton { "newton" } else { "brent" },
            c.residual
        ));
    }
    o
}

/// JSON: metadata (vehicle, axis with unit, fixed values, groups, columns with units,
/// refinement) and the critical values.
pub fn to_json(
    vehicle: &Vehicle,
    vehicle_source: &str,
    grid: &Grid,
    groups: &[Group],
    crits: &[AxisCritical],
) -> serde_json::Value {
    use serde_json::json;
    let q = grid.axes[0].quantity;
    let unit = q.unit(grid.units);
    let list: Vec<_> = crits
        .iter()
        .map(|c| {
            json!({"group": c.group.name(), "field": field_name(c.field), "value": c.value,
                   "value_nd": c.value_nd, "frequency_hz": c.frequency_hz, "nu": c.nu,
                   "mode": c.mode.name(), "onset": onset_name(c.onset),
                   "refined_by": if c.newton { "newton" } else { "brent" },
                   "residual": c.residual})
        })
        .collect();
    json!({
        "vehicle": {"name": vehicle.name, "source": vehicle_source},
        "units": grid.units.name(),
        "axes": grid.axes_json(),
        "fixed": grid.fixed_json(),
        "groups": groups.iter().map(|g| g.name()).collect::<Vec<_>>(),
        "columns": {
            "value": format!("critical {} [{unit}]", q.name()),
            "value_nd": format!("critical {} in the model's non-dimensional form [-]", q.name()),
            "frequency_hz": "critical frequency [Hz]",
            "nu": "non-dimensional critical frequency (time scaled by l/V0) [-]",
            "mode": "label of the root on the imaginary axis: body, wheelset or other",
            "onset": format!("unstable above or stable above: the side (in {}) on which the mode is unstable", q.name()),
            "field": "whose growth rate changes sign: least_stable, body or wheelset",
            "residual": "|D(i nu)| relative to the size of its terms [-]",
        },
        "refinement": {
            "method": "sign changes on the axis's samples and maximised negative local maxima, Brent on the growth rate, then Newton on Re D = Im D = 0 in (axis value, nu)",
            "relative_tolerance": crate::critical::VALUE_TOL,
        },
        "criticals": list,
    })
}

/// One line per critical value for the run's summary, e.g.
/// `lateral least_stable: speed 45.12 m/s, 5.44 Hz, wheelset, unstable above`.
pub fn summary_lines(grid: &Grid, crits: &[AxisCritical]) -> Vec<String> {
    let q = grid.axes[0].quantity;
    let unit = match q.unit(grid.units) {
        "-" => String::new(),
        u => format!(" {u}"),
    };
    crits
        .iter()
        .map(|c| {
            format!(
                "{} {}: {} {:.6}{unit}, {:.4} Hz, {}, {}",
                c.group.name(),
                field_name(c.field),
                q.name(),
                c.value,
                c.frequency_hz,
                c.mode.name(),
                onset_name(c.onset)
            )
        })
        .collect()
}
