//! The paper's figures (MODEL.md §7) for the built-in vehicle, computed at every
//! pixel, and the presentable stability map behind `huntmap map --png`.

use crate::boundary::{Boundaries, Curve, FieldKind};
use crate::closed_form as cf;
use crate::cpu::stability::OUT_WIDTH;
use crate::critical::{critical_values, Sweep};
use crate::error::{Error, Result};
use crate::grid::{Axis, Grid, Quantity};
use crate::map::{map_grid, MapOptions, Tile};
use crate::model::{Group, Param, Units, Vehicle};
use crate::modes::ModeSel;
use crate::render::{palette, AxisSpec, ColorBar, Figure, LineStyle, Panel, Raster, Swatch};
use crate::roots::roots;
use plotters::style::RGBColor;
use std::fmt::Write;

/// How a map's raster is coloured.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ColorMode {
    /// stable / body / wheelset / both (/ other) instability regions.
    Regions,
    /// Diverging scale of the largest growth rate, centred on zero.
    Growth,
}

/// Region of one grid point over the chosen groups.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Region {
    Stable = 0,
    Body = 1,
    Wheelset = 2,
    Both = 3,
    /// Unstable through a root that is no oscillatory constituent (a divergence).
    Other = 4,
}

impl Region {
    fn colour(self) -> RGBColor {
        match self {
            Region::Stable => palette::STABLE,
            Region::Body => palette::BODY,
            Region::Wheelset => palette::WHEELSET,
            Region::Both => palette::BOTH,
            Region::Other => palette::OTHER,
        }
    }
    fn label(self) -> &'static str {
        match self {
            Region::Stable => "stable",
            Region::Body => "body instability",
            Region::Wheelset => "wheelset instability",
            Region::Both => "body and wheelset instability",
            Region::Other => "other instability (divergence)",
        }
    }
    const ALL: [Region; 5] = [
        Region::Stable,
        Region::Body,
        Region::Wheelset,
        Region::Both,
        Region::Other,
    ];
}

/// The region code and largest growth rate of every point of one slice, filled
/// from the map's tiles.
pub struct RegionRaster {
    pub nx: usize,
    pub ny: usize,
    pub region: Vec<u8>,
    pub growth: Vec<f32>,
}

impl RegionRaster {
    pub fn new(nx: usize, ny: usize) -> RegionRaster {
        RegionRaster {
            nx,
            ny,
            region: vec![0; nx * ny],
            growth: vec![0.0; nx * ny],
        }
    }

    /// Takes a tile of the first z slice.
    pub fn push_tile(&mut self, tile: &Tile) {
        if tile.iz != 0 {
            return;
        }
        let n = tile.rows * tile.nx;
        for i in 0..n {
            let (mut body, mut wheel, mut top) = (false, false, f32::NEG_INFINITY);
            for slot in 0..tile.groups.len() {
                let v = &tile.data[(slot * n + i) * OUT_WIDTH..(slot * n + i + 1) * OUT_WIDTH];
                top = top.max(v[0]);
                body |= v[2] > 0.0;
                wheel |= v[3] > 0.0;
            }
            let r = match (body, wheel) {
                (true, true) => Region::Both,
                (true, false) => Region::Body,
                (false, true) => Region::Wheelset,
                (false, false) if top > 0.0 => Region::Other,
                _ => Region::Stable,
            };
            let k = tile.row0 * tile.nx + i;
            self.region[k] = r as u8;
            self.growth[k] = top;
        }
    }

