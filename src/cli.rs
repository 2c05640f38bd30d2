//! Command-line definitions: parse into typed options, hand them to the library.

use crate::figures::{ColorMode, SpeedUnit};
use crate::fuzz::Target;
use crate::map::{Backend, Precision};
use crate::model::{Group, Units};
use clap::{Args, Parser, Subcommand, ValueEnum};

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
    Report(ReportArgs),
    /// Map stability over a grid of one to three parameters: the largest growth rate
    /// as a numpy field, a stability map picture, refined boundaries.
    #[command(
        after_help = "Axes are NAME:START:END:COUNT[:log] with NAME one of speed (ft/s or m/s: the \
vehicle file's units, or --units), eps2, k2 (lbf/ft or N/m; dimensional vehicles only), g, kappa, epsg, alpha, \
eta or c2 (a viscous damper; c2 in lbf s/ft or N s/m, dimensional vehicles only).\n\
Example: huntmap map --x speed:5:250:1024 --y eps2:0.01:100:1024:log --fixed g=0.5 --field fig6.npy --png fig6.png"
    )]
    Map(MapArgs),
    /// Eigenvalues against speed for a vehicle of the 3 x 3 model (the paper's, or
    /// a file of it) or of members and elements: frequency (Hz), growth rate
    /// (1/s) and damping ratio (%) of every physical mode, with its body/wheelset
    /// label, as CSV/JSON and a root-locus picture.
    #[command(
        after_help = "Example: huntmap locus --vehicle vehicles/wickens1965-si.toml --speed 1:60:400 --csv locus.csv --png locus.png"
    )]
    Locus(LocusArgs),
    /// Render every figure of the paper for the built-in vehicle as PNG and SVG,
    /// with its boundary data as CSV beside it.
    Figures(FiguresArgs),
    /// Design chart: map speed x stiffness x damping, reduce along speed to the
    /// lowest critical speed (or damping-margin speed) at each (stiffness, damping),
    /// refine it in f64, find the best nominal and the best robust design (over a
    /// tolerance box), and compare with the paper's two design routes.
    Design(DesignArgs),
    /// Join the part files of a run split with --tile into the files a single run
    /// writes (byte for byte).
    Merge(MergeArgs),
    /// Run a fuzzing campaign: random and mutated inputs for the vehicle-file
    /// parser, the axis and --fixed parsers, map on small random grids, and merge
    /// on mutated part files; stops
    /// at the first panic, hang, accepted invalid input or unclear error.
    /// `--target signal` runs this binary (map, merge, design, figures) and sends it
    /// SIGINT, SIGTERM or SIGHUP after a random delay: exit 130 and no output,
    /// or exit 0 and every output complete, no temporary left.
    Fuzz(FuzzArgs),
    /// Measure throughput: the mapping kernel on every available backend and
    /// precision (2048 x 2048 speed x eps2, lateral group, kappa = 1, g = 0.5), the
    /// boundary trace and refinement of the Fig. 6 plane (4096 x 4096), and the f64
    /// reference roots (512 x 512).
    Bench(BenchArgs),
}

#[derive(Debug, Args)]
pub struct ReportArgs {
    /// Vehicle file (TOML), or a built-in vehicle's name (`--vehicle list` names them).
    #[arg(long, default_value = "wickens1965", value_name = "FILE")]
    pub vehicle: String,
    /// One JSON object on stdout instead of the table.
    #[arg(long)]
    pub json: bool,
    /// Units speeds and lengths are printed in first: imperial (ft/s) or si (m/s);
    /// the vehicle file's units by default.
    #[arg(long, value_name = "UNITS")]
    pub units: Option<UnitsArg>,
    /// Speed range searched for a vehicle of members and elements ([[wheelset]]
    /// files and the built-in wickens1965-general, restrained-wheelset,
    /// two-axle-wagon, bogie, cooperrider-bogie, bogie-vehicle,
    /// cooperrider-vehicle), in the run's units (`--units`, else the file's: ft/s
    /// or m/s, as `locus --speed` and `map --x speed:...` take them), with the
    /// number of log-spaced samples (default 0.1-500 m/s, 2000 samples).
    #[arg(long, value_name = "START:END[:SAMPLES]")]
    pub speed: Option<String>,
}

