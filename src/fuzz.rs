//! A fuzzing harness that runs on the stable toolchain (cargo-fuzz needs nightly,
//! which these machines cannot fetch): seeded random inputs, built by mutating
//! valid ones, for the vehicle-file parser and validation, the axis and `--fixed`
//! parsers, `map` on small random grids with random vehicles, and `merge` on
//! mutated part files (headers and data). The invariant:
//! no panic, no hang, and either a valid result or a clear error.
//! The `signal` target runs the `huntmap` binary itself and signals it at a
//! random point: exit 130 and no output, or exit 0 and every output complete.
//! `huntmap fuzz --cases N` runs a campaign; CI runs a bounded one (tests/fuzz.rs).

use crate::boundary::Boundaries;
use crate::grid::{parse_fixed, Axis, Grid, Quantity};
use crate::map::{map_grid, Backend, MapOptions, Precision};
use crate::model::{Group, Units};
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::Instant;

/// xorshift64*: small, seeded, good enough to spread inputs.
#[derive(Debug, Clone)]
pub struct Rng(pub u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1)
    }
    pub fn next_u64(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }
    pub fn next_f64(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next_f64()
    }
    /// Log-uniform in [lo, hi).
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.uniform(lo.ln(), hi.ln()).exp()
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }
    pub fn pick<'a, T>(&mut self, xs: &'a [T]) -> &'a T {
        &xs[self.below(xs.len())]
    }
    pub fn chance(&mut self, p: f64) -> bool {
        self.next_f64() < p
    }
}

/// The fuzz targets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Target {
    VehicleFile,
    Axis,
    Fixed,
    Map,
    Part,
    /// The `huntmap` binary signalled at a random point (not in `all`: a case
    /// is a process, a fraction of a second to seconds).
    Signal,
}

impl Target {
    pub const ALL: [Target; 5] = [
        Target::VehicleFile,
        Target::Axis,
        Target::Fixed,
        Target::Map,
        Target::Part,
    ];
    /// Every target `--target` accepts: [`Target::ALL`] and `signal`.
    pub const NAMED: [Target; 6] = [
        Target::VehicleFile,
        Target::Axis,
        Target::Fixed,
        Target::Map,
        Target::Part,
        Target::Signal,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Target::VehicleFile => "vehicle-file",
            Target::Axis => "axis",
            Target::Fixed => "fixed",
            Target::Map => "map",
            Target::Part => "part",
            Target::Signal => "signal",
        }
    }
    /// Longest a case may take before it counts as a hang, seconds (a signal
    /// case has its own limit, [`SIGNAL_STOP_SECONDS`] after the signal).
    pub fn hang_seconds(self) -> f64 {
        match self {
            Target::Signal => 6.0 * HANG_SECONDS,
            _ => HANG_SECONDS,
        }
    }
}

/// What a campaign on one target did.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    pub cases: u64,
    /// Inputs accepted (and checked valid).
    pub accepted: u64,
    /// Inputs refused with an error message.
    pub refused: u64,
    /// Longest single case, seconds.
    pub slowest: f64,
    /// `signal` only: cases signalled before `huntmap` installed its handler,
    /// so ended by the signal's default action, leaving nothing (counted in
    /// `accepted` too).
    pub before_handler: u64,
    /// `signal` only: longest time from the signal to the child's exit,
    /// seconds.
    pub slowest_stop: f64,
    /// `signal` only: the case of `slowest_stop`.
    pub slowest_stop_case: String,
}

/// A case that broke the invariant.
#[derive(Debug, Clone)]
pub struct Failure {
    pub target: Target,
    pub case: u64,
    pub input: String,
    pub what: String,
}

/// Longest a case may take before it counts as a hang, seconds.
pub const HANG_SECONDS: f64 = 10.0;

const VEHICLES: [&str; 3] = [
    include_str!("../vehicles/wickens1965.toml"),
    include_str!("../vehicles/wickens1965-imperial.toml"),
    include_str!("../vehicles/wickens1965-si.toml"),
];

const NUMBERS: [&str; 18] = [
    "0", "-1", "1", "-0.0", "1e308", "-1e308", "1e-308", "5e-324", "1e400", "nan", "inf", "-inf",
    "\"7\"", "true", "[1, 2]", "0x10", "1_000", "{a = 1}",
];

const BYTES: &[u8] = b"=\"'[].,-+e0123456789 \n#abckmRWV_";

fn random_number(rng: &mut Rng) -> String {
    if rng.chance(0.5) {
        rng.pick(&NUMBERS).to_string()
    } else {
        let x = rng.log_uniform(1e-12, 1e12) * if rng.chance(0.2) { -1.0 } else { 1.0 };
        format!("{x}")
    }
}

