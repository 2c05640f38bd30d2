//! Numerical extremes: speeds from 0.001 to 10 000 ft/s, g up to 10, kappa up to
//! 100, stiffness ratios 1e-4 to 1e4. No NaN or infinity in any output, and no
//! unflagged wrong sign: wherever f32 cannot settle a sign the point goes to the f64
//! reference, so every reported sign equals the reference's.

mod common;

use huntmap::boundary::Boundaries;
use huntmap::cpu::stability::ABSENT;
use huntmap::grid::{Axis, Grid, Quantity};
use huntmap::map::{map_grid, Backend, MapOptions, Precision};
use huntmap::model::Group;
use huntmap::model::Units;
use huntmap::vehicle::builtin;

fn axis(q: Quantity, start: f64, end: f64, log: bool) -> Axis {
    common::axis(q, start, end, 40, log)
}

fn planes() -> Vec<Grid> {
    let eg = builtin().nd.eps2g;
    // eps2 for stiffness ratios eps2~/eps2 from 1e4 down to 1e-4
    let (e_lo, e_hi) = (eg / 1e4, eg / 1e-4);
    let speed = || axis(Quantity::Speed, 0.001, 10_000.0, true);
    let g = |a, b| Grid::new(a, b, Units::Imperial).unwrap();
    vec![
        g(
            vec![speed(), axis(Quantity::Eps2, e_lo, e_hi, true)],
            vec![(Quantity::G, 0.5), (Quantity::Kappa, 1.0)],
        ),
        g(
            vec![speed(), axis(Quantity::G, 0.0, 10.0, false)],
            vec![(Quantity::Eps2, 0.3), (Quantity::Kappa, 1.0)],
        ),
        g(
            vec![speed(), axis(Quantity::Kappa, 0.001, 100.0, true)],
            vec![(Quantity::Eps2, 0.3), (Quantity::G, 0.5)],
        ),
        g(
            vec![speed(), axis(Quantity::Kappa, 0.001, 100.0, true)],
            vec![(Quantity::Eps2, 0.3), (Quantity::G, 0.0)],
        ),
        g(
            vec![
                axis(Quantity::Eps2, e_lo, e_hi, true),
                axis(Quantity::G, 0.0, 10.0, false),
            ],
            vec![(Quantity::Speed, 100.0), (Quantity::Kappa, 100.0)],
        ),
    ]
}

#[test]
fn extremes_give_finite_outputs_and_the_reference_sign_everywhere() {
    let v = builtin();
    let groups = [Group::Lateral, Group::Yaw];
    let mut flagged_f32 = 0;
    for grid in planes() {
        let xs = grid.model_values(0, &v).unwrap();
        let ys = grid.model_values(1, &v).unwrap();
        let (xp, yp) = (grid.axes[0].quantity.param(), grid.axes[1].quantity.param());
        // the reference's largest growth rate and its root scale, per point
        let mut reference = Vec::new();
        for g in groups {
            let base = grid.base_params(&v, g).unwrap();
            for &y in &ys {
                for &x in &xs {
                    let m = base.with(xp, x).with(yp, y).modes().unwrap();
                    let t = m.least_stable().unwrap().s;
                    reference.push((t.re, t.norm()));
                }
            }
        }
        for (backend, precision) in [
            (Backend::Cpu, Precision::F64),
            (Backend::Cpu, Precision::F32),
            (Backend::Gpu, Precision::F64),
        ] {
            let opts = MapOptions {
                backend,
                cpu_precision: precision,
                quiet: true,
                ..MapOptions::default()
            };
            let mut values = vec![0.0f32; reference.len()];
            let mut b = Boundaries::new(&v, &grid, &groups).unwrap();
            let s = map_grid(&v, &grid, &groups, &opts, |t| {
                let n = t.rows * t.nx;
                for slot in 0..2 {
                    for i in 0..n {
                        let o = t.at(slot, i).to_array();
                        assert!(o[0].is_finite() && o[1].is_finite(), "{o:?}");
                        for &c in &o[2..] {
                            assert!(c.is_finite() || c == ABSENT as f32, "{o:?}");
                        }
                        values[slot * ys.len() * xs.len() + t.row0 * t.nx + i] = o[0];
                    }
                }
                b.push_tile(t)
            })
            .unwrap();
            if backend == Backend::Gpu && !common::got_gpu(&s.backend, "extremes: the GPU planes") {
                continue;
            }
            if s.backend != "cpu-f64" {
                flagged_f32 += s.recomputed_points;
            }
            for (i, (&got, &(re, scale))) in values.iter().zip(&reference).enumerate() {
                if re.abs() > 1e-9 * scale {
                    assert_eq!(
                        got > 0.0,
                        re > 0.0,
                        "{} point {i}: {got} vs reference {re}",
                        s.backend
                    );
                }
            }
            for c in &b.curves {
                for vx in &c.vertices {
                    assert!(vx.x.is_finite() && vx.y.is_finite() && vx.frequency_hz.is_finite());
                    assert!(vx.residual < 1e-10);
                }
            }
        }
    }
    // f32 met points it could not settle, and said so
    assert!(flagged_f32 > 100, "{flagged_f32}");
}

