//! The design chart: reduced values against an independent exact sweep, the
//! optimum, stable cells, outputs.

use huntmap::critical::{critical_values, Sweep};
use huntmap::design::{design, optimum, write_outputs, DesignRequest, Governing};
use huntmap::grid::{Axis, Quantity};
use huntmap::map::{Backend, MapOptions};
use huntmap::model::{Group, Param, Units};
use huntmap::modes::ModeSel;
use huntmap::vehicle::builtin;

fn request(speed_hi: f64) -> DesignRequest {
    DesignRequest {
        vehicle: builtin(),
        stiffness: Axis {
            quantity: Quantity::Eps2,
            start: 0.01,
            end: 100.0,
            count: 40,
            log: true,
        },
        damping: Axis {
            quantity: Quantity::G,
            start: 0.0,
            end: 2.0,
            count: 12,
            log: false,
        },
        speed: Axis {
            quantity: Quantity::Speed,
            start: 1.0,
            end: speed_hi,
            count: 96,
            log: false,
        },
        kappa: 1.0,
        groups: vec![Group::Lateral, Group::Yaw],
        units: Units::Imperial,
        options: MapOptions {
            backend: Backend::Cpu,
            quiet: true,
            ..MapOptions::default()
        },
    }
}

/// Lowest onset by a fine, independent speed sweep of each group (1-hi ft/s).
fn independent(eps2: f64, g: f64, hi: f64) -> Option<f64> {
    independent_with(eps2, Param::G, g, hi)
}

/// The same with the damping `damping` (g or eta) set to `value`.
fn independent_with(eps2: f64, damping: Param, value: f64, hi: f64) -> Option<f64> {
    let v = builtin();
    let mut best: Option<f64> = None;
    for group in [Group::Lateral, Group::Yaw] {
        let mut p = v.params(group, 1.0).with(damping, value);
        (p.eps2, p.kappa) = (eps2, 1.0);
        let sweep = Sweep::new(
            Param::Speed,
            v.v_from_ft_s(1.0),
            v.v_from_ft_s(hi),
            3000,
            false,
        )
        .unwrap();
        if let Some(c) = critical_values(&p, &sweep, ModeSel::LeastStable)
            .unwrap()
            .into_iter()
            .find(|c| c.onset)
        {
            let s = v.speed_ft_s(c.value);
            best = Some(best.map_or(s, |b: f64| b.min(s)));
        }
    }
    best
}

#[test]
fn reduced_speeds_equal_an_independent_exact_sweep() {
    let req = request(250.0);
    let d = design(&req).unwrap();
    let v = builtin();
    let xs = d.grid.model_values(0, &v).unwrap();
    let ys = d.grid.model_values(1, &v).unwrap();
    let mut checked = 0;
    for k in (0..d.cells.len()).step_by(7) {
        let (ix, iy) = (k % d.nx, k / d.nx);
        let want = independent(xs[ix], ys[iy], 250.0);
        let got = d.cells[k].speed_ft_s;
        match (got, want) {
            (Some(a), Some(b)) => {
                assert!(((a - b) / b).abs() < 1e-8, "cell ({ix},{iy}): {a} vs {b}")
            }
            (None, None) => {}
            other => panic!("cell ({ix},{iy}): {other:?}"),
        }
        checked += 1;
    }
    assert!(checked > 60);
    assert_eq!(d.unrefined, 0);
    // all four instabilities govern somewhere in this volume
    for g in [
        Governing::BodyYaw,
        Governing::WheelsetsInPhase,
        Governing::WheelsetsInAntiphase,
    ] {
        assert!(d.cells.iter().any(|c| c.governing == g), "{g:?}");
    }
}

#[test]
fn the_optimum_beats_every_cell_and_stays_in_bounds() {
    let req = request(250.0);
    let d = design(&req).unwrap();
    let o = optimum(&req, &d).unwrap();
    let best_cell = d
        .cells
        .iter()
        .filter_map(|c| c.speed_ft_s)
        .fold(0.0, f64::max);
    let s = o.speed_ft_s.expect("no stable design in this volume");
    assert!(s >= best_cell - 1e-9, "{s} < {best_cell}");
    assert!((0.01..=100.0).contains(&o.eps2) && (0.0..=2.0).contains(&o.g));
    // it is what it says: the exact lowest onset there
    let again = independent(o.eps2, o.g, 250.0).unwrap();
    assert!(((again - s) / s).abs() < 1e-8, "{again} vs {s}");
}

#[test]
fn cells_stable_over_the_range_are_marked_and_are_stable() {
    let req = request(40.0);
    let d = design(&req).unwrap();
    let v = builtin();
    let xs = d.grid.model_values(0, &v).unwrap();
    let ys = d.grid.model_values(1, &v).unwrap();
    let stable: Vec<usize> = (0..d.cells.len())
        .filter(|&k| d.cells[k].speed_ft_s.is_none())
        .collect();
    assert!(
        stable.len() > 20 && stable.len() < d.cells.len(),
        "{}",
        stable.len()
    );
    for &k in stable.iter().step_by(5) {
        let (ix, iy) = (k % d.nx, k / d.nx);
        assert_eq!(d.cells[k].governing, Governing::None);
        assert_eq!(independent(xs[ix], ys[iy], 40.0), None, "cell ({ix},{iy})");
    }
    let dir = std::env::temp_dir().join(format!("huntmap-design-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let o = optimum(&req, &d).unwrap();
    let (png, npy, csv) = (dir.join("d.png"), dir.join("d.npy"), dir.join("d.csv"));
    write_outputs(&req, &d, &o, Some(&png), Some(&npy), Some(&csv)).unwrap();
    let bytes = std::fs::read(&npy).unwrap();
    let values: Vec<f32> = bytes[128..]
        .chunks(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    assert_eq!(values.len(), d.nx * d.ny);
    for &k in &stable {
        assert_eq!(values[k], -1.0);
    }
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with(
        "eps2,g,lowest_critical_speed_ft_s,frequency_hz,governing,stable_over_range,refined\n"
    ));
    assert_eq!(text.lines().count(), 1 + d.nx * d.ny);
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("d.json")).unwrap()).unwrap();
    assert_eq!(side["shape"], serde_json::json!([d.ny, d.nx]));
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (1600, 1200));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_viscous_design_chart_has_the_damper_as_its_axis() {
    let mut req = request(250.0);
    req.damping = Axis {
        quantity: Quantity::Eta,
        start: 0.0,
        end: 2.0,
        count: 10,
        log: false,
    };
    let d = design(&req).unwrap();
    assert_eq!(d.grid.axes[1].quantity, Quantity::Eta);
    let v = builtin();
    let xs = d.grid.model_values(0, &v).unwrap();
    let ys = d.grid.model_values(1, &v).unwrap();
    // spot checks against a direct sweep with the damper set
    for k in (0..d.cells.len()).step_by(37) {
        let (ix, iy) = (k % d.nx, k / d.nx);
        // the vehicle's g is 0: only the damper damps
        let best = independent_with(xs[ix], Param::Eta, ys[iy], 250.0);
        match (d.cells[k].speed_ft_s, best) {
            (Some(a), Some(b)) => assert!(((a - b) / b).abs() < 1e-8, "({ix},{iy}) {a} vs {b}"),
            (None, None) => {}
            other => panic!("({ix},{iy}) {other:?}"),
        }
    }
}
