//! The GPU's compact output (`main_compact` in shaders/stability.wgsl: the largest
//! growth rate and a label byte per point and group) against the CPU twin and
//! against the GPU's full output, its size, and the pipeline of tiles in flight.
//! Skips without an adapter (fails in CI without one), as the other GPU tests do.

mod common;

use huntmap::cpu::stability::Setup;
use huntmap::gpu::{readback_bytes, GpuContext, IN_FLIGHT};
use huntmap::grid::Grid;
use huntmap::kernel::{label, label_byte, points_from_values, OutPoint, COMPACT_BYTES};
use huntmap::map::{map_grid, to_point, Backend, MapOptions, MapSummary, Precision};
use huntmap::model::Group;
use huntmap::vehicle::builtin;

const GROUPS: [Group; 2] = [Group::Lateral, Group::Yaw];

/// The planes of the tests (tests/common).
fn planes() -> Vec<(&'static str, Grid)> {
    common::mapper_planes()
}

/// The kernel's set-up of a whole plane, both groups, in f32: (setup, xs, ys).
fn plane_setup(grid: &Grid) -> (Setup<f32>, Vec<f32>, Vec<f32>) {
    let v = builtin();
    let base = grid.base_params(&v, GROUPS[0]).unwrap();
    let f32s = |i| -> Vec<f32> {
        grid.model_values(i, &v)
            .unwrap()
            .into_iter()
            .map(|x| x as f32)
            .collect()
    };
    let s = Setup {
        base: to_point(&base),
        rho_b: [v.rho_b(GROUPS[0]) as f32, v.rho_b(GROUPS[1]) as f32],
        n_groups: 2,
        x_param: grid.axes[0].quantity.param() as u32,
        y_param: grid.axes[1].quantity.param() as u32,
        nx: grid.nx() as u32,
        ny: grid.ny() as u32,
    };
    (s, f32s(0), f32s(1))
}

/// The GPU, or None (skipped) where there is no adapter.
fn gpu(what: &str) -> Option<GpuContext> {
    let ctx = GpuContext::open().expect("the adapter opens");
    let backend = ctx
        .as_ref()
        .map_or("cpu".to_string(), |c| format!("gpu ({})", c.describe()));
    common::got_gpu(&backend, what).then(|| ctx.unwrap())
}

#[test]
fn compact_output_equals_the_cpu_twin_off_the_boundaries() {
    let Some(mut ctx) = gpu("gpu_compact: compact output vs the CPU twin") else {
        return;
    };
    for (name, grid) in planes() {
        let (s, xs, ys) = plane_setup(&grid);
        let (growth, labels) = ctx.run_tile_compact(&s, &xs, &ys).unwrap();
        let (nx, ny) = (grid.nx(), grid.ny());
        assert_eq!(growth.len(), 2 * nx * ny, "{name}");
        assert_eq!(labels.len(), 2 * nx * ny, "{name}");
        // the scalar CPU twin in f32, function for function the shader
        let twin = points_from_values(&huntmap::cpu::run_tile(&s, &xs, &ys));
        let (mut compared, mut unstable, mut failed) = (0, 0, 0);
        let mut tops = [0usize; 3];
        for slot in 0..2 {
            for iy in 0..ny {
                for ix in 0..nx {
                    let k = (slot * ny + iy) * nx + ix;
                    let (g, l, t) = (growth[k], labels[k], twin[k]);
                    if l == label::FAILED || t.is_failed() {
                        // either side's roots failed: the host recomputes in f64
                        failed += 1;
                        continue;
                    }
                    // off every boundary: of the sign of the largest growth rate and of
                    // the label (constituents present, unstable, which is the largest)
                    if common::near_boundary(&twin, (nx, ny), slot, (ix, iy), |o| {
                        (o.growth > 0.0, label_byte(o))
                    }) {
                        continue;
                    }
                    let scale = t.growth.hypot(t.frequency).max(1e-3);
                    assert!(
                        (g - t.growth).abs() <= 1e-4 * scale,
                        "{name} ({slot},{ix},{iy}): gpu {g} vs twin {t:?}"
                    );
                    assert_eq!(g > 0.0, t.growth > 0.0, "{name} ({slot},{ix},{iy})");
                    assert_eq!(
                        l,
                        label_byte(&t),
                        "{name} ({slot},{ix},{iy}): gpu label {l:#010b}, twin {t:?}"
                    );
                    compared += 1;
                    unstable += usize::from(g > 0.0);
                    tops[(l & 3) as usize] += 1;
                }
            }
        }
        let all = 2 * nx * ny;
        // the planes span both regions, and the comparison most of each plane
        assert!(
            compared > all / 2 && unstable > 100 && compared - unstable > 100,
            "{name}: {compared} compared of {all}, {unstable} unstable"
        );
        assert!(failed * 100 <= all, "{name}: {failed} failed of {all}");
        // the label's "largest is the body / wheelset constituent" bits are exercised
        assert!(tops[1] + tops[2] > 0, "{name}: tops {tops:?}");
    }
}

