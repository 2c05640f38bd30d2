//! The field, its JSON sidecar and the CSV written together: all or none.

use super::chart::{chart, to_csv, user_speed, user_xy, what, Analysis};
use super::optimum::{Margin, Optimum, Sensitivity, WorstCase};
use super::{Design, DesignRequest};
use crate::error::Result;
use crate::grid::{AxisJson, ValueJson};
use serde::Serialize;
use std::collections::BTreeMap;

// The schema of the design field's JSON sidecar. The sidecar is written as a
// serde_json `Value`, whose objects (without `preserve_order`) write their keys
// sorted, as the sidecar always has: the fields below are declared in that order
// where the keys are fixed; a design point's two axis names sort in among them.

/// A design point: its two axis values by axis name, the lowest speed and what
/// governs it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignPointJson {
    /// {stiffness axis name: {unit, value}, damping axis name: {unit, value}}.
    #[serde(flatten)]
    pub values: BTreeMap<&'static str, ValueJson>,
    pub governing: String,
    /// In the run's speed unit; null where the criterion holds over the whole range.
    pub lowest_speed: Option<f64>,
}

/// One sensitivity step: an axis scaled by `factor`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SensitivityJson {
    pub axis: &'static str,
    pub factor: f64,
    pub governing: String,
    pub lowest_speed: Option<f64>,
}

/// The closest approach to failure below a design's lowest speed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindowJson {
    pub governing: String,
    pub speed: f64,
    pub value: f64,
}

/// A nominal or robust optimum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimumJson {
    #[serde(flatten)]
    pub point: DesignPointJson,
    pub closest_window_below: Option<WindowJson>,
    pub sensitivity: Vec<SensitivityJson>,
    pub worst_case_in_box: DesignPointJson,
}

/// The design criterion.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CriterionJson {
    pub kind: &'static str,
    pub min_damping_ratio: f64,
}

/// The sidecar of the design field (`--field FILE.npy` -> `FILE.json`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignSidecar {
    /// The stiffness (x, numpy axis 1) and damping (y, numpy axis 0) axes.
    pub axes: Vec<AxisJson>,
    pub criterion: CriterionJson,
    pub dtype: &'static str,
    pub field: String,
    pub fixed: BTreeMap<&'static str, ValueJson>,
    pub groups: Vec<&'static str>,
    pub nominal_optimum: OptimumJson,
    pub order: &'static str,
    /// The speed axis, without role and numpy axis.
    pub reduced_along: Option<AxisJson>,
    pub refinement: &'static str,
    /// None (null) where no tolerance box fits inside the chart's bounds.
    pub robust_optimum: Option<OptimumJson>,
    pub shape: [usize; 2],
    pub speed_unit: &'static str,
    /// {stiffness axis name: fraction, damping axis name: fraction}.
    pub tolerance: BTreeMap<&'static str, f64>,
    pub unrefined_cells: usize,
    pub units: &'static str,
    pub vehicle: String,
}

/// The design values: {axis name: {unit, value}}.
fn design_values(req: &DesignRequest, x: f64, y: f64) -> BTreeMap<&'static str, ValueJson> {
    let (ux, uy) = user_xy(req, x, y);
    [(&req.stiffness, ux), (&req.damping, uy)]
        .into_iter()
        .map(|(a, value)| {
            (
                a.quantity.name(),
                ValueJson {
                    unit: a.quantity.unit(req.units),
                    value,
                },
            )
        })
        .collect()
}

fn sp_json(req: &DesignRequest, s: Option<f64>) -> Option<f64> {
    s.map(|s| user_speed(req, s))
}

fn optimum_json(
    req: &DesignRequest,
    o: &Optimum,
    w: &WorstCase,
    s: &Sensitivity,
    m: &Option<Margin>,
) -> OptimumJson {
    let (sx, sy) = (req.stiffness.quantity.name(), req.damping.quantity.name());
    OptimumJson {
        point: DesignPointJson {
            values: design_values(req, o.eps2, o.g),
            governing: o.governing.described(),
            lowest_speed: sp_json(req, o.speed_ft_s),
        },
        closest_window_below: m.as_ref().map(|m| WindowJson {
            governing: m.governing.described(),
            speed: user_speed(req, m.speed_ft_s),
            value: m.value,
        }),
        sensitivity: (0..4)
            .map(|i| {
                let (axis, factor) = if i < 2 {
                    (sx, s.factors[i].0)
                } else {
                    (sy, s.factors[i].1)
                };
                SensitivityJson {
                    axis,
                    factor,
                    governing: s.governing[i].described(),
                    lowest_speed: sp_json(req, s.speed_ft_s[i]),
                }
            })
            .collect(),
        worst_case_in_box: DesignPointJson {
            values: design_values(req, w.eps2, w.g),
            governing: w.governing.described(),
            lowest_speed: sp_json(req, w.speed_ft_s),
        },
    }
}

/// The sidecar of the field, as its schema.
pub fn sidecar_schema(req: &DesignRequest, d: &Design, a: &Analysis) -> DesignSidecar {
    let mut axes = d.grid.axes_schema();
    // the field is 2-D: x is numpy axis 1, y numpy axis 0; speed was reduced along
    let reduced = axes.pop().map(|mut r| {
        r.numpy_axis = None;
        r.role = None;
        r
    });
    for (i, a) in axes.iter_mut().enumerate() {
        a.numpy_axis = Some(1 - i);
    }
    let refined = req.min_damping == 0.0;
    DesignSidecar {
        axes,
        criterion: if refined {
            CriterionJson {
                kind: "critical speed: the largest growth rate reaches 0",
                min_damping_ratio: 0.0,
            }
        } else {
            CriterionJson {
                kind: "damping margin: a mode's damping ratio -Re s/|s| falls below min_damping_ratio",
                min_damping_ratio: req.min_damping,
            }
        },
        dtype: "float32",
        field: format!(
            "{} over the speed axis, in {}; -1 where the criterion holds over the whole speed range; at or below the axis's first speed, {} {}, where the criterion fails there already (the onset searched down to a hundredth of it, or the first speed where none was found)",
            what(req),
            req.speed_unit(),
            req.speed.start,
            req.speed_unit()
        ),
        fixed: d.grid.fixed_schema(),
        groups: req.groups.iter().map(|g| g.name()).collect(),
        nominal_optimum: optimum_json(
            req,
            &a.nominal,
            &a.nominal_worst,
            &a.nominal_sensitivity,
            &a.nominal_margin,
        ),
        order: "C",
        reduced_along: reduced,
        refinement: if refined {
            "each cell refined along speed in f64 (Brent, then Newton on D) to 1e-12 relative; cells whose bracket held no crossing keep the grid speed"
        } else {
            "each cell scanned along the speed axis in f64 (every mode's damping ratio), its first failure bisected to 1e-13 relative"
        },
        robust_optimum: a
            .robust
            .as_ref()
            .map(|r| optimum_json(req, &r.optimum, &r.worst, &r.sensitivity, &r.margin)),
        shape: [d.ny, d.nx],
        speed_unit: req.speed_unit(),
        tolerance: [
            (req.stiffness.quantity.name(), req.tolerance[0]),
            (req.damping.quantity.name(), req.tolerance[1]),
        ]
        .into_iter()
        .collect(),
        unrefined_cells: d.unrefined,
        units: req.units.name(),
        vehicle: req.vehicle.name.clone(),
    }
}

/// The sidecar of the field.
pub fn sidecar(req: &DesignRequest, d: &Design, a: &Analysis) -> serde_json::Value {
    serde_json::to_value(sidecar_schema(req, d, a)).expect("the design sidecar schema is JSON")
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
