//! `huntmap map --boundary` for a vehicle of members and elements: the boundary
//! between stable and unstable points of a mapped grid, each crossing of a grid
//! edge refined in f64 by Brent's method on the largest growth rate along that
//! edge (in log space on a log axis), and, for a one-axis map, the critical
//! values along the axis (speeds, stiffnesses, ...) refined the same way.
//!
//! A vertex lies on the grid edge whose end points differ in the sign of the
//! largest growth rate (marching squares over each z slice, the 3 x 3 boundary's
//! tracer). Its growth rate is the one of the eigenvalue nearest the imaginary axis
//! there: `growth_1_s`, reported, is the residual of the refinement (the
//! marginal band's 16 eps max|s|, where the count of unstable modes changes, for
//! a simple crossing: `analysis::growth_mode`).

use super::analysis::{growth_mode, largest_growth};
use super::file::{Direction, ElementKind, GeneralVehicle};
use super::map::{set, GAxis, GeneralMap, Target};
use crate::boundary::{Edge, Tracer};
use crate::error::{Error, Result};
use crate::model::{Units, FT};
use rayon::prelude::*;
use serde_json::{json, Value};

/// Relative tolerance of a refined crossing (of the axis value; of its logarithm's
/// step on a log axis): Brent's method is run to the f64 resolution of the bracket,
/// so the refined value is within a few ulps of the sign change of the computed
/// largest growth rate (marginal modes left out: where the crossing mode's Re s
/// reaches 16 eps max|s|, about 1e-12 relative above Re s = 0).
pub const VALUE_TOL: f64 = 4.0 * f64::EPSILON;

/// The vehicle at the given values of the map's axes (x first) and the speed in
/// the vehicle file's length unit per second.
pub fn vehicle_at(m: &GeneralMap, values: &[f64]) -> Result<(GeneralVehicle, f64)> {
    let mut v = m.vehicle.clone();
    let mut speed = m
        .fixed
        .iter()
        .find(|f| f.1 == Target::Speed)
        .map(|f| f.2)
        .unwrap_or(f64::NAN);
    for (a, &x) in m.axes.iter().zip(values) {
        match a.target {
            Target::Speed => speed = x,
            ref t => set(&mut v, t, x, &a.name)?,
        }
    }
    Ok((v, speed_to_file_units(m, speed)))
}

/// A speed in the command's units as the file's length unit per second.
pub fn speed_to_file_units(m: &GeneralMap, s: f64) -> f64 {
    let m_s = match m.units {
        Units::Imperial => s * FT,
        Units::Si => s,
    };
    m_s / m.vehicle.units.length()
}

/// Largest growth rate (1/s) and the frequency (Hz) of the mode that has it, at
/// the given axis values.
pub fn growth_at(m: &GeneralMap, values: &[f64]) -> Result<(f64, f64)> {
    let modes = m.spectrum_at(values)?;
    let g = largest_growth(&modes);
    let f = growth_mode(&modes).map_or(0.0, |md| md.s.im.abs() / (2.0 * std::f64::consts::PI));
    Ok((g, f))
}

/// Brent's method on the largest growth rate between axis values `a` and `b` of
/// axis `k` (the other axes at `values`); `ga`, `gb` the growth rates there, of
/// opposite sign. Runs in ln(value) on a log axis.
pub fn refine(
    m: &GeneralMap,
    values: &[f64],
    k: usize,
    (a, ga): (f64, f64),
    (b, gb): (f64, f64),
) -> Result<f64> {
    let log = m.axes[k].log;
    let to = |x: f64| if log { x.ln() } else { x };
    let from = |u: f64| if log { u.exp() } else { u };
    let err = std::cell::RefCell::new(None);
    let f = |u: f64| {
        let mut p = values.to_vec();
        p[k] = from(u).clamp(a.min(b), a.max(b));
        match growth_at(m, &p) {
            Ok((g, _)) => g,
            Err(e) => {
                err.borrow_mut().get_or_insert(e);
                f64::NAN
            }
        }
    };
    let u = crate::critical::brent(f, to(a), to(b), ga, gb);
    if let Some(e) = err.into_inner() {
        return Err(e);
    }
    Ok(from(u).clamp(a.min(b), a.max(b)))
}

