//! What a figure is: panels, axes, rasters, region layers, lines, notes,
//! legends and colour bars (the data [`super::render`] and [`super::render_svg`]
//! draw), and the colour helpers they use.

use plotters::style::RGBColor;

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

pub(super) fn darken(c: [u8; 3]) -> [u8; 3] {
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

    /// Diverging colours of growth rates and their bar titled `title`: each side
    /// scaled by the 99th percentile of its own magnitudes, so a few extremes do
    /// not wash the picture out and the stable side (growth rates often far
    /// smaller) keeps its contrast; colour ~ sign * sqrt(|g| / scale). The maps of
    /// the 3 x 3 model and of vehicles of members and elements share it.
    pub fn growth(g: &[f32], title: &str) -> (Vec<[u8; 3]>, ColorBar) {
        let pct = |mut v: Vec<f32>| -> f64 {
            v.sort_by(f32::total_cmp);
            v.get(v.len() * 99 / 100)
                .copied()
                .map_or(1.0, |x| x as f64)
                .max(1e-12)
        };
        let pos = pct(g.iter().copied().filter(|&x| x > 0.0).collect());
        let neg = pct(g.iter().filter(|&&x| x < 0.0).map(|x| -x).collect());
        let bar = ColorBar {
            title: title.into(),
            stops: super::palette::DIVERGING.to_vec(),
            ticks: [-1.0, -0.5, 0.0, 0.5, 1.0]
                .iter()
                .map(|&t: &f64| {
                    let scale = if t < 0.0 { neg } else { pos };
                    (t, super::ticks::signed_label(t.signum() * t * t * scale))
                })
                .collect(),
        };
        let rgb = g
            .iter()
            .map(|&x| {
                let x = x as f64;
                let t = if x < 0.0 {
                    -(-x / neg).sqrt()
                } else {
                    (x / pos).sqrt()
                };
                bar.colour(t)
            })
            .collect();
        (rgb, bar)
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

/// A filled polygon: (vertices, colour, opacity).
pub type Fill = (Vec<(f64, f64)>, RGBColor, f64);

#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub title: String,
    pub x: AxisSpec,
    pub y: AxisSpec,
    pub raster: Option<Raster>,
    /// Sub-cell colouring of the raster from the growth rates (see [`RegionLayer`]).
    pub regions: Option<RegionLayer>,
    /// Filled polygons under the lines.
    pub fills: Vec<Fill>,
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
