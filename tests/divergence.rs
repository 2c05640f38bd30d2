//! The zero-frequency rule (README, "How it computes"): a divergence (negative
//! conicity, alpha < 0) is unstable for every loss factor g, on every backend.
//!
//! The independent truth is the real state matrix of the equations of motion with
//! the static stiffness K = eps2 (what the loss-factor law gives at zero frequency),
//! whose eigenvalues nalgebra's real Schur decomposition finds without the
//! characteristic polynomial; and the sign of D(0) = eps2 mu mu' alpha.

mod common;
use common::tmpdir as temp_dir;

use huntmap::fuzz::Rng;
use huntmap::grid::{Axis, Grid, Quantity};
use huntmap::map::{map_grid, Backend, MapOptions, Precision};
use huntmap::model::{Group, Params, Units, Vehicle};
use nalgebra::DMatrix;

fn random_negative_cone(rng: &mut Rng) -> Vehicle {
    let mut v = common::spread_vehicle(rng);
    v.nd.alpha = -v.nd.alpha;
    if rng.chance(0.2) {
        // down to the edge of the range: alpha = -1e-6 (the issue's case)
        v.nd.alpha = -rng.log_uniform(1e-6, 1e-3);
    }
    v
}

/// Largest real eigenvalue of the state matrix [[0, I], [-M^-1 K, -M^-1 C]] of
/// M q'' + C q' + K q = 0 (docs/MODEL.md §3, s = d/dt, coordinates psi_w, psi_y, psi_b)
/// with the static stiffness K = eps2; kappa > 0. Also the largest Re of all.
fn static_state_matrix_roots(p: &Params) -> (Option<f64>, f64) {
    assert!(p.kappa > 0.0);
    let m = [p.kappa, p.kappa * p.j, 0.5 * p.rho_b];
    let c = [
        [p.mu_lat / p.v + p.eta, 0.0, -p.eta],
        [0.0, p.mu / p.v, 0.0],
        [-p.eta, 0.0, p.eta],
    ];
    let k = [
        [p.eps2g + p.eps2, -p.mu_lat, -p.eps2],
        [p.mu * p.alpha, 0.0, 0.0],
        [-p.eps2, 0.0, p.eps2],
    ];
    let a = DMatrix::from_fn(6, 6, |i, j| match (i < 3, j < 3) {
        (true, true) => 0.0,
        (true, false) => f64::from(i == j - 3),
        (false, true) => -k[i - 3][j] / m[i - 3],
        (false, false) => -c[i - 3][j - 3] / m[i - 3],
    });
    let ev = a.complex_eigenvalues();
    let scale = ev.iter().map(|e| e.norm()).fold(0.0, f64::max);
    let real = ev
        .iter()
        .filter(|e| e.im.abs() <= 1e-9 * scale)
        .map(|e| e.re)
        .fold(None, |acc: Option<f64>, x| {
            Some(acc.map_or(x, |a| a.max(x)))
        });
    let top = ev.iter().map(|e| e.re).fold(f64::NEG_INFINITY, f64::max);
    (real, top)
}

/// The largest growth rate of each point of a speed axis, lateral then yaw, or None
/// where the GPU backend is not available.
fn growths(v: &Vehicle, grid: &Grid, backend: Backend, precision: Precision) -> Option<Vec<f32>> {
    let opts = MapOptions {
        backend,
        cpu_precision: precision,
        quiet: true,
        ..MapOptions::default()
    };
    let nx = grid.nx();
    let mut out = vec![0.0f32; 2 * nx];
    let s = map_grid(v, grid, &[Group::Lateral, Group::Yaw], &opts, |t| {
        for slot in 0..2 {
            for i in 0..t.rows * nx {
                out[slot * nx + t.row0 * nx + i] = t.at(slot, i).growth;
            }
        }
        Ok(())
    })
    .unwrap();
    if backend == Backend::Gpu && !common::got_gpu(&s.backend, "divergence: a GPU field") {
        return None;
    }
    Some(out)
}