#[test]
fn compact_output_is_the_full_output_reduced_bit_for_bit() {
    let Some(mut ctx) = gpu("gpu_compact: compact vs full GPU output") else {
        return;
    };
    for (name, grid) in planes() {
        let (s, xs, ys) = plane_setup(&grid);
        let full = ctx.run_tile(&s, &xs, &ys).unwrap();
        let (growth, labels) = ctx.run_tile_compact(&s, &xs, &ys).unwrap();
        assert_eq!(full.len(), growth.len());
        for (k, o) in full.iter().enumerate() {
            assert_eq!(growth[k].to_bits(), o.growth.to_bits(), "{name} point {k}");
            assert_eq!(labels[k], label_byte(o), "{name} point {k}: {o:?}");
        }
    }
}

#[test]
fn compact_readback_is_at_most_5_bytes_per_point_and_group() {
    assert_eq!(COMPACT_BYTES, 5);
    assert_eq!(OutPoint::BYTES, 16);
    // the buffer sizes the GPU path allocates and reads back: rows of whole runs
    // of 16 points, 5 bytes each
    for (nx, ny, slots) in [(64, 64, 2), (1024, 1024, 1), (16, 1, 1), (4096, 3, 2)] {
        let points = (nx * ny * slots) as u64;
        assert_eq!(readback_bytes(nx, ny, slots, true), 5 * points);
        assert_eq!(readback_bytes(nx, ny, slots, false), 16 * points);
    }
    // a row that is not a whole number of runs pads its last run: 72 = 4.5 runs
    assert_eq!(readback_bytes(72, 64, 2, true), 80 * 5 * 64 * 2);
    // and what a map reads back, counted by the mapper
    let grid = planes().remove(3).1; // 64 x 64
    let opts = MapOptions {
        backend: Backend::Gpu,
        quiet: true,
        compact: true,
        ..MapOptions::default()
    };
    let s = map_grid(&builtin(), &grid, &GROUPS, &opts, |_| Ok(())).unwrap();
    if !common::got_gpu(&s.backend, "gpu_compact: bytes read back") {
        return;
    }
    let r = raw_stats(&grid, &opts);
    assert_eq!(r.0, 5 * 64 * 64 * 2, "compact bytes read back");
    let full = raw_stats(
        &grid,
        &MapOptions {
            compact: false,
            ..opts.clone()
        },
    );
    assert_eq!(full.0, 16 * 64 * 64 * 2, "full bytes read back");
    assert!(r.1 >= 0.0 && r.1 <= r.2, "host seconds {} of {}", r.1, r.2);
}

/// (bytes read back, host seconds, compute seconds) of a map of `grid`.
fn raw_stats(grid: &Grid, opts: &MapOptions) -> (u64, f64, f64) {
    let req = huntmap::tiles::TileRequest {
        vehicle: &builtin(),
        grid,
        groups: &GROUPS,
        options: opts,
    };
    let s = huntmap::tiles::map_tiles(&req, &mut huntmap::progress::TileBar::new(true), |_| Ok(()))
        .unwrap();
    (s.readback_bytes, s.host_seconds, s.compute_seconds)
}

/// Every value of every point of a map, as bits (NaN-safe), in map order.
fn field_bits(grid: &Grid, opts: &MapOptions) -> (Vec<u32>, MapSummary) {
    let (nx, ny) = (grid.nx(), grid.ny());
    let mut v = vec![0u32; 2 * nx * ny * 4];
    let s = map_grid(&builtin(), grid, &GROUPS, opts, |t| {
        for slot in 0..2 {
            for r in 0..t.rows {
                for ix in 0..nx {
                    let k = ((slot * ny + t.row0 + r) * nx + ix) * 4;
                    for (j, x) in t.value(slot, r, ix).to_array().iter().enumerate() {
                        v[k + j] = x.to_bits();
                    }
                }
            }
        }
        Ok(())
    })
    .unwrap();
    (v, s)
}

