//! The crate graph of `ARCHITECTURE.md`, checked against every crate's `Cargo.toml`: each crate
//! depends on the crates its layer allows and on nothing else of the workspace, the front end
//! and the solver keep their short lists of outside dependencies, and packages that build their
//! integration tests as one binary name every test file.

use std::collections::BTreeSet;

use sot_tests::{files_ending_with, workspace_root};

/// The names in the `[dependencies]` tables of a manifest (normal and per-target, not dev).
fn dependencies(manifest: &str) -> BTreeSet<String> {
    let path = workspace_root().join(manifest).join("Cargo.toml");
    let text = std::fs::read_to_string(&path)
        .unwrap_or_else(|error| panic!("cannot read `{}`: {error}", path.display()));
    let mut names = BTreeSet::new();
    let mut in_dependencies = false;
    for line in text.lines() {
        let line = line.trim();
        if line.starts_with('[') {
            in_dependencies = line == "[dependencies]"
                || (line.starts_with("[target.") && line.ends_with(".dependencies]"));
            continue;
        }
        if !in_dependencies || line.is_empty() || line.starts_with('#') {
            continue;
        }
        let name = line
            .split(['=', '.', ' '])
            .next()
            .expect("split yields one piece at least");
        names.insert(name.to_string());
    }
    names
}

/// The workspace crates among a crate's dependencies.
fn workspace_dependencies(manifest: &str) -> BTreeSet<String> {
    dependencies(manifest)
        .into_iter()
        .filter(|name| name.starts_with("sot-"))
        .collect()
}

fn set(names: &[&str]) -> BTreeSet<String> {
    names.iter().map(|name| name.to_string()).collect()
}

/// Each crate folder with the workspace crates it may use. A workspace member missing here fails
/// `every_workspace_crate_is_placed_in_the_graph`, so a new crate states its place in the graph.
const GRAPH: &[(&str, &[&str])] = &[
    ("compiler/suggest", &[]),
    ("lang", &["sot-suggest"]),
    ("runtime/hqp", &[]),
    ("runtime/model", &[]),
    ("runtime/backend", &[]),
    ("runtime/schedule", &["sot-model"]),
    ("runtime/sim", &["sot-model", "sot-backend", "sot-suggest"]),
    (
        "runtime/control",
        &[
            "sot-model",
            "sot-hqp",
            "sot-schedule",
            "sot-backend",
            "sot-sim",
        ],
    ),
    ("runtime/testkit", &["sot-model"]),
    ("runtime/bridge", &[]),
    (
        "runtime/udp",
        &["sot-bridge", "sot-model", "sot-backend", "sot-sim"],
    ),
    ("runtime/report", &["sot-model", "sot-schedule"]),
    ("compiler/core", &["sot-lang", "sot-model", "sot-schedule"]),
    ("compiler/lsp", &["sot-lang", "sot-compiler", "sot-model"]),
    (
        "compiler/retarget",
        &["sot-compiler", "sot-lang", "sot-model", "sot-suggest"],
    ),
];

/// The crates at the top of the graph, which may use any crate below them.
const TOPS: &[&str] = &["compiler/cli", "tests"];

#[test]
fn each_crate_depends_only_on_the_crates_below_it() {
    for (manifest, allowed) in GRAPH {
        let found = workspace_dependencies(manifest);
        let allowed = set(allowed);
        let extra: Vec<_> = found.difference(&allowed).collect();
        assert!(
            extra.is_empty(),
            "`{manifest}` depends on {extra:?}, which its layer does not allow (ARCHITECTURE.md)"
        );
    }
}

#[test]
fn the_front_end_and_the_solver_keep_their_outside_dependencies() {
    // `lang` knows nothing of URDFs, nalgebra or the runtime; the solver needs nothing at all.
    assert_eq!(
        dependencies("lang"),
        set(&["miette", "pest", "pest_derive", "sot-suggest", "thiserror"])
    );
    assert_eq!(dependencies("runtime/hqp"), BTreeSet::new());
    assert_eq!(dependencies("compiler/suggest"), BTreeSet::new());
    // The compiler core waits for no command-line crates.
    let core = dependencies("compiler/core");
    for cli_only in ["clap", "indicatif", "signal-hook"] {
        assert!(
            !core.contains(cli_only),
            "the compiler core uses `{cli_only}`"
        );
    }
}

#[test]
fn every_workspace_crate_is_placed_in_the_graph() {
    let root = std::fs::read_to_string(workspace_root().join("Cargo.toml")).expect("root manifest");
    let members: Vec<&str> = root
        .split("members = [")
        .nth(1)
        .and_then(|rest| rest.split(']').next())
        .expect("a members list")
        .split(',')
        .map(|member| member.trim().trim_matches('"'))
        .filter(|member| !member.is_empty())
        .collect();
    for member in members {
        assert!(
            TOPS.contains(&member) || GRAPH.iter().any(|(folder, _)| *folder == member),
            "workspace member `{member}` has no place in the crate graph of tests/tests/layering.rs"
        );
    }
}

