//! The `huntmap` binary: report keys, exit codes, error messages.

mod common;
use common::{huntmap, huntmap_env, stderr, stdout, tmpdir as temp_dir};

use serde_json::Value;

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
        [
            "damping",
            "groups",
            "l_m",
            "stiffness_ratio",
            "units",
            "v0_m_s",
            "vehicle"
        ]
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
                assert!(
                    (x.as_f64().unwrap() - ft * 0.3048).abs() <= 1e-12 * ft,
                    "{k}"
                );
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

#[test]
fn an_si_file_is_reported_and_mapped_in_si_by_default() {
    let out = huntmap(&["report", "--vehicle", "tests/data/wagon.toml"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    assert!(
        text.starts_with("huntmap report: vehicle two-axle wagon (V0 = 30 m/s, l = 0.75 m)"),
        "{text}"
    );
    let header = text.lines().find(|l| l.contains("speed m/s")).unwrap();
    assert!(
        header.find("speed m/s") < header.find("speed ft/s"),
        "{header}"
    );
    assert!(text.contains("eq. 10 body critical speed, kappa = 0") && text.contains(" m/s\n"));
    let out = huntmap(&[
        "report",
        "--vehicle",
        "tests/data/wagon.toml",
        "--units",
        "imperial",
    ]);
    assert!(stdout(&out).starts_with(
        "huntmap report: vehicle two-axle wagon (V0 = 98.425197 ft/s, l = 2.46063 ft)"
    ));
    let out = huntmap(&["report", "--units", "si"]);
    assert!(
        stdout(&out).contains("(V0 = 30.48 m/s, l = 0.762 m)"),
        "{}",
        stdout(&out)
    );
    let out = huntmap(&["report", "--units", "furlongs"]);
    assert_eq!(out.status.code(), Some(1));
    assert_eq!(
        stderr(&out),
        "huntmap: error: --units furlongs: expected imperial or si\n"
    );

    // mapped without --units: the axis is read in m/s. The wagon's lateral body
    // critical speed is 9.26 m/s (30.4 ft/s): 9 and 9.5 m/s straddle it, 9 and
    // 9.5 ft/s are both far below it.
    let dir = temp_dir("si-map");
    let field = dir.join("f.npy");
    let map = |extra: &[&str]| {
        let mut args = vec![
            "map",
            "--vehicle",
            "tests/data/wagon.toml",
            "--group",
            "lateral",
            "--backend",
            "cpu",
            "--x",
            "speed:9:9.5:2",
            "--quiet",
            "--field",
            field.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        std::fs::remove_file(&field).ok();
        std::fs::remove_file(huntmap::output::sidecar_path(&field)).ok();
        huntmap(&args)
    };
    let out = map(&[]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stdout(&out).contains("unstable at 1 of 2 points"),
        "{}",
        stdout(&out)
    );
    let sidecar = std::fs::read_to_string(huntmap::output::sidecar_path(&field)).unwrap();
    let sidecar: Value = serde_json::from_str(&sidecar).unwrap();
    assert_eq!(sidecar["axes"][0]["unit"], "m/s", "{sidecar}");
    let out = map(&["--units", "imperial"]);
    assert!(
        stdout(&out).contains("unstable at 0 of 2 points"),
        "{}",
        stdout(&out)
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn report_says_which_damping_and_json_has_the_onset() {
    let out = huntmap(&["report", "--vehicle", "tests/data/wagon-g.toml", "--json"]);
    assert!(out.status.success());
    let v: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["units"], "si");
    assert_eq!(v["damping"]["law"], "hysteretic");
    assert_eq!(v["damping"]["g"], 0.3);
    let body = v["groups"]["lateral"]["exact"]["kappa0"]["body"]
        .as_array()
        .unwrap();
    let onsets: Vec<&str> = body.iter().map(|b| b["onset"].as_str().unwrap()).collect();
    assert_eq!(onsets, ["unstable above", "stable above"]);
    // the same values as eqs. 16-18 in the JSON (exact at kappa = 0)
    let eq = v["groups"]["lateral"]["closed_form"]["eq16_18_kappa0"]
        .as_array()
        .unwrap();
    for (a, b) in body.iter().zip(eq) {
        let (x, y) = (
            a["speed_m_s"].as_f64().unwrap(),
            b["speed_m_s"].as_f64().unwrap(),
        );
        assert!(((x - y) / y).abs() < 1e-8, "{x} {y}");
    }
    // the text table: the law in the header, the same onsets
    let text = stdout(&huntmap(&[
        "report",
        "--vehicle",
        "tests/data/wagon-g.toml",
    ]));
    assert!(
        text.contains("suspension damping: hysteretic, loss factor g = 0.3"),
        "{text}"
    );
    assert!(!text.contains("exact critical speeds, g = 0,"), "{text}");
    let text = stdout(&huntmap(&[
        "report",
        "--vehicle",
        "tests/data/wagon-visc.toml",
    ]));
    assert!(
        text.contains("suspension damping: viscous damper, c2 = 20000 N s/m per side"),
        "{text}"
    );
    let v: Value = serde_json::from_slice(
        &huntmap(&[
            "report",
            "--vehicle",
            "tests/data/wagon-visc.toml",
            "--json",
        ])
        .stdout,
    )
    .unwrap();
    assert_eq!(v["damping"]["law"], "viscous");
    assert_eq!(v["damping"]["c2"], 20000.0);
    assert_eq!(v["damping"]["c2_unit"], "N s/m");
}

#[test]
fn no_adapter_is_one_line_on_stderr_for_every_command() {
    // WGPU_BACKEND=dx12 has no adapter on Linux: one notice, however many maps
    let dir = temp_dir("figures");
    let out = huntmap_env(
        &["figures", "--out", dir.to_str().unwrap(), "--quiet"],
        &[("WGPU_BACKEND", "dx12")],
        &[],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(
        stderr(&out),
        "huntmap: no GPU adapter found; using the CPU backend\n"
    );
    std::fs::remove_dir_all(&dir).ok();
    // the default backends with no display: nothing from the graphics stack (Mesa's
    // device-select layer prints "error: XDG_RUNTIME_DIR is invalid ..." when it
    // is loaded), at most the one notice
    let mut env = vec![];
    let lvp = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json";
    if std::path::Path::new(lvp).exists() {
        env.push(("VK_DRIVER_FILES", lvp));
    }
    let args = ["map", "--x", "speed:10:100:8", "--quiet"];
    let out = huntmap_env(&args, &env, &["XDG_RUNTIME_DIR", "WGPU_BACKEND"]);
    assert!(out.status.success());
    let err = stderr(&out);
    assert!(err.lines().count() <= 1, "{err}");
    assert!(err.lines().all(|l| l.starts_with("huntmap: ")), "{err}");
    // --verbose lets it through (where the stack prints anything at all)
    let mut verbose = vec!["--verbose"];
    verbose.extend_from_slice(&args);
    let loud = stderr(&huntmap_env(
        &verbose,
        &env,
        &["XDG_RUNTIME_DIR", "WGPU_BACKEND"],
    ));
    assert!(loud.ends_with(&err), "{loud}");
}

#[test]
fn warnings_are_one_line_each_and_the_run_goes_on() {
    let dir = temp_dir("warn");
    let path = dir.join("tonnes.toml");
    let text = include_str!("data/wagon.toml")
        .replace("m = 1400.0", "m = 1.4")
        .replace("m_body = 20000.0", "m_body = 20.0")
        .replace("units = \"si\"", "units = \"si\"\ng = 30");
    std::fs::write(&path, text).unwrap();
    let p = path.to_str().unwrap();
    let out = huntmap(&["report", "--vehicle", p]);
    assert!(out.status.success());
    let err = stderr(&out);
    let prefix = format!("huntmap: warning: vehicle file {p}: field `");
    assert!(err.lines().count() >= 3, "{err}");
    assert!(err.lines().all(|l| l.starts_with(&prefix)), "{err}");
    for field in [
        "`g`",
        "`dimensional.m`",
        "`dimensional.m_body`",
        "`dimensional.W`",
    ] {
        assert!(err.contains(&format!("field {field}: ")), "{field}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn derived_names_say_how_to_give_them() {
    let out = huntmap(&["map", "--x", "speed:10:100:8", "--fixed", "lambda=0.2"]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert!(
        err.contains("--fixed lambda=0.2: `lambda` is not an axis")
            && err.contains("alpha = lambda l/r0")
            && !err.contains("did you mean `kappa`"),
        "{err}"
    );
    let err = stderr(&huntmap(&[
        "map",
        "--x",
        "wheelbase:1:2:8",
        "--fixed",
        "speed=10",
    ]));
    assert!(err.contains("a property of the vehicle"), "{err}");
    let err = stderr(&huntmap(&["map", "--x", "sped:10:100:8"]));
    assert!(err.contains("did you mean `speed`?"), "{err}");
    // eps2g is accepted for epsg
    let out = huntmap(&[
        "map",
        "--x",
        "speed:10:100:4",
        "--fixed",
        "eps2g=0.5",
        "--backend",
        "cpu",
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
}

#[test]
fn vehicle_list_and_near_misses_name_the_built_in_vehicles() {
    for arg in ["list", "help"] {
        let out = huntmap(&["report", "--vehicle", arg]);
        assert!(out.status.success());
        let text = stdout(&out);
        for name in ["wickens1965 ", "wickens1965-imperial", "wickens1965-si"] {
            assert!(text.contains(name), "{text}");
        }
    }
    let out = huntmap(&["map", "--vehicle", "wickens", "--x", "speed:10:100:8"]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("did you mean `wickens1965`?"), "{err}");
    let out = huntmap(&["report", "--vehicle", "wickens1965-si"]);
    assert!(stdout(&out).contains("(V0 = 30.48 m/s"), "{}", stdout(&out));
}

#[test]
fn vehicle_list_and_near_misses_name_the_vehicles_of_members_too() {
    // the names the general model itself loads by, and each file's description
    let names: Vec<&str> = huntmap::general::BUILTINS.iter().map(|b| b.0).collect();
    let text = stdout(&huntmap(&["report", "--vehicle", "list"]));
    for name in &names {
        let v = huntmap::general::builtin(name).unwrap().unwrap();
        assert!(!v.description.is_empty(), "{name} has no description");
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name))
            .unwrap_or_else(|| panic!("{name} not listed:\n{text}"));
        assert!(line.ends_with(&v.description), "{line}");
        // and each loads by the name it is listed under
        let out = huntmap(&["report", "--vehicle", name, "--speed", "10:20:20"]);
        assert!(out.status.success(), "{name}: {}", stderr(&out));
    }
    let out = huntmap(&["report", "--vehicle", "bogie-vehicel"]);
    assert_eq!(out.status.code(), Some(1));
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("did you mean `bogie-vehicle`?"), "{err}");
    assert!(err.contains("cooperrider-bogie"), "{err}");
}

#[test]
fn control_characters_in_a_name_never_reach_the_terminal() {
    let dir = temp_dir("esc");
    let path = dir.join("esc.toml");
    let text = include_str!("data/wagon.toml").replace(
        "name = \"two-axle wagon\"",
        "name = \"\\u001b]0;pwned\\u0007\\u001b[2Jwagon\\nline\"",
    );
    std::fs::write(&path, text).unwrap();
    let out = huntmap(&["report", "--vehicle", path.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty());
    let err = stderr(&out);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(
        err.contains("field `name`: must not contain control characters"),
        "{err}"
    );
    assert!(!err.trim_end().chars().any(char::is_control), "{err:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn enumerated_flags_list_their_values_and_refuse_others_in_one_line() {
    // --help lists each flag's values (clap's ValueEnum), short and long help alike
    for help in ["-h", "--help"] {
        let text = stdout(&huntmap(&["map", help]));
        for values in [
            "[possible values: lateral, yaw, both]",
            "[possible values: imperial, si]",
            "[possible values: auto, gpu, cpu]",
            "[possible values: f64, f32]",
            "[possible values: regions, growth]",
        ] {
            assert!(text.contains(values), "map {help} lacks {values}:\n{text}");
        }
    }
    let text = stdout(&huntmap(&["fuzz", "--help"]));
    assert!(text.contains("[possible values: all, vehicle-file, axis, fixed, map, part, signal]"));
    // a value outside them: exit 1, one line naming the flag, the value and every
    // valid value; a near spelling (at most 2 edits, one candidate) suggested
    for (args, want) in [
        (
            &["report", "--units", "imperail"][..],
            "--units imperail: expected imperial or si; did you mean `imperial`?",
        ),
        (
            &["map", "--x", "speed:5:250:8", "--group", "pitch"][..],
            "--group pitch: expected lateral, yaw or both",
        ),
        (
            &["map", "--x", "speed:5:250:8", "--precision", "f16"][..],
            "--precision f16: expected f64 or f32",
        ),
        (
            &["map", "--x", "speed:5:250:8", "--color", "Growth"][..],
            "--color Growth: expected regions or growth; did you mean `growth`?",
        ),
        (
            // as near gpu as cpu: no suggestion
            &["design", "--backend", "tpu"][..],
            "--backend tpu: expected auto, gpu or cpu",
        ),
        (
            &["figures", "--backend", "cpy"][..],
            "--backend cpy: expected auto, gpu or cpu; did you mean `cpu`?",
        ),
        (
            &["fuzz", "--target", "maps"][..],
            "--target maps: expected all, vehicle-file, axis, fixed, map, part or signal; did you mean `map`?",
        ),
        (
            &["locus", "--speed", "1:60:10", "--units", "\u{1b}[2J"][..],
            "--units \\u{1b}[2J: expected imperial or si",
        ),
    ] {
        let out = huntmap(args);
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert_eq!(stderr(&out), format!("huntmap: error: {want}\n"), "{args:?}");
        assert!(out.stdout.is_empty());
    }
    // the aliases the hand parser took are still taken
    assert!(huntmap(&["report", "--units", "SI"]).status.success());
    for unit in ["km/h", "kmh", "native", "ft/s", "m/s"] {
        let out = huntmap(&[
            "map",
            "--x",
            "speed:5:250:4",
            "--backend",
            "cpu",
            "--quiet",
            "--speed-unit",
            unit,
        ]);
        assert!(
            out.status.success(),
            "--speed-unit {unit}: {}",
            stderr(&out)
        );
    }
    // a missing value is clap's usage error, as before (exit 2)
    assert_eq!(huntmap(&["report", "--units"]).status.code(), Some(2));
}

/// `report --vehicle list --json` printed the text list. Expected: JSON, the
/// same names as the text list, each with its model.
#[test]
fn the_vehicle_list_is_json_where_json_is_asked_for() {
    let o = huntmap(&["report", "--vehicle", "list", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: Value = serde_json::from_str(&stdout(&o)).expect("JSON");
    let names: Vec<&str> = j["vehicles"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["name"].as_str().unwrap())
        .collect();
    let text = stdout(&huntmap(&["report", "--vehicle", "list"]));
    let listed: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("  "))
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(names, listed);
    assert!(names.contains(&"wickens1965") && names.contains(&"bogie-vehicle"));
    for v in j["vehicles"].as_array().unwrap() {
        let m = v["model"].as_str().unwrap();
        assert!(m == "3 x 3 model" || m == "members and elements", "{v}");
    }
}
