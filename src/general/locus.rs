//! `huntmap locus` for a vehicle of members and elements: the physical eigenvalues
//! of the state matrix (as `huntmap report` finds them: free states left out, the
//! complex matrix where loss factors are given) at every speed of a range, each
//! named as `huntmap design` names a limiting mode (the member and coordinate
//! holding the largest share of its kinetic energy), followed from speed to speed
//! as branches with the 3 x 3 model's pairing, for the same three-panel picture.

use super::analysis::{spectrum_with_matrices, Mode, Source};
use super::design::criterion::{damping_ratio, named};
use super::file::GeneralVehicle;
use super::C64;
use crate::error::{Error, Result};
use crate::grid::{Axis, Quantity};
use crate::locus::MAX_SPEEDS;
use crate::locus_figure::{LocusPlot, PlotRoot};
use crate::model::Units;
use crate::modes::Label;
use serde_json::{json, Value};

/// One physical mode at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralLocusMode {
    /// One number follows one root from speed to speed (paired greedily, closest
    /// pairs first, as the 3 x 3 locus pairs them).
    pub branch: usize,
    /// The eigenvalue, 1/s.
    pub s: C64,
    pub frequency_hz: f64,
    /// Re s, 1/s; positive = unstable.
    pub growth_per_s: f64,
    /// 100 (-Re s/|s|).
    pub damping_ratio_pct: f64,
    /// "wheelset" or "body" for an oscillation (the kind of the member holding
    /// the largest share of its kinetic energy), "other" for a real root.
    pub label: Label,
    /// The member and coordinate holding the largest share of its kinetic energy.
    pub member: String,
    pub coordinate: &'static str,
    pub source: Source,
}

/// Every physical mode at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralLocusRow {
    /// In the run's units (ft/s or m/s).
    pub speed: f64,
    pub speed_m_s: f64,
    pub modes: Vec<GeneralLocusMode>,
}

/// The eigenvalues of a vehicle of members over a speed range.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralLocus {
    pub vehicle: String,
    /// The run's units (of the speeds).
    pub units: Units,
    pub speed: Axis,
    /// Ascending speed.
    pub rows: Vec<GeneralLocusRow>,
    /// States the spectrum left out as free (eigenvalue 0 exactly), at the first speed.
    pub free_states: usize,
}

/// Damping ratio (%) below which an oscillation sets the growth axis of the
/// root-locus panel.
pub const FOCUS_PCT: f64 = 20.0;

/// |Im s| / |s| at or below which a root is a subsidence, labelled `other`: it
/// decays by e^(-10^6) in a cycle (a near-double real root that the
/// eigenvalue solver returned as a complex pair).
pub const REAL_TOL: f64 = 1e-6;

