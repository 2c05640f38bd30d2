//! Pictures: a figure of one or more panels, each a chart with real axes (titles
//! with units, ticks, log axes marked), an optional raster of the grid drawn pixel
//! by pixel under the curves, lines and markers, and a legend or colour bar in its
//! own strip so it never covers the data. One layout, two outputs: PNG (drawn
//! with plotters at twice the size and averaged down, so lines and text are
//! antialiased; encoded with image) and SVG ([`render_svg`], lines as vectors,
//! text as the outlines of the embedded font, rasters as embedded PNG). The text
//! uses the embedded DejaVu Sans, so nothing depends on the fonts of the machine.

use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use std::sync::Once;

mod svg;
pub use svg::base64;

pub(crate) const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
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

/// Colours a raster from interpolated growth rates instead of nearest grid
/// points, so region edges follow the (linearly interpolated) zero contours of
/// the field rather than the grid's stair-steps. `values` per grid point (x
/// fastest, first row = lowest y): body, wheelset and largest growth rate; a
/// value below -1e37 marks an absent constituent (taken from the nearest point).
#[derive(Debug, Clone, PartialEq)]
pub struct RegionLayer {
    pub nx: usize,
    pub ny: usize,
    pub values: Vec<[f32; 3]>,
    /// Colours of stable, body, wheelset, both, other.
    pub colours: [[u8; 3]; 5],
}

impl RegionLayer {
    /// Region code (0 stable, 1 body, 2 wheelset, 3 both, 4 other) at fractional
    /// grid position (fx, fy) in [0, 1].
    pub fn region_at(&self, fx: f64, fy: f64) -> usize {
        let x = fx.clamp(0.0, 1.0) * (self.nx - 1) as f64;
        let y = fy.clamp(0.0, 1.0) * (self.ny - 1) as f64;
        let (ix, iy) = (
            (x.floor() as usize).min(self.nx - 2),
            (y.floor() as usize).min(self.ny - 2),
        );
        let (tx, ty) = (x - ix as f64, y - iy as f64);
        let at = |i: usize, j: usize| self.values[j * self.nx + i];
        let corners = [
            at(ix, iy),
            at(ix + 1, iy),
            at(ix, iy + 1),
            at(ix + 1, iy + 1),
        ];
        let wts = [
            (1.0 - tx) * (1.0 - ty),
            tx * (1.0 - ty),
            (1.0 - tx) * ty,
            tx * ty,
        ];
        let nearest = corners[wts
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map_or(0, |m| m.0)];
        let mut v = [0.0f64; 3];
        for (k, vk) in v.iter_mut().enumerate() {
            if corners.iter().any(|c| c[k] < -1e37) {
                *vk = nearest[k] as f64;
            } else {
                *vk = corners.iter().zip(&wts).map(|(c, w)| c[k] as f64 * w).sum();
            }
        }
        match (v[0] > 0.0, v[1] > 0.0) {
            (true, true) => 3,
            (true, false) => 1,
            (false, true) => 2,
            (false, false) if v[2] > 0.0 => 4,
            _ => 0,
        }
    }
}

/// Where a note's anchor point sits on its text.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Anchor {
    /// Text to the right of the point, vertically centred.
    Left,
    /// Text to the left of the point.
    Right,
    /// Text centred on the point.
    Center,
    /// Text above the point, centred.
    Below,
    /// Text below the point, centred.
    Above,
}

/// Free text at a point of the panel, offset by (dx, dy) picture pixels.
#[derive(Debug, Clone, PartialEq)]
pub struct Note {
    pub at: (f64, f64),
    pub text: String,
    pub color: RGBColor,
    pub anchor: Anchor,
    pub offset: (f64, f64),
    /// Text size relative to the tick labels.
    pub size: f64,
}

