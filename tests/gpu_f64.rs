//! The shader's f64 build (`huntmap::gpu::stability_shader(true)`, run where the
//! adapter has `Features::SHADER_F64`) against the CPU twin in f64 and against the
//! f32 shader, on the planes of tests/gpu_compact.rs (lavapipe in CI via
//! VK_DRIVER_FILES). Skips without an adapter (fails in CI without one), as the
//! other GPU tests do, and skips with its own line where the adapter lacks
//! SHADER_F64.

mod common;

use huntmap::cpu::stability::Setup;
use huntmap::gpu::GpuContext;
use huntmap::grid::Grid;
use huntmap::kernel::{label_byte, points_from_values};
use huntmap::map::{map_grid, to_point, Backend, MapOptions, MapSummary, Precision};
use huntmap::model::Group;
use huntmap::vehicle::builtin;

const GROUPS: [Group; 2] = [Group::Lateral, Group::Yaw];

/// The planes of the tests (tests/common).
fn planes() -> Vec<(&'static str, Grid)> {
    common::mapper_planes()
}

/// The kernel's set-up of a whole plane, both groups, in f64: (setup, xs, ys).
fn plane_setup(grid: &Grid) -> (Setup<f64>, Vec<f64>, Vec<f64>) {
    let v = builtin();
    let base = grid.base_params(&v, GROUPS[0]).unwrap();
    let s = Setup {
        base: to_point(&base),
        rho_b: [v.rho_b(GROUPS[0]), v.rho_b(GROUPS[1])],
        n_groups: 2,
        x_param: grid.axes[0].quantity.param() as u32,
        y_param: grid.axes[1].quantity.param() as u32,
        nx: grid.nx() as u32,
        ny: grid.ny() as u32,
    };
    (
        s,
        grid.model_values(0, &v).unwrap(),
        grid.model_values(1, &v).unwrap(),
    )
}

/// The same set-up and axes rounded to f32 (what the f32 shader takes).
fn in_f32(s: &Setup<f64>, xs: &[f64], ys: &[f64]) -> (Setup<f32>, Vec<f32>, Vec<f32>) {
    let b = s.base;
    let f = |x: f64| x as f32;
    let s32 = Setup {
        base: huntmap::cpu::stability::Point {
            alpha: f(b.alpha),
            rho_b: f(b.rho_b),
            j: f(b.j),
            mu: f(b.mu),
            mu_lat: f(b.mu_lat),
            eps2: f(b.eps2),
            eps2g: f(b.eps2g),
            g: f(b.g),
            kappa: f(b.kappa),
            eta: f(b.eta),
            v: f(b.v),
        },
        rho_b: [f(s.rho_b[0]), f(s.rho_b[1])],
        n_groups: s.n_groups,
        x_param: s.x_param,
        y_param: s.y_param,
        nx: s.nx,
        ny: s.ny,
    };
    (
        s32,
        xs.iter().map(|&x| f(x)).collect(),
        ys.iter().map(|&y| f(y)).collect(),
    )
}

/// One line on the process's stderr (not captured by the harness).
fn say(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stderr().lock(), "{line}");
}

/// The GPU's f64 build, or None (skipped, with a line saying why) where there is
/// no adapter or the adapter lacks SHADER_F64.
fn gpu_f64(what: &str) -> Option<GpuContext> {
    let ctx = GpuContext::open_with(true).expect("the adapter opens");
    let backend = ctx
        .as_ref()
        .map_or("cpu".to_string(), |c| format!("gpu ({})", c.describe()));
    if !common::got_gpu(&backend, what) {
        return None;
    }
    let ctx = ctx.unwrap();
    if !ctx.is_f64() {
        say(&format!(
            "skipped: the GPU adapter ({}) lacks SHADER_F64: {what}",
            ctx.describe()
        ));
        return None;
    }
    Some(ctx)
}

