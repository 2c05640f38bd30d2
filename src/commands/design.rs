//! `huntmap design`: the design chart, its optima and the paper's design routes.

use super::{load_vehicle, three_by_three_only, units_or};
use crate::cli::{BackendArg, DesignArgs, GroupArg};
use crate::design::{analyse, design, paper_routes, write_outputs, Analysis, DesignRequest};
use crate::grid::Axis;
use crate::map::MapOptions;
use crate::{output, Error, Result};
use std::fmt;
use std::path::PathBuf;

/// A finished design run: its request and analysis, and the sizes and times of
/// its stages.
pub struct DesignOutcome {
    pub req: Box<DesignRequest>,
    pub analysis: Analysis,
    /// Cells along stiffness, damping; grid points along speed.
    pub shape: [usize; 3],
    pub cells: usize,
    /// Cells kept at the grid estimate (no crossing in the bracket).
    pub unrefined: usize,
    /// Cells where the criterion holds over the whole speed range.
    pub stable: usize,
    /// Cells where it fails at the speed axis's first speed already.
    pub at_lowest: usize,
    /// Of those, the cells whose onset was found below the range.
    pub below: usize,
    pub seconds_map: f64,
    /// Points of the volume the field kernel evaluated.
    pub points_mapped: u64,
    /// Speeds the reduction sampled (more than the axis's where it is coarse).
    pub speed_samples: usize,
    pub seconds_refine: f64,
    pub seconds_optima: f64,
    pub seconds: f64,
}

/// `huntmap design` for either kind of vehicle: the 3 x 3 model's chart over
/// stiffness x damping, or a vehicle of members and elements over two of its
/// element properties ([`crate::general::design`]).
pub fn run_any(args: DesignArgs) -> Result<super::Outcome> {
    if let Some(gv) = super::load_general(&args.vehicle)? {
        return general_design(gv, args).map(super::Outcome::GeneralDesign);
    }
    for (given, flag) in [
        (args.x.is_some(), "--x"),
        (args.y.is_some(), "--y"),
        (!args.fixed.is_empty(), "--fixed"),
    ] {
        if given {
            return Err(Error::Request(format!(
                "{flag}: for vehicles of members and elements; the 3 x 3 design's axes are --stiffness and --damping"
            )));
        }
    }
    Ok(super::Outcome::Design(Box::new(run(args)?)))
}

/// The design chart of a vehicle of members and elements; its summary text.
fn general_design(gv: crate::general::GeneralVehicle, args: DesignArgs) -> Result<String> {
    let flags = [
        // refused when given at all, even at the 3 x 3 default
        (args.stiffness.is_some(), "--stiffness (use --x)"),
        (args.damping.is_some(), "--damping (use --y)"),
        (args.kappa.is_some(), "--kappa (use --fixed NAME.mass=...)"),
        (args.group.is_some(), "--group"),
        (args.backend == BackendArg::Gpu, "--backend gpu"),
    ];
    if let Some((_, flag)) = flags.iter().find(|f| f.0) {
        return Err(Error::Request(format!(
            "{flag}: not for a vehicle of members and elements (its design axes are --x and --y, NAME.KEY:START:END:COUNT[:log])"
        )));
    }
    let (Some(x), Some(y)) = (args.x, args.y) else {
        return Err(Error::Request(format!(
            "--vehicle {}: a vehicle of members and elements needs design axes --x and --y (NAME.KEY:START:END:COUNT[:log], e.g. --x '*primary-longitudinal.stiffness:1e6:1e8:24:log')",
            args.vehicle
        )));
    };
    let units = units_or(args.units, gv.units);
    let (_, text) =
        crate::general::design::run_general_design(&crate::general::design::GeneralDesignArgs {
            vehicle: gv,
            vehicle_source: args.vehicle,
            x,
            y,
            speed: args.speed,
            fixed: args.fixed,
            units,
            tolerance: crate::general::design::parse_tolerance(&args.tolerance)?,
            min_damping: args.min_damping / 100.0,
            png: args.png,
            svg: args.svg,
            csv: args.csv,
            field: args.field,
            speed_unit: crate::figures::SpeedUnit::Native,
        })?;
    Ok(text)
}

/// The 3 x 3 design's axes and kappa where the command line gives none.
pub const DEFAULT_STIFFNESS: &str = "eps2:0.01:100:1024:log";
pub const DEFAULT_DAMPING: &str = "g:0:2:64";
const DEFAULT_KAPPA: f64 = 1.0;

