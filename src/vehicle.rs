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

mod fields;
mod parse;
pub(crate) mod read;
mod warnings;

pub use parse::parse_full;
pub use read::edit_distance;
pub(crate) use read::printable;
pub(crate) use read::{check_text, header, toml_error, Header};
pub(crate) use warnings::short as short_number;
pub use warnings::G_PLAUSIBLE;
pub(crate) use warnings::{
    shown, unit_symbols, units_hint, CREEP_PER_AXLE_LOAD, GRAVITY, HALF_GAUGE_M, ROLLING_RADIUS_M,
};

use crate::error::{Error, Result};
use crate::model::{Dimensional, Units, Vehicle};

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

/// The built-in vehicles of members and elements: (name, file text); the general
/// model loads them (`crate::general::BUILTINS`), and their names are here so
/// that a near-miss of any built-in name is answered from this module.
pub const MEMBER_BUILTINS: &[(&str, &str)] = &[
    (
        "wickens1965-general",
        include_str!("../vehicles/wickens1965-general.toml"),
    ),
    (
        "restrained-wheelset",
        include_str!("../vehicles/restrained-wheelset.toml"),
    ),
    (
        "two-axle-wagon",
        include_str!("../vehicles/two-axle-wagon.toml"),
    ),
    ("bogie", include_str!("../vehicles/bogie.toml")),
    (
        "cooperrider-bogie",
        include_str!("../vehicles/cooperrider-bogie.toml"),
    ),
    (
        "bogie-vehicle",
        include_str!("../vehicles/bogie-vehicle.toml"),
    ),
    (
        "cooperrider-vehicle",
        include_str!("../vehicles/cooperrider-vehicle.toml"),
    ),
];

/// The list `--vehicle list` prints: the 3 x 3 model's built-in vehicles, then
/// `members`, (name, description) of the built-in vehicles of members and elements.
pub fn builtin_list(members: &[(&str, &str)]) -> String {
    let mut s = String::from("built-in vehicles (--vehicle NAME):\n");
    for (name, about, _) in BUILTINS {
        s.push_str(&format!("  {name:<22} {about}\n"));
    }
    if !members.is_empty() {
        s.push_str("vehicles of members and elements (--vehicle NAME):\n");
        for (name, about) in members {
            s.push_str(&format!("  {name:<22} {about}\n"));
        }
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

/// The field an error about group `name` names: `nondimensional.rho` where the
/// file gives the groups, the group and what it is computed from where it gives
/// [dimensional] values (a mass of 1e-300 makes rho = m'/m 4e302), and `g` or
/// `kappa` as they are.
pub(crate) fn group_field(name: &str, from_dimensional: bool) -> String {
    match fields::NONDIM_FIELDS.iter().find(|f| f.0 == name) {
        Some(f) if from_dimensional => {
            format!("non-dimensional group {name} = {}, from [dimensional]", f.1)
        }
        Some(_) => format!("nondimensional.{name}"),
        None => name.to_string(),
    }
}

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
    crate::model::check_groups(context, &nd, g, kappa, |n| group_field(n, true))?;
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
pub const MAX_FILE_BYTES: u64 = 16 << 20;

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
            let names: Vec<&str> = BUILTINS
                .iter()
                .map(|b| b.0)
                .chain(MEMBER_BUILTINS.iter().map(|b| b.0))
                .collect();
            let nearest = names
                .iter()
                .copied()
                .min_by_key(|n| edit_distance(&path_or_name.to_lowercase(), n))
                .unwrap_or(BUILTIN);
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
    let file = crate::output::open_input(std::path::Path::new(path)).map_err(io)?;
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
