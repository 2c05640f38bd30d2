//! Properties over random physically valid vehicles (groups spread over two
//! decades around the built-in vehicle) and random grids.

mod common;

use huntmap::boundary::Boundaries;
use huntmap::fuzz::Rng;
use huntmap::grid::{Axis, Grid, Quantity};
use huntmap::map::{map_grid, Backend, MapOptions, Precision};
use huntmap::model::{Dimensional, Group, Units, Vehicle};
use huntmap::modes::ModeSel;
use huntmap::report::exact_speeds;
use huntmap::vehicle::{from_dimensional, load};

fn random_vehicle(rng: &mut Rng) -> Vehicle {
    common::spread_vehicle(rng)
}

fn random_plane(rng: &mut Rng) -> Grid {
    let n = 28 + rng.below(12);
    let speed = Axis {
        quantity: Quantity::Speed,
        start: rng.uniform(2.0, 20.0),
        end: rng.uniform(150.0, 400.0),
        count: n,
        log: false,
    };
    let other = match rng.below(3) {
        0 => Axis {
            quantity: Quantity::Eps2,
            start: 0.01,
            end: 100.0,
            count: n,
            log: true,
        },
        1 => Axis {
            quantity: Quantity::G,
            start: 0.0,
            end: 2.0,
            count: n,
            log: false,
        },
        _ => Axis {
            quantity: Quantity::Kappa,
            start: 0.05,
            end: 8.0,
            count: n,
            log: true,
        },
    };
    let fixed: Vec<(Quantity, f64)> = [
        (Quantity::G, rng.uniform(0.0, 1.0)),
        (Quantity::Kappa, if rng.chance(0.3) { 0.0 } else { 1.0 }),
    ]
    .into_iter()
    .filter(|(q, _)| *q != other.quantity)
    .collect();
    Grid::new(vec![speed, other], fixed, Units::Imperial).unwrap()
}

/// [slot][iy][ix] largest growth of a run.
fn field(v: &Vehicle, grid: &Grid, backend: Backend, precision: Precision) -> Option<Vec<f32>> {
    let opts = MapOptions {
        backend,
        cpu_precision: precision,
        quiet: true,
        ..MapOptions::default()
    };
    let (nx, ny) = (grid.nx(), grid.ny());
    let mut out = vec![0.0f32; 2 * nx * ny];
    let s = map_grid(v, grid, &[Group::Lateral, Group::Yaw], &opts, |t| {
        let n = t.rows * nx;
        for slot in 0..2 {
            for i in 0..n {
                out[slot * nx * ny + t.row0 * nx + i] = t.at(slot, i).growth;
            }
        }
        Ok(())
    })
    .unwrap();
    if backend == Backend::Gpu && !common::got_gpu(&s.backend, "properties: a GPU field") {
        return None;
    }
    Some(out)
}