impl Note {
    pub fn new(at: (f64, f64), text: impl Into<String>, color: RGBColor, anchor: Anchor) -> Note {
        Note {
            at,
            text: text.into(),
            color,
            anchor,
            offset: (0.0, 0.0),
            size: 1.0,
        }
    }
    pub fn offset(mut self, dx: f64, dy: f64) -> Note {
        self.offset = (dx, dy);
        self
    }
    pub fn size(mut self, size: f64) -> Note {
        self.size = size;
        self
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x: AxisSpec,
    pub y: AxisSpec,
    pub raster: Option<Raster>,
    /// Sub-cell colouring of the raster from the growth rates (see [`RegionLayer`]).
    pub regions: Option<RegionLayer>,
    /// Filled polygons under the lines: (vertices, colour, opacity).
    pub fills: Vec<(Vec<(f64, f64)>, RGBColor, f64)>,
    pub lines: Vec<(Vec<(f64, f64)>, LineStyle)>,
    /// Horizontal reference lines: (y, label, style).
    pub hlines: Vec<(f64, String, LineStyle)>,
    /// Vertical reference lines: (x, label, style); the label runs up the line.
    pub vlines: Vec<(f64, String, LineStyle)>,
    /// Points with a text label beside them.
    pub markers: Vec<((f64, f64), String, RGBColor)>,
    /// Free text.
    pub notes: Vec<Note>,
    pub legend: Vec<(String, Swatch)>,
    pub colorbar: Option<ColorBar>,
    /// Axes, ticks and labels drawn (false for a diagram).
    pub frame: bool,
}

impl Panel {
    pub fn new(title: impl Into<String>, x: AxisSpec, y: AxisSpec) -> Panel {
        Panel {
            title: title.into(),
            x,
            y,
            raster: None,
            regions: None,
            fills: Vec::new(),
            lines: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            markers: Vec::new(),
            notes: Vec::new(),
            legend: Vec::new(),
            colorbar: None,
            frame: true,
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

fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size.max(1.0)).into_font().color(&BLACK)
}

fn err<E: std::fmt::Display>(e: E) -> Error {
    Error::Numerical(format!("drawing failed: {e}"))
}

/// Superscript digits and minus sign (DejaVu Sans has them all).
fn superscript(n: i32) -> String {
    n.to_string()
        .chars()
        .map(|c| match c {
            '-' => '⁻',
            '0' => '⁰',
            '1' => '¹',
            '2' => '²',
            '3' => '³',
            '4' => '⁴',
            '5' => '⁵',
            '6' => '⁶',
            '7' => '⁷',
            '8' => '⁸',
            _ => '⁹',
        })
        .collect()
}

/// A tick label without trailing zeros: 0.01, 0.5, 10, 250; 2×10⁵ for large or
/// small magnitudes; 10ᵏ for the decades of a log axis.
pub fn tick_label(v: f64, decades: bool) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    let e = a.log10().floor() as i32;
    let m = v / 10f64.powi(e);
    if decades && (m.abs() - 1.0).abs() < 1e-9 {
        return format!("{}10{}", if v < 0.0 { "−" } else { "" }, superscript(e));
    }
    if !(1e-3..1e5).contains(&a) {
        let ms = format!("{m:.2}");
        let ms = ms.trim_end_matches('0').trim_end_matches('.');
        return if ms == "1" {
            format!("10{}", superscript(e))
        } else {
            format!("{ms}×10{}", superscript(e))
        };
    }
    let s = format!("{v:.6}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}

/// A linear tick a rounding error away from zero is zero.
fn snap(v: f64, a: &AxisSpec) -> f64 {
    if !a.log && v.abs() < 1e-9 * (a.hi - a.lo).abs() {
        0.0
    } else {
        v
    }
}

/// Tick positions of an axis: labelled major ticks, unlabelled minor ticks, and
/// whether the labels are decades (10ᵏ).
pub fn ticks(a: &AxisSpec) -> (Vec<f64>, Vec<f64>, bool) {
    let inside = |v: f64| v >= a.lo.min(a.hi) * (1.0 - 1e-9) && v <= a.hi.max(a.lo) * (1.0 + 1e-9);
    if a.log && a.lo > 0.0 {
        let (k0, k1) = (a.lo.log10().floor() as i32, a.hi.log10().ceil() as i32);
        let multiples = |ms: &[f64]| -> Vec<f64> {
            (k0..=k1)
                .flat_map(|k| ms.iter().map(move |m| m * 10f64.powi(k)))
                .filter(|&v| inside(v))
                .collect()
        };
        let all = multiples(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        if a.hi / a.lo >= 999.0 {
            let major = multiples(&[1.0]);
            let minor = all.into_iter().filter(|v| !major.contains(v)).collect();
            return (major, minor, true);
        }
        let major = multiples(&[1.0, 2.0, 5.0]);
        if major.len() >= 3 {
            let minor = all.into_iter().filter(|v| !major.contains(v)).collect();
            return (major, minor, false);
        }
    }
    // linear: plotters' own 1-2-5 choice (what the chart labels), minor ticks
    // subdividing its step
    let r: plotters::coord::types::RangedCoordf64 = (a.lo..a.hi).into();
    let major: Vec<f64> = r.key_points(LINEAR_LABELS);
    if major.len() < 2 {
        return (major, Vec::new(), false);
    }
    let step = major[1] - major[0];
    let m = step / 10f64.powf(step.log10().floor());
    let sub = if (m - 2.0).abs() < 0.1 { 4.0 } else { 5.0 };
    let ms = step / sub;
    let lo = a.lo.min(a.hi);
    let mfirst = (lo / ms).ceil() as i64;
    let mlast = (a.hi.max(a.lo) / ms).floor() as i64;
    let minor = (mfirst..=mlast)
        .map(|i| i as f64 * ms)
        .filter(|v| major.iter().all(|mj| (mj - v).abs() > 1e-6 * ms))
        .collect();
    (major, minor, false)
}

/// Most labels plotters puts on a linear axis.
const LINEAR_LABELS: usize = 9;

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

/// Scales of one drawing: `t` text and layout (pixels of the backend per point
/// of the design size), `k` backend pixels per picture pixel, `div` raster image
/// pixels per backend pixel (1: full resolution; k: one per picture pixel).
#[derive(Debug, Clone, Copy)]
struct Ctx {
    t: f64,
    k: f64,
    div: u32,
}

impl Ctx {
    fn px(&self, v: f64) -> i32 {
        (v * self.t).round() as i32
    }
    fn width(&self, w: u32) -> u32 {
        ((w as f64 * self.k).round() as u32).max(1)
    }
}

fn text_pos(anchor: Anchor) -> plotters::style::text_anchor::Pos {
    use plotters::style::text_anchor::{HPos, Pos, VPos};
    match anchor {
        Anchor::Left => Pos::new(HPos::Left, VPos::Center),
        Anchor::Right => Pos::new(HPos::Right, VPos::Center),
        Anchor::Center => Pos::new(HPos::Center, VPos::Center),
        Anchor::Below => Pos::new(HPos::Center, VPos::Bottom),
        Anchor::Above => Pos::new(HPos::Center, VPos::Top),
    }
}

/// The raster of a panel as an RGB image of (w, h) pixels.
fn raster_image(panel: &Panel, r: &Raster, w: u32, h: u32, c: Ctx) -> Vec<u8> {
    let mut buf = Vec::with_capacity((w * h * 3) as usize);
    // hatching in picture pixels, whatever the resolution of the image
    let to_picture = c.div as f64 / c.k;
    for py in 0..h {
        // pixel row 0 is the top: the highest y
        let fy = 1.0 - (py as f64 + 0.5) / h as f64;
        let iy = ((fy * (r.ny - 1) as f64).round() as usize).min(r.ny - 1);
        for px in 0..w {
            let fx = (px as f64 + 0.5) / w as f64;
            let ix = ((fx * (r.nx - 1) as f64).round() as usize).min(r.nx - 1);
            let mut col = match &panel.regions {
                Some(l) if l.nx >= 2 && l.ny >= 2 => l.colours[l.region_at(fx, fy)],
                _ => r.rgb[iy * r.nx + ix],
            };
            if let Some(hh) = &r.hatch {
                let (hx, hy) = (
                    (px as f64 * to_picture) as i64,
                    (py as f64 * to_picture) as i64,
                );
                if hatched(hh[iy * r.nx + ix], hx, hy) {
                    col = darken(col);
                }
            }
            buf.extend_from_slice(&col);
        }
    }
    buf
}

macro_rules! draw_chart {
    ($area:expr, $panel:expr, $xr:expr, $yr:expr, $c:expr, $xt:expr, $yt:expr) => {{
        let panel: &Panel = $panel;
        let c: Ctx = $c;
        let (xd, yd): (bool, bool) = ($xt.2, $yt.2);
        let mut chart = ChartBuilder::on($area)
            .caption(&panel.title, font(26.0 * c.t))
            .margin(c.px(14.0) as u32)
            .margin_right(c.px(48.0) as u32)
            .x_label_area_size(if panel.frame { c.px(78.0) as u32 } else { 0 })
            .y_label_area_size(if panel.frame { c.px(110.0) as u32 } else { 0 })
            .build_cartesian_2d($xr, $yr)
            .map_err(err)?;
        if panel.frame {
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(&panel.x.title)
                .y_desc(&panel.y.title)
                .axis_desc_style(font(22.0 * c.t))
                .label_style(font(19.0 * c.t))
                .axis_style(BLACK.stroke_width(c.width(1)))
                .set_all_tick_mark_size(c.px(9.0))
                .x_labels(LINEAR_LABELS)
                .y_labels(LINEAR_LABELS)
                .x_label_formatter(&|v| tick_label(snap(*v, &panel.x), xd))
                .y_label_formatter(&|v| tick_label(snap(*v, &panel.y), yd))
                .draw()
                .map_err(err)?;
        }
        let area = chart.plotting_area().strip_coord_spec();
        let (w, h) = area.dim_in_pixel();
        if let Some(r) = &panel.raster {
            let (iw, ih) = ((w / c.div).max(1), (h / c.div).max(1));
            let buf = raster_image(panel, r, iw, ih, c);
            if let Some(el) = BitMapElement::<(i32, i32)>::with_owned_buffer((0, 0), (iw, ih), buf)
            {
                area.draw(&el).map_err(err)?;
            }
        }
        for (pts, col, alpha) in &panel.fills {
            chart
                .draw_series(std::iter::once(Polygon::new(
                    pts.clone(),
                    col.mix(*alpha).filled(),
                )))
                .map_err(err)?;
        }
        let (dash, gap) = ((12.0 * c.k) as u32, (8.0 * c.k) as u32);
        let left = |pos: plotters::style::text_anchor::HPos, v| {
            plotters::style::text_anchor::Pos::new(pos, v)
        };
        use plotters::style::text_anchor::{HPos, VPos};
        for (y, label, st) in &panel.hlines {
            let pts = vec![(panel.x.lo, *y), (panel.x.hi, *y)];
            let style = st.color.stroke_width(c.width(st.width));
            if st.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, dash, gap, style))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(err)?;
            }
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((panel.x.lo, *y))
                        + Text::new(
                            label.clone(),
                            (c.px(10.0), -c.px(4.0)),
                            font(18.0 * c.t).pos(left(HPos::Left, VPos::Bottom)),
                        ),
                ))
                .map_err(err)?;
        }
        for (x, label, st) in &panel.vlines {
            let pts = vec![(*x, panel.y.lo), (*x, panel.y.hi)];
            let style = st.color.stroke_width(c.width(st.width));
            if st.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, dash, gap, style))
                    .map_err(err)?;
            } else {
                chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(err)?;
            }
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at((*x, panel.y.hi))
                        + Text::new(
                            label.clone(),
                            (-c.px(4.0), c.px(10.0)),
                            font(17.0 * c.t)
                                .transform(FontTransform::Rotate270)
                                .pos(left(HPos::Right, VPos::Bottom)),
                        ),
                ))
                .map_err(err)?;
        }
        let (dash, gap) = ((10.0 * c.k) as u32, (7.0 * c.k) as u32);
        for (pts, st) in &panel.lines {
            for piece in clip(pts, &panel.x, &panel.y) {
                let style = st.color.stroke_width(c.width(st.width));
                if st.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(piece, dash, gap, style))
                        .map_err(err)?;
                } else {
                    chart
                        .draw_series(LineSeries::new(piece, style))
                        .map_err(err)?;
                }
            }
        }
        for (p, label, col) in &panel.markers {
            if clip(&[*p, *p], &panel.x, &panel.y).is_empty() {
                continue;
            }
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(*p)
                        + Circle::new((0, 0), c.px(6.0), col.filled())
                        + Circle::new((0, 0), c.px(6.0), WHITE.stroke_width(c.width(1))),
                ))
                .map_err(err)?;
            if !label.is_empty() {
                chart
                    .draw_series(std::iter::once(
                        EmptyElement::at(*p)
                            + Text::new(
                                label.clone(),
                                (c.px(9.0), c.px(6.0)),
                                font(17.0 * c.t).pos(left(HPos::Left, VPos::Top)),
                            ),
                    ))
                    .map_err(err)?;
            }
        }
        for n in &panel.notes {
            if clip(&[n.at, n.at], &panel.x, &panel.y).is_empty() {
                continue;
            }
            chart
                .draw_series(std::iter::once(
                    EmptyElement::at(n.at)
                        + Text::new(
                            n.text.clone(),
                            (c.px(n.offset.0), c.px(n.offset.1)),
                            font(18.0 * n.size * c.t)
                                .color(&n.color)
                                .pos(text_pos(n.anchor)),
                        ),
                ))
                .map_err(err)?;
        }
        // minor ticks, inward from the axes
        let base = area.get_base_pixel();
        let len = if panel.frame { c.px(6.0) } else { 0 };
        for v in $xt.1.iter().filter(|_| panel.frame) {
            let (px, _) = chart.backend_coord(&(*v, panel.y.lo));
            let px = px - base.0;
            area.draw(&PathElement::new(
                vec![(px, h as i32 - 1), (px, h as i32 - 1 - len)],
                BLACK.stroke_width(c.width(1)),
            ))
            .map_err(err)?;
        }
        for v in $yt.1.iter().filter(|_| panel.frame) {
            let (_, py) = chart.backend_coord(&(panel.x.lo, *v));
            let py = py - base.1;
            area.draw(&PathElement::new(
                vec![(0, py), (len, py)],
                BLACK.stroke_width(c.width(1)),
            ))
            .map_err(err)?;
        }
        Ok::<(), Error>(())
    }};
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    c: Ctx,
) -> Result<()> {
    let (x, y) = (&panel.x, &panel.y);
    let (xt, yt) = (ticks(x), ticks(y));
    let (xk, yk) = (xt.0.clone(), yt.0.clone());
    match (x.log, y.log) {
        (false, false) => draw_chart!(area, panel, x.lo..x.hi, y.lo..y.hi, c, xt, yt),
        (true, false) => draw_chart!(
            area,
            panel,
            (x.lo..x.hi).log_scale().with_key_points(xk),
            y.lo..y.hi,
            c,
            xt,
            yt
        ),
        (false, true) => draw_chart!(
            area,
            panel,
            x.lo..x.hi,
            (y.lo..y.hi).log_scale().with_key_points(yk),
            c,
            xt,
            yt
        ),
        (true, true) => draw_chart!(
            area,
            panel,
            (x.lo..x.hi).log_scale().with_key_points(xk),
            (y.lo..y.hi).log_scale().with_key_points(yk),
            c,
            xt,
            yt
        ),
    }
}

