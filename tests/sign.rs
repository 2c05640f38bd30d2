//! The sign-only path (Sturm chains, no roots) against the f64 reference roots on
//! random vehicles and parameter sets, hysteretic (g > 0: physical roots in the
//! upper half-plane) and real (g = 0, viscous dampers: every root physical), with
//! zero and negative conicity and kappa = 0.

use huntmap::cpu::sign::{sign, sign_or_roots, sign_points, sign_points_baseline, sign_row, Sign};
use huntmap::cpu::stability::Point;
use huntmap::fuzz::Rng;
use huntmap::model::{Group, Params};
use huntmap::roots::roots;
use huntmap::vehicle::builtin;

/// The reference's verdict from the roots: Some(unstable) where no root lies
/// within a relative 1e-7 of the boundary of the physical right half (the
/// imaginary axis, and for a complex polynomial the positive real axis too);
/// None (not settled) otherwise. Exact zero roots are growth 0.
/// Also returns whether the point has a static divergence (g > 0).
fn reference_with_statics(p: &Params) -> Option<(bool, bool)> {
    let r = roots(&p.char_poly()).unwrap();
    let real = p.g == 0.0 || p.eps2 == 0.0;
    let mut unstable = false;
    let mut statics = false;
    for s in r.as_slice() {
        if s.re == 0.0 && s.im == 0.0 {
            continue;
        }
        let tol = 1e-7 * s.norm();
        if real {
            if s.re.abs() <= tol {
                return None;
            }
            unstable |= s.re > 0.0;
        } else {
            let near_im_axis = s.re.abs() <= tol && s.im > -tol;
            let near_re_axis = s.im.abs() <= tol && s.re > -tol;
            if near_im_axis || near_re_axis {
                return None;
            }
            unstable |= s.re > 0.0 && s.im > 0.0;
        }
    }
    if !real {
        // the zero-frequency rule: K = eps2 at zero frequency, so a positive real
        // root of P0 (g = 0) is a static divergence (src/modes.rs). Near-real
        // roots of P0 between 1e-9 and 1e-7 off the axis (real or a pair?) and
        // roots within 1e-7 of zero (relative to the largest) are not settled.
        let mut p0 = *p;
        p0.g = 0.0;
        let r0 = roots(&p0.char_poly()).unwrap();
        let scale = r0.as_slice().iter().map(|s| s.norm()).fold(0.0, f64::max);
        for s in r0.as_slice() {
            if s.re == 0.0 && s.im == 0.0 {
                continue;
            }
            let n = s.norm();
            if n <= 1e-7 * scale {
                return None;
            }
            if s.re > 0.0 && s.im.abs() <= 1e-7 * n {
                if s.im.abs() > 1e-9 * n {
                    return None;
                }
                unstable = true;
                statics = true;
            }
        }
    }
    Some((unstable, statics))
}

fn random_params(rng: &mut Rng) -> Params {
    let v = builtin();
    let group = if rng.chance(0.5) {
        Group::Lateral
    } else {
        Group::Yaw
    };
    let mut p = v.params(group, rng.log_uniform(0.01, 5.0));
    let mut spread = |x: f64| x * rng.log_uniform(0.1, 10.0);
    p.alpha = spread(p.alpha);
    p.rho_b = spread(p.rho_b);
    p.j = spread(p.j);
    p.mu = spread(p.mu);
    p.mu_lat = spread(p.mu_lat);
    p.eps2g = spread(p.eps2g);
    p.eps2 = rng.log_uniform(1e-3, 1e3);
    if rng.chance(0.15) {
        p.alpha = -p.alpha;
    }
    if rng.chance(0.05) {
        p.alpha = 0.0;
    }
    p.g = match rng.below(4) {
        0 => 0.0,
        1 => rng.uniform(0.0, 0.2),
        _ => rng.uniform(0.0, 3.0),
    };
    p.kappa = match rng.below(4) {
        0 => 0.0,
        1 => 1.0,
        _ => rng.uniform(0.0, 8.0),
    };
    if p.g == 0.0 && rng.chance(0.5) {
        p.eta = rng.log_uniform(1e-3, 10.0);
    }
    p
}

