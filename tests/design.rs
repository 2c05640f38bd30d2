//! The design chart: reduced values against an independent exact sweep, the
//! optimum, stable cells, outputs; the damping margin against state-space
//! eigenvalues; the robust optimum's worst case against a dense sweep of its box;
//! the governing instability; dimensional axes; the memory check.

mod common;
use common::rel;
use common::state_space_roots;
use huntmap::critical::{critical_values, Sweep};
use huntmap::design::{
    analyse, chart, design, margin, optimum, robust_optimum, sensitivity, write_outputs,
    DesignRequest, Governing, Optimum,
};
use huntmap::grid::{Axis, Quantity};
use huntmap::map::{Backend, MapOptions};
use huntmap::model::{Group, Param, Units};
use huntmap::modes::{Label, ModeSel};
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
        min_damping: 0.0,
        tolerance: [0.05, 0.05],
    }
}

/// The request's stiffness x damping x speed grid.
fn volume(req: &DesignRequest) -> huntmap::grid::Grid {
    huntmap::grid::Grid::new(
        vec![req.stiffness, req.damping, req.speed],
        vec![(Quantity::Kappa, req.kappa)],
        req.units,
    )
    .unwrap()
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

/// The lowest [`independent`] critical speed (up to 250 ft/s) over an n x n
/// sweep of the box eps2 x (1 +/- 5 %), g x (1 +/- 5 %).
fn box_sweep(eps2: f64, g: f64, n: usize) -> f64 {
    let mut dense = f64::INFINITY;
    for i in 0..n {
        for j in 0..n {
            let a = -1.0 + 2.0 * i as f64 / (n - 1) as f64;
            let b = -1.0 + 2.0 * j as f64 / (n - 1) as f64;
            let s = independent(eps2 * (1.0 + 0.05 * a), g * (1.0 + 0.05 * b), 250.0)
                .unwrap_or(f64::INFINITY);
            dense = dense.min(s);
        }
    }
    dense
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
    let a = analyse(&req, &d).unwrap();
    let (png, npy, csv) = (dir.join("d.png"), dir.join("d.npy"), dir.join("d.csv"));
    let svg = dir.join("d.svg");
    write_outputs(&req, &d, &a, Some(&png), Some(&svg), Some(&npy), Some(&csv)).unwrap();
    // the SVG is the same chart as a vector picture: it parses, at the PNG's size
    let tree = resvg::usvg::Tree::from_str(
        &std::fs::read_to_string(&svg).unwrap(),
        &resvg::usvg::Options::default(),
    )
    .expect("the design chart's SVG parses");
    assert_eq!(
        (tree.size().width(), tree.size().height()),
        (1600.0, 1200.0)
    );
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
        "eps2,g,lowest_critical_speed_ft_s,frequency_hz,governing,stable_over_range,refined,fails_at_lowest_speed\n"
    ));
    assert_eq!(text.lines().count(), 1 + d.nx * d.ny);
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.join("d.json")).unwrap()).unwrap();
    assert_eq!(side["shape"], serde_json::json!([d.ny, d.nx]));
    // a 2-D field: x is numpy axis 1, y numpy axis 0; speed was reduced along
    assert_eq!(side["axes"][0]["name"], "eps2");
    assert_eq!(side["axes"][0]["numpy_axis"], 1);
    assert_eq!(side["axes"][1]["name"], "g");
    assert_eq!(side["axes"][1]["numpy_axis"], 0);
    assert_eq!(side["axes"].as_array().unwrap().len(), 2);
    assert_eq!(side["reduced_along"]["name"], "speed");
    // the optima named by the axes, with the sensitivity of each
    for key in ["nominal_optimum", "robust_optimum"] {
        let o = &side[key];
        assert!(
            o["eps2"]["value"].is_f64() && o["g"]["value"].is_f64(),
            "{o}"
        );
        assert_eq!(o["sensitivity"].as_array().unwrap().len(), 4);
    }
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

