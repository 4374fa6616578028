//! Completion and hover in a piece that does not parse yet, the user typing in the middle of a
//! task's `{ ... }` or of a level's list: the items around the one being typed still parse
//! (the front end recovers at items), and inside the broken item the server reads the lossless
//! token scan, with the names of the last analysis.

mod support;

use serde_json::Value;
use support::{at, piece_uri, Client};

/// A piece on the humanoid being typed: the task `reach` has an open `{` and a property
/// without a value, and the stack's second level lists a name and a comma.
const TYPING: &str = r#"robot rb = urdf "../models/humanoid30/humanoid30.urdf" { base: free_flyer }

frame lsole = rb.frame("l_sole")
frame rsole = rb.frame("r_sole")
contact left_foot = plane(lsole) { size: 23 cm x 13 cm, friction: 0.8 }
contact right_foot = plane(rsole) { size: 23 cm x 13 cm, friction: 0.8 }
## Keeps the centre of mass over the feet.
task com = com(axes: xy) { kp: 30 }
task reach = position(lsole) { kp: 30,
limit joints = joint_position within urdf

stack main {
    level joints
    level com,
}

timeline {
    at 0 s: contact left_foot, right_foot; stack main
    at 2 s: end
}
"#;

fn labels(completion: &Value) -> Vec<String> {
    completion
        .as_array()
        .or_else(|| completion["items"].as_array())
        .into_iter()
        .flatten()
        .filter_map(|item| item["label"].as_str().map(str::to_string))
        .collect()
}

fn hover_text(hover: &Value) -> String {
    hover["contents"]["value"]
        .as_str()
        .unwrap_or("")
        .to_string()
}

#[test]
fn completion_inside_a_broken_task_block_offers_its_properties() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_recovery_task.sot");
    let diagnostics = client.open(&uri, TYPING);
    assert!(
        diagnostics
            .iter()
            .any(|diagnostic| diagnostic["severity"] == 1),
        "the piece does not parse: {diagnostics:?}"
    );
    let inside = client.request(
        "textDocument/completion",
        at(&uri, TYPING, "{ kp: 30,\n", 9),
    );
    let names = labels(&inside);
    assert!(names.iter().any(|name| name == "kv"), "{names:?}");
    assert!(names.iter().any(|name| name == "ref"), "{names:?}");
    // In the value of a property of the broken task: the frames of the piece, from the items
    // that parsed.
    let value = client.request(
        "textDocument/completion",
        at(&uri, TYPING, "position(lsole)", 9),
    );
    let names = labels(&value);
    assert!(names.iter().any(|name| name == "lsole"), "{names:?}");
    client.shutdown();
}

#[test]
fn completion_and_hover_inside_a_broken_level_list() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_recovery_level.sot");
    client.open(&uri, TYPING);
    // After `level com,`: the tasks and limits, not the frames or contacts.
    let level = client.request(
        "textDocument/completion",
        at(&uri, TYPING, "    level com,", 14),
    );
    let names = labels(&level);
    assert!(names.iter().any(|name| name == "com"), "{names:?}");
    assert!(names.iter().any(|name| name == "joints"), "{names:?}");
    assert!(!names.iter().any(|name| name == "lsole"), "{names:?}");
    // Hover on `com` in the stack that does not parse: the declaration and its doc comment.
    let hover = client.request("textDocument/hover", at(&uri, TYPING, "level com,", 7));
    let text = hover_text(&hover);
    assert!(text.contains("task com = com(axes: xy)"), "{text}");
    assert!(
        text.contains("Keeps the centre of mass over the feet."),
        "{text}"
    );
    // And in the broken task: `lsole`, a frame, with the link it moves with.
    let frame = client.request(
        "textDocument/hover",
        at(&uri, TYPING, "position(lsole)", 10),
    );
    let text = hover_text(&frame);
    assert!(text.contains("l_sole"), "{text}");
    // Outside the broken items, hover reads the parse as before.
    let intact = client.request("textDocument/hover", at(&uri, TYPING, "plane(lsole)", 7));
    assert!(hover_text(&intact).contains("l_sole"), "{intact}");
    client.shutdown();
}
