//! The physical spectrum at a speed, critical speeds over a speed range and the mode
//! shape of each.
//!
//! Positive-frequency rule (docs/MODEL.md §3, extended to any vehicle): with loss factors
//! the stiffness K + i K_loss holds for harmonic motion of positive frequency, so of
//! the complex state matrix only the eigenvalues with Im s > 0 are physical. At zero
//! frequency hysteretic damping dissipates nothing, so the non-oscillatory modes are
//! the real eigenvalues of the real state matrix (loss factors dropped). Without
//! loss factors the state matrix is real and both sets are its eigenvalues with
//! Im s >= 0 (each conjugate pair once).

use super::assemble::{complex_state_matrix, real_state_matrix, StateMatrix};
use super::eigen::{complex_eigenvalues, eigenvector, real_eigenvalues};
use super::file::GeneralVehicle;
use super::C64;
use crate::error::{Error, Result};

/// Where a physical eigenvalue comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Source {
    /// The real state matrix (no loss factors), Im s >= 0.
    Real,
    /// The complex state matrix with loss factors, Im s > 0.
    Hysteretic,
    /// A real eigenvalue of the real state matrix of a vehicle with loss factors.
    Static,
}

/// One physical eigenvalue: growth rate Re s (1/s), angular frequency Im s (rad/s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mode {
    pub s: C64,
    pub source: Source,
}

/// The physical eigenvalues at one speed (the file's length unit per second).
pub fn spectrum(v: &GeneralVehicle, speed: f64) -> Result<Vec<Mode>> {
    Ok(spectrum_with_matrices(v, speed)?.0)
}

/// A spectrum and the state matrices it came from, for eigenvectors: the real
/// one, and the complex one where the vehicle has loss factors.
pub type Spectrum = (Vec<Mode>, StateMatrix<f64>, Option<StateMatrix<C64>>);

/// [`spectrum`] with its state matrices ([`Spectrum`]).
pub fn spectrum_with_matrices(v: &GeneralVehicle, speed: f64) -> Result<Spectrum> {
    let what = |k: &str| {
        format!(
            "vehicle {} at {speed} {}/s, {k} state matrix",
            v.name,
            unit_len(v)
        )
    };
    let a0 = real_state_matrix(v, speed)?;
    let e0 = real_eigenvalues(&without_free_states(&a0.a), &what("real"))?;
    if !v.hysteretic() {
        let modes = e0
            .into_iter()
            .filter(|s| s.im >= 0.0)
            .map(|s| Mode {
                s,
                source: Source::Real,
            })
            .collect();
        return Ok((modes, a0, None));
    }
    let ag = complex_state_matrix(v, speed)?;
    let eg = complex_eigenvalues(&without_free_states(&ag.a), &what("complex"))?;
    let modes = eg
        .into_iter()
        .filter(|s| s.im > 0.0)
        .map(|s| Mode {
            s,
            source: Source::Hysteretic,
        })
        .chain(e0.into_iter().filter(|s| s.im == 0.0).map(|s| Mode {
            s,
            source: Source::Static,
        }))
        .collect();
    Ok((modes, a0, Some(ag)))
}

/// The first of `indices` (file order) whose `value` is the largest to 1e-9:
/// of two equal values (wheelsets in antiphase) the same one at every speed,
/// whichever rounding makes larger.
pub(crate) fn first_of_largest(
    indices: impl Iterator<Item = usize> + Clone,
    value: impl Fn(usize) -> f64,
) -> Option<usize> {
    let top = indices.clone().map(&value).fold(0.0, f64::max);
    indices.clone().find(|&i| value(i) >= (1.0 - 1e-9) * top)
}

/// The state matrix without its free states: a state whose column is exactly
/// zero (in the rows still kept) is an eigenvalue 0 exactly, and deleting its row
/// and column leaves every other eigenvalue as it was (the matrix is block
/// triangular with that state first). These are the positions of coordinates no
/// spring or creep force acts on (a member not tied laterally or in yaw), then
/// their velocities where nothing damps them either: motions without restoring
/// force, neutral, whose computed eigenvalues would otherwise be rounding about 0
/// (of order sqrt(eps) for the double zero of an undamped one) and could read
/// as unstable. Repeated until no such column is left; exact, with no tolerance.
pub fn without_free_states<T: nalgebra::Scalar + Copy + Default + PartialEq>(
    a: &nalgebra::DMatrix<T>,
) -> nalgebra::DMatrix<T> {
    let keep = kept_states(a);
    if keep.len() == a.nrows() {
        return a.clone();
    }
    nalgebra::DMatrix::from_fn(keep.len(), keep.len(), |i, j| a[(keep[i], keep[j])])
}

