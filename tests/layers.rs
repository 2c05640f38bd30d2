//! `huntmap map --layers`: frequency, damping ratio, label and group of the least
//! stable mode per point, checked at every point against the f64 reference roots
//! (`Params::modes`), computed here independently of the kernel.

mod common;
use common::{huntmap, read_npy, tmpdir};

use huntmap::grid::{Axis, Grid, Quantity};
use huntmap::model::{Group, Units};
use huntmap::modes::Label;
use huntmap::vehicle::builtin;
use std::path::Path;

const LAYERS: &str = "growth,growth_per_s,frequency,damping,label,group";

/// Maps `x` x `y` with every layer and compares each point with the reference.
/// Returns the number of points compared per label code.
fn check_plane(
    name: &str,
    x: (Quantity, f64, f64, usize, bool),
    y: (Quantity, f64, f64, usize, bool),
    g: f64,
) -> [usize; 3] {
    let d = tmpdir(name);
    let f = d.join("f.npy");
    let spec = |a: (Quantity, f64, f64, usize, bool)| {
        format!(
            "{}:{}:{}:{}{}",
            a.0.name(),
            a.1,
            a.2,
            a.3,
            if a.4 { ":log" } else { "" }
        )
    };
    let o = huntmap(&[
        "map",
        "--x",
        &spec(x),
        "--y",
        &spec(y),
        "--fixed",
        &format!("g={g}"),
        "--backend",
        "cpu",
        "--quiet",
        "--field",
        f.to_str().unwrap(),
        "--layers",
        LAYERS,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (shape, data) = read_npy(&f);
    assert_eq!(shape, vec![y.3, x.3, 6]);
    let side: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("f.json")).unwrap()).unwrap();
    assert_eq!(side["shape"], serde_json::json!([y.3, x.3, 6]));
    assert_eq!(side["layers_numpy_axis"], 2);
    let names: Vec<&str> = side["layers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["name"].as_str().unwrap())
        .collect();
    assert_eq!(names.join(","), LAYERS);
    let units: Vec<&str> = side["layers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["unit"].as_str().unwrap())
        .collect();
    assert_eq!(units, ["-", "1/s", "Hz", "%", "code", "code"]);

    let v = builtin();
    let axis = |a: (Quantity, f64, f64, usize, bool)| Axis {
        quantity: a.0,
        start: a.1,
        end: a.2,
        count: a.3,
        log: a.4,
    };
    let grid = Grid::new(
        vec![axis(x), axis(y)],
        vec![(Quantity::G, g)],
        Units::Imperial,
    )
    .unwrap();
    let (xs, ys) = (
        grid.model_values(0, &v).unwrap(),
        grid.model_values(1, &v).unwrap(),
    );
    let two_pi = 2.0 * std::f64::consts::PI;
    let mut counts = [0; 3];
    let mut ambiguous = 0;
    for (iy, &yv) in ys.iter().enumerate() {
        for (ix, &xv) in xs.iter().enumerate() {
            // the least stable mode of each group, then the larger of the two
            let tops: Vec<(Group, huntmap::modes::Mode)> = [Group::Lateral, Group::Yaw]
                .into_iter()
                .map(|gr| {
                    let p = grid
                        .base_params(&v, gr)
                        .unwrap()
                        .with(x.0.param(), xv)
                        .with(y.0.param(), yv);
                    (gr, *p.modes().unwrap().least_stable().unwrap())
                })
                .collect();
            let (group, m) = if tops[1].1.s.re > tops[0].1.s.re {
                tops[1]
            } else {
                tops[0]
            };
            let k = (iy * x.3 + ix) * 6;
            let l = &data[k..k + 6];
            let scale = m.s.norm().max(1e-6);
            let ctx = format!("point ({ix}, {iy}): {l:?} against {group:?} {m:?}");
            assert!((l[0] as f64 - m.s.re).abs() <= 1e-6 * scale, "{ctx}");
            assert!(
                (l[1] as f64 - m.s.re * v.v0 / v.l).abs() <= 1e-6 * scale * v.v0 / v.l,
                "{ctx}"
            );
            let hz = m.s.im * v.v0 / (two_pi * v.l);
            assert!(
                (l[2] as f64 - hz).abs() <= 1e-6 * scale * v.v0 / v.l,
                "{ctx}"
            );
            let zeta = -100.0 * m.s.re / m.s.norm();
            assert!((l[3] as f64 - zeta).abs() <= 1e-4, "{ctx}");
            let code = |l: Label| match l {
                Label::Other => 0,
                Label::Body => 1,
                Label::Wheelset => 2,
            };
            // the group where it is decided: the two groups' least stable modes
            // within the field's precision of each other (a wheelset mode barely
            // coupled to the body, say) may go either way, and so may the label if
            // theirs differ
            let code = if (tops[0].1.s.re - tops[1].1.s.re).abs() <= 1e-6 * scale {
                if tops[0].1.label != tops[1].1.label {
                    ambiguous += 1;
                    continue;
                }
                code(m.label)
            } else {
                assert_eq!(
                    l[5],
                    if group == Group::Lateral { 0.0 } else { 1.0 },
                    "{ctx}"
                );
                code(m.label)
            };
            assert_eq!(l[4], code as f32, "{ctx}");
            counts[code] += 1;
        }
    }
    assert!(ambiguous <= x.3 * y.3 / 50, "{ambiguous} ambiguous points");
    // without --layers the field is the growth layer, value for value
    let f1 = d.join("g.npy");
    let o = huntmap(&[
        "map",
        "--x",
        &spec(x),
        "--y",
        &spec(y),
        "--fixed",
        &format!("g={g}"),
        "--backend",
        "cpu",
        "--quiet",
        "--field",
        f1.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let (shape1, plain) = read_npy(&f1);
    assert_eq!(shape1, vec![y.3, x.3]);
    assert!(plain
        .iter()
        .zip(data.chunks(6))
        .all(|(a, l)| a.to_bits() == l[0].to_bits()));
    let _ = std::fs::remove_dir_all(&d);
    counts
}

#[test]
fn layers_equal_the_reference_modes_hysteretic() {
    // Fig. 6 plane at g = 0.5, kappa = 1: body and wheelset regions
    let c = check_plane(
        "hyst",
        (Quantity::Speed, 5.0, 250.0, 36, false),
        (Quantity::Eps2, 0.01, 100.0, 24, true),
        0.5,
    );
    assert!(c[1] > 20 && c[2] > 20, "{c:?}");
}

#[test]
fn layers_equal_the_reference_modes_with_divergence() {
    // g = 0 over conicity through zero: negative conicity diverges (a real root,
    // label 0), positive gives body and wheelset modes
    let c = check_plane(
        "alpha",
        (Quantity::Speed, 5.0, 200.0, 30, false),
        (Quantity::Alpha, -0.3, 0.6, 20, false),
        0.0,
    );
    assert!(c[0] > 20 && c[1] + c[2] > 20, "{c:?}");
}

#[test]
fn split_runs_keep_the_layers() {
    let d = tmpdir("slab");
    let (one, split) = (d.join("one.npy"), d.join("split.npy"));
    let args = |f: &Path| -> Vec<String> {
        [
            "map",
            "--x",
            "speed:5:250:30",
            "--y",
            "eps2:0.01:100:20:log",
            "--fixed",
            "g=0.5",
            "--backend",
            "cpu",
            "--quiet",
            "--layers",
            "frequency,label",
            "--field",
            f.to_str().unwrap(),
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let a = args(&one);
    assert!(huntmap(&a.iter().map(String::as_str).collect::<Vec<_>>())
        .status
        .success());
    for i in 1..=2 {
        let mut a = args(&split);
        a.extend(["--tile".to_string(), format!("{i}/2")]);
        let o = huntmap(&a.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    let parts: Vec<String> = (1..=2)
        .map(|i| format!("{}.part-{i}-of-2", split.display()))
        .collect();
    let o = huntmap(&["merge", &parts[0], &parts[1]]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read(&one).unwrap(), std::fs::read(&split).unwrap());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_layers_are_refused_before_any_work() {
    for (extra, msg) in [
        (vec!["--layers", "frequency"], "--layers needs --field"),
        (
            vec!["--layers", "freq", "--field", "/tmp/huntmap-layers-x.npy"],
            "unknown layer `freq`; did you mean `frequency`?",
        ),
        (
            vec![
                "--layers",
                "label,label",
                "--field",
                "/tmp/huntmap-layers-x.npy",
            ],
            "layer `label` given twice",
        ),
    ] {
        let mut a = vec!["map", "--x", "speed:5:250:8"];
        a.extend(extra);
        let o = huntmap(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success());
        assert!(err.contains(msg), "{err}");
        assert!(!Path::new("/tmp/huntmap-layers-x.npy").exists());
    }
}
