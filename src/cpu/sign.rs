//! Stability without roots: whether a point has a physical root with Re s > 0,
//! from the characteristic polynomial's coefficients alone, by the argument
//! principle with Cauchy indices computed by Sturm chains.
//!
//! - Complex polynomial (hysteretic damping, g > 0): the physical roots are those
//!   with Im s > 0, so the count wanted is of roots in the open first quadrant.
//!   Around the quadrant's boundary (the positive real axis, the arc at infinity,
//!   the positive imaginary axis back to 0) the argument of P turns by 2 pi N:
//!   along the real axis P(t) = A(t) + i B(t), along the imaginary axis
//!   P(i t) = C(t) + i D(t), the arc adds n pi / 2, and each ray's turn is
//!   psi(inf) - psi(0) - pi Ind_0^inf(Y/X) with psi = atan(Y/X) (the psi(0) of the
//!   two rays cancel, both are arg P(0)).
//! - Real polynomial (g = 0 or a viscous damper): every root is physical, so the
//!   count wanted is of roots with Re s > 0 (Routh-Hurwitz): along the whole
//!   imaginary axis the argument turns by pi (n - 2 N).
//!
//! - Zero-frequency rule (complex polynomial): a positive real root of P0 (g = 0,
//!   the real parts of P's coefficients) is a static divergence; where those
//!   coefficients change sign (alpha < 0) P0's positive real roots are counted by
//!   a Sturm chain of P0 and P0' first (any: unstable; unsettled: undecided).
//!
//! Exact zero roots are divided out first (they are growth 0, not instability).
//!
//! **The structured path** (every parameter positive, eta >= 0: all of the
//! built-in planes). P(s) = R(s) + K(s) Q(s) with K = eps2 (1 + i g) + eta s
//! (docs/MODEL.md §3, [`coefficients`]): R = h (z0 s^2 + ... + z4 s^6), h = rho_b/2,
//! and Q = z0 + z1 s + z2 s^2 + (z3 + h mu w) s^3 + (z4 + h kappa j) s^4, w = 1/V,
//! every coefficient of Q positive. Then:
//! - the real-axis ray adds nothing: there P(t) = A + i B with B = eps2 g Q(t) > 0
//!   for every t > 0 (Q's coefficients are positive), so P stays in the open upper
//!   half-plane; B/A jumps only where A changes sign, by -1 (A from + to -) and
//!   +1 (back), and A > 0 at both ends (A(0) = eps2 z0, A ~ h z4 t^6), so
//!   Ind_0^inf(B/A) = 0. No chain for that ray.
//!   (The cause of the hysteretic points' undecided verdicts, confirmed on the
//!   g = 0.5 benchmark plane, 2026-12-17: every point of a 64 x 64 plane failed
//!   the generic path's chain of A, B. At speed 5 ft/s, eps2 0.38 its remainders'
//!   old term-size bounds were 5e0, 3e2, 1e5 and 1e13 times the leading
//!   coefficients: the first remainder rem(A, B) = rem(R, Q) comes by cancelling
//!   the eps2 Q terms (a factor 100 here), and the bounds, multiplied through the
//!   steps, grew quadratically. With the first-order bounds below that chain
//!   decides all but the two lowest speeds of a 128-point speed axis, and with
//!   the argument above it is not needed at all.)
//! - deg C = 6 > deg D = 5 for P(i t) = C + i D, and deg A = 6 > deg B = 4, so
//!   psi(inf) = 0 on both rays; with the arc's 6 pi / 2 the first-quadrant count
//!   is N = (3 + Ind_0^inf(D/C)) / 2.
//! - for g = 0 (a real polynomial) C is even and D odd, so D/C is odd and
//!   Ind_-inf^inf(D/C) = 2 Ind_0^inf(D/C): N = 3 + Ind_0^inf(D/C) roots with
//!   Re s > 0 (the same chain as the hysteretic case).
//! - alpha > 0, so P0's coefficients have no sign change: no static divergence.
//!
//! So one Sturm chain, C, D and five remainders of degrees 4 ... 0, decides the
//! point. [`sign_points`] runs it on blocks of [`LANES`] points side by side
//! (src/cpu/sign/batch.rs, AVX2 + FMA where the CPU has it, two registers a
//! value).
//!
//! **Error bounds.** Each chain coefficient carries a bound on its absolute
//! error (a running error analysis of the division steps: the inputs' errors
//! times the quotients, the quotients' errors times the divisor, plus a unit
//! roundoff of every product and sum); P's coefficients start with
//! [`COEF_ERR`] unit roundoffs of the sum of their terms' sizes (the longest
//! chains take 9 roundings). A sign is settled where the coefficient exceeds
//! [`SAFE`] times its bound, and a divisor must be settled before it is used.
//! The products of two errors are bounded, not dropped: a quotient q = x / b
//! errs by at most (e(x) + |q| e(b)) / (|b| - e(b)) plus its rounding (exactly
//! x'/b' - x/b = ((x' - x) + q' (b - b')) / b, and |b| >= |b'| - e(b) > 0 once
//! settled), and an update's q b_j by |q| e(b_j) + err(q) (|b_j| + e(b_j))
//! (q' b_j' - q b_j = q' (b_j' - b_j) + (q' - q) b_j exactly). What the margin
//! SAFE still covers is the bound arithmetic's own roundings (a relative U or
//! so each, with every term positive) and the products of U with an error in
//! the rounding terms. Underflow: a coefficient of C or D below [`TINY`] =
//! MIN_POSITIVE / U, other than an exact structural zero, leaves the point
//! unsettled (the relative bounds assume none); the chain's later members are
//! not checked for underflow. A count that is not a finite number (NaN) is
//! never read as a verdict. (The first
//! version carried term-size majorants multiplied through the steps, which grow
//! quadratically and left every hysteretic benchmark point undecided.)
//!
//! **The batch kernel's bounds** ([`sign_points`], [`sign_row`]; the same
//! first-order running analysis, arranged to cost three multiply-adds an
//! update and no negations):
//! - Plain remainders. With g_0 = C, g_1 = D, g_(k+1) = rem(g_(k-1), g_k), the
//!   Sturm chain f_(k+1) = -rem(f_(k-1), f_k) is f_k = s_k g_k with s_0 = s_1 =
//!   +1 and s_(k+1) = -s_(k-1) (rem is linear in the dividend and the same for
//!   a divisor of either sign): s = +, +, -, -, +, +, -. f_(k-1), f_k vary in
//!   sign where s_(k-1) s_k g_(k-1) g_k < 0: for odd k where the g's differ in
//!   sign, for even k where they agree. So Ind = V(0+) - V(inf) is the sum over
//!   k of +-(d_k(0+) - d_k(inf)), + for odd k, d = 1 where the g's differ (read
//!   from the sign bits: only settled, so nonzero, values count).
//! - Inputs. Every coefficient of C and D is +-p, p a sum of positive terms
//!   (every parameter positive), so its size is p; counting the roundings along
//!   the longest chains (C2, D3 and C4, without fused multiply-adds; 1/V one of
//!   them) its relative error is at most 9 U to first order; the kernel takes
//!   10 U p.
//! - A step, deg a = N + 1, deg b = N: q1 = a_(N+1) fl(1/b_N),
//!   x_N = a_N - q1 b_(N-1), q0 = x_N fl(1/b_N),
//!   r_i = (a_i - q1 b_(i-1)) - q0 b_i. Write e(y) for y's carried bound and
//!   e^(y) = e(y) + 3 U |y| for its padded one. A quotient errs by at most
//!   (e(x) + |q| e(b_N)) / (|b_N| - e(b_N)) + 2 U |q| (the numerator's and the
//!   divisor's errors, and two roundings: the reciprocal, the product); the
//!   kernel puts e^ for e (larger) and SAFE / (SAFE - 1) |fl(1/b_N)| for
//!   1 / (|b_N| - e(b_N)) (b_N settled: e(b_N) < |b_N| / SAFE; an unsettled
//!   divisor's lane is discarded). An update y = fl(x - q b_j) errs by
//!   e(x) + |q| e(b_j) + err(q) (|b_j| + e(b_j)) (each member carries
//!   |b_j| + e(b_j), so no extra operation in the update) plus its rounding,
//!   at most U (|x| + |q b_j|) fused and
//!   U |x| + 2 U |q b_j| not. Over r_i's two updates (the second's
//!   |x| <= |a_i| + |q1 b_(i-1)| to first order) the roundings come to at most
//!   2 U |a_i| + 3 U |q1| |b_(i-1)| + 2 U |q0| |b_i|, which reading every input
//!   coefficient through e^ covers. So
//!   e(r_i) = e^(a_i) + |q1| e^(b_(i-1)) + err(q1) (|b_(i-1)| + e(b_(i-1))) +
//!   |q0| e^(b_i) + err(q0) (|b_i| + e(b_i)) (four multiply-adds),
//!   e^(r_i) = e(r_i) + 3 U |r_i| and |r_i| + e(r_i) (one each); x_N's bound,
//!   for q0, by the same rule.
//! - A real chain (g = 0): a and b have opposite parities, so x_N = 0 exactly
//!   (a_N and b_(N-1) are exact zeros), q0 = 0 and only the coefficients of a's
//!   parity are updated; the others are exact zeros and never read.
//! - The recurrences are linear in the bounds (the two places where a bound
//!   meets a value, |b| + e(b) and SAFE / (SAFE - 1), are written with
//!   e = E / SAFE), so the kernel carries E = SAFE times them (every U term and
//!   the inputs' bounds scaled) and settles a sign where |x| > E. As in the
//!   scalar path, the margin covers only the roundings of the bound arithmetic
//!   (a relative U or so each) and U times an error; the products of two
//!   errors are in the bounds. A coefficient of C or D below [`TINY`] (not an
//!   exact zero of a g = 0 lane) leaves the lane unsettled, and a lane whose
//!   count is not a number goes to the exact path.
//!
//! The generic path (any other parameters: alpha <= 0, kappa = 0, zero roots,
//! negative values) is the argument principle as above with both rays' chains.
//!
//! **Status** (tests/sign.rs, 2026-12-18, after the bounds above): 0 mismatches against the f64
//! reference roots on 200 000 random parameter sets (scalar `sign`, the batch
//! `sign_points` in its AVX2 + FMA and baseline copies, and `sign_row` on
//! random rows of every swept parameter);
//! undecided: none of the 50 199 real-polynomial points the roots settle, 17 413
//! of the 142 861 complex ones (12 %, 17 121 with the first-order bounds
//! before: those include alpha < 0, alpha = 0 and
//! kappa = 0, on the generic path; the old chains left about seven in eight); on
//! the g = 0.5 benchmark plane 2 of 16 384 points undecided at 128 x 128 (11 of
//! 65 536 at 256 x 256, all at the two lowest speeds, where Q's roots span
//! four decades and the chain is ill-conditioned), none at g = 0; the fast
//! kernel itself (`sign_points_raw`, no fallback) decides 16 382 of the
//! 16 384.
//!
//! **Speed** (`huntmap bench`'s sign lines, `sign_row` on the 512 x 512
//! benchmark plane, 2 threads, AMD EPYC Zen 3 with AVX2 + FMA, 2026-12-18):
//! about 106 M points per CPU-second at g = 0 (x38.9 the scalar twin of the
//! field kernel; 1024 x 1024) and 59 M at g = 0.5 (x22.3) with the bounds of this
//! documentation; before they were made rigorous (the divisor's own error in
//! the quotient's, |b_j| + e(b_j)), 110 M and 65 M (x44-x49, x24.5-x26.3 over
//! runs) with 8 points per
//! block (two registers a value, two blocks of 4 interleaved), against 100 M
//! and 50 M (x40, x19.6-x20.2) with 4 (the chain is one dependent sequence,
//! each step's reciprocal waiting on the last step's leading coefficient: the
//! second block fills the latencies), and 14 M and 13.5 M for the batch kernel
//! before (8 lanes of arrays, which LLVM left mostly scalar, the chain's
//! members moved through memory every step).
//! The second-order bounds (2026-12-18: one multiply a step, one multiply-add
//! a padded coefficient) measured within the run-to-run noise of that bench on
//! the shared machine: g = 0.5 x20.7-x22.6 against x19.9-x24.0 for the build
//! before, run alternately; g = 0 x39.4-x39.9 against x39.8-x41.8.
//! Per point of a complex block: 5 divisions, 30 updates of three
//! multiply-adds, 15 paddings of two operations, and the coefficients' build
//! and checks, about 330 vector operations per register of 4 points, some 85
//! per point; a real block's Routh chain is six updates.
//!
use super::stability::{coefficients, Point};

