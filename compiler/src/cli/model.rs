//! `sotc model`: placeholder until its owner writes it.

use std::process::ExitCode;

/// Subcommands of `sotc model`.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Not available yet.
    Placeholder,
}

/// Runs `sotc model`.
pub fn run(_command: Command) -> ExitCode {
    eprintln!("error: `sotc model` is not available yet");
    ExitCode::from(2)
}
