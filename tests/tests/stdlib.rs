//! Tests of the standard library: every module parses, every definition has a doc comment with
//! an example, and every example compiles against the humanoid without errors.

use sot_compiler::stdlib::MODULES;
use sot_lang::ast::ItemKind;
use sot_tests::{compile_source_at, rendered, workspace_root};

/// The indented blocks of a doc comment, without their indentation.
fn examples(docs: &[String]) -> Vec<String> {
    let mut blocks = Vec::new();
    let mut current: Vec<String> = Vec::new();
    for line in docs {
        match line.strip_prefix("    ") {
            Some(code) => current.push(code.to_string()),
            None if !current.is_empty() && line.trim().is_empty() => current.push(String::new()),
            None => {
                if !current.is_empty() {
                    blocks.push(current.join("\n"));
                    current.clear();
                }
            }
        }
    }
    if !current.is_empty() {
        blocks.push(current.join("\n"));
    }
    blocks
}

#[test]
fn every_module_parses_and_is_in_stdlib() {
    for module in MODULES {
        let parsed = sot_lang::parse(module.source);
        assert!(
            parsed.errors.is_empty(),
            "std::{} has syntax errors",
            module.name
        );
        let on_disk =
            std::fs::read_to_string(workspace_root().join(format!("stdlib/{}.sot", module.name)))
                .expect("the module's file");
        assert_eq!(
            on_disk, module.source,
            "std::{} is embedded from stdlib/",
            module.name
        );
    }
}

#[test]
fn every_definition_has_an_example_that_compiles() {
    let dir = workspace_root().join("examples");
    let mut count = 0;
    for module in MODULES {
        let parsed = sot_lang::parse(module.source);
        for item in &parsed.piece.items {
            if matches!(item.kind, ItemKind::Use(_)) {
                continue;
            }
            let name = item.name().map_or(String::new(), |n| n.name.clone());
            let blocks = examples(&item.docs);
            assert!(
                item.docs.iter().any(|line| line.contains("Example")) && !blocks.is_empty(),
                "`std::{}::{name}` has no example in its doc comment",
                module.name
            );
            for example in blocks {
                let compiled = compile_source_at(&example, &dir);
                let virtual_name = format!("std::{}::{name} example", module.name);
                assert!(
                    !compiled.has_errors() && compiled.schedule.is_some(),
                    "the example of {virtual_name} does not compile:\n{}",
                    rendered(&compiled.problems, &virtual_name, &example)
                );
                assert!(
                    example.contains(&name),
                    "the example of {virtual_name} does not use it"
                );
                count += 1;
            }
        }
    }
    assert!(count >= 10, "only {count} examples");
}

#[test]
fn a_problem_inside_a_module_points_at_the_use() {
    let source = "use std::humanoid\nrobot rb = urdf \"../models/humanoid30/humanoid30.urdf\" { base: free_flyer }\ntimeline {\n    at 0 s: contact left_foot, right_foot; stack balance\n    at 1 s: end\n}\n";
    let checked = sot_compiler::check_source(source);
    assert!(
        checked.has_errors(),
        "the piece lacks the module's parameters"
    );
    for problem in &checked.problems {
        assert_eq!(problem.span().start, 0, "{problem} points at the use item");
    }
    let unknown = sot_compiler::check_source("use std::humanoids\n");
    assert_eq!(unknown.problems.len(), 1);
    assert!(unknown.problems[0].to_string().contains("std::humanoids"));
}