mod batch;
use crate::model::Params;
#[doc(hidden)]
pub use batch::sign_points_raw;
pub use batch::{sign_points, sign_points_baseline, sign_row, LANES};

/// The stability of one point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sign {
    /// No physical root with Re s > 0.
    Stable,
    /// At least one physical root with Re s > 0.
    Unstable,
    /// Not settled in f64 (near a boundary, or a degenerate chain).
    Undecided,
}

/// Highest degree of the characteristic polynomial.
const MAXD: usize = 6;

/// Unit roundoff of f64.
const U: f64 = f64::EPSILON / 2.0;
/// A coefficient's sign is settled where it exceeds this many times its error
/// bound (the bounds are first-order: the margin covers the second-order terms).
const SAFE: f64 = 4.0;
/// Error bound on a coefficient of P, in units of U times the sum of the sizes
/// of the terms it is computed from: the longest chains (C2, D3, C4, without
/// fused multiply-adds, 1/V one of them) take 9 roundings, so 9 U to first
/// order; 10 (as the batch kernel's `COEF_ERR_B`).
const COEF_ERR: f64 = 10.0;

/// Below this size a coefficient of P is taken as unsettled (not an exact
/// structural zero): the relative bounds assume no underflow, and an absolute
/// error of MIN_POSITIVE or so is below U times a value above this.
const TINY: f64 = f64::MIN_POSITIVE / U;