#[test]
fn cpu_f64_cpu_f32_and_gpu_agree_away_from_boundaries() {
    let mut rng = Rng::new(42);
    let mut compared = 0;
    for _ in 0..8 {
        let v = random_vehicle(&mut rng);
        let grid = random_plane(&mut rng);
        let (nx, ny) = (grid.nx(), grid.ny());
        let truth = field(&v, &grid, Backend::Cpu, Precision::F64).unwrap();
        for (backend, precision) in [
            (Backend::Cpu, Precision::F32),
            (Backend::Gpu, Precision::F64),
        ] {
            let Some(f) = field(&v, &grid, backend, precision) else {
                continue;
            };
            for slot in 0..2 {
                let at = |x: &Vec<f32>, ix: usize, iy: usize| x[slot * nx * ny + iy * nx + ix];
                for iy in 0..ny {
                    for ix in 0..nx {
                        let s = at(&truth, ix, iy) > 0.0;
                        let near = (iy.saturating_sub(1)..(iy + 2).min(ny)).any(|y| {
                            (ix.saturating_sub(1)..(ix + 2).min(nx))
                                .any(|x| (at(&truth, x, y) > 0.0) != s)
                        });
                        if !near {
                            assert_eq!(
                                at(&f, ix, iy) > 0.0,
                                s,
                                "{backend:?} {precision:?} {:?} {grid:?} at ({ix},{iy})",
                                v.nd
                            );
                            compared += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(compared > 10_000);
}

#[test]
fn every_refined_vertex_satisfies_the_critical_condition() {
    let mut rng = Rng::new(7);
    let mut n = 0;
    for _ in 0..8 {
        let v = random_vehicle(&mut rng);
        let grid = random_plane(&mut rng);
        let groups = [Group::Lateral, Group::Yaw];
        let mut b = Boundaries::new(&v, &grid, &groups).unwrap();
        let opts = MapOptions {
            backend: Backend::Cpu,
            quiet: true,
            ..MapOptions::default()
        };
        map_grid(&v, &grid, &groups, &opts, |t| b.push_tile(t)).unwrap();
        let (xp, yp) = (grid.axes[0].quantity.param(), grid.axes[1].quantity.param());
        for c in &b.curves {
            let base = grid.base_params(&v, c.group).unwrap();
            for vx in &c.vertices {
                let p = base.with(xp, vx.x_nd).with(yp, vx.y_nd);
                let s = huntmap::characteristic::C64::new(0.0, vx.nu);
                // D(i nu) = 0 to 1e-10 of its terms, checked on the 3x3 matrix itself
                assert!(
                    p.det_direct(s).norm() <= 1e-10 * p.char_poly().scale(s),
                    "{vx:?}"
                );
                // and the rank-one identity gives back eps2 and g; K* = -R/Q is itself
                // evaluated with cancellation for some random vehicles (seen: 2e-9
                // at a vertex whose |D| is 6e-17 of its terms), hence 1e-7 here
                let k = p.critical_stiffness(vx.nu);
                assert!(
                    ((k.re - p.eps2) / p.eps2).abs() < 1e-7 && (k.im / k.re - p.g).abs() < 1e-7,
                    "{vx:?} {k} eps2 {} g {} kappa {}",
                    p.eps2,
                    p.g,
                    p.kappa
                );
                n += 1;
            }
        }
    }
    assert!(n > 200, "{n}");
}

#[test]
fn yaw_group_equals_lateral_group_with_the_same_body_inertia() {
    let mut rng = Rng::new(3);
    for _ in 0..200 {
        let mut v = random_vehicle(&mut rng);
        v.nd.sigma = v.nd.rho * v.nd.h * v.nd.h;
        let (speed, g, kappa) = (
            rng.log_uniform(0.02, 5.0),
            rng.uniform(0.0, 2.0),
            rng.log_uniform(0.01, 10.0),
        );
        let mut a = v.params(Group::Lateral, speed);
        let mut b = v.params(Group::Yaw, speed);
        (a.g, b.g, a.kappa, b.kappa) = (g, g, kappa, kappa);
        let (ma, mb) = (a.modes().unwrap(), b.modes().unwrap());
        assert_eq!(ma.modes.len(), mb.modes.len());
        for (x, y) in ma.modes.iter().zip(&mb.modes) {
            assert!((x.s - y.s).norm() <= 1e-9 * x.s.norm().max(1e-9));
            assert_eq!(x.label, y.label);
        }
    }
}

fn random_dimensional(rng: &mut Rng) -> Dimensional {
    let d = load("vehicles/wickens1965-imperial.toml")
        .unwrap()
        .dimensional
        .unwrap();
    let mut f = [0.0; 13];
    for x in f.iter_mut() {
        *x = rng.log_uniform(0.3, 3.0);
    }
    let r_rail = d.r_rail * f[11];
    Dimensional {
        m: d.m * f[0],
        m_body: d.m_body * f[1],
        c: d.c * f[2],
        c_body: d.c_body * f[3],
        k2: d.k2 * f[4],
        h: d.h * f[5],
        l: d.l * f[6],
        r0: d.r0 * f[7],
        f: d.f * f[8],
        f_lat: d.f_lat * f[9],
        w: d.w * f[10],
        r_rail,
        r_wheel: r_rail / rng.uniform(0.6, 0.95),
        delta0: d.delta0 * f[12],
        ..d
    }
}

fn speeds(v: &Vehicle) -> Vec<f64> {
    let mut out = Vec::new();
    for group in [Group::Lateral, Group::Yaw] {
        for mode in [ModeSel::Body, ModeSel::Wheelset] {
            out.extend(
                exact_speeds(v, group, 1.0, mode)
                    .unwrap()
                    .iter()
                    .map(|s| s.speed_ft_s),
            );
            out.push(-1.0); // separator
        }
    }
    out
}

#[test]
fn dimensional_critical_speeds_do_not_depend_on_v0_or_units() {
    let mut rng = Rng::new(11);
    let mut compared = 0;
    for _ in 0..6 {
        let d = random_dimensional(&mut rng);
        let a = from_dimensional("a", d.clone(), 0.0, 1.0, "test").unwrap();
        let scaled = Dimensional {
            v0: d.v0 * rng.uniform(0.3, 3.0),
            ..d.clone()
        };
        let b = from_dimensional("b", scaled, 0.0, 1.0, "test").unwrap();
        let c = from_dimensional("c", d.to_units(Units::Si), 0.0, 1.0, "test").unwrap();
        let (sa, sb, sc) = (speeds(&a), speeds(&b), speeds(&c));
        assert_eq!(sa.len(), sb.len(), "{sa:?} {sb:?}");
        assert_eq!(sa.len(), sc.len());
        for ((x, y), z) in sa.iter().zip(&sb).zip(&sc) {
            assert!((x - y).abs() <= 1e-9 * x.abs(), "V0 scaling: {x} vs {y}");
            assert!((x - z).abs() <= 1e-12 * x.abs(), "SI: {x} vs {z}");
            compared += usize::from(*x > 0.0);
        }
        // the non-dimensional groups do change with V0 (the test is not vacuous)
        assert!((a.nd.mu - b.nd.mu).abs() > 1e-6 * a.nd.mu);
    }
    assert!(compared >= 6, "{compared}");
}
