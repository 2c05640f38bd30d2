//! `huntmap map` from the command line: outputs, units, bad input, interruption.

mod common;
use common::{read_npy, stderr, tmpdir};
use std::process::{Command, Output};

fn huntmap(args: &[&str], env: &[(&str, &str)]) -> Output {
    common::huntmap_env(args, env, &[])
}

#[test]
fn field_sidecar_and_png_are_written() {
    let d = tmpdir("outputs");
    let field = d.join("f.npy");
    let png = d.join("f.png");
    let o = huntmap(
        &[
            "map",
            "--x",
            "speed:5:250:40",
            "--y",
            "eps2:0.01:100:30:log",
            "--fixed",
            "g=0.5",
            "--backend",
            "cpu",
            "--field",
            field.to_str().unwrap(),
            "--png",
            png.to_str().unwrap(),
            "--quiet",
        ],
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let (shape, v) = read_npy(&field);
    assert_eq!(shape, vec![30, 40]);
    assert!(v.iter().any(|&g| g > 0.0) && v.iter().any(|&g| g < 0.0));
    assert!(v.iter().all(|g| g.is_finite()));
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("f.json")).unwrap()).unwrap();
    assert_eq!(side["shape"], serde_json::json!([30, 40]));
    assert_eq!(side["axes"][0]["name"], "speed");
    assert_eq!(side["axes"][0]["unit"], "ft/s");
    assert_eq!(side["axes"][0]["numpy_axis"], 1);
    assert_eq!(side["axes"][1]["spacing"], "log");
    assert_eq!(side["fixed"]["g"]["value"], 0.5);
    assert_eq!(side["groups"], serde_json::json!(["lateral", "yaw"]));
    assert_eq!(side["backend"], "cpu-f64");
    assert_eq!(side["vehicle"]["name"], "wickens1965");
    let img = std::fs::read(&png).unwrap();
    assert_eq!(&img[1..4], b"PNG");
    // nothing else (no temporaries) left in the directory
    let mut names: Vec<String> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    names.sort();
    assert_eq!(names, ["f.json", "f.npy", "f.png"]);
}

#[test]
fn one_axis_field_has_shape_nx_and_si_speeds_match_imperial() {
    let d = tmpdir("si");
    let (a, b) = (d.join("a.npy"), d.join("b.npy"));
    // the same lateral map, g = 0.3, with the speed axis and units given
    let run = |x_and_units: &[&str], field: &std::path::Path| {
        let rest = [
            "--fixed",
            "g=0.3",
            "--backend",
            "cpu",
            "--group",
            "lateral",
            "--field",
            field.to_str().unwrap(),
            "--quiet",
        ];
        huntmap(&[&["map", "--x"], x_and_units, &rest].concat(), &[])
    };
    // 10-100 ft/s is 3.048-30.48 m/s
    let o1 = run(&["speed:10:100:50"], &a);
    let o2 = run(&["speed:3.048:30.48:50", "--units", "si"], &b);
    assert!(o1.status.success() && o2.status.success());
    let ((sa, va), (sb, vb)) = (read_npy(&a), read_npy(&b));
    assert_eq!(sa, vec![50]);
    assert_eq!(sa, sb);
    for (x, y) in va.iter().zip(&vb) {
        assert!((x - y).abs() <= 1e-6 * x.abs().max(1e-3), "{x} {y}");
    }
}

