//! The lane (SIMD) kernel against the scalar twin, bit for bit: every instruction
//! level this CPU runs, f64 and f32, on the mapper planes and on random vehicles
//! and planes (degrees changing inside a block, zero roots, viscous dampers).

mod common;
use common::axis;

use huntmap::cpu::lanes::{has_lanes, lanes, level_from, run_tile_values, Level};
use huntmap::cpu::real::Real;
use huntmap::cpu::stability::{stability_run, Setup, OUT_WIDTH, P_NONE};
use huntmap::fuzz::Rng;
use huntmap::grid::{Axis, Grid, Quantity};
use huntmap::model::{Group, Units, Vehicle};
use huntmap::vehicle::builtin;

use huntmap::map::to_point as point;

/// The kernel's set-up of a whole one- or two-axis grid, both groups.
fn setup<T: Real>(v: &Vehicle, grid: &Grid) -> (Setup<T>, Vec<T>, Vec<T>) {
    let base = grid.base_params(v, Group::Lateral).unwrap();
    let xs = grid.model_values(0, v).unwrap();
    let ys = if grid.axes.len() > 1 {
        grid.model_values(1, v).unwrap()
    } else {
        vec![]
    };
    let s = Setup {
        base: point(&base),
        rho_b: [
            T::from_f64(v.rho_b(Group::Lateral)),
            T::from_f64(v.rho_b(Group::Yaw)),
        ],
        n_groups: 2,
        x_param: grid.axes[0].quantity.param() as u32,
        y_param: grid
            .axes
            .get(1)
            .map_or(P_NONE, |a| a.quantity.param() as u32),
        nx: grid.nx() as u32,
        ny: grid.ny() as u32,
    };
    let cv = |x: Vec<f64>| x.into_iter().map(T::from_f64).collect::<Vec<T>>();
    (s, cv(xs), cv(ys))
}

/// The scalar twin, row by row (what `huntmap::cpu::run_tile` runs), before the
/// f32 store.
fn scalar<T: Real>(s: &Setup<T>, xs: &[T], ys: &[T]) -> Vec<T> {
    let nx = s.nx as usize;
    let ny = s.ny as usize;
    let mut out = vec![T::ZERO; s.n_groups as usize * ny * nx * OUT_WIDTH];
    for (row, chunk) in out.chunks_mut(nx * OUT_WIDTH).enumerate() {
        stability_run(s, xs, ys, row / ny, row % ny, 0, nx, chunk);
    }
    out
}

/// Bit-for-bit equality of every value at every level; returns the points compared.
fn check<T: Real>(v: &Vehicle, grid: &Grid, what: &str) -> usize {
    let (s, xs, ys) = setup::<T>(v, grid);
    let want = scalar(&s, &xs, &ys);
    for level in Level::all_available() {
        let got = run_tile_values(level, &s, &xs, &ys);
        assert_eq!(got.len(), want.len());
        for (i, (a, b)) in got.iter().zip(&want).enumerate() {
            let (a, b) = (a.to_f64(), b.to_f64());
            assert!(
                a.to_bits() == b.to_bits(),
                "{what}, {}: value {} of point {} differs: lanes {a:e}, scalar {b:e}",
                level.name(),
                i % OUT_WIDTH,
                i / OUT_WIDTH
            );
        }
    }
    want.len() / OUT_WIDTH
}