/// The modes of `v` at every speed of `speed` (in the units `units`).
pub fn general_locus(v: &GeneralVehicle, speed: &Axis, units: Units) -> Result<GeneralLocus> {
    if speed.count > MAX_SPEEDS {
        return Err(Error::Request(format!(
            "--speed: COUNT must be <= {MAX_SPEEDS}, got {}",
            speed.count
        )));
    }
    let unit = Quantity::Speed.unit(units);
    // the range's START and END as given, before any eigenvalue is computed
    if speed.start > 0.0 && speed.start < super::map::MIN_SPEED {
        return Err(Error::Request(format!(
            "--speed: START {}: {}",
            crate::error::num(speed.start),
            super::map::speed_too_low()
        )));
    }
    if speed.end > super::map::MAX_SPEED {
        return Err(Error::Request(format!(
            "--speed: END {}: {}",
            crate::error::num(speed.end),
            super::map::speed_too_high()
        )));
    }
    // the lowest speed has the largest creep damping: every rate bounded there
    let lowest = speed.start.min(speed.end);
    if lowest > 0.0 && lowest.is_finite() {
        super::file::check_rates(
            v,
            lowest * units.length() / v.units.length(),
            &format!("vehicle {}", v.name),
        )?;
    }
    let mut rows = Vec::new();
    let mut ends: Vec<(usize, C64)> = Vec::new();
    let mut next_branch = 0;
    let mut free_states = 0;
    for x in speed.values() {
        if !(x > 0.0 && x.is_finite()) {
            return Err(Error::Request(format!(
                "--speed: every speed must be > 0 {unit} (creep damping is singular at rest), got {x}"
            )));
        }
        let speed_m_s = x * units.length();
        let file_speed = speed_m_s / v.units.length();
        let (modes, real, complex) = spectrum_with_matrices(v, file_speed)?;
        if rows.is_empty() {
            free_states = real.a.nrows() - super::analysis::kept_states(&real.a).len();
        }
        let real = real.complexified();
        let branches = crate::locus::pair(
            &ends,
            &modes.iter().map(|m| m.s).collect::<Vec<_>>(),
            &mut next_branch,
        );
        let mut out = Vec::with_capacity(modes.len());
        for (&Mode { s, source }, &branch) in modes.iter().zip(&branches) {
            let sm = match (source, &complex) {
                (Source::Hysteretic, Some(c)) => c,
                _ => &real,
            };
            let n = named(v, sm, s)?;
            out.push(GeneralLocusMode {
                branch,
                s,
                frequency_hz: s.im.abs() / (2.0 * std::f64::consts::PI),
                growth_per_s: s.re,
                damping_ratio_pct: 100.0 * damping_ratio(s),
                label: if s.im.abs() <= REAL_TOL * s.norm() {
                    Label::Other
                } else if n.kind == "wheelset" {
                    Label::Wheelset
                } else {
                    Label::Body
                },
                member: n.member,
                coordinate: n.coordinate,
                source,
            });
        }
        ends = out.iter().map(|m| (m.branch, m.s)).collect();
        out.sort_by_key(|m| m.branch);
        rows.push(GeneralLocusRow {
            speed: x,
            speed_m_s,
            modes: out,
        });
    }
    Ok(GeneralLocus {
        vehicle: v.name.clone(),
        units,
        speed: *speed,
        rows,
        free_states,
    })
}

fn source_name(s: Source) -> &'static str {
    match s {
        Source::Real => "real",
        Source::Hysteretic => "hysteretic",
        Source::Static => "static",
    }
}

impl GeneralLocus {
    /// CSV, one row per mode and speed: `<speed>_<unit>,branch,mode,member,
    /// coordinate,frequency_hz,growth_rate_per_s,damping_ratio_pct,source`.
    pub fn to_csv(&self) -> String {
        let mut o = format!(
            "{},branch,mode,member,coordinate,frequency_hz,growth_rate_per_s,damping_ratio_pct,source\n",
            crate::sweep::column_name(Quantity::Speed, self.units)
        );
        for r in &self.rows {
            for m in &r.modes {
                o.push_str(&format!(
                    "{},{},{},{},{},{},{},{},{}\n",
                    r.speed,
                    m.branch,
                    m.label.name(),
                    m.member,
                    m.coordinate,
                    m.frequency_hz,
                    m.growth_per_s,
                    m.damping_ratio_pct,
                    source_name(m.source)
                ));
            }
        }
        o
    }

    /// JSON: metadata (vehicle, units, speed range, columns with units) and the
    /// records of the CSV.
    pub fn to_json(&self, vehicle_source: &str) -> Value {
        let unit = Quantity::Speed.unit(self.units);
        let records: Vec<_> = self
            .rows
            .iter()
            .flat_map(|r| {
                r.modes.iter().map(move |m| {
                    json!({"speed": r.speed, "branch": m.branch, "mode": m.label.name(),
                           "member": m.member, "coordinate": m.coordinate,
                           "frequency_hz": m.frequency_hz, "growth_rate_per_s": m.growth_per_s,
                           "damping_ratio_pct": m.damping_ratio_pct,
                           "source": source_name(m.source)})
                })
            })
            .collect();
        json!({
            "vehicle": {"name": self.vehicle, "source": vehicle_source},
            "model": "members and elements (docs/GENERAL_MODEL.md), CPU f64",
            "units": self.units.name(),
            "speed": {"unit": unit, "start": self.speed.start, "end": self.speed.end,
                      "count": self.speed.count,
                      "spacing": if self.speed.log { "log" } else { "linear" }},
            "free_states_left_out": self.free_states,
            "columns": {
                "speed": format!("speed V [{unit}]"),
                "branch": "branch number: one root followed from speed to speed",
                "mode": "wheelset or body: the kind of the member holding the largest share of the mode's kinetic energy (mass |lateral amplitude|^2 or yaw inertia |yaw amplitude|^2 of its eigenvector; a bogie frame is a body); other: a real root",
                "member": "the member holding the largest share of the mode's kinetic energy",
                "coordinate": "lateral or yaw: the coordinate of that share",
                "frequency_hz": "Im s/(2 pi) [Hz]",
                "growth_rate_per_s": "Re s [1/s]; positive = unstable",
                "damping_ratio_pct": "-Re s/|s| [%]; negative = unstable",
                "source": "real (state matrix without loss factors), hysteretic (complex state matrix, Im s > 0) or static (a real root of the real state matrix of a vehicle with loss factors)",
            },
            "roots": "physical eigenvalues of the state matrix (balanced Schur, residual-checked; docs/GENERAL_MODEL.md): Im s >= 0, one of each conjugate pair; free states (eigenvalue 0 exactly) left out",
            "records": records,
        })
    }

