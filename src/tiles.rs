//! The mapper: evaluates a grid tile by tile on the chosen backend and streams the
//! tiles to a sink, so memory is bounded by the tile, not the grid.
//!
//! It takes a plain request ([`TileRequest`]: vehicle, grid, groups, options) and
//! a progress observer ([`crate::progress::TileProgress`]), hands each [`Tile`]
//! of kernel output ([`OutPoint`]s) to a sink in map order and returns what it
//! did ([`TileStats`]); it writes no files. The sinks (field, regions,
//! boundaries, layers, design) and the run layer (`crate::run`) sit above it.

use crate::cpu::lanes::run_tile_points_into;
use crate::cpu::real::Real;
use crate::cpu::stability::{Point, Setup, P_NONE};
use crate::error::{Error, Result};
use crate::gpu::{GpuContext, GpuError, PendingTile, TileOutput, IN_FLIGHT};
use crate::grid::Grid;
use crate::kernel::OutPoint;
use crate::model::{Group, Param, Params, Vehicle};
use crate::progress::TileProgress;
use rayon::prelude::*;
use std::collections::VecDeque;

/// Which hardware evaluates the kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    /// A hardware GPU when there is one, the CPU twin otherwise.
    Auto,
    /// The GPU, software adapters included; the CPU when there is no adapter.
    Gpu,
    /// The CPU twin.
    Cpu,
}

/// Precision of the kernel: of the CPU twin, and on the GPU f64 selects the
/// shader's f64 build where the adapter has `Features::SHADER_F64` (the f32
/// shader otherwise; the backend name says which, "gpu-f64 (...)" or
/// "gpu-f32 (...)").
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Precision {
    F32,
    F64,
}

#[derive(Debug, Clone)]
pub struct MapOptions {
    pub backend: Backend,
    pub cpu_precision: Precision,
    /// No progress bar.
    pub quiet: bool,
    /// Upper bound on the points of one tile (all groups count once); None: the
    /// backend's own size ([`TILE_POINTS`] on the CPU, the device's
    /// [`crate::gpu::GpuContext::device_tile_points`] on a GPU). Outputs do not
    /// depend on it.
    pub tile_points: Option<usize>,
    /// Test hook: make the GPU fail the tile with this index.
    pub inject_gpu_failure_at: Option<usize>,
    /// Only these global rows (z-major: row = iz * ny + iy), [start, end): one slab
    /// of a grid split for a batch scheduler (`--tile I/N`).
    pub rows: Option<(usize, usize)>,
    /// The sink reads only the largest growth rate of each point and group (a
    /// map of the field alone, `design`): the GPU writes its compact output
    /// (`crate::kernel::COMPACT_BYTES` per point and group instead of
    /// [`OutPoint::BYTES`]) and the GPU tiles' points are
    /// [`OutPoint::growth_only`] (NaN frequency and constituents). The CPU
    /// backends write every value either way.
    pub compact: bool,
}

/// The CPU's tile, and a software adapter's: a million points (32 MiB of output
/// for two groups).
pub const TILE_POINTS: usize = 1 << 20;

impl Default for MapOptions {
    fn default() -> Self {
        MapOptions {
            backend: Backend::Auto,
            cpu_precision: Precision::F64,
            quiet: false,
            tile_points: None,
            inject_gpu_failure_at: None,
            rows: None,
            compact: false,
        }
    }
}

/// One evaluated tile: rows `row0 .. row0 + rows` of z slice `iz`, every group.
#[derive(Debug, Clone)]
pub struct Tile {
    pub iz: usize,
    pub row0: usize,
    pub rows: usize,
    pub nx: usize,
    pub groups: Vec<Group>,
    /// The kernel's output, [group][row][x]: one [`OutPoint`] per point and group.
    pub data: Vec<OutPoint>,
}

