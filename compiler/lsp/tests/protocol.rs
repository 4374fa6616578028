//! End-to-end protocol tests: a client drives the server over an in-memory connection, as an
//! editor would, and checks what comes back. Each test names the feature it covers.

mod support;

use serde_json::{json, Value};
use support::{at, piece_uri, position_of, Client};

/// A small piece on the humanoid that checks clean, with a doc comment, a unit and a frame.
const CLEAN: &str = r#"## Stand on both feet.
robot rb = urdf "../models/humanoid30/humanoid30.urdf" { base: free_flyer }

frame lsole = rb.frame("l_sole")
frame rsole = rb.frame("r_sole")
contact left_foot = plane(lsole) { size: 23 cm x 13 cm, friction: 0.8 }
contact right_foot = plane(rsole) { size: 23 cm x 13 cm, friction: 0.8 }
## Keeps the centre of mass over the feet.
task com = com(axes: xy) { kp: 30 }
limit joints = joint_position within urdf

stack main {
    level joints
    level com
}

timeline {
    at 0 s: contact left_foot, right_foot; stack main
    at 2 s: end
}
"#;

fn messages(diagnostics: &[Value]) -> Vec<String> {
    diagnostics
        .iter()
        .map(|diagnostic| diagnostic["message"].as_str().unwrap_or("").to_string())
        .collect()
}

#[test]
fn diagnostics_come_on_open_point_into_the_urdf_and_clear_when_fixed() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_diagnostics.sot");
    let misspelt = CLEAN.replace("\"l_sole\"", "\"l_sol\"");
    let diagnostics = client.open(&uri, &misspelt);
    assert_eq!(diagnostics.len(), 1, "{:?}", messages(&diagnostics));
    let diagnostic = &diagnostics[0];
    assert_eq!(diagnostic["code"], "E0501");
    assert_eq!(diagnostic["severity"], 1);
    assert_eq!(
        diagnostic["range"]["start"],
        position_of(&misspelt, "\"l_sol\"", 0)
    );
    assert!(diagnostic["message"]
        .as_str()
        .is_some_and(|message| message.contains("l_sol") && message.contains("help:")));
    let related = diagnostic["relatedInformation"]
        .as_array()
        .expect("related information");
    assert!(
        related.iter().any(|info| info["location"]["uri"]
            .as_str()
            .is_some_and(|uri| uri.ends_with("models/humanoid30/humanoid30.urdf"))),
        "no related information in the URDF: {related:?}"
    );

    client.change(&uri, 2, CLEAN);
    let diagnostics = client.diagnostics(&uri);
    assert!(diagnostics.is_empty(), "{:?}", messages(&diagnostics));
    client.shutdown();
}

#[test]
fn diagnostics_after_a_ranged_edit_are_those_of_the_edited_text() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_ranged.sot");
    assert!(client.open(&uri, CLEAN).is_empty());
    // Replace `kp: 30` by `kp: -30` with a ranged edit of one character.
    let start = position_of(CLEAN, "kp: 30", 4);
    client.notify(
        "textDocument/didChange",
        json!({
            "textDocument": { "uri": uri, "version": 2 },
            "contentChanges": [{ "range": { "start": start, "end": start }, "text": "-" }],
        }),
    );
    let diagnostics = client.diagnostics(&uri);
    assert_eq!(diagnostics.len(), 1, "{:?}", messages(&diagnostics));
    assert_eq!(diagnostics[0]["code"], "E0302");
    client.shutdown();
}

#[test]
fn positions_are_utf16_with_crlf_line_ends_and_non_ascii_comments() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_crlf.sot");
    // The misspelt name holds a character outside the BMP (two UTF-16 units, four bytes), so
    // the range's end differs between UTF-16, UTF-8 and characters.
    let text = CLEAN
        .replace("\"l_sole\"", "\"l_s\u{f6}le\u{1F9B6}\"")
        .replace(
            "frame lsole",
            "# pied gauche \u{1F9B6} (\u{e9})\nframe lsole",
        )
        .replace('\n', "\r\n");
    let diagnostics = client.open(&uri, &text);
    assert_eq!(diagnostics.len(), 1, "{:?}", messages(&diagnostics));
    let needle = "\"l_s\u{f6}le\u{1F9B6}\"";
    let start = position_of(&text, needle, 0);
    let end = position_of(&text, needle, needle.encode_utf16().count() as u32);
    assert_eq!(diagnostics[0]["range"]["start"], start);
    assert_eq!(diagnostics[0]["range"]["end"], end);
    // Hover on the frame name of the line after the emoji comment: the range is in UTF-16.
    let hover = client.request("textDocument/hover", at(&uri, &text, "lsole =", 1));
    assert_eq!(
        hover["range"]["start"],
        position_of(&text, "lsole =", 0),
        "{hover}"
    );
    client.shutdown();
}

