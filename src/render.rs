//! Pictures: a figure of one or more panels, each a chart with real axes (titles
//! with units, ticks, log axes marked), an optional raster of the grid drawn pixel
//! by pixel under the curves, lines and markers, and a legend or colour bar in its
//! own strip so it never covers the data. Drawn with plotters into a pixel buffer
//! and encoded with image; the text uses the embedded DejaVu Sans, so nothing
//! depends on the fonts of the machine.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::sync::Once;

const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // the embedded font parses; a failure would show as missing text, not a crash
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

/// One axis of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisSpec {
    /// Title with unit, e.g. "speed V [ft/s]".
    pub title: String,
    pub lo: f64,
    pub hi: f64,
    pub log: bool,
}

impl AxisSpec {
    /// Fraction of the way from lo to hi (in log space on a log axis).
    pub fn fraction(&self, v: f64) -> f64 {
        if self.log {
            (v / self.lo).ln() / (self.hi / self.lo).ln()
        } else {
            (v - self.lo) / (self.hi - self.lo)
        }
    }
}

/// Colours per grid point, x fastest, first row = lowest y.
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    pub nx: usize,
    pub ny: usize,
    pub rgb: Vec<[u8; 3]>,
    /// Hatch pattern per point (0: none; see [`hatched`]).
    pub hatch: Option<Vec<u8>>,
}

/// Whether pixel (px, py) is on a line of hatch pattern `h`: 1 "/", 2 "\",
/// 3 crossed, 4 horizontal.
pub fn hatched(h: u8, px: i64, py: i64) -> bool {
    let a = (px + py).rem_euclid(12) < 2;
    let b = (px - py).rem_euclid(12) < 2;
    match h {
        1 => a,
        2 => b,
        3 => a || b,
        4 => py.rem_euclid(12) < 2,
        _ => false,
    }
}

fn darken(c: [u8; 3]) -> [u8; 3] {
    c.map(|x| (x as f64 * 0.45) as u8)
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineStyle {
    pub color: RGBColor,
    pub width: u32,
    pub dashed: bool,
}

impl LineStyle {
    pub fn solid(color: RGBColor, width: u32) -> Self {
        LineStyle {
            color,
            width,
            dashed: false,
        }
    }
    pub fn dashed(color: RGBColor, width: u32) -> Self {
        LineStyle {
            color,
            width,
            dashed: true,
        }
    }
}

/// What one legend entry shows.
#[derive(Debug, Clone, PartialEq)]
pub enum Swatch {
    Patch(RGBColor),
    Line(LineStyle),
    Marker(RGBColor),
    /// A grey patch with hatch pattern n.
    Hatch(u8),
}

/// A diverging colour bar: `colour(t)` for t in [-1, 1], ticks as (t, label).
#[derive(Debug, Clone, PartialEq)]
pub struct ColorBar {
    pub title: String,
    pub stops: Vec<[u8; 3]>,
    pub ticks: Vec<(f64, String)>,
}

impl ColorBar {
    pub fn colour(&self, t: f64) -> [u8; 3] {
        interpolate(&self.stops, 0.5 * (t.clamp(-1.0, 1.0) + 1.0))
    }
}

/// Linear interpolation through evenly spaced colour stops, u in [0, 1].
pub fn interpolate(stops: &[[u8; 3]], u: f64) -> [u8; 3] {
    let n = stops.len() - 1;
    let x = u.clamp(0.0, 1.0) * n as f64;
    let i = (x.floor() as usize).min(n - 1);
    let f = x - i as f64;
    let (a, b) = (stops[i], stops[i + 1]);
    [0, 1, 2].map(|k| (a[k] as f64 + f * (b[k] as f64 - a[k] as f64)).round() as u8)
}

#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x: AxisSpec,
    pub y: AxisSpec,
    pub raster: Option<Raster>,
    pub lines: Vec<(Vec<(f64, f64)>, LineStyle)>,
    /// Horizontal reference lines: (y, label, style).
    pub hlines: Vec<(f64, String, LineStyle)>,
    /// Points with a text label beside them.
    pub markers: Vec<((f64, f64), String, RGBColor)>,
    /// Text centred on a point, without a dot (e.g. contour labels).
    pub texts: Vec<((f64, f64), String, RGBColor)>,
    pub legend: Vec<(String, Swatch)>,
    pub colorbar: Option<ColorBar>,
}

