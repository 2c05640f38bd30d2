//! `huntmap map` for a vehicle of members and elements: the largest growth rate over
//! a grid of speed and any member or element property (`--y primary.stiffness:1e5:1e8:512:log`).
//!
//! Engines ([`GeneralMap::with_backend`]): the general kernel ([`super::kernel`]) on
//! the GPU (f32, `shaders/general.wgsl`) or its CPU twin (f32 or f64), each point's
//! unsettled result recomputed by the f64 reference ([`GeneralMap::point`]:
//! `analysis::spectrum`, nalgebra's residual-checked Schur decomposition); the
//! reference alone for vehicles with loss factors (complex state matrices), more than
//! [`super::kernel::MAX_DOF`] degrees of freedom or tables over [`super::kernel::MAX_TABLE`].

use super::analysis::{largest_growth, spectrum, unstable_count};
use super::file::GeneralVehicle;
use super::kernel::{self, Cluster, PointOut, Tables, SETTLED};
use crate::error::{Error, Result};
pub use crate::map::{Backend, Precision};
use crate::model::{Units, FT};
use rayon::prelude::*;
use serde_json::json;
use std::path::Path;

/// What an axis or fixed value sets.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// Speed, in the `--units` of the command (ft/s or m/s).
    Speed,
    /// `NAME.KEY` of members (several where NAME holds a `*`).
    Member(Vec<usize>, &'static str),
    /// `NAME.KEY` of elements (several where NAME holds a `*`).
    Element(Vec<usize>, &'static str),
}

const MEMBER_KEYS: &[&str] = &["x", "mass", "yaw_inertia"];
const WHEELSET_KEYS: &[&str] = &[
    "rolling_radius",
    "half_gauge",
    "conicity",
    "f11",
    "f22",
    "gravitational_stiffness",
];
const SPRING_KEYS: &[&str] = &["stiffness", "loss_factor"];
const DAMPER_KEYS: &[&str] = &["damping"];

/// Resolves `speed` or `NAME.KEY` against the vehicle; `flag` names it in errors.
pub fn target(v: &GeneralVehicle, name: &str, flag: &str) -> Result<Target> {
    if name == "speed" {
        return Ok(Target::Speed);
    }
    let all = || {
        let mut names = vec!["speed".to_string()];
        for m in &v.members {
            let keys = MEMBER_KEYS.iter().chain(if m.contact.is_some() {
                WHEELSET_KEYS
            } else {
                &[]
            });
            names.extend(keys.map(|k| format!("{}.{k}", m.name)));
        }
        for e in &v.elements {
            let keys = match e.kind {
                super::file::ElementKind::Spring => SPRING_KEYS,
                super::file::ElementKind::Damper => DAMPER_KEYS,
            };
            names.extend(keys.iter().map(|k| format!("{}.{k}", e.name)));
        }
        names
    };
    let unknown = || {
        let names = all();
        let nearest = names
            .iter()
            .min_by_key(|n| crate::vehicle::edit_distance(name, n))
            .cloned()
            .unwrap_or_default();
        Error::Request(format!(
            "{flag} {name}: unknown quantity of vehicle {}; did you mean `{nearest}`? (speed, MEMBER.{{{}}}, WHEELSET.{{{}}}, SPRING.{{{}}}, DAMPER.{{{}}})",
            v.name,
            MEMBER_KEYS.join(","),
            WHEELSET_KEYS.join(","),
            SPRING_KEYS.join(","),
            DAMPER_KEYS.join(",")
        ))
    };
    let (owner, key) = name.rsplit_once('.').ok_or_else(unknown)?;
    let members: Vec<usize> = (0..v.members.len())
        .filter(|&i| glob(owner, &v.members[i].name))
        .collect();
    let elements: Vec<usize> = (0..v.elements.len())
        .filter(|&i| glob(owner, &v.elements[i].name))
        .collect();
    if !members.is_empty() && elements.is_empty() {
        let wheelsets = members.iter().all(|&i| v.members[i].contact.is_some());
        let k = MEMBER_KEYS
            .iter()
            .chain(if wheelsets { WHEELSET_KEYS } else { &[] })
            .find(|k| **k == key)
            .ok_or_else(unknown)?;
        return Ok(Target::Member(members, k));
    }
    if !elements.is_empty() && members.is_empty() {
        let kind = v.elements[elements[0]].kind;
        if elements.iter().any(|&i| v.elements[i].kind != kind) {
            return Err(Error::Request(format!(
                "{flag} {name}: `{owner}` matches both springs and dampers; narrow the pattern"
            )));
        }
        let keys = match kind {
            super::file::ElementKind::Spring => SPRING_KEYS,
            super::file::ElementKind::Damper => DAMPER_KEYS,
        };
        let k = keys.iter().find(|k| **k == key).ok_or_else(unknown)?;
        return Ok(Target::Element(elements, k));
    }
    if !elements.is_empty() {
        return Err(Error::Request(format!(
            "{flag} {name}: `{owner}` matches both members and elements; narrow the pattern"
        )));
    }
    Err(unknown())
}

/// `pattern` with `*` standing for any run of characters matches `name`.
pub fn glob(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !name.starts_with(first) || name.len() < first.len() + last.len() || !name.ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(i) => rest = &rest[i + p.len()..],
            None => return false,
        }
    }
    true
}