#[test]
fn k2_axis_equals_the_eps2_it_converts_to() {
    // eps2 = 2 k2 l^2/(m V0^2) = k2 * 2 * 2.5^2 / (87 * 100^2) for the imperial vehicle
    let d = tmpdir("k2");
    let (a, b) = (d.join("a.npy"), d.join("b.npy"));
    let f = 2.0 * 2.5 * 2.5 / (87.0 * 1e4);
    let (k0, k1) = (1000.0, 50000.0);
    let y_eps2 = format!("eps2:{}:{}:12:log", k0 * f, k1 * f);
    let y_k2 = format!("k2:{k0}:{k1}:12:log");
    let common = [
        "map",
        "--vehicle",
        "vehicles/wickens1965-imperial.toml",
        "--x",
        "speed:10:150:20",
        "--backend",
        "cpu",
        "--quiet",
    ];
    let mut args1 = common.to_vec();
    args1.extend(["--y", &y_k2, "--field", a.to_str().unwrap()]);
    let mut args2 = common.to_vec();
    args2.extend(["--y", &y_eps2, "--field", b.to_str().unwrap()]);
    let (o1, o2) = (huntmap(&args1, &[]), huntmap(&args2, &[]));
    assert!(o1.status.success(), "{}", stderr(&o1));
    assert!(o2.status.success(), "{}", stderr(&o2));
    let ((_, va), (_, vb)) = (read_npy(&a), read_npy(&b));
    for (x, y) in va.iter().zip(&vb) {
        assert!((x - y).abs() <= 1e-5 * x.abs().max(1e-3), "{x} {y}");
    }
    // the non-dimensional built-in vehicle has no mass to convert k2 with
    let o = huntmap(
        &[
            "map",
            "--x",
            "speed:10:150:20",
            "--y",
            &y_k2,
            "--backend",
            "cpu",
        ],
        &[],
    );
    assert!(
        !o.status.success() && stderr(&o).contains("k2 needs a vehicle given by [dimensional]")
    );
}

#[test]
fn no_adapter_gives_one_notice_and_the_cpu() {
    let d = tmpdir("noadapter");
    let f = d.join("f.npy");
    // DX12 does not exist on Linux: wgpu finds no adapter at all
    let o = huntmap(
        &[
            "map",
            "--x",
            "speed:10:100:16",
            "--y",
            "eps2:0.1:1:8",
            "--backend",
            "gpu",
            "--field",
            f.to_str().unwrap(),
            "--quiet",
        ],
        &[("WGPU_BACKEND", "dx12")],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    let notices: Vec<&str> = err.lines().filter(|l| l.contains("huntmap:")).collect();
    assert_eq!(
        notices,
        ["huntmap: no GPU adapter found; using the CPU backend"],
        "{err}"
    );
    let side: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("f.json")).unwrap()).unwrap();
    assert_eq!(side["backend"], "cpu-f64");
}

fn fails_with(args: &[&str], want: &str) {
    let o = huntmap(args, &[]);
    assert_eq!(o.status.code(), Some(1), "{args:?} should fail");
    let e = stderr(&o);
    assert!(e.contains(want), "{args:?}: wanted {want:?} in {e}");
    assert_eq!(e.lines().count(), 1, "{e}");
}

