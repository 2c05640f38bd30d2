//! Vehicle files (TOML) and the built-in vehicles.
//!
//! A file gives either `[dimensional]` parameters (docs/MODEL.md §2) in the units it
//! declares, or `[nondimensional]` groups (the paper's own variables) with the two
//! scales V0 and l that turn them back into speeds and frequencies. `vehicles/` holds
//! the built-in vehicle in both forms and in both unit systems; all three are built
//! into the binary (`--vehicle list` names them).
//!
//! Invalid input is an error naming the field; implausible input (a value outside
//! the range of any real railway vehicle, the usual sign of a unit slip) is accepted
//! with warnings, returned by [`parse_full`] and [`load_full`] and printed by the
//! binary, one line each.

use crate::error::{Error, Result};
use crate::model::{Dimensional, NonDim, Units, Vehicle};
use toml::{Table, Value};

/// Name of the built-in vehicle.
pub const BUILTIN: &str = "wickens1965";

/// The built-in vehicle's file (non-dimensional, canonical values of docs/MODEL.md §5).
pub const BUILTIN_TOML: &str = include_str!("../vehicles/wickens1965.toml");

/// Every built-in vehicle: (name, what it is, file text).
pub const BUILTINS: &[(&str, &str, &str)] = &[
    (
        BUILTIN,
        "Wickens (1965) example vehicle, the paper's non-dimensional groups (the default)",
        BUILTIN_TOML,
    ),
    (
        "wickens1965-imperial",
        "the same vehicle by its dimensional parameters, ft, lbf, slug",
        include_str!("../vehicles/wickens1965-imperial.toml"),
    ),
    (
        "wickens1965-si",
        "the same vehicle by its dimensional parameters, m, N, kg",
        include_str!("../vehicles/wickens1965-si.toml"),
    ),
];

/// The list `--vehicle list` prints.
pub fn builtin_list() -> String {
    let mut s = String::from("built-in vehicles (--vehicle NAME):\n");
    for (name, about, _) in BUILTINS {
        s.push_str(&format!("  {name:<22} {about}\n"));
    }
    s.push_str(
        "or a vehicle file: --vehicle FILE.toml (copy one of vehicles/*.toml to start; docs/MODEL.md §2 explains every field)\n",
    );
    s
}

/// A parsed vehicle file: the vehicle, the units it was given in (every command's
/// default units), and its plausibility warnings (one line each, without the
/// `huntmap: warning:` prefix).
#[derive(Debug, Clone, PartialEq)]
pub struct Loaded {
    pub vehicle: Vehicle,
    pub units: Units,
    pub warnings: Vec<String>,
}

const TOP_FIELDS: &[&str] = &[
    "name",
    "description",
    "units",
    "damping",
    "g",
    "kappa",
    "dimensional",
    "nondimensional",
];

/// (key, meaning, unit kind) of the `[dimensional]` table.
const DIM_FIELDS: &[(&str, &str, &str)] = &[
    ("m", "wheelset mass, one wheelset", "mass"),
    ("m_body", "body mass m', the whole body", "mass"),
    ("C", "wheelset yaw moment of inertia", "mass length^2"),
    ("C_body", "body yaw moment of inertia C'", "mass length^2"),
    (
        "k2",
        "lateral suspension stiffness per side",
        "force/length",
    ),
    ("h", "wheelbase factor (wheelbase = 2 h l)", "-"),
    ("wheelbase", "wheelbase 2 h l, instead of h", "length"),
    ("l", "half the contact-point spacing", "length"),
    ("r0", "rolling radius", "length"),
    ("f", "longitudinal creep coefficient", "force"),
    ("f_lat", "lateral creep coefficient f'", "force"),
    ("W", "axle load", "force"),
    ("R", "wheel tread radius of curvature", "length"),
    ("R_rail", "rail head radius of curvature R'", "length"),
    ("delta0", "contact-plane slope", "-"),
    (
        "conicity",
        "effective conicity lambda, instead of delta0",
        "-",
    ),
    ("V0", "reference speed", "length/s"),
    (
        "c2",
        "viscous lateral damper per side (optional)",
        "force s/length",
    ),
];