/// The smallest damping ratio -Re s/|s| of every eigenvalue of both groups at
/// speed `ft_s` with eps2 and a viscous damper eta.
fn min_zeta_state_space(eps2: f64, eta: f64, ft_s: f64) -> f64 {
    let v = builtin();
    [Group::Lateral, Group::Yaw]
        .iter()
        .flat_map(|&g| {
            let mut p = v.params(g, v.v_from_ft_s(ft_s));
            (p.g, p.kappa, p.eta, p.eps2) = (0.0, 1.0, eta, eps2);
            state_space_roots(&p)
        })
        .map(|s| -s.re / s.norm())
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn the_damping_margin_speed_equals_a_state_space_computation() {
    let mut req = request(250.0);
    req.stiffness.count = 8;
    req.damping = Axis {
        quantity: Quantity::Eta,
        start: 0.05,
        end: 2.0,
        count: 4,
        log: false,
    };
    req.speed.count = 64;
    req.min_damping = 0.02;
    let d = design(&req).unwrap();
    let v = builtin();
    let xs = d.grid.model_values(0, &v).unwrap();
    let ys = d.grid.model_values(1, &v).unwrap();
    let mut found = 0;
    for k in 0..d.cells.len() {
        let (ix, iy) = (k % d.nx, k / d.nx);
        // dense sweep of the state-space damping ratios, then bisection
        let f = |s: f64| min_zeta_state_space(xs[ix], ys[iy], s) - 0.02;
        let n = 2500;
        let speeds: Vec<f64> = (0..n)
            .map(|i| 1.0 + 249.0 * i as f64 / (n - 1) as f64)
            .collect();
        let first = speeds.iter().position(|&s| f(s) < 0.0);
        if first == Some(0) {
            // failing from the start of the range: the chart says so
            assert!(d.cells[k].speed_ft_s.unwrap() <= 1.0, "cell ({ix},{iy})");
            continue;
        }
        let want = first.map(|i| {
            let (mut lo, mut hi) = (speeds[i - 1], speeds[i]);
            for _ in 0..80 {
                let m = 0.5 * (lo + hi);
                if f(m) < 0.0 {
                    hi = m
                } else {
                    lo = m
                }
            }
            hi
        });
        match (d.cells[k].speed_ft_s, want) {
            (Some(a), Some(b)) => {
                assert!(rel(a, b) < 1e-8, "cell ({ix},{iy}): {a} vs {b}");
                found += 1;
            }
            (None, None) => {}
            other => panic!("cell ({ix},{iy}): {other:?}"),
        }
    }
    assert!(found >= 8, "{found}");
    // the margin speed is below the critical speed, and zeta_min = 0 gives it back
    let mut crit = req.clone();
    crit.min_damping = 0.0;
    let c = design(&crit).unwrap();
    for (m, z) in d.cells.iter().zip(&c.cells) {
        if let (Some(a), Some(b)) = (m.speed_ft_s, z.speed_ft_s) {
            assert!(a <= b * (1.0 + 1e-9), "{a} > {b}");
        }
    }
}

#[test]
fn the_robust_worst_case_equals_a_dense_sweep_of_its_box() {
    let req = request(250.0);
    let d = design(&req).unwrap();
    let (o, w) = robust_optimum(&req, &d).unwrap().expect("a box fits");
    let worst = w.speed_ft_s.expect("stable box");
    // the worst case is where it says
    let again = independent(w.eps2, w.g, 250.0).unwrap();
    assert!(rel(again, worst) < 1e-8, "{again} vs {worst}");
    assert!(
        (w.eps2 / o.eps2 - 1.0).abs() <= 0.05 + 1e-12 && (w.g / o.g - 1.0).abs() <= 0.05 + 1e-12
    );
    // a dense independent sweep of the box finds nothing lower
    let dense = box_sweep(o.eps2, o.g, 21);
    assert!(
        rel(worst, dense) < 1e-6,
        "worst {worst} vs dense sweep {dense}"
    );
    // and it beats the nominal optimum's worst case
    let nominal = optimum(&req, &d).unwrap();
    let nw = huntmap::design::worst_case(&req, nominal.eps2, nominal.g).unwrap();
    assert!(worst >= nw.speed_ft_s.unwrap() - 1e-9);
    // the sensitivity is the lowest critical speed at each axis +/- 5 %
    let s = sensitivity(&req, &o).unwrap();
    for (i, (fx, fy)) in s.factors.iter().enumerate() {
        let want = independent(o.eps2 * fx, o.g * fy, 250.0).unwrap();
        assert!(rel(s.speed_ft_s[i].unwrap(), want) < 1e-8);
    }
}

/// Largest least-stable growth rate of one group between 45 and 60 ft/s at eps2,
/// g, by a dense sweep (0.002 ft/s): (growth, ft/s).
fn dense_peak(group: Group, eps2: f64, g: f64) -> (f64, f64) {
    let v = builtin();
    let mut p = v.params(group, 1.0).with(Param::G, g);
    (p.eps2, p.kappa) = (eps2, 1.0);
    (0..=7500)
        .map(|i| 45.0 + 0.002 * i as f64)
        .map(|s| {
            let m = p.with(Param::Speed, v.v_from_ft_s(s)).modes().unwrap();
            (m.least_stable().unwrap().s.re, s)
        })
        .fold(
            (f64::NEG_INFINITY, 0.0),
            |a, b| if b.0 > a.0 { b } else { a },
        )
}

#[test]
fn the_governing_instability_is_named_by_its_group_and_mode() {
    // the design: eps2 = 0.364404, g = 0.6032
    let req = request(250.0);
    let (eps2, g) = (0.364404, 0.6032);
    let m = margin(
        &req,
        &Optimum {
            eps2,
            g,
            speed_ft_s: None,
            governing: Governing::None,
        },
    )
    .unwrap()
    .expect("a closing window below the critical speed");
    let (lat, at_lat) = dense_peak(Group::Lateral, eps2, g);
    let (yaw, _) = dense_peak(Group::Yaw, eps2, g);
    // the window is the lateral group's: its peak just below zero near 52.6 ft/s,
    // the yaw group's far below (the issue: about -1.5e-3)
    assert!(
        lat < 0.0 && lat > -1e-6 && (at_lat - 52.6).abs() < 0.1,
        "{lat} at {at_lat}"
    );
    assert!(yaw < -1e-4, "{yaw}");
    let v = builtin();
    let (group, label) = m.governing.group_and_mode().unwrap();
    assert_eq!(group, Group::Lateral, "{m:?}");
    assert!(
        (m.value - lat).abs() < 1e-9 && (m.speed_ft_s - at_lat).abs() < 0.01,
        "{m:?}"
    );
    // the label is the maps' label of the least stable lateral mode there
    let mut p = v
        .params(Group::Lateral, v.v_from_ft_s(m.speed_ft_s))
        .with(Param::G, g);
    (p.eps2, p.kappa) = (eps2, 1.0);
    assert_eq!(label, p.modes().unwrap().least_stable().unwrap().label);
    assert_eq!(m.governing, Governing::of(Group::Lateral, label));
    // what limits the design: the yaw group's wheelset mode on the imaginary axis
    // at the lowest critical speed, the lateral group still stable there
    let crit = independent(eps2, g, 250.0).unwrap();
    let at = |group: Group| {
        let mut p = v.params(group, v.v_from_ft_s(crit)).with(Param::G, g);
        (p.eps2, p.kappa) = (eps2, 1.0);
        *p.modes().unwrap().least_stable().unwrap()
    };
    let (yaw_mode, lat_mode) = (at(Group::Yaw), at(Group::Lateral));
    assert!(yaw_mode.s.re.abs() < 1e-9 && yaw_mode.label == Label::Wheelset);
    assert!(lat_mode.s.re < 0.0);
    let s = sensitivity(
        &req,
        &Optimum {
            eps2,
            g,
            speed_ft_s: None,
            governing: Governing::None,
        },
    )
    .unwrap();
    // the knife edge of the issue: eps2 x 1.05 and g x 0.95 fall into the window
    assert!(
        s.speed_ft_s[1].unwrap() < 55.0 && s.speed_ft_s[2].unwrap() < 55.0,
        "{s:?}"
    );
}

#[test]
fn a_design_on_dimensional_axes_names_them_in_the_runs_units() {
    let v = huntmap::vehicle::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/vehicles/wickens1965-si.toml"
    ))
    .unwrap();
    let req = DesignRequest {
        vehicle: v.clone(),
        stiffness: Axis::parse("k2:1e4:1e7:24:log", "--stiffness").unwrap(),
        damping: Axis::parse("c2:0:1e5:8", "--damping").unwrap(),
        speed: Axis::parse("speed:0.3:76:64", "--speed").unwrap(),
        units: Units::Si,
        ..request(250.0)
    };
    let d = design(&req).unwrap();
    let a = analyse(&req, &d).unwrap();
    let text = huntmap::design::summary(&req, &a);
    assert!(!text.contains("ft/s") && text.contains(" m/s"), "{text}");
    assert!(text.contains("k2 = ") && text.contains(" N/m,") && text.contains("c2 = "));
    assert!(text.contains(" N s/m"), "{text}");
    let side = huntmap::design::sidecar(&req, &d, &a);
    let o = &side["nominal_optimum"];
    assert_eq!(o["k2"]["unit"], "N/m");
    assert_eq!(o["c2"]["unit"], "N s/m");
    assert!(o.get("eps2").is_none() && o.get("g").is_none());
    let k2 = o["k2"]["value"].as_f64().unwrap();
    assert!(
        rel(
            Quantity::K2.to_model(k2, &v, Units::Si).unwrap(),
            a.nominal.eps2
        ) < 1e-12
    );
    // speeds in m/s: the ft/s value times 0.3048
    let sp = o["lowest_speed"].as_f64().unwrap();
    assert!(rel(sp, a.nominal.speed_ft_s.unwrap() * 0.3048) < 1e-12);
    assert_eq!(side["axes"][0]["name"], "k2");
    assert_eq!(side["axes"][0]["numpy_axis"], 1);
    assert_eq!(side["axes"][1]["numpy_axis"], 0);
    assert_eq!(side["speed_unit"], "m/s");
    // the CSV's columns carry the SI units, named as every CSV names them
    let csv = huntmap::design::to_csv(&req, &d).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "k2_N_m,c2_N_s_m,lowest_critical_speed_m_s,frequency_hz,governing,stable_over_range,refined,fails_at_lowest_speed"
    );
    // the chart: optimum markers at the designs in the axes' units, inside the
    // axes; colour bar and contour labels in m/s
    let fig = chart(&req, &d, &a).unwrap();
    let p = &fig.panels[0];
    // the texts without a dot (contour and marker labels) are the panel's notes
    let texts: Vec<_> = p
        .notes
        .iter()
        .map(|n| (n.at, n.text.clone(), n.color))
        .collect();
    assert!(fig.title.contains("m/s") && p.colorbar.as_ref().unwrap().title.contains("[m/s]"));
    assert!(!texts.is_empty() && texts.iter().all(|t| t.1.ends_with(" m/s")));
    let r = a.robust.unwrap().optimum;
    let c2 = Quantity::C2.from_model(r.g, &v, Units::Si);
    let k2r = Quantity::K2.from_model(r.eps2, &v, Units::Si);
    // the robust optimum's dot first, then the nominal's; their texts beside them
    assert_eq!(p.markers.len(), 2);
    let m = &p.markers[0];
    assert!(rel(m.0 .0, k2r) < 1e-12 && (m.0 .1 - c2).abs() <= 1e-9 * c2.max(1.0));
    let k2n = Quantity::K2.from_model(a.nominal.eps2, &v, Units::Si);
    assert!(rel(p.markers[1].0 .0, k2n) < 1e-12);
    for m in &p.markers {
        assert!(
            (1e4..=1e7).contains(&m.0 .0) && (0.0..=1e5).contains(&m.0 .1),
            "{m:?}"
        );
        assert!(m.1.is_empty(), "a dot with its text on it: {m:?}");
    }
    assert!(texts
        .iter()
        .any(|t| t.1.starts_with("robust ") && t.1.contains("m/s")));
}

