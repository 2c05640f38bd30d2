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
    /// The unit speeds are given in: ft/s or m/s.
    pub fn speed_unit(self) -> &'static str {
        match self {
            Units::Imperial => "ft/s",
            Units::Si => "m/s",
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
/// [`GROUP_FLOOR`]; `context` names the file, `field` the field an error names
/// for a group (`nondimensional.rho`, or where the file gives [dimensional]
/// values the group with what it is computed from).
pub fn check_groups(
    context: &str,
    nd: &NonDim,
    g: f64,
    kappa: f64,
    field: impl Fn(&str) -> String,
) -> Result<()> {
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
            return Err(Error::invalid(context, field(name), x, GROUP_LIMIT_RULE));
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
                field(name),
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

/// How a user value of a [`Quantity`] is checked, besides being finite.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Rule {
    /// Must be > 0; the text says why (after "NAME must be > 0 (").
    Positive(&'static str),
    /// Must be >= 0.
    NonNegative,
    /// Any finite value (alpha may be negative).
    Any,
}

/// One row of the parameter registry: a model parameter the kernel can sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParamSpec {
    pub param: Param,
    /// The kernel's parameter code: `P_*` in src/cpu/stability.rs and
    /// shaders/stability.wgsl, and `Param as u32`.
    pub code: u32,
    /// Name in messages and [`Param::parse`].
    pub name: &'static str,
    /// Other names [`Param::parse`] accepts.
    pub aliases: &'static [&'static str],
    /// The field it sets in [`Params`], the kernel's `Point` (CPU and WGSL) and the
    /// GPU parameter block (`GpuParams` in src/gpu.rs, WGSL `Params`).
    pub field: &'static str,
    /// Name of its code constant (`P_SPEED`), in Rust and WGSL.
    pub constant: &'static str,
    /// Symbol in figure text (`ε₂`).
    pub symbol: &'static str,
    /// Listed in the figures' fixed-parameter text ("g = 0.5, κ = 1, ...").
    pub in_fixed_text: bool,
}

/// One row of the quantity registry: what an axis or `--fixed` value can name, in
/// the user's units, and the model parameter it sets.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct QuantitySpec {
    pub quantity: Quantity,
    /// The CLI name (`NAME:START:END:COUNT`, `NAME=VALUE`), also in sidecars.
    pub name: &'static str,
    /// Other names the CLI accepts.
    pub aliases: &'static [&'static str],
    /// The model parameter it sets.
    pub param: Param,
    /// Unit as the user gives it: (imperial, si); "-" when non-dimensional.
    pub unit: (&'static str, &'static str),
    pub rule: Rule,
    /// Axis title in figures, without the unit.
    pub title: &'static str,
}