/// The unit of an axis's quantity, precise for the element's direction.
pub fn axis_unit(m: &GeneralMap, a: &GAxis) -> &'static str {
    target_unit(&m.vehicle, &a.target, m.units)
}

/// The unit of a quantity, precise for the element's direction (N/m or N m/rad).
pub fn target_unit(v: &GeneralVehicle, t: &Target, speed_units: Units) -> &'static str {
    let si = v.units == Units::Si;
    if let Target::Element(list, k) = t {
        let e = &v.elements[list[0]];
        let yaw = e.direction == Direction::Yaw
            && list
                .iter()
                .all(|&i| v.elements[i].direction == Direction::Yaw);
        let any_yaw = list
            .iter()
            .any(|&i| v.elements[i].direction == Direction::Yaw);
        if *k != "loss_factor" && yaw == any_yaw {
            return match (e.kind, yaw, si) {
                (ElementKind::Spring, false, true) => "N/m",
                (ElementKind::Spring, true, true) => "N m/rad",
                (ElementKind::Spring, false, false) => "lbf/ft",
                (ElementKind::Spring, true, false) => "lbf ft/rad",
                (ElementKind::Damper, false, true) => "N s/m",
                (ElementKind::Damper, true, true) => "N m s/rad",
                (ElementKind::Damper, false, false) => "lbf s/ft",
                (ElementKind::Damper, true, false) => "lbf ft s/rad",
            };
        }
    }
    super::map::unit(t, speed_units, v.units)
}

/// A CSV column carrying its unit: `speed_m_s`, `front.stiffness_N_m`, `front.conicity`.
pub fn column(name: &str, unit: &str) -> String {
    match unit {
        "-" => name.to_string(),
        u => format!("{name}_{}", u.replace(['/', ' '], "_")),
    }
}

/// "NAME [UNIT]".
pub fn titled(name: &str, unit: &str) -> String {
    format!("{name} [{unit}]")
}

/// A refined boundary point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GVertex {
    /// Axis values (x, y) in the command's units.
    pub x: f64,
    pub y: f64,
    /// Frequency of the mode with the largest growth rate there, Hz.
    pub frequency_hz: f64,
    /// Largest growth rate at the refined point (1/s): the refinement's residual.
    pub growth: f64,
    /// "+x", "-x", "+y" or "-y": the direction along the vertex's grid edge in which
    /// the largest growth rate is positive.
    pub unstable_side: &'static str,
}

/// One polyline of refined vertices.
#[derive(Debug, Clone, PartialEq)]
pub struct GCurve {
    /// z slice index and value of a three-axis map.
    pub z: Option<(usize, f64)>,
    pub closed: bool,
    pub vertices: Vec<GVertex>,
}

/// The boundaries of a two- or three-axis map.
#[derive(Debug, Clone, PartialEq)]
pub struct GBoundaries {
    pub curves: Vec<GCurve>,
    /// Vertices refined.
    pub vertices: usize,
    /// Sign changes of the float32 field that the f64 growth rate does not confirm
    /// (both ends on one side, within rounding of zero): dropped, splitting their curve.
    pub dropped: usize,
}

/// A critical value along a one-axis map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GCritical {
    /// Axis value in the command's units.
    pub value: f64,
    pub frequency_hz: f64,
    /// Unstable above the value (false: stable above).
    pub onset: bool,
    /// Largest growth rate at the refined value (1/s).
    pub growth: f64,
}

