//! Meta-test of the code registry: every code has a long explanation and a ui test, and every
//! code a ui test announces is in the registry. The URDF loader's codes (`urdf::*`) are tested
//! by the files of `tests/ui/urdf/`. Every code the sources write in a
//! `#[diagnostic(code(...))]` attribute, anywhere in the workspace, is in the registry, and
//! every runtime code (`sot::*`) is raised by a test that names its error variant or its code.

use crate::code_sources;

use std::collections::{BTreeMap, BTreeSet};

use sot_lang::codes::{lookup, Severity, CODES};

use code_sources::{code_sites, contains_word, test_texts, workspace_root};

/// Runtime codes that no test raises, each with the reason. The test below fails when one of
/// them gains a raising test, so the list only shrinks.
const RUNTIME_CODES_WITHOUT_A_RAISING_TEST: &[(&str, &str)] = &[(
    "sot::controller::unsupported_feature",
    "every feature kind of the schedule format has a task kernel: `TaskKernel::new` never \
         returns `KernelError::Unsupported`, so no schedule the loader accepts raises it",
)];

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
    // The runtime's codes (`sot::*`) meet a compiled schedule, not a piece: they are raised by
    // the runtime's tests instead (`every_runtime_code_has_a_test_that_raises_it`).
    let untested: Vec<&str> = CODES
        .iter()
        .map(|code| code.code)
        .filter(|code| !code.starts_with("sot::") && !tested.contains(*code))
        .collect();
    assert!(untested.is_empty(), "codes without a ui test: {untested:?}");
}

#[test]
fn every_code_in_the_sources_is_registered_with_its_severity() {
    let root = workspace_root();
    let sites = code_sites(&root);
    let mut problems = Vec::new();
    for site in &sites {
        match lookup(&site.code) {
            None => problems.push(format!(
                "{}:{}: `{}` ({}) is not in `lang/src/codes.rs`",
                site.file.display(),
                site.line,
                site.code,
                site.item
            )),
            Some(code) if code.code != site.code => problems.push(format!(
                "{}:{}: `{}` is registered as `{}`; write it the same way",
                site.file.display(),
                site.line,
                site.code,
                code.code
            )),
            Some(code) if code.severity.word() != site.severity => problems.push(format!(
                "{}:{}: `{}` is a {} in the source but a {} in the registry",
                site.file.display(),
                site.line,
                site.code,
                site.severity,
                code.severity.word()
            )),
            Some(_) => {}
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
    // Every phase's codes are found, wherever its crate lives.
    let written: BTreeSet<&str> = sites.iter().map(|site| site.code.as_str()).collect();
    for prefix in [
        "E0",
        "W0",
        "urdf::",
        "sot::schedule::",
        "sot::run::",
        "sot::sim::",
    ] {
        assert!(
            written.iter().any(|code| code.starts_with(prefix)),
            "the scan of {} found no `{prefix}` code",
            root.display()
        );
    }
    let unwritten: Vec<&str> = CODES
        .iter()
        .map(|code| code.code)
        .filter(|code| !written.contains(code))
        .collect();
    assert!(
        unwritten.is_empty(),
        "registered codes that no `#[diagnostic(code(...))]` writes: {unwritten:?}"
    );
}

#[test]
fn every_runtime_code_has_a_test_that_raises_it() {
    let root = workspace_root();
    let tests = test_texts(&root);
    let mut raised_by: BTreeMap<String, Option<String>> = BTreeMap::new();
    for site in code_sites(&root) {
        if !site.code.starts_with("sot::") {
            continue;
        }
        let evidence = tests
            .iter()
            .find(|(_, text)| contains_word(text, &site.item) || text.contains(&site.code))
            .map(|(file, _)| file.display().to_string());
        let entry = raised_by.entry(site.code.clone()).or_default();
        if entry.is_none() {
            *entry = evidence;
        }
    }
    let excused: BTreeMap<&str, &str> = RUNTIME_CODES_WITHOUT_A_RAISING_TEST
        .iter()
        .copied()
        .collect();
    let mut problems = Vec::new();
    for (code, evidence) in &raised_by {
        match (evidence, excused.get(code.as_str())) {
            (None, None) => problems.push(format!(
                "`{code}` has no test that raises it: add one that matches its error variant"
            )),
            (Some(file), Some(_)) => problems.push(format!(
                "`{code}` is raised by `{file}`: remove it from RUNTIME_CODES_WITHOUT_A_RAISING_TEST"
            )),
            _ => {}
        }
    }
    for code in excused.keys() {
        if !raised_by.contains_key(*code) {
            problems.push(format!("`{code}` is excused but no source writes it"));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
