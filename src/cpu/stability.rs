//! CPU twin of `shaders/stability.wgsl`: the same functions, the same arithmetic,
//! generic over f32 (parity with the shader) and f64 (the truth).
//!
//! One invocation handles one *run* of [`RUN`] consecutive grid points along x for
//! one mode group. The first point's roots come from Aberth-Ehrlich iteration started
//! on the Newton polygon (cold); each following point starts Newton's method from
//! its neighbour's roots (warm), and falls back to cold when the warm roots fail the
//! Vieta checks (sum and product of the roots against the coefficients), which catch
//! two roots converging onto one. A point whose cold start also fails is written as
//! [`FAILED`], and the host recomputes it with the f64 reference.

use super::real::{Cx, Real};

/// Grid points per run (one shader invocation).
pub const RUN: usize = 16;
/// The output layout (values per point, the absent and failed markers) is the
/// kernel's, defined once in [`crate::kernel`]; the twin writes it in T.
pub use crate::kernel::{ABSENT, FAILED, OUT_WIDTH};
/// Parameter codes of the axes (`P_SPEED` ..., and `P_NONE` for an absent axis):
/// the registry in [`crate::model`] declares them, with the field each sets.
pub use crate::model::codes::*;

const MAXD: usize = 6;
const COLD_ITER: usize = 80;
const WARM_ITER: usize = 12;
const NO_WARM: usize = usize::MAX;

/// The parameters of one point: the kernel's input, defined beside its output in
/// [`crate::kernel`] (the parameter registry of [`crate::model`] sets its fields).
pub use crate::kernel::Point;

/// What the kernel needs besides the axis values (mirrors the WGSL `Params`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup<T> {
    /// Fixed parameters; `rho_b` is overwritten per group.
    pub base: Point<T>,
    /// Body-inertia parameter of each group slot.
    pub rho_b: [T; 2],
    pub n_groups: u32,
    pub x_param: u32,
    pub y_param: u32,
    pub nx: u32,
    pub ny: u32,
}

impl<T: Real> Point<T> {
    /// Sets the field that kernel parameter `code` names (the registry's
    /// `field_mut`); `P_NONE` and unknown codes set nothing.
    pub fn set(&mut self, code: u32, value: T) {
        if let Some(field) = self.field_mut(code) {
            *field = value;
        }
    }
}

/// Coefficients of P(s) = c Z + K(s) (Z + c b_y) (docs/MODEL.md §3) with
/// K(s) = eps2 (1 + i g) + eta s, ascending, and degree.
pub fn coefficients<T: Real>(p: &Point<T>) -> ([Cx<T>; MAXD + 1], usize) {
    let w = T::ONE / p.v;
    let z0 = p.mu * p.mu_lat * p.alpha;
    let z1 = p.eps2g * p.mu * w;
    let z2 = p.eps2g * p.kappa * p.j + p.mu * p.mu_lat * w * w;
    let z3 = p.kappa * (p.mu_lat * p.j + p.mu) * w;
    let z4 = p.kappa * p.kappa * p.j;
    let half = p.rho_b * T::from_f64(0.5);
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
        z3 + half * p.mu * w,
        z4 + half * p.kappa * p.j,
        T::ZERO,
        T::ZERO,
    ];
    let kg = p.eps2 * p.g;
    let mut c = [Cx::zero(); MAXD + 1];
    for k in 0..=MAXD {
        c[k] = Cx::new(r[k] + p.eps2 * q[k], kg * q[k]);
        if k > 0 {
            c[k].re += p.eta * q[k - 1];
        }
    }
    let mut n = MAXD;
    while n > 0 && c[n].re == T::ZERO && c[n].im == T::ZERO {
        n -= 1;
    }
    (c, n)
}

/// P(z) and P'(z) by Horner.
#[inline(always)]
fn horner<T: Real>(c: &[Cx<T>; MAXD + 1], n: usize, z: Cx<T>) -> (Cx<T>, Cx<T>) {
    let mut p = c[n];
    let mut dp = Cx::zero();
    let mut k = n;
    while k > 0 {
        k -= 1;
        dp = dp.mul(z).add(p);
        p = p.mul(z).add(c[k]);
    }
    (p, dp)
}

/// sum |c_k| r^k, the size of P's terms at |z| = r (`a` holds |c_k|_1).
#[inline(always)]
fn term_size<T: Real>(a: &[T; MAXD + 1], n: usize, r: T) -> T {
    let mut sc = a[n];
    let mut k = n;
    while k > 0 {
        k -= 1;
        sc = sc * r + a[k];
    }
    sc
}

