//! `huntmap fuzz`: fuzzing campaigns. Each target's line is printed as its
//! campaign ends (a campaign may run for hours); the outcome is the total.

use crate::cli::FuzzArgs;
use crate::fuzz::{campaign, Stats, Target};
use crate::{output, Error, Result};
use std::fmt;

/// The cases of every campaign, all without a failure.
pub struct FuzzOutcome {
    pub total: u64,
}

/// One finished campaign, as its line of the summary.
pub struct CampaignLine {
    pub target: Target,
    pub stats: Stats,
    pub seconds: f64,
}

pub fn run(args: FuzzArgs) -> Result<FuzzOutcome> {
    // the harness reports panics itself
    std::panic::set_hook(Box::new(|_| {}));
    // its scratch directories and child processes are ended and removed by the
    // campaign itself: a signal stops it at its next case
    let _hold = output::Hold::new();
    let mut total = 0;
    for target in args.target.targets() {
        let start = std::time::Instant::now();
        output::check_interrupt()?;
        let stats = campaign(target, args.cases, args.seed).map_err(|f| {
            Error::Numerical(format!(
                "fuzz target {} case {} (seed {}): {}; input: {}",
                f.target.name(),
                f.case,
                args.seed,
                f.what,
                f.input
            ))
        })?;
        total += stats.cases;
        let line = CampaignLine {
            target,
            stats,
            seconds: start.elapsed().as_secs_f64(),
        };
        print!("{line}");
    }
    output::check_interrupt()?;
    Ok(FuzzOutcome { total })
}

impl fmt::Display for CampaignLine {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (t, s) = (self.target, &self.stats);
        if t == Target::Signal {
            writeln!(
                f,
                "{:<13} {:>9} cases without a failure ({} stopped by the signal with exit 130 and no output, {} of them before the handler was installed; {} finished first with exit 0 and every output complete) in {:.1} s; slowest case {:.3} s, slowest stop {:.3} s after the signal",
                t.name(),
                s.cases,
                s.accepted,
                s.before_handler,
                s.refused,
                self.seconds,
                s.slowest,
                s.slowest_stop
            )?;
            if !s.slowest_stop_case.is_empty() {
                writeln!(f, "slowest stop: {}", s.slowest_stop_case)?;
            }
            return Ok(());
        }
        // `part`: the cases of a vehicle of members and elements among them,
        // counted the same way
        let general = if t == Target::Part {
            format!(
                "; of them, parts of a vehicle of members and elements: {} accepted, {} refused with an error",
                s.general_accepted, s.general_refused
            )
        } else {
            String::new()
        };
        writeln!(
            f,
            "{:<13} {:>9} cases without a failure ({} accepted, {} refused with an error{general}) in {:.1} s; slowest case {:.3} s",
            t.name(),
            s.cases,
            s.accepted,
            s.refused,
            self.seconds,
            s.slowest
        )
    }
}

impl fmt::Display for FuzzOutcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{} cases in all without a failure", self.total)
    }
}
