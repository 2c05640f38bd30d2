//! The physical modes of one mode group at one parameter point (docs/MODEL.md §3):
//! positive-frequency roots, their growth rates, frequencies and damping ratios, and
//! the body/wheelset label taken from the eigenvector's content.

use crate::characteristic::C64;
use crate::error::Result;
use crate::model::{Param, Params};
use crate::roots::roots;

/// What a mode is, from its eigenvector and its root.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Label {
    /// An oscillatory constituent whose body moves at least as much as its wheelsets
    /// (|psi_b / psi_w| >= 1): the paper's "body" motion, e.g. the eq. 10
    /// instability, where a6/a4 = eps2bar/eps2.
    Body,
    /// An oscillatory constituent that is mainly wheelset motion (|psi_b / psi_w| < 1).
    Wheelset,
    /// Any other physical root: the heavily damped subsidences of the wheelset
    /// inertia (kappa > 0), or a real root such as a divergence.
    Other,
}

impl Label {
    pub fn name(self) -> &'static str {
        match self {
            Label::Body => "body",
            Label::Wheelset => "wheelset",
            Label::Other => "other",
        }
    }
}

/// One physical mode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    /// The root s (non-dimensional, time scaled by l/V0).
    pub s: C64,
    /// Body/wheelset lateral amplitude ratio |psi_b / psi_w| of the eigenvector
    /// (the paper's a6/a4); infinite for a pure body motion.
    pub body_ratio: f64,
    pub label: Label,
}

impl Mode {
    /// Growth rate Re s (positive = unstable).
    pub fn growth(&self) -> f64 {
        self.s.re
    }
    /// Non-dimensional frequency nu = Im s.
    pub fn frequency(&self) -> f64 {
        self.s.im
    }
    /// Damping ratio -Re s / |s|.
    pub fn damping_ratio(&self) -> f64 {
        let r = self.s.norm();
        if r == 0.0 {
            0.0
        } else {
            -self.s.re / r
        }
    }
}

/// All physical modes at one point, with the two oscillatory constituents labelled.
#[derive(Debug, Clone, PartialEq)]
pub struct Modes {
    pub modes: Vec<Mode>,
    pub max_residual: f64,
}

/// Which growth rate a question is about.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ModeSel {
    Body,
    Wheelset,
    /// The largest growth rate over all physical roots.
    LeastStable,
}

impl ModeSel {
    pub fn name(self) -> &'static str {
        match self {
            ModeSel::Body => "body",
            ModeSel::Wheelset => "wheelset",
            ModeSel::LeastStable => "least-stable",
        }
    }
}

/// Roots whose imaginary part is below this fraction of their modulus count as real
/// for a real (g = 0) polynomial.
const REAL_TOL: f64 = 1e-9;

/// |psi_b / psi_w| at and above which a constituent is a body mode.
pub const BODY_RATIO_THRESHOLD: f64 = 1.0;

impl Modes {
    /// The least stable mode with the given label.
    pub fn labelled(&self, label: Label) -> Option<&Mode> {
        self.modes
            .iter()
            .filter(|m| m.label == label)
            .max_by(|a, b| a.s.re.total_cmp(&b.s.re))
    }
    /// The least stable body constituent.
    pub fn body(&self) -> Option<&Mode> {
        self.labelled(Label::Body)
    }
    /// The least stable wheelset constituent.
    pub fn wheelset(&self) -> Option<&Mode> {
        self.labelled(Label::Wheelset)
    }
    pub fn least_stable(&self) -> Option<&Mode> {
        self.modes.iter().max_by(|a, b| a.s.re.total_cmp(&b.s.re))
    }
    pub fn select(&self, sel: ModeSel) -> Option<&Mode> {
        match sel {
            ModeSel::Body => self.body(),
            ModeSel::Wheelset => self.wheelset(),
            ModeSel::LeastStable => self.least_stable(),
        }
    }
}

