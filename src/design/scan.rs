//! The design criterion along speed at one design point, exact (f64 roots).
//!
//! The criterion's *indicator* u(v) is positive where the design fails at speed v:
//! with no damping margin (zeta_min = 0) the largest growth rate Re s of the group,
//! with a margin zeta_min > 0 the shortfall zeta_min - zeta of the least damped mode
//! (damping ratio zeta = -Re s / |s|). Both have the same sign where zeta_min = 0.
//! The scan samples u along speed, brackets its first rise through zero, and every
//! negative local maximum before it is maximised (golden section): a narrow window
//! between two samples is found too, and the largest such maximum is the design's
//! distance from a closing window.

use super::Governing;
use crate::error::Result;
use crate::model::{Group, Param, Params};
use crate::modes::Label;

/// The design criterion.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criterion {
    /// Minimum damping ratio of every mode (a fraction); 0: the growth rate alone.
    pub min_damping: f64,
}

/// The indicator at one point: (value, Im s, label) of the limiting mode.
pub fn indicator(p: &Params, c: Criterion) -> Option<(f64, f64, Label)> {
    let m = p.modes().ok()?;
    if c.min_damping == 0.0 {
        m.least_stable().map(|m| (m.s.re, m.s.im, m.label))
    } else {
        m.modes
            .iter()
            .min_by(|a, b| a.damping_ratio().total_cmp(&b.damping_ratio()))
            .map(|m| (c.min_damping - m.damping_ratio(), m.s.im, m.label))
    }
}

/// Where the criterion first fails along speed, non-dimensional.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Onset {
    /// Speed v = V/V0.
    pub v: f64,
    /// Non-dimensional frequency of the limiting mode there.
    pub nu: f64,
    pub governing: Governing,
    /// Refined to 1e-12 (false: the bracket held no crossing; v is its upper end).
    pub refined: bool,
}

/// The closest approach to failure below the onset: the largest local maximum of
/// the indicator (negative) and where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Near {
    pub value: f64,
    pub v: f64,
    pub governing: Governing,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scan {
    pub onset: Option<Onset>,
    pub near: Option<Near>,
}

/// Refines a rise of the indicator through zero in [a, b] (u(a) < 0 <= u(b)).
pub fn refine_onset(
    p: &Params,
    group: Group,
    c: Criterion,
    a: f64,
    b: f64,
) -> Result<Option<Onset>> {
    if c.min_damping == 0.0 {
        // the critical speed: Brent, then Newton on D (crate::critical)
        return Ok(
            super::bracketed_onset(std::slice::from_ref(p), &[group], a, b, 2)?.map(
                |(v, nu, governing)| Onset {
                    v,
                    nu,
                    governing,
                    refined: true,
                },
            ),
        );
    }
    let u = |x: f64| indicator(&p.with(Param::Speed, x), c);
    let (mut lo, mut hi) = (a, b);
    // bisection to 1e-13 relative: robust where the least damped mode changes
    for _ in 0..200 {
        if hi - lo <= 1e-13 * hi {
            break;
        }
        let m = 0.5 * (lo + hi);
        match u(m) {
            Some((x, _, _)) if x >= 0.0 => hi = m,
            Some(_) => lo = m,
            None => return Ok(None),
        }
    }
    Ok(u(hi).map(|(_, nu, label)| Onset {
        v: hi,
        nu,
        governing: Governing::of(group, label),
        refined: true,
    }))
}

/// Golden-section maximisation of the indicator on [a, b]; stops early once it is
/// positive. Returns (speed, value).
fn maximise(p: &Params, c: Criterion, a: f64, b: f64) -> (f64, f64) {
    let f = |x: f64| indicator(&p.with(Param::Speed, x), c).map_or(f64::NEG_INFINITY, |t| t.0);
    let r = 0.618_033_988_749_895;
    let (mut lo, mut hi) = (a, b);
    let mut x1 = hi - r * (hi - lo);
    let mut x2 = lo + r * (hi - lo);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..60 {
        if f1 > 0.0 || f2 > 0.0 || hi - lo < 1e-10 * hi {
            break;
        }
        if f1 < f2 {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + r * (hi - lo);
            f2 = f(x2);
        } else {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - r * (hi - lo);
            f1 = f(x1);
        }
    }
    if f1 >= f2 {
        (x1, f1)
    } else {
        (x2, f2)
    }
}