#[derive(Debug, Args)]
pub struct MapArgs {
    /// Vehicle file (TOML), or a built-in vehicle's name (`--vehicle list` names them).
    #[arg(long, default_value = "wickens1965", value_name = "FILE")]
    pub vehicle: String,
    /// Mode group(s) of the 3 x 3 model: lateral, yaw or both [default: both]; a
    /// vehicle of members has one set of modes and refuses it.
    #[arg(long, value_name = "GROUP")]
    pub group: Option<GroupArg>,
    /// First axis (numpy's last, columns).
    #[arg(long, value_name = "NAME:START:END:COUNT[:log]")]
    pub x: String,
    /// Second axis (rows).
    #[arg(long, value_name = "NAME:START:END:COUNT[:log]")]
    pub y: Option<String>,
    /// Third axis (slices).
    #[arg(long, value_name = "NAME:START:END:COUNT[:log]")]
    pub z: Option<String>,
    /// A parameter held fixed, NAME=VALUE (repeatable); the vehicle's value otherwise.
    #[arg(long, value_name = "NAME=VALUE")]
    pub fixed: Vec<String>,
    /// Units of speed, k2 and c2 on axes and fixed values: imperial or si; the
    /// vehicle file's units by default (imperial for the built-in vehicle).
    #[arg(long, value_name = "UNITS")]
    pub units: Option<UnitsArg>,
    /// auto (hardware GPU if any, else CPU), gpu (any adapter, software included), cpu.
    #[arg(long, default_value = "auto", value_name = "BACKEND")]
    pub backend: BackendArg,
    /// Precision of the kernel: f64 (the truth; on the GPU the shader's f64
    /// build where the adapter has SHADER_F64, else the f32 shader) or f32 (parity
    /// with the f32 shader, which the GPU then runs). Vehicles of members and
    /// elements: the general kernel's on the CPU (the GPU runs it in f32), with
    /// points near a boundary recomputed in f64 either way.
    #[arg(long, default_value = "f64", value_name = "PRECISION")]
    pub precision: PrecisionArg,
    /// Write the largest growth rate as float32 .npy (a JSON sidecar goes beside it):
    /// non-dimensional (time scaled by l/V0, as the paper's s) for the paper's model,
    /// 1/s for a vehicle of members and elements.
    #[arg(long, value_name = "FILE.npy")]
    pub field: Option<std::path::PathBuf>,
    /// Layers of --field, comma-separated, of the least stable mode over the groups:
    /// growth (non-dimensional), growth_per_s (1/s), frequency (Hz), damping
    /// (damping ratio, %), label (0 other, 1 body, 2 wheelset), group (0 lateral,
    /// 1 yaw). The field gains a last axis, one entry per layer in this order.
    #[arg(long, value_name = "LAYER,...")]
    pub layers: Option<String>,
    /// Write a stability map picture (two-axis grids), 1600 x 1200, with axes,
    /// the boundaries, and a legend or colour bar.
    #[arg(long, value_name = "FILE.png")]
    pub png: Option<std::path::PathBuf>,
    /// Colour of the picture (--png, --svg): regions (stable / body / wheelset /
    /// both) or growth (diverging scale of the largest growth rate).
    #[arg(long, default_value = "regions", value_name = "MODE")]
    pub color: ColorArg,
    /// Write the same picture as SVG (vector lines, text as glyph outlines of the
    /// embedded font, the regions as an embedded image).
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<std::path::PathBuf>,
    /// Unit of speed axes on the picture (--png, --svg; the field, its sidecar and
    /// the boundaries keep the run's unit): native (the run's ft/s or m/s) or km/h.
    // the values are in the sentence: listed again with their help, they would
    // turn the whole of `map --help` into the long layout
    #[arg(
        long,
        default_value = "native",
        value_name = "UNIT",
        hide_possible_values = true
    )]
    pub speed_unit: SpeedUnitArg,
    /// Compute only the I-th of N equal slabs of the grid (1 <= I <= N) and write
    /// it as a part file beside the first output; `huntmap merge` joins the parts.
    #[arg(long, value_name = "I/N")]
    pub tile: Option<String>,
    /// Write the refined stability boundaries: FILE.csv (one row per vertex) or
    /// FILE.json (polylines with metadata); repeatable. On a one-axis grid: the
    /// critical values along the axis (refined in f64, with frequency, mode and
    /// onset direction), one row each.
    #[arg(long, value_name = "FILE.csv|FILE.json")]
    pub boundary: Vec<std::path::PathBuf>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, Args)]
