//! The paper's closed forms (docs/MODEL.md §4), as the paper gives them.
//!
//! Most of these are APPROXIMATIONS (low-speed quartic, kinematic wavelength,
//! j^2 nu^2 << mu^2/v^2); they differ from the exact roots by a few per cent. Eqs.
//! 16-18 are exact for kappa = 0. Every function takes the parameters of one mode
//! group: with `rho_b` = rho it is the lateral result, with sigma/h^2 its yaw twin.
//! Speeds are non-dimensional (v = V/V0), frequencies non-dimensional (nu).

use crate::model::Params;

/// r = eps2~/eps2.
pub fn stiffness_ratio(p: &Params) -> f64 {
    p.eps2g / p.eps2
}

fn eps2bar(p: &Params) -> f64 {
    p.eps2 + p.eps2g
}

/// Eq. 8 (kappa = 0, g = 0, approximation): the low-speed quartic
/// p4 s^4 + p3 s^3 + p2 s^2 + p1 s + p0, coefficients [p0, .., p4].
pub fn eq8_low_speed_quartic(p: &Params) -> [f64; 5] {
    let v = p.v;
    [
        p.alpha * v * v,
        v * p.eps2g / p.mu_lat,
        1.0 + p.alpha * p.rho_b * v * v / (2.0 * p.eps2),
        p.rho_b * v * eps2bar(p) / (2.0 * p.mu_lat * p.eps2),
        p.rho_b / (2.0 * p.eps2),
    ]
}

/// Eq. 9 (approximation): the factorised low-speed roots, (eta1, nu1^2) of the body
/// constituent and (eta2, nu2^2) of the wheelset constituent, s = -eta +- i nu.
pub fn eq9_factors(p: &Params) -> ((f64, f64), (f64, f64)) {
    let v = p.v;
    let eta1 = v * eps2bar(p) / (2.0 * p.mu_lat);
    let nu1_sq = 2.0 * p.eps2 / p.rho_b;
    let eta2 = (v * p.eps2g / (2.0 * p.mu_lat))
        * (1.0 - p.alpha * v * v * p.rho_b * eps2bar(p) / (2.0 * p.eps2 * p.eps2g));
    let nu2_sq = p.alpha * v * v;
    ((eta1, nu1_sq), (eta2, nu2_sq))
}

/// Eq. 10: body-instability critical speed, v_c^2 = 2 eps2 eps2~/(alpha rho eps2bar).
pub fn eq10_speed(p: &Params) -> f64 {
    (2.0 * p.eps2 * p.eps2g / (p.alpha * p.rho_b * eps2bar(p))).sqrt()
}

/// Eq. 11: its frequency, nu_c^2 = 2 eps2 eps2~/(rho eps2bar).
pub fn eq11_frequency(p: &Params) -> f64 {
    (2.0 * p.eps2 * p.eps2g / (p.rho_b * eps2bar(p))).sqrt()
}

/// Eq. 12, eps2 -> infinity: v_c^2 -> 2 eps2~/(rho alpha).
pub fn eq12_limit_stiff_suspension(p: &Params) -> f64 {
    (2.0 * p.eps2g / (p.rho_b * p.alpha)).sqrt()
}

/// Eq. 12, eps2~ -> infinity: v_c^2 -> 2 eps2/(rho alpha).
pub fn eq12_limit_stiff_gravity(p: &Params) -> f64 {
    (2.0 * p.eps2 / (p.rho_b * p.alpha)).sqrt()
}

/// Eq. 13: low-speed damping factor eta2/nu2 -> eps2~/(2 mu' sqrt(alpha)).
pub fn eq13_damping_factor(p: &Params) -> f64 {
    p.eps2g / (2.0 * p.mu_lat * p.alpha.sqrt())
}

