//! The design criterion of a vehicle of members and elements, and the mode that
//! limits a design.
//!
//! Critical speed (`--min-damping 0`, the default): the design fails at a speed
//! where a physical mode is unstable, as `huntmap report` counts them (growth rate
//! Re s above the rounding tolerance of free rigid-body modes, 16 eps max |s|).
//!
//! Damping margin (`--min-damping PCT`, zeta_min = PCT / 100 > 0): the design fails
//! where a physical mode's damping ratio zeta = -Re s / |s| is below zeta_min. A
//! real mode (Im s = 0) has zeta = 1 if stable, -1 if unstable. A mode with |s| at
//! or below the rounding tolerance is a free rigid-body motion (s = 0 to rounding):
//! it has no damping ratio and, as in the critical speed, never fails. Every mode
//! that fails the critical speed (Re s > tolerance) fails the margin too, so the
//! margin speed is at most the critical speed at each cell.

use crate::error::{Error, Result};
use crate::general::analysis::{
    first_of_largest, growth_mode, shape, spectrum_with_matrices, unstable_count, zero_tol, Mode,
    ShapeEntry, Source,
};
use crate::general::assemble::StateMatrix;
use crate::general::eigen::eigenvector;
use crate::general::file::GeneralVehicle;
use crate::general::C64;

/// The design criterion: a minimum damping ratio of every physical mode (a
/// fraction); 0 the critical speed (growth rate > 0).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criterion {
    pub min_damping: f64,
}

/// Damping ratio -Re s / |s| (0 at s = 0).
pub fn damping_ratio(s: C64) -> f64 {
    let r = s.norm();
    if r == 0.0 {
        0.0
    } else {
        -s.re / r
    }
}

impl Criterion {
    /// Checks `--min-damping` (`min_damping` a fraction, PCT / 100) and returns
    /// the criterion.
    pub fn new(min_damping: f64) -> Result<Criterion> {
        if !(min_damping.is_finite() && (0.0..1.0).contains(&min_damping)) {
            return Err(Error::Request(format!(
                "--min-damping: must be a damping ratio in per cent, 0 <= PCT < 100, got {}",
                crate::error::num(min_damping * 100.0)
            )));
        }
        Ok(Criterion { min_damping })
    }

    /// A damping margin (zeta_min > 0) rather than the critical speed.
    pub fn margin(self) -> bool {
        self.min_damping > 0.0
    }

    /// Whether the design fails with these physical modes.
    pub fn fails(self, modes: &[Mode]) -> bool {
        if !self.margin() {
            return unstable_count(modes) > 0;
        }
        let tol = zero_tol(modes);
        modes
            .iter()
            .any(|m| m.s.norm() > tol && damping_ratio(m.s) < self.min_damping)
    }

    /// The damping shortfall zeta_min - zeta of the least damped mode (free
    /// rigid-body modes left out, as in [`Criterion::fails`]): positive where a
    /// margin design fails; zeta_min - 1 where no mode has a damping ratio.
    pub fn shortfall(self, modes: &[Mode]) -> f64 {
        let tol = zero_tol(modes);
        self.min_damping
            - modes
                .iter()
                .filter(|m| m.s.norm() > tol)
                .map(|m| damping_ratio(m.s))
                .fold(1.0, f64::min)
    }

    /// The mode that limits where the design fails: the largest growth rate (the
    /// critical speed) or the least damped mode (a margin; free rigid-body modes
    /// left out).
    pub fn limiting(self, modes: &[Mode]) -> Option<Mode> {
        if !self.margin() {
            return growth_mode(modes).copied();
        }
        let tol = zero_tol(modes);
        modes
            .iter()
            .filter(|m| m.s.norm() > tol)
            .min_by(|a, b| damping_ratio(a.s).total_cmp(&damping_ratio(b.s)))
            .copied()
    }
}

/// The mode that limits a design at its limiting speed, named by its mode shape.
///
/// Named by the member and coordinate holding the largest share of the mode's
/// kinetic energy (mass times |lateral amplitude|^2, yaw inertia times |yaw
/// amplitude|^2: the same units for both, so lateral and yaw compare); see
/// [`named`]. The mode shape itself is normalised as `huntmap report` does it.
#[derive(Debug, Clone, PartialEq)]
pub struct Governing {
    /// The speed it was found at (the run's units): the lowest speed at which the
    /// design fails, or the lowest of the speed axis where it fails from there.
    pub speed: f64,
    pub s: C64,
    pub frequency_hz: f64,
    pub damping_ratio: f64,
    pub source: Source,
    /// The member of the largest amplitude, its kind (wheelset or body) and the
    /// coordinate (lateral or yaw).
    pub member: String,
    pub kind: &'static str,
    pub coordinate: &'static str,
    /// As `huntmap report --json` gives it: amplitude 1, phase 0 at the reference.
    pub mode_shape: Vec<ShapeEntry>,
    /// ||(A - s I) x|| / (||A|| ||x||) of the eigenvector.
    pub residual: f64,
}

