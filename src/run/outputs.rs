//! The outputs of a run, fed tile by tile in map order (the sinks: field,
//! regions, boundaries), then written all or none.

use super::request::{MapRequest, MapSummary};
use crate::error::{Error, Result};
use crate::tiles::Tile;

/// The outputs of a run, fed tile by tile in map order.
pub(super) struct Outputs<'a> {
    req: &'a MapRequest,
    writer: Option<crate::output::NpyWriter>,
    raster: Option<crate::regions::RegionRaster>,
    tracer: Option<crate::boundary::Boundaries<'a>>,
    unstable: u64,
}

impl<'a> Outputs<'a> {
    pub(super) fn new(req: &'a MapRequest) -> Result<Outputs<'a>> {
        let grid = &req.grid;
        Ok(Outputs {
            req,
            writer: match &req.field {
                Some(f) => {
                    let mut shape = grid.shape();
                    if !req.layers.is_empty() {
                        shape.push(req.layers.len());
                    }
                    Some(crate::output::NpyWriter::create(f, &shape)?)
                }
                None => None,
            },
            raster: (req.png.is_some() || req.svg.is_some())
                .then(|| crate::regions::RegionRaster::new(grid.nx(), grid.ny())),
            // the picture draws the boundaries too
            tracer: if (req.boundary.is_empty() || grid.axes.len() < 2)
                && req.png.is_none()
                && req.svg.is_none()
            {
                None
            } else {
                let mut b = crate::boundary::Boundaries::new(&req.vehicle, grid, &req.groups)?;
                b.quiet = req.options.quiet;
                Some(b)
            },
            unstable: 0,
        })
    }

    pub(super) fn push(&mut self, tile: &Tile) -> Result<()> {
        let g = tile.max_growth();
        self.unstable += g.iter().filter(|&&x| x > 0.0).count() as u64;
        if let Some(w) = self.writer.as_mut() {
            if self.req.layers.is_empty() {
                w.write(&g)?;
            } else {
                w.write(&crate::layers::tile_layers(
                    tile,
                    &self.req.layers,
                    &self.req.vehicle,
                ))?;
            }
        }
        if let Some(r) = self.raster.as_mut() {
            r.push_tile(tile);
        }
        if let Some(t) = self.tracer.as_mut() {
            t.push_tile(tile)?;
        }
        Ok(())
    }

    pub(super) fn finish(self, summary: &mut MapSummary) -> Result<()> {
        use crate::output::{bytes_file, commit_all, json_file, sidecar_path, AtomicFile};
        let req = self.req;
        summary.unstable_points = self.unstable;
        // every file is written under its temporary name, then all are renamed
        let mut files: Vec<AtomicFile> = Vec::new();
        if let Some(t) = &self.tracer {
            if !req.boundary.is_empty() {
                summary.boundary = Some(t.stats);
            }
            for b in &req.boundary {
                crate::output::check_interrupt()?;
                let mut f = AtomicFile::create(b)?;
                if b.extension().is_some_and(|e| e == "csv") {
                    t.write_csv(&mut f)
                } else {
                    t.write_json(&req.vehicle_source, &mut f)
                }
                .map_err(|e| Error::Io {
                    path: b.display().to_string(),
                    source: e,
                })?;
                files.push(f);
            }
        }
        if req.grid.axes.len() == 1 && !req.boundary.is_empty() {
            summary.criticals = Some(write_axis_criticals(req, &mut files)?);
        }
        if let (Some(w), Some(f)) = (self.writer, &req.field) {
            files.push(w.into_file()?);
            let json = super::sidecar::sidecar(req, summary);
            files.push(json_file(&sidecar_path(f), &json)?);
        }
        if let (Some(r), Some(t)) = (&self.raster, &self.tracer) {
            crate::output::check_interrupt()?;
            let fig = crate::picture::map_figure_in(
                &req.vehicle,
                &req.grid,
                &req.groups,
                r,
                &t.curves,
                req.color,
                super::PNG_SIZE,
                req.speed_unit,
            )?;
            if let Some(p) = &req.png {
                files.push(bytes_file(p, &crate::render::render(&fig)?)?);
            }
            if let Some(p) = &req.svg {
                files.push(bytes_file(p, crate::render::render_svg(&fig)?.as_bytes())?);
            }
        }
        commit_all(files)
    }
}

/// A one-axis grid's `--boundary` outputs: the critical values along the axis
/// (`crate::sweep`), refined in f64, as CSV or JSON by extension.
fn write_axis_criticals(
    req: &MapRequest,
    files: &mut Vec<crate::output::AtomicFile>,
) -> Result<Vec<crate::sweep::AxisCritical>> {
    use crate::sweep::{axis_criticals, to_csv, to_json};
    let crits = axis_criticals(&req.vehicle, &req.grid, &req.groups)?;
    for b in &req.boundary {
        let bytes = if b.extension().is_some_and(|e| e == "csv") {
            to_csv(&req.grid, &crits).into_bytes()
        } else {
            let json = to_json(
                &req.vehicle,
                &req.vehicle_source,
                &req.grid,
                &req.groups,
                &crits,
            );
            serde_json::to_string_pretty(&json)
                .expect("json")
                .into_bytes()
        };
        // committed with the run's other outputs, all or none
        let mut f = crate::output::AtomicFile::create(b)?;
        f.write_all(&bytes)?;
        files.push(f);
    }
    Ok(crits)
}
