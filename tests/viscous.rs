//! Viscous suspension damping, K(s) = eps2 + eta s: a real polynomial, checked
//! against an independent real-eigenvalue computation of the state-space matrix.

mod common;
use common::state_space_roots;
use huntmap::boundary::Boundaries;
use huntmap::characteristic::C64;
use huntmap::fuzz::Rng;
use huntmap::grid::{Axis, Grid, Quantity};
use huntmap::map::{map_grid, Backend, MapOptions, Precision};
use huntmap::model::{Group, Param, Params, Units};
use huntmap::vehicle::{builtin, parse};

fn viscous(group: Group, v: f64, eta: f64) -> Params {
    let mut p = builtin().params(group, v);
    (p.g, p.kappa, p.eta) = (0.0, 1.0, eta);
    p
}

#[test]
fn the_polynomial_with_a_damper_is_the_determinant_and_real() {
    let mut rng = Rng::new(5);
    for _ in 0..500 {
        let mut p = viscous(
            Group::Lateral,
            rng.log_uniform(0.02, 5.0),
            rng.log_uniform(1e-3, 10.0),
        );
        p.kappa = if rng.chance(0.3) {
            0.0
        } else {
            rng.log_uniform(0.1, 10.0)
        };
        let cp = p.char_poly();
        assert!(cp.coeffs().iter().all(|c| c.im == 0.0));
        for _ in 0..3 {
            let s = C64::new(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0));
            assert!((cp.eval(s) - p.det_direct(s)).norm() <= 1e-12 * cp.scale(s));
        }
    }
}

#[test]
fn roots_equal_the_state_space_eigenvalues() {
    let mut rng = Rng::new(9);
    for _ in 0..300 {
        let p = viscous(
            if rng.chance(0.5) {
                Group::Lateral
            } else {
                Group::Yaw
            },
            rng.log_uniform(0.05, 3.0),
            rng.log_uniform(1e-3, 5.0),
        );
        let ours = huntmap::roots::roots(&p.char_poly()).unwrap();
        let theirs = state_space_roots(&p);
        assert_eq!(ours.n, theirs.len());
        for s in ours.as_slice() {
            let d = theirs
                .iter()
                .map(|t| (s - t).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 1e-7 * s.norm().max(1e-3), "{s} not among {theirs:?}");
        }
    }
}

fn plane(n: usize) -> Grid {
    Grid::new(
        vec![
            Axis {
                quantity: Quantity::Speed,
                start: 5.0,
                end: 250.0,
                count: n,
                log: false,
            },
            Axis {
                quantity: Quantity::Eta,
                start: 1e-3,
                end: 3.0,
                count: n,
                log: true,
            },
        ],
        vec![(Quantity::G, 0.0), (Quantity::Kappa, 1.0)],
        Units::Imperial,
    )
    .unwrap()
}

#[test]
fn classification_agrees_with_the_real_eigenvalue_reference_away_from_boundaries() {
    let v = builtin();
    let grid = plane(60);
    let xs = grid.model_values(0, &v).unwrap();
    let ys = grid.model_values(1, &v).unwrap();
    for (backend, precision) in [
        (Backend::Cpu, Precision::F64),
        (Backend::Cpu, Precision::F32),
        (Backend::Gpu, Precision::F64),
    ] {
        for group in [Group::Lateral, Group::Yaw] {
            let opts = MapOptions {
                backend,
                cpu_precision: precision,
                quiet: true,
                ..MapOptions::default()
            };
            let mut ours = vec![0.0f32; 60 * 60];
            let summary = map_grid(&v, &grid, &[group], &opts, |t| {
                for i in 0..t.rows * t.nx {
                    ours[t.row0 * t.nx + i] = t.at(0, i).growth;
                }
                Ok(())
            })
            .unwrap();
            if backend == Backend::Gpu
                && !common::got_gpu(&summary.backend, "viscous: the GPU classification")
            {
                continue;
            }
            let base = grid.base_params(&v, group).unwrap();
            let reference: Vec<f64> = (0..60 * 60)
                .map(|k| {
                    let p = base
                        .with(Param::Speed, xs[k % 60])
                        .with(Param::Eta, ys[k / 60]);
                    state_space_roots(&p)
                        .iter()
                        .map(|s| s.re)
                        .fold(f64::NEG_INFINITY, f64::max)
                })
                .collect();
            let (mut compared, mut unstable) = (0, 0);
            for iy in 0..60 {
                for ix in 0..60 {
                    let s = reference[iy * 60 + ix] > 0.0;
                    let near = (iy.saturating_sub(1)..(iy + 2).min(60)).any(|y| {
                        (ix.saturating_sub(1)..(ix + 2).min(60))
                            .any(|x| (reference[y * 60 + x] > 0.0) != s)
                    });
                    if !near {
                        assert_eq!(
                            ours[iy * 60 + ix] > 0.0,
                            s,
                            "{} {group:?} ({ix},{iy})",
                            summary.backend
                        );
                        compared += 1;
                        unstable += usize::from(s);
                    }
                }
            }
            assert!(
                unstable > 50 && compared - unstable > 50,
                "{unstable} of {compared}"
            );
        }
    }
}

