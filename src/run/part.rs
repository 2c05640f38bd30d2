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
//! must be finite, and outputs go beside the parts (or where `merge --dir`
//! says), never to a directory a part names.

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

pub const FORMAT: &str = "huntmap-part-2";
/// Version of the part format (2: file-name outputs, checksum, bounded lines).
pub const VERSION: u64 = 2;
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
pub fn part_path(req: &MapRequest, (i, n): (usize, usize)) -> Result<PathBuf> {
    let base = req
        .field
        .as_ref()
        .or(req.boundary.first())
        .or(req.png.as_ref())
        .ok_or_else(|| {
            Error::Request(
                "--tile needs an output (--field, --boundary or --png) to name its part after"
                    .into(),
            )
        })?;
    Ok(PathBuf::from(format!("{}.part-{i}-of-{n}", base.display())))
}

/// A part's first line. Written through `serde_json::Value` (keys sorted).
#[derive(Debug, Clone, Serialize)]
pub struct PartHeader {
    pub format: &'static str,
    pub version: u64,
    pub slab: [usize; 2],
    pub rows: [usize; 2],
    pub request: PartRequest,
}

/// The whole request of a split run, outputs by file name only (`merge` puts
/// them beside the parts).
#[derive(Debug, Clone, Serialize)]
pub struct PartRequest {
    pub vehicle: PartVehicle,
    pub vehicle_source: String,
    pub grid: PartGrid,
    pub groups: Vec<&'static str>,
    pub field: Option<String>,
    pub png: Option<String>,
    pub color: &'static str,
    pub boundary: Vec<String>,
    pub layers: Vec<&'static str>,
}