/// Traces and refines the boundaries of a mapped field (x fastest, z slowest).
pub fn boundaries(m: &GeneralMap, field: &[f32]) -> Result<GBoundaries> {
    if m.axes.len() < 2 {
        return Err(Error::Request(
            "boundaries need a two- or three-axis map (one axis gives critical values)".into(),
        ));
    }
    let (nx, ny) = (m.axes[0].count, m.axes[1].count);
    let nz = m.axes.get(2).map_or(1, |a| a.count);
    let xs: Vec<f64> = (0..nx).map(|i| m.axes[0].value(i)).collect();
    let ys: Vec<f64> = (0..ny).map(|i| m.axes[1].value(i)).collect();
    let mut out = GBoundaries {
        curves: Vec::new(),
        vertices: 0,
        dropped: 0,
    };
    for iz in 0..nz {
        crate::output::check_interrupt()?;
        let slice = &field[iz * nx * ny..(iz + 1) * nx * ny];
        let mut t = Tracer::new(nx);
        for iy in 0..ny {
            t.push_row(iy, &slice[iy * nx..(iy + 1) * nx]);
        }
        let (lines, _) = t.finish();
        let z = m.axes.get(2).map(|a| a.value(iz));
        let mut base = vec![0.0; m.axes.len()];
        if let Some(z) = z {
            base[2] = z;
        }
        // every crossed edge once, refined in parallel
        let mut edges: Vec<Edge> = lines.iter().flatten().copied().collect();
        edges.sort();
        edges.dedup();
        let refined: Vec<Option<GVertex>> = edges
            .par_iter()
            .map(|e| refine_edge(m, &base, &xs, &ys, *e))
            .collect::<Result<Vec<_>>>()?;
        let found: std::collections::HashMap<Edge, Option<GVertex>> =
            edges.iter().copied().zip(refined).collect();
        for line in &lines {
            let closed = line.len() > 1 && line.first() == line.last();
            let mut cur: Vec<GVertex> = Vec::new();
            let mut split = false;
            for e in line {
                match found[e] {
                    Some(v) => cur.push(v),
                    None => {
                        out.dropped += 1;
                        split = true;
                        if cur.len() > 1 {
                            out.curves.push(GCurve {
                                z: z.map(|z| (iz, z)),
                                closed: false,
                                vertices: std::mem::take(&mut cur),
                            });
                        }
                        cur.clear();
                    }
                }
            }
            if !cur.is_empty() {
                out.curves.push(GCurve {
                    z: z.map(|z| (iz, z)),
                    closed: closed && !split,
                    vertices: cur,
                });
            }
        }
        out.vertices += found.values().filter(|v| v.is_some()).count();
    }
    Ok(out)
}

fn refine_edge(
    m: &GeneralMap,
    base: &[f64],
    xs: &[f64],
    ys: &[f64],
    e: Edge,
) -> Result<Option<GVertex>> {
    let (ix, iy) = (e.ix as usize, e.iy as usize);
    let mut p = base.to_vec();
    p[0] = xs[ix];
    p[1] = ys[iy];
    let k = usize::from(e.vertical);
    let (a, b) = if e.vertical {
        (ys[iy], ys[iy + 1])
    } else {
        (xs[ix], xs[ix + 1])
    };
    p[k] = a;
    let (ga, _) = growth_at(m, &p)?;
    p[k] = b;
    let (gb, _) = growth_at(m, &p)?;
    if (ga > 0.0) == (gb > 0.0) {
        return Ok(None);
    }
    let r = refine(m, &p, k, (a, ga), (b, gb))?;
    p[k] = r;
    let (g, f) = growth_at(m, &p)?;
    Ok(Some(GVertex {
        x: p[0],
        y: p[1],
        frequency_hz: f,
        growth: g,
        unstable_side: match (e.vertical, gb > 0.0) {
            (false, true) => "+x",
            (false, false) => "-x",
            (true, true) => "+y",
            (true, false) => "-y",
        },
    }))
}

