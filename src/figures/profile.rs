//! Figs. 7 and 8: critical speed against the wheel profile and the wheelset inertia.

use super::*;

/// Fig. 7: critical speeds against R'/R with R' fixed (lambda and eps both move).
pub fn fig07(v: &Vehicle) -> Result<Made> {
    // the built-in vehicle has R'/R = 0.875 (docs/MODEL.md §5): lambda ~ 1/(1 - q),
    // eps ~ q/(1 - q), so alpha and eps2~ scale from their values there
    let q0 = 0.875;
    let base = v.params(Group::Lateral, 1.0);
    let qs: Vec<f64> = (0..=240)
        .map(|i| 0.02 + (0.92 - 0.02) * i as f64 / 240.0)
        .collect();
    let mut csv = String::from("g,r_prime_over_r,speed_ft_s,frequency_hz,onset\n");
    let mut panel = Panel::new(
        "",
        AxisSpec {
            title: "R'/R, rail head over wheel tread radius [-]".into(),
            lo: 0.0,
            hi: 0.92,
            log: false,
        },
        AxisSpec {
            title: "critical speed V [ft/s]".into(),
            lo: 0.0,
            hi: 400.0,
            log: false,
        },
    );
    let mut vmax = 0.0f64;
    let crit = |q: f64, g: f64| -> Result<Vec<crate::critical::Critical>> {
        let mut p = base;
        p.kappa = 0.0;
        p.g = g;
        p.alpha = base.alpha * (1.0 - q0) / (1.0 - q);
        p.eps2g = base.eps2g * (q / (1.0 - q)) / (q0 / (1.0 - q0));
        let sweep = Sweep::new(
            Param::Speed,
            v.v_from_ft_s(1.0),
            v.v_from_ft_s(400.0),
            600,
            true,
        )?;
        critical_values(&p, &sweep, ModeSel::LeastStable)
    };
    // (g, line style, fill colour)
    let cases = [
        (
            0.0,
            LineStyle::dashed(palette::BLACK, 3),
            RGBColor(150, 150, 150),
        ),
        (0.5, LineStyle::solid(palette::BLACK, 3), palette::BODY),
    ];
    let mut shaded: Vec<(Vec<(f64, f64)>, bool, RGBColor)> = Vec::new();
    for (g, style, fill) in cases {
        let mut samples = Vec::new();
        for &q in &qs {
            samples.push((q, crit(q, g)?));
        }
        // where the number of critical speeds changes (the nose of a closed
        // curve), bisect to the change and sample towards it from both sides, so
        // the branches meet there instead of stopping one grid step short
        let mut i = 0;
        while i + 1 < samples.len() {
            let (na, nb) = (samples[i].1.len(), samples[i + 1].1.len());
            if na == nb {
                i += 1;
                continue;
            }
            let (qi, qn) = (samples[i].0, samples[i + 1].0);
            let (mut a, mut b) = (qi, qn);
            for _ in 0..44 {
                let m = 0.5 * (a + b);
                if crit(m, g)?.len() == na {
                    a = m;
                } else {
                    b = m;
                }
            }
            let mut extra = Vec::new();
            for k in 1..=30 {
                let q = a - (a - qi) * 0.5f64.powi(k);
                extra.push((q, crit(q, g)?));
            }
            extra.push((a, crit(a, g)?));
            extra.push((b, crit(b, g)?));
            for k in (1..=30).rev() {
                let q = b + (qn - b) * 0.5f64.powi(k);
                extra.push((q, crit(q, g)?));
            }
            // keep only samples on either side of the change, so no spurious run
            // (a count between the two, where two crossings nearly touch) appears
            let cut = extra.iter().position(|e| e.0 >= b).unwrap_or(extra.len());
            let mut kept: Vec<_> = extra[..cut]
                .iter()
                .filter(|e| e.1.len() == na)
                .cloned()
                .collect();
            kept.extend(extra[cut..].iter().filter(|e| e.1.len() == nb).cloned());
            let n = kept.len();
            samples.splice(i + 1..i + 1, kept);
            i += n + 1;
        }
        // branches: the k-th critical speed, over runs of q with the same count
        let mut runs: Vec<(usize, Vec<Vec<(f64, f64)>>, bool)> = Vec::new();
        for (q, cs) in &samples {
            for c in cs {
                vmax = vmax.max(v.speed_ft_s(c.value));
                let _ = writeln!(
                    csv,
                    "{g},{q},{},{},{}",
                    v.speed_ft_s(c.value),
                    v.hz(c.nu),
                    c.onset
                );
            }
            match runs.last_mut() {
                Some((n, lines, _)) if *n == cs.len() => {
                    for (k, c) in cs.iter().enumerate() {
                        lines[k].push((*q, v.speed_ft_s(c.value)));
                    }
                }
                _ => runs.push((
                    cs.len(),
                    cs.iter()
                        .map(|c| vec![(*q, v.speed_ft_s(c.value))])
                        .collect(),
                    cs.first().is_some_and(|c| c.onset),
                )),
            }
        }
        for (n, lines, onset) in runs {
            if n == 2 {
                // unstable between the two: one curve, lower branch out and the
                // upper one back, closed at the nose
                let mut joined = lines[0].clone();
                joined.extend(lines[1].iter().rev());
                shaded.push((joined.clone(), false, fill));
                panel.lines.push((joined, style));
            } else {
                if n == 1 && onset {
                    shaded.push((lines[0].clone(), true, fill));
                }
                for l in lines {
                    panel.lines.push((l, style));
                }
            }
        }
        panel
            .legend
            .push((format!("critical speed, g = {g}"), Swatch::Line(style)));
        panel.legend.push((
            format!("unstable, g = {g}"),
            Swatch::Patch(mix_white(fill, 0.35)),
        ));
    }
    panel.y.hi = (1.25 * vmax / 10.0).ceil() * 10.0;
    for (mut pts, above, col) in shaded {
        if above {
            // unstable above the one critical speed: up to the top of the axis
            let (first, last) = (pts[0].0, pts[pts.len() - 1].0);
            pts.push((last, panel.y.hi));
            pts.push((first, panel.y.hi));
        }
        panel.fills.push((pts, col, 0.35));
    }
    let mut p0 = base;
    p0.kappa = 0.0;
    let v_ex = v.speed_ft_s(cf::eq10_speed(&p0));
    panel
        .markers
        .push(((q0, v_ex), String::new(), palette::VERMILLION));
    panel.legend.push((
        format!("the example vehicle, R'/R = 0.875: {v_ex:.1} ft/s at g = 0"),
        Swatch::Marker(palette::VERMILLION),
    ));
    rendered(
        "fig07-critical-speed-vs-profile",
        "Critical speed against R'/R with the rail radius fixed, at g = 0 and g = 0.5 (kappa = 0): closer conformity raises both the conicity and the gravitational stiffness.",
        format!("Fig. 7: critical speed against R'/R, R' fixed (λ and ε both move); vehicle {}, lateral group, κ = 0", v.name),
        vec![panel],
        (1600, 1200),
        csv,
    )
}

