//! Helpers shared by the integration tests (each test file has `mod common;`):
//! running the `huntmap` binary, fresh temporary directories, reading `.npy`
//! fields, the GPU-adapter check, axes, relative errors and references.
#![allow(dead_code)]

use huntmap::grid::{Axis, Quantity};
use huntmap::model::{Group, Params};
use huntmap::vehicle;
use std::ffi::OsStr;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A small design chart on the CPU (4 x 4 x 4), its outputs to follow.
pub const SMALL_DESIGN: [&str; 9] = [
    "design",
    "--stiffness",
    "eps2:0.01:100:4:log",
    "--damping",
    "g:0:1:4",
    "--speed",
    "speed:1:250:4",
    "--backend",
    "cpu",
];

/// |a - b| / |b| (|b| floored at 1e-300, so that b = 0 gives a finite large value
/// for a != 0 and 0 for a = 0, not NaN).
/// A linear speed axis of `count` speeds from `start` to `end` (the run's units).
pub fn speed_axis(start: f64, end: f64, count: usize) -> huntmap::grid::Axis {
    huntmap::grid::Axis {
        quantity: huntmap::grid::Quantity::Speed,
        start,
        end,
        count,
        log: false,
    }
}

pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Path of the `huntmap` binary cargo built for these tests.
pub fn exe() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_huntmap"))
}

/// A command running the `huntmap` binary from the repository root (where the
/// tests' relative paths, `vehicles/...`, point).
pub fn command() -> Command {
    let mut c = Command::new(exe());
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// Runs `huntmap args` to completion and returns its exit status and output.
pub fn huntmap<S: AsRef<OsStr>>(args: &[S]) -> Output {
    command().args(args).output().expect("run huntmap")
}

/// [`huntmap`] with environment variables set (`env`) and removed (`remove`).
pub fn huntmap_env(args: &[&str], env: &[(&str, &str)], remove: &[&str]) -> Output {
    let mut c = command();
    c.args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    for k in remove {
        c.env_remove(k);
    }
    c.output().expect("run huntmap")
}

/// The output's stdout as text (it must be UTF-8).
pub fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("stdout is UTF-8")
}

/// The output's stderr as text (it must be UTF-8).
pub fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("stderr is UTF-8")
}

/// A fresh, empty temporary directory for one test: `huntmap-<test file>-<name>-<pid>`
/// under the system's temporary directory, emptied first if a previous run left it.
pub fn tmpdir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "huntmap-{}-{name}-{}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// [`tmpdir`] with empty `one/` and `split/` in it (a whole run and a split run of
/// the same map, side by side).
pub fn split_tmpdir(name: &str) -> PathBuf {
    let d = tmpdir(name);
    std::fs::create_dir_all(d.join("one")).unwrap();
    std::fs::create_dir_all(d.join("split")).unwrap();
    d
}

/// `base`, then each output of `outs` in `dir` under its flag (`.npy` --field,
/// `.png` --png, else --boundary), then `extra`.
pub fn output_args(base: &[&str], dir: &Path, outs: &[&str], extra: &[String]) -> Vec<String> {
    let mut a: Vec<String> = base.iter().map(|s| s.to_string()).collect();
    for o in outs {
        let flag = if o.ends_with(".npy") {
            "--field"
        } else if o.ends_with(".png") {
            "--png"
        } else {
            "--boundary"
        };
        a.push(flag.into());
        a.push(dir.join(o).display().to_string());
    }
    a.extend_from_slice(extra);
    a
}

/// Reads a little-endian f32 `.npy` file (format 1.0, C order) as (shape, values),
/// checking its header: the magic, a 64-byte aligned header ending in a newline,
/// the dtype and order, and a data size matching the shape.
pub fn read_npy(path: &Path) -> (Vec<usize>, Vec<f32>) {
    let b = std::fs::read(path).unwrap();
    assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
    let hlen = u16::from_le_bytes([b[8], b[9]]) as usize;
    assert_eq!((10 + hlen) % 64, 0, "header not 64-byte aligned");
    let header = std::str::from_utf8(&b[10..10 + hlen]).unwrap();
    assert!(header.ends_with('\n'));
    assert!(header.contains("'descr': '<f4'") && header.contains("'fortran_order': False"));
    let shape_txt = header
        .split("'shape': (")
        .nth(1)
        .unwrap()
        .split(')')
        .next()
        .unwrap();
    let shape: Vec<usize> = shape_txt
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .map(|s| s.parse().unwrap())
        .collect();
    let data = &b[10 + hlen..];
    let n: usize = shape.iter().product();
    assert_eq!(data.len(), 4 * n);
    let v = data
        .chunks(4)
        .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]]))
        .collect();
    (shape, v)
}

