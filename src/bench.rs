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

/// The runs of the mapping benchmark: the name printed, the backend and the
/// kernel's precision (the GPU entry stands for [`gpu_lines`], which runs the
/// f32 shader and, where the adapter has SHADER_F64, the f64 build).
pub const MAP_RUNS: [(&str, Backend, Precision); 3] = [
    ("cpu f64", Backend::Cpu, Precision::F64),
    ("cpu f32", Backend::Cpu, Precision::F32),
    ("gpu f32", Backend::Gpu, Precision::F32),
];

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

/// The default design chart's request (1024 x 64 x 512 stiffness x damping x
/// speed, both groups, kappa = 1, CPU f64).
fn design_request(vehicle: &Vehicle) -> crate::design::DesignRequest {
    crate::design::DesignRequest {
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
    }
}

/// End-to-end time of the default design chart (1024 x 64 x 512 stiffness x damping
/// x speed, both groups, kappa = 1, CPU): map, reduce, refine, optimum, render (to
/// memory). Returns (seconds, worst case in the robust optimum's box, ft/s).
pub fn design_time(vehicle: &Vehicle) -> Result<(f64, Option<f64>)> {
    use crate::design::{analyse, chart, design};
    let start = Instant::now();
    let req = design_request(vehicle);
    let d = design(&req)?;
    let a = analyse(&req, &d)?;
    let png = crate::render::render(&chart(&req, &d, &a)?)?;
    std::hint::black_box(png);
    Ok((
        start.elapsed().as_secs_f64(),
        a.robust.and_then(|r| r.worst.speed_ft_s),
    ))
}

/// One way of the design chart's reduction along speed, timed.
#[derive(Debug, Clone)]
pub struct ReductionLine {
    pub name: &'static str,
    /// Wall seconds and CPU seconds of each repeat.
    pub wall: Vec<f64>,
    pub cpu: Vec<f64>,
    /// Points of the volume the field kernel evaluated.
    pub points: u64,
}

/// The default design chart's reduction along speed (CPU f64) both ways,
/// interleaved, `repeats` times each: the whole volume's tiles
/// (`design::reduce::mapped`) and the sign-only path's plan with the field
/// marched up to it (`design::reduce::sign_first`). Errors if the two differ
/// in any cell.
pub fn design_reductions(vehicle: &Vehicle, repeats: usize) -> Result<[ReductionLine; 2]> {
    use crate::design::reduce::{mapped, sign_first};
    let req = design_request(vehicle);
    let grid = Grid::new(
        vec![req.stiffness, req.damping, req.speed],
        vec![(Quantity::Kappa, req.kappa)],
        req.units,
    )?;
    let mut lines = [
        ReductionLine {
            name: "whole volume mapped",
            wall: vec![],
            cpu: vec![],
            points: 0,
        },
        ReductionLine {
            name: "sign first, field up to it",
            wall: vec![],
            cpu: vec![],
            points: 0,
        },
    ];
    for _ in 0..repeats.max(1) {
        let mut got = Vec::new();
        for (i, line) in lines.iter_mut().enumerate() {
            let (t0, c0) = (Instant::now(), cpu_seconds());
            let r = if i == 0 {
                mapped(&req, &grid)?
            } else {
                sign_first(&req, &grid)?
            };
            line.wall.push(t0.elapsed().as_secs_f64());
            line.cpu.push(cpu_seconds() - c0);
            line.points = r.points;
            got.push(r.columns);
        }
        if got[0] != got[1] {
            return Err(Error::Numerical("the two design reductions differ".into()));
        }
    }
    Ok(lines)
}

/// Process CPU time (user + system, all threads) in seconds, from getrusage; the
/// wall clock where that is unavailable.
pub fn cpu_seconds() -> f64 {
    #[cfg(unix)]
    {
        // SAFETY: getrusage writes into the struct we own
        let mut u: libc::rusage = unsafe { std::mem::zeroed() };
        if unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } == 0 {
            let t = |v: libc::timeval| v.tv_sec as f64 + v.tv_usec as f64 * 1e-6;
            return t(u.ru_utime) + t(u.ru_stime);
        }
    }
    static START: std::sync::OnceLock<Instant> = std::sync::OnceLock::new();
    START.get_or_init(Instant::now).elapsed().as_secs_f64() * rayon::current_num_threads() as f64
}

/// Wall and CPU seconds of one timed run.
#[derive(Debug, Clone, Copy)]
pub struct Sample {
    pub wall: f64,
    pub cpu: f64,
}

