//! Vehicle files of members and elements (issue #13): `[[wheelset]]`, `[[body]]`,
//! `[[spring]]` and `[[damper]]` tables in SI or imperial units.
//!
//! Errors follow the project's style: one line naming the file, the field, the rule
//! and the value; unknown keys get the nearest valid one; every missing field of a
//! table is listed at once.

mod fields;
mod members;
mod warnings;

pub use members::{Contact, Direction, Element, ElementKind, GeneralVehicle, Member, TRACK};
pub use warnings::{check_rates, check_rates_of, numerical_limits, plausibility, MAX_RATE_PER_S};

use crate::error::{Error, Result};
use crate::vehicle::{edit_distance, header, Header};
use fields::*;
use toml::{Table, Value};

/// The tables of a vehicle file of members and elements.
const GENERAL_TABLES: [&str; 4] = ["wheelset", "body", "spring", "damper"];

/// Whether a vehicle file's text is of members and elements (has a
/// `[[wheelset]]`, `[[body]]`, `[[spring]]` or `[[damper]]`).
pub fn is_general(text: &str) -> bool {
    match text.parse::<Table>() {
        // any table of members or elements (none is a 3 x 3 file's key): a file
        // of bodies and springs without a wheelset is told it needs one, not
        // that `body` is no field of the 3 x 3 model
        Ok(t) => GENERAL_TABLES.iter().any(|k| t.contains_key(*k)),
        // malformed: the general parser reports the TOML error where the text says so
        Err(_) => text.lines().any(|l| {
            let l = l.trim_start();
            GENERAL_TABLES
                .iter()
                .any(|k| l.starts_with(&format!("[[{k}]]")))
        }),
    }
}

/// Most degrees of freedom of a vehicle file (lateral and yaw of every
/// member): each grid point solves a dense eigenproblem of up to twice as many
/// states, whose time and memory grow as their cube and square.
pub const MAX_DOF: usize = 128;

/// Most springs and dampers of a vehicle file.
pub const MAX_ELEMENTS: usize = 4096;

/// Refuses a file of more members or elements than huntmap assembles, before
/// any of them is read (a file of thousands of wheelsets would otherwise take
/// gigabytes and hours at its first point).
fn size_bounds(context: &str, root: &Table) -> Result<()> {
    let count = |keys: &[&str]| -> usize {
        keys.iter()
            .map(|k| match root.get(*k) {
                Some(Value::Array(a)) => a.len(),
                Some(_) => 1,
                None => 0,
            })
            .sum()
    };
    let members = count(&["wheelset", "body"]);
    if 2 * members > MAX_DOF {
        return Err(fields::malformed(
            context,
            format!(
                "{members} members ([[wheelset]] and [[body]]) have {} degrees of freedom: at most {MAX_DOF} (that is {} members) are assembled, as every grid point solves a dense eigenproblem of up to {} states",
                2 * members,
                MAX_DOF / 2,
                2 * MAX_DOF
            ),
        ));
    }
    let elements = count(&["spring", "damper"]);
    if elements > MAX_ELEMENTS {
        return Err(fields::malformed(
            context,
            format!("{elements} elements ([[spring]] and [[damper]]): at most {MAX_ELEMENTS}"),
        ));
    }
    Ok(())
}

/// Loads a vehicle file of members and elements.
pub fn load(path: &str) -> Result<GeneralVehicle> {
    let text = crate::vehicle::read_text(path)?;
    parse(&text, &format!("vehicle file {path}"))
}

