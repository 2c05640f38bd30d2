//! `huntmap locus`: eigenvalues against speed, as CSV, JSON and a picture.

use super::{load_general, load_vehicle, units_or};
use crate::cli::{GroupArg, LocusArgs};
use crate::error::Error;
use crate::general::locus::{general_locus, GeneralLocus};
use crate::locus::{locus, parse_speed, Locus};
use crate::Result;
use std::fmt;
use std::path::PathBuf;

/// The locus and the files it was written to.
pub struct LocusOutcome {
    pub locus: AnyLocus,
    pub csv: Option<PathBuf>,
    pub json: Option<PathBuf>,
    pub png: Option<PathBuf>,
}

/// Either model's locus.
pub enum AnyLocus {
    ThreeByThree(Locus),
    General(GeneralLocus),
}

impl AnyLocus {
    fn summary(&self) -> String {
        match self {
            AnyLocus::ThreeByThree(l) => l.summary(),
            AnyLocus::General(l) => l.summary(),
        }
    }
}

pub fn run(args: LocusArgs) -> Result<LocusOutcome> {
    let general = load_general(&args.vehicle)?;
    if general.is_some() && args.group.is_some() {
        return Err(Error::Request(
            "--group: selects the 3 x 3 model's lateral and yaw groups, which a vehicle of members and elements does not have (its locus holds every physical mode); run without --group".into(),
        ));
    }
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
    // no output is another or the vehicle file, however spelled or linked
    let outs: Vec<(String, PathBuf)> = [
        (&args.csv, "--csv"),
        (&args.json, "--json"),
        (&args.png, "--png"),
    ]
    .into_iter()
    .filter_map(|(p, flag)| p.as_ref().map(|p| (flag.to_string(), p.clone())))
    .collect();
    let inputs = [("--vehicle".to_string(), PathBuf::from(&args.vehicle))];
    crate::output::check_distinct(&outs, &inputs)?;
    let (l, csv, json, figure) = match general {
        Some(gv) => {
            let units = units_or(args.units, gv.units);
            let l = general_locus(&gv, &axis, units)?;
            let figure = match &args.png {
                Some(_) => Some(crate::locus_figure::plot(&l.plot())?),
                None => None,
            };
            let (csv, json) = (l.to_csv(), l.to_json(&args.vehicle));
            (AnyLocus::General(l), csv, json, figure)
        }
        None => {
            let (v, file_units) = load_vehicle(&args.vehicle)?;
            let units = units_or(args.units, file_units);
            let l = locus(
                &v,
                &args.group.unwrap_or(GroupArg::Both).groups(),
                &axis,
                units,
            )?;
            let figure = match &args.png {
                Some(_) => Some(crate::locus_figure::locus_figure(&l)?),
                None => None,
            };
            let (csv, json) = (l.to_csv(), l.to_json(&args.vehicle));
            (AnyLocus::ThreeByThree(l), csv, json, figure)
        }
    };
    // everything computed before anything is written: all outputs or none
    let png_bytes = match &figure {
        Some(f) => Some(crate::render::render(f)?),
        None => None,
    };
    // committed together: all outputs or none
    let mut files = Vec::new();
    if let Some(p) = &args.csv {
        files.push(crate::output::bytes_file(p, csv.as_bytes())?);
    }
    if let Some(p) = &args.json {
        files.push(crate::output::json_file(p, &json)?);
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