/// Sets a property (not speed) to `x`, checking its rule.
pub(crate) fn set(v: &mut GeneralVehicle, t: &Target, x: f64, what: &str) -> Result<()> {
    let rule = |ok: bool, r: &str| {
        if ok {
            Ok(())
        } else {
            Err(Error::Request(format!("{what}: must be {r}, got {x}")))
        }
    };
    if !x.is_finite() {
        return Err(Error::Request(format!("{what}: must be finite, got {x}")));
    }
    match *t {
        Target::Speed => {}
        Target::Member(ref list, k) => {
            for &i in list {
                let m = &mut v.members[i];
                match k {
                    "x" => m.x = x,
                    "mass" => {
                        rule(x >= 0.0, ">= 0")?;
                        m.mass = x
                    }
                    "yaw_inertia" => {
                        rule(x >= 0.0, ">= 0")?;
                        m.yaw_inertia = x
                    }
                    _ => {
                        let c = m.contact.as_mut().expect("a wheelset key");
                        match k {
                            "rolling_radius" => {
                                rule(x > 0.0, "> 0")?;
                                c.rolling_radius = x
                            }
                            "half_gauge" => {
                                rule(x > 0.0, "> 0")?;
                                c.half_gauge = x
                            }
                            "conicity" => c.conicity = x,
                            "f11" => {
                                rule(x > 0.0, "> 0")?;
                                c.f11 = x
                            }
                            "f22" => {
                                rule(x > 0.0, "> 0")?;
                                c.f22 = x
                            }
                            _ => {
                                rule(x >= 0.0, ">= 0")?;
                                c.gravitational_stiffness = x
                            }
                        }
                    }
                }
            }
        }
        Target::Element(ref list, k) => {
            rule(x >= 0.0, ">= 0")?;
            for &i in list {
                let e = &mut v.elements[i];
                match k {
                    "loss_factor" => e.loss_factor = x,
                    _ => e.value = x,
                }
            }
        }
    }
    Ok(())
}

/// One axis: NAME:START:END:COUNT[:log].
#[derive(Debug, Clone, PartialEq)]
pub struct GAxis {
    pub name: String,
    pub target: Target,
    pub start: f64,
    pub end: f64,
    pub count: usize,
    pub log: bool,
}

