//! The run layer: what `huntmap map` and `huntmap merge` do with a request.
//! It checks every output before any work, feeds the mapper's tiles
//! (`crate::tiles`) to the sinks ([`outputs`]: field, regions, boundaries) or to
//! a part file ([`part`]), and writes the outputs, sidecars and pictures, all
//! or none.
//!
//! Data flows one way: model -> kernel (`crate::kernel`, shader and CPU twin)
//! -> tiles (`crate::tiles`) -> sinks (`crate::layers`, `crate::regions`,
//! `crate::boundary`, `crate::design`) -> outputs and pictures
//! (`crate::picture`, this module) -> commands.

mod outputs;
pub mod part;
mod request;
pub mod sidecar;

pub use request::{MapRequest, MapSummary};
pub use sidecar::sidecar;

use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::kernel::OutPoint;
use crate::model::{Group, Vehicle};
use crate::progress::TileBar;
use crate::tiles::{map_tiles, MapOptions, Tile, TileRequest};
use outputs::Outputs;

/// Evaluates `grid` for `groups` of `vehicle`, handing each tile to `sink` in
/// order (z slices, then rows), with a progress bar on stderr unless
/// `opts.quiet`: [`map_tiles`] as the commands call it.
pub fn map_grid(
    vehicle: &Vehicle,
    grid: &Grid,
    groups: &[Group],
    opts: &MapOptions,
    sink: impl FnMut(&Tile) -> Result<()>,
) -> Result<MapSummary> {
    let req = TileRequest {
        vehicle,
        grid,
        groups,
        options: opts,
    };
    let mut bar = TileBar::new(opts.quiet);
    Ok(map_tiles(&req, &mut bar, sink)?.into())
}

/// Largest grid slice a PNG is drawn from, in points.
pub const MAX_PNG_PIXELS: usize = 1 << 24;

/// Size of a map picture, pixels.
pub const PNG_SIZE: (u32, u32) = (1600, 1200);

/// Every file a whole run of the request writes (a split run's merge writes
/// them), named by the flag that asks for it: the field, its sidecar, the
/// picture and the boundary exports.
pub fn output_files(req: &MapRequest) -> Result<Vec<(String, std::path::PathBuf)>> {
    use crate::output::sidecar_path;
    let mut outs = Vec::new();
    if let Some(f) = &req.field {
        outs.push(("--field".to_string(), f.clone()));
        outs.push(("--field's sidecar".to_string(), sidecar_path(f)));
    }
    if let Some(p) = &req.png {
        outs.push(("--png".to_string(), p.clone()));
    }
    if let Some(p) = &req.svg {
        outs.push(("--svg".to_string(), p.clone()));
    }
    for b in &req.boundary {
        outs.push(("--boundary".to_string(), b.clone()));
    }
    Ok(outs)
}

/// Checks every requested output before any work: paths, kinds, grid shape,
/// collisions with each other and with `inputs`, space.
pub(crate) fn check_outputs(
    req: &MapRequest,
    inputs: &[(String, std::path::PathBuf)],
) -> Result<()> {
    use crate::output::{check_distinct, check_output_path, check_space, Size};
    let grid = &req.grid;
    let mut needs = Vec::new();
    if let Some(f) = &req.field {
        if f.extension().is_some_and(|e| e == "json") {
            return Err(Error::Request(format!(
                "--field {}: the field is .npy; its JSON sidecar goes beside it",
                f.display()
            )));
        }
        needs.push((
            f.clone(),
            128 + 4 * grid.points() * req.layers.len().max(1) as u64,
            Size::Exact,
        ));
        needs.push((crate::output::sidecar_path(f), 16 * 1024, Size::Exact));
    }
    if !req.layers.is_empty() && req.field.is_none() {
        return Err(Error::Request(
            "--layers needs --field FILE.npy (the layers are the field's last axis)".into(),
        ));
    }
    // the final outputs' formats where a split run writes only its part (a
    // whole run's are checked with their paths)
    for (p, flag) in [
        (&req.field, "--field"),
        (&req.png, "--png"),
        (&req.svg, "--svg"),
    ] {
        if let (Some(p), Some(_)) = (p, req.slab) {
            crate::output::check_extension(p, flag)?;
            crate::output::check_split_name(p, flag)?;
        }
    }
    if req.slab.is_some() {
        for b in &req.boundary {
            crate::output::check_split_name(b, "--boundary")?;
        }
    }
    for (p, flag) in [(&req.png, "--png"), (&req.svg, "--svg")] {
        let Some(p) = p else { continue };
        if grid.axes.len() != 2 {
            return Err(Error::Request(format!(
                "{flag} needs a two-axis grid (--x and --y), this one has {}",
                grid.axes.len()
            )));
        }
        if grid.nx() * grid.ny() > MAX_PNG_PIXELS {
            return Err(Error::Request(format!(
                "{flag}: a {} x {} grid is more than the {MAX_PNG_PIXELS} points a picture is drawn from",
                grid.nx(),
                grid.ny()
            )));
        }
        needs.push((
            p.clone(),
            3 * (PNG_SIZE.0 * PNG_SIZE.1) as u64 + 4096,
            Size::AtMost,
        ));
    }
    for b in &req.boundary {
        match b.extension().and_then(|e| e.to_str()) {
            Some("csv") | Some("json") => {}
            _ => {
                return Err(Error::Request(format!(
                    "--boundary {}: the file must end in .csv or .json",
                    b.display()
                )))
            }
        }
        // a generous bound: every cell edge of every slice crossed, 120 bytes a row
        let edges = 2 * grid.points() / grid.nx().min(grid.ny()).max(1) as u64 * 8;
        needs.push((b.clone(), 120 * edges, Size::AtMost));
    }
    let outs = output_files(req)?;
    if let Some(slab) = req.slab {
        // only the part is written now (its header, rows and trailer), and the
        // outputs its merge writes are checked now, as a whole run's are
        let part = part::part_path(req, slab)?;
        crate::output::check_split_outputs(&outs, inputs, &part)?;
        let total = grid.ny() * grid.nz();
        let (a, b) = part::slab_rows(total, slab);
        let bytes = ((b - a) * grid.nx() * req.groups.len() * OutPoint::BYTES) as u64 + 64 * 1024;
        needs = vec![(part, bytes, Size::Exact)];
    } else {
        for (flag, p) in &outs {
            check_output_path(p, flag)?;
        }
        check_distinct(&outs, inputs)?;
    }
    check_space(&needs)
}

