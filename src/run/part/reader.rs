//! Opening, checking and streaming the parts of a split run (`huntmap merge`).

use super::*;

/// One opened part, checked whole, positioned at its data.
pub struct PartReader {
    path: PathBuf,
    /// Open while its rows are read: a merge of a thousand parts holds one at a
    /// time, not every one (the limit of open files is often 1024).
    reader: Option<BufReader<std::fs::File>>,
    /// Bytes of the header line: where the rows begin.
    start: u64,
    /// The file whose header was read (device and inode): a part opened again
    /// must be it, not a file renamed onto its path since.
    identity: Option<(u64, u64)>,
    rows: (usize, usize),
    trailer: Value,
    /// The checksum of the rows read so far by [`PartReader::read_row`].
    sum: Fnv,
}

fn io(path: &Path, e: std::io::Error) -> Error {
    Error::Io {
        path: format!("part file {}", path.display()),
        source: e,
    }
}

/// The device and inode of an open file (None where the platform has none).
fn file_identity(meta: &std::fs::Metadata) -> Option<(u64, u64)> {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        Some((meta.dev(), meta.ino()))
    }
    #[cfg(not(unix))]
    {
        let _ = meta;
        None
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
/// finite (`finite` of a row's bytes) and returns their checksum.
fn checksum_rows(
    r: &mut impl Read,
    rows: usize,
    row_bytes: usize,
    finite: fn(&[u8]) -> bool,
    path: &Path,
) -> Result<Fnv> {
    let mut sum = Fnv::new();
    let mut buf = vec![0u8; row_bytes];
    for row in 0..rows {
        crate::output::check_interrupt()?;
        r.read_exact(&mut buf)
            .map_err(|_| malformed(path, "is truncated"))?;
        sum.update(&buf);
        if !finite(&buf) {
            return Err(malformed(
                path,
                &format!("holds a non-finite value in row {row} of its slab"),
            ));
        }
    }
    Ok(sum)
}

/// Whether every value of a row of kernel points is finite.
fn finite_points(buf: &[u8]) -> bool {
    let mut points = vec![OutPoint::default(); buf.len() / OutPoint::BYTES];
    kernel::from_le_bytes(buf, &mut points);
    points
        .iter()
        .all(|p| p.to_array().iter().all(|v| v.is_finite()))
}

/// Whether every little-endian f32 of a row is finite.
pub fn finite_f32s(buf: &[u8]) -> bool {
    buf.chunks_exact(4)
        .all(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]).is_finite())
}

/// What a model's part of this format is called in errors.
fn kind_name(format: &str) -> &'static str {
    if format == GENERAL_FORMAT {
        "a map of a vehicle of members and elements"
    } else {
        "a map of the 3 x 3 model"
    }
}

/// The parts of one split run with their headers read and checked: one format,
/// one request, every slab of `n` once. Their rows are checked by
/// [`OpenedParts::check_rows`], which the model's request decides the size of.
pub struct OpenedParts {
    /// [`FORMAT`] or [`GENERAL_FORMAT`].
    pub format: &'static str,
    /// The number of slabs.
    pub n: usize,
    /// The request of the run, as the parts hold it (JSON, untrusted).
    pub request: Value,
    /// The first part (of slab 1), which errors about the request name.
    pub first: PathBuf,
    parts: Vec<(usize, PartReader)>,
}