impl GAxis {
    pub fn parse(v: &GeneralVehicle, s: &str, flag: &str) -> Result<GAxis> {
        let bad = |why: String| Error::Request(format!("{flag} {s}: {why}"));
        let f: Vec<&str> = s.split(':').collect();
        if !(4..=5).contains(&f.len()) {
            return Err(bad(format!(
                "has {} fields (expected NAME:START:END:COUNT[:log], e.g. speed:10:150:256)",
                f.len()
            )));
        }
        let target = target(v, f[0], flag)?;
        let num = |p: &str, w: &str| {
            p.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("{w} must be a finite number, got `{p}`")))
        };
        let (start, end) = (num(f[1], "START")?, num(f[2], "END")?);
        let count = f[3]
            .parse::<usize>()
            .ok()
            .filter(|n| (2..=65536).contains(n))
            .ok_or_else(|| {
                bad(format!(
                    "COUNT must be an integer from 2 to 65536, got `{}`",
                    f[3]
                ))
            })?;
        let log = match f.get(4) {
            None => false,
            Some(&"log") => true,
            Some(o) => return Err(bad(format!("the fifth field must be `log`, got `{o}`"))),
        };
        if start >= end {
            return Err(bad(format!("START {start} must be below END {end}")));
        }
        if log && start <= 0.0 {
            return Err(bad(format!(
                "a log axis cannot reach or cross zero, got START {start}"
            )));
        }
        if target == Target::Speed && start <= 0.0 {
            return Err(bad(format!(
                "speed must be > 0 (creep damping is singular at rest), got START {start}"
            )));
        }
        Ok(GAxis {
            name: f[0].to_string(),
            target,
            start,
            end,
            count,
            log,
        })
    }
    pub fn value(&self, i: usize) -> f64 {
        let t = i as f64 / (self.count - 1) as f64;
        if i + 1 == self.count {
            self.end
        } else if self.log {
            self.start * (self.end / self.start).powf(t)
        } else {
            self.start + (self.end - self.start) * t
        }
    }
}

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
        let place = match self.backend.strip_prefix("gpu-f32 kernel ") {
            Some(adapter) => format!("on the GPU {adapter} in f32"),
            None if self.backend.starts_with("cpu-f32") => "on the CPU in f32".into(),
            None => "on the CPU in f64".into(),
        };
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
            fixed_v.push((name.to_string(), t, x));
        }
        let names: Vec<&str> = axes
            .iter()
            .map(|a| a.name.as_str())
            .chain(fixed_v.iter().map(|f| f.0.as_str()))
            .collect();
        for (i, n) in names.iter().enumerate() {
            if names[..i].contains(n) {
                return Err(Error::Request(format!(
                    "{n} is given twice (axes and --fixed)"
                )));
            }
        }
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
        Ok(GeneralMap {
            vehicle: base,
            axes,
            fixed: fixed_v,
            units,
            backend: Backend::Auto,
            precision: Precision::F64,
        })
    }

    /// The same request on another backend and CPU precision (`--backend`,
    /// `--precision`).
    pub fn with_backend(mut self, backend: Backend, precision: Precision) -> GeneralMap {
        self.backend = backend;
        self.precision = precision;
        self
    }

    /// The members and elements one axis changes (None for speed); `x` of a member
    /// moves the elements attached to it too.
    fn items(&self, t: &Target) -> Option<(Vec<bool>, Vec<bool>)> {
        let v = &self.vehicle;
        let mut members = vec![false; v.members.len()];
        let mut elements = vec![false; v.elements.len()];
        match t {
            Target::Speed => return None,
            Target::Member(list, k) => {
                for &i in list {
                    members[i] = true;
                    if *k == "x" {
                        for (ei, e) in v.elements.iter().enumerate() {
                            if e.a == i || e.b == Some(i) {
                                elements[ei] = true;
                            }
                        }
                    }
                }
            }
            Target::Element(list, _) => {
                for &i in list {
                    elements[i] = true;
                }
            }
        }
        Some((members, elements))
    }

    /// The kernel's tables in f64 (see [`super::kernel`]), or why the kernel cannot
    /// take this map (then the f64 reference runs).
    pub fn kernel_tables(&self) -> Result<std::result::Result<Tables<f64>, String>> {
        let v = &self.vehicle;
        let n = v.dof();
        if n > kernel::MAX_DOF {
            return Ok(Err(format!(
                "vehicle {} has {n} degrees of freedom, the general kernel at most {}",
                v.name,
                kernel::MAX_DOF
            )));
        }
        let loss_axis = self
            .axes
            .iter()
            .any(|a| matches!(a.target, Target::Element(_, "loss_factor")) && a.end > 0.0);
        if v.hysteretic() || loss_axis {
            return Ok(Err(format!(
                "vehicle {} has loss factors (a complex state matrix), which the general kernel does not take",
                v.name
            )));
        }
        let mut counts = [1usize; 3];
        for (k, a) in self.axes.iter().enumerate() {
            counts[k] = a.count;
        }
        // clusters: axes whose members or elements overlap share one table
        let items: Vec<Option<(Vec<bool>, Vec<bool>)>> =
            self.axes.iter().map(|a| self.items(&a.target)).collect();
        let overlap = |a: &(Vec<bool>, Vec<bool>), b: &(Vec<bool>, Vec<bool>)| {
            a.0.iter().zip(&b.0).any(|(x, y)| *x && *y)
                || a.1.iter().zip(&b.1).any(|(x, y)| *x && *y)
        };
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for k in 0..self.axes.len() {
            let Some(ik) = &items[k] else { continue };
            let hit: Vec<usize> = (0..groups.len())
                .filter(|&g| {
                    groups[g]
                        .iter()
                        .any(|&j| overlap(ik, items[j].as_ref().expect("non-speed")))
                })
                .collect();
            let mut merged = vec![k];
            for &g in hit.iter().rev() {
                merged.extend(groups.remove(g));
            }
            merged.sort_unstable();
            groups.push(merged);
        }
        let block = n + 3 * n * n;
        let configs: usize = 1 + groups
            .iter()
            .map(|g| g.iter().map(|&k| counts[k]).product::<usize>())
            .sum::<usize>();
        if configs.saturating_mul(block) > kernel::MAX_TABLE {
            return Ok(Err(format!(
                "the general kernel's tables for this grid would hold {configs} blocks of {block} values (axes on the same members or elements multiply), more than {}",
                kernel::MAX_TABLE
            )));
        }
        let mut data = vec![0.0; configs * block];
        let mut clusters = Vec::new();
        // base: everything no axis changes
        let (mut bm, mut be) = (vec![true; v.members.len()], vec![true; v.elements.len()]);
        for it in items.iter().flatten() {
            for (x, y) in bm.iter_mut().zip(&it.0) {
                *x &= !*y;
            }
            for (x, y) in be.iter_mut().zip(&it.1) {
                *x &= !*y;
            }
        }
        kernel::contribute(v, &bm, &be, &mut data[..block]);
        clusters.push(Cluster {
            offset: 0,
            strides: [0; 3],
        });
        let mut offset = block;
        for g in &groups {
            let (mut gm, mut ge) = (vec![false; v.members.len()], vec![false; v.elements.len()]);
            let mut strides = [0usize; 3];
            let mut stride = 1;
            for &k in g {
                let it = items[k].as_ref().expect("non-speed");
                for (x, y) in gm.iter_mut().zip(&it.0) {
                    *x |= *y;
                }
                for (x, y) in ge.iter_mut().zip(&it.1) {
                    *x |= *y;
                }
                strides[k] = stride;
                stride *= counts[k];
            }
            for c in 0..stride {
                let mut w = v.clone();
                for &k in g {
                    let a = &self.axes[k];
                    set(
                        &mut w,
                        &a.target,
                        a.value((c / strides[k]) % a.count),
                        &a.name,
                    )?;
                }
                let at = offset + c * block;
                kernel::contribute(&w, &gm, &ge, &mut data[at..at + block]);
            }
            clusters.push(Cluster { offset, strides });
            offset += stride * block;
        }
        let speed_axis = self.axes.iter().position(|a| a.target == Target::Speed);
        let inv_speed = match speed_axis {
            Some(k) => (0..self.axes[k].count)
                .map(|i| 1.0 / self.speed_to_file_units(self.axes[k].value(i)))
                .collect(),
            None => {
                let s = self
                    .fixed
                    .iter()
                    .find(|f| f.1 == Target::Speed)
                    .map(|f| f.2)
                    .unwrap_or(f64::NAN);
                vec![1.0 / self.speed_to_file_units(s)]
            }
        };
        Ok(Ok(Tables {
            n,
            counts,
            clusters,
            data,
            speed_axis,
            inv_speed,
        }))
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
        let m_s = match self.units {
            Units::Imperial => s * FT,
            Units::Si => s,
        };
        m_s / self.vehicle.units.length()
    }

    /// The largest growth rate (1/s) and the number of unstable modes at one point.
    pub fn point(&self, index: usize) -> Result<(f64, usize)> {
        let mut v = self.vehicle.clone();
        let mut speed = self
            .fixed
            .iter()
            .find(|f| f.1 == Target::Speed)
            .map(|f| f.2)
            .unwrap_or(f64::NAN);
        let mut rest = index;
        for a in &self.axes {
            let i = rest % a.count;
            rest /= a.count;
            let x = a.value(i);
            match a.target {
                Target::Speed => speed = x,
                ref t => set(&mut v, t, x, &a.name)?,
            }
        }
        let modes = spectrum(&v, self.speed_to_file_units(speed))?;
        Ok((largest_growth(&modes), unstable_count(&modes)))
    }

    /// Every point, in C order (x fastest), on the chosen backend: the general
    /// kernel, with unsettled points recomputed by the f64 reference, or the
    /// reference alone where the kernel cannot take the map (one notice).
    pub fn run(&self) -> Result<GeneralMapSummary> {
        let start = std::time::Instant::now();
        let n: usize = self.axes.iter().map(|a| a.count).product();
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
        let mut field = vec![0f32; n];
        let (mut unstable, mut recomputed) = (0, 0);
        let mut first = 0;
        while first < n {
            crate::output::check_interrupt()?;
            let count = CHUNK.min(n - first);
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
                            // the rest on the CPU twin, in the chosen precision
                            let msg = format!(
                                "GPU failed ({e}); the remaining {} points on the CPU",
                                n - first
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
                field[first + k] = g as f32;
                unstable += usize::from(c > 0);
            }
            first += count;
        }
        Ok(GeneralMapSummary {
            points: n,
            unstable,
            seconds: start.elapsed().as_secs_f64(),
            field,
            backend,
            recomputed,
            notices,
        })
    }

    /// Writes the field (float32 .npy, shape (nz, ny, nx)) and its JSON sidecar.
    pub fn write(&self, s: &GeneralMapSummary, path: &Path) -> Result<()> {
        let mut w = crate::output::NpyWriter::create(path, &self.shape())?;
        w.write(&s.field)?;
        let side = json!({
            "vehicle": self.vehicle.name,
            "model": "members and elements (docs/GENERAL_MODEL.md), CPU f64",
            "quantity": "largest growth rate Re s of the physical modes, 1/s",
            "shape": self.shape(),
            "axes": self.axes.iter().map(|a| json!({
                "name": a.name, "start": a.start, "end": a.end, "count": a.count, "log": a.log,
                "unit": unit(&a.target, self.units, self.vehicle.units),
            })).collect::<Vec<_>>(),
            "fixed": self.fixed.iter().map(|f| json!({"name": f.0, "value": f.2, "unit": unit(&f.1, self.units, self.vehicle.units)})).collect::<Vec<_>>(),
            "points": s.points,
            "unstable_points": s.unstable,
            "backend": s.backend,
            "recomputed_points": s.recomputed,
        });
        let sidecar = crate::output::sidecar_path(path);
        w.finish()?;
        crate::output::write_json(&sidecar, &side)
    }
}

