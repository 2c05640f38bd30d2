//! A block of rows marching along x: the lanes' parameters and coefficients, and
//! the loop that runs warm where it can and cold (the scalar twin's path) where
//! it must.

use super::*;

/// The parameters of the lanes, structure of arrays (the fields of
/// [`Point`]).
#[derive(Clone, Copy)]
pub(super) struct Lanes<T, const L: usize> {
    pub(super) alpha: V<T, L>,
    pub(super) rho_b: V<T, L>,
    pub(super) j: V<T, L>,
    pub(super) mu: V<T, L>,
    pub(super) mu_lat: V<T, L>,
    pub(super) eps2: V<T, L>,
    pub(super) eps2g: V<T, L>,
    pub(super) g: V<T, L>,
    pub(super) kappa: V<T, L>,
    pub(super) eta: V<T, L>,
    pub(super) v: V<T, L>,
}

impl<T: Real, const L: usize> Lanes<T, L> {
    fn new(pts: &[Point<T>; L]) -> Self {
        let f = |get: fn(&Point<T>) -> T| -> V<T, L> { std::array::from_fn(|l| get(&pts[l])) };
        Lanes {
            alpha: f(|p| p.alpha),
            rho_b: f(|p| p.rho_b),
            j: f(|p| p.j),
            mu: f(|p| p.mu),
            mu_lat: f(|p| p.mu_lat),
            eps2: f(|p| p.eps2),
            eps2g: f(|p| p.eps2g),
            g: f(|p| p.g),
            kappa: f(|p| p.kappa),
            eta: f(|p| p.eta),
            v: f(|p| p.v),
        }
    }

    /// [`Point::set`] on every lane.
    #[inline(always)]
    fn set(&mut self, code: u32, value: T) {
        let field = match code {
            P_SPEED => &mut self.v,
            P_EPS2 => &mut self.eps2,
            P_G => &mut self.g,
            P_KAPPA => &mut self.kappa,
            P_EPS2G => &mut self.eps2g,
            P_ALPHA => &mut self.alpha,
            P_ETA => &mut self.eta,
            _ => return,
        };
        *field = [value; L];
    }
}

/// The scalar [`coefficients`] per lane (the same expressions in the same
/// order): real and imaginary parts, ascending.
#[inline(always)]
fn coefficients_lanes<T: Real, const L: usize>(
    p: &Lanes<T, L>,
    cr: &mut [V<T, L>; MAXD + 1],
    ci: &mut [V<T, L>; MAXD + 1],
) {
    let h = T::from_f64(0.5);
    for l in 0..L {
        let w = T::ONE / p.v[l];
        let (mu, mu_lat, kappa, j) = (p.mu[l], p.mu_lat[l], p.kappa[l], p.j[l]);
        let z0 = mu * mu_lat * p.alpha[l];
        let z1 = p.eps2g[l] * mu * w;
        let z2 = p.eps2g[l] * kappa * j + mu * mu_lat * w * w;
        let z3 = kappa * (mu_lat * j + mu) * w;
        let z4 = kappa * kappa * j;
        let half = p.rho_b[l] * h;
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
            z3 + half * mu * w,
            z4 + half * kappa * j,
            T::ZERO,
            T::ZERO,
        ];
        let (eps2, eta) = (p.eps2[l], p.eta[l]);
        let kg = eps2 * p.g[l];
        unroll!(k < { MAXD + 1 } => {
            let mut re = r[k] + eps2 * q[k];
            if k > 0 {
                re += eta * q[k - 1];
            }
            cr[k][l] = re;
            ci[k][l] = kg * q[k];
        });
    }
}