const NONDIM_FIELDS: &[(&str, &str, &str)] = &[
    ("alpha", "conicity group lambda l/r0", "-"),
    ("rho", "body/wheelset mass ratio m'/m", "-"),
    ("sigma", "body yaw inertia C'/(m l^2)", "-"),
    ("h", "wheelbase factor (wheelbase = 2 h l)", "-"),
    ("j", "wheelset yaw inertia C/(m l^2)", "-"),
    ("mu", "longitudinal creep group 2 f l/(m V0^2)", "-"),
    ("mu_lat", "lateral creep group 2 f' l/(m V0^2)", "-"),
    ("eps2", "suspension stiffness 2 k2 l^2/(m V0^2)", "-"),
    ("eps2g", "gravitational stiffness W eps l/(m V0^2)", "-"),
    ("eta", "viscous damping group 2 c2 l/(m V0) (optional)", "-"),
    ("V0", "reference speed", "length/s"),
    ("l", "half the contact-point spacing", "length"),
];

/// Names engineers use for a field, and the field they mean (for "did you mean").
const ALIASES: &[(&str, &str)] = &[
    ("lambda", "conicity"),
    ("equivalent_conicity", "conicity"),
    ("cone", "conicity"),
    ("gamma", "conicity"),
    ("gauge", "l"),
    ("track_gauge", "l"),
    ("half_gauge", "l"),
    ("wheel_radius", "r0"),
    ("radius", "r0"),
    ("rolling_radius", "r0"),
    ("mass", "m"),
    ("wheelset_mass", "m"),
    ("m_wheelset", "m"),
    ("body_mass", "m_body"),
    ("m_b", "m_body"),
    ("mb", "m_body"),
    ("axle_load", "W"),
    ("load", "W"),
    ("stiffness", "k2"),
    ("lateral_stiffness", "k2"),
    ("k", "k2"),
    ("ky", "k2"),
    ("damper", "c2"),
    ("damping_coefficient", "c2"),
    ("speed", "V0"),
    ("reference_speed", "V0"),
    ("v", "V0"),
    ("creep", "f"),
    ("creep_coefficient", "f"),
    ("f11", "f"),
    ("f22", "f_lat"),
    ("wheel_base", "wheelbase"),
    ("axle_spacing", "wheelbase"),
    ("inertia", "C_body"),
    ("body_inertia", "C_body"),
    ("wheelset_inertia", "C"),
    ("loss_factor", "g"),
    ("rail_radius", "R_rail"),
    ("wheel_profile_radius", "R"),
    ("slope", "delta0"),
    ("epsg", "eps2g"),
];

/// A vehicle from its dimensional parameters (eqs. 3-4 and docs/MODEL.md §2), with
/// its groups checked; `context` names it in errors.
pub fn from_dimensional(
    name: &str,
    d: Dimensional,
    g: f64,
    kappa: f64,
    context: &str,
) -> Result<Vehicle> {
    let nd = d.nondimensional();
    crate::model::check_groups(context, &nd, g, kappa)?;
    let len = d.units.length();
    Ok(Vehicle {
        name: name.to_string(),
        nd,
        v0: d.v0 * len,
        l: d.l * len,
        g,
        kappa,
        dimensional: Some(d),
    })
}

/// The built-in vehicle.
pub fn builtin() -> Vehicle {
    parse(BUILTIN_TOML, "built-in vehicle wickens1965").expect("the built-in vehicle is valid")
}

/// Longest vehicle file read.
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// A vehicle by file path, or a built-in one by its name.
pub fn load(path_or_name: &str) -> Result<Vehicle> {
    load_full(path_or_name).map(|l| l.vehicle)
}

/// [`load`] with the file's units and its warnings.
pub fn load_full(path_or_name: &str) -> Result<Loaded> {
    if let Some((name, _, text)) = BUILTINS.iter().find(|b| b.0 == path_or_name) {
        return parse_full(text, &format!("built-in vehicle {name}"));
    }
    let text = match read_text(path_or_name) {
        Ok(t) => t,
        Err(Error::Io { source, .. })
            if source.kind() == std::io::ErrorKind::NotFound && !looks_like_path(path_or_name) =>
        {
            // a bare name: the user meant a built-in vehicle
            let nearest = BUILTINS
                .iter()
                .map(|b| b.0)
                .min_by_key(|n| edit_distance(&path_or_name.to_lowercase(), n))
                .unwrap_or(BUILTIN);
            let names: Vec<&str> = BUILTINS.iter().map(|b| b.0).collect();
            return Err(Error::Request(format!(
                "--vehicle {}: no such file and no built-in vehicle of that name; did you mean `{nearest}`? (built-in vehicles: {}; or a vehicle file FILE.toml; --vehicle list describes them)",
                printable(path_or_name),
                names.join(", ")
            )));
        }
        Err(e) => return Err(e),
    };
    parse_full(&text, &format!("vehicle file {path_or_name}"))
}