#[test]
fn at_the_boundary_a_root_is_on_the_imaginary_axis() {
    let v = builtin();
    let grid = plane(80);
    let mut b = Boundaries::new(&v, &grid, &[Group::Lateral, Group::Yaw]).unwrap();
    let opts = MapOptions {
        backend: Backend::Cpu,
        quiet: true,
        ..MapOptions::default()
    };
    map_grid(&v, &grid, &[Group::Lateral, Group::Yaw], &opts, |t| {
        b.push_tile(t)
    })
    .unwrap();
    let mut n = 0;
    for c in &b.curves {
        let base = grid.base_params(&v, c.group).unwrap();
        for vx in &c.vertices {
            let p = base.with(Param::Speed, vx.x_nd).with(Param::Eta, vx.y_nd);
            let on_axis = state_space_roots(&p).iter().any(|s| {
                s.re.abs() <= 1e-8 * s.norm() && (s.im.abs() - vx.nu).abs() <= 1e-7 * vx.nu
            });
            assert!(on_axis, "{vx:?}");
            // and K* = K(i nu) = eps2 + i eta nu
            let k = p.critical_stiffness(vx.nu);
            assert!(
                ((k.re - p.eps2) / p.eps2).abs() < 1e-7
                    && ((k.im - p.eta * vx.nu) / (p.eta * vx.nu)).abs() < 1e-7
            );
            n += 1;
        }
    }
    assert!(n > 100, "{n}");
}

const IMPERIAL: &str = include_str!("../vehicles/wickens1965-imperial.toml");

#[test]
fn vehicle_files_select_the_damping_law() {
    let viscous = IMPERIAL
        .replace("g = 0.0 ", "damping = \"viscous\"\ng = 0.0 ")
        .replace("V0 = 100.0 ", "c2 = 500.0\nV0 = 100.0 ");
    let v = parse(&viscous, "t").unwrap();
    // eta = 2 c2 l / (m V0)
    assert!((v.nd.eta - 2.0 * 500.0 * 2.5 / (87.0 * 100.0)).abs() < 1e-12);
    let e = parse(&viscous.replace("g = 0.0 ", "g = 0.2 "), "vehicle file t")
        .unwrap_err()
        .to_string();
    assert!(e.contains("field `g`") && e.contains("viscous"), "{e}");
    let e = parse(
        &IMPERIAL.replace("V0 = 100.0 ", "c2 = 500.0\nV0 = 100.0 "),
        "vehicle file t",
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("field `damping`") && e.contains("must be \"viscous\""),
        "{e}"
    );
    let e = parse(&viscous.replace("c2 = 500.0", "c2 = -1"), "vehicle file t")
        .unwrap_err()
        .to_string();
    assert!(e.contains("dimensional.c2") && e.contains(">= 0"), "{e}");
    let e = parse(
        &viscous.replace("\"viscous\"", "\"magnetic\""),
        "vehicle file t",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("field `damping`"), "{e}");
    // a c2 axis is the eta axis it converts to
    let grid = |q: Quantity, a: f64, b: f64| {
        Grid::new(
            vec![
                Axis {
                    quantity: Quantity::Speed,
                    start: 10.0,
                    end: 150.0,
                    count: 20,
                    log: false,
                },
                Axis {
                    quantity: q,
                    start: a,
                    end: b,
                    count: 9,
                    log: true,
                },
            ],
            vec![],
            Units::Imperial,
        )
        .unwrap()
    };
    let f = 2.0 * 2.5 / (87.0 * 100.0);
    let (gc, ge) = (
        grid(Quantity::C2, 10.0, 5000.0),
        grid(Quantity::Eta, 10.0 * f, 5000.0 * f),
    );
    let (a, b) = (
        gc.model_values(1, &v).unwrap(),
        ge.model_values(1, &v).unwrap(),
    );
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() <= 1e-12 * y);
    }
    assert!(
        common::rel(
            gc.axes[1].quantity.from_model(a[3], &v, Units::Imperial),
            gc.axes[1].value(3)
        ) < 1e-12
    );
}
