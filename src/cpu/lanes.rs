//! The stability kernel with grid rows marching together in SIMD lanes.
//!
//! [`super::stability::stability_run`] takes one row at a time and follows each
//! point's roots along x (warm Newton from a linear prediction, cold restart when
//! the Vieta checks fail). Here a *block* of `L` rows marches along x in lockstep:
//! lane `l` is row `l` of the block, and the roots, coefficients and Newton state
//! are held as structure of arrays (`[[T; L]; MAXD]`), so each arithmetic step is
//! one vector instruction over the lanes. A lane whose Newton iteration has
//! converged is masked (its values are kept by a select), and the block iterates
//! until every lane has converged or failed. Lanes that cannot run warm (first
//! point, another number of roots than the block, a failed Newton or Vieta check)
//! take the scalar twin's cold path, and every lane's roots are classified by the
//! scalar [`classify`], so a change there applies here unchanged.
//!
//! Every lane performs exactly the scalar twin's operations in the scalar twin's
//! order (no fused multiply-add, Smith's division with its two branches written as
//! selects that give the same bits), so the outputs equal
//! [`super::stability::stability_run`]'s bit for bit, in f64 and in f32
//! (`tests/simd.rs`).
//!
//! The instruction set is chosen at run time for the CPU it runs on: AVX-512F,
//! AVX2 + FMA (FMA only selects the CPUs the level is meant for; the kernel never
//! fuses), or the baseline of the target (SSE2 on x86-64, NEON on aarch64). The
//! same generic code is compiled once per level with `#[target_feature]` and LLVM
//! vectorises the lane loops. Each level costs two copies of the kernel per
//! precision (4 and 6 roots) in build time, so only copies that pay are built:
//! 10 of the 12 (in f64 the baseline runs the scalar twin itself: its lanes
//! measured x1.05, no gain over two SSE2 f64 per register). AVX2 holds each
//! value in two 256-bit registers (8 f64, 16 f32 rows per block).
//!
//! What the speed takes (measured with `perf` on this project's AMD EPYC, Zen 3,
//! 2026-12-17): masks of the values' width (`Lane`: u64 for f64, u32 for
//! f32), never `[bool; L]`, whose bytes cost a conversion at every use; selects
//! as bit blends (`sel`), since a branchy `x = if m { a } else { x }` loses its
//! else branch and becomes a masked store; no copies of whole `[[T; L]; MAXD]`
//! arrays per point and no value stored lane by lane and read back as a vector
//! (a store-forwarding stall); the Newton's Horner passes of one root at AVX2
//! and at the baseline (`P`: two registers per value, so 3 roots spill; 2 roots
//! measured -10 % in f64), 3 at AVX-512. With these the AVX2 lanes give x2.1
//! (f64) and x3.0 (f32) the scalar twin's points per CPU-second (before: x1.43
//! and x1.97), the f32 baseline x1.8 (before x1.21); 4 f64 rows (one register,
//! 3 roots per pass) gave x1.84. On 2026-12-18 `perf` (samples attributed to
//! the inlined functions with `addr2line -i`) found the Vieta checks at 12-18 %
//! of the f64 kernel: their `&&` chains and `[bool; L]` result had left the
//! whole check scalar (2038 instructions per block and point, `vdivsd` and
//! branches); as masks they are vector code at 3-5 %. With that, the reduced
//! rules for a block of complex polynomials at positive conicity (`classify`),
//! the sign check left out for a root no lane reports, and the f32 store made
//! block by block from a per-thread scratch (a tile-sized f64 buffer cost its
//! page faults, ~10 % of the CPU time), callgrind counts 437 M -> 331 M
//! instructions in f64 and 159 M -> 133 M in f32 on a 512 x 512 plane, and the
//! AVX2 lanes give x2.6-x2.9 (f64) the scalar twin's points per CPU-second.
//! The rest is the arithmetic the scalar twin does: in f64 a block's point
//! takes ~2.2 lockstep Newton iterations, 11.9 root passes of Horner in all,
//! within 0.2 % of the evaluations the roots' own convergence needs (the
//! scalar twin evaluates all six roots at each of its ~2.2 iterations), and the
//! divisions of Smith's quotients (3 per root and iteration, which bit
//! identity keeps) take ~8 % of the kernel. Fusing each pass's Newton steps
//! into its Horner pass, and 2 roots per pass, measured slower. Later that
//! day, Newton's Horner accumulators made the pass's locals (no fill of four
//! M x L arrays per iteration) and the sign checks' |c_k| summed once per
//! block: 331 M -> 314 M instructions in f64. Tried and left out then: 12 f64
//! rows per block (three registers; 3-19 % slower), three buffers trading
//! places instead of the march's copies of the roots (+3 % instructions), and
//! Horner's first derivative step left out where it is exact (+4 %: the
//! guard costs more than the step). With the classification removed
//! altogether (an experiment) the f64 lanes took 19-23 % less CPU time,
//! which at today's x2.4-x2.8 would be x3.1-x3.6 the scalar twin: the rest
//! is Newton and the march. README, "Performance", has the measurements and
//! the build times.

