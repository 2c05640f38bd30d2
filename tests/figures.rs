//! Pictures: every figure is written, at full size, with text drawn by the
//! embedded font, and the map regions agree with the reference classification.

mod common;

use huntmap::figures::{compute_map, Region};
use huntmap::grid::{Axis, Grid, Quantity};
use huntmap::map::{Backend, MapOptions};
use huntmap::model::{Group, Param, Units};
use huntmap::vehicle::builtin;

/// An SVG drawn by resvg at its own size (white behind it).
fn rasterise(svg: &str) -> resvg::tiny_skia::Pixmap {
    let tree = resvg::usvg::Tree::from_str(svg, &resvg::usvg::Options::default())
        .unwrap_or_else(|e| panic!("SVG does not parse: {e}"));
    let size = tree.size().to_int_size();
    let mut pix = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
    pix.fill(resvg::tiny_skia::Color::WHITE);
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pix.as_mut(),
    );
    pix
}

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
    let out = common::command()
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
        "fig01-vehicle-model",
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
    // every SVG parses and renders to a picture of its size with something drawn
    for stem in stems {
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        let pix = rasterise(&svg);
        let png = decode(&dir.join(format!("{stem}.png")));
        assert_eq!(
            (pix.width(), pix.height()),
            (png.width(), png.height()),
            "{stem}"
        );
        // lines and text (vectors in the SVG) come out as in the PNG; the region
        // raster is an embedded image, which this build of resvg leaves out
        let dark_svg = pix
            .data()
            .chunks(4)
            .filter(|p| p[..3].iter().all(|&c| c < 100))
            .count();
        let dark_png = png
            .pixels()
            .filter(|p| p.0.iter().all(|&c| c < 100))
            .count();
        assert!(
            (dark_svg as f64 - dark_png as f64).abs() < 0.25 * dark_png as f64,
            "{stem}: {dark_svg} dark pixels in the SVG, {dark_png} in the PNG"
        );
    }
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().to_string())
        .collect();
    assert_eq!(names.len(), 3 * stems.len(), "{names:?}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn map_png_is_a_full_size_picture() {
    let dir = std::env::temp_dir().join(format!("huntmap-png-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for color in ["regions", "growth"] {
        let p = dir.join(format!("{color}.png"));
        let out = common::command()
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

fn cpu() -> MapOptions {
    MapOptions {
        backend: Backend::Cpu,
        quiet: true,
        ..MapOptions::default()
    }
}

/// The SVG of a line figure, drawn by an independent renderer (resvg), matches the
/// PNG pixel for pixel up to antialiasing.
#[test]
fn svg_renders_like_the_png() {
    let v = builtin();
    let fig = huntmap::figures::fig04(&v).unwrap().figure;
    let png = image::load_from_memory(&huntmap::render::render(&fig).unwrap())
        .unwrap()
        .to_rgb8();
    let pix = rasterise(&huntmap::render::render_svg(&fig).unwrap());
    assert_eq!((pix.width(), pix.height()), (png.width(), png.height()));
    let n = (png.width() * png.height()) as usize;
    let diff = |b: &dyn Fn(u32, u32) -> [u8; 3]| -> (f64, usize) {
        let (mut sum, mut far) = (0u64, 0usize);
        for (x, y, a) in png.enumerate_pixels() {
            let b = b(x, y);
            let d = (0..3)
                .map(|k| (a.0[k] as i32 - b[k] as i32).unsigned_abs())
                .max()
                .unwrap();
            sum += d as u64;
            far += (d > 96) as usize;
        }
        (sum as f64 / n as f64, far)
    };
    let w = png.width();
    if let Ok(d) = std::env::var("HUNTMAP_DUMP") {
        pix.save_png(format!("{d}/svg.png")).unwrap();
        png.save(format!("{d}/png.png")).unwrap();
    }
    let (mean, far) = diff(&|x, y| {
        let i = ((y * w + x) * 4) as usize;
        [pix.data()[i], pix.data()[i + 1], pix.data()[i + 2]]
    });
    // the yardstick: the PNG against itself moved by two pixels (an element
    // misplaced by that much, or missing, differs by more). The renderers'
    // antialiasing and plotters' bitmap polygons for thick lines (about half a
    // pixel heavier than the SVG stroke) stay below it; a one-pixel move does not
    // separate them.
    let (shifted, far_shifted) = diff(&|x, y| png.get_pixel(x.saturating_sub(2), y).0);
    assert!(
        mean < 0.75 * shifted,
        "SVG against PNG: mean difference {mean:.3}; PNG moved by two pixels: {shifted:.3}"
    );
    assert!(
        far < far_shifted / 2,
        "{far} pixels differ by more than 96 ({far_shifted} for a two-pixel move)"
    );
}

/// Fig. 5 (kappa = 0): the paper has no wheelset instability without wheelset
/// inertia; the amplitude ratio alone labels some of this plane "wheelset".
#[test]
fn fig05_has_no_wheelset_label_at_kappa_0() {
    let v = builtin();
    let made = huntmap::figures::fig05(&v, &cpu()).unwrap();
    for line in made.csv.lines().skip(1) {
        let cols: Vec<&str> = line.split(',').collect();
        assert_ne!(cols[6], "wheelset", "{line}");
        assert_eq!(cols[8], "least_stable", "{line}");
    }
    let wheel = huntmap::render::palette::WHEELSET;
    for p in &made.figure.panels {
        assert!(
            p.legend.iter().all(|(l, _)| !l.contains("wheelset")),
            "{:?}",
            p.legend
        );
        let layer = p.regions.as_ref().unwrap();
        assert!(layer.values.iter().all(|c| c[1] < -1e37));
        let r = p.raster.as_ref().unwrap();
        assert!(r.rgb.iter().all(|c| *c != [wheel.0, wheel.1, wheel.2]));
    }
    // and the amplitude-ratio rule would have labelled some of it "wheelset"
    let mut p = v.params(Group::Lateral, 1.0);
    p.kappa = 0.0;
    p.eps2 = v.nd.eps2g / 2.0;
    let mut wheelset_unstable = 0;
    for i in 0..40 {
        for j in 0..40 {
            let m = p
                .with(Param::G, 4.0 * i as f64 / 39.0)
                .with(Param::Speed, v.v_from_ft_s(2.0 + 298.0 * j as f64 / 39.0))
                .modes()
                .unwrap();
            wheelset_unstable += m.wheelset().is_some_and(|x| x.s.re > 0.0) as usize;
        }
    }
    assert!(wheelset_unstable > 0);
}

/// Fig. 9 varies the gravitational stiffness at the fixed suspension stiffness,
/// and the wheelset critical speed it states at g = 0 is where the traced
/// wheelset boundary (a second algorithm: marching squares and Newton on D)
/// meets g = 0.
#[test]
fn fig09_varies_the_gravitational_stiffness() {
    let v = builtin();
    let made = huntmap::figures::fig09(&v, &cpu()).unwrap();
    let e = huntmap::figures::fig09_eps2(&v);
    let mut series: Vec<String> = made
        .csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').next().unwrap().to_string())
        .collect();
    series.dedup();
    let want: Vec<String> = [0.5, 2.0]
        .iter()
        .map(|r| format!("eps2g={}", r * e))
        .collect();
    assert_eq!(series, want);
    assert!(
        made.figure.title.contains(&format!("ε₂ = {e:.4}")),
        "{}",
        made.figure.title
    );
    for (k, r) in [0.5, 2.0].into_iter().enumerate() {
        let stated = huntmap::figures::fig09_wheelset_speed(&v, r, 0.0)
            .unwrap()
            .unwrap();
        assert!(made.figure.panels[k].notes[0]
            .text
            .contains(&format!("{stated:.1} (g = 0)")));
        let traced = made
            .csv
            .lines()
            .filter(|l| l.starts_with(&want[k]) && l.ends_with(",wheelset"))
            .map(|l| l.split(',').collect::<Vec<_>>())
            .filter(|c| c[2].parse::<f64>().unwrap() < 1e-9)
            .map(|c| c[3].parse::<f64>().unwrap())
            .min_by(|a, b| (a - stated).abs().total_cmp(&(b - stated).abs()))
            .expect("a wheelset boundary vertex at g = 0");
        assert!(
            (traced - stated).abs() < 0.05,
            "ratio {r}: {traced} vs {stated}"
        );
    }
}

/// Fig. 7: the g = 0.5 curve is one closed curve through its nose, no gap.
#[test]
fn fig07_curve_is_closed() {
    let v = builtin();
    let made = huntmap::figures::fig07(&v).unwrap();
    let p = &made.figure.panels[0];
    let solid: Vec<_> = p.lines.iter().filter(|l| !l.1.dashed).collect();
    assert_eq!(solid.len(), 1, "g = 0.5 drawn as {} pieces", solid.len());
    let pts = &solid[0].0;
    // both ends at the smallest R'/R: the curve goes out along the lower
    // critical speed and back along the upper one
    assert!((pts[0].0 - pts[pts.len() - 1].0).abs() < 1e-12);
    assert!(pts[0].1 < pts[pts.len() - 1].1);
    // no gap at the nose (the largest R'/R): the vertices either side of it
    // are within a fraction of a ft/s (the open curve left 2.4 ft/s)
    let nose = (0..pts.len())
        .max_by(|&i, &j| pts[i].0.total_cmp(&pts[j].0))
        .unwrap();
    assert!(
        nose > 0 && nose + 1 < pts.len(),
        "the nose is an end of the curve"
    );
    let step = (pts[nose + 1].1 - pts[nose].1)
        .abs()
        .max((pts[nose].1 - pts[nose - 1].1).abs());
    assert!(step < 0.2, "step of {step:.3} ft/s at the nose");
    let gap = pts
        .windows(2)
        .map(|w| (w[1].1 - w[0].1).abs())
        .fold(0.0f64, f64::max);
    assert!(gap < 2.0, "a gap of {gap:.3} ft/s along the curve");
    // the unstable side is shaded
    assert!(p.fills.iter().any(|f| f.0 == *pts));
}

/// Units on the map picture: km/h on request, growth rates in 1/s on the colour
/// bar, the vehicle's own stiffness marked.
#[test]
fn map_picture_units() {
    use huntmap::figures::{map_figure_in, ColorMode, SpeedUnit};
    let v = builtin();
    let grid = Grid::new(
        vec![
            Axis {
                quantity: Quantity::Eps2,
                start: 0.01,
                end: 100.0,
                count: 40,
                log: true,
            },
            Axis {
                quantity: Quantity::Speed,
                start: 5.0,
                end: 250.0,
                count: 30,
                log: false,
            },
        ],
        vec![(Quantity::G, 0.5)],
        Units::Imperial,
    )
    .unwrap();
    let data = compute_map(&v, &grid, &[Group::Lateral], &cpu()).unwrap();
    let fig = map_figure_in(
        &v,
        &grid,
        &[Group::Lateral],
        &data.raster,
        &data.curves,
        ColorMode::Growth,
        (1600, 1200),
        SpeedUnit::KmH,
    )
    .unwrap();
    let p = &fig.panels[0];
    // 250 ft/s = 250 x 0.3048 x 3.6 km/h
    assert!(
        (p.y.hi - 274.32).abs() < 1e-9 && p.y.title.contains("[km/h]"),
        "{:?}",
        p.y
    );
    let bar = p.colorbar.as_ref().unwrap();
    // V0 = 100 ft/s, l = 2.5 ft: one unit of s is 40 per second
    for (_, label) in &bar.ticks {
        let mut it = label.lines();
        let nd: f64 = it.next().unwrap().parse().unwrap();
        let per_s: f64 = it
            .next()
            .unwrap()
            .trim_matches(|c| c == '(' || c == ')')
            .trim_end_matches(" 1/s")
            .parse()
            .unwrap();
        // both rounded to three significant digits: 0.5 % each at most
        assert!(
            (per_s - 40.0 * nd).abs() <= 1e-12 + 1e-2 * per_s.abs(),
            "{label}"
        );
    }
    assert!(
        p.vlines.iter().any(|l| (l.0 - v.nd.eps2).abs() < 1e-12),
        "vehicle not marked"
    );
}

/// `--svg` and `--speed-unit` refuse bad requests before any work, in one line.
#[test]
fn map_svg_and_speed_unit_errors() {
    let dir = std::env::temp_dir().join(format!("huntmap-svgerr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("m.svg");
    let run = |extra: &[&str]| {
        let mut args = vec!["map", "--fixed", "g=0.5", "--backend", "cpu", "--quiet"];
        args.extend_from_slice(extra);
        common::command().args(&args).output().unwrap()
    };
    let s = svg.to_str().unwrap();
    for (extra, want) in [
        (
            vec![
                "--x",
                "speed:5:250:20",
                "--y",
                "eps2:0.01:100:20:log",
                "--speed-unit",
                "mph",
                "--svg",
                s,
            ],
            "--speed-unit mph: expected native (the run's ft/s or m/s) or km/h",
        ),
        (
            vec!["--x", "speed:5:250:20", "--svg", s],
            "--svg needs a two-axis grid (--x and --y), this one has 1",
        ),
        (
            vec![
                "--x",
                "speed:5:250:20",
                "--y",
                "eps2:0.01:100:20:log",
                "--svg",
                s,
                "--tile",
                "1/2",
            ],
            "--svg with --tile: split runs carry --png only",
        ),
    ] {
        let out = run(&extra);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{err}");
        assert!(err.contains(want), "{err}");
        assert_eq!(err.trim().lines().count(), 1, "{err}");
        assert!(!svg.exists());
    }
    // and a good one writes an SVG with km/h on its speed axis
    let out = run(&[
        "--x",
        "speed:5:250:40",
        "--y",
        "eps2:0.01:100:30:log",
        "--speed-unit",
        "km/h",
        "--svg",
        s,
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    rasterise(&text);
    assert!(text.contains("<path") && text.contains("data:image/png;base64,"));
    std::fs::remove_dir_all(&dir).ok();
}
