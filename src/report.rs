//! `huntmap report`: exact critical speeds beside the paper's closed forms.

use crate::closed_form as cf;
use crate::critical::{critical_values, Sweep};
use crate::error::Result;
use crate::model::{Group, Param, Units, Vehicle, FT};
use crate::modes::ModeSel;
use serde_json::Value;

mod json;
mod text;

pub use json::{
    ClosedFormJson, DampingJson, DivergenceJson, ExactJson, GroupJson, ModesJson, ReportJson,
    SpeedJson,
};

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
        // the frequency of eq. 10's speed, and eq. 21's least damping of the
        // body's hunting: neither is defined where eq. 10 is not (alpha <= 0)
        eq10_frequency_hz: if p.alpha > 0.0 {
            vehicle.hz(cf::eq11_frequency(&p))
        } else {
            f64::NAN
        },
        eq12_limit_stiff_suspension_ft_s: ft(cf::eq12_limit_stiff_suspension(&p)),
        eq12_limit_stiff_gravity_ft_s: ft(cf::eq12_limit_stiff_gravity(&p)),
        eq13_damping_factor: cf::eq13_damping_factor(&p),
        eq21_min_damping_g: cf::eq21_min_damping(&p)
            .filter(|_| p.alpha > 0.0)
            .unwrap_or(f64::NAN),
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

/// A number without trailing zeros.
fn fmt_g(x: f64) -> String {
    let s = format!("{x:.6}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}
