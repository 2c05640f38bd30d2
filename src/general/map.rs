//! `huntmap map` for a vehicle of members and elements: the largest growth rate over
//! a grid of speed and any member or element property (`--y primary.stiffness:1e5:1e8:512:log`).
//!
//! Engines ([`GeneralMap::with_backend`]): the general kernel ([`super::kernel`]) on
//! the GPU (f32, `shaders/general.wgsl`) or its CPU twin (f32 or f64), each point's
//! unsettled result recomputed by the f64 reference ([`GeneralMap::point`]:
//! `analysis::spectrum`, nalgebra's residual-checked Schur decomposition); the
//! reference alone for vehicles with loss factors (complex state matrices), more than
//! [`super::kernel::MAX_DOF`] degrees of freedom or tables over [`super::kernel::MAX_TABLE`].

use super::analysis::{largest_growth, spectrum, unstable_count, Mode};
use super::file::GeneralVehicle;
use super::kernel::{self, PointOut, Tables, SETTLED};
use crate::error::{Error, Result};
pub use crate::map::{Backend, Precision};
use crate::model::Units;
use rayon::prelude::*;
use serde_json::json;
use std::path::Path;

pub mod part;
pub mod sign;
mod tables;
mod target;

pub(crate) use target::set;
pub use target::{
    glob, speed_too_high, speed_too_low, target, unit, GAxis, Target, MAX_SPEED, MIN_SPEED,
};

/// A map request over a vehicle of members.
#[derive(Debug, Clone)]
pub struct GeneralMap {
    pub vehicle: GeneralVehicle,
    /// x first (numpy's last axis).
    pub axes: Vec<GAxis>,
    pub fixed: Vec<(String, Target, f64)>,
    /// Units of speed on axes and fixed values.
    pub units: Units,
    /// Which hardware runs the kernel (default auto: a hardware GPU, else the CPU).
    pub backend: Backend,
    /// Precision of the CPU kernel (default f64; the GPU runs f32).
    pub precision: Precision,
}

/// Summary of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralMapSummary {
    pub points: usize,
    pub unstable: usize,
    pub seconds: f64,
    pub field: Vec<f32>,
    /// What ran: "cpu-f64 kernel", "cpu-f32 kernel", "gpu-f32 kernel (ADAPTER)" or
    /// "cpu-f64 reference".
    pub backend: String,
    /// Points whose kernel result was unsettled (near a boundary, QR not converged)
    /// and were recomputed by the f64 reference.
    pub recomputed: usize,
    /// Fallback notices (also printed once per process to stderr).
    pub notices: Vec<String>,
}

impl GeneralMapSummary {
    /// Where and how the map ran, for the summary line ("on the CPU in f64 (...)").
    pub fn engine(&self) -> String {
        if self.backend == REFERENCE {
            return "on the CPU in f64 (every eigenvalue of the state matrix)".into();
        }
        let one = |b: &str| match b.strip_prefix("gpu-f32 kernel ") {
            Some(adapter) => format!("on the GPU {adapter} in f32"),
            None if b == REFERENCE => {
                "on the CPU in f64 (every eigenvalue of the state matrix)".into()
            }
            None if b.starts_with("cpu-f32") => "on the CPU in f32".into(),
            None => "on the CPU in f64".into(),
        };
        // a merge of parts from several engines joins their names with " + ",
        // a GPU run that fell back to the CPU part way with ", then "
        let place = self
            .backend
            .split(" + ")
            .map(|b| {
                b.split(", then ")
                    .map(one)
                    .collect::<Vec<_>>()
                    .join(", then ")
            })
            .collect::<Vec<_>>()
            .join(" and ");
        format!(
            "{place} (general kernel: every eigenvalue by balanced Hessenberg QR; {} point{} near a boundary recomputed in f64 by the Schur path)",
            self.recomputed,
            if self.recomputed == 1 { "" } else { "s" }
        )
    }
}

/// The name of the f64 reference engine in [`GeneralMapSummary::backend`].
pub const REFERENCE: &str = "cpu-f64 reference";

/// Points per interrupt check and per GPU dispatch (at most).
const CHUNK: usize = 1 << 14;

