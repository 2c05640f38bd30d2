//! `huntmap report` for a vehicle of members and elements: critical speeds, their
//! frequencies, onset and mode shapes, as text or JSON.

use super::analysis::{critical_speeds, Analysis, Source, DEFAULT_RANGE_M_S, DEFAULT_SAMPLES};
use super::file::GeneralVehicle;
use crate::error::{Error, Result};
use crate::model::Units;
use serde_json::{json, Value};
use std::fmt::Write;

/// Parses `--speed START:END[:SAMPLES]`, in the run's units (`units`: ft/s or
/// m/s, as `locus --speed` and `map --x speed:...` take them), into the range in
/// m/s and the number of samples.
pub fn parse_speed(s: &str, units: Units) -> Result<((f64, f64), usize)> {
    let u = units.speed_unit();
    let bad = |why: &str| Error::Request(format!("--speed {s}: {why}"));
    let parts: Vec<&str> = s.split(':').collect();
    if !(2..=3).contains(&parts.len()) {
        return Err(bad(&format!(
            "expected START:END or START:END:SAMPLES ({u})"
        )));
    }
    let num = |p: &str, what: &str| -> Result<f64> {
        p.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| bad(&format!("{what} must be a finite number of {u}, got `{p}`")))
    };
    let (a, b) = (num(parts[0], "START")?, num(parts[1], "END")?);
    if a <= 0.0 {
        return Err(bad(&format!(
            "START must be > 0 {u} (creep damping is singular at rest), got {}",
            crate::error::num(a)
        )));
    }
    if b <= a {
        return Err(bad(&format!(
            "END must be greater than START = {}, got {}",
            crate::error::num(a),
            crate::error::num(b)
        )));
    }
    if a < super::map::MIN_SPEED {
        return Err(bad(&format!(
            "START {}: {}",
            crate::error::num(a),
            super::map::speed_too_low()
        )));
    }
    if b > super::map::MAX_SPEED {
        return Err(bad(&format!(
            "END {}: {}",
            crate::error::num(b),
            super::map::speed_too_high()
        )));
    }
    let n = match parts.get(2) {
        None => DEFAULT_SAMPLES,
        Some(p) => p
            .trim()
            .parse::<usize>()
            .ok()
            .filter(|n| (2..=1_000_000).contains(n))
            .ok_or_else(|| {
                bad(&format!(
                    "SAMPLES must be an integer from 2 to 1000000, got `{p}`"
                ))
            })?,
    };
    let len = units.length();
    Ok(((a * len, b * len), n))
}

/// `x` to 6 significant digits, without trailing zeros (a speed range's ends as
/// the report prints them: 0.1 m/s is 0.328084 ft/s).
fn sig6(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    if !(1e-4..1e9).contains(&x.abs()) {
        // 1e-300 m/s as 1e-300, not as 300 zeros
        let t = format!("{x:.5e}");
        let (m, e) = t.split_once('e').expect("an exponent");
        let m = m.trim_end_matches('0').trim_end_matches('.');
        return format!("{m}e{e}");
    }
    let decimals = (5 - x.abs().log10().floor() as i32).max(0) as usize;
    let t = format!("{x:.decimals$}");
    if t.contains('.') {
        t.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        t
    }
}

/// The report of a vehicle of members over a speed range.
#[derive(Debug, Clone)]
pub struct GeneralReport {
    pub vehicle: GeneralVehicle,
    pub analysis: Analysis,
    pub states: usize,
    /// Free states left out of the spectrum (`analysis::without_free_states`): the
    /// positions of coordinates no spring or creep force acts on, and the
    /// velocities of those nothing damps either; each an exact zero eigenvalue.
    pub free_states: usize,
    /// The stiffness matrix of the coordinates left is singular: a rigid-body
    /// motion without restoring force that is not one coordinate's alone.
    pub free_motion: bool,
    /// The units speeds are printed in first (`--units`, else the file's).
    pub units: Units,
}

