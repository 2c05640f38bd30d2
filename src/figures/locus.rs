//! Figs. 3 and 4: the root locus and the graphical solution of eq. 16.

use super::*;

/// Fig. 3: root locus of the lateral group, g = 0, kappa = 1.
pub fn fig03(v: &Vehicle) -> Result<Made> {
    let rate = v.v0 / v.l; // 1/s per unit of non-dimensional s
    let top = 110.0;
    let speeds: Vec<f64> = (0..=800)
        .map(|i| 2.0 * (top / 2.0f64).powf(i as f64 / 800.0))
        .collect();
    // the two oscillatory constituents, followed by continuity (the pairing that
    // moves the roots least from the previous speed); body fixed: one branch
    let mut roots_prev: Option<[crate::characteristic::C64; 2]> = None;
    let mut vehicle_branches: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(), Vec::new()];
    let mut fixed_branch: Vec<(f64, f64, f64)> = Vec::new();
    for &ft in &speeds {
        let mut p = v.params(Group::Lateral, v.v_from_ft_s(ft));
        p.g = 0.0;
        p.kappa = 1.0;
        let m = p.modes()?;
        let mut osc: Vec<_> = m
            .modes
            .iter()
            .filter(|x| x.label != crate::modes::Label::Other)
            .map(|x| x.s)
            .collect();
        if osc.len() == 2 {
            match roots_prev {
                Some([a, b]) => {
                    if (osc[0] - a).norm() + (osc[1] - b).norm()
                        > (osc[1] - a).norm() + (osc[0] - b).norm()
                    {
                        osc.swap(0, 1);
                    }
                }
                None => osc.sort_by(|a, b| a.im.total_cmp(&b.im)),
            }
            roots_prev = Some([osc[0], osc[1]]);
            for k in 0..2 {
                vehicle_branches[k].push((ft, osc[k].re * rate, v.hz(osc[k].im)));
            }
        }
        let r = roots(&p.body_fixed_poly())?;
        if let Some(s) = r
            .as_slice()
            .iter()
            .filter(|s| s.im > 1e-9 * s.norm())
            .min_by(|a, b| a.re.abs().total_cmp(&b.re.abs()))
        {
            fixed_branch.push((ft, s.re * rate, v.hz(s.im)));
        }
    }
    let mut csv = String::from("branch,speed_ft_s,growth_rate_per_s,frequency_hz,system\n");
    for (k, b) in vehicle_branches.iter().enumerate() {
        for &(ft, g, f) in b {
            let _ = writeln!(csv, "{k},{ft},{g},{f},vehicle");
        }
    }
    for &(ft, g, f) in &fixed_branch {
        let _ = writeln!(csv, "2,{ft},{g},{f},body fixed");
    }
    let all = vehicle_branches.iter().flatten().chain(fixed_branch.iter());
    let (mut gmin, mut gmax, mut fmax) = (0.0f64, 0.0f64, 0.0f64);
    for &(_, g, f) in all {
        gmin = gmin.min(g);
        gmax = gmax.max(g);
        fmax = fmax.max(f);
    }
    let pad = 0.05 * (gmax - gmin);
    let colours = [palette::BLUE, palette::VERMILLION];
    let mut a = Panel::new(
        "(a) root locus: growth rate against frequency",
        AxisSpec {
            title: "frequency [Hz]".into(),
            lo: 0.0,
            hi: fmax * 1.05,
            log: false,
        },
        AxisSpec {
            title: "growth rate Re s V0/l [1/s]".into(),
            lo: gmin - pad,
            hi: gmax + pad,
            log: false,
        },
    );
    let mut b = Panel::new(
        "(b) frequency against speed",
        AxisSpec {
            title: "speed V [ft/s]".into(),
            lo: 0.0,
            hi: top,
            log: false,
        },
        AxisSpec {
            title: "frequency [Hz]".into(),
            lo: 0.0,
            hi: fmax * 1.05,
            log: false,
        },
    );
    a.hlines.push((
        0.0,
        "stability limit".into(),
        LineStyle::solid(RGBColor(150, 150, 150), 1),
    ));
    for (k, br) in vehicle_branches.iter().enumerate() {
        a.lines.push((
            br.iter().map(|q| (q.2, q.1)).collect(),
            LineStyle::solid(colours[k], 3),
        ));
        b.lines.push((
            br.iter().map(|q| (q.0, q.2)).collect(),
            LineStyle::solid(colours[k], 3),
        ));
    }
    // speeds along the branches, labelled where a label does not crowd another:
    // the kinematic branch's labels to the left of its dots, the suspension
    // branch's to the right
    let frac = |p: (f64, f64), pa: &Panel| (pa.x.fraction(p.0), pa.y.fraction(p.1));
    for (k, br) in vehicle_branches.iter().enumerate() {
        // consecutive marks that sit together share one label ("30-100")
        let mut groups: Vec<(f64, f64, (f64, f64))> = Vec::new();
        for mark in [5.0, 10.0, 15.0, 20.0, 30.0, 40.0, 60.0, 80.0, 100.0] {
            let Some(q) = br
                .iter()
                .min_by(|x, y| (x.0 - mark).abs().total_cmp(&(y.0 - mark).abs()))
            else {
                continue;
            };
            let pt = (q.2, q.1);
            a.markers.push((pt, String::new(), colours[k]));
            let f = frac(pt, &a);
            match groups.last_mut() {
                Some(g)
                    if {
                        let g0 = frac(g.2, &a);
                        (g0.0 - f.0).abs() < 0.04 && (g0.1 - f.1).abs() < 0.06
                    } =>
                {
                    g.1 = mark
                }
                _ => groups.push((mark, mark, pt)),
            }
        }
        for (first, last, pt) in groups {
            let text = if first == last {
                format!("{first:.0}")
            } else {
                format!("{first:.0}-{last:.0}")
            };
            let (anchor, dx) = if k == 0 {
                (Anchor::Right, -10.0)
            } else {
                (Anchor::Left, 10.0)
            };
            a.notes
                .push(Note::new(pt, text, colours[k], anchor).offset(dx, 0.0));
        }
    }
    // the two critical speeds: the exact onsets along speed
    let mut p = v.params(Group::Lateral, 1.0);
    p.g = 0.0;
    p.kappa = 1.0;
    let sweep = Sweep::new(
        Param::Speed,
        v.v_from_ft_s(2.0),
        v.v_from_ft_s(top),
        800,
        true,
    )?;
    let mut crit: Vec<_> = Vec::new();
    for sel in [ModeSel::Body, ModeSel::Wheelset] {
        crit.extend(
            critical_values(&p, &sweep, sel)?
                .into_iter()
                .filter(|c| c.onset),
        );
    }
    crit.sort_by(|x, y| x.value.total_cmp(&y.value));
    for (i, c) in crit.iter().enumerate() {
        let (speed, hz) = (v.speed_ft_s(c.value), v.hz(c.nu));
        let m = p.with(Param::Speed, c.value).modes()?;
        // the mode on the imaginary axis
        let what = match m
            .modes
            .iter()
            .min_by(|x, y| x.s.re.abs().total_cmp(&y.s.re.abs()))
            .map(|x| x.label)
        {
            Some(crate::modes::Label::Body) => "body",
            Some(crate::modes::Label::Wheelset) => "wheelset",
            _ => "other",
        };
        let text = format!(
            "V{} = {speed:.1} ft/s: {what} instability begins",
            ["₁", "₂"][i.min(1)]
        );
        a.markers.push(((hz, 0.0), String::new(), palette::BLACK));
        let (anchor, dx, dy) = if i == 0 {
            (Anchor::Left, 30.0, -30.0)
        } else {
            (Anchor::Right, -20.0, -80.0)
        };
        a.notes.push(
            Note::new((hz, 0.0), text.clone(), palette::BLACK, anchor)
                .offset(dx, dy)
                .size(1.05),
        );
        b.markers.push(((speed, hz), String::new(), palette::BLACK));
        let (anchor, dx, dy) = if i == 0 {
            (Anchor::Left, 14.0, 30.0)
        } else {
            (Anchor::Right, -14.0, -30.0)
        };
        b.notes.push(
            Note::new((speed, hz), text, palette::BLACK, anchor)
                .offset(dx, dy)
                .size(1.05),
        );
    }
    // what the branch names mean
    for (i, line) in [
        "kinematic branch: the wheelsets' kinematic oscillation, frequency rising with speed",
        "suspension branch: the body swaying on its lateral springs, near their natural frequency",
    ]
    .iter()
    .enumerate()
    {
        a.notes.push(
            Note::new((0.02 * a.x.hi, a.y.hi), *line, colours[i], Anchor::Left)
                .offset(0.0, 22.0 + 26.0 * i as f64)
                .size(1.0),
        );
    }
    a.lines.push((
        fixed_branch.iter().map(|q| (q.2, q.1)).collect(),
        LineStyle::dashed(palette::BLACK, 2),
    ));
    b.lines.push((
        fixed_branch.iter().map(|q| (q.0, q.2)).collect(),
        LineStyle::dashed(palette::BLACK, 2),
    ));
    let legend = vec![
        (
            "kinematic branch (starts as the slow kinematic mode)".to_string(),
            Swatch::Line(LineStyle::solid(colours[0], 3)),
        ),
        (
            "suspension branch (starts as the body on its springs)".to_string(),
            Swatch::Line(LineStyle::solid(colours[1], 3)),
        ),
        (
            "body fixed (elastically restrained wheelsets)".to_string(),
            Swatch::Line(LineStyle::dashed(palette::BLACK, 2)),
        ),
        (
            "speed along the branch [ft/s]".to_string(),
            Swatch::Marker(palette::BLUE),
        ),
        (
            "critical speed (exact onset)".to_string(),
            Swatch::Marker(palette::BLACK),
        ),
    ];
    a.legend = legend.clone();
    b.legend = [&legend[..3], &legend[4..]].concat();
    rendered(
        "fig03-root-locus",
        "Root locus of the lateral group (g = 0, kappa = 1) as speed rises: growth rate against frequency with speeds marked, and frequency against speed; the body-fixed wheelset dashed.",
        format!("Fig. 3: roots of the complete vehicle as speed rises; vehicle {}, lateral group, g = 0, κ = 1", v.name),
        vec![a, b],
        (3200, 1300),
        csv,
    )
}