#[test]
fn sign_equals_the_roots_off_the_boundary_on_random_vehicles() {
    let mut rng = Rng::new(14);
    let n = 200_000;
    let (mut compared, mut undecided, mut unsettled) = (0, 0, 0);
    let (mut real_settled, mut real_undecided) = (0, 0);
    let (mut real_cases, mut complex_cases, mut unstable_cases) = (0, 0, 0);
    // decided points with a static divergence (g > 0, alpha < 0)
    let mut static_cases = 0;
    let mut mismatches = vec![];
    let mut all = Vec::with_capacity(n);
    let mut refs = Vec::with_capacity(n);
    for _ in 0..n {
        let p = random_params(&mut rng);
        all.push(p);
        refs.push(reference_with_statics(&p));
        let Some((want, statics)) = refs[refs.len() - 1] else {
            unsettled += 1;
            continue;
        };
        let real = p.g == 0.0 || p.eps2 == 0.0;
        real_settled += real as usize;
        match sign(&p) {
            Sign::Undecided => {
                undecided += 1;
                real_undecided += real as usize;
            }
            got => {
                compared += 1;
                if (p.g == 0.0) || p.eps2 == 0.0 {
                    real_cases += 1;
                } else {
                    complex_cases += 1;
                }
                unstable_cases += want as usize;
                static_cases += statics as usize;
                if (got == Sign::Unstable) != want {
                    mismatches.push((p, got, want));
                }
            }
        }
        // the combined path decides every point, as the roots do
        if compared % 97 == 0 {
            assert_eq!(sign_or_roots(&p).unwrap(), want, "{p:?}");
        }
    }
    // the batch form (blocks of LANES, fixed chains, the unsettled by sign_point),
    // in the AVX2 + FMA copy where the CPU has it and in the baseline copy:
    // every decided point equals the roots too
    let pts: Vec<Point<f64>> = all.iter().map(huntmap::map::to_point).collect();
    for (name, run) in [
        ("batch", sign_points as fn(&[Point<f64>], &mut [Sign])),
        ("baseline batch", sign_points_baseline),
    ] {
        let mut batch = vec![Sign::Undecided; pts.len()];
        run(&pts, &mut batch);
        let (mut batch_decided, mut batch_mismatches) = (0, 0);
        for (r, &got) in refs.iter().zip(&batch) {
            if got == Sign::Undecided {
                continue;
            }
            if let Some((want, _)) = r {
                batch_decided += 1;
                batch_mismatches += ((got == Sign::Unstable) != *want) as usize;
            }
        }
        assert_eq!(
            batch_mismatches, 0,
            "{name}: {batch_mismatches} mismatches of {batch_decided}"
        );
        assert!(
            batch_decided >= compared,
            "{name} decided {batch_decided} < {compared}"
        );
    }
    assert!(
        mismatches.is_empty(),
        "{} mismatches of {compared}, e.g. {:?}",
        mismatches.len(),
        &mismatches[..mismatches.len().min(3)]
    );
    // on real polynomials the sign path must decide nearly everything the roots
    // settle; on complex ones (all kinds of parameters here: negative and zero
    // conicity, kappa = 0, tiny g) 17121 of 142861 settled were left undecided
    // when measured (12 %)
    assert!(
        real_undecided * 100 < real_settled,
        "{real_undecided} real-polynomial points undecided of {real_settled}"
    );
    let complex_settled = compared + undecided - real_settled;
    assert!(
        (undecided - real_undecided) * 100 < complex_settled * 15,
        "{} complex points undecided of {complex_settled}",
        undecided - real_undecided
    );
    eprintln!(
        "{compared} decided, {undecided} undecided ({real_undecided} of {real_settled} real), {unsettled} unsettled by the roots, {static_cases} decided with a static divergence"
    );
    assert!(
        static_cases > 0,
        "no decided point with a static divergence"
    );
    assert!(
        real_cases > n / 10 && complex_cases > n / 20,
        "{real_cases} real, {complex_cases} complex"
    );
    assert!(unstable_cases > compared / 10 && unstable_cases < compared * 9 / 10);
}