impl Panel {
    pub fn new(title: impl Into<String>, x: AxisSpec, y: AxisSpec) -> Panel {
        Panel {
            title: title.into(),
            x,
            y,
            raster: None,
            lines: Vec::new(),
            hlines: Vec::new(),
            markers: Vec::new(),
            texts: Vec::new(),
            legend: Vec::new(),
            colorbar: None,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    pub title: String,
    pub width: u32,
    pub height: u32,
    pub panels: Vec<Panel>,
}

fn font(size: u32) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

fn err<E: std::fmt::Display>(e: E) -> Error {
    Error::Numerical(format!("drawing failed: {e}"))
}

/// A tick label without trailing zeros: 0.01, 0.5, 10, 250.
fn tick(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-4..1e6).contains(&a) {
        return format!("{v:.0e}");
    }
    let s = format!("{v:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// Splits a polyline where it leaves the axis ranges (plotters would draw outside).
fn clip(points: &[(f64, f64)], x: &AxisSpec, y: &AxisSpec) -> Vec<Vec<(f64, f64)>> {
    let inside = |p: &(f64, f64)| {
        let (fx, fy) = (x.fraction(p.0), y.fraction(p.1));
        (-1e-9..=1.0 + 1e-9).contains(&fx) && (-1e-9..=1.0 + 1e-9).contains(&fy)
    };
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for p in points {
        if inside(p) {
            cur.push(*p);
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if cur.len() > 1 {
        out.push(cur);
    }
    out.retain(|l| l.len() > 1);
    out
}

macro_rules! draw_chart {
    ($area:expr, $panel:expr, $xr:expr, $yr:expr, $scale:expr) => {{
        let panel: &Panel = $panel;
        let s: f64 = $scale;
        let mut chart = ChartBuilder::on($area)
            .caption(&panel.title, font((26.0 * s) as u32))
            .margin((14.0 * s) as u32)
            .margin_right((48.0 * s) as u32)
            .x_label_area_size((70.0 * s) as u32)
            .y_label_area_size((100.0 * s) as u32)
            .build_cartesian_2d($xr, $yr)
            .map_err(err)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&panel.x.title)
            .y_desc(&panel.y.title)
            .axis_desc_style(font((22.0 * s) as u32))
            .label_style(font((18.0 * s) as u32))
            .x_labels(8)
            .y_labels(8)
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .draw()
            .map_err(err)?;
        if let Some(r) = &panel.raster {
            let area = chart.plotting_area().strip_coord_spec();
            let (w, h) = area.dim_in_pixel();
            for py in 0..h {
                // pixel row 0 is the top: the highest y
                let fy = 1.0 - (py as f64 + 0.5) / h as f64;
                let iy = ((fy * (r.ny - 1) as f64).round() as usize).min(r.ny - 1);
                for px in 0..w {
                    let fx = (px as f64 + 0.5) / w as f64;
                    let ix = ((fx * (r.nx - 1) as f64).round() as usize).min(r.nx - 1);
                    let mut c = r.rgb[iy * r.nx + ix];
                    if let Some(h) = &r.hatch {
                        if hatched(h[iy * r.nx + ix], px as i64, py as i64) {
                            c = darken(c);
                        }
                    }
                    area.draw_pixel((px as i32, py as i32), &RGBColor(c[0], c[1], c[2]))
                        .map_err(err)?;
                }
            }
        }
        for (y, label, st) in &panel.hlines {
            let pts = vec![(panel.x.lo, *y), (panel.x.hi, *y)];
            let style = st.color.stroke_width(st.width);
            if st.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 12, 8, style))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(err)?;
            }
            // the label just above the line, at the left
            let lx = if panel.x.log {
                panel.x.lo * (panel.x.hi / panel.x.lo).powf(0.02)
            } else {
                panel.x.lo + 0.02 * (panel.x.hi - panel.x.lo)
            };
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    (lx, *y),
                    font((18.0 * s) as u32).pos(plotters::style::text_anchor::Pos::new(
                        plotters::style::text_anchor::HPos::Left,
                        plotters::style::text_anchor::VPos::Bottom,
                    )),
                )))
                .map_err(err)?;
        }
        for (pts, st) in &panel.lines {
            for piece in clip(pts, &panel.x, &panel.y) {
                let style = st.color.stroke_width(st.width);
                if st.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(piece, 10, 7, style))
                        .map_err(err)?;
                } else {
                    chart
                        .draw_series(LineSeries::new(piece, style))
                        .map_err(err)?;
                }
            }
        }
        for (p, label, c) in &panel.markers {
            if clip(&[*p, *p], &panel.x, &panel.y).is_empty() {
                continue;
            }
            chart
                .draw_series(std::iter::once(Circle::new(
                    *p,
                    (5.0 * s) as i32,
                    c.filled(),
                )))
                .map_err(err)?;
            if !label.is_empty() {
                chart
                    .draw_series(std::iter::once(Text::new(
                        label.clone(),
                        *p,
                        font((16.0 * s) as u32).pos(plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Left,
                            plotters::style::text_anchor::VPos::Top,
                        )),
                    )))
                    .map_err(err)?;
            }
        }
        for (p, label, c) in &panel.texts {
            if clip(&[*p, *p], &panel.x, &panel.y).is_empty() {
                continue;
            }
            chart
                .draw_series(std::iter::once(Text::new(
                    label.clone(),
                    *p,
                    font((16.0 * s) as u32)
                        .color(c)
                        .pos(plotters::style::text_anchor::Pos::new(
                            plotters::style::text_anchor::HPos::Center,
                            plotters::style::text_anchor::VPos::Center,
                        )),
                )))
                .map_err(err)?;
        }
        Ok::<(), Error>(())
    }};
}