/// Runs the analysis (`speed`: range in m/s and samples; the defaults otherwise);
/// `units`: the units its text prints speeds in first.
pub fn report(
    v: &GeneralVehicle,
    speed: Option<((f64, f64), usize)>,
    units: Units,
) -> Result<GeneralReport> {
    let (range, samples) = speed.unwrap_or((DEFAULT_RANGE_M_S, DEFAULT_SAMPLES));
    let analysis = critical_speeds(v, range, samples)?;
    let sm = super::assemble::real_state_matrix(v, range.0 / v.units.length())?;
    let states = sm.states();
    let kept = super::analysis::kept_states(&sm.a);
    // the coordinates whose position state is kept (positions: the first
    // inertial states, then the first-order ones)
    let nn = sm.inertial.len();
    let coords: Vec<usize> = sm
        .inertial
        .iter()
        .enumerate()
        .filter(|&(k, _)| kept.contains(&k))
        .map(|(_, &i)| i)
        .chain(
            sm.first_order
                .iter()
                .enumerate()
                .filter(|&(k, _)| kept.contains(&(2 * nn + k)))
                .map(|(_, &i)| i),
        )
        .collect();
    // K(V) q = 0 with q != 0 on those coordinates is a zero eigenvalue at every
    // speed (a double one where no damping acts either) left in the spectrum, whose
    // computed growth rates are rounding
    let k = super::assemble::matrices(v, range.0 / v.units.length()).stiffness;
    let k = k.select_columns(coords.iter());
    let sv = k.svd(false, false).singular_values;
    let free_motion = !coords.is_empty() && sv.min() <= 1e-12 * sv.max();
    Ok(GeneralReport {
        vehicle: v.clone(),
        analysis,
        states,
        free_states: states - kept.len(),
        free_motion,
        units,
    })
}

fn damping_rule(v: &GeneralVehicle) -> &'static str {
    if v.hysteretic() {
        "hysteretic loss factors: eigenvalues of the complex state matrix with Im s > 0, and the real eigenvalues of the real (zero-frequency) state matrix"
    } else {
        "no loss factors: real state matrix, every eigenvalue (conjugate pairs once)"
    }
}

fn source_name(s: Source) -> &'static str {
    match s {
        Source::Real => "real state matrix",
        Source::Hysteretic => "complex state matrix, Im s > 0",
        Source::Static => "zero-frequency (real) state matrix",
    }
}

impl GeneralReport {
    /// The `--json` object (keys documented in the README).
    pub fn to_json(&self) -> Value {
        let v = &self.vehicle;
        let a = &self.analysis;
        let crit: Vec<Value> = a
            .critical
            .iter()
            .map(|c| {
                json!({
                    "speed_m_s": c.speed_m_s,
                    "speed_ft_s": c.speed_ft_s,
                    "frequency_hz": c.frequency_hz,
                    "onset": if c.onset { "unstable above" } else { "stable above" },
                    "unstable_modes_below": c.unstable_below,
                    "unstable_modes_above": c.unstable_above,
                    "eigenvalue": {"re_per_s": c.s.re, "im_rad_per_s": c.s.im},
                    "eigenvalue_source": source_name(c.source),
                    "eigenvector_residual": c.residual,
                    "mode_shape": mode_shape_json(&c.mode_shape),
                })
            })
            .collect();
        json!({
            "vehicle": v.name,
            "model": "members and elements (docs/GENERAL_MODEL.md)",
            // the run's units (--units, else the file's), as the 3 x 3 report's
            "units": self.units.name(),
            "file_units": v.units.name(),
            "members": v.members.iter().map(|m| json!({
                "name": m.name,
                "kind": if m.contact.is_some() { "wheelset" } else { "body" },
            })).collect::<Vec<_>>(),
            "elements": v.elements.len(),
            "degrees_of_freedom": v.dof(),
            "states": self.states,
            "damping_rule": damping_rule(v),
            "singular_stiffness": self.free_motion,
            "free_states_left_out": self.free_states,
            "speed_range_m_s": [a.range_m_s.0, a.range_m_s.1],
            "speed_range_ft_s": [a.range_m_s.0 / crate::model::FT, a.range_m_s.1 / crate::model::FT],
            "speed_samples": a.samples,
            "unstable_modes_at_start": a.unstable_at_start,
            "unstable_modes_at_end": a.unstable_at_end,
            "critical_speeds": crit,
        })
    }

