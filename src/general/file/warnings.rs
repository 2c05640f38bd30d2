//! Plausibility warnings for vehicles of members and elements: values outside
//! the range of any real railway vehicle (the usual sign of a unit slip: tonnes
//! for kg, mm for m, kN for N), accepted, one line each. The ranges are those of
//! the 3 x 3 model's file (`crate::vehicle::warnings`) where the quantity is the
//! same; the element frequencies are new here.

use super::{Direction, ElementKind, GeneralVehicle};
use crate::vehicle::{
    short_number as short, unit_symbols, units_hint, CREEP_PER_AXLE_LOAD, GRAVITY, G_PLAUSIBLE,
    HALF_GAUGE_M, ROLLING_RADIUS_M,
};

/// One line per implausible field of `v`, each naming `context` and the field.
pub fn plausibility(v: &GeneralVehicle, context: &str) -> Vec<String> {
    let (len, force, mass) = v.units.si_per_unit();
    let (lu, fu, mu) = unit_symbols(v.units);
    let hint = units_hint(v.units);
    // a value in the file's units with its SI value beside it (imperial files)
    let shown = |x: f64, si: f64, unit: &str, si_unit: &str| {
        crate::vehicle::shown(x, si, unit, si_unit, v.units)
    };
    let outside = |x: f64, (lo, hi): (f64, f64)| !(lo..=hi).contains(&x);
    let mut w = Vec::new();
    let mut out = |table: &str, name: &str, field: &str, what: String| {
        w.push(format!("{context}: field `{table}.{name}.{field}`: {what}"));
    };
    let wheelsets = v.members.iter().filter(|m| m.contact.is_some()).count();
    let total_mass: f64 = v.members.iter().map(|m| m.mass).sum::<f64>() * mass;
    // the weight each wheelset carries, were the masses spread evenly
    let axle_load = total_mass * GRAVITY / wheelsets.max(1) as f64;
    for m in &v.members {
        let (table, (lo, hi), what) = match m.contact {
            Some(_) => ("wheelset", (200.0, 5000.0), "real wheelsets"),
            None => ("body", (100.0, 200_000.0), "real bodies and bogie frames"),
        };
        let n = m.name.as_str();
        if m.mass > 0.0 && outside(m.mass * mass, (lo, hi)) {
            out(
                table,
                n,
                "mass",
                format!(
                    "{} is outside {lo}-{hi} kg, the range of {what}; masses in tonnes? ({hint})",
                    shown(m.mass, m.mass * mass, mu, "kg")
                ),
            );
        }
        if m.mass > 0.0 && m.yaw_inertia > 0.0 {
            let gyration = (m.yaw_inertia / m.mass).sqrt() * len;
            if outside(gyration, (0.2, 30.0)) {
                out(
                    table,
                    n,
                    "yaw_inertia",
                    format!(
                        "the yaw radius of gyration sqrt(yaw_inertia/mass) = {} m is outside the 0.2-30 m of {what} ({hint})",
                        short(gyration)
                    ),
                );
            }
        }
        if outside(m.x.abs() * len, (0.0, 50.0)) {
            out(
                table,
                n,
                "x",
                format!(
                    "{} is more than 50 m from the vehicle's origin; lengths in mm? ({hint})",
                    shown(m.x, m.x * len, lu, "m")
                ),
            );
        }
        let Some(c) = &m.contact else { continue };
        for (field, x, (lo, hi), why) in [
            (
                "rolling_radius",
                c.rolling_radius,
                ROLLING_RADIUS_M.0,
                ROLLING_RADIUS_M.1,
            ),
            ("half_gauge", c.half_gauge, HALF_GAUGE_M.0, HALF_GAUGE_M.1),
        ] {
            if outside(x * len, (lo, hi)) {
                out(
                    table,
                    n,
                    field,
                    format!(
                        "{} is outside the range of any real railway ({why}); lengths in mm? ({hint})",
                        shown(x, x * len, lu, "m")
                    ),
                );
            }
        }
        if !(0.0..=1.0).contains(&c.conicity) {
            out(
                table,
                n,
                "conicity",
                format!(
                    "the effective conicity {} is outside the 0-1 of real wheel profiles (worn wheels reach about 0.6)",
                    short(c.conicity)
                ),
            );
        }
        if axle_load > 0.0 {
            for (field, f) in [("f11", c.f11), ("f22", c.f22)] {
                let ratio = f * force / axle_load;
                if outside(ratio, CREEP_PER_AXLE_LOAD) {
                    out(
                        table,
                        n,
                        field,
                        format!(
                            "the creep coefficient {} is {} times the weight per wheelset of the vehicle's masses ({} N); real wheelsets have 10-5000 (about 1e7 N at a 100 kN axle load); forces in kN or MN, or masses in tonnes? ({hint})",
                            shown(f, f * force, fu, "N"),
                            short(ratio),
                            short(axle_load)
                        ),
                    );
                }
            }
        }
    }
    for e in &v.elements {
        let table = e.kind.name();
        let n = e.name.as_str();
        if e.direction != Direction::Yaw {
            for (i, (x, lim)) in [(e.at.0, 50.0), (e.at.1, 5.0)].into_iter().enumerate() {
                if x.abs() * len > lim {
                    out(
                        table,
                        n,
                        "at",
                        format!(
                            "the attachment point's {} = {} is more than {lim} m from the vehicle's axis; lengths in mm? ({hint})",
                            ["x", "y"][i],
                            shown(x, x * len, lu, "m")
                        ),
                    );
                }
            }
        }
        if e.direction == Direction::Longitudinal && e.at.1 == 0.0 {
            out(
                table,
                n,
                "at",
                "a longitudinal element on the centre line (y = 0) acts on nothing: it stretches by -y psi = 0 (put it at the axlebox, e.g. y = 1 m, mirrored)".to_string(),
            );
        }
        if e.kind == ElementKind::Spring {
            if e.loss_factor > G_PLAUSIBLE {
                out(
                    table,
                    n,
                    "loss_factor",
                    format!(
                        "the loss factor {} is above any real suspension's (0-{G_PLAUSIBLE}); it is a fraction, not a percentage (30 % is 0.3)",
                        short(e.loss_factor)
                    ),
                );
            }
            let pair = if e.mirrored { 2.0 } else { 1.0 };
            if let Some(hz) = frequency(v, e.a, e.b, e.direction, e.at.1, pair * e.value) {
                let hz = hz * (force / (mass * len)).sqrt();
                if outside(hz, (0.05, 500.0)) {
                    let (su, si_u) = match e.direction {
                        Direction::Yaw => (format!("{fu} {lu}/rad"), "N m/rad"),
                        _ => (format!("{fu}/{lu}"), "N/m"),
                    };
                    let si = match e.direction {
                        Direction::Yaw => e.value * force * len,
                        _ => e.value * force / len,
                    };
                    out(
                        table,
                        n,
                        "stiffness",
                        format!(
                            "{} alone would make its members oscillate at {} Hz, outside the 0.05-500 Hz of real suspensions; stiffness in MN/m or kN/m? ({hint})",
                            shown(e.value, si, &su, si_u),
                            short(hz)
                        ),
                    );
                }
            }
        }
    }
    w
}

