//! `sotc schedule`: inspect compiled schedules. `sotc schedule show FILE` prints the human
//! timeline of a schedule: its levels and contacts over time as a text chart, then its phases
//! and transitions.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use crate::chart::{self, DEFAULT_CHART_WIDTH};
use miette::{GraphicalReportHandler, GraphicalTheme, NamedSource, Report};
use sot_schedule::Schedule;

/// Subcommands of `sotc schedule`.
#[derive(Debug, clap::Subcommand)]
pub enum Command {
    /// Print the timeline of a schedule: levels and contacts over time.
    Show(ShowArgs),
}

/// Arguments of `sotc schedule show`.
#[derive(Debug, clap::Args)]
pub struct ShowArgs {
    /// The schedule file (JSON, as written by `sotc compile`).
    pub file: PathBuf,
    /// Number of chart columns spanning the piece.
    #[arg(long, default_value_t = DEFAULT_CHART_WIDTH as u16, value_parser = clap::value_parser!(u16).range(10..=400))]
    pub width: u16,
}

/// Why `sotc schedule show` failed: the exit status and the rendered report.
#[derive(Debug)]
pub struct Failure {
    /// 1 for a malformed schedule, 2 for a file that cannot be read.
    pub status: u8,
    /// The report, rendered without colour.
    pub message: String,
}

/// Runs `sotc schedule`.
pub fn run(command: Command) -> ExitCode {
    match command {
        Command::Show(args) => match show(&args.file, usize::from(args.width)) {
            Ok(text) => {
                print!("{text}");
                ExitCode::SUCCESS
            }
            Err(failure) => {
                eprint!("{}", failure.message);
                ExitCode::from(failure.status)
            }
        },
    }
}

/// Reads, validates and renders the schedule at `path` with a chart `width` columns wide.
pub fn show(path: &Path, width: usize) -> Result<String, Failure> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|error| Failure {
        status: 2,
        message: render(Report::msg(format!(
            "cannot read schedule `{name}`: {error}\n  help: check the path, or write the schedule with `sotc compile PIECE.sot -o {name}`"
        ))),
    })?;
    let schedule = Schedule::from_json_str(&text).map_err(|error| Failure {
        status: 1,
        message: render(Report::new(error).with_source_code(NamedSource::new(name, text.clone()))),
    })?;
    Ok(chart::render(&schedule, width))
}

/// Renders a report as the CLI prints it: no colour, 80 columns.
fn render(report: Report) -> String {
    let mut out = String::new();
    let handler =
        GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor()).with_width(80);
    if handler.render_report(&mut out, report.as_ref()).is_err() {
        out = format!("{report}\n");
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fixture(name: &str) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../tests/schedule")
            .join(name)
    }

    #[test]
    fn a_valid_schedule_renders_its_timeline() {
        let text = show(&fixture("yoga.schedule.json"), 60).expect("the fixture is valid");
        assert!(text.contains("level 0"), "{text}");
        assert!(text.contains("release contact `right_foot`"), "{text}");
    }

    #[test]
    fn a_missing_file_is_an_io_error_with_status_2() {
        let failure = show(&fixture("no_such_file.json"), 60).unwrap_err();
        assert_eq!(failure.status, 2);
        assert!(
            failure.message.contains("cannot read schedule"),
            "{}",
            failure.message
        );
        assert!(
            failure.message.contains("no_such_file.json"),
            "{}",
            failure.message
        );
    }

    #[test]
    fn a_malformed_file_is_an_input_error_with_status_1() {
        let failure = show(&fixture("err/truncated.json"), 60).unwrap_err();
        assert_eq!(failure.status, 1);
        assert!(
            failure.message.contains("invalid schedule JSON"),
            "{}",
            failure.message
        );
        assert!(
            failure.message.contains("truncated.json"),
            "{}",
            failure.message
        );
    }

    #[test]
    fn a_schedule_of_another_version_is_an_input_error_with_status_1() {
        let failure = show(&fixture("err/future_version.json"), 60).unwrap_err();
        assert_eq!(failure.status, 1);
        assert!(
            failure.message.contains("version `6` is not supported"),
            "{}",
            failure.message
        );
    }
}
