//! Command-line definitions: parse into typed options, hand them to the library.

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "huntmap",
    version,
    about = "Linear lateral stability (hunting) of railway vehicles after Wickens (1965)",
    long_about = "Linear lateral stability (hunting) of railway vehicles after Wickens (1965).\n\
        Exact f64 critical speeds beside the paper's closed forms, stability maps over any\n\
        parameters on the GPU or the CPU, refined boundaries, the paper's figures and design\n\
        charts, for the built-in vehicle `wickens1965` or a vehicle file (see vehicles/)."
)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// Show what the graphics stack (Vulkan loader, drivers) prints while huntmap
    /// looks for a GPU; quiet otherwise.
    #[arg(long, global = true)]
    pub verbose: bool,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Exact critical speeds (with the vehicle's damping, kappa = 1 and 0, body and
    /// wheelset modes) and the paper's closed forms, for both mode groups.
    Report {
        /// Vehicle file (TOML), or a built-in vehicle's name (`--vehicle list` names them).
        #[arg(long, default_value = "wickens1965", value_name = "FILE")]
        vehicle: String,
        /// One JSON object on stdout instead of the table.
        #[arg(long)]
        json: bool,
        /// Units speeds and lengths are printed in first: imperial (ft/s) or si (m/s);
        /// the vehicle file's units by default.
        #[arg(long, value_name = "UNITS")]
        units: Option<String>,
    },
    /// Map stability over a grid of one to three parameters: the largest growth rate
    /// as a numpy field, a stability map picture, refined boundaries.
    #[command(
        after_help = "Axes are NAME:START:END:COUNT[:log] with NAME one of speed (ft/s or m/s: the \
vehicle file's units, or --units), eps2, k2 (lbf/ft or N/m; dimensional vehicles only), g, kappa, epsg, alpha, \
eta or c2 (a viscous damper; c2 in lbf s/ft or N s/m, dimensional vehicles only).\n\
Example: huntmap map --x speed:5:250:1024 --y eps2:0.01:100:1024:log --fixed g=0.5 --field fig6.npy --png fig6.png"
    )]
    Map {
        /// Vehicle file (TOML), or a built-in vehicle's name (`--vehicle list` names them).
        #[arg(long, default_value = "wickens1965", value_name = "FILE")]
        vehicle: String,
        /// Mode group(s): lateral, yaw or both.
        #[arg(long, default_value = "both", value_name = "GROUP")]
        group: String,
        /// First axis (numpy's last, columns).
        #[arg(long, value_name = "NAME:START:END:COUNT[:log]")]
        x: String,
        /// Second axis (rows).
        #[arg(long, value_name = "NAME:START:END:COUNT[:log]")]
        y: Option<String>,
        /// Third axis (slices).
        #[arg(long, value_name = "NAME:START:END:COUNT[:log]")]
        z: Option<String>,
        /// A parameter held fixed, NAME=VALUE (repeatable); the vehicle's value otherwise.
        #[arg(long, value_name = "NAME=VALUE")]
        fixed: Vec<String>,
        /// Units of speed, k2 and c2 on axes and fixed values: imperial or si; the
        /// vehicle file's units by default (imperial for the built-in vehicle).
        #[arg(long, value_name = "UNITS")]
        units: Option<String>,
        /// auto (hardware GPU if any, else CPU), gpu (any adapter, software included), cpu.
        #[arg(long, default_value = "auto", value_name = "BACKEND")]
        backend: String,
        /// Precision of the CPU twin: f64 (the truth) or f32 (parity with the shader).
        #[arg(long, default_value = "f64", value_name = "PRECISION")]
        precision: String,
        /// Write the largest growth rate as float32 .npy (a JSON sidecar goes beside it).
        #[arg(long, value_name = "FILE.npy")]
        field: Option<std::path::PathBuf>,
        /// Write a stability map picture (two-axis grids), 1600 x 1200, with axes,
        /// the boundaries, and a legend or colour bar.
        #[arg(long, value_name = "FILE.png")]
        png: Option<std::path::PathBuf>,
        /// Colour of the picture: regions (stable / body / wheelset / both) or
        /// growth (diverging scale of the largest growth rate).
        #[arg(long, default_value = "regions", value_name = "MODE")]
        color: String,
        /// Compute only the I-th of N equal slabs of the grid (1 <= I <= N) and write
        /// it as a part file beside the first output; `huntmap merge` joins the parts.
        #[arg(long, value_name = "I/N")]
        tile: Option<String>,
        /// Write the refined stability boundaries: FILE.csv (one row per vertex) or
        /// FILE.json (polylines with metadata); repeatable.
        #[arg(long, value_name = "FILE.csv|FILE.json")]
        boundary: Vec<std::path::PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Render every figure of the paper for the built-in vehicle as PNG, with its
    /// boundary data as CSV beside it.
    Figures {
        /// Output directory (created if missing).
        #[arg(long, default_value = "maps", value_name = "DIR")]
        out: std::path::PathBuf,
        /// Backend of the maps: auto, gpu or cpu.
        #[arg(long, default_value = "auto", value_name = "BACKEND")]
        backend: String,
        /// No progress bars.
        #[arg(long)]
        quiet: bool,
    },
    /// Design chart: map speed x stiffness x damping, reduce along speed to the
    /// lowest critical speed at each (stiffness, damping), refine it in f64, find
    /// the best design, and compare with the paper's two design routes.
    Design {
        /// Vehicle file (TOML), or a built-in vehicle's name (`--vehicle list` names them).
        #[arg(long, default_value = "wickens1965", value_name = "FILE")]
        vehicle: String,
        /// Stiffness axis (x): eps2 or k2.
        #[arg(long, default_value = "eps2:0.01:100:1024:log", value_name = "AXIS")]
        stiffness: String,
        /// Damping axis (y): g (hysteretic loss factor), or eta or c2 (viscous damper).
        #[arg(long, default_value = "g:0:2:64", value_name = "AXIS")]
        damping: String,
        /// Speed axis, reduced along, in the run's units (0 is singular: the default
        /// starts at 1 ft/s, or 1 m/s for an SI vehicle file).
        #[arg(long, default_value = "speed:1:250:512", value_name = "AXIS")]
        speed: String,
        /// Wheelset-inertia factor.
        #[arg(long, default_value_t = 1.0)]
        kappa: f64,
        /// Mode group(s): lateral, yaw or both.
        #[arg(long, default_value = "both", value_name = "GROUP")]
        group: String,
        /// Units of speed, k2 and c2: imperial or si; the vehicle file's units by
        /// default (imperial for the built-in vehicle).
        #[arg(long, value_name = "UNITS")]
        units: Option<String>,
        /// auto, gpu or cpu.
        #[arg(long, default_value = "auto", value_name = "BACKEND")]
        backend: String,
        /// The design chart.
        #[arg(long, value_name = "FILE.png")]
        png: Option<std::path::PathBuf>,
        /// The reduced field (float32, shape (n_damping, n_stiffness)), JSON sidecar beside it.
        #[arg(long, value_name = "FILE.npy")]
        field: Option<std::path::PathBuf>,
        /// The reduced field as CSV.
        #[arg(long, value_name = "FILE.csv")]
        csv: Option<std::path::PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Join the part files of a run split with --tile into the files a single run
    /// writes (byte for byte).
    Merge {
        /// The part files (FILE.part-I-of-N), in any order.
        #[arg(required = true, value_name = "PART")]
        parts: Vec<std::path::PathBuf>,
    },
    /// Run a fuzzing campaign: random and mutated inputs for the vehicle-file
    /// parser, the axis and --fixed parsers, and map on small random grids; stops
    /// at the first panic, hang, accepted invalid input or unclear error.
    Fuzz {
        /// all, vehicle-file, axis, fixed or map.
        #[arg(long, default_value = "all", value_name = "TARGET")]
        target: String,
        /// Cases per target.
        #[arg(long, default_value_t = 10000, value_name = "N")]
        cases: u64,
        /// Seed of the input generator.
        #[arg(long, default_value_t = 1, value_name = "S")]
        seed: u64,
    },
    /// Measure throughput: the mapping kernel on every available backend and
    /// precision (2048 x 2048 speed x eps2, lateral group, kappa = 1, g = 0.5), the
    /// boundary trace and refinement of the Fig. 6 plane (4096 x 4096), and the f64
    /// reference roots (512 x 512).
    Bench {
        /// Vehicle file (TOML), or a built-in vehicle's name (`--vehicle list` names them).
        #[arg(long, default_value = "wickens1965", value_name = "FILE")]
        vehicle: String,
        /// Grid points along each axis of the mapping benchmark.
        #[arg(long, default_value_t = 2048, value_name = "N")]
        size: usize,
        /// Also time the default design chart end to end (about 20 s).
        #[arg(long)]
        design: bool,
        /// Grid points along each axis of the boundary benchmark.
        #[arg(long, default_value_t = 4096, value_name = "N")]
        boundary_size: usize,
        /// Grid points along each axis of the reference-roots benchmark.
        #[arg(long, default_value_t = 512, value_name = "N")]
        roots_size: usize,
    },
}
