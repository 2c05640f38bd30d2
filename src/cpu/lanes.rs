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
//! or the baseline of the target (SSE2 on x86-64, NEON on aarch64). The same
//! generic code is compiled once per level with `#[target_feature]` and LLVM
//! vectorises the lane loops. Each level costs two copies of the kernel per
//! precision (4 and 6 roots) in build time, so only copies that pay are built:
//! no AVX2 level (measured x1.48 f64, x1.91 f32 per CPU-second over the scalar
//! twin on this project's AVX-512 machine, but 4 of the 12 copies), and in f64
//! the baseline runs the scalar twin itself (its lanes measured x1.05, no gain
//! over two SSE2 f64 per register); README, "Performance", has the build times.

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
    /// The target's baseline vector unit (SSE2 on x86-64): f32 lanes; f64 is
    /// the scalar twin (see the module's documentation).
    Baseline,
}

impl Level {
    pub fn name(self) -> &'static str {
        match self {
            Level::Avx512 => "avx512",
            Level::Baseline => "baseline",
        }
    }

    /// Whether this CPU can run the level.
    pub fn available(self) -> bool {
        match self {
            Level::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Level::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// Every level this CPU can run, best first.
    pub fn all_available() -> Vec<Level> {
        [Level::Avx512, Level::Baseline]
            .into_iter()
            .filter(|l| l.available())
            .collect()
    }
}

/// The best level this CPU runs (`HUNTMAP_SIMD=baseline` lowers it, for
/// comparisons).
pub fn detected() -> Level {
    let best = Level::all_available()[0];
    match std::env::var("HUNTMAP_SIMD").as_deref() {
        Ok("baseline") => Level::Baseline,
        _ => best,
    }
}

/// Whether `level` runs lanes for values of `bytes` bytes (else the scalar twin).
pub fn has_lanes(level: Level, bytes: usize) -> bool {
    !(level == Level::Baseline && bytes == 8)
}

/// Rows per block (lanes) of the kernel at `level` for values of `bytes` bytes.
pub fn lanes(level: Level, bytes: usize) -> usize {
    match (level, bytes) {
        (Level::Avx512, 4) => 16,
        (_, 4) => 8,
        (Level::Avx512, _) => 8,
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
    run_tile_values(level, setup, xs, ys)
        .into_iter()
        .map(|v| v.to_f64() as f32)
        .collect()
}

/// [`run_tile`] as the kernel's output points (`crate::kernel::OutPoint`), the
/// store to f32 the shader makes.
pub fn run_tile_points<T: Real>(
    setup: &Setup<T>,
    xs: &[T],
    ys: &[T],
) -> Vec<crate::kernel::OutPoint> {
    run_tile_values(detected(), setup, xs, ys)
        .chunks_exact(OUT_WIDTH)
        .map(|v| {
            crate::kernel::OutPoint::from_array(std::array::from_fn(|k| v[k].to_f64() as f32))
        })
        .collect()
}

/// The tile's values in T, before the f32 store: `setup.n_groups` slots x rows x
/// columns x OUT_WIDTH.
pub fn run_tile_values<T: Real>(level: Level, setup: &Setup<T>, xs: &[T], ys: &[T]) -> Vec<T> {
    assert!(
        level.available(),
        "{} is not available on this CPU",
        level.name()
    );
    let nx = setup.nx as usize;
    let rows = setup.ny as usize * setup.n_groups as usize;
    let mut out = vec![T::ZERO; rows * nx * OUT_WIDTH];
    if nx == 0 || rows == 0 {
        return out;
    }
    if !has_lanes(level, std::mem::size_of::<T>()) {
        // the scalar twin, row by row (same values)
        let ny = setup.ny as usize;
        out.par_chunks_mut(nx * OUT_WIDTH)
            .enumerate()
            .for_each(|(row, chunk)| {
                stability_run(setup, xs, ys, row / ny, row % ny, 0, nx, chunk)
            });
        return out;
    }
    let l = lanes(level, std::mem::size_of::<T>());
    out.par_chunks_mut(l * nx * OUT_WIDTH)
        .enumerate()
        .for_each(|(b, chunk)| block(level, setup, xs, ys, b * l, chunk));
    out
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
    let _ = level;
    block_impl::<f32, 8>(s, xs, ys, row0, out)
}

fn block_f64(level: Level, s: &Setup<f64>, xs: &[f64], ys: &[f64], row0: usize, out: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if level == Level::Avx512 {
        // SAFETY: the level is available (checked by run_tile_values)
        return unsafe { block_avx512::<f64, 8>(s, xs, ys, row0, out) };
    }
    let _ = (level, s, xs, ys, row0, out);
    unreachable!("f64 at the baseline runs the scalar twin (run_tile_values)")
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn block_avx512<T: Real, const L: usize>(
    s: &Setup<T>,
    xs: &[T],
    ys: &[T],
    row0: usize,
    out: &mut [T],
) {
    block_impl::<T, L>(s, xs, ys, row0, out)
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

/// Smith's division a / b per lane, the scalar [`Cx::div`]'s two branches as
/// selects, each giving the scalar branch's bits.
#[inline(always)]
fn div_lanes<T: Real, const L: usize>(
    ar: &V<T, L>,
    ai: &V<T, L>,
    br: &V<T, L>,
    bi: &V<T, L>,
) -> (V<T, L>, V<T, L>) {
    let mut qr = [T::ZERO; L];
    let mut qi = [T::ZERO; L];
    for l in 0..L {
        let c = br[l].abs() >= bi[l].abs();
        let (a, b) = if c { (br[l], bi[l]) } else { (bi[l], br[l]) };
        let (u, v) = if c { (ar[l], ai[l]) } else { (ai[l], ar[l]) };
        let r = b / a;
        let d = a + b * r;
        let ur = u * r;
        qr[l] = (u + v * r) / d;
        qi[l] = (if c { v - ur } else { ur - v }) / d;
    }
    (qr, qi)
}

/// Masked lockstep Newton on the `M` roots of every lane in `run` (the scalar
/// `newton`'s steps, per lane; the Horner chains of the roots interleaved as
/// there): returns the lanes that converged.
#[inline(always)]
fn newton_lanes<T: Real, const L: usize, const M: usize>(
    dr: &[V<T, L>; MAXD + 1],
    di: &[V<T, L>; MAXD + 1],
    zr: &mut [V<T, L>; MAXD],
    zi: &mut [V<T, L>; MAXD],
    run: [bool; L],
) -> [bool; L] {
    let tol = T::EPSILON.sqrt();
    let mut done = [[false; L]; M];
    let mut live = run;
    let mut ok = [false; L];
    for _ in 0..WARM_ITER {
        let mut pr = [dr[M]; M];
        let mut pi = [di[M]; M];
        let mut qr = [[T::ZERO; L]; M];
        let mut qi = [[T::ZERO; L]; M];
        // two passes of half the roots each: enough independent chains to hide
        // the latency, few enough to stay in registers
        for half in 0..2 {
            let h = M / 2;
            for k in (0..M).rev() {
                unroll!(ii < { M / 2 } => {
                    let i = half * h + ii;
                    for l in 0..L {
                        let (a, b) = (zr[i][l], zi[i][l]);
                        let nqr = qr[i][l] * a - qi[i][l] * b + pr[i][l];
                        let nqi = qr[i][l] * b + qi[i][l] * a + pi[i][l];
                        let npr = pr[i][l] * a - pi[i][l] * b + dr[k][l];
                        let npi = pr[i][l] * b + pi[i][l] * a + di[k][l];
                        qr[i][l] = nqr;
                        qi[i][l] = nqi;
                        pr[i][l] = npr;
                        pi[i][l] = npi;
                    }
                });
            }
        }
        let mut all = [true; L];
        unroll!(i < M => {
            let (sr, si) = div_lanes(&pr[i], &pi[i], &qr[i], &qi[i]);
            for l in 0..L {
                let upd = live[l] & !done[i][l];
                let zero = (pr[i][l] == T::ZERO) & (pi[i][l] == T::ZERO);
                let finite = sr[l].is_finite() & si[l].is_finite();
                let nr = zr[i][l] - sr[l];
                let ni = zi[i][l] - si[l];
                let small = sr[l].abs() + si[l].abs() <= tol * (nr.abs() + ni.abs());
                let step = upd & !zero & finite;
                zr[i][l] = if step { nr } else { zr[i][l] };
                zi[i][l] = if step { ni } else { zi[i][l] };
                let fin = zero | (finite & small);
                done[i][l] |= upd & fin;
                all[l] &= !upd | fin;
                // a step that is not finite fails the lane
                live[l] &= !(upd & !zero & !finite);
            }
        });
        let mut any = false;
        for l in 0..L {
            ok[l] |= live[l] & all[l];
            live[l] &= !all[l];
            any |= live[l];
        }
        if !any {
            break;
        }
    }
    ok
}

/// The scalar `vieta_ok` per lane: sum and product of the roots against the
/// coefficients.
#[inline(always)]
fn vieta_lanes<T: Real, const L: usize, const M: usize>(
    dr: &[V<T, L>; MAXD + 1],
    di: &[V<T, L>; MAXD + 1],
    zr: &[V<T, L>; MAXD],
    zi: &[V<T, L>; MAXD],
) -> [bool; L] {
    let tol = T::EPSILON.sqrt() * T::from_f64(10.0);
    let mut sr = [T::ZERO; L];
    let mut si = [T::ZERO; L];
    let mut size = [T::ZERO; L];
    let mut pr = [T::ONE; L];
    let mut pi = [T::ZERO; L];
    unroll!(i < M => {
        for l in 0..L {
            let (a, b) = (zr[i][l], zi[i][l]);
            sr[l] = sr[l] + a;
            si[l] = si[l] + b;
            size[l] += a.abs() + b.abs();
            let npr = pr[l] * a - pi[l] * b;
            let npi = pr[l] * b + pi[l] * a;
            pr[l] = npr;
            pi[l] = npi;
        }
    });
    let (wsr, wsi) = div_lanes(&dr[M - 1], &di[M - 1], &dr[M], &di[M]);
    let (mut wpr, mut wpi) = div_lanes(&dr[0], &di[0], &dr[M], &di[M]);
    let minus = -T::ONE;
    let mut ok = [false; L];
    for l in 0..L {
        let (wsr, wsi) = (wsr[l] * minus, wsi[l] * minus);
        if M % 2 == 1 {
            wpr[l] = wpr[l] * minus;
            wpi[l] = wpi[l] * minus;
        }
        let finite =
            pr[l].is_finite() && pi[l].is_finite() && wpr[l].is_finite() && wpi[l].is_finite();
        let e_sum = (sr[l] - wsr).abs() + (si[l] - wsi).abs();
        let e_prod = (pr[l] - wpr[l]).abs() + (pi[l] - wpi[l]).abs();
        ok[l] = finite && e_sum <= tol * size[l] && e_prod <= tol * (wpr[l].abs() + wpi[l].abs());
    }
    ok
}

/// Lanes are classified here unless a root lies near the real axis
/// (|Im s| <= this |s|_1) where that is delicate: a complex polynomial
/// (hysteretic damping) with negative or zero conicity (alpha <= 0), or a real
/// polynomial's root between the real-axis snap and this band. Those lanes go to
/// the scalar [`classify`], so a change of its rules for near-real roots under
/// hysteretic damping and negative conicity applies to them unchanged; any other
/// change of the rules shows as a failure of `tests/simd.rs`.
const OFF_AXIS: f64 = 1e-3;

/// The scalar [`classify`]'s rules per lane for the lanes in `mask` whose roots
/// are all clearly real or clearly complex (see [`OFF_AXIS`]); returns the values
/// and the lanes classified. `tests/simd.rs` checks every lane against the scalar
/// `classify`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn classify_lanes<T: Real, const L: usize, const M: usize>(
    pts: &Lanes<T, L>,
    zeros: &[usize; L],
    dr: &[V<T, L>; MAXD + 1],
    di: &[V<T, L>; MAXD + 1],
    zr: &[V<T, L>; MAXD],
    zi: &[V<T, L>; MAXD],
    mask: [bool; L],
    out: &mut [[T; OUT_WIDTH]; L],
) -> [bool; L] {
    const NONE: usize = usize::MAX;
    let real_tol = if T::EPSILON.to_f64() > 1e-10 {
        T::from_f64(1e-4)
    } else {
        T::from_f64(1e-9)
    };
    let off = T::from_f64(OFF_AXIS);
    let absent = T::from_f64(ABSENT);
    let half_c = T::from_f64(0.5);
    let mut fast = mask;
    let mut real_poly = [false; L];
    for l in 0..L {
        real_poly[l] = pts.g[l] == T::ZERO || pts.eps2[l] == T::ZERO;
    }
    // the roots as classify sees them (numerically real roots of a real
    // polynomial made real), which to keep, and the lanes with near-real roots
    let mut sr = [[T::ZERO; L]; M];
    let mut si = [[T::ZERO; L]; M];
    let mut keep = [[false; L]; M];
    unroll!(i < M => {
        for l in 0..L {
            let (a, b) = (zr[i][l], zi[i][l]);
            let n1 = a.abs() + b.abs();
            let snap = real_poly[l] & (b.abs() <= real_tol * n1);
            let bb = if snap { T::ZERO } else { b };
            sr[i][l] = a;
            si[i][l] = bb;
            keep[i][l] = if real_poly[l] { bb >= T::ZERO } else { bb > T::ZERO };
            let near = b.abs() <= off * n1;
            fast[l] &= if real_poly[l] {
                snap | !near
            } else {
                !near | (pts.alpha[l] > T::ZERO)
            };
        }
    });
    // the zero-frequency rule (`classify`, `static_divergence`): a complex
    // polynomial whose real parts (P0's coefficients) change sign may have a
    // static divergence, found by a cold Aberth on P0: those lanes go to the
    // scalar `classify` (alpha < 0; alpha >= 0 has no sign change and stays here)
    for l in 0..L {
        let (mut neg, mut pos) = (false, false);
        for k in 0..=M {
            neg |= dr[k][l] < T::ZERO;
            pos |= dr[k][l] > T::ZERO;
        }
        fast[l] &= real_poly[l] | !(neg & pos);
    }
    let mut max_g = [absent; L];
    let mut max_f = [T::ZERO; L];
    let mut top = [NONE; L];
    let mut best = [[NONE; L]; 2];
    let mut best_o = [[T::ONE; L]; 2];
    for l in 0..L {
        // an exact zero root: a static mode of growth 0 for any g, as in `classify`
        if zeros[l] > 0 {
            max_g[l] = T::ZERO;
        }
    }
    unroll!(i < M => {
        for l in 0..L {
            let (a, b) = (sr[i][l], si[i][l]);
            let k = keep[i][l];
            let up = k & (a > max_g[l]);
            max_g[l] = if up { a } else { max_g[l] };
            max_f[l] = if up { b } else { max_f[l] };
            top[l] = if up { i } else { top[l] };
            let cand = k & (b != T::ZERO);
            let r2 = a * a + b * b;
            let o = if r2 == T::ZERO { T::ONE } else { a * a / r2 };
            let first = cand & ((best[0][l] == NONE) | (o < best_o[0][l]));
            let second = cand & !first & ((best[1][l] == NONE) | (o < best_o[1][l]));
            best[1][l] = if first {
                best[0][l]
            } else if second {
                i
            } else {
                best[1][l]
            };
            best_o[1][l] = if first {
                best_o[0][l]
            } else if second {
                o
            } else {
                best_o[1][l]
            };
            best[0][l] = if first { i } else { best[0][l] };
            best_o[0][l] = if first { o } else { best_o[0][l] };
        }
    });
    let mut body = [absent; L];
    let mut wheel = [absent; L];
    let mut settled = [true; L];
    let gamma = T::from_f64(16.0 * M as f64) * T::EPSILON;
    // the roots whose signs are reported: the two constituents and the top
    for q in 0..3 {
        let mut cr = [T::ONE; L];
        let mut ci = [T::ZERO; L];
        let mut valid = [false; L];
        for l in 0..L {
            let i = if q < 2 { best[q][l] } else { top[l] };
            let dup = q == 2 && (i == best[0][l] || i == best[1][l]);
            valid[l] = i != NONE && !dup;
            let j = if i == NONE { 0 } else { i };
            cr[l] = if i == NONE { T::ONE } else { sr[j][l] };
            ci[l] = if i == NONE { T::ZERO } else { si[j][l] };
            if q < 2 && i != NONE {
                // K(s) = eps2 (1 + i g) + eta s at this root
                let half = pts.rho_b[l] * half_c;
                let (eps2, eta) = (pts.eps2[l], pts.eta[l]);
                let kr = eps2 + cr[l] * eta;
                let ki = eps2 * pts.g[l] + ci[l] * eta;
                let s2r = cr[l] * cr[l] - ci[l] * ci[l];
                let s2i = cr[l] * ci[l] + ci[l] * cr[l];
                let ckr = s2r * half + kr;
                let cki = s2i * half + ki;
                if kr * kr + ki * ki >= ckr * ckr + cki * cki {
                    body[l] = body[l].max(cr[l]);
                } else {
                    wheel[l] = wheel[l].max(cr[l]);
                }
            }
        }
        // the scalar sign_settled: |Re s| against gamma sum |c_k| |s|^k / |P'(s)|
        let mut pr = dr[M];
        let mut pi = di[M];
        let mut qr = [T::ZERO; L];
        let mut qi = [T::ZERO; L];
        let mut size = [T::ZERO; L];
        let mut rr = [T::ZERO; L];
        for l in 0..L {
            rr[l] = cr[l].abs() + ci[l].abs();
            size[l] = dr[M][l].abs() + di[M][l].abs();
        }
        for k in (0..M).rev() {
            for l in 0..L {
                let (a, b) = (cr[l], ci[l]);
                let nqr = qr[l] * a - qi[l] * b + pr[l];
                let nqi = qr[l] * b + qi[l] * a + pi[l];
                let npr = pr[l] * a - pi[l] * b + dr[k][l];
                let npi = pr[l] * b + pi[l] * a + di[k][l];
                qr[l] = nqr;
                qi[l] = nqi;
                pr[l] = npr;
                pi[l] = npi;
                size[l] = size[l] * rr[l] + (dr[k][l].abs() + di[k][l].abs());
            }
        }
        for l in 0..L {
            let ok = cr[l].abs() * (qr[l].abs() + qi[l].abs()) > gamma * size[l];
            settled[l] &= !valid[l] | ok;
        }
    }
    for l in 0..L {
        let mut g = max_g[l];
        if g == absent || !settled[l] {
            g = T::from_f64(FAILED);
        }
        out[l] = [g, max_f[l], body[l], wheel[l]];
    }
    fast
}

/// The warm step of the lanes in `run` with `M` roots each: Newton, the Vieta
/// checks, the real-axis snap, the classification. Sets `held` (warm roots
/// accepted, left in tr/ti) and returns the lanes classified into `outs`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn warm<T: Real, const L: usize, const M: usize>(
    pts: &Lanes<T, L>,
    zeros: &[usize; L],
    dr: &[V<T, L>; MAXD + 1],
    di: &[V<T, L>; MAXD + 1],
    tr: &mut [V<T, L>; MAXD],
    ti: &mut [V<T, L>; MAXD],
    run: [bool; L],
    held: &mut [bool; L],
    outs: &mut [[T; OUT_WIDTH]; L],
) -> [bool; L] {
    let conv = newton_lanes::<T, L, M>(dr, di, tr, ti, run);
    let vieta = vieta_lanes::<T, L, M>(dr, di, tr, ti);
    let tiny = T::EPSILON * T::EPSILON;
    for l in 0..L {
        held[l] = run[l] & conv[l] & vieta[l];
    }
    unroll!(i < M => {
        for l in 0..L {
            // numerically real roots snapped to the real axis
            let snap = held[l] & (ti[i][l].abs() <= tiny * tr[i][l].abs());
            ti[i][l] = if snap { T::ZERO } else { ti[i][l] };
        }
    });
    classify_lanes::<T, L, M>(pts, zeros, dr, di, tr, ti, *held, outs)
}

/// The parameters of the lanes, structure of arrays (the fields of
/// [`Point`]).
#[derive(Clone, Copy)]
struct Lanes<T, const L: usize> {
    alpha: V<T, L>,
    rho_b: V<T, L>,
    j: V<T, L>,
    mu: V<T, L>,
    mu_lat: V<T, L>,
    eps2: V<T, L>,
    eps2g: V<T, L>,
    g: V<T, L>,
    kappa: V<T, L>,
    eta: V<T, L>,
    v: V<T, L>,
}

impl<T: Real, const L: usize> Lanes<T, L> {
    fn new(pts: &[Point<T>; L]) -> Self {
        let f = |get: fn(&Point<T>) -> T| -> V<T, L> { std::array::from_fn(|l| get(&pts[l])) };
        Lanes {
            alpha: f(|p| p.alpha),
            rho_b: f(|p| p.rho_b),
            j: f(|p| p.j),
            mu: f(|p| p.mu),
            mu_lat: f(|p| p.mu_lat),
            eps2: f(|p| p.eps2),
            eps2g: f(|p| p.eps2g),
            g: f(|p| p.g),
            kappa: f(|p| p.kappa),
            eta: f(|p| p.eta),
            v: f(|p| p.v),
        }
    }

    /// [`Point::set`] on every lane.
    #[inline(always)]
    fn set(&mut self, code: u32, value: T) {
        let field = match code {
            P_SPEED => &mut self.v,
            P_EPS2 => &mut self.eps2,
            P_G => &mut self.g,
            P_KAPPA => &mut self.kappa,
            P_EPS2G => &mut self.eps2g,
            P_ALPHA => &mut self.alpha,
            P_ETA => &mut self.eta,
            _ => return,
        };
        *field = [value; L];
    }
}

/// The scalar [`coefficients`] per lane (the same expressions in the same
/// order): real and imaginary parts, ascending.
#[inline(always)]
fn coefficients_lanes<T: Real, const L: usize>(
    p: &Lanes<T, L>,
    cr: &mut [V<T, L>; MAXD + 1],
    ci: &mut [V<T, L>; MAXD + 1],
) {
    let h = T::from_f64(0.5);
    for l in 0..L {
        let w = T::ONE / p.v[l];
        let (mu, mu_lat, kappa, j) = (p.mu[l], p.mu_lat[l], p.kappa[l], p.j[l]);
        let z0 = mu * mu_lat * p.alpha[l];
        let z1 = p.eps2g[l] * mu * w;
        let z2 = p.eps2g[l] * kappa * j + mu * mu_lat * w * w;
        let z3 = kappa * (mu_lat * j + mu) * w;
        let z4 = kappa * kappa * j;
        let half = p.rho_b[l] * h;
        let r = [
            T::ZERO,
            T::ZERO,
            half * z0,
            half * z1,
            half * z2,
            half * z3,
            half * z4,
        ];
        let q = [
            z0,
            z1,
            z2,
            z3 + half * mu * w,
            z4 + half * kappa * j,
            T::ZERO,
            T::ZERO,
        ];
        let (eps2, eta) = (p.eps2[l], p.eta[l]);
        let kg = eps2 * p.g[l];
        unroll!(k < { MAXD + 1 } => {
            let mut re = r[k] + eps2 * q[k];
            if k > 0 {
                re += eta * q[k - 1];
            }
            cr[k][l] = re;
            ci[k][l] = kg * q[k];
        });
    }
}

/// One block: rows row0 .. row0 + L of the tile (clipped; missing lanes repeat
/// the last row and are not written), every column.
#[inline(always)]
fn block_impl<T: Real, const L: usize>(
    s: &Setup<T>,
    xs: &[T],
    ys: &[T],
    row0: usize,
    out: &mut [T],
) {
    let nx = s.nx as usize;
    let ny = s.ny as usize;
    let rows = out.len() / (nx * OUT_WIDTH);
    let absent = T::from_f64(ABSENT);
    let failed = [T::from_f64(FAILED), T::ZERO, absent, absent];
    // each lane's parameters
    let mut pts = [s.base; L];
    for (l, p) in pts.iter_mut().enumerate() {
        let row = row0 + l.min(rows - 1);
        let (slot, iy) = (row / ny, row % ny);
        p.rho_b = s.rho_b[slot];
        if s.y_param != P_NONE {
            p.set(s.y_param, ys[iy]);
        }
    }
    let mut pl = Lanes::new(&pts);
    // roots (structure of arrays), the previous point's, the run state
    let mut zr = [[T::ZERO; L]; MAXD];
    let mut zi = [[T::ZERO; L]; MAXD];
    let mut pzr = [[T::ZERO; L]; MAXD];
    let mut pzi = [[T::ZERO; L]; MAXD];
    let mut warm_m = [NO_WARM; L];
    let mut history = [0u8; L];
    let mut cr = [[T::ZERO; L]; MAXD + 1];
    let mut ci = [[T::ZERO; L]; MAXD + 1];
    let mut ns = [0usize; L];
    let mut zeros = [0usize; L];
    for ix in 0..nx {
        pl.set(s.x_param, xs[ix]);
        coefficients_lanes(&pl, &mut cr, &mut ci);
        let mut shifted = false;
        for p in pts.iter_mut() {
            p.set(s.x_param, xs[ix]);
        }
        let mut full = true;
        for l in 0..L {
            let nz = |k: usize| (cr[k][l] != T::ZERO) | (ci[k][l] != T::ZERO);
            full &= nz(MAXD) & nz(0);
        }
        if full {
            // degree 6 and no zero root on every lane (the usual case)
            ns = [MAXD; L];
            zeros = [0; L];
        }
        for l in 0..L {
            if full {
                break;
            }
            let nz = |k: usize| cr[k][l] != T::ZERO || ci[k][l] != T::ZERO;
            let mut n = MAXD;
            while n > 0 && !nz(n) {
                n -= 1;
            }
            let mut z0 = 0;
            while z0 < n && !nz(z0) {
                z0 += 1;
            }
            ns[l] = n;
            zeros[l] = z0;
            shifted |= z0 > 0;
        }
        let last = (zr, zi);
        unroll!(i < MAXD => {
            for l in 0..L {
                let pr = zr[i][l] + (zr[i][l] - pzr[i][l]);
                let pi = zi[i][l] + (zi[i][l] - pzi[i][l]);
                let go = history[l] >= 2;
                zr[i][l] = if go { pr } else { zr[i][l] };
                zi[i][l] = if go { pi } else { zi[i][l] };
            }
        });
        // the lanes that run warm together: as many roots as their previous point
        // and as the block's first such lane
        let mut m_block = 0;
        let mut run = [false; L];
        for l in 0..L {
            let m = ns[l] - zeros[l];
            if m > 0 && warm_m[l] == m && (m_block == 0 || m == m_block) {
                m_block = m;
                run[l] = true;
            }
        }
        if m_block != 4 && m_block != 6 {
            // other degrees (exact zero roots, kappa = 0 with a damper) go the
            // scalar way
            m_block = 0;
            run = [false; L];
        }
        let mut held = [false; L];
        let mut fast = [false; L];
        let mut outs = [[T::ZERO; OUT_WIDTH]; L];
        if m_block > 0 {
            let m = m_block;
            // the reduced polynomials (exact zero roots divided out)
            let (mut dr, mut di) = (cr, ci);
            if shifted {
                unroll!(k < { MAXD + 1 } => {
                    for l in 0..L {
                        let src = (zeros[l] + k).min(MAXD);
                        dr[k][l] = cr[src][l];
                        di[k][l] = ci[src][l];
                    }
                });
            }
            let (mut tr, mut ti) = (zr, zi);
            if run.iter().any(|&r| !r) {
                // lanes that do not run carry a running lane's values, masked
                let first = run.iter().position(|&r| r).unwrap_or(0);
                for l in 0..L {
                    if !run[l] {
                        for k in 0..=MAXD {
                            dr[k][l] = dr[k][first];
                            di[k][l] = di[k][first];
                        }
                        for i in 0..MAXD {
                            tr[i][l] = zr[i][first];
                            ti[i][l] = zi[i][first];
                        }
                    }
                }
            }
            macro_rules! go {
                ($m:literal) => {
                    warm::<T, L, $m>(
                        &pl, &zeros, &dr, &di, &mut tr, &mut ti, run, &mut held, &mut outs,
                    )
                };
            }
            fast = if m == 4 { go!(4) } else { go!(6) };
            unroll!(i < MAXD => {
                for l in 0..L {
                    zr[i][l] = if held[l] { tr[i][l] } else { zr[i][l] };
                    zi[i][l] = if held[l] { ti[i][l] } else { zi[i][l] };
                }
            });
        }
        let mut okv = [false; L];
        let mut mv = [0usize; L];
        for l in 0..rows.min(L) {
            let o = &mut out[(l * nx + ix) * OUT_WIDTH..(l * nx + ix + 1) * OUT_WIDTH];
            if fast[l] {
                o.copy_from_slice(&outs[l]);
                okv[l] = true;
                mv[l] = m_block;
                continue;
            }
            let c: [Cx<T>; MAXD + 1] = std::array::from_fn(|k| Cx::new(cr[k][l], ci[k][l]));
            let mut z: [Cx<T>; MAXD] = std::array::from_fn(|i| Cx::new(zr[i][l], zi[i][l]));
            let (m, ok) = if held[l] {
                (ns[l] - zeros[l], true)
            } else {
                // the scalar twin's path: warm alone (another number of roots
                // than the block), else cold
                let w = if run[l] { NO_WARM } else { warm_m[l] };
                let (m, _, ok, h) = point_roots(&c, ns[l], &mut z, w);
                held[l] = h;
                for i in 0..MAXD {
                    zr[i][l] = z[i].re;
                    zi[i][l] = z[i].im;
                }
                (m, ok)
            };
            okv[l] = ok;
            mv[l] = m;
            if ok {
                o.copy_from_slice(&classify(&pts[l], &c, &z, m, zeros[l]));
            } else {
                o.copy_from_slice(&failed);
            }
        }
        // the run state, as the scalar twin keeps it
        for l in 0..L {
            history[l] = if !okv[l] {
                0
            } else if held[l] {
                (history[l] + 1).min(2)
            } else {
                1
            };
            warm_m[l] = if okv[l] { mv[l] } else { NO_WARM };
        }
        unroll!(i < MAXD => {
            for l in 0..L {
                pzr[i][l] = if okv[l] { last.0[i][l] } else { pzr[i][l] };
                pzi[i][l] = if okv[l] { last.1[i][l] } else { pzi[i][l] };
            }
        });
    }
}