#[derive(Debug, Clone, Serialize)]
pub struct PartGrid {
    pub axes: Vec<PartAxis>,
    /// `[quantity, value]` pairs.
    pub fixed: Vec<(&'static str, f64)>,
    pub units: &'static str,
}

#[derive(Debug, Clone, Serialize)]
pub struct PartAxis {
    pub quantity: &'static str,
    pub start: f64,
    pub end: f64,
    pub count: usize,
    pub log: bool,
}

/// The vehicle, whole (non-dimensional groups and, where it has them, the
/// dimensional values).
#[derive(Debug, Clone, Serialize)]
pub struct PartVehicle {
    pub name: String,
    pub v0: f64,
    pub l: f64,
    pub g: f64,
    pub kappa: f64,
    pub nd: PartNonDim,
    pub dimensional: Option<PartDimensional>,
}

#[derive(Debug, Clone, Serialize)]
pub struct PartNonDim {
    pub alpha: f64,
    pub rho: f64,
    pub sigma: f64,
    pub h: f64,
    pub j: f64,
    pub mu: f64,
    pub mu_lat: f64,
    pub eps2: f64,
    pub eps2g: f64,
    pub eta: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct PartDimensional {
    pub units: &'static str,
    pub m: f64,
    pub m_body: f64,
    #[serde(rename = "C")]
    pub c: f64,
    #[serde(rename = "C_body")]
    pub c_body: f64,
    pub k2: f64,
    pub h: f64,
    pub l: f64,
    pub r0: f64,
    pub f: f64,
    pub f_lat: f64,
    #[serde(rename = "W")]
    pub w: f64,
    #[serde(rename = "R")]
    pub r_wheel: f64,
    #[serde(rename = "R_rail")]
    pub r_rail: f64,
    pub delta0: f64,
    #[serde(rename = "V0")]
    pub v0: f64,
    pub c2: f64,
}

/// A part's last line: the slab's counts and the checksum of its rows.
#[derive(Debug, Clone, Serialize)]
pub struct PartTrailer {
    pub points: usize,
    pub recomputed_points: u64,
    pub gpu_tiles_failed: usize,
    pub backend: String,
    pub checksum_fnv1a64: String,
}

/// One JSON line as a part holds it: compact, keys sorted.
fn json_line(v: &impl Serialize) -> String {
    let v = serde_json::to_value(v).expect("a part line is plain data");
    format!("{v}\n")
}

impl PartVehicle {
    fn new(v: &Vehicle) -> PartVehicle {
        let n = &v.nd;
        PartVehicle {
            name: v.name.clone(),
            v0: v.v0,
            l: v.l,
            g: v.g,
            kappa: v.kappa,
            nd: PartNonDim {
                alpha: n.alpha,
                rho: n.rho,
                sigma: n.sigma,
                h: n.h,
                j: n.j,
                mu: n.mu,
                mu_lat: n.mu_lat,
                eps2: n.eps2,
                eps2g: n.eps2g,
                eta: n.eta,
            },
            dimensional: v.dimensional.as_ref().map(|d| PartDimensional {
                units: d.units.name(),
                m: d.m,
                m_body: d.m_body,
                c: d.c,
                c_body: d.c_body,
                k2: d.k2,
                h: d.h,
                l: d.l,
                r0: d.r0,
                f: d.f,
                f_lat: d.f_lat,
                w: d.w,
                r_wheel: d.r_wheel,
                r_rail: d.r_rail,
                delta0: d.delta0,
                v0: d.v0,
                c2: d.c2,
            }),
        }
    }
}

impl PartRequest {
    fn new(req: &MapRequest) -> PartRequest {
        let g = &req.grid;
        let name = |p: &Path| {
            p.file_name()
                .map_or_else(String::new, |n| n.to_string_lossy().to_string())
        };
        let path = |p: &Option<PathBuf>| p.as_deref().map(name);
        PartRequest {
            vehicle: PartVehicle::new(&req.vehicle),
            vehicle_source: req.vehicle_source.clone(),
            grid: PartGrid {
                axes: g
                    .axes
                    .iter()
                    .map(|a| PartAxis {
                        quantity: a.quantity.name(),
                        start: a.start,
                        end: a.end,
                        count: a.count,
                        log: a.log,
                    })
                    .collect(),
                fixed: g.fixed.iter().map(|(q, x)| (q.name(), *x)).collect(),
                units: g.units.name(),
            },
            groups: req.groups.iter().map(|g| g.name()).collect(),
            field: path(&req.field),
            png: path(&req.png),
            color: match req.color {
                ColorMode::Regions => "regions",
                ColorMode::Growth => "growth",
            },
            boundary: req.boundary.iter().map(|p| name(p)).collect(),
            layers: req.layers.iter().map(|l| l.name()).collect(),
        }
    }
}

fn malformed(path: &Path, what: &str) -> Error {
    Error::Malformed {
        context: format!("part file {}", path.display()),
        message: what.to_string(),
    }
}

fn num(v: &Value, key: &str, path: &Path) -> Result<f64> {
    v[key]
        .as_f64()
        .ok_or_else(|| malformed(path, &format!("`{key}` is not a number")))
}

fn units(s: &str, path: &Path) -> Result<Units> {
    match s {
        "imperial" => Ok(Units::Imperial),
        "si" => Ok(Units::Si),
        _ => Err(malformed(path, "unknown units")),
    }
}

fn vehicle_from(v: &Value, path: &Path) -> Result<Vehicle> {
    let n = &v["nd"];
    let nd = NonDim {
        alpha: num(n, "alpha", path)?,
        rho: num(n, "rho", path)?,
        sigma: num(n, "sigma", path)?,
        h: num(n, "h", path)?,
        j: num(n, "j", path)?,
        mu: num(n, "mu", path)?,
        mu_lat: num(n, "mu_lat", path)?,
        eps2: num(n, "eps2", path)?,
        eps2g: num(n, "eps2g", path)?,
        eta: num(n, "eta", path)?,
    };
    let d = &v["dimensional"];
    let dimensional = if d.is_null() {
        None
    } else {
        Some(Dimensional {
            units: units(d["units"].as_str().unwrap_or(""), path)?,
            m: num(d, "m", path)?,
            m_body: num(d, "m_body", path)?,
            c: num(d, "C", path)?,
            c_body: num(d, "C_body", path)?,
            k2: num(d, "k2", path)?,
            h: num(d, "h", path)?,
            l: num(d, "l", path)?,
            r0: num(d, "r0", path)?,
            f: num(d, "f", path)?,
            f_lat: num(d, "f_lat", path)?,
            w: num(d, "W", path)?,
            r_wheel: num(d, "R", path)?,
            r_rail: num(d, "R_rail", path)?,
            delta0: num(d, "delta0", path)?,
            v0: num(d, "V0", path)?,
            c2: num(d, "c2", path)?,
        })
    };
    Ok(Vehicle {
        name: v["name"].as_str().unwrap_or("").to_string(),
        nd,
        v0: num(v, "v0", path)?,
        l: num(v, "l", path)?,
        g: num(v, "g", path)?,
        kappa: num(v, "kappa", path)?,
        dimensional,
    })
}

/// Validates a number from a part as the command line validates its text: the
/// same parser and rules (`Axis::parse`, `parse_fixed`); `{}` of an f64 is its
/// exact shortest representation, so nothing is lost on the way.
fn cli_checked<T>(path: &Path, what: &str, r: Result<T>) -> Result<T> {
    r.map_err(|e| malformed(path, &format!("{what}: {e}")))
}

/// An output named in a part: a plain file name, nothing else.
fn output_name(v: &Value, path: &Path) -> Result<Option<PathBuf>> {
    let Some(s) = v.as_str() else {
        return if v.is_null() {
            Ok(None)
        } else {
            Err(malformed(path, "an output name is not a string"))
        };
    };
    let p = PathBuf::from(s);
    let plain = p.components().count() == 1
        && matches!(p.components().next(), Some(std::path::Component::Normal(_)));
    if !plain {
        return Err(malformed(
            path,
            &format!("names the output `{s}`: a part names its outputs by file name only (they go beside the parts)"),
        ));
    }
    Ok(Some(p))
}

fn request_from(r: &Value, path: &Path) -> Result<MapRequest> {
    let g = &r["grid"];
    let mut axes = Vec::new();
    let flags = ["--x", "--y", "--z"];
    let list = g["axes"]
        .as_array()
        .ok_or_else(|| malformed(path, "no axes"))?;
    if list.is_empty() || list.len() > 3 {
        return Err(malformed(
            path,
            &format!("has {} axes, not 1 to 3", list.len()),
        ));
    }
    for (k, a) in list.iter().enumerate() {
        let spec = format!(
            "{}:{}:{}:{}{}",
            a["quantity"].as_str().unwrap_or("?"),
            num(a, "start", path)?,
            num(a, "end", path)?,
            a["count"]
                .as_u64()
                .ok_or_else(|| malformed(path, "an axis count is not a whole number"))?,
            if a["log"].as_bool().unwrap_or(false) {
                ":log"
            } else {
                ""
            }
        );
        axes.push(cli_checked(path, "axis", Axis::parse(&spec, flags[k]))?);
    }
    let mut fixed = Vec::new();
    for f in g["fixed"]
        .as_array()
        .ok_or_else(|| malformed(path, "no fixed values"))?
    {
        let spec = format!(
            "{}={}",
            f[0].as_str().unwrap_or("?"),
            f[1].as_f64()
                .ok_or_else(|| malformed(path, "bad fixed value"))?
        );
        fixed.push(cli_checked(
            path,
            "fixed value",
            crate::grid::parse_fixed(&spec),
        )?);
    }
    let grid = cli_checked(
        path,
        "grid",
        Grid::new(axes, fixed, units(g["units"].as_str().unwrap_or(""), path)?),
    )?;
    let groups = r["groups"]
        .as_array()
        .ok_or_else(|| malformed(path, "no groups"))?
        .iter()
        .map(|g| match g.as_str() {
            Some("lateral") => Ok(Group::Lateral),
            Some("yaw") => Ok(Group::Yaw),
            _ => Err(malformed(path, "unknown group")),
        })
        .collect::<Result<Vec<_>>>()?;
    if groups.is_empty() || groups.len() > 2 || (groups.len() == 2 && groups[0] == groups[1]) {
        return Err(malformed(path, "groups must be lateral, yaw or both"));
    }
    let vehicle = vehicle_from(&r["vehicle"], path)?;
    check_vehicle(&vehicle, path)?;
    // the checks that need the vehicle too (value ranges, one damping law), as
    // `map` makes them before its work
    for g in &groups {
        cli_checked(path, "request", grid.base_params(&vehicle, *g))?;
    }
    for i in 0..grid.axes.len() {
        cli_checked(path, "request", grid.model_values(i, &vehicle))?;
    }
    let boundary = match &r["boundary"] {
        Value::Array(b) => b
            .iter()
            .map(|v| {
                output_name(v, path)?.ok_or_else(|| malformed(path, "a boundary output is null"))
            })
            .collect::<Result<Vec<_>>>()?,
        _ => return Err(malformed(path, "no boundary list")),
    };
    Ok(MapRequest {
        vehicle,
        vehicle_source: r["vehicle_source"].as_str().unwrap_or("").to_string(),
        grid,
        groups,
        options: Default::default(),
        field: output_name(&r["field"], path)?,
        png: output_name(&r["png"], path)?,
        color: match r["color"].as_str() {
            Some("growth") => ColorMode::Growth,
            Some("regions") => ColorMode::Regions,
            _ => return Err(malformed(path, "color must be regions or growth")),
        },
        boundary,
        slab: None,
        layers: match r["layers"].as_array() {
            Some(l) if !l.is_empty() => crate::layers::parse_layers(
                &l.iter()
                    .filter_map(|x| x.as_str())
                    .collect::<Vec<_>>()
                    .join(","),
            )?,
            _ => Vec::new(),
        },
        svg: None,
        speed_unit: Default::default(),
    })
}

/// A part's vehicle under the rules a vehicle file's is checked by.
fn check_vehicle(v: &Vehicle, path: &Path) -> Result<()> {
    let context = format!("part file {}: vehicle", path.display());
    if v.g.is_nan() || v.g < 0.0 {
        return Err(Error::invalid(
            &context,
            "g",
            v.g,
            "must be >= 0 (loss factor)",
        ));
    }
    if v.kappa.is_nan() || v.kappa < 0.0 {
        return Err(Error::invalid(&context, "kappa", v.kappa, "must be >= 0"));
    }
    for (name, x) in [("V0", v.v0), ("l", v.l)] {
        if !(x.is_finite() && x > 0.0) {
            return Err(Error::invalid(
                &context,
                name,
                x,
                "must be a finite number > 0",
            ));
        }
    }
    crate::model::check_groups(&context, &v.nd, v.g, v.kappa)?;
    if let Some(d) = &v.dimensional {
        let vals = [
            d.m, d.m_body, d.c, d.c_body, d.k2, d.h, d.l, d.r0, d.f, d.f_lat, d.w, d.r_wheel,
            d.r_rail, d.delta0, d.v0, d.c2,
        ];
        if vals.iter().any(|x| !x.is_finite()) {
            return Err(malformed(path, "a dimensional vehicle value is not finite"));
        }
    }
    Ok(())
}

/// Computes slab `slab` of `req` and writes its part file.
pub fn write_part(req: &MapRequest, slab: (usize, usize)) -> Result<MapSummary> {
    let grid = &req.grid;
    let total = grid.ny() * grid.nz();
    if slab.1 > total {
        return Err(Error::Request(format!(
            "--tile {}/{}: the grid has only {total} rows to split",
            slab.0, slab.1
        )));
    }
    let rows = slab_rows(total, slab);
    let path = part_path(req, slab)?;
    let mut file = AtomicFile::create(&path)?;
    let header = PartHeader {
        format: FORMAT,
        version: VERSION,
        slab: [slab.0, slab.1],
        rows: [rows.0, rows.1],
        request: PartRequest::new(req),
    };
    file.write_all(json_line(&header).as_bytes())?;
    let mut opts = req.options.clone();
    opts.rows = Some(rows);
    let slots = req.groups.len();
    let nx = grid.nx();
    let mut sum = Fnv::new();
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
        sum.update(&buf);
        file.write_all(&buf)
    })?
    .into();
    let trailer = PartTrailer {
        points: (rows.1 - rows.0) * nx,
        recomputed_points: summary.recomputed_points,
        gpu_tiles_failed: summary.gpu_tiles_failed,
        backend: summary.backend.clone(),
        checksum_fnv1a64: sum.hex(),
    };
    file.write_all(json_line(&trailer).as_bytes())?;
    file.commit()?;
    summary
        .notices
        .push(format!("part written to {}", path.display()));
    Ok(summary)
}

