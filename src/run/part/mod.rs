//! Splitting a map for a batch scheduler: `huntmap map ... --tile I/N` computes
//! only the I-th of N equal slabs of the grid's rows (z-major) and writes one
//! self-describing part file; `huntmap merge PART...` streams the parts, in slab
//! order, through the very outputs a single run feeds, so the field, boundary and
//! picture files come out byte for byte the same. A part holds the kernel's
//! output for its rows (one `crate::kernel::OutPoint`, 16 bytes, per point and
//! group, written and read with bytemuck casts): the boundaries are traced
//! and refined at merge time, across slab seams.
//!
//! Part file: one JSON line (format and version, slab, rows, the whole request,
//! outputs by file name only), the rows as little-endian f32 (per row: per
//! group: per x: largest growth, frequency, body and wheelset growth), one JSON
//! line with the slab's counts and the FNV-1a 64 checksum of the rows. Nothing
//! follows. `merge` trusts nothing in a part: every line is read with a bound,
//! the request is validated as a command line is, the rows are checksummed and
//! must be finite, the trailer's counts (outside the checksum) must be ones its
//! rows can hold ([`trailer_count`]), and outputs go beside the parts (or where
//! `merge --dir` says), never to a directory a part names.
//!
//! The envelope (header line with format, version, slab, rows and request;
//! checksummed rows; trailer line) is shared with the parts of a map of a vehicle
//! of members and elements ([`GENERAL_FORMAT`], whose request and rows
//! `crate::general::map::part` defines): [`PartWriter`] writes it,
//! [`open_headers`] and [`OpenedParts::check_rows`] check it, and `huntmap merge`
//! picks the model by the parts' format (mixed formats are refused).

use super::request::{MapRequest, MapSummary};
use crate::error::{Error, Result};
use crate::grid::{Axis, Grid};
use crate::kernel::{self, OutPoint};
use crate::model::{Dimensional, Group, NonDim, Units, Vehicle};
use crate::output::AtomicFile;
use crate::progress::TileBar;
use crate::regions::ColorMode;
use crate::tiles::{map_tiles, Tile, TileRequest};
use serde::Serialize;
use serde_json::Value;
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

mod parse;
mod reader;
mod schema;

use parse::request_from;
pub use parse::{boundary_names, malformed, output_name};
pub use reader::{
    add_backend, finite_f32s, open_headers, open_map_parts, open_parts, trailer_backend,
    trailer_count, OpenedParts, PartReader,
};
pub use schema::*;

pub const FORMAT: &str = "huntmap-part-2";
/// Version of the part format (2: file-name outputs, checksum, bounded lines).
pub const VERSION: u64 = 2;
/// Format of the parts of a map of a vehicle of members and elements
/// (`crate::general`): the same header, checksum and trailer as [`FORMAT`],
/// a request of its own (the vehicle file's text, the axes and fixed values as
/// the command line takes them) and one little-endian f32 per point (the
/// largest growth rate, 1/s).
pub const GENERAL_FORMAT: &str = "huntmap-general-part-1";
/// Version of [`GENERAL_FORMAT`].
pub const GENERAL_VERSION: u64 = 1;
/// Longest header or trailer line a part may have.
pub const MAX_LINE: u64 = 1 << 20;

/// FNV-1a, 64 bits: a checksum of a part's rows against corruption (not an
/// authentication: a part is as trustworthy as whoever can write it).
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Fnv {
        Fnv(0xcbf2_9ce4_8422_2325)
    }
    fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= b as u64;
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn hex(self) -> String {
        format!("{:016x}", self.0)
    }
}

/// The FNV-1a 64 checksum of `bytes` as a part's trailer records it.
pub fn checksum_hex(bytes: &[u8]) -> String {
    let mut f = Fnv::new();
    f.update(bytes);
    f.hex()
}