/// Whether a run that asked for the GPU got it, from the backend its summary names
/// (`gpu...`, else the CPU it fell back to). Without an adapter: a failure where
/// the `CI` variable is set (CI installs lavapipe), else one line
/// `skipped: no GPU adapter (...)` on stderr naming what was skipped, and false;
/// the caller then skips its GPU checks (and `cargo test` reports the test ok).
/// The line is written to the process's stderr itself, not through `eprintln!`,
/// so the test harness's output capture does not hide it.
pub fn got_gpu(backend: &str, what: &str) -> bool {
    if backend.starts_with("gpu") {
        return true;
    }
    if std::env::var_os("CI").is_some() {
        panic!(
            "CI is set but no GPU adapter was found (install mesa-vulkan-drivers, set VK_DRIVER_FILES): {what} ran on {backend}"
        );
    }
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr().lock(),
        "skipped: no GPU adapter ({what}: ran on {backend}; its GPU checks were not made)"
    );
    false
}

/// An axis of `count` points from `start` to `end`, logarithmic where `log`.
pub fn axis(quantity: Quantity, start: f64, end: f64, count: usize, log: bool) -> Axis {
    Axis {
        quantity,
        start,
        end,
        count,
        log,
    }
}

/// Whether the 3x3 neighbourhood of (ix, iy) in `field` ([slot][iy][ix]) holds
/// more than one value of `key`.
pub fn near_boundary<T: PartialEq>(
    field: &[huntmap::kernel::OutPoint],
    (nx, ny): (usize, usize),
    slot: usize,
    (ix, iy): (usize, usize),
    key: impl Fn(&huntmap::kernel::OutPoint) -> T,
) -> bool {
    let at = |x: usize, y: usize| key(&field[(slot * ny + y) * nx + x]);
    let here = at(ix, iy);
    for y in iy.saturating_sub(1)..=(iy + 1).min(ny - 1) {
        for x in ix.saturating_sub(1)..=(ix + 1).min(nx - 1) {
            if at(x, y) != here {
                return true;
            }
        }
    }
    false
}

/// The four planes of the mapper tests (tests/mapper.rs, tests/gpu_compact.rs,
/// tests/gpu_f64.rs): (name, grid) of the built-in vehicle, imperial units.
pub fn mapper_planes() -> Vec<(&'static str, huntmap::grid::Grid)> {
    let sv = |n| axis(Quantity::Speed, 5.0, 250.0, n, false);
    let e2 = |n| axis(Quantity::Eps2, 0.01, 100.0, n, true);
    let plane = |axes, fixed| {
        huntmap::grid::Grid::new(axes, fixed, huntmap::model::Units::Imperial).unwrap()
    };
    vec![
        (
            "speed x eps2, g = 0.5, kappa = 1",
            plane(
                vec![sv(72), e2(64)],
                vec![(Quantity::G, 0.5), (Quantity::Kappa, 1.0)],
            ),
        ),
        (
            "speed x eps2, g = 0, kappa = 0",
            plane(
                vec![sv(72), e2(64)],
                vec![(Quantity::G, 0.0), (Quantity::Kappa, 0.0)],
            ),
        ),
        (
            "speed x eps2, g = 0, kappa = 1",
            plane(
                vec![sv(72), e2(64)],
                vec![(Quantity::G, 0.0), (Quantity::Kappa, 1.0)],
            ),
        ),
        (
            "g x speed, eps2 = 0.3, kappa = 1",
            plane(
                vec![
                    axis(Quantity::G, 0.0, 2.0, 64, false),
                    axis(Quantity::Speed, 5.0, 200.0, 64, false),
                ],
                vec![(Quantity::Eps2, 0.3), (Quantity::Kappa, 1.0)],
            ),
        ),
    ]
}

/// The built-in vehicle's parameters for one group at speed v, with g and kappa set.
pub fn params(group: Group, v: f64, g: f64, kappa: f64) -> Params {
    let mut p = vehicle::builtin().params(group, v);
    p.g = g;
    p.kappa = kappa;
    p
}

