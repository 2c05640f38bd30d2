//! `huntmap locus` for vehicles of members and elements: the paper's vehicle as a
//! file of members against the 3 x 3 model's locus (roots of the characteristic
//! polynomial, a different algorithm on a different model assembly), branch
//! continuity on the bogie vehicle, and the command's outputs and refusals.

use huntmap::general::builtin;
use huntmap::general::locus::general_locus;
use huntmap::locus::locus;
use huntmap::model::{Group, Units};
use huntmap::modes::Label;

mod common;
use common::{huntmap, speed_axis, stderr, tmpdir};

/// wickens1965-general is vehicles/wickens1965-imperial.toml as members: at
/// every speed its modes are the 3 x 3 model's of both groups, to rounding. The
/// labels come from different rules (the 3 x 3 model's from |psi_b / psi_w| of
/// the polynomial's null vector, the general one's from the kinetic energy of
/// the state matrix's eigenvector) and agree at the ends of the range, where the
/// body and wheelset constituents are distinct; between, where the rising
/// kinematic mode passes the body modes (31-41 ft/s), the 3 x 3 rule calls it
/// wheelset while the body holds most of its energy.
#[test]
fn the_paper_s_vehicle_as_members_has_the_3x3_locus() {
    let g = builtin("wickens1965-general").unwrap().unwrap();
    let v = huntmap::vehicle::load("vehicles/wickens1965-imperial.toml").unwrap();
    let axis = speed_axis(10.0, 150.0, 141);
    let gl = general_locus(&g, &axis, Units::Imperial).unwrap();
    let tl = locus(&v, &[Group::Lateral, Group::Yaw], &axis, Units::Imperial).unwrap();
    assert_eq!(gl.rows.len(), 141);
    let (mut labelled, mut agree) = (0, 0);
    for r in &gl.rows {
        // the 3 x 3 modes at this speed, both groups
        let mut three: Vec<(f64, f64, Label)> = tl
            .rows
            .iter()
            .filter(|t| t.speed == r.speed)
            .flat_map(|t| {
                t.modes
                    .iter()
                    .map(|m| (m.growth_per_s, m.frequency_hz, m.label))
            })
            .collect();
        assert_eq!(
            r.modes.len(),
            three.len(),
            "{} ft/s: {:?} against {three:?}",
            r.speed,
            r.modes
        );
        let scale = three
            .iter()
            .map(|t| t.0.hypot(2.0 * std::f64::consts::PI * t.1))
            .fold(0.0, f64::max);
        for m in &r.modes {
            let d = |t: &(f64, f64, Label)| {
                (m.growth_per_s - t.0).hypot(2.0 * std::f64::consts::PI * (m.frequency_hz - t.1))
            };
            let k = (0..three.len())
                .min_by(|&a, &b| d(&three[a]).total_cmp(&d(&three[b])))
                .unwrap();
            assert!(
                d(&three[k]) < 1e-9 * scale,
                "{} ft/s: {m:?} nearest {:?} ({:.1e} of {scale})",
                r.speed,
                three[k],
                d(&three[k])
            );
            assert!(
                (m.damping_ratio_pct - 100.0 * (-m.s.re / m.s.norm())).abs() < 1e-12,
                "{m:?}"
            );
            if three[k].2 != Label::Other {
                if r.speed == 10.0 || r.speed == 150.0 {
                    assert_eq!(m.label, three[k].2, "{} ft/s: {m:?}", r.speed);
                }
                assert_ne!(m.label, Label::Other, "{m:?}");
                labelled += 1;
                agree += usize::from(m.label == three[k].2);
            } else {
                assert_eq!(m.label, Label::Other, "{m:?}");
            }
            three.swap_remove(k);
        }
    }
    // both oscillatory constituents of both groups at every speed, the labels
    // the same for nearly all
    assert_eq!(labelled, 141 * 4);
    assert!(
        agree as f64 > 0.9 * labelled as f64,
        "{agree} of {labelled}"
    );
}

