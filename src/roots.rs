//! All roots of a characteristic polynomial, in f64, with a residual check.
//!
//! Two independent algorithms:
//! - [`roots_aberth`]: Aberth-Ehrlich simultaneous iteration started from the
//!   Newton polygon of the coefficients (Bini's starting points), which copes with
//!   roots spread over many decades (the subsidences at low speed against the
//!   slow kinematic mode). Fast: the default.
//! - [`roots_schur`]: eigenvalues of the scaled companion matrix by nalgebra's
//!   complex Schur decomposition, then Aberth-corrected Newton polishing. The
//!   fallback when the first fails its residual check, and the reference the tests
//!   compare it with.
//!
//! This is the reference path, written apart from the mapping kernel's root finder
//! (`cpu/stability.rs`, the shader's twin) on purpose: the tests that compare the
//! kernel with the reference then compare two implementations, not one with itself.

use crate::characteristic::{CharPoly, C64, MAX_DEGREE};
use crate::error::{Error, Result};
use nalgebra::{Complex, DMatrix, Matrix4, Matrix6, Schur};

/// The roots of one polynomial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roots {
    pub s: [C64; MAX_DEGREE],
    pub n: usize,
    /// Largest relative residual |P(s)| / sum |c_k||s|^k over the roots.
    pub max_residual: f64,
}

impl Roots {
    pub fn as_slice(&self) -> &[C64] {
        &self.s[..self.n]
    }
}

/// A root is accepted when its relative residual is below this.
pub const RESIDUAL_TOL: f64 = 1e-10;

const SCHUR_MAX_ITER: usize = 500;

/// All roots of `p`: Aberth-Ehrlich, falling back to the companion-matrix Schur
/// method; an error when a coefficient is not finite or both fail the residual check.
pub fn roots(p: &CharPoly) -> Result<Roots> {
    match roots_aberth(p) {
        Ok(r) => Ok(r),
        Err(_) => roots_schur(p),
    }
}

fn check_finite(p: &CharPoly) -> Result<()> {
    if p.coeffs()
        .iter()
        .any(|c| !c.re.is_finite() || !c.im.is_finite())
    {
        return Err(Error::Numerical(
            "characteristic polynomial has a non-finite coefficient".into(),
        ));
    }
    Ok(())
}

/// Number of exactly zero low-order coefficients: s^zeros divides P.
fn zero_roots(p: &CharPoly) -> usize {
    p.c[..p.degree]
        .iter()
        .take_while(|c| c.re == 0.0 && c.im == 0.0)
        .count()
}

fn finish(p: &CharPoly, mut out: Roots, m: usize) -> Result<Roots> {
    let mut worst = 0.0f64;
    for s in out.s[..m].iter() {
        worst = worst.max(p.relative_residual(*s));
    }
    out.max_residual = worst;
    if !(worst <= RESIDUAL_TOL) {
        return Err(Error::Numerical(format!(
            "root residual {worst:.3e} above {RESIDUAL_TOL:e}"
        )));
    }
    Ok(out)
}

/// Aberth-Ehrlich iteration (Gauss-Seidel form) from the Newton-polygon start.
pub fn roots_aberth(p: &CharPoly) -> Result<Roots> {
    check_finite(p)?;
    let n = p.degree;
    let mut out = Roots {
        s: [C64::new(0.0, 0.0); MAX_DEGREE],
        n,
        max_residual: 0.0,
    };
    let zeros = zero_roots(p);
    let m = n - zeros;
    if m == 0 {
        return Ok(out);
    }
    // the reduced polynomial q(s) = P(s)/s^zeros
    let q = CharPoly {
        c: {
            let mut c = [C64::new(0.0, 0.0); MAX_DEGREE + 1];
            c[..=m].copy_from_slice(&p.c[zeros..=n]);
            c
        },
        degree: m,
    };
    let z = &mut out.s[..m];
    newton_polygon_start(&q, z);
    let mut done = [false; MAX_DEGREE];
    for _ in 0..ABERTH_MAX_ITER {
        let mut all_done = true;
        for i in 0..m {
            if done[i] {
                continue;
            }
            let (pv, dp) = q.eval_with_derivative(z[i]);
            let scale = q.scale(z[i]);
            if pv.norm() <= 4.0 * f64::EPSILON * scale {
                done[i] = true;
                continue;
            }
            all_done = false;
            let ratio = pv / dp;
            let mut sum = C64::new(0.0, 0.0);
            for (k, zk) in z.iter().enumerate() {
                if k != i {
                    sum += (z[i] - zk).inv();
                }
            }
            let step = ratio / (C64::new(1.0, 0.0) - ratio * sum);
            if !(step.re.is_finite() && step.im.is_finite()) {
                return Err(Error::Numerical("Aberth step not finite".into()));
            }
            z[i] -= step;
            if step.norm() <= f64::EPSILON * z[i].norm() {
                done[i] = true;
            }
        }
        if all_done {
            break;
        }
    }
    if !done[..m].iter().all(|&d| d) {
        return Err(Error::Numerical("Aberth iteration did not converge".into()));
    }
    finish(p, out, m)
}

const ABERTH_MAX_ITER: usize = 60;

