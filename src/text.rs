//! The words on pictures: axis titles with units, the text naming a plane's
//! fixed parameters, number formatting. Shared by the map picture
//! (`crate::picture`), the figures and the design chart.
//!
//! The code is `src/figures/labels.rs`, mounted here so that the picture and
//! the figures both read it without importing each other; it stays at that
//! path while another branch edits it (after the merge it can move to
//! `src/labels.rs` and this wrapper go).

use crate::error::Result;
use crate::grid::{Axis, Grid, Quantity};
use crate::model::{Group, Param, Units, Vehicle};
use crate::render::AxisSpec;

#[path = "figures/labels.rs"]
mod labels;

pub use labels::*;