/// `Level::all_available` (the levels every comparison here runs) holds exactly
/// the levels whose instructions this CPU reports, best first, the baseline last:
/// on an AVX2 + FMA CPU the AVX2 copies are compared too.
#[test]
fn every_level_the_cpu_runs_is_compared() {
    let all = Level::all_available();
    assert_eq!(all.last(), Some(&Level::Baseline), "{all:?}");
    let order = [Level::Avx512, Level::Avx2, Level::Baseline];
    let rank = |l: &Level| order.iter().position(|o| o == l).unwrap();
    assert!(all.windows(2).all(|w| rank(&w[0]) < rank(&w[1])), "{all:?}");
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::is_x86_feature_detected as has;
        assert_eq!(all.contains(&Level::Avx512), has!("avx512f"), "{all:?}");
        assert_eq!(
            all.contains(&Level::Avx2),
            has!("avx2") && has!("fma"),
            "{all:?}"
        );
    }
    #[cfg(not(target_arch = "x86_64"))]
    assert_eq!(all, vec![Level::Baseline]);
    // rows per block: two 256-bit registers per value at AVX2, one 512-bit at
    // AVX-512; f64 at the baseline is the scalar twin itself (one row)
    for (level, f64_rows, f32_rows) in [
        (Level::Avx512, 8, 16),
        (Level::Avx2, 8, 16),
        (Level::Baseline, 1, 8),
    ] {
        assert_eq!(lanes(level, 8), f64_rows, "{}", level.name());
        assert_eq!(lanes(level, 4), f32_rows, "{}", level.name());
        assert_eq!(has_lanes(level, 8), level != Level::Baseline);
        assert!(has_lanes(level, 4));
    }
}

/// `HUNTMAP_SIMD` lowers the level: `baseline` always, `avx2` where the CPU runs
/// it; unset, another value or a level the CPU lacks give the best level.
#[test]
fn huntmap_simd_lowers_the_level() {
    let best = Level::all_available()[0];
    assert_eq!(level_from(None), best);
    assert_eq!(level_from(Some("baseline")), Level::Baseline);
    let avx2 = if Level::Avx2.available() {
        Level::Avx2
    } else {
        best
    };
    assert_eq!(level_from(Some("avx2")), avx2);
    assert_eq!(level_from(Some("AVX2 ")), best);
    assert_eq!(level_from(Some("")), best);
    assert_eq!(level_from(Some("avx512")), best);
}

/// The planes of `tests/mapper.rs` (row counts that are no multiple of the lanes
/// included).
fn mapper_planes() -> Vec<(&'static str, Grid)> {
    let sv = |n| axis(Quantity::Speed, 5.0, 250.0, n, false);
    let e2 = |n| axis(Quantity::Eps2, 0.01, 100.0, n, true);
    let g = |f: Vec<(Quantity, f64)>, a: Vec<Axis>| Grid::new(a, f, Units::Imperial).unwrap();
    vec![
        (
            "speed x eps2, g = 0.5, kappa = 1",
            g(
                vec![(Quantity::G, 0.5), (Quantity::Kappa, 1.0)],
                vec![sv(72), e2(64)],
            ),
        ),
        (
            "speed x eps2, g = 0, kappa = 0",
            g(
                vec![(Quantity::G, 0.0), (Quantity::Kappa, 0.0)],
                vec![sv(72), e2(64)],
            ),
        ),
        (
            "speed x eps2, g = 0, kappa = 1",
            g(
                vec![(Quantity::G, 0.0), (Quantity::Kappa, 1.0)],
                vec![sv(72), e2(61)],
            ),
        ),
        (
            "g x speed, eps2 = 0.3, kappa = 1",
            g(
                vec![(Quantity::Eps2, 0.3), (Quantity::Kappa, 1.0)],
                vec![axis(Quantity::G, 0.0, 2.0, 64, false), sv(67)],
            ),
        ),
        (
            "speed x kappa from 0, g = 0.5 (degree 4 and 6 in one block)",
            g(
                vec![(Quantity::G, 0.5)],
                vec![sv(50), axis(Quantity::Kappa, 0.0, 3.0, 13, false)],
            ),
        ),
        (
            "speed x eta, g = 0 (viscous)",
            g(
                vec![(Quantity::G, 0.0), (Quantity::Kappa, 1.0)],
                vec![sv(50), axis(Quantity::Eta, 0.0, 2.0, 19, false)],
            ),
        ),
        (
            "speed alone, g = 0.2",
            g(vec![(Quantity::G, 0.2)], vec![sv(300)]),
        ),
        (
            // rows of g = 0 (real polynomials) and g > 0 in one block: the
            // lanes' block-uniform shortcut for complex polynomials must not
            // apply to it
            "speed x g from 0, kappa = 1 (real and complex polynomials in one block)",
            g(
                vec![(Quantity::Kappa, 1.0)],
                vec![sv(60), axis(Quantity::G, 0.0, 1.0, 21, false)],
            ),
        ),
    ]
}