/// Parses `I/N` (1 <= I <= N).
pub fn parse_tile(s: &str) -> Result<(usize, usize)> {
    let bad = || {
        Error::Request(format!(
            "--tile {s}: expected I/N with 1 <= I <= N, e.g. 3/8"
        ))
    };
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if i == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

/// Rows [start, end) of slab i of n over `total` rows.
pub fn slab_rows(total: usize, (i, n): (usize, usize)) -> (usize, usize) {
    ((i - 1) * total / n, i * total / n)
}

/// Where slab (i, n) of a request goes: beside its first output.
pub fn part_path(req: &MapRequest, slab: (usize, usize)) -> Result<PathBuf> {
    part_path_of(
        req.field.as_deref(),
        &req.boundary,
        req.png.as_deref(),
        slab,
    )
}

/// Where slab (i, n) of a run with these outputs goes: beside the first of
/// `field`, `boundary`, `png` (`FILE.part-I-of-N`).
pub fn part_path_of(
    field: Option<&Path>,
    boundary: &[PathBuf],
    png: Option<&Path>,
    (i, n): (usize, usize),
) -> Result<PathBuf> {
    let base = field
        .or(boundary.first().map(PathBuf::as_path))
        .or(png)
        .ok_or_else(|| {
            Error::Request(
                "--tile needs an output (--field, --boundary or --png) to name its part after"
                    .into(),
            )
        })?;
    Ok(PathBuf::from(format!("{}.part-{i}-of-{n}", base.display())))
}

/// The rows of slab `slab` of a grid of `total` rows, refused where the grid
/// has fewer rows than slabs.
pub fn checked_slab_rows(total: usize, slab: (usize, usize)) -> Result<(usize, usize)> {
    if slab.1 > total {
        let why = if total == 1 {
            "a one-axis grid is one row: split runs divide the rows of --y (and --z), so give it --tile 1/1 or a second axis".to_string()
        } else {
            format!("the grid has only {total} rows (of --y times --z) to split")
        };
        return Err(Error::Request(format!(
            "--tile {}/{}: {why}",
            slab.0, slab.1
        )));
    }
    Ok(slab_rows(total, slab))
}

/// A part file being written (under a temporary name until [`PartWriter::commit`]):
/// its header line, its rows (checksummed on the way), its trailer line.
pub struct PartWriter {
    file: AtomicFile,
    sum: Fnv,
}

impl PartWriter {
    /// Creates the part at `path` and writes its header: `format`, `version`,
    /// the slab, its rows and the run's `request`, one JSON line, keys sorted.
    pub fn create(
        path: &Path,
        format: &'static str,
        version: u64,
        slab: (usize, usize),
        rows: (usize, usize),
        request: &impl Serialize,
    ) -> Result<PartWriter> {
        let mut file = AtomicFile::create(path)?;
        let header = PartHeader {
            format,
            version,
            slab: [slab.0, slab.1],
            rows: [rows.0, rows.1],
            request,
        };
        file.write_all(json_line(&header).as_bytes())?;
        Ok(PartWriter {
            file,
            sum: Fnv::new(),
        })
    }

    /// Appends row bytes.
    pub fn write_rows(&mut self, bytes: &[u8]) -> Result<()> {
        self.sum.update(bytes);
        self.file.write_all(bytes)
    }

    /// The FNV-1a 64 checksum of the rows written so far, as the trailer records it.
    pub fn checksum(&self) -> String {
        self.sum.hex()
    }

    /// Writes the trailer line (which must hold [`PartWriter::checksum`] as
    /// `checksum_fnv1a64`) and puts the part in place.
    pub fn commit(mut self, trailer: &impl Serialize) -> Result<()> {
        self.file.write_all(json_line(trailer).as_bytes())?;
        self.file.commit()
    }
}

/// Computes slab `slab` of `req` and writes its part file.
pub fn write_part(req: &MapRequest, slab: (usize, usize)) -> Result<MapSummary> {
    let grid = &req.grid;
    let rows = checked_slab_rows(grid.ny() * grid.nz(), slab)?;
    let path = part_path(req, slab)?;
    let mut file = PartWriter::create(&path, FORMAT, VERSION, slab, rows, &PartRequest::new(req))?;
    let mut opts = req.options.clone();
    opts.rows = Some(rows);
    let slots = req.groups.len();
    let nx = grid.nx();
    let tiles = TileRequest {
        vehicle: &req.vehicle,
        grid,
        groups: &req.groups,
        options: &opts,
    };
    let mut bar = TileBar::new(opts.quiet);
    let mut summary: MapSummary = map_tiles(&tiles, &mut bar, |t| {
        // per row: per group: the row's points
        let mut buf = Vec::with_capacity(t.rows * slots * nx * OutPoint::BYTES);
        for r in 0..t.rows {
            for s in 0..slots {
                buf.extend_from_slice(&kernel::to_le_bytes(t.row(s, r)));
            }
        }
        file.write_rows(&buf)
    })?
    .into();
    let trailer = PartTrailer {
        points: (rows.1 - rows.0) * nx,
        recomputed_points: summary.recomputed_points,
        gpu_tiles_failed: summary.gpu_tiles_failed,
        backend: summary.backend.clone(),
        checksum_fnv1a64: file.checksum(),
    };
    file.commit(&trailer)?;
    summary
        .notices
        .push(format!("part written to {}", path.display()));
    Ok(summary)
}
