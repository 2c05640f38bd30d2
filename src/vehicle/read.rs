//! Reading TOML tables with errors that name the field: text fields (control
//! characters refused), numbers, unknown keys with the nearest valid one, missing
//! fields all at once, TOML errors on one line with line and column. The vehicle
//! files of members and elements (`general::file`) read through these too.

use super::fields::*;
use crate::error::{Error, Result};
use crate::model::Units;
use toml::{Table, Value};

/// Refuses control characters (ESC, newline, ...) in a text field: they would reach
/// the terminal and every output raw.
pub(crate) fn check_text(context: &str, field: &str, s: &str) -> Result<()> {
    if s.chars().any(char::is_control) {
        return Err(Error::invalid(
            context,
            field,
            format!("\"{}\"", printable(s)),
            "must not contain control characters (escape sequences, newlines, tabs)",
        ));
    }
    Ok(())
}

/// `s` with every control character escaped (`\u{1b}`, `\n`), so that nothing read
/// from a file reaches the terminal raw; other characters, quotes included, as they are.
/// A TOML value as an error shows it: its type and its text (a date as
/// written, not the TOML library's inline table of it), control characters
/// escaped.
pub(crate) fn value_text(v: &Value) -> String {
    printable(&match v {
        Value::Datetime(d) => format!("datetime {d}"),
        other => format!("{} {other}", other.type_str()),
    })
}

pub(crate) fn printable(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_control() {
                c.escape_debug().to_string()
            } else {
                c.to_string()
            }
        })
        .collect()
}

