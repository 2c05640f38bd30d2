//! `huntmap report`: exact critical speeds beside the paper's closed forms.

use crate::closed_form as cf;
use crate::critical::{critical_values, Sweep};
use crate::error::Result;
use crate::model::{Group, Param, Vehicle};
use crate::modes::ModeSel;
use serde_json::{json, Map, Value};
use std::fmt::Write;

/// Speed range searched for exact critical speeds, ft/s.
pub const SEARCH_FT_S: (f64, f64) = (1.0, 1000.0);
/// Log-spaced samples that bracket the crossings.
pub const SEARCH_SAMPLES: usize = 2000;

/// One exact critical speed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CriticalSpeed {
    pub speed_ft_s: f64,
    pub speed_m_s: f64,
    pub frequency_hz: f64,
    /// Instability sets in as speed rises through it (false: restabilises).
    pub onset: bool,
}

/// Exact critical speeds of one group at one kappa, g = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSpeeds {
    pub kappa: f64,
    pub body: Vec<CriticalSpeed>,
    pub wheelset: Vec<CriticalSpeed>,
}

/// The closed forms of MODEL.md §4 for one group, speeds in ft/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClosedForms {
    pub eq10_speed_ft_s: f64,
    pub eq10_frequency_hz: f64,
    pub eq12_limit_stiff_suspension_ft_s: f64,
    pub eq12_limit_stiff_gravity_ft_s: f64,
    pub eq13_damping_factor: f64,
    /// NaN where eq. 21 has no solution (eps2~ <= eps2).
    pub eq21_min_damping_g: f64,
    pub eq24_amplitude_ratio: f64,
    pub eq31_speed_ft_s: f64,
    pub eq32_speed_ft_s: f64,
    pub eq32_isolated_wheelset_ft_s: f64,
    pub eq33_speed_ft_s: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct GroupReport {
    pub group: Group,
    pub rho_b: f64,
    /// kappa = 1 then kappa = 0.
    pub exact: [ExactSpeeds; 2],
    pub closed: ClosedForms,
    /// The conicity group alpha of the vehicle.
    pub alpha: f64,
    /// Growth rate of a divergence (a real root s > 0 of the g = 0, kappa = 1
    /// polynomial) at the lowest speed searched, if any: for alpha < 0,
    /// D(0) = eps2 mu mu' alpha < 0 at every speed, so the onset is at zero speed.
    pub divergence: Option<f64>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub vehicle: String,
    pub v0_ft_s: f64,
    pub l_ft: f64,
    pub stiffness_ratio: f64,
    pub groups: Vec<GroupReport>,
}

/// Exact critical speeds of `mode` for one group of `vehicle` at g = 0 and the given
/// kappa, over [`SEARCH_FT_S`].
pub fn exact_speeds(
    vehicle: &Vehicle,
    group: Group,
    kappa: f64,
    mode: ModeSel,
) -> Result<Vec<CriticalSpeed>> {
    let mut base = vehicle.params(group, 1.0);
    base.g = 0.0;
    base.kappa = kappa;
    let sweep = Sweep::new(
        Param::Speed,
        vehicle.v_from_ft_s(SEARCH_FT_S.0),
        vehicle.v_from_ft_s(SEARCH_FT_S.1),
        SEARCH_SAMPLES,
        true,
    )?;
    Ok(critical_values(&base, &sweep, mode)?
        .into_iter()
        .map(|c| CriticalSpeed {
            speed_ft_s: vehicle.speed_ft_s(c.value),
            speed_m_s: vehicle.speed_m_s(c.value),
            frequency_hz: vehicle.hz(c.nu),
            onset: c.onset,
        })
        .collect())
}

pub fn closed_forms(vehicle: &Vehicle, group: Group) -> ClosedForms {
    let mut p = vehicle.params(group, 1.0);
    p.g = 0.0;
    let ft = |v: f64| vehicle.speed_ft_s(v);
    ClosedForms {
        eq10_speed_ft_s: ft(cf::eq10_speed(&p)),
        eq10_frequency_hz: vehicle.hz(cf::eq11_frequency(&p)),
        eq12_limit_stiff_suspension_ft_s: ft(cf::eq12_limit_stiff_suspension(&p)),
        eq12_limit_stiff_gravity_ft_s: ft(cf::eq12_limit_stiff_gravity(&p)),
        eq13_damping_factor: cf::eq13_damping_factor(&p),
        eq21_min_damping_g: cf::eq21_min_damping(&p).unwrap_or(f64::NAN),
        eq24_amplitude_ratio: cf::eq24_amplitude_ratio(&p),
        eq31_speed_ft_s: ft(cf::eq31_speed(&p)),
        eq32_speed_ft_s: ft(cf::eq32_speed(&p)),
        eq32_isolated_wheelset_ft_s: ft(cf::eq32_isolated_wheelset(&p)),
        eq33_speed_ft_s: ft(cf::eq33_speed(&p)),
    }
}

