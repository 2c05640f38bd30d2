//! The scalar `classify`'s rules per lane, and the warm step (Newton, Vieta,
//! snap, classification) of a block of lanes.

use super::*;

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
// lane loops index several lane vectors by `l` (and `k`) in step: kept as index
// loops, the form LLVM vectorises over the lanes
#[allow(clippy::too_many_arguments, clippy::needless_range_loop)]
fn classify_lanes<T: Lane, const L: usize, const M: usize>(
    pts: &Lanes<T, L>,
    zeros: &[usize; L],
    dr: &[V<T, L>; MAXD + 1],
    di: &[V<T, L>; MAXD + 1],
    zr: &[V<T, L>; MAXD],
    zi: &[V<T, L>; MAXD],
    mask: [bool; L],
    out: &mut [V<T, L>; OUT_WIDTH],
) -> [bool; L] {
    // masks and root indices of the values' width (see `Lane`), every rule a
    // vector operation: no branch per lane, no gather of a lane's root
    let none = T::YES;
    let real_tol = if T::EPSILON.to_f64() > 1e-10 {
        T::from_f64(1e-4)
    } else {
        T::from_f64(1e-9)
    };
    let off = T::from_f64(OFF_AXIS);
    let absent = T::from_f64(ABSENT);
    let half_c = T::from_f64(0.5);
    let mut fast: [T::B; L] = std::array::from_fn(|l| mk::<T>(mask[l]));
    let mut real_poly = [T::NO; L];
    for l in 0..L {
        real_poly[l] = mk::<T>((pts.g[l] == T::ZERO) | (pts.eps2[l] == T::ZERO));
    }
    // the roots as classify sees them (numerically real roots of a real
    // polynomial made real), which to keep, and the lanes with near-real roots
    let mut sr = [[T::ZERO; L]; M];
    let mut si = [[T::ZERO; L]; M];
    let mut keep = [[T::NO; L]; M];
    // a block of complex polynomials at positive conicity (hysteretic damping,
    // the usual case) snaps no root and sends no lane to the scalar classify
    // for a near-real root: the general rules below then reduce to keep = Im
    // s > 0, the same values
    let mut any_real = T::NO;
    let mut any_not_positive = T::NO;
    for l in 0..L {
        any_real = any_real | real_poly[l];
        any_not_positive = any_not_positive | !mk::<T>(pts.alpha[l] > T::ZERO);
    }
    if !is::<T>(any_real) && !is::<T>(any_not_positive) {
        unroll!(i < M => {
            for l in 0..L {
                sr[i][l] = zr[i][l];
                si[i][l] = zi[i][l];
                keep[i][l] = mk::<T>(zi[i][l] > T::ZERO);
            }
        });
    } else {
        unroll!(i < M => {
            for l in 0..L {
                let (a, b) = (zr[i][l], zi[i][l]);
                let n1 = a.abs() + b.abs();
                let rp = real_poly[l];
                let snap = rp & mk::<T>(b.abs() <= real_tol * n1);
                let bb = sel::<T>(snap, T::ZERO, b);
                sr[i][l] = a;
                si[i][l] = bb;
                keep[i][l] = (rp & mk::<T>(bb >= T::ZERO)) | (!rp & mk::<T>(bb > T::ZERO));
                let near = mk::<T>(b.abs() <= off * n1);
                let alpha = mk::<T>(pts.alpha[l] > T::ZERO);
                fast[l] = fast[l] & ((rp & (snap | !near)) | (!rp & (!near | alpha)));
            }
        });
    }
    // the zero-frequency rule (`classify`, `static_divergence`): a complex
    // polynomial whose real parts (P0's coefficients) change sign may have a
    // static divergence, found by a cold Aberth on P0: those lanes go to the
    // scalar `classify` (alpha < 0; alpha >= 0 has no sign change and stays here)
    let mut neg = [T::NO; L];
    let mut pos = [T::NO; L];
    for k in 0..=M {
        for l in 0..L {
            neg[l] = neg[l] | mk::<T>(dr[k][l] < T::ZERO);
            pos[l] = pos[l] | mk::<T>(dr[k][l] > T::ZERO);
        }
    }
    for l in 0..L {
        fast[l] = fast[l] & (real_poly[l] | !(neg[l] & pos[l]));
    }
    let mut max_g = [absent; L];
    let mut max_f = [T::ZERO; L];
    let mut top = [none; L];
    // the best two constituents: index, obliquity and root
    let mut best = [[none; L]; 2];
    let mut best_o = [[T::ONE; L]; 2];
    let mut best_r = [[T::ONE; L]; 2];
    let mut best_i = [[T::ZERO; L]; 2];
    for l in 0..L {
        // an exact zero root: a static mode of growth 0 for any g, as in `classify`
        max_g[l] = if zeros[l] > 0 { T::ZERO } else { absent };
    }
    unroll!(i < M => {
        let ii = T::idx(i);
        for l in 0..L {
            let (a, b) = (sr[i][l], si[i][l]);
            let k = keep[i][l];
            let up = k & mk::<T>(a > max_g[l]);
            max_g[l] = sel::<T>(up, a, max_g[l]);
            max_f[l] = sel::<T>(up, b, max_f[l]);
            top[l] = seli::<T>(up, ii, top[l]);
            let cand = k & mk::<T>(b != T::ZERO);
            let r2 = a * a + b * b;
            let o = if r2 == T::ZERO { T::ONE } else { a * a / r2 };
            let first = cand & (mk::<T>(best[0][l] == none) | mk::<T>(o < best_o[0][l]));
            let second =
                cand & !first & (mk::<T>(best[1][l] == none) | mk::<T>(o < best_o[1][l]));
            best[1][l] = seli::<T>(first, best[0][l], seli::<T>(second, ii, best[1][l]));
            best_o[1][l] = sel::<T>(first, best_o[0][l], sel::<T>(second, o, best_o[1][l]));
            best_r[1][l] = sel::<T>(first, best_r[0][l], sel::<T>(second, a, best_r[1][l]));
            best_i[1][l] = sel::<T>(first, best_i[0][l], sel::<T>(second, b, best_i[1][l]));
            best[0][l] = seli::<T>(first, ii, best[0][l]);
            best_o[0][l] = sel::<T>(first, o, best_o[0][l]);
            best_r[0][l] = sel::<T>(first, a, best_r[0][l]);
            best_i[0][l] = sel::<T>(first, b, best_i[0][l]);
        }
    });
    let mut body = [absent; L];
    let mut wheel = [absent; L];
    let mut settled = [T::YES; L];
    let gamma = T::from_f64(16.0 * M as f64) * T::EPSILON;
    // |c_k| of the sign checks' bound, the same for the three roots
    let mut asum = [[T::ZERO; L]; MAXD + 1];
    for k in 0..=M {
        for l in 0..L {
            asum[k][l] = dr[k][l].abs() + di[k][l].abs();
        }
    }
    // the roots whose signs are reported: the two constituents and the top (its
    // root is (max_g, max_f), the values taken with its index)
    for q in 0..3 {
        let mut cr = [T::ONE; L];
        let mut ci = [T::ZERO; L];
        let mut valid = [T::NO; L];
        for l in 0..L {
            let i = if q < 2 { best[q][l] } else { top[l] };
            let some = mk::<T>(i != none);
            let dup = if q == 2 {
                mk::<T>(i == best[0][l]) | mk::<T>(i == best[1][l])
            } else {
                T::NO
            };
            valid[l] = some & !dup;
            let (vr, vi) = if q < 2 {
                (best_r[q][l], best_i[q][l])
            } else {
                (max_g[l], max_f[l])
            };
            cr[l] = sel::<T>(some, vr, T::ONE);
            ci[l] = sel::<T>(some, vi, T::ZERO);
            if q < 2 {
                // K(s) = eps2 (1 + i g) + eta s at this root
                let half = pts.rho_b[l] * half_c;
                let (eps2, eta) = (pts.eps2[l], pts.eta[l]);
                let kr = eps2 + cr[l] * eta;
                let ki = eps2 * pts.g[l] + ci[l] * eta;
                let s2r = cr[l] * cr[l] - ci[l] * ci[l];
                let s2i = cr[l] * ci[l] + ci[l] * cr[l];
                let ckr = s2r * half + kr;
                let cki = s2i * half + ki;
                let is_body = mk::<T>(kr * kr + ki * ki >= ckr * ckr + cki * cki);
                body[l] = sel::<T>(some & is_body, body[l].max(cr[l]), body[l]);
                wheel[l] = sel::<T>(some & !is_body, wheel[l].max(cr[l]), wheel[l]);
            }
        }
        // a root reported on no lane (the top one being a constituent on every
        // lane, the usual case) has no sign to check: `settled` reads only the
        // valid lanes
        let mut any = T::NO;
        for l in 0..L {
            any = any | valid[l];
        }
        if !is::<T>(any) {
            continue;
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
            size[l] = asum[M][l];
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
                size[l] = size[l] * rr[l] + asum[k][l];
            }
        }
        for l in 0..L {
            let ok = mk::<T>(cr[l].abs() * (qr[l].abs() + qi[l].abs()) > gamma * size[l]);
            settled[l] = settled[l] & (!valid[l] | ok);
        }
    }
    let failed = T::from_f64(FAILED);
    for l in 0..L {
        let bad = mk::<T>(max_g[l] == absent) | !settled[l];
        // structure of arrays: the march reads each lane's values back one by
        // one (no wide load of narrow stores)
        out[0][l] = sel::<T>(bad, failed, max_g[l]);
        out[1][l] = max_f[l];
        out[2][l] = body[l];
        out[3][l] = wheel[l];
    }
    std::array::from_fn(|l| is::<T>(fast[l]))
}

