//! Data-driven ui tests of the URDF loader: every file in `tests/ui/urdf/` loads with exactly
//! the errors and warnings its `<!-- error[urdf::...] -->` comments announce, and the snapshot
//! holds the file and the rendered diagnostics. A file with `<!-- load: lenient -->` is loaded
//! with `Strictness::Lenient`. A new file is a new test.

use miette::{Diagnostic, GraphicalReportHandler, GraphicalTheme};
use sot_model::model::{BaseKind, LoadOptions, Model, ModelError, Strictness};
use sot_tests::{urdf_annotations, urdf_ui_files, workspace_root};

/// Renders a diagnostic without colour at width 80.
fn render(diagnostic: &dyn Diagnostic) -> String {
    let mut out = String::new();
    GraphicalReportHandler::new_themed(GraphicalTheme::unicode_nocolor())
        .with_width(80)
        .render_report(&mut out, diagnostic)
        .expect("rendering to a string");
    out
}

fn severity_word(diagnostic: &dyn Diagnostic) -> String {
    match diagnostic.severity() {
        Some(miette::Severity::Warning) => "warning",
        Some(miette::Severity::Advice) => "advice",
        _ => "error",
    }
    .to_string()
}

#[test]
fn urdf_files_give_the_annotated_diagnostics() {
    let files = urdf_ui_files();
    assert!(files.len() >= 20, "one file per urdf code at least");
    for path in files {
        let file_name = path.file_name().expect("a file name").to_string_lossy();
        let name = format!("ui/urdf/{file_name}");
        let bytes = std::fs::read(&path).expect("a readable fixture");
        let text = String::from_utf8_lossy(&bytes).into_owned();
        let options = LoadOptions {
            base: BaseKind::Fixed,
            strictness: if text.contains("<!-- load: lenient -->") {
                Strictness::Lenient
            } else {
                Strictness::Strict
            },
        };
        // UTF-8 text is loaded as `sotc` loads a piece's URDF; other bytes go through the
        // file loader, which reads them as the CLI does. Messages name the file `name`.
        let loaded = match std::str::from_utf8(&bytes) {
            Ok(xml) => Model::from_urdf_str_with(xml, &options)
                .map(|(_, warnings)| warnings.into_iter().map(|w| w.in_file(&name)).collect())
                .map_err(|error| error.in_file(&name)),
            Err(_) => Model::from_urdf_file_with(&path, &options)
                .map(|(_, warnings)| warnings)
                .map_err(|error| match error {
                    ModelError::Io { message, .. } => ModelError::Io {
                        path: name.clone(),
                        message,
                    },
                    other => other,
                }),
        };
        let mut found = Vec::new();
        let mut rendered = String::new();
        match loaded {
            Ok(warnings) => {
                for warning in &warnings {
                    found.push((
                        severity_word(warning),
                        warning.code().expect("a code").to_string(),
                    ));
                    rendered.push_str(&render(warning));
                }
            }
            Err(error) => {
                found.push((
                    severity_word(&error),
                    error.code().expect("a code").to_string(),
                ));
                rendered.push_str(&render(&error));
            }
        }
        found.sort();
        let expected = urdf_annotations(&text);
        assert!(!expected.is_empty(), "{name} announces no diagnostic");
        assert_eq!(expected, found, "the annotations of {name}:\n{rendered}");
        assert!(
            !rendered.contains(&workspace_root().display().to_string()),
            "{rendered}"
        );
        let snapshot = format!(
            "----- SOURCE\n{}\n----- DIAGNOSTICS\n{}",
            text.trim_end(),
            rendered.trim_end()
        );
        insta::assert_snapshot!(format!("ui_urdf@{file_name}"), snapshot);
    }
}