pub struct LocusArgs {
    /// Vehicle file (TOML), or the name of a built-in vehicle (the 3 x 3 model's
    /// or one of members and elements; `--vehicle list` names them); the 3 x 3
    /// model's own g, kappa and damper are used.
    #[arg(long, default_value = "wickens1965", value_name = "FILE")]
    pub vehicle: String,
    /// Speed range START:END:COUNT[:log] in the run's units (ft/s or m/s).
    #[arg(long, value_name = "START:END:COUNT[:log]")]
    pub speed: String,
    /// Mode group(s) of the 3 x 3 model: lateral, yaw or both (the default); a
    /// vehicle of members has one set of modes, every physical eigenvalue, and
    /// refuses it.
    #[arg(long, value_name = "GROUP")]
    pub group: Option<GroupArg>,
    /// Units of speed: imperial (ft/s) or si (m/s); the vehicle file's by default.
    #[arg(long, value_name = "UNITS")]
    pub units: Option<UnitsArg>,
    /// One row per mode and speed, with units in the column names.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<std::path::PathBuf>,
    /// The same records with metadata (vehicle, units, columns).
    #[arg(long, value_name = "FILE.json")]
    pub json: Option<std::path::PathBuf>,
    /// Root locus, frequency and damping ratio against speed (4200 x 1300).
    #[arg(long, value_name = "FILE.png")]
    pub png: Option<std::path::PathBuf>,
}

#[derive(Debug, Args)]
pub struct FiguresArgs {
    /// Output directory (created if missing).
    #[arg(long, default_value = "maps", value_name = "DIR")]
    pub out: std::path::PathBuf,
    /// Backend of the maps: auto, gpu or cpu.
    #[arg(long, default_value = "auto", value_name = "BACKEND")]
    pub backend: BackendArg,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
}

