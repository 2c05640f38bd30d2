//! Figs. 5 and 9: critical speeds against damping.

use super::*;

/// eps2 giving the stiffness ratio r with the vehicle's eps2~.
pub(crate) fn eps2_for_ratio(v: &Vehicle, r: f64) -> f64 {
    v.nd.eps2g / r
}

/// Eq. 21's window of damping for stability at all speeds (κ = 0): the roots of
/// g² - 2 r g + 1 = 0, r the stiffness ratio; none for r <= 1.
pub fn eq21_window(r: f64) -> Option<(f64, f64)> {
    (r > 1.0).then(|| (r - (r * r - 1.0).sqrt(), r + (r * r - 1.0).sqrt()))
}

/// The boundary CSV of a κ = 0 plane with the paper's labels: the least-stable
/// boundary only, every mode "body" (massless wheelsets have no instability of
/// their own; see [`RegionRaster`]).
fn paper_labels_kappa0(csv: &str) -> String {
    let mut lines = csv.lines();
    let mut out = format!("{}\n", lines.next().unwrap_or_default());
    for line in lines {
        let mut cols: Vec<&str> = line.split(',').collect();
        // curve,<x>,<y>,frequency_hz,group,mode,unstable_side,field
        if cols.len() != 8 || cols[7] != "least_stable" {
            continue;
        }
        if cols[5] == "wheelset" {
            cols[5] = "body";
        }
        out.push_str(&cols.join(","));
        out.push('\n');
    }
    out
}

pub fn fig05(v: &Vehicle, opts: &MapOptions) -> Result<Made> {
    let mut panels = Vec::new();
    let mut csv = String::new();
    for r in [0.5, 2.0] {
        let grid = grid2(
            ax(Quantity::G, 0.0, 4.0, false),
            ax(Quantity::Speed, 2.0, 300.0, false),
            vec![
                (Quantity::Eps2, eps2_for_ratio(v, r)),
                (Quantity::Kappa, 0.0),
            ],
        )?;
        let data = compute_map(v, &grid, &[Group::Lateral], opts)?;
        let relabelled = paper_labels_kappa0(&data.csv);
        prefix_csv(&format!("ratio={r}"), &relabelled, &mut csv);
        let title = format!(
            "{} ε₂~/ε₂ = {r} (ε₂ = {:.4})",
            if r < 1.0 { "(a)" } else { "(b)" },
            eps2_for_ratio(v, r)
        );
        let mut p = region_panel(
            &title,
            &grid,
            &data,
            LineStyle::solid(palette::BLACK, 3),
            "critical speed",
        );
        let mark = LineStyle::dashed(palette::VERMILLION, 2);
        match eq21_window(r) {
            Some((lo, hi)) => {
                p.vlines.push((lo, format!("eq. 21: g = {lo:.3}"), mark));
                p.vlines.push((hi, format!("eq. 21: g = {hi:.3}"), mark));
                p.notes.push(
                    Note::new(
                        (0.5 * (lo + hi), 285.0),
                        format!("stable at all speeds for {lo:.2} < g < {hi:.2} (eq. 21)"),
                        palette::BLACK,
                        Anchor::Above,
                    )
                    .size(1.1),
                );
                p.legend.push((
                    "limits of eq. 21's damping window".into(),
                    Swatch::Line(mark),
                ));
            }
            None => {
                p.notes.push(
                    Note::new(
                        (2.0, 285.0),
                        format!("ratio {r} < 1: no damping keeps it stable at all speeds (eq. 21)"),
                        palette::BLACK,
                        Anchor::Above,
                    )
                    .size(1.1),
                );
            }
        }
        panels.push(p);
    }
    rendered(
        "fig05-critical-speed-vs-damping",
        "Critical speeds against the loss factor g at stiffness ratios 0.5 and 2 (kappa = 0): unstable between the two critical speeds, stable at all speeds inside the damping window of eq. 21 (marked); massless wheelsets, so every instability is the body's.",
        format!("Fig. 5: critical speeds against suspension damping g; vehicle {}, lateral group, κ = 0 (massless wheelsets: body instability only)", v.name),
        panels,
        (3200, 1300),
        csv,
    )
}

/// The lowest wheelset critical speed (onset) in ft/s at stiffness ratio r
/// (gravitational stiffness r eps2 at the vehicle's eps2), loss factor g, κ = 1.
pub fn fig09_wheelset_speed(v: &Vehicle, r: f64, g: f64) -> Result<Option<f64>> {
    fig09_wheelset_speed_at(v, fig09_eps2(v), r, g)
}

