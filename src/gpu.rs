//! The GPU backend: one owned wgpu context (device, queue, pipeline, buffers) that
//! runs `shaders/stability.wgsl` over tile after tile.

use crate::cpu::real::Real;
use crate::cpu::stability::{Setup, RUN};
use crate::kernel::OutPoint;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex, OnceLock};
use std::time::Duration;

const SHADER: &str = include_str!("../shaders/stability.wgsl");
/// The first and last lines of the shader's precision block (the compute type
/// `R` and its tolerances), which the f64 build replaces with [`F64_HEADER`].
const PRECISION_BEGIN: &str = "// PRECISION BEGIN";
const PRECISION_END: &str = "// PRECISION END";
/// The f64 build's precision block: f64 compute and inputs, the f64 tolerances
/// of the CPU twin (`T::EPSILON` and `real_tol` of src/cpu/stability.rs in f64).
/// SPIR-V's GLSL.std.450 has no f64 `log`, `exp`, `cos` or `sin`, so the Newton
/// polygon's starting guesses stay f32 (an approximation of where to start, from
/// the coefficients' sizes clamped into f32's range); the roots then converge in
/// f64.
const F64_HEADER: &str = "// PRECISION BEGIN (f64 build, src/gpu.rs F64_HEADER)
alias R = f64;
const EPS: R = 2.220446049250313e-16;
const SQRT_EPS: R = 1.4901161193847656e-8;
const REAL_TOL: R = 1e-9;
const R_MAX: R = 1.7976931348623157e308;
fn start_log(a: R) -> f32 {
    return log(f32(clamp(a, 1e-37, 1e37)));
}
// PRECISION END";

/// The text of shaders/stability.wgsl in f32 (as written) or its f64 build (the
/// precision block replaced by [`F64_HEADER`]; needs `Features::SHADER_F64`).
pub fn stability_shader(f64: bool) -> String {
    if !f64 {
        return SHADER.to_string();
    }
    let a = SHADER
        .find(PRECISION_BEGIN)
        .expect("stability.wgsl: PRECISION BEGIN");
    let b = SHADER[a..]
        .find(PRECISION_END)
        .expect("stability.wgsl: PRECISION END")
        + a
        + PRECISION_END.len();
    format!("{}{}{}", &SHADER[..a], F64_HEADER, &SHADER[b..])
}
const WORKGROUP: u32 = 64;
/// The shader's entry points: the full output, the compact output.
const ENTRIES: [&str; 2] = ["main", "main_compact"];
/// Longest wait for one tile before it is declared failed.
const TILE_TIMEOUT: Duration = Duration::from_secs(120);

