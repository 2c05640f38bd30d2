//! Drawing a figure on any plotters backend: panels with their rasters, lines,
//! markers and notes, legends and colour bars, laid out for the PNG and the SVG
//! alike.

use super::figure::*;
use super::ticks::*;
use super::{err, font};
use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;

/// Scales of one drawing: `t` text and layout (pixels of the backend per point
/// of the design size), `k` backend pixels per picture pixel, `div` raster image
/// pixels per backend pixel (1: full resolution; k: one per picture pixel).
#[derive(Debug, Clone, Copy)]
pub(super) struct Ctx {
    pub(super) t: f64,
    pub(super) k: f64,
    pub(super) div: u32,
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

pub(super) fn draw_figure<DB: DrawingBackend>(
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