/// A mutated vehicle file.
pub fn vehicle_input(rng: &mut Rng) -> String {
    let mut lines: Vec<String> = rng.pick(&VEHICLES).lines().map(String::from).collect();
    let edits = if rng.chance(0.5) { 1 } else { 2 + rng.below(3) };
    for _ in 0..edits {
        if lines.is_empty() {
            break;
        }
        let i = rng.below(lines.len());
        match rng.below(7) {
            0 => {
                // a new value for a field
                if let Some((k, _)) = lines[i].split_once('=') {
                    lines[i] = format!("{}= {}", k, random_number(rng));
                }
            }
            1 => {
                lines.remove(i);
            }
            2 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            3 => {
                let mut b = lines[i].clone().into_bytes();
                let at = rng.below(b.len() + 1);
                b.insert(at, *rng.pick(BYTES));
                lines[i] = String::from_utf8_lossy(&b).to_string();
            }
            4 => {
                // a typo in the key
                if let Some((k, v)) = lines[i].split_once('=') {
                    let mut k = k.trim().to_string();
                    if !k.is_empty() {
                        let at = rng.below(k.len());
                        k.replace_range(at..at + 1, "q");
                    }
                    lines[i] = format!("{k} ={v}");
                }
            }
            5 => {
                let keep = rng.below(lines.len());
                lines.truncate(keep);
            }
            _ => {
                lines[i] = format!(
                    "units = \"{}\"",
                    rng.pick(&["si", "imperial", "metric", ""])
                );
            }
        }
    }
    lines.join("\n")
}

/// A random axis specification, sometimes valid.
pub fn axis_input(rng: &mut Rng) -> String {
    let names = [
        "speed", "eps2", "k2", "g", "kappa", "epsg", "alpha", "sped", "", "SPEED", "v",
    ];
    let mut parts = vec![rng.pick(&names).to_string()];
    for _ in 0..2 {
        parts.push(if rng.chance(0.6) {
            format!("{}", rng.uniform(-10.0, 300.0))
        } else {
            random_number(rng)
        });
    }
    parts.push(
        rng.pick(&[
            "0",
            "1",
            "2",
            "16",
            "1048577",
            "-3",
            "x",
            "1e3",
            "99999999999999999999",
        ])
        .to_string(),
    );
    if rng.chance(0.4) {
        parts.push(rng.pick(&["log", "lin", "cubic", ""]).to_string());
    }
    if rng.chance(0.1) {
        parts.push("extra".into());
    }
    let keep = parts.len() - if rng.chance(0.1) { 1 + rng.below(2) } else { 0 };
    parts.truncate(keep.max(1));
    parts.join(":")
}

/// A random `--fixed` value.
pub fn fixed_input(rng: &mut Rng) -> String {
    let names = [
        "speed", "eps2", "k2", "g", "kappa", "epsg", "alpha", "gg", "",
    ];
    let sep = rng.pick(&["=", "=", "=", ":", "=="]);
    format!("{}{}{}", rng.pick(&names), sep, random_number(rng))
}

/// A random vehicle (groups spread over two decades around the built-in, with
/// zero or negative conicity, zero stiffness and the like now and then) and grid.
fn map_input(rng: &mut Rng) -> MapInput {
    let mut v = crate::vehicle::builtin();
    let spread = |rng: &mut Rng, x: f64| x * rng.log_uniform(0.1, 10.0);
    v.nd.alpha = if rng.chance(0.05) {
        rng.uniform(-1.0, 0.0)
    } else {
        spread(rng, v.nd.alpha)
    };
    v.nd.rho = spread(rng, v.nd.rho);
    v.nd.sigma = spread(rng, v.nd.sigma);
    v.nd.h = spread(rng, v.nd.h);
    v.nd.j = spread(rng, v.nd.j);
    v.nd.mu = spread(rng, v.nd.mu);
    v.nd.mu_lat = spread(rng, v.nd.mu_lat);
    v.nd.eps2 = if rng.chance(0.05) {
        0.0
    } else {
        v.nd.eps2 * rng.log_uniform(0.01, 100.0)
    };
    v.nd.eps2g = spread(rng, v.nd.eps2g);
    v.g = if rng.chance(0.3) {
        0.0
    } else {
        rng.uniform(0.0, 10.0)
    };
    v.kappa = if rng.chance(0.2) {
        0.0
    } else {
        rng.log_uniform(1e-3, 100.0)
    };
    let quantities = [
        Quantity::Speed,
        Quantity::Eps2,
        Quantity::G,
        Quantity::Kappa,
        Quantity::Epsg,
        Quantity::Alpha,
    ];
    let n_axes = 1 + rng.below(3);
    let mut axes = Vec::new();
    let mut used = Vec::new();
    for _ in 0..n_axes {
        let q = *rng.pick(&quantities);
        if used.contains(&q) {
            continue;
        }
        used.push(q);
        let (lo, hi, log) = match q {
            Quantity::Speed => (
                rng.log_uniform(1e-3, 100.0),
                rng.log_uniform(100.0, 1e4),
                true,
            ),
            Quantity::G => (0.0, rng.uniform(0.1, 10.0), false),
            Quantity::Alpha => (rng.uniform(-1.0, 0.5), rng.uniform(0.6, 5.0), false),
            _ => (rng.log_uniform(1e-4, 1.0), rng.log_uniform(1.0, 1e3), true),
        };
        axes.push(Axis {
            quantity: q,
            start: lo,
            end: hi,
            count: 2 + rng.below(8),
            log,
        });
    }
    let mut fixed = Vec::new();
    if !used.contains(&Quantity::Speed) {
        fixed.push((Quantity::Speed, rng.log_uniform(0.01, 1e4)));
    }
    let groups = match rng.below(3) {
        0 => vec![Group::Lateral],
        1 => vec![Group::Yaw],
        _ => vec![Group::Lateral, Group::Yaw],
    };
    let precision = if rng.chance(0.5) {
        Precision::F64
    } else {
        Precision::F32
    };
    (v, axes, fixed, groups, precision)
}

type MapInput = (
    crate::model::Vehicle,
    Vec<Axis>,
    Vec<(Quantity, f64)>,
    Vec<Group>,
    Precision,
);