/// Declares the GPU parameter block and its layout table [`PARAMS_LAYOUT`] from one
/// field list.
macro_rules! gpu_block {
    ($layout:ident, $size:ident, $(#[$meta:meta])* struct $name:ident { $($(#[$fmeta:meta])* $field:ident: $ty:ty,)* }) => {
        $(#[$meta])*
        struct $name {
            $($(#[$fmeta])* $field: $ty,)*
        }

        /// (field, byte offset, byte size) of every field of the GPU parameter block
        /// (`GpuParams`, WGSL `Params` in shaders/stability.wgsl), in order:
        /// tests/registry.rs checks the shader's struct against it.
        pub const $layout: &[(&str, usize, usize)] = &[$(
            (stringify!($field), std::mem::offset_of!($name, $field), std::mem::size_of::<$ty>()),
        )*];

        /// Size in bytes of the GPU parameter block.
        pub const $size: usize = std::mem::size_of::<$name>();
    };
}

/// Declares both parameter blocks, [`GpuParams`] (f32) and [`GpuParams64`] (f64),
/// and their `From<&Setup<_>>`, from one field list: `point` the fields of the
/// base point before the group values, `rho_b` the two group slots' values
/// (`Setup::rho_b`), `codes` the u32 fields of the set-up, `tail` the base point's
/// fields after them, `pad` the zero padding. The f64 block holds `hole`, the 4
/// bytes WGSL leaves after the codes to align the next f64 to 8.
macro_rules! gpu_params {
    (
        point: [$($a:ident),*],
        rho_b: [$rb0:ident, $rb1:ident],
        codes: [$($c:ident),*],
        tail: [$($t:ident),*],
        pad: [$($pd:ident),*],
    ) => {
        gpu_block! {
            PARAMS_LAYOUT,
            PARAMS_SIZE,
            /// The shader's `Params` uniform, byte for byte. The swept parameters' fields are
            /// named as in the registry ([`crate::model::PARAMS`]'s `field`); the order
            /// is the shader's (eta came last, before the padding to 16 bytes).
            #[repr(C)]
            #[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
            struct GpuParams {
                $($a: f32,)*
                $rb0: f32,
                $rb1: f32,
                $($c: u32,)*
                $($t: f32,)*
                $($pd: f32,)*
            }
        }

        gpu_block! {
            PARAMS64_LAYOUT,
            PARAMS64_SIZE,
            /// The f64 build's `Params` uniform ([`stability_shader`]`(true)`), byte for
            /// byte: [`GpuParams`]'s fields in f64, the u32 codes as they are, and `hole`,
            /// the 4 bytes WGSL leaves before `eta` to align it to 8 (not a shader field).
            #[repr(C)]
            #[derive(Debug, Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
            struct GpuParams64 {
                $($a: f64,)*
                $rb0: f64,
                $rb1: f64,
                $($c: u32,)*
                hole: u32,
                $($t: f64,)*
                $($pd: f64,)*
            }
        }

        impl From<&Setup<f32>> for GpuParams {
            fn from(s: &Setup<f32>) -> Self {
                let b = s.base;
                GpuParams {
                    $($a: b.$a,)*
                    $rb0: s.rho_b[0],
                    $rb1: s.rho_b[1],
                    $($c: s.$c,)*
                    $($t: b.$t,)*
                    $($pd: 0.0,)*
                }
            }
        }

        impl From<&Setup<f64>> for GpuParams64 {
            fn from(s: &Setup<f64>) -> Self {
                let b = s.base;
                GpuParams64 {
                    $($a: b.$a,)*
                    $rb0: s.rho_b[0],
                    $rb1: s.rho_b[1],
                    $($c: s.$c,)*
                    hole: 0,
                    $($t: b.$t,)*
                    $($pd: 0.0,)*
                }
            }
        }
    };
}

gpu_params! {
    point: [alpha, j, mu, mu_lat, eps2, eps2g, g, kappa, v],
    rho_b: [rho_b0, rho_b1],
    codes: [n_groups, x_param, y_param, nx, ny],
    tail: [eta],
    pad: [pad0, pad1, pad2],
}

/// The compute types of the shader's two builds: f32 (shaders/stability.wgsl as
/// written) and f64 ([`stability_shader`]`(true)`).
pub trait ShaderReal: Real + bytemuck::Pod {
    /// True for the f64 build.
    const IS_F64: bool;
    /// The parameter block of `setup` in this build's layout.
    fn params_bytes(setup: &Setup<Self>) -> Vec<u8>;
}

impl ShaderReal for f32 {
    const IS_F64: bool = false;
    fn params_bytes(setup: &Setup<f32>) -> Vec<u8> {
        bytemuck::bytes_of(&GpuParams::from(setup)).to_vec()
    }
}

impl ShaderReal for f64 {
    const IS_F64: bool = true;
    fn params_bytes(setup: &Setup<f64>) -> Vec<u8> {
        bytemuck::bytes_of(&GpuParams64::from(setup)).to_vec()
    }
}

/// The bytes of the GPU parameter block uploaded for `setup` (what
/// [`GpuContext`] writes to the uniform buffer), for tests of the layout.
pub fn params_bytes(setup: &Setup<f32>) -> Vec<u8> {
    f32::params_bytes(setup)
}

/// [`params_bytes`] of the f64 build ([`PARAMS64_LAYOUT`]).
pub fn params64_bytes(setup: &Setup<f64>) -> Vec<u8> {
    f64::params_bytes(setup)
}

/// Whether the graphics stack may print to stderr while huntmap probes it
/// (`--verbose`).
static VERBOSE: AtomicBool = AtomicBool::new(false);

/// `--verbose`: let the Vulkan loader and the drivers print what they print while
/// huntmap looks for an adapter (quiet by default).
pub fn set_verbose(on: bool) {
    VERBOSE.store(on, Ordering::SeqCst);
}

/// The adapter, probed once per process: instance creation and adapter
/// enumeration load every installed driver and implicit layer (Mesa's device-select
/// layer prints "error: XDG_RUNTIME_DIR is invalid or not set" on a machine without
/// a display), so they run once, with stderr silenced unless `--verbose`.
pub fn probe() -> Option<wgpu::Adapter> {
    static ADAPTER: OnceLock<Option<(wgpu::Instance, wgpu::Adapter)>> = OnceLock::new();
    ADAPTER
        .get_or_init(|| {
            quietly(|| {
                let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
                desc.backends = wgpu::Backends::PRIMARY.with_env();
                let instance = wgpu::Instance::new(desc);
                let adapter =
                    pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
                        power_preference: wgpu::PowerPreference::HighPerformance,
                        force_fallback_adapter: false,
                        compatible_surface: None,
                        apply_limit_buckets: false,
                    }))
                    .ok()?;
                Some((instance, adapter))
            })
        })
        .as_ref()
        .map(|(_, a)| a.clone())
}

/// True the first time a notice is seen in this process: a fallback notice
/// ("no GPU adapter found ...") is printed once, however many maps a command runs.
pub fn first_notice(notice: &str) -> bool {
    static SEEN: Mutex<Vec<String>> = Mutex::new(Vec::new());
    let mut seen = SEEN.lock().unwrap_or_else(|e| e.into_inner());
    if seen.iter().any(|n| n == notice) {
        false
    } else {
        seen.push(notice.to_string());
        true
    }
}

/// Runs `f` with file descriptor 2 pointed at /dev/null (unless `--verbose`), and
/// restores it afterwards, on panic too. Only the graphics stack's own set-up runs
/// inside: huntmap prints nothing there, and no other thread of huntmap writes to
/// stderr while the adapter is probed (it is probed before any work starts).
pub(crate) fn quietly<T>(f: impl FnOnce() -> T) -> T {
    if VERBOSE.load(Ordering::SeqCst) {
        return f();
    }
    #[cfg(unix)]
    {
        use std::io::Write;
        use std::os::fd::AsRawFd;
        struct Restore(i32);
        impl Drop for Restore {
            fn drop(&mut self) {
                // SAFETY: self.0 is the duplicate of fd 2 made below, still open.
                unsafe {
                    libc::dup2(self.0, 2);
                    libc::close(self.0);
                }
            }
        }
        let _ = std::io::stderr().flush();
        let Ok(null) = std::fs::OpenOptions::new().write(true).open("/dev/null") else {
            return f();
        };
        // SAFETY: dup and dup2 on open descriptors; fd 2 is restored by `Restore`.
        let saved = unsafe { libc::dup(2) };
        if saved < 0 {
            return f();
        }
        let _restore = Restore(saved);
        // SAFETY: both descriptors are open.
        if unsafe { libc::dup2(null.as_raw_fd(), 2) } < 0 {
            return f();
        }
        f()
    }
    #[cfg(not(unix))]
    {
        f()
    }
}

/// Why a tile did not come back from the GPU.
#[derive(Debug, Clone, PartialEq)]
pub struct GpuError(pub String);

impl std::fmt::Display for GpuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

/// Tiles a [`GpuContext`] keeps in flight: tile k + 1 is submitted before tile k
/// is read back, so the copy and the host's scan of one tile overlap the
/// compute of the next.
pub const IN_FLIGHT: usize = 2;

/// Bytes the host reads back for one tile of `nx` columns, `ny` rows and `slots`
/// groups: [`OutPoint::BYTES`] per point and group, or with `compact`
/// ([`crate::kernel::COMPACT_BYTES`], the shader's `main_compact`) 5 per point
/// and group, in blocks of `RUN` points per row (the last block of a row whose
/// `nx` is not a multiple of `RUN` is padded).
pub fn readback_bytes(nx: usize, ny: usize, slots: usize, compact: bool) -> u64 {
    if compact {
        (nx.div_ceil(RUN) * RUN * ny * slots * crate::kernel::COMPACT_BYTES) as u64
    } else {
        (nx * ny * slots * OutPoint::BYTES) as u64
    }
}

/// One set of buffers: [`IN_FLIGHT`] of them take turns.
struct Buffers {
    nx_cap: u64,
    ny_cap: u64,
    out_cap: u64,
    params: wgpu::Buffer,
    xs: wgpu::Buffer,
    ys: wgpu::Buffer,
    out: wgpu::Buffer,
    staging: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// A tile submitted to the GPU ([`GpuContext::submit_tile`]), to be read back
/// with [`GpuContext::finish_tile`] in the order submitted.
pub struct PendingTile {
    set: usize,
    index: wgpu::SubmissionIndex,
    readback: Readback,
    nx: usize,
    ny: usize,
    slots: usize,
    compact: bool,
}

/// What one tile brought back.
#[derive(Debug, Clone, PartialEq)]
pub enum TileOutput {
    /// One [`OutPoint`] per point and group, [group][row][x].
    Full(Vec<OutPoint>),
    /// The compact output in the same order: the largest growth rate
    /// ([`OutPoint::FAILED`] where the roots failed) and the
    /// [`crate::kernel::label_byte`] of every point and group.
    Compact { growth: Vec<f32>, labels: Vec<u8> },
}

impl TileOutput {
    /// Points and groups of the tile.
    pub fn len(&self) -> usize {
        match self {
            TileOutput::Full(v) => v.len(),
            TileOutput::Compact { growth, .. } => growth.len(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// An open GPU: the device, the pipelines (built on first use) and [`IN_FLIGHT`]
/// sets of buffers, created once and reused for every tile.
pub struct GpuContext {
    pub info: wgpu::AdapterInfo,
    device: wgpu::Device,
    queue: wgpu::Queue,
    /// The shader, its pipelines built when first used: `main` (full output)
    /// and `main_compact` (a software adapter compiles each in a fraction of a
    /// second, so a map builds only the one it runs).
    module: ComputeModule,
    pipelines: [Option<wgpu::ComputePipeline>; 2],
    /// The shader's f64 build (inputs and arithmetic in f64, output f32) rather
    /// than the f32 shader.
    f64: bool,
    /// The shader's override `ILP`: the warm Newton of degrees 6 and 4 with the
    /// roots' Horner chains interleaved (a GPU) rather than root after root (a
    /// software adapter); the same roots either way.
    ilp: bool,
    limits: wgpu::Limits,
    lost: Arc<AtomicBool>,
    sets: [Option<Buffers>; IN_FLIGHT],
    /// Which sets hold a tile not yet read back.
    busy: [bool; IN_FLIGHT],
    next_set: usize,
    /// Test hook: fail the tile with this index (counted from 0), as a lost device would.
    pub inject_failure_at: Option<usize>,
    tiles_run: usize,
    /// Host seconds spent copying tiles out of the mapped buffers (in point order).
    readback_seconds: f64,
    /// Bytes read back.
    readback_bytes: u64,
}

impl GpuContext {
    /// Opens the first adapter wgpu offers (Vulkan, Metal or DX12; `WGPU_BACKEND`
    /// overrides). `Ok(None)` when there is none. The adapter is probed once per
    /// process ([`probe`]); each call opens its own device on it. The f32 shader.
    pub fn open() -> Result<Option<GpuContext>, GpuError> {
        Self::open_with(false)
    }

    /// [`Self::open`] with the shader's f64 build where `f64` is asked and the
    /// adapter has `Features::SHADER_F64` (the device then requires it), the f32
    /// shader otherwise; [`Self::is_f64`] says which.
    pub fn open_with(f64: bool) -> Result<Option<GpuContext>, GpuError> {
        let Some(adapter) = probe() else {
            return Ok(None);
        };
        let info = adapter.get_info();
        let supported = adapter.limits();
        if supported.max_compute_workgroup_size_x < WORKGROUP
            || supported.max_compute_invocations_per_workgroup < WORKGROUP
            || supported.max_storage_buffers_per_shader_stage < 3
        {
            return Err(GpuError(format!(
                "adapter {} cannot run 64-wide compute workgroups with 3 storage buffers",
                info.name
            )));
        }
        let f64 = f64 && adapter_has_f64(&adapter);
        let m = if f64 {
            open_module_with(
                &adapter,
                &info,
                "huntmap",
                "stability",
                &stability_shader(true),
                wgpu::Features::SHADER_F64,
            )?
        } else {
            open_module(&adapter, &info, "huntmap", "stability", SHADER)?
        };
        let ilp = info.device_type != wgpu::DeviceType::Cpu;
        Ok(Some(GpuContext {
            info,
            f64,
            ilp,
            device: m.device.clone(),
            queue: m.queue.clone(),
            limits: m.limits.clone(),
            lost: m.lost.clone(),
            module: m,
            pipelines: [None, None],
            sets: [None, None],
            busy: [false; IN_FLIGHT],
            next_set: 0,
            inject_failure_at: None,
            tiles_run: 0,
            readback_seconds: 0.0,
            readback_bytes: 0,
        }))
    }

    /// Builds the pipeline of the full (`compact` false) or the compact output
    /// now rather than at the first tile, so that a shader the adapter cannot
    /// build is found before any tile and tile times hold no compilation.
    pub fn prepare(&mut self, compact: bool) -> Result<(), GpuError> {
        let which = usize::from(compact);
        if self.pipelines[which].is_some() {
            return Ok(());
        }
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let p = self.stability_pipeline(which);
        if let Some(e) = pollster::block_on(scope.pop()) {
            let build = if self.f64 { " f64 build" } else { "" };
            return Err(GpuError(format!(
                "stability.wgsl{build} ({}) does not build on {}: {e}",
                ENTRIES[which], self.info.name
            )));
        }
        self.pipelines[which] = Some(p);
        Ok(())
    }

    /// Whether this context runs the shader's f64 build ([`Self::open_with`]):
    /// tiles then take f64 setups and axis values ([`Self::submit_tile`]).
    pub fn is_f64(&self) -> bool {
        self.f64
    }

    /// The pipeline of entry point `ENTRIES[which]`, with the shader's `ILP`.
    fn stability_pipeline(&self, which: usize) -> wgpu::ComputePipeline {
        let ilp = if self.ilp { 1.0 } else { 0.0 };
        self.module.pipeline_with(ENTRIES[which], &[("ILP", ilp)])
    }

    /// Whether the shader runs its warm Newton with the roots' Horner chains
    /// interleaved (`ILP`; by default on every adapter but a software one).
    pub fn ilp(&self) -> bool {
        self.ilp
    }

    /// Sets the shader's `ILP` (the pipelines are built again at their next
    /// use): the roots are the same either way (tests/gpu_compact.rs checks it),
    /// only the speed differs.
    pub fn set_ilp(&mut self, on: bool) {
        if on != self.ilp {
            self.ilp = on;
            self.pipelines = [None, None];
        }
    }

    /// A software rasteriser (lavapipe, WARP, SwiftShader) rather than a GPU.
    pub fn is_software(&self) -> bool {
        self.info.device_type == wgpu::DeviceType::Cpu
    }

    pub fn describe(&self) -> String {
        format!(
            "{} ({:?}, {:?})",
            self.info.name, self.info.backend, self.info.device_type
        )
    }

    /// (host seconds spent copying tiles out of the mapped buffers and into point
    /// order, bytes read back) since the context opened.
    pub fn readback_stats(&self) -> (f64, u64) {
        (self.readback_seconds, self.readback_bytes)
    }

    /// Points per tile when the caller leaves it to the device: enough runs to
    /// fill a real GPU several times over, so that no tile ends in a partly idle
    /// wave. A discrete GPU gets 16 M points: 1 M runs of [`RUN`] points, 16 k
    /// workgroups, 3.9 waves of a 132-multiprocessor GPU at 2 048 resident
    /// invocations each (wgpu does not report the multiprocessor count, so this is
    /// sized for the largest current cards; smaller ones run more waves). An
    /// integrated or virtual GPU gets 4 M, a software adapter (the CPU) and any
    /// other the CPU's [`crate::tiles::TILE_POINTS`]. [`Self::max_tile_points`]
    /// still caps it by the device's buffer and dispatch limits.
    pub fn device_tile_points(&self) -> usize {
        tile_points_for(self.info.device_type)
    }

    /// Most points one tile of `nx` columns and `slots` groups may hold, from the
    /// storage-binding, buffer-size and workgroup-count limits (of the full
    /// output, the larger of the two).
    pub fn max_tile_points(&self, nx: usize, slots: usize) -> usize {
        let bytes_per_point = (OutPoint::BYTES * slots) as u64;
        let binding = self
            .limits
            .max_storage_buffer_binding_size
            .min(self.limits.max_buffer_size);
        let by_memory = (binding / bytes_per_point) as usize;
        // runs of RUN points, WORKGROUP runs per workgroup, a 2-D dispatch
        let max_groups = self.limits.max_compute_workgroups_per_dimension as usize;
        let by_dispatch = max_groups * max_groups / slots * WORKGROUP as usize * RUN;
        let runs_per_row = nx.div_ceil(RUN);
        let rows = by_dispatch / (runs_per_row * RUN).max(1);
        by_memory.min(rows.max(1) * nx)
    }

    fn ensure_buffers(&mut self, set: usize, nx: u64, ny: u64, out_bytes: u64) {
        if let Some(b) = &self.sets[set] {
            if b.nx_cap >= nx && b.ny_cap >= ny && b.out_cap >= out_bytes {
                return;
            }
        }
        let d = &self.device;
        let storage = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        let (params_size, elem) = if self.f64 {
            (PARAMS64_SIZE as u64, 8)
        } else {
            (PARAMS_SIZE as u64, 4)
        };
        let params = storage(
            "params",
            params_size,
            wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        );
        let input = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_DST;
        let xs = storage("xs", nx * elem, input);
        let ys = storage("ys", ny * elem, input);
        let out = storage(
            "out",
            out_bytes,
            wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC,
        );
        let staging = storage(
            "staging",
            out_bytes,
            wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
        );
        let bind_group = d.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("stability"),
            layout: &self.module.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: params.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: xs.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: ys.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 3,
                    resource: out.as_entire_binding(),
                },
            ],
        });
        self.sets[set] = Some(Buffers {
            nx_cap: nx,
            ny_cap: ny,
            out_cap: out_bytes,
            params,
            xs,
            ys,
            out,
            staging,
            bind_group,
        });
    }

    /// Runs one tile: the same layout and values as [`crate::cpu::run_tile`] in
    /// f32 (or f64 on a context of the f64 build, [`Self::is_f64`]).
    pub fn run_tile<T: ShaderReal>(
        &mut self,
        setup: &Setup<T>,
        xs: &[T],
        ys: &[T],
    ) -> Result<Vec<OutPoint>, GpuError> {
        let p = self.submit_tile(setup, xs, ys, false)?;
        match self.finish_tile(p)? {
            TileOutput::Full(v) => Ok(v),
            TileOutput::Compact { .. } => unreachable!("a full tile comes back full"),
        }
    }

    /// Runs one tile with the compact output: (largest growth rates, label
    /// bytes), in [`crate::cpu::run_tile`]'s order.
    pub fn run_tile_compact<T: ShaderReal>(
        &mut self,
        setup: &Setup<T>,
        xs: &[T],
        ys: &[T],
    ) -> Result<(Vec<f32>, Vec<u8>), GpuError> {
        let p = self.submit_tile(setup, xs, ys, true)?;
        match self.finish_tile(p)? {
            TileOutput::Compact { growth, labels } => Ok((growth, labels)),
            TileOutput::Full(_) => unreachable!("a compact tile comes back compact"),
        }
    }

    /// Uploads one tile and submits its compute and copy, into the next of the
    /// [`IN_FLIGHT`] buffer sets; returns at once. At most [`IN_FLIGHT`] tiles
    /// may be pending; [`Self::finish_tile`] reads them back in order. `T` is
    /// the context's build: f64 exactly where [`Self::is_f64`].
    pub fn submit_tile<T: ShaderReal>(
        &mut self,
        setup: &Setup<T>,
        xs: &[T],
        ys: &[T],
        compact: bool,
    ) -> Result<PendingTile, GpuError> {
        if T::IS_F64 != self.f64 {
            let (given, built) = if self.f64 {
                ("f32", "f64")
            } else {
                ("f64", "f32")
            };
            return Err(GpuError(format!(
                "a tile in {given} submitted to the shader's {built} build"
            )));
        }
        let tile = self.tiles_run;
        self.tiles_run += 1;
        if self.inject_failure_at == Some(tile) {
            return Err(GpuError(format!(
                "injected failure on tile {tile} (test hook)"
            )));
        }
        if self.lost.load(Ordering::SeqCst) {
            return Err(GpuError("device lost".into()));
        }
        let set = self.next_set;
        if self.busy[set] {
            return Err(GpuError(format!(
                "more than {IN_FLIGHT} tiles submitted before the first was read back"
            )));
        }
        let nx = setup.nx as usize;
        let ny = setup.ny as usize;
        let slots = setup.n_groups as usize;
        let out_bytes = readback_bytes(nx, ny, slots, compact);
        if nx * ny > self.max_tile_points(nx, slots) {
            return Err(GpuError(format!(
                "tile of {} points exceeds the adapter's limits",
                nx * ny
            )));
        }
        // an empty ys binding is not allowed: pad to one element
        let ys_padded: Vec<T> = if ys.is_empty() {
            vec![T::ZERO]
        } else {
            ys.to_vec()
        };
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let oom = self.device.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
        let which = usize::from(compact);
        if self.pipelines[which].is_none() {
            self.pipelines[which] = Some(self.stability_pipeline(which));
        }
        self.ensure_buffers(set, xs.len() as u64, ys_padded.len() as u64, out_bytes);
        let b = self.sets[set].as_ref().expect("buffers");
        self.queue
            .write_buffer(&b.params, 0, &T::params_bytes(setup));
        self.queue.write_buffer(&b.xs, 0, bytemuck::cast_slice(xs));
        self.queue
            .write_buffer(&b.ys, 0, bytemuck::cast_slice(&ys_padded));
        let runs = (nx.div_ceil(RUN) * ny * slots) as u32;
        let groups = runs.div_ceil(WORKGROUP);
        let max_dim = self.limits.max_compute_workgroups_per_dimension;
        let wx = groups.min(max_dim).max(1);
        let wy = groups.div_ceil(wx).max(1);
        let mut encoder = self
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("tile"),
            });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("stability"),
                timestamp_writes: None,
            });
            pass.set_pipeline(self.pipelines[which].as_ref().expect("built above"));
            pass.set_bind_group(0, &b.bind_group, &[]);
            pass.dispatch_workgroups(wx, wy, 1);
        }
        encoder.copy_buffer_to_buffer(&b.out, 0, &b.staging, 0, out_bytes);
        let index = self.queue.submit(Some(encoder.finish()));
        // wgpu validates as it records and submits: the scopes hold every error now
        let oom_err = pollster::block_on(oom.pop());
        let val_err = pollster::block_on(validation.pop());
        if let Some(e) = val_err.or(oom_err) {
            return Err(GpuError(format!("{e}")));
        }
        let readback = start_readback(&b.staging, out_bytes);
        self.busy[set] = true;
        self.next_set = (set + 1) % IN_FLIGHT;
        Ok(PendingTile {
            set,
            index,
            readback,
            nx,
            ny,
            slots,
            compact,
        })
    }

    /// Waits for a submitted tile and reads it back (the compact output put back
    /// in point order, in parallel over rows).
    pub fn finish_tile(&mut self, p: PendingTile) -> Result<TileOutput, GpuError> {
        self.busy[p.set] = false;
        let (nx, ny, slots) = (p.nx, p.ny, p.slots);
        let what = Awaited {
            work: "the tile",
            data: "the tile",
            timeout: TILE_TIMEOUT,
        };
        let data = finish_readback(
            &self.device,
            p.index,
            p.readback,
            &self.lost,
            &what,
            |bytes| {
                let t0 = std::time::Instant::now();
                let out = if p.compact {
                    let (growth, labels) = uncompact(bytes, nx, ny * slots);
                    TileOutput::Compact { growth, labels }
                } else {
                    // the shader's array<vec4<f32>>, point by point
                    TileOutput::Full(bytemuck::cast_slice(bytes).to_vec())
                };
                (out, bytes.len() as u64, t0.elapsed().as_secs_f64())
            },
        )?;
        self.readback_bytes += data.1;
        self.readback_seconds += data.2;
        Ok(data.0)
    }
}

