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
pub fn real_eigenvalues(a: &DMatrix<f64>, what: &str) -> Result<Vec<C64>> {
    if a.nrows() == 0 {
        return Ok(Vec::new());
    }
    let s = schur_checked(a, what)?;
    Ok(s.complex_eigenvalues().iter().copied().collect())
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
