//! Plausibility warnings: values outside the range of any real railway vehicle
//! (the usual sign of a unit slip), accepted, one line each.

use crate::model::{Dimensional, NonDim, Units};
use toml::Table;

/// Largest plausible hysteretic loss factor of a real suspension.
pub const G_PLAUSIBLE: f64 = 2.0;
/// Standard gravity, m/s^2.
pub(crate) const GRAVITY: f64 = 9.806_65;

/// Plausible half contact-point spacing l0, m, and why.
pub(crate) const HALF_GAUGE_M: ((f64, f64), &str) = (
    (0.25, 1.0),
    "half the contact-point spacing is 0.3-0.85 m on gauges of 600-1676 mm",
);
/// Plausible rolling radius r0, m, and why.
pub(crate) const ROLLING_RADIUS_M: ((f64, f64), &str) = (
    (0.1, 1.0),
    "rolling radii of railway wheels are 0.15-0.65 m",
);
/// Plausible creep coefficient of one contact over the axle load.
pub(crate) const CREEP_PER_AXLE_LOAD: (f64, f64) = (10.0, 5000.0);

/// Symbols of length, force and mass in `units`.
pub(crate) fn unit_symbols(units: Units) -> (&'static str, &'static str, &'static str) {
    match units {
        Units::Imperial => ("ft", "lbf", "slug"),
        Units::Si => ("m", "N", "kg"),
    }
}

/// What a file's `units` wants, for warnings of a unit slip.
pub(crate) fn units_hint(units: Units) -> &'static str {
    match units {
        Units::Si => "units = \"si\" wants kg, m, N, s",
        Units::Imperial => "units = \"imperial\" wants slug, ft, lbf, s",
    }
}

/// A value in the file's units with its SI value beside it (imperial files).
pub(crate) fn shown(x: f64, si: f64, unit: &str, si_unit: &str, units: Units) -> String {
    match units {
        Units::Si => format!("{} {si_unit}", short(x)),
        Units::Imperial => format!("{} {unit} ({} {si_unit})", short(x), short(si)),
    }
}

/// Six significant figures, for warnings.
pub(crate) fn short(x: f64) -> String {
    let s = format!("{x:.5e}");
    match s.parse::<f64>() {
        Ok(y) if (1e-3..1e6).contains(&y.abs()) => {
            let t = format!("{y:.6}");
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        }
        _ => format!("{x:.3e}"),
    }
}

