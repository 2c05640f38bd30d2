//! Critical values: where a growth rate crosses zero as one parameter is swept.
//!
//! The sweep brackets each sign change on a sample grid, Brent's method narrows the
//! bracket on the growth rate of the chosen mode, and Newton's method on the two real
//! equations Re D = Im D = 0 (D = P(i nu), unknowns: the parameter and nu) puts the
//! point on the exact critical condition of docs/MODEL.md §3.

use crate::characteristic::C64;
use crate::error::{num, Error, Result};
use crate::model::{Param, Params};
use crate::modes::ModeSel;

/// A range of one parameter, sampled to bracket the crossings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    pub param: Param,
    pub lo: f64,
    pub hi: f64,
    pub samples: usize,
    pub log: bool,
}

impl Sweep {
    pub fn new(param: Param, lo: f64, hi: f64, samples: usize, log: bool) -> Result<Sweep> {
        let s = Sweep {
            param,
            lo,
            hi,
            samples,
            log,
        };
        s.validate()?;
        Ok(s)
    }

    pub fn validate(&self) -> Result<()> {
        let name = self.param.name();
        if !self.lo.is_finite() || !self.hi.is_finite() {
            return Err(Error::Request(format!(
                "sweep of {name}: range must be finite, got {} to {}",
                self.lo, self.hi
            )));
        }
        if self.lo >= self.hi {
            return Err(Error::Request(format!(
                "sweep of {name}: start {} must be below end {}",
                num(self.lo),
                num(self.hi)
            )));
        }
        if self.samples < 2 {
            return Err(Error::Request(format!(
                "sweep of {name}: needs at least 2 samples, got {}",
                self.samples
            )));
        }
        if self.log && self.lo <= 0.0 {
            return Err(Error::Request(format!(
                "sweep of {name}: a log range must be > 0, got start {}",
                num(self.lo)
            )));
        }
        if self.param == Param::Speed && self.lo <= 0.0 {
            return Err(Error::Request(format!(
                "sweep of speed: must stay > 0 (singular at zero speed), got start {}",
                num(self.lo)
            )));
        }
        Ok(())
    }

    pub fn value(&self, i: usize) -> f64 {
        let t = i as f64 / (self.samples - 1) as f64;
        if i == self.samples - 1 {
            return self.hi;
        }
        if self.log {
            (self.lo.ln() + t * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + t * (self.hi - self.lo)
        }
    }
}

/// One critical value of the swept parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Critical {
    /// The parameter value (non-dimensional; speed as v = V/V0).
    pub value: f64,
    /// Non-dimensional critical frequency nu.
    pub nu: f64,
    /// True where the growth rate rises through zero as the parameter increases
    /// (onset of instability), false where it falls (restabilisation).
    pub onset: bool,
    /// |D(i nu)| relative to the size of its terms at the refined point.
    pub residual: f64,
    /// Whether Newton's method on D converged inside the bracket (otherwise the
    /// value is Brent's, refined on the growth rate alone).
    pub newton: bool,
}

/// Relative tolerance on a refined critical value.
pub const VALUE_TOL: f64 = 1e-12;

/// A sampled growth rate within this fraction of its root's modulus of zero
/// (about 45 times the f64 epsilon) is left out of the search for sign
/// changes: its sign is the rounding of the roots, as for a neutral mode at
/// every speed (a wheelset of zero inertia with neither suspension nor
/// gravitational stiffness, eps2 = eps2g = 0, whose computed growth is some
/// 1e-23 |s|), whose noise gave hundreds of spurious critical speeds. A true
/// crossing is still bracketed by the clear samples either side.
pub const NOISE: f64 = 1e-14;

/// The growth rate where it is clear of the rounding noise ([`NOISE`]).
fn clear(g: (f64, f64)) -> Option<f64> {
    (g.0.abs() > NOISE * g.0.hypot(g.1)).then_some(g.0)
}

fn growth(base: &Params, param: Param, x: f64, sel: ModeSel) -> Option<(f64, f64)> {
    let m = base.with(param, x).modes().ok()?;
    m.select(sel).map(|m| (m.s.re, m.s.im))
}