#[test]
fn hover_shows_declarations_docs_task_kinds_units_and_frame_links() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_hover.sot");
    assert!(client.open(&uri, CLEAN).is_empty());
    let hover_text = |client: &mut Client, needle: &str, shift: u32| -> String {
        let hover = client.request("textDocument/hover", at(&uri, CLEAN, needle, shift));
        hover["contents"]["value"]
            .as_str()
            .unwrap_or("")
            .to_string()
    };
    // A task used in a stack: its declaration, doc comment, feature and dimension.
    let task = hover_text(&mut client, "level com", 7);
    assert!(task.contains("task com = com(axes: xy)"), "{task}");
    assert!(
        task.contains("Keeps the centre of mass over the feet."),
        "{task}"
    );
    assert!(task.contains("dimension"), "{task}");
    // A quantity: its SI value.
    let unit = hover_text(&mut client, "23 cm", 0);
    assert!(unit.contains("0.23"), "{unit}");
    // A frame: the link it moves with.
    let frame = hover_text(&mut client, "plane(lsole)", 7);
    assert!(
        frame.contains("l_sole") && frame.contains("link"),
        "{frame}"
    );
    // A `within urdf` limit: the bounds the URDF gives.
    let limit = hover_text(&mut client, "level joints", 7);
    assert!(limit.contains("| joint | lower | upper |"), "{limit}");
    // Nothing to say on a keyword's whitespace.
    let nothing = client.request("textDocument/hover", at(&uri, CLEAN, "\nstack main", 0));
    assert!(nothing.is_null(), "{nothing}");
    client.shutdown();
}

#[test]
fn definition_goes_to_the_piece_and_into_the_urdf() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_definition.sot");
    assert!(client.open(&uri, CLEAN).is_empty());
    let local = client.request(
        "textDocument/definition",
        at(&uri, CLEAN, "plane(lsole)", 7),
    );
    assert_eq!(local["uri"], uri);
    assert_eq!(local["range"]["start"], position_of(CLEAN, "lsole =", 0));
    let urdf = client.request("textDocument/definition", at(&uri, CLEAN, "\"l_sole\"", 2));
    let target = urdf["uri"].as_str().expect("a location");
    assert!(
        target.ends_with("models/humanoid30/humanoid30.urdf"),
        "{urdf}"
    );
    let text = std::fs::read_to_string(support::repo("models/humanoid30/humanoid30.urdf"))
        .expect("the URDF");
    let line = urdf["range"]["start"]["line"].as_u64().expect("a line") as usize;
    assert!(
        text.lines()
            .nth(line)
            .is_some_and(|line| line.contains("l_sole")),
        "line {line} of the URDF does not define `l_sole`"
    );
    client.shutdown();
}

/// The items of a completion response, a list or a `CompletionList`.
fn items(completion: &Value) -> Vec<Value> {
    completion
        .as_array()
        .or_else(|| completion["items"].as_array())
        .cloned()
        .unwrap_or_default()
}

fn labels(completion: &Value) -> Vec<String> {
    items(completion)
        .iter()
        .filter_map(|item| item["label"].as_str().map(str::to_string))
        .collect()
}