#[test]
fn bad_axes_and_values_fail_before_any_work() {
    let base = ["map", "--backend", "cpu", "--x"];
    let with = |x: &str| {
        let mut a = base.to_vec();
        a.push(x);
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    for (x, want) in [
        (
            "sped:10:100:8",
            "unknown axis `sped`; did you mean `speed`?",
        ),
        ("speed:10:100:1", "COUNT must be >= 2, got 1"),
        ("speed:10:100:x", "COUNT `x` is not a whole number"),
        ("speed:100:10:8", "START 100 must be below END 10"),
        // the fuzzer's finding: END - START overflowed, the middle points infinite
        (
            "alpha:-1e308:1e308:3",
            "the range from START -1e308 to END 1e308 is wider than a number holds",
        ),
        ("speed:0:100:8", "speed must be > 0"),
        ("speed:-5:100:8", "speed must be > 0"),
        ("speed:10:100", "has 3 fields"),
        (
            "speed:10:100:8:cubic",
            "spacing `cubic` must be `log` or `lin`",
        ),
        ("speed:10:100:2000000", "COUNT must be <= 1048576"),
        ("speed:nan:100:8", "must be a finite number"),
    ] {
        let a = with(x);
        fails_with(&a.iter().map(|s| s.as_str()).collect::<Vec<_>>(), want);
    }
    // a good speed axis and one bad thing after it
    let speed_x = ["map", "--backend", "cpu", "--x", "speed:10:100:8"];
    for (rest, want) in [
        (
            &["--y", "eps2:0:1:8:log"][..],
            "a log axis cannot reach or cross zero",
        ),
        (&["--y", "g:-1:1:8"], "must be >= 0"),
        (&["--fixed", "speed=5"], "already an axis"),
        (&["--fixed", "g=-0.5"], "--fixed g: must be >= 0"),
        (&["--fixed", "g"], "expected NAME=VALUE"),
    ] {
        fails_with(&[&speed_x[..], rest].concat(), want);
    }
    fails_with(
        &["map", "--backend", "cpu", "--x", "eps2:0.1:1:8"],
        "speed is neither an axis nor fixed",
    );
    fails_with(
        &["map", "--backend", "tpu", "--x", "speed:10:100:8"],
        "huntmap: error: --backend tpu: expected auto, gpu or cpu",
    );
    fails_with(
        &[
            "map",
            "--x",
            "speed:10:100:8",
            "--field",
            "/no/such/dir/f.npy",
        ],
        "directory /no/such/dir does not exist",
    );
    fails_with(
        &["map", "--x", "speed:10:100:8", "--png", "/tmp/x.png"],
        "--png needs a two-axis grid",
    );
    fails_with(
        &[
            "map",
            "--x",
            "speed:10:100:1048576",
            "--y",
            "eps2:0.1:1:1048576",
            "--z",
            "g:0:1:1048576",
        ],
        "larger than the",
    );
}

#[test]
fn outputs_that_do_not_fit_on_disk_are_refused_before_work() {
    let d = tmpdir("space");
    let free = huntmap::output::free_bytes(&d.join("f.npy")).expect("statvfs");
    // a grid whose float32 field is larger than the free space, within MAX_POINTS
    let points_needed = free / 4 + 1;
    let side = 1_048_576u64;
    let nz = points_needed.div_ceil(side * 1024);
    if side * 1024 * nz > huntmap::grid::MAX_POINTS {
        eprintln!("notice: {free} bytes free is more than the largest grid writes; skipped");
        return;
    }
    let f = d.join("f.npy");
    let z = format!("g:0:1:{}", nz.max(2));
    let o = huntmap(
        &[
            "map",
            "--x",
            "speed:10:100:1048576",
            "--y",
            "eps2:0.1:1:1024",
            "--z",
            &z,
            "--backend",
            "cpu",
            "--field",
            f.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("only") && stderr(&o).contains("are free there"),
        "{}",
        stderr(&o)
    );
    assert!(!f.exists());
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
}

#[test]
fn a_killed_run_leaves_no_half_written_field() {
    let d = tmpdir("kill");
    let f = d.join("big.npy");
    let mut child = Command::new(env!("CARGO_BIN_EXE_huntmap"))
        .args([
            "map",
            "--x",
            "speed:5:250:4096",
            "--y",
            "eps2:0.01:100:4096:log",
            "--z",
            "g:0:1:8",
            "--backend",
            "cpu",
            "--quiet",
            "--field",
            f.to_str().unwrap(),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // wait until the temporary file has data in it, then kill mid-write
    common::wait_for_temporary(&d);
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(!f.exists(), "a killed run left {}", f.display());
    assert!(!d.join("big.json").exists());
}

#[test]
fn boundary_csv_and_json_with_and_without_z() {
    let d = tmpdir("boundary");
    let (csv, json, csv3) = (d.join("b.csv"), d.join("b.json"), d.join("b3.csv"));
    // kappa = 0, the lateral group, on the CPU, quietly, to boundary files
    let boundary = [
        "--fixed",
        "kappa=0",
        "--group",
        "lateral",
        "--backend",
        "cpu",
        "--quiet",
        "--boundary",
    ];
    let grid = [
        "map",
        "--x",
        "speed:5:250:60",
        "--y",
        "eps2:0.01:100:60:log",
        "--fixed",
        "g=0.5",
    ];
    let (csv_s, json_s) = (csv.to_str().unwrap(), json.to_str().unwrap());
    let o = huntmap(
        &[&grid[..], &boundary, &[csv_s, "--boundary", json_s]].concat(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "curve,speed_ft_s,eps2,frequency_hz,group,mode,unstable_side,field",
        "each axis column named with its unit"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.len() > 50);
    let mut last_curve = 0;
    for r in &rows {
        assert_eq!(r.len(), 8);
        let curve: usize = r[0].parse().unwrap();
        assert!(
            curve == last_curve || curve == last_curve + 1,
            "curves in order"
        );
        last_curve = curve;
        let (x, y, hz): (f64, f64, f64) = (
            r[1].parse().unwrap(),
            r[2].parse().unwrap(),
            r[3].parse().unwrap(),
        );
        assert!((5.0..=250.0).contains(&x) && (0.01..=100.0).contains(&y) && hz > 0.0);
        assert_eq!(r[4], "lateral");
        assert!(["body", "wheelset", "other"].contains(&r[5]));
        assert!(["+x", "-x", "+y", "-y"].contains(&r[6]));
        assert!(["least_stable", "body", "wheelset"].contains(&r[7]));
    }
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(&json).unwrap()).unwrap();
    let n: usize = j["curves"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["vertices"].as_array().unwrap().len())
        .sum();
    assert_eq!(n, rows.len());
    assert_eq!(j["refinement"]["relative_residual_tolerance"], 1e-10);
    assert_eq!(j["axes"][0]["unit"], "ft/s");
    // three axes: a z column, one set of curves per slice
    let grid = [
        "map",
        "--x",
        "speed:5:250:40",
        "--y",
        "eps2:0.01:100:40:log",
        "--z",
        "g:0.2:0.6:3",
    ];
    let o = huntmap(
        &[&grid[..], &boundary, &[csv3.to_str().unwrap()]].concat(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv3).unwrap();
    assert!(
        text.starts_with("curve,speed_ft_s,eps2,g,frequency_hz,group,mode,unstable_side,field\n"),
        "{}",
        text.lines().next().unwrap_or_default()
    );
    let zs: std::collections::BTreeSet<String> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().to_string())
        .collect();
    assert_eq!(zs.into_iter().collect::<Vec<_>>(), ["0.2", "0.4", "0.6"]);
    // dimensional axes in SI: the columns carry the SI units
    let csv_si = d.join("b-si.csv");
    let grid = [
        "map",
        "--x",
        "speed:2:80:40",
        "--y",
        "k2:1e4:1e7:40:log",
        "--fixed",
        "g=0.5",
        "--units",
        "si",
        "--vehicle",
        "vehicles/wickens1965-imperial.toml",
    ];
    let o = huntmap(
        &[&grid[..], &boundary, &[csv_si.to_str().unwrap()]].concat(),
        &[],
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv_si).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "curve,speed_m_s,k2_N_m,frequency_hz,group,mode,unstable_side,field"
    );
    assert!(text.lines().count() > 10, "{text}");
    fails_with(
        &[
            "map",
            "--x",
            "speed:5:250:40",
            "--y",
            "g:0:1:5",
            "--boundary",
            "/tmp/b.txt",
        ],
        "must end in .csv or .json",
    );
}

// ---- rel-io: streamed boundary output ----

/// The boundary JSON streamed curve by curve is the whole-document JSON
/// (serde_json's pretty printer over the full value), byte for byte.
#[test]
fn streamed_boundary_files_equal_the_whole_documents() {
    use huntmap::boundary::Boundaries;
    use huntmap::grid::{Axis, Grid, Quantity};
    use huntmap::map::{map_grid, Backend, MapOptions};
    use huntmap::model::{Group, Units};
    let v = huntmap::vehicle::builtin();
    let grid = Grid::new(
        vec![
            Axis::parse("speed:5:250:60", "--x").unwrap(),
            Axis::parse("eps2:0.01:100:40:log", "--y").unwrap(),
            Axis::parse("g:0:1:3", "--z").unwrap(),
        ],
        vec![(Quantity::Kappa, 1.0)],
        Units::Imperial,
    )
    .unwrap();
    let groups = [Group::Lateral, Group::Yaw];
    let mut b = Boundaries::new(&v, &grid, &groups).unwrap();
    let opts = MapOptions {
        backend: Backend::Cpu,
        quiet: true,
        ..MapOptions::default()
    };
    map_grid(&v, &grid, &groups, &opts, |t| b.push_tile(t)).unwrap();
    assert!(b.curves.len() > 3, "{} curves", b.curves.len());
    let mut streamed = Vec::new();
    b.write_json("src", &mut streamed).unwrap();
    let whole = serde_json::to_string_pretty(&b.to_json("src")).unwrap();
    assert!(streamed == whole.as_bytes(), "streamed JSON differs");
}

// ---- issue 11 items 8-9 (rel-num): one damping law, -0 is 0 ----

fn refused_with(args: &[&str], want: &str) {
    let out = huntmap(args, &[]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
    let line = err
        .lines()
        .find(|l| l.starts_with("huntmap: error:"))
        .unwrap_or("");
    assert!(line.contains(want), "{args:?}: {err}");
}

#[test]
fn hysteretic_and_viscous_damping_are_not_mixed_on_the_command_line() {
    let mix = "mix hysteretic (g) and viscous (eta, c2) damping, which vehicle files refuse too";
    let s = ["map", "--x", "speed:5:250:4", "--backend", "cpu"];
    fn with<'a>(s: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        s.iter().copied().chain(extra.iter().copied()).collect()
    }
    refused_with(
        &with(&s, &["--fixed", "eta=0.1", "--fixed", "g=0.5"]),
        &format!("--fixed g=0.5 and --fixed eta=0.1 {mix}"),
    );
    refused_with(
        &with(&s, &["--y", "g:0:1:3", "--fixed", "eta=0.1"]),
        &format!("axis g and --fixed eta=0.1 {mix}"),
    );
    refused_with(
        &with(&s, &["--y", "eta:0:1:3", "--fixed", "g=0.5"]),
        &format!("--fixed g=0.5 and axis eta {mix}"),
    );
    let dir = tmpdir("mixdamp");
    let veh = dir.join("g05.toml");
    let text = std::fs::read_to_string("vehicles/wickens1965.toml")
        .unwrap()
        .replace("g = 0.0 ", "g = 0.5 ");
    std::fs::write(&veh, text).unwrap();
    let v = veh.to_str().unwrap();
    refused_with(
        &with(&s, &["--vehicle", v, "--fixed", "eta=0.1"]),
        &format!("the vehicle's g = 0.5 and --fixed eta=0.1 {mix}"),
    );
    // one law at a time is fine, g = 0 beside a damper included
    for extra in [
        &["--fixed", "eta=0.1", "--fixed", "g=0"][..],
        &["--vehicle", v, "--fixed", "eta=0.1", "--fixed", "g=0"][..],
        &["--y", "eta:0:1:3"][..],
    ] {
        let out = huntmap(&with(&s, extra), &[]);
        assert!(
            out.status.success(),
            "{extra:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn negative_zero_is_zero() {
    // eps2 = -0.0 passed `>= 0` and gave eps2~/eps2 = -inf
    let dir = tmpdir("negzero");
    let veh = dir.join("z.toml");
    let text = std::fs::read_to_string("vehicles/wickens1965.toml")
        .unwrap()
        .replace("eps2 = 0.06912 ", "eps2 = -0.0 ");
    assert!(text.contains("eps2 = -0.0"));
    std::fs::write(&veh, text).unwrap();
    let out = huntmap(&["report", "--vehicle", veh.to_str().unwrap()], &[]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        text.contains("eps2~/eps2 = inf") && !text.contains("-inf"),
        "{text}"
    );
    let a = huntmap::grid::Axis::parse("g:-0:1:3", "--y").unwrap();
    assert!(a.start.is_sign_positive() && a.value(0).is_sign_positive());
    let (_, x) = huntmap::grid::parse_fixed("eps2=-0").unwrap();
    assert!(x == 0.0 && x.is_sign_positive());
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn each_output_must_carry_the_extension_of_its_format() {
    // `--png a.svg` used to write PNG bytes under an SVG name (locus refused it)
    let d = tmpdir("extensions");
    let p = |n: &str| d.join(n).to_str().unwrap().to_string();
    let map = [
        "map",
        "--x",
        "speed:5:250:8",
        "--y",
        "eps2:0.01:100:8:log",
        "--backend",
        "cpu",
    ];
    for (flag, name, ext) in [
        ("--png", "a.svg", "png"),
        ("--svg", "a.png", "svg"),
        ("--field", "a.txt", "npy"),
        ("--field", "a", "npy"),
    ] {
        let mut args: Vec<String> = map.iter().map(|s| s.to_string()).collect();
        args.extend([flag.to_string(), p(name)]);
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        fails_with(
            &a,
            &format!("{flag} {}: the file must end in .{ext}", p(name)),
        );
        // a split run, which writes only its part file, refuses it before the work
        // too (split runs carry no SVG)
        if flag == "--svg" {
            continue;
        }
        let mut args = args.clone();
        if flag != "--field" {
            args.extend(["--field".to_string(), p("f.npy")]);
        }
        args.extend(["--tile".to_string(), "1/2".to_string()]);
        let a: Vec<&str> = args.iter().map(|s| s.as_str()).collect();
        fails_with(
            &a,
            &format!("{flag} {}: the file must end in .{ext}", p(name)),
        );
    }
    let mut a: Vec<String> = common::SMALL_DESIGN.iter().map(|s| s.to_string()).collect();
    a.extend(["--csv".to_string(), p("d.txt")]);
    let a: Vec<&str> = a.iter().map(|s| s.as_str()).collect();
    fails_with(&a, "--csv");
    fails_with(&a, "the file must end in .csv");
    // a general vehicle's split map likewise
    fails_with(
        &[
            "map",
            "--vehicle",
            "two-axle-wagon",
            "--x",
            "speed:10:60:4",
            "--y",
            "rear-lateral.stiffness:1e6:1e7:4:log",
            "--field",
            &p("g.npy"),
            "--png",
            &p("g.svg"),
            "--tile",
            "1/2",
        ],
        "the file must end in .png",
    );
    let names: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
    assert!(names.is_empty(), "{names:?}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_split_run_refuses_names_its_parts_cannot_carry_before_the_work() {
    // merge refused a control character and wrote a non-UTF-8 name as U+FFFD,
    // after every slab had been computed
    use std::os::unix::ffi::OsStrExt;
    let d = tmpdir("split-names");
    let tab = d.join("a\tb.npy");
    let bad = d.join(std::ffi::OsStr::from_bytes(b"\xff.npy"));
    // a one-axis split run with `extra` flags
    let split = |extra: &[&std::ffi::OsStr]| {
        common::command()
            .args([
                "map",
                "--x",
                "speed:5:250:8",
                "--backend",
                "cpu",
                "--tile",
                "1/2",
            ])
            .args(extra)
            .output()
            .unwrap()
    };
    let f = d.join("f.npy");
    let csv = d.join("b\u{1b}.csv");
    for (flags, flag, want) in [
        (
            vec!["--field".as_ref(), tab.as_os_str()],
            "--field",
            "with --tile a file name with a control character",
        ),
        (
            vec!["--field".as_ref(), bad.as_os_str()],
            "--field",
            "with --tile the file name must be UTF-8 text",
        ),
        (
            vec![
                "--field".as_ref(),
                f.as_os_str(),
                "--boundary".as_ref(),
                csv.as_os_str(),
            ],
            "--boundary",
            "with --tile a file name with a control character",
        ),
    ] {
        let o = split(&flags);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(1), "{e}");
        assert!(e.contains(flag) && e.contains(want), "{e}");
    }
    let names: Vec<_> = std::fs::read_dir(&d).unwrap().collect();
    assert!(names.is_empty(), "{names:?}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn an_output_under_a_file_says_that_the_directory_is_a_file() {
    // it said "directory FILE does not exist" although FILE exists
    let d = tmpdir("under-a-file");
    let f = d.join("afile");
    std::fs::write(&f, "keep").unwrap();
    let field = f.join("f.npy");
    let o = common::command()
        .args(["map", "--x", "speed:5:250:8", "--backend", "cpu", "--field"])
        .arg(&field)
        .output()
        .unwrap();
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(1), "{e}");
    assert!(
        e.contains(&format!("directory {} is not a directory", f.display())),
        "{e}"
    );
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "keep");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn axis_errors_name_what_was_typed() {
    for (args, says) in [
        // a count too large is not "not a whole number"
        (
            &["map", "--x", "speed:10:100:99999999999999999999"][..],
            "COUNT must be <= 1048576, got 99999999999999999999",
        ),
        // the locus names the END typed, not a speed between the ends
        (
            &["locus", "--speed", "1:1e12:4"],
            "--speed END: speed = 1000000000000 ft/s",
        ),
        // a vehicle of members takes `lin` as the 3 x 3 axes and the locus do
        (
            &[
                "map",
                "--vehicle",
                "two-axle-wagon",
                "--x",
                "speed:1:20:5:foo",
            ],
            "spacing `foo` must be `log` or `lin`",
        ),
    ] {
        let o = common::huntmap(args);
        let e = common::stderr(&o);
        assert!(
            !o.status.success() && e.contains(says) && e.lines().count() == 1,
            "{args:?}: {e}"
        );
    }
    let d = common::tmpdir("lin");
    let (a, b) = (d.join("a.npy"), d.join("b.npy"));
    for (spec, f) in [("speed:1:20:5:lin", &a), ("speed:1:20:5", &b)] {
        let o = common::huntmap(&[
            "map",
            "--vehicle",
            "two-axle-wagon",
            "--x",
            spec,
            "--quiet",
            "--field",
            f.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", common::stderr(&o));
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn log_axes_start_where_typed_and_a_one_axis_shape_reads_as_python_writes_it() {
    // exp(ln 1000) is 999.9999999999998: the design CSV's first stiffness was
    // that, the figures' boundary CSVs had eps2 = 0.010000000000000004
    let d = tmpdir("ends");
    let csv = d.join("d.csv");
    let o = common::huntmap(&[
        "design",
        "--quiet",
        "--backend",
        "cpu",
        "--vehicle",
        "wickens1965-imperial",
        "--stiffness",
        "k2:1000:100000:4:log",
        "--damping",
        "c2:0:500:3",
        "--speed",
        "speed:5:250:12",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&csv).unwrap();
    let ks: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap())
        .collect();
    assert_eq!(ks[0], "1000", "{text}");
    assert_eq!(ks[3], "100000", "{text}");
    for (spec, i, want) in [
        ("k2:1000:100000:4:log", 0, 1000.0),
        ("eps2:0.01:100:7:log", 0, 0.01),
    ] {
        let a = huntmap::grid::Axis::parse(spec, "--x").unwrap();
        assert_eq!(a.value(i), want, "{spec}");
    }
    let f = d.join("f.npy");
    let o = common::huntmap(&[
        "map",
        "--x",
        "speed:5:150:200",
        "--backend",
        "cpu",
        "--field",
        f.to_str().unwrap(),
    ]);
    assert!(
        common::stdout(&o).contains("(float32, shape (200,))"),
        "{}",
        common::stdout(&o)
    );
    let _ = std::fs::remove_dir_all(&d);
}