/// The inputs a request must not overwrite: its vehicle file.
pub(crate) fn request_inputs(req: &MapRequest) -> Vec<(String, std::path::PathBuf)> {
    let p = std::path::PathBuf::from(&req.vehicle_source);
    if p.is_file() {
        vec![("--vehicle".to_string(), p)]
    } else {
        vec![]
    }
}

/// Checks outputs, maps the grid, and writes the field, its sidecar, the picture and
/// the boundaries, each complete or not at all. With `req.slab`, computes only that
/// slab and writes it as a part file for [`merge`].
pub fn run_map(req: &MapRequest) -> Result<MapSummary> {
    check_outputs(req, &request_inputs(req))?;
    if let Some(slab) = req.slab {
        return part::write_part(req, slab);
    }
    let mut out = Outputs::new(req)?;
    // the field of the largest growth rate alone reads only that from the tiles:
    // the GPU's compact output (layers, pictures and boundaries read every value)
    let options = MapOptions {
        compact: req.layers.is_empty()
            && req.png.is_none()
            && req.svg.is_none()
            && req.boundary.is_empty(),
        ..req.options.clone()
    };
    let mut summary = map_grid(&req.vehicle, &req.grid, &req.groups, &options, |tile| {
        out.push(tile)
    })?;
    out.finish(&mut summary)?;
    Ok(summary)
}

/// Joins the part files of a split run into the files the single run writes.
///
/// The parts are checked whole (format, checksum, values, the request
/// validated as a command line is) before any work; the outputs go into `dir`
/// (by default the directory of the first part) under the file names the
/// split run was given, never under a directory a part names.
pub fn merge(parts: &[std::path::PathBuf], dir: Option<&std::path::Path>) -> Result<MapSummary> {
    merge_opened(part::open_headers(parts)?, parts, dir)
}

/// Where a merge writes: `dir`, else the directory of the first part named.
pub fn merge_dir(
    parts: &[std::path::PathBuf],
    dir: Option<&std::path::Path>,
) -> std::path::PathBuf {
    match dir {
        Some(d) => d.to_path_buf(),
        None => match parts.first().and_then(|p| p.parent()) {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => std::path::PathBuf::from("."),
        },
    }
}

/// [`merge`] of parts whose headers [`part::open_headers`] has read (`parts`:
/// their paths as named): the parts of a 3 x 3 run.
pub fn merge_opened(
    opened: part::OpenedParts,
    parts: &[std::path::PathBuf],
    dir: Option<&std::path::Path>,
) -> Result<MapSummary> {
    let (mut req, mut summary, readers) = part::open_map_parts(opened)?;
    let dir = merge_dir(parts, dir);
    req.field = req.field.map(|f| dir.join(f));
    req.png = req.png.map(|f| dir.join(f));
    req.boundary = req.boundary.iter().map(|f| dir.join(f)).collect();
    let mut inputs: Vec<(String, std::path::PathBuf)> = parts
        .iter()
        .map(|p| ("part".to_string(), p.clone()))
        .collect();
    inputs.extend(request_inputs(&req));
    check_outputs(&req, &inputs)?;
    let mut out = Outputs::new(&req)?;
    let rows: u64 = (req.grid.ny() * req.grid.nz()) as u64;
    let bar = crate::output::progress(rows, "rows merged", false);
    for r in readers {
        r.tiles(&req, &mut summary, |tile| {
            crate::output::check_interrupt()?;
            bar.inc(tile.rows as u64);
            out.push(tile)
        })?;
    }
    drop(bar);
    out.finish(&mut summary)?;
    Ok(summary)
}
