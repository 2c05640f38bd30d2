//! The structured path of [`super`] over many points at once: [`LANES`] points
//! side by side (structure of arrays, two 256-bit registers per value, so two
//! blocks of 4 run interleaved: the chain is a sequence of dependent divisions
//! and multiply-adds, latency-bound with one register), every
//! step the same for each; compiled twice, with AVX2 + FMA intrinsics (`Avx`,
//! chosen at run time where the CPU has them; LLVM left the earlier array form
//! scalar) and for the baseline (`Plain`, arrays). The AVX2 copy fuses
//! multiply-adds, the baseline's does not, so their bits differ; the error
//! bounds hold for both, so wherever both decide a point they agree (and agree
//! with the roots).
//!
//! The chain has fixed degrees here: C (6), D (5), then remainders of degrees
//! 4, 3, 2, 1, 0, fully unrolled with every member's coefficients and bounds in
//! registers (no arrays moved between steps; what the registers do not hold
//! spills to the stack), the coefficients of C and D built inside the kernel
//! from the point's parameters. Each member's leading coefficient must be
//! settled (above its bound, kept as [`SAFE`] times the first-order one, as in
//! [`super`]), and its value at 0+ too (for a real polynomial the odd members'
//! constant is an exact zero and the linear coefficient gives the sign at 0+).
//! A block whose points are all real polynomials (g = 0) runs the chain with its
//! parity (C even, D odd: the Routh array, six updates in all), a block of
//! complex ones the full chain (30 updates), a mixed block the full chain with
//! the real lanes' zero constants seen through. A point outside the structured
//! case, or one this fixed chain leaves unsettled, goes to
//! [`super::sign_point`] (a short last block is filled up with copies of its
//! last point). [`sign_row`] takes a base point and one parameter
//! column (no points built, the base's check done once per row; speed rows
//! have their own copy, where the terms that do not depend on the speed are
//! hoisted out of the row).
//!
//! **Bounds**: the padded first-order running bounds of the module doc of
//! [`super`] ("The batch kernel's bounds").

use super::{sign_point, Sign, SAFE, TINY, U};
use crate::cpu::stability::Point;

/// Error bound on a coefficient of C and D as built here, in units of U times
/// its size: each is a sum of positive terms, a product of at most five
/// parameters and 1/V, and counting the roundings along the longest chains
/// (C2, D3, C4: 9 without fused multiply-adds) gives 9 to first order.
const COEF_ERR_B: f64 = 10.0;

/// Points per block (two 256-bit registers per value in the AVX2 copy: 4 points
/// a register gave 50 M points per CPU-second at g = 0.5 on the benchmark
/// plane, 8 gave 63-65 M, the chain's latency hidden by the second register).
pub const LANES: usize = 8;

/// One value per lane: the operations the chain needs, implemented with AVX2 +
/// FMA intrinsics (`Avx`, fused multiply-adds) and as plain arrays for the
/// baseline ([`Plain`], a multiply and an add).
pub(super) trait Vf: Copy {
    fn splat(x: f64) -> Self;
    fn load(x: &[f64; LANES]) -> Self;
    fn lanes(self) -> [f64; LANES];
    fn add(self, b: Self) -> Self;
    fn sub(self, b: Self) -> Self;
    fn mul(self, b: Self) -> Self;
    fn div(self, b: Self) -> Self;
    /// self b + c
    fn fma(self, b: Self, c: Self) -> Self;
    fn abs(self) -> Self;
    fn neg(self) -> Self;
    /// 0 where self > b, else 1 (also for NaN)
    fn not_gt(self, b: Self) -> Self;
    /// 0 where self >= b, else 1 (also for NaN)
    fn not_ge(self, b: Self) -> Self;
    /// 1 where self == 0, else 0
    fn is_zero(self) -> Self;
    /// v where the sign bits of self and b differ, else 0
    fn if_differ(self, b: Self, v: Self) -> Self;
    /// self, marked (nonzero, never -0.0) where x is not settled: !(|x| > e);
    /// self is 0 or marked
    fn or_unsettled(self, x: Self, e: Self) -> Self;
    /// 1 where self is a whole number, else 0
    fn is_whole(self) -> Self;
    /// where self == 0 and e == 0: (x1, e1), else (self, e)
    fn zero_then(self, e: Self, x1: Self, e1: Self) -> (Self, Self);
}