#[test]
fn sign_of_the_builtin_vehicle_at_its_critical_speeds() {
    // g = 0, kappa = 1: the lateral body instability sets in at 22.2192 ft/s
    // (huntmap report, tests/exact_critical.rs)
    let v = builtin();
    let at = |ft_s: f64| {
        let mut p = v.params(Group::Lateral, v.v_from_ft_s(ft_s));
        p.g = 0.0;
        p.kappa = 1.0;
        sign(&p)
    };
    assert_eq!(at(20.0), Sign::Stable);
    assert_eq!(at(24.0), Sign::Unstable);
}

/// The g = 0.5 benchmark plane (speed 5-250 ft/s x eps2 0.01-100 log, kappa 1,
/// lateral group; `huntmap bench`'s "sign only" line): the sign path decides
/// nearly every point (2 of 16384 undecided when measured at 128 x 128, both at
/// the lowest speeds) and every decided point equals the roots; the batch form
/// decides the same points the same way.
#[test]
fn sign_decides_the_hysteretic_benchmark_plane() {
    let size = 128;
    let (s, xs, ys) = huntmap::bench::kernel_setup_g::<f64>(&builtin(), size, 0.5).unwrap();
    let mut pts = vec![];
    for &y in &ys {
        for &x in &xs {
            let mut p = s.base;
            p.set(s.y_param, y);
            p.set(s.x_param, x);
            pts.push(p);
        }
    }
    let mut batch = vec![Sign::Undecided; pts.len()];
    sign_points(&pts, &mut batch);
    // row by row from the parameter columns: the same verdicts, bit for bit
    for (r, &y) in ys.iter().enumerate() {
        let mut base = s.base;
        base.set(s.y_param, y);
        let mut row = vec![Sign::Undecided; xs.len()];
        sign_row(&base, s.x_param, &xs, &mut row);
        assert_eq!(row, batch[r * xs.len()..(r + 1) * xs.len()], "row {r}");
    }
    // the fast kernel decides the points itself (not through the fallback to
    // `sign_point`): measured 16 382 of 16 384 (99.99 %); required 99 %
    let raw = huntmap::cpu::sign::sign_points_raw(&pts);
    let mut own = 0;
    for (&n, &b) in raw.iter().zip(&batch) {
        if n >= 0.0 {
            own += 1;
            assert_eq!(
                b,
                if n > 0.0 {
                    Sign::Unstable
                } else {
                    Sign::Stable
                }
            );
        }
    }
    eprintln!("the kernel decided {own} of {} itself", pts.len());
    assert!(own * 100 >= pts.len() * 99, "{own} of {}", pts.len());
    let (mut undecided, mut unstable, mut compared) = (0, 0, 0);
    for (p, &b) in pts.iter().zip(&batch) {
        let got = huntmap::cpu::sign::sign_point(p);
        if got == Sign::Undecided {
            undecided += 1;
            continue;
        }
        assert_eq!(b, got, "batch and scalar differ at {p:?}");
        let params = Params {
            alpha: p.alpha,
            rho_b: p.rho_b,
            j: p.j,
            mu: p.mu,
            mu_lat: p.mu_lat,
            eps2: p.eps2,
            eps2g: p.eps2g,
            g: p.g,
            kappa: p.kappa,
            eta: p.eta,
            v: p.v,
        };
        if let Some((want, _)) = reference_with_statics(&params) {
            compared += 1;
            unstable += want as usize;
            assert_eq!(got == Sign::Unstable, want, "{params:?}");
        }
    }
    eprintln!(
        "{undecided} of {} undecided, {compared} compared, {unstable} unstable",
        pts.len()
    );
    assert!(
        undecided * 1000 < pts.len(),
        "{undecided} undecided of {}",
        pts.len()
    );
    // both verdicts occur on the plane (the boundary crosses it)
    assert!(
        unstable > compared / 10 && unstable < compared * 9 / 10,
        "{unstable} of {compared}"
    );
}

