//! `sotc report`: writes the self-contained HTML report of a run directory (`sotc run --out`).
//!
//! Exit status: 0 when the report is written, 1 when the run directory's files are not what
//! `sotc run` writes, 2 on IO errors.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use miette::Report;
use sot_report::{ReportError, ReportOptions};

/// Arguments of `sotc report`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The run directory that `sotc run --out DIR` wrote.
    #[arg(value_name = "RUN_DIR")]
    run: PathBuf,
    /// The HTML file to write (default: `report.html` in the run directory).
    #[arg(short, long, value_name = "FILE")]
    output: Option<PathBuf>,
}

/// Runs `sotc report`.
pub fn run(args: Args) -> ExitCode {
    let output = args
        .output
        .clone()
        .unwrap_or_else(|| args.run.join("report.html"));
    match write(&args.run, &output) {
        Ok(bytes) => {
            println!("wrote {} ({:.1} MB)", output.display(), bytes as f64 / 1e6);
            ExitCode::SUCCESS
        }
        Err((status, message)) => {
            eprint!("{message}");
            ExitCode::from(status)
        }
    }
}

/// Builds the report of the run directory `run` and writes it to `output`; returns its size in
/// bytes, or the exit status and the rendered error.
pub fn write(run: &Path, output: &Path) -> Result<usize, (u8, String)> {
    let data = sot_report::build(run, &ReportOptions::default()).map_err(|e| {
        let status = match e {
            ReportError::Read { .. } => 2,
            _ => 1,
        };
        (status, super::run::render(Report::new(e)))
    })?;
    let title = format!("{} — {}", data.robot, run.display());
    let html = sot_report::render(&data, &title);
    std::fs::write(output, &html).map_err(|e| {
        (
            2,
            format!(
                "error: cannot write `{}`: {e}\n  help: choose a writable `-o` file\n",
                output.display()
            ),
        )
    })?;
    Ok(html.len())
}
