//! Exact critical values against independent computations: eqs. 16-18 (exact for
//! kappa = 0) and the rank-one identity K*(v, nu) of docs/MODEL.md §3.

mod common;
use common::{params, rel};
use huntmap::closed_form as cf;
use huntmap::critical::{critical_values, Sweep, NOISE};
use huntmap::model::{Group, Param};
use huntmap::modes::ModeSel;

fn speed_sweep() -> Sweep {
    Sweep::new(Param::Speed, 0.01, 100.0, 3000, true).unwrap()
}

#[test]
fn kappa0_exact_speeds_equal_eqs_16_to_18() {
    let mut two = 0;
    let mut one = 0;
    let mut none = 0;
    for group in [Group::Lateral, Group::Yaw] {
        for &eps2 in &[0.02, 0.06912, 0.2, 0.6, 1.5, 4.0] {
            for &g in &[0.0, 0.05, 0.2, 0.5, 1.0, 2.0] {
                let mut p = params(group, 1.0, g, 0.0);
                p.eps2 = eps2;
                let expected: Vec<(f64, f64)> = cf::eq16_18_critical(&p)
                    .into_iter()
                    .filter(|&(v, _)| v > 0.011 && v < 99.0)
                    .collect();
                let exact = critical_values(&p, &speed_sweep(), ModeSel::LeastStable).unwrap();
                assert_eq!(
                    exact.len(),
                    expected.len(),
                    "{group:?} eps2 {eps2} g {g}: exact {exact:?} eq16-18 {expected:?}"
                );
                for (e, (v, nu)) in exact.iter().zip(&expected) {
                    assert!(rel(e.value, *v) < 1e-8, "v {} vs {v}", e.value);
                    assert!(rel(e.nu, *nu) < 1e-8, "nu {} vs {nu}", e.nu);
                }
                match expected.len() {
                    2 => {
                        two += 1;
                        // unstable between the two speeds
                        assert!(exact[0].onset && !exact[1].onset);
                    }
                    1 => one += 1,
                    _ => none += 1,
                }
            }
        }
    }
    // the sweep covers all three cases
    assert!(
        two >= 5 && one >= 2 && none >= 5,
        "two {two} one {one} none {none}"
    );
}

