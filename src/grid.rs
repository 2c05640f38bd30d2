//! Grids over one, two or three parameters: axis specifications
//! (`NAME:START:END:COUNT[:log]`), fixed values (`NAME=VALUE`), and their
//! translation into the model's non-dimensional parameters.

use crate::error::{num, Error, Result};
use crate::model::{Param, Params, Units, Vehicle, GROUP_FLOOR, GROUP_LIMIT, SLUG};
use crate::vehicle::edit_distance;
use serde::Serialize;
use std::collections::BTreeMap;

pub use crate::model::{Quantity, QuantitySpec, Rule, QUANTITIES, QUANTITY_NAMES};

/// Names that are not axes, and exactly how to give what they mean: quantities the
/// model derives (conicity, profile radii), vehicle properties that are not swept,
/// and engineers' names for axes that exist.
const NOT_AXES: &[(&[&str], &str)] = &[
    (
        &["lambda", "conicity", "equivalent_conicity", "gamma"],
        "the conicity lambda enters the model only as the conicity group alpha = lambda l/r0 \
         (l half the contact-point spacing, r0 the rolling radius; wickens1965: alpha = 1.4286 lambda): \
         give alpha, or set `conicity` in a copy of the vehicle file",
    ),
    (
        &["delta0", "r_rail", "r'", "eps", "epsilon"],
        "the wheel and rail profiles enter the model as alpha (conicity group lambda l/r0) and epsg \
         (gravitational stiffness W eps l/(m V0^2), eps = l/(R - R')): give those, or change the \
         profile in a copy of the vehicle file",
    ),
    (
        &["v", "v0", "velocity", "u"],
        "the vehicle's speed is `speed`, in ft/s or m/s (the run's units)",
    ),
    (
        &["k", "ky", "stiffness", "lateral_stiffness"],
        "the suspension stiffness is `k2` (per side, lbf/ft or N/m; dimensional vehicles) or `eps2` \
         (non-dimensional, 2 k2 l^2/(m V0^2))",
    ),
    (
        &["c", "damper", "damping", "loss_factor"],
        "suspension damping is `g` (hysteretic loss factor), `c2` (viscous damper per side, lbf s/ft \
         or N s/m; dimensional vehicles) or `eta` (non-dimensional, 2 c2 l/(m V0))",
    ),
    (
        &[
            "mu", "mu_lat", "f", "f_lat", "rho", "sigma", "j", "h", "wheelbase", "m", "m_body",
            "mass", "c_body", "w", "l", "r0", "r", "axle_load", "gauge",
        ],
        "a property of the vehicle: change it in a copy of the vehicle file \
         (docs/MODEL.md §2 lists the fields)",
    ),
];

impl Quantity {
    pub fn parse(name: &str) -> Result<Quantity> {
        if let Some(q) = Quantity::lookup(name) {
            return Ok(q);
        }
        let axes = QUANTITY_NAMES.join(", ");
        let lower = name.to_lowercase();
        if let Some((_, how)) = NOT_AXES
            .iter()
            .find(|(names, _)| names.contains(&lower.as_str()))
        {
            return Err(Error::UnknownName {
                kind: "axis",
                name: name.to_string(),
                suggestion: None,
                message: format!(
                    "`{}` is not an axis: {how} (axes: {axes})",
                    name.escape_debug()
                ),
            });
        }
        let (nearest, d) = QUANTITY_NAMES
            .iter()
            .map(|n| (*n, edit_distance(&lower, n)))
            .min_by_key(|x| x.1)
            .unwrap();
        // a near spelling only: at most 2 edits, fewer than half the letters
        if d <= 2 && 2 * d < lower.chars().count().max(nearest.len()) {
            return Err(Error::UnknownName {
                kind: "axis",
                name: name.to_string(),
                suggestion: Some(nearest.to_string()),
                message: format!(
                    "unknown axis `{}`; did you mean `{nearest}`? (axes: {axes})",
                    name.escape_debug()
                ),
            });
        }
        Err(Error::UnknownName {
            kind: "axis",
            name: name.to_string(),
            suggestion: None,
            message: format!("unknown axis `{}` (axes: {axes})", name.escape_debug()),
        })
    }

    /// Checks a user value of this quantity; `what` names it in the message.
    pub(crate) fn check(self, what: &str, x: f64) -> Result<()> {
        if !x.is_finite() {
            return Err(Error::Request(format!(
                "{what}: must be a finite number, got {}",
                num(x)
            )));
        }
        let rule = match self.spec().rule {
            Rule::Positive(why) if x <= 0.0 => Some(format!("{} must be > 0 ({why})", self.name())),
            Rule::NonNegative if x < 0.0 => Some("must be >= 0".to_string()),
            _ => None,
        };
        match rule {
            Some(r) => Err(Error::Request(format!("{what}: {r}, got {}", num(x)))),
            None => Ok(()),
        }
    }