/// A real polynomial, ascending, with a bound on the absolute error of each
/// coefficient (first-order running error analysis).
#[derive(Clone, Copy)]
struct Poly {
    c: [f64; MAXD + 1],
    err: [f64; MAXD + 1],
    /// degree, or -1 for the zero polynomial
    deg: i32,
}

impl Poly {
    fn new(c: [f64; MAXD + 1], err: [f64; MAXD + 1]) -> Poly {
        let mut p = Poly { c, err, deg: -1 };
        p.trim();
        p
    }

    fn trim(&mut self) {
        self.deg = -1;
        for k in (0..=MAXD).rev() {
            if self.c[k] != 0.0 {
                self.deg = k as i32;
                break;
            }
        }
    }

    /// Whether coefficient k's sign is settled (zero counts as settled only where
    /// it is exact).
    fn settled(&self, k: usize) -> bool {
        let e = self.err[k];
        if self.c[k] == 0.0 {
            e == 0.0
        } else {
            self.c[k].abs() > SAFE * e
        }
    }

    fn lead(&self) -> f64 {
        self.c[self.deg as usize]
    }

    /// -(self mod g), with error bounds; None where the leading coefficient's
    /// sign is not settled.
    fn neg_rem(&self, g: &Poly) -> Option<Poly> {
        let mut r = self.c;
        let mut e = self.err;
        let dg = g.deg as usize;
        if !g.settled(dg) {
            return None;
        }
        let lead = g.lead();
        let el = g.err[dg];
        // |lead| - el > (1 - 1 / SAFE) |lead| > 0 (settled): a lower bound on
        // the exact divisor's size
        let low = lead.abs() - el;
        let mut k = self.deg;
        while k >= dg as i32 {
            let ku = k as usize;
            let q = r[ku] / lead;
            let qa = q.abs();
            // error of q: of the numerator, of the divisor (over the exact
            // divisor's size, at least |lead| - el), and its rounding
            let eq = (e[ku] + qa * el) / low + U * qa;
            for j in 0..dg {
                let i = ku - dg + j;
                let t = q * g.c[j];
                let old = r[i];
                r[i] = old - t;
                // q b - q' b' = q (b - b') + (q - q') b': err(q) times the exact
                // b's size, at most |b'| + e(b)
                e[i] += qa * g.err[j]
                    + eq * (g.c[j].abs() + g.err[j])
                    + U * (old.abs() + 2.0 * t.abs());
            }
            r[ku] = 0.0;
            e[ku] = 0.0;
            k -= 1;
        }
        let mut p = Poly {
            c: r.map(|x| -x),
            err: e,
            deg: -1,
        };
        // the leading coefficient must be settled: above its error, or an exact
        // zero (the lower ones are checked where they are used)
        for j in (0..dg).rev() {
            if p.c[j] == 0.0 && p.err[j] == 0.0 {
                continue;
            }
            if !p.settled(j) {
                return None;
            }
            break;
        }
        p.trim();
        Some(p)
    }
}

