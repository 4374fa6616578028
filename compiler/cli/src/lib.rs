//! Command-line parsing and dispatch of `sotc`: one module per subcommand.
//!
//! Exit status: 0 when clean (warnings allowed), 1 when the input has errors, 2 on usage or IO
//! errors.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

pub mod chart;
mod check;
mod compile;
mod explain;
mod fmt;
mod hqp;
pub mod load;
mod lsp;
mod model;
mod progress;
mod report;
mod retarget;
mod row_writer;
mod run;
mod schedule;
mod sim;

/// The sot compiler: check, format, compile and run whole-body motion pieces for humanoid robots.
#[derive(Debug, Parser)]
#[command(name = "sotc", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Type-check `.sot` pieces and report diagnostics.
    Check(check::Args),
    /// Check a piece against its robot and write its schedule.
    Compile(compile::Args),
    /// Rewrite `.sot` files in canonical style.
    Fmt(fmt::Args),
    /// Print the long explanation of a diagnostic code.
    Explain(explain::Args),
    /// Serve the Language Server Protocol on stdin and stdout, for editors.
    Lsp(lsp::Args),
    /// Inspect, evaluate and benchmark a robot model loaded from URDF.
    #[command(subcommand)]
    Model(model::Command),
    /// Solve hierarchical quadratic programs given as JSON.
    #[command(subcommand)]
    Hqp(hqp::Command),
    /// Run a compiled schedule with the controller on a backend; write the log and summary.
    ///
    /// Exit status: 0 when the run completed, 1 on errors in the piece or schedule, 2 on usage
    /// or IO errors, 3 when `--check` finds a failed check (a fall, a task beyond its
    /// tolerance, a ZMP margin below `--min-zmp-margin`), 130 when Ctrl-C stopped the run.
    Run(run::Args),
    /// Write the self-contained HTML report (3D replay, plots, verdict) of a run directory.
    Report(report::Args),
    /// Retarget a motion capture (BVH) onto the robot and write a piece that performs it.
    Retarget(retarget::Args),
    /// Run the built-in physics simulator open loop.
    Sim(sim::Args),
    /// Inspect compiled schedules.
    #[command(subcommand)]
    Schedule(schedule::Command),
}

/// Parses the command line and runs the chosen subcommand.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command {
        Command::Check(args) => check::run(args),
        Command::Compile(args) => compile::run(args),
        Command::Fmt(args) => fmt::run(args),
        Command::Explain(args) => explain::run(args),
        Command::Lsp(args) => lsp::run(args),
        Command::Model(command) => model::run(command),
        Command::Hqp(command) => hqp::run(command),
        Command::Run(args) => run::run(args),
        Command::Report(args) => report::run(args),
        Command::Retarget(args) => retarget::run(args),
        Command::Sim(args) => sim::run(args),
        Command::Schedule(command) => schedule::run(command),
    }
}
