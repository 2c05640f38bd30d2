//! Splitting a map for a batch scheduler: `huntmap map ... --tile I/N` computes
//! only the I-th of N equal slabs of the grid's rows (z-major) and writes one
//! self-describing part file; `huntmap merge PART...` streams the parts, in slab
//! order, through the very outputs a single run feeds, so the field, boundary and
//! picture files come out byte for byte the same. A part holds the kernel's
//! output for its rows (16 bytes per point and group): the boundaries are traced
//! and refined at merge time, across slab seams.
//!
//! Part file: one JSON line (format, slab, rows, the whole request), the rows as
//! little-endian f32 (per row: per group: per x: largest growth, frequency, body
//! and wheelset growth), one JSON line with the slab's counts.

use crate::error::{Error, Result};
use crate::figures::ColorMode;
use crate::grid::{Axis, Grid, Quantity};
use crate::map::{map_grid, MapRequest, MapSummary, Tile};
use crate::model::{Dimensional, Group, NonDim, Units, Vehicle};
use crate::output::AtomicFile;
use serde_json::{json, Value};
use std::io::{BufRead, BufReader, Read};
use std::path::{Path, PathBuf};

pub const FORMAT: &str = "huntmap-part-1";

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

fn vehicle_json(v: &Vehicle) -> Value {
    let n = &v.nd;
    let d = v.dimensional.as_ref().map(|d| {
        json!({"units": d.units.name(), "m": d.m, "m_body": d.m_body, "C": d.c, "C_body": d.c_body, "k2": d.k2,
               "h": d.h, "l": d.l, "r0": d.r0, "f": d.f, "f_lat": d.f_lat, "W": d.w, "R": d.r_wheel,
               "R_rail": d.r_rail, "delta0": d.delta0, "V0": d.v0, "c2": d.c2})
    });
    json!({"name": v.name, "v0": v.v0, "l": v.l, "g": v.g, "kappa": v.kappa,
           "nd": {"alpha": n.alpha, "rho": n.rho, "sigma": n.sigma, "h": n.h, "j": n.j, "mu": n.mu,
                  "mu_lat": n.mu_lat, "eps2": n.eps2, "eps2g": n.eps2g, "eta": n.eta},
           "dimensional": d})
}

