//! Fault injection: signals mid-write, a write that fails (full disk), devices as
//! outputs, a GPU that fails mid-run.

mod common;
use common::{tmpdir, wait_for_temporary};
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};

/// A 512 x 512 map whose 1 MiB field outgrows the small limits of these tests;
/// the field's path follows.
const MAP_512: [&str; 9] = [
    "map",
    "--x",
    "speed:5:250:512",
    "--y",
    "eps2:0.01:100:512:log",
    "--backend",
    "cpu",
    "--quiet",
    "--field",
];

fn names(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    v.sort();
    v
}

/// Mounts a 256 KiB tmpfs on `d`, or says why `what` is not exercised and gives
/// false where this machine cannot.
fn mounted_tmpfs(d: &Path, what: &str) -> bool {
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=256k", "tmpfs"])
        .arg(d)
        .output();
    if !mounted.map(|o| o.status.success()).unwrap_or(false) {
        eprintln!("notice: cannot mount a tmpfs here; {what}");
        return false;
    }
    true
}

/// `map --x speed:5:250:NX --y eps2:0.01:100:NY:log`, the grid most maps here run.
fn speed_eps2(nx: usize, ny: usize) -> [String; 5] {
    [
        "map".into(),
        "--x".into(),
        format!("speed:5:250:{nx}"),
        "--y".into(),
        format!("eps2:0.01:100:{ny}:log"),
    ]
}

fn big_map(field: &Path) -> Command {
    let mut c = common::command();
    c.args([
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
    ])
    .arg(field)
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    c
}

#[test]
fn sigint_and_sigterm_mid_write_leave_no_file_and_a_rerun_completes() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        let d = tmpdir(&format!("sig{sig}"));
        let f = d.join("f.npy");
        let child = big_map(&f).spawn().unwrap();
        wait_for_temporary(&d);
        // SAFETY: sending a signal to our own child
        unsafe { libc::kill(child.id() as i32, sig) };
        let out = child.wait_with_output().unwrap();
        assert_eq!(out.status.code(), Some(130), "signal {sig}");
        assert!(String::from_utf8_lossy(&out.stderr).contains("interrupted"));
        assert_eq!(names(&d), Vec::<String>::new(), "signal {sig} left files");
        // a rerun writes complete files
        let o = common::command()
            .args(speed_eps2(64, 32))
            .args(["--backend", "cpu", "--quiet", "--field"])
            .arg(&f)
            .output()
            .unwrap();
        assert!(o.status.success());
        assert_eq!(names(&d), ["f.json", "f.npy"]);
        assert_eq!(std::fs::metadata(&f).unwrap().len(), 128 + 4 * 64 * 32);
    }
}

/// Limits the files `c` writes to 64 KiB (RLIMIT_FSIZE): writes past it fail
/// with EFBIG, as a full disk fails with ENOSPC. huntmap ignores SIGXFSZ itself
/// (a shell's `ulimit -f` leaves it at its default, which kills the process and
/// would leave the temporaries behind).
fn limit_file_size(c: &mut Command) {
    // SAFETY: only async-signal-safe calls between fork and exec
    unsafe {
        c.pre_exec(|| {
            let lim = libc::rlimit {
                rlim_cur: 64 * 1024,
                rlim_max: 64 * 1024,
            };
            libc::setrlimit(libc::RLIMIT_FSIZE, &lim);
            Ok(())
        });
    }
}

#[test]
fn a_write_that_fails_like_a_full_disk_is_a_clear_error_and_no_file() {
    let d = tmpdir("fsize");
    let f = d.join("f.npy");
    let mut c = common::command();
    c.args(MAP_512).arg(&f);
    limit_file_size(&mut c);
    let out = c.output().unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("f.npy") && err.contains("File too large"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    assert_eq!(names(&d), Vec::<String>::new());
}

#[test]
fn a_real_full_file_system_is_refused_before_work_where_tmpfs_can_be_mounted() {
    let d = tmpdir("tmpfs");
    if !mounted_tmpfs(
        &d,
        "real ENOSPC not exercised (the RLIMIT_FSIZE test covers failing writes)",
    ) {
        return;
    }
    let f = d.join("f.npy");
    let out = common::command().args(MAP_512).arg(&f).output().unwrap();
    let listing = names(&d);
    let _ = Command::new("umount").arg(&d).status();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("are free there"));
    assert!(listing.is_empty(), "{listing:?}");
}

