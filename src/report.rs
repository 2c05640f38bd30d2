//! `huntmap report`: exact critical speeds beside the paper's closed forms.

use crate::closed_form as cf;
use crate::critical::{critical_values, Sweep};
use crate::error::Result;
use crate::model::{Group, Param, Units, Vehicle, FT};
use crate::modes::ModeSel;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;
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

/// Exact critical speeds of one group at one kappa, with the vehicle's damping.
#[derive(Debug, Clone, PartialEq)]
pub struct ExactSpeeds {
    pub kappa: f64,
    pub body: Vec<CriticalSpeed>,
    pub wheelset: Vec<CriticalSpeed>,
}

/// The closed forms of docs/MODEL.md §4 for one group, undamped (g = 0), speeds in ft/s.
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
    /// Eqs. 16-18 at kappa = 0 with the vehicle's loss factor g (exact at kappa = 0;
    /// the undamped eq. 10 speed where g = 0), inside the searched range, ascending.
    pub eq16_18: Vec<CriticalSpeed>,
    /// The conicity group alpha of the vehicle.
    pub alpha: f64,
    /// Growth rate of a divergence (a real root s > 0 of the g = 0, kappa = 1
    /// polynomial) at the lowest speed searched, if any: for alpha < 0,
    /// D(0) = eps2 mu mu' alpha < 0 at every speed, so the onset is at zero speed.
    pub divergence: Option<f64>,
}

/// The suspension damping a report was computed with.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Damping {
    /// No damping: g = 0, no damper.
    None,
    /// The paper's hysteretic law K = eps2 (1 + i g).
    Hysteretic { g: f64 },
    /// A viscous damper per side: K(s) = eps2 + eta s; `c2` in the report's units
    /// (lbf s/ft or N s/m) where the vehicle is dimensional.
    Viscous { eta: f64, c2: Option<f64> },
}

impl Damping {
    pub fn of(vehicle: &Vehicle, units: Units) -> Damping {
        if vehicle.nd.eta != 0.0 {
            let c2 = vehicle.dimensional.as_ref().map(|d| d.to_units(units).c2);
            Damping::Viscous {
                eta: vehicle.nd.eta,
                c2,
            }
        } else if vehicle.g != 0.0 {
            Damping::Hysteretic { g: vehicle.g }
        } else {
            Damping::None
        }
    }

    /// "hysteretic, loss factor g = 0.3 (K = eps2 (1 + i g))" and the like.
    pub fn describe(&self, units: Units) -> String {
        match *self {
            Damping::None => "none (g = 0, no damper)".into(),
            Damping::Hysteretic { g } => {
                format!(
                    "hysteretic, loss factor g = {} (K = eps2 (1 + i g))",
                    fmt_g(g)
                )
            }
            Damping::Viscous { eta, c2 } => {
                let c2 = c2.map_or(String::new(), |c| {
                    format!(
                        "c2 = {} {} per side, ",
                        fmt_g(c),
                        crate::grid::Quantity::C2.unit(units)
                    )
                });
                format!("viscous damper, {c2}eta = 2 c2 l/(m V0) = {eta:.6} (K(s) = eps2 + eta s)")
            }
        }
    }

    /// "g = 0.3", "viscous eta = 0.2", "g = 0" for table headings.
    pub fn short(&self) -> String {
        match *self {
            Damping::None => "g = 0".into(),
            Damping::Hysteretic { g } => format!("g = {}", fmt_g(g)),
            Damping::Viscous { eta, .. } => format!("viscous damper eta = {eta:.4}"),
        }
    }

    /// The `damping` object of `--json`.
    pub fn schema(&self, units: Units) -> DampingJson {
        match *self {
            Damping::None => DampingJson::Undamped {
                g: 0.0,
                law: "none",
            },
            Damping::Hysteretic { g } => DampingJson::Undamped {
                g,
                law: "hysteretic",
            },
            Damping::Viscous { eta, c2 } => DampingJson::Viscous {
                c2,
                c2_unit: crate::grid::Quantity::C2.unit(units),
                eta,
                law: "viscous",
            },
        }
    }

    pub fn to_json(&self, units: Units) -> Value {
        serde_json::to_value(self.schema(units)).expect("the damping schema is JSON")
    }
}

// The schema of `huntmap report --json` (keys documented in the README). serde_json
// (without `preserve_order`) writes the keys of a `Value` sorted, as the report always
// has; the fields below are declared in that order, so the struct serialised directly
// writes the same bytes (tests/registry.rs checks both).