/// Parses and validates the text of a vehicle file of members and elements;
/// `context` names it in errors.
pub fn parse(text: &str, context: &str) -> Result<GeneralVehicle> {
    let root: Table = text
        .parse()
        .map_err(|e: toml::de::Error| malformed(context, crate::vehicle::toml_error(text, &e)))?;
    // a 3 x 3 file with a table of members: "unknown field `g`; did you
    // mean `name`?" named neither kind
    if let Some(k) = ["g", "kappa", "damping", "dimensional", "nondimensional"]
        .iter()
        .find(|k| root.contains_key(**k))
    {
        let table = GENERAL_TABLES
            .iter()
            .find(|t| root.contains_key(**t))
            .unwrap_or(&"wheelset");
        return Err(malformed(
            context,
            format!(
                "mixes the two kinds of vehicle file: `{k}` is a field of the 3 x 3 model's file (docs/MODEL.md §2), [[{table}]] a table of a vehicle of members and elements (docs/GENERAL_MODEL.md); a file is one or the other"
            ),
        ));
    }
    unknown_keys(context, "", &root, TOP)?;
    size_bounds(context, &root)?;
    let Header {
        name,
        description,
        units,
    } = header(context, &root)?;
    let description = description.unwrap_or_default();
    let (mass_u, len_u, force_u) = unit_names(units);
    let mut members = Vec::new();
    for (kind, valid) in [("wheelset", WHEELSET), ("body", BODY)] {
        for (i, t) in tables(context, &root, kind)?.into_iter().enumerate() {
            let given = name_of(context, t, kind, i + 1)?;
            // wheelset.front.mass, or wheelset[1].mass for one without a name
            let prefix = match &given {
                Some(n) => format!("{kind}.{n}."),
                None => format!("{kind}[{}].", i + 1),
            };
            unknown_keys(context, &prefix, t, valid)?;
            let mut f = Fields {
                context,
                prefix: prefix.clone(),
                t,
                missing: Vec::new(),
            };
            if given.is_none() {
                f.missing.push(format!(
                    "`{prefix}name` (a name other members and elements refer to)"
                ));
            }
            let x = f.required(
                "x",
                &format!("position along the vehicle, forward positive, {len_u}"),
            )?;
            let mass = f.required("mass", &format!("{mass_u}, may be 0"))?;
            let yaw_inertia =
                f.required("yaw_inertia", &format!("{mass_u} {len_u}^2, may be 0"))?;
            f.check("mass", mass, mass >= 0.0, "must be >= 0")?;
            f.check(
                "yaw_inertia",
                yaw_inertia,
                yaw_inertia >= 0.0,
                "must be >= 0",
            )?;
            let contact = if kind == "wheelset" {
                let r0 = f.required("rolling_radius", &format!("r0, {len_u}"))?;
                let l0 = f.required(
                    "half_gauge",
                    &format!("l0, half the contact-point spacing, {len_u}"),
                )?;
                let f11 = f.required(
                    "f11",
                    &format!("longitudinal creep coefficient of one contact, {force_u}"),
                )?;
                let f22 = f.required(
                    "f22",
                    &format!("lateral creep coefficient of one contact, {force_u}"),
                )?;
                for (k, v) in [
                    ("rolling_radius", r0),
                    ("half_gauge", l0),
                    ("f11", f11),
                    ("f22", f22),
                ] {
                    f.check(k, v, v > 0.0, "must be > 0")?;
                }
                let r = f.number("R")?;
                let r_rail = f.number("R_rail")?;
                let delta0 = f.number("delta0")?;
                let conicity = f.number("conicity")?;
                let radii = |f: &mut Fields, why: &str| -> Result<Option<(f64, f64)>> {
                    match (r, r_rail) {
                        (Some(r), Some(rr)) => {
                            f.check("R_rail", rr, rr > 0.0, "must be > 0")?;
                            f.check(
                                "R",
                                r,
                                r > rr,
                                &format!("must be greater than R_rail = {rr} (eqs. 3-4 need R - R_rail > 0)"),
                            )?;
                            Ok(Some((r, rr)))
                        }
                        _ => {
                            for (k, v) in [("R", r), ("R_rail", r_rail)] {
                                if v.is_none() {
                                    f.miss(k, why);
                                }
                            }
                            Ok(None)
                        }
                    }
                };
                let lambda = match (conicity, delta0) {
                    (Some(_), Some(d)) => {
                        return Err(Error::invalid(
                            context,
                            format!("{prefix}delta0"),
                            d,
                            "give either `conicity` or the profile (R, R_rail, delta0), not both",
                        ))
                    }
                    (Some(c), None) => c,
                    (None, None) => {
                        f.missing.push(format!(
                            "`{prefix}conicity` (effective conicity lambda; or R, R_rail and delta0)"
                        ));
                        f64::NAN
                    }
                    (None, Some(d)) => {
                        let rr = radii(
                            &mut f,
                            &format!(
                                "profile radius for the conicity R delta0/(R - R_rail), {len_u}"
                            ),
                        )?;
                        match rr {
                            Some((r, rr)) => r * d / (r - rr),
                            None => f64::NAN,
                        }
                    }
                };
                let k_grav = match (f.number("gravitational_stiffness")?, f.number("axle_load")?) {
                    (Some(_), Some(w)) => {
                        return Err(Error::invalid(
                            context,
                            format!("{prefix}axle_load"),
                            w,
                            "give either `gravitational_stiffness` or `axle_load`, not both",
                        ))
                    }
                    (Some(k), None) => {
                        f.check("gravitational_stiffness", k, k >= 0.0, "must be >= 0")?;
                        k
                    }
                    (None, Some(w)) => {
                        f.check("axle_load", w, w >= 0.0, "must be >= 0")?;
                        match radii(&mut f, &format!("profile radius for the gravitational stiffness W/(R - R_rail), {len_u}"))? {
                            // W eps / l0 with eps = l0 / (R - R_rail), eq. 3
                            Some((r, rr)) => w / (r - rr),
                            None => f64::NAN,
                        }
                    }
                    (None, None) => {
                        f.missing.push(format!(
                            "`{prefix}gravitational_stiffness` ({force_u}/{len_u}, may be 0; or axle_load with R and R_rail)"
                        ));
                        f64::NAN
                    }
                };
                Some(Contact {
                    rolling_radius: r0,
                    half_gauge: l0,
                    conicity: lambda,
                    f11,
                    f22,
                    gravitational_stiffness: k_grav,
                })
            } else {
                None
            };
            f.done()?;
            let name = given.expect("checked by done");
            members.push(Member {
                name,
                x,
                mass,
                yaw_inertia,
                contact,
            });
        }
    }
    if !members.iter().any(|m| m.contact.is_some()) {
        return Err(malformed(
            context,
            "no [[wheelset]]: a vehicle of members needs at least one wheelset".into(),
        ));
    }
    for (i, m) in members.iter().enumerate() {
        if m.name == TRACK {
            return Err(Error::invalid(
                context,
                format!(
                    "{}.name",
                    if m.contact.is_some() {
                        "wheelset"
                    } else {
                        "body"
                    }
                ),
                "\"track\"",
                "is reserved for the ground end of an element",
            ));
        }
        if let Some(o) = members[..i].iter().find(|o| o.name == m.name) {
            return Err(Error::invalid(
                context,
                format!("{}.name", member_table(m)),
                format!("\"{}\"", m.name),
                format!(
                    "must be unique among members and elements (a [[{}]] has it already)",
                    member_table(o)
                ),
            ));
        }
    }

    let mut elements = Vec::new();
    for (kind, key, valid) in [
        (ElementKind::Spring, "spring", SPRING),
        (ElementKind::Damper, "damper", DAMPER),
    ] {
        for (i, t) in tables(context, &root, key)?.into_iter().enumerate() {
            let given = name_of(context, t, key, i + 1)?;
            let prefix = match &given {
                Some(n) => format!("{key}.{n}."),
                None => format!("{key}[{}].", i + 1),
            };
            unknown_keys(context, &prefix, t, valid)?;
            let mut f = Fields {
                context,
                prefix: prefix.clone(),
                t,
                missing: Vec::new(),
            };
            let between = match t.get("between") {
                None => {
                    f.missing.push(format!(
                        "`{prefix}between` (two member names, or a member and \"track\")"
                    ));
                    None
                }
                Some(Value::Array(a)) if a.len() == 2 && a.iter().all(|v| v.as_str().is_some()) => {
                    let a0 = a[0].as_str().unwrap_or_default();
                    let a1 = a[1].as_str().unwrap_or_default();
                    let find = |n: &str| -> Result<Option<usize>> {
                        if n == TRACK {
                            return Ok(None);
                        }
                        match members.iter().position(|m| m.name == n) {
                            Some(i) => Ok(Some(i)),
                            None => {
                                let names: Vec<&str> = members
                                    .iter()
                                    .map(|m| m.name.as_str())
                                    .chain([TRACK])
                                    .collect();
                                let nearest = names
                                    .iter()
                                    .min_by_key(|v| edit_distance(n, v))
                                    .copied()
                                    .unwrap_or(TRACK);
                                // the name first, the suggestion last (the
                                // rule's ", got NAME" came after the question)
                                Err(malformed(
                                    context,
                                    format!(
                                        "field `{prefix}between`: \"{n}\" names no member (members: {}); did you mean \"{nearest}\"?",
                                        names.join(", ")
                                    ),
                                ))
                            }
                        }
                    };
                    let (ia, ib) = (find(a0)?, find(a1)?);
                    let (a, b) = match (ia, ib) {
                        (None, None) => {
                            return Err(Error::invalid(
                                context,
                                format!("{prefix}between"),
                                "[\"track\", \"track\"]",
                                "must name at least one member",
                            ))
                        }
                        (Some(a), Some(b)) if a == b => {
                            return Err(Error::invalid(
                                context,
                                format!("{prefix}between"),
                                format!("[\"{a0}\", \"{a1}\"]"),
                                "must name two different members",
                            ))
                        }
                        (Some(a), b) => (a, b),
                        (None, Some(b)) => (b, None),
                    };
                    Some((a, b))
                }
                Some(v) => {
                    return Err(Error::invalid(
                        context,
                        format!("{prefix}between"),
                        crate::vehicle::read::value_text(v),
                        "must be two names, [\"member\", \"member\"] or [\"member\", \"track\"]",
                    ))
                }
            };
            let direction = match t.get("direction") {
                None => {
                    f.missing.push(format!(
                        "`{prefix}direction` (lateral, longitudinal or yaw)"
                    ));
                    Direction::Lateral
                }
                Some(Value::String(s)) if s == "lateral" => Direction::Lateral,
                Some(Value::String(s)) if s == "longitudinal" => Direction::Longitudinal,
                Some(Value::String(s)) if s == "yaw" => Direction::Yaw,
                Some(v) => {
                    return Err(Error::invalid(
                        context,
                        format!("{prefix}direction"),
                        crate::vehicle::read::value_text(v),
                        "must be \"lateral\", \"longitudinal\" or \"yaw\"",
                    ))
                }
            };
            if let (Direction::Yaw, Some(v)) = (direction, t.get("at")) {
                // it was read and ignored
                return Err(Error::invalid(
                    context,
                    format!("{prefix}at"),
                    crate::vehicle::read::value_text(v),
                    "is not used by a yaw element (a moment between its members, at no point): leave it out, or make the element a longitudinal pair (direction = \"longitudinal\", at = [x, y], mirrored = true), whose yaw stiffness is 2 k y^2",
                ));
            }
            let at = match t.get("at") {
                None if direction == Direction::Yaw || t.get("direction").is_none() => (0.0, 0.0),
                None => {
                    f.missing.push(format!(
                        "`{prefix}at` (attachment point [x, y] in vehicle coordinates, {len_u})"
                    ));
                    (0.0, 0.0)
                }
                Some(Value::Array(a)) if a.len() == 2 => {
                    let mut xy = [0.0; 2];
                    for (k, v) in a.iter().enumerate() {
                        xy[k] = match v {
                            Value::Float(x) if x.is_finite() => *x,
                            Value::Integer(i) => *i as f64,
                            other => {
                                return Err(Error::invalid(
                                    context,
                                    format!("{prefix}at"),
                                    crate::vehicle::read::value_text(&Value::Array(a.clone())),
                                    format!(
                                        "must be two finite numbers [x, y], element {} is {}",
                                        k + 1,
                                        crate::vehicle::read::value_text(other)
                                    ),
                                ))
                            }
                        };
                    }
                    (xy[0], xy[1])
                }
                Some(v) => {
                    return Err(Error::invalid(
                        context,
                        format!("{prefix}at"),
                        crate::vehicle::read::value_text(v),
                        "must be two numbers [x, y]",
                    ))
                }
            };
            let mirrored = match t.get("mirrored") {
                None => false,
                Some(Value::Boolean(b)) => *b,
                Some(v) => {
                    return Err(Error::invalid(
                        context,
                        format!("{prefix}mirrored"),
                        crate::vehicle::read::value_text(v),
                        "must be true or false",
                    ))
                }
            };
            let per = if direction == Direction::Yaw {
                "rad"
            } else {
                len_u
            };
            let (value, loss_factor) = match kind {
                ElementKind::Spring => {
                    let k = f.required(
                        "stiffness",
                        &format!(
                            "{force_u}/{per}{}",
                            if direction == Direction::Yaw {
                                format!(" x {len_u}")
                            } else {
                                String::new()
                            }
                        ),
                    )?;
                    f.check("stiffness", k, k >= 0.0, "must be >= 0")?;
                    let g = f.number("loss_factor")?.unwrap_or(0.0);
                    f.check(
                        "loss_factor",
                        g,
                        g >= 0.0,
                        "must be >= 0 (hysteretic loss factor)",
                    )?;
                    (k, g)
                }
                ElementKind::Damper => {
                    let c = f.required(
                        "damping",
                        &format!(
                            "{force_u} s/{per}{}",
                            if direction == Direction::Yaw {
                                format!(" x {len_u}")
                            } else {
                                String::new()
                            }
                        ),
                    )?;
                    f.check("damping", c, c >= 0.0, "must be >= 0")?;
                    (c, 0.0)
                }
            };
            f.done()?;
            let (a, b) = between.expect("checked by done");
            let name = given.unwrap_or(format!("{key}{}", i + 1));
            elements.push(Element {
                name,
                kind,
                a,
                b,
                direction,
                at,
                mirrored,
                value,
                loss_factor,
            });
        }
    }
    for (i, e) in elements.iter().enumerate() {
        let holder = if e.name == TRACK {
            Some("is the ground end of an element".to_string())
        } else if let Some(m) = members.iter().find(|m| m.name == e.name) {
            Some(format!("a [[{}]] has it already", member_table(m)))
        } else {
            elements[..i]
                .iter()
                .find(|o| o.name == e.name)
                .map(|o| format!("a [[{}]] has it already", o.kind.name()))
        };
        if let Some(holder) = holder {
            return Err(Error::invalid(
                context,
                format!("{}.name", e.kind.name()),
                format!("\"{}\"", e.name),
                format!("must be unique among members and elements and not \"track\" ({holder})"),
            ));
        }
    }
    for (i, m) in members.iter().enumerate() {
        if !elements.iter().any(|e| e.a == i || e.b == Some(i)) && m.contact.is_none() {
            return Err(Error::invalid(
                context,
                format!("body.{}", m.name),
                "no elements",
                "a body must be tied to something by at least one spring or damper",
            ));
        }
    }
    let v = GeneralVehicle {
        name,
        description,
        units,
        members,
        elements,
    };
    numerical_limits(&v, context)?;
    Ok(v)
}

/// The file's table of a member: `wheelset` or `body`.
fn member_table(m: &Member) -> &'static str {
    if m.contact.is_some() {
        "wheelset"
    } else {
        "body"
    }
}