#[test]
fn devices_are_never_outputs() {
    let out = common::command()
        .args([
            "map",
            "--x",
            "speed:5:250:16",
            "--backend",
            "cpu",
            "--field",
            "/dev/full",
        ])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr)
        .contains("/dev/full: exists and is not a regular file"));
    assert!(Path::new("/dev/full").exists());
}

#[test]
fn a_gpu_failing_on_every_tile_gives_the_cpu_field_byte_for_byte() {
    use huntmap::grid::{Axis, Grid, Quantity};
    use huntmap::map::{run_map, Backend, MapOptions, MapRequest};
    use huntmap::model::{Group, Units};
    let d = tmpdir("gpufail");
    let grid = Grid::new(
        vec![
            Axis {
                quantity: Quantity::Speed,
                start: 5.0,
                end: 250.0,
                count: 80,
                log: false,
            },
            Axis {
                quantity: Quantity::Eps2,
                start: 0.01,
                end: 100.0,
                count: 40,
                log: true,
            },
        ],
        vec![(Quantity::G, 0.5)],
        Units::Imperial,
    )
    .unwrap();
    let req = |backend: Backend, file: &str, fail: Option<usize>| MapRequest {
        vehicle: huntmap::vehicle::builtin(),
        vehicle_source: "wickens1965".into(),
        grid: grid.clone(),
        groups: vec![Group::Lateral, Group::Yaw],
        options: MapOptions {
            backend,
            quiet: true,
            inject_gpu_failure_at: fail,
            ..MapOptions::default()
        },
        field: Some(d.join(file)),
        png: None,
        color: huntmap::figures::ColorMode::Regions,
        boundary: vec![],
        slab: None,
        layers: vec![],
        svg: None,
        speed_unit: Default::default(),
    };
    // one tile holds the whole grid: failing tile 0 fails them all
    let g = run_map(&req(Backend::Gpu, "gpu.npy", Some(0))).unwrap();
    if !common::got_gpu(&g.backend, "faults: a GPU failing on every tile") {
        return;
    }
    assert_eq!(g.gpu_tiles_failed, 1);
    run_map(&req(Backend::Cpu, "cpu.npy", None)).unwrap();
    assert_eq!(
        std::fs::read(d.join("gpu.npy")).unwrap(),
        std::fs::read(d.join("cpu.npy")).unwrap()
    );
}

// ---- rel-io: temporaries, collisions, signals in every loop, all or none ----

fn hm() -> Command {
    let mut c = common::command();
    c.stdout(Stdio::null()).stderr(Stdio::piped());
    c
}

fn small_map(c: &mut Command) -> &mut Command {
    c.args(speed_eps2(64, 48))
        .args(["--backend", "cpu", "--quiet"])
}

/// [`small_map`] with each flag and its path after it.
fn small_map_with(flags: &[(&str, &std::path::PathBuf)]) -> Command {
    let mut c = hm();
    small_map(&mut c);
    for (flag, path) in flags {
        c.arg(flag).arg(path);
    }
    c
}

#[test]
fn a_symlink_planted_at_a_predictable_temporary_name_is_never_followed() {
    let d = tmpdir("symlink");
    let victim = d.join("victim");
    std::fs::write(&victim, "precious").unwrap();
    // the names the temporaries had: .NAME.tmp-PID, with PID the shell's, which exec keeps
    let script = format!(
        "cd {} && for n in f.npy f.json b.csv; do ln -s victim .$n.tmp-$$; done && exec {} map --x speed:5:250:64 --y eps2:0.01:100:48:log --backend cpu --quiet --field f.npy --boundary b.csv",
        d.display(),
        env!("CARGO_BIN_EXE_huntmap")
    );
    let o = Command::new("sh").arg("-c").arg(&script).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    for n in ["f.npy", "f.json", "b.csv"] {
        let m = std::fs::symlink_metadata(d.join(n)).unwrap();
        assert!(m.file_type().is_file(), "{n} is not a regular file");
    }
    std::fs::remove_dir_all(&d).ok();
}

