//! `huntmap design` for vehicles of members and elements (issue #16 item 6): the
//! damping margin (`--min-damping`), the sensitivity of the reported designs and
//! the limiting mode, each against an independent computation written here: the
//! state matrix's eigenvalues by nalgebra's own Schur decomposition (not the
//! crate's balanced Hessenberg QR), a dense speed sweep and a bisection of this
//! file's own, and the limiting mode's eigenvector by inverse iteration.

mod common;

use common::{huntmap, rel, stderr, tmpdir};
use huntmap::general::assemble::real_state_matrix;
use huntmap::general::boundary::{speed_to_file_units, vehicle_at};
use huntmap::general::builtin;
use huntmap::general::design::{
    design, lowest_speed_with, Cell, Criterion, Decisions, GeneralDesignArgs,
};
use huntmap::general::file::GeneralVehicle;
use huntmap::model::Units;
use nalgebra::{Complex, DMatrix, DVector};

type C64 = Complex<f64>;

fn vehicle(name: &str) -> GeneralVehicle {
    builtin(name).unwrap().unwrap()
}

/// The vehicle with every element whose name ends with `suffix` set to `value`.
fn with(mut v: GeneralVehicle, suffix: &str, value: f64) -> GeneralVehicle {
    let mut n = 0;
    for e in v.elements.iter_mut() {
        if e.name.ends_with(suffix) {
            e.value = value;
            n += 1;
        }
    }
    assert!(n > 0, "no element ends with {suffix}");
    v
}

/// The bogie vehicle at primary longitudinal x lateral stiffness.
fn bogie(kx: f64, ky: f64) -> GeneralVehicle {
    with(
        with(vehicle("bogie-vehicle"), "primary-longitudinal", kx),
        "primary-lateral",
        ky,
    )
}

/// Eigenvalues with Im s >= 0 of the real state matrix (no loss factors in these
/// vehicles), by nalgebra's Schur decomposition.
fn eigenvalues(v: &GeneralVehicle, speed: f64) -> Vec<C64> {
    let a = real_state_matrix(v, speed).unwrap().a;
    a.complex_eigenvalues()
        .iter()
        .copied()
        .filter(|s| s.im >= 0.0)
        .collect()
}

/// Fails the criterion: a mode unstable (zeta_min = 0) or a mode's damping ratio
/// below zeta_min; eigenvalues within 1e-9 of the largest |s| are free rigid-body
/// modes (s = 0 to rounding) and left out.
fn fails(v: &GeneralVehicle, speed: f64, zeta_min: f64) -> bool {
    let e = eigenvalues(v, speed);
    let big = e.iter().map(|s| s.norm()).fold(0.0, f64::max);
    e.iter().filter(|s| s.norm() > 1e-9 * big).any(|s| {
        if zeta_min == 0.0 {
            s.re > 0.0
        } else {
            -s.re / s.norm() < zeta_min
        }
    })
}

/// The lowest speed in [lo, hi] at which the criterion fails: a dense sweep of
/// `n` speeds, the first failing interval bisected 60 times. None: holds over it.
fn first_failure(v: &GeneralVehicle, lo: f64, hi: f64, n: usize, zeta_min: f64) -> Option<f64> {
    assert!(!fails(v, lo, zeta_min), "fails at the lowest speed already");
    let sp = |i: usize| lo + (hi - lo) * i as f64 / (n - 1) as f64;
    let k = (1..n).find(|&i| fails(v, sp(i), zeta_min))?;
    let (mut a, mut b) = (sp(k - 1), sp(k));
    for _ in 0..60 {
        let m = 0.5 * (a + b);
        if fails(v, m, zeta_min) {
            b = m;
        } else {
            a = m;
        }
    }
    Some(0.5 * (a + b))
}

fn args(x: &str, y: &str, speed: &str, zeta_min: f64) -> GeneralDesignArgs {
    GeneralDesignArgs {
        vehicle: vehicle("bogie-vehicle"),
        vehicle_source: "bogie-vehicle".into(),
        x: x.into(),
        y: y.into(),
        speed: speed.into(),
        fixed: Vec::new(),
        units: Units::Si,
        tolerance: (0.1, 0.1),
        min_damping: zeta_min,
        png: None,
        svg: None,
        csv: None,
        field: None,
        speed_unit: huntmap::figures::SpeedUnit::Native,
    }
}

