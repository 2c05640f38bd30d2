//! The vehicle: dimensional parameters, the non-dimensional groups of Wickens (1965)
//! (docs/MODEL.md §2), the two mode groups, and the parameter set of one 3x3 system.

use crate::error::{Error, Result};

/// Metres per foot (exact).
pub const FT: f64 = 0.3048;
/// Newtons per pound-force (exact, standard gravity).
pub const LBF: f64 = 4.448_221_615_260_5;
/// Kilograms per slug (lbf s^2 / ft).
pub const SLUG: f64 = LBF / FT;

/// Unit system of a vehicle file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Units {
    /// ft, lbf, slug, s.
    Imperial,
    /// m, N, kg, s.
    Si,
}

impl Units {
    /// Metres per unit of length.
    pub fn length(self) -> f64 {
        self.si_per_unit().0
    }
    /// SI value of one unit of (length, force, mass).
    pub fn si_per_unit(self) -> (f64, f64, f64) {
        match self {
            Units::Imperial => (FT, LBF, SLUG),
            Units::Si => (1.0, 1.0, 1.0),
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Units::Imperial => "imperial",
            Units::Si => "si",
        }
    }
}

/// The dimensional parameters of docs/MODEL.md §2, in the units of `units`.
#[derive(Debug, Clone, PartialEq)]
pub struct Dimensional {
    pub units: Units,
    /// Wheelset mass m.
    pub m: f64,
    /// Body mass m'.
    pub m_body: f64,
    /// Wheelset yaw moment of inertia C.
    pub c: f64,
    /// Body yaw moment of inertia C'.
    pub c_body: f64,
    /// Lateral suspension stiffness per side k2.
    pub k2: f64,
    /// Wheelbase factor h (wheelbase = 2 h l), non-dimensional.
    pub h: f64,
    /// Half the distance between the wheel/rail contact points, l.
    pub l: f64,
    /// Rolling radius r0.
    pub r0: f64,
    /// Longitudinal creep coefficient f.
    pub f: f64,
    /// Lateral creep coefficient f'.
    pub f_lat: f64,
    /// Axle load W.
    pub w: f64,
    /// Wheel tread radius of curvature R.
    pub r_wheel: f64,
    /// Rail head radius of curvature R'.
    pub r_rail: f64,
    /// Contact-plane slope in the central position, delta0.
    pub delta0: f64,
    /// Reference speed V0.
    pub v0: f64,
    /// Viscous lateral damper per side c2, in parallel with k2 (0: none).
    pub c2: f64,
}

impl Dimensional {
    /// The same vehicle in other units (exact conversion factors).
    pub fn to_units(&self, units: Units) -> Dimensional {
        let (len, force, mass) = self.units.si_per_unit();
        let (len2, force2, mass2) = units.si_per_unit();
        let (l, f, m) = (len / len2, force / force2, mass / mass2);
        Dimensional {
            units,
            m: self.m * m,
            m_body: self.m_body * m,
            c: self.c * m * l * l,
            c_body: self.c_body * m * l * l,
            k2: self.k2 * f / l,
            h: self.h,
            l: self.l * l,
            r0: self.r0 * l,
            f: self.f * f,
            f_lat: self.f_lat * f,
            w: self.w * f,
            r_wheel: self.r_wheel * l,
            r_rail: self.r_rail * l,
            delta0: self.delta0,
            v0: self.v0 * l,
            // force per speed: force / (length / time)
            c2: self.c2 * f / l,
        }
    }

    /// eps = l / (R - R'), eq. 3.
    pub fn epsilon(&self) -> f64 {
        self.l / (self.r_wheel - self.r_rail)
    }

    /// Effective conicity lambda = R delta0 / (R - R'), eq. 4.
    pub fn lambda(&self) -> f64 {
        self.r_wheel * self.delta0 / (self.r_wheel - self.r_rail)
    }

    /// The non-dimensional groups of docs/MODEL.md §2.
    pub fn nondimensional(&self) -> NonDim {
        let mv2 = self.m * self.v0 * self.v0;
        let ml2 = self.m * self.l * self.l;
        NonDim {
            alpha: self.lambda() * self.l / self.r0,
            rho: self.m_body / self.m,
            sigma: self.c_body / ml2,
            h: self.h,
            j: self.c / ml2,
            mu: 2.0 * self.f * self.l / mv2,
            mu_lat: 2.0 * self.f_lat * self.l / mv2,
            eps2: 2.0 * self.k2 * self.l * self.l / mv2,
            eps2g: self.w * self.epsilon() * self.l / mv2,
            eta: 2.0 * self.c2 * self.l / (self.m * self.v0),
        }
    }
}