/// The compact output (`main_compact`'s blocks of `RUN` points, row after row)
/// in point order: (growth rates, label bytes) of `rows` rows of `nx` points.
fn uncompact(bytes: &[u8], nx: usize, rows: usize) -> (Vec<f32>, Vec<u8>) {
    use rayon::prelude::*;
    let runs = nx.div_ceil(RUN);
    let block = RUN * crate::kernel::COMPACT_BYTES;
    let row_bytes = runs * block;
    debug_assert_eq!(bytes.len(), row_bytes * rows);
    let mut growth = vec![0f32; nx * rows];
    let mut labels = vec![0u8; nx * rows];
    growth
        .par_chunks_mut(nx.max(1))
        .zip(labels.par_chunks_mut(nx.max(1)))
        .zip(bytes.par_chunks(row_bytes.max(1)))
        .for_each(|((g, l), src)| {
            for (r, blk) in src.chunks_exact(block).enumerate() {
                let ix0 = r * RUN;
                let n = RUN.min(nx - ix0);
                for j in 0..n {
                    let w = [blk[4 * j], blk[4 * j + 1], blk[4 * j + 2], blk[4 * j + 3]];
                    g[ix0 + j] = f32::from_le_bytes(w);
                }
                l[ix0..ix0 + n].copy_from_slice(&blk[4 * RUN..4 * RUN + n]);
            }
        });
    (growth, labels)
}