/// One generated input.
enum Input {
    Text(String),
    Axis(String),
    Fixed(String),
    Map(Box<MapInput>),
    /// A mutated part file, and what was done to it.
    Part(Vec<u8>, String),
    Signal(Box<SignalCase>),
}

fn generate(target: Target, rng: &mut Rng) -> Input {
    match target {
        Target::VehicleFile => Input::Text(vehicle_input(rng)),
        Target::Axis => Input::Axis(axis_input(rng)),
        Target::Fixed => Input::Fixed(fixed_input(rng)),
        Target::Map => Input::Map(Box::new(map_input(rng))),
        Target::Part => {
            let (b, what) = part_input(rng);
            Input::Part(b, what)
        }
        Target::Signal => Input::Signal(Box::new(signal_input(rng))),
    }
}

fn describe(input: &Input) -> String {
    match input {
        Input::Text(s) | Input::Axis(s) | Input::Fixed(s) => s.clone(),
        Input::Signal(c) => describe_signal(c),
        Input::Part(b, what) => format!(
            "{what}; header {:?}",
            String::from_utf8_lossy(&b[..b.len().min(400)])
        ),
        Input::Map(m) => {
            let (v, axes, fixed, groups, precision) = &**m;
            format!("vehicle {:?} g {} kappa {} axes {axes:?} fixed {fixed:?} groups {groups:?} {precision:?}", v.nd, v.g, v.kappa)
        }
    }
}

/// Where the part target works: one directory per process.
fn part_dir() -> std::path::PathBuf {
    std::env::temp_dir().join(format!("huntmap-fuzz-part-{}", std::process::id()))
}

/// A valid part file of a small split run (made once per process).
fn base_part() -> &'static [u8] {
    static BASE: std::sync::OnceLock<Vec<u8>> = std::sync::OnceLock::new();
    BASE.get_or_init(|| {
        let dir = part_dir().join("base");
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a temporary directory");
        let grid = Grid::new(
            vec![
                Axis::parse("speed:5:250:9", "--x").expect("axis"),
                Axis::parse("eps2:0.01:100:7:log", "--y").expect("axis"),
            ],
            vec![(Quantity::G, 0.5)],
            Units::Imperial,
        )
        .expect("grid");
        let req = crate::map::MapRequest {
            vehicle: crate::vehicle::builtin(),
            vehicle_source: crate::vehicle::BUILTIN.into(),
            grid,
            groups: vec![Group::Lateral, Group::Yaw],
            options: MapOptions {
                backend: Backend::Cpu,
                quiet: true,
                ..MapOptions::default()
            },
            field: Some(dir.join("f.npy")),
            png: None,
            color: crate::figures::ColorMode::Regions,
            boundary: vec![dir.join("b.csv")],
            slab: Some((1, 1)),
            layers: Vec::new(),
            svg: None,
            speed_unit: Default::default(),
        };
        crate::map::run_map(&req).expect("the base part");
        let b = std::fs::read(dir.join("f.npy.part-1-of-1")).expect("the base part");
        let _ = std::fs::remove_dir_all(&dir);
        b
    })
}

