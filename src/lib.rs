//! huntmap: linear lateral stability ("hunting") of a railway vehicle after
//! Wickens (1965), mapped over parameter space.
//!
//! The mathematics is in `docs/MODEL.md` (in the repository). One module per
//! mathematical object:
//! - [`model`]: parameters, mode groups, non-dimensionalisation;
//! - [`vehicle`]: vehicle files and the built-in vehicle `wickens1965`;
//! - [`characteristic`]: the characteristic polynomial and the 3x3 matrix;
//! - [`roots`]: all roots of the polynomial, f64;
//! - [`modes`]: positive-frequency modes with body/wheelset labels;
//! - [`critical`]: critical values of a swept parameter;
//! - [`closed_form`]: the paper's closed forms (approximations);
//! - [`report`]: the `huntmap report` tables;
//! - [`general`]: any linear vehicle of wheelsets, bodies, springs and dampers;
//! - [`bench`]: throughput measurements behind `huntmap bench`;
//! - [`cli`]: the command line (clap), typed flags converted into the library's types;
//! - [`commands`]: one module per subcommand: checks, runs, writes, and returns a
//!   result whose `Display` is the summary printed on stdout.

pub mod bench;
pub mod boundary;
pub mod characteristic;
pub mod closed_form;
pub mod cli;
pub mod commands;
pub mod cpu;
pub mod critical;
pub mod design;
pub mod error;
pub mod figures;
pub mod fuzz;
pub mod general;
pub mod gpu;
pub mod grid;
pub mod layers;
pub mod locus;
pub mod locus_figure;
pub mod map;
pub mod model;
pub mod modes;
pub mod output;
pub mod render;
pub mod report;
pub mod roots;
pub mod slab;
pub mod sweep;
pub mod vehicle;

pub use error::{Error, Result};