#[test]
fn contour_labels_keep_clear_of_each_other_and_of_the_dots() {
    let req = request(250.0);
    let d = design(&req).unwrap();
    let a = analyse(&req, &d).unwrap();
    let fig = chart(&req, &d, &a).unwrap();
    let p = &fig.panels[0];
    let texts: Vec<_> = p
        .notes
        .iter()
        .map(|n| (n.at, n.text.clone(), n.color))
        .collect();
    let labels = texts
        .iter()
        .filter(|t| !t.1.starts_with("robust") && !t.1.starts_with("nominal"))
        .count();
    assert!(labels >= 1 && texts.len() == labels + 2, "{:?}", texts);
    let frac = |q: (f64, f64)| (p.x.fraction(q.0), p.y.fraction(q.1));
    // label boxes (about 9 pixels a character, 16 pixels high, in a plot area of
    // about 1200 x 950 pixels) do not overlap one another or a marker's dot
    let half = |t: &str| (4.5 * t.chars().count() as f64 / 1200.0, 8.0 / 950.0);
    for (i, (q, t, _)) in texts.iter().enumerate() {
        let (c, h) = (frac(*q), half(t));
        for (r, u, _) in &texts[i + 1..] {
            let (e, k) = (frac(*r), half(u));
            assert!(
                (c.0 - e.0).abs() > h.0 + k.0 || (c.1 - e.1).abs() > h.1 + k.1,
                "{t} and {u} overlap"
            );
        }
        for (m, _, _) in &p.markers {
            let e = frac(*m);
            assert!(
                (c.0 - e.0).abs() > h.0 + 0.005 || (c.1 - e.1).abs() > h.1 + 0.005,
                "{t} on a dot"
            );
        }
        // on its contour level: the label names a level the field crosses
        assert!(t.ends_with(" ft/s") && !t.starts_with('0'), "{t}");
    }
}

