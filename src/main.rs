use clap::Parser;
use huntmap::bench::{roots_throughput, RootsGrid};
use huntmap::{report, vehicle, Error, Result};
use std::process::ExitCode;

mod cli;
use cli::{Cli, Command};

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("huntmap: error: {e}");
            ExitCode::FAILURE
        }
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
        Command::Bench { vehicle, size } => {
            if !(2..=8192).contains(&size) {
                return Err(Error::Request(format!(
                    "--size: must be between 2 and 8192, got {size}"
                )));
            }
            let v = vehicle::load(&vehicle)?;
            let grid = RootsGrid {
                n_speed: size,
                n_eps2: size,
                ..RootsGrid::default()
            };
            println!(
                "f64 characteristic-polynomial roots (Aberth-Ehrlich, Schur fallback, residual check) and mode labels"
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
