//! `huntmap locus`: eigenvalues against speed, as CSV, JSON and a picture.

use super::{load_vehicle, three_by_three_only, units_or};
use crate::cli::LocusArgs;
use crate::locus::{locus, parse_speed, Locus};
use crate::Result;
use std::fmt;
use std::path::PathBuf;

/// The locus and the files it was written to.
pub struct LocusOutcome {
    pub locus: Locus,
    pub csv: Option<PathBuf>,
    pub json: Option<PathBuf>,
    pub png: Option<PathBuf>,
}

pub fn run(args: LocusArgs) -> Result<LocusOutcome> {
    three_by_three_only(&args.vehicle, "locus")?;
    let (v, file_units) = load_vehicle(&args.vehicle)?;
    let units = units_or(args.units, file_units);
    let axis = parse_speed(&args.speed)?;
    // each path checked, its extension (.csv, .json, .png) with it
    for (p, flag) in [
        (&args.csv, "--csv"),
        (&args.json, "--json"),
        (&args.png, "--png"),
    ] {
        if let Some(p) = p {
            crate::output::check_output_path(p, flag)?;
        }
    }
    let l = locus(&v, &args.group.groups(), &axis, units)?;
    // everything computed before anything is written: all outputs or none
    let png_bytes = match &args.png {
        Some(_) => Some(crate::render::render(&crate::locus_figure::locus_figure(
            &l,
        )?)?),
        None => None,
    };
    // committed together: all outputs or none
    let mut files = Vec::new();
    if let Some(p) = &args.csv {
        files.push(crate::output::bytes_file(p, l.to_csv().as_bytes())?);
    }
    if let Some(p) = &args.json {
        files.push(crate::output::json_file(p, &l.to_json(&args.vehicle))?);
    }
    if let (Some(p), Some(b)) = (&args.png, png_bytes) {
        files.push(crate::output::bytes_file(p, &b)?);
    }
    crate::output::commit_all(files)?;
    Ok(LocusOutcome {
        locus: l,
        csv: args.csv,
        json: args.json,
        png: args.png,
    })
}

impl fmt::Display for LocusOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}", self.locus.summary())?;
        for (what, p) in [("csv", &self.csv), ("json", &self.json), ("png", &self.png)] {
            if let Some(p) = p {
                writeln!(f, "{what}: {}", p.display())?;
            }
        }
        Ok(())
    }
}