impl Tile {
    /// Points of the tile per group (rows x columns).
    pub fn len(&self) -> usize {
        self.rows * self.nx
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The output of group `slot` at row `row` (of the tile) and column `ix`.
    pub fn value(&self, slot: usize, row: usize, ix: usize) -> &OutPoint {
        &self.data[(slot * self.rows + row) * self.nx + ix]
    }

    /// The output of group `slot` at point `i` of the tile (C order: i = row * nx + ix).
    pub fn at(&self, slot: usize, i: usize) -> &OutPoint {
        &self.data[slot * self.len() + i]
    }

    /// Every point of group `slot`, C order.
    pub fn group(&self, slot: usize) -> &[OutPoint] {
        let n = self.len();
        &self.data[slot * n..(slot + 1) * n]
    }

    /// Row `row` (of the tile) of group `slot`.
    pub fn row(&self, slot: usize, row: usize) -> &[OutPoint] {
        let i = (slot * self.rows + row) * self.nx;
        &self.data[i..i + self.nx]
    }

    /// The outputs of every group at point `i` of the tile, in group order.
    pub fn groups_at(&self, i: usize) -> impl Iterator<Item = &OutPoint> + '_ {
        (0..self.groups.len()).map(move |s| self.at(s, i))
    }

    /// Largest growth rate over the groups, per point of the tile, C order (in
    /// parallel over the points).
    pub fn max_growth(&self) -> Vec<f32> {
        (0..self.len())
            .into_par_iter()
            .map(|i| {
                self.groups_at(i)
                    .map(|o| o.growth)
                    .fold(f32::NEG_INFINITY, f32::max)
            })
            .collect()
    }
}

/// What the mapper did (the run layer's `MapSummary` adds what its sinks found).
#[derive(Debug, Clone, Default)]
pub struct TileStats {
    /// e.g. "cpu-f64" or "gpu-f32 (llvmpipe ...)".
    pub backend: String,
    pub points: u64,
    /// Points this run computed (all of them, or its slab's).
    pub points_computed: u64,
    pub tiles: usize,
    /// Points whose kernel roots failed their checks and were recomputed with the
    /// f64 reference.
    pub recomputed_points: u64,
    /// GPU tiles that failed and were re-run on the CPU.
    pub gpu_tiles_failed: usize,
    pub notices: Vec<String>,
    /// Wall time of the whole run.
    pub seconds: f64,
    /// Wall time spent evaluating tiles (no device set-up, no output).
    pub compute_seconds: f64,
    /// The host's share of `compute_seconds`: copying the GPU's tiles out of the
    /// mapped buffers and into point order, scanning every tile for points whose
    /// roots failed, and recomputing those (and failed GPU tiles) on the CPU.
    pub host_seconds: f64,
    /// Bytes read back from the GPU.
    pub readback_bytes: u64,
}

/// What the mapper is asked: a grid of one vehicle, for one or two groups.
#[derive(Debug, Clone, Copy)]
pub struct TileRequest<'a> {
    pub vehicle: &'a Vehicle,
    pub grid: &'a Grid,
    pub groups: &'a [Group],
    pub options: &'a MapOptions,
}

enum Engine {
    Cpu(Precision),
    Gpu(Box<GpuContext>),
}

/// Picks the engine; every fallback is one notice line. On the GPU, f64
/// precision runs the shader's f64 build where the adapter has it.
fn open_engine(opts: &MapOptions, notices: &mut Vec<String>) -> Engine {
    let Some(ctx) = gpu_to_use(opts, notices) else {
        return Engine::Cpu(opts.cpu_precision);
    };
    let mut ctx = Box::new(ctx);
    ctx.inject_failure_at = opts.inject_gpu_failure_at;
    match ctx.prepare(opts.compact) {
        Ok(()) => Engine::Gpu(ctx),
        Err(e) => {
            notices.push(format!("GPU unusable ({e}); using the CPU backend"));
            Engine::Cpu(opts.cpu_precision)
        }
    }
}

/// The GPU the options select, not yet prepared; None (with the notice why)
/// where they select the CPU.
fn gpu_to_use(opts: &MapOptions, notices: &mut Vec<String>) -> Option<GpuContext> {
    if !gpu_wanted(opts, notices) {
        return None;
    }
    match GpuContext::open_with(opts.cpu_precision == Precision::F64) {
        Ok(Some(ctx)) => Some(ctx),
        Ok(None) => {
            notices.push(NO_ADAPTER.into());
            None
        }
        Err(e) => {
            notices.push(format!("GPU unusable ({e}); using the CPU backend"));
            None
        }
    }
}

const NO_ADAPTER: &str = "no GPU adapter found; using the CPU backend";