/// A map of a staging buffer asked for ([`start_readback`]), answered once the
/// submission before it has run.
pub(crate) struct Readback {
    staging: wgpu::Buffer,
    bytes: u64,
    rx: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

/// Asks for the first `bytes` of `staging` to be mapped for reading once the
/// work submitted before this call is done; returns at once.
pub(crate) fn start_readback(staging: &wgpu::Buffer, bytes: u64) -> Readback {
    let (tx, rx) = mpsc::channel();
    staging
        .slice(0..bytes)
        .map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
    Readback {
        staging: staging.clone(),
        bytes,
        rx,
    }
}

/// What [`finish_readback`] waits for: the names its errors give and how long.
pub(crate) struct Awaited<'a> {
    /// What ran ("the tile"): "waiting for the tile: ...".
    pub work: &'a str,
    /// What is read back ("the tile", "the points"): "reading the tile back: ...".
    pub data: &'a str,
    pub timeout: Duration,
}

/// How long one wait for a submission lasts before the signal flag is read.
const WAIT_SLICE: Duration = Duration::from_millis(50);

/// The text of the [`GpuError`] of a wait that a signal cut short: the caller
/// stops (`crate::output::check_interrupt`), it recomputes nothing on the CPU.
const INTERRUPTED: &str = "interrupted by a signal";