/// Top-left corner of each legend entry in a strip `w` pixels wide, and the
/// number of rows.
fn legend_layout(panel: &Panel, w: u32, c: Ctx) -> (Vec<(i32, i32)>, usize) {
    let left = c.px(110.0);
    let (mut x, mut y, mut rows) = (left, c.px(8.0), 1);
    let mut at = Vec::new();
    for (label, _) in &panel.legend {
        let text_w = (label.chars().count() as f64 * 10.5 * c.t) as i32;
        let item_w = c.px(54.0) + text_w;
        if x + item_w > w as i32 && x > left {
            x = left;
            y += c.px(30.0);
            rows += 1;
        }
        at.push((x, y));
        x += item_w + c.px(18.0);
    }
    (at, if panel.legend.is_empty() { 0 } else { rows })
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    c: Ctx,
) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let size = c.px(18.0);
    let sw_w = c.px(36.0);
    let (at, _) = legend_layout(panel, w, c);
    for ((label, sw), &(x, y)) in panel.legend.iter().zip(&at) {
        let (sx, sy) = (x, y + size / 2);
        match sw {
            Swatch::Patch(col) => {
                area.draw(&Rectangle::new(
                    [(sx, sy - size / 2), (sx + sw_w, sy + size / 2)],
                    col.filled(),
                ))
                .map_err(err)?;
                area.draw(&Rectangle::new(
                    [(sx, sy - size / 2), (sx + sw_w, sy + size / 2)],
                    BLACK.stroke_width(c.width(1)),
                ))
                .map_err(err)?;
            }
            Swatch::Line(st) => {
                let style = st.color.stroke_width(c.width(st.width));
                let pts = vec![(sx, sy), (sx + sw_w, sy)];
                if st.dashed {
                    area.draw(&DashedPathElement::new(
                        pts,
                        (8.0 * c.k) as u32,
                        (5.0 * c.k) as u32,
                        style,
                    ))
                    .map_err(err)?;
                } else {
                    area.draw(&PathElement::new(pts, style)).map_err(err)?;
                }
            }
            Swatch::Hatch(hh) => {
                let (iw, ih) = ((sw_w as u32 / c.div).max(1), (size as u32 / c.div).max(1));
                let to_picture = c.div as f64 / c.k;
                let mut buf = Vec::with_capacity((iw * ih * 3) as usize);
                for dy in 0..ih {
                    for dx in 0..iw {
                        let on = hatched(
                            *hh,
                            (dx as f64 * to_picture) as i64,
                            (dy as f64 * to_picture) as i64,
                        );
                        buf.extend_from_slice(&if on {
                            darken([200, 200, 200])
                        } else {
                            [200, 200, 200]
                        });
                    }
                }
                if let Some(el) = BitMapElement::<(i32, i32)>::with_owned_buffer(
                    (sx, sy - size / 2),
                    (iw, ih),
                    buf,
                ) {
                    area.draw(&el).map_err(err)?;
                }
                area.draw(&Rectangle::new(
                    [(sx, sy - size / 2), (sx + sw_w, sy + size / 2)],
                    BLACK.stroke_width(c.width(1)),
                ))
                .map_err(err)?;
            }
            Swatch::Marker(col) => {
                area.draw(&Circle::new((sx + sw_w / 2, sy), c.px(6.0), col.filled()))
                    .map_err(err)?;
            }
        }
        area.draw(&Text::new(
            label.clone(),
            (sx + c.px(44.0), y),
            font(18.0 * c.t),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn draw_colorbar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    bar: &ColorBar,
    c: Ctx,
) -> Result<()> {
    let (_, h) = area.dim_in_pixel();
    let (top, bottom) = (c.px(70.0), h as i32 - c.px(100.0));
    let (left, width) = (c.px(10.0), c.px(28.0));
    let (iw, ih) = (
        (width as u32 / c.div).max(1),
        (((bottom - top).max(2)) as u32 / c.div).max(2),
    );
    let mut buf = Vec::with_capacity((iw * ih * 3) as usize);
    for py in 0..ih {
        let t = 1.0 - 2.0 * py as f64 / (ih - 1) as f64;
        let col = bar.colour(t);
        for _ in 0..iw {
            buf.extend_from_slice(&col);
        }
    }
    if let Some(el) = BitMapElement::<(i32, i32)>::with_owned_buffer((left, top), (iw, ih), buf) {
        area.draw(&el).map_err(err)?;
    }
    area.draw(&Rectangle::new(
        [(left, top), (left + width, bottom)],
        BLACK.stroke_width(c.width(1)),
    ))
    .map_err(err)?;
    for (t, label) in &bar.ticks {
        let py = top + ((1.0 - t) / 2.0 * (bottom - top) as f64) as i32;
        area.draw(&PathElement::new(
            vec![(left + width, py), (left + width + c.px(6.0), py)],
            BLACK.stroke_width(c.width(1)),
        ))
        .map_err(err)?;
        // a label may hold two lines (value and its physical equivalent)
        for (i, line) in label.lines().enumerate() {
            area.draw(&Text::new(
                line.to_string(),
                (
                    left + width + c.px(10.0),
                    py - c.px(9.0) + i as i32 * c.px(19.0),
                ),
                font(16.0 * c.t),
            ))
            .map_err(err)?;
        }
    }
    for (i, line) in bar.title.lines().enumerate() {
        area.draw(&Text::new(
            line.to_string(),
            (left, top - c.px(58.0) + i as i32 * c.px(22.0)),
            font(18.0 * c.t),
        ))
        .map_err(err)?;
    }
    Ok(())
}

fn check(fig: &Figure) -> Result<()> {
    if fig.panels.is_empty() || fig.width < 200 || fig.height < 150 {
        return Err(Error::Request(
            "a figure needs a panel and at least 200 x 150 pixels".into(),
        ));
    }
    Ok(())
}

/// Text and layout scale of a figure: 1 at 1600 x 1200 per panel; text of a
/// figure of several panels set larger, as it is printed smaller.
fn design_scale(fig: &Figure) -> f64 {
    let (w, h) = (fig.width as f64, fig.height as f64);
    let n = fig.panels.len() as f64;
    let s = ((h / 1200.0).min(w / n / 1600.0)).max(0.6).max(h / 1400.0);
    if n > 1.0 {
        s * 1.3
    } else {
        s
    }
}

fn draw_figure<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    fig: &Figure,
    c: Ctx,
) -> Result<()> {
    root.fill(&WHITE).map_err(err)?;
    let body = root.margin(c.px(12.0) as u32, 0, 0, 0);
    let body = body.titled(&fig.title, font(30.0 * c.t)).map_err(err)?;
    let cols = body.split_evenly((1, fig.panels.len()));
    for (area, panel) in cols.iter().zip(&fig.panels) {
        let (aw, ah) = area.dim_in_pixel();
        let (_, legend_rows) = legend_layout(panel, aw, c);
        let legend_h = if legend_rows == 0 {
            0
        } else {
            (legend_rows as f64 * 30.0 * c.t + 20.0 * c.t) as u32
        };
        let (chart_area, legend_area) = area.split_vertically(ah.saturating_sub(legend_h));
        let chart_area = if let Some(bar) = &panel.colorbar {
            let (aw, _) = chart_area.dim_in_pixel();
            let (ch, b) = chart_area.split_horizontally(aw.saturating_sub(c.px(190.0) as u32));
            draw_colorbar(&b, bar, c)?;
            ch
        } else {
            chart_area
        };
        draw_panel(&chart_area, panel, c)?;
        if legend_h > 0 {
            draw_legend(&legend_area, panel, c)?;
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Backend pixels per picture pixel of the PNG: drawn at twice the size and
/// averaged down, which antialiases every line, edge and glyph.
const PNG_SUPERSAMPLE: u32 = 2;
/// Coordinate units per picture pixel of the SVG (quarter-pixel precision).
const SVG_UNITS: u32 = 4;

/// Draws a figure and encodes it as PNG.
pub fn render(fig: &Figure) -> Result<Vec<u8>> {
    register_font();
    check(fig)?;
    let k = PNG_SUPERSAMPLE;
    let (w, h) = (fig.width * k, fig.height * k);
    let c = Ctx {
        t: design_scale(fig) * k as f64,
        k: k as f64,
        div: 1,
    };
    let mut buf = vec![255u8; (w * h * 3) as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        draw_figure(root, fig, c)?;
    }
    // box filter k x k
    let (ow, oh) = (fig.width as usize, fig.height as usize);
    let mut small = vec![0u8; ow * oh * 3];
    let kk = k as usize;
    for y in 0..oh {
        for x in 0..ow {
            for ch in 0..3 {
                let mut sum = 0u32;
                for dy in 0..kk {
                    for dx in 0..kk {
                        sum += buf[((y * kk + dy) * w as usize + x * kk + dx) * 3 + ch] as u32;
                    }
                }
                small[(y * ow + x) * 3 + ch] =
                    ((sum + (kk * kk) as u32 / 2) / (kk * kk) as u32) as u8;
            }
        }
    }
    let img = image::RgbImage::from_raw(fig.width, fig.height, small)
        .ok_or_else(|| Error::Numerical("picture buffer has the wrong size".into()))?;
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| Error::Numerical(format!("PNG encoding failed: {e}")))?;
    Ok(bytes)
}

/// Draws a figure as SVG: the same layout as [`render`], lines and text as
/// vectors (glyph outlines of the embedded font), rasters as embedded PNG.
pub fn render_svg(fig: &Figure) -> Result<String> {
    register_font();
    check(fig)?;
    let k = SVG_UNITS;
    let c = Ctx {
        t: design_scale(fig) * k as f64,
        k: k as f64,
        div: k,
    };
    let mut out = String::new();
    {
        let mut backend = svg::SvgBackend::new(&mut out, (fig.width, fig.height), k, &fig.title);
        backend.image_scale = k;
        let root = backend.into_drawing_area();
        draw_figure(root, fig, c)?;
    }
    out.push_str("</g>\n</svg>\n");
    Ok(out)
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