/// The baseline's lanes: plain arrays (a multiply and an add for `fma`).
#[derive(Clone, Copy)]
pub(super) struct Plain([f64; LANES]);

impl Plain {
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Plain {
        Plain(self.0.map(f))
    }
    #[inline(always)]
    fn zip(self, b: Plain, f: impl Fn(f64, f64) -> f64) -> Plain {
        let mut o = self.0;
        for l in 0..LANES {
            o[l] = f(self.0[l], b.0[l]);
        }
        Plain(o)
    }
}

impl Vf for Plain {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Plain([x; LANES])
    }
    #[inline(always)]
    fn load(x: &[f64; LANES]) -> Self {
        Plain(*x)
    }
    #[inline(always)]
    fn lanes(self) -> [f64; LANES] {
        self.0
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        self.zip(b, |x, y| x + y)
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        self.zip(b, |x, y| x - y)
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        self.zip(b, |x, y| x * y)
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        self.zip(b, |x, y| x / y)
    }
    #[inline(always)]
    fn fma(self, b: Self, c: Self) -> Self {
        self.mul(b).add(c)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        self.map(f64::abs)
    }
    #[inline(always)]
    fn neg(self) -> Self {
        self.map(|x| -x)
    }
    #[inline(always)]
    fn not_gt(self, b: Self) -> Self {
        self.zip(b, |x, y| if x > y { 0.0 } else { 1.0 })
    }
    #[inline(always)]
    fn not_ge(self, b: Self) -> Self {
        self.zip(b, |x, y| if x >= y { 0.0 } else { 1.0 })
    }
    #[inline(always)]
    fn is_zero(self) -> Self {
        self.map(|x| if x == 0.0 { 1.0 } else { 0.0 })
    }
    #[inline(always)]
    fn is_whole(self) -> Self {
        self.map(|x| if x == x.floor() { 1.0 } else { 0.0 })
    }
    #[inline(always)]
    fn or_unsettled(self, x: Self, e: Self) -> Self {
        self.add(x.abs().not_gt(e))
    }
    #[inline(always)]
    fn if_differ(self, b: Self, v: Self) -> Self {
        let mut o = v;
        for l in 0..LANES {
            if self.0[l].is_sign_negative() == b.0[l].is_sign_negative() {
                o.0[l] = 0.0;
            }
        }
        o
    }
    #[inline(always)]
    fn zero_then(self, e: Self, x1: Self, e1: Self) -> (Self, Self) {
        let (mut x, mut ex) = (self, e);
        for l in 0..LANES {
            if x.0[l] == 0.0 && ex.0[l] == 0.0 {
                x.0[l] = x1.0[l];
                ex.0[l] = e1.0[l];
            }
        }
        (x, ex)
    }
}

/// The AVX2 + FMA copy's lanes: [`LANES`] / 4 256-bit registers, fused
/// multiply-adds. Only built into functions compiled with AVX2 and FMA enabled,
/// called where the CPU has them.
#[cfg(target_arch = "x86_64")]
#[derive(Clone, Copy)]
struct Avx([std::arch::x86_64::__m256d; HALVES]);

/// 256-bit registers per value.
#[cfg(target_arch = "x86_64")]
const HALVES: usize = LANES / 4;

#[cfg(target_arch = "x86_64")]
macro_rules! avx_map {
    (|$($a:ident),*| $e:expr) => {{
        #[allow(unused_unsafe)]
        // SAFETY: only inlined into `run_avx2` and `run_row_avx2`, which are
        // compiled with AVX2 and FMA and called where the CPU has them
        unsafe {
            use std::arch::x86_64::*;
            let mut o = [_mm256_setzero_pd(); HALVES];
            for k in 0..HALVES {
                $(let $a = $a.0[k];)*
                o[k] = $e;
            }
            Avx(o)
        }
    }};
}

