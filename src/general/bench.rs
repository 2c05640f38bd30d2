//! The general kernel's benchmark (issue #13): the 14-DOF `bogie-vehicle` over
//! speed x primary longitudinal stiffness, on every engine this machine has: the f64
//! reference (nalgebra Schur at every point), the CPU twin in f64 and f32, and the
//! GPU kernel where an adapter exists (software adapters included, labelled).
//! `bench/numpy_general.py` times a batched `numpy.linalg.eigvals` of the same
//! state matrices in the same run (it runs `huntmap map` on this grid, and
//! rebuilds the matrices from the vehicle file in numpy).
//!
//! Wire-up (`huntmap bench`): `general_throughput(GRID_SIZE, 3)` and print each
//! [`GeneralRate`] with [`GeneralRate::line`]; then [`sign_throughput`], the sign
//! kernel (`GeneralMap::run_sign`: the number of unstable eigenvalues per point,
//! not the spectrum), printed with [`SignRate::line`].

use super::map::{Backend, GeneralMap, Precision};
use crate::bench::{cpu_seconds, min_median};
use crate::error::Result;
use crate::model::Units;

/// The benchmark grid's default size per axis (size x size points).
pub const GRID_SIZE: usize = 64;

/// The benchmark's axes at `size` points per axis (`huntmap map --vehicle
/// bogie-vehicle --x ... --y ...` gives the same grid).
pub fn grid_axes(size: usize) -> [String; 2] {
    [
        format!("speed:20:150:{size}"),
        format!("*primary-longitudinal.stiffness:1e5:1e8:{size}:log"),
    ]
}

/// The benchmark's map on one engine.
pub fn bench_map(size: usize, backend: Backend, precision: Precision) -> Result<GeneralMap> {
    let v = super::builtin("bogie-vehicle").expect("built-in")?;
    Ok(GeneralMap::new(v, &grid_axes(size), &[], Units::Si)?.with_backend(backend, precision))
}

/// One engine's rate.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralRate {
    /// As [`super::map::GeneralMapSummary::backend`].
    pub engine: String,
    pub points: usize,
    /// Best and median of the repeats.
    pub points_per_s: (f64, f64),
    pub points_per_cpu_s: (f64, f64),
    /// Points recomputed by the f64 reference (near a boundary).
    pub recomputed: usize,
    pub unstable: usize,
}

impl GeneralRate {
    pub fn line(&self) -> String {
        format!(
            "general {:<44} {:>7} points: {:>9.0} points/s (median {:.0}), {:>9.0} points per CPU-second; {} recomputed, {} unstable",
            self.engine,
            self.points,
            self.points_per_s.0,
            self.points_per_s.1,
            self.points_per_cpu_s.0,
            self.recomputed,
            self.unstable
        )
    }
}

fn rate(m: &GeneralMap, repeats: usize) -> Result<GeneralRate> {
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let c0 = cpu_seconds();
        let s = m.run()?;
        cpu.push((cpu_seconds() - c0).max(1e-9));
        wall.push(s.seconds.max(1e-9));
        last = Some(s);
    }
    let s = last.expect("one run");
    let p = s.points as f64;
    let (wmin, wmed) = min_median(&wall);
    let (cmin, cmed) = min_median(&cpu);
    Ok(GeneralRate {
        engine: s.backend,
        points: s.points,
        points_per_s: (p / wmin, p / wmed),
        points_per_cpu_s: (p / cmin, p / cmed),
        recomputed: s.recomputed,
        unstable: s.unstable,
    })
}

/// Rates of the reference, the CPU twin in f64 and f32 and the GPU (when an
/// adapter exists) on the `size` x `size` benchmark grid, `repeats` runs each (the
/// reference once: it is slow).
pub fn general_throughput(size: usize, repeats: usize) -> Result<Vec<GeneralRate>> {
    let mut out = Vec::new();
    // the f64 reference point by point on all threads, then the kernel's engines
    let m = bench_map(size, Backend::Cpu, Precision::F64)?;
    out.push(reference_rate(&m)?);
    out.push(rate(&m, repeats)?);
    out.push(rate(
        &bench_map(size, Backend::Cpu, Precision::F32)?,
        repeats,
    )?);
    if crate::gpu::probe().is_some() {
        let g = bench_map(size, Backend::Gpu, Precision::F32)?;
        let r = rate(&g, repeats)?;
        if r.engine.starts_with("gpu") {
            out.push(r);
        }
    }
    Ok(out)
}