/// `damping`: the law and its parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(untagged)]
pub enum DampingJson {
    /// Law "none" (g = 0) or "hysteretic".
    Undamped { g: f64, law: &'static str },
    /// Law "viscous"; `c2` (null for a non-dimensional vehicle) in `c2_unit`.
    Viscous {
        c2: Option<f64>,
        c2_unit: &'static str,
        eta: f64,
        law: &'static str,
    },
}

/// One exact critical speed.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedJson {
    pub frequency_hz: f64,
    /// "unstable above" or "stable above".
    pub onset: &'static str,
    pub speed_ft_s: f64,
    pub speed_m_s: f64,
}

/// The critical speeds of one kappa, by mode.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModesJson {
    pub body: Vec<SpeedJson>,
    pub wheelset: Vec<SpeedJson>,
}

#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ExactJson {
    pub kappa0: ModesJson,
    pub kappa1: ModesJson,
}

/// The closed forms; every `_ft_s` speed has its `_m_s` twin where it is finite (a
/// non-finite speed is `null` and has no twin).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClosedFormJson {
    pub eq10_frequency_hz: f64,
    pub eq10_speed_ft_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eq10_speed_m_s: Option<f64>,
    pub eq12_limit_stiff_gravity_ft_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eq12_limit_stiff_gravity_m_s: Option<f64>,
    pub eq12_limit_stiff_suspension_ft_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eq12_limit_stiff_suspension_m_s: Option<f64>,
    pub eq13_damping_factor: f64,
    pub eq16_18_kappa0: Vec<SpeedJson>,
    /// null where eq. 21 has no solution.
    pub eq21_min_damping_g: f64,
    pub eq24_amplitude_ratio: f64,
    pub eq31_speed_ft_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eq31_speed_m_s: Option<f64>,
    pub eq32_isolated_wheelset_ft_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eq32_isolated_wheelset_m_s: Option<f64>,
    pub eq32_speed_ft_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eq32_speed_m_s: Option<f64>,
    pub eq33_speed_ft_s: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eq33_speed_m_s: Option<f64>,
}

/// A divergence: unstable from zero speed on.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct DivergenceJson {
    pub growth_rate_at_lowest_speed: f64,
    pub onset_speed_ft_s: f64,
}

/// One mode group.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GroupJson {
    pub closed_form: ClosedFormJson,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub divergence: Option<DivergenceJson>,
    pub exact: ExactJson,
}

/// The `huntmap report --json` object.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReportJson {
    pub damping: DampingJson,
    /// By group name ("lateral", "yaw"), sorted.
    pub groups: BTreeMap<&'static str, GroupJson>,
    pub l_m: f64,
    pub stiffness_ratio: f64,
    pub units: &'static str,
    pub v0_m_s: f64,
    pub vehicle: String,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    pub vehicle: String,
    /// The units speeds and lengths are printed in first.
    pub units: Units,
    pub v0_ft_s: f64,
    pub l_ft: f64,
    pub stiffness_ratio: f64,
    /// The damping of the exact speeds (the vehicle's).
    pub damping: Damping,
    pub groups: Vec<GroupReport>,
}