#[test]
fn completion_offers_urdf_names_names_of_the_right_kind_and_keywords() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_completion.sot");
    assert!(client.open(&uri, CLEAN).is_empty());
    // While typing a new frame: the URDF's frames inside `rb.frame("`.
    let typing = CLEAN.replace(
        "contact left_foot",
        "frame hand = rb.frame(\"l_\ncontact left_foot",
    );
    client.change(&uri, 2, &typing);
    let inside = client.request(
        "textDocument/completion",
        at(&uri, &typing, "rb.frame(\"l_", 12),
    );
    let names = labels(&inside);
    assert!(names.iter().any(|name| name == "l_hand"), "{names:?}");
    assert!(names.iter().any(|name| name == "l_sole"), "{names:?}");
    // A level takes tasks and limits, not frames or contacts.
    let level = client.request(
        "textDocument/completion",
        at(&uri, &typing, "    level com", 10),
    );
    let names = labels(&level);
    assert!(names.iter().any(|name| name == "com"), "{names:?}");
    assert!(names.iter().any(|name| name == "joints"), "{names:?}");
    assert!(!names.iter().any(|name| name == "lsole"), "{names:?}");
    assert!(!names.iter().any(|name| name == "left_foot"), "{names:?}");
    // At the start of a line at the top level: the item keywords.
    let top = client.request(
        "textDocument/completion",
        at(&uri, &typing, "\nstack main", 1),
    );
    let names = labels(&top);
    for keyword in ["task", "limit", "timeline"] {
        assert!(names.iter().any(|name| name == keyword), "{names:?}");
    }
    client.shutdown();
}

#[test]
fn formatting_gives_the_text_of_sotc_fmt() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_format.sot");
    let untidy = CLEAN
        .replace("kp: 30", "kp:30")
        .replace("    level com", "level   com");
    client.open(&uri, &untidy);
    let edits = client.request(
        "textDocument/formatting",
        json!({ "textDocument": { "uri": uri }, "options": { "tabSize": 4, "insertSpaces": true } }),
    );
    let edits = edits.as_array().expect("edits");
    assert_eq!(edits.len(), 1);
    let expected = sot_lang::format::format_source(&untidy).expect("the piece formats");
    assert_eq!(edits[0]["newText"], expected.as_str());
    client.shutdown();
}

#[test]
fn document_symbols_outline_the_piece() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_symbols.sot");
    assert!(client.open(&uri, CLEAN).is_empty());
    let symbols = client.request(
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": uri } }),
    );
    let mut names = Vec::new();
    fn collect(symbols: &Value, names: &mut Vec<String>) {
        for symbol in symbols.as_array().into_iter().flatten() {
            names.push(symbol["name"].as_str().unwrap_or("").to_string());
            collect(&symbol["children"], names);
        }
    }
    collect(&symbols, &mut names);
    for expected in [
        "rb",
        "lsole",
        "left_foot",
        "com",
        "joints",
        "main",
        "timeline",
    ] {
        assert!(
            names.iter().any(|name| name.contains(expected)),
            "`{expected}` missing from {names:?}"
        );
    }
    client.shutdown();
}

#[test]
fn references_and_rename_cover_every_use_of_a_name() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_rename.sot");
    assert!(client.open(&uri, CLEAN).is_empty());
    let mut params = at(&uri, CLEAN, "lsole =", 0);
    params["context"] = json!({ "includeDeclaration": true });
    let references = client.request("textDocument/references", params);
    assert_eq!(references.as_array().map(Vec::len), Some(2), "{references}");
    let mut params = at(&uri, CLEAN, "lsole =", 0);
    params["newName"] = json!("left_sole");
    let rename = client.request("textDocument/rename", params);
    let edits = rename["changes"][uri.as_str()]
        .as_array()
        .expect("edits of the piece");
    assert_eq!(edits.len(), 2, "{rename}");
    client.shutdown();
}

/// A piece that takes its limits from `std::limits` and names URDF links and joints.
const WITH_STDLIB: &str = r#"use std::limits

robot rb = urdf "../models/humanoid30/humanoid30.urdf" { base: free_flyer }

frame lsole = rb.frame("l_sole")
frame rsole = rb.frame("r_sole")
frame chest = rb.link("chest_pitch_link")
contact left_foot = plane(lsole) { size: 23 cm x 13 cm, friction: 0.8 }
contact right_foot = plane(rsole) { size: 23 cm x 13 cm, friction: 0.8 }
task com = com(axes: xy) { kp: 30 }
task upright = orientation(chest) { kp: 20, ref: initial }
task knees = posture(rb.joints("l_knee", "r_knee")) { kp: 8, ref: initial }

stack main {
    level joints, speed
    level com
    level upright, knees
}

timeline {
    at 0 s: contact left_foot, right_foot; stack main
    at 2 s: end
}
"#;