/// Bini's starting points from the upper convex hull of (k, log|c_k|).
fn newton_polygon_start<T: Real>(c: &[Cx<T>; MAXD + 1], n: usize, z: &mut [Cx<T>; MAXD]) {
    let mut logs = [T::ZERO; MAXD + 1];
    let mut live = [false; MAXD + 1];
    for k in 0..=n {
        let a = c[k].norm();
        live[k] = a > T::ZERO;
        if live[k] {
            logs[k] = a.ln();
        }
    }
    let mut hull = [0usize; MAXD + 1];
    let mut h = 0usize;
    for k in 0..=n {
        if !live[k] {
            continue;
        }
        while h >= 2 {
            let (a, b) = (hull[h - 2], hull[h - 1]);
            let cross = T::from_f64((b - a) as f64) * (logs[k] - logs[a])
                - T::from_f64((k - a) as f64) * (logs[b] - logs[a]);
            if cross >= T::ZERO {
                h -= 1;
            } else {
                break;
            }
        }
        hull[h] = k;
        h += 1;
    }
    let mut idx = 0usize;
    for e in 1..h {
        let (a, b) = (hull[e - 1], hull[e]);
        let cnt = b - a;
        let u = ((logs[a] - logs[b]) / T::from_f64(cnt as f64)).exp();
        for jj in 0..cnt {
            // the golden angle keeps points of edges with equal radii apart
            let theta = std::f64::consts::TAU * jj as f64 / cnt as f64
                + 2.399_963_229_728_653 * idx as f64
                + 0.7;
            let th = T::from_f64(theta);
            z[idx] = Cx::new(u * th.cos(), u * th.sin());
            idx += 1;
        }
    }
}

/// Aberth-Ehrlich iteration (Gauss-Seidel) on the n roots of c from z. True when
/// every root met the residual or step criterion.
fn aberth<T: Real>(c: &[Cx<T>; MAXD + 1], n: usize, z: &mut [Cx<T>; MAXD], iters: usize) -> bool {
    let mut done = [false; MAXD];
    let four_eps = T::from_f64(4.0) * T::EPSILON;
    let mut a = [T::ZERO; MAXD + 1];
    for k in 0..=n {
        a[k] = c[k].norm1();
    }
    for _ in 0..iters {
        let mut all = true;
        for i in 0..n {
            if done[i] {
                continue;
            }
            let (p, dp) = horner(c, n, z[i]);
            if p.norm1() <= four_eps * term_size(&a, n, z[i].norm1()) {
                done[i] = true;
                continue;
            }
            all = false;
            let ratio = p.div(dp);
            let mut sum = Cx::zero();
            for k in 0..n {
                if k != i {
                    sum = sum.add(Cx::real(T::ONE).div(z[i].sub(z[k])));
                }
            }
            let step = ratio.div(Cx::real(T::ONE).sub(ratio.mul(sum)));
            if !step.is_finite() {
                return false;
            }
            z[i] = z[i].sub(step);
            if step.norm1() <= T::EPSILON * z[i].norm1() {
                done[i] = true;
            }
        }
        if all {
            return true;
        }
    }
    done[..n].iter().all(|&d| d)
}

/// Newton's method on all roots at once (lockstep, so the Horner chains of the
/// roots are independent and overlap), from the neighbour's values. True when every
/// root converged.
fn newton<T: Real>(c: &[Cx<T>; MAXD + 1], n: usize, z: &mut [Cx<T>; MAXD]) -> bool {
    // quadratic convergence: once a step is below sqrt(eps) |z|, the next error is
    // below eps |z|
    let tol = T::EPSILON.sqrt();
    let mut done = [false; MAXD];
    for _ in 0..WARM_ITER {
        let mut p = [c[n]; MAXD];
        let mut dp = [Cx::zero(); MAXD];
        let mut k = n;
        while k > 0 {
            k -= 1;
            for i in 0..MAXD {
                dp[i] = dp[i].mul(z[i]).add(p[i]);
                p[i] = p[i].mul(z[i]).add(c[k]);
            }
        }
        let mut all = true;
        for i in 0..n {
            if done[i] {
                continue;
            }
            if p[i].re == T::ZERO && p[i].im == T::ZERO {
                done[i] = true;
                continue;
            }
            let step = p[i].div(dp[i]);
            if !step.is_finite() {
                return false;
            }
            z[i] = z[i].sub(step);
            if step.norm1() <= tol * z[i].norm1() {
                done[i] = true;
            } else {
                all = false;
            }
        }
        if all {
            return true;
        }
    }
    false
}

