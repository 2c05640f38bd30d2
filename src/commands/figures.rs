//! `huntmap figures`: every figure of the paper for the built-in vehicle.

use crate::cli::FiguresArgs;
use crate::map::MapOptions;
use crate::{figures, output, vehicle, Result};
use std::fmt;
use std::path::PathBuf;

/// The figures written: each one's PNG and what it shows.
pub struct FiguresOutcome {
    pub written: Vec<(PathBuf, String)>,
    pub seconds: f64,
}

pub fn run(args: FiguresArgs) -> Result<FiguresOutcome> {
    let out = args.out;
    // made for the figures, and removed again if they do not all come out
    let dirs = output::MadeDirs::create(&out, "--out")?;
    let start = std::time::Instant::now();
    let v = vehicle::builtin();
    let opts = MapOptions {
        backend: args.backend.into(),
        quiet: args.quiet,
        ..MapOptions::default()
    };
    // every output checked before the work, all committed or none
    for stem in figures::STEMS {
        for ext in ["png", "svg", "csv"] {
            let p = out.join(format!("{stem}.{ext}"));
            output::check_output_path(&p, "--out")?;
        }
    }
    let all = figures::all_figures(&v, &opts)?;
    let mut files = Vec::new();
    for f in &all {
        output::check_interrupt()?;
        let png = out.join(format!("{}.png", f.stem));
        let csv = out.join(format!("{}.csv", f.stem));
        let svg = out.join(format!("{}.svg", f.stem));
        files.push(output::bytes_file(&png, &f.png)?);
        files.push(output::bytes_file(&svg, f.svg.as_bytes())?);
        files.push(output::bytes_file(&csv, f.csv.as_bytes())?);
    }
    output::commit_all(files)?;
    dirs.keep();
    Ok(FiguresOutcome {
        written: all
            .iter()
            .map(|f| (out.join(format!("{}.png", f.stem)), f.about.to_string()))
            .collect(),
        seconds: start.elapsed().as_secs_f64(),
    })
}

impl fmt::Display for FiguresOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (png, about) in &self.written {
            writeln!(f, "{}: {about}", png.display())?;
        }
        writeln!(f, "all figures in {:.1} s", self.seconds)
    }
}