/// Branches follow one root: where a branch's last root and a root at the next
/// speed are each other's nearest, the branch goes on there; on the bogie
/// vehicle's 28 states (no loss factors: the real state matrix, Im s >= 0).
#[test]
fn bogie_vehicle_branches_are_continuous() {
    let g = builtin("bogie-vehicle").unwrap().unwrap();
    let l = general_locus(&g, &speed_axis(30.0, 250.0, 221), Units::Si).unwrap();
    let names: Vec<&str> = g.members.iter().map(|m| m.name.as_str()).collect();
    let mut last: std::collections::BTreeMap<usize, huntmap::general::C64> = Default::default();
    let mut unstable_seen = false;
    let mut followed = 0;
    for r in &l.rows {
        assert!((r.speed_m_s - r.speed).abs() == 0.0);
        for m in &r.modes {
            assert!(names.contains(&m.member.as_str()), "{m:?}");
            assert!(["lateral", "yaw"].contains(&m.coordinate));
            // a root with Im s within 1e-6 of |s| is a subsidence, not an oscillation
            assert_eq!(
                m.label == Label::Other,
                m.s.im.abs() <= 1e-6 * m.s.norm(),
                "{m:?}"
            );
            assert!((m.frequency_hz - m.s.im / (2.0 * std::f64::consts::PI)).abs() < 1e-12);
            unstable_seen |= m.growth_per_s > 0.0;
            if let Some(prev) = last.get(&m.branch) {
                // the root nearest the branch's last one, and the last root
                // nearest to it: where they are each other's nearest, no closer
                // pair can claim either, so the branch must go on there
                let near =
                    |z: huntmap::general::C64,
                     set: &mut dyn Iterator<Item = huntmap::general::C64>| {
                        set.min_by(|a, b| (a - z).norm().total_cmp(&(b - z).norm()))
                            .unwrap()
                    };
                let r_star = near(*prev, &mut r.modes.iter().map(|o| o.s));
                if near(r_star, &mut last.values().copied()) == *prev {
                    assert!(
                        m.s == r_star,
                        "{} m/s branch {}: moved {}, its nearest root lay {} away",
                        r.speed,
                        m.branch,
                        (m.s - prev).norm(),
                        (r_star - prev).norm()
                    );
                    followed += 1;
                }
            }
        }
        // one root per branch per speed
        let mut b: Vec<usize> = r.modes.iter().map(|m| m.branch).collect();
        b.dedup();
        assert_eq!(b.len(), r.modes.len());
        last = r.modes.iter().map(|m| (m.branch, m.s)).collect();
    }
    // the vehicle hunts within the range (report: first critical speed below 250 m/s)
    assert!(unstable_seen);
    // most steps are such mutual nearest pairs at 1 m/s
    assert!(followed > 220 * 10, "{followed}");
}

