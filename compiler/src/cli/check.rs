//! `sotc check`: placeholder until its owner writes it.

use std::process::ExitCode;

/// Arguments of `sotc check`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sotc check`.
pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `sotc check` is not available yet");
    ExitCode::from(2)
}