#[derive(Debug, Args)]
// `--kappa -1` is a (refused) value, not an unknown flag `-1`
#[command(allow_negative_numbers = true)]
pub struct DesignArgs {
    /// Vehicle file (TOML), or a built-in vehicle's name (`--vehicle list` names them).
    #[arg(long, default_value = "wickens1965", value_name = "FILE")]
    pub vehicle: String,
    /// Stiffness axis (x): eps2 or k2 [default: eps2:0.01:100:1024:log]. The 3 x 3
    /// model's (a vehicle of members takes --x and --y).
    #[arg(long, value_name = "AXIS")]
    pub stiffness: Option<String>,
    /// Damping axis (y): g (hysteretic loss factor), or eta or c2 (viscous damper)
    /// [default: g:0:2:64]. The 3 x 3 model's.
    #[arg(long, value_name = "AXIS")]
    pub damping: Option<String>,
    /// Speed axis, reduced along, in the run's units (0 is singular: the default
    /// starts at 1 ft/s, or 1 m/s for an SI vehicle file); START:END:COUNT[:log]
    /// as for locus, or with the axis's `speed:` prefix.
    #[arg(long, default_value = "speed:1:250:512", value_name = "AXIS")]
    pub speed: String,
    /// Wheelset-inertia factor [default: 1]. The 3 x 3 model's.
    #[arg(long)]
    pub kappa: Option<f64>,
    /// Mode group(s): lateral, yaw or both [default: both]. The 3 x 3 model's.
    #[arg(long, value_name = "GROUP")]
    pub group: Option<GroupArg>,
    /// Units of speed, k2 and c2: imperial or si; the vehicle file's units by
    /// default (imperial for the built-in vehicle).
    #[arg(long, value_name = "UNITS")]
    pub units: Option<UnitsArg>,
    /// auto, gpu or cpu.
    #[arg(long, default_value = "auto", value_name = "BACKEND")]
    pub backend: BackendArg,
    /// The design chart.
    #[arg(long, value_name = "FILE.png")]
    pub png: Option<std::path::PathBuf>,
    /// The design chart as SVG (vector; text as outlines of the embedded font).
    #[arg(long, value_name = "FILE.svg")]
    pub svg: Option<std::path::PathBuf>,
    /// The reduced field (float32, shape (n_damping, n_stiffness)), JSON sidecar beside it.
    #[arg(long, value_name = "FILE.npy")]
    pub field: Option<std::path::PathBuf>,
    /// The reduced field as CSV.
    #[arg(long, value_name = "FILE.csv")]
    pub csv: Option<std::path::PathBuf>,
    /// Damping margin: chart the lowest speed at which any mode's damping ratio
    /// -Re s/|s| falls below PCT per cent (0: the critical speed).
    #[arg(long, default_value_t = 0.0, value_name = "PCT")]
    pub min_damping: f64,
    /// Tolerance of each design axis in per cent, for the robust optimum: PCT
    /// for both, or STIFFNESS_PCT,DAMPING_PCT.
    #[arg(long, default_value = "5", value_name = "PCT")]
    pub tolerance: String,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Design axis x of a vehicle of members and elements (instead of --stiffness):
    /// NAME.KEY:START:END:COUNT[:log] of members or elements, `*` in NAME for several.
    #[arg(long, value_name = "AXIS")]
    pub x: Option<String>,
    /// Design axis y of a vehicle of members and elements (instead of --damping).
    #[arg(long, value_name = "AXIS")]
    pub y: Option<String>,
    /// A property of a vehicle of members and elements held fixed, NAME.KEY=VALUE (repeatable).
    #[arg(long, value_name = "NAME=VALUE")]
    pub fixed: Vec<String>,
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The part files (FILE.part-I-of-N), in any order.
    #[arg(required = true, value_name = "PART")]
    pub parts: Vec<std::path::PathBuf>,
    /// Directory for the merged outputs (default: the first part's); they keep
    /// the file names the split run was given.
    #[arg(long, value_name = "DIR")]
    pub dir: Option<std::path::PathBuf>,
}

#[derive(Debug, Args)]
pub struct FuzzArgs {
    /// all (the in-process targets), vehicle-file, axis, fixed, map, part, or
    /// signal (a process per case, so not in all; up to about 8 s a case).
    #[arg(long, default_value = "all", value_name = "TARGET")]
    pub target: TargetArg,
    /// Cases per target.
    #[arg(long, default_value_t = 10000, value_name = "N")]
    pub cases: u64,
    /// Seed of the input generator.
    #[arg(long, default_value_t = 1, value_name = "S")]
    pub seed: u64,
}