/// Every value of `sweep.param` in the sweep range at which the growth rate of the
/// selected mode crosses zero, in increasing order. Besides the sign changes between
/// samples, every negative local maximum of the sampled growth rate is maximised
/// (golden section): a narrow window of instability between two samples shows as
/// one, and its two crossings are found too.
pub fn critical_values(base: &Params, sweep: &Sweep, sel: ModeSel) -> Result<Vec<Critical>> {
    sweep.validate()?;
    base.with(sweep.param, sweep.lo).validate()?;
    base.with(sweep.param, sweep.hi).validate()?;
    let n = sweep.samples;
    let xs: Vec<f64> = (0..n).map(|i| sweep.value(i)).collect();
    let g = |x: f64| growth(base, sweep.param, x, sel).map(|g| g.0);
    let both: Vec<Option<(f64, f64)>> = xs
        .iter()
        .map(|&x| growth(base, sweep.param, x, sel))
        .collect();
    let gs: Vec<Option<f64>> = both.iter().map(|g| g.map(|g| g.0)).collect();
    let mut out = Vec::new();
    let crossing = |x0: f64, x1: f64, g0: f64, g1: f64, out: &mut Vec<Critical>| {
        let onset = g1 >= 0.0 && g0 < 0.0;
        let x_root = if g1 == 0.0 {
            x1
        } else {
            brent(|x| g(x).unwrap_or(f64::NAN), x0, x1, g0, g1)
        };
        let (lo, hi) = (x0.min(x1), x0.max(x1));
        if let Some(c) = refine(base, sweep.param, x_root, sel, onset, true)
            .or_else(|| static_in_bracket(base, sweep.param, x_root, (lo, hi), onset))
            .filter(|c| c.value >= lo * (1.0 - 1e-12) && c.value <= hi * (1.0 + 1e-12))
        {
            out.push(c);
        }
    };
    if let (Some(Some(g0)), Some(Some(g1))) = (gs.first(), gs.get(1)) {
        if *g0 == 0.0 && both[1].and_then(clear).is_some() {
            // a crossing exactly at the start of the range (not a neutral
            // mode's zero: the next sample is clear of the noise)
            if let Some(c) = refine(base, sweep.param, xs[0], sel, *g1 > 0.0, false) {
                out.push(c);
            }
        }
    }
    // sign changes between consecutive samples clear of the noise (a sample
    // in the noise is stepped over; one whose roots failed ends the bracket)
    let mut last: Option<(f64, f64)> = None;
    for (i, b) in both.iter().enumerate() {
        match b {
            None => last = None,
            Some(z) if *z == (0.0, 0.0) && i > 0 && i + 1 < n => {
                // a root exactly at s = 0 at an interior sample (alpha = 0 on a
                // sample: the static divergence boundary itself), not noise: a
                // crossing here where the growth just above has the other sign
                // than the last sample's (else a touch). The bracket goes on from
                // just above, so a crossing between here and the next sample is
                // still found.
                let h = 1e-9 * (xs[i + 1] - xs[i]);
                // (where it is not clear either, the sample is stepped over as
                // any other in the noise)
                let Some(g1) = growth(base, sweep.param, xs[i] + h, sel).and_then(clear) else {
                    continue;
                };
                if last.is_some_and(|(_, g0)| (g0 > 0.0) != (g1 > 0.0)) {
                    if let Some(c) = static_crossing(base, sweep.param, xs[i], g1 > 0.0) {
                        out.push(c);
                    }
                }
                last = Some((xs[i] + h, g1));
            }
            Some(b) => {
                if let Some(g1) = clear(*b) {
                    if let Some((x0, g0)) = last {
                        if (g0 < 0.0 && g1 >= 0.0) || (g0 > 0.0 && g1 <= 0.0) {
                            crossing(x0, xs[i], g0, g1, &mut out);
                        }
                    }
                    last = Some((xs[i], g1));
                }
            }
        }
    }
    for i in 1..n.saturating_sub(1) {
        if let (Some(a), Some(b), Some(c)) = (gs[i - 1], gs[i], gs[i + 1]) {
            // a negative local maximum clear of the noise (a neutral mode's
            // noise has maxima of either sign everywhere)
            if b < 0.0 && b >= a && b >= c && both[i].and_then(clear).is_some() {
                let (xm, gm) = maximise(
                    |x| g(x).unwrap_or(f64::NEG_INFINITY),
                    xs[i - 1],
                    xs[i + 1],
                    sweep.log,
                );
                if gm > 0.0 {
                    crossing(xs[i - 1], xm, a, gm, &mut out);
                    crossing(xm, xs[i + 1], gm, c, &mut out);
                }
            }
        }
    }
    out.sort_by(|a, b| a.value.total_cmp(&b.value));
    out.dedup_by(|a, b| (a.value - b.value).abs() <= 1e-12 * b.value.abs());
    Ok(out)
}

