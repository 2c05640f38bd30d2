//! The boundary exports: CSV (one row per vertex) and JSON (the curves as
//! polylines with metadata, one struct per JSON object below).

use super::*;
use serde::Serialize;

fn fmt_num(x: f64) -> String {
    // shortest round-trip representation
    format!("{x}")
}

impl Boundaries<'_> {
    /// The CSV header: `curve`, one column per axis named with its unit
    /// (`eps2`, `speed_ft_s`, `k2_N_m`: [`crate::sweep::column_name`]), then
    /// `frequency_hz,group,mode,unstable_side,field`.
    pub fn csv_header(&self) -> String {
        let mut h = String::from("curve");
        for a in &self.grid.axes {
            h.push(',');
            h.push_str(&crate::sweep::column_name(a.quantity, self.grid.units));
        }
        h.push_str(",frequency_hz,group,mode,unstable_side,field\n");
        h
    }

    /// CSV: `curve,<x>,<y>[,<z>],frequency_hz,group,mode,unstable_side,field`
    /// ([`Self::csv_header`]), one row per vertex, curves in order.
    pub fn to_csv(&self) -> String {
        let mut o = Vec::new();
        self.write_csv(&mut o).expect("writing to memory");
        String::from_utf8(o).expect("CSV is UTF-8")
    }

    /// [`Self::to_csv`] streamed to `w`, row by row.
    pub fn write_csv(&self, w: &mut impl std::io::Write) -> std::io::Result<()> {
        w.write_all(self.csv_header().as_bytes())?;
        for (id, c) in self.curves.iter().enumerate() {
            for v in &c.vertices {
                let mut o = String::with_capacity(128);
                o.push_str(&id.to_string());
                o.push(',');
                o.push_str(&fmt_num(v.x));
                o.push(',');
                o.push_str(&fmt_num(v.y));
                if let Some((_, z, _)) = c.z {
                    o.push(',');
                    o.push_str(&fmt_num(z));
                }
                o.push_str(&format!(
                    ",{},{},{},{},{}\n",
                    fmt_num(v.frequency_hz),
                    c.group.name(),
                    v.mode.name(),
                    v.unstable_side,
                    c.field.name()
                ));
                w.write_all(o.as_bytes())?;
            }
        }
        Ok(())
    }

    /// `serde_json::to_string_pretty(&self.to_json(..))`, streamed to `w` one
    /// curve at a time, so memory holds one curve's JSON, never the file's.
    pub fn write_json(
        &self,
        vehicle_source: &str,
        w: &mut impl std::io::Write,
    ) -> std::io::Result<()> {
        let mut head = self.json_without_curves(vehicle_source);
        head["curves"] = serde_json::json!([]);
        let text = serde_json::to_string_pretty(&head).map_err(std::io::Error::other)?;
        let mark = "\"curves\": []";
        let at = text.find(mark).expect("the curves key is in the text");
        if self.curves.is_empty() {
            return w.write_all(text.as_bytes());
        }
        w.write_all(&text.as_bytes()[..at + mark.len() - 1])?;
        for (id, c) in self.curves.iter().enumerate() {
            w.write_all(if id == 0 { b"\n" } else { b",\n" })?;
            let one = serde_json::to_string_pretty(&self.curve_json(id, c))
                .map_err(std::io::Error::other)?;
            for (k, line) in one.lines().enumerate() {
                if k > 0 {
                    w.write_all(b"\n")?;
                }
                w.write_all(b"    ")?;
                w.write_all(line.as_bytes())?;
            }
        }
        w.write_all(b"\n  ]")?;
        w.write_all(&text.as_bytes()[at + mark.len()..])
    }

    fn curve_json(&self, id: usize, c: &Curve) -> serde_json::Value {
        serde_json::to_value(CurveJson::new(id, c)).expect("a curve is plain data")
    }

    /// JSON: the curves as polylines with metadata.
    pub fn to_json(&self, vehicle_source: &str) -> serde_json::Value {
        let curves: Vec<_> = self
            .curves
            .iter()
            .enumerate()
            .map(|(id, c)| self.curve_json(id, c))
            .collect();
        let mut v = self.json_without_curves(vehicle_source);
        v["curves"] = serde_json::Value::Array(curves);
        v
    }

    fn json_without_curves(&self, vehicle_source: &str) -> serde_json::Value {
        let g = self.grid;
        let column =
            |a: &crate::grid::Axis| format!("{} [{}]", a.quantity.name(), a.quantity.unit(g.units));
        let head = BoundaryJson {
            vehicle: VehicleJson {
                name: self.vehicle.name.clone(),
                source: vehicle_source.to_string(),
            },
            units: g.units.name(),
            axes: g.axes_json(),
            fixed: g.fixed_json(),
            groups: self.groups.iter().map(|g| g.name()).collect(),
            columns: ColumnsJson {
                x: column(&g.axes[0]),
                y: column(&g.axes[1]),
                frequency_hz: "critical frequency [Hz]",
                unstable_side: "direction along the vertex's grid edge in which the field is unstable",
                field: "whose growth rate changes sign: least_stable, body or wheelset",
            },
            refinement: RefinementJson {
                method: "Newton on Re D = Im D = 0 in (axis value, nu); bisection of the growth rate where Newton fails",
                relative_residual_tolerance: RESIDUAL_TOL,
            },
            stats: self.stats,
        };
        serde_json::to_value(head).expect("a boundary file is plain data")
    }
}

