//! One-axis sweeps with `--boundary`: the critical values along the axis, checked
//! against the kappa = 0 closed forms (eqs. 16-18, exact there) and against an
//! independent dense sampling of the f64 reference roots.

mod common;
use common::{rel, speed_axis, tmpdir};
use huntmap::closed_form as cf;
use huntmap::grid::{Grid, Quantity};
use huntmap::model::{Group, Units};
use huntmap::modes::ModeSel;
use huntmap::sweep::axis_criticals;
use huntmap::vehicle::{builtin, parse};

/// The SI two-axle wagon of issue 10: wheelset 1400 kg, body 20 t, k2 0.5 MN/m per
/// side, 9 m wheelbase (2 h l, l = 0.75 m), conicity R delta0/(R - R') = 0.2,
/// creep coefficients 10 MN, V0 = 30 m/s.
const WAGON: &str = r#"
name = "wagon-si"
units = "si"
g = 0.0
kappa = 1.0

[dimensional]
m = 1400.0
m_body = 20000.0
C = 700.0
C_body = 150000.0
k2 = 500000.0
h = 6.0
l = 0.75
r0 = 0.46
f = 10.0e6
f_lat = 10.0e6
W = 100000.0
R = 0.30
R_rail = 0.25
delta0 = 0.0333333333333333
V0 = 30.0
"#;

#[test]
fn kappa0_critical_speeds_are_eqs_16_to_18() {
    let v = builtin();
    let mut checked = 0;
    // stiff suspensions (a band of instability between two critical speeds) and
    // the vehicle's own, at g = 0 and two loss factors
    for (eps2, g) in [
        (1.0, 0.5),
        (3.0, 0.2),
        (0.3, 0.5),
        (0.06912, 0.0),
        (1.0, 0.0),
    ] {
        let grid = Grid::new(
            vec![speed_axis(1.0, 400.0, 300)],
            vec![
                (Quantity::Eps2, eps2),
                (Quantity::G, g),
                (Quantity::Kappa, 0.0),
            ],
            Units::Imperial,
        )
        .unwrap();
        let groups = [Group::Lateral, Group::Yaw];
        let crits = axis_criticals(&v, &grid, &groups).unwrap();
        for group in groups {
            let p = grid.base_params(&v, group).unwrap();
            let v_max = v.v_from_ft_s(400.0);
            let expect: Vec<(f64, f64)> = cf::eq16_18_critical(&p)
                .into_iter()
                .filter(|&(s, _)| s > v.v_from_ft_s(1.0) && s < v_max)
                .collect();
            let got: Vec<_> = crits
                .iter()
                .filter(|c| c.group == group && c.field == ModeSel::LeastStable)
                .collect();
            assert_eq!(
                got.len(),
                expect.len(),
                "eps2 {eps2} g {g} {group:?}: {got:?} against eqs. 16-18 {expect:?}"
            );
            for (i, (c, &(s, nu))) in got.iter().zip(&expect).enumerate() {
                assert!(rel(c.value_nd, s) < 1e-9, "{c:?} against v = {s}");
                assert!(rel(c.nu, nu) < 1e-9, "{c:?} against nu = {nu}");
                // speed and frequency in the user's units: V = v V0, f = nu V0/(2 pi l)
                assert!(rel(c.value, s * v.v0 / 0.3048) < 1e-12);
                assert!(
                    rel(
                        c.frequency_hz,
                        nu * v.v0 / (2.0 * std::f64::consts::PI * v.l)
                    ) < 1e-12
                );
                // the band opens then closes as speed rises
                assert_eq!(c.onset, i % 2 == 0, "{c:?}");
                assert!(c.newton);
                checked += 1;
            }
        }
    }
    assert!(checked >= 10, "{checked} crossings checked");
}

/// The least stable mode's growth rate by the reference roots at `n` speeds, its
/// sign changes located by linear interpolation: (v, label just above, rising).
fn dense_crossings(
    p: huntmap::model::Params,
    v0: f64,
    v1: f64,
    n: usize,
) -> Vec<(f64, huntmap::modes::Label, bool)> {
    let vs: Vec<f64> = (0..n)
        .map(|i| v0 + (v1 - v0) * i as f64 / (n - 1) as f64)
        .collect();
    let ms: Vec<_> = vs
        .iter()
        .map(|&x| {
            *p.with(huntmap::model::Param::Speed, x)
                .modes()
                .unwrap()
                .least_stable()
                .unwrap()
        })
        .collect();
    let mut out = Vec::new();
    for i in 1..n {
        let (a, b) = (ms[i - 1].s.re, ms[i].s.re);
        if (a < 0.0) != (b < 0.0) {
            let t = a / (a - b);
            let label = if b >= 0.0 {
                ms[i].label
            } else {
                ms[i - 1].label
            };
            out.push((vs[i - 1] + t * (vs[i] - vs[i - 1]), label, b >= 0.0));
        }
    }
    out
}