/// The growth rate of a divergence (a real positive root, g = 0, kappa = 1) at v.
fn divergence_at(vehicle: &Vehicle, group: Group, v: f64) -> Result<Option<f64>> {
    let mut p = vehicle.params(group, v);
    p.g = 0.0;
    p.kappa = 1.0;
    Ok(p.modes()?
        .modes
        .iter()
        .filter(|m| m.s.im == 0.0 && m.s.re > 0.0)
        .map(|m| m.s.re)
        .max_by(f64::total_cmp))
}

pub fn report(vehicle: &Vehicle) -> Result<Report> {
    let mut groups = Vec::new();
    for group in Group::ALL {
        let exact_at = |kappa: f64| -> Result<ExactSpeeds> {
            Ok(ExactSpeeds {
                kappa,
                body: exact_speeds(vehicle, group, kappa, ModeSel::Body)?,
                wheelset: exact_speeds(vehicle, group, kappa, ModeSel::Wheelset)?,
            })
        };
        groups.push(GroupReport {
            group,
            rho_b: vehicle.rho_b(group),
            exact: [exact_at(1.0)?, exact_at(0.0)?],
            closed: closed_forms(vehicle, group),
            alpha: vehicle.nd.alpha,
            divergence: divergence_at(vehicle, group, vehicle.v_from_ft_s(SEARCH_FT_S.0))?,
        });
    }
    Ok(Report {
        vehicle: vehicle.name.clone(),
        v0_ft_s: vehicle.v0_ft_s(),
        l_ft: vehicle.l / crate::model::FT,
        stiffness_ratio: vehicle.stiffness_ratio(),
        groups,
    })
}

fn speeds_json(list: &[CriticalSpeed]) -> Value {
    Value::Array(
        list.iter()
            .map(|c| json!({"speed_ft_s": c.speed_ft_s, "frequency_hz": c.frequency_hz}))
            .collect(),
    )
}

impl Report {
    /// The `--json` object (keys documented in the README).
    pub fn to_json(&self) -> Value {
        let mut groups = Map::new();
        for g in &self.groups {
            let c = &g.closed;
            let exact = json!({
                "kappa1": {"body": speeds_json(&g.exact[0].body), "wheelset": speeds_json(&g.exact[0].wheelset)},
                "kappa0": {"body": speeds_json(&g.exact[1].body), "wheelset": speeds_json(&g.exact[1].wheelset)},
            });
            let closed = json!({
                "eq10_speed_ft_s": c.eq10_speed_ft_s,
                "eq10_frequency_hz": c.eq10_frequency_hz,
                "eq12_limit_stiff_suspension_ft_s": c.eq12_limit_stiff_suspension_ft_s,
                "eq12_limit_stiff_gravity_ft_s": c.eq12_limit_stiff_gravity_ft_s,
                "eq13_damping_factor": c.eq13_damping_factor,
                "eq21_min_damping_g": c.eq21_min_damping_g,
                "eq24_amplitude_ratio": c.eq24_amplitude_ratio,
                "eq31_speed_ft_s": c.eq31_speed_ft_s,
                "eq32_speed_ft_s": c.eq32_speed_ft_s,
                "eq32_isolated_wheelset_ft_s": c.eq32_isolated_wheelset_ft_s,
                "eq33_speed_ft_s": c.eq33_speed_ft_s,
            });
            let mut entry = json!({"exact": exact, "closed_form": closed});
            if let Some(d) = g.divergence {
                entry["divergence"] =
                    json!({"onset_speed_ft_s": 0.0, "growth_rate_at_lowest_speed": d});
            }
            groups.insert(g.group.name().to_string(), entry);
        }
        json!({
            "vehicle": self.vehicle,
            "stiffness_ratio": self.stiffness_ratio,
            "groups": groups,
        })
    }