/// The registry: one macro call below declares [`Param`], [`Quantity`], their
/// tables [`PARAMS`] and [`QUANTITIES`], the kernel codes ([`codes`], re-exported as
/// `cpu::stability::P_*`), [`Params::get`]/[`Params::with`] and the kernel point's
/// `field_mut` (behind `Point::set`). Adding a swept parameter is a row in
/// `params` (and one in `quantities`), plus, where it is a new field, the field in
/// [`Params`]/`Point`/`GpuParams`, and the shader's constant and `set_param` case
/// (tests/registry.rs parses the shader with naga and checks it against this table).
macro_rules! registry {
    (
        params: [$(
            $(#[$pmeta:meta])*
            $P:ident = $code:literal {
                field: $field:ident,
                name: $name:literal,
                aliases: [$($alias:literal),*],
                constant: $cst:ident,
                symbol: $sym:literal,
                fixed_text: $ft:literal $(,)?
            }
        ),* $(,)?]
        quantities: [$(
            $(#[$qmeta:meta])*
            $Q:ident {
                param: $QP:ident,
                name: $qname:literal,
                aliases: [$($qalias:literal),*],
                unit: ($ui:literal, $us:literal),
                rule: $rule:expr,
                title: $title:literal $(,)?
            }
        ),* $(,)?]
    ) => {
        /// A parameter that can be swept or mapped.
        /// The discriminants are the kernel's parameter codes (`P_SPEED` ...).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Param {
            $($(#[$pmeta])* $P = $code,)*
        }

        /// Every swept parameter, in code order.
        pub const PARAMS: &[ParamSpec] = &[$(ParamSpec {
            param: Param::$P,
            code: $code,
            name: $name,
            aliases: &[$($alias),*],
            field: stringify!($field),
            constant: stringify!($cst),
            symbol: $sym,
            in_fixed_text: $ft,
        },)*];

        /// The kernel's parameter codes (`P_NONE`: this axis is absent).
        pub mod codes {
            $(pub const $cst: u32 = $code;)*
            /// "This axis is absent" (a one-axis grid has no y).
            pub const P_NONE: u32 = 255;
        }

        impl Params {
            pub fn get(&self, p: Param) -> f64 {
                match p {
                    $(Param::$P => self.$field,)*
                }
            }

            pub fn with(mut self, p: Param, value: f64) -> Params {
                match p {
                    $(Param::$P => self.$field = value,)*
                }
                self
            }
        }

        impl<T> crate::kernel::Point<T> {
            /// The field that kernel parameter `code` sets; `None` for `P_NONE` and
            /// unknown codes.
            pub fn field_mut(&mut self, code: u32) -> Option<&mut T> {
                match code {
                    $($code => Some(&mut self.$field),)*
                    _ => None,
                }
            }
        }

        /// A quantity an axis or a fixed value can set, in the user's units.
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        pub enum Quantity {
            $($(#[$qmeta])* $Q,)*
        }

        /// Every quantity, in the order the CLI lists them.
        pub const QUANTITIES: &[QuantitySpec] = &[$(QuantitySpec {
            quantity: Quantity::$Q,
            name: $qname,
            aliases: &[$($qalias),*],
            param: Param::$QP,
            unit: ($ui, $us),
            rule: $rule,
            title: $title,
        },)*];

        /// The CLI names of the quantities, in [`QUANTITIES`] order.
        pub const QUANTITY_NAMES: &[&str] = &[$($qname,)*];
    };
}

registry! {
    params: [
        /// Non-dimensional speed v = V/V0.
        Speed = 0 { field: v, name: "speed", aliases: ["v"], constant: P_SPEED, symbol: "v", fixed_text: true },
        Eps2 = 1 { field: eps2, name: "eps2", aliases: [], constant: P_EPS2, symbol: "ε₂", fixed_text: true },
        G = 2 { field: g, name: "g", aliases: [], constant: P_G, symbol: "g", fixed_text: true },
        Kappa = 3 { field: kappa, name: "kappa", aliases: [], constant: P_KAPPA, symbol: "κ", fixed_text: true },
        Eps2g = 4 { field: eps2g, name: "epsg", aliases: ["eps2g"], constant: P_EPS2G, symbol: "ε₂~", fixed_text: true },
        Alpha = 5 { field: alpha, name: "alpha", aliases: [], constant: P_ALPHA, symbol: "α", fixed_text: true },
        /// Viscous damping group eta.
        // not in the figures' fixed text: it was added after them (the text of the
        // existing figures stays as it is)
        Eta = 6 { field: eta, name: "eta", aliases: [], constant: P_ETA, symbol: "η", fixed_text: false },
    ]
    quantities: [
        /// Speed V, ft/s (imperial) or m/s (si).
        Speed {
            param: Speed, name: "speed", aliases: [], unit: ("ft/s", "m/s"),
            rule: Rule::Positive("the creep terms mu/v are singular at zero speed"),
            title: "speed V",
        },
        /// Non-dimensional suspension stiffness eps2.
        Eps2 {
            param: Eps2, name: "eps2", aliases: [], unit: ("-", "-"),
            rule: Rule::NonNegative, title: "suspension stiffness ε₂",
        },
        /// Dimensional suspension stiffness per side k2, lbf/ft or N/m.
        K2 {
            param: Eps2, name: "k2", aliases: [], unit: ("lbf/ft", "N/m"),
            rule: Rule::NonNegative, title: "lateral stiffness per side k₂",
        },
        /// Hysteretic loss factor g.
        G {
            param: G, name: "g", aliases: [], unit: ("-", "-"),
            rule: Rule::NonNegative, title: "loss factor g",
        },
        /// Wheelset-inertia factor kappa.
        Kappa {
            param: Kappa, name: "kappa", aliases: [], unit: ("-", "-"),
            rule: Rule::NonNegative, title: "wheelset-inertia factor κ",
        },
        /// Gravitational stiffness eps2~.
        Epsg {
            param: Eps2g, name: "epsg", aliases: ["eps2g"], unit: ("-", "-"),
            rule: Rule::NonNegative, title: "gravitational stiffness ε₂~",
        },
        /// Conicity group alpha.
        Alpha {
            param: Alpha, name: "alpha", aliases: [], unit: ("-", "-"),
            rule: Rule::Any, title: "conicity group α = λ l/r₀",
        },
        /// Non-dimensional viscous damping eta = 2 c2 l/(m V0).
        Eta {
            param: Eta, name: "eta", aliases: [], unit: ("-", "-"),
            rule: Rule::NonNegative, title: "viscous damping η",
        },
        /// Dimensional viscous damper per side c2, lbf s/ft or N s/m.
        C2 {
            param: Eta, name: "c2", aliases: [], unit: ("lbf s/ft", "N s/m"),
            rule: Rule::NonNegative, title: "lateral damper per side c₂",
        },
    ]
}

impl Param {
    /// This parameter's registry row.
    pub fn spec(self) -> &'static ParamSpec {
        PARAMS
            .iter()
            .find(|s| s.param == self)
            .expect("every Param has a registry row")
    }

    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The kernel's parameter code (`P_*`).
    pub fn code(self) -> u32 {
        self.spec().code
    }

    pub fn parse(name: &str) -> Result<Param> {
        PARAMS
            .iter()
            .find(|s| s.name == name || s.aliases.contains(&name))
            .map(|s| s.param)
            .ok_or_else(|| {
                let names: Vec<&str> = PARAMS.iter().map(|s| s.name).collect();
                Error::UnknownName {
                    kind: "parameter",
                    name: name.to_string(),
                    suggestion: None,
                    message: format!(
                        "unknown parameter `{name}`: expected one of {}",
                        names.join(", ")
                    ),
                }
            })
    }
}

impl Quantity {
    /// This quantity's registry row.
    pub fn spec(self) -> &'static QuantitySpec {
        QUANTITIES
            .iter()
            .find(|s| s.quantity == self)
            .expect("every Quantity has a registry row")
    }

    /// The quantity of a CLI name or alias (exact match; `grid::Quantity::parse`
    /// adds the hints for near misses).
    pub fn lookup(name: &str) -> Option<Quantity> {
        QUANTITIES
            .iter()
            .find(|s| s.name == name || s.aliases.contains(&name))
            .map(|s| s.quantity)
    }

    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The model parameter this quantity sets.
    pub fn param(self) -> Param {
        self.spec().param
    }

    /// Unit of the quantity as the user gives it ("-" when non-dimensional).
    pub fn unit(self, units: Units) -> &'static str {
        let (imperial, si) = self.spec().unit;
        match units {
            Units::Imperial => imperial,
            Units::Si => si,
        }
    }

    /// Axis title in figures, without the unit.
    pub fn title(self) -> &'static str {
        self.spec().title
    }
}

impl Params {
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
