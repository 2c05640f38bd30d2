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
        /// Speed range searched for a vehicle of members and elements ([[wheelset]]
        /// files and the built-in wickens1965-general, restrained-wheelset,
        /// two-axle-wagon, bogie, bogie-vehicle), in m/s, with the number of
        /// log-spaced samples (default 0.1:500:2000).
        #[arg(long, value_name = "START:END[:SAMPLES]")]
        speed: Option<String>,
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
        /// Layers of --field, comma-separated, of the least stable mode over the groups:
        /// growth (non-dimensional), growth_per_s (1/s), frequency (Hz), damping
        /// (damping ratio, %), label (0 other, 1 body, 2 wheelset), group (0 lateral,
        /// 1 yaw). The field gains a last axis, one entry per layer in this order.
        #[arg(long, value_name = "LAYER,...")]
        layers: Option<String>,
        /// Write a stability map picture (two-axis grids), 1600 x 1200, with axes,
        /// the boundaries, and a legend or colour bar.
        #[arg(long, value_name = "FILE.png")]
        png: Option<std::path::PathBuf>,
        /// Colour of the picture: regions (stable / body / wheelset / both) or
        /// growth (diverging scale of the largest growth rate).
        #[arg(long, default_value = "regions", value_name = "MODE")]
        color: String,
        /// Write the same picture as SVG (vector lines, text as glyph outlines of the
        /// embedded font, the regions as an embedded image).
        #[arg(long, value_name = "FILE.svg")]
        svg: Option<std::path::PathBuf>,
        /// Unit of speed axes on the picture: native (the run's ft/s or m/s) or km/h.
        #[arg(long, default_value = "native", value_name = "UNIT")]
        speed_unit: String,
        /// Compute only the I-th of N equal slabs of the grid (1 <= I <= N) and write
        /// it as a part file beside the first output; `huntmap merge` joins the parts.
        #[arg(long, value_name = "I/N")]
        tile: Option<String>,
        /// Write the refined stability boundaries: FILE.csv (one row per vertex) or
        /// FILE.json (polylines with metadata); repeatable. On a one-axis grid: the
        /// critical values along the axis (refined in f64, with frequency, mode and
        /// onset direction), one row each.
        #[arg(long, value_name = "FILE.csv|FILE.json")]
        boundary: Vec<std::path::PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Eigenvalues against speed for any vehicle: frequency (Hz), growth rate (1/s)
    /// and damping ratio (%) of every physical mode, with its body/wheelset label,
    /// as CSV/JSON and a root-locus picture.
    #[command(
        after_help = "Example: huntmap locus --vehicle vehicles/wickens1965-si.toml --speed 1:60:400 --csv locus.csv --png locus.png"
    )]
    Locus {
        /// Vehicle file (TOML), or the name of the built-in vehicle; its own g,
        /// kappa and damper are used.
        #[arg(long, default_value = "wickens1965", value_name = "FILE")]
        vehicle: String,
        /// Speed range START:END:COUNT[:log] in the run's units (ft/s or m/s).
        #[arg(long, value_name = "START:END:COUNT[:log]")]
        speed: String,
        /// Mode group(s): lateral, yaw or both.
        #[arg(long, default_value = "both", value_name = "GROUP")]
        group: String,
        /// Units of speed: imperial (ft/s) or si (m/s); the vehicle file's by default.
        #[arg(long, value_name = "UNITS")]
        units: Option<String>,
        /// One row per mode and speed, with units in the column names.
        #[arg(long, value_name = "FILE.csv")]
        csv: Option<std::path::PathBuf>,
        /// The same records with metadata (vehicle, units, columns).
        #[arg(long, value_name = "FILE.json")]
        json: Option<std::path::PathBuf>,
        /// Root locus, frequency and damping ratio against speed (4200 x 1300).
        #[arg(long, value_name = "FILE.png")]
        png: Option<std::path::PathBuf>,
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
    /// lowest critical speed (or damping-margin speed) at each (stiffness, damping),
    /// refine it in f64, find the best nominal and the best robust design (over a
    /// tolerance box), and compare with the paper's two design routes.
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
        /// The design chart as SVG (vector; text as outlines of the embedded font).
        #[arg(long, value_name = "FILE.svg")]
        svg: Option<std::path::PathBuf>,
        /// The reduced field (float32, shape (n_damping, n_stiffness)), JSON sidecar beside it.
        #[arg(long, value_name = "FILE.npy")]
        field: Option<std::path::PathBuf>,
        /// The reduced field as CSV.
        #[arg(long, value_name = "FILE.csv")]
        csv: Option<std::path::PathBuf>,
        /// Damping margin: chart the lowest speed at which any mode's damping ratio
        /// -Re s/|s| falls below PCT per cent (0: the critical speed).
        #[arg(long, default_value_t = 0.0, value_name = "PCT")]
        min_damping: f64,
        /// Tolerance of each design axis in per cent, for the robust optimum: PCT
        /// for both, or STIFFNESS_PCT,DAMPING_PCT.
        #[arg(long, default_value = "5", value_name = "PCT")]
        tolerance: String,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// Design axis x of a vehicle of members and elements (instead of --stiffness):
        /// NAME.KEY:START:END:COUNT[:log] of members or elements, `*` in NAME for several.
        #[arg(long, value_name = "AXIS")]
        x: Option<String>,
        /// Design axis y of a vehicle of members and elements (instead of --damping).
        #[arg(long, value_name = "AXIS")]
        y: Option<String>,
        /// A property of a vehicle of members and elements held fixed, NAME.KEY=VALUE (repeatable).
        #[arg(long, value_name = "NAME=VALUE")]
        fixed: Vec<String>,
    },
    /// Join the part files of a run split with --tile into the files a single run
    /// writes (byte for byte).
    Merge {
        /// The part files (FILE.part-I-of-N), in any order.
        #[arg(required = true, value_name = "PART")]
        parts: Vec<std::path::PathBuf>,
        /// Directory for the merged outputs (default: the first part's); they keep
        /// the file names the split run was given.
        #[arg(long, value_name = "DIR")]
        dir: Option<std::path::PathBuf>,
    },
    /// Run a fuzzing campaign: random and mutated inputs for the vehicle-file
    /// parser, the axis and --fixed parsers, map on small random grids, and merge
    /// on mutated part files; stops
    /// at the first panic, hang, accepted invalid input or unclear error.
    /// `--target signal` runs this binary (map, merge, design, figures) and sends it
    /// SIGINT, SIGTERM or SIGHUP after a random delay: exit 130 and no output,
    /// or exit 0 and every output complete, no temporary left.
    Fuzz {
        /// all (the in-process targets), vehicle-file, axis, fixed, map, part, or
        /// signal (a process per case, so not in all; up to about 8 s a case).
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
        /// Grid points along each axis of the field-kernel comparison (scalar twin
        /// against the SIMD lanes, f64 and f32).
        #[arg(long, default_value_t = 1024, value_name = "N")]
        kernel_size: usize,
        /// Timed runs of each kernel line (best and median are printed).
        #[arg(long, default_value_t = 5, value_name = "N")]
        repeats: usize,
    },
}