fn precision_name(p: Precision) -> &'static str {
    match p {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    }
}

/// The unit of a quantity on an axis.
pub fn unit(t: &Target, speed_units: Units, file: Units) -> &'static str {
    let si = file == Units::Si;
    match t {
        Target::Speed => match speed_units {
            Units::Imperial => "ft/s",
            Units::Si => "m/s",
        },
        Target::Member(_, k) => match *k {
            "x" | "rolling_radius" | "half_gauge" => {
                if si {
                    "m"
                } else {
                    "ft"
                }
            }
            "mass" => {
                if si {
                    "kg"
                } else {
                    "slug"
                }
            }
            "yaw_inertia" => {
                if si {
                    "kg m^2"
                } else {
                    "slug ft^2"
                }
            }
            "conicity" => "-",
            "f11" | "f22" => {
                if si {
                    "N"
                } else {
                    "lbf"
                }
            }
            _ => {
                if si {
                    "N/m"
                } else {
                    "lbf/ft"
                }
            }
        },
        Target::Element(_, k) => match *k {
            "loss_factor" => "-",
            "stiffness" => {
                if si {
                    "N/m (N m/rad for yaw)"
                } else {
                    "lbf/ft (lbf ft/rad for yaw)"
                }
            }
            _ => {
                if si {
                    "N s/m (N m s/rad for yaw)"
                } else {
                    "lbf s/ft (lbf ft s/rad for yaw)"
                }
            }
        },
    }
}