pub fn fig08(v: &Vehicle, opts: &MapOptions) -> Result<Made> {
    let grid_for = |g: f64| {
        grid2(
            ax(Quantity::Kappa, 0.05, 8.0, true),
            ax(Quantity::Speed, 5.0, 250.0, false),
            vec![(Quantity::Eps2, 0.3), (Quantity::G, g)],
        )
    };
    let grid = grid_for(0.5)?;
    let data = compute_map(v, &grid, &[Group::Lateral], opts)?;
    let g0 = grid_for(0.0)?;
    let d0 = compute_map(v, &g0, &[Group::Lateral], opts)?;
    let mut csv = String::new();
    prefix_csv("eps2=0.3 g=0.5", &data.csv, &mut csv);
    prefix_csv("eps2=0.3 g=0", &d0.csv, &mut csv);
    let mut panel = region_panel(
        "",
        &grid,
        &data,
        LineStyle::solid(palette::BLACK, 3),
        "critical speeds, g = 0.5 (regions coloured)",
    );
    let dash = LineStyle::dashed(palette::VERMILLION, 3);
    panel.lines.extend(lines_of(
        &d0.curves,
        Group::Lateral,
        FieldKind::LeastStable,
        dash,
    ));
    panel.legend.push((
        "critical speeds, g = 0 (undamped reference)".into(),
        Swatch::Line(dash),
    ));
    panel.vlines.push((
        1.0,
        "κ = 1: the vehicle's wheelset inertia".into(),
        LineStyle::dashed(RGBColor(90, 90, 90), 1),
    ));
    rendered(
        "fig08-critical-speed-vs-wheelset-inertia",
        "Critical speeds against the wheelset-inertia factor kappa (eps2 = 0.3, g = 0.5, the g = 0 boundary for reference): past a certain inertia the boundary folds and three critical speeds occur.",
        format!("Fig. 8: critical speeds against wheelset inertia; vehicle {}, lateral group, ε₂ = 0.3, g = 0.5 and g = 0", v.name),
        vec![panel],
        (1600, 1200),
        csv,
    )
}