/// Exact critical speeds of `mode` for one group of `vehicle` with its own damping
/// (loss factor g or viscous damper eta) and the given kappa, over [`SEARCH_FT_S`].
pub fn exact_speeds(
    vehicle: &Vehicle,
    group: Group,
    kappa: f64,
    mode: ModeSel,
) -> Result<Vec<CriticalSpeed>> {
    let mut base = vehicle.params(group, 1.0);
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

/// Eqs. 16-18 (kappa = 0) at the vehicle's loss factor, inside [`SEARCH_FT_S`].
pub fn eq16_18_speeds(vehicle: &Vehicle, group: Group) -> Vec<CriticalSpeed> {
    let mut p = vehicle.params(group, 1.0);
    p.kappa = 0.0;
    p.eta = 0.0;
    let crit = cf::eq16_18_critical(&p);
    let n = crit.len();
    crit.into_iter()
        .enumerate()
        .map(|(i, (v, nu))| CriticalSpeed {
            speed_ft_s: vehicle.speed_ft_s(v),
            speed_m_s: vehicle.speed_m_s(v),
            frequency_hz: vehicle.hz(nu),
            // unstable between two critical speeds, above a single one
            onset: i == 0 || n == 1,
        })
        .filter(|c| (SEARCH_FT_S.0..=SEARCH_FT_S.1).contains(&c.speed_ft_s))
        .collect()
}

/// The report in the units of the vehicle file (imperial for a non-dimensional
/// vehicle: use [`report_in`] to choose).
pub fn report(vehicle: &Vehicle) -> Result<Report> {
    let units = vehicle
        .dimensional
        .as_ref()
        .map_or(Units::Imperial, |d| d.units);
    report_in(vehicle, units)
}

/// The report with speeds and lengths first in `units`.
pub fn report_in(vehicle: &Vehicle, units: Units) -> Result<Report> {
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
            eq16_18: eq16_18_speeds(vehicle, group),
            alpha: vehicle.nd.alpha,
            divergence: divergence_at(vehicle, group, vehicle.v_from_ft_s(SEARCH_FT_S.0))?,
        });
    }
    Ok(Report {
        vehicle: vehicle.name.clone(),
        units,
        v0_ft_s: vehicle.v0_ft_s(),
        l_ft: vehicle.l / FT,
        stiffness_ratio: vehicle.stiffness_ratio(),
        damping: Damping::of(vehicle, units),
        groups,
    })
}

fn onset_text(onset: bool) -> &'static str {
    if onset {
        "unstable above"
    } else {
        "stable above"
    }
}

fn speeds_json(list: &[CriticalSpeed]) -> Vec<SpeedJson> {
    list.iter()
        .map(|c| SpeedJson {
            frequency_hz: c.frequency_hz,
            onset: onset_text(c.onset),
            speed_ft_s: c.speed_ft_s,
            speed_m_s: c.speed_m_s,
        })
        .collect()
}

/// The m/s twin of a speed in ft/s, where it is finite.
fn m_s(ft_s: f64) -> Option<f64> {
    ft_s.is_finite().then_some(ft_s * FT)
}

impl Report {
    /// The `--json` object as its schema.
    pub fn schema(&self) -> ReportJson {
        let groups = self
            .groups
            .iter()
            .map(|g| {
                let c = &g.closed;
                let modes = |e: &ExactSpeeds| ModesJson {
                    body: speeds_json(&e.body),
                    wheelset: speeds_json(&e.wheelset),
                };
                let closed_form = ClosedFormJson {
                    eq10_frequency_hz: c.eq10_frequency_hz,
                    eq10_speed_ft_s: c.eq10_speed_ft_s,
                    eq10_speed_m_s: m_s(c.eq10_speed_ft_s),
                    eq12_limit_stiff_gravity_ft_s: c.eq12_limit_stiff_gravity_ft_s,
                    eq12_limit_stiff_gravity_m_s: m_s(c.eq12_limit_stiff_gravity_ft_s),
                    eq12_limit_stiff_suspension_ft_s: c.eq12_limit_stiff_suspension_ft_s,
                    eq12_limit_stiff_suspension_m_s: m_s(c.eq12_limit_stiff_suspension_ft_s),
                    eq13_damping_factor: c.eq13_damping_factor,
                    eq16_18_kappa0: speeds_json(&g.eq16_18),
                    eq21_min_damping_g: c.eq21_min_damping_g,
                    eq24_amplitude_ratio: c.eq24_amplitude_ratio,
                    eq31_speed_ft_s: c.eq31_speed_ft_s,
                    eq31_speed_m_s: m_s(c.eq31_speed_ft_s),
                    eq32_isolated_wheelset_ft_s: c.eq32_isolated_wheelset_ft_s,
                    eq32_isolated_wheelset_m_s: m_s(c.eq32_isolated_wheelset_ft_s),
                    eq32_speed_ft_s: c.eq32_speed_ft_s,
                    eq32_speed_m_s: m_s(c.eq32_speed_ft_s),
                    eq33_speed_ft_s: c.eq33_speed_ft_s,
                    eq33_speed_m_s: m_s(c.eq33_speed_ft_s),
                };
                let entry = GroupJson {
                    closed_form,
                    divergence: g.divergence.map(|d| DivergenceJson {
                        growth_rate_at_lowest_speed: d,
                        onset_speed_ft_s: 0.0,
                    }),
                    exact: ExactJson {
                        kappa0: modes(&g.exact[1]),
                        kappa1: modes(&g.exact[0]),
                    },
                };
                (g.group.name(), entry)
            })
            .collect();
        ReportJson {
            damping: self.damping.schema(self.units),
            groups,
            l_m: self.l_ft * FT,
            stiffness_ratio: self.stiffness_ratio,
            units: self.units.name(),
            v0_m_s: self.v0_ft_s * FT,
            vehicle: self.vehicle.clone(),
        }
    }

