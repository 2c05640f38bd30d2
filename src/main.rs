use clap::Parser;
use huntmap::bench::{boundary_time, map_throughput, roots_throughput, RootsGrid};
use huntmap::grid::{parse_fixed, Axis, Grid};
use huntmap::map::{run_map, Backend, MapOptions, MapRequest, Precision};
use huntmap::model::{Group, Units};
use huntmap::{figures, report, vehicle, Error, Result};
use std::process::ExitCode;

mod cli;
use cli::{Cli, Command};

fn main() -> ExitCode {
    // SIGPIPE stays ignored (Rust's default), so a closed stderr never kills a
    // run that holds temporaries: library diagnostics ignore the write's error
    // (huntmap::output::note). A closed stdout (huntmap ... | head) still ends
    // the process quietly: println!'s panic unwinds (removing temporaries) and
    // is silenced here.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map_or("", |s| s.as_str());
        if !msg.starts_with("failed printing to stdout") {
            default_hook(info)
        }
    }));
    let cli = Cli::parse();
    huntmap::gpu::set_verbose(cli.verbose);
    huntmap::output::install_interrupt_handler();
    let result = match std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(cli.command))) {
        Ok(r) => r,
        Err(_) => return ExitCode::from(141),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(Error::Interrupted) => {
            huntmap::output::note(&format!("huntmap: {}", Error::Interrupted));
            ExitCode::from(130)
        }
        Err(e) => {
            huntmap::output::note(&format!("huntmap: error: {e}"));
            ExitCode::FAILURE
        }
    }
}

fn parse_units(s: &str) -> Result<Units> {
    match s {
        "imperial" => Ok(Units::Imperial),
        "si" | "SI" => Ok(Units::Si),
        other => Err(Error::Request(format!(
            "--units {other}: expected imperial or si"
        ))),
    }
}

/// `--units`, or the vehicle's own units where it is not given.
fn units_or(s: Option<&str>, vehicle_units: Units) -> Result<Units> {
    s.map_or(Ok(vehicle_units), parse_units)
}

/// A vehicle and its file's units; its plausibility warnings go to stderr, one
/// line each.
fn load_vehicle(name: &str) -> Result<(huntmap::model::Vehicle, Units)> {
    let l = vehicle::load_full(name)?;
    for w in &l.warnings {
        eprintln!("huntmap: warning: {w}");
    }
    Ok((l.vehicle, l.units))
}

fn parse_groups(s: &str) -> Result<Vec<Group>> {
    match s {
        "lateral" => Ok(vec![Group::Lateral]),
        "yaw" => Ok(vec![Group::Yaw]),
        "both" => Ok(vec![Group::Lateral, Group::Yaw]),
        other => Err(Error::Request(format!(
            "--group {other}: expected lateral, yaw or both"
        ))),
    }
}

fn parse_backend(s: &str) -> Result<Backend> {
    match s {
        "auto" => Ok(Backend::Auto),
        "gpu" => Ok(Backend::Gpu),
        "cpu" => Ok(Backend::Cpu),
        other => Err(Error::Request(format!(
            "--backend {other}: expected auto, gpu or cpu"
        ))),
    }
}

/// Refuses a vehicle of members and elements where only the 3 x 3 model is mapped yet.
fn three_by_three_only(vehicle: &str, command: &str) -> Result<()> {
    if huntmap::general::load(vehicle)?.is_some() {
        return Err(Error::Request(format!(
            "--vehicle {vehicle}: a vehicle of members and elements; `huntmap {command}` handles only the 3 x 3 model so far (huntmap report handles both)"
        )));
    }
    Ok(())
}