/// Runs the binary; (exit code, stderr).
fn huntmap_err(args: &[&str]) -> (i32, String) {
    let out = common::huntmap(args);
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn values_below_the_promised_floor_are_refused_on_the_command_line() {
    // each was a wrong or failed answer before (issue 11, item 8): a non-finite
    // coefficient, a Schur failure, a wrong sign, +inf where the exact value is negative
    // ("must be 0 or lie within" but for speed, which is > 0 by its own rule)
    let rule = "lie within 1e-9..1e9 in magnitude";
    let cases: [(&[&str], &str); 6] = [
        (
            &["--x", "speed:1e-300:1e-299:4"],
            "axis speed START: speed = 1e-300 ft/s (1.000e-302 non-dimensional)",
        ),
        (
            &["--x", "speed:5:250:4", "--fixed", "kappa=4.9e-324"],
            "--fixed kappa=5e-324: kappa = 5e-324",
        ),
        (
            &["--x", "eps2:0.1:1:4", "--fixed", "speed=1e-19"],
            "--fixed speed=1e-19: speed = 1e-19 ft/s (1.000e-21 non-dimensional)",
        ),
        (
            &["--x", "eps2:0.1:1:4", "--fixed", "speed=1e-50"],
            "--fixed speed=1e-50: speed = 1e-50 ft/s",
        ),
        (
            &[
                "--x",
                "speed:5:250:4",
                "--fixed",
                "kappa=1e-80",
                "--fixed",
                "g=0.5",
            ],
            "--fixed kappa=1e-80: kappa = 1e-80",
        ),
        (
            &["--x", "speed:5:250:4", "--y", "g:1e-300:1:3:log"],
            "axis g START: g = 1e-300",
        ),
    ];
    for (args, want) in cases {
        let mut a = vec!["map"];
        a.extend_from_slice(args);
        a.extend_from_slice(&["--backend", "cpu"]);
        let (code, err) = huntmap_err(&a);
        assert_eq!(code, 1, "{args:?}: {err}");
        let line = err
            .lines()
            .find(|l| l.starts_with("huntmap: error:"))
            .unwrap_or("");
        assert!(
            line.contains(want) && line.contains(rule),
            "{args:?}: {err}"
        );
        assert!(line.len() < 300, "{line}");
    }
    // zero stays allowed where it was, and the edges of the range are accepted
    for args in [
        &[
            "--x",
            "speed:5:250:4",
            "--fixed",
            "g=0",
            "--fixed",
            "kappa=0",
            "--fixed",
            "epsg=0",
        ][..],
        &["--x", "speed:5:250:4", "--y", "alpha:-0.3:0.7:11"][..],
        &["--x", "speed:5:250:4", "--y", "g:1e-9:1:3:log"][..],
        &["--x", "speed:1e-7:1e-6:3", "--fixed", "eps2=1e9"][..],
    ] {
        let mut a = vec!["map"];
        a.extend_from_slice(args);
        a.extend_from_slice(&["--backend", "cpu"]);
        let (code, err) = huntmap_err(&a);
        assert_eq!(code, 0, "{args:?}: {err}");
    }
}

#[test]
fn a_linear_axis_through_zero_hits_zero_exactly() {
    // -0.3 + 0.3 * 1.0 is 5.6e-17 in floating point: below the floor, so 0 instead
    let a = Axis::parse("alpha:-0.3:0.7:11", "--y").unwrap();
    assert_eq!(a.value(3), 0.0);
    assert!((a.value(4) - 0.1).abs() < 1e-15);
    // an axis that does not cross zero keeps its small first value
    let a = Axis::parse("speed:1e-7:100:4", "--x").unwrap();
    assert_eq!(a.value(0), 1e-7);
}

#[test]
fn errors_print_floats_in_short_form() {
    for (args, want) in [
        (
            &["--x", "speed:5:250:4", "--fixed", "g=-1e-300"][..],
            "--fixed g: must be >= 0, got -1e-300",
        ),
        (
            &["--x", "speed:1e-300:1e-301:4"][..],
            "START 1e-300 must be below END 1e-301",
        ),
        (
            &["--x", "alpha:1e300:-1e300:4", "--fixed", "speed=10"][..],
            "START 1e300 must be below END -1e300",
        ),
    ] {
        let mut a = vec!["map"];
        a.extend_from_slice(args);
        let (code, err) = huntmap_err(&a);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains(want), "{err}");
        assert!(err.lines().all(|l| l.len() < 300), "{err}");
    }
}

#[test]
fn vehicle_file_errors_print_floats_in_short_form() {
    let dir = std::env::temp_dir().join(format!("huntmap-ext-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let veh = dir.join("tiny-g.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/vehicles/wickens1965.toml"
    ))
    .unwrap()
    .replace("g = 0.0 ", "g = 1e-300 ");
    std::fs::write(&veh, text).unwrap();
    let (code, err) = huntmap_err(&["report", "--vehicle", veh.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.trim_end().ends_with("got 1e-300"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
