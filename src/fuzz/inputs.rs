//! Generated inputs of the in-process targets: mutated vehicle files, axis and
//! `--fixed` specifications, random vehicles and grids for `map`.

use super::Rng;
use crate::grid::{Axis, Quantity};
use crate::map::Precision;
use crate::model::Group;

const VEHICLES: [&str; 3] = [
    include_str!("../../vehicles/wickens1965.toml"),
    include_str!("../../vehicles/wickens1965-imperial.toml"),
    include_str!("../../vehicles/wickens1965-si.toml"),
];

pub(super) const NUMBERS: [&str; 18] = [
    "0", "-1", "1", "-0.0", "1e308", "-1e308", "1e-308", "5e-324", "1e400", "nan", "inf", "-inf",
    "\"7\"", "true", "[1, 2]", "0x10", "1_000", "{a = 1}",
];

pub(super) const BYTES: &[u8] = b"=\"'[].,-+e0123456789 \n#abckmRWV_";

fn random_number(rng: &mut Rng) -> String {
    if rng.chance(0.5) {
        rng.pick(&NUMBERS).to_string()
    } else {
        let x = rng.log_uniform(1e-12, 1e12) * if rng.chance(0.2) { -1.0 } else { 1.0 };
        format!("{x}")
    }
}

/// A mutated vehicle file.
pub fn vehicle_input(rng: &mut Rng) -> String {
    let mut lines: Vec<String> = rng.pick(&VEHICLES).lines().map(String::from).collect();
    let edits = if rng.chance(0.5) { 1 } else { 2 + rng.below(3) };
    for _ in 0..edits {
        if lines.is_empty() {
            break;
        }
        let i = rng.below(lines.len());
        match rng.below(7) {
            0 => {
                // a new value for a field
                if let Some((k, _)) = lines[i].split_once('=') {
                    lines[i] = format!("{}= {}", k, random_number(rng));
                }
            }
            1 => {
                lines.remove(i);
            }
            2 => {
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            3 => {
                let mut b = lines[i].clone().into_bytes();
                let at = rng.below(b.len() + 1);
                b.insert(at, *rng.pick(BYTES));
                lines[i] = String::from_utf8_lossy(&b).to_string();
            }
            4 => {
                // a typo in the key
                if let Some((k, v)) = lines[i].split_once('=') {
                    let mut k = k.trim().to_string();
                    if !k.is_empty() {
                        let at = rng.below(k.len());
                        k.replace_range(at..at + 1, "q");
                    }
                    lines[i] = format!("{k} ={v}");
                }
            }
            5 => {
                let keep = rng.below(lines.len());
                lines.truncate(keep);
            }
            _ => {
                lines[i] = format!(
                    "units = \"{}\"",
                    rng.pick(&["si", "imperial", "metric", ""])
                );
            }
        }
    }
    lines.join("\n")
}

/// A random axis specification, sometimes valid.
pub fn axis_input(rng: &mut Rng) -> String {
    let names = [
        "speed", "eps2", "k2", "g", "kappa", "epsg", "alpha", "sped", "", "SPEED", "v",
    ];
    let mut parts = vec![rng.pick(&names).to_string()];
    for _ in 0..2 {
        parts.push(if rng.chance(0.6) {
            format!("{}", rng.uniform(-10.0, 300.0))
        } else {
            random_number(rng)
        });
    }
    parts.push(
        rng.pick(&[
            "0",
            "1",
            "2",
            "16",
            "1048577",
            "-3",
            "x",
            "1e3",
            "99999999999999999999",
        ])
        .to_string(),
    );
    if rng.chance(0.4) {
        parts.push(rng.pick(&["log", "lin", "cubic", ""]).to_string());
    }
    if rng.chance(0.1) {
        parts.push("extra".into());
    }
    let keep = parts.len() - if rng.chance(0.1) { 1 + rng.below(2) } else { 0 };
    parts.truncate(keep.max(1));
    parts.join(":")
}

/// A random `--fixed` value.
pub fn fixed_input(rng: &mut Rng) -> String {
    let names = [
        "speed", "eps2", "k2", "g", "kappa", "epsg", "alpha", "gg", "",
    ];
    let sep = rng.pick(&["=", "=", "=", ":", "=="]);
    format!("{}{}{}", rng.pick(&names), sep, random_number(rng))
}

/// A random vehicle (groups spread over two decades around the built-in, with
/// zero or negative conicity, zero stiffness and the like now and then) and grid.
pub(super) fn map_input(rng: &mut Rng) -> MapInput {
    let mut v = crate::vehicle::builtin();
    let spread = |rng: &mut Rng, x: f64| x * rng.log_uniform(0.1, 10.0);
    v.nd.alpha = if rng.chance(0.05) {
        rng.uniform(-1.0, 0.0)
    } else {
        spread(rng, v.nd.alpha)
    };
    v.nd.rho = spread(rng, v.nd.rho);
    v.nd.sigma = spread(rng, v.nd.sigma);
    v.nd.h = spread(rng, v.nd.h);
    v.nd.j = spread(rng, v.nd.j);
    v.nd.mu = spread(rng, v.nd.mu);
    v.nd.mu_lat = spread(rng, v.nd.mu_lat);
    v.nd.eps2 = if rng.chance(0.05) {
        0.0
    } else {
        v.nd.eps2 * rng.log_uniform(0.01, 100.0)
    };
    v.nd.eps2g = spread(rng, v.nd.eps2g);
    v.g = if rng.chance(0.3) {
        0.0
    } else {
        rng.uniform(0.0, 10.0)
    };
    v.kappa = if rng.chance(0.2) {
        0.0
    } else {
        rng.log_uniform(1e-3, 100.0)
    };
    let quantities = [
        Quantity::Speed,
        Quantity::Eps2,
        Quantity::G,
        Quantity::Kappa,
        Quantity::Epsg,
        Quantity::Alpha,
    ];
    let n_axes = 1 + rng.below(3);
    let mut axes = Vec::new();
    let mut used = Vec::new();
    for _ in 0..n_axes {
        let q = *rng.pick(&quantities);
        if used.contains(&q) {
            continue;
        }
        used.push(q);
        let (lo, hi, log) = match q {
            Quantity::Speed => (
                rng.log_uniform(1e-3, 100.0),
                rng.log_uniform(100.0, 1e4),
                true,
            ),
            Quantity::G => (0.0, rng.uniform(0.1, 10.0), false),
            Quantity::Alpha => (rng.uniform(-1.0, 0.5), rng.uniform(0.6, 5.0), false),
            _ => (rng.log_uniform(1e-4, 1.0), rng.log_uniform(1.0, 1e3), true),
        };
        axes.push(Axis {
            quantity: q,
            start: lo,
            end: hi,
            count: 2 + rng.below(8),
            log,
        });
    }
    let mut fixed = Vec::new();
    if !used.contains(&Quantity::Speed) {
        fixed.push((Quantity::Speed, rng.log_uniform(0.01, 1e4)));
    }
    let groups = match rng.below(3) {
        0 => vec![Group::Lateral],
        1 => vec![Group::Yaw],
        _ => vec![Group::Lateral, Group::Yaw],
    };
    let precision = if rng.chance(0.5) {
        Precision::F64
    } else {
        Precision::F32
    };
    (v, axes, fixed, groups, precision)
}

pub(super) type MapInput = (
    crate::model::Vehicle,
    Vec<Axis>,
    Vec<(Quantity, f64)>,
    Vec<Group>,
    Precision,
);
