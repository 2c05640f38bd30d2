//! `--tile I/N` and `huntmap merge` for vehicles of members and elements (issue
//! #13 item 3): the merged field, sidecar, picture and boundary files are the
//! single run's, byte for byte; incomplete, doubled and mixed sets of parts are
//! refused with one line naming the problem, exit status 1 and nothing written;
//! `--group` and `--layers` (3 x 3 concepts) are refused for these vehicles.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

fn huntmap(args: &[String]) -> Output {
    common::huntmap(args)
}

fn err(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// A fresh temporary directory with `one/` and `split/` in it.
fn tmpdir(name: &str) -> PathBuf {
    common::split_tmpdir(name)
}

fn strings(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// `base` with each output of `outs` in `dir` under its flag (by extension).
fn args(base: &[&str], dir: &Path, outs: &[&str], extra: &[String]) -> Vec<String> {
    common::output_args(base, dir, outs, extra)
}

/// The part of slab i of n of a run whose first output is `first`, in `dir`.
fn part(dir: &Path, first: &str, i: usize, n: usize) -> String {
    dir.join(format!("{first}.part-{i}-of-{n}"))
        .display()
        .to_string()
}

/// Merges `parts` (as named), which must succeed.
fn merged(parts: &[String]) -> Output {
    let mut m = vec!["merge".to_string()];
    m.extend(parts.iter().cloned());
    let o = huntmap(&m);
    assert!(o.status.success(), "{}", err(&o));
    o
}

/// The run `o` failed with exit status 1 and one line containing `want`.
fn refused(o: &Output, want: &str) {
    let e = err(o);
    assert_eq!(o.status.code(), Some(1), "{want}: {e}");
    assert!(e.contains(want), "expected {want:?}, got {e}");
    assert_eq!(e.trim().lines().count(), 1, "{e}");
}

/// A JSON file.
fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).unwrap()).unwrap()
}

/// Where the rows of part `b` begin (after its header line).
fn rows_at(b: &[u8]) -> usize {
    b.iter().position(|&c| c == b'\n').unwrap() + 1
}

/// The header line of part `b`, as text.
fn header_text(b: &[u8]) -> String {
    String::from_utf8(b[..rows_at(b)].to_vec()).unwrap()
}

/// Part `good` with its header's request edited by `edit`.
fn with_request(good: &[u8], edit: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let end = rows_at(good);
    let mut head: serde_json::Value = serde_json::from_slice(&good[..end]).unwrap();
    edit(&mut head["request"]);
    let mut b = serde_json::to_string(&head).unwrap().into_bytes();
    b.push(b'\n');
    b.extend_from_slice(&good[end..]);
    b
}

/// Runs `base` whole into `one/`, as `n` slabs (in reverse order, as a
/// scheduler's array tasks may) into `split/`, merges the parts there, and
/// checks that every output and the field's sidecar are the same bytes.
/// Returns the directory and the parts.
fn split_and_merge(name: &str, base: &[&str], outs: &[&str], n: usize) -> (PathBuf, Vec<String>) {
    let d = tmpdir(name);
    let o = huntmap(&args(base, &d.join("one"), outs, &[]));
    assert!(o.status.success(), "{}", err(&o));
    let mut parts = Vec::new();
    for i in (1..=n).rev() {
        let o = huntmap(&args(
            base,
            &d.join("split"),
            outs,
            &["--tile".into(), format!("{i}/{n}")],
        ));
        assert!(o.status.success(), "{}", err(&o));
        let p = part(&d.join("split"), outs[0], i, n);
        assert!(
            common::stdout(&o).contains(&format!("slab {i} of {n}: ")),
            "{}",
            common::stdout(&o)
        );
        assert!(common::stdout(&o).contains(&p), "{}", common::stdout(&o));
        parts.push(p);
    }
    // nothing but the parts before the merge
    assert_eq!(std::fs::read_dir(d.join("split")).unwrap().count(), n);
    let o = merged(&parts);
    assert!(
        common::stdout(&o).starts_with(&format!("merged {n} parts: ")),
        "{}",
        common::stdout(&o)
    );
    let files: Vec<String> = outs
        .iter()
        .map(|s| s.to_string())
        .chain(
            outs.iter()
                .filter(|s| s.ends_with(".npy"))
                .map(|s| s.replace(".npy", ".json")),
        )
        .collect();
    for f in &files {
        let (a, b) = (
            std::fs::read(d.join("one").join(f)).unwrap(),
            std::fs::read(d.join("split").join(f)).unwrap(),
        );
        assert!(!a.is_empty(), "{name}: {f} is empty");
        assert!(a == b, "{name}: {f} differs");
    }
    // the parts and the outputs, nothing else
    assert_eq!(
        std::fs::read_dir(d.join("split")).unwrap().count(),
        n + files.len()
    );
    (d, parts)
}