    /// The table for people.
    pub fn to_text(&self) -> String {
        let v = &self.vehicle;
        let a = &self.analysis;
        let mut o = String::new();
        let wheelsets = v.members.iter().filter(|m| m.contact.is_some()).count();
        let _ = writeln!(
            o,
            "huntmap report: vehicle {} (members and elements, {} units): {} wheelset(s), {} bod{}, {} element(s); {} degrees of freedom, {} states",
            v.name,
            v.units.name(),
            wheelsets,
            v.members.len() - wheelsets,
            if v.members.len() - wheelsets == 1 { "y" } else { "ies" },
            v.elements.len(),
            v.dof(),
            self.states
        );
        if !v.description.is_empty() {
            let _ = writeln!(o, "{}", v.description);
        }
        let _ = writeln!(o, "eigenvalues: {}", damping_rule(v));
        if self.free_states > 0 {
            let _ = writeln!(
                o,
                "note: {} of the {} states meet no force (the position of a member coordinate no spring or creep force acts on, and its velocity where nothing damps it): each is an eigenvalue 0 exactly, a neutral motion, left out; the growth rates and critical speeds are those of the other modes",
                self.free_states, self.states
            );
        }
        if self.free_motion {
            let _ = writeln!(
                o,
                "note: the stiffness matrix is singular to 12 digits (its least singular value is below 1e-12 of its largest): some motion meets no restoring force (a member not tied laterally or in yaw), or its stiffnesses span 12 orders of magnitude or more, so eigenvalues at or near zero occur at every speed and crossings of them are rounding, not physics"
            );
        }
        // speeds in the run's units first, the other units beside them
        let u = self.units.speed_unit();
        let shown = |m_s: f64| m_s / self.units.length();
        let (first, second) = match self.units {
            Units::Imperial => ("speed ft/s", "speed m/s"),
            Units::Si => ("speed m/s", "speed ft/s"),
        };
        let pair = |c: &super::analysis::Critical| match self.units {
            Units::Imperial => (c.speed_ft_s, c.speed_m_s),
            Units::Si => (c.speed_m_s, c.speed_ft_s),
        };
        let _ = writeln!(
            o,
            "critical speeds, searched {}-{} {u}{} ({} log-spaced speeds, each change in the number of unstable modes refined by bisection to f64):",
            sig6(shown(a.range_m_s.0)),
            sig6(shown(a.range_m_s.1)),
            match self.units {
                Units::Imperial => format!(
                    " = {}-{} m/s",
                    sig6(a.range_m_s.0),
                    sig6(a.range_m_s.1)
                ),
                Units::Si => String::new(),
            },
            a.samples
        );
        if a.unstable_at_start > 0 {
            let _ = writeln!(
                o,
                "  {} mode(s) already unstable at {} {u}",
                a.unstable_at_start,
                sig6(shown(a.range_m_s.0))
            );
        }
        if a.critical.is_empty() {
            let _ = writeln!(
                o,
                "  none: {} over the whole range",
                if a.unstable_at_start == 0 {
                    "stable"
                } else {
                    "unstable"
                }
            );
            return o;
        }
        let _ = writeln!(
            o,
            "  {:>12} {:>12} {:>9}  as speed rises",
            first, second, "freq Hz"
        );
        for c in &a.critical {
            let (v1, v2) = pair(c);
            let _ = writeln!(
                o,
                "  {:>12.4} {:>12.4} {:>9.4}  {} (unstable modes {} -> {})",
                v1,
                v2,
                c.frequency_hz,
                if c.onset {
                    "unstable above"
                } else {
                    "stable above"
                },
                c.unstable_below,
                c.unstable_above
            );
        }
        for (k, c) in a.critical.iter().enumerate() {
            let _ = writeln!(
                o,
                "mode shape at critical speed {} ({:.4} {u}, {:.4} Hz; eigenvector residual {:.1e}):",
                k + 1,
                pair(c).0,
                c.frequency_hz,
                c.residual
            );
            let _ = writeln!(
                o,
                "  {:<14} {:<8} {:>12} {:<7} {:>10}",
                "member", "coord", "amplitude", "unit", "phase deg"
            );
            for e in &c.mode_shape {
                let _ = writeln!(
                    o,
                    "  {:<14} {:<8} {:>12.5} {:<7} {:>10}",
                    e.member,
                    e.coordinate,
                    e.amplitude,
                    e.unit,
                    // an amplitude that prints as 0.00000 has no phase worth a number
                    if e.amplitude < 0.5e-5 {
                        "-".to_string()
                    } else {
                        format!("{:.2}", shown_phase(e.phase_deg))
                    }
                );
            }
        }
        o
    }
}

/// A mode shape as `report --json` writes it (also the design sidecar's): per
/// member and coordinate the amplitude, its unit and the phase.
pub fn mode_shape_json(shape: &[super::analysis::ShapeEntry]) -> Value {
    shape
        .iter()
        .map(|e| {
            json!({
                "member": e.member,
                "coordinate": e.coordinate,
                "amplitude": e.amplitude,
                "unit": e.unit,
                "phase_deg": e.phase_deg,
            })
        })
        .collect()
}

/// A phase in degrees as the text report shows it, to 0.01: in (-180, 180]
/// after rounding too (-179.999 is 180.00) and never "-0.00".
pub fn shown_phase(deg: f64) -> f64 {
    let r = (deg * 100.0).round() / 100.0;
    if r <= -180.0 {
        180.0
    } else if r == 0.0 {
        0.0
    } else {
        r
    }
}
