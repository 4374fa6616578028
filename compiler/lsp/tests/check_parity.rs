//! The server's diagnostics are those of `sotc check`: on every ui piece with errors (those of
//! the checks, those against the robot's URDF and SRDF), when opened and again after an edit
//! that moves every item (the server then reuses the items it parsed before, and checks
//! without building the schedule), the same messages, codes, severities and places, with the
//! URDF's place as related information where `sotc check` gives one.

mod support;

use std::collections::BTreeMap;
use std::path::Path;

use serde_json::{json, Value};
use sot_compiler::lower::{files_named, robot_request};
use sot_compiler::report::render_json;
use sot_compiler::{FileInput, Inputs, RobotInput};
use sot_model::model::Model;
use support::{repo, uri, Client};

/// What `sotc check` reports on `source`, the text of the piece at `path`, as the server words
/// it: `(line, UTF-16 column, end line, end column, severity, code, message and help, URDF
/// line)`, positions from 0. `None` when the robot's URDF is missing or does not load (the
/// server then reports the failure as a diagnostic, where `sotc check` stops with an IO
/// error).
fn sotc_check(path: &Path, source: &str) -> Option<Vec<String>> {
    let checked = sot_compiler::check_source(source);
    let dir = path.parent().expect("a piece in a folder");
    if let Some(request) = robot_request(&checked.piece) {
        // The server reports a URDF it cannot read even beside check errors.
        std::fs::metadata(dir.join(&request.urdf)).ok()?;
    }
    let problems = if checked.has_errors() {
        checked.problems
    } else {
        match robot_request(&checked.piece) {
            None => checked.problems,
            Some(request) => {
                let text = std::fs::read_to_string(dir.join(&request.urdf)).ok()?;
                let (model, _) = Model::from_urdf_str(&text, request.base).ok()?;
                let mut named = BTreeMap::new();
                for name in files_named(&checked) {
                    let bytes = std::fs::read(dir.join(&name))
                        .map_err(|error| format!("cannot read `{name}`: {error}"));
                    named.insert(
                        name.clone(),
                        FileInput {
                            schedule_path: name,
                            bytes,
                        },
                    );
                }
                let inputs = Inputs::new(
                    RobotInput {
                        urdf_text: &text,
                        schedule_path: &request.urdf,
                        display_path: &request.urdf,
                        model: &model,
                    },
                    &named,
                );
                sot_compiler::compile_checked(checked, inputs).problems
            }
        }
    };
    let rows = render_json(&problems, "piece.sot", source)
        .iter()
        .map(|problem| {
            let place = |end: &str, key: &str| problem["range"][end][key].as_u64().unwrap_or(0);
            let mut message = problem["message"].as_str().unwrap_or("").to_string();
            if let Some(help) = problem["help"].as_str() {
                message.push_str(&format!("\nhelp: {help}"));
            }
            let urdf_line = problem["labels"]
                .as_array()
                .into_iter()
                .flatten()
                .find(|label| label["file"].as_str().is_some_and(|f| f.ends_with(".urdf")))
                .map(|label| label["range"]["start"]["line"].as_u64().unwrap_or(0) - 1);
            format!(
                "{}:{}-{}:{} {} {} {message} urdf {urdf_line:?}",
                place("start", "line") - 1,
                place("start", "column_utf16") - 1,
                place("end", "line") - 1,
                place("end", "column_utf16") - 1,
                problem["severity"].as_str().unwrap_or(""),
                problem["code"].as_str().unwrap_or("-"),
            )
        })
        .collect();
    Some(rows)
}

/// The server's diagnostics in the form of [`sotc_check`].
fn server_rows(diagnostics: &[Value]) -> Vec<String> {
    diagnostics
        .iter()
        .map(|diagnostic| {
            let at = |end: &str, key: &str| diagnostic["range"][end][key].as_u64().unwrap_or(0);
            let severity = if diagnostic["severity"] == 1 {
                "error"
            } else {
                "warning"
            };
            let urdf_line = diagnostic["relatedInformation"]
                .as_array()
                .into_iter()
                .flatten()
                .find(|info| {
                    info["location"]["uri"]
                        .as_str()
                        .is_some_and(|uri| uri.ends_with(".urdf"))
                })
                .and_then(|info| info["location"]["range"]["start"]["line"].as_u64());
            format!(
                "{}:{}-{}:{} {severity} {} {} urdf {urdf_line:?}",
                at("start", "line"),
                at("start", "character"),
                at("end", "line"),
                at("end", "character"),
                diagnostic["code"].as_str().unwrap_or("-"),
                diagnostic["message"].as_str().unwrap_or(""),
            )
        })
        .collect()
}

/// The `.sot` files of a folder of the repository, sorted.
fn pieces(folder: &str) -> Vec<std::path::PathBuf> {
    let mut files: Vec<_> = std::fs::read_dir(repo(folder))
        .expect("the ui folder")
        .map(|entry| entry.expect("an entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "sot"))
        .collect();
    files.sort();
    files
}

#[test]
fn diagnostics_are_those_of_sotc_check_on_open_and_after_an_edit() {
    let mut client = Client::start();
    let mut compared = 0;
    for path in pieces("tests/ui/robot")
        .into_iter()
        .chain(pieces("tests/ui/err"))
    {
        let source = std::fs::read_to_string(&path).expect("a piece");
        let Some(expected) = sotc_check(&path, &source) else {
            continue;
        };
        let name = path.display().to_string();
        let uri = uri(&path);
        let opened = client.open(&uri, &source);
        assert_eq!(server_rows(&opened), expected, "{name}, opened");
        // A line inserted at the top moves every item: the server places the items it
        // parsed before at their new offsets.
        client.notify(
            "textDocument/didChange",
            json!({
                "textDocument": { "uri": uri, "version": 2 },
                "contentChanges": [{
                    "range": { "start": { "line": 0, "character": 0 }, "end": { "line": 0, "character": 0 } },
                    "text": "# moved by a line, é\n",
                }],
            }),
        );
        let edited = format!("# moved by a line, é\n{source}");
        let expected = sotc_check(&path, &edited).expect("the robot loads again");
        let after = client.diagnostics(&uri);
        assert_eq!(server_rows(&after), expected, "{name}, after the edit");
        client.notify(
            "textDocument/didClose",
            json!({ "textDocument": { "uri": uri } }),
        );
        client.diagnostics(&uri);
        compared += 1;
    }
    assert!(compared > 60, "only {compared} pieces compared");
    client.shutdown();
}