/// The warm step of the lanes in `run` with `M` roots each: Newton, the Vieta
/// checks, the real-axis snap, the classification. Sets `held` (warm roots
/// accepted, left in tr/ti) and returns the lanes classified into `outs`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn warm<T: Lane, const L: usize, const M: usize, const P: usize>(
    pts: &Lanes<T, L>,
    zeros: &[usize; L],
    dr: &[V<T, L>; MAXD + 1],
    di: &[V<T, L>; MAXD + 1],
    tr: &mut [V<T, L>; MAXD],
    ti: &mut [V<T, L>; MAXD],
    run: [bool; L],
    held: &mut [bool; L],
    outs: &mut [V<T, L>; OUT_WIDTH],
) -> [bool; L] {
    let conv = newton_lanes::<T, L, M, P>(dr, di, tr, ti, run);
    let vieta = vieta_lanes::<T, L, M>(dr, di, tr, ti);
    let tiny = T::EPSILON * T::EPSILON;
    let mut hm = [T::NO; L];
    for l in 0..L {
        held[l] = run[l] & conv[l] & vieta[l];
        hm[l] = mk::<T>(held[l]);
    }
    unroll!(i < M => {
        for l in 0..L {
            // numerically real roots snapped to the real axis
            let snap = hm[l] & mk::<T>(ti[i][l].abs() <= tiny * tr[i][l].abs());
            ti[i][l] = sel::<T>(snap, T::ZERO, ti[i][l]);
        }
    });
    classify_lanes::<T, L, M>(pts, zeros, dr, di, tr, ti, *held, outs)
}