    /// The table for people.
    pub fn to_text(&self) -> String {
        let mut o = String::new();
        let _ = writeln!(
            o,
            "huntmap report: vehicle {} (V0 = {} ft/s, l = {} ft)",
            self.vehicle,
            fmt_g(self.v0_ft_s),
            fmt_g(self.l_ft)
        );
        let _ = writeln!(
            o,
            "stiffness ratio eps2~/eps2 = {:.4}",
            self.stiffness_ratio
        );
        for g in &self.groups {
            let c = &g.closed;
            let _ = writeln!(o);
            let _ = writeln!(
                o,
                "{} group (body inertia rho_b = {:.4})",
                g.group.name(),
                g.rho_b
            );
            let _ = writeln!(
                o,
                "  exact critical speeds, g = 0, searched {}-{} ft/s:",
                SEARCH_FT_S.0, SEARCH_FT_S.1
            );
            let _ = writeln!(
                o,
                "    {:<6} {:<9} {:>11} {:>10} {:>9}  {}",
                "kappa", "mode", "speed ft/s", "speed m/s", "freq Hz", "as speed rises"
            );
            for e in &g.exact {
                for (mode, list) in [("body", &e.body), ("wheelset", &e.wheelset)] {
                    if list.is_empty() {
                        let _ = writeln!(o, "    {:<6} {:<9} {:>11}", fmt_g(e.kappa), mode, "none");
                    }
                    for s in list {
                        let _ = writeln!(
                            o,
                            "    {:<6} {:<9} {:>11.4} {:>10.4} {:>9.4}  {}",
                            fmt_g(e.kappa),
                            mode,
                            s.speed_ft_s,
                            s.speed_m_s,
                            s.frequency_hz,
                            if s.onset {
                                "unstable above"
                            } else {
                                "stable above"
                            }
                        );
                    }
                }
            }
            if let Some(d) = g.divergence {
                let _ = writeln!(
                    o,
                    "    divergence (a real root s > 0; D(0) = eps2 mu mu' alpha < 0 at every speed): unstable from zero speed on, growth rate {d:.4e} at {} ft/s",
                    SEARCH_FT_S.0
                );
            }
            let _ = writeln!(
                o,
                "  the paper's closed forms, g = 0 (approximations; eqs. 10-11 are exact at kappa = 0):"
            );
            let a = |x: f64, unit: &str| cf::fmt_alpha_form(x, g.alpha, 4, unit);
            let rows: [(&str, String); 11] = [
                (
                    "eq. 10 body critical speed, kappa = 0",
                    a(c.eq10_speed_ft_s, " ft/s"),
                ),
                (
                    "eq. 11 its frequency",
                    format!("{:.4} Hz", c.eq10_frequency_hz),
                ),
                (
                    "eq. 12 limit, eps2 -> inf",
                    a(c.eq12_limit_stiff_suspension_ft_s, " ft/s"),
                ),
                (
                    "eq. 12 limit, eps2~ -> inf",
                    a(c.eq12_limit_stiff_gravity_ft_s, " ft/s"),
                ),
                (
                    "eq. 13 low-speed damping factor eta2/nu2",
                    a(c.eq13_damping_factor, ""),
                ),
                (
                    "eq. 21 least g for stability at all speeds",
                    if g.alpha <= 0.0 {
                        cf::NOT_DEFINED_ALPHA.to_string()
                    } else if c.eq21_min_damping_g.is_nan() {
                        "none (needs eps2~ > eps2)".to_string()
                    } else {
                        format!("{:.4}", c.eq21_min_damping_g)
                    },
                ),
                (
                    "eqs. 24-25 body/wheelset amplitude a6/a4",
                    format!("{:.4}", c.eq24_amplitude_ratio),
                ),
                (
                    "eq. 31 body critical speed, kappa = 1",
                    a(c.eq31_speed_ft_s, " ft/s"),
                ),
                (
                    "eq. 32 wheelset critical speed, kappa = 1",
                    a(c.eq32_speed_ft_s, " ft/s"),
                ),
                (
                    "eq. 32 isolated wheelset (rho -> inf)",
                    a(c.eq32_isolated_wheelset_ft_s, " ft/s"),
                ),
                (
                    "eq. 33 limit eps2 -> inf, kappa = 1",
                    a(c.eq33_speed_ft_s, " ft/s"),
                ),
            ];
            for (what, val) in rows {
                let _ = writeln!(o, "    {what:<44} {val}");
            }
            // exact against approximate, side by side
            let first = |l: &Vec<CriticalSpeed>| l.first().map(|s| s.speed_ft_s);
            let _ = writeln!(o, "  exact against closed form:");
            for (what, exact, approx) in [
                (
                    "body, kappa = 0: exact / eq. 10",
                    first(&g.exact[1].body),
                    c.eq10_speed_ft_s,
                ),
                (
                    "body, kappa = 1: exact / eq. 31",
                    first(&g.exact[0].body),
                    c.eq31_speed_ft_s,
                ),
                (
                    "wheelset, kappa = 1: exact / eq. 32",
                    first(&g.exact[0].wheelset),
                    c.eq32_speed_ft_s,
                ),
            ] {
                match exact {
                    Some(x) if g.alpha > 0.0 => {
                        let _ = writeln!(
                            o,
                            "    {what:<44} {x:.4} / {approx:.4} ft/s ({:+.2} %)",
                            100.0 * (approx - x) / x
                        );
                    }
                    Some(x) => {
                        let _ = writeln!(o, "    {what:<44} {x:.4} / {}", a(approx, " ft/s"));
                    }
                    None => {
                        let _ = writeln!(o, "    {what:<44} none / {}", a(approx, " ft/s"));
                    }
                }
            }
        }
        o
    }
}

/// A number without trailing zeros.
fn fmt_g(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}
