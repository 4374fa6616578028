//! `sotc sim`: placeholder until its owner writes it.

use std::process::ExitCode;

/// Arguments of `sotc sim`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sotc sim`.
pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `sotc sim` is not available yet");
    ExitCode::from(2)
}