/// Golden-section maximisation of f on [a, b] (in log space when `log`).
fn maximise(f: impl Fn(f64) -> f64, a: f64, b: f64, log: bool) -> (f64, f64) {
    let (to, from): (fn(f64) -> f64, fn(f64) -> f64) = if log {
        (f64::ln, f64::exp)
    } else {
        (|x| x, |x| x)
    };
    let (mut lo, mut hi) = (to(a), to(b));
    let r = 0.618_033_988_749_895;
    let mut x1 = hi - r * (hi - lo);
    let mut x2 = lo + r * (hi - lo);
    let (mut f1, mut f2) = (f(from(x1)), f(from(x2)));
    for _ in 0..60 {
        if f1 > 0.0 || f2 > 0.0 {
            break;
        }
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + r * (hi - lo);
            f2 = f(from(x2));
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - r * (hi - lo);
            f1 = f(from(x1));
        }
    }
    if f1 >= f2 {
        (from(x1), f1)
    } else {
        (from(x2), f2)
    }
}

/// Checks that the mode really sits on the imaginary axis at `x` (a jump of a mode's
/// label can also change the sign of its growth rate), then polishes with Newton.
/// A real mode crossing zero (`crossing`: between two samples) is a divergence
/// boundary: there the static determinant P0(0) = eps2 mu mu' alpha vanishes
/// (the zero-frequency rule, README "How it computes"), and the critical value is
/// its root, at nu = 0.
fn refine(
    base: &Params,
    param: Param,
    x: f64,
    sel: ModeSel,
    onset: bool,
    crossing: bool,
) -> Option<Critical> {
    let m = base.with(param, x).modes().ok()?;
    let mode = *m.select(sel)?;
    if is_real_root(mode.s) && crossing {
        return static_crossing(base, param, x, onset);
    }
    let scale = mode.s.norm().max(1e-300);
    if mode.s.re.abs() > 1e-7 * scale || mode.s.im <= 0.0 {
        return None;
    }
    let (value, nu, newton) = match newton_on_determinant(base, param, x, mode.s.im) {
        Some((xv, nu)) if (xv - x).abs() <= 1e-6 * x.abs().max(1e-12) => (xv, nu, true),
        _ => (x, mode.s.im, false),
    };
    let p = base.with(param, value).char_poly();
    let s = C64::new(0.0, nu);
    Some(Critical {
        value,
        nu,
        onset,
        residual: p.relative_residual(s),
        newton,
    })
}

/// A static crossing inside the bracket [lo, hi] found where Brent's point `x`
/// holds another mode: with a loss factor the root next to s = 0 leaves the
/// physical roots on the stable side, so the growth rate jumps there and the
/// point Brent returns may lie on either side. The crossing is static where the
/// static determinant P0(0) changes sign over the bracket and its root is
/// within 1e-6 of the bracket's width of `x`.
pub(crate) fn static_in_bracket(
    base: &Params,
    param: Param,
    x: f64,
    (lo, hi): (f64, f64),
    onset: bool,
) -> Option<Critical> {
    let d0 = |x: f64| base.with(param, x).with(Param::G, 0.0).char_poly().c[0].re;
    if (d0(lo) > 0.0) == (d0(hi) > 0.0) {
        return None;
    }
    let c = static_crossing(base, param, x, onset)?;
    let near = (c.value - x).abs() <= 1e-6 * (hi - lo).abs();
    (near && c.value >= lo && c.value <= hi).then_some(c)
}

/// A root real to rounding: Im s 0, or (with a loss factor, where the complex
/// polynomial's root next to s = 0 comes with an Im s of rounding, 1e-31 beside
/// Re s = -2e-14) within 1e-6 |Re s| of the real axis.
pub(crate) fn is_real_root(s: C64) -> bool {
    s.im.abs() <= 1e-6 * s.re.abs()
}