/// The Rust files of the workspace whose text contains `needle`, relative to the root.
fn rust_files_containing(needle: &str) -> Vec<String> {
    let root = workspace_root();
    files_ending_with(&root, ".rs")
        .into_iter()
        .filter(|path| std::fs::read_to_string(path).is_ok_and(|text| text.contains(needle)))
        .map(|path| {
            path.strip_prefix(&root)
                .expect("under the root")
                .to_string_lossy()
                .into_owned()
        })
        .collect()
}

#[test]
fn the_urdf_crate_is_used_by_its_one_adapter_only() {
    let adapter = "runtime/model/src/model/urdf.rs";
    // The needle is split so that this file does not match itself.
    let needle = format!("{}_rs", "urdf");
    assert_eq!(
        rust_files_containing(&needle),
        [adapter],
        "urdf-rs used outside its adapter"
    );
}

/// A URDF is parsed once, by the model: outside `sot-model`, XML is parsed only for SRDFs (the
/// compiler core's `srdf.rs`, and the control tests' reader of the humanoid's states) and for
/// the report's meshes (`runtime/report`), and the language server parses none.
#[test]
fn no_crate_but_the_model_parses_a_urdf() {
    let needle = format!("{}::", "roxmltree");
    let users: Vec<String> = rust_files_containing(&needle)
        .into_iter()
        .filter(|path| !path.starts_with("runtime/model/"))
        .collect();
    assert_eq!(
        users,
        [
            "compiler/core/src/lower/srdf.rs",
            "runtime/control/tests/scenario_support/mod.rs",
            "runtime/report/src/mesh.rs"
        ],
        "XML parsed outside the model"
    );
    assert!(!dependencies("compiler/lsp").contains("roxmltree"));
}

/// A package that builds its integration tests as one binary (`autotests = false`, one
/// `[[test]]` at `tests/main.rs`) must name every file of its `tests/` folder as a module there:
/// Cargo no longer finds them itself, so a forgotten file would never run.
#[test]
fn every_test_file_of_a_one_binary_package_is_a_module_of_it() {
    let root = workspace_root();
    let mut checked = 0;
    for manifest in files_ending_with(&root, "Cargo.toml") {
        let text = std::fs::read_to_string(&manifest).expect("a readable manifest");
        if !text.lines().any(|line| line.trim() == "autotests = false") {
            continue;
        }
        let tests = manifest.parent().expect("a package folder").join("tests");
        let main = std::fs::read_to_string(tests.join("main.rs")).unwrap_or_else(|error| {
            panic!("`{}` has no tests/main.rs: {error}", manifest.display())
        });
        assert!(
            text.contains("path = \"tests/main.rs\""),
            "`{}` sets `autotests = false` but declares no `[[test]]` at tests/main.rs",
            manifest.display()
        );
        for entry in std::fs::read_dir(&tests).expect("a tests folder") {
            let path = entry.expect("a directory entry").path();
            let Some(stem) = path
                .extension()
                .filter(|ext| *ext == "rs")
                .and(path.file_stem())
                .and_then(|stem| stem.to_str())
            else {
                continue;
            };
            if stem == "main" {
                continue;
            }
            assert!(
                main.lines()
                    .any(|line| line.trim() == format!("mod {stem};")),
                "`{}` is not a module of `{}`: add `mod {stem};` there, or it never runs",
                path.strip_prefix(&root).unwrap_or(&path).display(),
                tests
                    .join("main.rs")
                    .strip_prefix(&root)
                    .unwrap_or(&path)
                    .display()
            );
        }
        checked += 1;
    }
    assert!(checked >= 7, "only {checked} one-binary packages found");
}

/// The checks resolve every built-in name once (`sot_compiler::check::typed::Meaning`), and
/// the lowering reads what they resolved: no file of the lowering compares a name of the
/// language's built-ins with its text. The exceptions are the same words in other roles: a BVH
/// channel and a URDF limit (`position`), the feature kinds of a converted motion capture, the
/// time column of a trajectory file (`t`), a walk's `com:` and a task's `ref:` properties.
#[test]
fn the_lowering_matches_no_builtin_name_as_text() {
    let root = workspace_root();
    let mut names: Vec<String> = sot_compiler::check::BUILTINS
        .iter()
        .map(|builtin| builtin.0.to_string())
        .collect();
    names.extend(["t", "pi", "ref", "joints", "link", "frame"].map(String::from));
    let allowed: &[(&str, &str)] = &[
        ("bvh.rs", "position"),
        ("items.rs", "position"),
        ("mocap.rs", "orientation"),
        ("mocap.rs", "posture"),
        ("mocap.rs", "t"),
        ("reference.rs", "t"),
        ("walk.rs", "com"),
    ];
    let mut found = Vec::new();
    for folder in ["compiler/core/src/lower", "compiler/core/src/walk"] {
        for path in files_ending_with(&root.join(folder), ".rs") {
            let file = path
                .file_name()
                .expect("a file")
                .to_string_lossy()
                .into_owned();
            let text = std::fs::read_to_string(&path).expect("a source file");
            for (number, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or("");
                if code.contains("key.name") {
                    continue;
                }
                for name in &names {
                    let literal = format!("\"{name}\"");
                    if code.contains(&literal) && !allowed.contains(&(file.as_str(), name.as_str()))
                    {
                        found.push(format!("{folder}/{file}:{}: {literal}", number + 1));
                    }
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "built-in names matched as text in the lowering: {found:#?}"
    );
}