const X: &str = "*primary-longitudinal.stiffness:3e6:6e7:4:log";
const Y: &str = "*primary-lateral.stiffness:3e5:1e7:3:log";

#[test]
fn margin_speed_of_each_cell_equals_an_independent_sweep() {
    let zeta = 0.05;
    let d = design(&args(X, Y, "speed:20:300:40", zeta)).unwrap();
    assert_eq!(d.cells.len(), 12);
    let mut checked = 0;
    for (i, c) in d.cells.iter().enumerate() {
        let (kx, ky) = (d.map.axes[0].value(i % 4), d.map.axes[1].value(i / 4));
        let v = bogie(kx, ky);
        if fails(&v, 20.0, zeta) {
            assert_eq!(*c, Cell::UnstableAtStart, "cell {i}");
            continue;
        }
        let want = first_failure(&v, 20.0, 300.0, 600, zeta);
        match (c, want) {
            (Cell::Critical(s, _), Some(w)) => {
                assert!(rel(*s, w) < 1e-6, "cell {i}: {s} vs {w}");
                // the margin speed is at most the critical speed
                let crit = first_failure(&v, 20.0, 300.0, 600, 0.0).unwrap_or(f64::INFINITY);
                assert!(*s <= crit * (1.0 + 1e-9), "cell {i}: {s} above {crit}");
                checked += 1;
            }
            (Cell::Stable, None) => {}
            other => panic!("cell {i}: {other:?}"),
        }
    }
    assert!(checked >= 6, "{checked} cells checked");
}

#[test]
fn sensitivity_equals_independent_evaluations_of_the_moved_designs() {
    for zeta in [0.0, 0.03] {
        let d = design(&args(X, Y, "speed:20:300:40", zeta)).unwrap();
        for (o, det) in std::iter::once((&d.nominal, &d.nominal_detail))
            .chain(d.robust.as_ref().zip(d.robust_detail.as_ref()))
        {
            assert_eq!(det.sensitivity.len(), 4);
            let want_factors = [(0, 0.9), (0, 1.1), (1, 0.9), (1, 1.1)];
            for (s, (axis, f)) in det.sensitivity.iter().zip(want_factors) {
                assert_eq!(s.axis, axis);
                assert!(rel(s.factor, f) < 1e-15);
                let (kx, ky) = if axis == 0 {
                    (o.x * f, o.y)
                } else {
                    (o.x, o.y * f)
                };
                assert_eq!((s.x, s.y), (kx, ky));
                let v = bogie(kx, ky);
                let want = first_failure(&v, 20.0, 300.0, 600, zeta);
                match (s.cell.as_ref().unwrap(), want) {
                    (Cell::Critical(sp, _), Some(w)) => {
                        assert!(rel(*sp, w) < 1e-6, "zeta {zeta}, {s:?}: vs {w}")
                    }
                    (Cell::Stable, None) => {}
                    other => panic!("zeta {zeta}: {other:?}"),
                }
            }
        }
    }
}

/// The eigenvector of `a` for the eigenvalue nearest `s` by inverse iteration.
fn inverse_iteration(a: &DMatrix<f64>, s: C64) -> DVector<C64> {
    let n = a.nrows();
    let shifted = a.map(|x| C64::new(x, 0.0)) - DMatrix::<C64>::identity(n, n) * s;
    let lu = shifted.lu();
    let mut x = DVector::<C64>::from_element(n, C64::new(1.0, 0.3));
    for _ in 0..4 {
        x = lu.solve(&x).unwrap();
        let norm = x.norm();
        x /= C64::new(norm, 0.0);
    }
    x
}

