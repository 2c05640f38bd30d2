//! Layers of a `huntmap map` field (`--layers growth,frequency,damping,label`): more
//! than the largest growth rate per point, all of the least stable mode (over the
//! groups), taken from the kernel's output as it is (largest growth rate, its
//! frequency, body growth rate, wheelset growth rate per point and group).
//!
//! With `--layers` the field gets a last axis, one entry per layer in the order
//! given: shape `(nx, L)`, `(ny, nx, L)` or `(nz, ny, nx, L)`, float32, so
//! `numpy.load(f)[..., k]` is layer k; the sidecar lists the layers with their
//! units and indices.

use crate::error::{Error, Result};
use crate::model::{Group, Vehicle};
use crate::tiles::Tile;
use std::f64::consts::PI;

/// One quantity of the least stable mode per point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Layer {
    /// Largest growth rate Re s, non-dimensional (the field without layers).
    Growth,
    /// The same in 1/s: Re s V0/l.
    GrowthPerS,
    /// Its frequency Im s V0/(2 pi l), Hz.
    Frequency,
    /// Its damping ratio -Re s/|s|, %.
    Damping,
    /// Its label: 0 other, 1 body, 2 wheelset.
    Label,
    /// Its group: 0 lateral, 1 yaw.
    Group,
}

pub const LAYER_NAMES: &[&str] = &[
    "growth",
    "growth_per_s",
    "frequency",
    "damping",
    "label",
    "group",
];

impl Layer {
    pub const ALL: [Layer; 6] = [
        Layer::Growth,
        Layer::GrowthPerS,
        Layer::Frequency,
        Layer::Damping,
        Layer::Label,
        Layer::Group,
    ];

    pub fn name(self) -> &'static str {
        LAYER_NAMES[self as usize]
    }

    pub fn unit(self) -> &'static str {
        match self {
            Layer::Growth => "-",
            Layer::GrowthPerS => "1/s",
            Layer::Frequency => "Hz",
            Layer::Damping => "%",
            Layer::Label | Layer::Group => "code",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Layer::Growth => "largest growth rate Re s over the groups (non-dimensional, time scaled by l/V0); positive = unstable",
            Layer::GrowthPerS => "the same growth rate in 1/s (Re s V0/l)",
            Layer::Frequency => "frequency of that least stable mode, Im s V0/(2 pi l); 0 for a real root",
            Layer::Damping => "damping ratio of that mode, -Re s/|s| x 100; negative = unstable",
            Layer::Label => "label of that mode: 0 other (a subsidence or real root), 1 body, 2 wheelset",
            Layer::Group => "group of that mode: 0 lateral, 1 yaw",
        }
    }
}

/// Parses `--layers a,b,...`: known names, none twice.
pub fn parse_layers(spec: &str) -> Result<Vec<Layer>> {
    let mut out = Vec::new();
    for name in spec.split(',').map(str::trim) {
        let layer = Layer::ALL
            .into_iter()
            .find(|l| l.name() == name)
            .ok_or_else(|| {
                // a prefix ("freq") first, else the nearest by edit distance
                let nearest = LAYER_NAMES
                    .iter()
                    .find(|n| !name.is_empty() && n.starts_with(name))
                    .or_else(|| {
                        LAYER_NAMES
                            .iter()
                            .min_by_key(|n| crate::vehicle::edit_distance(name, n))
                    })
                    .unwrap();
                Error::Request(format!(
                    "--layers {spec}: unknown layer `{name}`; did you mean `{nearest}`? (layers: {})",
                    LAYER_NAMES.join(", ")
                ))
            })?;
        if out.contains(&layer) {
            return Err(Error::Request(format!(
                "--layers {spec}: layer `{name}` given twice"
            )));
        }
        out.push(layer);
    }
    Ok(out)
}

/// The layers of every point of a tile, point by point (C order, layers last).
pub fn tile_layers(tile: &Tile, layers: &[Layer], vehicle: &Vehicle) -> Vec<f32> {
    let rate = vehicle.v0 / vehicle.l;
    let mut out = Vec::with_capacity(tile.len() * layers.len());
    for i in 0..tile.len() {
        // the group slot with the largest growth rate (the first on a tie, as the
        // field's maximum takes either)
        let mut slot = 0;
        for s in 1..tile.groups.len() {
            if tile.at(s, i).growth > tile.at(slot, i).growth {
                slot = s;
            }
        }
        let o = tile.at(slot, i);
        let (g, nu, body, wheel) = (o.growth, o.frequency, o.body, o.wheelset);
        // the kernel reports the largest growth rate and the constituents' from the
        // same roots, so the least stable mode is a constituent exactly when its
        // growth rate equals one of theirs
        let label = if g == body {
            1.0
        } else if g == wheel {
            2.0
        } else {
            0.0
        };
        let (gf, nuf) = (g as f64, nu as f64);
        let r = gf.hypot(nuf);
        for l in layers {
            out.push(match l {
                Layer::Growth => g,
                Layer::GrowthPerS => (gf * rate) as f32,
                Layer::Frequency => (nuf * vehicle.v0 / (2.0 * PI * vehicle.l)) as f32,
                Layer::Damping => {
                    if r == 0.0 {
                        0.0
                    } else {
                        (-100.0 * gf / r) as f32
                    }
                }
                Layer::Label => label,
                Layer::Group => match tile.groups[slot] {
                    Group::Lateral => 0.0,
                    Group::Yaw => 1.0,
                },
            });
        }
    }
    out
}

/// One layer as a field's sidecar lists it.
#[derive(Debug, Clone, serde::Serialize)]
pub struct LayerInfo {
    pub index: usize,
    pub name: &'static str,
    pub unit: &'static str,
    pub description: &'static str,
}

/// The layers as a field's sidecar lists them, in order.
pub fn layer_infos(layers: &[Layer]) -> Vec<LayerInfo> {
    layers
        .iter()
        .enumerate()
        .map(|(k, l)| LayerInfo {
            index: k,
            name: l.name(),
            unit: l.unit(),
            description: l.description(),
        })
        .collect()
}

/// What the field holds with layers (the sidecar's `field`).
pub const LAYERS_FIELD: &str =
    "layers of the least stable mode over the groups, last numpy axis (see layers)";