/// A part file mutated one way: bytes flipped, a header number or name
/// replaced, data set to NaN/inf (checksum fixed so the value check is what
/// must catch it), truncated, or garbage appended.
fn part_input(rng: &mut Rng) -> (Vec<u8>, String) {
    let mut b = base_part().to_vec();
    let header_end = b.iter().position(|&c| c == b'\n').expect("a header line") + 1;
    // the trailer is the last line, and its first key is "backend"
    let trailer_start = b
        .windows(10)
        .rposition(|w| w == b"{\"backend\"")
        .expect("a trailer line");
    match rng.below(7) {
        0 => {
            let n = 1 + rng.below(4);
            for _ in 0..n {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            (b, format!("{n} bit(s) flipped"))
        }
        1 | 2 => {
            // a number of the header replaced
            let text = String::from_utf8_lossy(&b[..header_end]).to_string();
            let spans: Vec<(usize, usize)> = {
                let bytes = text.as_bytes();
                let mut v = Vec::new();
                let mut i = 0;
                while i < bytes.len() {
                    if bytes[i].is_ascii_digit() {
                        let j = (i..bytes.len())
                            .find(|&j| !(bytes[j].is_ascii_digit() || b".e-+".contains(&bytes[j])))
                            .unwrap_or(bytes.len());
                        v.push((i, j));
                        i = j;
                    } else {
                        i += 1;
                    }
                }
                v
            };
            let (i, j) = *rng.pick(&spans);
            let with = rng.pick(&NUMBERS).to_string();
            let new = format!("{}{with}{}", &text[..i], &text[j..]);
            let mut out = new.into_bytes();
            out.extend_from_slice(&b[header_end..]);
            (out, format!("header number {} -> {with}", &text[i..j]))
        }
        3 => {
            let names = [
                "/tmp/huntmap-fuzz-evil.npy",
                "../evil.npy",
                "sub/evil.npy",
                "",
                ".",
                "a\u{0}b",
            ];
            let name = rng.pick(&names).to_string();
            let text = String::from_utf8_lossy(&b[..header_end]).to_string();
            let new = text.replacen(
                "\"f.npy\"",
                &serde_json::to_string(&name).expect("a string"),
                1,
            );
            let mut out = new.into_bytes();
            out.extend_from_slice(&b[header_end..]);
            (out, format!("output name -> {name:?}"))
        }
        4 => {
            let k = (header_end + 4 * rng.below((trailer_start - header_end) / 4))
                .min(trailer_start - 4);
            let k = header_end + (k - header_end) / 4 * 4;
            let bad = *rng.pick(&[f32::NAN, f32::INFINITY, f32::NEG_INFINITY]);
            b[k..k + 4].copy_from_slice(&bad.to_le_bytes());
            let sum = crate::slab::checksum_hex(&b[header_end..trailer_start]);
            let trailer = String::from_utf8_lossy(&b[trailer_start..]).to_string();
            let at = trailer.find("\"checksum_fnv1a64\":\"").expect("a checksum") + 20;
            let trailer = format!("{}{sum}{}", &trailer[..at], &trailer[at + 16..]);
            b.truncate(trailer_start);
            b.extend_from_slice(trailer.as_bytes());
            (b, format!("{bad} at byte {k}, checksum fixed"))
        }
        5 => {
            let n = rng.below(b.len());
            b.truncate(n);
            (b, format!("truncated to {n} bytes"))
        }
        _ => {
            let n = 1 + rng.below(64);
            for _ in 0..n {
                b.push(*rng.pick(BYTES));
            }
            (b, format!("{n} bytes appended"))
        }
    }
}

/// Merges a (mutated) part: accepted only if every output was written, else a
/// one-line error naming the part, and never a file outside the merge's
/// directory.
fn check_part(bytes: &[u8]) -> Result<bool, String> {
    let dir = part_dir().join("case");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).map_err(|e| e.to_string())?;
    let part = dir.join("f.npy.part-1-of-1");
    std::fs::write(&part, bytes).map_err(|e| e.to_string())?;
    let res = crate::map::merge(std::slice::from_ref(&part), Some(&dir));
    let evil = [
        std::path::PathBuf::from("/tmp/huntmap-fuzz-evil.npy"),
        part_dir().join("evil.npy"),
    ];
    for e in &evil {
        if e.exists() {
            let _ = std::fs::remove_file(e);
            return Err(format!("merge wrote {} outside its directory", e.display()));
        }
    }
    let left: Vec<String> = std::fs::read_dir(&dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    match res {
        Ok(_) => {
            if left.iter().any(|n| n.contains(".tmp-")) {
                return Err(format!("temporaries left: {left:?}"));
            }
            Ok(true)
        }
        Err(e) => {
            let m = e.to_string();
            if left.len() != 1 {
                return Err(format!("refused ({m}) but left {left:?}"));
            }
            if m.is_empty() || m.contains('\n') || !m.contains("part") {
                Err(format!("unclear error: {m:?}"))
            } else {
                Ok(false)
            }
        }
    }
}

/// One case: Ok(accepted?) or the broken invariant.
fn check(input: &Input) -> Result<bool, String> {
    match input {
        Input::Part(bytes, _) => check_part(bytes),
        Input::Signal(c) => check_signal(c),
        Input::Text(text) => match crate::vehicle::parse(&text, "vehicle file fuzz.toml") {
            Ok(v) => {
                let p = v.params(Group::Lateral, 0.5);
                match p.validate().and_then(|_| p.modes()) {
                    Ok(m) if m.least_stable().is_some_and(|t| t.s.re.is_finite()) => Ok(true),
                    Ok(_) => Err("accepted vehicle has no finite least stable mode".to_string()),
                    Err(e) => Err(format!("accepted vehicle fails downstream: {e}")),
                }
            }
            Err(e) => {
                let m = e.to_string();
                if m.starts_with("vehicle file fuzz.toml: ") && m.len() > 30 && !m.contains('\n') {
                    Ok(false)
                } else {
                    Err(format!("unclear error: {m:?}"))
                }
            }
        },
        Input::Axis(s) => match Axis::parse(s, "--x") {
            Ok(a) => {
                let ok = a.start.is_finite()
                    && a.end.is_finite()
                    && a.start < a.end
                    && a.count >= 2
                    && (!a.log || a.start > 0.0)
                    && a.values().iter().all(|x| x.is_finite());
                if ok {
                    Ok(true)
                } else {
                    Err(format!("accepted an invalid axis {a:?}"))
                }
            }
            Err(e) => {
                let m = e.to_string();
                if m.starts_with("--x ") && !m.contains('\n') {
                    Ok(false)
                } else {
                    Err(format!("unclear error: {m:?}"))
                }
            }
        },
        Input::Fixed(s) => match parse_fixed(s) {
            Ok((_, x)) if x.is_finite() => Ok(true),
            Ok(x) => Err(format!("accepted a non-finite value {x:?}")),
            Err(e) => {
                let m = e.to_string();
                if m.contains("--fixed") && !m.contains('\n') {
                    Ok(false)
                } else {
                    Err(format!("unclear error: {m:?}"))
                }
            }
        },
        Input::Map(m) => {
            let (v, axes, fixed, groups, precision) = &**m;
            let (v, groups, precision) = (v, groups.as_slice(), *precision);
            {
                let grid = match Grid::new(axes.clone(), fixed.clone(), Units::Imperial) {
                    Ok(g) => g,
                    Err(_) => return Ok(false),
                };
                let opts = MapOptions {
                    backend: Backend::Cpu,
                    cpu_precision: precision,
                    quiet: true,
                    ..MapOptions::default()
                };
                let mut b = if grid.axes.len() >= 2 {
                    Boundaries::new(v, &grid, groups).ok()
                } else {
                    None
                };
                let mut bad: Option<String> = None;
                let res = map_grid(v, &grid, groups, &opts, |t| {
                    for o in &t.data {
                        if !o.is_finite_output() && bad.is_none() {
                            bad = Some(format!("non-finite output {:?}", o.to_array()));
                        }
                    }
                    if let Some(b) = b.as_mut() {
                        b.push_tile(t)?;
                    }
                    Ok(())
                });
                if let Some(w) = bad {
                    return Err(w);
                }
                match res {
                    Ok(_) => {
                        if let Some(b) = &b {
                            for c in &b.curves {
                                for x in &c.vertices {
                                    if !(x.x.is_finite()
                                        && x.y.is_finite()
                                        && x.frequency_hz.is_finite()
                                        && x.residual < 1e-10)
                                    {
                                        return Err(format!("bad boundary vertex {x:?}"));
                                    }
                                }
                            }
                        }
                        Ok(true)
                    }
                    Err(e) => {
                        let m = e.to_string();
                        if m.is_empty() || m.contains('\n') {
                            Err(format!("unclear error: {m:?}"))
                        } else {
                            Ok(false)
                        }
                    }
                }
            }
        }
    }
}

/// Runs `cases` cases of `target` from `seed`; stops at the first failure.
pub fn campaign(target: Target, cases: u64, seed: u64) -> Result<Stats, Failure> {
    let mut rng = Rng::new(seed ^ (target as u64 + 1).wrapping_mul(0x1234_5678_9abc_def1));
    let mut stats = Stats::default();
    for case in 0..cases {
        let input = generate(target, &mut rng);
        let t0 = Instant::now();
        let outcome = catch_unwind(AssertUnwindSafe(|| check(&input)));
        // a signal ends the campaign at once (the caller exits 130)
        if crate::output::interrupted() {
            break;
        }
        if BEFORE_HANDLER.with(|b| b.replace(false)) {
            stats.before_handler += 1;
        }
        let stop = STOP_SECONDS.with(|b| b.replace(0.0));
        if stop > stats.slowest_stop {
            stats.slowest_stop = stop;
            stats.slowest_stop_case = describe(&input);
        }
        let dt = t0.elapsed().as_secs_f64();
        stats.slowest = stats.slowest.max(dt);
        stats.cases += 1;
        let fail = |what: String, input: &Input| Failure {
            target,
            case,
            input: describe(input),
            what,
        };
        match outcome {
            Err(p) => {
                let what = p
                    .downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default();
                return Err(fail(format!("panic: {what}"), &input));
            }
            Ok(Err(what)) => return Err(fail(what, &input)),
            Ok(Ok(accepted)) => {
                if accepted {
                    stats.accepted += 1;
                } else {
                    stats.refused += 1;
                }
            }
        }
        if dt > target.hang_seconds() {
            return Err(fail(format!("took {dt:.1} s (a hang)"), &input));
        }
    }
    Ok(stats)
}

// ---------------------------------------------------------------------------
// The `signal` target: the `huntmap` binary itself, signalled at a random point.

thread_local! {
    /// Set by a signal case that ended before the handler was installed.
    static BEFORE_HANDLER: std::cell::Cell<bool> = const { std::cell::Cell::new(false) };
    /// Set by a signal case: seconds from the signal to the child's exit.
    static STOP_SECONDS: std::cell::Cell<f64> = const { std::cell::Cell::new(0.0) };
}

static HUNTMAP_EXE: std::sync::OnceLock<std::path::PathBuf> = std::sync::OnceLock::new();

/// The `huntmap` binary the `signal` target runs: set by a caller that is not
/// `huntmap` itself (a test: `env!("CARGO_BIN_EXE_huntmap")`); otherwise the
/// running executable.
pub fn set_huntmap_exe(path: std::path::PathBuf) {
    let _ = HUNTMAP_EXE.set(path);
}

fn huntmap_exe() -> std::path::PathBuf {
    HUNTMAP_EXE
        .get_or_init(|| std::env::current_exe().unwrap_or_else(|_| "huntmap".into()))
        .clone()
}

/// A child still running this long after its signal is a failure, seconds.
pub const SIGNAL_STOP_SECONDS: f64 = 10.0;

/// One case of the `signal` target: commands run beforehand (unsignalled:
/// the split run whose parts `merge` joins), the command signalled, the
/// outputs it must write all or none, the signal and its delay.
#[derive(Debug, Clone)]
pub struct SignalCase {
    pub setup: Vec<Vec<String>>,
    pub args: Vec<String>,
    /// Output file names (in the case's directory), each complete or none.
    pub outputs: Vec<String>,
    /// Other files that are there before the run (merge's parts).
    pub inputs: Vec<String>,
    pub signal: i32,
    pub delay_ms: u64,
}

fn signal_name(sig: i32) -> &'static str {
    match sig {
        libc::SIGINT => "SIGINT",
        libc::SIGTERM => "SIGTERM",
        libc::SIGHUP => "SIGHUP",
        _ => "?",
    }
}