/// Plausibility of a dimensional vehicle: every value against the range of real
/// railway vehicles (in SI), the usual sign of a unit slip (tonnes for kg, mm for m,
/// MN for N). One line per field.
pub(super) fn dimensional_warnings(context: &str, d: &Dimensional, t: &Table) -> Vec<String> {
    let (len, force, mass) = d.units.si_per_unit();
    let u = d.units;
    let (lu, fu, mu) = unit_symbols(u);
    let units_hint = units_hint(u);
    let mut w = Vec::new();
    let mut out = |field: &str, what: String| {
        w.push(format!("{context}: field `dimensional.{field}`: {what}"));
    };
    let range = |x: f64, (lo, hi): (f64, f64)| !(lo..=hi).contains(&x);
    // lengths, in m
    let lengths: [(&str, f64, (f64, f64), &str); 4] = [
        ("l", d.l, HALF_GAUGE_M.0, HALF_GAUGE_M.1),
        ("r0", d.r0, ROLLING_RADIUS_M.0, ROLLING_RADIUS_M.1),
        (
            "R_rail",
            d.r_rail,
            (0.01, 2.0),
            "rail head radii are 0.01-2 m",
        ),
        (
            "R",
            d.r_wheel,
            (0.01, f64::INFINITY),
            "wheel tread radii are above 0.01 m",
        ),
    ];
    for (field, x, r, why) in lengths {
        if range(x * len, r) {
            out(
                field,
                format!(
                    "{} is outside the range of any real railway ({why}); lengths in mm? ({units_hint})",
                    shown(x, x * len, lu, "m", u)
                ),
            );
        }
    }
    let wheelbase = 2.0 * d.h * d.l * len;
    if range(wheelbase, (1.0, 30.0)) {
        let field = if t.contains_key("wheelbase") {
            "wheelbase"
        } else {
            "h"
        };
        out(
            field,
            format!(
                "the wheelbase 2 h l = {} is outside 1-30 m, the range of real vehicles and bogies",
                shown(2.0 * d.h * d.l, wheelbase, lu, "m", u)
            ),
        );
    }
    let (m, m_body) = (d.m * mass, d.m_body * mass);
    if range(m, (200.0, 5000.0)) {
        out(
            "m",
            format!(
                "the wheelset mass {} is outside 200-5000 kg, the range of real wheelsets; masses in tonnes? ({units_hint})",
                shown(d.m, m, mu, "kg", u)
            ),
        );
    }
    if range(m_body, (300.0, 200_000.0)) {
        out(
            "m_body",
            format!(
                "the body mass {} is outside 300-200000 kg, the range of real vehicle bodies; masses in tonnes? ({units_hint})",
                shown(d.m_body, m_body, mu, "kg", u)
            ),
        );
    }
    let weight = (m + 0.5 * m_body) * GRAVITY;
    let w_si = d.w * force;
    if range(w_si / weight, (0.5, 2.0)) {
        out(
            "W",
            format!(
                "the axle load {} is {} times the weight per axle of the masses, (m + m_body/2) x 9.81 m/s^2 = {} N; check the units of W, m and m_body ({units_hint})",
                shown(d.w, w_si, fu, "N", u),
                short(w_si / weight),
                short(weight)
            ),
        );
    }
    for (field, f) in [("f", d.f), ("f_lat", d.f_lat)] {
        let ratio = f * force / w_si;
        if range(ratio, CREEP_PER_AXLE_LOAD) {
            out(
                field,
                format!(
                    "the creep coefficient {} is {} times the axle load; real wheelsets have 10-5000 (about 1e7 N at a 100 kN axle load); forces in kN or MN? ({units_hint})",
                    shown(f, f * force, fu, "N", u),
                    short(ratio)
                ),
            );
        }
    }
    if d.k2 > 0.0 {
        // the body lateral mode on the four springs of two wheelsets
        let k2 = d.k2 * force / len;
        let hz = (4.0 * k2 / m_body).sqrt() / (2.0 * std::f64::consts::PI);
        if range(hz, (0.1, 20.0)) {
            out(
                "k2",
                format!(
                    "the lateral stiffness {} puts the body on its suspension at {} Hz, outside the 0.1-20 Hz of real vehicles; stiffness in kN/m or MN/m? ({units_hint})",
                    shown(d.k2, k2, &format!("{fu}/{lu}"), "N/m", u),
                    short(hz)
                ),
            );
        }
        if d.c2 > 0.0 {
            let c2 = d.c2 * force / len;
            let zeta = c2 / (k2 * m_body).sqrt();
            if range(zeta, (1e-3, 5.0)) {
                out(
                    "c2",
                    format!(
                        "the damper {} gives the body on its suspension a damping ratio of {}, outside the 0.001-5 of real vehicles ({units_hint})",
                        shown(d.c2, c2, &format!("{fu} s/{lu}"), "N s/m", u),
                        short(zeta)
                    ),
                );
            }
        }
    }
    let j = d.c / (d.m * d.l * d.l);
    if range(j, (0.1, 10.0)) {
        out(
            "C",
            format!(
                "the wheelset yaw inertia group C/(m l^2) = {} is outside the 0.1-10 of real wheelsets ({units_hint})",
                short(j)
            ),
        );
    }
    let gyration = (d.c_body / d.m_body).sqrt() * len;
    if range(gyration, (0.3, 30.0)) {
        out(
            "C_body",
            format!(
                "the body's yaw radius of gyration sqrt(C_body/m_body) = {} m is outside the 0.3-30 m of real bodies ({units_hint})",
                short(gyration)
            ),
        );
    }
    let lambda = d.lambda();
    if lambda.abs() > 1.0 {
        let field = if t.contains_key("conicity") {
            "conicity"
        } else {
            "delta0"
        };
        out(
            field,
            format!(
                "the effective conicity lambda = R delta0/(R - R') = {} is outside the 0-1 of real wheel profiles (worn wheels reach about 0.6)",
                short(lambda)
            ),
        );
    }
    w
}

/// Plausibility of a non-dimensional vehicle: the groups that do not depend on the
/// reference speed, against real vehicles'.
pub(super) fn nondimensional_warnings(context: &str, nd: &NonDim) -> Vec<String> {
    let mut w = Vec::new();
    for (field, x, (lo, hi), what) in [
        (
            "rho",
            nd.rho,
            (0.2, 200.0),
            "the body/wheelset mass ratio m'/m",
        ),
        ("j", nd.j, (0.1, 10.0), "the wheelset yaw inertia C/(m l^2)"),
        (
            "h",
            nd.h,
            (0.6, 60.0),
            "the wheelbase factor (wheelbase 2 h l)",
        ),
    ] {
        if !(lo..=hi).contains(&x) {
            w.push(format!(
                "{context}: field `nondimensional.{field}`: {what} = {} is outside the {lo}-{hi} of real vehicles",
                short(x)
            ));
        }
    }
    if nd.alpha.abs() > 3.0 {
        w.push(format!(
            "{context}: field `nondimensional.alpha`: the conicity group lambda l/r0 = {} is outside the 0-3 of real wheelsets",
            short(nd.alpha)
        ));
    }
    w
}