/// Waits (up to a minute) until a temporary output file in `dir` has data.
pub fn wait_for_temporary(dir: &std::path::Path) {
    let start = std::time::Instant::now();
    while start.elapsed().as_secs() < 60 {
        let size: u64 = std::fs::read_dir(dir)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
            .map(|e| e.metadata().map(|m| m.len()).unwrap_or(0))
            .sum();
        if size > 0 {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    panic!("no temporary file appeared in {}", dir.display());
}

/// Eigenvalues of the first-order form of M q'' + C q' + K q = 0 (docs/MODEL.md §3),
/// built from the equations of motion with no polynomial involved (an independent
/// reference for the tests), with
/// the hysteretic suspension eps2 (1 + i g) and a damper eta in parallel, kappa > 0:
/// a complex 6x6 matrix for g > 0.
pub fn state_space_roots(p: &Params) -> Vec<huntmap::characteristic::C64> {
    let w = 1.0 / p.v;
    use nalgebra::{Complex, Matrix3, Matrix6};
    let m = Matrix3::new(
        p.kappa,
        0.0,
        0.0,
        0.0,
        p.kappa * p.j,
        0.0,
        0.0,
        0.0,
        0.5 * p.rho_b,
    );
    let c = Matrix3::new(
        p.mu_lat * w + p.eta,
        0.0,
        -p.eta,
        0.0,
        p.mu * w,
        0.0,
        -p.eta,
        0.0,
        p.eta,
    );
    let e = Complex::new(p.eps2, p.eps2 * p.g);
    let re = |x: f64| Complex::new(x, 0.0);
    let k = Matrix3::new(
        re(p.eps2g) + e,
        re(-p.mu_lat),
        -e,
        re(p.mu * p.alpha),
        re(0.0),
        re(0.0),
        -e,
        re(0.0),
        e,
    );
    let minv = m.try_inverse().unwrap().map(re);
    let (mk, mc) = (minv * k, minv * c.map(re));
    let a = Matrix6::from_fn(|i, j| match (i < 3, j < 3) {
        (true, true) => re(0.0),
        (true, false) => re(f64::from(j - 3 == i)),
        (false, true) => -mk[(i - 3, j)],
        (false, false) => -mc[(i - 3, j - 3)],
    });
    a.eigenvalues().unwrap().iter().copied().collect()
}

/// A small xorshift generator for seeded random test cases.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// A factor in [1/e^w, e^w].
    pub fn factor(&mut self, w: f64) -> f64 {
        (w * (2.0 * self.next() - 1.0)).exp()
    }
}

/// A built-in vehicle of members and elements with every mass, inertia, contact
/// and element value scaled by a random factor; `massless` wheelsets get zero
/// mass and yaw inertia (first-order coordinates, the paper's kappa = 0).
pub fn random_vehicle(
    name: &str,
    rng: &mut Rng,
    massless: bool,
) -> huntmap::general::GeneralVehicle {
    let mut v = huntmap::general::builtin(name).unwrap().unwrap();
    for m in &mut v.members {
        m.mass *= rng.factor(0.7);
        m.yaw_inertia *= rng.factor(0.7);
        if let Some(c) = &mut m.contact {
            c.f11 *= rng.factor(0.7);
            c.f22 *= rng.factor(0.7);
            c.conicity *= rng.factor(0.7);
            if massless {
                m.mass = 0.0;
                m.yaw_inertia = 0.0;
            }
        }
    }
    for e in &mut v.elements {
        e.value *= rng.factor(1.5);
    }
    v.name = format!("random {name}");
    v
}

/// The built-in vehicle with each non-dimensional group (alpha, rho, sigma, h,
/// j, mu, mu_lat, eps2, eps2g) multiplied by its own log-uniform factor in
/// [0.1, 10], drawn in that order: a random physically valid vehicle.
pub fn spread_vehicle(rng: &mut huntmap::fuzz::Rng) -> huntmap::model::Vehicle {
    let mut v = vehicle::builtin();
    let mut spread = |x: f64| x * rng.log_uniform(0.1, 10.0);
    v.nd.alpha = spread(v.nd.alpha);
    v.nd.rho = spread(v.nd.rho);
    v.nd.sigma = spread(v.nd.sigma);
    v.nd.h = spread(v.nd.h);
    v.nd.j = spread(v.nd.j);
    v.nd.mu = spread(v.nd.mu);
    v.nd.mu_lat = spread(v.nd.mu_lat);
    v.nd.eps2 = spread(v.nd.eps2);
    v.nd.eps2g = spread(v.nd.eps2g);
    v
}
