//! Assembly of M q'' + C(V) q' + K(V) q = 0 from members and elements, and the
//! first-order state matrix (docs/GENERAL_MODEL.md).
//!
//! Coordinates: member i has lateral y (index 2 i) and yaw psi (index 2 i + 1) of
//! its reference point at x_i. Each wheelset adds the linear creep forces
//!
//!   F_y = -2 f22 (y'/V - psi),  M_z = -2 f11 l0 (l0 psi'/V + lambda y / r0),
//!
//! and its gravitational stiffness k_g y (Wickens 1965, eqs. 1-6 in dimensional form).

use super::file::{Direction, ElementKind, GeneralVehicle};
use super::C64;
use crate::error::{Error, Result};
use nalgebra::{DMatrix, DVector};

/// The second-order matrices at one speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrices {
    /// Diagonal of M: mass for lateral, yaw inertia for yaw coordinates.
    pub mass: DVector<f64>,
    /// Damping C(V): viscous elements and creep damping (2 f22/V, 2 f11 l0^2/V).
    pub damping: DMatrix<f64>,
    /// Real stiffness K(V): springs, creep coupling, conicity, gravitational stiffness.
    pub stiffness: DMatrix<f64>,
    /// Hysteretic part: the positive-frequency stiffness is `stiffness + i loss`.
    pub loss: DMatrix<f64>,
}

/// The elements' generalised displacement vectors: delta = g . q for each element
/// (a mirrored pair gives two).
pub fn element_vectors(v: &GeneralVehicle) -> Vec<(usize, DVector<f64>)> {
    let n = v.dof();
    let mut out = Vec::new();
    for (ei, e) in v.elements.iter().enumerate() {
        let ys: &[f64] = if e.mirrored {
            &[e.at.1, -e.at.1]
        } else {
            &[e.at.1]
        };
        for &y_at in ys {
            let mut g = DVector::zeros(n);
            for (member, sign) in [(Some(e.a), 1.0), (e.b, -1.0)] {
                let Some(i) = member else { continue };
                let xm = v.members[i].x;
                match e.direction {
                    Direction::Lateral => {
                        g[2 * i] += sign;
                        g[2 * i + 1] += sign * (e.at.0 - xm);
                    }
                    // the point (x_at, y_at) moves forward by -y_at psi
                    Direction::Longitudinal => g[2 * i + 1] += -sign * y_at,
                    Direction::Yaw => g[2 * i + 1] += sign,
                }
            }
            out.push((ei, g));
        }
    }
    out
}

/// M, C(V), K(V) at speed `speed` (the file's length unit per second, > 0).
pub fn matrices(v: &GeneralVehicle, speed: f64) -> Matrices {
    let n = v.dof();
    let mut mass = DVector::zeros(n);
    let mut damping = DMatrix::zeros(n, n);
    let mut stiffness = DMatrix::zeros(n, n);
    let mut loss = DMatrix::zeros(n, n);
    for (i, m) in v.members.iter().enumerate() {
        mass[2 * i] = m.mass;
        mass[2 * i + 1] = m.yaw_inertia;
        if let Some(c) = &m.contact {
            let (y, p) = (2 * i, 2 * i + 1);
            damping[(y, y)] += 2.0 * c.f22 / speed;
            damping[(p, p)] += 2.0 * c.f11 * c.half_gauge * c.half_gauge / speed;
            stiffness[(y, p)] += -2.0 * c.f22;
            stiffness[(p, y)] += 2.0 * c.f11 * c.half_gauge * c.conicity / c.rolling_radius;
            stiffness[(y, y)] += c.gravitational_stiffness;
        }
    }
    for (ei, g) in element_vectors(v) {
        let e = &v.elements[ei];
        let ggt = &g * g.transpose();
        match e.kind {
            ElementKind::Spring => {
                stiffness += &ggt * e.value;
                loss += &ggt * (e.value * e.loss_factor);
            }
            ElementKind::Damper => damping += &ggt * e.value,
        }
    }
    Matrices {
        mass,
        damping,
        stiffness,
        loss,
    }
}

/// The first-order state matrix and where each coordinate sits in its state.
#[derive(Debug, Clone)]
pub struct StateMatrix<T> {
    /// x' = A x.
    pub a: DMatrix<T>,
    /// Coordinates with inertia: x = [q_n; q_n'; q_z].
    pub inertial: Vec<usize>,
    /// Coordinates without inertia (first-order): the last entries of x.
    pub first_order: Vec<usize>,
}

impl StateMatrix<f64> {
    /// The same matrix in complex numbers (for eigenvectors of complex eigenvalues).
    pub fn complexified(&self) -> StateMatrix<C64> {
        StateMatrix {
            a: self.a.map(|x| C64::new(x, 0.0)),
            inertial: self.inertial.clone(),
            first_order: self.first_order.clone(),
        }
    }
}

impl<T: nalgebra::ComplexField> StateMatrix<T> {
    /// Number of states: 2 n_inertial + n_first_order.
    pub fn states(&self) -> usize {
        self.a.nrows()
    }
    /// The displacement q (all coordinates, in file order) of a state vector.
    pub fn displacement(&self, x: &DVector<T>) -> DVector<T> {
        let nn = self.inertial.len();
        let mut q = DVector::zeros(nn + self.first_order.len());
        for (k, &i) in self.inertial.iter().enumerate() {
            q[i] = x[k].clone();
        }
        for (k, &i) in self.first_order.iter().enumerate() {
            q[i] = x[2 * nn + k].clone();
        }
        q
    }
}

