//! The mapper: evaluates a grid tile by tile on the chosen backend and streams the
//! tiles to a sink, so memory is bounded by the tile, not the grid.

use crate::cpu::lanes::run_tile;
use crate::cpu::real::Real;
use crate::cpu::stability::{Point, Setup, ABSENT, FAILED, OUT_WIDTH, P_NONE};
use crate::error::{Error, Result};
use crate::gpu::GpuContext;
use crate::grid::Grid;
use crate::model::{Group, Param, Params, Vehicle};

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

/// Precision of the CPU twin.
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
    /// Upper bound on the points of one tile (all groups count once).
    pub tile_points: usize,
    /// Test hook: make the GPU fail the tile with this index.
    pub inject_gpu_failure_at: Option<usize>,
    /// Only these global rows (z-major: row = iz * ny + iy), [start, end): one slab
    /// of a grid split for a batch scheduler (`--tile I/N`).
    pub rows: Option<(usize, usize)>,
}

/// Default tile: a million points (32 MiB of output for two groups).
pub const TILE_POINTS: usize = 1 << 20;

impl Default for MapOptions {
    fn default() -> Self {
        MapOptions {
            backend: Backend::Auto,
            cpu_precision: Precision::F64,
            quiet: false,
            tile_points: TILE_POINTS,
            inject_gpu_failure_at: None,
            rows: None,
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
    /// [group][row][x][OUT_WIDTH]: largest growth, its frequency, body growth,
    /// wheelset growth (ABSENT where a constituent is missing).
    pub data: Vec<f32>,
}

impl Tile {
    pub fn value(&self, slot: usize, row: usize, ix: usize) -> &[f32] {
        let i = ((slot * self.rows + row) * self.nx + ix) * OUT_WIDTH;
        &self.data[i..i + OUT_WIDTH]
    }

    /// Largest growth rate over the groups, per point of the tile, C order.
    pub fn max_growth(&self) -> Vec<f32> {
        let n = self.rows * self.nx;
        (0..n)
            .map(|i| {
                (0..self.groups.len())
                    .map(|s| self.data[(s * n + i) * OUT_WIDTH])
                    .fold(f32::NEG_INFINITY, f32::max)
            })
            .collect()
    }
}

/// What a run did.
#[derive(Debug, Clone, Default)]
pub struct MapSummary {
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
    /// Points where the largest growth rate over the groups is positive.
    pub unstable_points: u64,
    /// Boundary refinement counts, where boundaries were asked for.
    pub boundary: Option<crate::boundary::BoundaryStats>,
    /// The critical values along a one-axis grid, where boundaries were asked for.
    pub criticals: Option<Vec<crate::sweep::AxisCritical>>,
    pub notices: Vec<String>,
    /// Wall time of the whole run.
    pub seconds: f64,
    /// Wall time spent evaluating tiles (no device set-up, no output).
    pub compute_seconds: f64,
}

enum Engine {
    Cpu(Precision),
    Gpu(Box<GpuContext>),
}

/// Picks the engine; every fallback is one notice line.
fn open_engine(opts: &MapOptions, notices: &mut Vec<String>) -> Engine {
    let cpu = Engine::Cpu(opts.cpu_precision);
    if opts.backend == Backend::Cpu {
        return cpu;
    }
    match GpuContext::open() {
        Ok(Some(ctx)) => {
            if opts.backend == Backend::Auto && ctx.is_software() {
                notices.push(format!(
                    "only a software GPU adapter ({}) found; using the CPU backend, which is faster (--backend gpu forces the adapter)",
                    ctx.info.name
                ));
                cpu
            } else {
                let mut ctx = Box::new(ctx);
                ctx.inject_failure_at = opts.inject_gpu_failure_at;
                Engine::Gpu(ctx)
            }
        }
        Ok(None) => {
            notices.push("no GPU adapter found; using the CPU backend".into());
            cpu
        }
        Err(e) => {
            notices.push(format!("GPU unusable ({e}); using the CPU backend"));
            cpu
        }
    }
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

fn cpu_tile<T: Real>(s: &Setup<T>, xs: &[f64], ys: &[f64]) -> Vec<f32> {
    let xs: Vec<T> = xs.iter().map(|&x| T::from_f64(x)).collect();
    let ys: Vec<T> = ys.iter().map(|&y| T::from_f64(y)).collect();
    run_tile(s, &xs, &ys)
        .into_iter()
        .map(|v| v.to_f64() as f32)
        .collect()
}

/// The reference's answer at one point: [largest growth, frequency, body, wheelset].
pub fn reference_point(p: &Params) -> Result<[f32; OUT_WIDTH]> {
    let m = p.modes()?;
    let top = m
        .least_stable()
        .ok_or_else(|| Error::Numerical(format!("no physical root at {p:?}")))?;
    let g = |x: Option<&crate::modes::Mode>| x.map_or(ABSENT as f32, |m| m.s.re as f32);
    Ok([
        top.s.re as f32,
        top.s.im as f32,
        g(m.body()),
        g(m.wheelset()),
    ])
}

/// Evaluates `grid` for `groups` of `vehicle`, handing each tile to `sink` in order
/// (z slices, then rows).
pub fn map_grid(
    vehicle: &Vehicle,
    grid: &Grid,
    groups: &[Group],
    opts: &MapOptions,
    mut sink: impl FnMut(&Tile) -> Result<()>,
) -> Result<MapSummary> {
    let start = std::time::Instant::now();
    if groups.is_empty() || groups.len() > 2 {
        return Err(Error::Request("one or two mode groups".into()));
    }
    let mut summary = MapSummary {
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
    // both ends of every axis must give a valid parameter set
    for (values, param) in [(&xs, Some(x_param)), (&ys, y_param), (&zs, z_param)] {
        if let (Some(param), Some(first), Some(last)) = (param, values.first(), values.last()) {
            base.with(param, *first).validate()?;
            base.with(param, *last).validate()?;
        }
    }
    base.with(x_param, xs[0]).validate()?;

    let mut engine = open_engine(opts, &mut summary.notices);
    for n in summary
        .notices
        .iter()
        .filter(|n| crate::gpu::first_notice(n))
    {
        crate::output::note(&format!("huntmap: {n}"));
    }
    let mut tile_points = opts.tile_points.max(1);
    summary.backend = match &engine {
        Engine::Cpu(p) => precision_name(*p).to_string(),
        Engine::Gpu(ctx) => {
            tile_points = tile_points.min(ctx.max_tile_points(nx, slots));
            format!("gpu-f32 ({})", ctx.describe())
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
    let mut tile_index = 0;

    let bar = indicatif::ProgressBar::with_draw_target(
        Some(total_tiles as u64),
        indicatif::ProgressDrawTarget::hidden(),
    );
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{bar:40} {pos}/{len} tiles, {elapsed} elapsed, about {eta} left",
        )
        .unwrap(),
    );
    let mut bar_shown = false;

    for iz in 0..nz {
        let mut zbase = base;
        if let Some(zp) = z_param {
            zbase = zbase.with(zp, zs[iz]);
        }
        let (first_row, end_row) = slice_rows(iz);
        for row0 in (first_row..end_row).step_by(rows_per_tile) {
            crate::output::check_interrupt()?;
            let rows = rows_per_tile.min(end_row - row0);
            let ys_tile: &[f64] = if ys.is_empty() {
                &[]
            } else {
                &ys[row0..row0 + rows]
            };
            let t0 = std::time::Instant::now();
            let mut data = match &mut engine {
                Engine::Cpu(Precision::F64) => cpu_tile(
                    &setup::<f64>(&zbase, rho_b, slots, x_param, y_param, nx, rows),
                    &xs,
                    ys_tile,
                ),
                Engine::Cpu(Precision::F32) => cpu_tile(
                    &setup::<f32>(&zbase, rho_b, slots, x_param, y_param, nx, rows),
                    &xs,
                    ys_tile,
                ),
                Engine::Gpu(ctx) => {
                    let s = setup::<f32>(&zbase, rho_b, slots, x_param, y_param, nx, rows);
                    let xs32: Vec<f32> = xs.iter().map(|&x| x as f32).collect();
                    let ys32: Vec<f32> = ys_tile.iter().map(|&y| y as f32).collect();
                    match ctx.run_tile(&s, &xs32, &ys32) {
                        Ok(d) => d,
                        Err(e) => {
                            let n = format!(
                                "GPU tile {} failed ({e}); recomputing it on the CPU",
                                tile_index
                            );
                            crate::output::note(&format!("huntmap: {n}"));
                            summary.notices.push(n);
                            summary.gpu_tiles_failed += 1;
                            cpu_tile(
                                &setup::<f64>(&zbase, rho_b, slots, x_param, y_param, nx, rows),
                                &xs,
                                ys_tile,
                            )
                        }
                    }
                }
            };
            // points whose roots failed their checks: the f64 reference decides
            for slot in 0..slots {
                for r in 0..rows {
                    for ix in 0..nx {
                        let i = ((slot * rows + r) * nx + ix) * OUT_WIDTH;
                        let v = data[i];
                        if v.is_finite() && (v as f64) < 0.5 * FAILED {
                            continue;
                        }
                        let mut p = zbase.with(x_param, xs[ix]);
                        p.rho_b = rho_b[slot];
                        if let Some(yp) = y_param {
                            p = p.with(yp, ys_tile[r]);
                        }
                        data[i..i + OUT_WIDTH].copy_from_slice(&reference_point(&p)?);
                        summary.recomputed_points += 1;
                    }
                }
            }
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
            summary.tiles += 1;
            tile_index += 1;
            bar.inc(1);
            if !opts.quiet && !bar_shown && start.elapsed().as_secs_f64() > 1.0 {
                bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                bar_shown = true;
            }
        }
    }
    bar.finish_and_clear();
    summary.seconds = start.elapsed().as_secs_f64();
    Ok(summary)
}

/// Everything `huntmap map` needs.
#[derive(Debug, Clone)]
pub struct MapRequest {
    pub vehicle: Vehicle,
    /// Where the vehicle came from (a path or the built-in name), for the sidecar.
    pub vehicle_source: String,
    pub grid: Grid,
    pub groups: Vec<Group>,
    pub options: MapOptions,
    pub field: Option<std::path::PathBuf>,
    pub png: Option<std::path::PathBuf>,
    /// Colouring of the PNG.
    pub color: crate::figures::ColorMode,
    /// The same picture as SVG.
    pub svg: Option<std::path::PathBuf>,
    /// Unit of speed axes on the picture.
    pub speed_unit: crate::figures::SpeedUnit,
    /// Boundary exports, `.csv` or `.json` by extension.
    pub boundary: Vec<std::path::PathBuf>,
    /// Compute only slab I of N (1-based) and write it as a part file.
    pub slab: Option<(usize, usize)>,
    /// Layers of the field (`--layers`, a last numpy axis); empty: the largest
    /// growth rate alone, shape as the grid.
    pub layers: Vec<crate::layers::Layer>,
}

/// Largest grid slice a PNG is drawn from, in points.
pub const MAX_PNG_PIXELS: usize = 1 << 24;

/// Size of a map picture, pixels.
pub const PNG_SIZE: (u32, u32) = (1600, 1200);

/// Every file a request writes, named by the flag that asks for it: with
/// `slab`, the part file only; else the field, its sidecar, the picture and
/// the boundary exports.
pub fn output_files(req: &MapRequest) -> Result<Vec<(String, std::path::PathBuf)>> {
    use crate::output::sidecar_path;
    if let Some(slab) = req.slab {
        return Ok(vec![(
            "--tile's part file".to_string(),
            crate::slab::part_path(req, slab)?,
        )]);
    }
    let mut outs = Vec::new();
    if let Some(f) = &req.field {
        outs.push(("--field".to_string(), f.clone()));
        outs.push(("--field's sidecar".to_string(), sidecar_path(f)));
    }
    if let Some(p) = &req.png {
        outs.push(("--png".to_string(), p.clone()));
    }
    if let Some(p) = &req.svg {
        outs.push(("--svg".to_string(), p.clone()));
    }
    for b in &req.boundary {
        outs.push(("--boundary".to_string(), b.clone()));
    }
    Ok(outs)
}

/// Checks every requested output before any work: paths, kinds, grid shape,
/// collisions with each other and with `inputs`, space.
fn check_outputs(req: &MapRequest, inputs: &[(String, std::path::PathBuf)]) -> Result<()> {
    use crate::output::{check_distinct, check_output_path, check_space};
    let grid = &req.grid;
    let mut needs = Vec::new();
    if let Some(f) = &req.field {
        if f.extension().is_some_and(|e| e == "json") {
            return Err(Error::Request(format!(
                "--field {}: the field is .npy; its JSON sidecar goes beside it",
                f.display()
            )));
        }
        needs.push((
            f.clone(),
            128 + 4 * grid.points() * req.layers.len().max(1) as u64,
        ));
        needs.push((crate::output::sidecar_path(f), 16 * 1024));
    }
    if !req.layers.is_empty() && req.field.is_none() {
        return Err(Error::Request(
            "--layers needs --field FILE.npy (the layers are the field's last axis)".into(),
        ));
    }
    for (p, flag) in [(&req.png, "--png"), (&req.svg, "--svg")] {
        let Some(p) = p else { continue };
        if grid.axes.len() != 2 {
            return Err(Error::Request(format!(
                "{flag} needs a two-axis grid (--x and --y), this one has {}",
                grid.axes.len()
            )));
        }
        if grid.nx() * grid.ny() > MAX_PNG_PIXELS {
            return Err(Error::Request(format!(
                "{flag}: a {} x {} grid is more than the {MAX_PNG_PIXELS} points a picture is drawn from",
                grid.nx(),
                grid.ny()
            )));
        }
        needs.push((p.clone(), 3 * (PNG_SIZE.0 * PNG_SIZE.1) as u64 + 4096));
    }
    for b in &req.boundary {
        match b.extension().and_then(|e| e.to_str()) {
            Some("csv") | Some("json") => {}
            _ => {
                return Err(Error::Request(format!(
                    "--boundary {}: the file must end in .csv or .json",
                    b.display()
                )))
            }
        }
        // a generous bound: every cell edge of every slice crossed, 120 bytes a row
        let edges = 2 * grid.points() / grid.nx().min(grid.ny()).max(1) as u64 * 8;
        needs.push((b.clone(), 120 * edges));
    }
    let outs = output_files(req)?;
    for (flag, p) in &outs {
        check_output_path(p, flag)?;
    }
    check_distinct(&outs, inputs)?;
    if let Some(slab) = req.slab {
        // only the part is written now: its header, rows and trailer
        let total = grid.ny() * grid.nz();
        let (a, b) = crate::slab::slab_rows(total, slab);
        let bytes = ((b - a) * grid.nx() * req.groups.len() * 16) as u64 + 64 * 1024;
        needs = vec![(outs[0].1.clone(), bytes)];
    }
    check_space(&needs)
}

/// The inputs a request must not overwrite: its vehicle file.
fn request_inputs(req: &MapRequest) -> Vec<(String, std::path::PathBuf)> {
    let p = std::path::PathBuf::from(&req.vehicle_source);
    if p.is_file() {
        vec![("--vehicle".to_string(), p)]
    } else {
        vec![]
    }
}

/// The outputs of a run, fed tile by tile in map order.
struct Outputs<'a> {
    req: &'a MapRequest,
    writer: Option<crate::output::NpyWriter>,
    raster: Option<crate::figures::RegionRaster>,
    tracer: Option<crate::boundary::Boundaries<'a>>,
    unstable: u64,
}

impl<'a> Outputs<'a> {
    fn new(req: &'a MapRequest) -> Result<Outputs<'a>> {
        let grid = &req.grid;
        Ok(Outputs {
            req,
            writer: match &req.field {
                Some(f) => {
                    let mut shape = grid.shape();
                    if !req.layers.is_empty() {
                        shape.push(req.layers.len());
                    }
                    Some(crate::output::NpyWriter::create(f, &shape)?)
                }
                None => None,
            },
            raster: (req.png.is_some() || req.svg.is_some())
                .then(|| crate::figures::RegionRaster::new(grid.nx(), grid.ny())),
            // the picture draws the boundaries too
            tracer: if (req.boundary.is_empty() || grid.axes.len() < 2)
                && req.png.is_none()
                && req.svg.is_none()
            {
                None
            } else {
                let mut b = crate::boundary::Boundaries::new(&req.vehicle, grid, &req.groups)?;
                b.quiet = req.options.quiet;
                Some(b)
            },
            unstable: 0,
        })
    }

    fn push(&mut self, tile: &Tile) -> Result<()> {
        let g = tile.max_growth();
        self.unstable += g.iter().filter(|&&x| x > 0.0).count() as u64;
        if let Some(w) = self.writer.as_mut() {
            if self.req.layers.is_empty() {
                w.write(&g)?;
            } else {
                w.write(&crate::layers::tile_layers(
                    tile,
                    &self.req.layers,
                    &self.req.vehicle,
                ))?;
            }
        }
        if let Some(r) = self.raster.as_mut() {
            r.push_tile(tile);
        }
        if let Some(t) = self.tracer.as_mut() {
            t.push_tile(tile)?;
        }
        Ok(())
    }

    fn finish(self, summary: &mut MapSummary) -> Result<()> {
        use crate::output::{bytes_file, commit_all, json_file, sidecar_path, AtomicFile};
        let req = self.req;
        summary.unstable_points = self.unstable;
        // every file is written under its temporary name, then all are renamed
        let mut files: Vec<AtomicFile> = Vec::new();
        if let Some(t) = &self.tracer {
            if !req.boundary.is_empty() {
                summary.boundary = Some(t.stats);
            }
            for b in &req.boundary {
                crate::output::check_interrupt()?;
                let mut f = AtomicFile::create(b)?;
                if b.extension().is_some_and(|e| e == "csv") {
                    t.write_csv(&mut f)
                } else {
                    t.write_json(&req.vehicle_source, &mut f)
                }
                .map_err(|e| Error::Io {
                    path: b.display().to_string(),
                    source: e,
                })?;
                files.push(f);
            }
        }
        if req.grid.axes.len() == 1 && !req.boundary.is_empty() {
            summary.criticals = Some(write_axis_criticals(req, &mut files)?);
        }
        if let (Some(w), Some(f)) = (self.writer, &req.field) {
            files.push(w.into_file()?);
            let mut json = sidecar(req, summary);
            crate::layers::describe(&mut json, &req.layers);
            files.push(json_file(&sidecar_path(f), &json)?);
        }
        if let (Some(r), Some(t)) = (&self.raster, &self.tracer) {
            crate::output::check_interrupt()?;
            let fig = crate::figures::map_figure_in(
                &req.vehicle,
                &req.grid,
                &req.groups,
                r,
                &t.curves,
                req.color,
                PNG_SIZE,
                req.speed_unit,
            )?;
            if let Some(p) = &req.png {
                files.push(bytes_file(p, &crate::render::render(&fig)?)?);
            }
            if let Some(p) = &req.svg {
                files.push(bytes_file(p, crate::render::render_svg(&fig)?.as_bytes())?);
            }
        }
        commit_all(files)
    }
}

/// Checks outputs, maps the grid, and writes the field, its sidecar, the picture and
/// the boundaries, each complete or not at all. With `req.slab`, computes only that
/// slab and writes it as a part file for [`merge`].
pub fn run_map(req: &MapRequest) -> Result<MapSummary> {
    check_outputs(req, &request_inputs(req))?;
    if let Some(slab) = req.slab {
        return crate::slab::write_part(req, slab);
    }
    let mut out = Outputs::new(req)?;
    let mut summary = map_grid(&req.vehicle, &req.grid, &req.groups, &req.options, |tile| {
        out.push(tile)
    })?;
    out.finish(&mut summary)?;
    Ok(summary)
}

/// Joins the part files of a split run into the files the single run writes.
///
/// The parts are checked whole (format, checksum, values, the request
/// validated as a command line is) before any work; the outputs go into `dir`
/// (by default the directory of the first part) under the file names the
/// split run was given, never under a directory a part names.
pub fn merge(parts: &[std::path::PathBuf], dir: Option<&std::path::Path>) -> Result<MapSummary> {
    let (mut req, mut summary, readers) = crate::slab::open_parts(parts)?;
    let dir = match dir {
        Some(d) => d.to_path_buf(),
        None => match parts[0].parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        },
    };
    req.field = req.field.map(|f| dir.join(f));
    req.png = req.png.map(|f| dir.join(f));
    req.boundary = req.boundary.iter().map(|f| dir.join(f)).collect();
    let mut inputs: Vec<(String, std::path::PathBuf)> = parts
        .iter()
        .map(|p| ("part".to_string(), p.clone()))
        .collect();
    inputs.extend(request_inputs(&req));
    check_outputs(&req, &inputs)?;
    let mut out = Outputs::new(&req)?;
    let rows: u64 = (req.grid.ny() * req.grid.nz()) as u64;
    let bar = crate::output::progress(rows, "rows merged", false);
    for r in readers {
        r.tiles(&req, &mut summary, |tile| {
            crate::output::check_interrupt()?;
            bar.inc(tile.rows as u64);
            out.push(tile)
        })?;
    }
    drop(bar);
    out.finish(&mut summary)?;
    Ok(summary)
}

/// The JSON sidecar of a field.
pub fn sidecar(req: &MapRequest, summary: &MapSummary) -> serde_json::Value {
    use serde_json::json;
    let grid = &req.grid;
    let v = &req.vehicle;
    json!({
        "field": "largest growth rate Re s over the groups (non-dimensional, time scaled by l/V0); positive = unstable",
        "dtype": "float32",
        "order": "C",
        "shape": grid.shape(),
        "axes": grid.axes_json(),
        "fixed": grid.fixed_json(),
        "groups": req.groups.iter().map(|g| g.name()).collect::<Vec<_>>(),
        "backend": summary.backend,
        "units": grid.units.name(),
        "vehicle": {
            "name": v.name,
            "source": req.vehicle_source,
            "V0_m_s": v.v0,
            "l_m": v.l,
            "g": v.g,
            "kappa": v.kappa,
            "nondimensional": {
                "alpha": v.nd.alpha, "rho": v.nd.rho, "sigma": v.nd.sigma, "h": v.nd.h,
                "j": v.nd.j, "mu": v.nd.mu, "mu_lat": v.nd.mu_lat, "eps2": v.nd.eps2,
                "eps2g": v.nd.eps2g,
            },
        },
        "recomputed_points": summary.recomputed_points,
        "gpu_tiles_failed": summary.gpu_tiles_failed,
    })
}

/// A one-axis grid's `--boundary` outputs: the critical values along the axis
/// (`crate::sweep`), refined in f64, as CSV or JSON by extension.
fn write_axis_criticals(
    req: &MapRequest,
    files: &mut Vec<crate::output::AtomicFile>,
) -> Result<Vec<crate::sweep::AxisCritical>> {
    use crate::sweep::{axis_criticals, to_csv, to_json};
    let crits = axis_criticals(&req.vehicle, &req.grid, &req.groups)?;
    for b in &req.boundary {
        let bytes = if b.extension().is_some_and(|e| e == "csv") {
            to_csv(&req.grid, &crits).into_bytes()
        } else {
            let json = to_json(
                &req.vehicle,
                &req.vehicle_source,
                &req.grid,
                &req.groups,
                &crits,
            );
            serde_json::to_string_pretty(&json)
                .expect("json")
                .into_bytes()
        };
        // committed with the run's other outputs, all or none
        let mut f = crate::output::AtomicFile::create(b)?;
        f.write_all(&bytes)?;
        files.push(f);
    }
    Ok(crits)
}