#[test]
fn limiting_mode_is_named_as_an_independent_mode_shape_says() {
    for zeta in [0.0, 0.05] {
        let d = design(&args(X, Y, "speed:20:300:40", zeta)).unwrap();
        let o = &d.nominal;
        let Cell::Critical(speed, freq) = o.cell else {
            panic!("zeta {zeta}: the nominal optimum is {:?}", o.cell);
        };
        let g = d.nominal_detail.governing.as_ref().unwrap();
        let v = bogie(o.x, o.y);
        // just above the independently found lowest speed: the mode that fails
        let want = first_failure(&v, 20.0, 300.0, 600, zeta).unwrap();
        assert!(rel(speed, want) < 1e-6, "{speed} vs {want}");
        let at = want * (1.0 + 1e-7);
        let e = eigenvalues(&v, at);
        let big = e.iter().map(|s| s.norm()).fold(0.0, f64::max);
        let s = *e
            .iter()
            .filter(|s| s.norm() > 1e-9 * big)
            .min_by(|a, b| {
                let key = |s: &C64| if zeta == 0.0 { -s.re } else { -s.re / s.norm() };
                key(a).total_cmp(&key(b))
            })
            .unwrap();
        let f = s.im / (2.0 * std::f64::consts::PI);
        assert!(rel(g.frequency_hz, f) < 1e-4, "{} vs {f}", g.frequency_hz);
        assert!(rel(freq, f) < 1e-4, "{freq} vs {f}");
        if zeta > 0.0 {
            assert!((g.damping_ratio - zeta).abs() < 1e-6, "{}", g.damping_ratio);
        } else {
            assert!(g.damping_ratio.abs() < 1e-6, "{}", g.damping_ratio);
        }
        // every member has mass and yaw inertia: the state is [q; q'], q = (y, psi)
        // per member; kinetic energy of each coordinate m |y|^2, I |psi|^2
        let a = real_state_matrix(&v, at).unwrap().a;
        let x = inverse_iteration(&a, s);
        let n = v.members.len();
        let energy = |i: usize| {
            let m = &v.members[i / 2];
            x[i].norm_sqr()
                * if i.is_multiple_of(2) {
                    m.mass
                } else {
                    m.yaw_inertia
                }
        };
        let top = (0..2 * n)
            .max_by(|&i, &j| energy(i).total_cmp(&energy(j)))
            .unwrap();
        assert_eq!(g.member, v.members[top / 2].name, "zeta {zeta}: {g:?}");
        assert_eq!(
            g.coordinate,
            if top.is_multiple_of(2) {
                "lateral"
            } else {
                "yaw"
            }
        );
        assert_eq!(
            g.kind,
            if v.members[top / 2].contact.is_some() {
                "wheelset"
            } else {
                "body"
            }
        );
        // the named coordinate's energy leads the next by a clear margin
        let mut e: Vec<f64> = (0..2 * n).map(energy).collect();
        e.sort_by(|a, b| b.total_cmp(a));
        assert!(e[0] > 1.02 * e[1], "{e:?}");
    }
}