#[cfg(target_arch = "x86_64")]
impl Vf for Avx {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        unsafe { Avx([std::arch::x86_64::_mm256_set1_pd(x); HALVES]) }
    }
    #[inline(always)]
    fn load(x: &[f64; LANES]) -> Self {
        let mut o = Avx::splat(0.0);
        for k in 0..HALVES {
            o.0[k] = unsafe { std::arch::x86_64::_mm256_loadu_pd(x[4 * k..].as_ptr()) };
        }
        o
    }
    #[inline(always)]
    fn lanes(self) -> [f64; LANES] {
        let mut o = [0.0; LANES];
        for k in 0..HALVES {
            unsafe { std::arch::x86_64::_mm256_storeu_pd(o[4 * k..].as_mut_ptr(), self.0[k]) };
        }
        o
    }
    #[inline(always)]
    fn add(self, b: Self) -> Self {
        let a = self;
        avx_map!(|a, b| _mm256_add_pd(a, b))
    }
    #[inline(always)]
    fn sub(self, b: Self) -> Self {
        let a = self;
        avx_map!(|a, b| _mm256_sub_pd(a, b))
    }
    #[inline(always)]
    fn mul(self, b: Self) -> Self {
        let a = self;
        avx_map!(|a, b| _mm256_mul_pd(a, b))
    }
    #[inline(always)]
    fn div(self, b: Self) -> Self {
        let a = self;
        avx_map!(|a, b| _mm256_div_pd(a, b))
    }
    #[inline(always)]
    fn fma(self, b: Self, c: Self) -> Self {
        let a = self;
        avx_map!(|a, b, c| _mm256_fmadd_pd(a, b, c))
    }
    #[inline(always)]
    fn abs(self) -> Self {
        let a = self;
        avx_map!(|a| _mm256_andnot_pd(_mm256_set1_pd(-0.0), a))
    }
    #[inline(always)]
    fn neg(self) -> Self {
        let a = self;
        avx_map!(|a| _mm256_xor_pd(_mm256_set1_pd(-0.0), a))
    }
    #[inline(always)]
    fn not_gt(self, b: Self) -> Self {
        let a = self;
        avx_map!(|a, b| _mm256_andnot_pd(_mm256_cmp_pd::<_CMP_GT_OQ>(a, b), _mm256_set1_pd(1.0)))
    }
    #[inline(always)]
    fn not_ge(self, b: Self) -> Self {
        let a = self;
        avx_map!(|a, b| _mm256_andnot_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(a, b), _mm256_set1_pd(1.0)))
    }
    #[inline(always)]
    fn is_zero(self) -> Self {
        let a = self;
        avx_map!(|a| _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_EQ_OQ>(a, _mm256_setzero_pd()),
            _mm256_set1_pd(1.0)
        ))
    }
    #[inline(always)]
    fn if_differ(self, b: Self, v: Self) -> Self {
        let a = self;
        avx_map!(|a, b, v| _mm256_blendv_pd(_mm256_setzero_pd(), v, _mm256_xor_pd(a, b)))
    }
    #[inline(always)]
    fn or_unsettled(self, x: Self, e: Self) -> Self {
        // all ones (a NaN) where unsettled: OR keeps any nonzero pattern nonzero
        let a = self;
        let x = x.abs();
        avx_map!(|a, x, e| _mm256_or_pd(a, _mm256_cmp_pd::<_CMP_NGT_UQ>(x, e)))
    }
    #[inline(always)]
    fn is_whole(self) -> Self {
        let a = self;
        avx_map!(|a| _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_EQ_OQ>(a, _mm256_floor_pd(a)),
            _mm256_set1_pd(1.0)
        ))
    }
    #[inline(always)]
    fn zero_then(self, e: Self, x1: Self, e1: Self) -> (Self, Self) {
        let a = self;
        let m = avx_map!(|a, e| _mm256_and_pd(
            _mm256_cmp_pd::<_CMP_EQ_OQ>(a, _mm256_setzero_pd()),
            _mm256_cmp_pd::<_CMP_EQ_OQ>(e, _mm256_setzero_pd())
        ));
        (
            avx_map!(|a, x1, m| _mm256_blendv_pd(a, x1, m)),
            avx_map!(|e, e1, m| _mm256_blendv_pd(e, e1, m)),
        )
    }
}

/// A member of the chain: coefficients (ascending; those above its degree, and
/// for a real chain those of the wrong parity, are never read), bounds on the
/// exact values' sizes |x| + e(x), their error bounds e, and the padded bounds
/// e^ = e + 3 U |x| its uses read (the bounds SAFE times the first-order ones).
#[derive(Clone, Copy)]
struct Member<V> {
    c: [V; 7],
    a: [V; 7],
    e: [V; 7],
    h: [V; 7],
}

