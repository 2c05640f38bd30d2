//! The report's `--json` schema ([`Report::schema`], [`Report::to_json`]).

use super::{onset_text, CriticalSpeed, ExactSpeeds, Report};
use crate::model::FT;
use serde::Serialize;
use serde_json::Value;
use std::collections::BTreeMap;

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

/// The closed forms; every `_ft_s` speed has its `_m_s` twin (both `null` where
/// the speed is not defined).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ClosedFormJson {
    pub eq10_frequency_hz: f64,
    pub eq10_speed_ft_s: f64,
    pub eq10_speed_m_s: Option<f64>,
    pub eq12_limit_stiff_gravity_ft_s: f64,
    pub eq12_limit_stiff_gravity_m_s: Option<f64>,
    pub eq12_limit_stiff_suspension_ft_s: f64,
    pub eq12_limit_stiff_suspension_m_s: Option<f64>,
    pub eq13_damping_factor: f64,
    pub eq16_18_kappa0: Vec<SpeedJson>,
    /// null where eq. 21 has no solution.
    pub eq21_min_damping_g: f64,
    pub eq24_amplitude_ratio: f64,
    pub eq31_speed_ft_s: f64,
    pub eq31_speed_m_s: Option<f64>,
    pub eq32_isolated_wheelset_ft_s: f64,
    pub eq32_isolated_wheelset_m_s: Option<f64>,
    pub eq32_speed_ft_s: f64,
    pub eq32_speed_m_s: Option<f64>,
    pub eq33_speed_ft_s: f64,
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
}
