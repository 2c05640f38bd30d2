//! Opening, checking and streaming the parts of a split run (`huntmap merge`).

use super::*;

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
