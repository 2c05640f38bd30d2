//! `huntmap report`: exact critical speeds and the paper's closed forms.

use super::{load_vehicle, units_or};
use crate::cli::ReportArgs;
use crate::general::report::GeneralReport;
use crate::general::GeneralVehicle;
use crate::report::Report;
use crate::{Error, Result};
use std::fmt;

/// The report of a 3 x 3 vehicle or of a vehicle of members and elements, as
/// the table or (`--json`) one JSON object.
pub enum ReportOutcome {
    Wickens { report: Report, json: bool },
    General { report: GeneralReport, json: bool },
}

pub fn run(args: ReportArgs) -> Result<ReportOutcome> {
    if let Some(gv) = super::load_general(&args.vehicle)? {
        return general_report(&gv, &args);
    }
    if args.speed.is_some() {
        return Err(Error::Request(
            "--speed applies to vehicles of members and elements ([[wheelset]] files); the 3 x 3 report searches 1-1000 ft/s".into(),
        ));
    }
    let (v, file_units) = load_vehicle(&args.vehicle)?;
    let report = crate::report::report_in(&v, units_or(args.units, file_units))?;
    Ok(ReportOutcome::Wickens {
        report,
        json: args.json,
    })
}

/// The report of a vehicle of members and elements (src/general/).
fn general_report(gv: &GeneralVehicle, args: &ReportArgs) -> Result<ReportOutcome> {
    let units = units_or(args.units, gv.units);
    let speed = args
        .speed
        .as_deref()
        .map(|s| crate::general::report::parse_speed(s, units))
        .transpose()?;
    let report = crate::general::report::report(gv, speed, units)?;
    Ok(ReportOutcome::General {
        report,
        json: args.json,
    })
}

impl fmt::Display for ReportOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let pretty = |v: &serde_json::Value| serde_json::to_string_pretty(v).expect("json");
        match self {
            ReportOutcome::Wickens { report, json: true } => {
                writeln!(f, "{}", pretty(&report.to_json()))
            }
            ReportOutcome::Wickens {
                report,
                json: false,
            } => f.write_str(&report.to_text()),
            ReportOutcome::General { report, json: true } => {
                writeln!(f, "{}", pretty(&report.to_json()))
            }
            ReportOutcome::General {
                report,
                json: false,
            } => f.write_str(&report.to_text()),
        }
    }
}