#[test]
fn tiles_in_flight_give_the_field_of_one_tile() {
    let grid = planes().remove(0).1; // 72 x 64
    for compact in [true, false] {
        let one = MapOptions {
            backend: Backend::Gpu,
            cpu_precision: Precision::F64,
            quiet: true,
            compact,
            ..MapOptions::default()
        };
        let (whole, s1) = field_bits(&grid, &one);
        if !common::got_gpu(&s1.backend, "gpu_compact: tiles in flight") {
            return;
        }
        let many = MapOptions {
            tile_points: Some(5 * grid.nx() + 3),
            ..one.clone()
        };
        let (tiled, s2) = field_bits(&grid, &many);
        assert_eq!(s1.tiles, 1);
        assert_eq!(s2.tiles, 13);
        assert!(s2.tiles > IN_FLIGHT);
        assert_eq!(s1.gpu_tiles_failed + s2.gpu_tiles_failed, 0);
        assert!(whole == tiled, "compact {compact}: the tiled field differs");
        if compact {
            // growth only: the compact tiles carry no frequency or constituents
            assert!(f32::from_bits(whole[1]).is_nan());
        }
    }
}

#[test]
fn a_failed_tile_in_flight_is_recomputed_in_its_place() {
    let grid = planes().remove(0).1;
    let opts = MapOptions {
        backend: Backend::Gpu,
        quiet: true,
        compact: true,
        tile_points: Some(16 * grid.nx()), // 4 tiles
        ..MapOptions::default()
    };
    let (clean, s) = field_bits(&grid, &opts);
    if !common::got_gpu(&s.backend, "gpu_compact: failed tile in flight") {
        return;
    }
    let (hit, s2) = field_bits(
        &grid,
        &MapOptions {
            inject_gpu_failure_at: Some(2),
            ..opts.clone()
        },
    );
    assert_eq!(s2.gpu_tiles_failed, 1);
    assert_eq!(s2.tiles, 4);
    let cpu = field_bits(
        &grid,
        &MapOptions {
            backend: Backend::Cpu,
            ..opts.clone()
        },
    )
    .0;
    let nx = grid.nx();
    for slot in 0..2 {
        for iy in 0..64 {
            let k = (slot * 64 + iy) * nx * 4;
            let row = k..k + nx * 4;
            // tile 2 (rows 32..48) is the CPU f64 field, bit for bit; the others the GPU's
            let want = if (32..48).contains(&iy) { &cpu } else { &clean };
            assert!(hit[row.clone()] == want[row], "row {iy} of group {slot}");
        }
    }
}

/// The CPU f32 twin run as the shader runs: runs of `RUN` points (the twin's
/// `stability_run` with run_len RUN), every row of both groups, as OutPoints.
fn twin_in_runs(s: &Setup<f32>, xs: &[f32], ys: &[f32]) -> Vec<OutPoint> {
    use huntmap::cpu::stability::{stability_run, OUT_WIDTH, RUN};
    let (nx, ny) = (s.nx as usize, s.ny as usize);
    let mut values = vec![0f32; 2 * ny * nx * OUT_WIDTH];
    for slot in 0..2 {
        for iy in 0..ny {
            for ix0 in (0..nx).step_by(RUN) {
                let k = ((slot * ny + iy) * nx + ix0) * OUT_WIDTH;
                let len = RUN.min(nx - ix0);
                stability_run(
                    s,
                    xs,
                    ys,
                    slot,
                    iy,
                    ix0,
                    RUN,
                    &mut values[k..k + len * OUT_WIDTH],
                );
            }
        }
    }
    points_from_values(&values)
}

