//! Meta-test of the code registry: every code has a long explanation and a ui test, and every
//! code a ui test announces is in the registry. The URDF loader's codes (`urdf::*`) are tested
//! by the files of `tests/ui/urdf/`.

use std::collections::BTreeSet;

use sot_lang::codes::{lookup, Severity, CODES};

#[test]
fn every_code_has_an_explanation_with_an_example() {
    for code in CODES {
        assert!(
            code.explanation.len() > 200 && code.explanation.contains("xample"),
            "the explanation of {} is missing or has no example",
            code.code
        );
        assert!(!code.summary.is_empty(), "{} has no summary", code.code);
    }
}

#[test]
fn every_code_has_a_ui_test_and_every_tested_code_is_registered() {
    let mut tested = BTreeSet::new();
    let mut pieces = sot_tests::sot_files("tests/ui/err");
    pieces.extend(sot_tests::sot_files("tests/ui/robot"));
    for path in pieces {
        let source = std::fs::read_to_string(&path).expect("a readable piece");
        for expectation in sot_tests::annotations(&source) {
            let code = lookup(&expectation.code).unwrap_or_else(|| {
                panic!(
                    "{} announces unknown code {}",
                    path.display(),
                    expectation.code
                )
            });
            let severity = match code.severity {
                Severity::Error => "error",
                Severity::Warning => "warning",
            };
            assert_eq!(expectation.severity, severity, "severity of {}", code.code);
            tested.insert(expectation.code);
        }
    }
    for path in sot_tests::urdf_ui_files() {
        let text = String::from_utf8_lossy(&std::fs::read(&path).expect("a readable fixture"))
            .into_owned();
        for (severity, name) in sot_tests::urdf_annotations(&text) {
            let code = lookup(&name)
                .unwrap_or_else(|| panic!("{} announces unknown code {name}", path.display()));
            assert_eq!(severity, code.severity.word(), "severity of {name}");
            tested.insert(name);
        }
    }
    let untested: Vec<&str> = CODES
        .iter()
        .map(|code| code.code)
        .filter(|code| !tested.contains(*code))
        .collect();
    assert!(untested.is_empty(), "codes without a ui test: {untested:?}");
}
