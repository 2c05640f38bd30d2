//! Any linear rail vehicle of wheelsets, bodies, springs and dampers, assembled from
//! a file (issue #13; docs/GENERAL_MODEL.md):
//! - [`file`]: the vehicle file of members and elements;
//! - [`assemble`]: M q'' + C(V) q' + K(V) q = 0 and the first-order state matrix;
//! - [`eigen`]: every eigenvalue in f64 (balanced Schur, residual-checked);
//! - [`analysis`]: physical modes, critical speeds and mode shapes;
//! - [`report`]: `huntmap report` for such vehicles;
//! - [`locus`]: `huntmap locus`, the eigenvalues against speed;
//! - [`map`]: `huntmap map` over speed and any member or element property (CPU f64);
//! - [`boundary`], [`picture`], [`design`], [`commands`]: refined boundaries and
//!   critical values, map pictures, design charts, and the command logic of `map`
//!   and `design` for these vehicles.

pub mod analysis;
pub mod assemble;
pub mod bench;
pub mod boundary;
pub mod commands;
pub mod design;
pub mod eigen;
pub mod file;
pub mod gpu;
pub mod kernel;
pub mod locus;
pub mod map;
pub mod picture;
pub mod report;
pub mod sign;

pub use file::{is_general, GeneralVehicle};

/// Complex numbers of the eigenvalues.
pub type C64 = nalgebra::Complex<f64>;

/// The built-in vehicles of members and elements: (name, file text). The table
/// lives in [`crate::vehicle`], beside the 3 x 3 model's, so that a near-miss of
/// any built-in name is answered there.
pub const BUILTINS: &[(&str, &str)] = crate::vehicle::MEMBER_BUILTINS;

/// A built-in vehicle of members by name.
pub fn builtin(name: &str) -> Option<crate::Result<GeneralVehicle>> {
    BUILTINS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(n, text)| file::parse(text, &format!("built-in vehicle {n}")))
}

/// The vehicle of members that `path_or_name` names, or `None` where it is a vehicle
/// of the 3 x 3 model (`wickens1965` or a file without `[[wheelset]]`).
pub fn load(path_or_name: &str) -> crate::Result<Option<GeneralVehicle>> {
    if let Some(v) = builtin(path_or_name) {
        return v.map(Some);
    }
    if path_or_name == crate::vehicle::BUILTIN {
        return Ok(None);
    }
    match crate::vehicle::read_text(path_or_name) {
        Ok(text) if is_general(&text) => {
            file::parse(&text, &format!("vehicle file {path_or_name}")).map(Some)
        }
        // the 3 x 3 loader reports its own errors, unreadable files included
        _ => Ok(None),
    }
}