/// Waits for submission `index`, then hands the mapped bytes of the readback's
/// staging buffer to `read` and unmaps it: the poll and readback sequence the
/// 3 x 3 kernel and the general kernel (`crate::general::gpu`) share. A lost
/// device (`lost`) fails it.
pub(crate) fn finish_readback<T>(
    device: &wgpu::Device,
    index: wgpu::SubmissionIndex,
    readback: Readback,
    lost: &AtomicBool,
    what: &Awaited,
    read: impl FnOnce(&[u8]) -> T,
) -> Result<T, GpuError> {
    // waited for in slices, so that a signal stops the run within a slice, not
    // after the tiles in flight (seconds each on a software adapter)
    let start = std::time::Instant::now();
    loop {
        let polled = device.poll(wgpu::PollType::Wait {
            submission_index: Some(index.clone()),
            timeout: Some(WAIT_SLICE.min(what.timeout)),
        });
        match polled {
            Ok(_) => break,
            Err(wgpu::PollError::Timeout) if start.elapsed() < what.timeout => {
                if crate::output::interrupted() {
                    return Err(GpuError(INTERRUPTED.into()));
                }
            }
            Err(e) => return Err(GpuError(format!("waiting for {}: {e}", what.work))),
        }
    }
    let data = what.data;
    match readback.rx.recv_timeout(what.timeout) {
        Ok(Ok(())) => {}
        Ok(Err(e)) => return Err(GpuError(format!("reading {data} back: {e}"))),
        Err(_) => return Err(GpuError(format!("{data} never came back"))),
    }
    let out = match readback.staging.slice(0..readback.bytes).get_mapped_range() {
        Ok(view) => read(&view),
        Err(e) => return Err(GpuError(format!("reading {data} back: {e}"))),
    };
    readback.staging.unmap();
    if lost.load(Ordering::SeqCst) {
        return Err(GpuError("device lost".into()));
    }
    Ok(out)
}

