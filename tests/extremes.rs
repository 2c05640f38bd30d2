//! Numerical extremes: speeds from 0.001 to 10 000 ft/s, g up to 10, kappa up to
//! 100, stiffness ratios 1e-4 to 1e4. No NaN or infinity in any output, and no
//! unflagged wrong sign: wherever f32 cannot settle a sign the point goes to the f64
//! reference, so every reported sign equals the reference's.

use huntmap::boundary::Boundaries;
use huntmap::cpu::stability::ABSENT;
use huntmap::grid::{Axis, Grid, Quantity};
use huntmap::map::{map_grid, Backend, MapOptions, Precision};
use huntmap::model::Group;
use huntmap::model::Units;
use huntmap::vehicle::builtin;

fn axis(q: Quantity, start: f64, end: f64, log: bool) -> Axis {
    Axis {
        quantity: q,
        start,
        end,
        count: 40,
        log,
    }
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
                        let o = &t.data[(slot * n + i) * 4..(slot * n + i + 1) * 4];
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
            if backend == Backend::Gpu && !s.backend.starts_with("gpu") {
                assert!(std::env::var_os("CI").is_none(), "CI needs the GPU adapter");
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