/// Zero-inertia coordinates (exactly zero mass or yaw inertia).
pub fn partition(m: &Matrices) -> (Vec<usize>, Vec<usize>) {
    let n = m.mass.len();
    let inertial = (0..n).filter(|&i| m.mass[i] > 0.0).collect();
    let first = (0..n).filter(|&i| m.mass[i] == 0.0).collect();
    (inertial, first)
}

/// The state matrix of M q'' + C q' + K q = 0 with K given in the field `T`.
///
/// Coordinates z without inertia are first-order: C_zz q_z' = -(C_zn q_n' + K_zn q_n +
/// K_zz q_z), substituted into the inertial rows. C_zz must be invertible: a zero
/// mass needs damping (the creep damping of a wheelset, or a damper).
pub fn state_matrix<T>(v: &GeneralVehicle, m: &Matrices, k: &DMatrix<T>) -> Result<StateMatrix<T>>
where
    T: nalgebra::ComplexField<RealField = f64> + Copy,
{
    let (nidx, zidx) = partition(m);
    let (nn, nz) = (nidx.len(), zidx.len());
    let c: DMatrix<T> = m.damping.map(T::from_real);
    let sub = |a: &DMatrix<T>, r: &[usize], cc: &[usize]| {
        DMatrix::from_fn(r.len(), cc.len(), |i, j| a[(r[i], cc[j])])
    };
    let (c_nn, c_nz, c_zn, c_zz) = (
        sub(&c, &nidx, &nidx),
        sub(&c, &nidx, &zidx),
        sub(&c, &zidx, &nidx),
        sub(&c, &zidx, &zidx),
    );
    let (k_nn, k_nz, k_zn, k_zz) = (
        sub(k, &nidx, &nidx),
        sub(k, &nidx, &zidx),
        sub(k, &zidx, &nidx),
        sub(k, &zidx, &zidx),
    );
    let n = 2 * nn + nz;
    let mut a = DMatrix::<T>::zeros(n, n);
    for i in 0..nn {
        a[(i, nn + i)] = T::one();
    }
    // first-order rows: q_z' = -C_zz^-1 (K_zn q_n + C_zn q_n' + K_zz q_z)
    let (zn, zv, zz) = if nz > 0 {
        let lu = c_zz.clone().lu();
        let scale = c_zz.iter().map(|x| x.modulus()).fold(0.0, f64::max);
        let det = lu.determinant().modulus();
        if det.is_nan() || det <= (1e-12 * scale).powi(nz as i32) {
            let names: Vec<String> = zidx
                .iter()
                .map(|&i| {
                    format!(
                        "{} {}",
                        v.members[i / 2].name,
                        if i % 2 == 0 {
                            "lateral (mass 0)"
                        } else {
                            "yaw (yaw_inertia 0)"
                        }
                    )
                })
                .collect();
            return Err(Error::Request(format!(
                "vehicle {}: the coordinates without inertia ({}) have no damping of their own: an algebraic constraint, not a first-order degree of freedom; give them a mass or a damper",
                v.name,
                names.join(", ")
            )));
        }
        let solve = |b: &DMatrix<T>| -> DMatrix<T> { lu.solve(b).expect("invertible") };
        (solve(&k_zn), solve(&c_zn), solve(&k_zz))
    } else {
        (
            DMatrix::zeros(0, nn),
            DMatrix::zeros(0, nn),
            DMatrix::zeros(0, 0),
        )
    };
    // inertial rows: M q_n'' = -(K_nn q_n + C_nn q_n' + K_nz q_z + C_nz q_z')
    let k_hat_nn = &k_nn - &c_nz * &zn;
    let c_hat = &c_nn - &c_nz * &zv;
    let k_hat_nz = &k_nz - &c_nz * &zz;
    for (r, &i) in nidx.iter().enumerate() {
        let minv = T::from_real(1.0 / m.mass[i]);
        for j in 0..nn {
            a[(nn + r, j)] = -k_hat_nn[(r, j)] * minv;
            a[(nn + r, nn + j)] = -c_hat[(r, j)] * minv;
        }
        for j in 0..nz {
            a[(nn + r, 2 * nn + j)] = -k_hat_nz[(r, j)] * minv;
        }
    }
    for r in 0..nz {
        for j in 0..nn {
            a[(2 * nn + r, j)] = -zn[(r, j)];
            a[(2 * nn + r, nn + j)] = -zv[(r, j)];
        }
        for j in 0..nz {
            a[(2 * nn + r, 2 * nn + j)] = -zz[(r, j)];
        }
    }
    Ok(StateMatrix {
        a,
        inertial: nidx,
        first_order: zidx,
    })
}

/// The real state matrix (loss factors ignored: the zero-frequency stiffness).
pub fn real_state_matrix(v: &GeneralVehicle, speed: f64) -> Result<StateMatrix<f64>> {
    let m = matrices(v, speed);
    state_matrix(v, &m, &m.stiffness.clone())
}

/// The complex state matrix with the positive-frequency stiffness K + i K_loss.
pub fn complex_state_matrix(v: &GeneralVehicle, speed: f64) -> Result<StateMatrix<C64>> {
    let m = matrices(v, speed);
    let k = DMatrix::from_fn(m.stiffness.nrows(), m.stiffness.ncols(), |i, j| {
        C64::new(m.stiffness[(i, j)], m.loss[(i, j)])
    });
    state_matrix(v, &m, &k)
}