/// Eq. 16 (exact for kappa = 0, hysteretic g): the critical values of
/// Omega^2 = rho nu^2/(2 eps2), real positive roots of
/// (1 + r) Omega^4 - (1 + 2 r + g^2) Omega^2 + r (1 + g^2) = 0, ascending.
/// At g = 0 the root Omega^2 = 1 is spurious (eq. 17 is 0/0 there) and is dropped.
pub fn eq16_omega_sq(p: &Params) -> Vec<f64> {
    let r = stiffness_ratio(p);
    let g2 = p.g * p.g;
    let a = 1.0 + r;
    let b = -(1.0 + 2.0 * r + g2);
    let c = r * (1.0 + g2);
    let disc = b * b - 4.0 * a * c;
    if disc < 0.0 {
        return Vec::new();
    }
    // stable quadratic formula
    let q = -0.5 * (b - disc.sqrt());
    let mut out = vec![c / q, q / a];
    // eps2 = 0 makes r infinite: no finite root (the sort must not panic on NaN)
    out.retain(|w| w.is_finite());
    out.sort_by(f64::total_cmp);
    if p.g == 0.0 {
        out.retain(|&w| (w - 1.0).abs() > 1e-12);
    }
    out.retain(|&w| w > 0.0);
    out
}

/// Eq. 17: the critical wavelength Lambda = v/nu at a critical Omega^2, the positive
/// root of Lambda^2 - [G Omega^4/((1 - Omega^2)^2 + g^2)] Lambda - 1/alpha = 0,
/// G = eps2 g/(mu' alpha).
pub fn eq17_wavelength(p: &Params, omega_sq: f64) -> f64 {
    let gg = p.eps2 * p.g / (p.mu_lat * p.alpha);
    let one_m = 1.0 - omega_sq;
    let b = gg * omega_sq * omega_sq / (one_m * one_m + p.g * p.g);
    0.5 * (b + (b * b + 4.0 / p.alpha).sqrt())
}

