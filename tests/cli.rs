//! The `huntmap` binary: report keys, exit codes, error messages.

use serde_json::Value;
use std::process::Command;

fn huntmap(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_huntmap"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("run huntmap")
}

fn keys(v: &Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn report_json_has_exactly_the_documented_keys() {
    let out = huntmap(&["report", "--json"]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        keys(&v),
        ["damping", "groups", "l_m", "stiffness_ratio", "units", "v0_m_s", "vehicle"]
    );
    assert_eq!(v["units"], "imperial");
    assert_eq!(v["damping"]["law"], "none");
    assert!((v["stiffness_ratio"].as_f64().unwrap() - 0.6539 / 0.06912).abs() < 1e-12);
    assert_eq!(keys(&v["groups"]), ["lateral", "yaw"]);
    let closed_keys = [
        "eq10_frequency_hz",
        "eq10_speed_ft_s",
        "eq10_speed_m_s",
        "eq12_limit_stiff_gravity_ft_s",
        "eq12_limit_stiff_gravity_m_s",
        "eq12_limit_stiff_suspension_ft_s",
        "eq12_limit_stiff_suspension_m_s",
        "eq13_damping_factor",
        "eq16_18_kappa0",
        "eq21_min_damping_g",
        "eq24_amplitude_ratio",
        "eq31_speed_ft_s",
        "eq31_speed_m_s",
        "eq32_isolated_wheelset_ft_s",
        "eq32_isolated_wheelset_m_s",
        "eq32_speed_ft_s",
        "eq32_speed_m_s",
        "eq33_speed_ft_s",
        "eq33_speed_m_s",
    ];
    for group in ["lateral", "yaw"] {
        let g = &v["groups"][group];
        assert_eq!(keys(g), ["closed_form", "exact"]);
        assert_eq!(keys(&g["closed_form"]), closed_keys);
        for k in closed_keys {
            let x = &g["closed_form"][k];
            assert!(x.is_number() || k == "eq16_18_kappa0", "{group}.{k}");
            if let Some(base) = k.strip_suffix("_m_s") {
                let ft = g["closed_form"][format!("{base}_ft_s")].as_f64().unwrap();
                assert!((x.as_f64().unwrap() - ft * 0.3048).abs() <= 1e-12 * ft, "{k}");
            }
        }
        assert_eq!(keys(&g["exact"]), ["kappa0", "kappa1"]);
        for kappa in ["kappa0", "kappa1"] {
            assert_eq!(keys(&g["exact"][kappa]), ["body", "wheelset"]);
            for mode in ["body", "wheelset"] {
                for item in g["exact"][kappa][mode].as_array().unwrap() {
                    assert_eq!(
                        keys(item),
                        ["frequency_hz", "onset", "speed_ft_s", "speed_m_s"]
                    );
                    assert!(item["speed_ft_s"].is_number() && item["frequency_hz"].is_number());
                    // the built-in vehicle at g = 0: every critical speed is an onset
                    assert_eq!(item["onset"], "unstable above");
                }
            }
        }
        // kappa = 0, g = 0: the exact body critical speed is eq. 10's (exact there)
        let exact = g["exact"]["kappa0"]["body"][0]["speed_ft_s"]
            .as_f64()
            .unwrap();
        let eq10 = g["closed_form"]["eq10_speed_ft_s"].as_f64().unwrap();
        assert!(((exact - eq10) / eq10).abs() < 1e-8, "{exact} vs {eq10}");
    }
}

#[test]
fn report_table_lists_both_groups_in_three_units() {
    let out = huntmap(&["report"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for want in [
        "lateral group",
        "yaw group",
        "speed ft/s",
        "speed m/s",
        "freq Hz",
        "eq. 31",
        "22.2992",
    ] {
        assert!(text.contains(want), "missing {want:?} in\n{text}");
    }
}

#[test]
fn a_bad_vehicle_file_fails_with_one_clear_line() {
    let dir = std::env::temp_dir().join(format!("huntmap-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("neg.toml");
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/vehicles/wickens1965-imperial.toml"
    ))
    .unwrap()
    .replace("m = 87.0", "m = -87.0");
    std::fs::write(&path, text).unwrap();
    let out = huntmap(&["report", "--vehicle", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("field `dimensional.m`: must be > 0, got -87"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bench_rejects_an_absurd_size() {
    let out = huntmap(&["bench", "--size", "1"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8(out.stderr).unwrap().contains("--size"));
}