/// The boundary JSON file without its `curves` (added after, one [`CurveJson`]
/// each). Written through `serde_json::Value`: the keys come out sorted.
#[derive(Debug, Clone, Serialize)]
pub struct BoundaryJson {
    pub vehicle: VehicleJson,
    pub units: &'static str,
    pub axes: serde_json::Value,
    pub fixed: serde_json::Value,
    pub groups: Vec<&'static str>,
    pub columns: ColumnsJson,
    pub refinement: RefinementJson,
    pub stats: BoundaryStats,
}

#[derive(Debug, Clone, Serialize)]
pub struct VehicleJson {
    pub name: String,
    pub source: String,
}

/// What the vertex columns hold.
#[derive(Debug, Clone, Serialize)]
pub struct ColumnsJson {
    pub x: String,
    pub y: String,
    pub frequency_hz: &'static str,
    pub unstable_side: &'static str,
    pub field: &'static str,
}

#[derive(Debug, Clone, Serialize)]
pub struct RefinementJson {
    pub method: &'static str,
    pub relative_residual_tolerance: f64,
}

/// One curve: a polyline of refined vertices.
#[derive(Debug, Clone, Serialize)]
pub struct CurveJson {
    pub curve: usize,
    pub group: &'static str,
    pub field: &'static str,
    pub closed: bool,
    pub vertices: Vec<VertexJson>,
    /// The z slice of a three-axis grid.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub z: Option<SliceJson>,
}

#[derive(Debug, Clone, Serialize)]
pub struct SliceJson {
    pub index: usize,
    pub value: f64,
    pub value_nd: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct VertexJson {
    pub x: f64,
    pub y: f64,
    pub x_nd: f64,
    pub y_nd: f64,
    pub frequency_hz: f64,
    pub nu: f64,
    pub mode: &'static str,
    pub unstable_side: &'static str,
    /// "newton" or "bisection".
    pub refined_by: &'static str,
    pub residual: f64,
}

impl CurveJson {
    pub fn new(id: usize, c: &Curve) -> CurveJson {
        CurveJson {
            curve: id,
            group: c.group.name(),
            field: c.field.name(),
            closed: c.closed,
            vertices: c
                .vertices
                .iter()
                .map(|v| VertexJson {
                    x: v.x,
                    y: v.y,
                    x_nd: v.x_nd,
                    y_nd: v.y_nd,
                    frequency_hz: v.frequency_hz,
                    nu: v.nu,
                    mode: v.mode.name(),
                    unstable_side: v.unstable_side,
                    refined_by: if v.fallback { "bisection" } else { "newton" },
                    residual: v.residual,
                })
                .collect(),
            z: c.z.map(|(index, value, value_nd)| SliceJson {
                index,
                value,
                value_nd,
            }),
        }
    }
}