fn run(command: Command) -> Result<()> {
    // `--vehicle list` (or help) names the built-in vehicles
    if let Command::Report { vehicle, .. }
    | Command::Map { vehicle, .. }
    | Command::Design { vehicle, .. }
    | Command::Bench { vehicle, .. } = &command
    {
        if vehicle == "list" || vehicle == "help" {
            print!("{}", vehicle::builtin_list());
            return Ok(());
        }
    }
    match command {
        Command::Report {
            vehicle,
            json,
            units,
            speed,
        } => {
            if let Some(gv) = huntmap::general::load(&vehicle)? {
                let speed = speed
                    .as_deref()
                    .map(huntmap::general::report::parse_speed)
                    .transpose()?;
                let r = huntmap::general::report::report(&gv, speed)?;
                if json {
                    println!(
                        "{}",
                        serde_json::to_string_pretty(&r.to_json()).expect("json")
                    );
                } else {
                    print!("{}", r.to_text());
                }
                return Ok(());
            }
            if speed.is_some() {
                return Err(Error::Request(
                    "--speed applies to vehicles of members and elements ([[wheelset]] files); the 3 x 3 report searches 1-1000 ft/s".into(),
                ));
            }
            let (v, file_units) = load_vehicle(&vehicle)?;
            let r = report::report_in(&v, units_or(units.as_deref(), file_units)?)?;
            if json {
                println!(
                    "{}",
                    serde_json::to_string_pretty(&r.to_json()).expect("json")
                );
            } else {
                print!("{}", r.to_text());
            }
            Ok(())
        }
        Command::Map {
            vehicle,
            group,
            x,
            y,
            z,
            fixed,
            units,
            backend,
            precision,
            field,
            layers,
            png,
            color,
            svg,
            speed_unit,
            boundary,
            tile,
            quiet,
        } => {
            let slab = tile.as_deref().map(huntmap::slab::parse_tile).transpose()?;
            let speed_unit = figures::SpeedUnit::parse(&speed_unit)?;
            if slab.is_some() && svg.is_some() {
                return Err(Error::Request(
                    "--svg with --tile: split runs carry --png only; draw the SVG from a single run".into(),
                ));
            }
            let color = match color.as_str() {
                "regions" => figures::ColorMode::Regions,
                "growth" => figures::ColorMode::Growth,
                other => {
                    return Err(Error::Request(format!(
                        "--color {other}: expected regions or growth"
                    )))
                }
            };
            if let Some(gv) = huntmap::general::load(&vehicle)? {
                let refused = [
                    (png.is_some(), "--png"),
                    (!boundary.is_empty(), "--boundary"),
                    (tile.is_some(), "--tile"),
                ];
                if let Some((_, flag)) = refused.iter().find(|r| r.0) {
                    return Err(Error::Request(format!(
                        "{flag}: not yet for a vehicle of members and elements (the CPU f64 map writes --field only)"
                    )));
                }
                let axes: Vec<String> = [Some(x), y, z].into_iter().flatten().collect();
                let run_units = units_or(units.as_deref(), gv.units)?;
                let general_precision = match precision.as_str() {
                    "f64" => Precision::F64,
                    "f32" => Precision::F32,
                    other => {
                        return Err(Error::Request(format!(
                            "--precision {other}: expected f64 or f32"
                        )))
                    }
                };
                let m = huntmap::general::map::GeneralMap::new(gv, &axes, &fixed, run_units)?
                    .with_backend(parse_backend(&backend)?, general_precision);
                if let Some(f) = &field {
                    huntmap::output::check_output_path(f, "--field")?;
                }
                let s = m.run()?;
                if let Some(f) = &field {
                    m.write(&s, f)?;
                }
                let shape: Vec<String> = m.shape().iter().map(|d| d.to_string()).collect();
                println!(
                    "mapped {} points ({}) of vehicle {} {} in {:.2} s; unstable at {} ({:.1} %)",
                    s.points,
                    shape.join(" x "),
                    m.vehicle.name,
                    s.engine(),
                    s.seconds,
                    s.unstable,
                    100.0 * s.unstable as f64 / s.points as f64
                );
                if let Some(f) = &field {
                    println!(
                        "field: {} (float32 largest growth rate in 1/s, shape ({})), sidecar {}",
                        f.display(),
                        shape.join(", "),
                        huntmap::output::sidecar_path(f).display()
                    );
                }
                return Ok(());
            }
            let (v, file_units) = load_vehicle(&vehicle)?;
            let mut axes = vec![Axis::parse(&x, "--x")?];
            if let Some(y) = y {
                axes.push(Axis::parse(&y, "--y")?);
            }
            if let Some(z) = z {
                if axes.len() < 2 {
                    return Err(Error::Request("--z needs --y".into()));
                }
                axes.push(Axis::parse(&z, "--z")?);
            }
            let fixed = fixed
                .iter()
                .map(|f| parse_fixed(f))
                .collect::<Result<Vec<_>>>()?;
            let units = units_or(units.as_deref(), file_units)?;
            let groups = parse_groups(&group)?;
            let backend = parse_backend(&backend)?;
            let cpu_precision = match precision.as_str() {
                "f64" => Precision::F64,
                "f32" => Precision::F32,
                other => {
                    return Err(Error::Request(format!(
                        "--precision {other}: expected f64 or f32"
                    )))
                }
            };
            let grid = Grid::new(axes, fixed, units)?;
            let req = MapRequest {
                vehicle: v,
                vehicle_source: vehicle,
                grid,
                groups,
                options: MapOptions {
                    backend,
                    cpu_precision,
                    quiet,
                    ..MapOptions::default()
                },
                field: field.clone(),
                png: png.clone(),
                color,
                boundary: boundary.clone(),
                slab,
                layers: layers
                    .as_deref()
                    .map(huntmap::layers::parse_layers)
                    .transpose()?
                    .unwrap_or_default(),
                svg: svg.clone(),
                speed_unit,
            };
            let s = run_map(&req)?;
            if let Some((i, n)) = slab {
                println!(
                    "slab {i} of {n}: {} of {} points on {} in {:.2} s; part written to {}",
                    s.points_computed,
                    s.points,
                    s.backend,
                    s.seconds,
                    huntmap::slab::part_path(&req, (i, n))?.display()
                );
                return Ok(());
            }
            let shape: Vec<String> = req.grid.shape().iter().map(|d| d.to_string()).collect();
            println!(
                "mapped {} points ({}), {} group(s) each, on {} in {:.2} s ({:.0} points/s in the kernel)",
                s.points,
                shape.join(" x "),
                req.groups.len(),
                s.backend,
                s.seconds,
                s.points_computed as f64 / s.compute_seconds.max(1e-9)
            );
            println!(
                "unstable at {} of {} points ({:.1} %); {} point(s) recomputed with the f64 reference; {} GPU tile(s) re-run on the CPU",
                s.unstable_points,
                s.points,
                100.0 * s.unstable_points as f64 / s.points as f64,
                s.recomputed_points,
                s.gpu_tiles_failed
            );
            if let Some(f) = &field {
                let mut shape = shape.clone();
                if !req.layers.is_empty() {
                    shape.push(req.layers.len().to_string());
                    println!(
                        "layers (last axis): {}",
                        req.layers
                            .iter()
                            .map(|l| format!("{} [{}]", l.name(), l.unit()))
                            .collect::<Vec<_>>()
                            .join(", ")
                    );
                }
                println!(
                    "field: {} (float32, shape ({})), sidecar {}",
                    f.display(),
                    shape.join(", "),
                    huntmap::output::sidecar_path(f).display()
                );
            }
            if let Some(p) = &svg {
                println!("svg: {}", p.display());
            }
            if let Some(p) = &png {
                println!("png: {}", p.display());
            }
            if let Some(b) = s.boundary {
                println!(
                    "boundaries: {} vertices refined ({} by Newton on D, {} by bisection), {} sign changes dropped as no crossing (a label change); written to {}",
                    b.vertices,
                    b.newton,
                    b.fallback,
                    b.dropped,
                    boundary.iter().map(|p| p.display().to_string()).collect::<Vec<_>>().join(", ")
                );
            }
            if let Some(c) = &s.criticals {
                println!(
                    "critical values along {} (refined in f64): {} found; written to {}",
                    req.grid.axes[0].quantity.name(),
                    c.len(),
                    boundary
                        .iter()
                        .map(|p| p.display().to_string())
                        .collect::<Vec<_>>()
                        .join(", ")
                );
                for line in huntmap::sweep::summary_lines(&req.grid, c) {
                    println!("  {line}");
                }
            }
            Ok(())
        }
        Command::Locus {
            vehicle,
            speed,
            group,
            units,
            csv,
            json,
            png,
        } => {
            use huntmap::locus::{locus, parse_speed};
            three_by_three_only(&vehicle, "locus")?;
            let (v, file_units) = load_vehicle(&vehicle)?;
            let units = units_or(units.as_deref(), file_units)?;
            let axis = parse_speed(&speed)?;
            let groups = parse_groups(&group)?;
            let outputs = [
                (&csv, "--csv", "csv"),
                (&json, "--json", "json"),
                (&png, "--png", "png"),
            ];
            for (p, flag, ext) in outputs {
                if let Some(p) = p {
                    huntmap::output::check_output_path(p, flag)?;
                    if p.extension().and_then(|e| e.to_str()) != Some(ext) {
                        return Err(Error::Request(format!(
                            "{flag} {}: the file must end in .{ext}",
                            p.display()
                        )));
                    }
                }
            }
            let l = locus(&v, &groups, &axis, units)?;
            // everything computed before anything is written: all outputs or none
            let png_bytes = match &png {
                Some(_) => Some(huntmap::render::render(
                    &huntmap::locus_figure::locus_figure(&l)?,
                )?),
                None => None,
            };
            println!("{}", l.summary());
            if let Some(p) = &csv {
                huntmap::output::write_atomic(p, l.to_csv().as_bytes())?;
                println!("csv: {}", p.display());
            }
            if let Some(p) = &json {
                huntmap::output::write_json(p, &l.to_json(&vehicle))?;
                println!("json: {}", p.display());
            }
            if let (Some(p), Some(b)) = (&png, png_bytes) {
                huntmap::output::write_atomic(p, &b)?;
                println!("png: {}", p.display());
            }
            Ok(())
        }
        Command::Figures {
            out,
            backend,
            quiet,
        } => {
            let backend = parse_backend(&backend)?;
            std::fs::create_dir_all(&out).map_err(|e| Error::Io {
                path: out.display().to_string(),
                source: e,
            })?;
            let start = std::time::Instant::now();
            let v = vehicle::builtin();
            let opts = MapOptions {
                backend,
                quiet,
                ..MapOptions::default()
            };
            // every output checked before the work, all committed or none
            for stem in figures::STEMS {
                for ext in ["png", "svg", "csv"] {
                    let p = out.join(format!("{stem}.{ext}"));
                    huntmap::output::check_output_path(&p, "--out")?;
                }
            }
            let all = figures::all_figures(&v, &opts)?;
            let mut files = Vec::new();
            for f in &all {
                huntmap::output::check_interrupt()?;
                let png = out.join(format!("{}.png", f.stem));
                let csv = out.join(format!("{}.csv", f.stem));
                let svg = out.join(format!("{}.svg", f.stem));
                files.push(huntmap::output::bytes_file(&png, &f.png)?);
                files.push(huntmap::output::bytes_file(&svg, f.svg.as_bytes())?);
                files.push(huntmap::output::bytes_file(&csv, f.csv.as_bytes())?);
            }
            huntmap::output::commit_all(files)?;
            for f in &all {
                println!(
                    "{}: {}",
                    out.join(format!("{}.png", f.stem)).display(),
                    f.about
                );
            }
            println!("all figures in {:.1} s", start.elapsed().as_secs_f64());
            Ok(())
        }
        Command::Design {
            vehicle,
            stiffness,
            damping,
            speed,
            kappa,
            group,
            units,
            backend,
            png,
            svg,
            field,
            csv,
            min_damping,
            tolerance,
            quiet,
        } => {
            use huntmap::design::{analyse, design, paper_routes, write_outputs, DesignRequest};
            three_by_three_only(&vehicle, "design")?;
            let start = std::time::Instant::now();
            let (v, file_units) = load_vehicle(&vehicle)?;
            let req = DesignRequest {
                vehicle: v,
                stiffness: Axis::parse(&stiffness, "--stiffness")?,
                damping: Axis::parse(&damping, "--damping")?,
                speed: Axis::parse(&speed, "--speed")?,
                kappa,
                groups: parse_groups(&group)?,
                units: units_or(units.as_deref(), file_units)?,
                options: MapOptions {
                    backend: parse_backend(&backend)?,
                    quiet,
                    ..MapOptions::default()
                },
                min_damping: min_damping / 100.0,
                tolerance: huntmap::design::parse_tolerance(&tolerance)?,
            };
            let mut outs = Vec::new();
            let outputs = [
                (&png, "--png"),
                (&svg, "--svg"),
                (&field, "--field"),
                (&csv, "--csv"),
            ];
            for (p, flag) in outputs {
                if let Some(p) = p {
                    huntmap::output::check_output_path(p, flag)?;
                    outs.push((flag.to_string(), p.clone()));
                }
            }
            if let Some(f) = &field {
                let s = huntmap::output::sidecar_path(f);
                huntmap::output::check_output_path(&s, "--field's sidecar")?;
                outs.push(("--field's sidecar".to_string(), s));
            }
            let input = vec![("--vehicle".to_string(), std::path::PathBuf::from(&vehicle))];
            huntmap::output::check_distinct(&outs, &input)?;
            huntmap::design::check_memory(&req, csv.is_some())?;
            let d = design(&req)?;
            let t_opt = std::time::Instant::now();
            let a = analyse(&req, &d)?;
            let seconds_opt = t_opt.elapsed().as_secs_f64();
            write_outputs(
                &req,
                &d,
                &a,
                png.as_deref(),
                svg.as_deref(),
                field.as_deref(),
                csv.as_deref(),
            )?;
            let stable = d.cells.iter().filter(|c| c.speed_ft_s.is_none()).count();
            println!(
                "design volume {} x {} x {} (stiffness x damping x speed): mapped in {:.1} s, {} cells refined along speed in {:.1} s ({} kept at the grid estimate), {} where the criterion holds over the whole range; optima in {:.1} s; {:.1} s in all",
                d.nx,
                d.ny,
                d.grid.nz(),
                d.seconds_map,
                d.cells.len(),
                d.seconds_refine,
                d.unrefined,
                stable,
                seconds_opt,
                start.elapsed().as_secs_f64()
            );
            print!("{}", huntmap::design::summary(&req, &a));
            print!("{}", paper_routes(&req.vehicle, req.units));
            Ok(())
        }
        Command::Merge { parts, dir } => {
            let s = huntmap::map::merge(&parts, dir.as_deref())?;
            println!(
                "merged {} parts: {} points; {} point(s) recomputed with the f64 reference; {} GPU tile(s) re-run on the CPU",
                parts.len(),
                s.points,
                s.recomputed_points,
                s.gpu_tiles_failed
            );
            if let Some(b) = s.boundary {
                println!(
                    "boundaries: {} vertices refined ({} by Newton on D, {} by bisection), {} sign changes dropped",
                    b.vertices, b.newton, b.fallback, b.dropped
                );
            }
            if let Some(c) = &s.criticals {
                println!(
                    "critical values along the axis (refined in f64): {} found",
                    c.len()
                );
            }
            Ok(())
        }
        Command::Fuzz {
            target,
            cases,
            seed,
        } => {
            use huntmap::fuzz::{campaign, Target};
            let targets: Vec<Target> = match target.as_str() {
                "all" => Target::ALL.to_vec(),
                t => match Target::NAMED.iter().find(|x| x.name() == t) {
                    Some(x) => vec![*x],
                    None => {
                        return Err(Error::Request(format!(
                            "--target {t}: expected all, vehicle-file, axis, fixed, map, part or signal"
                        )))
                    }
                },
            };
            // the harness reports panics itself
            std::panic::set_hook(Box::new(|_| {}));
            let mut total = 0;
            for t in targets {
                let start = std::time::Instant::now();
                huntmap::output::check_interrupt()?;
                match campaign(t, cases, seed) {
                    Ok(s) if t == Target::Signal => {
                        total += s.cases;
                        println!(
                            "{:<13} {:>9} cases without a failure ({} stopped by the signal with exit 130 and no output, {} of them before the handler was installed; {} finished first with exit 0 and every output complete) in {:.1} s; slowest case {:.3} s, slowest stop {:.3} s after the signal",
                            t.name(),
                            s.cases,
                            s.accepted,
                            s.before_handler,
                            s.refused,
                            start.elapsed().as_secs_f64(),
                            s.slowest,
                            s.slowest_stop
                        );
                        if !s.slowest_stop_case.is_empty() {
                            println!("slowest stop: {}", s.slowest_stop_case);
                        }
                    }
                    Ok(s) => {
                        total += s.cases;
                        println!(
                            "{:<13} {:>9} cases without a failure ({} accepted, {} refused with an error) in {:.1} s; slowest case {:.3} s",
                            t.name(),
                            s.cases,
                            s.accepted,
                            s.refused,
                            start.elapsed().as_secs_f64(),
                            s.slowest
                        );
                    }
                    Err(f) => {
                        return Err(Error::Numerical(format!(
                            "fuzz target {} case {} (seed {seed}): {}; input: {}",
                            f.target.name(),
                            f.case,
                            f.what,
                            f.input
                        )))
                    }
                }
            }
            huntmap::output::check_interrupt()?;
            println!("{total} cases in all without a failure");
            Ok(())
        }
        Command::Bench {
            vehicle,
            size,
            roots_size,
            boundary_size,
            design,
            kernel_size,
            repeats,
        } => {
            if !(1..=100).contains(&repeats) {
                return Err(Error::Request(format!(
                    "--repeats: must be between 1 and 100, got {repeats}"
                )));
            }
            for (flag, n) in [
                ("--size", size),
                ("--roots-size", roots_size),
                ("--boundary-size", boundary_size),
                ("--kernel-size", kernel_size),
            ] {
                if !(2..=8192).contains(&n) {
                    return Err(Error::Request(format!(
                        "{flag}: must be between 2 and 8192, got {n}"
                    )));
                }
            }
            three_by_three_only(&vehicle, "bench")?;
            let (v, _) = load_vehicle(&vehicle)?;
            huntmap::bench::print_kernels(&v, kernel_size, repeats)?;
            huntmap::bench::print_sign(&v, kernel_size, repeats)?;
            println!(
                "mapping kernel: {size} x {size} speed 5-250 ft/s x eps2 0.01-100 (log), lateral group, kappa = 1, g = 0.5, vehicle {}, {} CPU thread(s)",
                v.name,
                rayon::current_num_threads()
            );
            let runs = [
                ("cpu f64", Backend::Cpu, Precision::F64),
                ("cpu f32", Backend::Cpu, Precision::F32),
                ("gpu f32", Backend::Gpu, Precision::F64),
            ];
            for (name, backend, precision) in runs {
                let s = map_throughput(&v, size, backend, precision)?;
                if backend == Backend::Gpu && !s.backend.starts_with("gpu") {
                    println!("  {name}: no adapter, skipped");
                    continue;
                }
                println!(
                    "  {:<8} {:>12.0} points/s  ({} points in {:.3} s of compute; {}; {} recomputed in f64)",
                    name,
                    s.points as f64 / s.compute_seconds,
                    s.points,
                    s.compute_seconds,
                    s.backend,
                    s.recomputed_points
                );
            }
            let (secs, st) = boundary_time(&v, boundary_size)?;
            println!(
                "boundaries: Fig. 6 plane (speed x eps2, g = 0.5, kappa = 0, lateral) at {boundary_size} x {boundary_size}: trace and refine {:.3} s, grid evaluation excluded ({} vertices: {} Newton, {} bisection, {} dropped)",
                secs, st.vertices, st.newton, st.fallback, st.dropped
            );
            if design {
                let (secs, best) = huntmap::bench::design_time(&v)?;
                println!(
                    "design chart: 1024 x 64 x 512 (eps2 log x g x speed 1-250 ft/s), both groups, kappa = 1, CPU: map, reduce, refine, nominal and robust optima and render in {secs:.1} s (robust optimum, worst case in its box {} ft/s)",
                    best.map_or("stable".to_string(), |s| format!("{s:.2}"))
                );
            }
            let grid = RootsGrid {
                n_speed: roots_size,
                n_eps2: roots_size,
                ..RootsGrid::default()
            };
            println!(
                "f64 reference: characteristic-polynomial roots (Aberth-Ehrlich, Schur fallback, residual check) and mode labels"
            );
            println!(
                "grid: {} x {} speed {}-{} ft/s x eps2 {}-{} (log), lateral group, kappa = {}, g = {}, vehicle {}",
                grid.n_speed, grid.n_eps2, grid.speed_ft_s.0, grid.speed_ft_s.1, grid.eps2.0,
                grid.eps2.1, grid.kappa, grid.g, v.name
            );
            let all = rayon::current_num_threads();
            let mut counts = vec![1];
            if all > 1 {
                counts.push(all);
            }
            for threads in counts {
                let t = roots_throughput(&v, &grid, threads)?;
                println!(
                    "  cpu f64 roots, {} thread(s): {:>10.0} points/s ({} points in {:.3} s, {} residual failures)",
                    t.threads,
                    t.points_per_second(),
                    t.points,
                    t.seconds,
                    t.failures
                );
            }
            Ok(())
        }
    }
}