use super::real::{Cx, Real};
use super::stability::{classify, point_roots, stability_run, Setup, FAILED, OUT_WIDTH};
use super::stability::{
    Point, ABSENT, P_ALPHA, P_EPS2, P_EPS2G, P_ETA, P_G, P_KAPPA, P_NONE, P_SPEED,
};
use rayon::prelude::*;

const MAXD: usize = 6;
const WARM_ITER: usize = 12;
const NO_WARM: usize = usize::MAX;

/// Instruction-set level of the lane kernel.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// AVX-512F: 8 f64 or 16 f32 lanes per register.
    Avx512,
    /// AVX2 with FMA: 8 f64 or 16 f32 lanes, two 256-bit registers per value
    /// (faster than one on this project's AMD EPYC; see the module's
    /// documentation). FMA is only required so that the level runs on the CPUs
    /// it is meant for: the kernel never fuses.
    Avx2,
    /// The target's baseline vector unit (SSE2 on x86-64): f32 lanes; f64 is
    /// the scalar twin (see the module's documentation).
    Baseline,
}

impl Level {
    pub fn name(self) -> &'static str {
        match self {
            Level::Avx512 => "avx512",
            Level::Avx2 => "avx2",
            Level::Baseline => "baseline",
        }
    }

    /// Whether this CPU can run the level.
    pub fn available(self) -> bool {
        match self {
            Level::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Level::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(target_arch = "x86_64")]
            Level::Avx2 => {
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
            }
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Every level this CPU can run, best first.
    pub fn all_available() -> Vec<Level> {
        [Level::Avx512, Level::Avx2, Level::Baseline]
            .into_iter()
            .filter(|l| l.available())
            .collect()
    }
}

/// The best level this CPU runs (`HUNTMAP_SIMD=avx2|baseline` lowers it, for
/// comparisons; a level the CPU does not run, or any other value, is ignored).
pub fn detected() -> Level {
    level_from(std::env::var("HUNTMAP_SIMD").ok().as_deref())
}

/// The level that `HUNTMAP_SIMD` set to `var` (`None`: unset) selects on this
/// CPU: `baseline`, or `avx2` where the CPU runs it; else the best level.
pub fn level_from(var: Option<&str>) -> Level {
    match var {
        Some("baseline") => Level::Baseline,
        Some("avx2") if Level::Avx2.available() => Level::Avx2,
        _ => Level::all_available()[0],
    }
}

/// Whether `level` runs lanes for values of `bytes` bytes (else the scalar twin).
pub fn has_lanes(level: Level, bytes: usize) -> bool {
    !(level == Level::Baseline && bytes == 8)
}

/// Rows per block (lanes) of the kernel at `level` for values of `bytes` bytes.
pub fn lanes(level: Level, bytes: usize) -> usize {
    match (level, bytes) {
        (Level::Avx512 | Level::Avx2, 4) => 16,
        (_, 4) => 8,
        (Level::Avx512 | Level::Avx2, _) => 8,
        (Level::Baseline, _) => 1,
    }
}