    /// The raster, the legend entries of the regions present, or the colour bar.
    pub fn colours(&self, mode: ColorMode) -> (Raster, Vec<(String, Swatch)>, Option<ColorBar>) {
        match mode {
            ColorMode::Regions => {
                let mut present = [false; 5];
                let rgb = self
                    .region
                    .iter()
                    .map(|&r| {
                        present[r as usize] = true;
                        let c = Region::ALL[r as usize].colour();
                        [c.0, c.1, c.2]
                    })
                    .collect();
                let legend = Region::ALL
                    .iter()
                    .filter(|r| present[**r as usize] || **r == Region::Stable)
                    .map(|r| (r.label().to_string(), Swatch::Patch(r.colour())))
                    .collect();
                (
                    Raster {
                        nx: self.nx,
                        ny: self.ny,
                        rgb,
                        hatch: None,
                    },
                    legend,
                    None,
                )
            }
            ColorMode::Growth => {
                // each side scaled by the 99th percentile of its own magnitudes, so
                // a few extremes do not wash the picture out and the stable side
                // (growth rates often far smaller) keeps its contrast; colour ~
                // sign * sqrt(|g| / scale)
                let pct = |mut m: Vec<f32>| -> f64 {
                    m.sort_by(f32::total_cmp);
                    m.get(m.len() * 99 / 100)
                        .copied()
                        .map_or(1.0, |x| x as f64)
                        .max(1e-12)
                };
                let pos = pct(self.growth.iter().copied().filter(|&g| g > 0.0).collect());
                let neg = pct(self
                    .growth
                    .iter()
                    .filter(|&&g| g < 0.0)
                    .map(|g| -g)
                    .collect());
                let bar = ColorBar {
                    title: "Re s [-]".into(),
                    stops: palette::DIVERGING.to_vec(),
                    ticks: [-1.0, -0.5, 0.0, 0.5, 1.0]
                        .iter()
                        .map(|&t: &f64| {
                            let scale = if t < 0.0 { neg } else { pos };
                            (t, format!("{:+.2e}", t.signum() * t * t * scale))
                        })
                        .collect(),
                };
                let rgb = self
                    .growth
                    .iter()
                    .map(|&g| {
                        let g = g as f64;
                        let t = if g < 0.0 {
                            -(-g / neg).sqrt()
                        } else {
                            (g / pos).sqrt()
                        };
                        bar.colour(t)
                    })
                    .collect();
                let legend = vec![];
                (
                    Raster {
                        nx: self.nx,
                        ny: self.ny,
                        rgb,
                        hatch: None,
                    },
                    legend,
                    Some(bar),
                )
            }
        }
    }
}

/// Axis title with unit (and the log scale named).
pub fn axis_title(q: Quantity, units: Units, log: bool) -> String {
    let name = match q {
        Quantity::Speed => "speed V",
        Quantity::Eps2 => "suspension stiffness ε₂",
        Quantity::K2 => "lateral stiffness per side k₂",
        Quantity::G => "loss factor g",
        Quantity::Kappa => "wheelset-inertia factor κ",
        Quantity::Epsg => "gravitational stiffness ε₂~",
        Quantity::Alpha => "conicity group α",
        Quantity::Eta => "viscous damping η",
        Quantity::C2 => "lateral damper per side c₂",
    };
    let unit = match q.unit(units) {
        "-" => "[-]".to_string(),
        u => format!("[{u}]"),
    };
    format!("{name} {unit}{}", if log { ", log scale" } else { "" })
}

pub fn axis_spec(a: &Axis, units: Units) -> AxisSpec {
    AxisSpec {
        title: axis_title(a.quantity, units, a.log),
        lo: a.start,
        hi: a.end,
        log: a.log,
    }
}

fn short_name(p: Param) -> &'static str {
    match p {
        Param::Speed => "v",
        Param::Eps2 => "ε₂",
        Param::G => "g",
        Param::Kappa => "κ",
        Param::Eps2g => "ε₂~",
        Param::Alpha => "α",
        Param::Eta => "η",
    }
}

