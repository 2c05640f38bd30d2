//! The stability-map picture behind `huntmap map --png` / `--svg`: the regions
//! raster (`crate::regions`) and the traced boundaries (`crate::boundary`) drawn
//! as a `crate::render::Figure`. Axis titles and the fixed-parameter text come
//! from `crate::text`.

use crate::boundary::{Curve, FieldKind};
use crate::error::{Error, Result};
use crate::grid::{Axis, Grid, Quantity};
use crate::model::{Group, Units, Vehicle};
use crate::regions::{massless_wheelsets, ColorMode, RegionRaster};
use crate::render::{palette, Figure, LineStyle, Panel, Swatch};
use crate::text::{axis_spec, fixed_text, fmt_value, groups_text};

/// The unit speeds are shown in on a picture.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SpeedUnit {
    /// The run's own unit (ft/s or m/s).
    #[default]
    Native,
    KmH,
}

impl SpeedUnit {
    pub fn parse(s: &str) -> Result<SpeedUnit> {
        match s {
            "native" | "ft/s" | "m/s" => Ok(SpeedUnit::Native),
            "km/h" | "kmh" => Ok(SpeedUnit::KmH),
            other => Err(Error::Request(format!(
                "--speed-unit {other}: expected native (the run's ft/s or m/s) or km/h"
            ))),
        }
    }
    /// Factor from the run's speed unit to the shown one.
    pub fn factor(self, units: Units) -> f64 {
        match (self, units) {
            (SpeedUnit::Native, _) => 1.0,
            (SpeedUnit::KmH, Units::Imperial) => 0.3048 * 3.6,
            (SpeedUnit::KmH, Units::Si) => 3.6,
        }
    }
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
    map_figure_in(
        vehicle,
        grid,
        groups,
        raster,
        curves,
        mode,
        size,
        SpeedUnit::Native,
    )
}

/// The vehicle's own value of an axis quantity in the axis's units, where it has
/// one (speed has none: V0 is a scale, not an operating point).
fn nominal(vehicle: &Vehicle, grid: &Grid, a: &Axis) -> Option<f64> {
    if a.quantity == Quantity::Speed {
        return None;
    }
    let model = vehicle.params(Group::Lateral, 1.0).get(a.quantity.param());
    let user = a.quantity.from_model(model, vehicle, grid.units);
    user.is_finite().then_some(user)
}

/// As [`map_figure`], with speeds shown in `speed_unit`, growth rates on the
/// colour bar also in 1/s, and the vehicle's own parameter values marked.
#[allow(clippy::too_many_arguments)]
pub fn map_figure_in(
    vehicle: &Vehicle,
    grid: &Grid,
    groups: &[Group],
    raster: &RegionRaster,
    curves: &[Curve],
    mode: ColorMode,
    size: (u32, u32),
    speed_unit: SpeedUnit,
) -> Result<Figure> {
    let relabelled;
    let raster = if massless_wheelsets(vehicle, grid) && !raster.massless_wheelsets {
        relabelled = raster.with_massless_wheelsets();
        &relabelled
    } else {
        raster
    };
    let (r, mut legend, mut bar) = raster.colours(mode);
    let kmh = speed_unit.factor(grid.units);
    let is_speed = |i: usize| grid.axes[i].quantity == Quantity::Speed;
    let sx = if is_speed(0) { kmh } else { 1.0 };
    let sy = if is_speed(1) { kmh } else { 1.0 };
    let spec = |i: usize, f: f64| {
        let mut a = axis_spec(&grid.axes[i], grid.units);
        if f != 1.0 {
            a.lo *= f;
            a.hi *= f;
            a.title = a
                .title
                .replace(&format!("[{}]", Quantity::Speed.unit(grid.units)), "[km/h]");
        }
        a
    };
    let mut panel = Panel::new("", spec(0, sx), spec(1, sy));
    panel.raster = Some(r);
    if mode == ColorMode::Regions {
        panel.regions = Some(raster.layer());
    }
    // growth rates also in 1/s: s is made non-dimensional with the time l/V0
    let rate = vehicle.v0 / vehicle.l;
    if let Some(b) = bar.as_mut() {
        b.title = "growth rate Re s\n[-] (and in 1/s)".into();
        for (_, label) in b.ticks.iter_mut() {
            if let Ok(x) = label.parse::<f64>() {
                *label = format!(
                    "{label}\n({} 1/s)",
                    crate::render::ticks::signed_label(x * rate)
                );
            }
        }
    }
    panel.colorbar = bar;
    for c in curves.iter().filter(|c| c.field == FieldKind::LeastStable) {
        let style = if c.group == Group::Lateral {
            LineStyle::solid(palette::BLACK, 2)
        } else {
            LineStyle::dashed(palette::BLACK, 2)
        };
        panel.lines.push((
            c.vertices.iter().map(|v| (v.x * sx, v.y * sy)).collect(),
            style,
        ));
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
    // the vehicle's own point (or line, where the other axis is speed)
    let (nx, ny) = (
        nominal(vehicle, grid, &grid.axes[0]),
        nominal(vehicle, grid, &grid.axes[1]),
    );
    let mark = LineStyle::dashed(palette::VERMILLION, 2);
    let own = format!("vehicle {}: its own value", vehicle.name);
    match (nx, ny) {
        (Some(x), Some(y)) => {
            panel
                .markers
                .push(((x, y), String::new(), palette::VERMILLION));
            legend.push((format!("{own}s"), Swatch::Marker(palette::VERMILLION)));
        }
        (Some(x), None) => {
            panel.vlines.push((x, fmt_value(x), mark));
            legend.push((own, Swatch::Line(mark)));
        }
        (None, Some(y)) => {
            panel.hlines.push((y, fmt_value(y), mark));
            legend.push((own, Swatch::Line(mark)));
        }
        (None, None) => {}
    }
    panel.legend = legend;
    let mut fixed = fixed_text(vehicle, grid, groups[0])?;
    if kmh != 1.0 {
        if let Some(&(_, v)) = grid.fixed.iter().find(|(q, _)| *q == Quantity::Speed) {
            fixed = fixed.replace(
                &format!("V = {} {}", fmt_value(v), Quantity::Speed.unit(grid.units)),
                &format!("V = {} km/h", fmt_value(v * kmh)),
            );
        }
    }
    let title = format!(
        "Stability map: vehicle {}, {}; {}",
        vehicle.name,
        groups_text(groups),
        fixed
    );
    Ok(Figure {
        title,
        width: size.0,
        height: size.1,
        panels: vec![panel],
    })
}