/// The paper's non-dimensional groups (docs/MODEL.md §2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonDim {
    /// alpha = lambda l / r0 (conicity group).
    pub alpha: f64,
    /// rho = m'/m.
    pub rho: f64,
    /// sigma = C'/(m l^2).
    pub sigma: f64,
    /// Wheelbase factor h.
    pub h: f64,
    /// j = C/(m l^2).
    pub j: f64,
    /// mu = 2 f l/(m V0^2).
    pub mu: f64,
    /// mu' = 2 f' l/(m V0^2).
    pub mu_lat: f64,
    /// Suspension stiffness eps2 = 2 k2 l^2/(m V0^2).
    pub eps2: f64,
    /// Gravitational stiffness eps2~ = W eps l/(m V0^2).
    pub eps2g: f64,
    /// Viscous suspension damping eta = 2 c2 l/(m V0): K(s) = eps2 + eta s.
    pub eta: f64,
}

/// The two independent three-degree-of-freedom groups (docs/MODEL.md §1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Group {
    /// Eq. 6: wheelsets in phase, body lateral; body inertia rho.
    Lateral,
    /// Eq. 5: wheelsets in antiphase, body yaw; body inertia sigma/h^2.
    Yaw,
}

impl Group {
    pub const ALL: [Group; 2] = [Group::Lateral, Group::Yaw];
    pub fn name(self) -> &'static str {
        match self {
            Group::Lateral => "lateral",
            Group::Yaw => "yaw",
        }
    }
}

/// A complete vehicle: non-dimensional groups, the scales that turn them back into
/// ft/s and Hz, and the analysis settings g and kappa.
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    pub name: String,
    pub nd: NonDim,
    /// Reference speed V0 in m/s.
    pub v0: f64,
    /// Half contact-point spacing l in m (for frequencies in Hz).
    pub l: f64,
    /// Hysteretic loss factor g of the suspension.
    pub g: f64,
    /// Wheelset-inertia factor kappa (1 = full inertia, 0 = the paper's zero inertia).
    pub kappa: f64,
    /// The dimensional parameters, where the vehicle was given by them.
    pub dimensional: Option<Dimensional>,
}

impl Vehicle {
    /// Body-inertia parameter rho_b of a group: rho (lateral) or sigma/h^2 (yaw).
    pub fn rho_b(&self, group: Group) -> f64 {
        match group {
            Group::Lateral => self.nd.rho,
            Group::Yaw => self.nd.sigma / (self.nd.h * self.nd.h),
        }
    }

    /// The 3x3 system of one group at non-dimensional speed v = V/V0.
    pub fn params(&self, group: Group, v: f64) -> Params {
        Params {
            alpha: self.nd.alpha,
            rho_b: self.rho_b(group),
            j: self.nd.j,
            mu: self.nd.mu,
            mu_lat: self.nd.mu_lat,
            eps2: self.nd.eps2,
            eps2g: self.nd.eps2g,
            g: self.g,
            kappa: self.kappa,
            eta: self.nd.eta,
            v,
        }
    }

    /// V0 in ft/s.
    pub fn v0_ft_s(&self) -> f64 {
        self.v0 / FT
    }

    /// Non-dimensional speed v for a speed in ft/s.
    pub fn v_from_ft_s(&self, speed_ft_s: f64) -> f64 {
        speed_ft_s * FT / self.v0
    }

    /// Speed in ft/s for a non-dimensional speed v.
    pub fn speed_ft_s(&self, v: f64) -> f64 {
        v * self.v0 / FT
    }

    /// Speed in m/s for a non-dimensional speed v.
    pub fn speed_m_s(&self, v: f64) -> f64 {
        v * self.v0
    }

    /// Frequency in Hz of a non-dimensional frequency nu: nu V0 / (2 pi l).
    pub fn hz(&self, nu: f64) -> f64 {
        nu * self.v0 / (2.0 * std::f64::consts::PI * self.l)
    }

    /// eps2~/eps2, the ratio the paper calls the stiffness ratio r.
    pub fn stiffness_ratio(&self) -> f64 {
        self.nd.eps2g / self.nd.eps2
    }
}

/// Largest magnitude of a non-dimensional group (and of g, kappa and v): keeps
/// every coefficient of the polynomial, and its roots, well inside the range of
/// f64 (and of f32 on the GPU, where the host recomputes what f32 cannot settle).
pub const GROUP_LIMIT: f64 = 1e9;
/// Smallest value of a group that must be positive.
pub const GROUP_FLOOR: f64 = 1e-9;
pub const GROUP_LIMIT_RULE: &str =
    "must lie within 1e-9..1e9 in magnitude (the range the characteristic polynomial is computed in; check the units)";

/// Checks a vehicle's non-dimensional groups against [`GROUP_LIMIT`] and
/// [`GROUP_FLOOR`]; `context` names the file.
pub fn check_groups(context: &str, nd: &NonDim, g: f64, kappa: f64) -> Result<()> {
    let positive = [
        ("rho", nd.rho),
        ("sigma", nd.sigma),
        ("h", nd.h),
        ("j", nd.j),
        ("mu", nd.mu),
        ("mu_lat", nd.mu_lat),
    ];
    for (name, x) in positive {
        if !(GROUP_FLOOR..=GROUP_LIMIT).contains(&x) {
            return Err(Error::invalid(
                context,
                format!("non-dimensional group {name}"),
                x,
                GROUP_LIMIT_RULE,
            ));
        }
    }
    for (name, x) in [
        ("alpha", nd.alpha),
        ("eps2", nd.eps2),
        ("eps2g", nd.eps2g),
        ("eta", nd.eta),
        ("g", g),
        ("kappa", kappa),
    ] {
        if x.abs() > GROUP_LIMIT || (x != 0.0 && x.abs() < GROUP_FLOOR) {
            return Err(Error::invalid(
                context,
                format!("non-dimensional group {name}"),
                x,
                "must be 0 or lie within 1e-9..1e9 in magnitude (the range the characteristic polynomial is computed in; check the units)",
            ));
        }
    }
    Ok(())
}