#[test]
fn stdlib_items_hover_with_their_docs_and_go_to_their_read_only_module() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_stdlib.sot");
    assert!(client.open(&uri, WITH_STDLIB).is_empty());
    // Hover on a stdlib limit used in a level: its declaration, its module and its docs.
    let hover = client.request(
        "textDocument/hover",
        at(&uri, WITH_STDLIB, "joints, speed", 8),
    );
    let text = hover["contents"]["value"].as_str().unwrap_or("");
    assert!(
        text.contains("limit speed = joint_velocity within urdf"),
        "{text}"
    );
    assert!(text.contains("from `std::limits`"), "{text}");
    assert!(
        text.contains("Joint velocities within the URDF's `velocity` limits."),
        "{text}"
    );
    // Go to definition opens the module's read-only copy at the item.
    let definition = client.request(
        "textDocument/definition",
        at(&uri, WITH_STDLIB, "joints, speed", 8),
    );
    let target = definition["uri"].as_str().expect("a location");
    assert!(target.ends_with("limits.sot"), "{definition}");
    let path = std::path::PathBuf::from(target.trim_start_matches("file://"));
    let module = std::fs::read_to_string(&path).expect("the module's copy");
    assert_eq!(
        module,
        std::fs::read_to_string(support::repo("stdlib/limits.sot")).expect("the stdlib source")
    );
    assert!(
        std::fs::metadata(&path)
            .expect("metadata")
            .permissions()
            .readonly(),
        "the copy is read-only"
    );
    let line = definition["range"]["start"]["line"]
        .as_u64()
        .expect("a line") as usize;
    assert!(
        module
            .lines()
            .nth(line)
            .is_some_and(|text| text.starts_with("limit speed")),
        "line {line} of the module"
    );
    // `use std::limits` goes to the module itself.
    let module_definition = client.request(
        "textDocument/definition",
        at(&uri, WITH_STDLIB, "std::limits", 6),
    );
    assert_eq!(module_definition["uri"], definition["uri"]);
    assert_eq!(module_definition["range"]["start"]["line"], 0);
    client.shutdown();
}

#[test]
fn link_and_joint_names_go_to_their_urdf_elements() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_urdf_elements.sot");
    assert!(client.open(&uri, WITH_STDLIB).is_empty());
    let text = std::fs::read_to_string(support::repo("models/humanoid30/humanoid30.urdf"))
        .expect("the URDF");
    for (needle, element) in [
        ("\"chest_pitch_link\"", "<link name=\"chest_pitch_link\""),
        ("\"l_knee\"", "<joint name=\"l_knee\""),
        ("\"r_knee\"", "<joint name=\"r_knee\""),
    ] {
        let definition =
            client.request("textDocument/definition", at(&uri, WITH_STDLIB, needle, 2));
        let target = definition["uri"].as_str().expect("a location");
        assert!(
            target.ends_with("models/humanoid30/humanoid30.urdf"),
            "{definition}"
        );
        let line = definition["range"]["start"]["line"]
            .as_u64()
            .expect("a line") as usize;
        assert!(
            text.lines()
                .nth(line)
                .is_some_and(|line| line.contains(element)),
            "{needle}: line {line} of the URDF is not `{element}`"
        );
    }
    client.shutdown();
}

#[test]
fn completion_after_a_number_offers_units_with_their_dimensions() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_units.sot");
    assert!(client.open(&uri, CLEAN).is_empty());
    let typing = CLEAN.replacen("size: 23 cm x 13 cm", "size: 23 ", 1);
    client.change(&uri, 2, &typing);
    let completion = client.request("textDocument/completion", at(&uri, &typing, "23 ", 3));
    let items = items(&completion);
    let detail = |label: &str| {
        items
            .iter()
            .find(|item| item["label"] == label)
            .and_then(|item| item["detail"].as_str())
            .unwrap_or_else(|| panic!("no unit `{label}` in {items:?}"))
            .to_string()
    };
    assert!(detail("cm").contains("0.01"), "{}", detail("cm"));
    assert!(detail("mm").contains("0.001"), "{}", detail("mm"));
    assert!(detail("deg").contains("angle"), "{}", detail("deg"));
    // Not the names of the piece: a number takes a unit.
    assert!(!items.iter().any(|item| item["label"] == "lsole"));
    client.shutdown();
}