/// Whether the options send the work to the GPU, from the adapter's
/// description alone (probed once per process; no device is opened): not for
/// `Backend::Cpu`, where there is no adapter, or where `Backend::Auto` finds
/// only a software one (each with its notice).
fn gpu_wanted(opts: &MapOptions, notices: &mut Vec<String>) -> bool {
    if opts.backend == Backend::Cpu {
        return false;
    }
    let Some(adapter) = crate::gpu::probe() else {
        notices.push(NO_ADAPTER.into());
        return false;
    };
    let info = adapter.get_info();
    if opts.backend == Backend::Auto && info.device_type == wgpu::DeviceType::Cpu {
        notices.push(format!(
            "only a software GPU adapter ({}) found; using the CPU backend, which is faster (--backend gpu forces the adapter)",
            info.name
        ));
        return false;
    }
    true
}

/// Prints each notice the first time this process gives it.
fn announce(notices: &[String]) {
    for n in notices.iter().filter(|n| crate::gpu::first_notice(n)) {
        crate::output::note(&format!("huntmap: {n}"));
    }
}

/// Whether [`map_tiles`] would evaluate on the CPU with these options (the
/// notice why, no adapter or only a software one, is printed as the mapper
/// prints it), without opening a device. A GPU it would use answers false:
/// the mapper opens and prepares it, and falls back to the CPU itself where
/// that fails.
pub fn runs_on_cpu(opts: &MapOptions) -> bool {
    let mut notices = Vec::new();
    let cpu = !gpu_wanted(opts, &mut notices);
    announce(&notices);
    cpu
}

fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F32 => "cpu-f32",
        Precision::F64 => "cpu-f64",
    }
}

/// The kernel's point (CPU twin and shader layout) of a parameter set, in T.
pub fn to_point<T: Real>(p: &Params) -> Point<T> {
    Point {
        alpha: T::from_f64(p.alpha),
        rho_b: T::from_f64(p.rho_b),
        j: T::from_f64(p.j),
        mu: T::from_f64(p.mu),
        mu_lat: T::from_f64(p.mu_lat),
        eps2: T::from_f64(p.eps2),
        eps2g: T::from_f64(p.eps2g),
        g: T::from_f64(p.g),
        kappa: T::from_f64(p.kappa),
        eta: T::from_f64(p.eta),
        v: T::from_f64(p.v),
    }
}

fn code(p: Param) -> u32 {
    p as u32
}

fn setup<T: Real>(
    base: &Params,
    rho_b: [f64; 2],
    slots: usize,
    x: Param,
    y: Option<Param>,
    nx: usize,
    ny: usize,
) -> Setup<T> {
    Setup {
        base: to_point(base),
        rho_b: [T::from_f64(rho_b[0]), T::from_f64(rho_b[1])],
        n_groups: slots as u32,
        x_param: code(x),
        y_param: y.map_or(P_NONE, code),
        nx: nx as u32,
        ny: ny as u32,
    }
}

fn cpu_tile<T: Real>(s: &Setup<T>, xs: &[f64], ys: &[f64]) -> Vec<OutPoint> {
    cpu_tile_into(s, xs, ys, Vec::new())
}

/// [`cpu_tile`] into `buffer`'s allocation (a previous tile's, reused).
fn cpu_tile_into<T: Real>(
    s: &Setup<T>,
    xs: &[f64],
    ys: &[f64],
    mut buffer: Vec<OutPoint>,
) -> Vec<OutPoint> {
    let xs: Vec<T> = xs.iter().map(|&x| T::from_f64(x)).collect();
    let ys: Vec<T> = ys.iter().map(|&y| T::from_f64(y)).collect();
    run_tile_points_into(s, &xs, &ys, &mut buffer);
    buffer
}

/// Where a tile's points are: `base` with `x_param` set to each of `xs` along x
/// and `y_param` to `ys[r]` on row r (no y axis: one row, `ys` empty); `rho_b`
/// of each group slot.
#[derive(Debug, Clone, Copy)]
pub struct TileAt<'a> {
    pub base: &'a Params,
    pub rho_b: [f64; 2],
    pub x_param: Param,
    pub y_param: Option<Param>,
    pub xs: &'a [f64],
    pub ys: &'a [f64],
}

