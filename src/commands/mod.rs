//! The subcommands: each module's `run` checks its flags, does the work, writes
//! its outputs (all or none) and returns a result whose `Display` is exactly the
//! summary `huntmap` prints on stdout. The binary only parses, dispatches and
//! prints; nothing here prints except the commands whose lines stream while they
//! run (`bench`, `fuzz`: a measurement or a campaign takes seconds to hours).

pub mod bench;
pub mod design;
pub mod figures;
pub mod fuzz;
pub mod locus;
pub mod map;
pub mod merge;
pub mod report;

use crate::cli::{Command, UnitsArg};
use crate::model::{Units, Vehicle};
use crate::{vehicle, Error, Result};
use std::fmt;

/// What a command leaves on stdout.
pub enum Outcome {
    /// `--vehicle list` (or `help`): the built-in vehicles.
    VehicleList(String),
    Report(report::ReportOutcome),
    Map(map::MapOutcome),
    Locus(locus::LocusOutcome),
    Figures(figures::FiguresOutcome),
    Design(Box<design::DesignOutcome>),
    /// The design of a vehicle of members and elements: its summary.
    GeneralDesign(String),
    Merge(merge::MergeOutcome),
    Fuzz(fuzz::FuzzOutcome),
    Bench(bench::BenchOutcome),
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::VehicleList(s) => f.write_str(s),
            Outcome::Report(o) => o.fmt(f),
            Outcome::Map(o) => o.fmt(f),
            Outcome::Locus(o) => o.fmt(f),
            Outcome::Figures(o) => o.fmt(f),
            Outcome::Design(o) => o.fmt(f),
            Outcome::GeneralDesign(s) => f.write_str(s),
            Outcome::Merge(o) => o.fmt(f),
            Outcome::Fuzz(o) => o.fmt(f),
            Outcome::Bench(o) => o.fmt(f),
        }
    }
}

/// `--vehicle list` (or `help`) names the built-in vehicles instead of running.
pub fn vehicle_list(command: &Command) -> Option<Outcome> {
    let vehicle = match command {
        Command::Report(a) => &a.vehicle,
        Command::Map(a) => &a.vehicle,
        Command::Design(a) => &a.vehicle,
        Command::Bench(a) => &a.vehicle,
        Command::Locus(a) => &a.vehicle,
        _ => return None,
    };
    (vehicle == "list" || vehicle == "help").then(|| {
        let members: Vec<(&str, String)> = crate::general::BUILTINS
            .iter()
            .map(|(name, _)| {
                let about = match crate::general::builtin(name) {
                    Some(Ok(v)) => v.description,
                    _ => String::new(),
                };
                (*name, about)
            })
            .collect();
        let members: Vec<(&str, &str)> = members.iter().map(|(n, a)| (*n, a.as_str())).collect();
        // `report --json` reads JSON: the list as records (it printed the text)
        if matches!(command, Command::Report(a) if a.json) {
            let records: Vec<serde_json::Value> = vehicle::BUILTINS
                .iter()
                .map(|(name, about, _)| (*name, *about, "3 x 3 model"))
                .chain(
                    members
                        .iter()
                        .map(|(n, a)| (*n, *a, "members and elements")),
                )
                .map(|(name, about, model)| {
                    serde_json::json!({"name": name, "model": model, "description": about})
                })
                .collect();
            let text = serde_json::to_string_pretty(&serde_json::json!({ "vehicles": records }))
                .unwrap_or_default();
            return Outcome::VehicleList(text + "\n");
        }
        Outcome::VehicleList(vehicle::builtin_list(&members))
    })
}

/// `--units`, or the vehicle's own units where it is not given.
pub(crate) fn units_or(units: Option<UnitsArg>, vehicle_units: Units) -> Units {
    units.map_or(vehicle_units, Units::from)
}

/// A vehicle and its file's units; its plausibility warnings go to stderr, one
/// line each.
pub(crate) fn load_vehicle(name: &str) -> Result<(Vehicle, Units)> {
    let l = vehicle::load_full(name)?;
    for w in &l.warnings {
        eprintln!("huntmap: warning: {w}");
    }
    Ok((l.vehicle, l.units))
}

/// The vehicle of members and elements `name` names (`None` for the 3 x 3
/// model's); its plausibility warnings go to stderr, one line each.
pub(crate) fn load_general(name: &str) -> Result<Option<crate::general::GeneralVehicle>> {
    let v = crate::general::load(name)?;
    if let Some(v) = &v {
        let context = if crate::general::BUILTINS.iter().any(|(n, _)| *n == name) {
            format!("built-in vehicle {name}")
        } else {
            format!("vehicle file {name}")
        };
        for w in crate::general::file::plausibility(v, &context) {
            eprintln!("huntmap: warning: {w}");
        }
    }
    Ok(v)
}

/// Refuses a vehicle of members and elements where only the 3 x 3 model is mapped yet.
pub(crate) fn three_by_three_only(vehicle: &str, command: &str) -> Result<()> {
    if crate::general::load(vehicle)?.is_some() {
        return Err(Error::Request(format!(
            "--vehicle {vehicle}: a vehicle of members and elements; `huntmap {command}` handles only the 3 x 3 model so far (report, map, locus and design handle both)"
        )));
    }
    Ok(())
}

/// Paths joined by ", " as the summaries name them.
pub(crate) fn joined(paths: &[std::path::PathBuf]) -> String {
    paths
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ")
}