/// `sign_row` (a base point and one parameter column) on random vehicles: for
/// every swept parameter, rows of 13 values (not a whole number of blocks) about
/// a random base, g rows mixing g = 0 and g > 0 in one block: the same verdicts
/// as `sign_points` of the points themselves, and every decided one equals the
/// roots.
#[test]
fn sign_row_equals_the_points_and_the_roots_on_random_rows() {
    use huntmap::model::Param;
    let mut rng = Rng::new(1414);
    let (mut decided, mut compared, mut total) = (0, 0, 0);
    for _ in 0..400 {
        let base = random_params(&mut rng);
        let bp = huntmap::map::to_point(&base);
        for param in [
            Param::Speed,
            Param::Eps2,
            Param::G,
            Param::Kappa,
            Param::Eps2g,
            Param::Alpha,
            Param::Eta,
        ] {
            let x0 = base.get(param);
            let xs: Vec<f64> = (0..13)
                .map(|i| match param {
                    Param::G => [
                        0.0, 0.0, 0.0, 0.0, 0.1, 0.0, 0.5, 0.0, 1.0, 2.0, 3.0, 0.0, 0.0,
                    ][i],
                    Param::Eta => [0.0, 1e-3, 0.0, 0.1][i % 4] * rng.log_uniform(0.1, 10.0),
                    Param::Alpha if i % 5 == 4 => -x0.abs(),
                    _ if x0 == 0.0 => rng.log_uniform(0.01, 10.0),
                    _ => x0 * rng.log_uniform(0.1, 10.0),
                })
                .collect();
            let code = param as u32;
            let mut row = vec![Sign::Undecided; xs.len()];
            sign_row(&bp, code, &xs, &mut row);
            let pts: Vec<Point<f64>> = xs
                .iter()
                .map(|&x| {
                    let mut p = bp;
                    p.set(code, x);
                    p
                })
                .collect();
            let mut each = vec![Sign::Undecided; xs.len()];
            sign_points(&pts, &mut each);
            assert_eq!(row, each, "{param:?} row about {base:?}");
            for (&x, &got) in xs.iter().zip(&row) {
                total += 1;
                if got == Sign::Undecided {
                    continue;
                }
                decided += 1;
                if let Some((want, _)) = reference_with_statics(&base.with(param, x)) {
                    compared += 1;
                    assert_eq!(
                        got == Sign::Unstable,
                        want,
                        "{param:?} = {x} about {base:?}"
                    );
                }
            }
        }
    }
    // a code that names no field (an absent axis): every value is the base point
    let base = huntmap::map::to_point(&builtin().params(Group::Lateral, 0.3));
    let mut row = vec![Sign::Undecided; 9];
    sign_row(&base, huntmap::model::codes::P_NONE, &[7.0; 9], &mut row);
    assert_eq!(row, vec![huntmap::cpu::sign::sign_point(&base); 9]);
    eprintln!("{decided} of {total} decided, {compared} compared with the roots");
    assert!(compared > total / 2, "{compared} of {total} compared");
}

/// Underflow: a coefficient of C or D below f64::MIN_POSITIVE / U (about
/// 2e-292) is not an exact zero the bounds know about, so the point is left to
/// the exact path (Undecided from the sign path), in the scalar and both batch
/// copies; g = 0 exactly (structural zeros) is still decided.
#[test]
fn sign_leaves_underflowing_coefficients_undecided() {
    let v = builtin();
    let mut p = v.params(Group::Lateral, v.v_from_ft_s(100.0));
    p.kappa = 1.0;
    p.g = 0.0;
    assert_ne!(sign(&p), Sign::Undecided, "the real point is decided");
    // eps2 g q_k ~ 1e-300: nonzero, below the threshold
    p.g = 1e-300;
    assert_eq!(sign(&p), Sign::Undecided);
    let pt = huntmap::map::to_point(&p);
    // a mixed block (g = 0 lanes and the tiny one) and a complex one
    let mut real = pt;
    real.g = 0.0;
    let want_real = huntmap::cpu::sign::sign_point(&real);
    assert_ne!(want_real, Sign::Undecided);
    for pts in [
        vec![pt; 8],
        vec![real, pt, real, real, pt, real, real, real],
    ] {
        for f in [sign_points, sign_points_baseline] {
            let mut out = vec![Sign::Stable; pts.len()];
            f(&pts, &mut out);
            for (q, o) in pts.iter().zip(&out) {
                let want = if q.g == 0.0 {
                    want_real
                } else {
                    Sign::Undecided
                };
                assert_eq!(*o, want, "{q:?}");
            }
        }
    }
}