#[test]
fn negative_conicity_diverges_for_every_loss_factor_on_every_backend() {
    let mut rng = Rng::new(11);
    let mut checked = 0;
    for case in 0..10 {
        let v = random_negative_cone(&mut rng);
        let kappa = if case % 4 == 3 {
            0.0
        } else {
            rng.log_uniform(0.1, 4.0)
        };
        let nx = 24;
        let speeds = Axis {
            quantity: Quantity::Speed,
            start: rng.uniform(1.0, 10.0),
            end: rng.uniform(100.0, 400.0),
            count: nx,
            log: true,
        };
        let xs = speeds.values();
        // 1e-9: the smallest loss factor the command line and vehicle files accept
        // (the issue's 1e-12 is below the 1e-9..1e9 floor; the reference is checked
        // there below)
        for g in [0.0, 1e-9, 0.5] {
            let grid = Grid::new(
                vec![speeds],
                vec![(Quantity::G, g), (Quantity::Kappa, kappa)],
                Units::Imperial,
            )
            .unwrap();
            let runs = [
                (Backend::Cpu, Precision::F64, 1e-6), // stored as f32
                (Backend::Cpu, Precision::F32, 1e-3),
                (Backend::Gpu, Precision::F64, 1e-3),
            ];
            for (backend, precision, tol) in runs {
                let Some(f) = growths(&v, &grid, backend, precision) else {
                    continue;
                };
                for (slot, group) in [Group::Lateral, Group::Yaw].into_iter().enumerate() {
                    for (ix, &speed) in xs.iter().enumerate() {
                        let mut p = v.params(group, v.v_from_ft_s(speed));
                        (p.g, p.kappa) = (g, kappa);
                        let got = f[slot * nx + ix] as f64;
                        let what = format!(
                            "{backend:?} {precision:?} g {g} kappa {kappa} {group:?} at {speed} ft/s, {:?}",
                            v.nd
                        );
                        // D(0) = eps2 mu mu' alpha < 0: a real root s > 0 exists
                        assert!(p.eps2 * p.mu * p.mu_lat * p.alpha < 0.0);
                        assert!(got > 0.0, "stable? {got} {what}");
                        if kappa > 0.0 {
                            let (div, top) = static_state_matrix_roots(&p);
                            let div = div.expect("a real eigenvalue");
                            assert!(div > 0.0, "{div} {what}");
                            // the largest growth rate is at least the divergence's
                            assert!(got >= div * (1.0 - tol), "{got} < {div} {what}");
                            if g == 0.0 {
                                // every root is physical: the whole spectrum
                                assert!(
                                    (got - top).abs() <= tol * top.abs().max(div),
                                    "{got} vs {top} {what}"
                                );
                            }
                            // the f64 reference lists the divergence as a real mode,
                            // down to g = 1e-12
                            for g_ref in [g, 1e-12] {
                                let m = p.with(huntmap::model::Param::G, g_ref).modes().unwrap();
                                assert!(
                                    m.modes.iter().any(|x| {
                                        x.s.im == 0.0 && common::rel(x.s.re, div) < 1e-6
                                    }),
                                    "{:?} {div} g {g_ref} {what}",
                                    m.modes
                                );
                                assert!(m.least_stable().unwrap().s.re > 0.0);
                            }
                        }
                        checked += 1;
                    }
                }
            }
        }
    }
    assert!(checked >= 10 * 3 * 2 * 2 * 24, "{checked}");
}

#[test]
fn positive_conicity_is_left_to_the_positive_frequency_rule() {
    // alpha > 0: every coefficient of P0 is >= 0, so (Descartes) no positive real
    // root, and the static polynomial adds no mode; the state matrix agrees
    let mut rng = Rng::new(5);
    for _ in 0..200 {
        let mut v = random_negative_cone(&mut rng);
        v.nd.alpha = -v.nd.alpha;
        let mut p = v.params(Group::Lateral, rng.log_uniform(0.01, 4.0));
        p.kappa = rng.log_uniform(0.1, 4.0);
        let (div, _) = static_state_matrix_roots(&p);
        assert!(div.is_none_or(|d| d < 0.0), "{div:?} {p:?}");
        p.g = 0.5;
        let m = p.modes().unwrap();
        assert!(m.modes.iter().all(|x| x.s.im > 0.0), "{:?}", m.modes);
    }
}