    /// The user value of a non-dimensional model value (inverse of [`Quantity::to_model`]).
    pub fn from_model(self, x: f64, vehicle: &Vehicle, units: Units) -> f64 {
        match self {
            Quantity::Speed => x * vehicle.v0 / units.length(),
            Quantity::K2 | Quantity::C2 => {
                // to_model is linear: divide by the model value of one unit
                let one = self.to_model(1.0, vehicle, units).unwrap_or(f64::NAN);
                x / one
            }
            _ => x,
        }
    }

    /// The non-dimensional model value of a user value.
    pub fn to_model(self, x: f64, vehicle: &Vehicle, units: Units) -> Result<f64> {
        Ok(match self {
            Quantity::Speed => x * units.length() / vehicle.v0,
            Quantity::K2 => {
                // eps2 = 2 k2 l^2 / (m V0^2), all in SI
                let m_kg = wheelset_mass_kg(vehicle, "k2")?;
                let k2_si = match units {
                    Units::Imperial => x * crate::model::LBF / crate::model::FT,
                    Units::Si => x,
                };
                2.0 * k2_si * vehicle.l * vehicle.l / (m_kg * vehicle.v0 * vehicle.v0)
            }
            Quantity::C2 => {
                // eta = 2 c2 l / (m V0), all in SI
                let m_kg = wheelset_mass_kg(vehicle, "c2")?;
                let c2_si = match units {
                    Units::Imperial => x * crate::model::LBF / crate::model::FT,
                    Units::Si => x,
                };
                2.0 * c2_si * vehicle.l / (m_kg * vehicle.v0)
            }
            _ => x,
        })
    }
}

/// The wheelset mass in kg, which k2 and c2 need to become eps2 and eta.
fn wheelset_mass_kg(vehicle: &Vehicle, what: &str) -> Result<f64> {
    let d = vehicle.dimensional.as_ref().ok_or_else(|| {
        Error::Request(format!(
            "axis {what} needs a vehicle given by [dimensional] parameters (the wheelset mass); \
             vehicle {} is non-dimensional: use {}",
            vehicle.name,
            if what == "k2" { "eps2" } else { "eta" }
        ))
    })?;
    Ok(match d.units {
        Units::Imperial => d.m * SLUG,
        Units::Si => d.m,
    })
}

/// One grid axis in the user's units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axis {
    pub quantity: Quantity,
    pub start: f64,
    pub end: f64,
    pub count: usize,
    pub log: bool,
}

/// A `--speed` range as an axis: `START:END:COUNT[:log]` (locus's and design's
/// form) gets the `speed:` prefix of the axis form, which is also taken as given.
pub fn speed_spec(spec: &str) -> std::borrow::Cow<'_, str> {
    let first = spec.split(':').next().unwrap_or_default();
    if first.trim().parse::<f64>().is_ok() {
        format!("speed:{spec}").into()
    } else {
        spec.into()
    }
}

/// A refusal of `speed_spec(spec)` worded for `spec` as the user gave it: the
/// `speed:` prefix the user did not type left out, and the short form named.
pub fn speed_error(e: Error, spec: &str) -> Error {
    let full = speed_spec(spec);
    if full == spec {
        return e;
    }
    let reworded = |m: String| {
        m.replace(&format!(" {full}"), &format!(" {spec}")).replace(
            "expected NAME:START:END:COUNT[:log], e.g. speed:",
            "expected START:END:COUNT[:log] or speed:START:END:COUNT[:log], e.g. ",
        )
    };
    match e {
        Error::Request(m) => Error::Request(reworded(m)),
        Error::Flag { flag, message } => Error::Flag {
            flag,
            message: reworded(message),
        },
        e => e,
    }
}

/// Parses a `--speed` range in either form ([`speed_spec`]), its refusals
/// worded for the text as given ([`speed_error`]).
pub fn parse_speed_axis(spec: &str, flag: &str) -> Result<Axis> {
    let full = speed_spec(spec);
    let n = spec.split(':').count();
    if full != spec && n != 3 && n != 4 {
        // the fields as typed, not as the axis form with its name added
        return Err(Error::flag_value(
            flag,
            format!(
                "{flag} {spec}: has {n} field{} (expected START:END:COUNT[:log] or speed:START:END:COUNT[:log], e.g. 10:250:512)",
                if n == 1 { "" } else { "s" }
            ),
        ));
    }
    Axis::parse(&full, flag).map_err(|e| speed_error(e, spec))
}