/// One block: rows row0 .. row0 + L of the tile (clipped; missing lanes repeat
/// the last row and are not written), every column.
#[inline(always)]
pub(super) fn block_impl<T: Lane, const L: usize, const P: usize>(
    s: &Setup<T>,
    xs: &[T],
    ys: &[T],
    row0: usize,
    out: &mut [T],
) {
    let nx = s.nx as usize;
    let ny = s.ny as usize;
    let rows = out.len() / (nx * OUT_WIDTH);
    let absent = T::from_f64(ABSENT);
    let failed = [T::from_f64(FAILED), T::ZERO, absent, absent];
    // each lane's parameters
    let mut pts = [s.base; L];
    for (l, p) in pts.iter_mut().enumerate() {
        let row = row0 + l.min(rows - 1);
        let (slot, iy) = (row / ny, row % ny);
        p.rho_b = s.rho_b[slot];
        if s.y_param != P_NONE {
            p.set(s.y_param, ys[iy]);
        }
    }
    let mut pl = Lanes::new(&pts);
    // roots (structure of arrays), the previous point's, the run state
    let mut zr = [[T::ZERO; L]; MAXD];
    let mut zi = [[T::ZERO; L]; MAXD];
    let mut pzr = [[T::ZERO; L]; MAXD];
    let mut pzi = [[T::ZERO; L]; MAXD];
    let mut warm_m = [NO_WARM; L];
    let mut h1 = [T::NO; L];
    let mut h2 = [T::NO; L];
    let mut cr = [[T::ZERO; L]; MAXD + 1];
    let mut ci = [[T::ZERO; L]; MAXD + 1];
    let mut ns = [0usize; L];
    let mut zeros = [0usize; L];
    for ix in 0..nx {
        pl.set(s.x_param, xs[ix]);
        coefficients_lanes(&pl, &mut cr, &mut ci);
        let mut shifted = false;
        let mut full = true;
        for l in 0..L {
            let nz = |k: usize| (cr[k][l] != T::ZERO) | (ci[k][l] != T::ZERO);
            full &= nz(MAXD) & nz(0);
        }
        if full {
            // degree 6 and no zero root on every lane (the usual case)
            ns = [MAXD; L];
            zeros = [0; L];
        }
        for l in 0..L {
            if full {
                break;
            }
            let nz = |k: usize| cr[k][l] != T::ZERO || ci[k][l] != T::ZERO;
            let mut n = MAXD;
            while n > 0 && !nz(n) {
                n -= 1;
            }
            let mut z0 = 0;
            while z0 < n && !nz(z0) {
                z0 += 1;
            }
            ns[l] = n;
            zeros[l] = z0;
            shifted |= z0 > 0;
        }
        // the starting roots: the previous point's, predicted linearly where the
        // two points before held (the scalar twin's `history >= 2`); zr, zi keep
        // the previous point's roots for pzr, pzi
        let mut tr = [[T::ZERO; L]; MAXD];
        let mut ti = [[T::ZERO; L]; MAXD];
        unroll!(i < MAXD => {
            for l in 0..L {
                let pr = zr[i][l] + (zr[i][l] - pzr[i][l]);
                let pi = zi[i][l] + (zi[i][l] - pzi[i][l]);
                tr[i][l] = sel::<T>(h2[l], pr, zr[i][l]);
                ti[i][l] = sel::<T>(h2[l], pi, zi[i][l]);
            }
        });
        // the lanes that run warm together: as many roots as their previous point
        // and as the block's first such lane
        let mut m_block = 0;
        let mut run = [false; L];
        for l in 0..L {
            let m = ns[l] - zeros[l];
            if m > 0 && warm_m[l] == m && (m_block == 0 || m == m_block) {
                m_block = m;
                run[l] = true;
            }
        }
        if m_block != 4 && m_block != 6 {
            // other degrees (exact zero roots, kappa = 0 with a damper) go the
            // scalar way
            m_block = 0;
            run = [false; L];
        }
        let mut held = [false; L];
        let mut fast = [false; L];
        let mut outs = [[T::ZERO; L]; OUT_WIDTH];
        if m_block > 0 {
            let m = m_block;
            let carry = run.iter().any(|&r| !r);
            // the reduced polynomials (exact zero roots divided out), copied only
            // where they differ from the coefficients
            let mut dbuf;
            let (dr, di) = if shifted || carry {
                dbuf = (cr, ci);
                if shifted {
                    unroll!(k < { MAXD + 1 } => {
                        for l in 0..L {
                            let src = (zeros[l] + k).min(MAXD);
                            dbuf.0[k][l] = cr[src][l];
                            dbuf.1[k][l] = ci[src][l];
                        }
                    });
                }
                if carry {
                    // lanes that do not run carry a running lane's values, masked
                    // (their own starting roots are predicted again below)
                    let first = run.iter().position(|&r| r).unwrap_or(0);
                    for l in 0..L {
                        if !run[l] {
                            for k in 0..=MAXD {
                                dbuf.0[k][l] = dbuf.0[k][first];
                                dbuf.1[k][l] = dbuf.1[k][first];
                            }
                            for i in 0..MAXD {
                                tr[i][l] = tr[i][first];
                                ti[i][l] = ti[i][first];
                            }
                        }
                    }
                }
                (&dbuf.0, &dbuf.1)
            } else {
                (&cr, &ci)
            };
            macro_rules! go {
                ($m:literal) => {
                    warm::<T, L, $m, P>(
                        &pl, &zeros, dr, di, &mut tr, &mut ti, run, &mut held, &mut outs,
                    )
                };
            }
            fast = if m == 4 { go!(4) } else { go!(6) };
        }
        let mut okv = [false; L];
        let mut mv = [0usize; L];
        for l in 0..rows.min(L) {
            let o = &mut out[(l * nx + ix) * OUT_WIDTH..(l * nx + ix + 1) * OUT_WIDTH];
            if fast[l] {
                for (w, v) in o.iter_mut().enumerate() {
                    *v = outs[w][l];
                }
                okv[l] = true;
                mv[l] = m_block;
                continue;
            }
            let c: [Cx<T>; MAXD + 1] = std::array::from_fn(|k| Cx::new(cr[k][l], ci[k][l]));
            let (m, ok, z) = if held[l] {
                let z: [Cx<T>; MAXD] = std::array::from_fn(|i| Cx::new(tr[i][l], ti[i][l]));
                (ns[l] - zeros[l], true, z)
            } else {
                // the scalar twin's path: warm alone (another number of roots
                // than the block), else cold, from this lane's starting roots
                let go = is::<T>(h2[l]);
                let mut z: [Cx<T>; MAXD] = std::array::from_fn(|i| {
                    let (a, b) = (zr[i][l], zi[i][l]);
                    if go {
                        Cx::new(a + (a - pzr[i][l]), b + (b - pzi[i][l]))
                    } else {
                        Cx::new(a, b)
                    }
                });
                let w = if run[l] { NO_WARM } else { warm_m[l] };
                let (m, _, ok, h) = point_roots(&c, ns[l], &mut z, w);
                held[l] = h;
                for i in 0..MAXD {
                    tr[i][l] = z[i].re;
                    ti[i][l] = z[i].im;
                }
                (m, ok, z)
            };
            okv[l] = ok;
            mv[l] = m;
            if ok {
                // the lane's point, for the scalar classify only (the lanes'
                // own parameters are `pl`)
                pts[l].set(s.x_param, xs[ix]);
                o.copy_from_slice(&classify(&pts[l], &c, &z, m, zeros[l]));
            } else {
                o.copy_from_slice(&failed);
            }
        }
        // the run state, as the scalar twin keeps it: history >= 1 (h1) and
        // >= 2 (h2), the roots of the last two points that succeeded
        let mut okm = [T::NO; L];
        for l in 0..L {
            okm[l] = mk::<T>(okv[l]);
            h2[l] = okm[l] & mk::<T>(held[l]) & h1[l];
            h1[l] = okm[l];
            warm_m[l] = if okv[l] { mv[l] } else { NO_WARM };
        }
        unroll!(i < MAXD => {
            for l in 0..L {
                pzr[i][l] = sel::<T>(okm[l], zr[i][l], pzr[i][l]);
                pzi[i][l] = sel::<T>(okm[l], zi[i][l], pzi[i][l]);
            }
        });
        zr = tr;
        zi = ti;
    }
}