/// Scans one group over the speeds `xs` (increasing, > 0).
///
/// The indicator is sampled in order of speed up to its first sample >= 0 and no
/// further: [`scan_sampled`] reads no sample after that one (the onset is
/// bracketed below it and the local maxima searched before it), so the samples
/// left as NaN change nothing.
pub fn scan_group(p: &Params, group: Group, c: Criterion, xs: &[f64]) -> Result<Scan> {
    let mut us = vec![f64::NAN; xs.len()];
    for (u, &x) in us.iter_mut().zip(xs) {
        *u = indicator(&p.with(Param::Speed, x), c).map_or(f64::NAN, |t| t.0);
        if *u >= 0.0 {
            break;
        }
    }
    scan_sampled(p, group, c, xs, &us)
}

/// The scan with the indicator already sampled at `xs` (NaN where unknown).
/// Samples after the first one >= 0 are never read.
pub fn scan_sampled(
    p: &Params,
    group: Group,
    c: Criterion,
    xs: &[f64],
    us: &[f64],
) -> Result<Scan> {
    let n = xs.len();
    let first = us.iter().position(|&u| u >= 0.0);
    let mut near: Option<Near> = None;
    let end = first.unwrap_or(n);
    for j in 1..end.min(n - 1) {
        let (a, b, d) = (us[j - 1], us[j], us[j + 1]);
        if !(b < 0.0 && b >= a && b >= d) {
            continue;
        }
        let (xm, um) = maximise(p, c, xs[j - 1], xs[j + 1]);
        if um >= 0.0 {
            // a narrow window: its onset is the design's
            let onset = refine_onset(p, group, c, xs[j - 1], xm)?;
            if onset.is_some() {
                return Ok(Scan { onset, near });
            }
            continue;
        }
        if near.is_none_or(|q| um > q.value) {
            let label = indicator(&p.with(Param::Speed, xm), c).map_or(Label::Other, |t| t.2);
            near = Some(Near {
                value: um,
                v: xm,
                governing: Governing::of(group, label),
            });
        }
    }
    let onset = match first {
        None => None,
        Some(0) => {
            // failing at the first speed already: look below it, down to a
            // hundredth of it, scanned as the range is (windows included: a
            // window below the range is the design's onset too)
            let lo = xs[0] / 100.0;
            let n = super::MIN_SPEEDS;
            let sub: Vec<f64> = (0..n)
                .map(|i| {
                    if i + 1 == n {
                        xs[0]
                    } else {
                        lo + (xs[0] - lo) * i as f64 / (n - 1) as f64
                    }
                })
                .collect();
            let mut us = vec![f64::NAN; n];
            for (u, &x) in us.iter_mut().zip(&sub) {
                *u = indicator(&p.with(Param::Speed, x), c).map_or(f64::NAN, |t| t.0);
                if *u >= 0.0 {
                    break;
                }
            }
            let refined = match us.iter().position(|&u| u >= 0.0) {
                Some(k) if k > 0 => scan_sampled(p, group, c, &sub, &us)?
                    .onset
                    .filter(|o| o.refined),
                _ => None,
            };
            // failing from the lowest speed: the mode that fails there
            let failing = indicator(&p.with(Param::Speed, xs[0]), c);
            Some(refined.unwrap_or(Onset {
                v: xs[0],
                nu: failing.map_or(0.0, |t| t.1),
                governing: failing.map_or(Governing::Other, |t| Governing::of(group, t.2)),
                refined: false,
            }))
        }
        Some(i) => match refine_onset(p, group, c, xs[i - 1], xs[i])? {
            Some(o) => Some(o),
            None => Some(Onset {
                v: xs[i],
                nu: f64::NAN,
                governing: Governing::NotRefined,
                refined: false,
            }),
        },
    };
    Ok(Scan { onset, near })
}

/// Scans every group: the lowest onset, and the nearest approach below it.
pub fn scan(at: &[Params], groups: &[Group], c: Criterion, xs: &[f64]) -> Result<Scan> {
    let mut onset: Option<Onset> = None;
    let mut nears: Vec<Near> = Vec::new();
    for (p, g) in at.iter().zip(groups) {
        let s = scan_group(p, *g, c, xs)?;
        if let Some(o) = s.onset {
            if onset.is_none_or(|b| o.v < b.v) {
                onset = Some(o);
            }
        }
        nears.extend(s.near);
    }
    let below = onset.map_or(f64::INFINITY, |o| o.v);
    let near = nears
        .into_iter()
        .filter(|n| n.v < below)
        .max_by(|a, b| a.value.total_cmp(&b.value));
    Ok(Scan { onset, near })
}