const WAGON: [&str; 13] = [
    "map",
    "--vehicle",
    "two-axle-wagon",
    "--units",
    "si",
    "--x",
    "speed:20:150:40",
    "--y",
    "*-longitudinal.stiffness:1e5:1e8:31:log",
    "--backend",
    "cpu",
    "--quiet",
    "--color",
];

/// [`WAGON`] coloured by regions.
fn wagon() -> Vec<&'static str> {
    let mut base = WAGON.to_vec();
    base.push("regions");
    base
}

/// The single part (slab 1 of 1) of [`wagon`] with `extra` flags, as
/// `f.npy.part-1-of-1` in `split/` of a fresh directory `name`: the
/// directory, `split/`, the part and its bytes.
fn wagon_part(name: &str, extra: &[&str]) -> (PathBuf, PathBuf, String, Vec<u8>) {
    let d = tmpdir(name);
    let s = d.join("split");
    let p = slab(&wagon(), &s, "f.npy", 1, 1, extra);
    let good = std::fs::read(&p).unwrap();
    (d, s, p, good)
}

/// A bogie vehicle's map in f32 (which leaves points to the f64 reference).
const BOGIE: [&str; 14] = [
    "map",
    "--vehicle",
    "bogie-vehicle",
    "--units",
    "si",
    "--x",
    "speed:20:150:32",
    "--y",
    "*primary-longitudinal.stiffness:1e5:1e8:20:log",
    "--backend",
    "cpu",
    "--precision",
    "f32",
    "--quiet",
];

/// A wagon's map of one axis: one row.
const ONE_AXIS: [&str; 10] = [
    "map",
    "--vehicle",
    "two-axle-wagon",
    "--units",
    "si",
    "--x",
    "speed:20:300:60",
    "--backend",
    "cpu",
    "--quiet",
];

#[test]
fn a_split_two_axis_map_of_a_wagon_merges_to_the_same_bytes_two_and_three_ways() {
    // 31 rows: 15 + 16, and 10 + 10 + 11
    let base = wagon();
    for n in [2, 3] {
        let (d, _) = split_and_merge(
            &format!("wagon-{n}"),
            &base,
            &["f.npy", "b.csv", "b.json", "p.png"],
            n,
        );
        // the field is the map's: 31 x 40 points, unstable somewhere and not everywhere
        let (shape, v) = common::read_npy(&d.join("split/f.npy"));
        assert_eq!(shape, vec![31, 40]);
        assert!(v.iter().any(|&g| g > 0.0) && v.iter().any(|&g| g < 0.0));
        let side = read_json(&d.join("split/f.json"));
        assert_eq!(side["points"], 31 * 40);
        assert_eq!(
            side["unstable_points"].as_u64().unwrap(),
            v.iter().filter(|&&g| g > 0.0).count() as u64
        );
        // the boundary crosses the map: one refined vertex per crossed edge at least
        let csv = std::fs::read_to_string(d.join("split/b.csv")).unwrap();
        assert!(csv.lines().count() > 20, "{csv}");
        std::fs::remove_dir_all(&d).ok();
    }
}