pub(super) fn keys(fields: &[(&'static str, &str, &str)]) -> Vec<&'static str> {
    fields.iter().map(|f| f.0).collect()
}

pub(super) fn as_table<'a>(context: &str, name: &str, v: &'a Value) -> Result<&'a Table> {
    v.as_table().ok_or_else(|| Error::Malformed {
        context: context.to_string(),
        message: format!("`{name}` must be a table ([{name}]), got {}", v.type_str()),
    })
}

/// "not valid TOML at line L, column C: message" on one line.
/// A TOML parse error as one line with its line and column, control characters
/// escaped; every vehicle-file parser reports through it.
pub(crate) fn toml_error(text: &str, e: &toml::de::Error) -> String {
    let message = e
        .message()
        .split('\n')
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(", ");
    match e.span() {
        Some(span) => {
            let before = &text[..span.start.min(text.len())];
            let line = before.matches('\n').count() + 1;
            let column = before.len() - before.rfind('\n').map_or(0, |i| i + 1) + 1;
            format!(
                "not valid TOML at line {line}, column {column}: {}",
                printable(&message)
            )
        }
        None => format!("not valid TOML: {}", printable(&message)),
    }
}

/// The field a user most likely meant by an unknown key: the same name in another
/// case, an engineer's name for it ([`ALIASES`]), or a near spelling; `None` where
/// nothing is close.
fn suggestion(key: &str, valid: &[&'static str]) -> Option<&'static str> {
    let k = key.to_lowercase().replace('-', "_");
    if let Some(v) = valid.iter().find(|v| v.to_lowercase() == k) {
        return Some(v);
    }
    if let Some((_, target)) = ALIASES.iter().find(|(a, _)| *a == k) {
        if let Some(v) = valid.iter().find(|v| *v == target) {
            return Some(v);
        }
    }
    let (best, d) = valid
        .iter()
        .map(|v| (*v, edit_distance(&k, &v.to_lowercase())))
        .min_by_key(|x| x.1)?;
    // a near spelling only: at most 2 edits, and fewer than half the letters
    (d <= 2 && 2 * d < k.chars().count().max(best.len())).then_some(best)
}

/// Rejects unknown keys, naming the field meant (or every valid one) and the line.
pub(super) fn check_fields(
    text: &str,
    context: &str,
    prefix: &str,
    t: &Table,
    valid: &[&'static str],
) -> Result<()> {
    for key in t.keys() {
        if !valid.contains(&key.as_str()) {
            let at = line_of(text, key)
                .map(|l| format!(" (line {l})"))
                .unwrap_or_default();
            let shown = printable(key);
            let hint = match suggestion(key, valid) {
                Some(v) => {
                    let meaning = DIM_FIELDS
                        .iter()
                        .chain(NONDIM_FIELDS)
                        .find(|f| f.0 == v && !prefix.is_empty())
                        .map(|f| format!(" ({})", f.1))
                        .unwrap_or_default();
                    format!("did you mean `{prefix}{v}`{meaning}?")
                }
                None => {
                    let table = if prefix.is_empty() {
                        "the top level".to_string()
                    } else {
                        format!("[{}]", prefix.trim_end_matches('.'))
                    };
                    format!("the fields of {table} are {}", valid.join(", "))
                }
            };
            return Err(Error::Malformed {
                context: context.to_string(),
                message: format!("unknown field `{prefix}{shown}`{at}; {hint}"),
            });
        }
    }
    Ok(())
}

/// The first line (1-based) that assigns `key`.
fn line_of(text: &str, key: &str) -> Option<usize> {
    text.lines()
        .position(|line| {
            let l = line.trim_start();
            l.strip_prefix(key)
                .map(|rest| rest.trim_start().starts_with('='))
                .unwrap_or(false)
        })
        .map(|i| i + 1)
}

/// Levenshtein distance, for "did you mean".
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            let sub = prev[j] + usize::from(ca != *cb);
            cur[j + 1] = sub.min(prev[j + 1] + 1).min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

fn number(context: &str, field: &str, v: &Value) -> Result<f64> {
    let x = match v {
        Value::Float(x) => *x,
        Value::Integer(i) => *i as f64,
        other => {
            return Err(Error::invalid(
                context,
                field,
                value_text(other),
                "must be a number",
            ))
        }
    };
    check(context, field, x, x.is_finite(), "must be a finite number")?;
    // -0.0 is 0 (it passes x >= 0 but would make eps2~/eps2 = -inf)
    Ok(x + 0.0)
}

pub(super) fn optional_number(context: &str, t: &Table, key: &str, default: f64) -> Result<f64> {
    t.get(key)
        .map(|v| number(context, key, v))
        .unwrap_or(Ok(default))
}

/// One missing field as the error lists it: "`dimensional.W` (axle load, lbf)".
fn missing_entry(prefix: &str, fields: &[(&str, &str, &str)], key: &str, units: Units) -> String {
    let (_, meaning, kind) = fields.iter().find(|f| f.0 == key).expect("known field");
    format!("`{prefix}{key}` ({meaning}, {})", unit_name(kind, units))
}

/// The error for every missing field at once.
pub(super) fn missing_error(context: &str, missing: &[String]) -> Error {
    Error::Malformed {
        context: context.to_string(),
        message: if missing.len() == 1 {
            format!("missing field {}", missing[0])
        } else {
            format!("missing {} fields: {}", missing.len(), missing.join("; "))
        },
    }
}

pub(super) fn unit_name(kind: &str, units: Units) -> String {
    let (mass, length, force) = match units {
        Units::Imperial => ("slug", "ft", "lbf"),
        Units::Si => ("kg", "m", "N"),
    };
    match kind {
        "-" => "non-dimensional".into(),
        k => k
            .replace("mass", mass)
            .replace("length", length)
            .replace("force", force),
    }
}

pub(super) fn check(context: &str, field: &str, x: f64, ok: bool, rule: &str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(context, field, x, rule))
    }
}

/// Reads the fields of one table: every present number (type and finiteness
/// checked), and every required key that is absent, all at once.
pub(super) fn read_table(
    context: &str,
    prefix: &str,
    t: &Table,
    fields: &[(&'static str, &str, &str)],
    units: Units,
    required: &[&str],
) -> Result<(std::collections::HashMap<&'static str, f64>, Vec<String>)> {
    let mut values = std::collections::HashMap::new();
    let mut missing = Vec::new();
    for (key, _, _) in fields {
        match t.get(*key) {
            Some(v) => {
                values.insert(*key, number(context, &format!("{prefix}{key}"), v)?);
            }
            None if required.contains(key) => {
                missing.push(missing_entry(prefix, fields, key, units))
            }
            None => {}
        }
    }
    Ok((values, missing))
}

/// One of two alternative fields (`a` or `b`), never both; missing entries where
/// neither is given.
pub(super) fn one_of(
    context: &str,
    prefix: &str,
    values: &std::collections::HashMap<&'static str, f64>,
    (a, b): (&str, &str),
    units: Units,
    missing: &mut Vec<String>,
) -> Result<()> {
    match (values.contains_key(a), values.contains_key(b)) {
        (true, true) => Err(Error::Malformed {
            context: context.to_string(),
            message: format!("give `{prefix}{a}` or `{prefix}{b}`, not both"),
        }),
        (false, false) => {
            missing.push(format!(
                "{} or {}",
                missing_entry(prefix, DIM_FIELDS, a, units),
                missing_entry(prefix, DIM_FIELDS, b, units)
            ));
            Ok(())
        }
        _ => Ok(()),
    }
}

/// The top-level fields every vehicle file has, 3x3 or of members and elements.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Header {
    /// `name`, "unnamed" where absent.
    pub name: String,
    /// `description`, where given.
    pub description: Option<String>,
    pub units: Units,
}

/// Reads `name`, `description` (strings, control characters refused) and `units`
/// of a vehicle file's top-level table; `context` names the file in errors. Every
/// vehicle-file parser reads them through it.
pub(crate) fn header(context: &str, table: &Table) -> Result<Header> {
    let name = match table.get("name") {
        None => "unnamed".to_string(),
        Some(Value::String(s)) => s.clone(),
        Some(v) => {
            return Err(Error::invalid(
                context,
                "name",
                value_text(v),
                "must be a string",
            ))
        }
    };
    check_text(context, "name", &name)?;
    let description = match table.get("description") {
        None => None,
        Some(Value::String(s)) => {
            check_text(context, "description", s)?;
            Some(s.clone())
        }
        Some(v) => {
            return Err(Error::invalid(
                context,
                "description",
                value_text(v),
                "must be a string",
            ))
        }
    };
    let units = match table.get("units") {
        Some(Value::String(s)) if s == "imperial" => Units::Imperial,
        Some(Value::String(s)) if s == "si" || s == "SI" => Units::Si,
        Some(v) => {
            return Err(Error::invalid(
                context,
                "units",
                value_text(v),
                "must be \"imperial\" (ft, lbf, slug) or \"si\" (m, N, kg)",
            ))
        }
        None => {
            return Err(Error::Malformed {
                context: context.to_string(),
                message: "missing field `units`: \"imperial\" (ft, lbf, slug) or \"si\" (m, N, kg)"
                    .into(),
            })
        }
    };
    Ok(Header {
        name,
        description,
        units,
    })
}