#[test]
fn the_f64_shader_field_equals_the_cpu_f64_twin() {
    let Some(mut ctx) = gpu_f64("gpu_f64: the f64 shader vs the CPU f64 twin") else {
        return;
    };
    let mut f32_ctx = GpuContext::open().unwrap().expect("the same adapter");
    assert!(!f32_ctx.is_f64());
    let (mut values, mut differing, mut failed64, mut failed32) = (0, 0, 0, 0);
    for (name, grid) in planes() {
        let (s, xs, ys) = plane_setup(&grid);
        let gpu = ctx.run_tile(&s, &xs, &ys).unwrap();
        let twin = points_from_values(&huntmap::cpu::run_tile(&s, &xs, &ys));
        assert_eq!(gpu.len(), twin.len(), "{name}");
        let (nx, ny) = (grid.nx(), grid.ny());
        let (mut compared, mut unstable, mut plane_diff) = (0, 0, 0);
        for slot in 0..2 {
            for iy in 0..ny {
                for ix in 0..nx {
                    let k = (slot * ny + iy) * nx + ix;
                    let (g, t) = (gpu[k], twin[k]);
                    failed64 += usize::from(g.is_failed());
                    if g.is_failed() || t.is_failed() {
                        continue;
                    }
                    // every value, stored as f32 from f64 on both sides: equal but
                    // where the two f64 values round to neighbouring f32 (the roots
                    // found by different paths agree to ~1e-15 relative)
                    let scale = t.growth.hypot(t.frequency).max(1e-3);
                    for (a, b) in g.to_array().into_iter().zip(t.to_array()) {
                        values += 1;
                        if a.to_bits() != b.to_bits() {
                            differing += 1;
                            plane_diff += 1;
                            assert!(
                                (a - b).abs() <= 1e-6 * scale.max(b.abs()),
                                "{name} ({slot},{ix},{iy}): gpu {g:?} vs twin {t:?}"
                            );
                        }
                    }
                    // the same classification, off the boundaries of the sign and
                    // of the label (everywhere but points within rounding of zero)
                    if !common::near_boundary(&twin, (nx, ny), slot, (ix, iy), |o| {
                        (o.growth > 0.0, label_byte(o))
                    }) {
                        assert_eq!(g.growth > 0.0, t.growth > 0.0, "{name} ({ix},{iy})");
                        assert_eq!(label_byte(&g), label_byte(&t), "{name} ({ix},{iy})");
                        compared += 1;
                        unstable += usize::from(g.growth > 0.0);
                    }
                }
            }
        }
        let all = 2 * nx * ny;
        assert!(
            compared > all / 2 && unstable > 100 && compared - unstable > 100,
            "{name}: {compared} compared of {all}, {unstable} unstable"
        );
        // the f32 shader on the same plane (inputs rounded to f32)
        let (s32, xs32, ys32) = in_f32(&s, &xs, &ys);
        let g32 = f32_ctx.run_tile(&s32, &xs32, &ys32).unwrap();
        failed32 += g32.iter().filter(|o| o.is_failed()).count();
        say(&format!(
            "gpu_f64: {name}: {plane_diff} of {} f32 values differ from the CPU f64 twin",
            4 * all
        ));
    }
    say(&format!(
        "gpu_f64: {differing} of {values} f32 values differ from the CPU f64 twin; points left to the f64 reference: {failed64} (f64 shader) vs {failed32} (f32 shader)"
    ));
    // nearly every value is the same f32
    assert!(
        differing * 1000 <= values,
        "{differing} of {values} values differ"
    );
    // the f64 shader settles more points than the f32 one
    assert!(
        failed64 < failed32,
        "failed: f64 shader {failed64}, f32 shader {failed32}"
    );
}

fn map(grid: &Grid, backend: Backend, precision: Precision) -> (Vec<f32>, MapSummary) {
    let (nx, ny) = (grid.nx(), grid.ny());
    let mut v = vec![0f32; 2 * nx * ny * 4];
    let opts = MapOptions {
        backend,
        cpu_precision: precision,
        quiet: true,
        ..MapOptions::default()
    };
    let s = map_grid(&builtin(), grid, &GROUPS, &opts, |t| {
        for slot in 0..2 {
            for r in 0..t.rows {
                for ix in 0..nx {
                    let k = ((slot * ny + t.row0 + r) * nx + ix) * 4;
                    v[k..k + 4].copy_from_slice(&t.value(slot, r, ix).to_array());
                }
            }
        }
        Ok(())
    })
    .unwrap();
    (v, s)
}