#[test]
fn lanes_equal_the_scalar_twin_on_the_mapper_planes_f64() {
    let v = builtin();
    for (name, grid) in mapper_planes() {
        check::<f64>(&v, &grid, name);
    }
}

#[test]
fn lanes_equal_the_scalar_twin_on_the_mapper_planes_f32() {
    let v = builtin();
    for (name, grid) in mapper_planes() {
        check::<f32>(&v, &grid, name);
    }
}

/// Lanes that leave the block's warm step and come back: a kappa axis from 0
/// (the first row of the first block has 4 roots, the block's other rows 6, so
/// they run warm alone on the scalar path, from their own linear prediction),
/// an alpha axis through 0 along x (at alpha = 0 every lane has an exact zero
/// root and 5 others: the whole block goes cold, and warms up again after), and
/// eps2g = 0 with alpha = 0 (two exact zero roots, the 4 others warm in the block
/// with the coefficients shifted down), each in f64 and f32, row counts no
/// multiple of the lanes.
#[test]
fn lanes_leaving_and_rejoining_the_block_equal_the_scalar_twin() {
    let sv = |n| axis(Quantity::Speed, 5.0, 250.0, n, false);
    let g = |f: Vec<(Quantity, f64)>, a: Vec<Axis>| Grid::new(a, f, Units::Imperial).unwrap();
    let v = builtin();
    let mut w = builtin();
    w.nd.eps2g = 0.0;
    let planes = [
        (
            "speed x kappa from 0, g = 0.5",
            &v,
            g(
                vec![(Quantity::G, 0.5)],
                vec![sv(57), axis(Quantity::Kappa, 0.0, 3.0, 19, false)],
            ),
        ),
        (
            "alpha through 0 x eps2, g = 0.5, kappa = 1",
            &v,
            g(
                vec![
                    (Quantity::G, 0.5),
                    (Quantity::Kappa, 1.0),
                    (Quantity::Speed, 60.0),
                ],
                vec![
                    axis(Quantity::Alpha, -1.0, 1.0, 41, false),
                    axis(Quantity::Eps2, 0.01, 100.0, 21, true),
                ],
            ),
        ),
        (
            "speed x alpha through 0, eps2g = 0, g = 0.5, kappa = 1",
            &w,
            g(
                vec![(Quantity::G, 0.5), (Quantity::Kappa, 1.0)],
                vec![sv(49), axis(Quantity::Alpha, -1.0, 1.0, 21, false)],
            ),
        ),
    ];
    for (name, veh, grid) in planes {
        check::<f64>(veh, &grid, &format!("{name}, f64"));
        check::<f32>(veh, &grid, &format!("{name}, f32"));
    }
}