/// One opened part, checked whole, positioned at its data.
pub struct PartReader {
    path: PathBuf,
    reader: BufReader<std::fs::File>,
    rows: (usize, usize),
    trailer: Value,
}

fn io(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: format!("part file {}", path.display()),
        source: e,
    }
}

/// One JSON line of at most [`MAX_LINE`] bytes; its length in bytes.
fn read_line(r: &mut impl BufRead, path: &Path) -> Result<(Value, u64)> {
    let mut line = Vec::new();
    let n = r
        .take(MAX_LINE)
        .read_until(b'\n', &mut line)
        .map_err(|e| io(path, e))?;
    if line.last() != Some(&b'\n') {
        return Err(malformed(
            path,
            if n as u64 >= MAX_LINE {
                "not a huntmap part file (no line end in its first MiB)"
            } else {
                "not a huntmap part file (truncated line)"
            },
        ));
    }
    let v = std::str::from_utf8(&line)
        .ok()
        .and_then(|t| serde_json::from_str(t.trim_end()).ok())
        .ok_or_else(|| malformed(path, "not a huntmap part file (bad JSON line)"))?;
    Ok((v, n as u64))
}

fn pair(v: &Value, path: &Path, what: &str) -> Result<(usize, usize)> {
    match (v[0].as_u64(), v[1].as_u64(), v.as_array().map(|a| a.len())) {
        (Some(a), Some(b), Some(2)) => Ok((a as usize, b as usize)),
        _ => Err(malformed(
            path,
            &format!("`{what}` is not two whole numbers"),
        )),
    }
}