/// Recomputes with the f64 reference every point of a tile of `rows` rows
/// (layout [slot][row][x]) whose kernel roots failed their checks, and returns
/// how many. `compact`: keep the reference's growth rate only (the GPU's
/// compact tiles).
fn fix_failed(data: &mut [OutPoint], at: &TileAt, rows: usize, compact: bool) -> Result<u64> {
    let nx = at.xs.len();
    let failed: Vec<usize> = data
        .par_iter()
        .enumerate()
        .filter(|(_, o)| o.is_failed())
        .map(|(k, _)| k)
        .collect();
    let fixed: Vec<Result<OutPoint>> = failed
        .par_iter()
        .map(|&k| {
            let (slot, r, ix) = (k / (rows * nx), k / nx % rows, k % nx);
            let mut p = at.base.with(at.x_param, at.xs[ix]);
            p.rho_b = at.rho_b[slot];
            if let Some(yp) = at.y_param {
                p = p.with(yp, at.ys[r]);
            }
            reference_point(&p)
        })
        .collect();
    for (&k, o) in failed.iter().zip(fixed) {
        let o = o?;
        data[k] = if compact {
            OutPoint::growth_only(o.growth)
        } else {
            o
        };
    }
    Ok(failed.len() as u64)
}

/// One tile on the CPU twin in precision T, every group slot (`slots` of
/// `at.rho_b`), with the points whose roots failed their checks recomputed by
/// the f64 reference, as [`map_tiles`] evaluates its CPU tiles. Each row is
/// marched along x from its first point on its own, so a tile holding a row's
/// first n points gives them the values the whole row gives them (the same
/// bits), whatever the other rows; a different x axis through the same point
/// gives values that differ in rounding. Returns the points, [slot][row][x],
/// and how many were recomputed. `at.y_param` must be None exactly where
/// `at.ys` is empty.
pub fn cpu_tile_checked<T: Real>(at: &TileAt, slots: usize) -> Result<(Vec<OutPoint>, u64)> {
    if at.y_param.is_some() == at.ys.is_empty() || !(1..=2).contains(&slots) {
        return Err(Error::Request(format!(
            "a CPU tile of {} rows for {} y axis and {slots} group slots",
            at.ys.len(),
            if at.y_param.is_some() { "a" } else { "no" }
        )));
    }
    let rows = at.ys.len().max(1);
    let s = setup::<T>(
        at.base,
        at.rho_b,
        slots,
        at.x_param,
        at.y_param,
        at.xs.len(),
        rows,
    );
    let mut data = cpu_tile(&s, at.xs, at.ys);
    let fixed = fix_failed(&mut data, at, rows, false)?;
    Ok((data, fixed))
}

/// The f64 reference's answer at one point, as the kernel writes it.
pub fn reference_point(p: &Params) -> Result<OutPoint> {
    let m = p.modes()?;
    let top = m
        .least_stable()
        .ok_or_else(|| Error::Numerical(format!("no physical root at {p:?}")))?;
    let g = |x: Option<&crate::modes::Mode>| x.map_or(OutPoint::ABSENT, |m| m.s.re as f32);
    Ok(OutPoint::new(
        top.s.re as f32,
        top.s.im as f32,
        g(m.body()),
        g(m.wheelset()),
    ))
}

/// Refuses a grid with an empty axis, or whose axes give `base` an invalid
/// parameter set at either end (the error names the field).
pub fn check_axis_ends(vehicle: &Vehicle, grid: &Grid, base: &Params) -> Result<()> {
    for (i, axis) in grid.axes.iter().enumerate() {
        let values = grid.model_values(i, vehicle)?;
        let (Some(first), Some(last)) = (values.first(), values.last()) else {
            return Err(Error::Request(format!(
                "the {} axis has no points",
                axis.quantity.name()
            )));
        };
        let param = axis.quantity.param();
        base.with(param, *first).validate()?;
        base.with(param, *last).validate()?;
    }
    Ok(())
}