#[test]
fn the_command_writes_csv_json_and_picture_for_a_vehicle_of_members() {
    let dir = tmpdir("general-locus");
    let (csv, json, png) = (dir.join("l.csv"), dir.join("l.json"), dir.join("l.png"));
    let o = huntmap(&[
        "locus",
        "--vehicle",
        "bogie-vehicle",
        "--speed",
        "20:200:19",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "speed_m_s,branch,mode,member,coordinate,frequency_hz,growth_rate_per_s,damping_ratio_pct,source"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 14 degrees of freedom: 28 states, one root of each conjugate pair and
    // every real root, at least 14 at each of 19 speeds
    assert!(rows.len() >= 19 * 14, "{}", rows.len());
    for r in &rows {
        assert_eq!(r.len(), 9);
        assert!(["body", "wheelset", "other"].contains(&r[2]), "{r:?}");
        assert!(["real", "hysteretic", "static"].contains(&r[8]), "{r:?}");
    }
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    assert_eq!(j["records"].as_array().unwrap().len(), rows.len());
    assert_eq!(j["speed"]["unit"], "m/s");
    assert_eq!(j["vehicle"]["name"], "bogie-vehicle");
    let img = image::open(&png).unwrap();
    assert_eq!((img.width(), img.height()), (4200, 1300));
    // in ft/s: the speeds and the column in ft/s, the same roots
    let csv_ft = dir.join("ft.csv");
    let o = huntmap(&[
        "locus",
        "--vehicle",
        "bogie-vehicle",
        "--speed",
        "65.6168:656.168:19",
        "--units",
        "imperial",
        "--csv",
        csv_ft.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let ft = std::fs::read_to_string(&csv_ft).unwrap();
    assert!(ft.starts_with("speed_ft_s,branch,"));
    // the growth rates at the first speed (20 m/s = 65.6168 ft/s to 1e-7), sorted
    let first = |t: &str| -> Vec<f64> {
        let at: Vec<Vec<&str>> = t.lines().skip(1).map(|l| l.split(',').collect()).collect();
        let mut g: Vec<f64> = at
            .iter()
            .filter(|r| r[0] == at[0][0])
            .map(|r| r[6].parse().unwrap())
            .collect();
        g.sort_by(f64::total_cmp);
        g
    };
    let (a, b) = (first(&ft), first(&text));
    assert_eq!(a.len(), b.len());
    let big = b.iter().map(|x| x.abs()).fold(0.0, f64::max);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-5 * big, "{x} against {y} 1/s");
    }
    // --group is the 3 x 3 model's: refused by name, nothing written (both too:
    // it is the 3 x 3 model's default, not a choice a vehicle of members has)
    let refused = dir.join("refused.csv");
    for group in ["yaw", "both"] {
        let o = huntmap(&[
            "locus",
            "--vehicle",
            "bogie-vehicle",
            "--speed",
            "20:200:19",
            "--group",
            group,
            "--csv",
            refused.to_str().unwrap(),
        ]);
        assert!(!o.status.success(), "{group}");
        assert!(stderr(&o).contains("--group"), "{}", stderr(&o));
        assert!(!refused.exists());
    }
    // the short speed form's errors quote it as typed, without the axis prefix
    for args in [
        &["locus", "--speed", "1:100"][..],
        &["design", "--speed", "20:300"][..],
        &["locus", "--speed", "0:100:10"][..],
    ] {
        let o = huntmap(args);
        let e = stderr(&o);
        assert!(!o.status.success(), "{args:?}");
        assert!(
            e.contains(&format!("--speed {}:", args[2]))
                && !e.contains(&format!("speed:{}", args[2])),
            "{args:?}: {e}"
        );
    }
    // --vehicle list names the built-ins, members and elements among them
    let o = huntmap(&["locus", "--vehicle", "list", "--speed", "1:2:3"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(common::stdout(&o).contains("bogie-vehicle"));
    // a speed of 0 is singular (creep damping)
    let o = huntmap(&[
        "locus",
        "--vehicle",
        "bogie-vehicle",
        "--speed",
        "0:200:19",
        "--csv",
        refused.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--speed"), "{}", stderr(&o));
    assert!(!refused.exists());
    // a speed beyond any rail vehicle's (a slip of units or exponent), in the
    // locus and in the report of the same vehicle
    for args in [
        &[
            "locus",
            "--speed",
            "1:2e4:5",
            "--csv",
            refused.to_str().unwrap(),
        ][..],
        &["report", "--speed", "1:2e4"][..],
    ] {
        let o = huntmap(&[args, &["--vehicle", "bogie-vehicle"]].concat());
        assert!(!o.status.success(), "{args:?}");
        let e = stderr(&o);
        assert!(
            e.contains("--speed") && e.contains("at most 10000") && e.lines().count() == 1,
            "{args:?}: {e}"
        );
    }
    assert!(!refused.exists());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn the_locus_never_overwrites_its_vehicle_file_nor_writes_two_outputs_to_one_file() {
    // `map` and `design` refused this; `locus --csv veh.csv` replaced the vehicle
    // file by its table
    let dir = tmpdir("locus-input");
    for (name, file) in [
        ("members", "vehicles/restrained-wheelset.toml"),
        ("3x3", "vehicles/wickens1965.toml"),
    ] {
        let source = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file);
        let before = std::fs::read(&source).unwrap();
        for (ext, flag) in [("csv", "--csv"), ("json", "--json"), ("png", "--png")] {
            let veh = dir.join(format!("{name}-veh.{ext}"));
            std::fs::write(&veh, &before).unwrap();
            let link = dir.join(format!("{name}-link.{ext}"));
            std::os::unix::fs::symlink(&veh, &link).unwrap();
            for out in [&veh, &link] {
                let o = huntmap(&[
                    "locus",
                    "--vehicle",
                    veh.to_str().unwrap(),
                    "--speed",
                    "10:100:4",
                    flag,
                    out.to_str().unwrap(),
                ]);
                let e = stderr(&o);
                assert_eq!(o.status.code(), Some(1), "{name} {flag}: {e}");
                assert!(
                    e.contains(flag)
                        && e.contains("--vehicle")
                        && e.contains("refusing to overwrite an input")
                        && e.lines().count() == 1,
                    "{name} {flag}: {e}"
                );
                assert_eq!(std::fs::read(&veh).unwrap(), before, "{name} {flag}");
            }
        }
    }
    // two outputs that are one file: the JSON's name is a link to the CSV
    let csv = dir.join("l.csv");
    std::fs::write(&csv, "keep").unwrap();
    let json = dir.join("l.json");
    std::os::unix::fs::symlink(&csv, &json).unwrap();
    let o = huntmap(&[
        "locus",
        "--speed",
        "10:100:4",
        "--csv",
        csv.to_str().unwrap(),
        "--json",
        json.to_str().unwrap(),
    ]);
    let e = stderr(&o);
    assert!(
        !o.status.success() && e.contains("are the same file"),
        "{e}"
    );
    assert_eq!(std::fs::read(&csv).unwrap(), b"keep");
    let _ = std::fs::remove_dir_all(&dir);
}