#[test]
fn a_volume_too_large_for_memory_is_refused_before_any_work() {
    let dir = std::env::temp_dir().join(format!("huntmap-design-mem-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("big.png");
    let start = std::time::Instant::now();
    let out = common::command()
        .args([
            "design",
            "--stiffness",
            "eps2:0.01:100:100000:log",
            "--damping",
            "g:0:2:100000",
            "--speed",
            "speed:1:250:2",
            "--backend",
            "cpu",
            "--png",
        ])
        .arg(&png)
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("memory") && err.contains("100000 x 100000"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(start.elapsed().as_secs_f64() < 10.0);
    assert!(!png.exists());
    // the brief's volume: 16384 x 16384 cells, some 40 GB
    let mut req = request(250.0);
    req.stiffness.count = 16384;
    req.damping.count = 16384;
    assert!(huntmap::design::memory_estimate(&req, false) > 30 << 30);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn min_damping_zero_writes_the_same_bytes_as_no_margin() {
    let dir = std::env::temp_dir().join(format!("huntmap-design-z0-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let run = |tag: &str, extra: &[&str]| {
        let (png, npy, csv) = (
            dir.join(format!("{tag}.png")),
            dir.join(format!("{tag}.npy")),
            dir.join(format!("{tag}.csv")),
        );
        let out = common::command()
            .args([
                "design",
                "--stiffness",
                "eps2:0.05:5:24:log",
                "--damping",
                "g:0:1:6",
                "--speed",
                "speed:1:200:48",
                "--backend",
                "cpu",
                "--quiet",
            ])
            .args(extra)
            .arg("--png")
            .arg(&png)
            .arg("--field")
            .arg(&npy)
            .arg("--csv")
            .arg(&csv)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        [png, npy, dir.join(format!("{tag}.json")), csv].map(|p| std::fs::read(p).unwrap())
    };
    let a = run("plain", &[]);
    let b = run("zero", &["--min-damping", "0"]);
    for (x, y) in a.iter().zip(&b) {
        assert!(x == y);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_margins_and_tolerances_are_refused_in_one_line() {
    for (args, want) in [
        (
            &["--min-damping", "120"][..],
            "--min-damping: must be a damping ratio in per cent, 0 <= PCT < 100, got 120",
        ),
        (
            &["--min-damping", "NaN"][..],
            "--min-damping: must be a damping ratio in per cent",
        ),
        (
            &["--tolerance", "5,x"][..],
            "--tolerance 5,x: `x` is not a number (expected PCT or STIFFNESS_PCT,DAMPING_PCT, e.g. 5 or 5,10)",
        ),
        (&["--tolerance", "60"][..], "--tolerance 60: 60 must be 0 <= PCT < 50"),
        (&["--tolerance", "1,2,3"][..], "--tolerance 1,2,3: has more than two values"),
    ] {
        let out = common::command()
            .args(["design", "--backend", "cpu", "--quiet", "--damping", "g:0:1:4"])
            .args(["--speed", "speed:1:100:16"])
            .args(args)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert!(err.contains(want) && err.lines().count() == 1, "{args:?}: {err}");
    }
}

/// `scan_group` samples the criterion only up to its first failing speed: the
/// scan must be the one of the fully sampled criterion, and samples after the
/// first failing one must not matter (they are poisoned here with values of
/// both signs).
#[test]
fn the_speed_scan_reads_no_sample_after_the_first_failure() {
    use huntmap::design::scan::{indicator, scan_group, scan_sampled, Criterion};
    let v = builtin();
    let xs: Vec<f64> = (0..120)
        .map(|i| v.v_from_ft_s(1.0 + 249.0 * i as f64 / 119.0))
        .collect();
    let mut failing = 0;
    for min_damping in [0.0, 0.02] {
        let c = Criterion { min_damping };
        for group in [Group::Lateral, Group::Yaw] {
            for (eps2, g) in [(0.01, 0.0), (0.3, 0.5), (1.0, 2.0), (30.0, 0.1)] {
                let mut p = v.params(group, 1.0).with(Param::G, g);
                (p.eps2, p.kappa) = (eps2, 1.0);
                let full: Vec<f64> = xs
                    .iter()
                    .map(|&x| indicator(&p.with(Param::Speed, x), c).map_or(f64::NAN, |t| t.0))
                    .collect();
                let lazy = scan_group(&p, group, c, &xs).unwrap();
                assert_eq!(lazy, scan_sampled(&p, group, c, &xs, &full).unwrap());
                if let Some(i) = full.iter().position(|&u| u >= 0.0) {
                    failing += 1;
                    // negative local maxima after the first failure: a scan
                    // reading them would find windows (and a near miss) there
                    let mut poisoned = full.clone();
                    for (k, u) in poisoned.iter_mut().enumerate().skip(i + 1) {
                        *u = if k % 2 == 0 { -2.0 } else { -1.0 };
                    }
                    assert_eq!(lazy, scan_sampled(&p, group, c, &xs, &poisoned).unwrap());
                }
            }
        }
    }
    assert!(failing >= 8, "{failing}");
}

/// The CPU's reduction along speed (the sign-only path for each cell's first
/// unstable speed, then the field kernel marched along speed up to it) against
/// the mapper's tiles of the whole volume: the same first unstable speed in
/// every cell, and in f64 the same windows, for hysteretic and viscous
/// damping, kappa 1 and 0, one group, a volume failing at its lowest speed, and
/// the first unstable speeds in f32 (whose windows, at the growth rate's
/// rounding level, may differ with the march's order). With the sign's plan no
/// cell is marched on over the whole axis, and the march covers less than the
/// volume.
#[test]
fn the_sign_first_reduction_equals_the_mapped_volume() {
    use huntmap::design::reduce::{mapped, sign_first};
    use huntmap::map::Precision;
    let mut cases = Vec::new();
    let base = request(250.0);
    cases.push(base.clone());
    let mut viscous = base.clone();
    viscous.damping = Axis {
        quantity: Quantity::Eta,
        start: 0.0,
        end: 2.0,
        count: 9,
        log: false,
    };
    cases.push(viscous);
    let mut k0 = base.clone();
    k0.kappa = 0.0;
    cases.push(k0);
    let mut f32s = base.clone();
    f32s.options.cpu_precision = Precision::F32;
    cases.push(f32s);
    let mut fast = base.clone();
    fast.speed.start = 60.0;
    cases.push(fast);
    let mut one = base.clone();
    one.groups = vec![Group::Yaw];
    cases.push(one);
    for (i, req) in cases.iter().enumerate() {
        let grid = volume(req);
        let a = mapped(req, &grid).unwrap();
        let b = sign_first(req, &grid).unwrap();
        assert_eq!(a.columns.len(), b.columns.len());
        let volume = (grid.nx() * grid.ny() * grid.nz()) as u64;
        assert_eq!(a.points, volume, "case {i}");
        assert!(b.points < volume, "case {i}: {} of {volume}", b.points);
        let f64s = req.options.cpu_precision == Precision::F64;
        if f64s {
            assert_eq!(b.remarched, 0, "case {i}");
        }
        let mut unstable = 0;
        for (k, (x, y)) in a.columns.iter().zip(&b.columns).enumerate() {
            assert_eq!(x.first, y.first, "case {i}, cell {k}");
            if f64s {
                assert_eq!(x.windows, y.windows, "case {i}, cell {k}");
            }
            unstable += x.first.is_some() as usize;
        }
        assert!(unstable > a.columns.len() / 2, "case {i}: {unstable}");
        if i == 4 {
            assert!(a.columns.iter().any(|c| c.first == Some(0)));
        }
    }
}

/// Any plan of how far to march gives the mapped reduction: plans that say
/// every cell fails at the lowest speed (the field then marches on over the
/// whole axis wherever it is not yet positive there), that no cell fails, and
/// one off by a few speeds either way.
#[test]
fn a_wrong_plan_still_gives_the_mapped_reduction() {
    use huntmap::design::reduce::{mapped, march_to_plan, plan};
    let req = request(250.0);
    let grid = volume(&req);
    let want = mapped(&req, &grid).unwrap();
    let good = plan(&req, &grid).unwrap();
    let n = good.len();
    let nz = grid.nz();
    let shifted: Vec<Option<usize>> = good
        .iter()
        .enumerate()
        .map(|(k, f)| {
            f.map(|i| {
                if k % 2 == 0 {
                    i.saturating_sub(5)
                } else {
                    (i + 5).min(nz - 1)
                }
            })
        })
        .collect();
    for (name, p) in [
        ("sign", good.clone()),
        ("all at the lowest speed", vec![Some(0); n]),
        ("none", vec![None; n]),
        ("shifted", shifted),
    ] {
        let got = march_to_plan::<f64>(&req, &grid, &p).unwrap();
        assert_eq!(got.columns, want.columns, "plan {name}");
        match name {
            "none" => assert_eq!((got.points, got.remarched), (want.points, 0)),
            "sign" => assert_eq!(got.remarched, 0),
            // every cell not failing at the lowest speed is marched on
            "all at the lowest speed" => assert_eq!(
                got.remarched,
                want.columns.iter().filter(|c| c.first != Some(0)).count()
            ),
            _ => assert!(got.remarched > 0),
        }
    }
    // the sign's plan is each cell's first unstable speed where the field has one
    let agree = good
        .iter()
        .zip(&want.columns)
        .filter(|(p, c)| **p == c.first)
        .count();
    assert_eq!(agree, n);
    assert!(march_to_plan::<f64>(&req, &grid, &good[1..]).is_err());
}

/// On a GPU the whole volume is mapped, in the compact output: with the f64
/// shader (bit for bit the CPU twin's) the reduction is the CPU's, cell for cell.
#[test]
fn the_gpu_reduction_of_the_whole_volume_equals_the_cpu_one() {
    use huntmap::design::reduce::{mapped, sign_first};
    let mut req = request(250.0);
    req.options.backend = Backend::Gpu;
    let grid = volume(&req);
    let gpu = mapped(&req, &grid).unwrap();
    if !common::got_gpu(&gpu.backend, "design: the GPU reduction") {
        return;
    }
    if !gpu.backend.starts_with("gpu-f64") {
        eprintln!("skipped: the adapter has no SHADER_F64 ({}); the f32 shader's field differs in rounding", gpu.backend);
        return;
    }
    req.options.backend = Backend::Cpu;
    let cpu = sign_first(&req, &grid).unwrap();
    assert_eq!(cpu.backend, "cpu-f64 along speed");
    assert_eq!(gpu.columns, cpu.columns);
    let unstable = gpu.columns.iter().filter(|c| c.first.is_some()).count();
    assert!(unstable > gpu.columns.len() / 2, "{unstable}");
}

/// Requests the CLI cannot make, through the library: no group, three groups,
/// an empty or one-point speed axis, a negative speed. Each is refused with a
/// message naming what is wrong, before any work, and never panics.
#[test]
fn bad_library_requests_are_refused_by_name() {
    let mut cases: Vec<(DesignRequest, &str)> = Vec::new();
    let mut r = request(250.0);
    r.groups = vec![];
    cases.push((r, "one or two mode groups"));
    let mut r = request(250.0);
    r.groups = vec![Group::Lateral, Group::Yaw, Group::Lateral];
    cases.push((r, "one or two mode groups"));
    let mut r = request(250.0);
    r.speed.count = 0;
    cases.push((r, "--speed: COUNT must be >= 2, got 0"));
    let mut r = request(250.0);
    r.speed.count = 1;
    cases.push((r, "--speed: COUNT must be >= 2, got 1"));
    let mut r = request(250.0);
    r.speed.start = -5.0;
    cases.push((r, "--speed"));
    let mut r = request(250.0);
    r.damping.start = -1.0;
    cases.push((r, "--damping"));
    for (req, want) in cases {
        for backend in [Backend::Cpu, Backend::Auto] {
            let mut req = req.clone();
            req.options.backend = backend;
            let got = std::panic::catch_unwind(|| design(&req).err().map(|e| e.to_string()));
            let msg = got
                .unwrap_or_else(|_| panic!("panicked ({want})"))
                .unwrap_or_else(|| panic!("accepted ({want})"));
            assert!(msg.contains(want), "{msg:?} lacks {want:?}");
            assert_eq!(msg.lines().count(), 1, "{msg:?}");
        }
    }
}

/// The two reductions on random physically valid vehicles (each
/// non-dimensional group spread over two decades around the built-in
/// vehicle's, eps2g included), random speed ranges, hysteretic or viscous damping and kappa 0,
/// 0.5 or 1, in f64: the same first unstable speed and the same windows in
/// every cell.
#[test]
fn the_sign_first_reduction_equals_the_mapped_volume_on_random_vehicles() {
    use huntmap::design::reduce::{mapped, sign_first};
    use huntmap::fuzz::Rng;
    let mut rng = Rng::new(20261218);
    let (mut cells, mut unstable, mut windows, mut remarched) = (0, 0, 0, 0);
    for case in 0..40 {
        let mut req = request(250.0);
        // eps2 is the chart's axis, so its spread value is not used
        req.vehicle = common::spread_vehicle(&mut rng);
        req.stiffness.count = 16;
        req.damping = Axis {
            quantity: if rng.below(2) == 0 {
                Quantity::G
            } else {
                Quantity::Eta
            },
            start: 0.0,
            end: rng.uniform(0.5, 3.0),
            count: 6,
            log: false,
        };
        req.speed.start = rng.uniform(1.0, 20.0);
        req.speed.end = rng.uniform(150.0, 400.0);
        req.speed.count = 48;
        req.kappa = [0.0, 0.5, 1.0][rng.below(3)];
        let grid = volume(&req);
        let a = mapped(&req, &grid).unwrap();
        let b = sign_first(&req, &grid).unwrap();
        for (k, (x, y)) in a.columns.iter().zip(&b.columns).enumerate() {
            assert_eq!(x, y, "case {case}, cell {k}, {:?}", req.vehicle.nd);
            unstable += x.first.is_some() as usize;
            windows += x.windows.len();
        }
        cells += a.columns.len();
        remarched += b.remarched;
    }
    eprintln!("random vehicles: {unstable} of {cells} cells unstable in range, {windows} windows, {remarched} marched on");
    assert!(
        unstable > cells / 4 && unstable < cells,
        "{unstable} of {cells}"
    );
}

#[test]
fn design_kappa_is_refused_by_its_own_flag_and_may_be_negative_on_the_command_line() {
    // `--kappa -1` was "unexpected argument '-1'"; `--kappa nan` was named as the
    // --fixed it becomes, and a negative one as a field of the parameters
    for (k, want) in [
        ("-1", "--kappa: must be >= 0, got -1"),
        ("nan", "--kappa: must be a finite number, got NaN"),
        (
            "1e-12",
            "--kappa: kappa = 1e-12 must be 0 or lie within 1e-9..1e9",
        ),
    ] {
        let mut args = common::SMALL_DESIGN.to_vec();
        args.extend(["--kappa", k]);
        let o = common::huntmap(&args);
        let e = common::stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert!(e.contains(want), "{k}: {e}");
        assert_eq!(e.lines().count(), 1, "{e}");
    }
}

/// `--speed START:END:COUNT[:log]` (locus's form) is the axis `speed:START:...`:
/// the same chart, byte for byte, for the 3 x 3 model and a vehicle of members;
/// another quantity in --speed is still refused.
#[test]
fn the_speed_range_reads_with_or_without_its_axis_name() {
    let dir = common::tmpdir("design-speed-spec");
    let run = |vehicle: &str, axes: &[&str], speed: &str, tag: &str| {
        let csv = dir.join(format!("{tag}.csv"));
        let o = common::huntmap(
            &[
                &["design", "--vehicle", vehicle][..],
                axes,
                &["--speed", speed, "--quiet", "--csv", csv.to_str().unwrap()],
            ]
            .concat(),
        );
        assert!(o.status.success(), "{tag}: {}", common::stderr(&o));
        std::fs::read(&csv).unwrap()
    };
    let three = ["--stiffness", "eps2:0.1:10:6:log", "--damping", "g:0:1:5"];
    assert_eq!(
        run("wickens1965", &three, "1:250:40", "a"),
        run("wickens1965", &three, "speed:1:250:40", "b")
    );
    let members = [
        "--x",
        "*primary-longitudinal.stiffness:3e6:3e7:3:log",
        "--y",
        "*primary-lateral.stiffness:2e5:2e6:3:log",
    ];
    assert_eq!(
        run("bogie-vehicle", &members, "20:300:12:log", "c"),
        run("bogie-vehicle", &members, "speed:20:300:12:log", "d")
    );
    let o = common::huntmap(&[
        "design",
        "--vehicle",
        "bogie-vehicle",
        "--x",
        "*primary-longitudinal.stiffness:3e6:3e7:3:log",
        "--y",
        "*primary-lateral.stiffness:2e5:2e6:3:log",
        "--speed",
        "front-leading.mass:1000:2000:4",
    ]);
    assert!(!o.status.success());
    assert!(
        common::stderr(&o).contains("the reduced axis is speed"),
        "{}",
        common::stderr(&o)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The rows of a design CSV of the 3 x 3 model: (stiffness, damping, speed or
/// None where stable over the range, frequency, governing, refined).
fn design_csv(path: &std::path::Path) -> Vec<(f64, f64, Option<f64>, f64, String, bool)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            let speed: f64 = f[2].parse().unwrap();
            (
                f[0].parse().unwrap(),
                f[1].parse().unwrap(),
                (f[5] == "false").then_some(speed),
                f[3].parse().unwrap(),
                f[4].to_string(),
                f[6] == "true",
            )
        })
        .collect()
}

/// The largest growth rate of a group's state-space eigenvalues (docs/MODEL.md
/// §3, no polynomial) at eps2, g, kappa = 1 and `ft_s`: the physical roots
/// (Im s > 0 for a hysteretic suspension, g > 0).
fn state_space_growth(group: Group, eps2: f64, g: f64, ft_s: f64) -> f64 {
    let v = builtin();
    let mut p = v.params(group, v.v_from_ft_s(ft_s));
    (p.g, p.kappa, p.eps2) = (g, 1.0, eps2);
    state_space_roots(&p)
        .into_iter()
        .filter(|s| g == 0.0 || s.im > 0.0)
        // at eps2 = 0 the body, free of the wheelsets, has neutral roots at
        // s = 0 (their computed growth is rounding): left out
        .filter(|s| eps2 > 0.0 || s.norm() > 1e-9)
        .map(|s| s.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The lowest speed in [lo, hi] ft/s at which a group's state-space growth rate
/// is positive, by a dense scan (step 0.02 ft/s) and bisection to 1e-10 ft/s:
/// (speed, group).
fn state_space_onset(eps2: f64, g: f64, lo: f64, hi: f64) -> Option<(f64, Group)> {
    let mut best: Option<(f64, Group)> = None;
    for group in [Group::Lateral, Group::Yaw] {
        let n = ((hi - lo) / 0.02).ceil() as usize;
        let xs: Vec<f64> = (0..=n)
            .map(|i| lo + (hi - lo) * i as f64 / n as f64)
            .collect();
        let Some(k) = xs
            .iter()
            .position(|&x| state_space_growth(group, eps2, g, x) > 0.0)
        else {
            continue;
        };
        assert!(k > 0, "{group:?} unstable at {lo} ft/s already");
        let (mut a, mut b) = (xs[k - 1], xs[k]);
        while b - a > 1e-10 {
            let m = 0.5 * (a + b);
            if state_space_growth(group, eps2, g, m) > 0.0 {
                b = m;
            } else {
                a = m;
            }
        }
        if best.is_none_or(|q| b < q.0) {
            best = Some((b, group));
        }
    }
    best
}

/// A window of instability of one group below the onset of the other, inside a
/// grid interval or ending at the first unstable grid speed, is the cell's
/// lowest critical speed. The reviewer's cells: with 32 speeds over 1-250 ft/s
/// (eps2 = 0.242978, g = 0.2) the march stopped at the first grid speed where
/// the lateral group is unstable (its window 38.5-44.7 ft/s) and the yaw
/// group's window at 35.46-40.48 ft/s, its growth still rising there, was never
/// looked at: 38.52 ft/s body lateral against the true 35.455 ft/s body yaw;
/// with 8 speeds (eps2 = 0.4, g = 0.5) the growth rate sampled at 36.6 and 72.1
/// ft/s showed no maximum at all, and the yaw window at 44.57-52.9 ft/s was
/// stepped over (110.73 ft/s). Expected: the state-space eigenvalues scanned
/// every 0.02 ft/s (no polynomial, no refinement of huntmap's), the figures
/// `huntmap map --x speed:1:250:2000 --fixed eps2=... --fixed g=... --boundary`
/// gives (35.4554, 44.5687 ft/s, body yaw), and for every cell the independent
/// 3000-sample sweep of each group.
#[test]
fn a_window_of_one_group_below_the_others_onset_is_found() {
    let dir = common::tmpdir("design-windows");
    let run = |axes: [&str; 6], tag: &str| {
        let csv = dir.join(format!("{tag}.csv"));
        let o = common::huntmap(
            &[
                &["design", "--backend", "cpu", "--quiet"][..],
                &axes,
                &["--csv", csv.to_str().unwrap()],
            ]
            .concat(),
        );
        assert!(o.status.success(), "{tag}: {}", common::stderr(&o));
        (design_csv(&csv), common::stdout(&o))
    };
    let (c32, _) = run(
        [
            "--stiffness",
            "eps2:0.05:2:8:log",
            "--damping",
            "g:0:1:6",
            "--speed",
            "speed:1:250:32",
        ],
        "c32",
    );
    let (c8, out8) = run(
        [
            "--stiffness",
            "eps2:0.1:1:4",
            "--damping",
            "g:0:1:3",
            "--speed",
            "speed:1:250:8",
        ],
        "c8",
    );
    // the coarse axis is sampled more finely, and says so
    assert!(out8.contains("speed sampled at 260 points"), "{out8}");
    for (chart, cells, (eps2, g, want, frequency)) in [
        (&c32, 48, (0.24297810658061283, 0.2, 35.4553, 1.6859)),
        (&c8, 12, (0.4, 0.5, 44.5687, 2.1164)),
    ] {
        assert_eq!(chart.len(), cells);
        let row = chart
            .iter()
            .find(|r| r.0 == eps2 && r.1 == g)
            .unwrap_or_else(|| panic!("no cell {eps2}, {g}"));
        let got = row.2.unwrap();
        let (truth, group) = state_space_onset(eps2, g, 1.0, 250.0).unwrap();
        assert_eq!(group, Group::Yaw);
        assert!(rel(got, truth) < 1e-8, "{eps2}, {g}: {got} against {truth}");
        assert!((got - want).abs() < 1e-4, "{eps2}, {g}: {got}, map {want}");
        assert!((row.3 - frequency).abs() < 1e-4, "{row:?}");
        assert_eq!(row.4, "body yaw", "{row:?}");
        for r in chart.iter() {
            assert!(r.5, "{r:?}");
            match (r.2, independent(r.0, r.1, 250.0)) {
                (Some(a), Some(b)) => assert!(rel(a, b) < 1e-8, "{r:?}: {a} against {b}"),
                (None, None) => {}
                other => panic!("{r:?}: {other:?}"),
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// A tolerance box that fits inside the chart's bounds though no grid cell's
/// does (--stiffness eps2:0.1:1:2 --damping g:0.1:1:2: a +/-5 % box about either
/// end leaves the bounds) is searched for from the middle of the centres whose
/// box fits; the command exited 1 with "a box of +/-5 % x +/-5 % fits nowhere
/// inside the chart's bounds". Where truly none fits (a stiffness axis spanning
/// 1.05x, or 1.5x with +/-45 %), the chart and its files are written with the
/// robust optimum "none", as the members' design does. Expected values: the
/// bounds themselves, and an independent 11 x 11 sweep of the box (each point by
/// the 3000-sample sweep of each group).
#[test]
fn a_robust_optimum_is_found_where_a_box_fits_and_none_where_none_does() {
    let mut req = request(250.0);
    req.stiffness = common::axis(Quantity::Eps2, 0.1, 1.0, 2, false);
    req.damping = common::axis(Quantity::G, 0.1, 1.0, 2, false);
    req.speed.count = 32;
    let d = design(&req).unwrap();
    let (o, w) = robust_optimum(&req, &d)
        .unwrap()
        .expect("a +/-5 % box fits");
    // its box inside the bounds
    for (c, lo, hi) in [(o.eps2, 0.1, 1.0), (o.g, 0.1, 1.0)] {
        assert!(
            c * 0.95 >= lo * (1.0 - 1e-12) && c * 1.05 <= hi * (1.0 + 1e-12),
            "{o:?}"
        );
    }
    let worst = w.speed_ft_s.unwrap();
    assert!(rel(independent(w.eps2, w.g, 250.0).unwrap(), worst) < 1e-8);
    let dense = box_sweep(o.eps2, o.g, 11);
    assert!(
        worst <= dense * (1.0 + 1e-9),
        "worst {worst} vs sweep {dense}"
    );
    assert!(rel(worst, dense) < 1e-3, "worst {worst} vs sweep {dense}");
    // no box fits: the chart, its files and "none"
    let dir = common::tmpdir("design-no-box");
    for (tag, args) in [
        ("narrow", &["--stiffness", "eps2:0.1:0.105:2"][..]),
        (
            "wide",
            &["--tolerance", "45", "--stiffness", "eps2:0.2:0.3:8"][..],
        ),
    ] {
        let (csv, field, png) = (
            dir.join(format!("{tag}.csv")),
            dir.join(format!("{tag}.npy")),
            dir.join(format!("{tag}.png")),
        );
        let out = common::command()
            .args([
                "design",
                "--backend",
                "cpu",
                "--quiet",
                "--damping",
                "g:0.1:1:2",
            ])
            .args(["--speed", "speed:1:250:16"])
            .args(args)
            .arg("--csv")
            .arg(&csv)
            .arg("--field")
            .arg(&field)
            .arg("--png")
            .arg(&png)
            .output()
            .unwrap();
        let text = common::stdout(&out);
        assert!(out.status.success(), "{tag}: {}", common::stderr(&out));
        assert!(
            text.contains("robust optimum: none (no tolerance box eps2 +/-"),
            "{tag}: {text}"
        );
        assert!(text.contains("nominal optimum"), "{tag}: {text}");
        assert!(csv.exists() && field.exists() && png.exists());
        let side: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(field.with_extension("json")).unwrap())
                .unwrap();
        assert!(side["robust_optimum"].is_null(), "{side}");
        assert!(side["nominal_optimum"]["eps2"]["value"].is_f64());
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// A stiffness axis from eps2 = 0: the body, free of the wheelsets, has a neutral
/// root at s = 0 at every speed, so the least stable mode's growth rate holds no
/// crossing at the wheelsets' onset, and every cell of that column was kept at
/// the grid speed as "other (divergence)" at 0 Hz (89.35 ft/s with --speed
/// speed:1:250:32). Expected: the wheelsets' hunting, 83.856 ft/s at 4.035 Hz
/// (`huntmap map --x speed:80:90:11 --fixed eps2=0 --fixed g=0.5 --boundary`),
/// and the state-space eigenvalues away from s = 0 scanned every 0.02 ft/s. A
/// cell left unrefined is named so, not as a divergence.
#[test]
fn a_stiffness_axis_from_zero_gives_the_wheelsets_hunting() {
    let dir = common::tmpdir("design-eps2-zero");
    let csv = dir.join("z.csv");
    let o = common::huntmap(&[
        "design",
        "--backend",
        "cpu",
        "--quiet",
        "--stiffness",
        "eps2:0:1:4",
        "--damping",
        "g:0:1:3",
        "--speed",
        "speed:1:250:32",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let rows = design_csv(&csv);
    assert_eq!(rows.len(), 12);
    let (truth, _) = state_space_onset(0.0, 0.5, 1.0, 250.0).unwrap();
    assert!((truth - 83.856).abs() < 1e-3, "{truth}");
    for r in rows.iter().filter(|r| r.0 == 0.0) {
        let got = r.2.unwrap();
        assert!(r.5, "{r:?}");
        assert!(rel(got, truth) < 1e-8, "{r:?}: against {truth}");
        assert!((r.3 - 4.035).abs() < 1e-3, "{r:?}");
        assert!(r.4.starts_with("wheelsets in"), "{r:?}");
    }
    assert!(rows.iter().all(|r| r.5 && !r.4.contains("divergence")));
    assert_eq!(Governing::NotRefined.name(), "not refined");
    assert!(!Governing::NotRefined.described().contains("divergence"));
    std::fs::remove_dir_all(&dir).ok();
}

/// A speed axis that starts above the lowest critical speeds (200-250 ft/s): the
/// cells' onsets were searched below the range and reported unflagged (17.5-99
/// ft/s under a title "over 200-250 ft/s"), and the optima's scan below the range
/// looked for no windows (the nominal optimum claimed 100.44 ft/s at eps2 =
/// 0.239054, g = 0.23887, where `huntmap map --x speed:1:250:3000 --boundary`
/// gives the yaw window opening at 37.2087 ft/s). Expected: each cell against
/// the independent 3000-sample sweep of each group from 1 ft/s, flagged in the
/// CSV and counted in the printout; a chart starting at 1 ft/s flags none.
#[test]
fn values_below_the_speed_range_are_flagged_and_found_with_their_windows() {
    let dir = common::tmpdir("design-below-range");
    let run = |speed: &str, tag: &str| {
        let csv = dir.join(format!("{tag}.csv"));
        let o = common::huntmap(&[
            "design",
            "--backend",
            "cpu",
            "--quiet",
            "--stiffness",
            "eps2:0.05:1:3:log",
            "--damping",
            "g:0:1:3",
            "--speed",
            speed,
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", common::stderr(&o));
        let text = std::fs::read_to_string(&csv).unwrap();
        let flags: Vec<bool> = text.lines().skip(1).map(|l| l.ends_with(",true")).collect();
        (design_csv(&csv), flags, common::stdout(&o))
    };
    let (rows, flags, out) = run("speed:200:250:8", "high");
    assert_eq!(rows.len(), 9);
    assert!(flags.iter().all(|&f| f), "{flags:?}");
    assert!(
        out.contains("9 where it fails at the lowest speed, 200 ft/s, already"),
        "{out}"
    );
    assert!(out.contains("(below the speed range: unstable at its lowest speed, 200 ft/s)"));
    for r in &rows {
        let want = independent(r.0, r.1, 250.0).unwrap();
        assert!(want < 200.0);
        assert!(rel(r.2.unwrap(), want) < 1e-8, "{r:?} against {want}");
    }
    let (_, flags, out) = run("speed:1:250:32", "low");
    assert!(flags.iter().all(|&f| !f) && !out.contains("fails at the lowest speed"));
    // the optima's scan below the range finds a window there
    let mut req = request(250.0);
    (req.speed.start, req.speed.count, req.tolerance) = (200.0, 8, [0.0, 0.0]);
    let w = huntmap::design::worst_case(&req, 0.239054, 0.23887).unwrap();
    let want = independent(0.239054, 0.23887, 250.0).unwrap();
    assert!((want - 37.2087).abs() < 1e-3, "{want}");
    assert!(
        rel(w.speed_ft_s.unwrap(), want) < 1e-8,
        "{w:?} against {want}"
    );
    assert_eq!(w.governing, Governing::BodyYaw);
    std::fs::remove_dir_all(&dir).ok();
}

/// Refusals name what was typed and the flag at fault, and a design stable over
/// the range is not "limited by stable over the range": `--speed 1:250` said "has
/// 3 fields" (the count of the axis form with `speed:` added), `--speed
/// eps2:1:250:64` blamed --damping, and `--kappa 0` (whose optima are stable
/// over 1-250 ft/s) printed "limited by stable over the range".
#[test]
fn design_messages_name_what_was_typed() {
    let run = |extra: &[&str]| {
        common::command()
            .args(["design", "--backend", "cpu", "--quiet"])
            .args(["--stiffness", "eps2:0.1:1:3", "--damping", "g:0:1:3"])
            .args(extra)
            .output()
            .unwrap()
    };
    for (speed, want) in [
        (
            "1:250",
            "--speed 1:250: has 2 fields (expected START:END:COUNT[:log]",
        ),
        ("1", "--speed 1: has 1 field (expected"),
        ("1:2:3:4:5", "--speed 1:2:3:4:5: has 5 fields (expected"),
        ("speed:1:250", "--speed speed:1:250: has 3 fields"),
        ("eps2:1:250:64", "--speed must be a speed axis"),
    ] {
        let o = run(&["--speed", speed]);
        let err = common::stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{speed}: {err}");
        assert!(
            err.contains(want) && !err.contains("--damping"),
            "{speed}: {err}"
        );
    }
    let o = common::command()
        .args([
            "design",
            "--backend",
            "cpu",
            "--quiet",
            "--stiffness",
            "eps2:0.1:1:3",
        ])
        .args(["--damping", "speed:1:2:3", "--speed", "1:250:8"])
        .output()
        .unwrap();
    assert!(common::stderr(&o)
        .contains("--damping must be a g (hysteretic), eta or c2 (viscous) axis, got speed"));
    let o = run(&["--speed", "1:250:16", "--kappa", "0"]);
    let out = common::stdout(&o);
    assert!(o.status.success(), "{}", common::stderr(&o));
    assert!(
        out.contains("none below 250 ft/s (holds over the whole range)"),
        "{out}"
    );
    assert!(!out.contains("limited by stable"), "{out}");
}

/// The chart's title is drawn on one line; with a damping margin, or a long
/// vehicle name and metric speeds (`--vehicle wickens1965-imperial --units si`),
/// it ran past both edges of the 1600-pixel PNG. Expected: the rendered title
/// band leaves the outermost pixel columns white, and the title still names the
/// criterion, the speed range and kappa; the default chart keeps its full title.
#[test]
fn the_chart_title_fits_the_picture() {
    let white_edges = |fig: &huntmap::render::Figure| {
        let png = huntmap::render::render(fig).unwrap();
        let img = image::load_from_memory(&png).unwrap().to_rgb8();
        let (w, _) = img.dimensions();
        (0..50u32).all(|y| {
            [0, 1, 2, 3, w - 4, w - 3, w - 2, w - 1]
                .iter()
                .all(|&x| img.get_pixel(x, y).0 == [255, 255, 255])
        })
    };
    let mut req = request(250.0);
    (req.stiffness.count, req.damping.count, req.speed.count) = (4, 3, 16);
    for (margin, units, name) in [
        (0.0, Units::Imperial, "wickens1965"),
        (0.02, Units::Imperial, "wickens1965"),
        (0.0, Units::Si, "wickens1965-imperial"),
    ] {
        req.min_damping = margin;
        req.units = units;
        req.speed.end = if units == Units::Si { 70.0 } else { 250.0 };
        req.vehicle.name = name.into();
        let d = design(&req).unwrap();
        let a = analyse(&req, &d).unwrap();
        let fig = chart(&req, &d, &a).unwrap();
        assert!(
            white_edges(&fig),
            "{margin} {units:?} {name}: {}",
            fig.title
        );
        assert!(
            fig.title.contains("κ = 1") && fig.title.contains(name),
            "{}",
            fig.title
        );
        let range = if units == Units::Si {
            "1-70 m/s"
        } else {
            "1-250 ft/s"
        };
        assert!(fig.title.contains(range), "{}", fig.title);
        if margin > 0.0 {
            assert!(
                fig.title.contains("damping ratio below 2 %"),
                "{}",
                fig.title
            );
        }
        if margin == 0.0 && units == Units::Imperial {
            assert!(fig
                .title
                .starts_with("Design chart (huntmap, not in the paper)"));
        }
    }
}

/// A 2 % damping margin at g = 0 fails from the first speed down to a
/// hundredth of it (no damping: the body mode's damping ratio tends to zero at
/// low speed), so those cells keep the first speed, unrefined. The printout
/// said "their values lie below the speed range" of them. Expected: the three
/// g = 0 cells at 1 ft/s, unrefined and flagged, the printout saying no onset
/// was found, and a state-space computation below 2 % at every speed from
/// 0.01 to 1 ft/s there.
#[test]
fn cells_failing_down_to_a_hundredth_of_the_first_speed_say_so() {
    let dir = common::tmpdir("design-no-onset-below");
    let csv = dir.join("d.csv");
    let o = common::huntmap(&[
        "design",
        "--backend",
        "cpu",
        "--quiet",
        "--min-damping",
        "2",
        "--stiffness",
        "eps2:0.05:1:3:log",
        "--damping",
        "g:0:1:3",
        "--speed",
        "speed:1:250:32",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let out = common::stdout(&o);
    assert!(
        out.contains("3 where it fails at the lowest speed, 1 ft/s, already (no onset down to a hundredth of that speed: their values are that speed, not refined)"),
        "{out}"
    );
    assert!(!out.contains("lie below the speed range"), "{out}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut at_first = 0;
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (eps2, g, speed) = (
            f[0].parse::<f64>().unwrap(),
            f[1].parse::<f64>().unwrap(),
            f[2].parse::<f64>().unwrap(),
        );
        let (refined, flagged) = (f[6] == "true", f[7] == "true");
        assert_eq!(flagged, g == 0.0, "{line}");
        if g == 0.0 {
            at_first += 1;
            assert!(speed == 1.0 && !refined, "{line}");
            for k in 0..=40 {
                let ft_s = 10f64.powf(-2.0 + 2.0 * k as f64 / 40.0);
                let z = min_zeta_state_space(eps2, 0.0, ft_s);
                assert!(z < 0.02, "eps2 {eps2} at {ft_s} ft/s: zeta {z}");
            }
        }
    }
    assert_eq!(at_first, 3);
    std::fs::remove_dir_all(&dir).ok();
}
