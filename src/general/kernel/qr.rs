//! The eigenvalue steps of the kernel (§"Eigenvalues"): balancing, Frobenius norm,
//! Hessenberg reduction and Francis double-shift QR (EISPACK `balanc`/`elmhes`/`hqr`).

use super::{MAX_ITS, MAX_STATES};
use crate::cpu::real::Real;

/// Diagonal balancing by powers of two (EISPACK `balanc`, exact similarity;
/// §"Eigenvalues"); at most 64 sweeps (shader: `balance`). `a` has the
/// kernel's leading dimension [`MAX_STATES`].
#[inline(always)]
pub fn balance<T: Real>(a: &mut [T], s: usize) {
    balance_lda::<T, MAX_STATES>(a, s)
}

/// [`balance`] of an s x s matrix stored with leading dimension `LDA`.
pub fn balance_lda<T: Real, const LDA: usize>(a: &mut [T], s: usize) {
    let lda = LDA;
    let two = T::from_f64(2.0);
    let four = T::from_f64(4.0);
    for _sweep in 0..64 {
        let mut done = true;
        for i in 0..s {
            let (mut c, mut r) = (T::ZERO, T::ZERO);
            for j in 0..s {
                if j != i {
                    c += a[j * lda + i].abs();
                    r += a[i * lda + j].abs();
                }
            }
            if !(c > T::ZERO && r > T::ZERO) {
                continue;
            }
            let total = c + r;
            let mut f = T::ONE;
            let mut g = r / two;
            let mut guard = 0;
            while c < g && guard < 200 {
                f = f * two;
                c = c * four;
                guard += 1;
            }
            g = r * two;
            while c > g && guard < 400 {
                f = f / two;
                c = c / four;
                guard += 1;
            }
            if (c + r) / f < T::from_f64(0.95) * total {
                done = false;
                let gi = T::ONE / f;
                for j in 0..s {
                    a[i * lda + j] = a[i * lda + j] * gi;
                }
                for j in 0..s {
                    a[j * lda + i] = a[j * lda + i] * f;
                }
            }
        }
        if done {
            break;
        }
    }
}

/// Frobenius norm (shader: `frobenius`).
pub fn frobenius<T: Real>(a: &[T], s: usize) -> T {
    let mut sum = T::ZERO;
    for i in 0..s {
        for j in 0..s {
            let x = a[i * MAX_STATES + j];
            sum += x * x;
        }
    }
    sum.sqrt()
}

/// Reduction to upper Hessenberg form by stabilised elementary similarity
/// transformations (EISPACK `elmhes`); the entries below the subdiagonal are set to 0
/// (shader: `hessenberg`).
#[inline(always)]
pub fn hessenberg<T: Real>(a: &mut [T], s: usize) {
    hessenberg_lda::<T, MAX_STATES>(a, s)
}

/// [`hessenberg`] of an s x s matrix stored with leading dimension `LDA`.
pub fn hessenberg_lda<T: Real, const LDA: usize>(a: &mut [T], s: usize) {
    let lda = LDA;
    for m in 1..s.saturating_sub(1) {
        let mut x = T::ZERO;
        let mut i = m;
        for j in m..s {
            if a[j * lda + m - 1].abs() > x.abs() {
                x = a[j * lda + m - 1];
                i = j;
            }
        }
        if i != m {
            for j in m - 1..s {
                a.swap(i * lda + j, m * lda + j);
            }
            for j in 0..s {
                a.swap(j * lda + i, j * lda + m);
            }
        }
        if x != T::ZERO {
            for i in m + 1..s {
                let mut y = a[i * lda + m - 1];
                if y != T::ZERO {
                    y = y / x;
                    a[i * lda + m - 1] = T::ZERO;
                    for j in m..s {
                        let am = a[m * lda + j];
                        a[i * lda + j] -= y * am;
                    }
                    for j in 0..s {
                        let ai = a[j * lda + i];
                        a[j * lda + m] += y * ai;
                    }
                }
            }
        }
    }
}

#[inline(always)]
fn sign<T: Real>(a: T, b: T) -> T {
    if b >= T::ZERO {
        a.abs()
    } else {
        -a.abs()
    }
}

/// All eigenvalues of an upper Hessenberg matrix by the Francis double-shift QR
/// iteration (EISPACK `hqr`, as in Numerical Recipes §11.6), into wr + i wi; a
/// conjugate pair has wi of both signs. False where an eigenvalue did not converge
/// in [`MAX_ITS`] iterations (shader: `hqr`).
#[inline(always)]
pub fn hqr<T: Real>(a: &mut [T], s: usize, wr: &mut [T], wi: &mut [T]) -> bool {
    hqr_lda::<T, MAX_STATES>(a, s, wr, wi)
}