/// The 3 x 3 model's design chart.
pub fn run(args: DesignArgs) -> Result<DesignOutcome> {
    three_by_three_only(&args.vehicle, "design")?;
    let start = std::time::Instant::now();
    let (v, file_units) = load_vehicle(&args.vehicle)?;
    // --kappa named in its own refusals (not as the --fixed it becomes)
    let units = units_or(args.units, file_units);
    let kappa = args.kappa.unwrap_or(DEFAULT_KAPPA);
    crate::grid::Quantity::Kappa.check("--kappa", kappa)?;
    crate::grid::check_range(crate::grid::Quantity::Kappa, kappa, kappa, units, "--kappa")?;
    let req = DesignRequest {
        vehicle: v,
        stiffness: Axis::parse(
            args.stiffness.as_deref().unwrap_or(DEFAULT_STIFFNESS),
            "--stiffness",
        )?,
        damping: Axis::parse(
            args.damping.as_deref().unwrap_or(DEFAULT_DAMPING),
            "--damping",
        )?,
        speed: crate::grid::parse_speed_axis(&args.speed, "--speed")?,
        kappa,
        groups: args.group.unwrap_or(GroupArg::Both).groups(),
        units,
        options: MapOptions {
            backend: args.backend.into(),
            quiet: args.quiet,
            ..MapOptions::default()
        },
        min_damping: args.min_damping / 100.0,
        tolerance: crate::design::parse_tolerance(&args.tolerance)?,
    };
    // every output free, distinct and not the vehicle file before any work
    let mut outs = Vec::new();
    let outputs = [
        (&args.png, "--png"),
        (&args.svg, "--svg"),
        (&args.field, "--field"),
        (&args.csv, "--csv"),
    ];
    for (p, flag) in outputs {
        if let Some(p) = p {
            output::check_output_path(p, flag)?;
            outs.push((flag.to_string(), p.clone()));
        }
    }
    if let Some(f) = &args.field {
        let s = output::sidecar_path(f);
        output::check_output_path(&s, "--field's sidecar")?;
        outs.push(("--field's sidecar".to_string(), s));
    }
    let input = vec![("--vehicle".to_string(), PathBuf::from(&args.vehicle))];
    output::check_distinct(&outs, &input)?;
    crate::design::check_memory(&req, args.csv.is_some())?;
    let d = design(&req)?;
    let t_opt = std::time::Instant::now();
    let analysis = analyse(&req, &d)?;
    let seconds_optima = t_opt.elapsed().as_secs_f64();
    write_outputs(
        &req,
        &d,
        &analysis,
        args.png.as_deref(),
        args.svg.as_deref(),
        args.field.as_deref(),
        args.csv.as_deref(),
    )?;
    let stable = d.stable_cells();
    let at_lowest = d.failing_at_lowest_speed(&req);
    let below = d.onset_below_speed_range(&req);
    Ok(DesignOutcome {
        shape: [d.nx, d.ny, d.grid.nz()],
        cells: d.cells.len(),
        unrefined: d.unrefined,
        stable,
        at_lowest,
        below,
        seconds_map: d.seconds_map,
        points_mapped: d.points_mapped,
        speed_samples: d.speed_samples,
        seconds_refine: d.seconds_refine,
        seconds_optima,
        seconds: start.elapsed().as_secs_f64(),
        req: Box::new(req),
        analysis,
    })
}

impl fmt::Display for DesignOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let [nx, ny, nz] = self.shape;
        // the volume the reduction sampled
        let volume = (nx * ny * self.speed_samples) as u64;
        let sampled = if self.speed_samples > nz {
            format!(
                "; speed sampled at {} points, each interval split in {}, so that a window of instability between the given speeds shows",
                self.speed_samples,
                (self.speed_samples - 1) / (nz - 1)
            )
        } else {
            String::new()
        };
        let share = if self.points_mapped > 0 && self.points_mapped < volume {
            format!(
                " ({:.1} % of its points: each cell's up to its first unstable speed, found by the sign-only path)",
                100.0 * self.points_mapped as f64 / volume as f64
            )
        } else {
            String::new()
        };
        let at_lowest = if self.at_lowest > 0 {
            let below = if self.below == self.at_lowest {
                "their values lie below the speed range: the onset searched down to a hundredth of that speed".to_string()
            } else if self.below == 0 {
                "no onset down to a hundredth of that speed: their values are that speed, not refined".to_string()
            } else {
                format!(
                    "the onset searched down to a hundredth of that speed: {} found below the range, {} failing down there too, their values that speed, not refined",
                    self.below,
                    self.at_lowest - self.below
                )
            };
            format!(
                ", {} where it fails at the lowest speed, {} {}, already ({below})",
                self.at_lowest,
                self.req.speed.start,
                self.req.speed_unit()
            )
        } else {
            String::new()
        };
        writeln!(
            f,
            "design volume {nx} x {ny} x {nz} (stiffness x damping x speed{sampled}): mapped in {:.1} s{share}, {} cells refined along speed in {:.1} s ({} kept at the grid estimate), {} where the criterion holds over the whole range{at_lowest}; optima in {:.1} s; {:.1} s in all",
            self.seconds_map,
            self.cells,
            self.seconds_refine,
            self.unrefined,
            self.stable,
            self.seconds_optima,
            self.seconds
        )?;
        f.write_str(&crate::design::summary(&self.req, &self.analysis))?;
        f.write_str(&paper_routes(&self.req.vehicle, self.req.units))
    }
}