/// The root of the static determinant P0(0; x) = eps2 mu mu' alpha (g = 0) near x0,
/// by Newton's method (it is linear in alpha and eps2, so one step is exact).
pub(crate) fn static_crossing(
    base: &Params,
    param: Param,
    x0: f64,
    onset: bool,
) -> Option<Critical> {
    let d0 = |x: f64| base.with(param, x).with(Param::G, 0.0).char_poly().c[0].re;
    let mut x = x0;
    for _ in 0..30 {
        let f = d0(x);
        if f == 0.0 {
            break;
        }
        let h = 1e-6 * x.abs().max(1e-9);
        let df = (d0(x + h) - d0(x - h)) / (2.0 * h);
        if df == 0.0 || !df.is_finite() {
            return None;
        }
        let dx = f / df;
        x -= dx;
        if !x.is_finite() {
            return None;
        }
        if dx.abs() <= 1e-15 * x.abs() {
            break;
        }
    }
    // |P0(0)| against the size of P0's terms at |s| = 1
    let p0 = base.with(param, x).with(Param::G, 0.0).char_poly();
    let size: f64 = p0.coeffs().iter().map(|c| c.norm()).sum();
    Some(Critical {
        value: x,
        nu: 0.0,
        onset,
        residual: p0.c[0].norm() / size,
        newton: true,
    })
}

/// Newton's method on Re D(i nu; x) = Im D(i nu; x) = 0 for (x, nu) from (x0, nu0).
/// dD/dnu = i P'(i nu) exactly; dD/dx by a central difference.
pub fn newton_on_determinant(base: &Params, param: Param, x0: f64, nu0: f64) -> Option<(f64, f64)> {
    let mut x = x0;
    let mut nu = nu0;
    for _ in 0..30 {
        let p = base.with(param, x).char_poly();
        let s = C64::new(0.0, nu);
        let (d, dp) = p.eval_with_derivative(s);
        let d_nu = dp * C64::new(0.0, 1.0);
        let h = 1e-6 * x.abs().max(1e-9);
        let dplus = base.with(param, x + h).char_poly().eval(s);
        let dminus = base.with(param, x - h).char_poly().eval(s);
        let d_x = (dplus - dminus) / (2.0 * h);
        // [Re d_x  Re d_nu] [dx ]   [-Re d]
        // [Im d_x  Im d_nu] [dnu] = [-Im d]
        let det = d_x.re * d_nu.im - d_nu.re * d_x.im;
        if det == 0.0 || !det.is_finite() {
            return None;
        }
        let dx = (-d.re * d_nu.im + d_nu.re * d.im) / det;
        let dnu = (-d_x.re * d.im + d_x.im * d.re) / det;
        x += dx;
        nu += dnu;
        if !x.is_finite() || !nu.is_finite() || nu <= 0.0 {
            return None;
        }
        if dx.abs() <= 1e-15 * x.abs() && dnu.abs() <= 1e-15 * nu {
            break;
        }
    }
    let p = base.with(param, x).char_poly();
    if p.relative_residual(C64::new(0.0, nu)) < 1e-12 {
        Some((x, nu))
    } else {
        None
    }
}

/// Brent's method for f(x) = 0 on [a, b] with f(a) = fa, f(b) = fb of opposite sign.
pub fn brent(f: impl Fn(f64) -> f64, a: f64, b: f64, fa: f64, fb: f64) -> f64 {
    let (mut a, mut b, mut fa, mut fb) = (a, b, fa, fb);
    let mut c = a;
    let mut fc = fa;
    let mut d = b - a;
    let mut e = d;
    for _ in 0..200 {
        if (fb > 0.0) == (fc > 0.0) {
            c = a;
            fc = fa;
            d = b - a;
            e = d;
        }
        if fc.abs() < fb.abs() {
            a = b;
            b = c;
            c = a;
            fa = fb;
            fb = fc;
            fc = fa;
        }
        let tol = 2.0 * f64::EPSILON * b.abs() + 1e-300;
        let m = 0.5 * (c - b);
        if m.abs() <= tol || fb == 0.0 {
            return b;
        }
        if e.abs() >= tol && fa.abs() > fb.abs() {
            let s = fb / fa;
            let (mut p, mut q);
            if a == c {
                p = 2.0 * m * s;
                q = 1.0 - s;
            } else {
                let qq = fa / fc;
                let r = fb / fc;
                p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
            }
            if p > 0.0 {
                q = -q;
            } else {
                p = -p;
            }
            if 2.0 * p < (3.0 * m * q - (tol * q).abs()).min((e * q).abs()) {
                e = d;
                d = p / q;
            } else {
                d = m;
                e = m;
            }
        } else {
            d = m;
            e = m;
        }
        a = b;
        fa = fb;
        b += if d.abs() > tol { d } else { tol * m.signum() };
        fb = f(b);
        if fb.is_nan() {
            // the mode vanished inside the bracket; the bracket end is our answer
            return b;
        }
    }
    b
}
