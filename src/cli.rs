//! Command-line definitions: parse into typed options, hand them to the library.

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "huntmap",
    version,
    about = "Linear lateral stability (hunting) of railway vehicles after Wickens (1965)",
    long_about = "Linear lateral stability (hunting) of railway vehicles after Wickens (1965).\n\
        Exact f64 critical speeds beside the paper's closed forms, for the built-in\n\
        vehicle `wickens1965` or a vehicle file (see vehicles/ for examples)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Exact critical speeds (g = 0, kappa = 1 and 0, body and wheelset modes) and the
    /// paper's closed forms, for both mode groups.
    Report {
        /// Vehicle file (TOML), or the name of the built-in vehicle.
        #[arg(long, default_value = "wickens1965", value_name = "FILE")]
        vehicle: String,
        /// One JSON object on stdout instead of the table.
        #[arg(long)]
        json: bool,
    },
    /// Measure throughput: f64 characteristic-polynomial roots per second (lateral
    /// group, kappa = 1, g = 0.5, 512 x 512 speed x eps2 grid).
    Bench {
        /// Vehicle file (TOML), or the name of the built-in vehicle.
        #[arg(long, default_value = "wickens1965", value_name = "FILE")]
        vehicle: String,
        /// Grid points along each axis.
        #[arg(long, default_value_t = 512, value_name = "N")]
        size: usize,
    },
}
