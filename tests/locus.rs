//! `huntmap locus`: the eigenvalues against speed, checked against the eigenvalues of
//! the 6x6 state-space matrix built from the equations of motion (no polynomial
//! involved), in physical units by hand; the outputs' columns and the picture.

use huntmap::characteristic::C64;
use huntmap::locus::locus;
use huntmap::model::{Group, Units};
use huntmap::modes::Label;
use huntmap::vehicle::{builtin, load};

mod common;
use common::{huntmap, speed_axis, state_space_roots, tmpdir};

/// Every mode of the locus is a state-space eigenvalue, and every state-space
/// eigenvalue in the upper half plane (real ones included for a real polynomial)
/// is a mode: the same set. Frequency, growth rate and damping ratio in physical
/// units from the root by hand.
fn check_against_state_space(v: &huntmap::model::Vehicle, v0_m_s: f64, l_m: f64) -> usize {
    let groups = [Group::Lateral, Group::Yaw];
    let l = locus(v, &groups, &speed_axis(2.0, 60.0, 59), Units::Si).unwrap();
    let mut n = 0;
    for r in &l.rows {
        assert!(
            (r.speed_nd - r.speed / v0_m_s).abs() < 1e-12,
            "{} m/s",
            r.speed
        );
        let mut p = v.params(r.group, r.speed / v0_m_s);
        p.g = v.g;
        let theirs: Vec<C64> = state_space_roots(&p)
            .into_iter()
            .filter(|s| {
                if v.g > 0.0 {
                    s.im > 0.0
                } else {
                    s.im >= -1e-9 * s.norm()
                }
            })
            .collect();
        assert_eq!(
            r.modes.len(),
            theirs.len(),
            "{:?} at {} m/s: {:?} against {theirs:?}",
            r.group,
            r.speed,
            r.modes
        );
        for m in &r.modes {
            let d = theirs
                .iter()
                .map(|t| (m.s - t).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(
                d <= 1e-7 * m.s.norm().max(1e-3),
                "{:?} at {} m/s: {} not among {theirs:?}",
                r.group,
                r.speed,
                m.s
            );
            let two_pi = 2.0 * std::f64::consts::PI;
            assert!(
                (m.frequency_hz - m.s.im * v0_m_s / (two_pi * l_m)).abs()
                    <= 1e-12 * m.frequency_hz.abs().max(1e-12)
            );
            assert!((m.growth_per_s - m.s.re * v0_m_s / l_m).abs() <= 1e-12 * m.growth_per_s.abs());
            let zeta = -m.s.re / m.s.norm() * 100.0;
            assert!((m.damping_ratio_pct - zeta).abs() <= 1e-12 * 100.0);
            n += 1;
        }
        // the two oscillatory constituents are labelled
        assert_eq!(
            r.modes.iter().filter(|m| m.label != Label::Other).count(),
            2
        );
    }
    n
}

#[test]
fn eigenvalues_equal_the_state_space_eigenvalues() {
    let v = load("vehicles/wickens1965-si.toml").unwrap();
    // V0 = 30.48 m/s, l = 0.762 m as the file gives them
    let n = check_against_state_space(&v, 30.48, 0.762);
    assert!(n >= 2 * 59 * 3, "{n}");
    // hysteretic damping (a complex matrix) and a viscous damper
    let mut vg = v.clone();
    vg.g = 0.3;
    check_against_state_space(&vg, 30.48, 0.762);
    let mut ve = v.clone();
    ve.nd.eta = 0.05;
    check_against_state_space(&ve, 30.48, 0.762);
    // half wheelset inertia
    let mut vk = v.clone();
    vk.kappa = 0.5;
    check_against_state_space(&vk, 30.48, 0.762);
}

#[test]
fn branches_are_continuous() {
    // one root per branch per speed, and a fine speed step moves each branch little
    let v = builtin();
    let l = locus(
        &v,
        &[Group::Lateral],
        &speed_axis(5.0, 120.0, 2000),
        Units::Imperial,
    )
    .unwrap();
    for w in l.rows.windows(2) {
        for m in &w[1].modes {
            assert_eq!(
                w[1].modes.iter().filter(|x| x.branch == m.branch).count(),
                1
            );
            if let Some(prev) = w[0].modes.iter().find(|x| x.branch == m.branch) {
                let nearest = w[0]
                    .modes
                    .iter()
                    .map(|x| (x.s - m.s).norm())
                    .fold(f64::INFINITY, f64::min);
                assert!(
                    (prev.s - m.s).norm() <= nearest + 1e-12,
                    "{prev:?} -> {m:?}"
                );
            }
        }
    }
}

#[test]
fn the_command_writes_csv_json_and_picture_with_units() {
    let d = tmpdir("cli");
    let (csv, json, png) = (d.join("l.csv"), d.join("l.json"), d.join("l.png"));
    let o = huntmap(&[
        "locus",
        "--vehicle",
        "vehicles/wickens1965-si.toml",
        "--speed",
        "1:60:120",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    // speeds in the vehicle file's units (m/s) without --units
    assert_eq!(
        lines.next().unwrap(),
        "group,speed_m_s,speed_nd,branch,mode,frequency_hz,growth_rate_per_s,damping_ratio_pct,growth_nd,nu"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            vec![
                f[1].parse().unwrap(),
                f[5].parse().unwrap(),
                f[6].parse().unwrap(),
                f[8].parse().unwrap(),
            ]
        })
        .collect();
    assert_eq!(rows.len(), 2 * 120 * 4);
    assert_eq!(rows[0][0], 1.0);
    for r in &rows {
        // growth 1/s = Re s V0/l, V0 = 30.48 m/s, l = 0.762 m
        assert!((r[2] - r[3] * 30.48 / 0.762).abs() <= 1e-9 * r[2].abs().max(1e-9));
    }
    let j: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert_eq!(j["speed"]["unit"], "m/s");
    assert_eq!(
        j["columns"]["growth_rate_per_s"],
        "Re s V0/l [1/s]; positive = unstable"
    );
    assert!(j["columns"]["damping_ratio_pct"]
        .as_str()
        .unwrap()
        .contains("[%]"));
    assert!(j["columns"]["frequency_hz"]
        .as_str()
        .unwrap()
        .contains("[Hz]"));
    assert_eq!(j["records"].as_array().unwrap().len(), rows.len());
    let img = image::open(&png).unwrap().to_rgb8();
    assert_eq!(img.dimensions(), (4200, 1300));
    // the body (orange) and wheelset (sky blue) branches are drawn
    for c in [[230u8, 159, 0], [86, 180, 233]] {
        assert!(img.pixels().filter(|p| p.0 == c).count() > 1000, "{c:?}");
    }
    // imperial on request
    let o = huntmap(&[
        "locus",
        "--vehicle",
        "vehicles/wickens1965-si.toml",
        "--speed",
        "10:100:4",
        "--units",
        "imperial",
        "--group",
        "yaw",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    let text = std::fs::read_to_string(&csv).unwrap();
    assert!(text.starts_with("group,speed_ft_s,"));
    assert!(text.lines().skip(1).all(|l| l.starts_with("yaw,")));
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn bad_input_is_one_line_naming_the_flag() {
    for (args, msg) in [
        (vec!["--speed", "0:60:10"], "speed must be > 0"),
        // speeds outside the polynomial's range, refused as a map's speed axis
        // (they gave a non-finite coefficient, or named a non-dimensional value)
        (
            vec!["--speed", "1e-300:1:10"],
            "--speed START: speed = 1e-300 ft/s (1.000e-302 non-dimensional) must lie within 1e-9..1e9",
        ),
        (
            vec!["--speed", "1e-20:1e-19:4"],
            "--speed START: speed = 1e-20 ft/s",
        ),
        (
            vec!["--speed", "1:1e12:4"],
            "--speed END: speed = 1000000000000 ft/s",
        ),
        (vec!["--speed", "1:60"], "--speed"),
        (
            vec!["--speed", "1:60:10", "--csv", "/tmp/x.txt"],
            "--csv /tmp/x.txt: the file must end in .csv",
        ),
        (
            vec!["--speed", "1:60:10", "--group", "pitch"],
            "--group pitch",
        ),
        (
            vec!["--speed", "1:60:10", "--png", "/no/such/dir/l.png"],
            "does not exist",
        ),
    ] {
        let mut a = vec!["locus"];
        a.extend(args);
        let o = huntmap(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success());
        assert!(err.contains(msg), "{a:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

#[test]
fn a_nondimensional_si_file_gives_speeds_in_m_s() {
    // the built-in groups with V0 and l in metres: the file says si, so m/s
    let text = std::fs::read_to_string("vehicles/wickens1965.toml")
        .unwrap()
        .replace("units = \"imperial\"", "units = \"si\"")
        .replace("V0 = 100.0", "V0 = 30.48")
        .replace("l = 2.5 ", "l = 0.762 ");
    assert!(text.contains("units = \"si\"") && text.contains("V0 = 30.48"));
    let d = tmpdir("nd-si");
    let (file, csv) = (d.join("nd-si.toml"), d.join("l.csv"));
    std::fs::write(&file, text).unwrap();
    let o = huntmap(&[
        "locus",
        "--vehicle",
        file.to_str().unwrap(),
        "--speed",
        "10:20:3",
        "--group",
        "lateral",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = std::fs::read_to_string(&csv).unwrap();
    assert!(out.starts_with("group,speed_m_s,"), "{out}");
    // 10 m/s is V/V0 = 10/30.48
    let first: Vec<&str> = out.lines().nth(1).unwrap().split(',').collect();
    assert!((first[2].parse::<f64>().unwrap() - 10.0 / 30.48).abs() < 1e-12);
    let _ = std::fs::remove_dir_all(&d);
}