/// The padded bounds of a member's coefficients 0..n (`only` = a parity, or 2
/// for every coefficient).
#[inline(always)]
fn pad<V: Vf>(m: &mut Member<V>, n: usize, only: usize) {
    for i in 0..n {
        if only == 2 || i % 2 == only {
            let abs = m.c[i].abs();
            m.h[i] = V::splat(SAFE * 3.0 * U).fma(abs, m.e[i]);
            // |x| + e(x) (e = E / SAFE), a bound on the exact value's size
            m.a[i] = V::splat(1.0 / SAFE).fma(m.e[i], abs);
        }
    }
}

/// rem(a, b) with first-order error bounds, deg a = N + 1, deg b = N (the
/// divisor's leading coefficient nonzero; where it is unsettled the caller has
/// marked the lane). `REAL`: a and b of opposite parity (a real chain), so the
/// quotient is q1 t alone and only the coefficients of a's parity are updated.
///
/// The quotient's coefficient q = x / b_N (computed as x fl(1/b_N), two
/// roundings) errs by (e^(x) + |q| e^(b_N)) / (|b_N| - e(b_N)) + 2 U |q|, the
/// divisor taken as SAFE / (SAFE - 1) / |b_N| (its lead settled); an update
/// x' = x - q b_i errs by the old error, |q| e(b_i) + err(q) (|b_i| + e(b_i))
/// (q b_i - q' b_i' = q (b_i - b_i') + (q - q') b_i' exactly), and its
/// rounding, U (|x| + |q b_i|) fused or U |x| + 2 U |q b_i| not, which (two
/// updates of one coefficient, |x'| <= |x| + |q b_i| to first order) the padded
/// bounds e^ = e + 3 U |.| of the dividend's and the divisor's coefficients
/// cover.
#[inline(always)]
fn step<V: Vf, const N: usize, const REAL: bool>(a: &Member<V>, b: &Member<V>) -> Member<V> {
    let two_u = V::splat(SAFE * 2.0 * U);
    let inv = V::splat(1.0).div(b.c[N]);
    // 1 / (|b_N| - e(b_N)) <= SAFE / (SAFE - 1) / |b_N| (settled: e(b_N) <
    // |b_N| / SAFE; an unsettled lane is marked by the caller)
    let ainv = inv.abs().mul(V::splat(SAFE / (SAFE - 1.0)));
    let babs = b.a;
    let q1 = a.c[N + 1].mul(inv);
    let q1a = q1.abs();
    let eq1 = q1a.fma(b.h[N], a.h[N + 1]).fma(ainv, two_u.mul(q1a));
    // x = a - q1 t b - q0 b, q0 = (a_N - q1 b_(N-1)) / b_N, the bounds running
    // from the dividend's padded ones; coefficient by coefficient from the top
    // (the next step's divisor's lead first)
    let nq1 = q1.neg();
    let mut x = a.c;
    let mut ex = a.h;
    if REAL {
        for i in (N % 2..N).step_by(2) {
            x[i + 1] = nq1.fma(b.c[i], x[i + 1]);
            ex[i + 1] = q1a.fma(b.h[i], eq1.fma(babs[i], ex[i + 1]));
        }
    } else {
        x[N] = nq1.fma(b.c[N - 1], x[N]);
        ex[N] = q1a.fma(b.h[N - 1], eq1.fma(babs[N - 1], ex[N]));
        let q0 = x[N].mul(inv);
        let q0a = q0.abs();
        let eq0 = q0a.fma(b.h[N], ex[N]).fma(ainv, two_u.mul(q0a));
        let nq0 = q0.neg();
        for i in (0..N).rev() {
            if i > 0 {
                x[i] = nq1.fma(b.c[i - 1], x[i]);
                ex[i] = q1a.fma(b.h[i - 1], eq1.fma(babs[i - 1], ex[i]));
            }
            x[i] = nq0.fma(b.c[i], x[i]);
            ex[i] = q0a.fma(b.h[i], eq0.fma(babs[i], ex[i]));
        }
    }
    let mut r = Member {
        c: x,
        a: x,
        e: ex,
        h: ex,
    };
    // REAL: the remainder has a's parity, (N + 1) % 2
    pad(&mut r, N, if REAL { (N + 1) % 2 } else { 2 });
    r
}