/// Runs `f` `repeats` times, timing each.
pub fn repeat(repeats: usize, mut f: impl FnMut() -> Result<()>) -> Result<Vec<Sample>> {
    let mut v = Vec::with_capacity(repeats);
    for _ in 0..repeats.max(1) {
        let (w0, c0) = (Instant::now(), cpu_seconds());
        f()?;
        v.push(Sample {
            wall: w0.elapsed().as_secs_f64(),
            cpu: cpu_seconds() - c0,
        });
    }
    Ok(v)
}

/// Minimum and median of xs.
pub fn min_median(xs: &[f64]) -> (f64, f64) {
    let mut s = xs.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    let n = s.len();
    let med = if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    (s[0], med)
}

/// Rates of `points` per run over the samples: (points/s best, median; points per
/// CPU-second best, median).
pub fn rates(points: usize, samples: &[Sample]) -> [f64; 4] {
    let (wmin, wmed) = min_median(&samples.iter().map(|s| s.wall).collect::<Vec<_>>());
    let (cmin, cmed) = min_median(&samples.iter().map(|s| s.cpu.max(1e-9)).collect::<Vec<_>>());
    let p = points as f64;
    [p / wmin, p / wmed, p / cmin, p / cmed]
}

/// The kernel's set-up of the mapping benchmark grid (`map_bench_grid(size)`),
/// lateral group only: (setup, xs, ys).
pub fn kernel_setup<T: crate::cpu::real::Real>(
    vehicle: &Vehicle,
    size: usize,
) -> Result<(crate::cpu::stability::Setup<T>, Vec<T>, Vec<T>)> {
    kernel_setup_g(vehicle, size, 0.5)
}

/// [`kernel_setup`] with loss factor `g`.
pub fn kernel_setup_g<T: crate::cpu::real::Real>(
    vehicle: &Vehicle,
    size: usize,
    g: f64,
) -> Result<(crate::cpu::stability::Setup<T>, Vec<T>, Vec<T>)> {
    use crate::cpu::stability::{Point, Setup};
    let grid = speed_eps2_grid(size, g, 1.0)?;
    let p = grid.base_params(vehicle, Group::Lateral)?;
    let f = T::from_f64;
    let base: Point<T> = crate::map::to_point(&p);
    let cv = |x: Vec<f64>| x.into_iter().map(f).collect::<Vec<T>>();
    let s = Setup {
        base,
        rho_b: [f(p.rho_b), f(p.rho_b)],
        n_groups: 1,
        x_param: grid.axes[0].quantity.param() as u32,
        y_param: grid.axes[1].quantity.param() as u32,
        nx: size as u32,
        ny: size as u32,
    };
    Ok((
        s,
        cv(grid.model_values(0, vehicle)?),
        cv(grid.model_values(1, vehicle)?),
    ))
}

/// One timed kernel: what it is, rates ([`rates`]).
#[derive(Debug, Clone)]
pub struct KernelLine {
    pub name: String,
    pub rates: [f64; 4],
}

/// The field kernel on the benchmark grid: the scalar twin (the kernel before the
/// lanes) and the lane kernel at every instruction level this CPU runs, f64 and
/// f32, `repeats` runs each, tiles of 512 rows as `huntmap map` uses. The runs
/// of one precision are interleaved (scalar twin, each level, scalar twin, ...),
/// so that a change of the shared machine's speed during the measurement falls
/// on every line alike and the ratios stay comparable.
pub fn kernel_lines(vehicle: &Vehicle, size: usize, repeats: usize) -> Result<Vec<KernelLine>> {
    use crate::cpu::lanes::{run_tile_at, Level};
    fn one<T: crate::cpu::real::Real>(
        vehicle: &Vehicle,
        size: usize,
        repeats: usize,
        prec: &str,
        out: &mut Vec<KernelLine>,
    ) -> Result<()> {
        let (s, xs, ys) = kernel_setup::<T>(vehicle, size)?;
        let rows = (1 << 20) / size.max(1);
        let tiles = |f: &dyn Fn(&crate::cpu::stability::Setup<T>, &[T]) -> Vec<f32>| {
            for r0 in (0..size).step_by(rows.max(1)) {
                let r1 = (r0 + rows).min(size);
                let mut t = s;
                t.ny = (r1 - r0) as u32;
                std::hint::black_box(f(&t, &ys[r0..r1]));
            }
        };
        // the scalar twin (None) and the levels with lanes (f64 at the
        // baseline is the scalar twin itself)
        let mut kernels: Vec<Option<Level>> = vec![None];
        kernels.extend(
            Level::all_available()
                .into_iter()
                .filter(|&l| crate::cpu::lanes::has_lanes(l, std::mem::size_of::<T>()))
                .map(Some),
        );
        let mut samples: Vec<Vec<Sample>> = vec![Vec::new(); kernels.len()];
        for _ in 0..repeats.max(1) {
            for (k, kernel) in kernels.iter().enumerate() {
                samples[k].extend(repeat(1, || {
                    match *kernel {
                        None => tiles(&|t, y| crate::cpu::run_tile(t, &xs, y)),
                        Some(level) => tiles(&|t, y| run_tile_at(level, t, &xs, y)),
                    }
                    Ok(())
                })?);
            }
        }
        for (kernel, sm) in kernels.iter().zip(&samples) {
            let name = match *kernel {
                None => format!("{prec} scalar twin (the kernel before the lanes)"),
                Some(level) => {
                    let l = crate::cpu::lanes::lanes(level, std::mem::size_of::<T>());
                    format!("{prec} lanes, {} ({l} rows per block)", level.name())
                }
            };
            out.push(KernelLine {
                name,
                rates: rates(size * size, sm),
            });
        }
        Ok(())
    }
    let mut out = vec![];
    one::<f64>(vehicle, size, repeats, "f64", &mut out)?;
    one::<f32>(vehicle, size, repeats, "f32", &mut out)?;
    Ok(out)
}

