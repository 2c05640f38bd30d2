//! Pictures: a figure of one or more panels, each a chart with real axes (titles
//! with units, ticks, log axes marked), an optional raster of the grid drawn pixel
//! by pixel under the curves, lines and markers, and a legend or colour bar in its
//! own strip so it never covers the data. One layout, two outputs: PNG (drawn
//! with plotters at twice the size and averaged down, so lines and text are
//! antialiased; encoded with image) and SVG ([`render_svg`], lines as vectors,
//! text as the outlines of the embedded font, rasters as embedded PNG). The text
//! uses the embedded DejaVu Sans, so nothing depends on the fonts of the machine.

use crate::error::{Error, Result};
use plotters::prelude::*;
use std::sync::Once;

mod draw;
mod figure;
pub mod palette;
mod svg;
pub(crate) mod ticks;

use draw::{draw_figure, Ctx};
pub use figure::{
    hatched, interpolate, Anchor, AxisSpec, ColorBar, Figure, Fill, LineStyle, Note, Panel, Raster,
    RegionLayer, Swatch,
};
pub use svg::base64;
pub use ticks::{tick_label, ticks};

pub(crate) const FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // the embedded font parses; a failure would show as missing text, not a crash
        let _ = plotters::style::register_font(FAMILY, FontStyle::Normal, FONT);
    });
}

fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size.max(1.0)).into_font().color(&BLACK)
}

fn err<E: std::fmt::Display>(e: E) -> Error {
    Error::Numerical(format!("drawing failed: {e}"))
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
