//! Pictures: every figure is written, at full size, with text drawn by the
//! embedded font, and the map regions agree with the reference classification.

use huntmap::figures::{compute_map, Region};
use huntmap::grid::{Axis, Grid, Quantity};
use huntmap::map::{Backend, MapOptions};
use huntmap::model::{Group, Param, Units};
use huntmap::vehicle::builtin;
use std::process::Command;

fn decode(path: &std::path::Path) -> image::RgbImage {
    image::open(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .to_rgb8()
}

/// Dark pixels in the band of rows [y0, y1): text or lines were drawn there.
fn dark_pixels(img: &image::RgbImage, y0: u32, y1: u32) -> usize {
    (y0..y1.min(img.height()))
        .flat_map(|y| (0..img.width()).map(move |x| (x, y)))
        .filter(|&(x, y)| img.get_pixel(x, y).0.iter().all(|&c| c < 100))
        .count()
}

#[test]
fn figures_command_writes_every_figure() {
    let dir = std::env::temp_dir().join(format!("huntmap-figures-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let out = Command::new(env!("CARGO_BIN_EXE_huntmap"))
        .args([
            "figures",
            "--backend",
            "cpu",
            "--out",
            dir.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stems = [
        "fig03-root-locus",
        "fig04-eq16-graphical",
        "fig05-critical-speed-vs-damping",
        "fig06-speed-stiffness",
        "fig06b-speed-stiffness-kappa1",
        "fig07-critical-speed-vs-profile",
        "fig08-critical-speed-vs-wheelset-inertia",
        "fig09-body-wheelset-regions",
        "fig10-four-critical-speeds",
    ];
    for stem in stems {
        let img = decode(&dir.join(format!("{stem}.png")));
        assert!(
            img.width() >= 1600 && img.height() >= 1200,
            "{stem}: {}x{}",
            img.width(),
            img.height()
        );
        // the title row has text in it (the embedded font rendered)
        assert!(dark_pixels(&img, 0, 50) > 500, "{stem}: no title text");
        let csv = std::fs::read_to_string(dir.join(format!("{stem}.csv"))).unwrap();
        assert!(csv.lines().count() >= 3, "{stem}: csv too short");
        let cols = csv.lines().next().unwrap().split(',').count();
        assert!(
            csv.lines().all(|l| l.split(',').count() == cols),
            "{stem}: ragged csv"
        );
    }
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(names.len(), 2 * stems.len(), "{names:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn map_png_is_a_full_size_picture() {
    let dir = std::env::temp_dir().join(format!("huntmap-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for color in ["regions", "growth"] {
        let p = dir.join(format!("{color}.png"));
        let out = Command::new(env!("CARGO_BIN_EXE_huntmap"))
            .args([
                "map",
                "--x",
                "eps2:0.01:100:200:log",
                "--y",
                "speed:5:250:150",
                "--fixed",
                "g=0.5",
                "--backend",
                "cpu",
                "--quiet",
                "--color",
                color,
                "--png",
                p.to_str().unwrap(),
            ])
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let img = decode(&p);
        assert_eq!((img.width(), img.height()), (1600, 1200));
        assert!(dark_pixels(&img, 0, 50) > 500);
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn map_regions_agree_with_the_reference() {
    let v = builtin();
    let grid = Grid::new(
        vec![
            Axis {
                quantity: Quantity::Eps2,
                start: 0.01,
                end: 100.0,
                count: 60,
                log: true,
            },
            Axis {
                quantity: Quantity::Speed,
                start: 5.0,
                end: 250.0,
                count: 50,
                log: false,
            },
        ],
        vec![(Quantity::G, 0.5), (Quantity::Kappa, 1.0)],
        Units::Imperial,
    )
    .unwrap();
    let groups = [Group::Lateral, Group::Yaw];
    let opts = MapOptions {
        backend: Backend::Cpu,
        quiet: true,
        ..MapOptions::default()
    };
    let data = compute_map(&v, &grid, &groups, &opts).unwrap();
    let xs = grid.model_values(0, &v).unwrap();
    let ys = grid.model_values(1, &v).unwrap();
    let mut seen = [0usize; 5];
    for iy in 0..grid.ny() {
        for ix in 0..grid.nx() {
            let (mut body, mut wheel, mut top) = (false, false, f64::NEG_INFINITY);
            for g in groups {
                let p = grid
                    .base_params(&v, g)
                    .unwrap()
                    .with(Param::Eps2, xs[ix])
                    .with(Param::Speed, ys[iy]);
                let m = p.modes().unwrap();
                body |= m.body().is_some_and(|x| x.s.re > 0.0);
                wheel |= m.wheelset().is_some_and(|x| x.s.re > 0.0);
                top = top.max(m.least_stable().unwrap().s.re);
            }
            let want = match (body, wheel) {
                (true, true) => Region::Both,
                (true, false) => Region::Body,
                (false, true) => Region::Wheelset,
                _ if top > 0.0 => Region::Other,
                _ => Region::Stable,
            } as u8;
            let got = data.raster.region[iy * grid.nx() + ix];
            assert_eq!(got, want, "({ix},{iy})");
            seen[got as usize] += 1;
        }
    }
    // stable, body, wheelset and both all appear in this plane
    assert!(seen[..4].iter().all(|&n| n > 0), "{seen:?}");
}