/// The states [`without_free_states`] keeps, ascending.
pub fn kept_states<T: nalgebra::Scalar + Copy + Default + PartialEq>(
    a: &nalgebra::DMatrix<T>,
) -> Vec<usize> {
    let mut keep: Vec<usize> = (0..a.nrows()).collect();
    loop {
        let free = keep
            .iter()
            .position(|&j| keep.iter().all(|&i| a[(i, j)] == T::default()));
        match free {
            Some(k) => {
                keep.remove(k);
            }
            None => return keep,
        }
    }
}

fn unit_len(v: &GeneralVehicle) -> &'static str {
    match v.units {
        crate::model::Units::Imperial => "ft",
        crate::model::Units::Si => "m",
    }
}

/// Growth rates below this count as zero (free rigid-body modes give eigenvalues of
/// the size of rounding): 16 eps times the largest |s|.
pub(crate) fn zero_tol(modes: &[Mode]) -> f64 {
    zero_tol_of(modes.iter().map(|m| m.s))
}

/// [`zero_tol`] of a set of eigenvalues.
pub(crate) fn zero_tol_of(s: impl Iterator<Item = C64>) -> f64 {
    16.0 * f64::EPSILON * s.map(|s| s.norm()).fold(0.0, f64::max)
}

/// Number of physical modes with a positive growth rate.
pub fn unstable_count(modes: &[Mode]) -> usize {
    let tol = zero_tol(modes);
    modes.iter().filter(|m| m.s.re > tol).count()
}

/// The mode with the largest growth rate among those that are not marginal:
/// a mode within [`zero_tol`] of the imaginary axis (an oscillator that no
/// damping or creep force reaches: its growth rate is rounding, of either
/// sign) is neither stable nor unstable, and is left out, as
/// [`unstable_count`] leaves it out. None where every mode is marginal.
pub fn growth_mode(modes: &[Mode]) -> Option<&Mode> {
    let tol = zero_tol(modes);
    modes
        .iter()
        .filter(|m| m.s.re.abs() > tol)
        .max_by(|a, b| a.s.re.total_cmp(&b.s.re))
}

/// The largest growth rate (1/s), of [`growth_mode`]: positive exactly where
/// [`unstable_count`] is not zero. 0 where every mode is marginal, -inf where
/// there is none.
pub fn largest_growth(modes: &[Mode]) -> f64 {
    match growth_mode(modes) {
        Some(m) => m.s.re,
        None if modes.is_empty() => f64::NEG_INFINITY,
        None => 0.0,
    }
}

/// Amplitude and phase of one coordinate in a mode shape.
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeEntry {
    pub member: String,
    /// "lateral" or "yaw".
    pub coordinate: &'static str,
    pub amplitude: f64,
    /// Unit of `amplitude`: "-" for the reference coordinate's kind, rad/m (rad/ft) or m/rad (ft/rad).
    pub unit: String,
    /// Phase relative to the reference coordinate, degrees in (-180, 180].
    pub phase_deg: f64,
}

/// A critical speed: a physical mode crosses Re s = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Critical {
    /// In the vehicle file's length unit per second.
    pub speed: f64,
    pub speed_m_s: f64,
    pub speed_ft_s: f64,
    pub frequency_hz: f64,
    /// The eigenvalue at the critical speed.
    pub s: C64,
    /// Instability sets in as speed rises through it (false: a mode restabilises).
    pub onset: bool,
    /// Number of unstable modes just below and just above.
    pub unstable_below: usize,
    pub unstable_above: usize,
    pub source: Source,
    /// Normalised to unit amplitude and zero phase of the largest lateral
    /// displacement (of the largest yaw where no member moves laterally).
    pub mode_shape: Vec<ShapeEntry>,
    /// ||(A - s I) x|| / (||A|| ||x||) of the eigenvector.
    pub residual: f64,
}