/// The f32 shader is the f32 twin, function for function, with the same runs and
/// the same warm starts (linear prediction along the run, as `stability_run`):
/// every value within 1e-5 of the root scale |s| of the twin's, run in runs of
/// RUN points as the shader's are. Bit for bit they differ where the driver
/// rounds otherwise (lavapipe's exp, log, cos, sin, division, contraction): on
/// lavapipe (LLVM 15, 2026-12-17) 80 162 of the 143 320 values differ (56 %), at
/// most 5.1e-6 of |s|; before the shader predicted, 95 937 (67 %), one by 1.2e-5.
#[test]
fn the_f32_shader_follows_the_f32_twin_run_for_run() {
    let Some(mut ctx) = gpu("gpu_compact: the f32 shader vs the f32 twin in runs") else {
        return;
    };
    let (mut values, mut differing, mut failed, mut far) = (0usize, 0usize, 0usize, 0usize);
    let mut worst = 0f32;
    for (name, grid) in planes() {
        let (s, xs, ys) = plane_setup(&grid);
        let gpu = ctx.run_tile(&s, &xs, &ys).unwrap();
        let twin = twin_in_runs(&s, &xs, &ys);
        assert_eq!(gpu.len(), twin.len(), "{name}");
        let mut plane_diff = 0;
        for (g, t) in gpu.iter().zip(&twin) {
            if g.is_failed() || t.is_failed() {
                failed += usize::from(g.is_failed() != t.is_failed());
                continue;
            }
            let scale = t.growth.hypot(t.frequency).max(1e-3);
            for (a, b) in g.to_array().into_iter().zip(t.to_array()) {
                values += 1;
                if a.to_bits() != b.to_bits() {
                    differing += 1;
                    plane_diff += 1;
                    let d = (a - b).abs() / scale;
                    worst = worst.max(d);
                    far += usize::from(d > 1e-5);
                }
            }
        }
        use std::io::Write;
        let _ = writeln!(
            std::io::stderr().lock(),
            "gpu_compact: {name}: {plane_diff} of {} f32 values differ from the f32 twin in runs",
            4 * gpu.len()
        );
    }
    use std::io::Write;
    let _ = writeln!(
        std::io::stderr().lock(),
        "gpu_compact: {differing} of {values} f32 values differ from the f32 twin in runs, {far} by more than 1e-5 of the root scale, at most {worst:e}; {failed} points failed on one side only"
    );
    assert!(values > 140_000, "{values} values compared");
    assert_eq!(failed, 0, "points failed on one side only");
    assert_eq!(
        far, 0,
        "values off by more than 1e-5 |s| (at most {worst:e})"
    );
    // the share of values differing in some bit depends on the driver's
    // rounding (lavapipe: 56 % with prediction, 67 % without), so it is printed,
    // not asserted; without prediction one value was 1.2e-5 |s| off, which the
    // bound above refuses
}

/// The shader's two warm Newtons, the ILP one (`newton6`, `newton4`: the roots'
/// Horner chains interleaved and unrolled, what a GPU runs) and root after root
/// (`newton`, what a software adapter runs), give the same field, bit for bit:
/// each root's arithmetic is the same, in the same order. Both outputs, on every
/// plane (kappa = 0 holds the degree-4 points).
#[test]
fn the_ilp_newton_gives_the_same_field_bit_for_bit() {
    let Some(mut ctx) = gpu("gpu_compact: ILP Newton vs root after root") else {
        return;
    };
    // a software adapter runs root after root by default, a GPU the ILP Newton
    assert_eq!(ctx.ilp(), !ctx.is_software());
    for (name, grid) in planes() {
        let (s, xs, ys) = plane_setup(&grid);
        let mut fields = Vec::new();
        for ilp in [true, false] {
            ctx.set_ilp(ilp);
            assert_eq!(ctx.ilp(), ilp);
            let full = ctx.run_tile(&s, &xs, &ys).unwrap();
            let bits: Vec<u32> = full
                .iter()
                .flat_map(|o| o.to_array().map(f32::to_bits))
                .collect();
            fields.push((bits, ctx.run_tile_compact(&s, &xs, &ys).unwrap()));
        }
        assert!(
            fields[0].0 == fields[1].0,
            "{name}: the full output differs"
        );
        let (g0, l0) = &fields[0].1;
        let (g1, l1) = &fields[1].1;
        assert_eq!(g0.len(), g1.len(), "{name}: compact lengths");
        assert_eq!(
            g0.len(),
            fields[0].0.len() / 4,
            "{name}: one growth per point"
        );
        assert!(
            g0.iter().zip(g1).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{name}: the compact growth differs"
        );
        assert!(l0 == l1, "{name}: the labels differ");
    }
}