/// The critical values along a one-axis map's axis: every sign change of the
/// largest growth rate between neighbouring samples, refined by Brent's method.
/// Two crossings inside one sample interval cancel and are not seen.
pub fn criticals(m: &GeneralMap, field: &[f32]) -> Result<Vec<GCritical>> {
    if m.axes.len() != 1 {
        return Err(Error::Request("critical values need a one-axis map".into()));
    }
    let a = &m.axes[0];
    let found: Vec<Option<GCritical>> = (0..a.count - 1)
        .into_par_iter()
        .map(|i| -> Result<Option<GCritical>> {
            if (field[i] > 0.0) == (field[i + 1] > 0.0) {
                return Ok(None);
            }
            let (x0, x1) = (a.value(i), a.value(i + 1));
            let (g0, _) = growth_at(m, &[x0])?;
            let (g1, _) = growth_at(m, &[x1])?;
            if (g0 > 0.0) == (g1 > 0.0) {
                return Ok(None);
            }
            let x = refine(m, &[x0], 0, (x0, g0), (x1, g1))?;
            let (g, f) = growth_at(m, &[x])?;
            Ok(Some(GCritical {
                value: x,
                frequency_hz: f,
                onset: g1 > 0.0,
                growth: g,
            }))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(found.into_iter().flatten().collect())
}

fn num(x: f64) -> String {
    format!("{x}")
}

/// The JSON description of a map's axes and fixed values, with units.
pub fn axes_json(m: &GeneralMap) -> Value {
    axes_schema(m, |t| target_unit(&m.vehicle, t, m.units))
}

/// One axis in the 3 x 3 model's sidecar schema ([`crate::grid::AxisJson`]):
/// count, end, name, spacing, start, unit, and where `role` is given the
/// role ("x", "y", "z") and the numpy axis of the field along it.
pub fn axis_schema(a: &GAxis, unit: &str, role: Option<(&str, usize)>) -> Value {
    let mut o = json!({
        "count": a.count, "end": a.end, "name": a.name,
        "spacing": if a.log { "log" } else { "linear" }, "start": a.start, "unit": unit,
    });
    if let Some((role, numpy_axis)) = role {
        o["role"] = json!(role);
        o["numpy_axis"] = json!(numpy_axis);
    }
    o
}

/// `{"axes": [...], "fixed": {name: {unit, value}}}` of a map in the 3 x 3
/// model's sidecar schema ([`crate::grid::Grid::axes_schema`] and
/// `fixed_schema`): the field's numpy axes in the order (z, y, x); `unit`
/// names a target's unit.
pub fn axes_schema(m: &GeneralMap, unit: impl Fn(&Target) -> &'static str) -> Value {
    let n = m.axes.len();
    json!({
        "axes": m.axes.iter().zip(["x", "y", "z"]).enumerate()
            .map(|(i, (a, role))| axis_schema(a, unit(&a.target), Some((role, n - 1 - i))))
            .collect::<Vec<_>>(),
        "fixed": m.fixed.iter().map(|f| (f.0.clone(), json!({"unit": unit(&f.1), "value": f.2})))
            .collect::<serde_json::Map<_, _>>(),
    })
}

const METHOD: &str = "marching squares on the sign of the mapped largest growth rate; each crossed grid edge refined in f64 by Brent's method on the largest growth rate of the physical modes (every eigenvalue of the state matrix), in ln(value) on a log axis";

/// CSV of a two- or three-axis map's boundaries:
/// `curve,<x>_<unit>,<y>_<unit>[,<z>_<unit>],frequency_hz,growth_1_s,unstable_side`.
pub fn boundaries_csv(m: &GeneralMap, b: &GBoundaries) -> String {
    let mut o = String::from("curve");
    for a in &m.axes {
        o.push(',');
        o.push_str(&column(&a.name, axis_unit(m, a)));
    }
    o.push_str(",frequency_hz,growth_1_s,unstable_side\n");
    for (id, c) in b.curves.iter().enumerate() {
        for v in &c.vertices {
            o.push_str(&format!("{id},{},{}", num(v.x), num(v.y)));
            if let Some((_, z)) = c.z {
                o.push_str(&format!(",{}", num(z)));
            }
            o.push_str(&format!(
                ",{},{:e},{}\n",
                num(v.frequency_hz),
                v.growth,
                v.unstable_side
            ));
        }
    }
    o
}

/// JSON of a two- or three-axis map's boundaries, columns with units.
pub fn boundaries_json(m: &GeneralMap, b: &GBoundaries, source: &str) -> Value {
    let col = |i: usize| titled(&m.axes[i].name, axis_unit(m, &m.axes[i]));
    let mut columns = json!({
        "x": col(0),
        "y": col(1),
        "frequency_hz": "frequency of the mode with the largest growth rate at the vertex [Hz]",
        "growth_1_s": "largest growth rate Re s at the refined vertex (the refinement's residual) [1/s]",
        "unstable_side": "direction along the vertex's grid edge in which the largest growth rate is positive",
    });
    if m.axes.len() > 2 {
        columns["z"] = json!(col(2));
    }
    let mut head = axes_json(m);
    head["vehicle"] = json!({"name": m.vehicle.name, "source": source});
    head["model"] = json!("members and elements (docs/GENERAL_MODEL.md), CPU f64");
    head["columns"] = columns;
    head["refinement"] = json!({"method": METHOD, "relative_tolerance": VALUE_TOL});
    head["stats"] = json!({"vertices": b.vertices, "dropped": b.dropped});
    head["curves"] = b
        .curves
        .iter()
        .enumerate()
        .map(|(id, c)| {
            let mut o = json!({
                "curve": id,
                "closed": c.closed,
                "vertices": c.vertices.iter().map(|v| json!({
                    "x": v.x, "y": v.y, "frequency_hz": v.frequency_hz,
                    "growth_1_s": v.growth, "unstable_side": v.unstable_side,
                })).collect::<Vec<_>>(),
            });
            if let Some((iz, z)) = c.z {
                o["z"] = json!({"index": iz, "value": z});
            }
            o
        })
        .collect();
    head
}

/// "unstable above" or "stable above".
pub fn onset_name(onset: bool) -> &'static str {
    crate::sweep::onset_name(onset)
}

/// CSV of a one-axis map's critical values: `<axis>_<unit>,frequency_hz,onset,growth_1_s`.
pub fn criticals_csv(m: &GeneralMap, c: &[GCritical]) -> String {
    let a = &m.axes[0];
    let mut o = format!(
        "{},frequency_hz,onset,growth_1_s\n",
        column(&a.name, axis_unit(m, a))
    );
    for c in c {
        o.push_str(&format!(
            "{},{},{},{:e}\n",
            num(c.value),
            num(c.frequency_hz),
            onset_name(c.onset),
            c.growth
        ));
    }
    o
}

/// JSON of a one-axis map's critical values, columns with units.
pub fn criticals_json(m: &GeneralMap, c: &[GCritical], source: &str) -> Value {
    let a = &m.axes[0];
    let mut head = axes_json(m);
    head["vehicle"] = json!({"name": m.vehicle.name, "source": source});
    head["model"] = json!("members and elements (docs/GENERAL_MODEL.md), CPU f64");
    head["columns"] = json!({
        "value": format!("critical {}", titled(&a.name, axis_unit(m, a))),
        "frequency_hz": "frequency of the mode crossing the imaginary axis [Hz]",
        "onset": format!("unstable above or stable above: the side (in {}) on which the vehicle is unstable", a.name),
        "growth_1_s": "largest growth rate Re s at the refined value (the refinement's residual) [1/s]",
    });
    head["refinement"] = json!({
        "method": "sign changes of the largest growth rate between neighbouring samples, Brent's method on the largest growth rate in f64 (in ln(value) on a log axis); two crossings inside one sample interval cancel and are not seen",
        "relative_tolerance": VALUE_TOL,
    });
    head["criticals"] = c
        .iter()
        .map(|c| {
            json!({"value": c.value, "frequency_hz": c.frequency_hz,
                        "onset": onset_name(c.onset), "growth_1_s": c.growth})
        })
        .collect();
    head
}
