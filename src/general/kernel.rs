//! The general-vehicle kernel (issue #13 item 4): at each grid point, the real
//! first-order state matrix of a vehicle of members and elements and all its
//! eigenvalues, by balancing, Hessenberg reduction and Francis double-shift QR
//! (EISPACK `balanc`/`elmhes`/`hqr`), in f32 or f64.
//!
//! This is the CPU twin of `shaders/general.wgsl`: the same functions, in the same
//! order, on the same table layout ([`Tables`]), so the f32 twin reproduces the
//! shader up to the rounding of the GPU's arithmetic. Sections cited are those of
//! docs/GENERAL_MODEL.md.
//!
//! **Tables** (built once per map in f64, cast to the kernel's precision): the
//! matrices M, C(V), K(V) are sums of the contributions of members (mass, inertia,
//! wheel-rail contact) and elements (g g^T times stiffness or damping), §"What the
//! model contains". Each axis of the map changes some members and elements only, so
//! the contributions are split into clusters: the base cluster (everything no axis
//! changes, at the fixed values) and one cluster per group of axes that change
//! overlapping items, tabulated over the product of those axes' values. Speed enters
//! only the creep damping, C = C_visc + C_creep / V, so every block holds
//! [mass (n) | C_visc (n x n) | C_creep (n x n) | K (n x n)] and a point's matrices
//! are the sums of one block of each cluster, with 1/V from the speed axis or the
//! fixed speed. No allocation happens per point: [`Scratch`] holds fixed arrays of
//! [`MAX_STATES`] x [`MAX_STATES`].
//!
//! **Output per point** ([`PointOut`]): the largest growth rate Re s over all
//! eigenvalues (the physical modes of a real state matrix are those with
//! Im s >= 0, which have the same largest Re s: analysis::spectrum), the number of
//! physical modes with Re s above the settling tolerance, and a status:
//! - [`SETTLED`]: |largest growth| > tol = [`TOL_FACTOR`] * states * eps * ||A||_F
//!   (balanced A): the sign of the largest growth, hence the classification, is
//!   the exact one;
//! - [`UNSETTLED`]: |largest growth| <= tol (the point is on or near a boundary, or a
//!   free rigid-body mode sits at 0);
//! - [`FAILED`]: QR did not converge in 30 iterations per eigenvalue, a coordinate
//!   without inertia has (numerically) no damping of its own, or a value is not
//!   finite.
//!
//! Unsettled and failed points are recomputed by the map with the f64 reference
//! (`analysis::spectrum`, nalgebra's residual-checked Schur decomposition), which
//! also gives the reference's error where the point has one.

use super::file::GeneralVehicle;
use crate::cpu::real::Real;
use rayon::prelude::*;

mod qr;

pub use qr::{balance, balance_lda, frobenius, hessenberg, hessenberg_lda, hqr, hqr_lda};

/// Most degrees of freedom the kernel takes (10 members).
pub const MAX_DOF: usize = 20;
/// Most states (all coordinates with inertia).
pub const MAX_STATES: usize = 2 * MAX_DOF;
/// Settled where |largest growth| exceeds TOL_FACTOR * states * eps * ||A||_F.
pub const TOL_FACTOR: f64 = 16.0;
/// Most QR iterations per eigenvalue (EISPACK hqr: 30, exceptional shifts at 10 and 20).
pub const MAX_ITS: u32 = 30;
/// Largest table (all clusters) the kernel takes, in values (64 MiB in f32).
pub const MAX_TABLE: usize = 1 << 24;

/// Status codes, as in the shader.
pub const SETTLED: u32 = 0;
pub const UNSETTLED: u32 = 1;
pub const FAILED: u32 = 2;

/// One cluster: the block of point (ix, iy, iz) starts at
/// `offset + (ix * strides[0] + iy * strides[1] + iz * strides[2]) * block`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cluster {
    pub offset: usize,
    pub strides: [usize; 3],
}

