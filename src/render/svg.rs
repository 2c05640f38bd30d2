//! A plotters drawing backend that writes SVG: lines, polygons and circles as
//! vector elements, rasters as embedded PNG images, and text as the outlines of
//! the embedded DejaVu Sans glyphs (paths, so the picture renders the same with
//! or without the font installed). Glyphs are placed exactly as plotters places
//! them in the bitmap backend, so the SVG and the PNG agree.

use ab_glyph::{Font, FontRef, OutlineCurve, PxScale, ScaleFont};
use plotters_backend::{
    text_anchor::{HPos, VPos},
    BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingBackend, DrawingErrorKind,
    FontTransform,
};
use std::fmt::Write;

/// Drawing coordinates name pixels, as in plotters' bitmap backend: the group is
/// shifted by half a unit so that a coordinate is the centre of its pixel.
///
/// SVG backend on a coordinate system `k` times finer than the picture's pixels
/// (the viewBox scales it back), so vertices keep sub-pixel precision.
pub struct SvgBackend<'a> {
    out: &'a mut String,
    size: (u32, u32),
    font: FontRef<'static>,
    /// Images are drawn `image_scale` times their pixel size.
    pub image_scale: u32,
}

impl<'a> SvgBackend<'a> {
    pub fn new(out: &'a mut String, picture: (u32, u32), k: u32, title: &str) -> SvgBackend<'a> {
        let size = (picture.0 * k, picture.1 * k);
        let _ = write!(
            out,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" \
             xmlns:xlink=\"http://www.w3.org/1999/xlink\" version=\"1.1\" width=\"{}\" height=\"{}\" \
             viewBox=\"0 0 {} {}\">\n<title>{}</title>\n<desc>Text drawn as outlines of DejaVu Sans \
             (Bitstream Vera license, see assets/DejaVuSans-LICENSE.txt).</desc>\n\
             <g transform=\"translate(0.5 0.5)\">\n",
            picture.0,
            picture.1,
            size.0,
            size.1,
            escape(title)
        );
        SvgBackend {
            out,
            size,
            font: FontRef::try_from_slice(super::FONT).expect("the embedded font parses"),
            image_scale: 1,
        }
    }
}

fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn colour(c: BackendColor) -> String {
    let (r, g, b) = c.rgb;
    if c.alpha >= 1.0 {
        format!("#{r:02x}{g:02x}{b:02x}")
    } else {
        format!(
            "#{r:02x}{g:02x}{b:02x}\" fill-opacity=\"{:.3}\" stroke-opacity=\"{:.3}",
            c.alpha, c.alpha
        )
    }
}

/// Standard base64 (RFC 4648) of `bytes`.
pub fn base64(bytes: &[u8]) -> String {
    const T: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut s = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                s.push(T[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                s.push('=');
            }
        }
    }
    s
}

type E = DrawingErrorKind<std::fmt::Error>;

