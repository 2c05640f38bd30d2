//! huntmap: linear lateral stability ("hunting") of a railway vehicle after
//! Wickens (1965), mapped over parameter space.
//!
//! The mathematics is in `docs/MODEL.md` (in the repository; `docs/GENERAL_MODEL.md`
//! for vehicles of members and elements). The modules, one line each:
//! - [`model`]: parameters, mode groups, non-dimensionalisation;
//! - [`vehicle`]: vehicle files and the built-in vehicle `wickens1965`;
//! - [`characteristic`]: the characteristic polynomial and the 3x3 matrix;
//! - [`roots`]: all roots of the polynomial, f64;
//! - [`modes`]: positive-frequency modes with body/wheelset labels;
//! - [`critical`]: critical values of a swept parameter;
//! - [`closed_form`]: the paper's closed forms (approximations);
//! - [`cpu`]: the stability kernel's CPU twin (scalar and SIMD lanes) and its sign test;
//! - [`gpu`]: the GPU backend running `shaders/stability.wgsl` tile by tile;
//! - [`grid`]: axes, fixed values and grids over one to three parameters;
//! - [`map`]: the mapper, streaming a grid's tiles from a backend to a sink;
//! - [`boundary`]: stability boundaries traced from the tiles and refined in f64;
//! - [`sweep`]: critical values along the single axis of a one-axis map;
//! - [`layers`]: extra per-point layers of a map field (frequency, damping, label);
//! - [`slab`]: `--tile I/N` part files of a split map and `huntmap merge`;
//! - [`output`]: all-or-none output files (temporary name, rename) and `.npy`;
//! - [`render`]: figures drawn to PNG and SVG (axes, rasters, legends, colour bars);
//! - [`figures`]: the paper's figures and the `map --png` picture;
//! - [`locus`]: eigenvalues against speed (`huntmap locus`);
//! - [`locus_figure`]: the picture of a locus;
//! - [`design`]: `huntmap design`, the lowest critical speed over stiffness x damping;
//! - [`report`]: the `huntmap report` tables;
//! - [`general`]: any linear vehicle of wheelsets, bodies, springs and dampers;
//! - [`bench`](mod@bench): throughput measurements behind `huntmap bench`;
//! - [`fuzz`]: the fuzzing harness behind `huntmap fuzz` (and tests/fuzz.rs);
//! - [`error`]: the library's one error type;
//! - [`cli`]: the command line (clap), typed flags converted into the library's types;
//! - [`commands`]: one module per subcommand: checks, runs, writes, and returns a
//!   result whose `Display` is the summary printed on stdout.

pub mod bench;
pub mod boundary;
pub mod characteristic;
pub mod cli;
pub mod closed_form;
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
pub mod kernel;
pub mod layers;
pub mod locus;
pub mod locus_figure;
pub mod map;
pub mod model;
pub mod modes;
pub mod output;
pub mod picture;
pub mod progress;
pub mod regions;
pub mod render;
pub mod report;
pub mod roots;
pub mod run;
pub mod slab;
pub mod sweep;
pub mod text;
pub mod tiles;
pub mod vehicle;

pub use error::{Error, Result};