/// A device on `adapter` with one compute pipeline of `shader` over four
/// bindings (0 uniform, 1 and 2 read-only storage, 3 read-write storage): the
/// set-up the 3 x 3 kernel and the general kernel (`crate::general::gpu`) share.
/// The device asks for the adapter's own buffer limits; a lost device sets `lost`.
pub(crate) struct Compute {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub pipeline: wgpu::ComputePipeline,
    pub layout: wgpu::BindGroupLayout,
    pub limits: wgpu::Limits,
    pub lost: Arc<AtomicBool>,
}

/// Opens [`Compute`] on `adapter` for the shader `name`.wgsl (`shader`, its text).
pub(crate) fn open_compute(
    adapter: &wgpu::Adapter,
    info: &wgpu::AdapterInfo,
    device_label: &str,
    name: &str,
    shader: &str,
) -> Result<Compute, GpuError> {
    let m = open_module(adapter, info, device_label, name, shader)?;
    let scope = m.device.push_error_scope(wgpu::ErrorFilter::Validation);
    let pipeline = m.pipeline("main");
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError(format!(
            "{name}.wgsl does not build on {}: {e}",
            info.name
        )));
    }
    Ok(Compute {
        device: m.device,
        queue: m.queue,
        pipeline,
        layout: m.layout,
        limits: m.limits,
        lost: m.lost,
    })
}