fn rate_text(r: &[f64; 4]) -> String {
    format!(
        "{:>6.2} / {:>6.2} M points/s, {:>6.2} / {:>6.2} M points per CPU-second",
        r[0] * 1e-6,
        r[1] * 1e-6,
        r[2] * 1e-6,
        r[3] * 1e-6
    )
}

/// Prints the kernel comparison of `huntmap bench` (best / median of `repeats`
/// runs; ratios to the scalar twin of the same precision from the medians).
pub fn print_kernels(vehicle: &Vehicle, size: usize, repeats: usize) -> Result<()> {
    println!(
        "field kernel alone: {size} x {size} speed 5-250 ft/s x eps2 0.01-100 (log), lateral group, kappa = 1, g = 0.5, {} thread(s), {} runs each, interleaved, best / median (ratios: median to median):",
        rayon::current_num_threads(),
        repeats
    );
    let lines = kernel_lines(vehicle, size, repeats)?;
    let mut base = [0.0; 4];
    for l in &lines {
        if l.name.contains("scalar") {
            base = l.rates;
        }
        println!(
            "  {:<44} {}  (x{:.2} per CPU-second, x{:.2} points/s vs the scalar twin)",
            l.name,
            rate_text(&l.rates),
            l.rates[3] / base[3],
            l.rates[1] / base[1]
        );
    }
    Ok(())
}

/// The sign-only path (`crate::cpu::sign`) on the benchmark grid at loss factor
/// `g`, all threads: (rates, undecided points), beside the scalar twin's rates on
/// the same grid.
pub fn sign_line(
    vehicle: &Vehicle,
    size: usize,
    g: f64,
    repeats: usize,
) -> Result<([f64; 4], usize, [f64; 4])> {
    use crate::cpu::sign::{sign_row, Sign};
    let (s, xs, ys) = kernel_setup_g::<f64>(vehicle, size, g)?;
    let mut undecided = 0;
    // interleaved with the scalar twin's runs, as the kernel lines are
    let (mut samples, mut scalar) = (Vec::new(), Vec::new());
    for _ in 0..repeats.max(1) {
        samples.extend(repeat(1, || {
            undecided = ys
                .par_iter()
                .map(|&y| {
                    let mut p = s.base;
                    p.set(s.y_param, y);
                    let mut out = vec![Sign::Undecided; xs.len()];
                    sign_row(&p, s.x_param, &xs, &mut out);
                    out.iter().filter(|&&s| s == Sign::Undecided).count()
                })
                .sum();
            Ok(())
        })?);
        scalar.extend(repeat(1, || {
            std::hint::black_box(crate::cpu::run_tile(&s, &xs, &ys));
            Ok(())
        })?);
    }
    Ok((
        rates(size * size, &samples),
        undecided,
        rates(size * size, &scalar),
    ))
}