/// Opens the parts of one split run and checks their headers: the format and
/// version, bounded lines, the slab numbers, one request for all, and every slab
/// once.
pub fn open_headers(paths: &[PathBuf]) -> Result<OpenedParts> {
    if paths.is_empty() {
        return Err(Error::Request("merge: name the part files".into()));
    }
    let mut parts: Vec<(usize, usize, &'static str, Value, PartReader)> = Vec::new();
    for p in paths {
        let f = crate::output::open_input(p).map_err(|e| io(p, e))?;
        let meta = f.metadata().map_err(|e| io(p, e))?;
        if !meta.is_file() {
            return Err(malformed(p, "is not a regular file"));
        }
        let mut reader = BufReader::new(f);
        let (h, len) = read_line(&mut reader, p)?;
        let format = if h["format"] == FORMAT && h["version"] == VERSION {
            FORMAT
        } else if h["format"] == GENERAL_FORMAT && h["version"] == GENERAL_VERSION {
            GENERAL_FORMAT
        } else {
            let seen = h["format"].as_str().unwrap_or("none");
            let (want, version) = if seen.starts_with("huntmap-general-part") {
                (GENERAL_FORMAT, GENERAL_VERSION)
            } else {
                (FORMAT, VERSION)
            };
            return Err(malformed(
                p,
                &format!(
                    "format `{seen}` version {} is not {want} version {version}; rerun the slab with this huntmap",
                    h["version"]
                ),
            ));
        };
        let (i, n) = pair(&h["slab"], p, "slab")?;
        let rows = pair(&h["rows"], p, "rows")?;
        if i == 0 || i > n {
            return Err(malformed(p, &format!("slab {i} of {n} is not 1 <= I <= N")));
        }
        // closed until its rows are read
        drop(reader);
        parts.push((
            i,
            n,
            format,
            h["request"].clone(),
            PartReader {
                path: p.clone(),
                reader: None,
                start: len,
                identity: file_identity(&meta),
                rows,
                trailer: Value::Null,
                sum: Fnv::new(),
            },
        ));
    }
    parts.sort_by_key(|p| p.0);
    let n = parts[0].1;
    let format = parts[0].2;
    let request = parts[0].3.clone();
    for (k, (i, ni, f, r, part)) in parts.iter().enumerate() {
        if *f != format {
            return Err(malformed(
                &part.path,
                &format!(
                    "is a part of {}, the first part one of {}: they belong to different split runs",
                    kind_name(f),
                    kind_name(format)
                ),
            ));
        }
        if *ni != n || r != &request {
            return Err(malformed(
                &part.path,
                "belongs to another split run than the first part",
            ));
        }
        let have = || {
            parts
                .iter()
                .map(|p| p.0.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        };
        if k > 0 && *i == parts[k - 1].0 {
            return Err(Error::Request(format!(
                "merge: slab {i} of {n} is given twice (have {})",
                have()
            )));
        }
        if *i != k + 1 {
            return Err(Error::Request(format!(
                "merge: slab {} of {n} is missing (have {})",
                k + 1,
                have()
            )));
        }
    }
    if parts.len() != n {
        return Err(Error::Request(format!(
            "merge: {} of {n} parts given",
            parts.len()
        )));
    }
    Ok(OpenedParts {
        format,
        n,
        request,
        first: parts[0].4.path.clone(),
        parts: parts.into_iter().map(|p| (p.0, p.4)).collect(),
    })
}

impl OpenedParts {
    /// Reads every part's rows whole and checks them before any output is
    /// begun: each part's rows are its slab's of `total` rows of `nx` points,
    /// `row_bytes` each, finite (by `finite`), with their checksum and point
    /// count in the trailer, and nothing after it. Leaves each part at its
    /// first row.
    pub fn check_rows(
        &mut self,
        total: usize,
        nx: usize,
        row_bytes: usize,
        finite: fn(&[u8]) -> bool,
    ) -> Result<()> {
        let n = self.n;
        let mut expect = 0;
        for (i, part) in self.parts.iter_mut() {
            if part.rows != slab_rows(total, (*i, n)) || part.rows.0 != expect {
                return Err(malformed(&part.path, "rows do not match its slab"));
            }
            expect = part.rows.1;
            let count = part.rows.1 - part.rows.0;
            let path = part.path.clone();
            let reader = part.open()?;
            let sum = checksum_rows(reader, count, row_bytes, finite, &path)?;
            let (t, _) = read_line(reader, &path)?;
            if t["checksum_fnv1a64"].as_str() != Some(sum.hex().as_str()) {
                return Err(malformed(
                    &part.path,
                    "its rows do not match their checksum (the file is damaged)",
                ));
            }
            if t["points"].as_u64() != Some((count * nx) as u64) {
                return Err(malformed(
                    &part.path,
                    "its point count does not match its rows",
                ));
            }
            let mut extra = [0u8; 1];
            if reader.read(&mut extra).map_err(|e| io(&path, e))? != 0 {
                return Err(malformed(&part.path, "has data after its last line"));
            }
            part.trailer = t;
            // closed: opened again at its first row when it is merged
            part.reader = None;
        }
        Ok(())
    }

    /// The parts in slab order, each at its first row (after [`OpenedParts::check_rows`]).
    pub fn into_readers(self) -> Vec<PartReader> {
        self.parts.into_iter().map(|p| p.1).collect()
    }
}

/// Opens and checks the parts of one split run of the 3 x 3 model: the request,
/// the counts summed, and the parts in slab order. Every part is read whole and
/// checked (format version, bounded lines, request validated, checksum, finite
/// values, nothing after the trailer) before any output is begun.
pub fn open_parts(paths: &[PathBuf]) -> Result<(MapRequest, MapSummary, Vec<PartReader>)> {
    let opened = open_headers(paths)?;
    open_map_parts(opened)
}

/// [`open_parts`] after [`open_headers`]: the 3 x 3 model's request and rows.
pub fn open_map_parts(
    mut opened: OpenedParts,
) -> Result<(MapRequest, MapSummary, Vec<PartReader>)> {
    if opened.format != FORMAT {
        return Err(malformed(
            &opened.first,
            &format!(
                "is a part of {}; `huntmap merge` joins it",
                kind_name(opened.format)
            ),
        ));
    }
    let req = request_from(&opened.request, &opened.first)?;
    let total = req.grid.ny() * req.grid.nz();
    let row_bytes = req.groups.len() * req.grid.nx() * OutPoint::BYTES;
    opened.check_rows(total, req.grid.nx(), row_bytes, finite_points)?;
    // the counts the trailers state, checked before any output is begun (the
    // rows do not say which points were recomputed or which tiles failed on the
    // GPU: the counts are bounded by what the rows could hold)
    for (_, part) in &opened.parts {
        let rows = (part.rows.1 - part.rows.0) as u64;
        let points = rows * req.grid.nx() as u64 * req.groups.len() as u64;
        let t = &part.trailer;
        trailer_count(t, "recomputed_points", points, "points", &part.path)?;
        trailer_count(t, "gpu_tiles_failed", rows, "tiles", &part.path)?;
        trailer_backend(t, &part.path)?;
    }
    let summary = MapSummary {
        points: req.grid.points(),
        ..Default::default()
    };
    Ok((req, summary, opened.into_readers()))
}

impl PartReader {
    /// The part file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The rows [start, end) of the grid this part holds.
    pub fn rows(&self) -> (usize, usize) {
        self.rows
    }

    /// The part's reader, opened at its first row where it is closed.
    fn open(&mut self) -> Result<&mut BufReader<std::fs::File>> {
        if self.reader.is_none() {
            use std::io::Seek;
            let f = crate::output::open_input(&self.path).map_err(|e| io(&self.path, e))?;
            let meta = f.metadata().map_err(|e| io(&self.path, e))?;
            if file_identity(&meta) != self.identity {
                return Err(malformed(
                    &self.path,
                    "changed while it was merged (another file is at its path now)",
                ));
            }
            let mut r = BufReader::new(f);
            r.seek(std::io::SeekFrom::Start(self.start))
                .map_err(|e| io(&self.path, e))?;
            self.reader = Some(r);
        }
        Ok(self.reader.as_mut().expect("opened above"))
    }

    /// Reads the next row into `buf` (a row's bytes), checksumming it again.
    pub fn read_row(&mut self, buf: &mut [u8]) -> Result<()> {
        self.open()?
            .read_exact(buf)
            .map_err(|_| malformed(&self.path, "is truncated"))?;
        self.sum.update(buf);
        Ok(())
    }

    /// After the last row: checks that the rows read are the ones checked
    /// before and returns the part's trailer (its counts, untrusted JSON).
    pub fn finish(self) -> Result<Value> {
        if self.trailer["checksum_fnv1a64"].as_str() != Some(self.sum.hex().as_str()) {
            return Err(malformed(&self.path, "changed while it was merged"));
        }
        Ok(self.trailer)
    }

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
        while row < self.rows.1 {
            let iz = row / ny;
            let rows = chunk.min(self.rows.1 - row).min((iz + 1) * ny - row);
            let mut data = vec![OutPoint::default(); slots * rows * nx];
            for r in 0..rows {
                self.read_row(&mut buf)?;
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
        let t = self.finish()?;
        // checked by `open_map_parts`
        summary.recomputed_points += t["recomputed_points"].as_u64().unwrap_or(0);
        summary.gpu_tiles_failed += t["gpu_tiles_failed"].as_u64().unwrap_or(0) as usize;
        let backend = t["backend"].as_str().unwrap_or("").to_string();
        add_backend(&mut summary.backend, backend);
        Ok(())
    }
}

/// A count a part's trailer `t` states under `key`: a whole number of at most
/// `max` (of its `what`), else the part is refused naming the field.
pub fn trailer_count(t: &Value, key: &str, max: u64, what: &str, path: &Path) -> Result<u64> {
    match t[key].as_u64() {
        Some(c) if c <= max => Ok(c),
        _ => Err(malformed(
            path,
            &format!("its `{key}` is not a count of its {what}"),
        )),
    }
}

/// The engine a part's trailer `t` names, refused unless a string.
pub fn trailer_backend<'a>(t: &'a Value, path: &Path) -> Result<&'a str> {
    t["backend"]
        .as_str()
        .ok_or_else(|| malformed(path, "its `backend` is not a string"))
}

/// Adds a part's backend to the merged run's: the same once, different ones joined
/// with ` + `.
pub fn add_backend(merged: &mut String, backend: String) {
    if merged.is_empty() {
        *merged = backend;
    } else if !merged.split(" + ").any(|b| b == backend) {
        *merged = format!("{merged} + {backend}");
    }
}