/// Everything the kernel reads, in the kernel's precision.
#[derive(Debug, Clone, PartialEq)]
pub struct Tables<T> {
    /// Degrees of freedom n.
    pub n: usize,
    /// Grid counts (x, y, z); 1 where an axis is absent.
    pub counts: [usize; 3],
    /// The base cluster first (strides 0).
    pub clusters: Vec<Cluster>,
    pub data: Vec<T>,
    /// Which axis is speed (None: fixed).
    pub speed_axis: Option<usize>,
    /// 1/V in the vehicle file's units: per value of the speed axis, or one fixed.
    pub inv_speed: Vec<T>,
}

impl<T: Real> Tables<T> {
    /// Values of one block: n + 3 n^2.
    pub fn block(&self) -> usize {
        self.n + 3 * self.n * self.n
    }
    pub fn points(&self) -> usize {
        self.counts.iter().product()
    }
    /// The same tables in another precision.
    pub fn cast<U: Real>(&self) -> Tables<U> {
        Tables {
            n: self.n,
            counts: self.counts,
            clusters: self.clusters.clone(),
            data: self.data.iter().map(|x| U::from_f64(x.to_f64())).collect(),
            speed_axis: self.speed_axis,
            inv_speed: self
                .inv_speed
                .iter()
                .map(|x| U::from_f64(x.to_f64()))
                .collect(),
        }
    }
}

/// Adds the contributions of the selected members and elements to one block
/// [mass | C_visc | C_creep | K] (§"Wheel-rail contact", §"Elements"; the same sums
/// as `assemble::matrices`, with the creep damping 2 f22 / V, 2 f11 l0^2 / V kept
/// apart as 2 f22, 2 f11 l0^2 to be divided by V per point).
pub fn contribute(v: &GeneralVehicle, members: &[bool], elements: &[bool], out: &mut [f64]) {
    let n = v.dof();
    let (cv, cc, k) = (n, n + n * n, n + 2 * n * n);
    for (i, m) in v.members.iter().enumerate() {
        if !members[i] {
            continue;
        }
        let (y, p) = (2 * i, 2 * i + 1);
        out[y] += m.mass;
        out[p] += m.yaw_inertia;
        if let Some(c) = &m.contact {
            out[cc + y * n + y] += 2.0 * c.f22;
            out[cc + p * n + p] += 2.0 * c.f11 * c.half_gauge * c.half_gauge;
            out[k + y * n + p] += -2.0 * c.f22;
            out[k + p * n + y] += 2.0 * c.f11 * c.half_gauge * c.conicity / c.rolling_radius;
            out[k + y * n + y] += c.gravitational_stiffness;
        }
    }
    for (ei, g) in super::assemble::element_vectors(v) {
        if !elements[ei] {
            continue;
        }
        let e = &v.elements[ei];
        let base = match e.kind {
            super::file::ElementKind::Spring => k,
            super::file::ElementKind::Damper => cv,
        };
        for r in 0..n {
            for c in 0..n {
                out[base + r * n + c] += g[r] * g[c] * e.value;
            }
        }
    }
}

/// Per-point work space: no allocation in the point loop.
pub struct Scratch<T> {
    pub a: [T; MAX_STATES * MAX_STATES],
    pub wr: [T; MAX_STATES],
    pub wi: [T; MAX_STATES],
    mass: [T; MAX_DOF],
    lu: [T; MAX_DOF * MAX_DOF],
    inertial: [usize; MAX_DOF],
    first: [usize; MAX_DOF],
}

impl<T: Real> Default for Scratch<T> {
    fn default() -> Self {
        Scratch {
            a: [T::ZERO; MAX_STATES * MAX_STATES],
            wr: [T::ZERO; MAX_STATES],
            wi: [T::ZERO; MAX_STATES],
            mass: [T::ZERO; MAX_DOF],
            lu: [T::ZERO; MAX_DOF * MAX_DOF],
            inertial: [0; MAX_DOF],
            first: [0; MAX_DOF],
        }
    }
}