/// The f64 reference (`GeneralMap::point` at every point, rayon).
fn reference_rate(m: &GeneralMap) -> Result<GeneralRate> {
    use rayon::prelude::*;
    let n: usize = m.shape().iter().product();
    let (w0, c0) = (std::time::Instant::now(), cpu_seconds());
    let r = (0..n)
        .into_par_iter()
        .map(|i| m.point(i))
        .collect::<Result<Vec<_>>>()?;
    let (wall, cpu) = (w0.elapsed().as_secs_f64(), (cpu_seconds() - c0).max(1e-9));
    let p = n as f64;
    Ok(GeneralRate {
        engine: super::map::REFERENCE.to_string(),
        points: n,
        points_per_s: (p / wall, p / wall),
        points_per_cpu_s: (p / cpu, p / cpu),
        recomputed: 0,
        unstable: r.iter().filter(|x| x.1 > 0).count(),
    })
}

/// Writes the benchmark grid's state matrices, as the kernel builds them in f64, to
/// `path` as a float64 .npy of shape (points, states, states) (C order, x fastest),
/// for comparing numpy's eigenvalues with the kernel's. Returns the point count.
pub fn write_state_matrices(size: usize, path: &std::path::Path) -> Result<usize> {
    let m = bench_map(size, Backend::Cpu, Precision::F64)?;
    let t = m.kernel_tables()?.map_err(crate::error::Error::Request)?;
    let n = t.points();
    let mut bytes = Vec::new();
    let mut s0 = 0;
    for i in 0..n {
        let (s, a) = super::kernel::point_state_matrix(&t, i)
            .ok_or_else(|| crate::error::Error::Numerical(format!("point {i}: no state matrix")))?;
        s0 = s;
        for x in a {
            bytes.extend_from_slice(&x.to_le_bytes());
        }
    }
    let mut header =
        format!("{{'descr': '<f8', 'fortran_order': False, 'shape': ({n}, {s0}, {s0}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend_from_slice(&(header.len() as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend_from_slice(&bytes);
    crate::output::write_atomic(path, &out)?;
    Ok(n)
}

/// The sign kernel's rate (`GeneralMap::run_sign`, undecided points by the full
/// path included).
#[derive(Debug, Clone, PartialEq)]
pub struct SignRate {
    pub points: usize,
    /// Best and median of the repeats.
    pub points_per_s: (f64, f64),
    pub points_per_cpu_s: (f64, f64),
    /// Points the sign kernel left undecided (recomputed by the full kernel's QR),
    /// of which `reference` went on to the f64 Schur reference.
    pub undecided: usize,
    pub reference: usize,
    /// Points decided by interpolation along speed / by their own polynomial.
    pub interpolated: usize,
    pub per_point: usize,
    pub unstable: usize,
}

impl SignRate {
    pub fn line(&self) -> String {
        format!(
            "general {:<44} {:>7} points: {:>9.0} points/s (median {:.0}), {:>9.0} points per CPU-second (median {:.0}); {} undecided ({} of them by the f64 reference), {} unstable; stability count only, no spectrum ({} points interpolated along speed, {} from their own polynomial)",
            super::map::sign::SIGN_ENGINE,
            self.points,
            self.points_per_s.0,
            self.points_per_s.1,
            self.points_per_cpu_s.0,
            self.points_per_cpu_s.1,
            self.undecided,
            self.reference,
            self.unstable,
            self.interpolated,
            self.per_point
        )
    }
}

/// The sign kernel on the `size` x `size` benchmark grid, `repeats` runs.
pub fn sign_throughput(size: usize, repeats: usize) -> Result<SignRate> {
    let m = bench_map(size, Backend::Cpu, Precision::F64)?;
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let (w0, c0) = (std::time::Instant::now(), cpu_seconds());
        let s = m.run_sign()?;
        cpu.push((cpu_seconds() - c0).max(1e-9));
        wall.push(w0.elapsed().as_secs_f64().max(1e-9));
        last = Some(s);
    }
    let s = last.expect("one run");
    let p = s.points as f64;
    let (wmin, wmed) = min_median(&wall);
    let (cmin, cmed) = min_median(&cpu);
    Ok(SignRate {
        points: s.points,
        points_per_s: (p / wmin, p / wmed),
        points_per_cpu_s: (p / cmin, p / cmed),
        undecided: s.undecided,
        reference: s.reference,
        interpolated: s.interpolated,
        per_point: s.per_point,
        unstable: s.unstable,
    })
}