fn s(x: &str) -> String {
    x.to_string()
}

/// A small two-axis (sometimes one-axis) map grid as command-line arguments,
/// and its number of points.
fn small_grid(rng: &mut Rng, two_axes: bool) -> (Vec<String>, usize) {
    let nx = 8 + rng.below(153);
    let ny = if two_axes { 8 + rng.below(113) } else { 1 };
    let mut a = vec![
        s("--x"),
        format!(
            "speed:{:.3}:{:.3}:{}",
            rng.uniform(1.0, 20.0),
            rng.uniform(150.0, 400.0),
            nx
        ),
    ];
    if two_axes {
        a.push(s("--y"));
        a.push(if rng.chance(0.5) {
            format!("eps2:0.01:100:{ny}:log")
        } else {
            format!("g:0:{:.2}:{ny}", rng.uniform(0.5, 3.0))
        });
    }
    if rng.chance(0.5) && !a.iter().any(|x| x.starts_with("g:")) {
        a.push(s("--fixed"));
        a.push(format!("g={:.3}", rng.uniform(0.0, 2.0)));
    }
    a.push(s("--group"));
    a.push(rng.pick(&["lateral", "yaw", "both"]).to_string());
    (a, nx * ny)
}

/// About how long a map or merge of `points` with `outputs` takes on a busy
/// 2-core machine, in milliseconds (start-up, the kernel, the boundaries'
/// refinement, the 1600 x 1200 picture): the scale of the random delay.
fn typical_ms(points: usize, outputs: &[String]) -> usize {
    let mut t = 8 + points / 600;
    if outputs.iter().any(|o| o.starts_with('b')) {
        t += 10 + points / 1500;
    }
    if outputs.iter().any(|o| o.ends_with(".png")) {
        t += 300;
    }
    if outputs.iter().any(|o| o.ends_with(".svg")) {
        t += 60;
    }
    t
}

