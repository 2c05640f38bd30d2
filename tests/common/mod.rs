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
