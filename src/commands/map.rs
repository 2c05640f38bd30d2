//! `huntmap map`: a stability map over one to three parameters.

use super::{joined, load_vehicle, units_or};
use crate::cli::{GroupArg, MapArgs};
use crate::general::commands::{
    run_general_map, run_general_slab, GeneralMapArgs, GeneralMapOutcome,
};
use crate::general::GeneralVehicle;
use crate::grid::{parse_fixed, Axis, Grid};
use crate::map::{run_map, MapOptions, MapRequest, MapSummary};
use crate::{Error, Result};
use std::fmt;
use std::path::PathBuf;

/// A finished map: the whole grid, one slab of it (`--tile`), or the map of a
/// vehicle of members and elements.
pub enum MapOutcome {
    Full {
        req: Box<MapRequest>,
        summary: MapSummary,
    },
    Slab {
        slab: (usize, usize),
        summary: MapSummary,
        part: PathBuf,
    },
    /// What the run printed is its `text`.
    General(Box<GeneralMapOutcome>),
}

pub fn run(args: MapArgs) -> Result<MapOutcome> {
    let slab = args
        .tile
        .as_deref()
        .map(crate::slab::parse_tile)
        .transpose()?;
    if slab.is_some() && args.svg.is_some() {
        return Err(Error::Request(
            "--svg with --tile: split runs carry --png only; draw the SVG from a single run".into(),
        ));
    }
    if let Some(gv) = super::load_general(&args.vehicle)? {
        return general_map(gv, args);
    }
    let (v, file_units) = load_vehicle(&args.vehicle)?;
    let mut axes = vec![Axis::parse(&args.x, "--x")?];
    if let Some(y) = &args.y {
        axes.push(Axis::parse(y, "--y")?);
    }
    if let Some(z) = &args.z {
        if axes.len() < 2 {
            return Err(Error::Request("--z needs --y".into()));
        }
        axes.push(Axis::parse(z, "--z")?);
    }
    let fixed = args
        .fixed
        .iter()
        .map(|f| parse_fixed(f))
        .collect::<Result<Vec<_>>>()?;
    let grid = Grid::new(axes, fixed, units_or(args.units, file_units))?;
    let req = MapRequest {
        vehicle: v,
        vehicle_source: args.vehicle,
        grid,
        groups: args.group.unwrap_or(GroupArg::Both).groups(),
        options: MapOptions {
            backend: args.backend.into(),
            cpu_precision: args.precision.into(),
            quiet: args.quiet,
            ..MapOptions::default()
        },
        field: args.field,
        png: args.png,
        color: args.color.into(),
        boundary: args.boundary,
        slab,
        layers: args
            .layers
            .as_deref()
            .map(crate::layers::parse_layers)
            .transpose()?
            .unwrap_or_default(),
        svg: args.svg,
        speed_unit: args.speed_unit.into(),
    };
    let summary = run_map(&req)?;
    if let Some(slab) = slab {
        let part = crate::slab::part_path(&req, slab)?;
        return Ok(MapOutcome::Slab {
            slab,
            summary,
            part,
        });
    }
    Ok(MapOutcome::Full {
        req: Box::new(req),
        summary,
    })
}

/// The map of a vehicle of members and elements (src/general/): the field, the
/// picture and the refined boundaries of [`crate::general::commands`], or one slab
/// of it as a part file (`--tile`).
fn general_map(gv: GeneralVehicle, args: MapArgs) -> Result<MapOutcome> {
    let refused = [
        (
            args.group.is_some(),
            "--group",
            "the 3 x 3 model's lateral and yaw groups",
        ),
        (
            args.layers.is_some(),
            "--layers",
            "the 3 x 3 model's growth rates, frequencies and labels of its groups",
        ),
    ];
    if let Some((_, flag, what)) = refused.iter().find(|r| r.0) {
        return Err(Error::Request(format!(
            "{flag}: selects {what}, which a vehicle of members and elements does not have (its field is the largest growth rate over all its modes); run without {flag}"
        )));
    }
    let slab = args
        .tile
        .as_deref()
        .map(crate::slab::parse_tile)
        .transpose()?;
    let text = match slab {
        Some(_) => Some(vehicle_text(&args.vehicle, &gv)?),
        None => None,
    };
    let run_units = units_or(args.units, gv.units);
    let gargs = GeneralMapArgs {
        vehicle: gv,
        vehicle_source: args.vehicle,
        axes: [Some(args.x), args.y, args.z]
            .into_iter()
            .flatten()
            .collect(),
        fixed: args.fixed,
        units: run_units,
        field: args.field,
        png: args.png,
        svg: args.svg,
        color: args.color.into(),
        speed_unit: args.speed_unit.into(),
        boundary: args.boundary,
        backend: args.backend.into(),
        precision: args.precision.into(),
    };
    if let (Some(slab), Some(text)) = (slab, text) {
        let out = run_general_slab(&gargs, &text, slab)?;
        let s = &out.summary;
        return Ok(MapOutcome::Slab {
            slab,
            summary: MapSummary {
                backend: s.backend.clone(),
                points: out.points as u64,
                points_computed: s.points as u64,
                recomputed_points: s.recomputed as u64,
                unstable_points: s.unstable as u64,
                notices: s.notices.clone(),
                seconds: s.seconds,
                compute_seconds: s.seconds,
                ..Default::default()
            },
            part: out.part,
        });
    }
    let out = run_general_map(&gargs)?;
    Ok(MapOutcome::General(Box::new(out)))
}

