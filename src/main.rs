//! The `huntmap` binary: parse the command line, dispatch to the command, print
//! its outcome, map errors to exit codes. Everything else is in the library:
//! the flags in `huntmap::cli`, each command in `huntmap::commands::<name>`.
//!
//! Exit codes: 0 done; 1 bad input or a failed run (one line on stderr); 130
//! interrupted by SIGINT, SIGTERM or SIGHUP (no output left); 141 stdout closed
//! (`huntmap ... | head`); 2 a command line clap cannot read (its usage message).
//! Another failed write to stdout (a full disk, `> /dev/full`) is an error (1)
//! naming stdout.

use huntmap::cli::{invalid_value_line, Cli, Command};
use huntmap::commands::{self, Outcome};
use huntmap::{Error, Result};
use std::process::ExitCode;
use std::sync::Mutex;

/// The message of a failed print to stdout, kept by the panic hook.
static STDOUT_FAILURE: Mutex<Option<String>> = Mutex::new(None);

fn main() -> ExitCode {
    // SIGPIPE stays ignored (Rust's default), so a closed stderr never kills a
    // run that holds temporaries: library diagnostics ignore the write's error
    // (huntmap::output::note). A closed stdout (huntmap ... | head) still ends
    // the process quietly: println!'s panic unwinds (removing temporaries) and
    // is silenced here.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map_or("", |s| s.as_str());
        match msg.strip_prefix("failed printing to stdout: ") {
            Some(why) => {
                if let Ok(mut m) = STDOUT_FAILURE.lock() {
                    *m = Some(why.to_string());
                }
            }
            None => default_hook(info),
        }
    }));
    let cli = match <Cli as clap::Parser>::try_parse() {
        Ok(cli) => cli,
        // a value outside an enumerated flag's values: one line and exit 1, as
        // for any other bad value; help, version and usage errors as clap has them
        Err(e) => match invalid_value_line(&e) {
            Some(line) => return fail(&Error::Request(line)),
            None => e.exit(),
        },
    };
    huntmap::gpu::set_verbose(cli.verbose);
    huntmap::output::install_interrupt_handler();
    let run_and_print = || -> Result<()> {
        print!("{}", run(cli.command)?);
        Ok(())
    };
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(run_and_print)) {
        Ok(Ok(())) => ExitCode::SUCCESS,
        Ok(Err(e)) => fail(&e),
        Err(_) => {
            // a closed pipe (`huntmap ... | head`) ends the run quietly; any
            // other failed write to stdout is an error
            let why = STDOUT_FAILURE.lock().ok().and_then(|m| m.clone());
            match why {
                Some(why) if !why.contains("Broken pipe") => {
                    huntmap::output::note(&format!("huntmap: error: stdout: {why}"));
                    ExitCode::FAILURE
                }
                _ => ExitCode::from(141),
            }
        }
    }
}

/// Runs one command; its outcome's `Display` is what it prints.
fn run(command: Command) -> Result<Outcome> {
    if let Some(list) = commands::vehicle_list(&command) {
        return Ok(list);
    }
    Ok(match command {
        Command::Report(args) => Outcome::Report(commands::report::run(args)?),
        Command::Map(args) => Outcome::Map(commands::map::run(args)?),
        Command::Locus(args) => Outcome::Locus(commands::locus::run(args)?),
        Command::Figures(args) => Outcome::Figures(commands::figures::run(args)?),
        Command::Design(args) => commands::design::run_any(args)?,
        Command::Merge(args) => Outcome::Merge(commands::merge::run(args)?),
        Command::Fuzz(args) => Outcome::Fuzz(commands::fuzz::run(args)?),
        Command::Bench(args) => Outcome::Bench(commands::bench::run(args)?),
    })
}

/// One line on stderr and the exit code of the error: 130 for an interruption,
/// 1 for anything else.
fn fail(e: &Error) -> ExitCode {
    if let Error::Interrupted = e {
        huntmap::output::note(&format!("huntmap: {e}"));
        return ExitCode::from(130);
    }
    huntmap::output::note(&format!("huntmap: error: {e}"));
    ExitCode::FAILURE
}
