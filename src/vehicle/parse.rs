//! Parsing and validating a 3x3 vehicle file's text: the top-level fields, then
//! the `[dimensional]` or `[nondimensional]` table, then the damping law.

use super::fields::*;
use super::read::*;
use super::warnings::*;
use super::{from_dimensional, Loaded};
use crate::error::{Error, Result};
use crate::model::{Dimensional, NonDim, Units, Vehicle};
use toml::{Table, Value};

/// [`super::parse`] with the file's units and its warnings.
pub fn parse_full(text: &str, context: &str) -> Result<Loaded> {
    let table: Table = text
        .parse()
        .map_err(|e: toml::de::Error| Error::Malformed {
            context: context.to_string(),
            message: toml_error(text, &e),
        })?;
    check_fields(text, context, "", &table, TOP_FIELDS)?;
    let Header { name, units, .. } = header(context, &table)?;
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
    let from_dimensional = dimensional.is_some();
    crate::model::check_groups(context, &nd, g, kappa, |name| {
        super::group_field(name, from_dimensional)
    })?;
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
