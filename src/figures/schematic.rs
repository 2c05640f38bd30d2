//! The vehicle model in plan view (the paper's Figs. 1-2 are diagrams of it):
//! body, wheelsets, lateral springs, rails, and the coordinates of the two groups.

use super::*;

/// An arrow from `a` to `b` (shaft and a filled head), in panel units.
fn arrow(p: &mut Panel, a: (f64, f64), b: (f64, f64), c: RGBColor) {
    let (dx, dy) = (b.0 - a.0, b.1 - a.1);
    let n = dx.hypot(dy).max(1e-12);
    let (ux, uy) = (dx / n, dy / n);
    let (hl, hw) = (0.22, 0.09);
    let base = (b.0 - hl * ux, b.1 - hl * uy);
    p.lines.push((vec![a, base], LineStyle::solid(c, 3)));
    p.fills.push((
        vec![
            b,
            (base.0 - hw * uy, base.1 + hw * ux),
            (base.0 + hw * uy, base.1 - hw * ux),
        ],
        c,
        1.0,
    ));
}

/// A zigzag spring from `a` to `b` along y.
fn spring(a: (f64, f64), b: (f64, f64)) -> Vec<(f64, f64)> {
    let n = 8;
    let mut pts = vec![a];
    let lead = 0.12 * (b.1 - a.1);
    pts.push((a.0, a.1 + lead));
    for i in 0..n {
        let t = (i as f64 + 0.5) / n as f64;
        let y = a.1 + lead + t * (b.1 - a.1 - 2.0 * lead);
        pts.push((a.0 + if i % 2 == 0 { 0.12 } else { -0.12 }, y));
    }
    pts.push((b.0, b.1 - lead));
    pts.push(b);
    pts
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<(f64, f64)> {
    vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
}

/// The plan view, in units of l (half the distance between the contact points).
pub fn fig01(v: &Vehicle) -> Result<Made> {
    let h = v.nd.h;
    let xr = h + 3.4;
    let mut p = Panel::new(
        "",
        AxisSpec {
            title: String::new(),
            lo: -xr,
            hi: xr,
            log: false,
        },
        AxisSpec {
            title: String::new(),
            lo: -3.0,
            hi: 3.0,
            log: false,
        },
    );
    p.frame = false;
    let grey = RGBColor(150, 150, 150);
    let (body_c, wheel_c) = (palette::BODY, palette::BLUE);
    // rails
    for y in [-1.0, 1.0] {
        p.lines
            .push((vec![(-xr, y), (xr, y)], LineStyle::solid(grey, 4)));
    }
    p.notes
        .push(Note::new((-xr + 0.1, 1.0), "rail", grey, Anchor::Left).offset(0.0, -16.0));
    // body
    let (bx, by) = (h + 1.4, 2.0);
    p.fills.push((rect(-bx, -by, bx, by), body_c, 0.18));
    p.lines
        .push((rect(-bx, -by, bx, by), LineStyle::solid(body_c, 3)));
    p.notes.push(
        Note::new(
            (0.0, by - 0.12),
            "body: mass m', yaw inertia C'",
            RGBColor(150, 90, 0),
            Anchor::Above,
        )
        .size(1.2),
    );
    // wheelsets, their springs
    for (k, x) in [h, -h].into_iter().enumerate() {
        p.lines
            .push((vec![(x, -1.25), (x, 1.25)], LineStyle::solid(wheel_c, 5)));
        for y in [-1.0, 1.0] {
            p.fills
                .push((rect(x - 0.45, y - 0.1, x + 0.45, y + 0.1), wheel_c, 1.0));
        }
        for (y0, y1) in [(1.25, by), (-1.25, -by)] {
            p.lines.push((
                spring((x, y0), (x, y1)),
                LineStyle::solid(palette::BLACK, 2),
            ));
        }
        if k == 0 {
            p.notes.push(
                Note::new(
                    (x, 1.62),
                    "k₂ (1 + i g) per side",
                    palette::BLACK,
                    Anchor::Left,
                )
                .offset(22.0, 0.0)
                .size(1.1),
            );
            p.notes.push(
                Note::new(
                    (x, -1.3),
                    "wheelset: mass m, yaw inertia C",
                    wheel_c,
                    Anchor::Right,
                )
                .offset(-20.0, 14.0)
                .size(1.1),
            );
        }
    }
    // speed
    arrow(&mut p, (-1.0, 2.55), (1.0, 2.55), palette::BLACK);
    p.notes.push(
        Note::new(
            (1.0, 2.55),
            "V (direction of travel)",
            palette::BLACK,
            Anchor::Left,
        )
        .offset(12.0, 0.0)
        .size(1.2),
    );
    // coordinates: wheelset lateral and yaw, body lateral
    let red = palette::VERMILLION;
    arrow(&mut p, (h + 0.3, 0.05), (h + 0.3, 0.75), red);
    p.notes.push(
        Note::new((h + 0.3, 0.4), "l ψ_w: wheelset lateral", red, Anchor::Left)
            .offset(12.0, 0.0)
            .size(1.1),
    );
    let yaw: Vec<(f64, f64)> = (0..=12)
        .map(|i| {
            let a = -0.5 + i as f64 / 12.0;
            (h + 0.55 * a.sin() - 0.0, 0.55 * a.cos() - 0.55 - 0.35)
        })
        .collect();
    let n = yaw.len();
    arrow(&mut p, yaw[n - 3], yaw[n - 1], red);
    p.lines.push((yaw, LineStyle::solid(red, 3)));
    p.notes.push(
        Note::new((h + 0.6, -0.45), "ψ_y: wheelset yaw", red, Anchor::Left)
            .offset(12.0, 0.0)
            .size(1.1),
    );
    arrow(&mut p, (0.0, 0.0), (0.0, 0.75), red);
    p.notes.push(
        Note::new((0.0, 0.4), "l ψ_b: body lateral", red, Anchor::Left)
            .offset(12.0, 0.0)
            .size(1.1),
    );
    // dimensions
    let dim = LineStyle::solid(palette::BLACK, 1);
    p.lines.push((vec![(-h, -2.5), (h, -2.5)], dim));
    for x in [-h, h] {
        p.lines.push((vec![(x, -2.35), (x, -2.65)], dim));
    }
    p.notes.push(
        Note::new(
            (0.0, -2.5),
            "wheelbase 2 h l",
            palette::BLACK,
            Anchor::Above,
        )
        .offset(0.0, 8.0)
        .size(1.1),
    );
    let xd = -bx - 0.6;
    p.lines.push((vec![(xd, -1.0), (xd, 1.0)], dim));
    p.notes.push(
        Note::new((xd, 0.0), "2 l", palette::BLACK, Anchor::Right)
            .offset(-10.0, 0.0)
            .size(1.1),
    );
    p.legend = vec![
        (
            "lateral group: both wheelsets move together (ψ_w, ψ_y) with the body's lateral motion".into(),
            Swatch::Line(LineStyle::solid(red, 3)),
        ),
        (
            "yaw group: the wheelsets move in opposition, with the body's yaw in place of ψ_b".into(),
            Swatch::Line(LineStyle::solid(red, 3)),
        ),
        (
            "creep forces and conicity act at the contacts; no longitudinal suspension, no body roll".into(),
            Swatch::Patch(wheel_c),
        ),
    ];
    rendered(
        "fig01-vehicle-model",
        "The vehicle model in plan view (drawn by huntmap; the paper's Figs. 1-2 are diagrams of it): body on two wheelsets, a lateral spring per side, and the coordinates of the lateral and yaw groups.",
        format!("The vehicle model in plan view (drawn by huntmap; the paper's Figs. 1-2 are its diagrams); h = {h:.2}"),
        vec![p],
        (1600, 1200),
        String::from("element,meaning\nrails,y = +-l\nwheelsets,at x = +-h l\nsprings,k2 (1 + i g) per side between wheelset and body\n"),
    )
}