/// Where a chain is evaluated.
#[derive(Clone, Copy)]
enum At {
    ZeroPlus,
    PlusInf,
    MinusInf,
}

fn sign_at(p: &Poly, at: At) -> Option<i32> {
    if p.deg < 0 {
        return Some(0);
    }
    let s = |x: f64| if x > 0.0 { 1 } else { -1 };
    match at {
        At::PlusInf => Some(s(p.lead())),
        At::MinusInf => Some(s(p.lead()) * if p.deg % 2 == 0 { 1 } else { -1 }),
        At::ZeroPlus => {
            // the lowest nonzero coefficient, which must be settled
            for k in 0..=p.deg as usize {
                if p.c[k] != 0.0 {
                    return if p.settled(k) { Some(s(p.c[k])) } else { None };
                }
                if p.err[k] != 0.0 {
                    return None;
                }
            }
            None
        }
    }
}

/// Ind_a^b(f1/f0) = V(a) - V(b) over the Sturm chain f0, f1, -rem, ...; None
/// where a sign is not settled or f0, f1 share a factor.
fn cauchy_index(f0: Poly, f1: Poly, a: At, b: At) -> Option<i32> {
    let mut chain = [f0; MAXD + 3];
    chain[1] = f1;
    let mut len = 2;
    while chain[len - 1].deg > 0 {
        let r = chain[len - 2].neg_rem(&chain[len - 1])?;
        if r.deg < 0 {
            // the last nonzero remainder is a common factor of degree >= 1
            return None;
        }
        chain[len] = r;
        len += 1;
    }
    if chain[len - 1].deg < 0 {
        // f1 = 0 or a chain that ends in zero
        return None;
    }
    let variations = |at: At| -> Option<i32> {
        let mut v = 0;
        let mut last = 0;
        for p in &chain[..len] {
            let s = sign_at(p, at)?;
            if s != 0 {
                if last != 0 && s != last {
                    v += 1;
                }
                last = s;
            }
        }
        Some(v)
    };
    Some(variations(a)? - variations(b)?)
}

