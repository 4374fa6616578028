//! Data-driven ui tests: every piece in `tests/ui/ok/` checks clean, and every piece in
//! `tests/ui/err/` gives exactly the diagnostics its annotations announce. A new file is a
//! new test.

use sot_tests::{annotations, found, snapshot_text};

fn virtual_name(path: &std::path::Path, folder: &str) -> String {
    format!(
        "ui/{folder}/{}",
        path.file_name().expect("a file name").to_string_lossy()
    )
}

#[test]
fn ok_pieces_check_clean() {
    insta::glob!("../ui", "ok/*.sot", |path| {
        let source = std::fs::read_to_string(path).expect("a readable piece");
        let checked = sot_compiler::check_source(&source);
        let name = virtual_name(path, "ok");
        assert!(
            checked.problems.is_empty(),
            "{name} should check clean:\n{}",
            sot_tests::rendered(&checked.problems, &name, &source)
        );
        assert!(annotations(&source).is_empty(), "{name} has annotations");
        insta::assert_snapshot!(snapshot_text(&checked.problems, &name, &source));
    });
}

#[test]
fn err_pieces_give_the_annotated_diagnostics() {
    insta::glob!("../ui", "err/*.sot", |path| {
        let source = std::fs::read_to_string(path).expect("a readable piece");
        let checked = sot_compiler::check_source(&source);
        let name = virtual_name(path, "err");
        assert!(!checked.problems.is_empty(), "{name} gives no diagnostic");
        assert_eq!(
            annotations(&source),
            found(&checked.problems, &source),
            "the annotations of {name} differ from its diagnostics:\n{}",
            sot_tests::rendered(&checked.problems, &name, &source)
        );
        insta::assert_snapshot!(snapshot_text(&checked.problems, &name, &source));
    });
}

#[test]
fn examples_check_clean_without_warnings() {
    let examples = sot_tests::sot_files("examples");
    assert!(examples.len() >= 3, "examples/ holds at least three pieces");
    for path in examples {
        let source = std::fs::read_to_string(&path).expect("a readable example");
        let checked = sot_compiler::check_source(&source);
        let name = path.display().to_string();
        assert!(
            checked.problems.is_empty(),
            "{name} should check clean:\n{}",
            sot_tests::rendered(&checked.problems, &name, &source)
        );
    }
}