/// Largest COUNT of one axis.
pub const MAX_AXIS_COUNT: usize = 1 << 20;
/// Largest number of grid points.
pub const MAX_POINTS: u64 = 1 << 36;

impl Axis {
    /// Parses `NAME:START:END:COUNT[:log]`; `flag` (e.g. "--x") names it in errors.
    pub fn parse(spec: &str, flag: &str) -> Result<Axis> {
        let parts: Vec<&str> = spec.split(':').collect();
        let bad = |why: String| {
            Error::flag_value(
                flag,
                format!(
                    "{flag} {spec}: {why} (expected NAME:START:END:COUNT[:log], e.g. speed:10:250:512)"
                ),
            )
        };
        if parts.len() != 4 && parts.len() != 5 {
            return Err(bad(format!("has {} fields", parts.len())));
        }
        let quantity = Quantity::parse(parts[0]).map_err(|e| bad(e.to_string()))?;
        let num = |s: &str, what: &str| -> Result<f64> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| bad(format!("{what} `{s}` is not a number")))
        };
        // + 0.0: -0 is 0
        let start = num(parts[1], "START")? + 0.0;
        let end = num(parts[2], "END")? + 0.0;
        let count: usize = parts[3].trim().parse().map_err(|_| {
            let c = parts[3].trim();
            if !c.is_empty() && c.bytes().all(|b| b.is_ascii_digit()) {
                bad(format!("COUNT must be <= {MAX_AXIS_COUNT}, got {c}"))
            } else {
                bad(format!("COUNT `{}` is not a whole number", parts[3]))
            }
        })?;
        let log = match parts.get(4).map(|s| s.trim()) {
            None => false,
            Some("log") => true,
            Some("lin") => false,
            Some(other) => return Err(bad(format!("spacing `{other}` must be `log` or `lin`"))),
        };
        let axis = Axis {
            quantity,
            start,
            end,
            count,
            log,
        };
        axis.validate(flag).map_err(|e| bad(e.to_string()))?;
        Ok(axis)
    }

    pub fn validate(&self, flag: &str) -> Result<()> {
        let q = self.quantity;
        q.check(&format!("{flag} START"), self.start)?;
        q.check(&format!("{flag} END"), self.end)?;
        if self.count < 2 {
            return Err(Error::Request(format!(
                "COUNT must be >= 2, got {}",
                self.count
            )));
        }
        if self.count > MAX_AXIS_COUNT {
            return Err(Error::Request(format!(
                "COUNT must be <= {MAX_AXIS_COUNT}, got {}",
                self.count
            )));
        }
        if self.start >= self.end {
            return Err(Error::Request(format!(
                "START {} must be below END {}",
                num(self.start),
                num(self.end)
            )));
        }
        if self.log && self.start <= 0.0 {
            return Err(Error::Request(format!(
                "a log axis cannot reach or cross zero, got START {}",
                num(self.start)
            )));
        }
        if !(self.end - self.start).is_finite() {
            // the points between would be computed as infinite
            return Err(Error::Request(format!(
                "the range from START {} to END {} is wider than a number holds",
                num(self.start),
                num(self.end)
            )));
        }
        Ok(())
    }

    /// The i-th value in user units. A linear axis through zero (alpha) gives 0
    /// exactly where rounding would leave a value a millionth of a step from it.
    pub fn value(&self, i: usize) -> f64 {
        // the ends as typed (exp(ln 1000) is 999.9999999999998)
        if i + 1 == self.count {
            return self.end;
        }
        if i == 0 {
            return self.start;
        }
        let t = i as f64 / (self.count - 1) as f64;
        if self.log {
            (self.start.ln() + t * (self.end.ln() - self.start.ln())).exp()
        } else {
            let x = self.start + t * (self.end - self.start);
            let step = (self.end - self.start) / (self.count - 1) as f64;
            if self.start < 0.0 && self.end > 0.0 && x.abs() <= 1e-6 * step {
                0.0
            } else {
                x
            }
        }
    }

    pub fn values(&self) -> Vec<f64> {
        (0..self.count).map(|i| self.value(i)).collect()
    }
}