/// atan of the limit of Y/X at +inf (or -inf).
fn psi_inf(x: &Poly, y: &Poly, minus: bool) -> Option<f64> {
    if x.deg < 0 {
        return None;
    }
    if y.deg < 0 || y.deg < x.deg {
        return Some(0.0);
    }
    let mut r = y.lead() / x.lead();
    if minus && (y.deg - x.deg) % 2 == 1 {
        r = -r;
    }
    Some(if y.deg > x.deg {
        std::f64::consts::FRAC_PI_2.copysign(r)
    } else {
        r.atan()
    })
}

/// The point with every parameter replaced by its size: its coefficients are the
/// sums of the sizes of the terms of P's.
fn abs_point(p: &Point<f64>) -> Point<f64> {
    Point {
        alpha: p.alpha.abs(),
        rho_b: p.rho_b.abs(),
        j: p.j.abs(),
        mu: p.mu.abs(),
        mu_lat: p.mu_lat.abs(),
        eps2: p.eps2.abs(),
        eps2g: p.eps2g.abs(),
        g: p.g.abs(),
        kappa: p.kappa.abs(),
        eta: p.eta.abs(),
        v: p.v.abs(),
    }
}

/// The stability of the point from its coefficients.
pub fn sign_point(p: &Point<f64>) -> Sign {
    if let Some(s) = structured(p) {
        return s;
    }
    general(p)
}

