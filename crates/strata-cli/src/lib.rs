//! The `strata` command line: [`run`] parses the arguments, calls the library stages in order
//! and writes files; `main` only maps the result to an exit status. Integration tests call
//! [`run`] directly.
#![deny(rustdoc::broken_intra_doc_links)]

pub mod args;
mod commands;
mod pictures;
mod pipeline_cmd;
mod progress_ui;

use std::ffi::OsString;

use clap::Parser;

pub use args::Cli;

/// What a successful command reports back: the exit status to use (0, or 1 for `check` of an
/// invalid mesh and `info` of a surface that is not ready to mesh).
#[derive(Copy, Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// Everything fine.
    Ok,
    /// The command ran, and its verdict is negative (e.g. `check` found an invalid mesh).
    Invalid,
}

/// Runs the CLI on `args` (the first item is the program name), printing to stdout/stderr.
pub fn run<I, T>(args: I) -> anyhow::Result<Outcome>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = match Cli::try_parse_from(args) {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are successes; usage errors are failures.
            let ok = matches!(e.kind(), clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion);
            e.print().ok();
            return if ok { Ok(Outcome::Ok) } else { Err(anyhow::anyhow!("invalid arguments")) };
        }
    };
    commands::dispatch(cli)
}

/// Runs the CLI on the process arguments and returns the exit status: 0 success, 1 negative
/// verdict, 2 error (with one message on stderr).
pub fn main_exit_code() -> i32 {
    match run(std::env::args_os()) {
        Ok(Outcome::Ok) => 0,
        Ok(Outcome::Invalid) => 1,
        Err(e) => {
            if e.to_string() != "invalid arguments" {
                eprintln!("strata: error: {e:#}");
            }
            2
        }
    }
}