/// The result of a speed search.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// Searched range, m/s.
    pub range_m_s: (f64, f64),
    pub samples: usize,
    pub unstable_at_start: usize,
    pub unstable_at_end: usize,
    pub critical: Vec<Critical>,
}

/// Default speed range of `huntmap report` for vehicles of members, m/s.
pub const DEFAULT_RANGE_M_S: (f64, f64) = (0.1, 500.0);
/// Default number of log-spaced speed samples.
pub const DEFAULT_SAMPLES: usize = 2000;

/// Critical speeds over [lo, hi] m/s: the number of unstable physical modes at
/// `samples` log-spaced speeds; each change is refined by bisection to adjacent f64
/// speeds.
pub fn critical_speeds(
    v: &GeneralVehicle,
    range_m_s: (f64, f64),
    samples: usize,
) -> Result<Analysis> {
    let (lo, hi) = range_m_s;
    if !(lo > 0.0 && hi > lo && hi.is_finite()) {
        return Err(Error::Request(format!(
            "speed range {lo}:{hi} m/s: needs 0 < START < END"
        )));
    }
    if samples < 2 {
        return Err(Error::Request(format!(
            "speed samples: needs at least 2, got {samples}"
        )));
    }
    let len = v.units.length();
    let (a, b) = (lo / len, hi / len);
    // the lowest speed has the largest creep damping: every rate bounded there
    super::file::check_rates(v, a, &format!("vehicle {}", v.name))?;
    let speeds: Vec<f64> = (0..samples)
        .map(|i| {
            if i + 1 == samples {
                b
            } else {
                a * (b / a).powf(i as f64 / (samples - 1) as f64)
            }
        })
        .collect();
    let counts = speeds
        .iter()
        .map(|&s| spectrum(v, s).map(|m| unstable_count(&m)))
        .collect::<Result<Vec<_>>>()?;
    // (speed, unstable modes below, above, the bisection's bracket) of each
    // change of the count
    let mut crossings: Vec<Crossing> = Vec::new();
    for i in 0..samples - 1 {
        // one interval may hold several crossings: take them from below, one by one
        let (mut l, mut cl) = (speeds[i], counts[i]);
        let (top, ctop) = (speeds[i + 1], counts[i + 1]);
        while cl != ctop {
            let (mut lo, mut h, mut ch) = (l, top, ctop);
            for _ in 0..200 {
                let m = 0.5 * (lo + h);
                if m <= lo || m >= h {
                    break;
                }
                let cm = unstable_count(&spectrum(v, m)?);
                if cm == cl {
                    lo = m;
                } else {
                    h = m;
                    ch = cm;
                }
            }
            crossings.push(Crossing {
                speed: 0.5 * (lo + h),
                below: cl,
                above: ch,
                bracket: (lo, h),
            });
            if h >= top {
                break;
            }
            l = h;
            cl = ch;
        }
    }
    let mut critical = Vec::new();
    for c in merge_coincident(crossings) {
        critical.push(describe(v, &c)?);
    }
    Ok(Analysis {
        range_m_s,
        samples,
        unstable_at_start: counts[0],
        unstable_at_end: counts[samples - 1],
        critical,
    })
}

/// A change of the unstable count along speed: at `speed` (the middle of the
/// bisection's last `bracket`, the file's length unit per s), from `below`
/// unstable modes to `above`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Crossing {
    pub speed: f64,
    pub below: usize,
    pub above: usize,
    pub bracket: (f64, f64),
}

/// Changes of the unstable count within 1e-9 of each other's speed are one
/// crossing, from the first's count below to the last's above (its bracket from
/// the first's low end to the last's high end); where the two counts are equal
/// nothing crosses (dropped). Identical modes (identical wheelsets each on its
/// own springs) cross at one speed, where bisection of the count meets rounding
/// of the repeated eigenvalue: 0 -> 4, 4 -> 3, ... 5 -> 6 within a few ulps,
/// read as windows of stability.
pub fn merge_coincident(crossings: Vec<Crossing>) -> Vec<Crossing> {
    let mut out: Vec<Crossing> = Vec::new();
    for c in crossings {
        // a cluster's entry keeps its first crossing's speed
        match out.last_mut() {
            Some(last) if (c.speed - last.speed).abs() <= 1e-9 * last.speed.abs() => {
                last.above = c.above;
                last.bracket.1 = c.bracket.1;
            }
            _ => out.push(c),
        }
    }
    out.retain(|c| c.below != c.above);
    out
}

