//! `sotc explain` explains every code of the registry, the runtime's included: the whole
//! explanation after a line with the code, its severity and its summary.

use std::process::{Command, Output};

use sot_lang::codes::CODES;

fn sotc_explain(code: &str) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sotc"))
        .args(["explain", code])
        .env("NO_COLOR", "1")
        .output()
        .expect("sotc runs")
}

#[test]
fn explain_prints_every_registered_code() {
    let mut problems = Vec::new();
    for code in CODES {
        let output = sotc_explain(code.code);
        let expected = format!(
            "{} ({}): {}\n\n{}",
            code.code,
            code.severity.word(),
            code.summary,
            code.explanation
        );
        if output.status.code() != Some(0) || String::from_utf8_lossy(&output.stdout) != expected {
            problems.push(format!(
                "`sotc explain {}` exited with {:?} and printed:\n{}{}",
                code.code,
                output.status.code(),
                String::from_utf8_lossy(&output.stdout),
                String::from_utf8_lossy(&output.stderr)
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn explain_finds_runtime_codes_in_any_case_and_suggests_close_ones() {
    let output = sotc_explain("SOT::Schedule::Phase_Gap");
    assert_eq!(output.status.code(), Some(0));
    assert!(String::from_utf8_lossy(&output.stdout)
        .starts_with("sot::schedule::phase_gap (error): gap between two phases\n"));
    let output = sotc_explain("sot::schedule::phase_gaps");
    assert_eq!(output.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&output.stderr)
        .contains("help: did you mean `sot::schedule::phase_gap`?"));
}