/// Sum and product of the roots against -c_{n-1}/c_n and (-1)^n c_0/c_n.
fn vieta_ok<T: Real>(c: &[Cx<T>; MAXD + 1], n: usize, z: &[Cx<T>; MAXD]) -> bool {
    let tol = T::EPSILON.sqrt() * T::from_f64(10.0);
    let mut sum = Cx::zero();
    let mut size = T::ZERO;
    let mut prod = Cx::real(T::ONE);
    for zi in z.iter().take(n) {
        sum = sum.add(*zi);
        size += zi.norm1();
        prod = prod.mul(*zi);
    }
    let want_sum = c[n - 1].div(c[n]).scale(-T::ONE);
    let mut want_prod = c[0].div(c[n]);
    if n % 2 == 1 {
        want_prod = want_prod.scale(-T::ONE);
    }
    if !prod.is_finite() || !want_prod.is_finite() {
        return false;
    }
    sum.sub(want_sum).norm1() <= tol * size
        && prod.sub(want_prod).norm1() <= tol * want_prod.norm1()
}

/// Roots of P at one point: warm from `z` when `z` holds `warm_m` roots of a
/// neighbour with as many nonzero roots, else (or on failure) cold. On return `z`
/// holds the m nonzero roots; P's other roots are exactly 0.
/// Returns (m, number of zero roots, success, whether the warm start held).
pub fn point_roots<T: Real>(
    c: &[Cx<T>; MAXD + 1],
    n: usize,
    z: &mut [Cx<T>; MAXD],
    warm_m: usize,
) -> (usize, usize, bool, bool) {
    // exact zero roots factor out: P(s) = s^zeros Q(s)
    let mut zeros = 0;
    while zeros < n && c[zeros].re == T::ZERO && c[zeros].im == T::ZERO {
        zeros += 1;
    }
    let m = n - zeros;
    if m == 0 {
        return (0, zeros, true, false);
    }
    let mut d = [Cx::zero(); MAXD + 1];
    d[..=m].copy_from_slice(&c[zeros..=n]);
    if warm_m == m {
        let mut trial = *z;
        if newton(&d, m, &mut trial) && vieta_ok(&d, m, &trial) {
            *z = trial;
            snap_real(z, m);
            return (m, zeros, true, true);
        }
    }
    newton_polygon_start(&d, m, z);
    let ok = aberth(&d, m, z, COLD_ITER) && vieta_ok(&d, m, z);
    snap_real(z, m);
    (m, zeros, ok, false)
}

/// Sets imaginary parts below eps^2 |Re z| to zero: a real root's imaginary part
/// would otherwise decay into subnormal numbers, which the warm starts carry on
/// and which are many times slower to compute with.
fn snap_real<T: Real>(z: &mut [Cx<T>; MAXD], m: usize) {
    let tiny = T::EPSILON * T::EPSILON;
    for zi in z.iter_mut().take(m) {
        if zi.im.abs() <= tiny * zi.re.abs() {
            zi.im = T::ZERO;
        }
    }
}

/// (Re s)^2 / |s|^2: the squared |Re s|/|s|, 0 on the imaginary axis, 1 on the
/// real axis (the order is all that matters).
#[inline(always)]
fn obliquity<T: Real>(s: Cx<T>) -> T {
    let r2 = s.norm_sq();
    if r2 == T::ZERO {
        T::ONE
    } else {
        s.re * s.re / r2
    }
}

/// The growth rates of one point from its roots, by the rules of
/// [`crate::modes`]: [largest growth, its frequency, body growth, wheelset growth].
/// True when the sign of Re s is settled at this precision: |Re s| exceeds the
/// first-order error bound of a root of the reduced polynomial (c shifted down by
/// `zeros`), gamma sum |c_k| |s|^k / |P'(s)| with gamma = 16 m eps, which covers the
/// rounding of the coefficients and of their evaluation.
fn sign_settled<T: Real>(c: &[Cx<T>; MAXD + 1], zeros: usize, m: usize, s: Cx<T>) -> bool {
    let mut p = c[zeros + m];
    let mut dp = Cx::zero();
    let r = s.norm1();
    let mut size = c[zeros + m].norm1();
    let mut k = m;
    while k > 0 {
        k -= 1;
        dp = dp.mul(s).add(p);
        p = p.mul(s).add(c[zeros + k]);
        size = size * r + c[zeros + k].norm1();
    }
    let gamma = T::from_f64(16.0 * m as f64) * T::EPSILON;
    s.re.abs() * dp.norm1() > gamma * size
}

