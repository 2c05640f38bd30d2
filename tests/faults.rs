//! Fault injection: signals mid-write, a write that fails (full disk), devices as
//! outputs, a GPU that fails mid-run.

mod common;
use common::wait_for_temporary;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("huntmap-fault-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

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

fn big_map(field: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_huntmap"));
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
        let o = Command::new(env!("CARGO_BIN_EXE_huntmap"))
            .args([
                "map",
                "--x",
                "speed:5:250:64",
                "--y",
                "eps2:0.01:100:32:log",
                "--backend",
                "cpu",
                "--quiet",
                "--field",
            ])
            .arg(&f)
            .output()
            .unwrap();
        assert!(o.status.success());
        assert_eq!(names(&d), ["f.json", "f.npy"]);
        assert_eq!(std::fs::metadata(&f).unwrap().len(), 128 + 4 * 64 * 32);
    }
}

#[test]
fn a_write_that_fails_like_a_full_disk_is_a_clear_error_and_no_file() {
    let d = tmpdir("fsize");
    let f = d.join("f.npy");
    let mut c = Command::new(env!("CARGO_BIN_EXE_huntmap"));
    c.args(MAP_512).arg(&f);
    // SAFETY: only async-signal-safe calls between fork and exec
    unsafe {
        c.pre_exec(|| {
            // writes past 64 KiB fail with EFBIG, as a full disk fails with ENOSPC
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let lim = libc::rlimit {
                rlim_cur: 64 * 1024,
                rlim_max: 64 * 1024,
            };
            libc::setrlimit(libc::RLIMIT_FSIZE, &lim);
            Ok(())
        });
    }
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
    let mounted = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=256k", "tmpfs"])
        .arg(&d)
        .output();
    if !mounted.map(|o| o.status.success()).unwrap_or(false) {
        eprintln!("notice: cannot mount a tmpfs here; real ENOSPC not exercised (the RLIMIT_FSIZE test covers failing writes)");
        return;
    }
    let f = d.join("f.npy");
    let out = Command::new(env!("CARGO_BIN_EXE_huntmap"))
        .args(MAP_512)
        .arg(&f)
        .output()
        .unwrap();
    let listing = names(&d);
    let _ = Command::new("umount").arg(&d).status();
    assert_eq!(out.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&out.stderr).contains("are free there"));
    assert!(listing.is_empty(), "{listing:?}");
}

#[test]
fn devices_are_never_outputs() {
    let out = Command::new(env!("CARGO_BIN_EXE_huntmap"))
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
        svg: None,
        speed_unit: Default::default(),
    };
    // one tile holds the whole grid: failing tile 0 fails them all
    let g = run_map(&req(Backend::Gpu, "gpu.npy", Some(0))).unwrap();
    if !g.backend.starts_with("gpu") {
        assert!(std::env::var_os("CI").is_none(), "CI needs the GPU adapter");
        eprintln!("notice: no GPU adapter; skipped");
        return;
    }
    assert_eq!(g.gpu_tiles_failed, 1);
    run_map(&req(Backend::Cpu, "cpu.npy", None)).unwrap();
    assert_eq!(
        std::fs::read(d.join("gpu.npy")).unwrap(),
        std::fs::read(d.join("cpu.npy")).unwrap()
    );
}