#[test]
fn a_split_bogie_vehicle_map_in_f32_merges_its_recomputed_counts_and_picture_options() {
    // the f32 kernel leaves points near the boundary to the f64 reference: the
    // sidecar's count of them is the sum over the slabs; the growth colouring and
    // km/h axis are carried by the parts
    let mut base = BOGIE.to_vec();
    base.extend(["--color", "growth", "--speed-unit", "km/h"]);
    let (d, _) = split_and_merge("bogie", &base, &["bv.npy", "bv.csv", "bv.png"], 3);
    let side = read_json(&d.join("split/bv.json"));
    assert!(side["recomputed_points"].as_u64().unwrap() > 0, "{side}");
    assert_eq!(side["backend"], "cpu-f32 kernel");
    // the picture is not the default one (regions, native units)
    let o = huntmap(&args(&BOGIE, &d, &["plain.png"], &[]));
    assert!(o.status.success(), "{}", err(&o));
    assert!(
        std::fs::read(d.join("plain.png")).unwrap()
            != std::fs::read(d.join("split/bv.png")).unwrap()
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_split_three_axis_map_merges_to_the_same_bytes_across_z_slices() {
    // 12 x 5 = 60 rows in 7 slabs: seams inside and between z slices
    let (d, _) = split_and_merge(
        "3d",
        &[
            "map",
            "--vehicle",
            "two-axle-wagon",
            "--units",
            "si",
            "--x",
            "speed:20:150:24",
            "--y",
            "*-longitudinal.stiffness:1e5:1e8:12:log",
            "--z",
            "*-lateral.stiffness:1e5:1e7:5:log",
            "--backend",
            "cpu",
            "--quiet",
        ],
        &["w.npy", "w.csv", "wb.json"],
        7,
    );
    let (shape, _) = common::read_npy(&d.join("split/w.npy"));
    assert_eq!(shape, vec![5, 12, 24]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_one_axis_map_is_one_row_its_single_part_merges_to_the_critical_speeds() {
    let (d, _) = split_and_merge("1d", &ONE_AXIS, &["c.csv", "c.json"], 1);
    let csv = std::fs::read_to_string(d.join("split/c.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "{csv}");
    // one row cannot be split two ways
    let o = huntmap(&args(
        &ONE_AXIS,
        &d,
        &["x.csv"],
        &["--tile".into(), "1/2".into()],
    ));
    refused(
        &o,
        "a one-axis grid is one row: split runs divide the rows of --y",
    );
    assert!(!d.join("x.csv.part-1-of-2").exists());
    std::fs::remove_dir_all(&d).ok();
}

/// Merging `parts` fails with exit status 1, one line containing `want`, and
/// leaves `dir` as it was.
fn merge_refused(parts: &[String], dir: &Path, want: &str) {
    let before = std::fs::read_dir(dir).unwrap().count();
    let mut m = vec!["merge".to_string()];
    m.extend(parts.iter().cloned());
    refused(&huntmap(&m), want);
    assert_eq!(
        std::fs::read_dir(dir).unwrap().count(),
        before,
        "{want}: files written"
    );
}

/// Slab `i` of `n` of the wagon map of `base` with `extra` flags into `dir`.
fn slab(base: &[&str], dir: &Path, first: &str, i: usize, n: usize, extra: &[&str]) -> String {
    let mut e = strings(extra);
    e.extend(["--tile".into(), format!("{i}/{n}")]);
    let o = huntmap(&args(base, dir, &[first], &e));
    assert!(o.status.success(), "{}", err(&o));
    part(dir, first, i, n)
}

#[test]
fn missing_doubled_and_mixed_parts_are_refused_with_one_line_and_nothing_written() {
    let d = tmpdir("refusals");
    let s = d.join("split");
    let base = wagon();
    let p: Vec<String> = (1..=3)
        .map(|i| slab(&base, &s, "f.npy", i, 3, &[]))
        .collect();
    // a missing part: the middle one, the last one
    merge_refused(
        &[p[0].clone(), p[2].clone()],
        &s,
        "merge: slab 2 of 3 is missing (have 1, 3)",
    );
    merge_refused(
        &[p[0].clone(), p[1].clone()],
        &s,
        "merge: 2 of 3 parts given",
    );
    // a doubled part
    merge_refused(
        &[p[0].clone(), p[1].clone(), p[1].clone()],
        &s,
        "merge: slab 2 of 3 is given twice (have 1, 2, 2)",
    );
    // slab 2 of another grid (40 rows, not 31) and of another vehicle
    let g = d.join("grid");
    std::fs::create_dir_all(&g).unwrap();
    let mut other = base.clone();
    other[8] = "*-longitudinal.stiffness:1e5:1e8:40:log";
    let q = slab(&other, &g, "f.npy", 2, 3, &[]);
    std::fs::copy(&q, s.join("other-grid.part")).unwrap();
    merge_refused(
        &[
            p[0].clone(),
            s.join("other-grid.part").display().to_string(),
            p[2].clone(),
        ],
        &s,
        "belongs to another split run than the first part",
    );
    std::fs::remove_file(s.join("other-grid.part")).unwrap();
    let v = d.join("v");
    std::fs::create_dir_all(&v).unwrap();
    let text = huntmap_builtin_text("two-axle-wagon");
    let changed = text.replacen("mass = 10000.0", "mass = 12000.0", 1);
    assert_ne!(text, changed);
    std::fs::write(v.join("wagon.toml"), &changed).unwrap();
    let mut veh = base.clone();
    let vpath = v.join("wagon.toml").display().to_string();
    veh[2] = &vpath;
    let q = slab(&veh, &v, "f.npy", 3, 3, &[]);
    merge_refused(
        &[p[0].clone(), p[1].clone(), q],
        &s,
        "belongs to another split run than the first part",
    );
    // a part of the 3 x 3 model among them
    let t = d.join("three");
    std::fs::create_dir_all(&t).unwrap();
    merge_refused(
        &[p[0].clone(), slab_3x3(&t, 2), p[2].clone()],
        &s,
        "is a part of a map of the 3 x 3 model, the first part one of a map of a vehicle of members and elements: they belong to different split runs",
    );
    // the same the other way round (the 3 x 3 part is slab 1)
    merge_refused(
        &[slab_3x3(&t, 1), p[1].clone(), p[2].clone()],
        &s,
        "is a part of a map of a vehicle of members and elements, the first part one of a map of the 3 x 3 model",
    );
    // and the full set still merges
    merged(&p);
    std::fs::remove_dir_all(&d).ok();
}

/// Slab `i` of 3 of a 3 x 3 model's map of 31 rows into `dir`; its part.
fn slab_3x3(dir: &Path, i: usize) -> String {
    let o = huntmap(&strings(&[
        "map",
        "--x",
        "speed:5:250:40",
        "--y",
        "eps2:0.01:100:31:log",
        "--backend",
        "cpu",
        "--quiet",
        "--field",
        &dir.join("f.npy").display().to_string(),
        "--tile",
        &format!("{i}/3"),
    ]));
    assert!(o.status.success(), "{}", err(&o));
    part(dir, "f.npy", i, 3)
}

/// The text of a built-in vehicle file, from the repository's `vehicles/`.
fn huntmap_builtin_text(name: &str) -> String {
    std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("vehicles")
            .join(format!("{name}.toml")),
    )
    .unwrap()
}

#[test]
fn the_part_carries_the_vehicle_file_so_merge_reads_none() {
    // the vehicle file changed (or gone) after the slabs ran: the merge is the
    // single run's of the file as it was
    let d = tmpdir("embedded");
    let veh = d.join("wagon.toml");
    std::fs::write(&veh, huntmap_builtin_text("two-axle-wagon")).unwrap();
    let vpath = veh.display().to_string();
    let mut base = WAGON.to_vec();
    base[2] = &vpath;
    base.push("growth");
    let one = d.join("one");
    let o = huntmap(&args(&base, &one, &["f.npy", "b.json"], &[]));
    assert!(o.status.success(), "{}", err(&o));
    let s = d.join("split");
    let p: Vec<String> = (1..=2)
        .map(|i| {
            let mut e = strings(&["--boundary"]);
            e.push(s.join("b.json").display().to_string());
            let mut a = args(&base, &s, &["f.npy"], &e);
            a.extend(["--tile".into(), format!("{i}/2")]);
            let o = huntmap(&a);
            assert!(o.status.success(), "{}", err(&o));
            part(&s, "f.npy", i, 2)
        })
        .collect();
    std::fs::write(&veh, "name = \"not a vehicle any more\"\n").unwrap();
    merged(&p);
    for f in ["f.npy", "f.json", "b.json"] {
        assert!(
            std::fs::read(one.join(f)).unwrap() == std::fs::read(s.join(f)).unwrap(),
            "{f} differs"
        );
    }
    // the boundary JSON names the vehicle as the split run was given it
    let b = std::fs::read_to_string(s.join("b.json")).unwrap();
    assert!(b.contains(&vpath), "{b}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn merge_checks_a_general_part_as_a_command_line_and_a_vehicle_file_are_checked() {
    let (d, s, p, good) = wagon_part("validate", &[]);
    let end = rows_at(&good);
    let head = header_text(&good);
    let rest = good[end..].to_vec();
    let with = |from: &str, to: &str, want: &str| {
        assert!(head.contains(from), "{from} not in {head}");
        let mut b = head.replacen(from, to, 1).into_bytes();
        b.extend_from_slice(&rest);
        std::fs::write(&p, &b).unwrap();
        merge_refused(std::slice::from_ref(&p), &s, want);
    };
    // an axis count the command line refuses
    with(
        "\"speed:20:150:40\"",
        "\"speed:20:150:1\"",
        "COUNT must be an integer from 2 to 65536",
    );
    // a vehicle file that is no longer valid: named as the part's vehicle
    with(
        "mass = 10000.0",
        "mass = -1.0",
        &format!("part file {p}: vehicle"),
    );
    // an output outside the merge's directory
    with(
        "\"field\":\"f.npy\"",
        "\"field\":\"../f.npy\"",
        "a part names its outputs by file name only",
    );
    // another format version
    with(
        "huntmap-general-part-1",
        "huntmap-general-part-0",
        "format `huntmap-general-part-0` version 1 is not huntmap-general-part-1 version 1",
    );
    // damaged rows
    let mut b = good.clone();
    b[end + 5] ^= 0x40;
    std::fs::write(&p, &b).unwrap();
    merge_refused(
        std::slice::from_ref(&p),
        &s,
        "its rows do not match their checksum",
    );
    // the good part merges
    std::fs::write(&p, &good).unwrap();
    merged(std::slice::from_ref(&p));
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn group_layers_and_svg_with_tile_are_refused_for_a_vehicle_of_members() {
    let d = tmpdir("flags");
    let base = wagon();
    for (extra, want) in [
        (
            &["--group", "lateral"][..],
            "--group: selects the 3 x 3 model's lateral and yaw groups, which a vehicle of members and elements does not have",
        ),
        (
            &["--layers", "growth,frequency"][..],
            "--layers: selects the 3 x 3 model's growth rates",
        ),
        (
            &["--group", "yaw", "--tile", "1/2"][..],
            "--group: selects",
        ),
        (
            &["--svg", "m.svg", "--tile", "1/2"][..],
            "--svg with --tile: split runs carry --png only; draw the SVG from a single run",
        ),
    ] {
        let mut e = strings(extra);
        if let Some(k) = e.iter().position(|a| a == "m.svg") {
            e[k] = d.join("m.svg").display().to_string();
        }
        refused(&huntmap(&args(&base, &d, &["f.npy", "p.png"], &e)), want);
        assert_eq!(
            std::fs::read_dir(&d).unwrap().count(),
            2,
            "{extra:?}: something was written"
        );
    }
    // a --png of a three-axis map is refused by the slab as by a whole run
    let o = huntmap(&args(
        &[
            "map",
            "--vehicle",
            "two-axle-wagon",
            "--x",
            "speed:20:150:8",
            "--y",
            "*-longitudinal.stiffness:1e5:1e8:4:log",
            "--z",
            "*-lateral.stiffness:1e5:1e7:3:log",
            "--backend",
            "cpu",
            "--quiet",
        ],
        &d,
        &["f.npy", "p.png"],
        &["--tile".into(), "1/2".into()],
    ));
    refused(&o, "--png needs a two-axis map");
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 2);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_split_run_of_the_3x3_model_carries_the_pictures_speed_unit() {
    // found here: its parts dropped --speed-unit, so the merged PNG's speed axis
    // was in ft/s where the single run's was in km/h
    let d = tmpdir("speed-unit");
    let (d2, _) = split_and_merge(
        "speed-unit-3x3",
        &[
            "map",
            "--x",
            "speed:5:250:40",
            "--y",
            "eps2:0.01:100:20:log",
            "--backend",
            "cpu",
            "--quiet",
            "--speed-unit",
            "km/h",
        ],
        &["b.csv", "p.png"],
        2,
    );
    // the default unit's part is as before: no speed_unit key
    let o = huntmap(&args(
        &[
            "map",
            "--x",
            "speed:5:250:40",
            "--y",
            "eps2:0.01:100:20:log",
            "--backend",
            "cpu",
            "--quiet",
        ],
        &d,
        &["p.png"],
        &["--tile".into(), "1/2".into()],
    ));
    assert!(o.status.success(), "{}", err(&o));
    let head = header_text(&std::fs::read(part(&d, "p.png", 1, 2)).unwrap());
    assert!(!head.contains("speed_unit"), "{head}");
    let head = header_text(&std::fs::read(part(&d2.join("split"), "b.csv", 1, 2)).unwrap());
    assert!(head.contains("\"speed_unit\":\"km/h\""), "{head}");
    std::fs::remove_dir_all(&d).ok();
    std::fs::remove_dir_all(&d2).ok();
}

#[test]
fn a_split_map_on_the_gpu_merges_to_the_same_bytes() {
    // each slab's points are dispatched from their own offset in the grid
    let mut base = wagon();
    assert_eq!(base[10], "cpu");
    base[10] = "gpu";
    let (d, _) = split_and_merge("gpu", &base, &["g.npy", "g.csv"], 3);
    let side = read_json(&d.join("split/g.json"));
    let backend = side["backend"].as_str().unwrap().to_string();
    if common::got_gpu(&backend, "a split general map on the GPU") {
        assert!(backend.starts_with("gpu-f32 kernel"), "{backend}");
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn merge_refuses_a_general_part_whose_outputs_the_command_line_would_refuse() {
    // found by the fuzzer's part target: a part naming a boundary file of
    // another extension got `--boundary ...`'s error (a flag the merge was not
    // given), and an output name with a NUL byte reached the OS after all the work
    let (d, s, p, good) = wagon_part("outputs", &[]);
    let end = rows_at(&good);
    let with = |edit: &dyn Fn(&mut serde_json::Value), want: &str| {
        std::fs::write(&p, with_request(&good, edit)).unwrap();
        merge_refused(std::slice::from_ref(&p), &s, want);
    };
    with(
        &|r| r["boundary"] = serde_json::json!(["x.txt"]),
        &format!("part file {p}: names the boundary output `x.txt`: it must end in .csv or .json"),
    );
    with(
        &|r| r["field"] = "f.json".into(),
        &format!("part file {p}: names the field `f.json`: the field is .npy, its JSON sidecar goes beside it"),
    );
    with(
        &|r| {
            r["png"] = "p.png".into();
            r["axes"] = serde_json::json!(["speed:20:150:40"]);
        },
        &format!("part file {p}: asks for a picture of a map of 1 axis: a picture needs two"),
    );
    with(
        &|r| r["png"] = "a\u{0}b.png".into(),
        &format!(
            "part file {p}: names the output \"a\\0b.png\": a file name with a control character"
        ),
    );
    with(
        &|r| r["boundary"] = serde_json::json!(["b\nc.csv"]),
        "a file name with a control character",
    );
    // a tampered trailer: a count above the slab's points, the points changed
    let t0 = trailer_at(&good);
    let trailer: serde_json::Value = serde_json::from_slice(&good[t0..]).unwrap();
    let points = trailer["points"].as_u64().unwrap();
    assert_eq!(points, 31 * 40);
    for (key, want) in [
        (
            "unstable_points",
            "its `unstable_points` is not a count of its points",
        ),
        ("points", "its point count does not match its rows"),
    ] {
        std::fs::write(&p, with_trailer(&good, key, points + 1)).unwrap();
        merge_refused(
            std::slice::from_ref(&p),
            &s,
            &format!("part file {p}: {want}"),
        );
    }
    // the unstable count is the rows' (the trailer is outside the checksum): on
    // the f64 kernel, which settled every point of this map, one point more or
    // fewer than the rows' positive growth rates is refused
    let positive = positive_points(&good[end..t0]);
    assert_eq!(trailer["recomputed_points"], 0);
    assert_eq!(trailer["unstable_points"], positive);
    for u in [positive - 1, positive + 1] {
        std::fs::write(&p, with_trailer(&good, "unstable_points", u)).unwrap();
        merge_refused(
            std::slice::from_ref(&p),
            &s,
            &format!("part file {p}: its `unstable_points` ({u}) does not match its rows (unstable at {positive} of its points by their growth rates)"),
        );
    }
    // the good part merges
    std::fs::write(&p, &good).unwrap();
    merged(std::slice::from_ref(&p));
    std::fs::remove_dir_all(&d).ok();
}

/// The points of positive growth among rows of little-endian f32.
fn positive_points(rows: &[u8]) -> u64 {
    rows.chunks_exact(4)
        .filter(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]) > 0.0)
        .count() as u64
}

/// Where the trailer line of part `b` begins.
fn trailer_at(b: &[u8]) -> usize {
    b.windows(10).rposition(|w| w == b"{\"backend\"").unwrap()
}

/// Part `good` with its trailer's `key` set to `to`.
fn with_trailer(good: &[u8], key: &str, to: u64) -> Vec<u8> {
    let t0 = trailer_at(good);
    let mut t: serde_json::Value = serde_json::from_slice(&good[t0..]).unwrap();
    t[key] = to.into();
    let mut b = good[..t0].to_vec();
    b.extend_from_slice(serde_json::to_string(&t).unwrap().as_bytes());
    b.push(b'\n');
    b
}

#[test]
fn merge_checks_a_general_parts_unstable_count_against_its_rows_recomputed_points_aside() {
    // the f32 kernel leaves points near the boundary to the f64 reference,
    // which may find a positive growth within its tolerance of zero (a stable
    // point): the count may fall short of the positive growth rates by the
    // recomputed points, no more, and never exceed them
    let (d, s, p, good) = wagon_part("unstable", &["--precision", "f32"]);
    let end = rows_at(&good);
    let t0 = trailer_at(&good);
    let trailer: serde_json::Value = serde_json::from_slice(&good[t0..]).unwrap();
    assert_eq!(trailer["backend"], "cpu-f32 kernel");
    let r = trailer["recomputed_points"].as_u64().unwrap();
    assert!(r > 0, "{trailer}");
    let positive = positive_points(&good[end..t0]);
    let least = positive - r;
    for u in [least - 1, positive + 1] {
        std::fs::write(&p, with_trailer(&good, "unstable_points", u)).unwrap();
        merge_refused(
            std::slice::from_ref(&p),
            &s,
            &format!("part file {p}: its `unstable_points` ({u}) does not match its rows (unstable at {least} to {positive} of its points by their growth rates)"),
        );
    }
    // within the range, the part's count is the merged run's
    for u in [least, positive] {
        std::fs::write(&p, with_trailer(&good, "unstable_points", u)).unwrap();
        merged(std::slice::from_ref(&p));
        let side = read_json(&s.join("f.json"));
        assert_eq!(side["unstable_points"], u);
        for f in ["f.npy", "f.json"] {
            std::fs::remove_file(s.join(f)).unwrap();
        }
    }
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_numerical_failure_of_the_vehicle_a_part_carries_names_the_part() {
    // found by the fuzzer's part target: a carried vehicle file whose conicity
    // was set to -1e308 passes the file's checks, then overflows the state
    // matrix when merge refines the critical values; the error named no part.
    // The request's check of the grid's corners found it before any work,
    // still naming the part; now the carried file's own check refuses it (its
    // creep coupling alone is a rate of 1.7e79 1/s), naming the part and the field
    let d = tmpdir("overflow");
    let s = d.join("split");
    let base = [
        "map",
        "--vehicle",
        "restrained-wheelset",
        "--units",
        "si",
        "--x",
        "speed:20:300:12",
        "--backend",
        "cpu",
        "--quiet",
    ];
    let p = slab(&base, &s, "c.csv", 1, 1, &[]);
    let good = std::fs::read(&p).unwrap();
    let b = with_request(&good, |r| {
        let text = r["vehicle_file"].as_str().unwrap().to_string();
        assert!(text.contains("conicity = 0.15\n"));
        r["vehicle_file"] = text
            .replacen("conicity = 0.15\n", "conicity = -1e308\n", 1)
            .into();
    });
    std::fs::write(&p, &b).unwrap();
    merge_refused(
        std::slice::from_ref(&p),
        &s,
        &format!(
            "part file {p}: vehicle: field `wheelset.wheelset.conicity`: its creep forces couple lateral and yaw at |s| = "
        ),
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_merge_of_parts_from_two_engines_names_both() {
    // slab 1 on the CPU in f64, slab 2 on the GPU: merge printed "computed on
    // the CPU in f64" (the first name's prefix read alone); and A, B, A was
    // written "A + B + A"
    use huntmap::general::map::GeneralMapSummary;
    use huntmap::run::part::add_backend;
    let mut merged = String::new();
    for b in [
        "cpu-f64 kernel",
        "gpu-f32 kernel (llvmpipe)",
        "cpu-f64 kernel",
    ] {
        add_backend(&mut merged, b.to_string());
    }
    assert_eq!(merged, "cpu-f64 kernel + gpu-f32 kernel (llvmpipe)");
    let s = |backend: &str| GeneralMapSummary {
        points: 4,
        unstable: 0,
        seconds: 0.0,
        field: vec![0.0; 4],
        backend: backend.to_string(),
        recomputed: 1,
        notices: vec![],
    };
    let e = s(&merged).engine();
    assert!(
        e.starts_with("on the CPU in f64 and on the GPU (llvmpipe) in f32 (general kernel"),
        "{e}"
    );
    let e = s("gpu-f32 kernel (llvmpipe) + cpu-f32 kernel").engine();
    assert!(
        e.starts_with("on the GPU (llvmpipe) in f32 and on the CPU in f32 ("),
        "{e}"
    );
    assert!(s("cpu-f64 kernel")
        .engine()
        .starts_with("on the CPU in f64 (general kernel"));
    // a GPU run that fell back to the CPU part way (GeneralMap::run's name for
    // it): it read "on the GPU (llvmpipe), then cpu-f64 kernel in f32"
    let e = s("gpu-f32 kernel (llvmpipe), then cpu-f64 kernel").engine();
    assert!(
        e.starts_with("on the GPU (llvmpipe) in f32, then on the CPU in f64 ("),
        "{e}"
    );
}