impl Governing {
    /// "wheelset front-leading, lateral (2.805 Hz)".
    pub fn described(&self) -> String {
        format!(
            "{} {}, {} ({:.3} Hz)",
            self.kind, self.member, self.coordinate, self.frequency_hz
        )
    }
}

/// The limiting mode of vehicle `v` at `speed` (the file's length unit per second;
/// `speed_run` the same in the run's units, recorded) and its mode shape; None
/// where there are no modes.
pub fn governing_at(
    v: &GeneralVehicle,
    speed: f64,
    speed_run: f64,
    c: Criterion,
) -> Result<Option<Governing>> {
    let (modes, real, complex) = spectrum_with_matrices(v, speed)?;
    let Some(mode) = c.limiting(&modes) else {
        return Ok(None);
    };
    let sm = match (mode.source, complex) {
        (Source::Hysteretic, Some(c)) => c,
        _ => real.complexified(),
    };
    let Named {
        member,
        kind,
        coordinate,
        mode_shape,
        residual,
    } = named(v, &sm, mode.s)?;
    Ok(Some(Governing {
        speed: speed_run,
        s: mode.s,
        frequency_hz: mode.s.im.abs() / (2.0 * std::f64::consts::PI),
        damping_ratio: damping_ratio(mode.s),
        source: mode.source,
        member,
        kind,
        coordinate,
        mode_shape,
        residual,
    }))
}

/// A mode named by its shape: the member and coordinate holding the largest
/// share of its kinetic energy, m |y|^2 or I |psi|^2 of the eigenvector's
/// displacements (the velocities are s times them, one factor for all); a
/// yawing body is a body mode although its ends move the wheelsets laterally.
/// Where no coordinate with inertia moves (massless members only), the largest
/// amplitude of the mode shape's reference kind names it.
#[derive(Debug, Clone, PartialEq)]
pub struct Named {
    pub member: String,
    /// "wheelset" or "body".
    pub kind: &'static str,
    /// "lateral" or "yaw".
    pub coordinate: &'static str,
    pub mode_shape: Vec<ShapeEntry>,
    /// ||(A - s I) x|| / (||A|| ||x||) of the eigenvector.
    pub residual: f64,
}

/// The mode of eigenvalue `s` of the state matrix `sm` of vehicle `v`, named by
/// its shape.
pub fn named(v: &GeneralVehicle, sm: &StateMatrix<C64>, s: C64) -> Result<Named> {
    let (x, residual) = eigenvector(&sm.a, s);
    let q = sm.displacement(&x);
    let mode_shape = shape(v, &q);
    // the coordinate holding the largest share of the mode's kinetic energy
    // (m |y|^2 or I |psi|^2: the velocities are s times the displacements, the
    // same factor for all)
    let energy = |i: usize| {
        let m = &v.members[i / 2];
        let inertia = if i.is_multiple_of(2) {
            m.mass
        } else {
            m.yaw_inertia
        };
        q[i].norm_sqr() * inertia
    };
    // of equal shares the first in file order, as the mode shape's reference
    let top = first_of_largest(0..q.len(), energy);
    let (member, coordinate) = match top.filter(|&i| energy(i) > 0.0) {
        Some(i) => (
            v.members[i / 2].name.clone(),
            if i.is_multiple_of(2) {
                "lateral"
            } else {
                "yaw"
            },
        ),
        None => {
            let reference = mode_shape
                .iter()
                .filter(|e| e.unit == "-")
                .max_by(|a, b| a.amplitude.total_cmp(&b.amplitude))
                .or(mode_shape.first())
                .ok_or_else(|| Error::Numerical(format!("vehicle {}: no coordinates", v.name)))?;
            (reference.member.clone(), reference.coordinate)
        }
    };
    let kind = match v.members.iter().find(|m| m.name == member) {
        Some(m) if m.contact.is_some() => "wheelset",
        _ => "body",
    };
    Ok(Named {
        member,
        kind,
        coordinate,
        mode_shape,
        residual,
    })
}