/// Fig. 4: both sides of eq. 16 against Omega^2 (kappa = 0).
pub fn fig04(v: &Vehicle) -> Result<Made> {
    let mut p = v.params(Group::Lateral, 1.0);
    p.kappa = 0.0;
    let r = cf::stiffness_ratio(&p);
    let gmin = cf::eq21_min_damping(&p).unwrap_or(0.05);
    let gs = [0.0, 0.02, gmin, 0.1, 0.3];
    let colours = [
        palette::BLACK,
        palette::BLUE,
        palette::VERMILLION,
        palette::GREEN,
        palette::PURPLE,
    ];
    let ymax = 2.0 * r;
    let mut panel = Panel::new(
        "",
        AxisSpec {
            title: "Ω² = ρ ν² / (2 ε₂) [-]".into(),
            lo: 0.0,
            hi: 1.2,
            log: false,
        },
        AxisSpec {
            title: "eq. 16 sides [-]".into(),
            lo: 0.0,
            hi: ymax,
            log: false,
        },
    );
    panel.hlines.push((
        r,
        format!("LHS = ε₂~/ε₂ = {r:.2}"),
        LineStyle::solid(palette::BLACK, 3),
    ));
    let mut csv = String::from("g,omega_sq,nu,speed_ft_s,frequency_hz\n");
    for (k, &g) in gs.iter().enumerate() {
        // RHS(Omega^2) = Omega^2 (1 - Omega^2 + g^2) / ((1 - Omega^2)^2 + g^2)
        let pts: Vec<(f64, f64)> = (0..=6000)
            .map(|i| {
                let w = 1.2 * i as f64 / 6000.0;
                let one = 1.0 - w;
                (w, w * (one + g * g) / (one * one + g * g))
            })
            .filter(|q| q.1.is_finite())
            .collect();
        let style = LineStyle::solid(colours[k], 2);
        panel.lines.push((pts, style));
        p.g = g;
        let mut speeds = Vec::new();
        for w in cf::eq16_omega_sq(&p) {
            let nu = (2.0 * p.eps2 * w / p.rho_b).sqrt();
            let speed = v.speed_ft_s(cf::eq17_wavelength(&p, w) * nu);
            panel.markers.push(((w, r), String::new(), colours[k]));
            speeds.push(format!("{speed:.1}"));
            let _ = writeln!(csv, "{g},{w},{nu},{speed},{}", v.hz(nu));
        }
        let label = if (g - gmin).abs() < 1e-12 {
            format!("RHS, g = {g:.3}: touches the LHS, the least damping for stability at all speeds (eq. 21)")
        } else if speeds.is_empty() {
            format!("RHS, g = {g}: no intersection, stable at all speeds")
        } else if speeds.len() == 1 {
            format!("RHS, g = {g}: critical speed {} ft/s", speeds[0])
        } else {
            format!(
                "RHS, g = {g}: critical speeds {} ft/s",
                speeds.join(" and ")
            )
        };
        panel.legend.push((label, Swatch::Line(style)));
    }
    panel.legend.push((
        "intersection: critical speed (eq. 17)".into(),
        Swatch::Marker(palette::BLACK),
    ));
    rendered(
        "fig04-eq16-graphical",
        "Eq. 16 solved graphically: the stiffness ratio (LHS) against the body-suspension side (RHS) over Omega^2 for several g; each intersection is a critical frequency, labelled with its critical speed.",
        format!("Fig. 4: eq. 16 solved graphically, each intersection a critical frequency; vehicle {}, κ = 0", v.name),
        vec![panel],
        (1600, 1200),
        csv,
    )
}
