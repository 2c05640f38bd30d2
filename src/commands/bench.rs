//! `huntmap bench`: throughput measurements. The lines of each measurement are
//! printed as it ends (the library prints the kernel comparison itself); the
//! outcome is the last section, the f64 reference roots.

use super::{load_vehicle, three_by_three_only};
use crate::bench::{
    boundary_time, map_throughput, roots_throughput, RootsGrid, Throughput, MAP_RUNS,
};
use crate::cli::BenchArgs;
use crate::map::Backend;
use crate::{Error, Result};
use std::fmt;

/// The f64 reference roots on their grid, at one thread and at all.
pub struct BenchOutcome {
    pub vehicle: String,
    pub grid: RootsGrid,
    pub roots: Vec<Throughput>,
}

pub fn run(args: BenchArgs) -> Result<BenchOutcome> {
    if !(1..=100).contains(&args.repeats) {
        return Err(Error::Request(format!(
            "--repeats: must be between 1 and 100, got {}",
            args.repeats
        )));
    }
    for (flag, n) in [
        ("--size", args.size),
        ("--roots-size", args.roots_size),
        ("--boundary-size", args.boundary_size),
        ("--kernel-size", args.kernel_size),
    ] {
        if !(2..=8192).contains(&n) {
            return Err(Error::Request(format!(
                "{flag}: must be between 2 and 8192, got {n}"
            )));
        }
    }
    if let Some(n) = args.general {
        if !(2..=4096).contains(&n) {
            return Err(Error::Request(format!(
                "--general: must be between 2 and 4096, got {n}"
            )));
        }
    }
    three_by_three_only(&args.vehicle, "bench")?;
    let (v, _) = load_vehicle(&args.vehicle)?;
    crate::bench::print_kernels(&v, args.kernel_size, args.repeats)?;
    crate::bench::print_sign(&v, args.kernel_size, args.repeats)?;
    let size = args.size;
    println!(
        "mapping kernel: {size} x {size} speed 5-250 ft/s x eps2 0.01-100 (log), lateral group, kappa = 1, g = 0.5, vehicle {}, {} CPU thread(s)",
        v.name,
        rayon::current_num_threads()
    );
    for (name, backend, precision) in MAP_RUNS {
        if backend == Backend::Gpu {
            // the compact and the full output, best and median of --repeats runs
            match crate::bench::gpu_lines(&v, size, args.repeats)? {
                None => println!("  {name}: no adapter, skipped"),
                Some(lines) => {
                    for l in lines {
                        println!("  {}", l.text());
                    }
                }
            }
            continue;
        }
        let s = map_throughput(&v, size, backend, precision)?;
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
    let n = args.boundary_size;
    let (secs, st) = boundary_time(&v, n)?;
    println!(
        "boundaries: Fig. 6 plane (speed x eps2, g = 0.5, kappa = 0, lateral) at {n} x {n}: trace and refine {:.3} s, grid evaluation excluded ({} vertices: {} Newton, {} bisection, {} dropped)",
        secs, st.vertices, st.newton, st.fallback, st.dropped
    );
    if args.design {
        let lines = crate::bench::design_reductions(&v, args.repeats)?;
        let volume = 1024u64 * 64 * 512;
        println!(
            "design reduction along speed: 1024 x 64 x 512, both groups, kappa = 1, CPU f64, {} thread(s), min / median of {} (the same cells both ways; checked):",
            rayon::current_num_threads(),
            args.repeats.max(1)
        );
        for l in &lines {
            let (w, c) = (
                crate::bench::min_median(&l.wall),
                crate::bench::min_median(&l.cpu),
            );
            println!(
                "  {:<27} {:6.2} / {:6.2} s wall, {:6.2} / {:6.2} CPU s ({:.1} % of the points)",
                l.name,
                w.0,
                w.1,
                c.0,
                c.1,
                100.0 * l.points as f64 / volume as f64
            );
        }
        let ratio =
            crate::bench::min_median(&lines[0].cpu).0 / crate::bench::min_median(&lines[1].cpu).0;
        println!("  sign first: x{ratio:.2} per CPU-second (min against min)");
        let (secs, best) = crate::bench::design_time(&v)?;
        println!(
            "design chart: 1024 x 64 x 512 (eps2 log x g x speed 1-250 ft/s), both groups, kappa = 1, CPU: map, reduce, refine, nominal and robust optima and render in {secs:.1} s (robust optimum, worst case in its box {} ft/s)",
            best.map_or("stable".to_string(), |s| format!("{s:.2}"))
        );
    }
    if let Some(n) = args.general {
        println!(
            "general kernel: vehicle bogie-vehicle (14 degrees of freedom, 28 states), {n} x {n} grid, {} repeat(s), {} CPU thread(s)",
            args.repeats,
            rayon::current_num_threads()
        );
        for r in crate::general::bench::general_throughput(n, args.repeats)? {
            println!("  {}", r.line());
        }
        let r = crate::general::bench::sign_throughput(n, args.repeats)?;
        println!("  {}", r.line());
    }
    let grid = RootsGrid {
        n_speed: args.roots_size,
        n_eps2: args.roots_size,
        ..RootsGrid::default()
    };
    let all = rayon::current_num_threads();
    let mut counts = vec![1];
    if all > 1 {
        counts.push(all);
    }
    let roots = counts
        .into_iter()
        .map(|threads| roots_throughput(&v, &grid, threads))
        .collect::<Result<Vec<_>>>()?;
    Ok(BenchOutcome {
        vehicle: v.name.clone(),
        grid,
        roots,
    })
}

impl fmt::Display for BenchOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let g = &self.grid;
        writeln!(
            f,
            "f64 reference: characteristic-polynomial roots (Aberth-Ehrlich, Schur fallback, residual check) and mode labels"
        )?;
        writeln!(
            f,
            "grid: {} x {} speed {}-{} ft/s x eps2 {}-{} (log), lateral group, kappa = {}, g = {}, vehicle {}",
            g.n_speed, g.n_eps2, g.speed_ft_s.0, g.speed_ft_s.1, g.eps2.0, g.eps2.1, g.kappa, g.g, self.vehicle
        )?;
        for t in &self.roots {
            writeln!(
                f,
                "  cpu f64 roots, {} thread(s): {:>10.0} points/s ({} points in {:.3} s, {} residual failures)",
                t.threads,
                t.points_per_second(),
                t.points,
                t.seconds,
                t.failures
            )?;
        }
        Ok(())
    }
}
