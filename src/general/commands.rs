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
use super::map::part::{read_request, GeneralPartRequest, GeneralPartTrailer, PartOutputs};
use super::map::GeneralMap;
use super::picture::map_figure;
use crate::error::{Error, Result};
use crate::figures::{ColorMode, SpeedUnit};
use crate::model::Units;
use crate::output::{bytes_file, check_distinct, check_output_path, commit_all, json_file};
use std::path::{Path, PathBuf};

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

impl GeneralMapOutcome {
    /// What a run (single or merged) of `args` did: the map, its summary, the
    /// refined boundaries or critical values and the lines the command prints
    /// (`head` the first, by default the single run's).
    fn new(
        map: GeneralMap,
        summary: super::map::GeneralMapSummary,
        args: &GeneralMapArgs,
        boundaries: Option<GBoundaries>,
        criticals: Option<Vec<GCritical>>,
        head: Option<String>,
    ) -> GeneralMapOutcome {
        let text = summary_text(
            &map,
            &summary,
            args,
            boundaries.as_ref(),
            criticals.as_deref(),
            head,
        );
        GeneralMapOutcome {
            map,
            summary,
            boundaries,
            criticals,
            text,
        }
    }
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

/// Checks every output of `args` before any work, none overwriting `inputs`.
/// With `part` (a split run), the outputs' kinds are checked as a whole run's
/// are, but only the part file is written now, so only its path is checked.
fn check_outputs(
    args: &GeneralMapArgs,
    m: &GeneralMap,
    inputs: &[(String, PathBuf)],
    part: Option<&Path>,
) -> Result<()> {
    let whole = part.is_none();
    let mut outs = Vec::new();
    if let Some(f) = &args.field {
        if f.extension().is_some_and(|e| e == "json") {
            return Err(Error::Request(format!(
                "--field {}: the field is .npy; its JSON sidecar goes beside it",
                f.display()
            )));
        }
        let s = crate::output::sidecar_path(f);
        if whole {
            check_output_path(f, "--field")?;
            check_output_path(&s, "--field's sidecar")?;
        } else {
            crate::output::check_extension(f, "--field")?;
            crate::output::check_split_name(f, "--field")?;
        }
        outs.push(("--field".to_string(), f.clone()));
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
            if whole {
                check_output_path(p, flag)?;
            } else {
                // a split run's picture is made by merge: its format checked now
                crate::output::check_extension(p, flag)?;
                crate::output::check_split_name(p, flag)?;
            }
            outs.push((flag.to_string(), p.clone()));
        }
    }
    check_boundary_names(&args.boundary)?;
    for b in &args.boundary {
        if whole {
            check_output_path(b, "--boundary")?;
        } else {
            crate::output::check_split_name(b, "--boundary")?;
        }
        outs.push(("--boundary".to_string(), b.clone()));
    }
    if let Some(part) = part {
        // the outputs its merge writes are checked now, as a whole run's are
        return crate::output::check_split_outputs(&outs, inputs, part);
    }
    check_distinct(&outs, inputs)
}

/// Checks every output, maps, refines, draws and writes.
pub fn run_general_map(args: &GeneralMapArgs) -> Result<GeneralMapOutcome> {
    let m = GeneralMap::new(args.vehicle.clone(), &args.axes, &args.fixed, args.units)?
        .with_backend(args.backend, args.precision);
    let inputs = vec![("--vehicle".to_string(), PathBuf::from(&args.vehicle_source))];
    check_outputs(args, &m, &inputs, None)?;
    let s = m.run()?;
    let (bnd, crit) = write_outputs(&m, &s, args)?;
    Ok(GeneralMapOutcome::new(m, s, args, bnd, crit, None))
}

