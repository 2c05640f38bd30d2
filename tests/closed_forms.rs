//! The paper's closed forms for `wickens1965` against the figures the paper prints
//! (docs/MODEL.md §6), each within its printed rounding (half a unit of the last digit).

use huntmap::closed_form as cf;
use huntmap::model::Group;
use huntmap::report::closed_forms;
use huntmap::vehicle::builtin;

/// `x` rounds to `printed` at `decimals` decimals.
fn rounds_to(x: f64, printed: f64, decimals: i32) -> bool {
    (x - printed).abs() <= 0.5 * 10f64.powi(-decimals) + 1e-12
}

#[test]
fn eq10_body_critical_speed_and_frequency() {
    let v = builtin();
    let c = closed_forms(&v, Group::Lateral);
    assert!(
        rounds_to(c.eq10_speed_ft_s, 22.3, 1),
        "{}",
        c.eq10_speed_ft_s
    );
    assert!(
        rounds_to(c.eq10_frequency_hz, 1.07, 2),
        "{}",
        c.eq10_frequency_hz
    );
    let y = closed_forms(&v, Group::Yaw);
    assert!(
        rounds_to(y.eq10_speed_ft_s, 20.3, 1),
        "{}",
        y.eq10_speed_ft_s
    );
}

#[test]
fn stiffness_ratio_and_eq21_least_damping() {
    let v = builtin();
    assert!(
        rounds_to(v.stiffness_ratio(), 9.46, 2),
        "{}",
        v.stiffness_ratio()
    );
    let c = closed_forms(&v, Group::Lateral);
    assert!(
        rounds_to(c.eq21_min_damping_g, 0.053, 3),
        "{}",
        c.eq21_min_damping_g
    );
    // eq. 21's g solves g + 1/g = 2 r exactly
    let g = c.eq21_min_damping_g;
    assert!((0.5 * (g + 1.0 / g) - v.stiffness_ratio()).abs() < 1e-12);
}

#[test]
fn eq12_eq31_eq32_speeds() {
    let v = builtin();
    let c = closed_forms(&v, Group::Lateral);
    assert!(rounds_to(c.eq12_limit_stiff_suspension_ft_s, 72.0, 0));
    assert!(rounds_to(c.eq32_isolated_wheelset_ft_s, 88.0, 0));
    assert!(rounds_to(c.eq32_speed_ft_s, 91.0, 0));
    // the paper prints 21.0 for eq. 31; the formula gives 21.55 (docs/MODEL.md §6)
    assert!(
        rounds_to(c.eq31_speed_ft_s, 21.55, 2),
        "{}",
        c.eq31_speed_ft_s
    );
}

#[test]
fn eq9_factors_reduce_to_eq10_and_eq13() {
    let v = builtin();
    let mut p = v.params(Group::Lateral, 1.0);
    p.kappa = 0.0;
    // eta2 = 0 at the eq. 10 speed
    p.v = cf::eq10_speed(&p);
    let ((_, nu1_sq), (eta2, nu2_sq)) = cf::eq9_factors(&p);
    assert!(eta2.abs() < 1e-15);
    assert!((nu1_sq - 2.0 * p.eps2 / p.rho_b).abs() < 1e-15);
    // eq. 11: nu_c^2 = alpha v_c^2 = nu2^2 at the critical speed
    assert!((nu2_sq.sqrt() - cf::eq11_frequency(&p)).abs() < 1e-14);
    // eq. 13 is the low-speed limit of eta2/nu2
    p.v = 1e-6;
    let (_, (eta2, nu2_sq)) = cf::eq9_factors(&p);
    assert!((eta2 / nu2_sq.sqrt() - cf::eq13_damping_factor(&p)).abs() < 1e-9);
}

#[test]
fn eq16_at_g0_is_eq10_and_eq25_is_eps2bar_over_eps2() {
    let v = builtin();
    let mut p = v.params(Group::Lateral, 1.0);
    p.kappa = 0.0;
    p.g = 0.0;
    let crit = cf::eq16_18_critical(&p);
    assert_eq!(crit.len(), 1);
    assert!((crit[0].0 - cf::eq10_speed(&p)).abs() < 1e-14);
    assert!((crit[0].1 - cf::eq11_frequency(&p)).abs() < 1e-14);
    let om2 = cf::eq16_omega_sq(&p)[0];
    assert!((cf::eq25_body_ratio_sq(&p, om2).sqrt() - cf::eq24_amplitude_ratio(&p)).abs() < 1e-12);
    // eq. 24 at the eq. 10 point: a5/a4 = alpha v/nu = sqrt(alpha)
    p.v = crit[0].0;
    assert!((cf::eq24_yaw_ratio_sq(&p, crit[0].1) - p.alpha).abs() < 1e-14);
}

#[test]
fn eq20_stable_all_speeds_matches_eq16_having_no_roots() {
    let v = builtin();
    let mut p = v.params(Group::Lateral, 1.0);
    p.kappa = 0.0;
    for &eps2 in &[0.05, 0.2, 0.5, 1.0, 3.0] {
        for &g in &[0.05, 0.3, 0.5, 1.0, 2.0] {
            p.eps2 = eps2;
            p.g = g;
            assert_eq!(
                cf::eq20_stable_all_speeds(&p),
                cf::eq16_omega_sq(&p).is_empty(),
                "eps2 {eps2} g {g}"
            );
        }
    }
}

#[test]
fn yaw_twin_is_lateral_with_sigma_over_h2() {
    let v = builtin();
    let mut lat = v.params(Group::Lateral, 1.0);
    let yaw = v.params(Group::Yaw, 1.0);
    lat.rho_b = v.nd.sigma / (v.nd.h * v.nd.h);
    assert_eq!(cf::eq10_speed(&lat), cf::eq10_speed(&yaw));
    assert_eq!(cf::eq31_speed(&lat), cf::eq31_speed(&yaw));
    assert_eq!(cf::eq32_speed(&lat), cf::eq32_speed(&yaw));
}

#[test]
fn eq21_with_no_suspension_stiffness_needs_no_damping() {
    // eps2 = 0 < eps2~: the stiffness ratio r is infinite and the least g of
    // inequality 21, the smaller root 1/(r + sqrt(r^2 - 1)) of g + 1/g = 2 r,
    // tends to 0 (it read "none (needs eps2~ > eps2)", eps2~ > eps2 being met)
    let mut p = huntmap::vehicle::builtin().params(huntmap::model::Group::Lateral, 1.0);
    p.eps2 = 0.0;
    assert!(p.eps2g > 0.0);
    assert_eq!(huntmap::closed_form::eq21_min_damping(&p), Some(0.0));
    // and it approaches 0 as eps2 does: 1/(2 r) for large r
    p.eps2 = 1e-6 * p.eps2g;
    let g = huntmap::closed_form::eq21_min_damping(&p).unwrap();
    assert!((g - 0.5e-6).abs() < 1e-9, "{g}");
    // eps2 = eps2~ = 0: no ratio, no bound
    p.eps2 = 0.0;
    p.eps2g = 0.0;
    assert_eq!(huntmap::closed_form::eq21_min_damping(&p), None);
}