/// The frequency (in the file's units: Hz once multiplied by
/// sqrt(force/(mass length)) of the units, as the caller does) of the two
/// members an element joins, or of one member on the track, on that element
/// alone (both of a mirrored pair): sqrt(k (1/m_a + 1/m_b))/(2 pi) with the masses (lateral) or yaw
/// inertias (yaw; longitudinal at y, whose stiffness acts in yaw as k y^2).
/// `None` where a member's mass or inertia is 0 (a first-order coordinate) or
/// the element does not act (longitudinal at y = 0, zero stiffness).
fn frequency(
    v: &GeneralVehicle,
    a: usize,
    b: Option<usize>,
    direction: Direction,
    y: f64,
    k: f64,
) -> Option<f64> {
    let arm = match direction {
        Direction::Longitudinal => y.abs(),
        _ => 1.0,
    };
    let inverse = inverse_inertia(v, a, b, direction)?;
    // square roots first: a stiffness of 1e308 gives a frequency, not inf
    (k > 0.0 && arm > 0.0).then(|| k.sqrt() * arm * inverse.sqrt() / (2.0 * std::f64::consts::PI))
}

/// 1/m_a + 1/m_b of the members an element joins (masses for a lateral
/// element, yaw inertias otherwise; one member on the track alone), in the
/// file's units; `None` where one is 0 (a first-order coordinate).
fn inverse_inertia(
    v: &GeneralVehicle,
    a: usize,
    b: Option<usize>,
    direction: Direction,
) -> Option<f64> {
    let mut inverse = 0.0;
    for m in std::iter::once(a).chain(b).map(|i| &v.members[i]) {
        let i = match direction {
            Direction::Lateral => m.mass,
            Direction::Yaw | Direction::Longitudinal => m.yaw_inertia,
        };
        if i <= 0.0 {
            return None;
        }
        inverse += 1.0 / i;
    }
    Some(inverse)
}

