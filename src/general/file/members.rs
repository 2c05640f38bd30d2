//! What a vehicle file of members and elements describes: wheelsets and bodies
//! (members) with their contacts, and the springs and dampers (elements) between
//! them or to the track.

use crate::model::Units;

/// The other end of an element fixed to the ground.
pub const TRACK: &str = "track";

/// Wheel-rail contact of one wheelset (both contacts together where said).
#[derive(Debug, Clone, PartialEq)]
pub struct Contact {
    /// Rolling radius r0 in the central position.
    pub rolling_radius: f64,
    /// l0: half the distance between the two contact points.
    pub half_gauge: f64,
    /// Effective conicity lambda (given, or R delta0 / (R - R_rail), eq. 4).
    pub conicity: f64,
    /// Longitudinal creep coefficient of one contact (the paper's f).
    pub f11: f64,
    /// Lateral creep coefficient of one contact (the paper's f').
    pub f22: f64,
    /// Gravitational stiffness of the wheelset (given, or W eps / l0 = W / (R - R_rail)).
    pub gravitational_stiffness: f64,
}

/// A wheelset or a body (car body, bogie frame): lateral y and yaw psi.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    pub name: String,
    /// Position of the reference point along the vehicle, forward positive.
    pub x: f64,
    /// Mass; 0 makes the lateral coordinate first-order.
    pub mass: f64,
    /// Yaw moment of inertia about the reference point; 0 makes yaw first-order.
    pub yaw_inertia: f64,
    /// `Some` for a wheelset.
    pub contact: Option<Contact>,
}

/// What an element acts on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Lateral displacement of the attachment point, y + (x_at - x_member) psi.
    Lateral,
    /// Longitudinal displacement of the attachment point, -y_at psi.
    Longitudinal,
    /// Yaw angle difference.
    Yaw,
}

impl Direction {
    pub fn name(self) -> &'static str {
        match self {
            Direction::Lateral => "lateral",
            Direction::Longitudinal => "longitudinal",
            Direction::Yaw => "yaw",
        }
    }
}

/// Spring (stiffness, possibly hysteretic) or viscous damper.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElementKind {
    Spring,
    Damper,
}

impl ElementKind {
    pub fn name(self) -> &'static str {
        match self {
            ElementKind::Spring => "spring",
            ElementKind::Damper => "damper",
        }
    }
}

/// One suspension element (or a mirrored pair).
#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    pub name: String,
    pub kind: ElementKind,
    /// Index of the first member in [`GeneralVehicle::members`].
    pub a: usize,
    /// Index of the second member; `None` for the track.
    pub b: Option<usize>,
    pub direction: Direction,
    /// Attachment point (x, y) in vehicle coordinates (unused for yaw elements).
    pub at: (f64, f64),
    /// A second element at (x, -y).
    pub mirrored: bool,
    /// Stiffness (force/length, moment/rad for yaw) or damping (force s/length,
    /// moment s/rad for yaw) of one element.
    pub value: f64,
    /// Hysteretic loss factor g of a spring: stiffness value (1 + i g) at positive frequency.
    pub loss_factor: f64,
}

/// A vehicle of members and elements.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralVehicle {
    pub name: String,
    pub description: String,
    pub units: Units,
    pub members: Vec<Member>,
    pub elements: Vec<Element>,
}

impl GeneralVehicle {
    /// Degrees of freedom: lateral and yaw of every member.
    pub fn dof(&self) -> usize {
        2 * self.members.len()
    }
    /// Any spring with a loss factor (a complex stiffness matrix).
    pub fn hysteretic(&self) -> bool {
        self.elements.iter().any(|e| e.loss_factor != 0.0)
    }
}
