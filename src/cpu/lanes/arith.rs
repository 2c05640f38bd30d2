//! Lane arithmetic: Smith's division, the masked lockstep Newton iteration and
//! the Vieta checks, each the scalar twin's operations per lane.

use super::*;

/// Smith's division a / b per lane, the scalar [`Cx::div`]'s two branches as
/// selects, each giving the scalar branch's bits.
#[inline(always)]
fn div_lanes<T: Lane, const L: usize>(
    ar: &V<T, L>,
    ai: &V<T, L>,
    br: &V<T, L>,
    bi: &V<T, L>,
) -> (V<T, L>, V<T, L>) {
    let mut qr = [T::ZERO; L];
    let mut qi = [T::ZERO; L];
    for l in 0..L {
        let c = mk::<T>(br[l].abs() >= bi[l].abs());
        let (a, b) = (sel::<T>(c, br[l], bi[l]), sel::<T>(c, bi[l], br[l]));
        let (u, v) = (sel::<T>(c, ar[l], ai[l]), sel::<T>(c, ai[l], ar[l]));
        let r = b / a;
        let d = a + b * r;
        let ur = u * r;
        qr[l] = (u + v * r) / d;
        // both branches' differences, the scalar branch's selected: same bits
        qi[l] = sel::<T>(c, v - ur, ur - v) / d;
    }
    (qr, qi)
}

/// Masked lockstep Newton on the `M` roots of every lane in `run` (the scalar
/// `newton`'s steps, per lane; the Horner chains of the roots interleaved as
/// there): returns the lanes that converged.
#[inline(always)]
pub(super) fn newton_lanes<T: Lane, const L: usize, const M: usize, const P: usize>(
    dr: &[V<T, L>; MAXD + 1],
    di: &[V<T, L>; MAXD + 1],
    zr: &mut [V<T, L>; MAXD],
    zi: &mut [V<T, L>; MAXD],
    run: [bool; L],
) -> [bool; L] {
    let tol = T::EPSILON.sqrt();
    // masks of the lanes' values' width (see `Lane`): every update below is a
    // vector operation, with no conversion to bytes
    let mut done = [[T::NO; L]; M];
    let mut live: [T::B; L] = std::array::from_fn(|l| mk::<T>(run[l]));
    let mut ok = [T::NO; L];
    // each pass's values, written by the pass and read only by the updates of
    // its roots (a pass left out has its updates left out too: `live` only
    // falls and `done` of its roots is unchanged until their update)
    let mut pr = [[T::ZERO; L]; M];
    let mut pi = [[T::ZERO; L]; M];
    let mut qr = [[T::ZERO; L]; M];
    let mut qi = [[T::ZERO; L]; M];
    for _ in 0..WARM_ITER {
        // passes of h roots each (P, at most half the roots): enough independent
        // chains to hide the latency, few enough to stay in registers
        let h = if P >= M / 2 { M / 2 } else { P };
        for half in 0..M / h {
            // a pass whose roots are done (or not live) on every lane is left out:
            // its steps would all be masked
            let mut need = T::NO;
            for ii in 0..h {
                for l in 0..L {
                    need = need | (live[l] & !done[half * h + ii][l]);
                }
            }
            if !is::<T>(need) {
                continue;
            }
            // the pass's accumulators, local: stored once, after the pass
            let mut hpr = [dr[M]; P];
            let mut hpi = [di[M]; P];
            let mut hqr = [[T::ZERO; L]; P];
            let mut hqi = [[T::ZERO; L]; P];
            for k in (0..M).rev() {
                unroll!(ii < h => {
                    let i = half * h + ii;
                    for l in 0..L {
                        let (a, b) = (zr[i][l], zi[i][l]);
                        let nqr = hqr[ii][l] * a - hqi[ii][l] * b + hpr[ii][l];
                        let nqi = hqr[ii][l] * b + hqi[ii][l] * a + hpi[ii][l];
                        let npr = hpr[ii][l] * a - hpi[ii][l] * b + dr[k][l];
                        let npi = hpr[ii][l] * b + hpi[ii][l] * a + di[k][l];
                        hqr[ii][l] = nqr;
                        hqi[ii][l] = nqi;
                        hpr[ii][l] = npr;
                        hpi[ii][l] = npi;
                    }
                });
            }
            unroll!(ii < h => {
                let i = half * h + ii;
                pr[i] = hpr[ii];
                pi[i] = hpi[ii];
                qr[i] = hqr[ii];
                qi[i] = hqi[ii];
            });
        }
        let mut all = [T::YES; L];
        unroll!(i < M => {
            // a root done (or not live) on every lane is left out: its update
            // would be masked on every lane
            let mut need = T::NO;
            for l in 0..L {
                need = need | (live[l] & !done[i][l]);
            }
            if is::<T>(need) {
                let (sr, si) = div_lanes(&pr[i], &pi[i], &qr[i], &qi[i]);
                for l in 0..L {
                    let upd = live[l] & !done[i][l];
                    let zero = mk::<T>((pr[i][l] == T::ZERO) & (pi[i][l] == T::ZERO));
                    let finite = mk::<T>(sr[l].is_finite() & si[l].is_finite());
                    let nr = zr[i][l] - sr[l];
                    let ni = zi[i][l] - si[l];
                    let small =
                        mk::<T>(sr[l].abs() + si[l].abs() <= tol * (nr.abs() + ni.abs()));
                    let step = upd & !zero & finite;
                    zr[i][l] = sel::<T>(step, nr, zr[i][l]);
                    zi[i][l] = sel::<T>(step, ni, zi[i][l]);
                    let fin = zero | (finite & small);
                    done[i][l] = done[i][l] | (upd & fin);
                    all[l] = all[l] & (!upd | fin);
                    // a step that is not finite fails the lane
                    live[l] = live[l] & !(upd & !zero & !finite);
                }
            }
        });
        let mut any = T::NO;
        for l in 0..L {
            ok[l] = ok[l] | (live[l] & all[l]);
            live[l] = live[l] & !all[l];
            any = any | live[l];
        }
        if !is::<T>(any) {
            break;
        }
    }
    std::array::from_fn(|l| is::<T>(ok[l]))
}

/// The scalar `vieta_ok` per lane: sum and product of the roots against the
/// coefficients.
#[inline(always)]
// written as the scalar `vieta_ok` writes it (sum = sum + root), for a side-by-side read
#[allow(clippy::assign_op_pattern)]
pub(super) fn vieta_lanes<T: Lane, const L: usize, const M: usize>(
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
    // masks of the values' width, no short-circuit (see `Lane`): every lane's
    // test is a vector operation
    let mut ok = [T::NO; L];
    for l in 0..L {
        let (wsr, wsi) = (wsr[l] * minus, wsi[l] * minus);
        if M % 2 == 1 {
            wpr[l] = wpr[l] * minus;
            wpi[l] = wpi[l] * minus;
        }
        let finite = mk::<T>(pr[l].is_finite())
            & mk::<T>(pi[l].is_finite())
            & mk::<T>(wpr[l].is_finite())
            & mk::<T>(wpi[l].is_finite());
        let e_sum = (sr[l] - wsr).abs() + (si[l] - wsi).abs();
        let e_prod = (pr[l] - wpr[l]).abs() + (pi[l] - wpi[l]).abs();
        ok[l] = finite
            & mk::<T>(e_sum <= tol * size[l])
            & mk::<T>(e_prod <= tol * (wpr[l].abs() + wpi[l].abs()));
    }
    std::array::from_fn(|l| is::<T>(ok[l]))
}
