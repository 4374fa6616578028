//! `sotc explain`: placeholder until its owner writes it.

use std::process::ExitCode;

/// Arguments of `sotc explain`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sotc explain`.
pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `sotc explain` is not available yet");
    ExitCode::from(2)
}