/// `c`, `zeros`: the polynomial and its exact zero roots, to check that the signs
/// reported are settled at this precision; a point whose sign is not is written as
/// [`FAILED`] for the f64 reference to decide.
pub fn classify<T: Real>(
    p: &Point<T>,
    c: &[Cx<T>; MAXD + 1],
    z: &[Cx<T>; MAXD],
    m: usize,
    zeros: usize,
) -> [T; OUT_WIDTH] {
    let real_poly = p.g == T::ZERO || p.eps2 == T::ZERO;
    // f32 roots of a real polynomial come with |Im| of a few ulps of |s|
    let real_tol = if T::EPSILON.to_f64() > 1e-10 {
        T::from_f64(1e-4)
    } else {
        T::from_f64(1e-9)
    };
    let k0 = Cx::new(p.eps2, p.eps2 * p.g);
    let half = p.rho_b * T::from_f64(0.5);
    let mut best = [usize::MAX; 2];
    let mut best_o = [T::ONE; 2];
    let mut keep = [false; MAXD];
    let mut s = *z;
    let absent = T::from_f64(ABSENT);
    let mut max_g = absent;
    let mut max_f = T::ZERO;
    let mut top = usize::MAX;
    // an exact zero root is a static (zero-frequency) mode of growth 0 for any g:
    // the zero-frequency rule, see `static_divergence`
    if zeros > 0 {
        max_g = T::ZERO;
    }
    for i in 0..m {
        if real_poly {
            if s[i].im.abs() <= real_tol * s[i].norm1() {
                s[i].im = T::ZERO;
            }
            keep[i] = s[i].im >= T::ZERO;
        } else {
            keep[i] = s[i].im > T::ZERO;
        }
        if !keep[i] {
            continue;
        }
        if s[i].re > max_g {
            max_g = s[i].re;
            max_f = s[i].im;
            top = i;
        }
        if s[i].im == T::ZERO {
            continue;
        }
        let o = obliquity(s[i]);
        if best[0] == usize::MAX || o < best_o[0] {
            best[1] = best[0];
            best_o[1] = best_o[0];
            best[0] = i;
            best_o[0] = o;
        } else if best[1] == usize::MAX || o < best_o[1] {
            best[1] = i;
            best_o[1] = o;
        }
    }
    let mut body = absent;
    let mut wheel = absent;
    for &i in best.iter() {
        if i == usize::MAX {
            continue;
        }
        // K(s) = eps2 (1 + i g) + eta s at this root
        let k = k0.add(s[i].scale(p.eta));
        let ck = s[i].mul(s[i]).scale(half).add(k);
        // |psi_b/psi_w| = |K| / |c + K| >= 1  <=>  |K|^2 >= |c + K|^2
        if k.norm_sq() >= ck.norm_sq() {
            body = body.max(s[i].re);
        } else {
            wheel = wheel.max(s[i].re);
        }
    }
    // the signs reported must be settled at this precision (the largest growth
    // rate is usually one of the constituents': check each root once)
    let mut failed = false;
    for (q, i) in [best[0], best[1], top].into_iter().enumerate() {
        if i == usize::MAX || (q == 2 && (i == best[0] || i == best[1])) {
            continue;
        }
        if !sign_settled(c, zeros, m, s[i]) {
            failed = true;
        }
    }
    // Re P = P0 term by term (K = eps2 (1 + i g) is the only complex term), so the
    // Descartes test of `static_divergence` costs nothing where it fails (alpha >= 0)
    if !real_poly && sign_change(c, zeros, zeros + m) {
        match static_divergence(p, real_tol) {
            StaticRoot::None => {}
            StaticRoot::Failed => failed = true,
            StaticRoot::Divergent(x) => {
                if x > max_g {
                    max_g = x;
                    max_f = T::ZERO;
                }
            }
        }
    }
    if max_g == absent || failed {
        // no physical root at all, or a sign not settled: let the reference decide
        max_g = T::from_f64(FAILED);
    }
    [max_g, max_f, body, wheel]
}

/// Whether the real parts of c[lo..=hi] take both signs (Descartes: a real
/// polynomial without a sign change has no positive root).
fn sign_change<T: Real>(c: &[Cx<T>; MAXD + 1], lo: usize, hi: usize) -> bool {
    let (mut neg, mut pos) = (false, false);
    for ck in c.iter().take(hi + 1).skip(lo) {
        neg |= ck.re < T::ZERO;
        pos |= ck.re > T::ZERO;
    }
    neg && pos
}

/// The largest non-negative real root of the static polynomial, if any.
enum StaticRoot<T> {
    None,
    Divergent(T),
    Failed,
}