#[derive(Debug, Args)]
pub struct BenchArgs {
    /// Vehicle file (TOML), or a built-in vehicle's name (`--vehicle list` names them).
    #[arg(long, default_value = "wickens1965", value_name = "FILE")]
    pub vehicle: String,
    /// Grid points along each axis of the mapping benchmark (2-8192).
    #[arg(long, default_value_t = 2048, value_name = "N")]
    pub size: usize,
    /// Also time the default design chart: its reduction along speed both ways (the whole volume mapped, the sign first), then end to end.
    #[arg(long)]
    pub design: bool,
    /// Also measure the general kernel (f64 reference, CPU f64 and f32, GPU) on
    /// the 14-degree-of-freedom bogie vehicle, on an N x N grid of speed x primary
    /// longitudinal stiffness, N 2-4096 (compare: bench/numpy_general.py --size N).
    #[arg(long, value_name = "N")]
    pub general: Option<usize>,
    /// Grid points along each axis of the boundary benchmark (2-8192).
    #[arg(long, default_value_t = 4096, value_name = "N")]
    pub boundary_size: usize,
    /// Grid points along each axis of the reference-roots benchmark (2-8192).
    #[arg(long, default_value_t = 512, value_name = "N")]
    pub roots_size: usize,
    /// Grid points along each axis of the field-kernel comparison (scalar twin
    /// against the SIMD lanes, f64 and f32; 2-8192).
    #[arg(long, default_value_t = 1024, value_name = "N")]
    pub kernel_size: usize,
    /// Timed runs of each kernel line, 1-100 (best and median are printed).
    #[arg(long, default_value_t = 5, value_name = "N")]
    pub repeats: usize,
}

// ---- enumerated flags: clap lists their values in --help and refuses others;
// each converts into the library's type. No doc comments on the variants but
// where the value needs its meaning in the error (`expected native (...) or km/h`).

/// `--units`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum UnitsArg {
    Imperial,
    #[value(alias = "SI")]
    Si,
}

impl From<UnitsArg> for Units {
    fn from(u: UnitsArg) -> Units {
        match u {
            UnitsArg::Imperial => Units::Imperial,
            UnitsArg::Si => Units::Si,
        }
    }
}

/// `--group`: one mode group or both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GroupArg {
    Lateral,
    Yaw,
    Both,
}

impl GroupArg {
    /// The groups, lateral first.
    pub fn groups(self) -> Vec<Group> {
        match self {
            GroupArg::Lateral => vec![Group::Lateral],
            GroupArg::Yaw => vec![Group::Yaw],
            GroupArg::Both => vec![Group::Lateral, Group::Yaw],
        }
    }
}

/// `--backend`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum BackendArg {
    Auto,
    Gpu,
    Cpu,
}

impl From<BackendArg> for Backend {
    fn from(b: BackendArg) -> Backend {
        match b {
            BackendArg::Auto => Backend::Auto,
            BackendArg::Gpu => Backend::Gpu,
            BackendArg::Cpu => Backend::Cpu,
        }
    }
}

/// `--precision` of the CPU twin.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum PrecisionArg {
    F64,
    F32,
}

impl From<PrecisionArg> for Precision {
    fn from(p: PrecisionArg) -> Precision {
        match p {
            PrecisionArg::F64 => Precision::F64,
            PrecisionArg::F32 => Precision::F32,
        }
    }
}

/// `--color` of the map picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ColorArg {
    Regions,
    Growth,
}

impl From<ColorArg> for ColorMode {
    fn from(c: ColorArg) -> ColorMode {
        match c {
            ColorArg::Regions => ColorMode::Regions,
            ColorArg::Growth => ColorMode::Growth,
        }
    }
}

/// `--speed-unit` of the map picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SpeedUnitArg {
    /// the run's ft/s or m/s
    #[value(alias = "ft/s", alias = "m/s")]
    Native,
    #[value(name = "km/h", alias = "kmh")]
    KmH,
}

impl From<SpeedUnitArg> for SpeedUnit {
    fn from(s: SpeedUnitArg) -> SpeedUnit {
        match s {
            SpeedUnitArg::Native => SpeedUnit::Native,
            SpeedUnitArg::KmH => SpeedUnit::KmH,
        }
    }
}

/// `--target` of `huntmap fuzz`: every in-process target, or one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum TargetArg {
    All,
    VehicleFile,
    Axis,
    Fixed,
    Map,
    Part,
    Signal,
}

