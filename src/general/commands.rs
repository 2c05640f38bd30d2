//! The command logic of `huntmap map` for vehicles of members and elements, as a
//! library function with plain arguments, so that the command line only parses
//! flags and prints what comes back: the field (through [`GeneralMap::write`]),
//! the picture, the refined boundaries or critical values, all checked before any
//! work and written complete or not at all.

use super::boundary::{
    boundaries, boundaries_csv, boundaries_json, criticals, criticals_csv, criticals_json,
    GBoundaries, GCritical,
};
use super::file::GeneralVehicle;
use super::map::GeneralMap;
use super::picture::map_figure;
use crate::error::{Error, Result};
use crate::figures::{ColorMode, SpeedUnit};
use crate::model::Units;
use crate::output::{bytes_file, check_distinct, check_output_path, commit_all, json_file};
use std::path::PathBuf;

/// Size of a map picture, pixels (as the 3 x 3 maps').
pub const PNG_SIZE: (u32, u32) = crate::map::PNG_SIZE;

/// `huntmap map` for a vehicle of members and elements.
#[derive(Debug, Clone)]
pub struct GeneralMapArgs {
    pub vehicle: GeneralVehicle,
    /// What `--vehicle` said (a built-in name or a file), for the inputs check and JSON.
    pub vehicle_source: String,
    /// `--x`, `--y`, `--z` as given.
    pub axes: Vec<String>,
    pub fixed: Vec<String>,
    /// Units of speed on the axes and fixed values.
    pub units: Units,
    pub field: Option<PathBuf>,
    pub png: Option<PathBuf>,
    pub svg: Option<PathBuf>,
    pub color: ColorMode,
    pub speed_unit: SpeedUnit,
    /// `.csv` and/or `.json` files.
    pub boundary: Vec<PathBuf>,
    /// Where the map's points run (the boundary refinement is f64 on the CPU).
    pub backend: super::map::Backend,
    /// Precision of the CPU kernel.
    pub precision: super::map::Precision,
}

/// What a run did.
#[derive(Debug, Clone)]
pub struct GeneralMapOutcome {
    pub map: GeneralMap,
    pub summary: super::map::GeneralMapSummary,
    pub boundaries: Option<GBoundaries>,
    pub criticals: Option<Vec<GCritical>>,
    /// The lines the command prints.
    pub text: String,
}

fn check_boundary_names(files: &[PathBuf]) -> Result<()> {
    for b in files {
        match b.extension().and_then(|e| e.to_str()) {
            Some("csv") | Some("json") => {}
            _ => {
                return Err(Error::Request(format!(
                    "--boundary {}: the file must end in .csv or .json",
                    b.display()
                )))
            }
        }
    }
    Ok(())
}