/// Error bounds of P(i t)'s real and imaginary parts' coefficients from those of
/// P's (`er`, `ei`), and the parts: c_k i^k.
fn rotate(
    re: &[f64; MAXD + 1],
    im: &[f64; MAXD + 1],
    m: usize,
) -> ([f64; MAXD + 1], [f64; MAXD + 1]) {
    let mut cc = [0.0; MAXD + 1];
    let mut dd = [0.0; MAXD + 1];
    for k in 0..=m {
        let (a, b) = (re[k], im[k]);
        (cc[k], dd[k]) = match k % 4 {
            0 => (a, b),
            1 => (-b, a),
            2 => (-a, -b),
            _ => (b, -a),
        };
    }
    (cc, dd)
}

/// The generic path: any degrees, exact zero roots, the zero-frequency rule.
fn general(p: &Point<f64>) -> Sign {
    let (c, n) = coefficients(p);
    let (size, _) = coefficients(&abs_point(p));
    let mut zeros = 0;
    while zeros < n && c[zeros].re == 0.0 && c[zeros].im == 0.0 {
        zeros += 1;
    }
    let m = n - zeros;
    if m == 0 {
        return Sign::Undecided;
    }
    // underflow: a nonzero coefficient or term size below TINY is unsettled
    let small = |x: f64| x != 0.0 && !(x.abs() >= TINY);
    if (zeros..=n)
        .any(|k| small(c[k].re) || small(c[k].im) || small(size[k].re) || small(size[k].im))
    {
        return Sign::Undecided;
    }
    let mut re = [0.0; MAXD + 1];
    let mut im = [0.0; MAXD + 1];
    let mut ere = [0.0; MAXD + 1];
    let mut eim = [0.0; MAXD + 1];
    for k in 0..=m {
        re[k] = c[zeros + k].re;
        im[k] = c[zeros + k].im;
        ere[k] = COEF_ERR * U * size[zeros + k].re;
        eim[k] = COEF_ERR * U * size[zeros + k].im;
    }
    // P(i t) = C(t) + i D(t): c_k i^k
    let (cc, dd) = rotate(&re, &im, m);
    let (ec, ed) = rotate(&ere, &eim, m);
    let (pc, pd) = (
        Poly::new(cc, ec.map(f64::abs)),
        Poly::new(dd, ed.map(f64::abs)),
    );
    let real = im.iter().all(|&x| x == 0.0);
    if !real && re[0] == 0.0 {
        // arg P(0+) differs between the two rays
        return Sign::Undecided;
    }
    if !real && re.iter().any(|&x| x < 0.0) && re.iter().any(|&x| x > 0.0) {
        // the zero-frequency rule (`classify`, `Params::modes`): K = eps2 at zero
        // frequency, so a positive real root of P0 = Re P (term by term) is a
        // static divergence; Descartes: none without a sign change (alpha >= 0).
        // P0's distinct positive real roots: Ind_0+^inf(P0'/P0)
        let p0 = Poly::new(re, ere);
        let mut d = [0.0; MAXD + 1];
        let mut ed = [0.0; MAXD + 1];
        for k in 1..=m {
            d[k - 1] = k as f64 * re[k];
            ed[k - 1] = k as f64 * ere[k];
        }
        match cauchy_index(p0, Poly::new(d, ed), At::ZeroPlus, At::PlusInf) {
            None => return Sign::Undecided,
            Some(k) if k > 0 => return Sign::Unstable,
            Some(_) => {}
        }
    }
    let pi = std::f64::consts::PI;
    let count = if real {
        // roots with Re s > 0: the turn along the whole imaginary axis
        let (Some(ind), Some(hi), Some(lo)) = (
            cauchy_index(pc, pd, At::MinusInf, At::PlusInf),
            psi_inf(&pc, &pd, false),
            psi_inf(&pc, &pd, true),
        ) else {
            return Sign::Undecided;
        };
        let turn = hi - lo - pi * ind as f64;
        (m as f64 - turn / pi) / 2.0
    } else {
        // roots in the open first quadrant
        let (pa, pb) = (Poly::new(re, ere), Poly::new(im, eim));
        let (Some(i1), Some(i3), Some(h1), Some(h3)) = (
            cauchy_index(pa, pb, At::ZeroPlus, At::PlusInf),
            cauchy_index(pc, pd, At::ZeroPlus, At::PlusInf),
            psi_inf(&pa, &pb, false),
            psi_inf(&pc, &pd, false),
        ) else {
            return Sign::Undecided;
        };
        (h1 - h3 + m as f64 * pi / 2.0 - pi * i1 as f64 + pi * i3 as f64) / (2.0 * pi)
    };
    verdict(count, m)
}