/// A device and a validated shader module with the four-binding layout of
/// [`Compute`], its pipelines built on demand ([`ComputeModule::pipeline`]).
pub(crate) struct ComputeModule {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub module: wgpu::ShaderModule,
    pub pipeline_layout: wgpu::PipelineLayout,
    pub layout: wgpu::BindGroupLayout,
    pub limits: wgpu::Limits,
    pub lost: Arc<AtomicBool>,
    pub name: String,
}

impl ComputeModule {
    /// The compute pipeline of entry point `entry` (errors go to the caller's
    /// error scope).
    pub fn pipeline(&self, entry: &str) -> wgpu::ComputePipeline {
        self.pipeline_with(entry, &[])
    }

    /// [`Self::pipeline`] with values of the shader's pipeline-overridable
    /// constants (name, value).
    pub fn pipeline_with(&self, entry: &str, constants: &[(&str, f64)]) -> wgpu::ComputePipeline {
        self.device
            .create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(&self.name),
                layout: Some(&self.pipeline_layout),
                module: &self.module,
                entry_point: Some(entry),
                compilation_options: wgpu::PipelineCompilationOptions {
                    constants,
                    ..Default::default()
                },
                cache: None,
            })
    }
}

/// [`GpuContext::device_tile_points`] for a device of type `t`.
pub fn tile_points_for(t: wgpu::DeviceType) -> usize {
    match t {
        wgpu::DeviceType::DiscreteGpu => 1 << 24,
        wgpu::DeviceType::IntegratedGpu | wgpu::DeviceType::VirtualGpu => 1 << 22,
        wgpu::DeviceType::Cpu | wgpu::DeviceType::Other => crate::tiles::TILE_POINTS,
    }
}

/// Whether `adapter` offers `Features::SHADER_F64` (f64 arithmetic in shaders).
pub fn adapter_has_f64(adapter: &wgpu::Adapter) -> bool {
    adapter.features().contains(wgpu::Features::SHADER_F64)
}

