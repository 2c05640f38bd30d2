//! The characteristic polynomial against the 3x3 determinant, and the two root
//! finders against each other and against polynomials with known roots.

mod common;
use common::params;
use huntmap::characteristic::{CharPoly, C64, MAX_DEGREE};
use huntmap::fuzz::Rng;
use huntmap::model::{Group, Params};
use huntmap::roots::{roots, roots_aberth, roots_schur};

/// A random physically valid parameter set, two decades around the built-in vehicle.
fn random_params(rng: &mut Rng) -> Params {
    let mut p = params(Group::Lateral, 1.0, 0.0, 1.0);
    p.alpha *= rng.log_uniform(0.1, 10.0);
    p.rho_b *= rng.log_uniform(0.1, 10.0);
    p.j *= rng.log_uniform(0.1, 10.0);
    p.mu *= rng.log_uniform(0.1, 10.0);
    p.mu_lat *= rng.log_uniform(0.1, 10.0);
    p.eps2 *= rng.log_uniform(0.01, 100.0);
    p.eps2g *= rng.log_uniform(0.1, 10.0);
    p.g = if rng.next_f64() < 0.3 {
        0.0
    } else {
        rng.uniform(0.0, 2.0)
    };
    p.kappa = if rng.next_f64() < 0.3 {
        0.0
    } else {
        rng.log_uniform(0.05, 10.0)
    };
    p.v = rng.log_uniform(0.02, 5.0);
    p
}

#[test]
fn polynomial_equals_the_determinant_of_the_matrix() {
    let mut rng = Rng::new(0x1234_5678);
    for _ in 0..2000 {
        let p = random_params(&mut rng);
        let cp = p.char_poly();
        assert_eq!(cp.degree, if p.kappa == 0.0 { 4 } else { 6 });
        for _ in 0..4 {
            let s = C64::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
            let a = cp.eval(s);
            let b = p.det_direct(s);
            assert!(
                (a - b).norm() <= 1e-12 * cp.scale(s),
                "{p:?} at {s}: {a} vs {b}"
            );
        }
    }
}

#[test]
fn kappa0_polynomial_is_the_eq8_quartic_times_k_mu_mu_lat_over_v2() {
    // at g = 0, kappa = 0 the determinant is the paper's eq. 8 quartic scaled by
    // eps2 mu mu' / v^2 (a check of the coefficients against the paper's algebra)
    let mut rng = Rng::new(99);
    for _ in 0..200 {
        let mut p = random_params(&mut rng);
        p.kappa = 0.0;
        p.g = 0.0;
        let cp = p.char_poly();
        let q = huntmap::closed_form::eq8_low_speed_quartic(&p);
        let f = p.eps2 * p.mu * p.mu_lat / (p.v * p.v);
        for k in 0..=4 {
            assert!(
                (cp.c[k].re - f * q[k]).abs() <= 1e-12 * (f * q[k]).abs(),
                "k {k}"
            );
            assert_eq!(cp.c[k].im, 0.0);
        }
    }
}

#[test]
fn aberth_and_schur_agree_on_random_vehicles() {
    let mut rng = Rng::new(7);
    for _ in 0..3000 {
        let p = random_params(&mut rng);
        let cp = p.char_poly();
        let a = roots_aberth(&cp).expect("aberth");
        let b = roots_schur(&cp).expect("schur");
        assert_eq!(a.n, b.n);
        let biggest = a.as_slice().iter().map(|s| s.norm()).fold(0.0, f64::max);
        for s in a.as_slice() {
            let nearest = b
                .as_slice()
                .iter()
                .map(|t| (s - t).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                nearest <= 1e-7 * biggest.max(1e-3),
                "{p:?}: {s} vs {:?}",
                b.as_slice()
            );
        }
        assert!(a.max_residual < 1e-12 && b.max_residual < 1e-12);
    }
}

/// P(s) = lead * prod (s - r_k).
fn from_roots(lead: C64, r: &[C64]) -> CharPoly {
    let mut c = [C64::new(0.0, 0.0); MAX_DEGREE + 1];
    c[0] = lead;
    for (n, &rk) in r.iter().enumerate() {
        for k in (0..=n + 1).rev() {
            let lower = if k > 0 { c[k - 1] } else { C64::new(0.0, 0.0) };
            c[k] = lower - rk * c[k];
        }
    }
    CharPoly { c, degree: r.len() }
}

#[test]
fn known_roots_spread_over_decades_are_recovered() {
    let cases: Vec<Vec<C64>> = vec![
        // the shape of a low-speed vehicle: big subsidences, slow oscillations
        vec![
            C64::new(-2600.0, 0.0),
            C64::new(-1700.0, 0.0),
            C64::new(-1e-4, 1.5e-3),
            C64::new(-1e-4, -1.5e-3),
            C64::new(-2e-5, 0.177),
            C64::new(-2e-5, -0.177),
        ],
        // complex coefficients (a hysteretic suspension): no conjugate symmetry
        vec![
            C64::new(-3.0, 0.1),
            C64::new(0.02, 0.7),
            C64::new(-0.01, -0.6),
            C64::new(-50.0, -2.0),
        ],
        // a double root and a root at zero
        vec![
            C64::new(-1.0, 2.0),
            C64::new(-1.0, 2.0),
            C64::new(0.5, 0.0),
            C64::new(0.0, 0.0),
        ],
    ];
    for r in cases {
        let p = from_roots(C64::new(1.7, -0.3), &r);
        let got = roots(&p).unwrap();
        for want in &r {
            let nearest = got
                .as_slice()
                .iter()
                .map(|t| (want - t).norm())
                .fold(f64::INFINITY, f64::min);
            // a double root is only determined to about sqrt(eps)
            assert!(
                nearest <= 1e-6 * want.norm().max(1.0),
                "{want} in {:?}",
                got.as_slice()
            );
        }
    }
}

#[test]
fn non_finite_coefficients_are_an_error_not_a_hang() {
    let mut p = params(Group::Lateral, 1.0, 0.0, 1.0).char_poly();
    p.c[3] = C64::new(f64::NAN, 0.0);
    assert!(roots(&p).is_err());
    p.c[3] = C64::new(f64::INFINITY, 0.0);
    assert!(roots(&p).is_err());
}
