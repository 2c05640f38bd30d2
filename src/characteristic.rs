//! The characteristic polynomial P(s) = det M(s) of one mode group (docs/MODEL.md §3).
//!
//! The suspension enters as K b b^T with b = (1, 0, -1), so by the matrix determinant
//! lemma P(s) = c(s) Z(s) + K [c(s) b_y(s) + Z(s)] with c = rho_b s^2 / 2. Both
//! brackets are real polynomials; only K = eps2 (1 + i g) is complex. We keep them
//! apart (`R = c Z`, `Q = Z + c b_y`) so that P = R + K Q costs nothing to form, and
//! the critical stiffness K* = -R/Q at s = i nu is explicit.

use crate::model::Params;
use nalgebra::Complex;

pub type C64 = Complex<f64>;

/// Highest degree the polynomial can have (kappa > 0).
pub const MAX_DEGREE: usize = 6;

/// P(s) = R(s) + K(s) Q(s) with K(s) = k + eta s, coefficients in ascending powers
/// of s. Q has degree 4 at most, so s Q keeps P within degree 6.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SplitPoly {
    pub r: [f64; MAX_DEGREE + 1],
    pub q: [f64; MAX_DEGREE + 1],
    pub k: C64,
    pub eta: f64,
}

/// A polynomial with complex coefficients, ascending powers, `degree` <= 6.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CharPoly {
    pub c: [C64; MAX_DEGREE + 1],
    pub degree: usize,
}

impl Params {
    /// The complex suspension stiffness K = eps2 (1 + i g) (hysteretic damping).
    pub fn stiffness(&self) -> C64 {
        C64::new(self.eps2, self.eps2 * self.g)
    }

    /// The suspension's K(s) = eps2 (1 + i g) + eta s (hysteretic and viscous damping).
    pub fn stiffness_at(&self, s: C64) -> C64 {
        self.stiffness() + s * self.eta
    }

    /// The real polynomials R = c Z and Q = Z + c b_y of the rank-one form.
    pub fn split_poly(&self) -> SplitPoly {
        let (alpha, rho_b, j, mu, mu_l, eg, kappa) = (
            self.alpha,
            self.rho_b,
            self.j,
            self.mu,
            self.mu_lat,
            self.eps2g,
            self.kappa,
        );
        let w = 1.0 / self.v;
        // Z = a b_y + mu mu' alpha, a = kappa s^2 + (mu'/v) s + eps2~,
        // b_y = kappa j s^2 + (mu/v) s.
        let z = [
            mu * mu_l * alpha,
            eg * mu * w,
            eg * kappa * j + mu * mu_l * w * w,
            kappa * (mu_l * j + mu) * w,
            kappa * kappa * j,
        ];
        let half = 0.5 * rho_b;
        let mut r = [0.0; MAX_DEGREE + 1];
        let mut q = [0.0; MAX_DEGREE + 1];
        for k in 0..5 {
            r[k + 2] = half * z[k];
            q[k] = z[k];
        }
        // c b_y = (rho_b/2) s^2 (kappa j s^2 + (mu/v) s)
        q[3] += half * mu * w;
        q[4] += half * kappa * j;
        SplitPoly {
            r,
            q,
            k: self.stiffness(),
            eta: self.eta,
        }
    }

    /// The characteristic polynomial, degree 6 for kappa > 0 and 4 for kappa = 0.
    pub fn char_poly(&self) -> CharPoly {
        self.split_poly().poly()
    }

    /// The body-fixed system (rho_b -> infinity, psi_b = 0): the elastically
    /// restrained wheelsets alone, whose determinant is Z + K b_y (the limit of P/c).
    pub fn body_fixed_poly(&self) -> CharPoly {
        let sp = self.split_poly();
        let half = 0.5 * self.rho_b;
        let mut c = [C64::new(0.0, 0.0); MAX_DEGREE + 1];
        // R = c Z, so Z_k = R_{k+2} / (rho_b / 2); b_y = (mu/v) s + kappa j s^2
        for i in 0..=4 {
            c[i] = C64::new(sp.r[i + 2] / half, 0.0);
        }
        // K(s) b_y with K(s) = k + eta s
        c[1] += sp.k * (self.mu / self.v);
        c[2] += sp.k * (self.kappa * self.j) + self.eta * (self.mu / self.v);
        c[3] += C64::new(self.eta * self.kappa * self.j, 0.0);
        let mut degree = MAX_DEGREE;
        while degree > 0 && c[degree].re == 0.0 && c[degree].im == 0.0 {
            degree -= 1;
        }
        CharPoly { c, degree }
    }

