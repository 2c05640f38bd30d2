//! A part's request read back and checked as a command line is: nothing in a
//! part is trusted.

use super::*;

pub fn malformed(path: &Path, what: &str) -> Error {
    Error::Malformed {
        context: format!("part file {}", path.display()),
        message: what.to_string(),
    }
}

fn num(v: &Value, key: &str, path: &Path) -> Result<f64> {
    v[key]
        .as_f64()
        .ok_or_else(|| malformed(path, &format!("`{key}` is not a number")))
}

fn units(s: &str, path: &Path) -> Result<Units> {
    match s {
        "imperial" => Ok(Units::Imperial),
        "si" => Ok(Units::Si),
        _ => Err(malformed(path, "unknown units")),
    }
}

fn vehicle_from(v: &Value, path: &Path) -> Result<Vehicle> {
    let n = &v["nd"];
    let nd = NonDim {
        alpha: num(n, "alpha", path)?,
        rho: num(n, "rho", path)?,
        sigma: num(n, "sigma", path)?,
        h: num(n, "h", path)?,
        j: num(n, "j", path)?,
        mu: num(n, "mu", path)?,
        mu_lat: num(n, "mu_lat", path)?,
        eps2: num(n, "eps2", path)?,
        eps2g: num(n, "eps2g", path)?,
        eta: num(n, "eta", path)?,
    };
    let d = &v["dimensional"];
    let dimensional = if d.is_null() {
        None
    } else {
        Some(Dimensional {
            units: units(d["units"].as_str().unwrap_or(""), path)?,
            m: num(d, "m", path)?,
            m_body: num(d, "m_body", path)?,
            c: num(d, "C", path)?,
            c_body: num(d, "C_body", path)?,
            k2: num(d, "k2", path)?,
            h: num(d, "h", path)?,
            l: num(d, "l", path)?,
            r0: num(d, "r0", path)?,
            f: num(d, "f", path)?,
            f_lat: num(d, "f_lat", path)?,
            w: num(d, "W", path)?,
            r_wheel: num(d, "R", path)?,
            r_rail: num(d, "R_rail", path)?,
            delta0: num(d, "delta0", path)?,
            v0: num(d, "V0", path)?,
            c2: num(d, "c2", path)?,
        })
    };
    Ok(Vehicle {
        name: v["name"].as_str().unwrap_or("").to_string(),
        nd,
        v0: num(v, "v0", path)?,
        l: num(v, "l", path)?,
        g: num(v, "g", path)?,
        kappa: num(v, "kappa", path)?,
        dimensional,
    })
}

/// Validates a number from a part as the command line validates its text: the
/// same parser and rules (`Axis::parse`, `parse_fixed`); `{}` of an f64 is its
/// exact shortest representation, so nothing is lost on the way.
fn cli_checked<T>(path: &Path, what: &str, r: Result<T>) -> Result<T> {
    r.map_err(|e| malformed(path, &format!("{what}: {e}")))
}

/// An output named in a part: a plain file name, nothing else.
pub fn output_name(v: &Value, path: &Path) -> Result<Option<PathBuf>> {
    let Some(s) = v.as_str() else {
        return if v.is_null() {
            Ok(None)
        } else {
            Err(malformed(path, "an output name is not a string"))
        };
    };
    let p = PathBuf::from(s);
    let plain = p.components().count() == 1
        && matches!(p.components().next(), Some(std::path::Component::Normal(_)));
    if !plain {
        return Err(malformed(
            path,
            &format!("names the output `{s}`: a part names its outputs by file name only (they go beside the parts)"),
        ));
    }
    if s.chars().any(char::is_control) {
        return Err(malformed(
            path,
            &format!("names the output {s:?}: a file name with a control character"),
        ));
    }
    Ok(Some(p))
}

/// A part's list of boundary outputs (`v`, the request's `boundary`): plain
/// file names ([`output_name`]), none null; shared by both models' parts.
pub fn boundary_names(v: &Value, path: &Path) -> Result<Vec<PathBuf>> {
    match v {
        Value::Array(b) => b
            .iter()
            .map(|v| {
                output_name(v, path)?.ok_or_else(|| malformed(path, "a boundary output is null"))
            })
            .collect(),
        _ => Err(malformed(path, "no boundary list")),
    }
}