/// A fixed value `NAME=VALUE`.
pub fn parse_fixed(spec: &str) -> Result<(Quantity, f64)> {
    let bad = |message: String| Error::flag_value("--fixed", message);
    let (name, value) = spec
        .split_once('=')
        .ok_or_else(|| bad(format!("--fixed {spec}: expected NAME=VALUE, e.g. g=0.5")))?;
    let q = Quantity::parse(name.trim()).map_err(|e| bad(format!("--fixed {spec}: {e}")))?;
    let x: f64 = value
        .trim()
        .parse::<f64>()
        .map_err(|_| bad(format!("--fixed {spec}: `{value}` is not a number")))?
        + 0.0; // -0 is 0
    q.check(&format!("--fixed {}", q.name()), x)
        .map_err(|e| bad(e.to_string()))?;
    Ok((q, x))
}

/// The model value `m` of the user value `x` must be 0 (where zero is allowed at
/// all) or lie within [`GROUP_FLOOR`]..[`GROUP_LIMIT`] in magnitude, the range the
/// README promises: outside it the polynomial's coefficients overflow or lose
/// their meaning (speed 1e-300: a non-finite coefficient; kappa 5e-324: no roots).
pub(crate) fn check_range(q: Quantity, x: f64, m: f64, units: Units, what: &str) -> Result<()> {
    // the slack lets the rounding of a log axis or a unit conversion pass at the ends
    let (lo, hi) = (GROUP_FLOOR * (1.0 - 1e-12), GROUP_LIMIT * (1.0 + 1e-12));
    if m == 0.0 || (lo..=hi).contains(&m.abs()) {
        return Ok(());
    }
    let unit = q.unit(units);
    let given = if unit == "-" {
        num(x)
    } else {
        format!("{} {unit}", num(x))
    };
    let model = if m == x {
        String::new()
    } else {
        format!(" ({m:.3e} non-dimensional)")
    };
    // a speed of 0 is refused by its own rule (speed must be > 0)
    let zero = if q == Quantity::Speed { "" } else { "be 0 or " };
    Err(Error::Request(format!(
        "{what}: {} = {given}{model} must {zero}lie within 1e-9..1e9 in magnitude (the range the characteristic polynomial is computed in; check the units)",
        q.name()
    )))
}

/// A complete grid: 1-3 axes (x first), fixed values, units.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub axes: Vec<Axis>,
    pub fixed: Vec<(Quantity, f64)>,
    pub units: Units,
}

impl Grid {
    pub fn new(axes: Vec<Axis>, fixed: Vec<(Quantity, f64)>, units: Units) -> Result<Grid> {
        if axes.is_empty() || axes.len() > 3 {
            return Err(Error::Request(format!(
                "a grid has 1 to 3 axes (--x, --y, --z), got {}",
                axes.len()
            )));
        }
        let mut seen: Vec<Param> = Vec::new();
        for a in &axes {
            let p = a.quantity.param();
            if seen.contains(&p) {
                return Err(Error::Request(format!(
                    "axis {} sets the same parameter as another axis",
                    a.quantity.name()
                )));
            }
            seen.push(p);
        }
        for (q, _) in &fixed {
            if seen.contains(&q.param()) {
                return Err(Error::flag_value(
                    "--fixed",
                    format!(
                        "--fixed {}: that parameter is already an axis (or fixed twice)",
                        q.name()
                    ),
                ));
            }
            seen.push(q.param());
        }
        let points = axes.iter().map(|a| a.count as u64).product::<u64>();
        if points > MAX_POINTS {
            return Err(Error::Request(format!(
                "grid of {points} points is larger than the {MAX_POINTS} huntmap handles"
            )));
        }
        if !seen.contains(&Param::Speed) {
            return Err(Error::Request(
                "speed is neither an axis nor fixed: give --x speed:START:END:COUNT or --fixed speed=VALUE"
                    .into(),
            ));
        }
        Ok(Grid { axes, fixed, units })
    }

    pub fn nx(&self) -> usize {
        self.axes[0].count
    }
    pub fn ny(&self) -> usize {
        self.axes.get(1).map_or(1, |a| a.count)
    }
    pub fn nz(&self) -> usize {
        self.axes.get(2).map_or(1, |a| a.count)
    }
    pub fn points(&self) -> u64 {
        (self.nx() * self.ny()) as u64 * self.nz() as u64
    }

    /// numpy shape of a field: (nx,), (ny, nx) or (nz, ny, nx).
    pub fn shape(&self) -> Vec<usize> {
        self.axes.iter().rev().map(|a| a.count).collect()
    }