/// The zero-frequency rule (README, "How it computes"; docs/MODEL.md §3). The loss-factor
/// law K = eps2 (1 + i g) holds for positive frequencies; a real motion needs
/// K(-nu) = conj K(nu), so at zero frequency Im K = 0 and K = eps2, the static
/// stiffness. The non-oscillatory modes are therefore the real roots of the real
/// polynomial P0 (g = 0), not the near-real roots of the complex one, which leave
/// the real axis by O(g) to either side (a divergence at Im s = -2e-7 would be
/// dropped by the positive-frequency rule). Only a positive real root of P0 (a
/// divergence) can change the largest growth rate's sign; by Descartes' rule of
/// signs P0 has none when its coefficients do not change sign, which holds for
/// alpha >= 0 (every coefficient >= 0): then nothing is computed and the result
/// is the positive-frequency rule's. Otherwise (alpha < 0, where D(0) = eps2 mu mu'
/// alpha < 0) P0's roots are found cold and the largest positive real one returned,
/// its sign checked as the other roots' are.
fn static_divergence<T: Real>(p: &Point<T>, real_tol: T) -> StaticRoot<T> {
    let mut p0 = *p;
    p0.g = T::ZERO;
    let (c, n) = coefficients(&p0);
    let mut zeros = 0;
    while zeros < n && c[zeros].re == T::ZERO && c[zeros].im == T::ZERO {
        zeros += 1;
    }
    let m = n - zeros;
    // Descartes: a positive root needs a sign change in the coefficients
    if m == 0 || !sign_change(&c, zeros, n) {
        return StaticRoot::None;
    }
    let mut d = [Cx::zero(); MAXD + 1];
    d[..=m].copy_from_slice(&c[zeros..=n]);
    let mut z = [Cx::zero(); MAXD];
    newton_polygon_start(&d, m, &mut z);
    if !(aberth(&d, m, &mut z, COLD_ITER) && vieta_ok(&d, m, &z)) {
        return StaticRoot::Failed;
    }
    let mut best: Option<Cx<T>> = None;
    for zi in z.iter().take(m) {
        if zi.im.abs() <= real_tol * zi.norm1()
            && zi.re > T::ZERO
            && best.is_none_or(|b| zi.re > b.re)
        {
            best = Some(*zi);
        }
    }
    match best {
        None => StaticRoot::None,
        Some(b) => {
            if sign_settled(&c, zeros, m, Cx::real(b.re)) {
                StaticRoot::Divergent(b.re)
            } else {
                StaticRoot::Failed
            }
        }
    }
}

/// One run: the points ix0 .. ix0 + run_len (clipped to nx) of row iy, group slot
/// `slot`; `out` receives OUT_WIDTH values per point. The shader's runs are RUN
/// long; the CPU runs a whole row as one run.
#[allow(clippy::too_many_arguments)]
pub fn stability_run<T: Real>(
    setup: &Setup<T>,
    xs: &[T],
    ys: &[T],
    slot: usize,
    iy: usize,
    ix0: usize,
    run_len: usize,
    out: &mut [T],
) {
    let nx = setup.nx as usize;
    let mut p = setup.base;
    p.rho_b = setup.rho_b[slot];
    if setup.y_param != P_NONE {
        p.set(setup.y_param, ys[iy]);
    }
    let absent = T::from_f64(ABSENT);
    let mut z = [Cx::zero(); MAXD];
    let mut z_prev = [Cx::zero(); MAXD];
    // number of roots in z from the previous point; NO_WARM: start cold
    let mut warm_m = NO_WARM;
    // consecutive points whose roots are in the same order (2: predict linearly)
    let mut history = 0;
    let end = (ix0 + run_len).min(nx);
    for (k, ix) in (ix0..end).enumerate() {
        p.set(setup.x_param, xs[ix]);
        let (c, n) = coefficients(&p);
        let last = z;
        if history >= 2 {
            // linear prediction from the two previous points
            for i in 0..MAXD {
                z[i] = z[i].add(z[i].sub(z_prev[i]));
            }
        }
        let (m, zeros, ok, held) = point_roots(&c, n, &mut z, warm_m);
        let o = &mut out[k * OUT_WIDTH..(k + 1) * OUT_WIDTH];
        if ok {
            o.copy_from_slice(&classify(&p, &c, &z, m, zeros));
            history = if held && warm_m == m {
                (history + 1).min(2)
            } else {
                1
            };
            warm_m = m;
            z_prev = last;
        } else {
            o.copy_from_slice(&[T::from_f64(FAILED), T::ZERO, absent, absent]);
            warm_m = NO_WARM;
            history = 0;
        }
    }
}
