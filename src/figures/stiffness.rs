//! Figs. 6, 6b and 10: the speed-stiffness plane.

use super::*;

pub(crate) fn fig06_pair(v: &Vehicle, opts: &MapOptions, kappa: f64) -> Result<(Panel, String)> {
    let grid_for = |g: f64| {
        grid2(
            ax(Quantity::Eps2, 0.01, 100.0, true),
            ax(Quantity::Speed, 5.0, 250.0, false),
            vec![(Quantity::G, g), (Quantity::Kappa, kappa)],
        )
    };
    let (g05, g0) = (grid_for(0.5)?, grid_for(0.0)?);
    let d05 = compute_map(v, &g05, &[Group::Lateral], opts)?;
    let d0 = compute_map(v, &g0, &[Group::Lateral], opts)?;
    let mut csv = String::new();
    prefix_csv("g=0.5", &d05.csv, &mut csv);
    prefix_csv("g=0", &d0.csv, &mut csv);
    let mut panel = region_panel(
        "regions at g = 0.5",
        &g05,
        &d05,
        LineStyle::solid(palette::BLACK, 3),
        "stability boundary, g = 0.5",
    );
    let dash = LineStyle::dashed(palette::BLACK, 3);
    for c in d0
        .curves
        .iter()
        .filter(|c| c.field == FieldKind::LeastStable)
    {
        panel.lines.push((points(c), dash));
    }
    panel
        .legend
        .push(("stability boundary, g = 0".into(), Swatch::Line(dash)));
    let p = v.params(Group::Lateral, 1.0);
    let ref_line = LineStyle::dashed(palette::VERMILLION, 2);
    if kappa == 0.0 {
        let lim = v.speed_ft_s(cf::eq12_limit_stiff_suspension(&p));
        panel.hlines.push((
            lim,
            format!("eq. 12 limit, ε₂ → ∞: {lim:.1} ft/s"),
            ref_line,
        ));
    } else {
        let lim = v.speed_ft_s(cf::eq33_speed(&p));
        panel.hlines.push((
            lim,
            format!("eq. 33 limit, ε₂ → ∞, κ = 1: {lim:.1} ft/s (approximation)"),
            ref_line,
        ));
    }
    let e = v.nd.eps2;
    panel.vlines.push((
        e,
        format!("the example vehicle: ε₂ = {e:.4}"),
        LineStyle::dashed(palette::BLUE, 2),
    ));
    panel.legend.push((
        "the example vehicle's stiffness".into(),
        Swatch::Line(LineStyle::dashed(palette::BLUE, 2)),
    ));
    Ok((panel, csv))
}

pub fn fig06(v: &Vehicle, opts: &MapOptions) -> Result<Made> {
    let (panel, csv) = fig06_pair(v, opts, 0.0)?;
    rendered(
        "fig06-speed-stiffness",
        "Speed against suspension stiffness eps2 (kappa = 0), regions at g = 0.5 with its boundary solid and the g = 0 boundary dashed: stable at all speeds for small eps2, a band of instability for large eps2 whose lower edge rises to the eq. 12 limit.",
        format!("Fig. 6: stability boundary in the speed-stiffness plane; vehicle {}, lateral group, κ = 0", v.name),
        vec![panel],
        (1600, 1200),
        csv,
    )
}

pub fn fig06b(v: &Vehicle, opts: &MapOptions) -> Result<Made> {
    let (panel, csv) = fig06_pair(v, opts, 1.0)?;
    rendered(
        "fig06b-speed-stiffness-kappa1",
        "Fig. 6 with full wheelset inertia (kappa = 1): the wheelset instability appears at high speed for every stiffness.",
        format!(
            "Fig. 6b (added by huntmap, not in the paper): Fig. 6 with full wheelset inertia, κ = 1; vehicle {}",
            v.name
        ),
        vec![panel],
        (1600, 1200),
        csv,
    )
}