/// The same tile as [`super::run_tile`] (same layout, same values bit for bit),
/// on the best level of this CPU.
pub fn run_tile<T: Real>(setup: &Setup<T>, xs: &[T], ys: &[T]) -> Vec<f32> {
    run_tile_at(detected(), setup, xs, ys)
}

/// [`run_tile`] at a given level (which must be available).
pub fn run_tile_at<T: Real>(level: Level, setup: &Setup<T>, xs: &[T], ys: &[T]) -> Vec<f32> {
    let mut out = vec![0.0f32; tile_values(setup)];
    fill(level, setup, xs, ys, &mut out, |v| v.to_f64() as f32);
    out
}

/// [`run_tile`] as the kernel's output points (`crate::kernel::OutPoint`), the
/// store to f32 the shader makes, into `out`, whose allocation is reused (a
/// mapper's tiles are all of a size: a fresh buffer per tile costs its page
/// faults again each time). Every point of `out` is written.
pub fn run_tile_points_into<T: Real>(
    setup: &Setup<T>,
    xs: &[T],
    ys: &[T],
    out: &mut Vec<crate::kernel::OutPoint>,
) {
    let points = tile_values(setup) / OUT_WIDTH;
    if out.len() != points {
        out.clear();
        out.resize(points, crate::kernel::OutPoint::default());
    }
    // OUT_WIDTH f32 per point, the layout of OutPoint (Pod)
    let values: &mut [f32] = bytemuck::cast_slice_mut(&mut out[..]);
    fill(detected(), setup, xs, ys, values, |v| v.to_f64() as f32);
}

/// The tile's values in T, before the f32 store: `setup.n_groups` slots x rows x
/// columns x OUT_WIDTH.
pub fn run_tile_values<T: Real>(level: Level, setup: &Setup<T>, xs: &[T], ys: &[T]) -> Vec<T> {
    let mut out = vec![T::ZERO; tile_values(setup)];
    fill(level, setup, xs, ys, &mut out, |v| v);
    out
}

/// Values in a tile of `setup`: slots x rows x columns x OUT_WIDTH.
fn tile_values<T: Real>(setup: &Setup<T>) -> usize {
    setup.n_groups as usize * setup.ny as usize * setup.nx as usize * OUT_WIDTH
}

/// The tile into `out` ([`tile_values`] long), each value stored through
/// `store` as its block (or, for the scalar twin, its row) is done: the
/// values in T live only in a scratch block per worker, which the cache
/// holds, and never in a tile-sized buffer.
fn fill<T: Real, O: Copy + Send + Sync>(
    level: Level,
    setup: &Setup<T>,
    xs: &[T],
    ys: &[T],
    out: &mut [O],
    store: impl Fn(T) -> O + Sync,
) {
    assert!(
        level.available(),
        "{} is not available on this CPU",
        level.name()
    );
    assert_eq!(out.len(), tile_values(setup), "the tile's output length");
    let nx = setup.nx as usize;
    if out.is_empty() {
        return;
    }
    // rows per chunk: a block of lanes, or one row of the scalar twin (same
    // values; f64 at the baseline)
    let simd = has_lanes(level, std::mem::size_of::<T>());
    let l = if simd {
        lanes(level, std::mem::size_of::<T>())
    } else {
        1
    };
    let ny = setup.ny as usize;
    out.par_chunks_mut(l * nx * OUT_WIDTH)
        .enumerate()
        .for_each(|(b, chunk)| {
            with_scratch::<T>(chunk.len(), |values| {
                // every value of the chunk is written by the kernel (nothing of
                // a previous block is left)
                if simd {
                    block(level, setup, xs, ys, b * l, values);
                } else {
                    stability_run(setup, xs, ys, b / ny, b % ny, 0, nx, values);
                }
                for (o, &v) in chunk.iter_mut().zip(values.iter()) {
                    *o = store(v);
                }
            })
        });
}

