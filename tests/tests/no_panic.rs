//! The whole check pipeline never panics: on arbitrary text, on token soup, and on examples
//! mutated at random. Randomness is seeded; the number of cases bounds the time.

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

const CASES: u32 = 400;

fn run_pipeline(source: &str) {
    let checked = sot_compiler::check_source(source);
    let _ = sot_tests::rendered(&checked.problems, "fuzz.sot", source);
    let _ = sot_compiler::report::render_json(&checked.problems, "fuzz.sot", source);
    if let Ok(formatted) = sot_lang::format::format_source(source) {
        let reparsed = sot_lang::parse(&formatted);
        assert!(
            reparsed.errors.is_empty(),
            "formatted text does not parse:\n{source}\n---\n{formatted}"
        );
    }
}

fn runner() -> TestRunner {
    let config = Config {
        cases: CASES,
        failure_persistence: None,
        ..Config::default()
    };
    TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha))
}

fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "robot", "urdf", "let", "frame", "contact", "task", "limit", "stack", "level",
            "timeline", "at", "from", "to", "over", "insert", "remove", "move", "release",
            "follows", "end", "within", "initial", "spline", "weight", "damping", "before", "with",
            "use", "x", "t", "pi", "{", "}", "(", ")", "[", "]", ":", "::", ";", ",", ".", "..",
            "=", "<=", ">=", "+", "-", "*", "/", "#", "##", "\"", "\n", " ", "cm", "s", "ms",
            "deg", "N", "com", "rb",
        ])
        .prop_map(str::to_string),
        "[a-z_]{1,6}",
        "[0-9]{1,3}(\\.[0-9]{1,2})?",
        "\"[a-z./]{0,6}\"",
    ]
}

#[test]
fn arbitrary_text_never_panics() {
    runner()
        .run(&any::<String>(), |source| {
            run_pipeline(&source);
            Ok(())
        })
        .expect("no panic");
}

#[test]
fn token_soup_never_panics() {
    let soup = prop::collection::vec(token(), 0..80).prop_map(|tokens| tokens.join(" "));
    runner()
        .run(&soup, |source| {
            run_pipeline(&source);
            Ok(())
        })
        .expect("no panic");
}

/// An edit of a text: delete, insert a token, or duplicate a range, at fractions of its length.
#[derive(Clone, Debug)]
enum Edit {
    Delete(f64, usize),
    Insert(f64, String),
    Duplicate(f64, usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (0.0..1.0, 1usize..20).prop_map(|(at, len)| Edit::Delete(at, len)),
        (0.0..1.0, token()).prop_map(|(at, token)| Edit::Insert(at, token)),
        (0.0..1.0, 1usize..40).prop_map(|(at, len)| Edit::Duplicate(at, len)),
    ]
}

fn boundary(text: &str, fraction: f64) -> usize {
    let mut index = ((text.len() as f64) * fraction) as usize;
    while !text.is_char_boundary(index) {
        index -= 1;
    }
    index
}

fn apply(text: &str, edit: &Edit) -> String {
    let mut out = text.to_string();
    match edit {
        Edit::Delete(at, len) | Edit::Duplicate(at, len) => {
            let start = boundary(text, *at);
            let end = boundary(
                text,
                ((start + len) as f64 / text.len().max(1) as f64).min(1.0),
            );
            let end = end.max(start);
            if matches!(edit, Edit::Delete(..)) {
                out.replace_range(start..end, "");
            } else {
                out.insert_str(end, &text[start..end]);
            }
        }
        Edit::Insert(at, token) => out.insert_str(boundary(text, *at), token),
    }
    out
}

#[test]
fn mutated_examples_never_panic() {
    let sources: Vec<String> = sot_tests::all_pieces()
        .iter()
        .map(|path| std::fs::read_to_string(path).expect("a readable piece"))
        .collect();
    let strategy = (0..sources.len(), prop::collection::vec(edit(), 1..6));
    runner()
        .run(&strategy, |(index, edits)| {
            let mut text = sources[index].clone();
            for edit in &edits {
                text = apply(&text, edit);
            }
            run_pipeline(&text);
            Ok(())
        })
        .expect("no panic");
}