/// [`hqr`] of an s x s matrix stored with leading dimension `LDA`.
pub fn hqr_lda<T: Real, const LDA: usize>(
    a: &mut [T],
    s: usize,
    wr: &mut [T],
    wi: &mut [T],
) -> bool {
    let lda = LDA;
    let idx = |i: usize, j: usize| i * lda + j;
    let eps = T::EPSILON;
    let mut anorm = T::ZERO;
    for i in 0..s {
        for j in i.saturating_sub(1)..s {
            anorm += a[idx(i, j)].abs();
        }
    }
    // nn: the last row of the active block (+1 so that 0 means done)
    let mut nn = s as isize - 1;
    let mut t = T::ZERO;
    let half = T::from_f64(0.5);
    while nn >= 0 {
        let mut its = 0;
        loop {
            // look for a single small subdiagonal element
            let mut l = nn;
            while l >= 1 {
                let lu = l as usize;
                let mut sc = a[idx(lu - 1, lu - 1)].abs() + a[idx(lu, lu)].abs();
                if sc == T::ZERO {
                    sc = anorm;
                }
                if a[idx(lu, lu - 1)].abs() <= eps * sc {
                    a[idx(lu, lu - 1)] = T::ZERO;
                    break;
                }
                l -= 1;
            }
            let nu = nn as usize;
            let mut x = a[idx(nu, nu)];
            if l == nn {
                // one root
                wr[nu] = x + t;
                wi[nu] = T::ZERO;
                nn -= 1;
                break;
            }
            let mut y = a[idx(nu - 1, nu - 1)];
            let mut w = a[idx(nu, nu - 1)] * a[idx(nu - 1, nu)];
            if l == nn - 1 {
                // two roots
                let p = half * (y - x);
                let q = p * p + w;
                let mut z = q.abs().sqrt();
                x += t;
                if q >= T::ZERO {
                    z = p + sign(z, p);
                    wr[nu - 1] = x + z;
                    wr[nu] = x + z;
                    if z != T::ZERO {
                        wr[nu] = x - w / z;
                    }
                    wi[nu - 1] = T::ZERO;
                    wi[nu] = T::ZERO;
                } else {
                    wr[nu - 1] = x + p;
                    wr[nu] = x + p;
                    wi[nu - 1] = -z;
                    wi[nu] = z;
                }
                nn -= 2;
                break;
            }
            if its == MAX_ITS {
                return false;
            }
            if its == 10 || its == 20 {
                // exceptional shift
                t += x;
                for i in 0..=nu {
                    a[idx(i, i)] -= x;
                }
                let sc = a[idx(nu, nu - 1)].abs() + a[idx(nu - 1, nu - 2)].abs();
                x = T::from_f64(0.75) * sc;
                y = x;
                w = T::from_f64(-0.4375) * sc * sc;
            }
            its += 1;
            let lu = l as usize;
            // look for two consecutive small subdiagonal elements
            let mut m = nu - 2;
            let (mut p, mut q, mut r);
            loop {
                let z = a[idx(m, m)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / a[idx(m + 1, m)] + a[idx(m, m + 1)];
                q = a[idx(m + 1, m + 1)] - z - rr - ss;
                r = a[idx(m + 2, m + 1)];
                let sc = p.abs() + q.abs() + r.abs();
                p = p / sc;
                q = q / sc;
                r = r / sc;
                if m == lu {
                    break;
                }
                let u = a[idx(m, m - 1)].abs() * (q.abs() + r.abs());
                let v =
                    p.abs() * (a[idx(m - 1, m - 1)].abs() + z.abs() + a[idx(m + 1, m + 1)].abs());
                if u <= eps * v {
                    break;
                }
                m -= 1;
            }
            for i in m + 2..=nu {
                a[idx(i, i - 2)] = T::ZERO;
                if i != m + 2 {
                    a[idx(i, i - 3)] = T::ZERO;
                }
            }
            // double QR step on rows l..nn and columns m..nn
            let mut k = m;
            while k < nu {
                if k != m {
                    p = a[idx(k, k - 1)];
                    q = a[idx(k + 1, k - 1)];
                    r = T::ZERO;
                    if k != nu - 1 {
                        r = a[idx(k + 2, k - 1)];
                    }
                    x = p.abs() + q.abs() + r.abs();
                    if x != T::ZERO {
                        p = p / x;
                        q = q / x;
                        r = r / x;
                    }
                }
                let sv = sign((p * p + q * q + r * r).sqrt(), p);
                if sv != T::ZERO {
                    if k == m {
                        if l as usize != m {
                            a[idx(k, k - 1)] = -a[idx(k, k - 1)];
                        }
                    } else {
                        a[idx(k, k - 1)] = -(sv * x);
                    }
                    p += sv;
                    x = p / sv;
                    y = q / sv;
                    let z = r / sv;
                    q = q / p;
                    r = r / p;
                    for j in k..=nu {
                        let mut pp = a[idx(k, j)] + q * a[idx(k + 1, j)];
                        if k != nu - 1 {
                            pp += r * a[idx(k + 2, j)];
                            a[idx(k + 2, j)] -= pp * z;
                        }
                        a[idx(k + 1, j)] -= pp * y;
                        a[idx(k, j)] -= pp * x;
                    }
                    let mmin = if nu < k + 3 { nu } else { k + 3 };
                    for i in lu..=mmin {
                        let mut pp = x * a[idx(i, k)] + y * a[idx(i, k + 1)];
                        if k != nu - 1 {
                            pp += z * a[idx(i, k + 2)];
                            a[idx(i, k + 2)] -= pp * r;
                        }
                        a[idx(i, k + 1)] -= pp * q;
                        a[idx(i, k)] -= pp;
                    }
                }
                k += 1;
            }
        }
    }
    true
}