/// What the kernel gives for one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointOut {
    /// Largest growth rate Re s, 1/s.
    pub growth: f64,
    /// Physical modes (Im s >= 0) with Re s > tol.
    pub unstable: u32,
    /// [`SETTLED`], [`UNSETTLED`] or [`FAILED`].
    pub status: u32,
    /// The settling tolerance tol used, 1/s.
    pub tol: f64,
}

/// Block starts of the clusters at a point and its 1/V (shader: `locate`).
#[inline(always)]
pub fn locate<T: Real>(t: &Tables<T>, idx: [usize; 3], starts: &mut [usize; 4]) -> T {
    let b = t.block();
    for (c, cl) in t.clusters.iter().enumerate() {
        starts[c] = cl.offset
            + (idx[0] * cl.strides[0] + idx[1] * cl.strides[1] + idx[2] * cl.strides[2]) * b;
    }
    match t.speed_axis {
        Some(a) => t.inv_speed[idx[a]],
        None => t.inv_speed[0],
    }
}

/// Sum over the clusters of entry `at` of the blocks (shader: `entry`).
#[inline(always)]
fn entry<T: Real>(t: &Tables<T>, starts: &[usize; 4], at: usize) -> T {
    let mut s = T::ZERO;
    for &st in &starts[..t.clusters.len()] {
        s += t.data[st + at];
    }
    s
}

/// C(V)[i][j] = C_visc + C_creep / V (shader: `damping`).
#[inline(always)]
fn damping<T: Real>(t: &Tables<T>, st: &[usize; 4], inv_v: T, i: usize, j: usize) -> T {
    let n = t.n;
    entry(t, st, n + i * n + j) + entry(t, st, n + n * n + i * n + j) * inv_v
}

/// K[i][j] (shader: `stiffness`).
#[inline(always)]
fn stiffness<T: Real>(t: &Tables<T>, st: &[usize; 4], i: usize, j: usize) -> T {
    let n = t.n;
    entry(t, st, n + 2 * n * n + i * n + j)
}