/// The crossing mode at a critical speed, its frequency and mode shape.
///
/// The mode is found on the side of the bracket with more unstable modes: the
/// unstable mode there nearest the imaginary axis (the one that has just
/// crossed), then the mode at the critical speed nearest it. (The mode of least
/// |Re s| at the critical speed itself can be another: an undamped oscillator,
/// always on the axis, or a mode of enormous mass.)
fn describe(v: &GeneralVehicle, c: &Crossing) -> Result<Critical> {
    let (modes, real, complex) = spectrum_with_matrices(v, c.speed)?;
    let side = if c.above > c.below {
        c.bracket.1
    } else {
        c.bracket.0
    };
    let side_modes = spectrum(v, side)?;
    let tol = zero_tol(&side_modes);
    let crossed = side_modes
        .iter()
        .filter(|m| m.s.re > tol)
        .min_by(|x, y| x.s.re.total_cmp(&y.s.re))
        .map(|m| m.s);
    let mode = match crossed {
        Some(t) => modes
            .iter()
            .min_by(|x, y| (x.s - t).norm().total_cmp(&(y.s - t).norm())),
        None => modes
            .iter()
            .min_by(|x, y| x.s.re.abs().total_cmp(&y.s.re.abs())),
    }
    .copied()
    .ok_or_else(|| Error::Numerical("no modes".into()))?;
    let sm = match (mode.source, complex) {
        (Source::Hysteretic, Some(c)) => c,
        _ => real.complexified(),
    };
    let (x, residual) = eigenvector(&sm.a, mode.s);
    let q = sm.displacement(&x);
    let len = v.units.length();
    let speed = c.speed;
    Ok(Critical {
        speed,
        speed_m_s: speed * len,
        speed_ft_s: speed * len / crate::model::FT,
        frequency_hz: mode.s.im.abs() / (2.0 * std::f64::consts::PI),
        s: mode.s,
        onset: c.above > c.below,
        unstable_below: c.below,
        unstable_above: c.above,
        source: mode.source,
        mode_shape: shape(v, &q),
        residual,
    })
}

/// Amplitude and phase per member and coordinate, normalised (see [`Critical::mode_shape`]).
pub fn shape(v: &GeneralVehicle, q: &nalgebra::DVector<C64>) -> Vec<ShapeEntry> {
    let n = q.len();
    // the reference: the first coordinate of the kind with the largest amplitude
    let pick =
        |parity: usize| first_of_largest((0..n).filter(move |i| i % 2 == parity), |i| q[i].norm());
    let qmax = q.iter().map(|z| z.norm()).fold(0.0, f64::max);
    let lat = pick(0).filter(|&i| q[i].norm() > 1e-9 * qmax);
    let (r, lateral_ref) = match lat {
        Some(i) => (i, true),
        None => (pick(1).unwrap_or(0), false),
    };
    let z = if q[r].norm() > 0.0 {
        q[r]
    } else {
        C64::new(1.0, 0.0)
    };
    let l = unit_len(v);
    (0..n)
        .map(|i| {
            let mut w = q[i] / z;
            // components below the eigenvector's accuracy are zero (amplitude and phase)
            if w.norm() < 1e-9 {
                w = C64::new(0.0, 0.0);
            }
            let is_lat = i % 2 == 0;
            let unit = match (is_lat, lateral_ref) {
                (true, true) | (false, false) => "-".to_string(),
                (false, true) => format!("rad/{l}"),
                (true, false) => format!("{l}/rad"),
            };
            let mut phase = w.arg().to_degrees();
            if phase <= -180.0 {
                phase += 360.0;
            }
            ShapeEntry {
                member: v.members[i / 2].name.clone(),
                coordinate: if is_lat { "lateral" } else { "yaw" },
                amplitude: w.norm(),
                unit,
                phase_deg: if w.norm() == 0.0 { 0.0 } else { phase + 0.0 },
            }
        })
        .collect()
}