/// As [`fig09_wheelset_speed`] at suspension stiffness `eps2`.
pub fn fig09_wheelset_speed_at(v: &Vehicle, eps2: f64, r: f64, g: f64) -> Result<Option<f64>> {
    let mut p = v.params(Group::Lateral, 1.0);
    p.eps2 = eps2;
    p.eps2g = r * eps2;
    p.g = g;
    p.kappa = 1.0;
    let sweep = Sweep::new(
        Param::Speed,
        v.v_from_ft_s(5.0),
        v.v_from_ft_s(400.0),
        400,
        false,
    )?;
    Ok(critical_values(&p, &sweep, ModeSel::Wheelset)?
        .into_iter()
        .find(|c| c.onset)
        .map(|c| v.speed_ft_s(c.value)))
}

/// Suspension stiffness of Fig. 9: the one at which the vehicle's own
/// gravitational stiffness is the small case, eps2~/eps2 = 0.5.
pub fn fig09_eps2(v: &Vehicle) -> f64 {
    v.nd.eps2g / 0.5
}

pub fn fig09(v: &Vehicle, opts: &MapOptions) -> Result<Made> {
    let mut panels = Vec::new();
    let mut csv = String::new();
    let e = fig09_eps2(v);
    for (k, r) in [0.5, 2.0].into_iter().enumerate() {
        let eps2g = r * e;
        let grid = grid2(
            ax(Quantity::G, 0.0, 2.0, false),
            ax(Quantity::Speed, 5.0, 250.0, false),
            vec![
                (Quantity::Eps2, e),
                (Quantity::Epsg, eps2g),
                (Quantity::Kappa, 1.0),
            ],
        )?;
        let data = compute_map(v, &grid, &[Group::Lateral], opts)?;
        prefix_csv(&format!("eps2g={eps2g}"), &data.csv, &mut csv);
        let (raster, legend, _) = data.raster.colours(ColorMode::Regions);
        let mut p = Panel::new(
            format!(
                "({}) {} gravitational stiffness: ε₂~ = {eps2g:.4} = {r} ε₂{}",
                ["a", "b"][k],
                if r < 1.0 { "small" } else { "large" },
                if r < 1.0 { " (the vehicle's)" } else { "" }
            ),
            axis_spec(&grid.axes[0], grid.units),
            axis_spec(&grid.axes[1], grid.units),
        );
        p.raster = Some(raster);
        p.regions = Some(data.raster.layer());
        let body = LineStyle::solid(RGBColor(120, 60, 0), 3);
        let wheel = LineStyle::dashed(RGBColor(0, 60, 140), 3);
        p.lines.extend(lines_of(
            &data.curves,
            Group::Lateral,
            FieldKind::Body,
            body,
        ));
        p.lines.extend(lines_of(
            &data.curves,
            Group::Lateral,
            FieldKind::Wheelset,
            wheel,
        ));
        p.legend = legend;
        p.legend.push(("body boundary".into(), Swatch::Line(body)));
        p.legend
            .push(("wheelset boundary".into(), Swatch::Line(wheel)));
        // the exact wheelset critical speed at small damping, in numbers
        let mut speeds = Vec::new();
        for g in [0.0, 0.1, 0.2] {
            speeds.push(fig09_wheelset_speed(v, r, g)?);
        }
        let shown: Vec<String> = speeds
            .iter()
            .map(|s| s.map_or("none".into(), |s| format!("{s:.1}")))
            .collect();
        let text = format!(
            "exact wheelset critical speed: {} (g = 0), {} (g = 0.1), {} (g = 0.2) ft/s",
            shown[0], shown[1], shown[2]
        );
        p.notes
            .push(Note::new((1.0, 12.0), text, palette::BLACK, Anchor::Below).size(1.05));
        if let (Some(a), Some(b)) = (speeds[0], speeds[2]) {
            let trend = if b - a > 0.05 {
                "rises with small damping (the paper says damping lowers it)"
            } else if a - b > 0.05 {
                "falls with small damping, as the paper says"
            } else {
                "is flat at small damping"
            };
            p.notes.push(
                Note::new(
                    (1.0, 12.0),
                    format!("here it {trend}"),
                    palette::BLACK,
                    Anchor::Below,
                )
                .offset(0.0, -30.0)
                .size(1.05),
            );
        }
        panels.push(p);
    }
    rendered(
        "fig09-body-wheelset-regions",
        "Regions of body and wheelset instability in the plane of damping g and speed (kappa = 1) for a small (0.5 eps2, the vehicle's own) and a large (2 eps2) gravitational stiffness at a fixed suspension stiffness eps2 = 1.3078; the exact wheelset critical speed at g = 0, 0.1, 0.2 stated in each panel.",
        format!("Fig. 9: effect of damping for small and large gravitational stiffness; vehicle {}, lateral group, κ = 1, ε₂ = {e:.4}", v.name),
        panels,
        (3200, 1300),
        csv,
    )
}