#[test]
fn kappa1_critical_speeds_match_a_dense_sampling_of_the_reference_roots() {
    let v = parse(WAGON, "wagon.toml").unwrap();
    let grid = Grid::new(
        vec![speed_axis(1.0, 60.0, 400)],
        vec![(Quantity::K2, 5e5), (Quantity::G, 0.3)],
        Units::Si,
    )
    .unwrap();
    let groups = [Group::Lateral, Group::Yaw];
    let crits = axis_criticals(&v, &grid, &groups).unwrap();
    let n = 20_000;
    let step = (60.0 - 1.0) / 30.0 / (n - 1) as f64;
    let mut checked = 0;
    for group in groups {
        let p = grid.base_params(&v, group).unwrap();
        let dense = dense_crossings(p, 1.0 / 30.0, 60.0 / 30.0, n);
        let got: Vec<_> = crits
            .iter()
            .filter(|c| c.group == group && c.field == ModeSel::LeastStable)
            .collect();
        assert_eq!(
            got.len(),
            dense.len(),
            "{group:?}: {got:?} against {dense:?}"
        );
        assert!(!dense.is_empty());
        for (c, &(vd, label, onset)) in got.iter().zip(&dense) {
            // within a tenth of a dense step (the interpolation's error is far below)
            assert!(
                (c.value_nd - vd).abs() < 0.1 * step,
                "{c:?} against v = {vd}"
            );
            assert!(rel(c.value, vd * 30.0) < 1e-6, "m/s: {c:?}");
            assert_eq!(c.mode, label, "{c:?}");
            assert_eq!(c.onset, onset, "{c:?}");
            checked += 1;
        }
    }
    assert!(checked >= 4, "{checked}");
}

#[test]
fn the_command_writes_csv_and_json_with_units_and_prints_the_values() {
    let d = tmpdir("cli");
    let file = d.join("wagon.toml");
    std::fs::write(&file, WAGON).unwrap();
    let (csv, json) = (d.join("one.csv"), d.join("one.json"));
    let o = common::command()
        .args(["map", "--vehicle", file.to_str().unwrap(), "--units", "si"])
        .args([
            "--x",
            "speed:1:60:400",
            "--fixed",
            "k2=5e5",
            "--fixed",
            "g=0.1",
        ])
        .args([
            "--fixed",
            "kappa=0",
            "--group",
            "lateral",
            "--backend",
            "cpu",
        ])
        .args([
            "--boundary",
            csv.to_str().unwrap(),
            "--boundary",
            json.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // the closed form at kappa = 0, in SI by hand: V = v V0, f = nu V0/(2 pi l)
    let v = parse(WAGON, "wagon.toml").unwrap();
    let mut p = v.params(Group::Lateral, 1.0);
    (p.g, p.kappa) = (0.1, 0.0);
    let expect = cf::eq16_18_critical(&p);
    assert_eq!(expect.len(), 2);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "group,field,speed_m_s,speed_nd,frequency_hz,nu,mode,onset,refined_by,residual"
    );
    let rows: Vec<Vec<String>> = lines
        .map(|l| l.split(',').map(str::to_string).collect())
        .filter(|r: &Vec<String>| r[1] == "least_stable")
        .collect();
    assert_eq!(rows.len(), 2, "{text}");
    for (r, (s, nu)) in rows.iter().zip(&expect) {
        let speed: f64 = r[2].parse().unwrap();
        let hz: f64 = r[4].parse().unwrap();
        assert!(rel(speed, s * 30.0) < 1e-9, "{r:?} against {}", s * 30.0);
        assert!(rel(hz, nu * 30.0 / (2.0 * std::f64::consts::PI * 0.75)) < 1e-9);
        assert_eq!(r[0], "lateral");
        assert_eq!(r[6], "body");
        // the summary line prints each of them
        assert!(
            stdout.contains(&format!("speed {speed:.6} m/s")),
            "{stdout}"
        );
    }
    assert_eq!(rows[0][7], "unstable above");
    assert_eq!(rows[1][7], "stable above");
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["axes"][0]["unit"], "m/s");
    assert_eq!(j["columns"]["frequency_hz"], "critical frequency [Hz]");
    let list = j["criticals"].as_array().unwrap();
    let first = list.iter().find(|c| c["field"] == "least_stable").unwrap();
    assert!(rel(first["value"].as_f64().unwrap(), expect[0].0 * 30.0) < 1e-9);
    assert_eq!(first["onset"], "unstable above");
    assert!(stdout.contains("critical values along speed"), "{stdout}");
    let _ = std::fs::remove_dir_all(&d);
}