/// The running count over the chain: where a sign is unsettled, and the sign
/// variations at 0+ and inf with the signs of the last member there.
struct Count<V> {
    bad: V,
    /// V(0+) - V(inf) so far
    ind: V,
    s0: V,
    sinf: V,
}

impl<V: Vf> Count<V> {
    /// Counts member k (g_k, degree 6 - k) into the signs at 0+ and inf.
    #[inline(always)]
    fn member<const REAL: bool, const MIXED: bool>(&mut self, m: &Member<V>, k: usize) {
        let n = 6 - k;
        let lead = m.c[n];
        // at 0+: the constant, or for an odd member of a real polynomial (exact
        // zero constant, zero bound) the linear coefficient
        let (z, ez) = if n % 2 == 1 {
            if REAL {
                (m.c[1], m.e[1])
            } else if !MIXED {
                (m.c[0], m.e[0])
            } else {
                m.c[0].zero_then(m.e[0], m.c[1], m.e[1])
            }
        } else {
            (m.c[0], m.e[0])
        };
        // (the bounds are SAFE times the first-order ones)
        self.bad = self.bad.or_unsettled(lead, m.e[n]).or_unsettled(z, ez);
        // a variation between s_(k-1) g_(k-1) and s_k g_k where their signs
        // differ: for odd k (s_(k-1) s_k > 0) where the g's differ, for even k
        // where they agree, so Ind = V(0+) - V(inf) gains +-(differ(0+) -
        // differ(inf)), + for odd k (the signs compared by their sign bits:
        // settled values are nonzero)
        let (s0, sinf) = (z, lead);
        let up = V::splat(if k.is_multiple_of(2) { -1.0 } else { 1.0 });
        self.ind = self
            .ind
            .add(self.s0.if_differ(s0, up))
            .sub(self.sinf.if_differ(sinf, up));
        self.s0 = s0;
        self.sinf = sinf;
    }
}

/// The parameters of one block, one column per field.
type Cols<V> = Point<V>;

/// Positive where a column's value is outside the structured case
/// (`super::structured_ok`), else 0: `ge` false: positive and finite; true
/// (eta, g): at least 0 and finite (NaN fails every comparison).
#[inline(always)]
fn outside<V: Vf>(x: V, ge: bool) -> V {
    let zero = V::splat(0.0);
    let low = if ge { x.not_ge(zero) } else { x.not_gt(zero) };
    low.add(V::splat(f64::INFINITY).not_gt(x))
}

/// Positive where a point is outside the structured case, else 0.
#[inline(always)]
fn structured_bad<V: Vf>(p: &Cols<V>) -> V {
    let mut bad = V::splat(0.0);
    for x in [
        p.alpha, p.rho_b, p.j, p.mu, p.mu_lat, p.eps2, p.eps2g, p.kappa, p.v,
    ] {
        bad = bad.add(outside(x, false));
    }
    bad.add(outside(p.eta, true)).add(outside(p.g, true))
}