impl Params {
    /// The physical modes: for g > 0 the roots with Im s > 0 (the others belong to
    /// the mirrored problem with -g); for g = 0 every root, one of each conjugate
    /// pair, real roots included (divergence, free body). The two non-real physical
    /// roots nearest the imaginary axis in angle are the oscillatory constituents;
    /// each is labelled by its own eigenvector (see [`Label`]), never by root order,
    /// so a label follows the motion through a frequency crossing or veering.
    pub fn modes(&self) -> Result<Modes> {
        self.validate()?;
        let r = roots(&self.char_poly())?;
        let real_poly = self.g == 0.0 || self.eps2 == 0.0;
        let mut modes: Vec<Mode> = Vec::with_capacity(r.n);
        for &s0 in r.as_slice() {
            let mut s = s0;
            if real_poly {
                if s.im.abs() <= REAL_TOL * s.norm() {
                    s.im = 0.0;
                }
                if s.im < 0.0 {
                    continue;
                }
            } else if s.im < 0.0 || (s.im == 0.0 && s.re != 0.0) {
                // Im s < 0 belongs to the mirrored problem with -g; an exact zero
                // root (alpha = 0) is a static mode and stays
                continue;
            }
            let (kb, cw) = self.body_wheelset_amplitudes(s);
            let body_ratio = if cw == 0.0 { f64::INFINITY } else { kb / cw };
            modes.push(Mode {
                s,
                body_ratio,
                label: Label::Other,
            });
        }
        if !real_poly {
            let statics = self.with(Param::G, 0.0);
            for s in static_divergences(&statics)? {
                let (kb, cw) = statics.body_wheelset_amplitudes(s);
                modes.push(Mode {
                    s,
                    body_ratio: if cw == 0.0 { f64::INFINITY } else { kb / cw },
                    label: Label::Other,
                });
            }
        }
        label_constituents(&mut modes);
        Ok(Modes {
            modes,
            max_residual: r.max_residual,
        })
    }
}

/// The zero-frequency rule (README, "How it computes"). The loss-factor law
/// K = eps2 (1 + i g) holds for positive frequencies; a real motion needs
/// K(-nu) = conj K(nu), so at zero frequency Im K = 0 and K = eps2, the static
/// stiffness. The non-oscillatory modes are the real roots of the real polynomial
/// P0 of `statics` (g = 0), not the near-real roots of the complex polynomial,
/// which leave the real axis by O(g) to either side: a divergence at
/// Im s = -2e-7 would otherwise be dropped with the mirrored roots. Only P0's
/// positive real roots (divergences) are returned: they are the ones that decide
/// stability, and by Descartes' rule of signs there are none unless P0's
/// coefficients change sign, i.e. unless alpha < 0 (D(0) = eps2 mu mu' alpha < 0).
/// The mapping kernel (`cpu::stability::classify`, the shader) applies the same rule.
fn static_divergences(statics: &Params) -> Result<Vec<C64>> {
    let p0 = statics.char_poly();
    let live = p0
        .coeffs()
        .iter()
        .skip_while(|c| c.re == 0.0 && c.im == 0.0);
    let (mut neg, mut pos) = (false, false);
    for c in live {
        neg |= c.re < 0.0;
        pos |= c.re > 0.0;
    }
    if !(neg && pos) {
        return Ok(Vec::new());
    }
    let r = roots(&p0)?;
    Ok(r.as_slice()
        .iter()
        .filter(|s| s.im.abs() <= REAL_TOL * s.norm() && s.re > 0.0)
        .map(|s| C64::new(s.re, 0.0))
        .collect())
}

/// |Re s| / |s|: 0 on the imaginary axis, 1 on the real axis.
fn obliquity(s: C64) -> f64 {
    let r = s.norm();
    if r == 0.0 {
        1.0
    } else {
        s.re.abs() / r
    }
}

fn label_constituents(modes: &mut [Mode]) {
    // the two least oblique non-real roots are the oscillatory constituents
    let mut best: [Option<usize>; 2] = [None, None];
    for (i, m) in modes.iter().enumerate() {
        if m.s.im == 0.0 {
            continue;
        }
        let o = obliquity(m.s);
        let beats = |slot: Option<usize>| slot.is_none_or(|k| o < obliquity(modes[k].s));
        if beats(best[0]) {
            best = [Some(i), best[0]];
        } else if beats(best[1]) {
            best[1] = Some(i);
        }
    }
    for i in best.into_iter().flatten() {
        modes[i].label = if modes[i].body_ratio >= BODY_RATIO_THRESHOLD {
            Label::Body
        } else {
            Label::Wheelset
        };
    }
}