/// Evaluates the request's grid for its groups, handing each tile to `sink` in
/// order (z slices, then rows) and telling `progress` of each.
pub fn map_tiles(
    req: &TileRequest,
    progress: &mut dyn TileProgress,
    mut sink: impl FnMut(&Tile) -> Result<()>,
) -> Result<TileStats> {
    let start = std::time::Instant::now();
    let TileRequest {
        vehicle,
        grid,
        groups,
        options: opts,
    } = *req;
    if groups.is_empty() || groups.len() > 2 {
        return Err(Error::Request("one or two mode groups".into()));
    }
    let mut summary = TileStats {
        points: grid.points(),
        ..Default::default()
    };
    let base = grid.base_params(vehicle, groups[0])?;
    let mut rho_b = [0.0; 2];
    for (i, g) in groups.iter().enumerate() {
        rho_b[i] = vehicle.rho_b(*g);
    }
    let slots = groups.len();
    let (nx, ny, nz) = (grid.nx(), grid.ny(), grid.nz());
    let xs = grid.model_values(0, vehicle)?;
    let ys = if grid.axes.len() > 1 {
        grid.model_values(1, vehicle)?
    } else {
        vec![]
    };
    let zs = if grid.axes.len() > 2 {
        grid.model_values(2, vehicle)?
    } else {
        vec![]
    };
    let x_param = grid.axes[0].quantity.param();
    let y_param = grid.axes.get(1).map(|a| a.quantity.param());
    let z_param = grid.axes.get(2).map(|a| a.quantity.param());
    check_axis_ends(vehicle, grid, &base)?;

    let mut engine = open_engine(opts, &mut summary.notices);
    announce(&summary.notices);
    let mut tile_points = opts.tile_points.unwrap_or(TILE_POINTS).max(1);
    summary.backend = match &engine {
        Engine::Cpu(p) => precision_name(*p).to_string(),
        Engine::Gpu(ctx) => {
            tile_points = opts
                .tile_points
                .unwrap_or_else(|| ctx.device_tile_points())
                .max(1)
                .min(ctx.max_tile_points(nx, slots));
            let build = if ctx.is_f64() { "gpu-f64" } else { "gpu-f32" };
            format!("{build} ({})", ctx.describe())
        }
    };
    let rows_per_tile = (tile_points / nx).clamp(1, ny);
    let (g0, g1) = opts.rows.unwrap_or((0, ny * nz));
    if g0 >= g1 || g1 > ny * nz {
        return Err(Error::Request(format!(
            "rows {g0}..{g1} are not inside the grid's {} rows",
            ny * nz
        )));
    }
    // the rows of slice iz that this run computes
    let slice_rows = |iz: usize| -> (usize, usize) {
        let (a, b) = (iz * ny, (iz + 1) * ny);
        (g0.max(a).min(b) - a, g1.max(a).min(b) - a)
    };
    let total_tiles: usize = (0..nz)
        .map(|iz| {
            let (a, b) = slice_rows(iz);
            (b - a).div_ceil(rows_per_tile)
        })
        .sum();
    // every tile of the run, in order: (iz, row0, rows)
    let mut specs: Vec<(usize, usize, usize)> = Vec::with_capacity(total_tiles);
    for iz in 0..nz {
        let (first_row, end_row) = slice_rows(iz);
        for row0 in (first_row..end_row).step_by(rows_per_tile) {
            specs.push((iz, row0, rows_per_tile.min(end_row - row0)));
        }
    }
    let zbase_of = |iz: usize| match z_param {
        Some(zp) => base.with(zp, zs[iz]),
        None => base,
    };
    let ys_of = |row0: usize, rows: usize| -> &[f64] {
        if ys.is_empty() {
            &[]
        } else {
            &ys[row0..row0 + rows]
        }
    };
    let xs32: Vec<f32> = xs.iter().map(|&x| x as f32).collect();
    // GPU tiles submitted and not yet read back, in order
    let mut in_flight: VecDeque<std::result::Result<PendingTile, GpuError>> = VecDeque::new();
    let mut submitted = 0;
    // the CPU tiles' buffer, handed back by each tile once the sink has it
    let mut spare: Vec<OutPoint> = Vec::new();
    progress.begin(total_tiles);

    let mut tiles = || -> Result<()> {
        for (tile_index, &(iz, row0, rows)) in specs.iter().enumerate() {
            crate::output::check_interrupt()?;
            let zbase = zbase_of(iz);
            let ys_tile = ys_of(row0, rows);
            let t0 = std::time::Instant::now();
            let mut host = 0.0;
            let mut compact_tile = false;
            let mut data = match &mut engine {
                Engine::Cpu(Precision::F64) => cpu_tile_into(
                    &setup::<f64>(&zbase, rho_b, slots, x_param, y_param, nx, rows),
                    &xs,
                    ys_tile,
                    std::mem::take(&mut spare),
                ),
                Engine::Cpu(Precision::F32) => cpu_tile_into(
                    &setup::<f32>(&zbase, rho_b, slots, x_param, y_param, nx, rows),
                    &xs,
                    ys_tile,
                    std::mem::take(&mut spare),
                ),
                Engine::Gpu(ctx) => {
                    // keep IN_FLIGHT tiles submitted: tile k + 1 computes while tile k
                    // is read back and scanned
                    while submitted < specs.len() && submitted < tile_index + IN_FLIGHT {
                        let (jz, jrow0, jrows) = specs[submitted];
                        let zb = zbase_of(jz);
                        let ys_j = ys_of(jrow0, jrows);
                        in_flight.push_back(if ctx.is_f64() {
                            let s = setup::<f64>(&zb, rho_b, slots, x_param, y_param, nx, jrows);
                            ctx.submit_tile(&s, &xs, ys_j, opts.compact)
                        } else {
                            let s = setup::<f32>(&zb, rho_b, slots, x_param, y_param, nx, jrows);
                            let ys32: Vec<f32> = ys_j.iter().map(|&y| y as f32).collect();
                            ctx.submit_tile(&s, &xs32, &ys32, opts.compact)
                        });
                        submitted += 1;
                    }
                    let pending = in_flight.pop_front().expect("a submitted tile");
                    match pending.and_then(|p| ctx.finish_tile(p)) {
                        Ok(TileOutput::Full(d)) => d,
                        Ok(TileOutput::Compact { growth, .. }) => {
                            compact_tile = true;
                            let th = std::time::Instant::now();
                            let d = growth
                                .par_iter()
                                .map(|&g| OutPoint::growth_only(g))
                                .collect();
                            host += th.elapsed().as_secs_f64();
                            d
                        }
                        Err(e) => {
                            // a signal during the wait: stop, recompute nothing
                            crate::output::check_interrupt()?;
                            let n = format!(
                                "GPU tile {} failed ({e}); recomputing it on the CPU",
                                tile_index
                            );
                            crate::output::note(&format!("huntmap: {n}"));
                            summary.notices.push(n);
                            summary.gpu_tiles_failed += 1;
                            let th = std::time::Instant::now();
                            let d = cpu_tile(
                                &setup::<f64>(&zbase, rho_b, slots, x_param, y_param, nx, rows),
                                &xs,
                                ys_tile,
                            );
                            host += th.elapsed().as_secs_f64();
                            d
                        }
                    }
                }
            };
            // points whose roots failed their checks: the f64 reference decides
            let th = std::time::Instant::now();
            let at = TileAt {
                base: &zbase,
                rho_b,
                x_param,
                y_param,
                xs: &xs,
                ys: ys_tile,
            };
            summary.recomputed_points += fix_failed(&mut data, &at, rows, compact_tile)?;
            host += th.elapsed().as_secs_f64();
            summary.host_seconds += host;
            summary.compute_seconds += t0.elapsed().as_secs_f64();
            summary.points_computed += (rows * nx) as u64;
            let tile = Tile {
                iz,
                row0,
                rows,
                nx,
                groups: groups.to_vec(),
                data,
            };
            sink(&tile)?;
            if matches!(engine, Engine::Cpu(_)) {
                spare = tile.data;
            }
            summary.tiles += 1;
            progress.tile_done();
        }
        Ok(())
    };
    let done = tiles();
    if matches!(done, Err(Error::Interrupted)) && matches!(engine, Engine::Gpu(_)) {
        // dropped, the device would first wait for the tiles in flight (seconds
        // each on a software adapter); the process is about to exit
        std::mem::forget(std::mem::take(&mut in_flight));
        std::mem::forget(std::mem::replace(&mut engine, Engine::Cpu(Precision::F64)));
    }
    done?;
    if let Engine::Gpu(ctx) = &engine {
        let (seconds, bytes) = ctx.readback_stats();
        summary.host_seconds += seconds;
        summary.readback_bytes = bytes;
    }
    progress.end();
    summary.seconds = start.elapsed().as_secs_f64();
    Ok(summary)
}
