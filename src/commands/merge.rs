//! `huntmap merge`: join the part files of a split run.

use crate::cli::MergeArgs;
use crate::map::MapSummary;
use crate::Result;
use std::fmt;

/// The merged run's summary and how many parts it joined.
pub struct MergeOutcome {
    pub parts: usize,
    pub summary: MapSummary,
}

pub fn run(args: MergeArgs) -> Result<MergeOutcome> {
    let summary = crate::map::merge(&args.parts, args.dir.as_deref())?;
    Ok(MergeOutcome {
        parts: args.parts.len(),
        summary,
    })
}

impl fmt::Display for MergeOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = &self.summary;
        writeln!(
            f,
            "merged {} parts: {} points; {} point(s) recomputed with the f64 reference; {} GPU tile(s) re-run on the CPU",
            self.parts, s.points, s.recomputed_points, s.gpu_tiles_failed
        )?;
        if let Some(b) = &s.boundary {
            writeln!(
                f,
                "boundaries: {} vertices refined ({} by Newton on D, {} by bisection), {} sign changes dropped",
                b.vertices, b.newton, b.fallback, b.dropped
            )?;
        }
        if let Some(c) = &s.criticals {
            writeln!(
                f,
                "critical values along the axis (refined in f64): {} found",
                c.len()
            )?;
        }
        Ok(())
    }
}
