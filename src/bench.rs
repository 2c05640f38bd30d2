//! Throughput of the f64 reference path (`huntmap bench`). Timings belong here, in
//! a command anyone can rerun, never in a test.

use crate::error::{Error, Result};
use crate::grid::{Axis, Grid, Quantity};
use crate::map::{map_grid, Backend, MapOptions, MapSummary, Precision};
use crate::model::{Group, Units, Vehicle};
use rayon::prelude::*;
use std::time::Instant;

/// The stated grid of the root benchmark.
#[derive(Debug, Clone, Copy)]
pub struct RootsGrid {
    pub n_speed: usize,
    pub n_eps2: usize,
    pub speed_ft_s: (f64, f64),
    /// log-spaced
    pub eps2: (f64, f64),
    pub g: f64,
    pub kappa: f64,
}

impl Default for RootsGrid {
    fn default() -> Self {
        RootsGrid {
            n_speed: 512,
            n_eps2: 512,
            speed_ft_s: (1.0, 250.0),
            eps2: (0.01, 100.0),
            g: 0.5,
            kappa: 1.0,
        }
    }
}

/// Result of one throughput measurement.
#[derive(Debug, Clone, Copy)]
pub struct Throughput {
    pub threads: usize,
    pub points: usize,
    pub seconds: f64,
    /// Points whose roots failed the residual check (should be 0).
    pub failures: usize,
}

impl Throughput {
    pub fn points_per_second(&self) -> f64 {
        self.points as f64 / self.seconds
    }
}

/// f64 roots plus mode labelling of the lateral group at every point of `grid`, on
/// `threads` threads.
pub fn roots_throughput(vehicle: &Vehicle, grid: &RootsGrid, threads: usize) -> Result<Throughput> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Error::Request(format!("cannot start {threads} threads: {e}")))?;
    let mut base = vehicle.params(Group::Lateral, 1.0);
    base.g = grid.g;
    base.kappa = grid.kappa;
    let (v0, v1) = (
        vehicle.v_from_ft_s(grid.speed_ft_s.0),
        vehicle.v_from_ft_s(grid.speed_ft_s.1),
    );
    let (e0, e1) = (grid.eps2.0.ln(), grid.eps2.1.ln());
    let (nx, ny) = (grid.n_speed, grid.n_eps2);
    let start = Instant::now();
    let failures: usize = pool.install(|| {
        (0..nx * ny)
            .into_par_iter()
            .map(|i| {
                let (ix, iy) = (i % nx, i / nx);
                let mut p = base;
                p.v = v0 + (v1 - v0) * ix as f64 / (nx - 1) as f64;
                p.eps2 = (e0 + (e1 - e0) * iy as f64 / (ny - 1) as f64).exp();
                match p.modes() {
                    Ok(m) if m.least_stable().is_some() => 0,
                    _ => 1,
                }
            })
            .sum()
    });
    Ok(Throughput {
        threads,
        points: nx * ny,
        seconds: start.elapsed().as_secs_f64(),
        failures,
    })
}

/// Speed 5-250 ft/s x eps2 0.01-100 (log), `size` points each, with `g` and `kappa`.
fn speed_eps2_grid(size: usize, g: f64, kappa: f64) -> Result<Grid> {
    Grid::new(
        vec![
            Axis {
                quantity: Quantity::Speed,
                start: 5.0,
                end: 250.0,
                count: size,
                log: false,
            },
            Axis {
                quantity: Quantity::Eps2,
                start: 0.01,
                end: 100.0,
                count: size,
                log: true,
            },
        ],
        vec![(Quantity::G, g), (Quantity::Kappa, kappa)],
        Units::Imperial,
    )
}

/// The stated grid of the mapping benchmark: speed 5-250 ft/s x eps2 0.01-100 (log),
/// lateral group, kappa = 1, g = 0.5.
pub fn map_bench_grid(size: usize) -> Result<Grid> {
    speed_eps2_grid(size, 0.5, 1.0)
}

/// One mapping run of the benchmark grid on one backend, outputs discarded.
pub fn map_throughput(
    vehicle: &Vehicle,
    size: usize,
    backend: Backend,
    precision: Precision,
) -> Result<MapSummary> {
    let grid = map_bench_grid(size)?;
    let opts = MapOptions {
        backend,
        cpu_precision: precision,
        quiet: true,
        ..MapOptions::default()
    };
    map_grid(vehicle, &grid, &[Group::Lateral], &opts, |_| Ok(()))
}

/// Trace-and-refine time of the boundaries of the Fig. 6 plane (speed 5-250 ft/s x
/// eps2 0.01-100 log, g = 0.5, kappa = 0, lateral group) at `size` x `size`,
/// excluding the grid evaluation: (seconds, stats).
pub fn boundary_time(
    vehicle: &Vehicle,
    size: usize,
) -> Result<(f64, crate::boundary::BoundaryStats)> {
    let grid = speed_eps2_grid(size, 0.5, 0.0)?;
    let mut b = crate::boundary::Boundaries::new(vehicle, &grid, &[Group::Lateral])?;
    let opts = MapOptions {
        backend: Backend::Cpu,
        quiet: true,
        ..MapOptions::default()
    };
    let mut seconds = 0.0;
    map_grid(vehicle, &grid, &[Group::Lateral], &opts, |t| {
        let t0 = Instant::now();
        b.push_tile(t)?;
        seconds += t0.elapsed().as_secs_f64();
        Ok(())
    })?;
    Ok((seconds, b.stats))
}

/// End-to-end time of the default design chart (1024 x 64 x 512 stiffness x damping
/// x speed, both groups, kappa = 1, CPU): map, reduce, refine, optimum, render (to
/// memory). Returns (seconds, worst case in the robust optimum's box, ft/s).
pub fn design_time(vehicle: &Vehicle) -> Result<(f64, Option<f64>)> {
    use crate::design::{analyse, chart, design, DesignRequest};
    let start = Instant::now();
    let req = DesignRequest {
        vehicle: vehicle.clone(),
        stiffness: Axis {
            quantity: Quantity::Eps2,
            start: 0.01,
            end: 100.0,
            count: 1024,
            log: true,
        },
        damping: Axis {
            quantity: Quantity::G,
            start: 0.0,
            end: 2.0,
            count: 64,
            log: false,
        },
        speed: Axis {
            quantity: Quantity::Speed,
            start: 1.0,
            end: 250.0,
            count: 512,
            log: false,
        },
        kappa: 1.0,
        groups: vec![Group::Lateral, Group::Yaw],
        units: Units::Imperial,
        options: MapOptions {
            backend: Backend::Cpu,
            quiet: true,
            ..MapOptions::default()
        },
        min_damping: 0.0,
        tolerance: [0.05, 0.05],
    };
    let d = design(&req)?;
    let a = analyse(&req, &d)?;
    let png = crate::render::render(&chart(&req, &d, &a)?)?;
    std::hint::black_box(png);
    Ok((start.elapsed().as_secs_f64(), a.robust_worst.speed_ft_s))
}