fn negative_cone_file(dir: &std::path::Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/vehicles/wickens1965.toml"
    ))
    .unwrap()
    .replace("alpha = 0.5714285714285714", "alpha = -0.2")
    .replace("name = \"wickens1965\"", "name = \"negcone\"");
    assert!(text.contains("alpha = -0.2"));
    let path = dir.join("negcone.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn huntmap(args: &[&str]) -> (bool, String, String) {
    let out = common::huntmap(args);
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_issue_command_is_unstable_everywhere_for_every_g() {
    // the issue's g = 1e-12 is now below the 1e-9 floor; 1e-9 failed the same way
    for g in ["0", "1e-9", "0.5"] {
        let fixed = format!("g={g}");
        let (ok, out, err) = huntmap(&[
            "map",
            "--x",
            "speed:5:250:50",
            "--fixed",
            "alpha=-1",
            "--fixed",
            &fixed,
            "--backend",
            "cpu",
        ]);
        assert!(ok, "{err}");
        assert!(out.contains("unstable at 50 of 50 points"), "g {g}: {out}");
    }
}

#[test]
fn design_of_a_negative_cone_is_never_stable_over_the_range() {
    let dir = temp_dir("design");
    let veh = negative_cone_file(&dir);
    let (ok, out, err) = huntmap(&[
        "design",
        "--vehicle",
        veh.to_str().unwrap(),
        "--stiffness",
        "eps2:0.01:100:8:log",
        "--damping",
        "g:0:2:4",
        "--speed",
        "speed:1:250:16",
        "--backend",
        "cpu",
        "--quiet",
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains(", 0 where the criterion holds over the whole range"),
        "{out}"
    );
    assert!(
        !out.contains("is stable over the whole speed range"),
        "{out}"
    );
    assert!(out.contains("divergence"), "{out}");
    assert!(!out.contains("NaN"), "{out}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn report_of_a_negative_cone_gives_the_divergence_and_no_nan() {
    let dir = temp_dir("report");
    let veh = negative_cone_file(&dir);
    let (ok, out, err) = huntmap(&["report", "--vehicle", veh.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(!out.contains("NaN"), "{out}");
    assert_eq!(
        out.matches("divergence (a real root s > 0").count(),
        2,
        "{out}"
    );
    assert!(out.contains("not defined for alpha < 0"), "{out}");
    // eq. 11's frequency belongs to eq. 10's speed, eq. 21 to the body's hunting
    for form in ["eq. 11 its frequency", "eq. 21 least g"] {
        let line = out.lines().find(|l| l.contains(form)).unwrap();
        assert!(line.contains("not defined for alpha < 0"), "{line}");
    }
    // alpha = 0 exactly: no coupling, a neutral root, not a divergence
    let zero = dir.join("zero.toml");
    let text = std::fs::read_to_string(&veh).unwrap();
    std::fs::write(&zero, text.replace("alpha = -0.2", "alpha = 0")).unwrap();
    let (ok, out0, err) = huntmap(&["report", "--vehicle", zero.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(!out0.contains("divergence"), "{out0}");
    assert!(
        out0.contains("not defined for alpha = 0 (no kinematic coupling"),
        "{out0}"
    );
    let (ok, json, err) = huntmap(&["report", "--vehicle", veh.to_str().unwrap(), "--json"]);
    assert!(ok, "{err}");
    let j: serde_json::Value = serde_json::from_str(&json).unwrap();
    for group in ["lateral", "yaw"] {
        let d = &j["groups"][group]["divergence"];
        assert_eq!(d["onset_speed_ft_s"], 0.0, "{json}");
        assert!(d["growth_rate_at_lowest_speed"].as_f64().unwrap() > 0.0);
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_sweep_of_alpha_with_a_sample_on_zero_finds_the_divergence_boundary_there() {
    use huntmap::critical::{critical_values, Sweep};
    use huntmap::model::Param;
    use huntmap::modes::ModeSel;
    // alpha from -1 to 1 at V = 50 ft/s: unstable below 0 (a divergence), stable
    // up to the body crossing near 0.113, unstable above. With 11 samples alpha = 0
    // is a sample whose root is s = 0 exactly; the sweep found nothing (the sample
    // was stepped over as noise and its neighbours are both unstable). D(0) =
    // eps2 mu mu' alpha vanishes at alpha = 0 exactly; the other critical value is
    // the one a sampling without 0 (10 and 20 samples) finds.
    let p = huntmap::vehicle::builtin().params(Group::Lateral, 0.5);
    let crit = |n| {
        let s = Sweep::new(Param::Alpha, -1.0, 1.0, n, false).unwrap();
        critical_values(&p, &s, ModeSel::LeastStable).unwrap()
    };
    let (on, off, off20) = (crit(11), crit(10), crit(20));
    assert_eq!(on.len(), 2, "{on:?}");
    assert_eq!((on[0].value, on[0].nu, on[0].onset), (0.0, 0.0, false));
    for other in [&off, &off20] {
        assert_eq!(other.len(), 2, "{other:?}");
        assert!(other[0].value.abs() < 1e-12 && !other[0].onset, "{other:?}");
        assert!((on[1].value - other[1].value).abs() < 1e-12 * on[1].value);
        assert!((on[1].nu - other[1].nu).abs() < 1e-9 * on[1].nu);
        assert!(on[1].onset && other[1].onset);
    }
}

#[test]
fn a_map_across_zero_conicity_draws_the_divergence_boundary_at_alpha_zero() {
    // alpha x speed, both groups: alpha < 0 diverges at every speed and D(0) =
    // eps2 mu mu' alpha vanishes at alpha = 0 exactly, so each of the 64 rows
    // crosses there in each group (no sample lies on 0). The boundary dropped
    // all 128 as "no crossing (a label change)": its refinement took a real root
    // at s = 0 for no zero of the growth rate; the one-axis sweep found it.
    let d = temp_dir("div-map");
    let csv = d.join("b.csv");
    let o = common::huntmap(&[
        "map",
        "--x",
        "alpha:-0.3:0.6:60",
        "--y",
        "speed:5:150:64",
        "--backend",
        "cpu",
        "--quiet",
        "--boundary",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "curve,alpha,speed_ft_s,frequency_hz,group,mode,unstable_side,field"
    );
    let mut at_zero = [0usize; 2];
    for l in lines {
        let f: Vec<&str> = l.split(',').collect();
        let alpha: f64 = f[1].parse().unwrap();
        if f[5] == "other" {
            assert!(alpha.abs() < 1e-12, "{l}");
            assert_eq!(f[3].parse::<f64>().unwrap(), 0.0, "{l}");
            assert_eq!(f[6], "-x", "{l}");
            at_zero[usize::from(f[4] == "yaw")] += 1;
        } else {
            // the hunting boundaries all lie at alpha > 0
            assert!(alpha > 0.0, "{l}");
        }
    }
    assert_eq!(at_zero, [64, 64]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_sample_at_alpha_zero_keeps_the_body_crossing_beside_it() {
    // alpha:-0.3:0.3:61 has a sample at 0 exactly, where the growth rate is 0 (a
    // root s = 0). The edge [0, 0.01] holds the body crossing at alpha = 0.00699
    // (eps2 = 0.01, 80 ft/s); Brent returned the end at 0 instead, a second
    // `other` vertex at alpha = 0 took the body crossing's place
    let d = temp_dir("div-sample");
    let (two, one) = (d.join("two.csv"), d.join("one.csv"));
    for (args, out) in [
        (
            &["--x", "alpha:-0.3:0.3:61", "--y", "eps2:0.01:10:64:log"][..],
            &two,
        ),
        // the one-axis critical values of the first row, no sample on 0
        (&["--x", "alpha:-0.3:0.3:600", "--fixed", "eps2=0.01"], &one),
    ] {
        let o = common::huntmap(
            &[
                &[
                    "map",
                    "--fixed",
                    "speed=80",
                    "--group",
                    "lateral",
                    "--backend",
                    "cpu",
                    "--quiet",
                ][..],
                args,
                &["--boundary", out.to_str().unwrap()],
            ]
            .concat(),
        );
        assert!(o.status.success(), "{}", common::stderr(&o));
    }
    let rows = |p: &std::path::Path| -> Vec<Vec<String>> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let two = rows(&two);
    // one divergence vertex per row, at alpha = 0 with the unstable side below
    let other: Vec<&Vec<String>> = two.iter().filter(|r| r[5] == "other").collect();
    assert_eq!(other.len(), 64);
    assert!(
        other.iter().all(|r| r[1] == "0" && r[6] == "-x"),
        "{other:?}"
    );
    // the first row's body crossing, as the one-axis sweep refines it
    let want: f64 = rows(&one)
        .iter()
        .find(|r| r[1] == "least_stable" && r[6] == "body")
        .unwrap()[2]
        .parse()
        .unwrap();
    let got: Vec<f64> = two
        .iter()
        .filter(|r| r[2] == "0.01" && r[5] == "body" && r[7] == "least_stable")
        .map(|r| r[1].parse().unwrap())
        .collect();
    assert_eq!(got.len(), 1, "{got:?}");
    assert!((got[0] - want).abs() < 1e-9 * want, "{} vs {want}", got[0]);
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn with_a_loss_factor_every_row_crosses_at_alpha_zero() {
    // g = 0.5: the root next to s = 0 leaves the physical roots (Im s < 0, or
    // an Im s of rounding) just above alpha = 0, so the growth rate jumps there
    // and Brent's point could hold another mode: 3 of the yaw group's 64 rows
    // lost their vertex as "a label change", and the one-axis sweep of the row
    // at eps2 = 0.0645 found no critical value
    let d = temp_dir("div-g");
    let (b, one) = (d.join("b.csv"), d.join("one.csv"));
    let o = common::huntmap(&[
        "map",
        "--x",
        "alpha:-0.3:0.6:60",
        "--y",
        "eps2:0.01:10:64:log",
        "--fixed",
        "speed=80",
        "--fixed",
        "g=0.5",
        "--backend",
        "cpu",
        "--boundary",
        b.to_str().unwrap(),
    ]);
    let text = String::from_utf8_lossy(&o.stdout).to_string();
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert!(text.contains(" 0 sign changes dropped"), "{text}");
    let rows = std::fs::read_to_string(&b).unwrap();
    let mut at_zero = [0usize; 2];
    for l in rows.lines().skip(1) {
        let f: Vec<&str> = l.split(',').collect();
        if f[5] == "other" {
            assert_eq!(f[1], "0", "{l}");
            at_zero[usize::from(f[4] == "yaw")] += 1;
        }
    }
    assert_eq!(at_zero, [64, 64]);
    let o = common::huntmap(&[
        "map",
        "--x",
        "alpha:-0.3:0.6:60",
        "--fixed",
        "eps2=0.06449466771037624",
        "--fixed",
        "speed=80",
        "--fixed",
        "g=0.5",
        "--group",
        "yaw",
        "--backend",
        "cpu",
        "--quiet",
        "--boundary",
        one.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let csv = std::fs::read_to_string(&one).unwrap();
    let crit: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(crit.len(), 1, "{csv}");
    assert!(
        crit[0].starts_with("yaw,least_stable,0,0,0,0,other,stable above"),
        "{csv}"
    );
    let _ = std::fs::remove_dir_all(&d);
}
