//! Physical modes: which roots are kept, and the body/wheelset labels.

mod common;
use common::{params, rel};
use huntmap::characteristic::C64;
use huntmap::closed_form as cf;
use huntmap::model::Group;
use huntmap::modes::Label;
use huntmap::vehicle::builtin;

#[test]
fn g0_keeps_real_roots_and_one_of_each_conjugate_pair() {
    let p = params(Group::Lateral, 0.5, 0.0, 1.0);
    let m = p.modes().unwrap();
    // six roots: two subsidences and two oscillatory pairs
    assert_eq!(m.modes.len(), 4);
    let real: Vec<_> = m.modes.iter().filter(|x| x.s.im == 0.0).collect();
    assert_eq!(real.len(), 2);
    assert!(real
        .iter()
        .all(|x| x.s.re < -1.0 && x.label == Label::Other));
    assert!(m.body().is_some() && m.wheelset().is_some());
}

#[test]
fn g_positive_keeps_only_positive_frequencies() {
    let p = params(Group::Lateral, 0.5, 0.5, 1.0);
    let m = p.modes().unwrap();
    assert!(!m.modes.is_empty());
    assert!(m.modes.iter().all(|x| x.s.im > 0.0));
}

#[test]
fn negative_conicity_diverges_and_is_not_filtered() {
    let mut p = params(Group::Lateral, 0.5, 0.0, 1.0);
    p.alpha = -0.3;
    let m = p.modes().unwrap();
    let top = m.least_stable().unwrap();
    assert!(top.s.im == 0.0 && top.s.re > 0.0, "{top:?}");
    // D(0) = K mu mu' alpha < 0 while D -> +inf: a positive real root exists, and
    // it is the one we report
    let cp = p.char_poly();
    assert!(cp.eval(C64::new(0.0, 0.0)).re < 0.0);
    assert!(cp.relative_residual(top.s) < 1e-12);
}

#[test]
fn a_free_body_shows_its_zero_root() {
    let mut p = params(Group::Lateral, 0.5, 0.0, 1.0);
    p.eps2 = 0.0;
    let m = p.modes().unwrap();
    assert!(m.modes.iter().any(|x| x.s == C64::new(0.0, 0.0)));
    assert_eq!(m.least_stable().unwrap().s.re, 0.0);
}

#[test]
fn eq10_instability_is_a_body_mode_with_the_eq25_amplitude_ratio() {
    // kappa = 0, g = 0: at the eq. 10 speed the critical root is i nu_c and its
    // body/wheelset amplitude ratio is eps2bar/eps2 (eqs. 24-25)
    let mut p = params(Group::Lateral, 1.0, 0.0, 0.0);
    p.v = cf::eq10_speed(&p);
    let m = p.modes().unwrap();
    let crit = m
        .modes
        .iter()
        .min_by(|a, b| a.s.re.abs().total_cmp(&b.s.re.abs()))
        .unwrap();
    assert!(crit.s.re.abs() < 1e-12);
    assert!(rel(crit.s.im, cf::eq11_frequency(&p)) < 1e-10);
    assert!(rel(crit.body_ratio, cf::eq24_amplitude_ratio(&p)) < 1e-9);
    assert_eq!(crit.label, Label::Body);
}

#[test]
fn high_speed_instability_is_a_wheelset_mode() {
    // kappa = 1 well above eq. 32's speed: the unstable constituent is mainly
    // wheelset motion
    let v = builtin();
    let p = params(Group::Lateral, v.v_from_ft_s(150.0), 0.0, 1.0);
    let m = p.modes().unwrap();
    let top = m.least_stable().unwrap();
    assert!(top.s.re > 0.0);
    assert_eq!(top.label, Label::Wheelset);
    assert!(top.body_ratio < 0.1);
}