/// The text of a vehicle file, read with a bound: /dev/zero or a runaway file is
/// refused, never read until memory runs out. Every vehicle loader reads through it.
pub fn read_text(path: &str) -> Result<String> {
    let io = |e| Error::Io {
        path: format!("vehicle file {path}"),
        source: e,
    };
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(file, MAX_FILE_BYTES + 1),
        &mut bytes,
    )
    .map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(Error::Malformed {
            context: format!("vehicle file {path}"),
            message: format!(
                "is larger than {} MiB: not a vehicle file",
                MAX_FILE_BYTES >> 20
            ),
        });
    }
    String::from_utf8(bytes).map_err(|_| Error::Malformed {
        context: format!("vehicle file {path}"),
        message: "is not UTF-8 text".into(),
    })
}

/// A path rather than a name: has a directory part or an extension.
fn looks_like_path(s: &str) -> bool {
    s.contains('/') || s.contains('\\') || s.contains('.')
}

/// Parses and validates a vehicle file's text; `context` names it in errors.
pub fn parse(text: &str, context: &str) -> Result<Vehicle> {
    parse_full(text, context).map(|l| l.vehicle)
}

/// [`parse`] with the file's units and its warnings.
pub fn parse_full(text: &str, context: &str) -> Result<Loaded> {
    let table: Table = text
        .parse()
        .map_err(|e: toml::de::Error| Error::Malformed {
            context: context.to_string(),
            message: toml_error(text, &e),
        })?;
    check_fields(text, context, "", &table, TOP_FIELDS)?;
    let name = match table.get("name") {
        None => "unnamed".to_string(),
        Some(Value::String(s)) => s.clone(),
        Some(v) => return Err(Error::invalid(context, "name", v, "must be a string")),
    };
    check_text(context, "name", &name)?;
    match table.get("description") {
        None => {}
        Some(Value::String(s)) => check_text(context, "description", s)?,
        Some(v) => {
            return Err(Error::invalid(
                context,
                "description",
                v,
                "must be a string",
            ))
        }
    }
    let units = match table.get("units") {
        Some(Value::String(s)) if s == "imperial" => Units::Imperial,
        Some(Value::String(s)) if s == "si" || s == "SI" => Units::Si,
        Some(v) => {
            return Err(Error::invalid(
                context,
                "units",
                v,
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
    let g = optional_number(context, &table, "g", 0.0)?;
    let kappa = optional_number(context, &table, "kappa", 1.0)?;
    check(context, "g", g, g >= 0.0, "must be >= 0 (loss factor)")?;
    check(
        context,
        "kappa",
        kappa,
        kappa >= 0.0,
        "must be >= 0 (wheelset-inertia factor)",
    )?;
    let mut warnings = Vec::new();
    if g > G_PLAUSIBLE {
        warnings.push(format!(
            "{context}: field `g`: the loss factor {g} is above any real suspension's (0-{G_PLAUSIBLE}); it is a fraction, not a percentage (30 % is g = 0.3)"
        ));
    }

    let (nd, v0, l, dimensional) = match (table.get("dimensional"), table.get("nondimensional")) {
        (Some(_), Some(_)) => {
            return Err(Error::Malformed {
                context: context.to_string(),
                message: "give either [dimensional] or [nondimensional], not both".into(),
            })
        }
        (None, None) => {
            return Err(Error::Malformed {
                context: context.to_string(),
                message: "missing table: give [dimensional] or [nondimensional] parameters".into(),
            })
        }
        (Some(t), None) => {
            let t = as_table(context, "dimensional", t)?;
            check_fields(text, context, "dimensional.", t, &keys(DIM_FIELDS))?;
            let d = parse_dimensional(context, t, units)?;
            warnings.extend(dimensional_warnings(context, &d, t));
            let v = from_dimensional(&name, d, g, kappa, context)?;
            (v.nd, v.v0, v.l, v.dimensional)
        }
        (None, Some(t)) => {
            let t = as_table(context, "nondimensional", t)?;
            check_fields(text, context, "nondimensional.", t, &keys(NONDIM_FIELDS))?;
            let (nd, v0, l) = parse_nondimensional(context, t, units)?;
            warnings.extend(nondimensional_warnings(context, &nd));
            let len = units.length();
            (nd, v0 * len, l * len, None)
        }
    };
    match table.get("damping") {
        None => {}
        Some(Value::String(d)) if d == "hysteretic" || d == "viscous" => {}
        Some(v) => {
            return Err(Error::invalid(
                context,
                "damping",
                v,
                "must be \"hysteretic\" (loss factor g) or \"viscous\" (damper c2 or eta)",
            ))
        }
    }
    let viscous = table.get("damping").and_then(|v| v.as_str()) == Some("viscous");
    if viscous && g != 0.0 {
        return Err(Error::invalid(
            context,
            "g",
            g,
            "must be 0 with damping = \"viscous\" (the damper is c2 or eta)",
        ));
    }
    if viscous && nd.eta == 0.0 {
        let (field, unit) = if dimensional.is_some() {
            ("dimensional.c2", unit_name("force s/length", units))
        } else {
            ("nondimensional.eta", "non-dimensional".to_string())
        };
        return Err(Error::invalid(
            context,
            "damping",
            "\"viscous\" with no damper",
            format!(
                "needs a damper: give `{field}` ({unit}, > 0), or remove damping = \"viscous\" for an undamped or hysteretic suspension"
            ),
        ));
    }
    if !viscous && nd.eta != 0.0 {
        return Err(Error::invalid(
            context,
            "damping",
            "\"hysteretic\"",
            "must be \"viscous\" where a damper c2 or eta is given",
        ));
    }
    crate::model::check_groups(context, &nd, g, kappa)?;
    Ok(Loaded {
        vehicle: Vehicle {
            name,
            nd,
            v0,
            l,
            g,
            kappa,
            dimensional,
        },
        units,
        warnings,
    })
}

/// Refuses control characters (ESC, newline, ...) in a text field: they would reach
/// the terminal and every output raw.
fn check_text(context: &str, field: &str, s: &str) -> Result<()> {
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
fn printable(s: &str) -> String {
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

fn keys(fields: &[(&'static str, &str, &str)]) -> Vec<&'static str> {
    fields.iter().map(|f| f.0).collect()
}

fn as_table<'a>(context: &str, name: &str, v: &'a Value) -> Result<&'a Table> {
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
fn check_fields(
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
                printable(&format!("{} {other}", other.type_str())),
                "must be a number",
            ))
        }
    };
    check(context, field, x, x.is_finite(), "must be a finite number")?;
    // -0.0 is 0 (it passes x >= 0 but would make eps2~/eps2 = -inf)
    Ok(x + 0.0)
}

fn optional_number(context: &str, t: &Table, key: &str, default: f64) -> Result<f64> {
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
fn missing_error(context: &str, missing: &[String]) -> Error {
    Error::Malformed {
        context: context.to_string(),
        message: if missing.len() == 1 {
            format!("missing field {}", missing[0])
        } else {
            format!("missing {} fields: {}", missing.len(), missing.join("; "))
        },
    }
}

fn unit_name(kind: &str, units: Units) -> String {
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

fn check(context: &str, field: &str, x: f64, ok: bool, rule: &str) -> Result<()> {
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(context, field, x, rule))
    }
}

/// Reads the fields of one table: every present number (type and finiteness
/// checked), and every required key that is absent, all at once.
fn read_table(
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
fn one_of(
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

fn parse_dimensional(context: &str, t: &Table, units: Units) -> Result<Dimensional> {
    let pre = "dimensional.";
    let always = [
        "m", "m_body", "C", "C_body", "k2", "l", "r0", "f", "f_lat", "W", "R", "R_rail", "V0",
    ];
    let (values, mut missing) = read_table(context, pre, t, DIM_FIELDS, units, &always)?;
    one_of(
        context,
        pre,
        &values,
        ("h", "wheelbase"),
        units,
        &mut missing,
    )?;
    one_of(
        context,
        pre,
        &values,
        ("delta0", "conicity"),
        units,
        &mut missing,
    )?;
    if !missing.is_empty() {
        return Err(missing_error(context, &missing));
    }
    let get = |k: &str| values.get(k).copied();
    for key in [
        "m",
        "m_body",
        "C",
        "C_body",
        "h",
        "wheelbase",
        "l",
        "r0",
        "f",
        "f_lat",
        "W",
        "R_rail",
        "R",
        "V0",
    ] {
        if let Some(x) = get(key) {
            check(context, &format!("{pre}{key}"), x, x > 0.0, "must be > 0")?;
        }
    }
    let (r_wheel, r_rail, l) = (get("R").unwrap(), get("R_rail").unwrap(), get("l").unwrap());
    for key in ["k2", "c2"] {
        if let Some(x) = get(key) {
            check(context, &format!("{pre}{key}"), x, x >= 0.0, "must be >= 0")?;
        }
    }
    check(
        context,
        "dimensional.R",
        r_wheel,
        r_wheel > r_rail,
        &format!("must be greater than R_rail = {r_rail} (eqs. 3-4 need R - R' > 0)"),
    )?;
    // the engineer's quantities: conicity lambda = R delta0/(R - R') (eq. 4) and the
    // wheelbase 2 h l stand for delta0 and h
    let delta0 = match (get("delta0"), get("conicity")) {
        (Some(d), _) => d,
        (None, Some(lambda)) => lambda * (r_wheel - r_rail) / r_wheel,
        (None, None) => unreachable!("checked above"),
    };
    let h = match (get("h"), get("wheelbase")) {
        (Some(h), _) => h,
        (None, Some(w)) => w / (2.0 * l),
        (None, None) => unreachable!("checked above"),
    };
    Ok(Dimensional {
        units,
        m: get("m").unwrap(),
        m_body: get("m_body").unwrap(),
        c: get("C").unwrap(),
        c_body: get("C_body").unwrap(),
        k2: get("k2").unwrap(),
        h,
        l,
        r0: get("r0").unwrap(),
        f: get("f").unwrap(),
        f_lat: get("f_lat").unwrap(),
        w: get("W").unwrap(),
        r_wheel,
        r_rail,
        delta0,
        v0: get("V0").unwrap(),
        c2: get("c2").unwrap_or(0.0),
    })
}

fn parse_nondimensional(context: &str, t: &Table, units: Units) -> Result<(NonDim, f64, f64)> {
    let pre = "nondimensional.";
    let required: Vec<&str> = NONDIM_FIELDS
        .iter()
        .map(|f| f.0)
        .filter(|k| *k != "eta")
        .collect();
    let (values, missing) = read_table(context, pre, t, NONDIM_FIELDS, units, &required)?;
    if !missing.is_empty() {
        return Err(missing_error(context, &missing));
    }
    let get = |k: &str| values[k];
    let nd = NonDim {
        alpha: get("alpha"),
        rho: get("rho"),
        sigma: get("sigma"),
        h: get("h"),
        j: get("j"),
        mu: get("mu"),
        mu_lat: get("mu_lat"),
        eps2: get("eps2"),
        eps2g: get("eps2g"),
        eta: values.get("eta").copied().unwrap_or(0.0),
    };
    let v0 = get("V0");
    let l = get("l");
    for (key, x) in [
        ("rho", nd.rho),
        ("sigma", nd.sigma),
        ("h", nd.h),
        ("j", nd.j),
        ("mu", nd.mu),
        ("mu_lat", nd.mu_lat),
        ("V0", v0),
        ("l", l),
    ] {
        check(context, &format!("{pre}{key}"), x, x > 0.0, "must be > 0")?;
    }
    for (key, x) in [("eps2", nd.eps2), ("eps2g", nd.eps2g), ("eta", nd.eta)] {
        check(context, &format!("{pre}{key}"), x, x >= 0.0, "must be >= 0")?;
    }
    Ok((nd, v0, l))
}

/// Largest plausible hysteretic loss factor of a real suspension.
pub const G_PLAUSIBLE: f64 = 2.0;
/// Standard gravity, m/s^2.
const GRAVITY: f64 = 9.806_65;

/// A value in the file's units with its SI value beside it (imperial files).
fn shown(x: f64, si: f64, unit: &str, si_unit: &str, units: Units) -> String {
    match units {
        Units::Si => format!("{} {si_unit}", short(x)),
        Units::Imperial => format!("{} {unit} ({} {si_unit})", short(x), short(si)),
    }
}

/// Six significant figures, for warnings.
fn short(x: f64) -> String {
    let s = format!("{x:.5e}");
    match s.parse::<f64>() {
        Ok(y) if (1e-3..1e6).contains(&y.abs()) => {
            let t = format!("{y:.6}");
            t.trim_end_matches('0').trim_end_matches('.').to_string()
        }
        _ => format!("{x:.3e}"),
    }
}

/// Plausibility of a dimensional vehicle: every value against the range of real
/// railway vehicles (in SI), the usual sign of a unit slip (tonnes for kg, mm for m,
/// MN for N). One line per field.
fn dimensional_warnings(context: &str, d: &Dimensional, t: &Table) -> Vec<String> {
    let (len, force, mass) = d.units.si_per_unit();
    let u = d.units;
    let (lu, fu, mu) = match u {
        Units::Imperial => ("ft", "lbf", "slug"),
        Units::Si => ("m", "N", "kg"),
    };
    let units_hint = match u {
        Units::Si => "units = \"si\" wants kg, m, N, s",
        Units::Imperial => "units = \"imperial\" wants slug, ft, lbf, s",
    };
    let mut w = Vec::new();
    let mut out = |field: &str, what: String| {
        w.push(format!("{context}: field `dimensional.{field}`: {what}"));
    };
    let range = |x: f64, (lo, hi): (f64, f64)| !(lo..=hi).contains(&x);
    // lengths, in m
    let lengths: [(&str, f64, (f64, f64), &str); 4] = [
        (
            "l",
            d.l,
            (0.25, 1.0),
            "half the contact-point spacing is 0.3-0.85 m on gauges of 600-1676 mm",
        ),
        (
            "r0",
            d.r0,
            (0.1, 1.0),
            "rolling radii of railway wheels are 0.15-0.65 m",
        ),
        (
            "R_rail",
            d.r_rail,
            (0.01, 2.0),
            "rail head radii are 0.01-2 m",
        ),
        (
            "R",
            d.r_wheel,
            (0.01, f64::INFINITY),
            "wheel tread radii are above 0.01 m",
        ),
    ];
    for (field, x, r, why) in lengths {
        if range(x * len, r) {
            out(
                field,
                format!(
                    "{} is outside the range of any real railway ({why}); lengths in mm? ({units_hint})",
                    shown(x, x * len, lu, "m", u)
                ),
            );
        }
    }
    let wheelbase = 2.0 * d.h * d.l * len;
    if range(wheelbase, (1.0, 30.0)) {
        let field = if t.contains_key("wheelbase") {
            "wheelbase"
        } else {
            "h"
        };
        out(
            field,
            format!(
                "the wheelbase 2 h l = {} is outside 1-30 m, the range of real vehicles and bogies",
                shown(2.0 * d.h * d.l, wheelbase, lu, "m", u)
            ),
        );
    }
    let (m, m_body) = (d.m * mass, d.m_body * mass);
    if range(m, (200.0, 5000.0)) {
        out(
            "m",
            format!(
                "the wheelset mass {} is outside 200-5000 kg, the range of real wheelsets; masses in tonnes? ({units_hint})",
                shown(d.m, m, mu, "kg", u)
            ),
        );
    }
    if range(m_body, (300.0, 200_000.0)) {
        out(
            "m_body",
            format!(
                "the body mass {} is outside 300-200000 kg, the range of real vehicle bodies; masses in tonnes? ({units_hint})",
                shown(d.m_body, m_body, mu, "kg", u)
            ),
        );
    }
    let weight = (m + 0.5 * m_body) * GRAVITY;
    let w_si = d.w * force;
    if range(w_si / weight, (0.5, 2.0)) {
        out(
            "W",
            format!(
                "the axle load {} is {} times the weight per axle of the masses, (m + m_body/2) x 9.81 m/s^2 = {} N; check the units of W, m and m_body ({units_hint})",
                shown(d.w, w_si, fu, "N", u),
                short(w_si / weight),
                short(weight)
            ),
        );
    }
    for (field, f) in [("f", d.f), ("f_lat", d.f_lat)] {
        let ratio = f * force / w_si;
        if range(ratio, (10.0, 5000.0)) {
            out(
                field,
                format!(
                    "the creep coefficient {} is {} times the axle load; real wheelsets have 10-5000 (about 1e7 N at a 100 kN axle load); forces in kN or MN? ({units_hint})",
                    shown(f, f * force, fu, "N", u),
                    short(ratio)
                ),
            );
        }
    }
    if d.k2 > 0.0 {
        // the body lateral mode on the four springs of two wheelsets
        let k2 = d.k2 * force / len;
        let hz = (4.0 * k2 / m_body).sqrt() / (2.0 * std::f64::consts::PI);
        if range(hz, (0.1, 20.0)) {
            out(
                "k2",
                format!(
                    "the lateral stiffness {} puts the body on its suspension at {} Hz, outside the 0.1-20 Hz of real vehicles; stiffness in kN/m or MN/m? ({units_hint})",
                    shown(d.k2, k2, &format!("{fu}/{lu}"), "N/m", u),
                    short(hz)
                ),
            );
        }
        if d.c2 > 0.0 {
            let c2 = d.c2 * force / len;
            let zeta = c2 / (k2 * m_body).sqrt();
            if range(zeta, (1e-3, 5.0)) {
                out(
                    "c2",
                    format!(
                        "the damper {} gives the body on its suspension a damping ratio of {}, outside the 0.001-5 of real vehicles ({units_hint})",
                        shown(d.c2, c2, &format!("{fu} s/{lu}"), "N s/m", u),
                        short(zeta)
                    ),
                );
            }
        }
    }
    let j = d.c / (d.m * d.l * d.l);
    if range(j, (0.1, 10.0)) {
        out(
            "C",
            format!(
                "the wheelset yaw inertia group C/(m l^2) = {} is outside the 0.1-10 of real wheelsets ({units_hint})",
                short(j)
            ),
        );
    }
    let gyration = (d.c_body / d.m_body).sqrt() * len;
    if range(gyration, (0.3, 30.0)) {
        out(
            "C_body",
            format!(
                "the body's yaw radius of gyration sqrt(C_body/m_body) = {} m is outside the 0.3-30 m of real bodies ({units_hint})",
                short(gyration)
            ),
        );
    }
    let lambda = d.lambda();
    if lambda.abs() > 1.0 {
        let field = if t.contains_key("conicity") {
            "conicity"
        } else {
            "delta0"
        };
        out(
            field,
            format!(
                "the effective conicity lambda = R delta0/(R - R') = {} is outside the 0-1 of real wheel profiles (worn wheels reach about 0.6)",
                short(lambda)
            ),
        );
    }
    w
}

/// Plausibility of a non-dimensional vehicle: the groups that do not depend on the
/// reference speed, against real vehicles'.
fn nondimensional_warnings(context: &str, nd: &NonDim) -> Vec<String> {
    let mut w = Vec::new();
    for (field, x, (lo, hi), what) in [
        (
            "rho",
            nd.rho,
            (0.2, 200.0),
            "the body/wheelset mass ratio m'/m",
        ),
        ("j", nd.j, (0.1, 10.0), "the wheelset yaw inertia C/(m l^2)"),
        (
            "h",
            nd.h,
            (0.6, 60.0),
            "the wheelbase factor (wheelbase 2 h l)",
        ),
    ] {
        if !(lo..=hi).contains(&x) {
            w.push(format!(
                "{context}: field `nondimensional.{field}`: {what} = {} is outside the {lo}-{hi} of real vehicles",
                short(x)
            ));
        }
    }
    if nd.alpha.abs() > 3.0 {
        w.push(format!(
            "{context}: field `nondimensional.alpha`: the conicity group lambda l/r0 = {} is outside the 0-3 of real wheelsets",
            short(nd.alpha)
        ));
    }
    w
}
