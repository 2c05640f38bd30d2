//! Vehicle files (TOML) and the built-in vehicle `wickens1965`.
//!
//! A file gives either `[dimensional]` parameters (MODEL.md §2) in the units it
//! declares, or `[nondimensional]` groups (the paper's own variables) with the two
//! scales V0 and l that turn them back into speeds and frequencies. `vehicles/` holds
//! the built-in vehicle in both forms and in both unit systems.

use crate::error::{Error, Result};
use crate::model::{Dimensional, NonDim, Units, Vehicle};
use toml::{Table, Value};

/// Name of the built-in vehicle.
pub const BUILTIN: &str = "wickens1965";

/// The built-in vehicle's file (non-dimensional, canonical values of MODEL.md §5).
pub const BUILTIN_TOML: &str = include_str!("../vehicles/wickens1965.toml");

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
    ("m", "wheelset mass", "mass"),
    ("m_body", "body mass m'", "mass"),
    ("C", "wheelset yaw moment of inertia", "mass length^2"),
    ("C_body", "body yaw moment of inertia C'", "mass length^2"),
    (
        "k2",
        "lateral suspension stiffness per side",
        "force/length",
    ),
    ("h", "wheelbase factor (wheelbase = 2 h l)", "-"),
    ("l", "half the contact-point spacing", "length"),
    ("r0", "rolling radius", "length"),
    ("f", "longitudinal creep coefficient", "force"),
    ("f_lat", "lateral creep coefficient f'", "force"),
    ("W", "axle load", "force"),
    ("R", "wheel tread radius of curvature", "length"),
    ("R_rail", "rail head radius of curvature R'", "length"),
    ("delta0", "contact-plane slope", "-"),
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

/// A vehicle from its dimensional parameters (eqs. 3-4 and MODEL.md §2), with its
/// groups checked; `context` names it in errors.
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

/// A vehicle by file path, or the built-in one by its name.
pub fn load(path_or_name: &str) -> Result<Vehicle> {
    if path_or_name == BUILTIN {
        return Ok(builtin());
    }
    // bounded: /dev/zero or a runaway file is refused, never read until memory runs out
    let io = |e| Error::Io {
        path: format!("vehicle file {path_or_name}"),
        source: e,
    };
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(
            std::fs::File::open(path_or_name).map_err(io)?,
            MAX_FILE_BYTES + 1,
        ),
        &mut bytes,
    )
    .map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(Error::Malformed {
            context: format!("vehicle file {path_or_name}"),
            message: format!(
                "is larger than {} MiB: not a vehicle file",
                MAX_FILE_BYTES >> 20
            ),
        });
    }
    let text = String::from_utf8(bytes).map_err(|_| Error::Malformed {
        context: format!("vehicle file {path_or_name}"),
        message: "is not UTF-8 text".into(),
    })?;
    parse(&text, &format!("vehicle file {path_or_name}"))
}

/// Parses and validates a vehicle file's text; `context` names it in errors.
pub fn parse(text: &str, context: &str) -> Result<Vehicle> {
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
            let v = from_dimensional(&name, d, g, kappa, context)?;
            (v.nd, v.v0, v.l, v.dimensional)
        }
        (None, Some(t)) => {
            let t = as_table(context, "nondimensional", t)?;
            check_fields(text, context, "nondimensional.", t, &keys(NONDIM_FIELDS))?;
            let (nd, v0, l) = parse_nondimensional(context, t, units)?;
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
    if !viscous && nd.eta != 0.0 {
        return Err(Error::invalid(
            context,
            "damping",
            "\"hysteretic\"",
            "must be \"viscous\" where a damper c2 or eta is given",
        ));
    }
    crate::model::check_groups(context, &nd, g, kappa)?;
    Ok(Vehicle {
        name,
        nd,
        v0,
        l,
        g,
        kappa,
        dimensional,
    })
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
fn toml_error(text: &str, e: &toml::de::Error) -> String {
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
            format!("not valid TOML at line {line}, column {column}: {message}")
        }
        None => format!("not valid TOML: {message}"),
    }
}