/// The real first-order state matrix (§"State matrix"): x = [q_n; q_n'; q_z], the
/// coordinates z without inertia first-order, C_zz q_z' = -(K_zn q_n + C_zn q_n' +
/// K_zz q_z), substituted into the inertial rows M q_n'' = -(K_nn q_n + C_nn q_n' +
/// K_nz q_z + C_nz q_z'). Returns the number of states, or None where C_zz is
/// (numerically) singular or a value is not finite (shader: `state_matrix`).
pub fn state_matrix<T: Real>(
    t: &Tables<T>,
    st: &[usize; 4],
    inv_v: T,
    w: &mut Scratch<T>,
) -> Option<usize> {
    let n = t.n;
    let (mut nn, mut nz) = (0, 0);
    for i in 0..n {
        let m = entry(t, st, i);
        w.mass[i] = m;
        if m > T::ZERO {
            w.inertial[nn] = i;
            nn += 1;
        } else {
            w.first[nz] = i;
            nz += 1;
        }
    }
    let s = 2 * nn + nz;
    let lda = MAX_STATES;
    for x in w.a[..s * lda].iter_mut() {
        *x = T::ZERO;
    }
    for i in 0..nn {
        w.a[i * lda + nn + i] = T::ONE;
    }
    if nz > 0 {
        // right-hand sides [K_zn | C_zn | K_zz] in the z rows, then C_zz^-1 in place
        let mut scale = T::ZERO;
        for r in 0..nz {
            let zi = w.first[r];
            for c in 0..nn {
                let nj = w.inertial[c];
                w.a[(2 * nn + r) * lda + c] = stiffness(t, st, zi, nj);
                w.a[(2 * nn + r) * lda + nn + c] = damping(t, st, inv_v, zi, nj);
            }
            for c in 0..nz {
                w.a[(2 * nn + r) * lda + 2 * nn + c] = stiffness(t, st, zi, w.first[c]);
                let d = damping(t, st, inv_v, zi, w.first[c]);
                w.lu[r * MAX_DOF + c] = d;
                scale = scale.max(d.abs());
            }
        }
        // Gaussian elimination with partial pivoting on C_zz, applied to the rows
        for col in 0..nz {
            let mut piv = col;
            for r in col + 1..nz {
                if w.lu[r * MAX_DOF + col].abs() > w.lu[piv * MAX_DOF + col].abs() {
                    piv = r;
                }
            }
            let p = w.lu[piv * MAX_DOF + col];
            // a NaN pivot fails too
            let usable = p.abs() > T::from_f64(1e3) * T::EPSILON * scale;
            if !usable {
                return None;
            }
            if piv != col {
                for c in 0..nz {
                    w.lu.swap(piv * MAX_DOF + c, col * MAX_DOF + c);
                }
                for c in 0..s {
                    w.a.swap((2 * nn + piv) * lda + c, (2 * nn + col) * lda + c);
                }
            }
            for r in 0..nz {
                if r == col {
                    continue;
                }
                let f = w.lu[r * MAX_DOF + col] / p;
                if f == T::ZERO {
                    continue;
                }
                for c in col..nz {
                    let x = w.lu[col * MAX_DOF + c];
                    w.lu[r * MAX_DOF + c] -= f * x;
                }
                for c in 0..s {
                    let x = w.a[(2 * nn + col) * lda + c];
                    w.a[(2 * nn + r) * lda + c] -= f * x;
                }
            }
        }
        // z rows: -C_zz^-1 [K_zn | C_zn | K_zz]
        for r in 0..nz {
            let p = w.lu[r * MAX_DOF + r];
            for c in 0..s {
                let x = w.a[(2 * nn + r) * lda + c];
                w.a[(2 * nn + r) * lda + c] = -(x / p);
            }
        }
    }
    // inertial rows: -( [K_nn | C_nn | K_nz] + C_nz (z rows) ) / m
    for r in 0..nn {
        let ni = w.inertial[r];
        let minv = T::ONE / w.mass[ni];
        for c in 0..s {
            let mut val = if c < nn {
                stiffness(t, st, ni, w.inertial[c])
            } else if c < 2 * nn {
                damping(t, st, inv_v, ni, w.inertial[c - nn])
            } else {
                stiffness(t, st, ni, w.first[c - 2 * nn])
            };
            for k in 0..nz {
                val += damping(t, st, inv_v, ni, w.first[k]) * w.a[(2 * nn + k) * lda + c];
            }
            w.a[(nn + r) * lda + c] = -(val * minv);
        }
    }
    for x in &w.a[..s * lda] {
        if !x.is_finite() {
            return None;
        }
    }
    Some(s)
}

/// One point (shader: `main`): state matrix, balance, Hessenberg, QR, classification.
pub fn point<T: Real>(t: &Tables<T>, index: usize, w: &mut Scratch<T>) -> PointOut {
    let [nx, ny, _] = t.counts;
    let idx = [index % nx, (index / nx) % ny, index / (nx * ny)];
    let mut starts = [0usize; 4];
    let inv_v = locate(t, idx, &mut starts);
    let failed = PointOut {
        growth: f64::NAN,
        unstable: 0,
        status: FAILED,
        tol: f64::NAN,
    };
    let Some(s) = state_matrix(t, &starts, inv_v, w) else {
        return failed;
    };
    balance(&mut w.a, s);
    let norm = frobenius(&w.a, s);
    hessenberg(&mut w.a, s);
    if !hqr(&mut w.a, s, &mut w.wr, &mut w.wi) {
        return failed;
    }
    let tol = T::from_f64(TOL_FACTOR) * T::from_f64(s as f64) * T::EPSILON * norm;
    classify(&w.wr[..s], &w.wi[..s], tol)
}