/// Opens a device on `adapter` and builds the shader `name`.wgsl (`shader`) and
/// the bindings' layout: [`open_compute`] without its pipeline.
pub(crate) fn open_module(
    adapter: &wgpu::Adapter,
    info: &wgpu::AdapterInfo,
    device_label: &str,
    name: &str,
    shader: &str,
) -> Result<ComputeModule, GpuError> {
    open_module_with(
        adapter,
        info,
        device_label,
        name,
        shader,
        wgpu::Features::empty(),
    )
}

/// [`open_module`] on a device that requires `features` (the caller checked
/// that the adapter has them).
pub(crate) fn open_module_with(
    adapter: &wgpu::Adapter,
    info: &wgpu::AdapterInfo,
    device_label: &str,
    name: &str,
    shader: &str,
    features: wgpu::Features,
) -> Result<ComputeModule, GpuError> {
    let supported = adapter.limits();
    // ask for the adapter's own buffer limits: the tiling reads them back
    let required = wgpu::Limits {
        max_storage_buffer_binding_size: supported.max_storage_buffer_binding_size,
        max_buffer_size: supported.max_buffer_size,
        max_compute_workgroups_per_dimension: supported.max_compute_workgroups_per_dimension,
        ..wgpu::Limits::default()
    };
    let (device, queue) = quietly(|| {
        pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some(device_label),
            required_features: features,
            required_limits: required.clone(),
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
    })
    .map_err(|e| GpuError(format!("cannot open device on {}: {e}", info.name)))?;
    let lost = Arc::new(AtomicBool::new(false));
    let flag = lost.clone();
    device.set_device_lost_callback(move |_, _| flag.store(true, Ordering::SeqCst));
    // errors are collected through error scopes per tile; anything else is logged
    device.on_uncaptured_error(Arc::new(|e| eprintln!("huntmap: GPU error: {e}")));

    let scope = device.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(&format!("{name}.wgsl")),
        source: wgpu::ShaderSource::Wgsl(shader.into()),
    });
    let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer {
            ty,
            has_dynamic_offset: false,
            min_binding_size: None,
        },
        count: None,
    };
    let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some(name),
        entries: &[
            entry(0, wgpu::BufferBindingType::Uniform),
            entry(1, wgpu::BufferBindingType::Storage { read_only: true }),
            entry(2, wgpu::BufferBindingType::Storage { read_only: true }),
            entry(3, wgpu::BufferBindingType::Storage { read_only: false }),
        ],
    });
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(name),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    if let Some(e) = pollster::block_on(scope.pop()) {
        return Err(GpuError(format!(
            "{name}.wgsl does not build on {}: {e}",
            info.name
        )));
    }
    Ok(ComputeModule {
        device,
        queue,
        module,
        pipeline_layout,
        layout,
        limits: required,
        lost,
        name: name.to_string(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `main_compact`'s blocks, built by hand: per row of `nx` points, runs of
    /// RUN points, each 16 f32 growth rates then 16 label bytes.
    #[test]
    fn compact_blocks_come_back_in_point_order() {
        let (nx, rows): (usize, usize) = (20, 3); // two runs per row, the second of 4 points
        let runs = nx.div_ceil(RUN);
        assert_eq!(runs, 2);
        let mut bytes = vec![0xAAu8; rows * runs * RUN * 5];
        assert_eq!(bytes.len() as u64, readback_bytes(nx, rows, 1, true));
        for row in 0..rows {
            for r in 0..runs {
                let block = (row * runs + r) * RUN * 5;
                for j in 0..RUN.min(nx - r * RUN) {
                    let ix = r * RUN + j;
                    let g = (row * 100 + ix) as f32 + 0.5;
                    bytes[block + 4 * j..block + 4 * j + 4].copy_from_slice(&g.to_le_bytes());
                    bytes[block + 4 * RUN + j] = (row * nx + ix) as u8;
                }
            }
        }
        let (growth, labels) = uncompact(&bytes, nx, rows);
        assert_eq!(growth.len(), nx * rows);
        for row in 0..rows {
            for ix in 0..nx {
                let k = row * nx + ix;
                assert_eq!(growth[k], (row * 100 + ix) as f32 + 0.5, "({ix}, {row})");
                assert_eq!(labels[k], k as u8, "({ix}, {row})");
            }
        }
    }

    #[test]
    fn a_discrete_gpu_tile_fills_several_waves_of_the_largest_cards() {
        // an H100 SXM: 132 multiprocessors, at most 2 048 resident invocations
        // each; one invocation runs RUN points
        let wave_points = 132 * 2048 * RUN;
        let t = tile_points_for(wgpu::DeviceType::DiscreteGpu);
        assert!(
            t >= 3 * wave_points,
            "{t} points < 3 waves of {wave_points}"
        );
        // and stays within one 32-bit storage binding of full output for two groups
        assert!((t * 2 * crate::kernel::OutPoint::BYTES) as u64 <= u32::MAX as u64 + 1);
        // a software adapter keeps the CPU's tile (it runs on the same cores)
        assert_eq!(
            tile_points_for(wgpu::DeviceType::Cpu),
            crate::tiles::TILE_POINTS
        );
        assert!(tile_points_for(wgpu::DeviceType::IntegratedGpu) <= t);
    }
}
