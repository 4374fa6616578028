//! Data-driven ui tests of the checks against the robot: every piece in `tests/ui/robot/` is
//! compiled against the URDF it names and gives exactly the diagnostics its annotations
//! announce (at least one). A new file is a new test.

use sot_tests::{annotations, compile_file, found, snapshot_text};

#[test]
fn robot_pieces_give_the_annotated_diagnostics() {
    insta::glob!("../ui", "robot/*.sot", |path| {
        let (compiled, source) = compile_file(path);
        let name = format!(
            "ui/robot/{}",
            path.file_name().expect("a file name").to_string_lossy()
        );
        assert!(!compiled.problems.is_empty(), "{name} gives no diagnostic");
        assert_eq!(
            annotations(&source),
            found(&compiled.problems, &source),
            "the annotations of {name} differ from its diagnostics:\n{}",
            sot_tests::rendered(&compiled.problems, &name, &source)
        );
        if compiled.has_errors() {
            assert!(
                compiled.schedule.is_none(),
                "{name} has errors but a schedule"
            );
        } else {
            let schedule = compiled
                .schedule
                .as_ref()
                .expect("a schedule without errors");
            schedule.validate().expect("a valid schedule");
        }
        insta::assert_snapshot!(snapshot_text(&compiled.problems, &name, &source));
    });
}
