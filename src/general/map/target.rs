//! The targets of map axes and fixed values: which member or element property an
//! axis sets (`NAME.KEY`, `*` globs), the axis grid and the unit of each quantity.

use crate::error::{Error, Result};
use crate::general::file::GeneralVehicle;
use crate::model::Units;

/// What an axis or fixed value sets.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// Speed, in the `--units` of the command (ft/s or m/s).
    Speed,
    /// `NAME.KEY` of members (several where NAME holds a `*`).
    Member(Vec<usize>, &'static str),
    /// `NAME.KEY` of elements (several where NAME holds a `*`).
    Element(Vec<usize>, &'static str),
}

const MEMBER_KEYS: &[&str] = &["x", "mass", "yaw_inertia"];
const WHEELSET_KEYS: &[&str] = &[
    "rolling_radius",
    "half_gauge",
    "conicity",
    "f11",
    "f22",
    "gravitational_stiffness",
];
const SPRING_KEYS: &[&str] = &["stiffness", "loss_factor"];
const DAMPER_KEYS: &[&str] = &["damping"];

/// Resolves `speed` or `NAME.KEY` against the vehicle; `flag` names it in errors.
pub fn target(v: &GeneralVehicle, name: &str, flag: &str) -> Result<Target> {
    if name == "speed" {
        return Ok(Target::Speed);
    }
    let all = || {
        let mut names = vec!["speed".to_string()];
        for m in &v.members {
            let keys = MEMBER_KEYS.iter().chain(if m.contact.is_some() {
                WHEELSET_KEYS
            } else {
                &[]
            });
            names.extend(keys.map(|k| format!("{}.{k}", m.name)));
        }
        for e in &v.elements {
            let keys = match e.kind {
                crate::general::file::ElementKind::Spring => SPRING_KEYS,
                crate::general::file::ElementKind::Damper => DAMPER_KEYS,
            };
            names.extend(keys.iter().map(|k| format!("{}.{k}", e.name)));
        }
        names
    };
    let unknown = || {
        let names = all();
        let nearest = names
            .iter()
            .min_by_key(|n| crate::vehicle::edit_distance(name, n))
            .cloned()
            .unwrap_or_default();
        Error::Request(format!(
            "{flag} {name}: unknown quantity of vehicle {}; did you mean `{nearest}`? (speed, MEMBER.{{{}}}, WHEELSET.{{{}}}, SPRING.{{{}}}, DAMPER.{{{}}})",
            v.name,
            MEMBER_KEYS.join(","),
            WHEELSET_KEYS.join(","),
            SPRING_KEYS.join(","),
            DAMPER_KEYS.join(",")
        ))
    };
    let (owner, key) = name.rsplit_once('.').ok_or_else(unknown)?;
    // a pattern takes the members and elements it matches that have the key
    // (`*.conicity` the wheelsets, `*.stiffness` the springs)
    let member_keys = |m: &crate::general::file::Member| {
        MEMBER_KEYS.iter().chain(if m.contact.is_some() {
            WHEELSET_KEYS
        } else {
            &[]
        })
    };
    let element_keys = |e: &crate::general::file::Element| match e.kind {
        crate::general::file::ElementKind::Spring => SPRING_KEYS,
        crate::general::file::ElementKind::Damper => DAMPER_KEYS,
    };
    let members: Vec<usize> = (0..v.members.len())
        .filter(|&i| glob(owner, &v.members[i].name))
        .filter(|&i| member_keys(&v.members[i]).any(|k| *k == key))
        .collect();
    let elements: Vec<usize> = (0..v.elements.len())
        .filter(|&i| glob(owner, &v.elements[i].name))
        .filter(|&i| element_keys(&v.elements[i]).contains(&key))
        .collect();
    let static_key = |keys: &[&'static str]| keys.iter().copied().find(|k| *k == key);
    match (members.is_empty(), elements.is_empty()) {
        (false, true) => {
            let k = static_key(MEMBER_KEYS)
                .or_else(|| static_key(WHEELSET_KEYS))
                .ok_or_else(unknown)?;
            Ok(Target::Member(members, k))
        }
        (true, false) => {
            let k = static_key(SPRING_KEYS)
                .or_else(|| static_key(DAMPER_KEYS))
                .ok_or_else(unknown)?;
            Ok(Target::Element(elements, k))
        }
        (false, false) => Err(Error::Request(format!(
            "{flag} {name}: `{owner}` matches both members and elements with the key `{key}`; narrow the pattern"
        ))),
        (true, true) => Err(unknown()),
    }
}

impl Target {
    /// The file's quantities it sets (`front-lateral.stiffness`), speed as `speed`.
    pub fn quantities(&self, v: &GeneralVehicle) -> Vec<String> {
        match self {
            Target::Speed => vec!["speed".to_string()],
            Target::Member(ix, k) => ix
                .iter()
                .map(|&i| format!("{}.{k}", v.members[i].name))
                .collect(),
            Target::Element(ix, k) => ix
                .iter()
                .map(|&i| format!("{}.{k}", v.elements[i].name))
                .collect(),
        }
    }
}

/// `pattern` with `*` standing for any run of characters matches `name`.
pub fn glob(pattern: &str, name: &str) -> bool {
    let parts: Vec<&str> = pattern.split('*').collect();
    if parts.len() == 1 {
        return pattern == name;
    }
    let (first, last) = (parts[0], parts[parts.len() - 1]);
    if !name.starts_with(first) || name.len() < first.len() + last.len() || !name.ends_with(last) {
        return false;
    }
    let mut rest = &name[first.len()..name.len() - last.len()];
    for p in &parts[1..parts.len() - 1] {
        match rest.find(p) {
            Some(i) => rest = &rest[i + p.len()..],
            None => return false,
        }
    }
    true
}

/// Sets a property (not speed) to `x`, checking its rule.
pub(crate) fn set(v: &mut GeneralVehicle, t: &Target, x: f64, what: &str) -> Result<()> {
    let rule = |ok: bool, r: &str| {
        if ok {
            Ok(())
        } else {
            Err(Error::Request(format!("{what}: must be {r}, got {x}")))
        }
    };
    if !x.is_finite() {
        return Err(Error::Request(format!("{what}: must be finite, got {x}")));
    }
    match *t {
        Target::Speed => {}
        Target::Member(ref list, k) => {
            for &i in list {
                let m = &mut v.members[i];
                match k {
                    "x" => m.x = x,
                    "mass" => {
                        rule(x >= 0.0, ">= 0")?;
                        m.mass = x
                    }
                    "yaw_inertia" => {
                        rule(x >= 0.0, ">= 0")?;
                        m.yaw_inertia = x
                    }
                    _ => {
                        let c = m.contact.as_mut().expect("a wheelset key");
                        match k {
                            "rolling_radius" => {
                                rule(x > 0.0, "> 0")?;
                                c.rolling_radius = x
                            }
                            "half_gauge" => {
                                rule(x > 0.0, "> 0")?;
                                c.half_gauge = x
                            }
                            "conicity" => c.conicity = x,
                            "f11" => {
                                rule(x > 0.0, "> 0")?;
                                c.f11 = x
                            }
                            "f22" => {
                                rule(x > 0.0, "> 0")?;
                                c.f22 = x
                            }
                            _ => {
                                rule(x >= 0.0, ">= 0")?;
                                c.gravitational_stiffness = x
                            }
                        }
                    }
                }
            }
        }
        Target::Element(ref list, k) => {
            rule(x >= 0.0, ">= 0")?;
            for &i in list {
                let e = &mut v.elements[i];
                match k {
                    "loss_factor" => e.loss_factor = x,
                    _ => e.value = x,
                }
            }
        }
    }
    Ok(())
}

/// One axis: NAME:START:END:COUNT[:log].
#[derive(Debug, Clone, PartialEq)]
pub struct GAxis {
    pub name: String,
    pub target: Target,
    pub start: f64,
    pub end: f64,
    pub count: usize,
    pub log: bool,
}

impl GAxis {
    pub fn parse(v: &GeneralVehicle, s: &str, flag: &str) -> Result<GAxis> {
        let bad = |why: String| Error::Request(format!("{flag} {s}: {why}"));
        let f: Vec<&str> = s.split(':').collect();
        if !(4..=5).contains(&f.len()) {
            return Err(bad(format!(
                "has {} fields (expected NAME:START:END:COUNT[:log], e.g. speed:10:150:256)",
                f.len()
            )));
        }
        let target = target(v, f[0], flag)?;
        let num = |p: &str, w: &str| {
            p.parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| bad(format!("{w} must be a finite number, got `{p}`")))
        };
        let (start, end) = (num(f[1], "START")?, num(f[2], "END")?);
        let count = f[3]
            .parse::<usize>()
            .ok()
            .filter(|n| (2..=65536).contains(n))
            .ok_or_else(|| {
                bad(format!(
                    "COUNT must be an integer from 2 to 65536, got `{}`",
                    f[3]
                ))
            })?;
        let log = match f.get(4) {
            None => false,
            Some(&"log") => true,
            Some(&"lin") => false,
            Some(o) => return Err(bad(format!("spacing `{o}` must be `log` or `lin`"))),
        };
        if start >= end {
            return Err(bad(format!(
                "START {} must be below END {}",
                crate::error::num(start),
                crate::error::num(end)
            )));
        }
        if log && start <= 0.0 {
            return Err(bad(format!(
                "a log axis cannot reach or cross zero, got START {}",
                crate::error::num(start)
            )));
        }
        if target == Target::Speed && start <= 0.0 {
            return Err(bad(format!(
                "speed must be > 0 (creep damping is singular at rest), got START {}",
                crate::error::num(start)
            )));
        }
        if target == Target::Speed && start < MIN_SPEED {
            return Err(bad(format!(
                "START {}: {}",
                crate::error::num(start),
                speed_too_low()
            )));
        }
        if target == Target::Speed && end > MAX_SPEED {
            return Err(bad(format!(
                "END {}: {}",
                crate::error::num(end),
                speed_too_high()
            )));
        }
        Ok(GAxis {
            name: f[0].to_string(),
            target,
            start,
            end,
            count,
            log,
        })
    }
    pub fn value(&self, i: usize) -> f64 {
        let t = i as f64 / (self.count - 1) as f64;
        if i + 1 == self.count {
            self.end
        } else if i == 0 {
            self.start
        } else if self.log {
            self.start * (self.end / self.start).powf(t)
        } else {
            self.start + (self.end - self.start) * t
        }
    }
}

/// Highest speed a vehicle of members is mapped at, in the run's speed unit
/// (m/s or ft/s): far beyond any rail vehicle (the record is under 160 m/s),
/// so a larger one is a mistake of units or digits, not a request.
pub const MAX_SPEED: f64 = 1e4;

/// Lowest speed a vehicle of members is computed at, in the run's speed unit:
/// the creep forces' damping 2 f/V grows as 1/V, and on the built-in vehicles
/// it reaches 7e6-1.6e7 1/s here (the SI built-ins), near the rates whose f64 rounding
/// `file::check_rates` bounds (1e8 1/s). 1e-300 was computed without a
/// word, and 1e-308 failed with a 320-digit speed.
pub const MIN_SPEED: f64 = 1e-3;

/// Why a speed below [`MIN_SPEED`] is refused.
pub fn speed_too_low() -> String {
    format!("speed must be at least {MIN_SPEED} (m/s or ft/s: the creep forces' damping grows as 1/V, and below this its rates are beyond what f64 resolves)")
}

/// Why a speed above [`MAX_SPEED`] is refused.
pub fn speed_too_high() -> String {
    format!("speed must be at most {MAX_SPEED} (m/s or ft/s: far beyond any rail vehicle; check the units and digits)")
}

/// The unit of a quantity on an axis.
pub fn unit(t: &Target, speed_units: Units, file: Units) -> &'static str {
    let si = file == Units::Si;
    match t {
        Target::Speed => speed_units.speed_unit(),
        Target::Member(_, k) => match *k {
            "x" | "rolling_radius" | "half_gauge" => {
                if si {
                    "m"
                } else {
                    "ft"
                }
            }
            "mass" => {
                if si {
                    "kg"
                } else {
                    "slug"
                }
            }
            "yaw_inertia" => {
                if si {
                    "kg m^2"
                } else {
                    "slug ft^2"
                }
            }
            "conicity" => "-",
            "f11" | "f22" => {
                if si {
                    "N"
                } else {
                    "lbf"
                }
            }
            _ => {
                if si {
                    "N/m"
                } else {
                    "lbf/ft"
                }
            }
        },
        Target::Element(_, k) => match *k {
            "loss_factor" => "-",
            "stiffness" => {
                if si {
                    "N/m (N m/rad for yaw)"
                } else {
                    "lbf/ft (lbf ft/rad for yaw)"
                }
            }
            _ => {
                if si {
                    "N s/m (N m s/rad for yaw)"
                } else {
                    "lbf s/ft (lbf ft s/rad for yaw)"
                }
            }
        },
    }
}