/// Runs `c`, expecting a refusal naming every one of `want` before any work
/// (quickly) and nothing new in `d` but `keep`.
fn refused(c: &mut Command, want: &[&str], d: &Path, keep: &[&str]) {
    let t0 = std::time::Instant::now();
    let o = c.output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr).to_string();
    assert_eq!(o.status.code(), Some(1), "{err}");
    for w in want {
        assert!(err.contains(w), "expected {w:?} in {err}");
    }
    assert!(
        t0.elapsed().as_secs() < 10,
        "refused only after {:?}",
        t0.elapsed()
    );
    let mut keep: Vec<String> = keep.iter().map(|s| s.to_string()).collect();
    keep.sort();
    assert_eq!(names(d), keep, "{err}");
}

#[test]
fn outputs_that_are_one_file_or_an_input_are_refused_before_work_naming_both_flags() {
    let d = tmpdir("collide");
    let veh = d.join("veh.toml");
    std::fs::copy(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("vehicles/wickens1965.toml"),
        &veh,
    )
    .unwrap();
    let before = std::fs::read(&veh).unwrap();
    let p = |n: &str| d.join(n);
    let (b_csv, c_npy, c_json) = (p("b.csv"), p("c.npy"), p("c.json"));
    for (flags, want) in [
        // a picture and a table cannot be one file since each must carry its
        // format's extension
        (
            &[("--png", &b_csv), ("--boundary", &b_csv)][..],
            &["--png", "b.csv: the file must end in .png"][..],
        ),
        (
            &[("--field", &c_npy), ("--boundary", &c_json)],
            &["--field's sidecar", "--boundary", "are the same file"],
        ),
    ] {
        refused(&mut small_map_with(flags), want, &d, &["veh.toml"]);
    }
    // ./x and x
    refused(
        small_map(&mut hm())
            .current_dir(&d)
            .args(["--boundary", "b.csv", "--boundary", "./b.csv"]),
        &["--boundary b.csv and --boundary ./b.csv are the same file"],
        &d,
        &["veh.toml"],
    );
    // the input vehicle, directly, through a hard link and a symbolic link
    std::fs::hard_link(&veh, p("hard.npy")).unwrap();
    std::os::unix::fs::symlink(&veh, p("soft.csv")).unwrap();
    let keep = ["hard.npy", "soft.csv", "veh.toml"];
    let (hard, soft) = (p("hard.npy"), p("soft.csv"));
    for (flags, want) in [
        (
            &[("--vehicle", &veh), ("--field", &veh)][..],
            &["--field", "veh.toml: the file must end in .npy"][..],
        ),
        (
            &[("--vehicle", &veh), ("--field", &hard)],
            &["--field", "--vehicle"],
        ),
        (
            &[("--vehicle", &veh), ("--boundary", &soft)],
            &["--boundary", "--vehicle"],
        ),
    ] {
        refused(&mut small_map_with(flags), want, &d, &keep);
    }
    refused(
        hm().args([
            "design",
            "--stiffness",
            "eps2:0.01:100:8:log",
            "--damping",
            "g:0:1:4",
            "--speed",
            "speed:1:250:8",
            "--backend",
            "cpu",
            "--quiet",
            "--vehicle",
        ])
        .arg(&veh)
        .arg("--csv")
        .arg(&soft),
        &["--csv", "--vehicle", "refusing to overwrite an input"],
        &d,
        &keep,
    );
    // a part file that is the input vehicle
    let part = p("f.npy.part-1-of-2");
    std::fs::copy(&veh, &part).unwrap();
    refused(
        small_map_with(&[("--vehicle", &part), ("--field", &p("f.npy"))]).args(["--tile", "1/2"]),
        &["--tile's part file", "is the input --vehicle"],
        &d,
        &["f.npy.part-1-of-2", "hard.npy", "soft.csv", "veh.toml"],
    );
    assert_eq!(std::fs::read(&veh).unwrap(), before);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn output_paths_are_checked_before_the_work_in_every_command() {
    let d = tmpdir("paths");
    // a directory spelled as the field
    refused(
        small_map(&mut hm())
            .current_dir(&d)
            .args(["--field", "out/"]),
        &["--field out/: names a directory, not a file"],
        &d,
        &[],
    );
    // a directory standing at one of the figures' outputs: refused at once
    std::fs::create_dir_all(d.join("fig07-critical-speed-vs-profile.csv")).unwrap();
    refused(
        hm().args(["figures", "--backend", "cpu", "--quiet", "--out"])
            .arg(&d),
        &["fig07-critical-speed-vs-profile.csv: is a directory"],
        &d,
        &["fig07-critical-speed-vs-profile.csv"],
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_failure_at_commit_leaves_no_output_of_the_run() {
    // the picture's path turns into a directory while the map runs: the field and
    // sidecar renamed before it are removed again, and no temporary stays
    let d = tmpdir("allornone");
    let f = d.join("f.npy");
    let png = d.join("m.png");
    // a previous run's field and sidecar: the failed run puts them back (it
    // removed them with its own)
    std::fs::write(&f, "OLD FIELD").unwrap();
    std::fs::write(d.join("f.json"), "OLD SIDECAR").unwrap();
    let child = hm()
        .args(speed_eps2(1400, 1400))
        .args(["--backend", "cpu", "--quiet", "--field"])
        .arg(&f)
        .arg("--png")
        .arg(&png)
        .spawn()
        .unwrap();
    wait_for_temporary(&d);
    std::fs::create_dir(&png).unwrap();
    std::fs::write(png.join("keep"), "x").unwrap();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("m.png"), "{err}");
    assert_eq!(names(&d), ["f.json", "f.npy", "m.png"], "{err}");
    assert_eq!(std::fs::read(&f).unwrap(), b"OLD FIELD");
    assert_eq!(std::fs::read(d.join("f.json")).unwrap(), b"OLD SIDECAR");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_commit_that_fails_puts_back_the_files_and_links_it_had_replaced() {
    use huntmap::output::{bytes_file, commit_all};
    let d = tmpdir("putback");
    let (a, s, t, new, dir) = (
        d.join("a.csv"),
        d.join("s.csv"),
        d.join("target.txt"),
        d.join("new.csv"),
        d.join("dir.csv"),
    );
    std::fs::write(&a, "OLD").unwrap();
    std::fs::write(&t, "TARGET").unwrap();
    std::os::unix::fs::symlink(&t, &s).unwrap();
    std::fs::create_dir(&dir).unwrap();
    std::fs::write(dir.join("keep"), "x").unwrap();
    // the last rename fails (a file cannot replace a directory)
    let files = [&a, &s, &new, &dir]
        .iter()
        .map(|p| bytes_file(p, b"NEW").unwrap())
        .collect();
    let e = commit_all(files).unwrap_err().to_string();
    assert!(e.contains("dir.csv"), "{e}");
    assert_eq!(names(&d), ["a.csv", "dir.csv", "s.csv", "target.txt"]);
    assert_eq!(std::fs::read(&a).unwrap(), b"OLD");
    assert_eq!(std::fs::read_link(&s).unwrap(), t);
    assert_eq!(std::fs::read(&t).unwrap(), b"TARGET");
    // and one that succeeds replaces them (the link itself, never its target)
    // and leaves no second name behind
    let files = [&a, &s, &new]
        .iter()
        .map(|p| bytes_file(p, b"NEW").unwrap())
        .collect();
    commit_all(files).unwrap();
    assert_eq!(
        names(&d),
        ["a.csv", "dir.csv", "new.csv", "s.csv", "target.txt"]
    );
    for p in [&a, &s, &new] {
        assert_eq!(std::fs::read(p).unwrap(), b"NEW");
    }
    assert!(!std::fs::symlink_metadata(&s)
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(std::fs::read(&t).unwrap(), b"TARGET");
    std::fs::remove_dir_all(&d).ok();
}

/// Sends `sig` to a child once `ready` says so; the child must exit 130 within
/// two seconds, leaving only `keep` in `d`.
fn stops_on(mut c: Command, sig: i32, ready: impl Fn() -> bool, d: &Path, keep: &[&str]) {
    let child = c.spawn().unwrap();
    let t0 = std::time::Instant::now();
    while !ready() {
        assert!(t0.elapsed().as_secs() < 120, "never ready");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    // SAFETY: sending a signal to our own child
    unsafe { libc::kill(child.id() as i32, sig) };
    let t1 = std::time::Instant::now();
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "signal {sig}: {err}");
    assert!(
        t1.elapsed().as_secs_f64() < 2.0,
        "took {:?} to stop",
        t1.elapsed()
    );
    assert!(err.contains("interrupted"), "{err}");
    let mut keep: Vec<String> = keep.iter().map(|s| s.to_string()).collect();
    keep.sort();
    assert_eq!(names(d), keep);
}

#[test]
fn design_refinement_stops_on_sighup_and_sigterm() {
    for sig in [libc::SIGHUP, libc::SIGTERM] {
        let d = tmpdir(&format!("design{sig}"));
        let mut c = hm();
        // a fast map (3 speeds) and a long refinement (every column crosses)
        c.args([
            "design",
            "--stiffness",
            "eps2:0.01:100:600:log",
            "--damping",
            "g:0:1:300",
            "--speed",
            "speed:1:250:3",
            "--backend",
            "cpu",
            "--csv",
        ])
        .arg(d.join("d.csv"))
        .arg("--field")
        .arg(d.join("d.npy"));
        let t0 = std::time::Instant::now();
        stops_on(c, sig, || t0.elapsed().as_secs_f64() > 2.0, &d, &[]);
        std::fs::remove_dir_all(&d).ok();
    }
}

#[test]
fn merge_and_its_boundary_refinement_stop_on_sigterm() {
    let d = tmpdir("mergesig");
    let f = d.join("f.npy");
    let o = hm()
        .args(speed_eps2(1024, 1024))
        .args(["--fixed", "g=0.5", "--group", "both"])
        .args(["--backend", "cpu", "--quiet", "--field"])
        .arg(&f)
        .arg("--boundary")
        .arg(d.join("b.json"))
        .args(["--tile", "1/1"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let mut c = hm();
    c.arg("merge").arg(d.join("f.npy.part-1-of-1"));
    let dd = d.clone();
    stops_on(
        c,
        libc::SIGTERM,
        move || names(&dd).iter().any(|n| n.contains(".tmp-")),
        &d,
        &["f.npy.part-1-of-1"],
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_fuzz_campaign_stops_on_sigint() {
    let d = tmpdir("fuzzsig");
    let mut c = hm();
    c.args(["fuzz", "--target", "map", "--cases", "100000000"]);
    let t0 = std::time::Instant::now();
    stops_on(
        c,
        libc::SIGINT,
        || t0.elapsed().as_secs_f64() > 1.0,
        &d,
        &[],
    );
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_design_too_large_for_memory_is_refused_with_the_figure() {
    let o = hm()
        .args([
            "design",
            "--stiffness",
            "eps2:0.01:100:65536:log",
            "--damping",
            "g:0:2:65536",
            "--speed",
            "speed:1:250:2",
            "--backend",
            "cpu",
            "--quiet",
        ])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("65536 x 65536 cells need about")
            && err.contains("GiB of memory (estimated), more than the"),
        "{err}"
    );
}

#[test]
fn two_concurrent_runs_on_one_field_leave_a_field_and_sidecar_of_one_run() {
    let d = tmpdir("race");
    let f = d.join("f.npy");
    let run = |n: usize| {
        let mut c = hm();
        c.args(speed_eps2(n, 8))
            .args(["--backend", "cpu", "--quiet", "--field"])
            .arg(&f);
        c.spawn().unwrap()
    };
    for _ in 0..30 {
        let (a, b) = (run(300), run(301));
        assert!(a.wait_with_output().unwrap().status.success());
        assert!(b.wait_with_output().unwrap().status.success());
        let npy = std::fs::read(&f).unwrap();
        let nx = if npy.len() == 128 + 4 * 8 * 300 {
            300
        } else {
            301
        };
        let side: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("f.json")).unwrap()).unwrap();
        assert_eq!(
            side["shape"][1], nx,
            "field and sidecar from different runs"
        );
    }
    assert_eq!(names(&d), ["f.json", "f.npy"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_closed_stderr_does_not_kill_a_run_holding_temporaries() {
    let d = tmpdir("stderr");
    let f = d.join("f.npy");
    // the default backend writes a notice on stderr after the field's temporary
    // was made; the reader of stderr is gone by then
    let mut c = common::command();
    c.args(speed_eps2(256, 256))
        .args(["--quiet", "--field"])
        .arg(&f)
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let mut child = c.spawn().unwrap();
    drop(child.stderr.take());
    let status = child.wait().unwrap();
    assert!(status.success(), "{status:?}");
    assert_eq!(names(&d), ["f.json", "f.npy"]);
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_tile_run_counts_its_part_file_against_the_free_space() {
    // a part holds 16 bytes per point and group, four times the field's 4: on a
    // 256 KiB tmpfs a 100 x 100 two-group part (320 kB) does not fit, its field
    // (40 kB) would
    let d = tmpdir("tmpfs-part");
    if !mounted_tmpfs(&d, "the part's space check is not exercised") {
        return;
    }
    let out = hm()
        .args(speed_eps2(100, 100))
        .args(["--group", "both", "--backend", "cpu", "--quiet", "--field"])
        .arg(d.join("f.npy"))
        .args(["--tile", "1/1"])
        .output()
        .unwrap();
    let listing = names(&d);
    let _ = Command::new("umount").arg(&d).status();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(
        err.contains("f.npy.part-1-of-1: the outputs need") && err.contains("are free there"),
        "{err}"
    );
    assert!(listing.is_empty(), "{listing:?}");
}

/// A named pipe at `path`.
fn fifo(path: &Path) {
    let c = std::ffi::CString::new(path.as_os_str().as_encoded_bytes()).unwrap();
    // SAFETY: a valid C string
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o644) }, 0);
}

/// The exit code and stderr of `c` run to its end within `secs` seconds
/// (killed, and a failure, if not).
fn exits_within(mut c: Command, secs: f64) -> (Option<i32>, String) {
    exited_within(c.stderr(Stdio::piped()).spawn().unwrap(), secs)
}

/// The exit code and (piped) stderr of `child` within `secs` seconds (killed,
/// and a failure, if not).
fn exited_within(mut child: std::process::Child, secs: f64) -> (Option<i32>, String) {
    let t0 = std::time::Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            let mut err = String::new();
            std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err).unwrap();
            return (status.code(), err);
        }
        if t0.elapsed().as_secs_f64() > secs {
            child.kill().ok();
            child.wait().ok();
            panic!("still running after {secs} s");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[test]
fn a_named_pipe_that_no_process_writes_is_never_waited_on() {
    let d = tmpdir("fifo-nowriter");
    let p = d.join("p.toml");
    fifo(&p);
    // open() used to block until a writer came, and the first signal was not heeded
    let mut c = hm();
    c.args(["report", "--vehicle"]).arg(&p);
    let (code, err) = exits_within(c, 10.0);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("p.toml"), "{err}");
    let mut c = hm();
    c.arg("merge").arg(&p);
    let (code, err) = exits_within(c, 10.0);
    assert_eq!(code, Some(1), "{err}");
    assert!(err.contains("p.toml: is not a regular file"), "{err}");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn the_first_signal_ends_a_run_at_once_while_no_output_exists() {
    for sig in [libc::SIGINT, libc::SIGTERM] {
        let d = tmpdir(&format!("fifo-writer{sig}"));
        let p = d.join("p.toml");
        fifo(&p);
        // this test holds the pipe's writing end and never writes: the run
        // blocks reading its vehicle, before any output exists, where the
        // signal used to be noted for a check that never came
        let _writer = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(&p)
            .unwrap();
        let mut c = hm();
        c.args(["report", "--vehicle"]).arg(&p);
        let child = c.spawn().unwrap();
        std::thread::sleep(std::time::Duration::from_millis(500));
        // SAFETY: sending a signal to our own child
        unsafe { libc::kill(child.id() as i32, sig) };
        let (code, err) = exited_within(child, 2.0);
        assert_eq!(code, Some(130), "signal {sig}: {err}");
        assert!(err.contains("interrupted"), "{err}");
        assert_eq!(names(&d), ["p.toml"]);
        std::fs::remove_dir_all(&d).ok();
    }
}

#[test]
fn figures_that_fail_leave_no_directory_they_made() {
    let d = tmpdir("figures-dirs");
    let mut c = hm();
    c.args(["figures", "--quiet", "--out"])
        .arg(d.join("new").join("sub"));
    // the figures' files outgrow the limit: their writes fail (EFBIG)
    limit_file_size(&mut c);
    let out = c.output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("File too large"), "{err}");
    assert_eq!(names(&d), Vec::<String>::new(), "{err}");
    // an --out that is a file is refused by name
    let f = d.join("afile");
    std::fs::write(&f, "keep").unwrap();
    let o = hm().args(["figures", "--out"]).arg(&f).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("--out") && err.contains("exists and is not a directory"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "keep");
    std::fs::remove_dir_all(&d).ok();
}

#[test]
fn a_failed_write_to_stdout_is_an_error_naming_stdout() {
    // /dev/full fails every write with ENOSPC: the report is lost, and the
    // run says so (it used to exit 141 silently, as for a closed pipe)
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = common::command()
        .args(["report", "--json"])
        .stdout(full)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(
        err.contains("stdout") && err.contains("No space left"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

#[test]
fn a_failed_commit_of_a_vehicle_of_members_puts_back_the_previous_field() {
    // the field and sidecar were committed on their own before the picture: a
    // picture path turned into a directory during the run left no field (the
    // previous run's removed with the new one), or a new field beside the old
    // picture. The directory is planted once the run has had time to check its
    // outputs (well under a second) and long before it ends (2-3 s on 2 cores);
    // a machine that maps faster gets a larger grid
    let mut failed = false;
    for n in [256usize, 1024, 4096] {
        let d = tmpdir("gcommit");
        let (f, side, png) = (d.join("bv.npy"), d.join("bv.json"), d.join("bv.png"));
        for (p, old) in [
            (&f, "OLD FIELD"),
            (&side, "OLD SIDECAR"),
            (&png, "OLD PICTURE"),
        ] {
            std::fs::write(p, old).unwrap();
        }
        let child = hm()
            .args([
                "map",
                "--vehicle",
                "bogie-vehicle",
                "--x",
                &format!("speed:20:150:{n}"),
                "--y",
                "*primary-longitudinal.stiffness:1e5:1e8:200:log",
                "--quiet",
                "--field",
            ])
            .arg(&f)
            .arg("--png")
            .arg(&png)
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(700));
        std::fs::remove_file(&png).unwrap();
        std::fs::create_dir(&png).unwrap();
        std::fs::write(png.join("keep"), "x").unwrap();
        let out = child.wait_with_output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        if out.status.success() {
            // done before the directory came: try a larger grid
            std::fs::remove_dir_all(&d).ok();
            continue;
        }
        assert!(err.contains("bv.png"), "{err}");
        assert_eq!(names(&d), ["bv.json", "bv.npy", "bv.png"], "{err}");
        assert_eq!(std::fs::read(&f).unwrap(), b"OLD FIELD");
        assert_eq!(std::fs::read(&side).unwrap(), b"OLD SIDECAR");
        std::fs::remove_dir_all(&d).ok();
        failed = true;
        break;
    }
    assert!(
        failed,
        "every run finished before the picture's path became a directory"
    );
}

/// A PNG's size is known only once drawn: counted at its uncompressed pixels
/// (5.5 MiB) it refused an 8 x 8 map's picture of some 130 KiB on a file
/// system with 2 MiB free, advising a smaller grid. Expected: on a 256 KiB
/// tmpfs the picture is written, with a note that the outputs may not fit;
/// with the file system nearly full the write fails in one line and leaves
/// neither the picture nor a temporary.
#[test]
fn a_picture_is_not_refused_by_its_uncompressed_bound_and_a_full_disk_leaves_nothing() {
    let d = tmpdir("tmpfs-png");
    if !mounted_tmpfs(
        &d,
        "the picture's bound against a real file system not exercised",
    ) {
        return;
    }
    let png = d.join("p.png");
    let out = common::command()
        .args(speed_eps2(8, 8))
        .args(["--quiet", "--png"])
        .arg(&png)
        .output()
        .unwrap();
    let written = std::fs::read(&png).ok();
    // fill what is left but 8 KiB, then draw another
    let free = huntmap::output::free_bytes(&png).unwrap_or(0);
    let fill = d.join("fill");
    let _ = std::fs::write(&fill, vec![0u8; free.saturating_sub(8192) as usize]);
    let q = d.join("q.png");
    let full = common::command()
        .args(speed_eps2(8, 8))
        .args(["--quiet", "--png"])
        .arg(&q)
        .output()
        .unwrap();
    let listing = names(&d);
    let _ = Command::new("umount").arg(&d).status();
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{e}");
    assert!(e.contains("may not fit") && e.contains("need up to"), "{e}");
    let written = written.expect("the picture");
    assert!(written.starts_with(b"\x89PNG") && written.len() < 256 * 1024);
    let e = String::from_utf8_lossy(&full.stderr);
    assert_eq!(full.status.code(), Some(1), "{e}");
    assert!(e.contains("No space left on device"), "{e}");
    assert_eq!(
        listing,
        vec!["fill".to_string(), "p.png".to_string()],
        "{e}"
    );
}
