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
    // a closed pipe (huntmap ... | head) ends the process quietly, as it does
    // for other command-line tools, instead of a panic in println!
    #[cfg(unix)]
    // SAFETY: restoring the default disposition of SIGPIPE before any thread starts.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    huntmap::output::install_interrupt_handler();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(Error::Interrupted) => {
            eprintln!("huntmap: {}", Error::Interrupted);
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("huntmap: error: {e}");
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

fn run(command: Command) -> Result<()> {
    match command {
        Command::Report { vehicle, json } => {
            let v = vehicle::load(&vehicle)?;
            let r = report::report(&v)?;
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
            png,
            color,
            boundary,
            tile,
            quiet,
        } => {
            let slab = tile.as_deref().map(huntmap::slab::parse_tile).transpose()?;
            let color = match color.as_str() {
                "regions" => figures::ColorMode::Regions,
                "growth" => figures::ColorMode::Growth,
                other => {
                    return Err(Error::Request(format!(
                        "--color {other}: expected regions or growth"
                    )))
                }
            };
            let v = vehicle::load(&vehicle)?;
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
            let units = parse_units(&units)?;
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
                println!(
                    "field: {} (float32, shape ({})), sidecar {}",
                    f.display(),
                    shape.join(", "),
                    huntmap::output::sidecar_path(f).display()
                );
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
            for f in figures::all_figures(&v, &opts)? {
                huntmap::output::check_interrupt()?;
                let png = out.join(format!("{}.png", f.stem));
                let csv = out.join(format!("{}.csv", f.stem));
                huntmap::output::write_atomic(&png, &f.png)?;
                huntmap::output::write_atomic(&csv, f.csv.as_bytes())?;
                println!("{}: {}", png.display(), f.about);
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
            field,
            csv,
            quiet,
        } => {
            use huntmap::design::{design, optimum, paper_routes, write_outputs, DesignRequest};
            let start = std::time::Instant::now();
            let req = DesignRequest {
                vehicle: vehicle::load(&vehicle)?,
                stiffness: Axis::parse(&stiffness, "--stiffness")?,
                damping: Axis::parse(&damping, "--damping")?,
                speed: Axis::parse(&speed, "--speed")?,
                kappa,
                groups: parse_groups(&group)?,
                units: parse_units(&units)?,
                options: MapOptions {
                    backend: parse_backend(&backend)?,
                    quiet,
                    ..MapOptions::default()
                },
            };
            for (p, flag) in [(&png, "--png"), (&field, "--field"), (&csv, "--csv")] {
                if let Some(p) = p {
                    huntmap::output::check_output_path(p, flag)?;
                }
            }
            let d = design(&req)?;
            let opt = optimum(&req, &d)?;
            write_outputs(
                &req,
                &d,
                &opt,
                png.as_deref(),
                field.as_deref(),
                csv.as_deref(),
            )?;
            let stable = d.cells.iter().filter(|c| c.speed_ft_s.is_none()).count();
            println!(
                "design volume {} x {} x {} (stiffness x damping x speed): mapped in {:.1} s, {} cells refined along speed in {:.1} s ({} kept at the grid estimate), {} stable over the whole range; {:.1} s in all",
                d.nx,
                d.ny,
                d.grid.nz(),
                d.seconds_map,
                d.cells.len(),
                d.seconds_refine,
                d.unrefined,
                stable,
                start.elapsed().as_secs_f64()
            );
            match opt.speed_ft_s {
                Some(s) => println!(
                    "optimum in the bounds: {} = {:.6}, {} = {:.4}: lowest critical speed {:.2} ft/s, limited by {}",
                    req.stiffness.quantity.name(),
                    req.stiffness.quantity.from_model(opt.eps2, &req.vehicle, req.units),
                    req.damping.quantity.name(),
                    req.damping.quantity.from_model(opt.g, &req.vehicle, req.units),
                    s,
                    opt.governing.name()
                ),
                None => println!(
                    "optimum in the bounds: {} = {:.6}, {} = {:.4} is stable over the whole speed range",
                    req.stiffness.quantity.name(),
                    req.stiffness.quantity.from_model(opt.eps2, &req.vehicle, req.units),
                    req.damping.quantity.name(),
                    req.damping.quantity.from_model(opt.g, &req.vehicle, req.units)
                ),
            }
            let (g, at) = huntmap::design::margin(&req, &opt)?;
            println!(
                "largest growth rate below it: {g:.3e} (non-dimensional) at {at:.1} ft/s{}",
                if g > -1e-4 {
                    ": the optimum sits on the edge of a closing window of instability there; a design a little away from it may lose it"
                } else {
                    ""
                }
            );
            print!("{}", paper_routes(&req.vehicle));
            Ok(())
        }
        Command::Merge { parts } => {
            let s = huntmap::map::merge(&parts)?;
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
                t => match Target::ALL.iter().find(|x| x.name() == t) {
                    Some(x) => vec![*x],
                    None => {
                        return Err(Error::Request(format!(
                            "--target {t}: expected all, vehicle-file, axis, fixed or map"
                        )))
                    }
                },
            };
            // the harness reports panics itself
            std::panic::set_hook(Box::new(|_| {}));
            let mut total = 0;
            for t in targets {
                let start = std::time::Instant::now();
                match campaign(t, cases, seed) {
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
            let v = vehicle::load(&vehicle)?;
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
                    "design chart: 1024 x 64 x 512 (eps2 log x g x speed 1-250 ft/s), both groups, kappa = 1, CPU: map, reduce, refine, optimum and render in {secs:.1} s (optimum {} ft/s)",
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