/// The largest |s|, 1/s, that one element (or a wheelset's creep coupling)
/// may give its members alone: the f64 eigenvalues of a state matrix holding
/// a rate R carry rounding of about eps R, which moves the critical speeds by
/// some 4e-16 R relative (measured: a body of 1e-7, 1e-8 and 3e-9 kg on the
/// two-axle wagon's 1e4 N s/m dampers, R = 2e11 to 7e12 1/s, moved its 65.3391
/// m/s of the massless limit by 8e-5, 8e-4 and 2.7e-3 relative; 1e-12 kg read
/// it stable over 1-500 m/s). At 1e8 1/s (an oscillation at 1.6e7 Hz) that is
/// below 1e-7 relative, and no suspension comes near it (the plausibility
/// warning starts at 500 Hz).
pub const MAX_RATE_PER_S: f64 = 1e8;

/// The element, or wheelset's creep coupling, whose rate alone (1/s) is the
/// largest: (rate, the field to blame, its value, what gives the rate).
fn largest_term(v: &GeneralVehicle) -> Option<(f64, String, f64, String)> {
    let (len, force, mass) = v.units.si_per_unit();
    // sqrt(k/m) of the file's units in 1/s
    let to_si = (force / (mass * len)).sqrt();
    let two_pi = 2.0 * std::f64::consts::PI;
    let big = |x: f64| {
        if x.is_finite() {
            short(x)
        } else {
            format!("more than {}", short(f64::MAX))
        }
    };
    let members = |e: &super::Element| {
        std::iter::once(e.a)
            .chain(e.b)
            .map(|i| {
                let m = &v.members[i];
                let i = match e.direction {
                    Direction::Lateral => format!("mass {}", short(m.mass)),
                    _ => format!("yaw_inertia {}", short(m.yaw_inertia)),
                };
                format!("{} ({i})", m.name)
            })
            .collect::<Vec<_>>()
            .join(" and ")
    };
    // the element (or wheelset) of the largest rate
    let mut worst: Option<(f64, String, f64, String)> = None;
    let mut consider = |rate: f64, field: String, value: f64, what: String| {
        if worst.as_ref().is_none_or(|w| !(rate <= w.0)) {
            worst = Some((rate, field, value, what));
        }
    };
    for e in &v.elements {
        let table = e.kind.name();
        let pair = if e.mirrored { 2.0 } else { 1.0 };
        match e.kind {
            ElementKind::Spring => {
                // a hysteretic spring's complex stiffness k (1 + i g), of a
                // pair 2 k: the factors' square roots taken apart (no
                // overflow at 1e308)
                if let Some(hz) = frequency(v, e.a, e.b, e.direction, e.at.1, e.value) {
                    let hz = hz * (pair * 1f64.hypot(e.loss_factor)).sqrt() * to_si;
                    // a loss factor above any real suspension's is to blame
                    let (field, value) = if e.loss_factor > G_PLAUSIBLE {
                        ("loss_factor", e.loss_factor)
                    } else {
                        ("stiffness", e.value)
                    };
                    consider(
                        two_pi * hz,
                        format!("{table}.{}.{field}", e.name),
                        value,
                        format!(
                            "with {} it alone is an oscillation at {} Hz, |s| = {} 1/s",
                            members(e),
                            big(hz),
                            big(two_pi * hz)
                        ),
                    );
                }
            }
            ElementKind::Damper => {
                // the decay rate c (1/m_a + 1/m_b) of the members on the
                // damper alone, as a frequency rate/(2 pi)
                if let Some(inverse) = inverse_inertia(v, e.a, e.b, e.direction) {
                    let c = pair
                        * e.value
                        * match e.direction {
                            Direction::Longitudinal => e.at.1 * e.at.1,
                            _ => 1.0,
                        };
                    let rate = c * inverse * to_si * to_si;
                    consider(
                        rate,
                        format!("{table}.{}.damping", e.name),
                        e.value,
                        format!(
                            "with {} it alone is a decay at {} 1/s",
                            members(e),
                            big(rate)
                        ),
                    );
                }
            }
        }
    }
    for m in &v.members {
        let Some(c) = &m.contact else { continue };
        if m.mass <= 0.0 || m.yaw_inertia <= 0.0 {
            continue;
        }
        // the creep coupling of lateral and yaw: y'' ~ (2 f22/m) psi,
        // psi'' ~ -(2 f11 lambda l0/(r0 I)) y, so w^4 is their product
        let (m_si, i_si) = (m.mass * mass, m.yaw_inertia * mass * len * len);
        // fourth roots of each factor first: no overflow at 1e300
        let w: f64 = [
            4.0,
            c.f22 * force,
            1.0 / m_si,
            c.f11 * force,
            c.conicity.abs(),
            c.half_gauge,
            1.0 / c.rolling_radius,
            1.0 / i_si,
        ]
        .iter()
        .map(|x| x.sqrt().sqrt())
        .product();
        if w > 0.0 {
            // the factor furthest above a real wheelset's (f 1e7 N, conicity
            // 0.2, l0 0.75 m, r0 0.45 m, 1250 kg, 700 kg m^2)
            let (field, value, _) = [
                ("f11", c.f11, c.f11 * force / 1e7),
                ("f22", c.f22, c.f22 * force / 1e7),
                ("conicity", c.conicity, c.conicity.abs() / 0.2),
                ("half_gauge", c.half_gauge, c.half_gauge * len / 0.75),
                (
                    "rolling_radius",
                    c.rolling_radius,
                    0.45 / (c.rolling_radius * len),
                ),
                ("mass", m.mass, 1250.0 / m_si),
                ("yaw_inertia", m.yaw_inertia, 700.0 / i_si),
            ]
            .into_iter()
            .max_by(|a, b| a.2.total_cmp(&b.2))
            .expect("seven factors");
            consider(
                w,
                format!("wheelset.{}.{field}", m.name),
                value,
                format!(
                    "its creep forces couple lateral and yaw at |s| = {} 1/s (((2 f22/mass) (2 f11 conicity half_gauge/(rolling_radius yaw_inertia)))^(1/4))",
                    big(w)
                ),
            );
        }
    }
    worst
}