pub(super) fn request_from(r: &Value, path: &Path) -> Result<MapRequest> {
    let g = &r["grid"];
    let mut axes = Vec::new();
    let flags = ["--x", "--y", "--z"];
    let list = g["axes"]
        .as_array()
        .ok_or_else(|| malformed(path, "no axes"))?;
    if list.is_empty() || list.len() > 3 {
        return Err(malformed(
            path,
            &format!("has {} axes, not 1 to 3", list.len()),
        ));
    }
    for (k, a) in list.iter().enumerate() {
        let spec = format!(
            "{}:{}:{}:{}{}",
            a["quantity"].as_str().unwrap_or("?"),
            num(a, "start", path)?,
            num(a, "end", path)?,
            a["count"]
                .as_u64()
                .ok_or_else(|| malformed(path, "an axis count is not a whole number"))?,
            if a["log"].as_bool().unwrap_or(false) {
                ":log"
            } else {
                ""
            }
        );
        axes.push(cli_checked(path, "axis", Axis::parse(&spec, flags[k]))?);
    }
    let mut fixed = Vec::new();
    for f in g["fixed"]
        .as_array()
        .ok_or_else(|| malformed(path, "no fixed values"))?
    {
        let spec = format!(
            "{}={}",
            f[0].as_str().unwrap_or("?"),
            f[1].as_f64()
                .ok_or_else(|| malformed(path, "bad fixed value"))?
        );
        fixed.push(cli_checked(
            path,
            "fixed value",
            crate::grid::parse_fixed(&spec),
        )?);
    }
    let grid = cli_checked(
        path,
        "grid",
        Grid::new(axes, fixed, units(g["units"].as_str().unwrap_or(""), path)?),
    )?;
    let groups = r["groups"]
        .as_array()
        .ok_or_else(|| malformed(path, "no groups"))?
        .iter()
        .map(|g| match g.as_str() {
            Some("lateral") => Ok(Group::Lateral),
            Some("yaw") => Ok(Group::Yaw),
            _ => Err(malformed(path, "unknown group")),
        })
        .collect::<Result<Vec<_>>>()?;
    if groups.is_empty() || groups.len() > 2 || (groups.len() == 2 && groups[0] == groups[1]) {
        return Err(malformed(path, "groups must be lateral, yaw or both"));
    }
    let vehicle = vehicle_from(&r["vehicle"], path)?;
    check_vehicle(&vehicle, path)?;
    // the checks that need the vehicle too (value ranges, one damping law), as
    // `map` makes them before its work
    for g in &groups {
        cli_checked(path, "request", grid.base_params(&vehicle, *g))?;
    }
    for i in 0..grid.axes.len() {
        cli_checked(path, "request", grid.model_values(i, &vehicle))?;
    }
    let boundary = boundary_names(&r["boundary"], path)?;
    Ok(MapRequest {
        vehicle,
        vehicle_source: r["vehicle_source"].as_str().unwrap_or("").to_string(),
        grid,
        groups,
        options: Default::default(),
        field: output_name(&r["field"], path)?,
        png: output_name(&r["png"], path)?,
        color: match r["color"].as_str() {
            Some("growth") => ColorMode::Growth,
            Some("regions") => ColorMode::Regions,
            _ => return Err(malformed(path, "color must be regions or growth")),
        },
        boundary,
        slab: None,
        layers: match r["layers"].as_array() {
            Some(l) if !l.is_empty() => crate::layers::parse_layers(
                &l.iter()
                    .filter_map(|x| x.as_str())
                    .collect::<Vec<_>>()
                    .join(","),
            )?,
            _ => Vec::new(),
        },
        svg: None,
        speed_unit: match &r["speed_unit"] {
            Value::Null => crate::picture::SpeedUnit::Native,
            v if v.as_str() == Some("km/h") => crate::picture::SpeedUnit::KmH,
            _ => return Err(malformed(path, "speed_unit must be km/h or absent")),
        },
    })
}

/// A part's vehicle under the rules a vehicle file's is checked by.
fn check_vehicle(v: &Vehicle, path: &Path) -> Result<()> {
    let context = format!("part file {}: vehicle", path.display());
    if v.g.is_nan() || v.g < 0.0 {
        return Err(Error::invalid(
            &context,
            "g",
            v.g,
            "must be >= 0 (loss factor)",
        ));
    }
    if v.kappa.is_nan() || v.kappa < 0.0 {
        return Err(Error::invalid(&context, "kappa", v.kappa, "must be >= 0"));
    }
    for (name, x) in [("V0", v.v0), ("l", v.l)] {
        if !(x.is_finite() && x > 0.0) {
            return Err(Error::invalid(
                &context,
                name,
                x,
                "must be a finite number > 0",
            ));
        }
    }
    // a part file holds the groups themselves (its header's `rho`, ...)
    crate::model::check_groups(&context, &v.nd, v.g, v.kappa, |n| {
        format!("non-dimensional group {n}")
    })?;
    if let Some(d) = &v.dimensional {
        let vals = [
            d.m, d.m_body, d.c, d.c_body, d.k2, d.h, d.l, d.r0, d.f, d.f_lat, d.w, d.r_wheel,
            d.r_rail, d.delta0, d.v0, d.c2,
        ];
        if vals.iter().any(|x| !x.is_finite()) {
            return Err(malformed(path, "a dimensional vehicle value is not finite"));
        }
    }
    Ok(())
}