/// Eqs. 16-18 (exact for kappa = 0): the critical (v, nu) pairs, ascending in v.
pub fn eq16_18_critical(p: &Params) -> Vec<(f64, f64)> {
    let mut out: Vec<(f64, f64)> = eq16_omega_sq(p)
        .into_iter()
        .map(|w| {
            let nu = (2.0 * p.eps2 * w / p.rho_b).sqrt();
            (eq17_wavelength(p, w) * nu, nu)
        })
        .collect();
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

/// Eqs. 19-21 (kappa = 0): stable at all speeds iff r > (g + 1/g)/2.
pub fn eq20_stable_all_speeds(p: &Params) -> bool {
    p.g > 0.0 && stiffness_ratio(p) > 0.5 * (p.g + 1.0 / p.g)
}

/// Eq. 21: the least loss factor for stability at all speeds, g = r - sqrt(r^2 - 1)
/// (the smaller root of g + 1/g = 2 r); None when r <= 1 (eq. 21 needs eps2~ > eps2).
pub fn eq21_min_damping(p: &Params) -> Option<f64> {
    let r = stiffness_ratio(p);
    if r.is_nan() || r <= 1.0 {
        None
    } else if r.is_infinite() {
        // eps2 = 0 (no suspension stiffness, eps2~ > 0): the root 1/(r + sqrt(r^2 - 1))
        // tends to 0, where r - sqrt(r^2 - 1) would be inf - inf
        Some(0.0)
    } else {
        Some(r - (r * r - 1.0).sqrt())
    }
}

/// Eq. 24: (a5/a4)^2 = alpha^2 v^2/nu^2, wheelset yaw over lateral, squared.
pub fn eq24_yaw_ratio_sq(p: &Params, nu: f64) -> f64 {
    p.alpha * p.alpha * p.v * p.v / (nu * nu)
}

/// Eq. 25: (a6/a4)^2 = (1 + g^2)/((1 - Omega^2)^2 + g^2), body over wheelset
/// lateral, squared.
pub fn eq25_body_ratio_sq(p: &Params, omega_sq: f64) -> f64 {
    let one_m = 1.0 - omega_sq;
    (1.0 + p.g * p.g) / (one_m * one_m + p.g * p.g)
}

/// Eq. 25, phase of the body against the wheelset: tan theta = Omega^2 g/(1 - Omega^2 + g^2).
pub fn eq25_phase(p: &Params, omega_sq: f64) -> f64 {
    (omega_sq * p.g).atan2(1.0 - omega_sq + p.g * p.g)
}

/// Eqs. 24-25 at the eq. 10 critical point, g = 0: a6/a4 = eps2bar/eps2.
pub fn eq24_amplitude_ratio(p: &Params) -> f64 {
    eps2bar(p) / p.eps2
}

/// Eq. 30's K = (2 mu + 2 mu' j)/(mu rho).
fn eq30_k(p: &Params) -> f64 {
    (2.0 * p.mu + 2.0 * p.mu_lat * p.j) / (p.mu * p.rho_b)
}

/// Eqs. 29-30 (with wheelset inertia, approximation j^2 nu^2 << mu^2/v^2 and
/// kinematic wavelength): the roots Omega^2 of K Omega^4 - (1 + r + K) Omega^2 + r = 0.
pub fn eq30_omega_sq(p: &Params) -> [f64; 2] {
    let k = eq30_k(p);
    let r = stiffness_ratio(p);
    let b = 1.0 + r + k;
    let disc = (b * b - 4.0 * k * r).sqrt();
    [(b - disc) / (2.0 * k), (b + disc) / (2.0 * k)]
}

/// Eq. 31 (approximation): lower (body) critical speed with wheelset inertia,
/// v^2 = 2 eps2 eps2~/(alpha (rho eps2bar + 2 eps2 + 2 eps2 mu' j/mu)).
pub fn eq31_speed(p: &Params) -> f64 {
    let den =
        p.alpha * (p.rho_b * eps2bar(p) + 2.0 * p.eps2 + 2.0 * p.eps2 * p.mu_lat * p.j / p.mu);
    (2.0 * p.eps2 * p.eps2g / den).sqrt()
}

/// Eq. 32 (approximation): wheelset critical speed,
/// v^2 = eps2bar mu/(alpha (mu + mu' j)) + 2 eps2/(rho alpha).
pub fn eq32_speed(p: &Params) -> f64 {
    (eps2bar(p) * p.mu / (p.alpha * (p.mu + p.mu_lat * p.j)) + 2.0 * p.eps2 / (p.rho_b * p.alpha))
        .sqrt()
}

/// Eq. 32 with rho -> infinity (body fixed, isolated wheelset):
/// v^2 = eps2bar mu/(alpha (mu + mu' j)).
pub fn eq32_isolated_wheelset(p: &Params) -> f64 {
    (eps2bar(p) * p.mu / (p.alpha * (p.mu + p.mu_lat * p.j))).sqrt()
}

/// Eq. 33 (approximation), eps2 -> infinity with wheelset inertia:
/// v_c^2 = mu eps2~/(alpha [j mu' + (1 + rho/2) mu]).
pub fn eq33_speed(p: &Params) -> f64 {
    (p.mu * p.eps2g / (p.alpha * (p.j * p.mu_lat + (1.0 + 0.5 * p.rho_b) * p.mu))).sqrt()
}

/// What a closed form that needs alpha > 0 is for alpha <= 0 (negative or zero
/// conicity): the forms above take sqrt(alpha) or divide by it, and they describe
/// hunting, while such a vehicle diverges (D(0) = eps2 mu mu' alpha <= 0; README,
/// "How it computes").
pub const NOT_DEFINED_ALPHA: &str = "not defined for alpha < 0 (a divergence, not hunting)";
/// What a closed form that needs alpha > 0 says at alpha = 0 exactly: no kinematic
/// coupling, a root s = 0 at every speed (neutral), no divergence.
pub const NOT_DEFINED_ALPHA_ZERO: &str =
    "not defined for alpha = 0 (no kinematic coupling: a neutral root s = 0, not hunting)";

/// Why a closed form that needs alpha > 0 has no value at `alpha` (<= 0).
pub fn not_defined(alpha: f64) -> &'static str {
    if alpha == 0.0 {
        NOT_DEFINED_ALPHA_ZERO
    } else {
        NOT_DEFINED_ALPHA
    }
}

/// `x` with `decimals` decimals and `unit`, or why it is not defined where
/// alpha <= 0 ([`not_defined`]; never NaN or inf printed for a closed form that
/// needs alpha > 0).
pub fn fmt_alpha_form(x: f64, alpha: f64, decimals: usize, unit: &str) -> String {
    if alpha <= 0.0 {
        not_defined(alpha).to_string()
    } else {
        format!("{x:.decimals$}{unit}")
    }
}