/// Map outputs: `(arguments, output files)`, never empty. `svg` only where
/// the command takes it.
fn map_outputs(rng: &mut Rng, two_axes: bool, svg: bool) -> (Vec<String>, Vec<String>) {
    loop {
        let (mut a, mut o) = (Vec::new(), Vec::new());
        if rng.chance(0.6) {
            a.extend([s("--field"), s("f.npy")]);
            o.extend([s("f.npy"), s("f.json")]);
            if rng.chance(0.2) {
                a.extend([s("--layers"), s("growth,frequency,label")]);
            }
        }
        if two_axes && rng.chance(0.4) {
            a.extend([s("--png"), s("p.png")]);
            o.push(s("p.png"));
        }
        if svg && two_axes && rng.chance(0.25) {
            a.extend([s("--svg"), s("s.svg")]);
            o.push(s("s.svg"));
        }
        if rng.chance(0.4) {
            a.extend([s("--boundary"), s("b.csv")]);
            o.push(s("b.csv"));
        }
        if rng.chance(0.3) {
            a.extend([s("--boundary"), s("b.json")]);
            o.push(s("b.json"));
        }
        if !o.is_empty() {
            return (a, o);
        }
    }
}

/// A random case and the run's typical duration here, in milliseconds.
fn signal_input(rng: &mut Rng) -> SignalCase {
    let signal = *rng.pick(&[libc::SIGINT, libc::SIGTERM, libc::SIGHUP][..]);
    let common = [s("--backend"), s("cpu"), s("--quiet")];
    let (setup, args, outputs, inputs, typical_ms) = match rng.below(24) {
        0..=15 => {
            let two = rng.chance(0.8);
            let mut args = vec![s("map")];
            let (grid, points) = small_grid(rng, two);
            args.extend(grid);
            let (o_args, outputs) = map_outputs(rng, two, true);
            args.extend(o_args);
            args.extend(common.clone());
            let t = typical_ms(points, &outputs);
            (Vec::new(), args, outputs, Vec::new(), t)
        }
        16..=21 => {
            // the parts of a split run, made beforehand, then merged
            let n = 2 + rng.below(2);
            let (grid, points) = small_grid(rng, true);
            let (o_args, outputs) = map_outputs(rng, true, false);
            let mut setup = Vec::new();
            for i in 1..=n {
                let mut a = vec![s("map")];
                a.extend(grid.clone());
                a.extend(o_args.clone());
                a.extend(common.clone());
                a.extend([s("--tile"), format!("{i}/{n}")]);
                setup.push(a);
            }
            // the parts, whatever the split run named them (`PARTS` is
            // replaced by the part files it wrote)
            let inputs = Vec::new();
            let args = vec![s("merge"), s("PARTS")];
            // merge reads the parts and refines the boundaries again
            let t = typical_ms(points / 4, &outputs);
            (setup, args, outputs, inputs, t)
        }
        22 => {
            // design on a small volume (its optimum search takes seconds)
            let mut args = vec![
                s("design"),
                s("--stiffness"),
                format!("eps2:0.01:100:{}:log", 4 + rng.below(5)),
                s("--damping"),
                format!("g:0:2:{}", 3 + rng.below(3)),
                s("--speed"),
                format!("speed:1:250:{}", 8 + rng.below(9)),
            ];
            let mut outputs = Vec::new();
            while outputs.is_empty() {
                for (flag, name) in [
                    ("--field", "d.npy"),
                    ("--csv", "d.csv"),
                    ("--png", "d.png"),
                    ("--svg", "d.svg"),
                ] {
                    if rng.chance(0.4) {
                        args.extend([s(flag), s(name)]);
                        outputs.push(s(name));
                        if name == "d.npy" {
                            outputs.push(s("d.json"));
                        }
                    }
                }
            }
            args.extend(common.clone());
            (Vec::new(), args, outputs, Vec::new(), 4500)
        }
        _ => {
            // every figure of the paper, 30 files committed together (8 s)
            let args = vec![
                s("figures"),
                s("--out"),
                s("."),
                s("--backend"),
                s("cpu"),
                s("--quiet"),
            ];
            let mut outputs = Vec::new();
            for stem in crate::figures::STEMS {
                for ext in ["png", "svg", "csv"] {
                    outputs.push(format!("{stem}.{ext}"));
                }
            }
            (Vec::new(), args, outputs, Vec::new(), 8000)
        }
    };
    // from at once to a third past the typical duration: sometimes the run
    // has finished first
    let delay_ms = if rng.chance(0.1) {
        0
    } else {
        rng.below(typical_ms * 4 / 3 + 1) as u64
    };
    SignalCase {
        setup,
        args,
        outputs,
        inputs,
        signal,
        delay_ms,
    }
}