/// Checks every output, maps, refines, draws and writes.
pub fn run_general_map(args: &GeneralMapArgs) -> Result<GeneralMapOutcome> {
    let m = GeneralMap::new(args.vehicle.clone(), &args.axes, &args.fixed, args.units)?
        .with_backend(args.backend, args.precision);
    let mut outs = Vec::new();
    if let Some(f) = &args.field {
        if f.extension().is_some_and(|e| e == "json") {
            return Err(Error::Request(format!(
                "--field {}: the field is .npy; its JSON sidecar goes beside it",
                f.display()
            )));
        }
        check_output_path(f, "--field")?;
        outs.push(("--field".to_string(), f.clone()));
        let s = crate::output::sidecar_path(f);
        check_output_path(&s, "--field's sidecar")?;
        outs.push(("--field's sidecar".to_string(), s));
    }
    for (p, flag) in [(&args.png, "--png"), (&args.svg, "--svg")] {
        if let Some(p) = p {
            if m.axes.len() != 2 {
                return Err(Error::Request(format!(
                    "{flag} needs a two-axis map (--x and --y), this one has {}",
                    m.axes.len()
                )));
            }
            check_output_path(p, flag)?;
            outs.push((flag.to_string(), p.clone()));
        }
    }
    check_boundary_names(&args.boundary)?;
    for b in &args.boundary {
        check_output_path(b, "--boundary")?;
        outs.push(("--boundary".to_string(), b.clone()));
    }
    let inputs = vec![("--vehicle".to_string(), PathBuf::from(&args.vehicle_source))];
    check_distinct(&outs, &inputs)?;

    let s = m.run()?;
    let picture = args.png.is_some() || args.svg.is_some();
    let bnd = if m.axes.len() >= 2 && (picture || !args.boundary.is_empty()) {
        Some(boundaries(&m, &s.field)?)
    } else {
        None
    };
    let crit = if m.axes.len() == 1 && !args.boundary.is_empty() {
        Some(criticals(&m, &s.field)?)
    } else {
        None
    };
    crate::output::check_interrupt()?;
    let mut files = Vec::new();
    for b in &args.boundary {
        let json = b.extension().is_some_and(|e| e == "json");
        files.push(match (&bnd, &crit, json) {
            (Some(bd), _, false) => bytes_file(b, boundaries_csv(&m, bd).as_bytes())?,
            (Some(bd), _, true) => json_file(b, &boundaries_json(&m, bd, &args.vehicle_source))?,
            (None, Some(c), false) => bytes_file(b, criticals_csv(&m, c).as_bytes())?,
            (None, Some(c), true) => json_file(b, &criticals_json(&m, c, &args.vehicle_source))?,
            (None, None, _) => unreachable!("boundaries or criticals are computed for --boundary"),
        });
    }
    if picture {
        let fig = map_figure(
            &m,
            &s.field,
            bnd.as_ref(),
            args.color,
            PNG_SIZE,
            args.speed_unit,
        )?;
        if let Some(p) = &args.png {
            files.push(bytes_file(p, &crate::render::render(&fig)?)?);
        }
        if let Some(p) = &args.svg {
            files.push(bytes_file(p, crate::render::render_svg(&fig)?.as_bytes())?);
        }
    }
    crate::output::check_interrupt()?;
    // the field and its sidecar are written by GeneralMap::write; the rest commits
    // after it, and a failure there removes the field again (all or none)
    if let Some(f) = &args.field {
        m.write(&s, f)?;
    }
    if let Err(e) = commit_all(files) {
        if let Some(f) = &args.field {
            let _ = std::fs::remove_file(f);
            let _ = std::fs::remove_file(crate::output::sidecar_path(f));
        }
        return Err(e);
    }
    let text = summary_text(&m, &s, args, bnd.as_ref(), crit.as_deref());
    Ok(GeneralMapOutcome {
        map: m,
        summary: s,
        boundaries: bnd,
        criticals: crit,
        text,
    })
}

fn summary_text(
    m: &GeneralMap,
    s: &super::map::GeneralMapSummary,
    args: &GeneralMapArgs,
    bnd: Option<&GBoundaries>,
    crit: Option<&[GCritical]>,
) -> String {
    use std::fmt::Write;
    let shape: Vec<String> = m.shape().iter().map(|d| d.to_string()).collect();
    let mut o = String::new();
    let _ = writeln!(
        o,
        "mapped {} points ({}) of vehicle {} {} in {:.2} s; unstable at {} ({:.1} %)",
        s.points,
        shape.join(" x "),
        m.vehicle.name,
        s.engine(),
        s.seconds,
        s.unstable,
        100.0 * s.unstable as f64 / s.points as f64
    );
    if let Some(f) = &args.field {
        let _ = writeln!(
            o,
            "field: {} (float32 largest growth rate in 1/s, shape ({})), sidecar {}",
            f.display(),
            shape.join(", "),
            crate::output::sidecar_path(f).display()
        );
    }
    if let Some(p) = &args.svg {
        let _ = writeln!(o, "svg: {}", p.display());
    }
    if let Some(p) = &args.png {
        let _ = writeln!(o, "png: {}", p.display());
    }
    let files = args
        .boundary
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ");
    if let (Some(b), false) = (bnd, args.boundary.is_empty()) {
        let _ = writeln!(
            o,
            "boundaries: {} vertices refined in f64 (Brent on the largest growth rate along each crossed grid edge), {} sign changes of the float32 field dropped (not confirmed in f64); written to {files}",
            b.vertices, b.dropped
        );
    }
    if let Some(c) = crit {
        let a = &m.axes[0];
        let unit = super::boundary::axis_unit(m, a);
        let _ = writeln!(
            o,
            "critical values along {} (refined in f64): {} found; written to {files}",
            a.name,
            c.len()
        );
        for c in c {
            let _ = writeln!(
                o,
                "  {} {:.6} {unit}, {:.4} Hz, {}",
                a.name,
                c.value,
                c.frequency_hz,
                super::boundary::onset_name(c.onset)
            );
        }
    }
    o
}