/// The text of the vehicle file of members and elements `source` names (a
/// built-in's or the file's), which a split run's part carries: read again and
/// parsed, it must be the vehicle `gv` that was loaded.
fn vehicle_text(source: &str, gv: &GeneralVehicle) -> Result<String> {
    let text = match crate::general::BUILTINS.iter().find(|(n, _)| *n == source) {
        Some((_, t)) => t.to_string(),
        None => crate::vehicle::read_text(source)?,
    };
    if crate::general::file::parse(&text, &format!("vehicle file {source}"))? != *gv {
        return Err(Error::Request(format!(
            "--vehicle {source}: the file changed while it was read; run again"
        )));
    }
    Ok(text)
}

impl fmt::Display for MapOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MapOutcome::Slab {
                slab: (i, n),
                summary: s,
                part,
            } => writeln!(
                f,
                "slab {i} of {n}: {} of {} points on {} in {:.2} s; part written to {}",
                s.points_computed,
                s.points,
                s.backend,
                s.seconds,
                part.display()
            ),
            MapOutcome::Full { req, summary } => full(f, req, summary),
            MapOutcome::General(out) => f.write_str(&out.text),
        }
    }
}

/// The summary of a whole-grid run of the 3 x 3 model.
fn full(f: &mut fmt::Formatter<'_>, req: &MapRequest, s: &MapSummary) -> fmt::Result {
    let shape: Vec<String> = req.grid.shape().iter().map(|d| d.to_string()).collect();
    writeln!(
        f,
        "mapped {} points ({}), {} group(s) each, on {} in {:.2} s ({:.0} points/s in the kernel)",
        s.points,
        shape.join(" x "),
        req.groups.len(),
        s.backend,
        s.seconds,
        s.points_computed as f64 / s.compute_seconds.max(1e-9)
    )?;
    writeln!(
        f,
        "unstable at {} of {} points ({:.1} %); {} point(s) recomputed with the f64 reference; {} GPU tile(s) re-run on the CPU",
        s.unstable_points,
        s.points,
        100.0 * s.unstable_points as f64 / s.points as f64,
        s.recomputed_points,
        s.gpu_tiles_failed
    )?;
    if let Some(p) = &req.field {
        let mut shape = req.grid.shape().to_vec();
        if !req.layers.is_empty() {
            shape.push(req.layers.len());
            let layers: Vec<String> = req
                .layers
                .iter()
                .map(|l| format!("{} [{}]", l.name(), l.unit()))
                .collect();
            writeln!(f, "layers (last axis): {}", layers.join(", "))?;
        }
        writeln!(
            f,
            "field: {} (float32, shape {}), sidecar {}",
            p.display(),
            crate::output::shape_tuple(&shape),
            crate::output::sidecar_path(p).display()
        )?;
    }
    if let Some(p) = &req.svg {
        writeln!(f, "svg: {}", p.display())?;
    }
    if let Some(p) = &req.png {
        writeln!(f, "png: {}", p.display())?;
    }
    if let Some(b) = &s.boundary {
        writeln!(
            f,
            "boundaries: {} vertices refined ({} by Newton on D, {} by bisection), {} sign changes dropped as no crossing (a label change); written to {}",
            b.vertices,
            b.newton,
            b.fallback,
            b.dropped,
            joined(&req.boundary)
        )?;
    }
    if let Some(c) = &s.criticals {
        writeln!(
            f,
            "critical values along {} (refined in f64): {} found; written to {}",
            req.grid.axes[0].quantity.name(),
            c.len(),
            joined(&req.boundary)
        )?;
        for line in crate::sweep::summary_lines(&req.grid, c) {
            writeln!(f, "  {line}")?;
        }
    }
    Ok(())
}