impl DrawingBackend for SvgBackend<'_> {
    type ErrorType = std::fmt::Error;

    fn get_size(&self) -> (u32, u32) {
        self.size
    }
    fn ensure_prepared(&mut self) -> Result<(), E> {
        Ok(())
    }
    fn present(&mut self) -> Result<(), E> {
        Ok(())
    }

    fn draw_pixel(&mut self, p: BackendCoord, c: BackendColor) -> Result<(), E> {
        if c.alpha == 0.0 {
            return Ok(());
        }
        let _ = writeln!(
            self.out,
            "<rect x=\"{}\" y=\"{}\" width=\"1\" height=\"1\" fill=\"{}\"/>",
            p.0,
            p.1,
            colour(c)
        );
        Ok(())
    }

    fn draw_line<S: BackendStyle>(
        &mut self,
        a: BackendCoord,
        b: BackendCoord,
        st: &S,
    ) -> Result<(), E> {
        if st.color().alpha == 0.0 {
            return Ok(());
        }
        let _ = writeln!(
            self.out,
            "<line x1=\"{}\" y1=\"{}\" x2=\"{}\" y2=\"{}\" stroke=\"{}\" stroke-width=\"{}\"/>",
            a.0,
            a.1,
            b.0,
            b.1,
            colour(st.color()),
            st.stroke_width().max(1)
        );
        Ok(())
    }

    fn draw_rect<S: BackendStyle>(
        &mut self,
        ul: BackendCoord,
        br: BackendCoord,
        st: &S,
        fill: bool,
    ) -> Result<(), E> {
        if st.color().alpha == 0.0 {
            return Ok(());
        }
        let (x, y) = (ul.0.min(br.0), ul.1.min(br.1));
        let (w, h) = ((br.0 - ul.0).abs(), (br.1 - ul.1).abs());
        if fill {
            // plotters' filled rectangles include their last row and column
            let _ = writeln!(
                self.out,
                "<rect x=\"{x}\" y=\"{y}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>",
                w + 1,
                h + 1,
                colour(st.color())
            );
        } else {
            let _ = writeln!(
                self.out,
                "<rect x=\"{x}\" y=\"{y}\" width=\"{w}\" height=\"{h}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"/>",
                colour(st.color()),
                st.stroke_width().max(1)
            );
        }
        Ok(())
    }

    fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        path: I,
        st: &S,
    ) -> Result<(), E> {
        if st.color().alpha == 0.0 {
            return Ok(());
        }
        let mut pts = String::new();
        for p in path {
            let _ = write!(pts, "{},{} ", p.0, p.1);
        }
        let _ = writeln!(
            self.out,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"/>",
            pts.trim_end(),
            colour(st.color()),
            st.stroke_width().max(1)
        );
        Ok(())
    }

    fn draw_circle<S: BackendStyle>(
        &mut self,
        c: BackendCoord,
        r: u32,
        st: &S,
        fill: bool,
    ) -> Result<(), E> {
        if st.color().alpha == 0.0 {
            return Ok(());
        }
        let paint = if fill {
            format!("fill=\"{}\"", colour(st.color()))
        } else {
            format!(
                "fill=\"none\" stroke=\"{}\" stroke-width=\"{}\"",
                colour(st.color()),
                st.stroke_width().max(1)
            )
        };
        let _ = writeln!(
            self.out,
            "<circle cx=\"{}\" cy=\"{}\" r=\"{r}\" {paint}/>",
            c.0, c.1
        );
        Ok(())
    }

    fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
        &mut self,
        vert: I,
        st: &S,
    ) -> Result<(), E> {
        if st.color().alpha == 0.0 {
            return Ok(());
        }
        let mut pts = String::new();
        for p in vert {
            let _ = write!(pts, "{},{} ", p.0, p.1);
        }
        let _ = writeln!(
            self.out,
            "<polygon points=\"{}\" fill=\"{}\"/>",
            pts.trim_end(),
            colour(st.color())
        );
        Ok(())
    }

    fn draw_text<T: BackendTextStyle>(
        &mut self,
        text: &str,
        style: &T,
        pos: BackendCoord,
    ) -> Result<(), E> {
        let c = style.color();
        if c.alpha == 0.0 || text.is_empty() {
            return Ok(());
        }
        // the layout of plotters' default draw_text over its ab_glyph font
        let size = style.size();
        let ((min_x, min_y), (max_x, max_y)) = style
            .layout_box(text)
            .map_err(|e| DrawingErrorKind::FontError(Box::new(e)))?;
        let (width, height) = (max_x - min_x, max_y - min_y);
        let dx = match style.anchor().h_pos {
            HPos::Left => 0,
            HPos::Right => -width,
            HPos::Center => -width / 2,
        } - min_x;
        let dy = match style.anchor().v_pos {
            VPos::Top => 0,
            VPos::Center => -height / 2,
            VPos::Bottom => -height,
        } - min_y;
        let trans = style.transform();
        let place = |x: f32, y: f32| -> (f64, f64) {
            let (x, y) = (x as f64 + dx as f64, y as f64 + dy as f64);
            let (x, y) = match trans {
                FontTransform::None => (x, y),
                FontTransform::Rotate90 => (-y, x),
                FontTransform::Rotate180 => (-x, -y),
                FontTransform::Rotate270 => (y, -x),
            };
            (pos.0 as f64 + x, pos.1 as f64 + y)
        };
        let font = self.font.as_scaled(PxScale::from(size as f32));
        let (hs, vs) = (font.h_scale_factor(), font.v_scale_factor());
        let mut d = String::new();
        let mut x_shift = 0f32;
        let mut prev: Option<char> = None;
        for ch in text.chars() {
            if let Some(pc) = prev {
                x_shift += font.kern(font.glyph_id(pc), font.glyph_id(ch));
            }
            prev = Some(ch);
            let glyph = font.scaled_glyph(ch);
            let id = glyph.id;
            if let Some(q) = font.outline_glyph(glyph) {
                let rect = q.px_bounds();
                // as plotters' ab_glyph draw: the pixel box's corner at the integer
                // shifts, the baseline half the size below the origin
                let ys = ((size as f32) / 2.0 + rect.min.y) as i32 as f32;
                let xs = x_shift as i32 as f32;
                let map = |p: ab_glyph::Point| {
                    place(p.x * hs - rect.min.x + xs, -p.y * vs - rect.min.y + ys)
                };
                let mut last: Option<ab_glyph::Point> = None;
                if let Some(outline) = self.font.outline(id) {
                    for curve in &outline.curves {
                        let (p0, rest): (ab_glyph::Point, Vec<ab_glyph::Point>) = match curve {
                            OutlineCurve::Line(a, b) => (*a, vec![*b]),
                            OutlineCurve::Quad(a, b, c) => (*a, vec![*b, *c]),
                            OutlineCurve::Cubic(a, b, c, e) => (*a, vec![*b, *c, *e]),
                        };
                        if last != Some(p0) {
                            if last.is_some() {
                                d.push('Z');
                            }
                            let (x, y) = map(p0);
                            let _ = write!(d, "M{x:.2} {y:.2}");
                        }
                        let cmd = match rest.len() {
                            1 => 'L',
                            2 => 'Q',
                            _ => 'C',
                        };
                        d.push(cmd);
                        for (i, p) in rest.iter().enumerate() {
                            let (x, y) = map(*p);
                            let _ = write!(d, "{}{x:.2} {y:.2}", if i > 0 { " " } else { "" });
                        }
                        last = rest.last().copied();
                    }
                    if last.is_some() {
                        d.push('Z');
                    }
                }
            }
            x_shift += font.h_advance(id);
        }
        if !d.is_empty() {
            let _ = writeln!(self.out, "<path d=\"{d}\" fill=\"{}\"/>", colour(c));
        }
        Ok(())
    }

    fn blit_bitmap(
        &mut self,
        pos: BackendCoord,
        (iw, ih): (u32, u32),
        src: &[u8],
    ) -> Result<(), E> {
        let Some(img) = image::RgbImage::from_raw(iw, ih, src[..(iw * ih * 3) as usize].to_vec())
        else {
            return Err(DrawingErrorKind::DrawingError(std::fmt::Error));
        };
        let mut png = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
            .map_err(|_| DrawingErrorKind::DrawingError(std::fmt::Error))?;
        let k = self.image_scale;
        let _ = writeln!(
            self.out,
            "<image x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" preserveAspectRatio=\"none\" xlink:href=\"data:image/png;base64,{}\"/>",
            pos.0,
            pos.1,
            iw * k,
            ih * k,
            base64(&png)
        );
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn base64_matches_rfc4648() {
        // RFC 4648 section 10 test vectors
        for (i, o) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(super::base64(i.as_bytes()), o);
        }
    }
}
