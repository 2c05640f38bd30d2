//! `huntmap map`'s public names in one place, for the binary and the tests.
//!
//! Nothing inside the crate imports this module: the mapper is
//! [`crate::tiles`] (a plain request and a progress observer in, tiles of
//! kernel output out, no files), the run layer is [`crate::run`] (outputs,
//! sidecars, parts, merge). This facade re-exports both.

pub use crate::run::{
    map_grid, merge, output_files, run_map, sidecar, MapRequest, MapSummary, MAX_PNG_PIXELS,
    PNG_SIZE,
};
pub use crate::tiles::{
    map_tiles, reference_point, to_point, Backend, MapOptions, Precision, Tile, TileRequest,
    TileStats, TILE_POINTS,
};
