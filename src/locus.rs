//! Eigenvalues against speed (`huntmap locus`): every physical mode of each group at
//! each speed of a range, in physical units: frequency (Hz), growth rate (1/s) and
//! damping ratio (%), with its body/wheelset label, followed from speed to speed
//! as branches for the root-locus picture (`crate::locus_figure`).
//!
//! The roots are the f64 reference roots of the characteristic polynomial
//! (`crate::modes`): the vehicle's own g, kappa and damper at every speed.

use crate::characteristic::C64;
use crate::error::{Error, Result};
use crate::grid::{Axis, Quantity};
use crate::model::{Group, Param, Units, Vehicle};
use crate::modes::Label;

/// One mode at one speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocusMode {
    /// Branch number within its group: the same number follows one root from speed
    /// to speed (paired greedily, closest pairs first: see `pair`).
    pub branch: usize,
    pub label: Label,
    /// The root, non-dimensional (time scaled by l/V0).
    pub s: C64,
    /// Im s V0/(2 pi l).
    pub frequency_hz: f64,
    /// Re s V0/l; positive = unstable.
    pub growth_per_s: f64,
    /// 100 (-Re s/|s|): 100 % for a real decaying root, negative when unstable.
    pub damping_ratio_pct: f64,
}

/// Every physical mode of one group at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct LocusRow {
    pub group: Group,
    /// Speed in the run's units (ft/s or m/s).
    pub speed: f64,
    /// V/V0.
    pub speed_nd: f64,
    pub modes: Vec<LocusMode>,
}

/// The eigenvalues of the chosen groups over a speed range.
#[derive(Debug, Clone, PartialEq)]
pub struct Locus {
    pub vehicle: String,
    pub units: Units,
    pub speed: Axis,
    pub groups: Vec<Group>,
    /// Group by group, ascending speed within each.
    pub rows: Vec<LocusRow>,
    /// The vehicle's g, kappa and viscous damping eta, for titles and metadata.
    pub g: f64,
    pub kappa: f64,
    pub eta: f64,
}

/// Parses `--speed START:END:COUNT[:log]` (speed in the run's units).
pub fn parse_speed(spec: &str) -> Result<Axis> {
    let a = crate::grid::parse_speed_axis(spec, "--speed")?;
    if a.quantity != Quantity::Speed {
        return Err(Error::Request(format!(
            "--speed {spec}: expected START:END:COUNT[:log], e.g. 1:60:200"
        )));
    }
    Ok(a)
}

/// Largest number of speeds of one locus.
pub const MAX_SPEEDS: usize = 100_000;

/// The modes of `groups` at every speed of `speed` (user units `units`).
pub fn locus(vehicle: &Vehicle, groups: &[Group], speed: &Axis, units: Units) -> Result<Locus> {
    if speed.count > MAX_SPEEDS {
        return Err(Error::Request(format!(
            "--speed: COUNT must be <= {MAX_SPEEDS}, got {}",
            speed.count
        )));
    }
    // every speed within the range the characteristic polynomial is computed
    // in, as a map's speed axis (a speed of 1e-300 gave non-finite
    // coefficients; one of 1e12 an error naming a non-dimensional value)
    // (the ends typed first: the error then names END, not a speed between)
    for (x, what) in [(speed.start, "--speed START"), (speed.end, "--speed END")] {
        let v = Quantity::Speed.to_model(x, vehicle, units)?;
        crate::grid::check_range(Quantity::Speed, x, v, units, what)?;
    }
    for x in speed.values() {
        let v = Quantity::Speed.to_model(x, vehicle, units)?;
        crate::grid::check_range(Quantity::Speed, x, v, units, "--speed")?;
    }
    let rate = vehicle.v0 / vehicle.l;
    let mut rows = Vec::new();
    for &group in groups {
        let base = vehicle.params(group, 1.0);
        // the last root of each branch, for the pairing
        let mut ends: Vec<(usize, C64)> = Vec::new();
        let mut next_branch = 0;
        for x in speed.values() {
            let v = Quantity::Speed.to_model(x, vehicle, units)?;
            let m = base.with(Param::Speed, v).modes()?;
            let branches = pair(
                &ends,
                &m.modes.iter().map(|m| m.s).collect::<Vec<_>>(),
                &mut next_branch,
            );
            let modes: Vec<LocusMode> = m
                .modes
                .iter()
                .zip(&branches)
                .map(|(md, &branch)| LocusMode {
                    branch,
                    label: md.label,
                    s: md.s,
                    frequency_hz: vehicle.hz(md.s.im),
                    growth_per_s: md.s.re * rate,
                    damping_ratio_pct: 100.0 * md.damping_ratio(),
                })
                .collect();
            ends = modes.iter().map(|m| (m.branch, m.s)).collect();
            let mut modes = modes;
            modes.sort_by_key(|m| m.branch);
            rows.push(LocusRow {
                group,
                speed: x,
                speed_nd: v,
                modes,
            });
        }
    }
    Ok(Locus {
        vehicle: vehicle.name.clone(),
        units,
        speed: *speed,
        groups: groups.to_vec(),
        rows,
        g: vehicle.g,
        kappa: vehicle.kappa,
        eta: vehicle.nd.eta,
    })
}

