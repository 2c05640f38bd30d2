//! The field, its JSON sidecar and the CSV written together: all or none.

use super::chart::{chart, to_csv, user_speed, user_xy, what, Analysis};
use super::optimum::{Margin, Optimum, Sensitivity, WorstCase};
use super::{Design, DesignRequest};
use crate::error::Result;

/// The design values as JSON: {axis name: {value, unit}}.
fn design_json(req: &DesignRequest, x: f64, y: f64) -> serde_json::Map<String, serde_json::Value> {
    let (ux, uy) = user_xy(req, x, y);
    let mut m = serde_json::Map::new();
    for (a, val) in [(&req.stiffness, ux), (&req.damping, uy)] {
        m.insert(
            a.quantity.name().to_string(),
            serde_json::json!({"value": val, "unit": a.quantity.unit(req.units)}),
        );
    }
    m
}

fn sp_json(req: &DesignRequest, s: Option<f64>) -> serde_json::Value {
    s.map_or(serde_json::Value::Null, |s| {
        serde_json::json!(user_speed(req, s))
    })
}

fn optimum_json(
    req: &DesignRequest,
    o: &Optimum,
    w: &WorstCase,
    s: &Sensitivity,
    m: &Option<Margin>,
) -> serde_json::Value {
    let mut j = design_json(req, o.eps2, o.g);
    j.insert("lowest_speed".into(), sp_json(req, o.speed_ft_s));
    j.insert(
        "governing".into(),
        serde_json::json!(o.governing.described()),
    );
    let mut wj = design_json(req, w.eps2, w.g);
    wj.insert("lowest_speed".into(), sp_json(req, w.speed_ft_s));
    wj.insert(
        "governing".into(),
        serde_json::json!(w.governing.described()),
    );
    j.insert("worst_case_in_box".into(), serde_json::Value::Object(wj));
    let (sx, sy) = (req.stiffness.quantity.name(), req.damping.quantity.name());
    let sens: Vec<serde_json::Value> = (0..4)
        .map(|i| {
            let (axis, f) = if i < 2 {
                (sx, s.factors[i].0)
            } else {
                (sy, s.factors[i].1)
            };
            serde_json::json!({"axis": axis, "factor": f, "lowest_speed": sp_json(req, s.speed_ft_s[i]), "governing": s.governing[i].described()})
        })
        .collect();
    j.insert("sensitivity".into(), serde_json::json!(sens));
    j.insert(
        "closest_window_below".into(),
        match m {
            Some(m) => serde_json::json!({"value": m.value, "speed": user_speed(req, m.speed_ft_s), "governing": m.governing.described()}),
            None => serde_json::Value::Null,
        },
    );
    serde_json::Value::Object(j)
}

/// The sidecar of the field.
pub fn sidecar(req: &DesignRequest, d: &Design, a: &Analysis) -> serde_json::Value {
    let mut axes = d.grid.axes_json();
    // the field is 2-D: x is numpy axis 1, y numpy axis 0; speed was reduced along
    let reduced = axes.as_array_mut().and_then(|v| v.pop());
    if let Some(v) = axes.as_array_mut() {
        for (i, a) in v.iter_mut().enumerate() {
            a["numpy_axis"] = serde_json::json!(1 - i);
        }
    }
    let mut reduced = reduced.unwrap_or(serde_json::Value::Null);
    if let Some(o) = reduced.as_object_mut() {
        o.remove("numpy_axis");
        o.remove("role");
    }
    serde_json::json!({
        "field": format!("{} over the speed axis, in {}; -1 where the criterion holds over the whole speed range", what(req), req.speed_unit()),
        "dtype": "float32",
        "order": "C",
        "shape": [d.ny, d.nx],
        "axes": axes,
        "reduced_along": reduced,
        "speed_unit": req.speed_unit(),
        "fixed": d.grid.fixed_json(),
        "groups": req.groups.iter().map(|g| g.name()).collect::<Vec<_>>(),
        "units": req.units.name(),
        "vehicle": req.vehicle.name,
        "criterion": if req.min_damping == 0.0 {
            serde_json::json!({"kind": "critical speed: the largest growth rate reaches 0", "min_damping_ratio": 0.0})
        } else {
            serde_json::json!({"kind": "damping margin: a mode's damping ratio -Re s/|s| falls below min_damping_ratio", "min_damping_ratio": req.min_damping})
        },
        "tolerance": {
            req.stiffness.quantity.name(): req.tolerance[0],
            req.damping.quantity.name(): req.tolerance[1],
        },
        "refinement": if req.min_damping == 0.0 {
            "each cell refined along speed in f64 (Brent, then Newton on D) to 1e-12 relative; cells whose bracket held no crossing keep the grid speed"
        } else {
            "each cell scanned along the speed axis in f64 (every mode's damping ratio), its first failure bisected to 1e-13 relative"
        },
        "unrefined_cells": d.unrefined,
        "nominal_optimum": optimum_json(req, &a.nominal, &a.nominal_worst, &a.nominal_sensitivity, &a.nominal_margin),
        "robust_optimum": optimum_json(req, &a.robust, &a.robust_worst, &a.robust_sensitivity, &a.robust_margin),
    })
}

/// Writes the requested outputs of a design run; each file is complete or absent.
pub fn write_outputs(
    req: &DesignRequest,
    d: &Design,
    a: &Analysis,
    png: Option<&std::path::Path>,
    svg: Option<&std::path::Path>,
    field: Option<&std::path::Path>,
    csv: Option<&std::path::Path>,
) -> Result<()> {
    use crate::output::{
        bytes_file, check_output_path, commit_all, json_file, sidecar_path, NpyWriter,
    };
    for (p, flag) in [
        (png, "--png"),
        (svg, "--svg"),
        (field, "--field"),
        (csv, "--csv"),
    ] {
        if let Some(p) = p {
            check_output_path(p, flag)?;
        }
    }
    // every output under its temporary first, then all renamed: all or none
    let mut files = Vec::new();
    if let Some(f) = field {
        let values: Vec<f32> = d
            .cells
            .iter()
            .map(|c| c.speed_ft_s.map_or(-1.0, |s| user_speed(req, s) as f32))
            .collect();
        let mut w = NpyWriter::create(f, &[d.ny, d.nx])?;
        w.write(&values)?;
        files.push(w.into_file()?);
        files.push(json_file(&sidecar_path(f), &sidecar(req, d, a))?);
    }
    if let Some(c) = csv {
        files.push(bytes_file(c, to_csv(req, d)?.as_bytes())?);
    }
    if png.is_some() || svg.is_some() {
        crate::output::check_interrupt()?;
        let fig = chart(req, d, a)?;
        if let Some(p) = png {
            files.push(bytes_file(p, &crate::render::render(&fig)?)?);
        }
        if let Some(p) = svg {
            files.push(bytes_file(p, crate::render::render_svg(&fig)?.as_bytes())?);
        }
    }
    commit_all(files)
}
