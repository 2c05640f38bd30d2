//! What a run is asked ([`MapRequest`]) and what it did ([`MapSummary`]).

use crate::grid::Grid;
use crate::model::{Group, Vehicle};
use crate::tiles::{MapOptions, TileStats};

/// Everything `huntmap map` needs.
#[derive(Debug, Clone)]
pub struct MapRequest {
    pub vehicle: Vehicle,
    /// Where the vehicle came from (a path or the built-in name), for the sidecar.
    pub vehicle_source: String,
    pub grid: Grid,
    pub groups: Vec<Group>,
    pub options: MapOptions,
    pub field: Option<std::path::PathBuf>,
    pub png: Option<std::path::PathBuf>,
    /// Colouring of the PNG.
    pub color: crate::regions::ColorMode,
    /// The same picture as SVG.
    pub svg: Option<std::path::PathBuf>,
    /// Unit of speed axes on the picture.
    pub speed_unit: crate::picture::SpeedUnit,
    /// Boundary exports, `.csv` or `.json` by extension.
    pub boundary: Vec<std::path::PathBuf>,
    /// Compute only slab I of N (1-based) and write it as a part file.
    pub slab: Option<(usize, usize)>,
    /// Layers of the field (`--layers`, a last numpy axis); empty: the largest
    /// growth rate alone, shape as the grid.
    pub layers: Vec<crate::layers::Layer>,
}

/// What a run did: the mapper's counts and what its sinks found.
#[derive(Debug, Clone, Default)]
pub struct MapSummary {
    /// e.g. "cpu-f64" or "gpu-f32 (llvmpipe ...)".
    pub backend: String,
    pub points: u64,
    /// Points this run computed (all of them, or its slab's).
    pub points_computed: u64,
    pub tiles: usize,
    /// Points whose kernel roots failed their checks and were recomputed with the
    /// f64 reference.
    pub recomputed_points: u64,
    /// GPU tiles that failed and were re-run on the CPU.
    pub gpu_tiles_failed: usize,
    /// Points where the largest growth rate over the groups is positive.
    pub unstable_points: u64,
    /// Boundary refinement counts, where boundaries were asked for.
    pub boundary: Option<crate::boundary::BoundaryStats>,
    /// The critical values along a one-axis grid, where boundaries were asked for.
    pub criticals: Option<Vec<crate::sweep::AxisCritical>>,
    pub notices: Vec<String>,
    /// Wall time of the whole run.
    pub seconds: f64,
    /// Wall time spent evaluating tiles (no device set-up, no output).
    pub compute_seconds: f64,
}

impl From<TileStats> for MapSummary {
    fn from(t: TileStats) -> MapSummary {
        MapSummary {
            backend: t.backend,
            points: t.points,
            points_computed: t.points_computed,
            tiles: t.tiles,
            recomputed_points: t.recomputed_points,
            gpu_tiles_failed: t.gpu_tiles_failed,
            notices: t.notices,
            seconds: t.seconds,
            compute_seconds: t.compute_seconds,
            ..Default::default()
        }
    }
}