/// Bini's starting points: for each edge of the upper convex hull of
/// (k, log|c_k|), as many points as the edge is long, on a circle of the radius the
/// edge's slope gives.
fn newton_polygon_start(q: &CharPoly, z: &mut [C64]) {
    let m = q.degree;
    let logs: Vec<f64> = (0..=m)
        .map(|k| {
            let a = q.c[k].norm();
            if a > 0.0 {
                a.ln()
            } else {
                f64::NEG_INFINITY
            }
        })
        .collect();
    // upper hull by a monotone chain over k = 0..m
    let mut hull: Vec<usize> = Vec::with_capacity(m + 1);
    for k in 0..=m {
        if logs[k] == f64::NEG_INFINITY {
            continue;
        }
        while hull.len() >= 2 {
            let (a, b) = (hull[hull.len() - 2], hull[hull.len() - 1]);
            // remove b if it lies on or below the segment a-k
            let cross = (b - a) as f64 * (logs[k] - logs[a]) - (k - a) as f64 * (logs[b] - logs[a]);
            if cross >= 0.0 {
                hull.pop();
            } else {
                break;
            }
        }
        hull.push(k);
    }
    let mut idx = 0;
    let two_pi = 2.0 * std::f64::consts::PI;
    for w in hull.windows(2) {
        let (a, b) = (w[0], w[1]);
        let cnt = b - a;
        let u = ((logs[a] - logs[b]) / cnt as f64).exp();
        for j in 0..cnt {
            // the golden angle keeps points of edges with equal radii apart
            let theta = two_pi * j as f64 / cnt as f64 + 2.399_963_229_728_653 * idx as f64 + 0.7;
            z[idx] = C64::from_polar(u, theta);
            idx += 1;
        }
    }
}

/// Companion-matrix eigenvalues by complex Schur, then polishing.
pub fn roots_schur(p: &CharPoly) -> Result<Roots> {
    let n = p.degree;
    let mut out = Roots {
        s: [C64::new(0.0, 0.0); MAX_DEGREE],
        n,
        max_residual: 0.0,
    };
    check_finite(p)?;
    // Zero roots factor out exactly (s^zeros | P when the low coefficients vanish).
    let zeros = zero_roots(p);
    let m = n - zeros;
    if m > 0 {
        let lead = p.c[n];
        // Scale s = sigma t so that the roots of the reduced polynomial have unit
        // geometric mean: keeps the companion matrix entries near 1.
        let sigma = (p.c[zeros].norm() / lead.norm()).powf(1.0 / m as f64);
        let sigma = if sigma.is_finite() && sigma > 0.0 {
            sigma
        } else {
            1.0
        };
        let mut d = [C64::new(0.0, 0.0); MAX_DEGREE + 1];
        let mut pw = 1.0;
        for k in 0..=m {
            d[k] = p.c[zeros + k] * pw;
            pw *= sigma;
        }
        let lead_scaled = d[m];
        for dk in d.iter_mut().take(m + 1) {
            *dk /= lead_scaled;
        }
        let eig = companion_eigenvalues(&d[..=m])?;
        for (i, e) in eig.iter().enumerate() {
            out.s[i] = e * sigma;
        }
        polish(p, &mut out.s[..m]);
    }
    // the roots at zero stay exactly zero
    finish(p, out, m)
}

/// Eigenvalues of the companion matrix of the monic polynomial `d` (ascending).
fn companion_eigenvalues(d: &[C64]) -> Result<Vec<C64>> {
    let m = d.len() - 1;
    let fill = |i: usize, j: usize| -> C64 {
        // last column holds -d_0 .. -d_{m-1}; ones on the sub-diagonal
        if j == m - 1 {
            -d[i]
        } else if i == j + 1 {
            Complex::new(1.0, 0.0)
        } else {
            Complex::new(0.0, 0.0)
        }
    };
    let fail = || Error::Numerical("complex Schur iteration did not converge".into());
    let eps = f64::EPSILON;
    match m {
        1 => Ok(vec![-d[0]]),
        4 => {
            let a = Matrix4::from_fn(fill);
            let ev = Schur::try_new(a, eps, SCHUR_MAX_ITER)
                .and_then(|s| s.eigenvalues())
                .ok_or_else(fail)?;
            Ok(ev.iter().copied().collect())
        }
        6 => {
            let a = Matrix6::from_fn(fill);
            let ev = Schur::try_new(a, eps, SCHUR_MAX_ITER)
                .and_then(|s| s.eigenvalues())
                .ok_or_else(fail)?;
            Ok(ev.iter().copied().collect())
        }
        _ => {
            let a = DMatrix::from_fn(m, m, fill);
            let ev = Schur::try_new(a, eps, SCHUR_MAX_ITER)
                .and_then(|s| s.eigenvalues())
                .ok_or_else(fail)?;
            Ok(ev.iter().copied().collect())
        }
    }
}

/// Aberth-corrected Newton steps on all roots together, each step kept only where
/// it lowers that root's residual. Converges quadratically from the Schur values and
/// does not let two roots collapse onto one.
fn polish(p: &CharPoly, s: &mut [C64]) {
    let m = s.len();
    for _ in 0..4 {
        let mut moved = false;
        for i in 0..m {
            let (pv, dp) = p.eval_with_derivative(s[i]);
            if pv.re == 0.0 && pv.im == 0.0 {
                continue;
            }
            if dp.re == 0.0 && dp.im == 0.0 {
                continue;
            }
            let ratio = pv / dp;
            let mut sum = C64::new(0.0, 0.0);
            for (k, sk) in s.iter().enumerate() {
                if k != i {
                    let diff = s[i] - sk;
                    if diff.re != 0.0 || diff.im != 0.0 {
                        sum += diff.inv();
                    }
                }
            }
            let step = ratio / (C64::new(1.0, 0.0) - ratio * sum);
            let cand = s[i] - step;
            if !(cand.re.is_finite() && cand.im.is_finite()) {
                continue;
            }
            let before = pv.norm() / p.scale(s[i]);
            let after = p.relative_residual(cand);
            if after < before {
                if step.norm() > 1e-15 * s[i].norm() {
                    moved = true;
                }
                s[i] = cand;
            }
        }
        if !moved {
            break;
        }
    }
}
