//! Helpers shared by the integration tests.
#![allow(dead_code)]

use huntmap::model::{Group, Params};
use huntmap::vehicle;

/// |a - b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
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