#[test]
fn a_gpu_map_in_f64_runs_the_f64_shader_and_recomputes_fewer_points() {
    if gpu_f64("gpu_f64: the mapper's choice of shader").is_none() {
        return;
    }
    let grid = planes().remove(0).1;
    let (f64_field, s64) = map(&grid, Backend::Gpu, Precision::F64);
    let (_, s32) = map(&grid, Backend::Gpu, Precision::F32);
    let (cpu_field, cpu) = map(&grid, Backend::Cpu, Precision::F64);
    assert!(s64.backend.starts_with("gpu-f64 ("), "{}", s64.backend);
    assert!(s32.backend.starts_with("gpu-f32 ("), "{}", s32.backend);
    assert_eq!(cpu.backend, "cpu-f64");
    assert_eq!(s64.gpu_tiles_failed + s32.gpu_tiles_failed, 0);
    assert!(
        s64.recomputed_points < s32.recomputed_points,
        "recomputed: f64 {}, f32 {}",
        s64.recomputed_points,
        s32.recomputed_points
    );
    // the f64 GPU map is the CPU f64 map but for f32 roundings
    let differing = f64_field
        .iter()
        .zip(&cpu_field)
        .filter(|(a, b)| a.to_bits() != b.to_bits())
        .count();
    say(&format!(
        "gpu_f64: mapper, {}: {differing} of {} values differ from cpu-f64; recomputed {} (gpu-f64) vs {} (gpu-f32)",
        planes()[0].0,
        f64_field.len(),
        s64.recomputed_points,
        s32.recomputed_points
    ));
    assert!(differing * 1000 <= f64_field.len(), "{differing} differ");
}

#[test]
fn a_tile_of_the_wrong_precision_is_refused_by_name() {
    let Some(mut ctx) = gpu_f64("gpu_f64: precision mismatch") else {
        return;
    };
    let grid = planes().remove(3).1;
    let (s, xs, ys) = plane_setup(&grid);
    let (s32, xs32, ys32) = in_f32(&s, &xs, &ys);
    let e = ctx.run_tile(&s32, &xs32, &ys32).unwrap_err();
    assert_eq!(e.0, "a tile in f32 submitted to the shader's f64 build");
    // the context still runs tiles of its own precision
    assert_eq!(ctx.run_tile(&s, &xs, &ys).unwrap().len(), 2 * 64 * 64);
}

/// The backend a `huntmap map` of a small plane names on its summary line.
fn cli_backend(extra: &[&str]) -> String {
    let d = common::tmpdir(&format!("cli-{}", extra.join("-")));
    let f = d.join("f.npy");
    let mut args = vec![
        "map",
        "--x",
        "speed:10:100:16",
        "--y",
        "eps2:0.1:1:8",
        "--field",
        f.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = common::huntmap(&args);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let out = common::stdout(&o);
    let line = out
        .lines()
        .find(|l| l.starts_with("mapped "))
        .unwrap_or_else(|| panic!("no summary line in {out}"));
    line.split(" on ").nth(1).unwrap().to_string()
}

#[test]
fn the_cli_runs_the_f64_shader_by_default_on_the_gpu_and_f32_when_asked() {
    let Some(ctx) = gpu_f64("gpu_f64: the CLI's choice of shader") else {
        return;
    };
    // --precision defaults to f64: --backend gpu runs the f64 build
    assert!(cli_backend(&["--backend", "gpu"]).starts_with("gpu-f64 ("));
    assert!(cli_backend(&["--backend", "gpu", "--precision", "f64"]).starts_with("gpu-f64 ("));
    assert!(cli_backend(&["--backend", "gpu", "--precision", "f32"]).starts_with("gpu-f32 ("));
    // auto keeps the CPU on a software adapter (lavapipe), as before, and runs
    // the f64 build on a hardware GPU with SHADER_F64
    let auto = cli_backend(&[]);
    let want = if ctx.is_software() {
        "cpu-f64"
    } else {
        "gpu-f64 ("
    };
    assert!(auto.starts_with(want), "{auto}");
}

/// The f64 build's two warm Newtons (the ILP one and root after root: the
/// shader's override `ILP`) give the same field, bit for bit, as the f32
/// shader's do (tests/gpu_compact.rs).
#[test]
fn the_f64_ilp_newton_gives_the_same_field_bit_for_bit() {
    let Some(mut ctx) = gpu_f64("gpu_f64: ILP Newton vs root after root") else {
        return;
    };
    for (name, grid) in planes() {
        let (s, xs, ys) = plane_setup(&grid);
        let mut fields = Vec::new();
        for ilp in [true, false] {
            ctx.set_ilp(ilp);
            let full = ctx.run_tile(&s, &xs, &ys).unwrap();
            fields.push(
                full.iter()
                    .flat_map(|o| o.to_array().map(f32::to_bits))
                    .collect::<Vec<u32>>(),
            );
        }
        assert!(fields[0] == fields[1], "{name}: the fields differ");
    }
}