    /// The 3x3 dynamic matrix M(s) of docs/MODEL.md §3 (rows: wheelset lateral,
    /// wheelset yaw, body; columns psi_w, psi_y, psi_b).
    pub fn matrix(&self, s: C64) -> [[C64; 3]; 3] {
        let k = self.stiffness_at(s);
        let w = 1.0 / self.v;
        let z0 = C64::new(0.0, 0.0);
        let a = s * s * self.kappa + s * (self.mu_lat * w) + self.eps2g;
        let by = s * s * (self.kappa * self.j) + s * (self.mu * w);
        let c = s * s * (0.5 * self.rho_b);
        [
            [a + k, C64::new(-self.mu_lat, 0.0), -k],
            [C64::new(self.mu * self.alpha, 0.0), by, z0],
            [-k, z0, c + k],
        ]
    }

    /// det M(s) by cofactor expansion: an evaluation independent of the
    /// polynomial's coefficients, for checking them.
    pub fn det_direct(&self, s: C64) -> C64 {
        let m = self.matrix(s);
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    }

    /// Critical complex stiffness K*(v, nu) = -c Z / (c b_y + Z) at s = i nu: the
    /// K(i nu) that puts a root exactly at s = i nu (the D-decomposition); with
    /// viscous damping K(i nu) = eps2 (1 + i g) + i eta nu.
    pub fn critical_stiffness(&self, nu: f64) -> C64 {
        let sp = self.split_poly();
        let s = C64::new(0.0, nu);
        -eval_real(&sp.r, s) / eval_real(&sp.q, s)
    }

    /// Body and wheelset lateral amplitudes of the null vector of M(s): from rows 2
    /// and 3, psi_w = b_y (c + K), psi_b = K b_y, so |psi_b/psi_w| = |K|/|c + K|.
    /// Returned as (|K|, |c + K|).
    pub fn body_wheelset_amplitudes(&self, s: C64) -> (f64, f64) {
        let k = self.stiffness_at(s);
        let c = s * s * (0.5 * self.rho_b);
        (k.norm(), (c + k).norm())
    }
}

impl SplitPoly {
    pub fn poly(&self) -> CharPoly {
        let mut c = [C64::new(0.0, 0.0); MAX_DEGREE + 1];
        for i in 0..=MAX_DEGREE {
            c[i] = self.k * self.q[i] + self.r[i];
            if i > 0 {
                c[i] += self.eta * self.q[i - 1];
            }
        }
        let mut degree = MAX_DEGREE;
        while degree > 0 && c[degree].re == 0.0 && c[degree].im == 0.0 {
            degree -= 1;
        }
        CharPoly { c, degree }
    }
}

/// Horner evaluation of a real-coefficient polynomial at a complex point.
pub fn eval_real(c: &[f64], s: C64) -> C64 {
    let mut acc = C64::new(0.0, 0.0);
    for &ck in c.iter().rev() {
        acc = acc * s + ck;
    }
    acc
}

impl CharPoly {
    pub fn coeffs(&self) -> &[C64] {
        &self.c[..=self.degree]
    }

    /// P(s).
    pub fn eval(&self, s: C64) -> C64 {
        let mut acc = C64::new(0.0, 0.0);
        for &ck in self.coeffs().iter().rev() {
            acc = acc * s + ck;
        }
        acc
    }

    /// P(s) and P'(s) together (Horner).
    pub fn eval_with_derivative(&self, s: C64) -> (C64, C64) {
        let mut p = C64::new(0.0, 0.0);
        let mut dp = C64::new(0.0, 0.0);
        for &ck in self.coeffs().iter().rev() {
            dp = dp * s + p;
            p = p * s + ck;
        }
        (p, dp)
    }

    /// sum |c_k| |s|^k: the size of the terms of P(s), the scale against which a
    /// residual |P(s)| is small or not.
    pub fn scale(&self, s: C64) -> f64 {
        let r = s.norm();
        let mut acc = 0.0;
        for ck in self.coeffs().iter().rev() {
            acc = acc * r + ck.norm();
        }
        acc
    }

    /// |P(s)| relative to the size of its terms; ~1e-16 at an exact root.
    pub fn relative_residual(&self, s: C64) -> f64 {
        let sc = self.scale(s);
        if sc == 0.0 {
            0.0
        } else {
            self.eval(s).norm() / sc
        }
    }
}