/// Prints the sign-only lines of `huntmap bench`.
pub fn print_sign(vehicle: &Vehicle, size: usize, repeats: usize) -> Result<()> {
    println!(
        "sign only (Sturm chains, no roots; src/cpu/sign.rs, `sign_row`): {size} x {size}, same plane, kappa = 1, best / median of {repeats}, interleaved with the scalar twin's runs (ratios: median to median):"
    );
    for g in [0.0, 0.5] {
        let (r, undecided, sc) = sign_line(vehicle, size, g, repeats)?;
        println!(
            "  g = {g}: {}  (x{:.2} per CPU-second vs the scalar twin's {:.2} M on this grid; {:.2} % undecided, left to the roots)",
            rate_text(&r),
            r[3] / sc[3],
            sc[3] * 1e-6,
            100.0 * undecided as f64 / (size * size) as f64
        );
    }
    Ok(())
}

/// The GPU lines of `huntmap bench`: whole maps of the mapping benchmark grid
/// (`map_bench_grid(size)`, lateral group, outputs discarded) on the GPU,
/// `repeats` runs each.
#[derive(Debug, Clone)]
pub struct GpuLine {
    /// Compact output (`MapOptions::compact`, what a map of the field alone reads
    /// back) or the full 16 bytes per point and group.
    pub compact: bool,
    /// The shader's f64 build (`--precision f64` on an adapter with SHADER_F64)
    /// rather than the f32 shader.
    pub f64: bool,
    /// e.g. "gpu-f32 (llvmpipe ...)".
    pub backend: String,
    pub points: u64,
    pub tiles: usize,
    /// Points per second of tile evaluation (`compute_seconds`): best, median.
    pub rate: (f64, f64),
    /// The host's share of the tile evaluation time (copy out of the mapped
    /// buffers, scan, CPU recompute; `TileStats::host_seconds` over
    /// `compute_seconds`): least, median.
    pub host_share: (f64, f64),
    /// Bytes read back per point and group.
    pub bytes_per_point: f64,
    pub recomputed: u64,
}

impl GpuLine {
    pub fn text(&self) -> String {
        format!(
            "gpu {}, {} output: {:>10.0} / {:>10.0} points/s (best / median); host share {:.2} % / {:.2} % (least / median: copy, scan and CPU recompute over the time in the tiles); {:.2} bytes read back per point and group; {} tiles, {} in flight; {}; {} recomputed in f64",
            if self.f64 { "f64" } else { "f32" },
            if self.compact { "compact" } else { "full" },
            self.rate.0,
            self.rate.1,
            100.0 * self.host_share.0,
            100.0 * self.host_share.1,
            self.bytes_per_point,
            self.tiles,
            crate::gpu::IN_FLIGHT,
            self.backend,
            self.recomputed
        )
    }
}

/// [`GpuLine`]s of the compact and the full output of the f32 shader, then of
/// its f64 build where the adapter has SHADER_F64; `None` without an adapter.
pub fn gpu_lines(vehicle: &Vehicle, size: usize, repeats: usize) -> Result<Option<Vec<GpuLine>>> {
    use crate::tiles::{map_tiles, TileRequest};
    let grid = map_bench_grid(size)?;
    let mut out = vec![];
    for (f64, compact) in [(false, true), (false, false), (true, true), (true, false)] {
        let opts = MapOptions {
            backend: Backend::Gpu,
            cpu_precision: if f64 { Precision::F64 } else { Precision::F32 },
            quiet: true,
            compact,
            ..MapOptions::default()
        };
        let req = TileRequest {
            vehicle,
            grid: &grid,
            groups: &[Group::Lateral],
            options: &opts,
        };
        let mut runs = vec![];
        for _ in 0..repeats.max(1) {
            let s = map_tiles(&req, &mut crate::progress::TileBar::new(true), |_| Ok(()))?;
            if !s.backend.starts_with("gpu") {
                return Ok(None);
            }
            if f64 && !s.backend.starts_with("gpu-f64") {
                // the adapter lacks SHADER_F64: the f32 lines are all there is
                return Ok(Some(out));
            }
            runs.push(s);
        }
        // best and median rate: from the least and the median time
        let secs = min_median(
            &runs
                .iter()
                .map(|s| s.compute_seconds.max(1e-9))
                .collect::<Vec<_>>(),
        );
        let points = runs[0].points_computed as f64;
        let share = min_median(
            &runs
                .iter()
                .map(|s| s.host_seconds / s.compute_seconds.max(1e-9))
                .collect::<Vec<_>>(),
        );
        let s = &runs[0];
        out.push(GpuLine {
            compact,
            f64,
            backend: s.backend.clone(),
            points: s.points_computed,
            tiles: s.tiles,
            rate: (points / secs.0, points / secs.1),
            host_share: share,
            bytes_per_point: s.readback_bytes as f64 / s.points_computed.max(1) as f64,
            recomputed: s.recomputed_points,
        });
    }
    Ok(Some(out))
}