fn verdict(count: f64, m: usize) -> Sign {
    // a NaN or infinite count (every comparison below false) is not Stable
    if !count.is_finite() {
        return Sign::Undecided;
    }
    let k = count.round();
    if (count - k).abs() > 1e-6 || k < 0.0 || k > m as f64 {
        return Sign::Undecided;
    }
    if k >= 1.0 {
        Sign::Unstable
    } else {
        Sign::Stable
    }
}

/// Whether the structured path applies: every parameter positive and finite,
/// eta and g >= 0.
fn structured_ok(p: &Point<f64>) -> bool {
    let pos = [
        p.alpha, p.rho_b, p.j, p.mu, p.mu_lat, p.eps2, p.eps2g, p.kappa, p.v,
    ];
    pos.iter().all(|&x| x > 0.0 && x.is_finite())
        && p.eta >= 0.0
        && p.eta.is_finite()
        && p.g >= 0.0
        && p.g.is_finite()
}

/// The structured path (module doc): every parameter positive (eta >= 0), so P
/// has full degree 6, P(0) != 0 and Q's coefficients are all positive. One Sturm
/// chain, of P(i t)'s parts over (0, inf). None where it does not apply.
fn structured(p: &Point<f64>) -> Option<Sign> {
    if !structured_ok(p) {
        return None;
    }
    // P(i t) = C(t) + i D(t), c_k = r_k + eps2 q_k + eta q_(k-1) + i eps2 g q_k
    // ([`coefficients`]): every part a sum of positive terms, so relative error
    // bounds
    let (c, _) = coefficients(p);
    let re = c.map(|x| x.re);
    let im = c.map(|x| x.im);
    // underflow (every re[k] is a positive sum, im[k] = 0 exactly for k > 4 or
    // g = 0): unsettled
    let small = |x: f64| !(x >= TINY);
    if re.iter().any(|&x| small(x)) || (p.g != 0.0 && im[..5].iter().any(|&x| small(x))) {
        return Some(Sign::Undecided);
    }
    let (cc, dd) = rotate(&re, &im, MAXD);
    let rel = |c: [f64; MAXD + 1]| c.map(|x| COEF_ERR * U * x.abs());
    let pc = Poly::new(cc, rel(cc));
    let pd = Poly::new(dd, rel(dd));
    // deg C = 6, deg D = 5: psi(inf) = 0 on both rays
    let Some(i3) = cauchy_index(pc, pd, At::ZeroPlus, At::PlusInf) else {
        return Some(Sign::Undecided);
    };
    let n = if p.g == 0.0 {
        // real: roots with Re s > 0 = (6 + Ind_-inf^inf(D/C)) / 2, and D/C is odd
        3 + i3
    } else {
        // first quadrant, the real axis adding nothing (module doc)
        if (3 + i3) % 2 != 0 {
            return Some(Sign::Undecided);
        }
        (3 + i3) / 2
    };
    Some(if !(0..=6).contains(&n) {
        Sign::Undecided
    } else if n > 0 {
        Sign::Unstable
    } else {
        Sign::Stable
    })
}

/// [`sign_point`] of a parameter set.
pub fn sign(p: &Params) -> Sign {
    sign_point(&Point {
        alpha: p.alpha,
        rho_b: p.rho_b,
        j: p.j,
        mu: p.mu,
        mu_lat: p.mu_lat,
        eps2: p.eps2,
        eps2g: p.eps2g,
        g: p.g,
        kappa: p.kappa,
        eta: p.eta,
        v: p.v,
    })
}

/// Whether the point is unstable: the sign path where it is settled, the f64
/// reference roots where not. Ok(true) = unstable.
pub fn sign_or_roots(p: &Params) -> crate::error::Result<bool> {
    match sign(p) {
        Sign::Stable => Ok(false),
        Sign::Unstable => Ok(true),
        Sign::Undecided => Ok(p.modes()?.least_stable().is_some_and(|m| m.s.re > 0.0)),
    }
}