pub fn fig10(v: &Vehicle, opts: &MapOptions) -> Result<Made> {
    let grid = grid2(
        ax(Quantity::Eps2, 0.01, 100.0, true),
        ax(Quantity::Speed, 5.0, 250.0, false),
        vec![(Quantity::G, 0.5), (Quantity::Kappa, 1.0)],
    )?;
    let groups = [Group::Lateral, Group::Yaw];
    let data = compute_map(v, &grid, &groups, opts)?;
    let mut csv = String::new();
    prefix_csv("g=0.5 kappa=1", &data.csv, &mut csv);
    let (raster, legend, _) = data.raster.colours(ColorMode::Regions);
    let mut p = Panel::new(
        "",
        axis_spec(&grid.axes[0], grid.units),
        axis_spec(&grid.axes[1], grid.units),
    );
    p.raster = Some(raster);
    p.legend = legend;
    for (name, group, field, style) in [
        (
            "(a) body lateral",
            Group::Lateral,
            FieldKind::Body,
            LineStyle::solid(palette::BLACK, 3),
        ),
        (
            "(b) body yaw",
            Group::Yaw,
            FieldKind::Body,
            LineStyle::dashed(RGBColor(140, 0, 0), 3),
        ),
        (
            "(c) wheelsets in phase",
            Group::Lateral,
            FieldKind::Wheelset,
            LineStyle::solid(RGBColor(0, 60, 140), 3),
        ),
        (
            "(d) wheelsets in antiphase",
            Group::Yaw,
            FieldKind::Wheelset,
            LineStyle::dashed(RGBColor(0, 100, 60), 3),
        ),
    ] {
        let lines = lines_of(&data.curves, group, field, style);
        // a label on the curve itself, (c) above and (d) below where they overlap
        let (at_x, anchor, dy) = match name.as_bytes()[1] {
            b'a' => (20.0, Anchor::Below, -10.0),
            b'b' => (20.0, Anchor::Above, 10.0),
            b'c' => (0.03, Anchor::Below, -12.0),
            _ => (0.03, Anchor::Above, 12.0),
        };
        if let Some(pt) = lines
            .iter()
            .flat_map(|l| l.0.iter())
            .min_by(|p, q| ((p.0 / at_x).ln().abs()).total_cmp(&(q.0 / at_x).ln().abs()))
        {
            p.notes.push(
                Note::new(*pt, &name[..3], style.color, anchor)
                    .offset(0.0, dy)
                    .size(1.2),
            );
        }
        p.lines.extend(lines);
        p.legend.push((name.to_string(), Swatch::Line(style)));
    }
    p.title = "(A) the four critical speeds over the regions of both groups".into();
    p.regions = Some(data.raster.layer());
    // (B) the two wheelset critical speeds differ by about a foot per second:
    // their difference, from the exact critical speeds along speed
    let mut diff_csv = String::new();
    let mut diff = Vec::new();
    for i in 0..=160 {
        let e = 0.01 * (1e4f64).powf(i as f64 / 160.0);
        let at = |group: Group| -> Result<Option<f64>> {
            let mut q = v.params(group, 1.0);
            q.eps2 = e;
            q.g = 0.5;
            q.kappa = 1.0;
            let sweep = Sweep::new(
                Param::Speed,
                v.v_from_ft_s(5.0),
                v.v_from_ft_s(250.0),
                400,
                false,
            )?;
            Ok(critical_values(&q, &sweep, ModeSel::Wheelset)?
                .into_iter()
                .find(|c| c.onset)
                .map(|c| v.speed_ft_s(c.value)))
        };
        if let (Some(c), Some(d)) = (at(Group::Lateral)?, at(Group::Yaw)?) {
            diff.push((e, c - d));
            let _ = writeln!(diff_csv, "{e},{c},{d},{}", c - d);
        }
    }
    let (lo, hi) = diff
        .iter()
        .fold((0.0f64, 0.0f64), |(lo, hi), d| (lo.min(d.1), hi.max(d.1)));
    let pad = 0.1 * (hi - lo).max(0.1);
    let mut b = Panel::new(
        "(B) wheelsets in phase minus in antiphase, (c) − (d)",
        axis_spec(&grid.axes[0], grid.units),
        AxisSpec {
            title: "difference of critical speeds (c) − (d) [ft/s]".into(),
            lo: (lo - pad).min(0.0),
            hi: hi + pad,
            log: false,
        },
    );
    b.hlines.push((
        0.0,
        String::new(),
        LineStyle::solid(RGBColor(150, 150, 150), 1),
    ));
    let st = LineStyle::solid(RGBColor(0, 60, 140), 3);
    b.lines.push((diff, st));
    b.legend.push((
        "exact, from the lowest wheelset onset along speed in each group".into(),
        Swatch::Line(st),
    ));
    // the difference as a series of its own: x = eps2, y = (c) - (d) in ft/s
    for l in diff_csv.lines() {
        let f: Vec<&str> = l.split(',').collect();
        let _ = writeln!(
            csv,
            "in_phase_minus_antiphase,0,{},{},,both,wheelset,,difference_ft_s",
            f[0], f[3]
        );
    }
    rendered(
        "fig10-four-critical-speeds",
        "The four critical speeds against eps2 (g = 0.5, kappa = 1): body lateral, body yaw, wheelsets in phase and in antiphase, over the regions of body and wheelset instability of both groups; beside it the difference of the two wheelset critical speeds, which lie within about 1 ft/s of each other.",
        format!("Fig. 10: the four critical speeds against lateral suspension stiffness; vehicle {}, both groups, g = 0.5, κ = 1", v.name),
        vec![p, b],
        (3200, 1300),
        csv,
    )
}