/// "g = 0.5, κ = 1, ε₂~ = 0.6539, ...": every model parameter that is not an axis.
pub fn fixed_text(vehicle: &Vehicle, grid: &Grid, group: Group) -> Result<String> {
    let base = grid.base_params(vehicle, group)?;
    let on_axis: Vec<Param> = grid.axes.iter().map(|a| a.quantity.param()).collect();
    let mut parts = Vec::new();
    for p in [
        Param::Speed,
        Param::Eps2,
        Param::G,
        Param::Kappa,
        Param::Eps2g,
        Param::Alpha,
    ] {
        if on_axis.contains(&p) {
            continue;
        }
        let v = base.get(p);
        parts.push(if p == Param::Speed {
            let fixed = grid
                .fixed
                .iter()
                .find(|(q, _)| *q == Quantity::Speed)
                .map(|f| f.1);
            format!(
                "V = {} {}",
                fmt_value(fixed.unwrap_or(v)),
                Quantity::Speed.unit(grid.units)
            )
        } else {
            format!("{} = {}", short_name(p), fmt_value(v))
        });
    }
    Ok(parts.join(", "))
}

fn fmt_value(x: f64) -> String {
    if x == 0.0 {
        "0".into()
    } else if x.abs() >= 1e-3 && x.abs() < 1e4 {
        let s = format!("{x:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        format!("{x:.3e}")
    }
}

fn groups_text(groups: &[Group]) -> String {
    match groups {
        [g] => format!("{} group", g.name()),
        _ => "lateral and yaw groups".into(),
    }
}

/// A computed map: raster, boundaries, stats.
pub struct MapData {
    pub raster: RegionRaster,
    pub curves: Vec<Curve>,
    pub csv: String,
}

/// Maps a two-axis grid on the CPU and traces its boundaries.
pub fn compute_map(
    vehicle: &Vehicle,
    grid: &Grid,
    groups: &[Group],
    opts: &MapOptions,
) -> Result<MapData> {
    let mut raster = RegionRaster::new(grid.nx(), grid.ny());
    let mut b = Boundaries::new(vehicle, grid, groups)?;
    map_grid(vehicle, grid, groups, opts, |t| {
        raster.push_tile(t);
        b.push_tile(t)
    })?;
    Ok(MapData {
        raster,
        curves: b.curves.clone(),
        csv: b.to_csv(),
    })
}

/// Points of a curve in user units.
fn points(c: &Curve) -> Vec<(f64, f64)> {
    c.vertices.iter().map(|v| (v.x, v.y)).collect()
}

/// The presentable picture of a two-axis map (`huntmap map --png`): the raster,
/// the least-stable boundary of each group over it, axes, legend or colour bar.
pub fn map_figure(
    vehicle: &Vehicle,
    grid: &Grid,
    groups: &[Group],
    raster: &RegionRaster,
    curves: &[Curve],
    mode: ColorMode,
    size: (u32, u32),
) -> Result<Figure> {
    let (r, mut legend, bar) = raster.colours(mode);
    let mut panel = Panel::new(
        "",
        axis_spec(&grid.axes[0], grid.units),
        axis_spec(&grid.axes[1], grid.units),
    );
    panel.raster = Some(r);
    panel.colorbar = bar;
    for c in curves.iter().filter(|c| c.field == FieldKind::LeastStable) {
        let style = if c.group == Group::Lateral {
            LineStyle::solid(palette::BLACK, 2)
        } else {
            LineStyle::dashed(palette::BLACK, 2)
        };
        panel.lines.push((points(c), style));
    }
    for g in groups {
        let style = if *g == Group::Lateral {
            LineStyle::solid(palette::BLACK, 2)
        } else {
            LineStyle::dashed(palette::BLACK, 2)
        };
        legend.push((
            format!("stability boundary, {} group", g.name()),
            Swatch::Line(style),
        ));
    }
    panel.legend = legend;
    let title = format!(
        "Stability map: vehicle {}, {}; {}",
        vehicle.name,
        groups_text(groups),
        fixed_text(vehicle, grid, groups[0])?
    );
    Ok(Figure {
        title,
        width: size.0,
        height: size.1,
        panels: vec![panel],
    })
}

/// One rendered figure: file stem, PNG bytes, CSV text, one line on what it shows.
pub struct Rendered {
    pub stem: &'static str,
    pub png: Vec<u8>,
    pub csv: String,
    pub about: &'static str,
}

/// Resolution of every map figure along each axis.
pub const MAP_N: usize = 1024;

fn grid2(x: Axis, y: Axis, fixed: Vec<(Quantity, f64)>) -> Result<Grid> {
    Grid::new(vec![x, y], fixed, Units::Imperial)
}

fn ax(q: Quantity, start: f64, end: f64, log: bool) -> Axis {
    Axis {
        quantity: q,
        start,
        end,
        count: MAP_N,
        log,
    }
}

fn prefix_csv(series: &str, csv: &str, out: &mut String) {
    for line in csv.lines().skip(1) {
        let _ = writeln!(out, "{series},{line}");
    }
}

const MAP_CSV_HEADER: &str = "series,curve,x,y,frequency_hz,group,mode,unstable_side,field\n";

fn lines_of(
    curves: &[Curve],
    group: Group,
    field: FieldKind,
    style: LineStyle,
) -> Vec<(Vec<(f64, f64)>, LineStyle)> {
    curves
        .iter()
        .filter(|c| c.group == group && c.field == field)
        .map(|c| (points(c), style))
        .collect()
}

/// A map panel with its regions and the least-stable boundary in `style`.
fn region_panel(title: &str, grid: &Grid, data: &MapData, style: LineStyle, label: &str) -> Panel {
    let (r, mut legend, _) = data.raster.colours(ColorMode::Regions);
    let mut p = Panel::new(
        title,
        axis_spec(&grid.axes[0], grid.units),
        axis_spec(&grid.axes[1], grid.units),
    );
    p.raster = Some(r);
    for c in data
        .curves
        .iter()
        .filter(|c| c.field == FieldKind::LeastStable)
    {
        p.lines.push((points(c), style));
    }
    legend.push((label.to_string(), Swatch::Line(style)));
    p.legend = legend;
    p
}

/// Draws a figure and packs it with its CSV and its one line of explanation.
fn rendered(
    stem: &'static str,
    about: &'static str,
    title: String,
    panels: Vec<Panel>,
    (width, height): (u32, u32),
    csv: String,
) -> Result<Rendered> {
    let fig = Figure {
        title,
        width,
        height,
        panels,
    };
    Ok(Rendered {
        stem,
        png: crate::render::render(&fig)?,
        csv,
        about,
    })
}

/// Fig. 3: root locus of the lateral group, g = 0, kappa = 1.
fn fig03(v: &Vehicle) -> Result<Rendered> {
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
        for mark in [10.0, 20.0, 30.0, 40.0, 60.0, 80.0, 100.0] {
            if let Some(q) = br
                .iter()
                .min_by(|x, y| (x.0 - mark).abs().total_cmp(&(y.0 - mark).abs()))
            {
                a.markers
                    .push(((q.2, q.1), format!("{mark:.0}"), colours[k]));
            }
        }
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
            "branch starting as the slow kinematic mode".to_string(),
            Swatch::Line(LineStyle::solid(colours[0], 3)),
        ),
        (
            "branch starting as the body on its springs".to_string(),
            Swatch::Line(LineStyle::solid(colours[1], 3)),
        ),
        (
            "body fixed (elastically restrained wheelsets)".to_string(),
            Swatch::Line(LineStyle::dashed(palette::BLACK, 2)),
        ),
        (
            "speed along the branch [ft/s]".to_string(),
            Swatch::Marker(palette::BLACK),
        ),
    ];
    a.legend = legend.clone();
    b.legend = legend[..3].to_vec();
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
fn fig04(v: &Vehicle) -> Result<Rendered> {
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
        format!("Fig. 4: eq. 16 as LHS = RHS against Ω²; intersections are the critical frequencies; vehicle {}, lateral group, κ = 0", v.name),
        vec![panel],
        (1600, 1200),
        csv,
    )
}

