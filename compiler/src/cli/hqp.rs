//! `sotc hqp`: placeholder until its owner writes it.

use std::process::ExitCode;

/// Subcommands of `sotc hqp`.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Not available yet.
    Placeholder,
}

/// Runs `sotc hqp`.
pub fn run(_command: Command) -> ExitCode {
    eprintln!("error: `sotc hqp` is not available yet");
    ExitCode::from(2)
}