    /// One line for the summary: counts and the oscillation of largest growth rate.
    pub fn summary(&self) -> String {
        let unit = Quantity::Speed.unit(self.units);
        let n: usize = self.rows.iter().map(|r| r.modes.len()).sum();
        // A marginal oscillation (within the row's zero tolerance of the
        // imaginary axis: an oscillator no damper or creep force reaches) is
        // neither stable nor unstable, its growth rate rounding of either sign;
        // it is left out, as the map's largest growth rate leaves it out
        // (analysis::growth_mode).
        let worst = self
            .rows
            .iter()
            .flat_map(|r| {
                let tol = super::analysis::zero_tol_of(r.modes.iter().map(|m| m.s));
                r.modes
                    .iter()
                    .filter(move |m| m.s.re.abs() > tol)
                    .map(move |m| (r, m))
            })
            .filter(|(_, m)| m.label != Label::Other)
            .max_by(|a, b| a.1.growth_per_s.total_cmp(&b.1.growth_per_s));
        let mut s = format!(
            "locus of {} (members and elements): {} speeds {}-{} {unit}, {} modes in all",
            self.vehicle,
            self.speed.count,
            crate::error::num(self.speed.start),
            crate::error::num(self.speed.end),
            n
        );
        if let Some((r, m)) = worst {
            s.push_str(&format!(
                "; least stable oscillation (largest growth rate): {} {}, {} at {} {unit}, {:.4} Hz, growth {:.4} 1/s, damping ratio {:.3} %",
                m.label.name(),
                m.member,
                m.coordinate,
                // 4 decimals, or the shortest form of a speed below 1e-4
                if r.speed.abs() >= 1e-4 {
                    format!("{:.4}", r.speed)
                } else {
                    crate::error::num(r.speed)
                },
                m.frequency_hz,
                m.growth_per_s,
                m.damping_ratio_pct
            ));
        }
        s
    }

    /// The picture's data: one group, solid lines.
    pub fn plot(&self) -> LocusPlot {
        let mut branches: std::collections::BTreeMap<(usize, usize), Vec<(f64, PlotRoot)>> =
            Default::default();
        for r in &self.rows {
            for m in &r.modes {
                branches.entry((0, m.branch)).or_default().push((
                    r.speed,
                    PlotRoot {
                        label: m.label,
                        frequency_hz: m.frequency_hz,
                        growth_per_s: m.growth_per_s,
                        damping_ratio_pct: m.damping_ratio_pct,
                    },
                ));
            }
        }
        LocusPlot {
            title: format!(
                "Eigenvalues against speed: vehicle {} (members and elements)",
                self.vehicle
            ),
            speed_unit: Quantity::Speed.unit(self.units),
            speed: (self.speed.start, self.speed.end, self.speed.log),
            growth_title: "growth rate Re s [1/s]".into(),
            dashed: vec![false],
            groups_legend: None,
            // a vehicle of members has many well-damped oscillations (a
            // wheelset's at 40-60 %); the locus of the lightly damped ones shows
            focus_pct: Some(FOCUS_PCT),
            branches,
        }
    }
}
