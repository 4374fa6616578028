//! Helpers of the end-to-end tests: the piece files, the snapshot text, and the annotations
//! that ui tests write under the lines they expect diagnostics on.

use std::path::{Path, PathBuf};

// The piece lists and the span stripper are the front end's test helpers, shared with `lang/tests`.
#[path = "../../lang/tests/pieces/mod.rs"]
mod pieces;
pub use pieces::{all_pieces, sot_files, without_spans, workspace_root};

use miette::Diagnostic;
use sot_compiler::report::{place, render_human, HumanStyle};
use sot_compiler::Problem;

/// The diagnostics of a piece as people read them: miette without colour at width 80.
pub fn rendered(problems: &[Problem], virtual_name: &str, source: &str) -> String {
    let style = HumanStyle {
        color: false,
        width: 80,
    };
    render_human(problems, virtual_name, source, style)
}

/// The snapshot text of a piece: its source, then its diagnostics.
pub fn snapshot_text(problems: &[Problem], virtual_name: &str, source: &str) -> String {
    format!(
        "----- SOURCE\n{}\n----- DIAGNOSTICS\n{}",
        source.trim_end(),
        rendered(problems, virtual_name, source).trim_end()
    )
}

/// An expected diagnostic: where its primary span starts, its severity and its code.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub struct Expectation {
    /// 1-based line of the start of the primary span.
    pub line: usize,
    /// 1-based column (in characters) of that start; 1 and 2 are both written `#^`.
    pub column: usize,
    /// `error` or `warning`.
    pub severity: String,
    /// The code, e.g. `E0102`.
    pub code: String,
}

/// The annotations of a ui file: comment lines like `#      ^^^ error[E0102]: message`, which
/// point at the columns of the nearest line above that is not an annotation.
pub fn annotations(source: &str) -> Vec<Expectation> {
    let mut expectations = Vec::new();
    let mut target_line = 0;
    for (index, line) in source.lines().enumerate() {
        let Some(marker) = annotation(line) else {
            target_line = index + 1;
            continue;
        };
        let (column, severity, code) = marker;
        expectations.push(Expectation {
            line: target_line,
            column: column.max(2),
            severity,
            code,
        });
    }
    expectations.sort();
    expectations
}

fn annotation(line: &str) -> Option<(usize, String, String)> {
    let rest = line.strip_prefix('#')?;
    let blanks = rest.len() - rest.trim_start_matches(' ').len();
    let after = &rest[blanks..];
    if !after.starts_with('^') {
        return None;
    }
    let column = blanks + 2;
    let after = after.trim_start_matches('^').trim_start();
    let (severity, after) = after.split_once('[')?;
    let (code, _) = after.split_once(']')?;
    Some((column, severity.to_string(), code.to_string()))
}

/// The diagnostics of a checked piece in the form of [`Expectation`]s.
pub fn found(problems: &[Problem], source: &str) -> Vec<Expectation> {
    let mut found: Vec<Expectation> = problems
        .iter()
        .map(|problem| {
            let start = place(source, problem.span().start);
            Expectation {
                line: start.line,
                column: start.column.max(2),
                severity: if problem.is_error() {
                    "error"
                } else {
                    "warning"
                }
                .to_string(),
                code: problem
                    .code()
                    .map(|code| code.to_string())
                    .unwrap_or_default(),
            }
        })
        .collect();
    found.sort();
    found
}

/// Every file under `root` whose name ends with `suffix`, skipping `target` and hidden
/// directories, sorted.
pub fn files_ending_with(root: &Path, suffix: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut pending = vec![root.to_path_buf()];
    while let Some(dir) = pending.pop() {
        let entries = std::fs::read_dir(&dir)
            .unwrap_or_else(|error| panic!("cannot read `{}`: {error}", dir.display()));
        for entry in entries {
            let path = entry.expect("a directory entry").path();
            let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
            if path.is_dir() {
                if name != "target" && !name.starts_with('.') {
                    pending.push(path);
                }
            } else if name.ends_with(suffix) {
                found.push(path);
            }
        }
    }
    found.sort();
    found
}

pub use sot_compiler::paths::relative_path;

/// Checks and compiles the piece at `path` (absolute) as `sotc compile` does, with the schedule
/// beside the piece and the URDF named relative to the workspace root in messages. Returns the
/// outcome and the source. Panics when the URDF cannot be loaded (a broken test fixture).
pub fn compile_file(path: &Path) -> (sot_compiler::Compiled, String) {
    let source = std::fs::read_to_string(path).expect("a readable piece");
    let dir = path.parent().expect("a piece in a directory");
    (compile_source_at(&source, dir), source)
}

/// Checks and compiles `source` as if it were a piece in the directory `dir` (absolute), loading
/// its files with the CLI's own loader and naming them from the workspace root. Panics when the
/// URDF cannot be loaded (a broken test fixture).
pub fn compile_source_at(source: &str, dir: &Path) -> sot_compiler::Compiled {
    let checked = sot_compiler::check_source(source);
    let piece_path = dir.join("piece.sot");
    match sot_cli::load::load_shown_from(&piece_path, &checked, dir, &workspace_root()) {
        Ok(Some(loaded)) => sot_compiler::compile_checked(checked, loaded.inputs()),
        // Nothing to compile against: the checks' diagnostics are the outcome.
        Ok(None) => sot_compiler::Compiled {
            piece: checked.piece,
            problems: checked.problems,
            schedule: None,
            generated: Default::default(),
        },
        Err(failure) => panic!("{}", failure.message),
    }
}

/// The `.urdf` files of the URDF loader's ui tests, `tests/ui/urdf/`, sorted.
pub fn urdf_ui_files() -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(workspace_root().join("tests/ui/urdf"))
        .expect("tests/ui/urdf is readable")
        .map(|entry| entry.expect("a directory entry").path())
        .filter(|path| path.extension().is_some_and(|ext| ext == "urdf"))
        .collect();
    files.sort();
    files
}

/// The annotations of a URDF ui file: XML comments `<!-- error[urdf::cycle] -->`, as
/// `(severity, code)` pairs, sorted.
pub fn urdf_annotations(text: &str) -> Vec<(String, String)> {
    let mut found = Vec::new();
    for comment in text.split("<!--").skip(1) {
        let Some((inside, _)) = comment.split_once("-->") else {
            continue;
        };
        let inside = inside.trim();
        let Some((severity, rest)) = inside.split_once('[') else {
            continue;
        };
        if !matches!(severity, "error" | "warning") {
            continue;
        }
        if let Some((code, _)) = rest.split_once(']') {
            found.push((severity.to_string(), code.to_string()));
        }
    }
    found.sort();
    found
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn annotations_point_at_the_line_above() {
        let source = "let a = 5 cm + 2 s\n#       ^^^^ error[E0201]: x\n#^ warning[W0001]: y\n";
        let found = annotations(source);
        assert_eq!(found.len(), 2);
        assert_eq!((found[0].line, found[0].column), (1, 2));
        assert_eq!(found[1].column, 9);
        assert_eq!(found[1].code, "E0201");
    }

    #[test]
    fn spans_are_removed_from_debug_dumps() {
        assert_eq!(without_spans("a@1..20 b@3..4"), "a b");
    }
}