/// Refuses a vehicle of members where an element or a wheelset's creep
/// coupling alone gives its members an eigenvalue above [`MAX_RATE_PER_S`] (a
/// mass or inertia next to zero, a stiffness, damping or loss factor of 1e20,
/// a unit slip of many orders), naming the element's (or wheelset's) field,
/// the rate and the members. `context` names the file (or the grid corner
/// that set the values). The terms it does not see one by one (a lateral
/// element's lever arm in yaw, the creep damping 2 f/V, a first-order
/// coordinate's K/C) are bounded at the speeds computed, by [`check_rates`].
pub fn numerical_limits(v: &GeneralVehicle, context: &str) -> crate::Result<()> {
    match largest_term(v) {
        Some((rate, field, value, what)) if !(rate <= MAX_RATE_PER_S) => Err(crate::Error::invalid(
            context,
            field,
            short(value),
            format!(
                "{what}, above the {} 1/s beyond which f64 rounding moves the critical speeds by more than about 1e-7 relative; a mass or inertia next to zero, a value many orders too large, or a unit slip? (a mass or inertia of 0 makes the coordinate first-order, the massless limit)",
                short(MAX_RATE_PER_S)
            ),
        )),
        _ => Ok(()),
    }
}

/// Refuses a vehicle of members whose state matrix at `speed` (in the file's
/// length unit per second) has an eigenvalue above [`MAX_RATE_PER_S`]: every
/// term at once, the creep damping 2 f/V of that speed, lever arms and
/// first-order coordinates included. The callers give the lowest speed a run
/// computes at (creep damping grows as 1/V; the other terms do not depend on
/// speed) and every grid corner. `context` names the place.
pub fn check_rates(v: &GeneralVehicle, speed: f64, context: &str) -> crate::Result<()> {
    let sm = super::super::assemble::real_state_matrix(v, speed)?;
    check_rates_of(v, &sm, speed, context)
}

/// [`check_rates`] of the state matrix `sm` of `v` at `speed`, where the
/// caller has built it already.
pub fn check_rates_of(
    v: &GeneralVehicle,
    sm: &super::super::assemble::StateMatrix<f64>,
    speed: f64,
    context: &str,
) -> crate::Result<()> {
    if sm.a.nrows() == 0 || sm.a.iter().any(|x| !x.is_finite()) {
        return Ok(());
    }
    // the largest |s|; where the eigenvalues are not found, the balanced
    // matrix's largest row sum, a bound of it
    let rate = match super::super::eigen::real_eigenvalues(&sm.a, "rate check") {
        Ok(s) => s.iter().map(|s| s.norm()).fold(0.0, f64::max),
        Err(_) => {
            let mut a = sm.a.clone();
            super::super::eigen::balance(&mut a);
            a.row_iter()
                .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
                .fold(0.0, f64::max)
        }
    };
    // in 1/s (the time unit is the second in either unit system)
    if rate <= MAX_RATE_PER_S {
        return Ok(());
    }
    let unit = v.units.speed_unit();
    let term = match largest_term(v) {
        Some((r, field, _, what)) if r > 1e-3 * rate => {
            format!("; the largest single term: field `{field}`: {what}")
        }
        _ => String::new(),
    };
    Err(crate::Error::Request(format!(
        "{context}: at {} {unit} the state matrix has an eigenvalue of {} 1/s, above the {} 1/s beyond which f64 rounding moves the critical speeds by more than about 1e-7 relative (a mass, inertia or damper next to zero, a stiffness or creep coefficient many orders too large, or a speed too low for the creep forces, whose damping grows as 1/V){term}",
        crate::error::num(speed),
        short(rate),
        short(MAX_RATE_PER_S)
    )))
}
