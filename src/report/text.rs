//! The report's table for people ([`Report::to_text`]).

use super::{fmt_g, onset_text, CriticalSpeed, Damping, Report, SEARCH_FT_S};
use crate::closed_form as cf;
use crate::model::{Units, FT};
use std::fmt::Write;

impl Report {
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
        let r = self.stiffness_ratio;
        if r.is_nan() {
            let _ = writeln!(
                o,
                "stiffness ratio eps2~/eps2: undefined (eps2 = eps2~ = 0: no lateral stiffness, suspension or gravitational)"
            );
        } else {
            let _ = writeln!(o, "stiffness ratio eps2~/eps2 = {r:.4}");
        }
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
                    cf::fmt_alpha_form(c.eq10_frequency_hz, g.alpha, 4, " Hz"),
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
                        cf::not_defined(g.alpha).to_string()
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
                            let na = cf::not_defined(g.alpha);
                            let _ = writeln!(o, "    {what:<44} {x:.4} / {na}");
                        }
                        None if g.alpha <= 0.0 => {
                            let na = cf::not_defined(g.alpha);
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
