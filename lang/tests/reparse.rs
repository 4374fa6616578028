//! The incremental parse against the whole parse: `parse_reusing`, with a cache warmed by the
//! previous version of a piece, gives exactly what `parse` gives (items, spans, doc comments,
//! comments and errors) on every piece of the repository and on edited copies of each.

mod pieces;

use sot_lang::{parse, parse_reusing, ItemCache, Parsed};

/// Fails unless the two parses of `source` are equal in every part.
fn assert_same(source: &str, reused: &Parsed, what: &str) {
    let whole = parse(source);
    assert_eq!(reused.piece, whole.piece, "the items differ: {what}");
    assert_eq!(
        reused.comments, whole.comments,
        "the comments differ: {what}"
    );
    assert_eq!(reused.errors, whole.errors, "the errors differ: {what}");
}

/// The byte offsets where the top-level items after the first one start (a line that starts
/// with an item keyword).
fn item_starts(source: &str) -> Vec<usize> {
    let mut starts = Vec::new();
    let mut offset = 0;
    for line in source.split_inclusive('\n') {
        let keyword = [
            "task ", "let ", "frame ", "contact ", "limit ", "stack ", "timeline",
        ]
        .iter()
        .any(|keyword| line.starts_with(keyword));
        if keyword && offset > 0 {
            starts.push(offset);
        }
        offset += line.len();
    }
    starts
}

/// Edited versions of `source`: text inserted before an item (everything after it moves), a
/// digit changed inside an item, an item cut in half (a syntax error), and a doc comment added.
fn edits(source: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let starts = item_starts(source);
    if let Some(&at) = starts.get(starts.len() / 2) {
        let mut moved = source.to_string();
        moved.insert_str(at, "# a comment that moves the rest\n\n");
        out.push(("a comment inserted".to_string(), moved));
        let mut documented = source.to_string();
        documented.insert_str(at, "## a doc comment, é and 😀 in it\n");
        out.push(("a doc comment inserted".to_string(), documented));
        let mut broken = source.to_string();
        broken.insert_str(at, "task = {\n");
        out.push(("a broken item inserted".to_string(), broken));
    }
    if let Some(digit) = source.find(|c: char| c.is_ascii_digit()) {
        let mut changed = source.to_string();
        let replacement = if &source[digit..=digit] == "7" {
            "8"
        } else {
            "7"
        };
        changed.replace_range(digit..=digit, replacement);
        out.push(("a digit changed".to_string(), changed));
    }
    if let Some(&at) = starts.first() {
        let mut cut = source.to_string();
        cut.truncate(at + (source.len() - at) / 2);
        out.push(("the text cut in half".to_string(), cut));
    }
    out
}

#[test]
fn reusing_items_parses_every_piece_as_the_whole_parse_does() {
    let mut checked = 0;
    for path in pieces::all_pieces() {
        let source = std::fs::read_to_string(&path).expect("a piece");
        let name = path.display().to_string();
        let mut cache = ItemCache::default();
        let cold = parse_reusing(&source, &mut cache);
        assert_same(&source, &cold, &format!("{name}, cold"));
        for (what, edited) in edits(&source) {
            // The cache holds the original's items; the edited text reuses those it can.
            let mut warm = cache.clone();
            let reused = parse_reusing(&edited, &mut warm);
            assert_same(&edited, &reused, &format!("{name}, {what}"));
            // And back: the edit's items are now cached, the original's are gone or kept.
            let back = parse_reusing(&source, &mut warm);
            assert_same(&source, &back, &format!("{name}, back from {what}"));
            checked += 1;
        }
    }
    assert!(checked > 50, "only {checked} edits checked");
}

#[test]
fn a_crlf_piece_with_a_column_zero_action_parses_as_the_whole_parse_does() {
    // `contact` at column 0 inside the timeline starts a chunk of its own: the items alone do
    // not parse, and the whole parse decides.
    let source = "task a = com() { kp: 1 }\r\n## docs\r\ntimeline {\r\n  at 0 s:\r\ncontact c\r\n  at 1 s: end\r\n}\r\n";
    let mut cache = ItemCache::default();
    let reused = parse_reusing(source, &mut cache);
    assert_same(source, &reused, "column-zero action");
}
