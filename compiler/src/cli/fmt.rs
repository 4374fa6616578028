//! `sotc fmt`: placeholder until its owner writes it.

use std::process::ExitCode;

/// Arguments of `sotc fmt`.
#[derive(Debug, clap::Args)]
pub struct Args {}

/// Runs `sotc fmt`.
pub fn run(_args: Args) -> ExitCode {
    eprintln!("error: `sotc fmt` is not available yet");
    ExitCode::from(2)
}