/// One block: the number of roots counted (3 + Ind for a real polynomial,
/// (3 + Ind) / 2 for a complex one), or -1 where not settled or the point is
/// not in the structured case. `REAL`: every point has g = 0; else `MIXED`:
/// some may.
#[inline(always)]
fn block<V: Vf, const REAL: bool, const MIXED: bool>(p: &Cols<V>, bad: V) -> [f64; LANES] {
    let one = V::splat(1.0);
    let zero = V::splat(0.0);
    // C(t) + i D(t) = P(i t), ascending; C5 = D6 = 0 (`super::structured`)
    let w = one.div(p.v);
    let mm = p.mu.mul(p.mu_lat);
    let z0 = mm.mul(p.alpha);
    let z1 = p.eps2g.mul(p.mu).mul(w);
    let kj = p.kappa.mul(p.j);
    let z2 = p.eps2g.fma(kj, mm.mul(w).mul(w));
    let z3 = p.kappa.mul(p.mu_lat.fma(p.j, p.mu)).mul(w);
    let z4 = p.kappa.mul(kj);
    let h = p.rho_b.mul(V::splat(0.5));
    let q3 = h.mul(p.mu).fma(w, z3);
    let q4 = h.fma(kj, z4);
    let (e, et) = (p.eps2, p.eta);
    let re0 = e.mul(z0);
    let re1 = e.fma(z1, et.mul(z0));
    let re2 = h.fma(z0, e.fma(z2, et.mul(z1)));
    let re3 = h.fma(z1, e.fma(q3, et.mul(z2)));
    let re4 = h.fma(z2, e.fma(q4, et.mul(q3)));
    let re5 = h.fma(z3, et.mul(q4));
    let re6 = h.mul(z4);
    // every coefficient of C and D is +- a sum of positive terms p: its size
    // is p, its bound COEF_ERR_B U p (SAFE times), padded by 3 U p (SAFE times)
    let mut mc = Member {
        c: [zero; 7],
        a: [zero; 7],
        e: [zero; 7],
        h: [zero; 7],
    };
    let mut md = mc;
    // a coefficient below TINY (not an exact structural zero: `nz` = 1 where
    // it is not one) leaves the lane unsettled (underflow: the relative bounds
    // would not hold)
    let tiny = V::splat(TINY);
    let mut small = zero;
    #[inline(always)]
    fn set<V: Vf>(m: &mut Member<V>, i: usize, p: V, negative: bool) {
        m.c[i] = if negative { p.neg() } else { p };
        m.a[i] = V::splat(1.0 + COEF_ERR_B * U).mul(p);
        m.e[i] = V::splat(SAFE * COEF_ERR_B * U).mul(p);
        m.h[i] = V::splat(SAFE * (COEF_ERR_B + 3.0) * U).mul(p);
    }
    let (mut real, mut halve) = (one, zero);
    // C = re0 - im1 t - re2 t^2 + im3 t^3 + re4 t^4 - re6 t^6,
    // D = im0 + re1 t - im2 t^2 - re3 t^3 + im4 t^4 + re5 t^5
    for (i, p, neg) in [
        (0, re0, false),
        (2, re2, true),
        (4, re4, false),
        (6, re6, true),
    ] {
        set(&mut mc, i, p, neg);
        small = small.add(p.not_ge(tiny));
    }
    for (i, p, neg) in [(1, re1, false), (3, re3, true), (5, re5, false)] {
        set(&mut md, i, p, neg);
        small = small.add(p.not_ge(tiny));
    }
    if !REAL {
        let kg = e.mul(p.g);
        // g = 0 lanes of a mixed block: exact zeros
        let nz = if MIXED { one.sub(p.g.is_zero()) } else { one };
        for (i, p, neg) in [(1, kg.mul(z1), true), (3, kg.mul(q3), false)] {
            set(&mut mc, i, p, neg);
            small = small.add(nz.mul(p.not_ge(tiny)));
        }
        for (i, p, neg) in [
            (0, kg.mul(z0), false),
            (2, kg.mul(z2), true),
            (4, kg.mul(q4), false),
        ] {
            set(&mut md, i, p, neg);
            small = small.add(nz.mul(p.not_ge(tiny)));
        }
        if MIXED {
            real = p.g.is_zero();
            halve = one.sub(real).mul(V::splat(0.5));
        } else {
            (real, halve) = (zero, V::splat(0.5));
        }
    }
    // the Sturm chain's variations at 0+ and at inf; the first member C has
    // C0 = eps2 z0 > 0 and C6 = -h z4 < 0, settled (a positive product)
    let mut n = Count {
        bad: bad.add(small),
        ind: zero,
        s0: one,
        sinf: one.neg(),
    };
    n.member::<REAL, MIXED>(&md, 1);
    let m2 = step::<V, 5, REAL>(&mc, &md);
    n.member::<REAL, MIXED>(&m2, 2);
    let m3 = step::<V, 4, REAL>(&md, &m2);
    n.member::<REAL, MIXED>(&m3, 3);
    let m4 = step::<V, 3, REAL>(&m2, &m3);
    n.member::<REAL, MIXED>(&m4, 4);
    let m5 = step::<V, 2, REAL>(&m3, &m4);
    n.member::<REAL, MIXED>(&m5, 5);
    let m6 = step::<V, 1, REAL>(&m4, &m5);
    n.member::<REAL, MIXED>(&m6, 6);
    let Count { bad, ind, .. } = n;
    // real: 3 + ind; complex: (3 + ind) / 2
    let three = V::splat(3.0).add(ind);
    let n = real.add(halve).mul(three);
    // settled, whole and in 0..=6; else -1
    let ok = bad
        .is_zero()
        .mul(n.is_whole())
        .mul(zero.not_gt(n))
        .mul(n.not_gt(V::splat(6.0)));
    ok.fma(n.add(one), one.neg()).lanes()
}