enum Engine {
    Reference,
    Cpu(Precision, Box<Tables<f64>>),
    Gpu(Box<super::gpu::GeneralGpu>, Box<Tables<f64>>),
}

impl GeneralMap {
    /// Builds and checks a request: speed on an axis or fixed, each quantity once.
    pub fn new(
        vehicle: GeneralVehicle,
        axes: &[String],
        fixed: &[String],
        units: Units,
    ) -> Result<GeneralMap> {
        let flags = ["--x", "--y", "--z"];
        let axes = axes
            .iter()
            .zip(flags)
            .map(|(a, f)| GAxis::parse(&vehicle, a, f))
            .collect::<Result<Vec<_>>>()?;
        let mut fixed_v = Vec::new();
        for f in fixed {
            let (name, val) = f.split_once('=').ok_or_else(|| {
                Error::Request(format!("--fixed {f}: expected NAME=VALUE, e.g. speed=50"))
            })?;
            let t = target(&vehicle, name, "--fixed")?;
            let x = val
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    Error::Request(format!("--fixed {f}: VALUE must be a finite number"))
                })?;
            if t == Target::Speed && x <= 0.0 {
                return Err(Error::Request(format!("--fixed {f}: speed must be > 0")));
            }
            if t == Target::Speed && x < MIN_SPEED {
                return Err(Error::Request(format!("--fixed {f}: {}", speed_too_low())));
            }
            if t == Target::Speed && x > MAX_SPEED {
                return Err(Error::Request(format!("--fixed {f}: {}", speed_too_high())));
            }
            fixed_v.push((name.to_string(), t, x));
        }
        // each name with the flag that gave it and the file's quantities it sets
        let given: Vec<(&str, &str, Vec<String>)> = axes
            .iter()
            .zip(flags)
            .map(|(a, f)| (a.name.as_str(), f, a.target.quantities(&vehicle)))
            .chain(
                fixed_v
                    .iter()
                    .map(|f| (f.0.as_str(), "--fixed", f.1.quantities(&vehicle))),
            )
            .collect();
        for (i, (n, flag, qs)) in given.iter().enumerate() {
            if let Some((_, first, _)) = given[..i].iter().find(|(m, _, _)| m == n) {
                return Err(Error::Request(format!(
                    "{n} is given twice ({first} and {flag}): give each quantity once"
                )));
            }
            // a pattern and a name (or two patterns) that set one quantity
            for (m, first, ps) in &given[..i] {
                if let Some(q) = qs.iter().find(|q| ps.contains(q)) {
                    return Err(Error::Request(format!(
                        "{first} {m} and {flag} {n} both set {q}: give each quantity once (narrow the pattern)"
                    )));
                }
            }
        }
        let names: Vec<&str> = given.iter().map(|g| g.0).collect();
        if !names.contains(&"speed") {
            return Err(Error::Request(
                "speed is neither an axis nor fixed: give --x speed:START:END:COUNT or --fixed speed=VALUE".into(),
            ));
        }
        let mut base = vehicle.clone();
        for (n, t, x) in &fixed_v {
            set(&mut base, t, *x, &format!("--fixed {n}"))?;
        }
        for (a, flag) in axes.iter().zip(flags) {
            for x in [a.start, a.end] {
                set(
                    &mut base.clone(),
                    &a.target,
                    x,
                    &format!("{flag} {}", a.name),
                )?;
            }
        }
        let m = GeneralMap {
            vehicle: base,
            axes,
            fixed: fixed_v,
            units,
            backend: Backend::Auto,
            precision: Precision::F64,
        };
        m.check_corners()?;
        Ok(m)
    }

    /// Every corner of the grid gives a finite state matrix: an overflow (a
    /// stiffness of 1e308 on an axis) is refused before any work, naming the
    /// axes' values, not found at some point with "check the vehicle file".
    fn check_corners(&self) -> Result<()> {
        // each axis's ends, and where one end is 0 (a mass or damper of 0, a
        // first-order coordinate) the value next to it too: the rates rise
        // towards 0 and are bounded there, so the largest is at one of these
        let picks: Vec<Vec<usize>> = self
            .axes
            .iter()
            .map(|a| {
                let mut p = vec![0, a.count - 1];
                if a.value(0) == 0.0 && a.count > 2 {
                    p.push(1);
                }
                if a.value(a.count - 1) == 0.0 && a.count > 2 {
                    p.push(a.count - 2);
                }
                p
            })
            .collect();
        let mut corners: Vec<Vec<usize>> = vec![vec![]];
        for p in &picks {
            corners = corners
                .into_iter()
                .flat_map(|c| {
                    p.iter().map(move |&i| {
                        let mut c = c.clone();
                        c.push(i);
                        c
                    })
                })
                .collect();
        }
        for corner in corners {
            let values: Vec<f64> = self
                .axes
                .iter()
                .zip(&corner)
                .map(|(a, &i)| a.value(i))
                .collect();
            let (v, speed) = super::boundary::vehicle_at(self, &values)?;
            let place = format!("at the grid's corner {}", self.describe_point(&values));
            super::file::numerical_limits(&v, &place)?;
            let sm = super::assemble::real_state_matrix(&v, speed)?;
            if sm.a.iter().any(|x| !x.is_finite()) {
                return Err(Error::Request(format!(
                    "{place}: the state matrix overflows (non-finite entries): a value of the vehicle file, of an axis or of --fixed is beyond what the model can compute"
                )));
            }
            super::file::check_rates_of(&v, &sm, speed, &place)?;
        }
        Ok(())
    }

    /// The same request on another backend and CPU precision (`--backend`,
    /// `--precision`).
    pub fn with_backend(mut self, backend: Backend, precision: Precision) -> GeneralMap {
        self.backend = backend;
        self.precision = precision;
        self
    }

    /// Picks the engine; every fallback is one notice.
    fn engine(&self, notices: &mut Vec<String>) -> Result<Engine> {
        let tables = match self.kernel_tables()? {
            Ok(t) => Box::new(t),
            Err(why) => {
                notices.push(format!("{why}; mapping with the CPU f64 reference (Schur decomposition at every point)"));
                return Ok(Engine::Reference);
            }
        };
        let cpu = |t| Engine::Cpu(self.precision, t);
        if self.backend == Backend::Cpu {
            return Ok(cpu(tables));
        }
        // auto with a software adapter: the CPU, without building the shader for it
        // (lavapipe takes seconds to compile the general kernel)
        if self.backend == Backend::Auto {
            if let Some(a) = crate::gpu::probe() {
                let info = a.get_info();
                if info.device_type == wgpu::DeviceType::Cpu {
                    notices.push(format!(
                        "only a software GPU adapter ({}) found; using the CPU backend, which is faster (--backend gpu forces the adapter)",
                        info.name
                    ));
                    return Ok(cpu(tables));
                }
            }
        }
        Ok(match super::gpu::GeneralGpu::open() {
            Ok(Some(g)) => {
                if self.backend == Backend::Auto && g.is_software() {
                    notices.push(format!(
                        "only a software GPU adapter ({}) found; using the CPU backend, which is faster (--backend gpu forces the adapter)",
                        g.info.name
                    ));
                    cpu(tables)
                } else {
                    Engine::Gpu(Box::new(g), tables)
                }
            }
            Ok(None) => {
                notices.push("no GPU adapter found; using the CPU backend".into());
                cpu(tables)
            }
            Err(e) => {
                notices.push(format!("GPU unusable ({e}); using the CPU backend"));
                cpu(tables)
            }
        })
    }

    pub fn shape(&self) -> Vec<usize> {
        self.axes.iter().rev().map(|a| a.count).collect()
    }

    fn speed_to_file_units(&self, s: f64) -> f64 {
        super::boundary::speed_to_file_units(self, s)
    }

    /// The largest growth rate (1/s) and the number of unstable modes at one point.
    pub fn point(&self, index: usize) -> Result<(f64, usize)> {
        let modes = self.spectrum_at(&self.values_at(index))?;
        Ok((largest_growth(&modes), unstable_count(&modes)))
    }

    /// The axis values of grid point `index` (C order, x fastest), first axis first.
    pub fn values_at(&self, index: usize) -> Vec<f64> {
        let mut rest = index;
        self.axes
            .iter()
            .map(|a| {
                let i = rest % a.count;
                rest /= a.count;
                a.value(i)
            })
            .collect()
    }

    /// The vehicle at one grid point (C order, x fastest) and its speed in the
    /// vehicle file's length unit per second.
    pub fn point_vehicle(&self, index: usize) -> Result<(GeneralVehicle, f64)> {
        super::boundary::vehicle_at(self, &self.values_at(index))
    }

    /// The point of the grid at the axis values, for messages: `speed = 5,
    /// front.f11 = 1e+299 (with --fixed g = 0.5)`.
    pub fn describe_point(&self, values: &[f64]) -> String {
        let at: Vec<String> = self
            .axes
            .iter()
            .zip(values)
            .map(|(a, x)| format!("{} = {}", a.name, crate::error::num(*x)))
            .collect();
        let fixed: Vec<String> = self
            .fixed
            .iter()
            .map(|f| format!("--fixed {} = {}", f.0, crate::error::num(f.2)))
            .collect();
        if fixed.is_empty() {
            at.join(", ")
        } else {
            format!("{} (with {})", at.join(", "), fixed.join(", "))
        }
    }

    /// The f64 reference's physical eigenvalues at the axis values; a numerical
    /// failure names the grid point.
    pub fn spectrum_at(&self, values: &[f64]) -> Result<Vec<Mode>> {
        let (v, speed) = super::boundary::vehicle_at(self, values)?;
        spectrum(&v, speed).map_err(|e| match e {
            Error::Numerical(m) => Error::Numerical(format!(
                "at the grid point {}: {m}",
                self.describe_point(values)
            )),
            other => other,
        })
    }

    /// Every point, in C order (x fastest), on the chosen backend: the general
    /// kernel, with unsettled points recomputed by the f64 reference, or the
    /// reference alone where the kernel cannot take the map (one notice).
    pub fn run(&self) -> Result<GeneralMapSummary> {
        self.run_points(0..self.points())
    }

    /// Points of the grid (the product of the axis counts).
    pub fn points(&self) -> usize {
        self.axes.iter().map(|a| a.count).product()
    }

    /// Rows of the grid: points per x line (the first axis's count) and their
    /// number (the other axes' counts multiplied), the rows a split run
    /// (`--tile`) divides.
    pub fn rows(&self) -> (usize, usize) {
        let nx = self.axes.first().map_or(1, |a| a.count);
        (nx, self.points() / nx)
    }

    /// [`GeneralMap::run`] over the points `range` only (C order, x fastest):
    /// the summary's field and counts are those of the range. Each point's value
    /// is the same whatever the range (every point is computed alone).
    pub fn run_points(&self, range: std::ops::Range<usize>) -> Result<GeneralMapSummary> {
        let start = std::time::Instant::now();
        let n: usize = self.points();
        assert!(
            range.start <= range.end && range.end <= n,
            "points out of the grid"
        );
        if n > 1 << 26 {
            return Err(Error::Request(format!(
                "grid of {n} points: the f64 path for vehicles of members handles at most {} points",
                1u64 << 26
            )));
        }
        let mut notices = Vec::new();
        let mut engine = self.engine(&mut notices)?;
        let note = |n: &str| {
            if crate::gpu::first_notice(n) {
                crate::output::note(&format!("huntmap: {n}"));
            }
        };
        for n in &notices {
            note(n);
        }
        let mut backend = match &engine {
            Engine::Reference => REFERENCE.to_string(),
            Engine::Cpu(Precision::F64, _) => "cpu-f64 kernel".into(),
            Engine::Cpu(Precision::F32, _) => "cpu-f32 kernel".into(),
            Engine::Gpu(g, _) => format!("gpu-f32 kernel ({})", g.describe()),
        };
        let mut uploaded = None;
        if let Engine::Gpu(g, t) = &engine {
            match g.upload(&t.cast::<f32>()) {
                Ok(u) => uploaded = Some(u),
                Err(e) => {
                    let msg = format!("GPU unusable ({e}); using the CPU backend");
                    note(&msg);
                    notices.push(msg);
                    let Engine::Gpu(_, t) = engine else {
                        unreachable!()
                    };
                    engine = Engine::Cpu(self.precision, t);
                    backend = format!("cpu-{} kernel", precision_name(self.precision));
                }
            }
        }
        let t32 = match &engine {
            Engine::Cpu(Precision::F32, t) | Engine::Gpu(_, t) => Some(t.cast::<f32>()),
            _ => None,
        };
        let mut field = vec![0f32; range.len()];
        let (mut unstable, mut recomputed) = (0, 0);
        let mut first = range.start;
        while first < range.end {
            crate::output::check_interrupt()?;
            let count = CHUNK.min(range.end - first);
            let outs: Option<Vec<PointOut>> = match &engine {
                Engine::Reference => None,
                Engine::Cpu(Precision::F64, t) => Some(kernel::run(t, first, count)),
                Engine::Cpu(Precision::F32, _) => {
                    Some(kernel::run(t32.as_ref().expect("f32 tables"), first, count))
                }
                Engine::Gpu(g, _) => {
                    match g.run(uploaded.as_ref().expect("uploaded"), first, count) {
                        Ok(o) => Some(o),
                        Err(e) => {
                            // a signal during the wait: stop, recompute nothing
                            crate::output::check_interrupt()?;
                            // the rest on the CPU twin, in the chosen precision
                            let msg = format!(
                                "GPU failed ({e}); the remaining {} points on the CPU",
                                range.end - first
                            );
                            note(&msg);
                            notices.push(msg);
                            let Engine::Gpu(_, t) = engine else {
                                unreachable!()
                            };
                            engine = Engine::Cpu(self.precision, t);
                            backend = format!(
                                "{backend}, then cpu-{} kernel",
                                precision_name(self.precision)
                            );
                            continue;
                        }
                    }
                }
            };
            let results: Vec<(f64, usize)> = match outs {
                None => (first..first + count)
                    .into_par_iter()
                    .map(|i| self.point(i))
                    .collect::<Result<Vec<_>>>()?,
                Some(outs) => {
                    let redo: Vec<usize> =
                        (0..count).filter(|&k| outs[k].status != SETTLED).collect();
                    recomputed += redo.len();
                    let exact = redo
                        .par_iter()
                        .map(|&k| self.point(first + k))
                        .collect::<Result<Vec<_>>>()?;
                    let mut r: Vec<(f64, usize)> = outs
                        .iter()
                        .map(|o| (o.growth, o.unstable as usize))
                        .collect();
                    for (&k, e) in redo.iter().zip(exact) {
                        r[k] = e;
                    }
                    r
                }
            };
            for (k, (g, c)) in results.into_iter().enumerate() {
                field[first - range.start + k] = g as f32;
                unstable += usize::from(c > 0);
            }
            first += count;
        }
        Ok(GeneralMapSummary {
            points: range.len(),
            unstable,
            seconds: start.elapsed().as_secs_f64(),
            field,
            backend,
            recomputed,
            notices,
        })
    }

    /// The field (float32 .npy, shape (nz, ny, nx)) and its JSON sidecar, complete
    /// and not yet committed: the caller commits them with its other outputs.
    pub fn field_files(
        &self,
        s: &GeneralMapSummary,
        path: &Path,
    ) -> Result<Vec<crate::output::AtomicFile>> {
        let mut w = crate::output::NpyWriter::create(path, &self.shape())?;
        w.write(&s.field)?;
        let mut side = crate::general::boundary::axes_schema(self, |t| {
            unit(t, self.units, self.vehicle.units)
        });
        for (k, v) in [
            ("vehicle", json!(self.vehicle.name)),
            (
                "model",
                json!("members and elements (docs/GENERAL_MODEL.md), CPU f64"),
            ),
            (
                "quantity",
                json!("largest growth rate Re s of the physical modes, 1/s"),
            ),
            ("shape", json!(self.shape())),
            ("points", json!(s.points)),
            ("unstable_points", json!(s.unstable)),
            ("backend", json!(s.backend)),
            ("recomputed_points", json!(s.recomputed)),
        ] {
            side[k] = v;
        }
        let sidecar = crate::output::sidecar_path(path);
        Ok(vec![
            w.into_file()?,
            crate::output::json_file(&sidecar, &side)?,
        ])
    }
}

fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    }
}