/// Rejects unknown keys, naming the nearest valid one and the line.
fn check_fields(text: &str, context: &str, prefix: &str, t: &Table, valid: &[&str]) -> Result<()> {
    for key in t.keys() {
        if !valid.contains(&key.as_str()) {
            let nearest = valid
                .iter()
                .min_by_key(|v| edit_distance(&key.to_lowercase(), &v.to_lowercase()))
                .copied()
                .unwrap_or("");
            let at = line_of(text, key)
                .map(|l| format!(" (line {l})"))
                .unwrap_or_default();
            return Err(Error::Malformed {
                context: context.to_string(),
                message: format!(
                    "unknown field `{prefix}{key}`{at}; did you mean `{prefix}{nearest}`?"
                ),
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
                format!("{} {other}", other.type_str()),
                "must be a number",
            ))
        }
    };
    check(context, field, x, x.is_finite(), "must be a finite number")?;
    Ok(x)
}

/// Puts the table name in front of the field an error names.
fn prefix_field(e: Error, prefix: &str) -> Error {
    match e {
        Error::Invalid {
            context,
            field,
            value,
            rule,
        } => Error::Invalid {
            context,
            field: format!("{prefix}{field}"),
            value,
            rule,
        },
        other => other,
    }
}

fn optional_number(context: &str, t: &Table, key: &str, default: f64) -> Result<f64> {
    t.get(key)
        .map(|v| number(context, key, v))
        .unwrap_or(Ok(default))
}

fn required(
    context: &str,
    prefix: &str,
    t: &Table,
    fields: &[(&str, &str, &str)],
    key: &str,
    units: Units,
) -> Result<f64> {
    let (_, meaning, kind) = fields.iter().find(|f| f.0 == key).expect("known field");
    match t.get(key) {
        Some(v) => number(context, &format!("{prefix}{key}"), v),
        None => Err(Error::Malformed {
            context: context.to_string(),
            message: format!(
                "missing field `{prefix}{key}` ({meaning}, {})",
                unit_name(kind, units)
            ),
        }),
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

fn parse_dimensional(context: &str, t: &Table, units: Units) -> Result<Dimensional> {
    let pre = "dimensional.";
    let get = |k: &str| required(context, pre, t, DIM_FIELDS, k, units);
    let d = Dimensional {
        units,
        m: get("m")?,
        m_body: get("m_body")?,
        c: get("C")?,
        c_body: get("C_body")?,
        k2: get("k2")?,
        h: get("h")?,
        l: get("l")?,
        r0: get("r0")?,
        f: get("f")?,
        f_lat: get("f_lat")?,
        w: get("W")?,
        r_wheel: get("R")?,
        r_rail: get("R_rail")?,
        delta0: get("delta0")?,
        v0: get("V0")?,
        c2: optional_number(context, t, "c2", 0.0).map_err(|e| prefix_field(e, pre))?,
    };
    for (key, x) in [
        ("m", d.m),
        ("m_body", d.m_body),
        ("C", d.c),
        ("C_body", d.c_body),
        ("h", d.h),
        ("l", d.l),
        ("r0", d.r0),
        ("f", d.f),
        ("f_lat", d.f_lat),
        ("W", d.w),
        ("R", d.r_wheel),
        ("R_rail", d.r_rail),
        ("V0", d.v0),
    ] {
        check(context, &format!("{pre}{key}"), x, x > 0.0, "must be > 0")?;
    }
    check(context, "dimensional.k2", d.k2, d.k2 >= 0.0, "must be >= 0")?;
    check(context, "dimensional.c2", d.c2, d.c2 >= 0.0, "must be >= 0")?;
    check(
        context,
        "dimensional.R",
        d.r_wheel,
        d.r_wheel > d.r_rail,
        &format!(
            "must be greater than R_rail = {} (eqs. 3-4 need R - R' > 0)",
            d.r_rail
        ),
    )?;
    Ok(d)
}

fn parse_nondimensional(context: &str, t: &Table, units: Units) -> Result<(NonDim, f64, f64)> {
    let pre = "nondimensional.";
    let get = |k: &str| required(context, pre, t, NONDIM_FIELDS, k, units);
    let nd = NonDim {
        alpha: get("alpha")?,
        rho: get("rho")?,
        sigma: get("sigma")?,
        h: get("h")?,
        j: get("j")?,
        mu: get("mu")?,
        mu_lat: get("mu_lat")?,
        eps2: get("eps2")?,
        eps2g: get("eps2g")?,
        eta: optional_number(context, t, "eta", 0.0).map_err(|e| prefix_field(e, pre))?,
    };
    let v0 = get("V0")?;
    let l = get("l")?;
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
