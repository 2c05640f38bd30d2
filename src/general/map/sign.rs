//! `GeneralMap::run_sign`: the stable / unstable classification of every point by
//! the sign kernel ([`crate::general::sign`]), its undecided points recomputed by
//! the full kernel's QR and, where that is not settled either, by the f64 Schur
//! reference.

use super::GeneralMap;
use crate::error::{Error, Result};
use crate::general::analysis::zero_tol;
use crate::general::kernel::{self, Scratch, Tables, MAX_STATES, TOL_FACTOR};
use crate::general::sign::{self, UNDECIDED};
use rayon::prelude::*;

/// Points per interrupt check (rounded to whole lines along the speed axis).
const CHUNK: usize = 1 << 14;

/// The name of the sign engine in [`SignSummary::backend`].
pub const SIGN_ENGINE: &str = "cpu-f64 sign kernel";

/// Outcome of [`GeneralMap::run_sign`].
#[derive(Debug, Clone, PartialEq)]
pub struct SignSummary {
    pub points: usize,
    /// Per point in C order (x fastest): the number of eigenvalues of the real state
    /// matrix with Re s > 0 (a complex pair counts twice; 0: stable).
    pub counts: Vec<u32>,
    /// Points with a count above 0.
    pub unstable: usize,
    pub seconds: f64,
    /// [`SIGN_ENGINE`] or [`super::REFERENCE`] (where the kernel cannot take the map).
    pub backend: String,
    /// Points the sign kernel decided by interpolation along speed / by their own
    /// characteristic polynomial.
    pub interpolated: usize,
    pub per_point: usize,
    /// Points the sign kernel left undecided.
    pub undecided: usize,
    /// Of those, points the f64 Schur reference recomputed (the full kernel's QR
    /// not settled).
    pub reference: usize,
    pub notices: Vec<String>,
}

impl GeneralMap {
    /// The number of eigenvalues with Re s > 0 at one point by the f64 reference
    /// (`analysis::spectrum`), each complex pair twice, with the reference's
    /// zero tolerance (16 eps max |s|, as `analysis::unstable_count`).
    pub fn point_rhp(&self, index: usize) -> Result<u32> {
        let modes = self.spectrum_at(&self.values_at(index))?;
        let tol = zero_tol(&modes);
        Ok(modes
            .iter()
            .filter(|m| m.s.re > tol)
            .map(|m| if m.s.im == 0.0 { 1 } else { 2 })
            .sum())
    }

    /// Every point's stability count (see [`SignSummary::counts`]) by the sign
    /// kernel, undecided points by the full path; the f64 reference alone where
    /// the kernel cannot take the map (loss factors, too many degrees of freedom,
    /// tables too large: one notice).
    pub fn run_sign(&self) -> Result<SignSummary> {
        let start = std::time::Instant::now();
        let n: usize = self.axes.iter().map(|a| a.count).product();
        if n > 1 << 26 {
            return Err(Error::Request(format!(
                "grid of {n} points: the f64 path for vehicles of members handles at most {} points",
                1u64 << 26
            )));
        }
        let mut notices = Vec::new();
        let tables = match self.kernel_tables()? {
            Ok(t) => Some(t),
            Err(why) => {
                let msg = format!(
                    "{why}; mapping with the CPU f64 reference (Schur decomposition at every point)"
                );
                if crate::gpu::first_notice(&msg) {
                    crate::output::note(&format!("huntmap: {msg}"));
                }
                notices.push(msg);
                None
            }
        };
        let mut counts = vec![0u32; n];
        let (mut interpolated, mut per_point, mut undecided, mut reference) = (0, 0, 0, 0);
        match &tables {
            None => {
                for first in (0..n).step_by(CHUNK) {
                    crate::output::check_interrupt()?;
                    let count = CHUNK.min(n - first);
                    let r = (first..first + count)
                        .into_par_iter()
                        .map(|i| self.point_rhp(i))
                        .collect::<Result<Vec<_>>>()?;
                    counts[first..first + count].copy_from_slice(&r);
                }
                reference = n;
            }
            Some(t) => {
                // whole lines along the speed axis per chunk
                let line = match t.speed_axis {
                    Some(a) => t.counts[..=a].iter().product::<usize>(),
                    None => 1,
                };
                let chunk = line * (CHUNK / line).max(1);
                let mut first = 0;
                while first < n {
                    crate::output::check_interrupt()?;
                    let count = chunk.min(n - first);
                    let (v, paths) = sign::run(t, first, count);
                    interpolated += paths[0];
                    per_point += paths[1];
                    let redo: Vec<usize> = (0..count).filter(|&k| v[k] == UNDECIDED).collect();
                    undecided += redo.len();
                    let full = redo
                        .par_iter()
                        .map_init(Scratch::<f64>::default, |w, &k| qr_count(t, first + k, w))
                        .collect::<Vec<_>>();
                    let exact = redo
                        .iter()
                        .zip(&full)
                        .filter(|(_, f)| f.is_none())
                        .map(|(&k, _)| k)
                        .collect::<Vec<_>>();
                    reference += exact.len();
                    let ex = exact
                        .par_iter()
                        .map(|&k| self.point_rhp(first + k))
                        .collect::<Result<Vec<_>>>()?;
                    counts[first..first + count].copy_from_slice(&v);
                    for (&k, f) in redo.iter().zip(&full) {
                        if let Some(c) = f {
                            counts[first + k] = *c;
                        }
                    }
                    for (&k, c) in exact.iter().zip(ex) {
                        counts[first + k] = c;
                    }
                    first += count;
                }
            }
        }
        Ok(SignSummary {
            points: n,
            unstable: counts.iter().filter(|&&c| c > 0).count(),
            counts,
            seconds: start.elapsed().as_secs_f64(),
            backend: if tables.is_some() {
                SIGN_ENGINE.to_string()
            } else {
                super::REFERENCE.to_string()
            },
            interpolated,
            per_point,
            undecided,
            reference,
            notices,
        })
    }
}

/// The full kernel's count at one point (f64 state matrix, balance, Hessenberg,
/// QR) of eigenvalues with Re s > 0, each pair twice; None unless every eigenvalue's
/// real part is clear of the kernel's settling tolerance (16 states eps ||A||_F) or
/// where QR fails.
pub fn qr_count(t: &Tables<f64>, index: usize, w: &mut Scratch<f64>) -> Option<u32> {
    let [nx, ny, _] = t.counts;
    let idx = [index % nx, (index / nx) % ny, index / (nx * ny)];
    let mut st = [0usize; 4];
    let u = kernel::locate(t, idx, &mut st);
    let s = kernel::state_matrix(t, &st, u, w)?;
    kernel::balance(&mut w.a, s);
    let norm = kernel::frobenius(&w.a, s);
    kernel::hessenberg(&mut w.a, s);
    if !kernel::hqr(&mut w.a, s, &mut w.wr, &mut w.wi) {
        return None;
    }
    let tol = TOL_FACTOR * s as f64 * f64::EPSILON * norm;
    let wr = &w.wr[..s];
    if !tol.is_finite() || wr.iter().any(|x| !(x.abs() > tol)) {
        return None;
    }
    debug_assert!(s <= MAX_STATES);
    Some(wr.iter().filter(|&&x| x > tol).count() as u32)
}