/// Refines the boundaries or critical values of a mapped field, draws the
/// picture and writes every output of `args`, all or none.
fn write_outputs(
    m: &GeneralMap,
    s: &super::map::GeneralMapSummary,
    args: &GeneralMapArgs,
) -> Result<(Option<GBoundaries>, Option<Vec<GCritical>>)> {
    let picture = args.png.is_some() || args.svg.is_some();
    let bnd = if m.axes.len() >= 2 && (picture || !args.boundary.is_empty()) {
        Some(boundaries(m, &s.field)?)
    } else {
        None
    };
    let crit = if m.axes.len() == 1 && !args.boundary.is_empty() {
        Some(criticals(m, &s.field)?)
    } else {
        None
    };
    crate::output::check_interrupt()?;
    let mut files = Vec::new();
    for b in &args.boundary {
        let json = b.extension().is_some_and(|e| e == "json");
        files.push(match (&bnd, &crit, json) {
            (Some(bd), _, false) => bytes_file(b, boundaries_csv(m, bd).as_bytes())?,
            (Some(bd), _, true) => json_file(b, &boundaries_json(m, bd, &args.vehicle_source))?,
            (None, Some(c), false) => bytes_file(b, criticals_csv(m, c).as_bytes())?,
            (None, Some(c), true) => json_file(b, &criticals_json(m, c, &args.vehicle_source))?,
            (None, None, _) => unreachable!("boundaries or criticals are computed for --boundary"),
        });
    }
    if picture {
        let fig = map_figure(
            m,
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
    // the field and its sidecar commit with the rest, in one commit_all: all or
    // none, the previous run's outputs put back on a failure, one directory lock
    // (two runs on one set of outputs commit one after the other)
    if let Some(f) = &args.field {
        let mut all = m.field_files(s, f)?;
        all.append(&mut files);
        files = all;
    }
    commit_all(files)?;
    Ok((bnd, crit))
}

/// One slab of a split run (`--tile I/N`): what it computed and where its part went.
#[derive(Debug, Clone)]
pub struct GeneralSlabOutcome {
    pub slab: (usize, usize),
    /// The slab's points: its field, counts and engine.
    pub summary: super::map::GeneralMapSummary,
    /// Points of the whole grid.
    pub points: usize,
    pub part: PathBuf,
}

/// `huntmap map ... --tile I/N` for a vehicle of members and elements: computes
/// the I-th of N equal slabs of the grid's rows and writes it as a part file
/// (`crate::general::map::part`) beside the first output; `vehicle_file` is the
/// text of the vehicle file `args.vehicle` was parsed from, which the part
/// carries whole.
pub fn run_general_slab(
    args: &GeneralMapArgs,
    vehicle_file: &str,
    slab: (usize, usize),
) -> Result<GeneralSlabOutcome> {
    if args.svg.is_some() {
        return Err(Error::Request(
            "--svg with --tile: split runs carry --png only; draw the SVG from a single run".into(),
        ));
    }
    let m = GeneralMap::new(args.vehicle.clone(), &args.axes, &args.fixed, args.units)?
        .with_backend(args.backend, args.precision);
    let part = crate::slab::part_path_of(
        args.field.as_deref(),
        &args.boundary,
        args.png.as_deref(),
        slab,
    )?;
    let inputs = vec![("--vehicle".to_string(), PathBuf::from(&args.vehicle_source))];
    check_outputs(args, &m, &inputs, Some(&part))?;
    let (nx, total) = m.rows();
    let rows = crate::slab::checked_slab_rows(total, slab)?;
    let request = GeneralPartRequest::new(
        &m,
        &args.vehicle_source,
        vehicle_file,
        &PartOutputs {
            field: args.field.clone(),
            png: args.png.clone(),
            boundary: args.boundary.clone(),
            color: args.color,
            speed_unit: args.speed_unit,
        },
    );
    let header = serde_json::to_string(&request).expect("a part request is plain data");
    if header.len() as u64 + 4096 > crate::slab::MAX_LINE {
        return Err(Error::Request(format!(
            "--tile: the request (vehicle file {} included) takes {} bytes, more than the {} a part's header line holds; run without --tile",
            args.vehicle_source,
            header.len(),
            crate::slab::MAX_LINE
        )));
    }
    let bytes = ((rows.1 - rows.0) * nx * 4) as u64 + header.len() as u64 + 64 * 1024;
    crate::output::check_space(&[(part.clone(), bytes, crate::output::Size::Exact)])?;
    let s = m.run_points(rows.0 * nx..rows.1 * nx)?;
    let mut file = crate::slab::PartWriter::create(
        &part,
        crate::slab::GENERAL_FORMAT,
        crate::slab::GENERAL_VERSION,
        slab,
        rows,
        &request,
    )?;
    let mut buf = Vec::with_capacity(s.field.len() * 4);
    for g in &s.field {
        buf.extend_from_slice(&g.to_le_bytes());
    }
    file.write_rows(&buf)?;
    let trailer = GeneralPartTrailer {
        points: s.points,
        unstable_points: s.unstable,
        recomputed_points: s.recomputed,
        backend: s.backend.clone(),
        checksum_fnv1a64: file.checksum(),
    };
    file.commit(&trailer)?;
    Ok(GeneralSlabOutcome {
        slab,
        summary: s,
        points: m.points(),
        part,
    })
}

/// `huntmap merge` of the parts of a split map of a vehicle of members and
/// elements (their headers read by [`crate::slab::open_headers`]; `parts`
/// their paths as named): every part checked whole before any output, then the
/// same outputs as the single run, byte for byte, in `dir` (by default the
/// first named part's directory) under the file names the split run was given.
pub fn merge_general(
    mut opened: crate::slab::OpenedParts,
    parts: &[PathBuf],
    dir: Option<&Path>,
) -> Result<GeneralMapOutcome> {
    let start = std::time::Instant::now();
    if opened.format != crate::slab::GENERAL_FORMAT {
        return Err(crate::slab::malformed(
            &opened.first,
            "is a part of a map of the 3 x 3 model, not of a vehicle of members and elements",
        ));
    }
    let first = opened.first.clone();
    let (read, m) = read_request(&opened.request, &first)?;
    let (nx, total) = m.rows();
    opened.check_rows(total, nx, nx * 4, crate::slab::finite_f32s)?;
    let dir = crate::run::merge_dir(parts, dir);
    let o = &read.outputs;
    let args = GeneralMapArgs {
        vehicle: read.vehicle,
        vehicle_source: read.vehicle_source,
        axes: read.axes,
        fixed: read.fixed,
        units: read.units,
        field: o.field.as_ref().map(|f| dir.join(f)),
        png: o.png.as_ref().map(|f| dir.join(f)),
        svg: None,
        color: o.color,
        speed_unit: o.speed_unit,
        boundary: o.boundary.iter().map(|f| dir.join(f)).collect(),
        backend: m.backend,
        precision: m.precision,
    };
    let mut inputs: Vec<(String, PathBuf)> = parts
        .iter()
        .map(|p| ("part".to_string(), p.clone()))
        .collect();
    let source = PathBuf::from(&args.vehicle_source);
    if source.is_file() {
        inputs.push(("--vehicle".to_string(), source));
    }
    check_outputs(&args, &m, &inputs, None)?;
    let n = opened.n;
    let mut field = Vec::with_capacity(m.points());
    let (mut unstable, mut recomputed, mut backend) = (0, 0, String::new());
    let bar = crate::output::progress(total as u64, "rows merged", false);
    let mut row = vec![0u8; nx * 4];
    for mut r in opened.into_readers() {
        let (a, b) = r.rows();
        let path = r.path().to_path_buf();
        for _ in a..b {
            crate::output::check_interrupt()?;
            r.read_row(&mut row)?;
            field.extend(
                row.chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
            );
            bar.inc(1);
        }
        let t = r.finish()?;
        let points = ((b - a) * nx) as u64;
        let count = |key: &str| crate::slab::trailer_count(&t, key, points, "points", &path);
        let (u, rc) = (count("unstable_points")?, count("recomputed_points")?);
        let engine = crate::slab::trailer_backend(&t, &path)?;
        check_unstable(&field[a * nx..], u, rc, engine, &path)?;
        unstable += u as usize;
        recomputed += rc as usize;
        crate::slab::add_backend(&mut backend, engine.to_string());
    }
    drop(bar);
    let s = super::map::GeneralMapSummary {
        points: field.len(),
        unstable,
        seconds: start.elapsed().as_secs_f64(),
        field,
        backend,
        recomputed,
        notices: Vec::new(),
    };
    // the boundaries are refined here, of the vehicle the part carries: a
    // numerical failure of it names the part (found by the fuzzer's part target)
    let (bnd, crit) = write_outputs(&m, &s, &args).map_err(|e| match e {
        Error::Numerical(msg) => Error::Numerical(format!(
            "part file {}: the vehicle it carries: {msg}",
            first.display()
        )),
        e => e,
    })?;
    let shape: Vec<String> = m.shape().iter().map(|d| d.to_string()).collect();
    let head = format!(
        "merged {n} parts: {} points ({}) of vehicle {} computed {}; unstable at {} ({:.1} %)",
        s.points,
        shape.join(" x "),
        m.vehicle.name,
        s.engine(),
        s.unstable,
        100.0 * s.unstable as f64 / s.points as f64
    );
    Ok(GeneralMapOutcome::new(m, s, &args, bnd, crit, Some(head)))
}

/// Checks a part's count of unstable points (`unstable`, as its trailer states
/// it) against its rows' growth rates (`field`): a point is unstable where a mode
/// grows faster than a positive tolerance, so at most the points of positive
/// growth are; and every one of those is where the kernel settled the point (its
/// growth beyond the tolerance), so all but the `recomputed` ones, which the f64
/// reference decided, as it decides every point of the reference engine (and
/// may find a growth within its tolerance of zero, positive but stable).
fn check_unstable(
    field: &[f32],
    unstable: u64,
    recomputed: u64,
    engine: &str,
    path: &Path,
) -> Result<()> {
    let positive = field.iter().filter(|&&g| g > 0.0).count() as u64;
    let least = if engine == super::map::REFERENCE {
        0
    } else {
        positive.saturating_sub(recomputed)
    };
    if (least..=positive).contains(&unstable) {
        return Ok(());
    }
    let range = if least == positive {
        positive.to_string()
    } else {
        format!("{least} to {positive}")
    };
    Err(crate::slab::malformed(
        path,
        &format!(
            "its `unstable_points` ({unstable}) does not match its rows (unstable at {range} of its points by their growth rates)"
        ),
    ))
}

fn summary_text(
    m: &GeneralMap,
    s: &super::map::GeneralMapSummary,
    args: &GeneralMapArgs,
    bnd: Option<&GBoundaries>,
    crit: Option<&[GCritical]>,
    head: Option<String>,
) -> String {
    use std::fmt::Write;
    let shape: Vec<String> = m.shape().iter().map(|d| d.to_string()).collect();
    let mut o = String::new();
    let head = head.unwrap_or_else(|| {
        format!(
            "mapped {} points ({}) of vehicle {} {} in {:.2} s; unstable at {} ({:.1} %)",
            s.points,
            shape.join(" x "),
            m.vehicle.name,
            s.engine(),
            s.seconds,
            s.unstable,
            100.0 * s.unstable as f64 / s.points as f64
        )
    });
    let _ = writeln!(o, "{head}");
    if let Some(f) = &args.field {
        let _ = writeln!(
            o,
            "field: {} (float32 largest growth rate in 1/s, shape {}), sidecar {}",
            f.display(),
            crate::output::shape_tuple(&m.shape()),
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
