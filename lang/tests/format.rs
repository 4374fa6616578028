//! The formatter over every example and ui piece: formatting keeps the AST (up to spans) and
//! every comment, and formatting twice changes nothing. Examples are already formatted.

mod pieces;

use pieces::without_spans;
use sot_lang::comments::scan_comments;
use sot_lang::format::format_source;

fn comment_texts(source: &str) -> Vec<String> {
    let mut texts: Vec<String> = scan_comments(source)
        .into_iter()
        .map(|comment| comment.text.trim_end().to_string())
        .collect();
    texts.sort();
    texts
}

#[test]
fn formatting_keeps_the_ast_and_the_comments_and_is_idempotent() {
    let mut formatted_count = 0;
    for path in pieces::all_pieces() {
        let source = std::fs::read_to_string(&path).expect("a readable piece");
        let name = path.display();
        let Ok(formatted) = format_source(&source) else {
            assert!(!sot_lang::parse(&source).errors.is_empty());
            continue;
        };
        formatted_count += 1;
        let before = sot_lang::parse(&source);
        let after = sot_lang::parse(&formatted);
        assert!(
            after.errors.is_empty(),
            "{name}: the formatted text does not parse:\n{formatted}"
        );
        assert_eq!(
            without_spans(&format!("{:#?}", before.piece.items)),
            without_spans(&format!("{:#?}", after.piece.items)),
            "{name}: formatting changed the AST"
        );
        assert_eq!(
            comment_texts(&source),
            comment_texts(&formatted),
            "{name}: comments changed"
        );
        let again = format_source(&formatted).expect("formatted text parses");
        assert_eq!(formatted, again, "{name}: formatting is not idempotent");
    }
    assert!(
        formatted_count >= 30,
        "only {formatted_count} pieces were formatted"
    );
}

#[test]
fn examples_and_ok_pieces_are_formatted() {
    let mut files = pieces::sot_files("examples");
    files.extend(pieces::sot_files("tests/ui/ok"));
    for path in files {
        let source = std::fs::read_to_string(&path).expect("a readable piece");
        let formatted = format_source(&source).expect("the piece parses");
        assert_eq!(
            source,
            formatted,
            "{} is not formatted: run `sotc fmt`",
            path.display()
        );
    }
}

#[test]
fn formatting_normalises_layout_but_not_meaning() {
    let messy =
        "task  com=com( axes:xy ){kp:30,#gain\nref:initial}   # trailing\n\n\n\nlet a=5cm\n";
    let formatted = format_source(messy).expect("parses");
    assert_eq!(
        formatted,
        "task com = com(axes: xy) {\n    kp: 30,  #gain\n    ref: initial,\n}  # trailing\n\nlet a = 5 cm\n"
    );
}

#[test]
fn calls_longer_than_the_line_put_one_argument_per_line() {
    let long = "task arms = posture(rb.joints(\"l_shoulder_pitch\", \"r_shoulder_pitch\")) {\n    kp: 10,\n    ref: track(\"fast_arms.csv\", columns: [\"l_shoulder_pitch\", \"r_shoulder_pitch\", \"l_elbow\"], time: \"t\"),  # recorded\n}\nlimit shoulder_speed = -3.5 rad/s <= joint_velocity(rb.joints(\"l_shoulder_pitch\", \"r_shoulder_pitch\", \"l_elbow\")) <= 3.5 rad/s\n";
    let formatted = format_source(long).expect("parses");
    assert_eq!(
        formatted,
        "task arms = posture(rb.joints(\"l_shoulder_pitch\", \"r_shoulder_pitch\")) {\n    kp: 10,\n    ref: track(\n        \"fast_arms.csv\",\n        columns: [\"l_shoulder_pitch\", \"r_shoulder_pitch\", \"l_elbow\"],\n        time: \"t\",\n    ),  # recorded\n}\nlimit shoulder_speed = -3.5 rad/s <= joint_velocity(\n    rb.joints(\"l_shoulder_pitch\", \"r_shoulder_pitch\", \"l_elbow\"),\n) <= 3.5 rad/s\n"
    );
    assert!(formatted.lines().all(|line| line.chars().count() <= 100));
    assert_eq!(format_source(&formatted).expect("parses"), formatted);
}

#[test]
fn a_comment_inside_a_broken_call_is_kept() {
    let source = "task arms = posture(rb.joints) {\n    kp: 10,\n    ref: track(\"fast_arms.csv\",  # the file\n        columns: [\"l_shoulder_pitch\", \"r_shoulder_pitch\", \"l_elbow\", \"r_elbow\"], time: \"t\"),\n}\n";
    let formatted = format_source(source).expect("parses");
    assert_eq!(comment_texts(source), comment_texts(&formatted));
    assert_eq!(format_source(&formatted).expect("parses"), formatted);
    assert_eq!(
        without_spans(&format!("{:#?}", sot_lang::parse(source).piece.items)),
        without_spans(&format!("{:#?}", sot_lang::parse(&formatted).piece.items)),
    );
}