fn describe_signal(c: &SignalCase) -> String {
    let mut d = String::new();
    for a in &c.setup {
        d += &format!("(beforehand: huntmap {}) ", a.join(" "));
    }
    if !c.setup.is_empty() {
        d += "(PARTS: the part files these wrote) ";
    }
    d += &format!(
        "huntmap {}; {} after {} ms",
        c.args.join(" "),
        signal_name(c.signal),
        c.delay_ms
    );
    d
}

/// Whether process `pid` catches `sig` now (`SigCgt` in /proc): before
/// `huntmap` installs its handler a signal ends it by the default action.
fn catches(pid: u32, sig: i32) -> bool {
    let Ok(st) = std::fs::read_to_string(format!("/proc/{pid}/status")) else {
        return true;
    };
    st.lines()
        .find_map(|l| l.strip_prefix("SigCgt:"))
        .and_then(|m| u64::from_str_radix(m.trim(), 16).ok())
        .is_some_and(|m| m & (1u64 << (sig - 1)) != 0)
}

/// Checks that an output file is complete: a `.npy` whose size matches its
/// header's shape, JSON that parses, CSV with a header and equal rows, a PNG
/// up to its IEND chunk, an SVG up to `</svg>` and its newline.
pub fn check_complete(path: &std::path::Path) -> Result<(), String> {
    let name = path
        .file_name()
        .unwrap_or_default()
        .to_string_lossy()
        .to_string();
    let b = std::fs::read(path).map_err(|e| format!("{name}: {e}"))?;
    let bad = |why: &str| Err(format!("{name} incomplete: {why} ({} bytes)", b.len()));
    match path.extension().and_then(|e| e.to_str()).unwrap_or("") {
        "npy" => {
            if b.len() < 10 || &b[..6] != b"\x93NUMPY" {
                return bad("no .npy magic");
            }
            let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
            if b.len() < 10 + hl {
                return bad("shorter than its header");
            }
            let h = String::from_utf8_lossy(&b[10..10 + hl]).to_string();
            if !h.contains("'descr': '<f4'") {
                return bad("not float32");
            }
            let Some(shape) = h
                .split("'shape': (")
                .nth(1)
                .and_then(|t| t.split(')').next())
            else {
                return bad("no shape in the header");
            };
            let mut n = 1usize;
            for d in shape.split(',').map(str::trim).filter(|d| !d.is_empty()) {
                match d.parse::<usize>() {
                    Ok(k) => n *= k,
                    Err(_) => return bad("unreadable shape"),
                }
            }
            if b.len() != 10 + hl + 4 * n {
                return bad(&format!("shape ({shape}) needs {} bytes", 10 + hl + 4 * n));
            }
            Ok(())
        }
        "json" => match serde_json::from_slice::<serde_json::Value>(&b) {
            Ok(_) => Ok(()),
            Err(e) => bad(&format!("not JSON: {e}")),
        },
        "csv" => {
            let t = String::from_utf8_lossy(&b);
            let mut lines = t.lines();
            let Some(head) = lines.next() else {
                return bad("empty");
            };
            if !head.starts_with(|c: char| c.is_ascii_alphabetic()) || !t.ends_with('\n') {
                return bad("no header line, or no final newline");
            }
            let cols = head.split(',').count();
            if let Some(l) = lines.find(|l| l.split(',').count() != cols) {
                return bad(&format!("a row of other width than the header: {l:?}"));
            }
            Ok(())
        }
        "png" => {
            if b.starts_with(b"\x89PNG\r\n\x1a\n") && b.ends_with(b"IEND\xaeB`\x82") {
                Ok(())
            } else {
                bad("no PNG signature or no IEND chunk at the end")
            }
        }
        "svg" => {
            let t = String::from_utf8_lossy(&b);
            if t.contains("<svg") && t.ends_with("</svg>\n") {
                Ok(())
            } else {
                bad("no <svg> ... </svg>")
            }
        }
        _ => Ok(()),
    }
}