/// eps2 giving the stiffness ratio r with the vehicle's eps2~.
fn eps2_for_ratio(v: &Vehicle, r: f64) -> f64 {
    v.nd.eps2g / r
}

fn fig05(v: &Vehicle, opts: &MapOptions) -> Result<Rendered> {
    let mut panels = Vec::new();
    let mut csv = String::from(MAP_CSV_HEADER);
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
        prefix_csv(&format!("ratio={r}"), &data.csv, &mut csv);
        panels.push(region_panel(
            &format!("ε₂~/ε₂ = {r} (ε₂ = {:.4})", eps2_for_ratio(v, r)),
            &grid,
            &data,
            LineStyle::solid(palette::BLACK, 3),
            "critical speed",
        ));
    }
    rendered(
        "fig05-critical-speed-vs-damping",
        "Critical speeds against the loss factor g at stiffness ratios 0.5 and 2 (kappa = 0): unstable between the two critical speeds, stable at all speeds inside the damping window of eq. 21.",
        format!("Fig. 5: critical speeds against suspension damping g; vehicle {}, lateral group, κ = 0", v.name),
        panels,
        (3200, 1200),
        csv,
    )
}

fn fig06_pair(v: &Vehicle, opts: &MapOptions, kappa: f64) -> Result<(Panel, String)> {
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
    let mut csv = String::from(MAP_CSV_HEADER);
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
    Ok((panel, csv))
}