/// Reads a part's rows (`rows` of `row_bytes`), checks that every value is
/// finite and returns their checksum.
fn checksum_rows(r: &mut impl Read, rows: usize, row_bytes: usize, path: &Path) -> Result<Fnv> {
    let mut sum = Fnv::new();
    let mut buf = vec![0u8; row_bytes];
    let mut points = vec![OutPoint::default(); row_bytes / OutPoint::BYTES];
    for row in 0..rows {
        crate::output::check_interrupt()?;
        r.read_exact(&mut buf)
            .map_err(|_| malformed(path, "is truncated"))?;
        sum.update(&buf);
        kernel::from_le_bytes(&buf, &mut points);
        if points
            .iter()
            .any(|p| !p.to_array().iter().all(|v| v.is_finite()))
        {
            return Err(malformed(
                path,
                &format!("holds a non-finite value in row {row} of its slab"),
            ));
        }
    }
    Ok(sum)
}

/// Opens and checks the parts of one split run: the request, the counts summed,
/// and the parts in slab order. Every part is read whole and checked (format
/// version, bounded lines, request validated, checksum, finite values, nothing
/// after the trailer) before any output is begun.
pub fn open_parts(paths: &[PathBuf]) -> Result<(MapRequest, MapSummary, Vec<PartReader>)> {
    if paths.is_empty() {
        return Err(Error::Request("merge: name the part files".into()));
    }
    let mut parts: Vec<(usize, usize, Value, PartReader, u64)> = Vec::new();
    for p in paths {
        let f = std::fs::File::open(p).map_err(|e| io(p, e))?;
        let meta = f.metadata().map_err(|e| io(p, e))?;
        if !meta.is_file() {
            return Err(malformed(p, "is not a regular file"));
        }
        let mut reader = BufReader::new(f);
        let (h, len) = read_line(&mut reader, p)?;
        if h["format"] != FORMAT || h["version"] != VERSION {
            let seen = h["format"].as_str().unwrap_or("none");
            return Err(malformed(
                p,
                &format!("format `{seen}` is not {FORMAT} (version {VERSION}); rerun the slab with this huntmap"),
            ));
        }
        let (i, n) = pair(&h["slab"], p, "slab")?;
        let rows = pair(&h["rows"], p, "rows")?;
        if i == 0 || i > n {
            return Err(malformed(p, &format!("slab {i} of {n} is not 1 <= I <= N")));
        }
        parts.push((
            i,
            n,
            h["request"].clone(),
            PartReader {
                path: p.clone(),
                reader,
                rows,
                trailer: Value::Null,
            },
            len,
        ));
    }
    parts.sort_by_key(|p| p.0);
    let n = parts[0].1;
    let request = parts[0].2.clone();
    for (k, (i, ni, r, part, _)) in parts.iter().enumerate() {
        if *ni != n || r != &request {
            return Err(malformed(
                &part.path,
                "belongs to another split run than the first part",
            ));
        }
        if *i != k + 1 {
            return Err(Error::Request(format!(
                "merge: slab {} of {n} is missing or given twice (have {})",
                k + 1,
                parts
                    .iter()
                    .map(|p| p.0.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    if parts.len() != n {
        return Err(Error::Request(format!(
            "merge: {} of {n} parts given",
            parts.len()
        )));
    }
    let req = request_from(&request, &parts[0].3.path)?;
    let total = req.grid.ny() * req.grid.nz();
    let row_bytes = req.groups.len() * req.grid.nx() * OutPoint::BYTES;
    let mut expect = 0;
    for (i, _, _, part, header_len) in parts.iter_mut() {
        if part.rows != slab_rows(total, (*i, n)) || part.rows.0 != expect {
            return Err(malformed(&part.path, "rows do not match its slab"));
        }
        expect = part.rows.1;
        let count = part.rows.1 - part.rows.0;
        let sum = checksum_rows(&mut part.reader, count, row_bytes, &part.path)?;
        let (t, _) = read_line(&mut part.reader, &part.path)?;
        if t["checksum_fnv1a64"].as_str() != Some(sum.hex().as_str()) {
            return Err(malformed(
                &part.path,
                "its rows do not match their checksum (the file is damaged)",
            ));
        }
        if t["points"].as_u64() != Some((count * req.grid.nx()) as u64) {
            return Err(malformed(
                &part.path,
                "its point count does not match its rows",
            ));
        }
        let mut extra = [0u8; 1];
        if part
            .reader
            .read(&mut extra)
            .map_err(|e| io(&part.path, e))?
            != 0
        {
            return Err(malformed(&part.path, "has data after its last line"));
        }
        part.trailer = t;
        // back to the first row
        use std::io::Seek;
        part.reader
            .seek(std::io::SeekFrom::Start(*header_len))
            .map_err(|e| io(&part.path, e))?;
    }
    let summary = MapSummary {
        points: req.grid.points(),
        ..Default::default()
    };
    Ok((req, summary, parts.into_iter().map(|p| p.3).collect()))
}

impl PartReader {
    /// Streams the part's rows to `sink` as tiles (never across a z slice), then
    /// adds its counts to `summary`; the rows are checksummed again on the way.
    pub fn tiles(
        mut self,
        req: &MapRequest,
        summary: &mut MapSummary,
        mut sink: impl FnMut(&Tile) -> Result<()>,
    ) -> Result<()> {
        let (nx, ny) = (req.grid.nx(), req.grid.ny());
        let slots = req.groups.len();
        let row_bytes = slots * nx * OutPoint::BYTES;
        let chunk = (crate::tiles::TILE_POINTS / nx).max(1);
        let mut row = self.rows.0;
        let mut buf = vec![0u8; row_bytes];
        let mut sum = Fnv::new();
        while row < self.rows.1 {
            let iz = row / ny;
            let rows = chunk.min(self.rows.1 - row).min((iz + 1) * ny - row);
            let mut data = vec![OutPoint::default(); slots * rows * nx];
            for r in 0..rows {
                self.reader
                    .read_exact(&mut buf)
                    .map_err(|_| malformed(&self.path, "is truncated"))?;
                sum.update(&buf);
                // per group: the row's points, into the tile's [group][row][x]
                for (s, bytes) in buf.chunks_exact(nx * OutPoint::BYTES).enumerate() {
                    let dst = (s * rows + r) * nx;
                    kernel::from_le_bytes(bytes, &mut data[dst..dst + nx]);
                }
            }
            sink(&Tile {
                iz,
                row0: row - iz * ny,
                rows,
                nx,
                groups: req.groups.clone(),
                data,
            })?;
            row += rows;
        }
        let t = &self.trailer;
        if t["checksum_fnv1a64"].as_str() != Some(sum.hex().as_str()) {
            return Err(malformed(&self.path, "changed while it was merged"));
        }
        summary.recomputed_points += t["recomputed_points"].as_u64().unwrap_or(0);
        summary.gpu_tiles_failed += t["gpu_tiles_failed"].as_u64().unwrap_or(0) as usize;
        let backend = t["backend"].as_str().unwrap_or("").to_string();
        if summary.backend.is_empty() {
            summary.backend = backend;
        } else if summary.backend != backend {
            summary.backend = format!("{} + {backend}", summary.backend);
        }
        Ok(())
    }
}