impl TargetArg {
    /// The campaigns to run, in order.
    pub fn targets(self) -> Vec<Target> {
        match self {
            TargetArg::All => Target::ALL.to_vec(),
            TargetArg::VehicleFile => vec![Target::VehicleFile],
            TargetArg::Axis => vec![Target::Axis],
            TargetArg::Fixed => vec![Target::Fixed],
            TargetArg::Map => vec![Target::Map],
            TargetArg::Part => vec![Target::Part],
            TargetArg::Signal => vec![Target::Signal],
        }
    }
}

/// clap's refusal of a value outside an enumerated flag's values as one line in
/// the manner of every other bad input (`--units furlongs: expected imperial or
/// si`), or None for any other parse error (clap reports those itself).
pub fn invalid_value_line(e: &clap::Error) -> Option<String> {
    use clap::error::{ContextKind, ContextValue};
    if e.kind() != clap::error::ErrorKind::InvalidValue {
        return None;
    }
    let text = |k| match e.get(k) {
        Some(ContextValue::String(s)) => Some(s.clone()),
        _ => None,
    };
    // "--units <UNITS>" -> "--units"
    let flag = text(ContextKind::InvalidArg)?
        .split(' ')
        .next()?
        .to_string();
    // an empty value is clap's "a value is required": its own message
    let value = text(ContextKind::InvalidValue).filter(|v| !v.is_empty())?;
    let valid = match e.get(ContextKind::ValidValue) {
        Some(ContextValue::Strings(v)) if !v.is_empty() => v,
        _ => return None,
    };
    // the values with their meaning where they have one, from the flag's
    // definition (the first subcommand's flag of that name with these values)
    let cmd = <Cli as clap::CommandFactory>::command();
    let described: Vec<String> = std::iter::once(&cmd)
        .chain(cmd.get_subcommands())
        .flat_map(|c| c.get_arguments())
        .filter(|a| a.get_long().map(|l| format!("--{l}")).as_ref() == Some(&flag))
        .map(|a| {
            let shown = a
                .get_possible_values()
                .into_iter()
                .filter(|p| !p.is_hide_set());
            shown.collect::<Vec<_>>()
        })
        .find(|p| {
            p.iter()
                .map(|p| p.get_name())
                .eq(valid.iter().map(|v| v.as_str()))
        })
        .map(|p| {
            p.iter()
                .map(|p| match p.get_help() {
                    Some(h) => format!("{} ({h})", p.get_name()),
                    None => p.get_name().to_string(),
                })
                .collect()
        })
        .unwrap_or_else(|| valid.clone());
    let list = match described.split_last() {
        Some((last, [])) => last.clone(),
        Some((last, rest)) => format!("{} or {last}", rest.join(", ")),
        None => return None,
    };
    // a value typed at a terminal may hold control characters: escaped, never raw
    let value: String = value
        .chars()
        .map(|c| match c.is_control() {
            true => c.escape_debug().to_string(),
            false => c.to_string(),
        })
        .collect();
    let mut line = format!("{flag} {value}: expected {list}");
    // a near spelling only, by the rule of the axis and vehicle-file names: at
    // most 2 edits, and fewer than half the letters
    let typed = value.to_lowercase();
    let distance: Vec<usize> = valid
        .iter()
        .map(|v| crate::vehicle::edit_distance(&typed, v))
        .collect();
    let d = *distance.iter().min()?;
    let nearest: Vec<&String> = valid
        .iter()
        .zip(&distance)
        .filter(|x| *x.1 == d)
        .map(|x| x.0)
        .collect();
    // (one only: `tpu` is as near gpu as cpu)
    if let [v] = nearest[..] {
        if d <= 2 && 2 * d < typed.chars().count().max(v.chars().count()) {
            line.push_str(&format!("; did you mean `{v}`?"));
        }
    }
    Some(line)
}