fn request_json(req: &MapRequest) -> Value {
    let g = &req.grid;
    let path = |p: &Option<PathBuf>| p.as_ref().map(|p| p.display().to_string());
    json!({
        "vehicle": vehicle_json(&req.vehicle),
        "vehicle_source": req.vehicle_source,
        "grid": {
            "axes": g.axes.iter().map(|a| json!({"quantity": a.quantity.name(), "start": a.start, "end": a.end, "count": a.count, "log": a.log})).collect::<Vec<_>>(),
            "fixed": g.fixed.iter().map(|(q, x)| json!([q.name(), x])).collect::<Vec<_>>(),
            "units": g.units.name(),
        },
        "groups": req.groups.iter().map(|g| g.name()).collect::<Vec<_>>(),
        "field": path(&req.field),
        "png": path(&req.png),
        "color": match req.color { ColorMode::Regions => "regions", ColorMode::Growth => "growth" },
        "boundary": req.boundary.iter().map(|p| p.display().to_string()).collect::<Vec<_>>(),
    })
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

fn request_from(r: &Value, path: &Path) -> Result<MapRequest> {
    let g = &r["grid"];
    let mut axes = Vec::new();
    for a in g["axes"]
        .as_array()
        .ok_or_else(|| malformed(path, "no axes"))?
    {
        axes.push(Axis {
            quantity: Quantity::parse(a["quantity"].as_str().unwrap_or(""))?,
            start: num(a, "start", path)?,
            end: num(a, "end", path)?,
            count: a["count"]
                .as_u64()
                .ok_or_else(|| malformed(path, "bad count"))? as usize,
            log: a["log"].as_bool().unwrap_or(false),
        });
    }
    let mut fixed = Vec::new();
    for f in g["fixed"]
        .as_array()
        .ok_or_else(|| malformed(path, "no fixed values"))?
    {
        fixed.push((
            Quantity::parse(f[0].as_str().unwrap_or(""))?,
            f[1].as_f64()
                .ok_or_else(|| malformed(path, "bad fixed value"))?,
        ));
    }
    let grid = Grid::new(axes, fixed, units(g["units"].as_str().unwrap_or(""), path)?)?;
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
    let path_of = |v: &Value| v.as_str().map(PathBuf::from);
    Ok(MapRequest {
        vehicle: vehicle_from(&r["vehicle"], path)?,
        vehicle_source: r["vehicle_source"].as_str().unwrap_or("").to_string(),
        grid,
        groups,
        options: Default::default(),
        field: path_of(&r["field"]),
        png: path_of(&r["png"]),
        color: if r["color"] == "growth" {
            ColorMode::Growth
        } else {
            ColorMode::Regions
        },
        boundary: r["boundary"]
            .as_array()
            .map(|b| b.iter().filter_map(path_of).collect())
            .unwrap_or_default(),
        slab: None,
        svg: None,
        speed_unit: Default::default(),
    })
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
    crate::output::check_output_path(&path, "--tile")?;
    let mut file = AtomicFile::create(&path)?;
    let header = json!({"format": FORMAT, "slab": [slab.0, slab.1], "rows": [rows.0, rows.1], "request": request_json(req)});
    file.write_all(format!("{header}\n").as_bytes())?;
    let mut opts = req.options.clone();
    opts.rows = Some(rows);
    let slots = req.groups.len();
    let nx = grid.nx();
    let mut summary = map_grid(&req.vehicle, grid, &req.groups, &opts, |t| {
        let mut buf = Vec::with_capacity(t.rows * slots * nx * 16);
        for r in 0..t.rows {
            for s in 0..slots {
                let i = (s * t.rows + r) * nx * 4;
                for v in &t.data[i..i + nx * 4] {
                    buf.extend_from_slice(&v.to_le_bytes());
                }
            }
        }
        file.write_all(&buf)
    })?;
    let trailer = json!({"points": (rows.1 - rows.0) * nx, "recomputed_points": summary.recomputed_points,
                         "gpu_tiles_failed": summary.gpu_tiles_failed, "backend": summary.backend});
    file.write_all(format!("{trailer}\n").as_bytes())?;
    file.commit()?;
    summary
        .notices
        .push(format!("part written to {}", path.display()));
    Ok(summary)
}

/// One opened part, positioned at its data.
pub struct PartReader {
    path: PathBuf,
    reader: BufReader<std::fs::File>,
    rows: (usize, usize),
}

fn read_line(r: &mut BufReader<std::fs::File>, path: &Path) -> Result<Value> {
    let mut line = String::new();
    r.read_line(&mut line).map_err(|e| Error::Io {
        path: path.display().to_string(),
        source: e,
    })?;
    serde_json::from_str(line.trim_end())
        .map_err(|_| malformed(path, "not a huntmap part file (bad JSON line)"))
}

/// Opens and checks the parts of one split run: the request, the counts summed,
/// and the parts in slab order.
pub fn open_parts(paths: &[PathBuf]) -> Result<(MapRequest, MapSummary, Vec<PartReader>)> {
    if paths.is_empty() {
        return Err(Error::Request("merge: name the part files".into()));
    }
    let mut parts: Vec<(usize, usize, Value, PartReader)> = Vec::new();
    for p in paths {
        let f = std::fs::File::open(p).map_err(|e| Error::Io {
            path: format!("part file {}", p.display()),
            source: e,
        })?;
        let mut reader = BufReader::new(f);
        let h = read_line(&mut reader, p)?;
        if h["format"] != FORMAT {
            return Err(malformed(p, "not a huntmap part file"));
        }
        let (i, n) = (
            h["slab"][0].as_u64().unwrap_or(0) as usize,
            h["slab"][1].as_u64().unwrap_or(0) as usize,
        );
        let rows = (
            h["rows"][0].as_u64().unwrap_or(0) as usize,
            h["rows"][1].as_u64().unwrap_or(0) as usize,
        );
        parts.push((
            i,
            n,
            h["request"].clone(),
            PartReader {
                path: p.clone(),
                reader,
                rows,
            },
        ));
    }
    parts.sort_by_key(|p| p.0);
    let n = parts[0].1;
    let request = parts[0].2.clone();
    for (k, (i, ni, r, part)) in parts.iter().enumerate() {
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
    let mut expect = 0;
    for (i, _, _, part) in &parts {
        if part.rows != slab_rows(total, (*i, n)) || part.rows.0 != expect {
            return Err(malformed(&part.path, "rows do not match its slab"));
        }
        expect = part.rows.1;
    }
    let summary = MapSummary {
        points: req.grid.points(),
        ..Default::default()
    };
    Ok((req, summary, parts.into_iter().map(|p| p.3).collect()))
}

impl PartReader {
    /// Streams the part's rows to `sink` as tiles (never across a z slice), then
    /// adds its counts to `summary`.
    pub fn tiles(
        mut self,
        req: &MapRequest,
        summary: &mut MapSummary,
        mut sink: impl FnMut(&Tile) -> Result<()>,
    ) -> Result<()> {
        let (nx, ny) = (req.grid.nx(), req.grid.ny());
        let slots = req.groups.len();
        let row_bytes = slots * nx * 16;
        let chunk = (crate::map::TILE_POINTS / nx).max(1);
        let mut row = self.rows.0;
        let mut buf = vec![0u8; row_bytes];
        while row < self.rows.1 {
            let iz = row / ny;
            let rows = chunk.min(self.rows.1 - row).min((iz + 1) * ny - row);
            let mut data = vec![0.0f32; slots * rows * nx * 4];
            for r in 0..rows {
                self.reader
                    .read_exact(&mut buf)
                    .map_err(|_| malformed(&self.path, "is truncated"))?;
                for s in 0..slots {
                    let dst = (s * rows + r) * nx * 4;
                    for (k, c) in buf[s * nx * 16..(s + 1) * nx * 16]
                        .chunks_exact(4)
                        .enumerate()
                    {
                        data[dst + k] = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
                    }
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
        let t = read_line(&mut self.reader, &self.path)?;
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