/// The label's amplitude ratio equals the one from an independent null vector:
/// the cross product of rows 1 and 2 of M(s) (the code uses rows 2 and 3).
#[test]
fn amplitude_ratio_matches_an_independent_null_vector() {
    for &(v, g, kappa) in &[
        (0.2, 0.0, 1.0),
        (0.9, 0.5, 1.0),
        (0.3, 0.2, 0.0),
        (1.5, 1.0, 2.0),
    ] {
        for group in [Group::Lateral, Group::Yaw] {
            let p = params(group, v, g, kappa);
            // the labelled constituents (a subsidence's huge |s| makes rows 1-2 an
            // ill-conditioned way to get its null vector)
            for md in p
                .modes()
                .unwrap()
                .modes
                .into_iter()
                .filter(|x| x.label != Label::Other)
            {
                let m = p.matrix(md.s);
                let (r1, r2) = (m[0], m[1]);
                let x = [
                    r1[1] * r2[2] - r1[2] * r2[1],
                    r1[2] * r2[0] - r1[0] * r2[2],
                    r1[0] * r2[1] - r1[1] * r2[0],
                ];
                let ratio = x[2].norm() / x[0].norm();
                assert!(rel(md.body_ratio, ratio) < 1e-6, "{md:?}: {ratio}");
                // and it is a null vector: row 3 . x = 0
                let r3 = m[2];
                let res = r3[0] * x[0] + r3[1] * x[1] + r3[2] * x[2];
                let size = (r3[0] * x[0]).norm() + (r3[2] * x[2]).norm();
                assert!(res.norm() <= 1e-8 * size.max(1e-300));
            }
        }
    }
}

/// Through the veering near 22-23 ft/s (kappa = 1, g = 0) each branch, followed by
/// continuity, is labelled by its own ratio: the label changes only where that
/// branch's ratio crosses 1, never because two roots swap order.
#[test]
fn labels_follow_the_branch_through_the_veering() {
    let v = builtin();
    let mut prev: Option<Vec<(C64, Label, f64)>> = None;
    let mut steps = 0;
    for i in 0..=400 {
        let ft = 15.0 + 25.0 * i as f64 / 400.0;
        let p = params(Group::Lateral, v.v_from_ft_s(ft), 0.0, 1.0);
        let m = p.modes().unwrap();
        let osc: Vec<(C64, Label, f64)> = m
            .modes
            .iter()
            .filter(|x| x.label != Label::Other)
            .map(|x| (x.s, x.label, x.body_ratio))
            .collect();
        assert_eq!(osc.len(), 2);
        if let Some(prev) = &prev {
            for (s, label, ratio) in &osc {
                let (_, plabel, pratio) = prev
                    .iter()
                    .min_by(|a, b| (a.0 - s).norm().total_cmp(&(b.0 - s).norm()))
                    .unwrap();
                if label != plabel {
                    assert!((pratio - 1.0) * (ratio - 1.0) <= 0.0);
                }
                steps += 1;
            }
        }
        prev = Some(osc);
    }
    assert!(steps > 700);
}

#[test]
fn yaw_group_equals_lateral_group_with_the_same_body_inertia() {
    let mut v = builtin();
    v.nd.sigma = v.nd.rho * v.nd.h * v.nd.h;
    for &(speed, g, kappa) in &[(0.2, 0.0, 1.0), (0.9, 0.5, 1.0), (0.3, 0.2, 0.0)] {
        let (mut a, mut b) = (v.params(Group::Lateral, speed), v.params(Group::Yaw, speed));
        a.g = g;
        b.g = g;
        a.kappa = kappa;
        b.kappa = kappa;
        let (ma, mb) = (a.modes().unwrap(), b.modes().unwrap());
        assert_eq!(ma.modes.len(), mb.modes.len());
        for (x, y) in ma.modes.iter().zip(&mb.modes) {
            assert!((x.s - y.s).norm() <= 1e-12 * x.s.norm());
            assert_eq!(x.label, y.label);
        }
    }
}