    /// The fixed parameters of one group: the vehicle's values overridden by
    /// `--fixed`; axis parameters are set per point.
    pub fn base_params(&self, vehicle: &Vehicle, group: crate::model::Group) -> Result<Params> {
        let mut p = vehicle.params(group, 1.0);
        for &(q, x) in &self.fixed {
            let m = q.to_model(x, vehicle, self.units)?;
            check_range(
                q,
                x,
                m,
                self.units,
                &format!("--fixed {}={}", q.name(), num(x)),
            )
            .map_err(|e| Error::flag_value("--fixed", e.to_string()))?;
            p = p.with(q.param(), m);
        }
        self.check_one_damping_law(&p)?;
        Ok(p)
    }

    /// A hysteretic loss factor g and a viscous damper (eta, c2) together are two
    /// damping laws at once, which vehicle files refuse: refused here too, whether
    /// they come from axes, `--fixed` values or the vehicle.
    fn check_one_damping_law(&self, p: &Params) -> Result<()> {
        let source = |params: &[Param], value: f64, name: &str| -> Option<String> {
            if let Some(a) = self
                .axes
                .iter()
                .find(|a| params.contains(&a.quantity.param()))
            {
                return Some(format!("axis {}", a.quantity.name()));
            }
            if let Some((q, x)) = self.fixed.iter().find(|(q, _)| params.contains(&q.param())) {
                return (*x != 0.0).then(|| format!("--fixed {}={}", q.name(), num(*x)));
            }
            (value != 0.0).then(|| format!("the vehicle's {name} = {}", num(value)))
        };
        if let (Some(h), Some(v)) = (
            source(&[Param::G], p.g, "g"),
            source(&[Param::Eta], p.eta, "eta"),
        ) {
            return Err(Error::Request(format!(
                "{h} and {v} mix hysteretic (g) and viscous (eta, c2) damping, which vehicle files refuse too: give g=0 with a damper, or eta=0 with a loss factor"
            )));
        }
        Ok(())
    }

    /// Model values of axis `i`.
    pub fn model_values(&self, i: usize, vehicle: &Vehicle) -> Result<Vec<f64>> {
        let a = &self.axes[i];
        let q = a.quantity;
        for (end, x) in [("START", a.start), ("END", a.end)] {
            let m = q.to_model(x, vehicle, self.units)?;
            check_range(q, x, m, self.units, &format!("axis {} {end}", q.name()))?;
        }
        a.values()
            .into_iter()
            .enumerate()
            .map(|(k, x)| {
                let m = q.to_model(x, vehicle, self.units)?;
                let what = format!("axis {} (value {} of {})", q.name(), k + 1, a.count);
                check_range(q, x, m, self.units, &what)?;
                Ok(m)
            })
            .collect()
    }

    /// The axes' schema: role, name, unit, range, count, spacing, numpy axis.
    pub fn axes_schema(&self) -> Vec<AxisJson> {
        let n = self.axes.len();
        self.axes
            .iter()
            .zip(["x", "y", "z"])
            .enumerate()
            .map(|(i, (a, role))| AxisJson {
                count: a.count,
                end: a.end,
                name: a.quantity.name(),
                numpy_axis: Some(n - 1 - i),
                role: Some(role),
                spacing: if a.log { "log" } else { "linear" },
                start: a.start,
                unit: a.quantity.unit(self.units),
            })
            .collect()
    }

    /// The fixed values' schema: name -> {unit, value}.
    pub fn fixed_schema(&self) -> BTreeMap<&'static str, ValueJson> {
        self.fixed
            .iter()
            .map(|(q, x)| {
                (
                    q.name(),
                    ValueJson {
                        unit: q.unit(self.units),
                        value: *x,
                    },
                )
            })
            .collect()
    }

    /// The axes as JSON: role, name, unit, range, count, spacing, numpy axis.
    pub fn axes_json(&self) -> serde_json::Value {
        serde_json::to_value(self.axes_schema()).expect("the axis schema is JSON")
    }

    /// The fixed values as JSON: name -> {value, unit}.
    pub fn fixed_json(&self) -> serde_json::Value {
        serde_json::to_value(self.fixed_schema()).expect("the fixed-value schema is JSON")
    }
}

/// One axis in a sidecar (map, sweep, boundary and design JSON). Fields in the
/// sorted order serde_json's `Value` writes them in.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AxisJson {
    pub count: usize,
    pub end: f64,
    pub name: &'static str,
    /// The numpy axis of the field along it (absent for an axis reduced along).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub numpy_axis: Option<usize>,
    /// "x", "y" or "z" (absent for an axis reduced along).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub role: Option<&'static str>,
    /// "log" or "linear".
    pub spacing: &'static str,
    pub start: f64,
    pub unit: &'static str,
}

/// A value with its unit ("-" when non-dimensional).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ValueJson {
    pub unit: &'static str,
    pub value: f64,
}