fn run_quiet(args: &[String], dir: &std::path::Path) -> Result<(), String> {
    let out = std::process::Command::new(huntmap_exe())
        .args(args)
        .current_dir(dir)
        .stdin(std::process::Stdio::null())
        .output()
        .map_err(|e| format!("cannot start {}: {e}", huntmap_exe().display()))?;
    if out.status.success() {
        Ok(())
    } else {
        Err(format!(
            "setup `huntmap {}` failed ({}): {}",
            args.join(" "),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

/// Runs one signal case: Ok(true) when the signal arrived during the work
/// (exit 130, no outputs), Ok(false) when the run finished first (exit 0,
/// every output complete), else the broken guarantee.
fn check_signal(c: &SignalCase) -> Result<bool, String> {
    use std::time::Duration;
    let root = tempfile::Builder::new()
        .prefix("huntmap-fuzz-signal-")
        .tempdir()
        .map_err(|e| format!("a temporary directory: {e}"))?;
    let dir = root.path().join("work");
    std::fs::create_dir(&dir).map_err(|e| e.to_string())?;
    for a in &c.setup {
        run_quiet(a, &dir)?;
    }
    let mut c = c.clone();
    if !c.setup.is_empty() {
        let mut parts: Vec<String> = std::fs::read_dir(&dir)
            .map_err(|e| e.to_string())?
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().to_string())
            .collect();
        parts.sort();
        if parts.len() != c.setup.len() || parts.iter().any(|p| !p.contains(".part-")) {
            return Err(format!("the split run left {parts:?}, not one part a tile"));
        }
        c.args = c.args.iter().filter(|a| *a != "PARTS").cloned().collect();
        c.args.extend(parts.iter().cloned());
        c.inputs = parts;
    }
    let c = &c;
    let err_path = root.path().join("stderr.txt");
    let err_file = std::fs::File::create(&err_path).map_err(|e| e.to_string())?;
    let mut child = std::process::Command::new(huntmap_exe())
        .args(&c.args)
        .current_dir(&dir)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(err_file)
        .spawn()
        .map_err(|e| format!("cannot start {}: {e}", huntmap_exe().display()))?;
    let pid = child.id();
    let start = Instant::now();
    let delay = Duration::from_millis(c.delay_ms);
    // wait for the delay, or for the run to finish first
    let mut status = None;
    while start.elapsed() < delay {
        match child.try_wait() {
            Ok(Some(s)) => {
                status = Some(s);
                break;
            }
            Ok(None) if crate::output::interrupted() => break,
            Ok(None) => std::thread::sleep(Duration::from_millis(1)),
            Err(e) => return Err(format!("waiting for the child: {e}")),
        }
    }
    let mut handled = true;
    let mut sent_after = None;
    if status.is_none() {
        handled = catches(pid, c.signal);
        // SAFETY: kill() on our own child, not yet reaped (so the pid is its).
        unsafe {
            libc::kill(pid as libc::pid_t, c.signal);
        }
        let sent = Instant::now();
        sent_after = Some(start.elapsed().as_secs_f64());
        loop {
            match child.try_wait() {
                Ok(Some(s)) => {
                    status = Some(s);
                    STOP_SECONDS.with(|b| b.set(sent.elapsed().as_secs_f64()));
                    break;
                }
                Ok(None) if crate::output::interrupted() => {
                    // the campaign itself was signalled: it ends at once
                    let _ = child.kill();
                    let _ = child.wait();
                    return Ok(false);
                }
                Ok(None) if sent.elapsed().as_secs_f64() > SIGNAL_STOP_SECONDS => {
                    let _ = child.kill();
                    let _ = child.wait();
                    return Err(format!(
                        "still running {SIGNAL_STOP_SECONDS} s after the signal"
                    ));
                }
                Ok(None) => std::thread::sleep(Duration::from_millis(2)),
                Err(e) => return Err(format!("waiting for the child: {e}")),
            }
        }
    }
    let status = status.expect("the child ended");
    let stderr = std::fs::read_to_string(&err_path).unwrap_or_default();
    let when = match sent_after {
        Some(t) => format!("signal sent at {:.3} s", t),
        None => format!("finished first, at {:.3} s", start.elapsed().as_secs_f64()),
    };
    let fail = |what: String| Err(format!("{what} ({when}); stderr: {:?}", stderr.trim()));
    if stderr.contains("panicked") || stderr.contains("RUST_BACKTRACE") {
        return fail("a panic".into());
    }
    let mut left: Vec<String> = std::fs::read_dir(&dir)
        .map_err(|e| e.to_string())?
        .filter_map(|e| e.ok())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    left.sort();
    if left.iter().any(|n| n.contains(".tmp-")) {
        return fail(format!("temporaries left: {left:?}"));
    }
    if let Some(x) = left
        .iter()
        .find(|n| !c.outputs.contains(n) && !c.inputs.contains(n))
    {
        return fail(format!("an unexpected file {x:?} among {left:?}"));
    }
    if let Some(x) = c.inputs.iter().find(|n| !left.contains(n)) {
        return fail(format!("the input {x:?} is gone: {left:?}"));
    }
    let present: Vec<&String> = c.outputs.iter().filter(|o| left.contains(o)).collect();
    use std::os::unix::process::ExitStatusExt;
    let code = status.code();
    if code.is_none() && status.signal() == Some(c.signal) && !handled {
        // ended by the default action before huntmap installed its handler
        if present.is_empty() {
            BEFORE_HANDLER.with(|b| b.set(true));
            return Ok(true);
        }
        return fail(format!("killed before its handler, yet left {left:?}"));
    }
    match code {
        Some(130) if sent_after.is_some() => {
            if present.is_empty() {
                Ok(true)
            } else {
                fail(format!("exit 130 but outputs {present:?} were left"))
            }
        }
        Some(0) => {
            if present.len() != c.outputs.len() {
                return fail(format!(
                    "exit 0 but only {present:?} of {:?} written",
                    c.outputs
                ));
            }
            for o in &c.outputs {
                if let Err(e) = check_complete(&dir.join(o)) {
                    return fail(e);
                }
            }
            Ok(false)
        }
        _ => fail(format!("ended with {status}, outputs present {present:?}")),
    }
}