/// Largest growth, count of physical modes above tol and the status (shader:
/// `classify`).
pub fn classify<T: Real>(wr: &[T], wi: &[T], tol: T) -> PointOut {
    let mut growth = T::from_f64(f64::NEG_INFINITY);
    let mut count = 0;
    let mut finite = tol.is_finite();
    for (&re, &im) in wr.iter().zip(wi) {
        finite = finite && re.is_finite() && im.is_finite();
        if re > growth {
            growth = re;
        }
        if im >= T::ZERO && re > tol {
            count += 1;
        }
    }
    let status = if !finite {
        FAILED
    } else if growth.abs() <= tol {
        UNSETTLED
    } else {
        SETTLED
    };
    PointOut {
        growth: growth.to_f64(),
        unstable: count,
        status,
        tol: tol.to_f64(),
    }
}

/// Points `first .. first + count` on all CPU threads (rayon), one scratch per
/// thread-chunk.
pub fn run<T: Real>(t: &Tables<T>, first: usize, count: usize) -> Vec<PointOut> {
    (first..first + count)
        .into_par_iter()
        .map_init(Scratch::<T>::default, |w, i| point(t, i, w))
        .collect()
}

/// Every eigenvalue (wr, wi) of a real square matrix (row-major, s <= MAX_STATES) by
/// the kernel's path: balance, Hessenberg, QR. None where QR does not converge. For
/// tests and the benchmark.
pub fn eigenvalues<T: Real>(a: &[T], s: usize) -> Option<Vec<(T, T)>> {
    assert!(s <= MAX_STATES && a.len() == s * s);
    let mut w = Scratch::<T>::default();
    for i in 0..s {
        for j in 0..s {
            w.a[i * MAX_STATES + j] = a[i * s + j];
        }
    }
    balance(&mut w.a, s);
    hessenberg(&mut w.a, s);
    if !hqr(&mut w.a, s, &mut w.wr, &mut w.wi) {
        return None;
    }
    Some((0..s).map(|i| (w.wr[i], w.wi[i])).collect())
}

/// [`eigenvalues`] in f64 of a matrix of any size up to the file format's
/// 2 x [`crate::general::file::MAX_DOF`] states (the kernel takes
/// [`MAX_STATES`]): the fallback of the f64 reference where nalgebra's Schur
/// decomposition stalls. None where QR does not converge.
pub fn eigenvalues_any(a: &[f64], s: usize) -> Option<Vec<(f64, f64)>> {
    const LDA: usize = 2 * crate::general::file::MAX_DOF;
    assert!(s <= LDA && a.len() == s * s);
    let mut m = vec![0.0; LDA * LDA];
    for i in 0..s {
        m[i * LDA..i * LDA + s].copy_from_slice(&a[i * s..(i + 1) * s]);
    }
    let (mut wr, mut wi) = (vec![0.0; s], vec![0.0; s]);
    balance_lda::<f64, LDA>(&mut m, s);
    hessenberg_lda::<f64, LDA>(&mut m, s);
    if !hqr_lda::<f64, LDA>(&mut m, s, &mut wr, &mut wi) {
        return None;
    }
    Some(wr.into_iter().zip(wi).collect())
}

/// The state matrix of point `index` as the kernel builds it (row-major s x s), in T.
pub fn point_state_matrix<T: Real>(t: &Tables<T>, index: usize) -> Option<(usize, Vec<T>)> {
    let [nx, ny, _] = t.counts;
    let idx = [index % nx, (index / nx) % ny, index / (nx * ny)];
    let mut starts = [0usize; 4];
    let inv_v = locate(t, idx, &mut starts);
    let mut w = Scratch::<T>::default();
    let s = state_matrix(t, &starts, inv_v, &mut w)?;
    let mut out = Vec::with_capacity(s * s);
    for i in 0..s {
        out.extend_from_slice(&w.a[i * MAX_STATES..i * MAX_STATES + s]);
    }
    Some((s, out))
}