/// Parameters of one 3x3 system (one mode group at one speed): the inputs of the
/// characteristic polynomial.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Params {
    pub alpha: f64,
    /// Body-inertia parameter: rho (lateral) or sigma/h^2 (yaw).
    pub rho_b: f64,
    pub j: f64,
    pub mu: f64,
    pub mu_lat: f64,
    pub eps2: f64,
    pub eps2g: f64,
    pub g: f64,
    pub kappa: f64,
    /// Viscous suspension damping group: K(s) = eps2 (1 + i g) + eta s.
    pub eta: f64,
    /// Non-dimensional speed V/V0.
    pub v: f64,
}

/// A parameter that can be swept or mapped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
/// The discriminants are the kernel's parameter codes (`P_SPEED` ...).
pub enum Param {
    /// Non-dimensional speed v = V/V0.
    Speed = 0,
    Eps2 = 1,
    G = 2,
    Kappa = 3,
    Eps2g = 4,
    Alpha = 5,
    /// Viscous damping group eta.
    Eta = 6,
}

impl Param {
    pub fn name(self) -> &'static str {
        match self {
            Param::Speed => "speed",
            Param::Eps2 => "eps2",
            Param::G => "g",
            Param::Kappa => "kappa",
            Param::Eps2g => "epsg",
            Param::Alpha => "alpha",
            Param::Eta => "eta",
        }
    }

    pub fn parse(name: &str) -> Result<Param> {
        Ok(match name {
            "speed" | "v" => Param::Speed,
            "eps2" => Param::Eps2,
            "g" => Param::G,
            "kappa" => Param::Kappa,
            "epsg" | "eps2g" => Param::Eps2g,
            "alpha" => Param::Alpha,
            "eta" => Param::Eta,
            _ => {
                return Err(Error::Request(format!(
                    "unknown parameter `{name}`: expected one of speed, eps2, g, kappa, epsg, alpha, eta"
                )))
            }
        })
    }
}

impl Params {
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::Speed => self.v,
            Param::Eps2 => self.eps2,
            Param::G => self.g,
            Param::Kappa => self.kappa,
            Param::Eps2g => self.eps2g,
            Param::Alpha => self.alpha,
            Param::Eta => self.eta,
        }
    }

    pub fn with(mut self, p: Param, value: f64) -> Params {
        match p {
            Param::Speed => self.v = value,
            Param::Eps2 => self.eps2 = value,
            Param::G => self.g = value,
            Param::Kappa => self.kappa = value,
            Param::Eps2g => self.eps2g = value,
            Param::Alpha => self.alpha = value,
            Param::Eta => self.eta = value,
        }
        self
    }

    /// Checks the rules the polynomial needs: everything finite, v > 0 (the creep
    /// terms mu/v are singular at v = 0), inertias and creep coefficients > 0,
    /// g >= 0, kappa >= 0, eps2 >= 0.
    pub fn validate(&self) -> Result<()> {
        let ctx = "parameters";
        let fields = [
            ("alpha", self.alpha),
            ("rho_b", self.rho_b),
            ("j", self.j),
            ("mu", self.mu),
            ("mu_lat", self.mu_lat),
            ("eps2", self.eps2),
            ("eps2g", self.eps2g),
            ("g", self.g),
            ("kappa", self.kappa),
            ("eta", self.eta),
            ("speed", self.v),
        ];
        for (name, x) in fields {
            if !x.is_finite() {
                return Err(Error::invalid(ctx, name, x, "must be a finite number"));
            }
            if x.abs() > GROUP_LIMIT {
                return Err(Error::invalid(ctx, name, x, GROUP_LIMIT_RULE));
            }
        }
        if self.v <= 0.0 {
            return Err(Error::invalid(
                ctx,
                "speed",
                self.v,
                "must be > 0 (the creep terms mu/v are singular at zero speed)",
            ));
        }
        for (name, x) in [
            ("rho_b", self.rho_b),
            ("j", self.j),
            ("mu", self.mu),
            ("mu_lat", self.mu_lat),
        ] {
            if x <= 0.0 {
                return Err(Error::invalid(ctx, name, x, "must be > 0"));
            }
        }
        for (name, x) in [
            ("eps2", self.eps2),
            ("eps2g", self.eps2g),
            ("g", self.g),
            ("kappa", self.kappa),
            ("eta", self.eta),
        ] {
            if x < 0.0 {
                return Err(Error::invalid(ctx, name, x, "must be >= 0"));
            }
        }
        Ok(())
    }
}
