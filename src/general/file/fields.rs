//! The keys each table of the file may have, and reading them: unknown keys with
//! the nearest valid one, numbers, required fields reported all at once, the
//! arrays of tables, member and element names.

use crate::error::{Error, Result};
use crate::model::Units;
use crate::vehicle::{check_text, edit_distance};
use toml::{Table, Value};

pub(super) const TOP: &[&str] = &[
    "name",
    "description",
    "units",
    "wheelset",
    "body",
    "spring",
    "damper",
];
pub(super) const WHEELSET: &[&str] = &[
    "name",
    "x",
    "mass",
    "yaw_inertia",
    "rolling_radius",
    "half_gauge",
    "conicity",
    "R",
    "R_rail",
    "delta0",
    "f11",
    "f22",
    "gravitational_stiffness",
    "axle_load",
];
pub(super) const BODY: &[&str] = &["name", "x", "mass", "yaw_inertia"];
pub(super) const SPRING: &[&str] = &[
    "name",
    "between",
    "direction",
    "at",
    "mirrored",
    "stiffness",
    "loss_factor",
];
pub(super) const DAMPER: &[&str] = &["name", "between", "direction", "at", "mirrored", "damping"];

pub(super) fn malformed(context: &str, message: String) -> Error {
    Error::Malformed {
        context: context.to_string(),
        message,
    }
}

pub(super) fn unknown_keys(context: &str, prefix: &str, t: &Table, valid: &[&str]) -> Result<()> {
    for key in t.keys() {
        if !valid.contains(&key.as_str()) {
            let nearest = valid
                .iter()
                .min_by_key(|v| edit_distance(&key.to_lowercase(), &v.to_lowercase()))
                .copied()
                .unwrap_or("");
            return Err(malformed(
                context,
                format!("unknown field `{prefix}{key}`; did you mean `{prefix}{nearest}`?"),
            ));
        }
    }
    Ok(())
}

/// The fields of one table, read with its name as the error prefix.
pub(super) struct Fields<'a> {
    pub(super) context: &'a str,
    pub(super) prefix: String,
    pub(super) t: &'a Table,
    pub(super) missing: Vec<String>,
}

impl<'a> Fields<'a> {
    pub(super) fn number(&self, key: &str) -> Result<Option<f64>> {
        let field = format!("{}{key}", self.prefix);
        match self.t.get(key) {
            None => Ok(None),
            Some(Value::Float(x)) if x.is_finite() => Ok(Some(*x)),
            Some(Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(Value::Float(x)) => Err(Error::invalid(
                self.context,
                field,
                x,
                "must be a finite number",
            )),
            Some(v) => Err(Error::invalid(
                self.context,
                field,
                crate::vehicle::read::value_text(v),
                "must be a number",
            )),
        }
    }
    /// Remembers a missing field, once: a field two rules need (R_rail for the
    /// conicity and for the gravitational stiffness) is listed with the first's
    /// reason.
    pub(super) fn miss(&mut self, key: &str, what: &str) {
        let name = format!("`{}{key}`", self.prefix);
        if !self
            .missing
            .iter()
            .any(|m| m.starts_with(&format!("{name} (")))
        {
            self.missing.push(format!("{name} ({what})"));
        }
    }
    /// A required number; a missing one is remembered (all are reported at once).
    pub(super) fn required(&mut self, key: &str, what: &str) -> Result<f64> {
        match self.number(key)? {
            Some(x) => Ok(x),
            None => {
                self.miss(key, what);
                Ok(f64::NAN)
            }
        }
    }
    pub(super) fn check(&self, key: &str, x: f64, ok: bool, rule: &str) -> Result<()> {
        if ok || x.is_nan() {
            Ok(())
        } else {
            Err(Error::invalid(
                self.context,
                format!("{}{key}", self.prefix),
                x,
                rule,
            ))
        }
    }
    pub(super) fn done(&self) -> Result<()> {
        if self.missing.is_empty() {
            Ok(())
        } else {
            Err(malformed(
                self.context,
                format!(
                    "missing field{} {}",
                    if self.missing.len() > 1 { "s" } else { "" },
                    self.missing.join(", ")
                ),
            ))
        }
    }
}

/// Symbols of mass, length and force in `units`.
pub(super) fn unit_names(units: Units) -> (&'static str, &'static str, &'static str) {
    let (length, force, mass) = crate::vehicle::unit_symbols(units);
    (mass, length, force)
}

pub(super) fn tables<'a>(context: &str, root: &'a Table, key: &str) -> Result<Vec<&'a Table>> {
    match root.get(key) {
        None => Ok(Vec::new()),
        Some(Value::Array(a)) => a
            .iter()
            .map(|v| {
                v.as_table().ok_or_else(|| {
                    malformed(
                        context,
                        format!(
                            "`{key}` must be an array of tables ([[{key}]]), got an array of {}",
                            v.type_str()
                        ),
                    )
                })
            })
            .collect(),
        Some(v) => Err(malformed(
            context,
            format!(
                "`{key}` must be an array of tables ([[{key}]]), got {}",
                v.type_str()
            ),
        )),
    }
}

/// Characters a member's or element's name must not hold.
const NAME_FORBIDDEN: &[char] = &[',', ':', '=', '"', '*'];

pub(super) fn name_of(
    context: &str,
    t: &Table,
    kind: &str,
    index: usize,
) -> Result<Option<String>> {
    match t.get("name") {
        None => Ok(None),
        Some(Value::String(s)) if !s.trim().is_empty() => {
            let field = format!("{kind}[{index}].name");
            check_text(context, &field, s)?;
            // a name is typed in --x NAME.KEY:START:..., --fixed NAME.KEY=VALUE
            // and written as a CSV column or value: none of these may hold it
            if let Some(c) = s.chars().find(|c| NAME_FORBIDDEN.contains(c)) {
                return Err(Error::invalid(
                    context,
                    field,
                    format!("\"{}\"", crate::vehicle::printable(s)),
                    format!(
                        "must not contain `{c}` (no , : = \" or *: a name is typed in --x NAME.KEY:START:END:COUNT and --fixed NAME.KEY=VALUE, where * is a pattern, and written unquoted in CSV columns)"
                    ),
                ));
            }
            Ok(Some(s.clone()))
        }
        Some(v) => Err(Error::invalid(
            context,
            format!("{kind}[{index}].name"),
            crate::vehicle::read::value_text(v),
            "must be a non-empty string",
        )),
    }
}