/// The verdicts of one block (`n` from [`block`]), the unsettled ones by
/// [`sign_point`] of `point(l)`.
#[inline(always)]
fn verdicts(n: [f64; LANES], out: &mut [Sign], point: impl Fn(usize) -> Point<f64>) {
    for (l, out) in out.iter_mut().enumerate() {
        // not a count (-1, or NaN, which every comparison fails): the exact path
        *out = if !(n[l] >= 0.0) {
            sign_point(&point(l))
        } else if n[l] > 0.0 {
            Sign::Unstable
        } else {
            Sign::Stable
        };
    }
}

#[inline(always)]
fn block_any<V: Vf>(c: &Cols<V>, g: &[f64; LANES], bad: V) -> [f64; LANES] {
    if g.iter().all(|&g| g == 0.0) {
        block::<V, true, false>(c, bad)
    } else if g.iter().all(|&g| g != 0.0) {
        block::<V, false, false>(c, bad)
    } else {
        block::<V, false, true>(c, bad)
    }
}

#[inline(always)]
fn run<V: Vf>(points: &[Point<f64>], out: &mut [Sign], mut raw: Option<&mut [f64]>) {
    assert_eq!(points.len(), out.len());
    let mut i = 0;
    while i < points.len() {
        // a short last block is filled up with copies of the last point (their
        // verdicts not written)
        let k = (points.len() - i).min(LANES);
        let mut tail = [points[points.len() - 1]; LANES];
        let blk: &[Point<f64>; LANES] = if k == LANES {
            points[i..i + LANES].try_into().unwrap()
        } else {
            tail[..k].copy_from_slice(&points[i..]);
            &tail
        };
        macro_rules! col {
            ($f:ident) => {{
                let mut v = [0.0; LANES];
                for l in 0..LANES {
                    v[l] = blk[l].$f;
                }
                v
            }};
        }
        let g = col!(g);
        let c = Cols {
            alpha: V::load(&col!(alpha)),
            rho_b: V::load(&col!(rho_b)),
            j: V::load(&col!(j)),
            mu: V::load(&col!(mu)),
            mu_lat: V::load(&col!(mu_lat)),
            eps2: V::load(&col!(eps2)),
            eps2g: V::load(&col!(eps2g)),
            g: V::load(&g),
            kappa: V::load(&col!(kappa)),
            eta: V::load(&col!(eta)),
            v: V::load(&col!(v)),
        };
        let n = block_any(&c, &g, structured_bad(&c));
        match raw.as_deref_mut() {
            // the kernel's own counts, no fallback (`sign_points_raw`)
            Some(r) => r[i..i + k].copy_from_slice(&n[..k]),
            None => verdicts(n, &mut out[i..i + k], |l| blk[l]),
        }
        i += LANES;
    }
}

/// [`run_row`], with a copy for speed rows (the commonest axis) where the other
/// parameters' share of the chain's first members is computed once per row
/// (the code a constant there, so LLVM hoists what does not depend on it).
#[inline(always)]
fn run_row_any<V: Vf>(base: &Point<f64>, x_param: u32, xs: &[f64], out: &mut [Sign]) {
    const SPEED: u32 = crate::model::Param::Speed as u32;
    if x_param == SPEED {
        run_row::<V>(base, SPEED, xs, out)
    } else {
        run_row::<V>(base, x_param, xs, out)
    }
}

