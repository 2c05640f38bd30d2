//! Every eigenvalue of a state matrix in f64: diagonal balancing (powers of two,
//! exact), the Schur decomposition (real for real matrices, complex otherwise), and a
//! residual check of the decomposition; eigenvectors as the null vector of A - s I.

use super::C64;
use crate::error::{Error, Result};
use nalgebra::{ComplexField, DMatrix, DVector, Schur};

/// Largest accepted relative residual ||A - Q T Q*|| / ||A|| of a Schur decomposition.
pub const SCHUR_TOL: f64 = 1e-11;

/// Balances A in place (Parlett-Reinsch with powers of two): D^-1 A D has the
/// same eigenvalues exactly and rows and columns of similar norm. Returns D.
pub fn balance<T: ComplexField<RealField = f64> + Copy>(a: &mut DMatrix<T>) -> DVector<f64> {
    let n = a.nrows();
    let mut d = DVector::from_element(n, 1.0);
    let mut done = false;
    // a bounded number of sweeps (each scales by powers of two; 64 is ample)
    let mut sweeps = 0;
    while !done && sweeps < 64 {
        sweeps += 1;
        done = true;
        for i in 0..n {
            let (mut c, mut r) = (0.0, 0.0);
            for j in 0..n {
                if j != i {
                    c += a[(j, i)].modulus();
                    r += a[(i, j)].modulus();
                }
            }
            if c == 0.0 || r == 0.0 || !c.is_finite() || !r.is_finite() {
                continue;
            }
            let s = c + r;
            let mut f = 1.0;
            let (mut cc, mut rr) = (c, r);
            while cc < rr / 2.0 {
                cc *= 2.0;
                rr /= 2.0;
                f *= 2.0;
            }
            while cc >= rr * 2.0 {
                cc /= 2.0;
                rr *= 2.0;
                f /= 2.0;
            }
            if (cc + rr) < 0.95 * s {
                done = false;
                d[i] *= f;
                for j in 0..n {
                    a[(i, j)] = a[(i, j)].unscale(f);
                    a[(j, i)] = a[(j, i)].scale(f);
                }
            }
        }
    }
    d
}

fn schur_checked<T: ComplexField<RealField = f64> + Copy>(
    a: &DMatrix<T>,
    what: &str,
) -> Result<Schur<T, nalgebra::Dyn>> {
    let n = a.nrows();
    if a.iter().any(|x| !x.is_finite()) {
        return Err(Error::Numerical(format!(
            "{what}: the state matrix has non-finite entries (an overflow: check the magnitudes in the vehicle file)"
        )));
    }
    let mut balanced = a.clone();
    balance(&mut balanced);
    // nalgebra's QR iteration (no balancing of its own) sometimes stalls on one
    // form of a matrix and not on the other: try both, then a looser deflation
    // threshold; the residual check below decides whether the answer is kept
    let tries = [
        (&balanced, f64::EPSILON),
        (a, f64::EPSILON),
        (&balanced, 64.0 * f64::EPSILON),
        (a, 64.0 * f64::EPSILON),
    ];
    for (m, eps) in tries {
        let Some(schur) = Schur::try_new(m.clone(), eps, 1000 * n.max(10)) else {
            continue;
        };
        let (q, t) = schur.clone().unpack();
        let norm = m.norm().max(f64::MIN_POSITIVE);
        let residual = (m - &q * &t * q.adjoint()).norm() / norm;
        if residual <= SCHUR_TOL {
            return Ok(schur);
        }
    }
    Err(Error::Numerical(format!(
        "{what}: no Schur decomposition with relative residual below {SCHUR_TOL:.0e} (balanced and unbalanced)"
    )))
}