fn draw_panel(area: &DrawingArea<BitMapBackend<'_>, Shift>, panel: &Panel, s: f64) -> Result<()> {
    let (x, y) = (&panel.x, &panel.y);
    match (x.log, y.log) {
        (false, false) => draw_chart!(area, panel, x.lo..x.hi, y.lo..y.hi, s),
        (true, false) => draw_chart!(area, panel, (x.lo..x.hi).log_scale(), y.lo..y.hi, s),
        (false, true) => draw_chart!(area, panel, x.lo..x.hi, (y.lo..y.hi).log_scale(), s),
        (true, true) => draw_chart!(
            area,
            panel,
            (x.lo..x.hi).log_scale(),
            (y.lo..y.hi).log_scale(),
            s
        ),
    }
}

/// Top-left corner of each legend entry in a strip `w` pixels wide, and the
/// number of rows.
fn legend_layout(panel: &Panel, w: u32, s: f64) -> (Vec<(i32, i32)>, usize) {
    let left = (100.0 * s) as i32;
    let (mut x, mut y, mut rows) = (left, (8.0 * s) as i32, 1);
    let mut at = Vec::new();
    for (label, _) in &panel.legend {
        let text_w = (label.chars().count() as f64 * 10.5 * s) as i32;
        let item_w = (54.0 * s) as i32 + text_w;
        if x + item_w > w as i32 && x > left {
            x = left;
            y += (30.0 * s) as i32;
            rows += 1;
        }
        at.push((x, y));
        x += item_w + (18.0 * s) as i32;
    }
    (at, if panel.legend.is_empty() { 0 } else { rows })
}