thread_local! {
    /// Each worker's scratch block, kept for the thread's life (a fresh
    /// buffer per block would be zeroed and page-faulted in each time).
    static SCRATCH: std::cell::RefCell<Vec<f64>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// `f` on `n` values of T in this thread's scratch (T is f32 or f64: the
/// values live in f64 words, 8-byte aligned, and every bit pattern of them is
/// a valid T).
fn with_scratch<T: Real>(n: usize, f: impl FnOnce(&mut [T])) {
    use std::any::TypeId;
    let id = TypeId::of::<T>();
    assert!(id == TypeId::of::<f32>() || id == TypeId::of::<f64>());
    let size = std::mem::size_of::<T>();
    SCRATCH.with(|cell| {
        let mut buf = cell.borrow_mut();
        let words = (n * size).div_ceil(8);
        if buf.len() < words {
            buf.resize(words, 0.0);
        }
        // SAFETY: the buffer holds at least n * size initialised bytes, 8-byte
        // aligned, and T is f32 or f64 (checked above): aligned, valid for any bits
        let values = unsafe { std::slice::from_raw_parts_mut(buf.as_mut_ptr().cast::<T>(), n) };
        f(values)
    })
}

fn block<T: Real>(level: Level, s: &Setup<T>, xs: &[T], ys: &[T], row0: usize, out: &mut [T]) {
    use std::any::TypeId;
    // one copy of the kernel per level and precision that has lanes: the
    // precision is dispatched here by type, so that no generic call instantiates
    // the copies left out (f64 at the baseline)
    if TypeId::of::<T>() == TypeId::of::<f32>() {
        // SAFETY: T is f32 (same type, same layout)
        let (s, xs, ys, out) = unsafe {
            (
                &*(s as *const Setup<T>).cast::<Setup<f32>>(),
                std::slice::from_raw_parts(xs.as_ptr().cast::<f32>(), xs.len()),
                std::slice::from_raw_parts(ys.as_ptr().cast::<f32>(), ys.len()),
                std::slice::from_raw_parts_mut(out.as_mut_ptr().cast::<f32>(), out.len()),
            )
        };
        block_f32(level, s, xs, ys, row0, out)
    } else if TypeId::of::<T>() == TypeId::of::<f64>() {
        // SAFETY: T is f64 (same type, same layout)
        let (s, xs, ys, out) = unsafe {
            (
                &*(s as *const Setup<T>).cast::<Setup<f64>>(),
                std::slice::from_raw_parts(xs.as_ptr().cast::<f64>(), xs.len()),
                std::slice::from_raw_parts(ys.as_ptr().cast::<f64>(), ys.len()),
                std::slice::from_raw_parts_mut(out.as_mut_ptr().cast::<f64>(), out.len()),
            )
        };
        block_f64(level, s, xs, ys, row0, out)
    } else {
        unreachable!("Real is implemented for f32 and f64 only")
    }
}

fn block_f32(level: Level, s: &Setup<f32>, xs: &[f32], ys: &[f32], row0: usize, out: &mut [f32]) {
    #[cfg(target_arch = "x86_64")]
    if level == Level::Avx512 {
        // SAFETY: the level is available (checked by run_tile_values)
        return unsafe { block_avx512::<f32, 16>(s, xs, ys, row0, out) };
    }
    #[cfg(target_arch = "x86_64")]
    if level == Level::Avx2 {
        // SAFETY: the level is available (checked by run_tile_values)
        return unsafe { block_avx2::<f32, 16, 1>(s, xs, ys, row0, out) };
    }
    let _ = level;
    block_impl::<f32, 8, 1>(s, xs, ys, row0, out)
}

fn block_f64(level: Level, s: &Setup<f64>, xs: &[f64], ys: &[f64], row0: usize, out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if level == Level::Avx512 {
        // SAFETY: the level is available (checked by run_tile_values)
        return unsafe { block_avx512::<f64, 8>(s, xs, ys, row0, out) };
    }
    #[cfg(target_arch = "x86_64")]
    if level == Level::Avx2 {
        // SAFETY: the level is available (checked by run_tile_values)
        return unsafe { block_avx2::<f64, 8, 1>(s, xs, ys, row0, out) };
    }
    let _ = (level, s, xs, ys, row0, out);
    unreachable!("f64 at the baseline runs the scalar twin (run_tile_values)")
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn block_avx512<T: Lane, const L: usize>(
    s: &Setup<T>,
    xs: &[T],
    ys: &[T],
    row0: usize,
    out: &mut [T],
) {
    block_impl::<T, L, 3>(s, xs, ys, row0, out)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn block_avx2<T: Lane, const L: usize, const P: usize>(
    s: &Setup<T>,
    xs: &[T],
    ys: &[T],
    row0: usize,
    out: &mut [T],
) {
    block_impl::<T, L, P>(s, xs, ys, row0, out)
}

/// `body` for each `i` in 0..n (n a constant expression up to 7), written out so
/// that LLVM vectorises the loops over the lanes inside it and never the loop
/// over roots (which it would with gathers across the lanes).
macro_rules! unroll {
    ($i:ident < $n:expr => $body:block) => {
        unroll!(@ $i, $n, $body, 0 1 2 3 4 5 6)
    };
    (@ $i:ident, $n:expr, $body:block, $($k:literal)*) => {
        $(
            #[allow(unconditional_panic, unused_comparisons)]
            if $k < $n {
                let $i: usize = $k;
                $body
            }
        )*
    };
}

/// Lane vectors: one value per lane.
type V<T, const L: usize> = [T; L];

/// A value type of the lanes with its lane mask: an unsigned integer of the
/// value's width, all ones (true) or zero (false), so that a mask is a vector of
/// the values' shape (a comparison's result, a blend's selector) and never
/// passes through bytes, as `[bool; L]` does.
pub(super) trait Lane: Real {
    type B: Copy
        + PartialEq
        + std::ops::BitAnd<Output = Self::B>
        + std::ops::BitOr<Output = Self::B>
        + std::ops::Not<Output = Self::B>;
    const NO: Self::B;
    const YES: Self::B;
    /// Root index `i` as a lane integer.
    fn idx(i: usize) -> Self::B;
    fn to_b(self) -> Self::B;
    fn from_b(b: Self::B) -> Self;
}

impl Lane for f32 {
    type B = u32;
    const NO: u32 = 0;
    const YES: u32 = u32::MAX;
    #[inline(always)]
    fn idx(i: usize) -> u32 {
        i as u32
    }
    #[inline(always)]
    fn to_b(self) -> u32 {
        self.to_bits()
    }
    #[inline(always)]
    fn from_b(b: u32) -> f32 {
        f32::from_bits(b)
    }
}

impl Lane for f64 {
    type B = u64;
    const NO: u64 = 0;
    const YES: u64 = u64::MAX;
    #[inline(always)]
    fn idx(i: usize) -> u64 {
        i as u64
    }
    #[inline(always)]
    fn to_b(self) -> u64 {
        self.to_bits()
    }
    #[inline(always)]
    fn from_b(b: u64) -> f64 {
        f64::from_bits(b)
    }
}

/// The mask of `c`.
#[inline(always)]
fn mk<T: Lane>(c: bool) -> T::B {
    if c {
        T::YES
    } else {
        T::NO
    }
}

/// Whether mask `m` is set.
#[inline(always)]
fn is<T: Lane>(m: T::B) -> bool {
    m != T::NO
}

/// Lane integer `a` where mask `m` is set, else `b`.
#[inline(always)]
fn seli<T: Lane>(m: T::B, a: T::B, b: T::B) -> T::B {
    (m & a) | (!m & b)
}

/// `a` where mask `m` is set, else `b`: bits, never a branch, so that an
/// update `x = sel(m, a, x)` stays a store of a blend (a branch would let the
/// compiler drop the self-assignment and store under a mask, vmaskmovpd, slow).
#[inline(always)]
fn sel<T: Lane>(m: T::B, a: T, b: T) -> T {
    T::from_b((m & a.to_b()) | (!m & b.to_b()))
}

mod arith;
mod classify;
mod march;

use arith::{newton_lanes, vieta_lanes};
use classify::warm;
use march::{block_impl, Lanes};