/// All eigenvalues of a real matrix; conjugate pairs exact, real ones with Im = 0.
///
/// By nalgebra's Schur decomposition with its residual check; where that does not
/// converge (its shifts can stall on a tight cluster, such as the four nearly equal
/// creep modes of the bogie vehicle's wheelsets at low speed), by
/// [`qr_eigenvalues_checked`].
pub fn real_eigenvalues(a: &DMatrix<f64>, what: &str) -> Result<Vec<C64>> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    match schur_checked(a, what) {
        Ok(s) => Ok(s.complex_eigenvalues().iter().copied().collect()),
        // a non-finite matrix (an overflow) has no fallback: its error stands
        Err(e) if a.iter().any(|x| !x.is_finite()) => Err(e),
        Err(e) => qr_eigenvalues_checked(a).map_err(|why| {
            // one "numerical failure: " prefix, on the whole message
            let first = match e {
                Error::Numerical(m) => m,
                other => other.to_string(),
            };
            Error::Numerical(format!("{first}; the fallback by Francis QR: {why}"))
        }),
    }
}

/// Every eigenvalue of a real matrix by the general kernel's f64 path (balancing,
/// Hessenberg reduction, Francis double-shift QR with EISPACK's exceptional
/// shifts), each checked by its backward error: the least singular value of
/// A - s I (nalgebra's SVD, another algorithm) at most [`SCHUR_TOL`] ||A||, and
/// their sum against the trace of A. The fallback of [`real_eigenvalues`]; Err
/// says which check failed.
pub fn qr_eigenvalues_checked(a: &DMatrix<f64>) -> std::result::Result<Vec<C64>, String> {
    let n = a.nrows();
    let most = 2 * super::file::MAX_DOF;
    if n > most {
        return Err(format!("{n} states, more than the {most} it takes"));
    }
    let rows: Vec<f64> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| a[(i, j)])
        .collect();
    let ev = super::kernel::eigenvalues_any(&rows, n).ok_or("did not converge")?;
    let norm = a.norm().max(f64::MIN_POSITIVE);
    let ac = a.map(|x| C64::new(x, 0.0));
    let mut out = Vec::with_capacity(n);
    let mut sum = 0.0;
    for (re, im) in ev {
        let s = C64::new(re, im);
        if !(re.is_finite() && im.is_finite()) {
            return Err(format!("a non-finite eigenvalue {s}"));
        }
        let shifted = &ac - DMatrix::<C64>::identity(n, n) * s;
        // bounded iterations (nalgebra's plain SVD may iterate forever), unordered
        // (the ordered form panics on a NaN singular value)
        let sv = if shifted.iter().all(|x| x.is_finite()) {
            shifted.try_svd_unordered(false, false, f64::EPSILON, 100 * n.max(10))
        } else {
            None
        };
        let Some(sv) = sv else {
            return Err(format!("no singular values of A - s I at s = {s}"));
        };
        let least = sv
            .singular_values
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        if !(least <= SCHUR_TOL * norm) {
            return Err(format!(
                "eigenvalue {s}: backward error {:.1e} above {SCHUR_TOL:.0e}",
                least / norm
            ));
        }
        sum += re;
        out.push(s);
    }
    let trace = a.trace();
    if (sum - trace).abs() > SCHUR_TOL * n as f64 * norm {
        return Err(format!(
            "the eigenvalues sum to {sum:e}, the trace is {trace:e}"
        ));
    }
    Ok(out)
}

/// All eigenvalues of a complex matrix.
pub fn complex_eigenvalues(a: &DMatrix<C64>, what: &str) -> Result<Vec<C64>> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    let (_, t) = schur_checked(a, what)?.unpack();
    Ok((0..t.nrows()).map(|i| t[(i, i)]).collect())
}

/// The eigenvector of A for the eigenvalue s (right singular vector of A - s I of
/// the least singular value) and its relative residual ||(A - s I) x|| / ||A||.
pub fn eigenvector(a: &DMatrix<C64>, s: C64) -> (DVector<C64>, f64) {
    let n = a.nrows();
    let shifted = a - DMatrix::<C64>::identity(n, n) * s;
    let svd = shifted.clone().svd(false, true);
    let vt = svd.v_t.expect("computed");
    let k = (0..n)
        .min_by(|&i, &j| svd.singular_values[i].total_cmp(&svd.singular_values[j]))
        .unwrap_or(0);
    let x: DVector<C64> = vt.row(k).adjoint();
    let residual = (&shifted * &x).norm() / (a.norm() * x.norm()).max(f64::MIN_POSITIVE);
    (x, residual)
}
