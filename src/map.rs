//! `huntmap map`'s public names in one place, for the binary and the tests.
//!
//! The mapper is [`crate::tiles`] (a plain request and a progress observer in,
//! tiles of kernel output out, no files), the run layer is [`crate::run`]
//! (outputs, sidecars, parts, merge); this facade re-exports both under the
//! names the binary has always used. The crate's own layers import `tiles` and
//! `run` directly (only the fuzzer and the bench, above everything, still
//! use these names).

pub use crate::run::{
    map_grid, merge, output_files, run_map, sidecar, MapRequest, MapSummary, MAX_PNG_PIXELS,
    PNG_SIZE,
};
pub use crate::tiles::{
    map_tiles, reference_point, to_point, Backend, MapOptions, Precision, Tile, TileRequest,
    TileStats, TILE_POINTS,
};
