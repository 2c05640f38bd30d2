//! `huntmap merge`: join the part files of a split run.

use crate::cli::MergeArgs;
use crate::general::commands::GeneralMapOutcome;
use crate::map::MapSummary;
use crate::Result;
use std::fmt;

/// The merged run's summary and how many parts it joined.
pub struct MergeOutcome {
    pub parts: usize,
    pub summary: MapSummary,
    /// The merged map of a vehicle of members and elements (then `summary`
    /// holds its counts only, and this prints).
    pub general: Option<Box<GeneralMapOutcome>>,
}

/// Merges the parts of a split run of either model: the parts' format says which.
pub fn run(args: MergeArgs) -> Result<MergeOutcome> {
    // named by its own flag (it was "--field DIR/f.npy: directory DIR does
    // not exist", a flag merge does not have)
    if let Some(dir) = &args.dir {
        if !dir.is_dir() {
            return Err(crate::Error::Request(format!(
                "--dir {}: {}",
                dir.display(),
                if dir.exists() {
                    "is not a directory"
                } else {
                    "does not exist (merge writes into an existing directory)"
                }
            )));
        }
    }
    let opened = crate::slab::open_headers(&args.parts)?;
    if opened.format == crate::slab::GENERAL_FORMAT {
        let out =
            crate::general::commands::merge_general(opened, &args.parts, args.dir.as_deref())?;
        let s = &out.summary;
        return Ok(MergeOutcome {
            parts: args.parts.len(),
            summary: MapSummary {
                backend: s.backend.clone(),
                points: s.points as u64,
                recomputed_points: s.recomputed as u64,
                unstable_points: s.unstable as u64,
                seconds: s.seconds,
                ..Default::default()
            },
            general: Some(Box::new(out)),
        });
    }
    let summary = crate::run::merge_opened(opened, &args.parts, args.dir.as_deref())?;
    Ok(MergeOutcome {
        parts: args.parts.len(),
        summary,
        general: None,
    })
}

impl fmt::Display for MergeOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if let Some(g) = &self.general {
            return f.write_str(&g.text);
        }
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