fn fig06(v: &Vehicle, opts: &MapOptions) -> Result<Rendered> {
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

fn fig06b(v: &Vehicle, opts: &MapOptions) -> Result<Rendered> {
    let (panel, csv) = fig06_pair(v, opts, 1.0)?;
    rendered(
        "fig06b-speed-stiffness-kappa1",
        "Fig. 6 with full wheelset inertia (kappa = 1): the wheelset instability appears at high speed for every stiffness.",
        format!(
            "Fig. 6b: as Fig. 6 with full wheelset inertia; vehicle {}, lateral group, κ = 1",
            v.name
        ),
        vec![panel],
        (1600, 1200),
        csv,
    )
}

/// Fig. 7: critical speeds against R'/R with R' fixed (lambda and eps both move).
fn fig07(v: &Vehicle) -> Result<Rendered> {
    // the built-in vehicle has R'/R = 0.875 (MODEL.md §5): lambda ~ 1/(1 - q),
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
    for (g, style) in [
        (0.0, LineStyle::dashed(palette::BLACK, 3)),
        (0.5, LineStyle::solid(palette::BLACK, 3)),
    ] {
        // branches: the k-th critical speed, over runs of q with the same count
        let mut runs: Vec<(usize, Vec<Vec<(f64, f64)>>)> = Vec::new();
        for &q in &qs {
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
            let cs = critical_values(&p, &sweep, ModeSel::LeastStable)?;
            for c in &cs {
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
                Some((n, lines)) if *n == cs.len() => {
                    for (k, c) in cs.iter().enumerate() {
                        lines[k].push((q, v.speed_ft_s(c.value)));
                    }
                }
                _ => runs.push((
                    cs.len(),
                    cs.iter()
                        .map(|c| vec![(q, v.speed_ft_s(c.value))])
                        .collect(),
                )),
            }
        }
        for (_, lines) in runs {
            for l in lines {
                panel.lines.push((l, style));
            }
        }
        panel
            .legend
            .push((format!("critical speed, g = {g}"), Swatch::Line(style)));
    }
    panel.y.hi = (1.25 * vmax / 10.0).ceil() * 10.0;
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

fn fig08(v: &Vehicle, opts: &MapOptions) -> Result<Rendered> {
    let grid = grid2(
        ax(Quantity::Kappa, 0.05, 8.0, true),
        ax(Quantity::Speed, 5.0, 250.0, false),
        vec![(Quantity::Eps2, 0.3), (Quantity::G, 0.5)],
    )?;
    let data = compute_map(v, &grid, &[Group::Lateral], opts)?;
    let mut csv = String::from(MAP_CSV_HEADER);
    prefix_csv("eps2=0.3 g=0.5", &data.csv, &mut csv);
    let panel = region_panel(
        "",
        &grid,
        &data,
        LineStyle::solid(palette::BLACK, 3),
        "critical speeds",
    );
    rendered(
        "fig08-critical-speed-vs-wheelset-inertia",
        "Critical speeds against the wheelset-inertia factor kappa (eps2 = 0.3, g = 0.5): past a certain inertia the boundary folds and three critical speeds occur.",
        format!("Fig. 8: critical speeds against wheelset inertia; vehicle {}, lateral group, ε₂ = 0.3, g = 0.5", v.name),
        vec![panel],
        (1600, 1200),
        csv,
    )
}

fn fig09(v: &Vehicle, opts: &MapOptions) -> Result<Rendered> {
    let mut panels = Vec::new();
    let mut csv = String::from(MAP_CSV_HEADER);
    for r in [2.0, 0.5] {
        let grid = grid2(
            ax(Quantity::G, 0.0, 2.0, false),
            ax(Quantity::Speed, 5.0, 250.0, false),
            vec![
                (Quantity::Eps2, eps2_for_ratio(v, r)),
                (Quantity::Kappa, 1.0),
            ],
        )?;
        let data = compute_map(v, &grid, &[Group::Lateral], opts)?;
        prefix_csv(&format!("ratio={r}"), &data.csv, &mut csv);
        let (raster, legend, _) = data.raster.colours(ColorMode::Regions);
        let mut p = Panel::new(
            format!("ε₂~/ε₂ = {r} (ε₂ = {:.4})", eps2_for_ratio(v, r)),
            axis_spec(&grid.axes[0], grid.units),
            axis_spec(&grid.axes[1], grid.units),
        );
        p.raster = Some(raster);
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
        panels.push(p);
    }
    rendered(
        "fig09-body-wheelset-regions",
        "Regions of body and wheelset instability in the plane of damping g and speed (kappa = 1) for a large (2) and a small (0.5) stiffness ratio.",
        format!("Fig. 9: regions of body and wheelset instability, damping against speed; vehicle {}, lateral group, κ = 1", v.name),
        panels,
        (3200, 1200),
        csv,
    )
}

fn fig10(v: &Vehicle, opts: &MapOptions) -> Result<Rendered> {
    let grid = grid2(
        ax(Quantity::Eps2, 0.01, 100.0, true),
        ax(Quantity::Speed, 5.0, 250.0, false),
        vec![(Quantity::G, 0.5), (Quantity::Kappa, 1.0)],
    )?;
    let groups = [Group::Lateral, Group::Yaw];
    let data = compute_map(v, &grid, &groups, opts)?;
    let mut csv = String::from(MAP_CSV_HEADER);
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
        p.lines.extend(lines_of(&data.curves, group, field, style));
        p.legend.push((name.to_string(), Swatch::Line(style)));
    }
    rendered(
        "fig10-four-critical-speeds",
        "The four critical speeds against eps2 (g = 0.5, kappa = 1): body lateral, body yaw, wheelsets in phase and in antiphase, over the regions of body and wheelset instability of both groups.",
        format!("Fig. 10: the four critical speeds against lateral suspension stiffness; vehicle {}, both groups, g = 0.5, κ = 1", v.name),
        vec![p],
        (1600, 1200),
        csv,
    )
}

/// The file stems of [`all_figures`], in order: `figures` checks every output
/// path (`STEM.png`, `STEM.csv`) before the work.
pub const STEMS: [&str; 9] = [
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

/// Every figure, in order. `opts` chooses the backend of the maps.
pub fn all_figures(v: &Vehicle, opts: &MapOptions) -> Result<Vec<Rendered>> {
    if v.name != crate::vehicle::BUILTIN {
        return Err(Error::Request(
            "the figures are drawn for the built-in vehicle wickens1965".into(),
        ));
    }
    // a signal is honoured between figures too (the maps check every tile)
    let c = crate::output::check_interrupt;
    Ok(vec![
        fig03(v)?,
        { c()?; fig04(v)? },
        { c()?; fig05(v, opts)? },
        { c()?; fig06(v, opts)? },
        { c()?; fig06b(v, opts)? },
        { c()?; fig07(v)? },
        { c()?; fig08(v, opts)? },
        { c()?; fig09(v, opts)? },
        { c()?; fig10(v, opts)? },
    ])
}