#[test]
fn zero_margin_gives_byte_identical_outputs_on_the_command_line() {
    let dir = tmpdir("zero-margin");
    let run = |tag: &str, extra: &[&str]| {
        let (png, csv, npy) = (
            dir.join(format!("{tag}.png")),
            dir.join(format!("{tag}.csv")),
            dir.join(format!("{tag}.npy")),
        );
        let mut a: Vec<String> = [
            "design",
            "--vehicle",
            "bogie-vehicle",
            "--x",
            "*primary-longitudinal.stiffness:3e6:6e7:5:log",
            "--y",
            "*primary-lateral.stiffness:3e5:1e7:4:log",
            "--speed",
            "speed:20:300:30",
            "--tolerance",
            "10",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        a.extend(extra.iter().map(|s| s.to_string()));
        for (flag, p) in [("--png", &png), ("--csv", &csv), ("--field", &npy)] {
            a.push(flag.into());
            a.push(p.display().to_string());
        }
        let o = huntmap(&a);
        assert!(o.status.success(), "{}", stderr(&o));
        ["png", "csv", "npy", "json"]
            .map(|e| std::fs::read(dir.join(format!("{tag}.{e}"))).unwrap())
    };
    let plain = run("plain", &[]);
    let zero = run("zero", &["--min-damping", "0"]);
    for (k, e) in ["png", "csv", "npy", "json"].iter().enumerate() {
        assert!(plain[k] == zero[k], "{e} differs");
    }
    // the critical-speed CSV keeps its columns; a margin run names its own
    let csv = String::from_utf8(plain[1].clone()).unwrap();
    assert!(csv.starts_with(
        "*primary-longitudinal.stiffness_N_m,*primary-lateral.stiffness_N_m,critical_speed_m_s,frequency_hz,status\n"
    ));
    let side: serde_json::Value = serde_json::from_slice(&plain[3]).unwrap();
    assert_eq!(side["criterion"]["min_damping_ratio"], 0.0);
    // axes as the 3 x 3 design sidecar gives them: x numpy axis 1, y 0 of the
    // (ny, nx) field, and the speed axis reduced along, without role
    assert_eq!(side["shape"], serde_json::json!([4, 5]));
    assert_eq!(side["axes"][0]["numpy_axis"], 1);
    assert_eq!(side["axes"][1]["numpy_axis"], 0);
    assert_eq!(side["axes"][1]["spacing"], "log");
    let r = &side["reduced_along"];
    assert_eq!(
        (
            &r["name"],
            &r["start"],
            &r["end"],
            &r["count"],
            &r["unit"],
            &r["spacing"]
        ),
        (
            &serde_json::json!("speed"),
            &serde_json::json!(20.0),
            &serde_json::json!(300.0),
            &serde_json::json!(30),
            &serde_json::json!("m/s"),
            &serde_json::json!("linear")
        ),
        "{r}"
    );
    assert!(r.get("role").is_none() && r.get("numpy_axis").is_none());
    assert!(side["fixed"].is_object() && side["fixed"].get("speed").is_none());
    let margin = run("margin", &["--min-damping", "3"]);
    let csv = String::from_utf8(margin[1].clone()).unwrap();
    assert!(csv.contains(",margin_speed_m_s,"), "{csv}");
    let side: serde_json::Value = serde_json::from_slice(&margin[3]).unwrap();
    assert_eq!(side["criterion"]["min_damping_ratio"], 0.03);
    let nom = &side["nominal_optimum"];
    assert!(nom["margin_speed"].is_number(), "{nom}");
    assert_eq!(nom["sensitivity"].as_array().unwrap().len(), 4);
    assert!(nom["governing"]["member"].is_string(), "{nom}");
    assert_eq!(
        nom["governing"]["mode_shape"].as_array().unwrap().len(),
        2 * 7
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn free_rigid_body_mode_is_left_out_of_the_margin() {
    // the wagon's body on lateral springs of stiffness 0: its lateral motion meets
    // no restoring force, a zero eigenvalue at every speed (damped by the lateral
    // dampers, so s = 0 is simple)
    let mut a = args(
        "*-lateral.stiffness:0:1e6:2",
        "*-longitudinal.stiffness:1e6:4e6:2",
        "speed:5:200:40",
        0.02,
    );
    a.vehicle = vehicle("two-axle-wagon");
    a.vehicle_source = "two-axle-wagon".into();
    a.tolerance = (0.0, 0.0);
    let d = design(&a).unwrap();
    for (i, c) in d.cells.iter().enumerate() {
        let (kl, kn) = (d.map.axes[0].value(i % 2), d.map.axes[1].value(i / 2));
        let v = with(
            with(vehicle("two-axle-wagon"), "-lateral", kl),
            "-longitudinal",
            kn,
        );
        if kl == 0.0 {
            let e = eigenvalues(&v, 50.0);
            let big = e.iter().map(|s| s.norm()).fold(0.0, f64::max);
            assert!(
                e.iter().any(|s| s.norm() < 1e-9 * big),
                "no zero eigenvalue: {e:?}"
            );
        }
        if fails(&v, 5.0, 0.02) {
            assert_eq!(*c, Cell::UnstableAtStart, "cell {i}");
            continue;
        }
        let want = first_failure(&v, 5.0, 200.0, 800, 0.02);
        match (c, want) {
            (Cell::Critical(s, _), Some(w)) => assert!(rel(*s, w) < 1e-6, "cell {i}: {s} vs {w}"),
            (Cell::Stable, None) => {}
            other => panic!("cell {i} (lateral {kl}): {other:?}"),
        }
    }
}

#[test]
fn bad_min_damping_is_one_line_naming_the_flag() {
    let dir = tmpdir("bad-margin");
    let csv = dir.join("c.csv");
    for bad in ["-1", "100", "250", "NaN", "inf"] {
        let o = huntmap(&[
            "design",
            "--vehicle",
            "bogie-vehicle",
            "--x",
            "*primary-longitudinal.stiffness:3e6:6e7:2:log",
            "--y",
            "*primary-lateral.stiffness:3e5:1e7:2:log",
            "--speed",
            "speed:20:300:10",
            &format!("--min-damping={bad}"),
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert!(!o.status.success(), "{bad} accepted");
        let e = stderr(&o);
        assert!(e.contains("--min-damping"), "{bad}: {e}");
        assert!(e.contains("0 <= PCT < 100"), "{bad}: {e}");
        assert_eq!(e.trim_end().lines().count(), 1, "{bad}: {e}");
        assert!(!e.contains("panicked"), "{e}");
        assert!(!csv.exists(), "{bad}: an output written");
    }
    // the library refuses the same, as a fraction
    for bad in [-0.01, 1.0, f64::NAN] {
        let e = design(&args(X, Y, "speed:20:300:10", bad))
            .unwrap_err()
            .to_string();
        assert!(e.contains("--min-damping"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn robust_worst_case_is_the_lowest_of_independent_evaluations_in_its_box() {
    let mut a = args(
        "*primary-longitudinal.stiffness:3e6:3e7:12:log",
        "*primary-lateral.stiffness:2e5:2e6:12:log",
        "speed:20:300:40",
        0.0,
    );
    a.tolerance = (0.25, 0.25);
    let d = design(&a).unwrap();
    let r = d.robust.expect("a robust optimum");
    let (ax, ay) = (&d.map.axes[0], &d.map.axes[1]);
    // the box: chart cells within x (1 -+ t), y (1 -+ t), and its corners and edge midpoints
    let mut points: Vec<(f64, f64)> = Vec::new();
    for j in 0..ay.count {
        for i in 0..ax.count {
            let (x, y) = (ax.value(i), ay.value(j));
            let inside =
                |v: f64, c: f64| v >= c * 0.75 * (1.0 - 1e-12) && v <= c * 1.25 * (1.0 + 1e-12);
            if inside(x, r.x) && inside(y, r.y) {
                points.push((x, y));
            }
        }
    }
    assert_eq!(points.len(), 9, "{points:?}");
    for fx in [-1.0, 0.0, 1.0] {
        for fy in [-1.0, 0.0, 1.0] {
            if (fx, fy) != (0.0, 0.0) {
                points.push((r.x * (1.0 + 0.25 * fx), r.y * (1.0 + 0.25 * fy)));
            }
        }
    }
    let (mut low, mut at) = (f64::INFINITY, (0.0, 0.0));
    for &(x, y) in &points {
        let s = first_failure(&bogie(x, y), 20.0, 300.0, 600, 0.0).unwrap_or(f64::INFINITY);
        if s < low {
            (low, at) = (s, (x, y));
        }
    }
    let Cell::Critical(w, _) = r.worst else {
        panic!("worst {:?}", r.worst);
    };
    assert!(rel(w, low) < 1e-6, "{w} vs {low}");
    assert!(rel(r.worst_at.0, at.0) < 1e-12 && rel(r.worst_at.1, at.1) < 1e-12);
    // the robust design holds better over its box than the nominal one over its own
    assert!(
        r.worst.score() >= d.nominal.worst.score(),
        "{:?} vs {:?}",
        r.worst,
        d.nominal.worst
    );
}

#[test]
fn a_nominal_optimum_whose_box_leaves_the_chart_is_said_to_be_no_robust_candidate() {
    // restrained-wheelset, 4 x 4: the nominal optimum is the corner (1e6, 5e6),
    // its +-5 % box half outside the chart. The robust optimum (an inner cell)
    // then has a lower worst case than the nominal's, while the text said its
    // candidates included the nominal optimum
    let a = GeneralDesignArgs {
        vehicle: vehicle("restrained-wheelset"),
        vehicle_source: "restrained-wheelset".into(),
        tolerance: (0.05, 0.05),
        ..args(
            "lateral.stiffness:1e6:5e6:4",
            "longitudinal.stiffness:1e6:5e6:4",
            "speed:50:250:20",
            0.0,
        )
    };
    let d = design(&a).unwrap();
    assert_eq!((d.nominal.ix, d.nominal.iy), (0, 3));
    assert!(!d.nominal_box_in_chart);
    let r = d.robust.expect("a robust optimum");
    assert!(r.worst.score() < d.nominal.worst.score());
    let text = huntmap::general::design::summary(&d);
    assert!(
        text.contains("(not the nominal optimum: its box leaves the chart)")
            && !text.contains("and the nominal optimum")
            && text.contains("note: the nominal optimum's worst case, "),
        "{text}"
    );
    assert_eq!(
        huntmap::general::design::sidecar(&d, "restrained-wheelset")["nominal_box_in_chart"],
        false
    );
    // an inner nominal optimum is a candidate: the robust optimum's worst case
    // is then at least the nominal's
    let a = GeneralDesignArgs {
        vehicle: vehicle("restrained-wheelset"),
        vehicle_source: "restrained-wheelset".into(),
        tolerance: (0.05, 0.05),
        ..args(
            "lateral.stiffness:5e5:5e6:9",
            "longitudinal.stiffness:1e6:2e7:9:log",
            "speed:50:250:20",
            0.0,
        )
    };
    let d = design(&a).unwrap();
    assert!(
        d.nominal_box_in_chart,
        "nominal at cell ({}, {})",
        d.nominal.ix, d.nominal.iy
    );
    let r = d.robust.expect("a robust optimum");
    assert!(r.worst.score() >= d.nominal.worst.score());
    let text = huntmap::general::design::summary(&d);
    assert!(text.contains("and the nominal optimum") && !text.contains("note: the nominal"));
}

/// Without a damping margin `huntmap design` decides whether a cell fails at a
/// speed by the sign kernel (the number of unstable eigenvalues, no spectrum), the
/// spectrum only where the sign kernel is undecided: every cell, its limiting
/// frequency included, equals the spectrum-only search's bit for bit, the same
/// speeds are tried, and the sign kernel decides most of them.
#[test]
fn sign_decided_design_equals_the_spectrum_only_design_cell_for_cell() {
    let d = design(&args(X, Y, "speed:20:300:40", 0.0)).unwrap();
    let speeds: Vec<f64> = (0..d.speed.count).map(|k| d.speed.value(k)).collect();
    let crit = Criterion { min_damping: 0.0 };
    let to_file = |s: f64| speed_to_file_units(&d.map, s);
    let (mut sign, mut spectrum) = (Decisions::default(), Decisions::default());
    let mut critical = 0;
    for (i, c) in d.cells.iter().enumerate() {
        let (x, y) = (d.map.axes[0].value(i % d.nx), d.map.axes[1].value(i / d.nx));
        let (v, _) = vehicle_at(&d.map, &[x, y]).unwrap();
        let (a, da) = lowest_speed_with(&v, &speeds, to_file, crit, true).unwrap();
        let (b, db) = lowest_speed_with(&v, &speeds, to_file, crit, false).unwrap();
        let bits = |c: &Cell| match c {
            Cell::Critical(s, f) => Some((s.to_bits(), f.to_bits())),
            _ => None,
        };
        assert_eq!((a, bits(&a)), (*c, bits(c)), "cell {i}");
        assert_eq!((b, bits(&b)), (*c, bits(c)), "cell {i}: spectrum only");
        assert_eq!(db.sign, 0, "cell {i}");
        assert_eq!(da.sign + da.spectrum, db.spectrum, "cell {i}: speeds tried");
        critical += usize::from(matches!(c, Cell::Critical(..)));
        sign.sign += da.sign;
        sign.spectrum += da.spectrum;
        spectrum.spectrum += db.spectrum;
    }
    eprintln!("sign-decided design: {sign:?}; spectrum only: {spectrum:?}");
    assert!(critical >= 6, "{critical} cells with a critical speed");
    assert!(sign.sign > 0, "{sign:?} of {spectrum:?}");
}