#[test]
fn lanes_equal_the_scalar_twin_on_random_vehicles() {
    let mut rng = Rng::new(2026);
    let mut points = 0;
    for case in 0..24 {
        let mut v = builtin();
        for x in [
            &mut v.nd.alpha,
            &mut v.nd.rho,
            &mut v.nd.sigma,
            &mut v.nd.j,
            &mut v.nd.mu,
            &mut v.nd.mu_lat,
            &mut v.nd.eps2,
            &mut v.nd.eps2g,
        ] {
            *x *= rng.log_uniform(0.1, 10.0);
        }
        let n = 20 + rng.below(30);
        let other = match rng.below(4) {
            0 => axis(Quantity::Eps2, 0.01, 100.0, n, true),
            1 => axis(Quantity::G, 0.0, 3.0, n, false),
            2 => axis(Quantity::Kappa, 0.0, 8.0, n, false),
            _ => axis(Quantity::Alpha, -2.0, 2.0, n, false),
        };
        let mut fixed = vec![];
        if other.quantity != Quantity::G {
            fixed.push((Quantity::G, *rng.pick(&[0.0, 0.1, 0.5, 2.0])));
        }
        if other.quantity != Quantity::Kappa {
            fixed.push((Quantity::Kappa, *rng.pick(&[0.0, 1.0, 4.0])));
        }
        let speed = axis(
            Quantity::Speed,
            rng.uniform(1.0, 20.0),
            rng.uniform(100.0, 500.0),
            n + rng.below(40),
            false,
        );
        let grid = Grid::new(vec![speed, other], fixed, Units::Imperial).unwrap();
        points += check::<f64>(&v, &grid, &format!("random case {case}, f64"));
        points += check::<f32>(&v, &grid, &format!("random case {case}, f32"));
    }
    assert!(points > 20_000);
}

/// The zero-frequency rule (`classify`, `static_divergence`): at alpha < 0 the
/// real parts of the coefficients change sign and for g > 0 the largest growth
/// may be a static divergence, a positive real root of P0 (g = 0) at frequency 0.
/// Planes over negative alpha at g = 0, 1e-9 (the command line's floor) and 0.5;
/// the g > 0 planes must hold such divergences, or the comparison would not test
/// the rule.
fn negative_alpha_planes() -> Vec<(String, f64, Grid)> {
    let mut planes = vec![];
    for g in [0.0, 1e-9, 0.5] {
        for kappa in [0.0, 1.0] {
            let grid = Grid::new(
                vec![
                    axis(Quantity::Speed, 5.0, 250.0, 45, false),
                    axis(Quantity::Alpha, -2.0, -0.01, 37, false),
                ],
                vec![
                    (Quantity::G, g),
                    (Quantity::Kappa, kappa),
                    (Quantity::Eps2, 0.3),
                ],
                Units::Imperial,
            )
            .unwrap();
            planes.push((
                format!("speed x alpha < 0, g = {g}, kappa = {kappa}"),
                g,
                grid,
            ));
        }
        let grid = Grid::new(
            vec![
                axis(Quantity::Eps2, 0.01, 100.0, 41, true),
                axis(Quantity::Alpha, -1.0, 1.0, 30, false),
            ],
            vec![
                (Quantity::G, g),
                (Quantity::Kappa, 1.0),
                (Quantity::Speed, 60.0),
            ],
            Units::Imperial,
        )
        .unwrap();
        planes.push((format!("eps2 x alpha -1..1, g = {g}"), g, grid));
    }
    planes
}

fn check_negative_alpha<T: Real>() {
    let v = builtin();
    for (name, g, grid) in negative_alpha_planes() {
        check::<T>(&v, &grid, &name);
        if g > 0.0 {
            // static divergences present: growth > 0 at frequency exactly 0
            let (s, xs, ys) = setup::<T>(&v, &grid);
            let out = scalar(&s, &xs, &ys);
            let statics = out
                .chunks(OUT_WIDTH)
                .filter(|o| o[0].to_f64() > 0.0 && o[0].to_f64() < 1e30 && o[1] == T::ZERO)
                .count();
            assert!(statics > 0, "{name}: no static divergence in the plane");
        }
    }
}

#[test]
fn lanes_follow_the_zero_frequency_rule_at_negative_alpha_f64() {
    check_negative_alpha::<f64>();
}

#[test]
fn lanes_follow_the_zero_frequency_rule_at_negative_alpha_f32() {
    check_negative_alpha::<f32>();
}
