//! The picture of a [`crate::locus::Locus`]: (a) the root locus, growth rate against
//! frequency; (b) frequency against speed; (c) damping ratio against speed. Each
//! branch is drawn in the colour of its label where it has it (body orange,
//! wheelset sky blue, other grey), the lateral group solid and the yaw group
//! dashed. Built on the `render` module's `Figure`/`Panel` as they are.

use crate::error::Result;
use crate::grid::Quantity;
use crate::locus::Locus;
use crate::model::Group;
use crate::modes::Label;
use crate::render::{palette, AxisSpec, Figure, LineStyle, Panel, Swatch};
use plotters::style::RGBColor;

/// Size of the picture, pixels.
pub const LOCUS_SIZE: (u32, u32) = (4200, 1300);

fn colour(label: Label) -> RGBColor {
    match label {
        Label::Body => palette::BODY,
        Label::Wheelset => palette::WHEELSET,
        Label::Other => palette::OTHER,
    }
}

fn style(label: Label, dashed: bool) -> LineStyle {
    if dashed {
        LineStyle::dashed(colour(label), 3)
    } else {
        LineStyle::solid(colour(label), 3)
    }
}

/// One root of a branch in a locus picture.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotRoot {
    pub label: Label,
    pub frequency_hz: f64,
    pub growth_per_s: f64,
    pub damping_ratio_pct: f64,
}

/// What a locus picture draws: branches of roots against speed, per group.
#[derive(Debug, Clone, PartialEq)]
pub struct LocusPlot {
    pub title: String,
    /// The speed axis: unit, start, end, log.
    pub speed_unit: &'static str,
    pub speed: (f64, f64, bool),
    /// Title of the growth-rate axis, with its unit.
    pub growth_title: String,
    /// Per group: drawn dashed (the 3 x 3 model's yaw group).
    pub dashed: Vec<bool>,
    /// The legend line naming the groups' line styles, where there are two.
    pub groups_legend: Option<String>,
    /// Where set, the growth axis of (a) covers only the oscillations damped less
    /// than this (per cent), the rest drawn off the scale as noted.
    pub focus_pct: Option<f64>,
    /// (group index, branch) -> [(speed, root)], ascending speed.
    pub branches: std::collections::BTreeMap<(usize, usize), Vec<(f64, PlotRoot)>>,
}

/// (lo, hi) padded by 5 % (and never empty).
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let pad = 0.05 * (hi - lo).abs().max(1e-9 * hi.abs().max(1.0));
    (lo - pad, hi + pad)
}

/// The figure of a 3 x 3 model's locus: three panels side by side.
pub fn locus_figure(l: &Locus) -> Result<Figure> {
    // (group, branch) -> [(speed, mode)]
    let mut branches: std::collections::BTreeMap<(usize, usize), Vec<(f64, PlotRoot)>> =
        Default::default();
    for r in &l.rows {
        let gi = l.groups.iter().position(|g| *g == r.group).unwrap_or(0);
        for m in &r.modes {
            branches.entry((gi, m.branch)).or_default().push((
                r.speed,
                PlotRoot {
                    label: m.label,
                    frequency_hz: m.frequency_hz,
                    growth_per_s: m.growth_per_s,
                    damping_ratio_pct: m.damping_ratio_pct,
                },
            ));
        }
    }
    let damping = if l.eta > 0.0 {
        format!("viscous damper eta = {}", l.eta)
    } else {
        format!("g = {}", l.g)
    };
    plot(&LocusPlot {
        title: format!(
            "Eigenvalues against speed: vehicle {}, {} group{}, {damping}, κ = {}",
            l.vehicle,
            l.groups
                .iter()
                .map(|g| g.name())
                .collect::<Vec<_>>()
                .join(" and "),
            if l.groups.len() == 2 { "s" } else { "" },
            l.kappa
        ),
        speed_unit: Quantity::Speed.unit(l.units),
        speed: (l.speed.start, l.speed.end, l.speed.log),
        growth_title: "growth rate Re s V0/l [1/s]".into(),
        dashed: l.groups.iter().map(|g| *g == Group::Yaw).collect(),
        groups_legend: (l.groups.len() == 2)
            .then(|| "lateral group solid, yaw group dashed".to_string()),
        focus_pct: None,
        branches,
    })
}