/// Branch numbers for the roots `now`: greedily the closest (previous branch, root)
/// pairs first; a root left over starts a new branch (a complex pair splitting into
/// two real roots, say).
pub(crate) fn pair(ends: &[(usize, C64)], now: &[C64], next: &mut usize) -> Vec<usize> {
    let mut d: Vec<(f64, usize, usize)> = Vec::new();
    for (i, (_, a)) in ends.iter().enumerate() {
        for (j, b) in now.iter().enumerate() {
            d.push(((a - b).norm(), i, j));
        }
    }
    d.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = vec![usize::MAX; now.len()];
    let mut used = vec![false; ends.len()];
    for (_, i, j) in d {
        if !used[i] && out[j] == usize::MAX {
            used[i] = true;
            out[j] = ends[i].0;
        }
    }
    for b in out.iter_mut().filter(|b| **b == usize::MAX) {
        *b = *next;
        *next += 1;
    }
    out
}

impl Locus {
    fn speed_column(&self) -> String {
        crate::sweep::column_name(Quantity::Speed, self.units)
    }

    /// CSV, one row per mode and speed: `group,<speed>_<unit>,speed_nd,branch,mode,
    /// frequency_hz,growth_rate_per_s,damping_ratio_pct,growth_nd,nu`.
    pub fn to_csv(&self) -> String {
        let mut o = format!(
            "group,{},speed_nd,branch,mode,frequency_hz,growth_rate_per_s,damping_ratio_pct,growth_nd,nu\n",
            self.speed_column()
        );
        for r in &self.rows {
            for m in &r.modes {
                o.push_str(&format!(
                    "{},{},{},{},{},{},{},{},{},{}\n",
                    r.group.name(),
                    r.speed,
                    r.speed_nd,
                    m.branch,
                    m.label.name(),
                    m.frequency_hz,
                    m.growth_per_s,
                    m.damping_ratio_pct,
                    m.s.re,
                    m.s.im
                ));
            }
        }
        o
    }

    /// JSON: metadata (vehicle, units, speed range, groups, columns with units) and
    /// the records of the CSV.
    pub fn to_json(&self, vehicle_source: &str) -> serde_json::Value {
        use serde_json::json;
        let unit = Quantity::Speed.unit(self.units);
        let records: Vec<_> = self
            .rows
            .iter()
            .flat_map(|r| {
                r.modes.iter().map(move |m| {
                    json!({"group": r.group.name(), "speed": r.speed, "speed_nd": r.speed_nd,
                           "branch": m.branch, "mode": m.label.name(),
                           "frequency_hz": m.frequency_hz, "growth_rate_per_s": m.growth_per_s,
                           "damping_ratio_pct": m.damping_ratio_pct,
                           "growth_nd": m.s.re, "nu": m.s.im})
                })
            })
            .collect();
        json!({
            "vehicle": {"name": self.vehicle, "source": vehicle_source,
                        "g": self.g, "kappa": self.kappa, "eta": self.eta},
            "units": self.units.name(),
            "speed": {"unit": unit, "start": self.speed.start, "end": self.speed.end,
                      "count": self.speed.count,
                      "spacing": if self.speed.log { "log" } else { "linear" }},
            "groups": self.groups.iter().map(|g| g.name()).collect::<Vec<_>>(),
            "columns": {
                "speed": format!("speed V [{unit}]"),
                "speed_nd": "V/V0 [-]",
                "branch": "branch number within the group: one root followed from speed to speed",
                "mode": "body or wheelset (the oscillatory constituents, from the eigenvector), other (subsidences, real roots)",
                "frequency_hz": "Im s V0/(2 pi l) [Hz]",
                "growth_rate_per_s": "Re s V0/l [1/s]; positive = unstable",
                "damping_ratio_pct": "-Re s/|s| [%]; negative = unstable",
                "growth_nd": "Re s, non-dimensional (time scaled by l/V0) [-]",
                "nu": "Im s, non-dimensional [-]",
            },
            "roots": "physical roots of the characteristic polynomial (f64 reference: Aberth-Ehrlich, Schur fallback): Im s > 0 for g > 0; one of each conjugate pair, real roots included, for a real polynomial",
            "records": records,
        })
    }

    /// One line for the summary: counts and the oscillatory mode of largest growth rate over the range.
    pub fn summary(&self) -> String {
        let unit = Quantity::Speed.unit(self.units);
        let n: usize = self.rows.iter().map(|r| r.modes.len()).sum();
        let worst = self
            .rows
            .iter()
            .flat_map(|r| r.modes.iter().map(move |m| (r, m)))
            .filter(|(_, m)| m.label != Label::Other)
            .max_by(|a, b| a.1.growth_per_s.total_cmp(&b.1.growth_per_s));
        let mut s = format!(
            "locus of {} ({}): {} speeds {}-{} {unit}, {} modes in all",
            self.vehicle,
            self.groups
                .iter()
                .map(|g| g.name())
                .collect::<Vec<_>>()
                .join(" and "),
            self.speed.count,
            self.speed.start,
            self.speed.end,
            n
        );
        if let Some((r, m)) = worst {
            s.push_str(&format!(
                "; least stable oscillation (largest growth rate): {} {} at {:.4} {unit}, {:.4} Hz, growth {:.4} 1/s, damping ratio {:.3} %",
                r.group.name(),
                m.label.name(),
                r.speed,
                m.frequency_hz,
                m.growth_per_s,
                m.damping_ratio_pct
            ));
        }
        s
    }
}