fn draw_legend(area: &DrawingArea<BitMapBackend<'_>, Shift>, panel: &Panel, s: f64) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let size = (18.0 * s) as i32;
    let (at, _) = legend_layout(panel, w, s);
    for ((label, sw), &(x, y)) in panel.legend.iter().zip(&at) {
        let (sx, sy) = (x, y + size / 2);
        match sw {
            Swatch::Patch(c) => {
                area.draw(&Rectangle::new(
                    [(sx, sy - size / 2), (sx + (36.0 * s) as i32, sy + size / 2)],
                    c.filled(),
                ))
                .map_err(err)?;
                area.draw(&Rectangle::new(
                    [(sx, sy - size / 2), (sx + (36.0 * s) as i32, sy + size / 2)],
                    BLACK.stroke_width(1),
                ))
                .map_err(err)?;
            }
            Swatch::Line(st) => {
                let style = st.color.stroke_width(st.width);
                let pts = vec![(sx, sy), (sx + (36.0 * s) as i32, sy)];
                if st.dashed {
                    area.draw(&DashedPathElement::new(pts, 8, 5, style))
                        .map_err(err)?;
                } else {
                    area.draw(&PathElement::new(pts, style)).map_err(err)?;
                }
            }
            Swatch::Hatch(h) => {
                let (w, hh) = ((36.0 * s) as i32, size);
                for dy in 0..hh {
                    for dx in 0..w {
                        let c = if hatched(*h, dx as i64, dy as i64) {
                            darken([200, 200, 200])
                        } else {
                            [200, 200, 200]
                        };
                        area.draw_pixel((sx + dx, sy - size / 2 + dy), &RGBColor(c[0], c[1], c[2]))
                            .map_err(err)?;
                    }
                }
                area.draw(&Rectangle::new(
                    [(sx, sy - size / 2), (sx + w, sy + size / 2)],
                    BLACK.stroke_width(1),
                ))
                .map_err(err)?;
            }
            Swatch::Marker(c) => {
                area.draw(&Circle::new(
                    (sx + (18.0 * s) as i32, sy),
                    (5.0 * s) as i32,
                    c.filled(),
                ))
                .map_err(err)?;
            }
        }
        area.draw(&Text::new(
            label.clone(),
            (sx + (44.0 * s) as i32, y),
            font((18.0 * s) as u32),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn draw_colorbar(
    area: &DrawingArea<BitMapBackend<'_>, Shift>,
    bar: &ColorBar,
    s: f64,
) -> Result<()> {
    let (_, h) = area.dim_in_pixel();
    let (top, bottom) = ((60.0 * s) as i32, h as i32 - (90.0 * s) as i32);
    let (left, width) = ((10.0 * s) as i32, (28.0 * s) as i32);
    for py in top..bottom {
        let t = 1.0 - 2.0 * (py - top) as f64 / (bottom - top - 1).max(1) as f64;
        let c = bar.colour(t);
        area.draw(&PathElement::new(
            vec![(left, py), (left + width, py)],
            RGBColor(c[0], c[1], c[2]).stroke_width(1),
        ))
        .map_err(err)?;
    }
    area.draw(&Rectangle::new(
        [(left, top), (left + width, bottom)],
        BLACK.stroke_width(1),
    ))
    .map_err(err)?;
    for (t, label) in &bar.ticks {
        let py = top + ((1.0 - t) / 2.0 * (bottom - top) as f64) as i32;
        area.draw(&PathElement::new(
            vec![(left + width, py), (left + width + 6, py)],
            BLACK.stroke_width(1),
        ))
        .map_err(err)?;
        area.draw(&Text::new(
            label.clone(),
            (left + width + 10, py - (9.0 * s) as i32),
            font((16.0 * s) as u32),
        ))
        .map_err(err)?;
    }
    area.draw(&Text::new(
        bar.title.clone(),
        (left, top - (40.0 * s) as i32),
        font((18.0 * s) as u32),
    ))
    .map_err(err)?;
    Ok(())
}

/// Draws a figure and encodes it as PNG.
pub fn render(fig: &Figure) -> Result<Vec<u8>> {
    register_font();
    if fig.panels.is_empty() || fig.width < 200 || fig.height < 150 {
        return Err(Error::Request(
            "a figure needs a panel and at least 200 x 150 pixels".into(),
        ));
    }
    let (w, h) = (fig.width, fig.height);
    // text scales with the picture (1 at 1600 x 1200 per panel)
    let s = ((h as f64 / 1200.0).min(w as f64 / fig.panels.len() as f64 / 1600.0)).max(0.6);
    let s = s.max(h as f64 / 1400.0);
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let body = root.margin((12.0 * s) as u32, 0, 0, 0);
        let body = body
            .titled(&fig.title, font((30.0 * s) as u32))
            .map_err(err)?;
        let cols = body.split_evenly((1, fig.panels.len()));
        for (area, panel) in cols.iter().zip(&fig.panels) {
            let (aw, ah) = area.dim_in_pixel();
            let (_, legend_rows) = legend_layout(panel, aw, s);
            let legend_h = if legend_rows == 0 {
                0
            } else {
                (legend_rows as f64 * 30.0 * s + 20.0 * s) as u32
            };
            let (chart_area, legend_area) = area.split_vertically(ah.saturating_sub(legend_h));
            let chart_area = if let Some(bar) = &panel.colorbar {
                let (aw, _) = chart_area.dim_in_pixel();
                let (c, b) = chart_area.split_horizontally(aw.saturating_sub((170.0 * s) as u32));
                draw_colorbar(&b, bar, s)?;
                c
            } else {
                chart_area
            };
            draw_panel(&chart_area, panel, s)?;
            if legend_h > 0 {
                draw_legend(&legend_area, panel, s)?;
            }
        }
        root.present().map_err(err)?;
    }
    let img = image::RgbImage::from_raw(w, h, buf)
        .ok_or_else(|| Error::Numerical("picture buffer has the wrong size".into()))?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| Error::Numerical(format!("PNG encoding failed: {e}")))?;
    Ok(bytes)
}

/// Okabe-Ito colours (safe for the common colour-vision deficiencies).
pub mod palette {
    use plotters::style::RGBColor;
    pub const STABLE: RGBColor = RGBColor(236, 240, 243);
    pub const BODY: RGBColor = RGBColor(230, 159, 0);
    pub const WHEELSET: RGBColor = RGBColor(86, 180, 233);
    pub const BOTH: RGBColor = RGBColor(204, 121, 167);
    pub const OTHER: RGBColor = RGBColor(120, 120, 120);
    pub const BLUE: RGBColor = RGBColor(0, 114, 178);
    pub const VERMILLION: RGBColor = RGBColor(213, 94, 0);
    pub const GREEN: RGBColor = RGBColor(0, 158, 115);
    pub const PURPLE: RGBColor = RGBColor(204, 121, 167);
    pub const YELLOW: RGBColor = RGBColor(240, 228, 66);
    pub const BLACK: RGBColor = RGBColor(0, 0, 0);
    /// Diverging blue-white-red (ColorBrewer RdBu, reversed: blue stable).
    /// Sequential, perceptually ordered (viridis stops).
    pub const SEQUENTIAL: [[u8; 3]; 6] = [
        [68, 1, 84],
        [65, 68, 135],
        [42, 120, 142],
        [34, 168, 132],
        [122, 209, 81],
        [253, 231, 37],
    ];
    pub const DIVERGING: [[u8; 3]; 7] = [
        [33, 102, 172],
        [103, 169, 207],
        [209, 229, 240],
        [247, 247, 247],
        [253, 219, 199],
        [239, 138, 98],
        [178, 24, 43],
    ];
}
