//! Golden tests of `sotc schedule show`: every schedule under `tests/schedule/` renders its
//! timeline, and every malformed one under `tests/schedule/err/` gets a clear error.

use std::path::Path;

use miette::{GraphicalReportHandler, GraphicalTheme, NamedSource, Report};
use sot_cli::chart::{render, DEFAULT_CHART_WIDTH};
use sot_schedule::Schedule;

/// Source files up to this many lines are shown in full in the error snapshots.
const MAX_SHOWN_SOURCE_LINES: usize = 60;

fn virtual_name(path: &Path) -> String {
    let parent = path
        .parent()
        .and_then(Path::file_name)
        .map_or(String::new(), |name| name.to_string_lossy().into_owned());
    let name = path
        .file_name()
        .map_or(String::new(), |name| name.to_string_lossy().into_owned());
    format!("{parent}/{name}")
}

#[test]
fn every_schedule_renders_its_timeline() {
    insta::glob!("../schedule", "*.json", |path| {
        let text = std::fs::read_to_string(path).expect("readable");
        let schedule = Schedule::from_json_str(&text)
            .unwrap_or_else(|error| panic!("{} must be valid: {error}", path.display()));
        let shown = render(&schedule, DEFAULT_CHART_WIDTH);
        insta::assert_snapshot!(format!(
            "----- SCHEDULE {}\n----- SHOW\n{shown}",
            virtual_name(path)
        ));
    });
}

#[test]
fn every_malformed_schedule_gets_a_clear_error() {
    insta::glob!("../schedule/err", "*.json", |path| {
        let text = std::fs::read_to_string(path).expect("readable");
        let name = virtual_name(path);
        let error = Schedule::from_json_str(&text)
            .expect_err("every file under `tests/schedule/err/` must be refused");
        let report = Report::new(error).with_source_code(NamedSource::new(&name, text.clone()));
        let mut rendered = String::new();
        GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
            .with_width(80)
            .render_report(&mut rendered, report.as_ref())
            .expect("renders");
        let source = if text.lines().count() <= MAX_SHOWN_SOURCE_LINES {
            let mut source = text;
            if !source.ends_with('\n') {
                source.push_str("\n(no final newline)\n");
            }
            source
        } else {
            format!("({} lines, not shown)\n", text.lines().count())
        };
        insta::assert_snapshot!(format!(
            "----- SOURCE {name}\n{source}----- ERROR\n{rendered}"
        ));
    });
}