#[inline(always)]
fn run_row<V: Vf>(base: &Point<f64>, x_param: u32, xs: &[f64], out: &mut [Sign]) {
    assert_eq!(xs.len(), out.len());
    let at = |x: f64| {
        let mut p = *base;
        if let Some(f) = p.field_mut(x_param) {
            *f = x;
        }
        p
    };
    let s = V::splat;
    let mut c = Cols {
        alpha: s(base.alpha),
        rho_b: s(base.rho_b),
        j: s(base.j),
        mu: s(base.mu),
        mu_lat: s(base.mu_lat),
        eps2: s(base.eps2),
        eps2g: s(base.eps2g),
        g: s(base.g),
        kappa: s(base.kappa),
        eta: s(base.eta),
        v: s(base.v),
    };
    // which field the column sets, and whether the rest are in the structured
    // case (the column's own values are checked block by block)
    let (x_is_g, x_ge, base_bad) = {
        let mut probe = Point {
            g: 0.0,
            eta: 0.0,
            ..*base
        };
        probe.set(x_param, 1.0);
        let (is_g, is_eta) = (probe.g == 1.0, probe.eta == 1.0);
        let mut rest = *base;
        rest.set(x_param, 1.0);
        (is_g, is_g || is_eta, !super::structured_ok(&rest))
    };
    let known = c.field_mut(x_param).is_some();
    let base_bad = V::splat(if base_bad { 1.0 } else { 0.0 });
    let mut i = 0;
    while i < xs.len() {
        // a short last block is filled up with copies of the last value (their
        // verdicts not written)
        let k = (xs.len() - i).min(LANES);
        let mut tail = [xs[xs.len() - 1]; LANES];
        let x: &[f64; LANES] = if k == LANES {
            xs[i..i + LANES].try_into().unwrap()
        } else {
            tail[..k].copy_from_slice(&xs[i..]);
            &tail
        };
        if let Some(f) = c.field_mut(x_param) {
            *f = V::load(x);
        }
        let g = if x_is_g { *x } else { [base.g; LANES] };
        let bad = if known {
            base_bad.add(outside(V::load(x), x_ge))
        } else {
            base_bad
        };
        let n = block_any(&c, &g, bad);
        verdicts(n, &mut out[i..i + k], |l| at(x[l]));
        i += LANES;
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_avx2(points: &[Point<f64>], out: &mut [Sign], raw: Option<&mut [f64]>) {
    run::<Avx>(points, out, raw)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn run_row_avx2(base: &Point<f64>, x_param: u32, xs: &[f64], out: &mut [Sign]) {
    run_row_any::<Avx>(base, x_param, xs, out)
}

#[cfg(target_arch = "x86_64")]
fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// [`super::sign_point`] of every point (`out[i]` for `points[i]`); the same
/// verdicts wherever both decide (the bounds hold for both), in blocks of
/// [`LANES`].
pub fn sign_points(points: &[Point<f64>], out: &mut [Sign]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA (checked just above)
        unsafe { run_avx2(points, out, None) };
        return;
    }
    run::<Plain>(points, out, None)
}

/// The fast kernel's own counts for [`sign_points`]' points (the copy it
/// picks), without the fallback to [`super::sign_point`]: the number of roots
/// counted (0 = stable), or -1 (or NaN) where the kernel left the point to the
/// exact path. For tests measuring how much the kernel decides itself.
#[doc(hidden)]
pub fn sign_points_raw(points: &[Point<f64>]) -> Vec<f64> {
    let mut out = vec![Sign::Undecided; points.len()];
    let mut raw = vec![-1.0; points.len()];
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA (checked just above)
        unsafe { run_avx2(points, &mut out, Some(&mut raw)) };
        return raw;
    }
    run::<Plain>(points, &mut out, Some(&mut raw));
    raw
}

/// [`sign_points`] of a row of points: `base` with the field that kernel
/// parameter `x_param` names (`Point::set`; none for an unknown code) set to
/// each of `xs` in turn (`out[i]` for `xs[i]`). The same verdicts as
/// [`sign_points`] of those points, without building them: the block's
/// parameters are `base`'s, broadcast, and one column of `xs`.
///
/// # Panics
/// Where `out` and `xs` differ in length.
pub fn sign_row(base: &Point<f64>, x_param: u32, xs: &[f64], out: &mut [Sign]) {
    #[cfg(target_arch = "x86_64")]
    if has_avx2() {
        // SAFETY: the CPU has AVX2 and FMA (checked just above)
        unsafe { run_row_avx2(base, x_param, xs, out) };
        return;
    }
    run_row_any::<Plain>(base, x_param, xs, out)
}

/// The baseline copy of [`sign_points`] (plain arrays, no fused multiply-adds),
/// whatever the CPU: for tests comparing the two copies.
pub fn sign_points_baseline(points: &[Point<f64>], out: &mut [Sign]) {
    run::<Plain>(points, out, None)
}
