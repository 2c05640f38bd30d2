//! The paper's figures (docs/MODEL.md §7) for the built-in vehicle, computed at every
//! pixel. Region classification (`crate::regions`) and the map picture behind
//! `huntmap map --png` (`crate::picture`) live outside; their names are
//! re-exported here for the binary.
//!
//! `crate::text` (`labels.rs`): axis titles and the fixed-parameter text; `maps`: a two-axis map
//! computed for a figure (regions and boundaries); one module per group of
//! figures (`locus`: 3-4, `damping`: 5 and 9, `stiffness`: 6, 6b and 10,
//! `profile`: 7-8, `schematic`: the vehicle model's plan view).

use crate::boundary::{Boundaries, Curve, FieldKind};
use crate::closed_form as cf;
use crate::critical::{critical_values, Sweep};
use crate::error::{Error, Result};
use crate::grid::{Axis, Grid, Quantity};
use crate::model::{Group, Param, Units, Vehicle};
use crate::modes::ModeSel;
use crate::progress::TileBar;
use crate::render::{palette, Anchor, AxisSpec, Figure, LineStyle, Note, Panel, Swatch};
use crate::roots::roots;
use crate::tiles::{map_tiles, MapOptions, TileRequest};
use plotters::style::RGBColor;
use std::fmt::Write;

mod damping;
mod locus;
mod maps;
mod profile;
mod schematic;
mod stiffness;

pub use crate::picture::*;
pub use crate::regions::*;
pub use crate::text::*;
pub use damping::*;
pub use locus::*;
pub use maps::*;
pub use profile::*;
pub use schematic::*;
pub use stiffness::*;

/// One figure before drawing: file stem, the figure, CSV text, one line on what
/// it shows.
pub struct Made {
    pub stem: &'static str,
    pub figure: Figure,
    pub csv: String,
    pub about: &'static str,
}

/// One drawn figure: file stem, PNG bytes, SVG text, CSV text, one line on what
/// it shows.
pub struct Rendered {
    pub stem: &'static str,
    pub png: Vec<u8>,
    pub svg: String,
    pub csv: String,
    pub about: &'static str,
}

impl Made {
    pub fn render(self) -> Result<Rendered> {
        Ok(Rendered {
            stem: self.stem,
            png: crate::render::render(&self.figure)?,
            svg: crate::render::render_svg(&self.figure)?,
            csv: self.csv,
            about: self.about,
        })
    }
}

/// Resolution of every map figure along each axis.
pub const MAP_N: usize = 1024;

pub(crate) fn grid2(x: Axis, y: Axis, fixed: Vec<(Quantity, f64)>) -> Result<Grid> {
    Grid::new(vec![x, y], fixed, Units::Imperial)
}

pub(crate) fn ax(q: Quantity, start: f64, end: f64, log: bool) -> Axis {
    Axis {
        quantity: q,
        start,
        end,
        count: MAP_N,
        log,
    }
}

/// Appends a boundary CSV's rows to a figure's CSV, each prefixed with its
/// series; the first call writes the header, `series,` and the boundary
/// CSV's own (`curve,eps2,speed_ft_s,...`: the axes named with their units).
/// Every series of one figure has the same axes, so the same header.
pub(crate) fn prefix_csv(series: &str, csv: &str, out: &mut String) {
    let mut lines = csv.lines();
    let header = lines.next().unwrap_or_default();
    if out.is_empty() {
        let _ = writeln!(out, "series,{header}");
    } else {
        debug_assert_eq!(
            out.lines().next(),
            Some(format!("series,{header}").as_str()),
            "every series of a figure has the same columns"
        );
    }
    for line in lines {
        let _ = writeln!(out, "{series},{line}");
    }
}

pub(crate) fn lines_of(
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
pub(crate) fn region_panel(
    title: &str,
    grid: &Grid,
    data: &MapData,
    style: LineStyle,
    label: &str,
) -> Panel {
    let (r, mut legend, _) = data.raster.colours(ColorMode::Regions);
    let mut p = Panel::new(
        title,
        axis_spec(&grid.axes[0], grid.units),
        axis_spec(&grid.axes[1], grid.units),
    );
    p.raster = Some(r);
    p.regions = Some(data.raster.layer());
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

/// Packs a figure with its CSV and its one line of explanation.
pub(crate) fn rendered(
    stem: &'static str,
    about: &'static str,
    title: String,
    panels: Vec<Panel>,
    (width, height): (u32, u32),
    csv: String,
) -> Result<Made> {
    Ok(Made {
        stem,
        figure: Figure {
            title,
            width,
            height,
            panels,
        },
        csv,
        about,
    })
}

/// Every figure, in order, before drawing. `opts` chooses the backend of the maps.
pub fn made_figures(v: &Vehicle, opts: &MapOptions) -> Result<Vec<Made>> {
    if v.name != crate::vehicle::BUILTIN {
        return Err(Error::Request(
            "the figures are drawn for the built-in vehicle wickens1965".into(),
        ));
    }
    // a signal is honoured between figures too (the maps check every tile)
    let makers: [&dyn Fn() -> Result<Made>; 10] = [
        &|| fig01(v),
        &|| fig03(v),
        &|| fig04(v),
        &|| fig05(v, opts),
        &|| fig06(v, opts),
        &|| fig06b(v, opts),
        &|| fig07(v),
        &|| fig08(v, opts),
        &|| fig09(v, opts),
        &|| fig10(v, opts),
    ];
    makers
        .iter()
        .map(|make| {
            crate::output::check_interrupt()?;
            make()
        })
        .collect()
}

/// The file stems of [`made_figures`], in order: `figures` checks every output
/// path (`STEM.png`, `STEM.svg`, `STEM.csv`) before the work (a test keeps the
/// two lists in step).
pub const STEMS: [&str; 10] = [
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

/// Every figure, in order, drawn (PNG and SVG).
pub fn all_figures(v: &Vehicle, opts: &MapOptions) -> Result<Vec<Rendered>> {
    // drawing all of them takes seconds too: a signal is honoured before each
    made_figures(v, opts)?
        .into_iter()
        .map(|m| {
            crate::output::check_interrupt()?;
            m.render()
        })
        .collect()
}

/// `c` at opacity `a` over white (the colour a translucent fill shows).
pub(crate) fn mix_white(c: RGBColor, a: f64) -> RGBColor {
    let m = |x: u8| (255.0 - a * (255.0 - x as f64)).round() as u8;
    RGBColor(m(c.0), m(c.1), m(c.2))
}