    /// The `--json` object (keys documented in the README).
    pub fn to_json(&self) -> Value {
        serde_json::to_value(self.schema()).expect("the report schema is JSON")
    }

    /// The table for people: speeds first in the report's units, then in the other.
    pub fn to_text(&self) -> String {
        let si = self.units == Units::Si;
        let (u1, u2) = if si { ("m/s", "ft/s") } else { ("ft/s", "m/s") };
        // a speed in ft/s, in the first unit
        let first = |ft_s: f64| if si { ft_s * FT } else { ft_s };
        let both = |c: &CriticalSpeed| {
            if si {
                (c.speed_m_s, c.speed_ft_s)
            } else {
                (c.speed_ft_s, c.speed_m_s)
            }
        };
        let mut o = String::new();
        let (v0, l) = if si {
            (
                format!("{} m/s", fmt_g(self.v0_ft_s * FT)),
                format!("{} m", fmt_g(self.l_ft * FT)),
            )
        } else {
            (
                format!("{} ft/s", fmt_g(self.v0_ft_s)),
                format!("{} ft", fmt_g(self.l_ft)),
            )
        };
        let _ = writeln!(
            o,
            "huntmap report: vehicle {} (V0 = {v0}, l = {l})",
            self.vehicle
        );
        let _ = writeln!(
            o,
            "suspension damping: {}",
            self.damping.describe(self.units)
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
            let (lo, hi) = (first(SEARCH_FT_S.0), first(SEARCH_FT_S.1));
            let _ = writeln!(
                o,
                "  exact critical speeds, {}, searched {}-{} {u1}:",
                self.damping.short(),
                fmt_g(lo),
                fmt_g(hi)
            );
            let _ = writeln!(
                o,
                "    {:<6} {:<9} {:>11} {:>11} {:>9}  as speed rises",
                "kappa",
                "mode",
                format!("speed {u1}"),
                format!("speed {u2}"),
                "freq Hz",
            );
            for e in &g.exact {
                for (mode, list) in [("body", &e.body), ("wheelset", &e.wheelset)] {
                    if list.is_empty() {
                        let _ = writeln!(o, "    {:<6} {:<9} {:>11}", fmt_g(e.kappa), mode, "none");
                    }
                    for s in list {
                        let (a, b) = both(s);
                        let _ = writeln!(
                            o,
                            "    {:<6} {:<9} {:>11.4} {:>11.4} {:>9.4}  {}",
                            fmt_g(e.kappa),
                            mode,
                            a,
                            b,
                            s.frequency_hz,
                            onset_text(s.onset)
                        );
                    }
                }
            }
            if let Some(d) = g.divergence {
                let _ = writeln!(
                    o,
                    "    divergence (a real root s > 0; D(0) = eps2 mu mu' alpha < 0 at every speed): unstable from zero speed on, growth rate {d:.4e} at {} {u1}",
                    fmt_g(lo)
                );
            }
            let _ = writeln!(
                o,
                "  the paper's closed forms, undamped (g = 0; approximations; eqs. 10-11 are exact at kappa = 0):"
            );
            let sp = |x: f64| cf::fmt_alpha_form(first(x), g.alpha, 4, &format!(" {u1}"));
            let mut rows: Vec<(String, String)> = vec![
                (
                    "eq. 10 body critical speed, kappa = 0".into(),
                    sp(c.eq10_speed_ft_s),
                ),
                (
                    "eq. 11 its frequency".into(),
                    format!("{:.4} Hz", c.eq10_frequency_hz),
                ),
                (
                    "eq. 12 limit, eps2 -> inf".into(),
                    sp(c.eq12_limit_stiff_suspension_ft_s),
                ),
                (
                    "eq. 12 limit, eps2~ -> inf".into(),
                    sp(c.eq12_limit_stiff_gravity_ft_s),
                ),
                (
                    "eq. 13 low-speed damping factor eta2/nu2".into(),
                    cf::fmt_alpha_form(c.eq13_damping_factor, g.alpha, 4, ""),
                ),
                (
                    "eq. 21 least g for stability at all speeds".into(),
                    if g.alpha <= 0.0 {
                        cf::NOT_DEFINED_ALPHA.to_string()
                    } else if c.eq21_min_damping_g.is_nan() {
                        "none (needs eps2~ > eps2)".to_string()
                    } else {
                        format!("{:.4}", c.eq21_min_damping_g)
                    },
                ),
                (
                    "eqs. 24-25 body/wheelset amplitude a6/a4".into(),
                    format!("{:.4}", c.eq24_amplitude_ratio),
                ),
                (
                    "eq. 31 body critical speed, kappa = 1".into(),
                    sp(c.eq31_speed_ft_s),
                ),
                (
                    "eq. 32 wheelset critical speed, kappa = 1".into(),
                    sp(c.eq32_speed_ft_s),
                ),
                (
                    "eq. 32 isolated wheelset (rho -> inf)".into(),
                    sp(c.eq32_isolated_wheelset_ft_s),
                ),
                (
                    "eq. 33 limit eps2 -> inf, kappa = 1".into(),
                    sp(c.eq33_speed_ft_s),
                ),
            ];
            if let Damping::Hysteretic { g: loss } = self.damping {
                let list = if g.eq16_18.is_empty() {
                    "none in the searched range".to_string()
                } else {
                    g.eq16_18
                        .iter()
                        .map(|s| format!("{:.4} {u1} ({})", both(s).0, onset_text(s.onset)))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                rows.push((
                    format!("eqs. 16-18 at g = {}, kappa = 0 (exact)", fmt_g(loss)),
                    list,
                ));
            }
            for (what, val) in rows {
                let _ = writeln!(o, "    {what:<44} {val}");
            }
            // exact against approximate, side by side, like with like
            let _ = writeln!(o, "  exact against closed form:");
            let compare =
                |o: &mut String, what: &str, exact: Option<&CriticalSpeed>, approx_ft_s: f64| {
                    let approx = first(approx_ft_s);
                    match exact {
                        Some(s) if g.alpha > 0.0 => {
                            let x = both(s).0;
                            let _ = writeln!(
                                o,
                                "    {what:<44} {x:.4} / {approx:.4} {u1} ({:+.2} %)",
                                100.0 * (approx - x) / x
                            );
                        }
                        Some(s) => {
                            let x = both(s).0;
                            let na = cf::NOT_DEFINED_ALPHA;
                            let _ = writeln!(o, "    {what:<44} {x:.4} / {na}");
                        }
                        None if g.alpha <= 0.0 => {
                            let na = cf::NOT_DEFINED_ALPHA;
                            let _ = writeln!(o, "    {what:<44} none / {na}");
                        }
                        None => {
                            let _ = writeln!(o, "    {what:<44} none / {approx:.4} {u1}");
                        }
                    }
                };
            match self.damping {
                Damping::None => {
                    compare(
                        &mut o,
                        "body, kappa = 0: exact / eq. 10",
                        g.exact[1].body.first(),
                        c.eq10_speed_ft_s,
                    );
                    compare(
                        &mut o,
                        "body, kappa = 1: exact / eq. 31",
                        g.exact[0].body.first(),
                        c.eq31_speed_ft_s,
                    );
                    compare(
                        &mut o,
                        "wheelset, kappa = 1: exact / eq. 32",
                        g.exact[0].wheelset.first(),
                        c.eq32_speed_ft_s,
                    );
                }
                Damping::Hysteretic { .. } => {
                    let n = g.exact[1].body.len().max(g.eq16_18.len());
                    if n == 0 {
                        let _ = writeln!(
                            o,
                            "    {:<44} none / none",
                            "body, kappa = 0: exact / eqs. 16-18"
                        );
                    }
                    for i in 0..n {
                        let approx = g.eq16_18.get(i).map_or(f64::NAN, |s| s.speed_ft_s);
                        compare(
                            &mut o,
                            &format!("body, kappa = 0: exact / eqs. 16-18, #{}", i + 1),
                            g.exact[1].body.get(i),
                            approx,
                        );
                    }
                    let _ = writeln!(
                        o,
                        "    (eqs. 10, 31 and 32 are undamped: not compared with the damped exact speeds)"
                    );
                }
                Damping::Viscous { .. } => {
                    let _ = writeln!(
                        o,
                        "    the paper has no closed form with a viscous damper; the closed forms above are the undamped vehicle's"
                    );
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