#[test]
fn rank_one_identity_at_every_refined_critical_point() {
    let mut checked = 0;
    for group in [Group::Lateral, Group::Yaw] {
        for &kappa in &[1.0, 0.0, 0.3, 3.0] {
            for &eps2 in &[0.06912, 0.3, 1.0, 5.0] {
                for &g in &[0.0, 0.1, 0.5] {
                    let mut p = params(group, 1.0, g, kappa);
                    p.eps2 = eps2;
                    for sel in [ModeSel::Body, ModeSel::Wheelset, ModeSel::LeastStable] {
                        for c in critical_values(&p, &speed_sweep(), sel).unwrap() {
                            let at = p.with(Param::Speed, c.value);
                            let k = at.critical_stiffness(c.nu);
                            assert!(rel(k.re, eps2) < 1e-9, "eps2 {} vs {eps2}", k.re);
                            assert!((k.im / k.re - g).abs() < 1e-9, "g {} vs {g}", k.im / k.re);
                            // the determinant vanishes there, evaluated as the 3x3 matrix
                            let d = at.det_direct(huntmap::characteristic::C64::new(0.0, c.nu));
                            let scale = at
                                .char_poly()
                                .scale(huntmap::characteristic::C64::new(0.0, c.nu));
                            assert!(d.norm() < 1e-11 * scale);
                            checked += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(checked > 50, "only {checked} points checked");
}

/// Sweeps over eps2 and g (kappa = 0) land on the curve of eqs. 16-18: at the found
/// value, the fixed speed is one of the closed-form critical speeds.
#[test]
fn sweeps_over_eps2_and_g_land_on_eqs_16_to_18() {
    let v = 0.6;
    let mut found = 0;
    for &g in &[0.2, 0.5, 1.0] {
        let p = params(Group::Lateral, v, g, 0.0);
        let sweep = Sweep::new(Param::Eps2, 0.01, 100.0, 1500, true).unwrap();
        for c in critical_values(&p, &sweep, ModeSel::LeastStable).unwrap() {
            let at = p.with(Param::Eps2, c.value);
            let speeds = cf::eq16_18_critical(&at);
            assert!(
                speeds.iter().any(|&(vc, _)| rel(vc, v) < 1e-8),
                "eps2 {} g {g}: {speeds:?}",
                c.value
            );
            found += 1;
        }
    }
    for &eps2 in &[0.5, 1.0, 2.0] {
        let mut p = params(Group::Lateral, v, 0.0, 0.0);
        p.eps2 = eps2;
        let sweep = Sweep::new(Param::G, 0.0, 3.0, 1500, false).unwrap();
        for c in critical_values(&p, &sweep, ModeSel::LeastStable).unwrap() {
            let at = p.with(Param::G, c.value);
            let speeds = cf::eq16_18_critical(&at);
            assert!(
                speeds.iter().any(|&(vc, _)| rel(vc, v) < 1e-8),
                "g {} eps2 {eps2}: {speeds:?}",
                c.value
            );
            found += 1;
        }
    }
    assert!(found >= 4, "only {found} crossings");
}

/// A sweep over kappa (Fig. 8's axis) gives points that satisfy the rank-one
/// identity, and the refined values are crossings to 1e-10.
#[test]
fn sweep_over_kappa_is_exact() {
    let mut p = params(Group::Lateral, 0.5, 0.5, 1.0);
    p.eps2 = 0.3;
    let mut n = 0;
    for &v in &[0.3, 0.5, 0.8, 1.2] {
        p.v = v;
        let sweep = Sweep::new(Param::Kappa, 0.05, 8.0, 1500, true).unwrap();
        for c in critical_values(&p, &sweep, ModeSel::LeastStable).unwrap() {
            let at = p.with(Param::Kappa, c.value);
            let k = at.critical_stiffness(c.nu);
            assert!(rel(k.re, 0.3) < 1e-9 && (k.im / k.re - 0.5).abs() < 1e-9);
            // the growth rate changes sign across [value (1 -/+ 1e-10)]
            let gr = |x: f64| {
                p.with(Param::Kappa, x)
                    .modes()
                    .unwrap()
                    .least_stable()
                    .unwrap()
                    .s
                    .re
            };
            let (lo, hi) = (gr(c.value * (1.0 - 1e-10)), gr(c.value * (1.0 + 1e-10)));
            assert!(
                lo * hi <= 0.0 || lo.abs().min(hi.abs()) < 1e-13,
                "{lo} {hi}"
            );
            n += 1;
        }
    }
    assert!(n >= 2, "only {n} crossings over kappa");
}

#[test]
fn zero_or_negative_speed_is_rejected() {
    let p = params(Group::Lateral, 0.0, 0.0, 1.0);
    let e = p.modes().unwrap_err().to_string();
    assert!(e.contains("speed") && e.contains("must be > 0"), "{e}");
    let e = Sweep::new(Param::Speed, 0.0, 1.0, 10, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("speed") && e.contains("> 0"), "{e}");
    let e = params(Group::Lateral, -1.0, 0.0, 1.0)
        .modes()
        .unwrap_err()
        .to_string();
    assert!(e.contains("speed"), "{e}");
}

#[test]
fn the_divergence_boundary_in_alpha_is_where_d0_vanishes() {
    // D(0) = eps2 mu mu' alpha (docs/MODEL.md §3) changes sign at alpha = 0 exactly: for
    // alpha < 0 a real root is positive for every g (the zero-frequency rule), so a
    // sweep of alpha through zero restabilises there, at zero frequency
    let sweep = Sweep::new(Param::Alpha, -0.5, 0.3, 81, false).unwrap();
    for group in [Group::Lateral, Group::Yaw] {
        for g in [0.0, 1e-12, 0.5] {
            for kappa in [0.0, 1.0] {
                let p = params(group, 0.05, g, kappa);
                let list = critical_values(&p, &sweep, ModeSel::LeastStable).unwrap();
                let at_zero: Vec<_> = list.iter().filter(|c| c.nu == 0.0).collect();
                assert_eq!(at_zero.len(), 1, "{group:?} g {g} kappa {kappa}: {list:?}");
                let c = at_zero[0];
                assert!(c.value.abs() <= 1e-12, "{c:?}");
                assert!(!c.onset, "{c:?}");
                // unstable just below, for every g
                let below = p.with(Param::Alpha, -1e-3).modes().unwrap();
                assert!(below.least_stable().unwrap().s.re > 0.0);
            }
        }
    }
}

#[test]
fn a_neutral_wheelset_has_no_critical_speed_from_rounding_noise() {
    // With neither suspension nor gravitational stiffness (eps2 = eps2~ = 0) a
    // wheelset of zero inertia follows the kinematic relations alone, y' = V psi
    // and psi' = -(lambda/(r0 l)) V y: s^2 = -alpha V^2 in the paper's groups,
    // purely imaginary at every speed, so its growth rate is 0 and the computed
    // one only the roots' rounding. That noise had given 1531 "critical speeds"
    // in `report`; a true crossing is found beside it (kappa0 test above).
    for group in [Group::Lateral, Group::Yaw] {
        let mut p = params(group, 1.0, 0.0, 0.0);
        p.eps2 = 0.0;
        p.eps2g = 0.0;
        for i in 0..20 {
            let v = 0.02 + 0.5 * i as f64;
            let m = p.with(Param::Speed, v).modes().unwrap();
            let w = m.select(ModeSel::Wheelset).unwrap();
            // the kinematic frequency, and a growth rate far inside the noise band
            assert!(
                rel(w.s.im, p.alpha.sqrt() * v) < 1e-9,
                "{group:?} v {v}: {:?}",
                w.s
            );
            assert!(
                w.s.re.abs() <= 1e-3 * NOISE * w.s.norm(),
                "{group:?} v {v}: {:?}",
                w.s
            );
        }
        let exact = critical_values(&p, &speed_sweep(), ModeSel::Wheelset).unwrap();
        assert!(
            exact.is_empty(),
            "{group:?}: {} critical speeds: {exact:?}",
            exact.len()
        );
    }
}
