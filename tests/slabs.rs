//! `--tile I/N` and `huntmap merge`: the merged files are the single run's, byte for
//! byte; incomplete or mixed sets of parts are refused.

mod common;

use std::path::{Path, PathBuf};

fn huntmap(args: &[String]) -> std::process::Output {
    common::huntmap(args)
}

/// A fresh temporary directory with `one/` and `split/` in it.
fn tmpdir(name: &str) -> PathBuf {
    common::split_tmpdir(name)
}

fn args(base: &[&str], dir: &Path, outs: &[&str], extra: &[String]) -> Vec<String> {
    common::output_args(base, dir, outs, extra)
}

fn split_and_merge(name: &str, base: &[&str], outs: &[&str], n: usize) {
    let d = tmpdir(name);
    let o = huntmap(&args(base, &d.join("one"), outs, &[]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut parts = Vec::new();
    // slabs run in any order, as a scheduler's array tasks do
    for i in (1..=n).rev() {
        let o = huntmap(&args(
            base,
            &d.join("split"),
            outs,
            &["--tile".into(), format!("{i}/{n}")],
        ));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        parts.push(
            d.join("split")
                .join(format!("{}.part-{i}-of-{n}", outs[0]))
                .display()
                .to_string(),
        );
    }
    // nothing but the parts before the merge
    assert_eq!(std::fs::read_dir(d.join("split")).unwrap().count(), n);
    let mut m = vec!["merge".to_string()];
    m.extend(parts.iter().cloned());
    let o = huntmap(&m);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in outs.iter().map(|s| s.to_string()).chain(
        outs.iter()
            .filter(|s| s.ends_with(".npy"))
            .map(|s| s.replace(".npy", ".json")),
    ) {
        let (a, b) = (
            std::fs::read(d.join("one").join(&f)).unwrap(),
            std::fs::read(d.join("split").join(&f)).unwrap(),
        );
        assert!(a == b, "{name}: {f} differs");
    }
    // an incomplete set, a doubled part, parts of another run
    let o = huntmap(&[m[0].clone(), parts[0].clone(), parts[1].clone()]);
    assert!(
        !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("is missing (have ")
    );
    let mut twice = m.clone();
    twice[1] = parts[2].clone();
    let o = huntmap(&twice);
    assert!(!o.status.success(), "a doubled part was accepted");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_split_two_axis_map_merges_to_the_same_bytes_across_slab_seams() {
    split_and_merge(
        "2d",
        &[
            "map",
            "--x",
            "speed:5:250:150",
            "--y",
            "eps2:0.01:100:97:log",
            "--fixed",
            "g=0.5",
            "--backend",
            "cpu",
            "--quiet",
        ],
        &["f.npy", "b.csv", "b.json", "p.png"],
        5,
    );
}

#[test]
fn a_split_three_axis_map_merges_to_the_same_bytes() {
    split_and_merge(
        "3d",
        &[
            "map",
            "--x",
            "speed:5:250:64",
            "--y",
            "eps2:0.01:100:40:log",
            "--z",
            "g:0:1:7",
            "--backend",
            "cpu",
            "--quiet",
        ],
        &["f.npy", "b.csv"],
        3,
    );
}

#[test]
fn parts_of_different_runs_and_bad_tiles_are_refused() {
    let d = tmpdir("mixed");
    let base = [
        "map",
        "--x",
        "speed:5:250:40",
        "--y",
        "eps2:0.01:100:20:log",
        "--backend",
        "cpu",
        "--quiet",
    ];
    let a = args(
        &base,
        &d.join("split"),
        &["f.npy"],
        &[
            "--tile".into(),
            "1/2".into(),
            "--fixed".into(),
            "g=0.5".into(),
        ],
    );
    let b = args(
        &base,
        &d.join("split"),
        &["f.npy"],
        &[
            "--tile".into(),
            "2/2".into(),
            "--fixed".into(),
            "g=0.4".into(),
        ],
    );
    assert!(huntmap(&a).status.success() && huntmap(&b).status.success());
    let p = |i: usize| {
        d.join("split")
            .join(format!("f.npy.part-{i}-of-2"))
            .display()
            .to_string()
    };
    let o = huntmap(&["merge".into(), p(1), p(2)]);
    assert!(
        !o.status.success()
            && String::from_utf8_lossy(&o.stderr).contains("belongs to another split run")
    );
    for bad in ["0/4", "5/4", "x/4", "3"] {
        let o = huntmap(&args(
            &base,
            &d.join("one"),
            &["f.npy"],
            &["--tile".into(), bad.into()],
        ));
        assert!(
            !o.status.success() && String::from_utf8_lossy(&o.stderr).contains("expected I/N"),
            "{bad}"
        );
    }
    let o = huntmap(&args(
        &base,
        &d.join("one"),
        &["f.npy"],
        &["--tile".into(), "1/21".into()],
    ));
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("only 20 rows"));
    std::fs::remove_dir_all(&d).ok();
}

// ---- rel-io: merge trusts nothing in a part; SI vehicles merge byte for byte ----

/// A two-axle SI wagon (issue #10: 1400 kg wheelsets, 20 t body, 0.5 MN/m,
/// 9 m wheelbase, 10 MN creep), whose groups come out with 17 significant
/// digits that a lossy JSON float parser rounds differently.
const WAGON_SI: &str = r#"name = "wagon"
units = "si"
g = 0.3
kappa = 1.0

[dimensional]
m = 1400.0
m_body = 20000.0
C = 700.0
C_body = 180000.0
k2 = 500000.0
h = 6.0
l = 0.75
r0 = 0.46
f = 10000000.0
f_lat = 10000000.0
W = 100000.0
R = 0.3
R_rail = 0.25
delta0 = 0.04
V0 = 30.0
"#;

#[test]
fn a_split_si_vehicle_merges_to_the_same_bytes() {
    let d = tmpdir("si");
    let veh = d.join("wagon.toml");
    std::fs::write(&veh, WAGON_SI).unwrap();
    let v = veh.display().to_string();
    split_and_merge(
        "si-run",
        &[
            "map",
            "--vehicle",
            &v,
            "--units",
            "si",
            "--x",
            "speed:1:60:48",
            "--y",
            "k2:1e4:1e7:40:log",
            "--backend",
            "cpu",
            "--quiet",
        ],
        &["c.npy", "c.csv", "c.json.b.json"],
        4,
    );
    std::fs::remove_dir_all(&d).ok();
}

/// A valid single part (1 of 1) of a small run in `d`, its bytes.
fn one_part(d: &Path) -> (PathBuf, Vec<u8>) {
    let f = d.join("f.npy");
    let o = huntmap(&[
        "map".into(),
        "--x".into(),
        "speed:5:250:12".into(),
        "--y".into(),
        "eps2:0.01:100:9:log".into(),
        "--fixed".into(),
        "g=0.5".into(),
        "--backend".into(),
        "cpu".into(),
        "--quiet".into(),
        "--field".into(),
        f.display().to_string(),
        "--tile".into(),
        "1/1".into(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let p = d.join("f.npy.part-1-of-1");
    let b = std::fs::read(&p).unwrap();
    (p, b)
}

/// Merging `bytes` as a part is refused with a one-line error containing `want`,
/// exit status 1 (not a panic), and nothing is written.
fn merge_refuses(d: &Path, bytes: &[u8], want: &str) {
    let p = d.join("f.npy.part-1-of-1");
    std::fs::write(&p, bytes).unwrap();
    let o = huntmap(&["merge".into(), p.display().to_string()]);
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{want}: {err}");
    assert!(err.contains(want), "expected {want:?}, got {err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert_eq!(
        std::fs::read_dir(d).unwrap().count(),
        1,
        "{want}: files left"
    );
}

fn split(b: &[u8]) -> (String, Vec<u8>) {
    let end = b.iter().position(|&c| c == b'\n').unwrap() + 1;
    (
        String::from_utf8(b[..end].to_vec()).unwrap(),
        b[end..].to_vec(),
    )
}

fn with_header(header: &str, rest: &[u8]) -> Vec<u8> {
    let mut v = header.as_bytes().to_vec();
    v.extend_from_slice(rest);
    v
}

#[test]
fn merge_validates_a_part_as_a_command_line_is_validated() {
    let d = tmpdir("validate");
    let d = d.join("one");
    let (_, good) = one_part(&d);
    let (h, rest) = split(&good);
    assert!(h.contains("\"count\":12"), "{h}");
    // an axis count of 0 panicked (divide by zero)
    merge_refuses(
        &d,
        &with_header(&h.replacen("\"count\":12", "\"count\":0", 1), &rest),
        "COUNT must be >= 2",
    );
    // speed 0, start > end, a log axis through zero
    merge_refuses(
        &d,
        &with_header(&h.replacen("\"start\":5.0", "\"start\":0.0", 1), &rest),
        "speed must be > 0",
    );
    merge_refuses(
        &d,
        &with_header(&h.replacen("\"start\":5.0", "\"start\":300.0", 1), &rest),
        "must be below END",
    );
    merge_refuses(
        &d,
        &with_header(&h.replacen("\"start\":0.01", "\"start\":-1.0", 1), &rest),
        "must be >= 0",
    );
    // a vehicle with g < 0 or rho <= 0
    merge_refuses(
        &d,
        &with_header(&h.replacen("\"g\":0.0", "\"g\":-1.0", 1), &rest),
        "field `g`: must be >= 0",
    );
    let rho = h.find("\"rho\":").unwrap();
    let end = rho + h[rho..].find(',').unwrap();
    merge_refuses(
        &d,
        &with_header(&format!("{}\"rho\":0.0{}", &h[..rho], &h[end..]), &rest),
        "non-dimensional group rho",
    );
    // output paths in the header: absolute, or with a directory
    for evil in ["/tmp/huntmap-evil.npy", "../evil.npy", "sub/evil.npy"] {
        merge_refuses(
            &d,
            &with_header(
                &h.replacen("\"field\":\"f.npy\"", &format!("\"field\":\"{evil}\""), 1),
                &rest,
            ),
            "by file name only",
        );
    }
    assert!(!Path::new("/tmp/huntmap-evil.npy").exists());
    // an older format
    merge_refuses(
        &d,
        &with_header(&h.replacen("huntmap-part-2", "huntmap-part-1", 1), &rest),
        "is not huntmap-part-2",
    );
    std::fs::remove_dir_all(d.parent().unwrap()).ok();
}

#[test]
fn merge_detects_damaged_data_trailing_garbage_and_files_that_are_not_parts() {
    let d = tmpdir("damage");
    let d = d.join("one");
    let (p, good) = one_part(&d);
    let (h, rest) = split(&good);
    // random bytes in the rows
    let mut flipped = good.clone();
    flipped[h.len() + 100] ^= 0x5a;
    merge_refuses(&d, &flipped, "do not match their checksum");
    // NaN in the rows with the checksum recomputed: the value check catches it
    let trailer_at = good
        .windows(10)
        .rposition(|w| w == b"{\"backend\"")
        .unwrap();
    let mut nan = good[..trailer_at].to_vec();
    nan[h.len() + 8..h.len() + 12].copy_from_slice(&f32::NAN.to_le_bytes());
    let trailer = String::from_utf8(good[trailer_at..].to_vec()).unwrap();
    let sum = huntmap::slab::checksum_hex(&nan[h.len()..]);
    let k = trailer.find("\"checksum_fnv1a64\":\"").unwrap() + 20;
    nan.extend_from_slice(format!("{}{sum}{}", &trailer[..k], &trailer[k + 16..]).as_bytes());
    merge_refuses(&d, &nan, "non-finite value");
    // trailing garbage, truncation
    let mut tail = good.clone();
    tail.extend_from_slice(b"garbage");
    merge_refuses(&d, &tail, "data after its last line");
    merge_refuses(&d, &good[..good.len() - 300], "truncated");
    let _ = rest;
    // an .npy given as a part, and a header with no line end
    let mut npy = b"\x93NUMPY\x01\x00v\x00{'descr': '<f4'}\n".to_vec();
    npy.extend_from_slice(&[0u8; 64]);
    merge_refuses(&d, &npy, "not a huntmap part file");
    merge_refuses(&d, &vec![b'{'; 3 << 20], "no line end in its first MiB");
    // /dev/zero: refused at once, not read until memory runs out
    let t0 = std::time::Instant::now();
    let o = huntmap(&["merge".into(), "/dev/zero".into()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("part file /dev/zero"), "{err}");
    assert!(t0.elapsed().as_secs() < 10);
    // the untouched part still merges, beside itself or where --dir says
    std::fs::write(&p, &good).unwrap();
    let out = d.join("out");
    // a --dir that does not exist is named by its flag (it read "--field
    // out/f.npy: directory out does not exist", a flag merge has not)
    let o = huntmap(&[
        "merge".into(),
        p.display().to_string(),
        "--dir".into(),
        out.display().to_string(),
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains(&format!("--dir {}: does not exist", out.display()))
            && !err.contains("--field"),
        "{err}"
    );
    std::fs::create_dir_all(&out).unwrap();
    let o = huntmap(&[
        "merge".into(),
        p.display().to_string(),
        "--dir".into(),
        out.display().to_string(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("f.npy").is_file() && out.join("f.json").is_file());
    std::fs::remove_dir_all(d.parent().unwrap()).ok();
}

#[test]
fn report_reads_at_most_a_bounded_vehicle_file() {
    let t0 = std::time::Instant::now();
    let o = huntmap(&["report".into(), "--vehicle".into(), "/dev/zero".into()]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("vehicle file /dev/zero: is larger than 16 MiB"),
        "{err}"
    );
    assert!(t0.elapsed().as_secs() < 20);
}

/// A part's rows are the kernel's output points as the shader lays them out:
/// per grid row, per group, per x, the four f32 (largest growth rate, its
/// frequency, body and wheelset growth rate) little-endian. Checked value by
/// value against the f64 reference at every point (an independent
/// computation, not the kernel), and bit for bit against the library's tiles.
#[test]
fn a_parts_rows_are_the_kernel_points_row_by_row_and_group_by_group() {
    use huntmap::grid::{Axis, Grid, Quantity};
    use huntmap::map::{map_grid, reference_point, Backend, MapOptions};
    use huntmap::model::{Group, Param, Units};
    let d = tmpdir("layout");
    let (_, b) = one_part(&d);
    let (_, rest) = split(&b);
    let (nx, ny, groups) = (12, 9, [Group::Lateral, Group::Yaw]);
    // 16 bytes per point and group, then the trailer line
    let n = ny * groups.len() * nx * 16;
    let (rows, trailer) = rest.split_at(n);
    assert!(
        trailer.starts_with(b"{\"backend\":") && trailer.ends_with(b"}\n"),
        "{}",
        String::from_utf8_lossy(trailer)
    );
    let f = |k: usize| f32::from_le_bytes(rows[4 * k..4 * k + 4].try_into().unwrap());
    let v = huntmap::vehicle::builtin();
    let grid = Grid::new(
        vec![
            Axis::parse("speed:5:250:12", "--x").unwrap(),
            Axis::parse("eps2:0.01:100:9:log", "--y").unwrap(),
        ],
        vec![(Quantity::G, 0.5)],
        Units::Imperial,
    )
    .unwrap();
    let (xs, ys) = (
        grid.model_values(0, &v).unwrap(),
        grid.model_values(1, &v).unwrap(),
    );
    for iy in 0..ny {
        for (s, g) in groups.iter().enumerate() {
            let base = grid.base_params(&v, *g).unwrap();
            for ix in 0..nx {
                let p = base.with(Param::Speed, xs[ix]).with(Param::Eps2, ys[iy]);
                let want = reference_point(&p).unwrap();
                let k = ((iy * groups.len() + s) * nx + ix) * 4;
                let scale = want.growth.hypot(want.frequency).max(1.0);
                assert!(
                    (f(k) - want.growth).abs() <= 1e-6 * scale,
                    "growth at {ix},{iy},{g:?}"
                );
                assert!(
                    (f(k + 1) - want.frequency).abs() <= 1e-6 * scale,
                    "frequency"
                );
                for (got, w) in [(f(k + 2), want.body), (f(k + 3), want.wheelset)] {
                    assert_eq!(
                        got == -3.0e38,
                        w == -3.0e38,
                        "constituent present at {ix},{iy}"
                    );
                    if w != -3.0e38 {
                        assert!((got - w).abs() <= 1e-6 * scale, "constituent at {ix},{iy}");
                    }
                }
            }
        }
    }
    // the library's tiles hold the same values, read through the accessors
    let opts = MapOptions {
        backend: Backend::Cpu,
        quiet: true,
        ..MapOptions::default()
    };
    map_grid(&v, &grid, &groups, &opts, |t| {
        for r in 0..t.rows {
            for s in 0..groups.len() {
                for (ix, o) in t.row(s, r).iter().enumerate() {
                    let k = (((t.row0 + r) * groups.len() + s) * nx + ix) * 4;
                    assert_eq!(o.to_array(), [f(k), f(k + 1), f(k + 2), f(k + 3)]);
                    assert_eq!(o, t.value(s, r, ix));
                    assert_eq!(o, t.at(s, r * nx + ix));
                }
            }
        }
        Ok(())
    })
    .unwrap();
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn merge_refuses_a_trailer_count_its_rows_cannot_hold() {
    // the trailer is outside the rows' checksum; its counts are bounded by the
    // part's rows (9 rows of 12 points, 2 groups) before any output is begun
    let d = tmpdir("trailer");
    let d = d.join("one");
    let (p, good) = one_part(&d);
    let at = good
        .windows(10)
        .rposition(|w| w == b"{\"backend\"")
        .unwrap();
    let trailer: serde_json::Value = serde_json::from_slice(&good[at..]).unwrap();
    assert_eq!(trailer["points"], 108);
    let with = |key: &str, to: serde_json::Value| {
        let mut t = trailer.clone();
        t[key] = to;
        let mut b = good[..at].to_vec();
        b.extend_from_slice(serde_json::to_string(&t).unwrap().as_bytes());
        b.push(b'\n');
        b
    };
    let p_ = p.display();
    for (key, to, want) in [
        (
            "recomputed_points",
            217.into(),
            "recomputed_points` is not a count of its points",
        ),
        (
            "recomputed_points",
            "3".into(),
            "recomputed_points` is not a count of its points",
        ),
        (
            "gpu_tiles_failed",
            10.into(),
            "gpu_tiles_failed` is not a count of its tiles",
        ),
        (
            "gpu_tiles_failed",
            (-1).into(),
            "gpu_tiles_failed` is not a count of its tiles",
        ),
        ("backend", 5.into(), "backend` is not a string"),
    ] {
        merge_refuses(&d, &with(key, to), &format!("part file {p_}: its `{want}"));
    }
    // counts the rows can hold are the merged run's (the rows do not say which
    // points were recomputed)
    std::fs::write(&p, with("recomputed_points", 216.into())).unwrap();
    let o = huntmap(&["merge".into(), p.display().to_string()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = common::stdout(&o);
    assert!(
        out.contains("216 point(s) recomputed with the f64 reference"),
        "{out}"
    );
    std::fs::remove_dir_all(d.parent().unwrap()).ok();
}

#[test]
fn a_split_run_refuses_outputs_its_merge_could_not_write_before_any_work() {
    // each slab passed and wrote its part, and only merge found that two
    // outputs were one file: the whole array's compute was lost
    let d = tmpdir("split-outputs");
    let s = d.join("split");
    std::fs::create_dir_all(s.join("sub")).unwrap();
    let p = |n: &str| s.join(n).to_str().unwrap().to_string();
    let vehicle = s.join("v.toml");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("vehicles/two-axle-wagon.toml"),
        &vehicle,
    )
    .unwrap();
    #[cfg(unix)]
    std::os::unix::fs::symlink(&vehicle, s.join("vl.npy")).unwrap();
    let three = ["map", "--x", "speed:5:250:9", "--y", "eps2:0.01:100:7:log"];
    let members = [
        "map",
        "--vehicle",
        vehicle.to_str().unwrap(),
        "--x",
        "speed:20:150:9",
        "--y",
        "*lateral.stiffness:1e5:1e7:7:log",
    ];
    let mut cases: Vec<(Vec<String>, &str)> = Vec::new();
    for base in [&three[..], &members[..]] {
        let with = |outs: &[String]| -> Vec<String> {
            let mut a: Vec<String> = base.iter().map(|x| x.to_string()).collect();
            a.extend(outs.iter().cloned());
            a.extend(["--backend", "cpu", "--quiet", "--tile", "1/2"].map(String::from));
            a
        };
        // the sidecar of the field and a boundary file
        cases.push((
            with(&[
                "--field".into(),
                p("f.npy"),
                "--boundary".into(),
                p("f.json"),
            ]),
            "merge writes both beside the parts as",
        ));
        // two boundary files of one name in two directories: merge writes
        // its outputs by file name beside the parts
        cases.push((
            with(&[
                "--field".into(),
                p("g.npy"),
                "--boundary".into(),
                p("sub/b.csv"),
                "--boundary".into(),
                p("b.csv"),
            ]),
            "merge writes both beside the parts as",
        ));
        // a field through a link to the vehicle file (the built-in vehicle of
        // the 3 x 3 model has no file)
        #[cfg(unix)]
        if base.contains(&"--vehicle") {
            cases.push((
                with(&["--field".into(), p("vl.npy")]),
                "refusing to overwrite an input",
            ));
        }
    }
    for (a, want) in cases {
        let o = huntmap(&a);
        let e = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!o.status.success() && e.contains(want), "{a:?}: {e}");
    }
    // no part was written
    let parts: Vec<_> = std::fs::read_dir(&s)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".part-"))
        .map(|e| e.file_name())
        .collect();
    assert!(parts.is_empty(), "{parts:?}");
    assert!(std::fs::read_link(s.join("vl.npy")).is_ok());
    // what merge meets is checked where it writes: beside the parts. A
    // directory at the merged boundary's path is refused though the path typed
    // is in another directory, and a typed directory that does not exist is
    // no obstacle (merge never writes there)
    std::fs::create_dir_all(s.join("b.csv")).unwrap();
    let three = |outs: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = three.iter().map(|x| x.to_string()).collect();
        for (flag, p) in [("--field", outs[0]), ("--boundary", outs[1])] {
            a.push(flag.into());
            a.push(s.join(p).to_str().unwrap().to_string());
        }
        a.extend(["--backend", "cpu", "--quiet", "--tile", "1/2"].map(String::from));
        a
    };
    let o = huntmap(&three(&["h.npy", "sub/b.csv"]));
    let e = String::from_utf8_lossy(&o.stderr).to_string();
    assert!(
        !o.status.success()
            && e.contains("b.csv, merged beside the parts as ")
            && e.contains("is a directory"),
        "{e}"
    );
    let o = huntmap(&three(&["k.npy", "nowhere/k.csv"]));
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(s.join("k.npy.part-1-of-2").is_file());
    let _ = std::fs::remove_dir_all(&d);
}

#[test]
fn a_part_replaced_between_its_header_and_its_rows_is_refused() {
    // merge reads every header first and opens each part again for its rows:
    // a file renamed onto a part's path meanwhile (another run's part, its
    // header as long) was merged under the first file's request
    let d = tmpdir("swapped-part");
    let s = d.join("split");
    for dir in ["a", "b"] {
        std::fs::create_dir_all(s.join(dir)).unwrap();
    }
    for (g, dir) in [("0.5", "a"), ("0.6", "b")] {
        for i in 1..=2 {
            let o = huntmap(&args(
                &[
                    "map",
                    "--x",
                    "speed:5:250:16",
                    "--y",
                    "eps2:0.01:100:8:log",
                    "--backend",
                    "cpu",
                    "--quiet",
                ],
                &s.join(dir),
                &["f.npy"],
                &[
                    "--fixed".into(),
                    format!("g={g}"),
                    "--tile".into(),
                    format!("{i}/2"),
                ],
            ));
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
    }
    let part = |dir: &str, i: usize| s.join(dir).join(format!("f.npy.part-{i}-of-2"));
    let a = [part("a", 1), part("a", 2)];
    let opened = huntmap::run::part::open_headers(&a).unwrap();
    std::fs::rename(part("b", 2), part("a", 2)).unwrap();
    let e = match huntmap::run::part::open_map_parts(opened) {
        Ok(_) => panic!("merged a replaced part"),
        Err(e) => e.to_string(),
    };
    assert!(e.contains("changed while it was merged"), "{e}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn merge_holds_one_part_open_at_a_time() {
    // every part was held open from its header to the end of the merge: with
    // the common limit of 1024 open files, a split of 1000 or more could not
    // be merged ("Too many open files"); here 60 parts under a limit of 40
    let d = tmpdir("many-parts");
    let s = d.join("split");
    let n = 60;
    let mut parts = Vec::new();
    for i in 1..=n {
        let o = huntmap(&args(
            &[
                "map",
                "--x",
                "speed:5:250:3",
                "--y",
                "eps2:0.01:100:60:log",
                "--backend",
                "cpu",
                "--quiet",
            ],
            &s,
            &["f.npy"],
            &["--tile".into(), format!("{i}/{n}")],
        ));
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        parts.push(format!("f.npy.part-{i}-of-{n}"));
    }
    let o = std::process::Command::new("bash")
        .current_dir(&s)
        .arg("-c")
        .arg(format!(
            "ulimit -n 40 && exec \"$0\" merge {}",
            parts.join(" ")
        ))
        .arg(common::exe())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(s.join("f.npy").is_file() && s.join("f.json").is_file());
    std::fs::remove_dir_all(&d).ok();
}
