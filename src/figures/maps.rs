//! A two-axis map computed for a figure: its regions raster and boundaries.

use super::*;

/// A computed map: raster, boundaries, stats.
pub struct MapData {
    pub raster: RegionRaster,
    pub curves: Vec<Curve>,
    pub csv: String,
}

/// Maps a two-axis grid on the CPU and traces its boundaries.
pub fn compute_map(
    vehicle: &Vehicle,
    grid: &Grid,
    groups: &[Group],
    opts: &MapOptions,
) -> Result<MapData> {
    let mut raster = RegionRaster::new(grid.nx(), grid.ny());
    raster.massless_wheelsets = massless_wheelsets(vehicle, grid);
    let mut b = Boundaries::new(vehicle, grid, groups)?;
    let req = TileRequest {
        vehicle,
        grid,
        groups,
        options: opts,
    };
    map_tiles(&req, &mut TileBar::new(opts.quiet), |t| {
        raster.push_tile(t);
        b.push_tile(t)
    })?;
    Ok(MapData {
        raster,
        curves: b.curves.clone(),
        csv: b.to_csv(),
    })
}

/// Points of a curve in user units.
pub(crate) fn points(c: &Curve) -> Vec<(f64, f64)> {
    c.vertices.iter().map(|v| (v.x, v.y)).collect()
}
