//! The CPU backend: the stability kernel's Rust twin, run over a tile on all cores.

pub mod lanes;
pub mod real;
pub mod sign;
pub mod stability;

use rayon::prelude::*;
use real::Real;
use stability::{stability_run, Setup, OUT_WIDTH};

/// Evaluates every point of a tile: `setup.n_groups` slots x `ys.len()` rows x
/// `xs.len()` columns, OUT_WIDTH values each, in that (C) order, stored as f32 like
/// the shader's output. Rows go to rayon's threads; each row is one run (the
/// shader's runs are RUN points long).
pub fn run_tile<T: Real>(setup: &Setup<T>, xs: &[T], ys: &[T]) -> Vec<f32> {
    let nx = setup.nx as usize;
    let ny = setup.ny as usize;
    let slots = setup.n_groups as usize;
    let mut out = vec![0.0f32; slots * ny * nx * OUT_WIDTH];
    out.par_chunks_mut(nx * OUT_WIDTH)
        .enumerate()
        .for_each_init(
            || vec![T::ZERO; nx * OUT_WIDTH],
            |row_buf, (row, chunk)| {
                let (slot, iy) = (row / ny, row % ny);
                stability_run(setup, xs, ys, slot, iy, 0, nx, row_buf);
                for (o, v) in chunk.iter_mut().zip(row_buf.iter()) {
                    *o = v.to_f64() as f32;
                }
            },
        );
    out
}
