//! The CPU backend: the stability kernel's Rust twin, run over a tile on all cores.

pub mod real;
pub mod stability;

use rayon::prelude::*;
use real::Real;
use stability::{stability_run, Setup, OUT_WIDTH};

/// Evaluates every point of a tile: `setup.n_groups` slots x `ys.len()` rows x
/// `xs.len()` columns, OUT_WIDTH values each, in that (C) order. Rows go to rayon's
/// threads; each row is one run (the shader's runs are RUN points long).
pub fn run_tile<T: Real>(setup: &Setup<T>, xs: &[T], ys: &[T]) -> Vec<T> {
    let nx = setup.nx as usize;
    let ny = setup.ny as usize;
    let slots = setup.n_groups as usize;
    let mut out = vec![T::ZERO; slots * ny * nx * OUT_WIDTH];
    out.par_chunks_mut(nx * OUT_WIDTH)
        .enumerate()
        .for_each(|(row, chunk)| {
            let (slot, iy) = (row / ny, row % ny);
            stability_run(setup, xs, ys, slot, iy, 0, nx, chunk);
        });
    out
}