/// The figure of any locus: (a) the root locus, (b) frequency and (c) damping
/// ratio against speed.
pub fn plot(l: &LocusPlot) -> Result<Figure> {
    let unit = l.speed_unit;
    let branches = &l.branches;
    let all = || branches.values().flat_map(|b| b.iter().map(|(_, m)| m));
    let fmax = all().map(|m| m.frequency_hz).fold(0.0, f64::max).max(1e-3) * 1.05;
    // growth axis from the oscillatory constituents (the subsidences reach far
    // below at low speed and would flatten the picture; they are clipped)
    let any_osc = all().any(|m| m.label != Label::Other);
    // with a damping-ratio focus, the growth axis of (a) covers the lightly
    // damped oscillations only (those that decide stability), where any are
    let light = |m: &PlotRoot| {
        m.label != Label::Other && l.focus_pct.is_none_or(|z| m.damping_ratio_pct < z)
    };
    let any_light = all().any(light);
    let (glo, ghi) = all()
        .filter(|m| {
            if any_light {
                light(m)
            } else {
                !any_osc || m.label != Label::Other
            }
        })
        .fold((0.0f64, 0.0f64), |(a, b), m| {
            (a.min(m.growth_per_s), b.max(m.growth_per_s))
        });
    let (glo, ghi) = padded(1.3 * glo, ghi.max(0.1 * glo.abs()));
    // the same for the damping ratio (a real root sits at 100 %)
    let (zlo, zhi) = all()
        .filter(|m| !any_osc || m.label != Label::Other)
        .fold((0.0f64, 0.0f64), |(a, b), m| {
            (a.min(m.damping_ratio_pct), b.max(m.damping_ratio_pct))
        });
    let (zlo, zhi) = padded(zlo, zhi);
    let off_scale =
        |lo: f64, hi: f64, f: fn(&PlotRoot) -> f64| all().any(|m| f(m) < lo || f(m) > hi);
    let note = |off: bool| {
        if off {
            " (other roots off the scale)"
        } else {
            ""
        }
    };
    let a_title = format!(
        "(a) root locus: growth rate against frequency{}",
        note(off_scale(glo, ghi, |m| m.growth_per_s))
    );
    let c_title = format!(
        "(c) damping ratio against speed{}",
        note(off_scale(zlo, zhi, |m| m.damping_ratio_pct))
    );
    let speed_axis = AxisSpec {
        title: format!("speed V [{unit}]"),
        lo: l.speed.0,
        hi: l.speed.1,
        log: l.speed.2,
    };
    let freq_axis = AxisSpec {
        title: "frequency [Hz]".into(),
        lo: 0.0,
        hi: fmax,
        log: false,
    };
    let mut a = Panel::new(
        a_title,
        freq_axis.clone(),
        AxisSpec {
            title: l.growth_title.clone(),
            lo: glo,
            hi: ghi,
            log: false,
        },
    );
    let mut b = Panel::new("(b) frequency against speed", speed_axis.clone(), freq_axis);
    let mut c = Panel::new(
        c_title,
        speed_axis,
        AxisSpec {
            title: "damping ratio -Re s/|s| [%]".into(),
            lo: zlo,
            hi: zhi,
            log: false,
        },
    );
    let grey = RGBColor(150, 150, 150);
    a.hlines
        .push((0.0, "stability limit".into(), LineStyle::solid(grey, 1)));
    c.hlines
        .push((0.0, "stability limit".into(), LineStyle::solid(grey, 1)));
    for (&(gi, _), pts) in branches {
        let dashed = l.dashed.get(gi).copied().unwrap_or(false);
        // one line per run of the same label (a label can change where two
        // branches veer)
        let mut start = 0;
        for i in 1..=pts.len() {
            if i == pts.len() || pts[i].1.label != pts[start].1.label {
                // overlap one point so the runs join
                let run = &pts[start..(i + 1).min(pts.len())];
                let st = style(pts[start].1.label, dashed);
                if run.len() > 1 {
                    a.lines.push((
                        run.iter()
                            .map(|(_, m)| (m.frequency_hz, m.growth_per_s))
                            .collect(),
                        st,
                    ));
                    b.lines
                        .push((run.iter().map(|(v, m)| (*v, m.frequency_hz)).collect(), st));
                    c.lines.push((
                        run.iter().map(|(v, m)| (*v, m.damping_ratio_pct)).collect(),
                        st,
                    ));
                }
                start = i;
            }
        }
    }
    // speeds marked along the least damped oscillatory branch of each group
    for gi in 0..l.dashed.len() {
        let key = branches
            .iter()
            .filter(|((g, _), pts)| *g == gi && pts.iter().any(|(_, m)| m.label != Label::Other))
            .max_by(|x, y| {
                let top = |p: &Vec<(f64, PlotRoot)>| {
                    p.iter()
                        .map(|(_, m)| m.growth_per_s)
                        .fold(f64::NEG_INFINITY, f64::max)
                };
                top(x.1).total_cmp(&top(y.1))
            })
            .map(|(k, _)| *k);
        if let Some(k) = key {
            let pts = &branches[&k];
            for q in 1..5 {
                let (v, m) = pts[(q * (pts.len() - 1)) / 4];
                a.markers.push((
                    (m.frequency_hz, m.growth_per_s),
                    format!("{v:.1} {unit}"),
                    colour(m.label),
                ));
            }
        }
    }
    let mut legend = vec![
        (
            "body mode".to_string(),
            Swatch::Line(LineStyle::solid(palette::BODY, 3)),
        ),
        (
            "wheelset mode".to_string(),
            Swatch::Line(LineStyle::solid(palette::WHEELSET, 3)),
        ),
        (
            "other root (subsidence, real root)".to_string(),
            Swatch::Line(LineStyle::solid(palette::OTHER, 3)),
        ),
    ];
    if let Some(text) = &l.groups_legend {
        legend.push((
            text.clone(),
            Swatch::Line(LineStyle::dashed(palette::BLACK, 2)),
        ));
    }
    a.legend = legend.clone();
    a.legend.push((
        format!("speed along the least damped branch [{unit}]"),
        Swatch::Marker(palette::BLACK),
    ));
    b.legend = legend.clone();
    c.legend = legend;
    Ok(Figure {
        title: l.title.clone(),
        width: LOCUS_SIZE.0,
        height: LOCUS_SIZE.1,
        panels: vec![a, b, c],
    })
}
