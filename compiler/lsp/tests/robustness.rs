//! The server under bad input: malformed requests, positions past the end, documents that were
//! never opened, a URDF that disappears, and a seeded random-edit fuzz of the handler. Every
//! request gets a response (an error where it must), and the server keeps serving.

mod support;

use lsp_server::{Message, Notification, Request, RequestId};
use serde_json::{json, Value};
use support::{at, piece_uri, Client};

const PIECE: &str = r#"robot rb = urdf "../models/humanoid30/humanoid30.urdf" { base: free_flyer }
frame lsole = rb.frame("l_sole")
frame rsole = rb.frame("r_sole")
contact left_foot = plane(lsole) { size: 23 cm x 13 cm, friction: 0.8 }
contact right_foot = plane(rsole) { size: 23 cm x 13 cm, friction: 0.8 }
task com = com(axes: xy) { kp: 30 }
task posture = posture(rb.joints) { kp: 8, ref: initial }
limit joints = joint_position within urdf
stack main {
    level joints
    level com
    level posture
}
timeline {
    at 0 s: contact left_foot, right_foot; stack main
    at 2 s: end
}
"#;

/// The JSON-RPC error code of a response to `method` with `params`, or `None` when it succeeded.
fn error_code(client: &mut Client, method: &str, params: Value) -> Option<i32> {
    client
        .request_raw(method, params)
        .error
        .map(|error| error.code)
}

/// JSON-RPC's invalid-params code.
const INVALID_PARAMS: i32 = -32602;
/// JSON-RPC's method-not-found code.
const METHOD_NOT_FOUND: i32 = -32601;

#[test]
fn malformed_requests_get_error_responses_and_the_server_keeps_serving() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_malformed.sot");
    client.open(&uri, PIECE);
    assert_eq!(
        error_code(&mut client, "textDocument/hover", json!({ "nonsense": 1 })),
        Some(INVALID_PARAMS)
    );
    assert_eq!(
        error_code(&mut client, "textDocument/hover", json!([1, 2, 3])),
        Some(INVALID_PARAMS)
    );
    assert_eq!(
        error_code(&mut client, "textDocument/definition", Value::Null),
        Some(INVALID_PARAMS)
    );
    assert_eq!(
        error_code(&mut client, "sot/unknownMethod", json!({})),
        Some(METHOD_NOT_FOUND)
    );
    // Malformed notifications are logged, not answered.
    client.notify("textDocument/didChange", json!({ "textDocument": 7 }));
    let log = client.notification("window/logMessage");
    assert!(
        log["message"]
            .as_str()
            .is_some_and(|m| m.contains("malformed")),
        "{log}"
    );
    // The server still answers.
    let hover = client.request("textDocument/hover", at(&uri, PIECE, "level com", 7));
    assert!(hover["contents"]["value"].as_str().is_some(), "{hover}");
    client.shutdown();
}

#[test]
fn positions_past_the_end_and_unopened_documents_get_errors() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_range.sot");
    client.open(&uri, PIECE);
    let past =
        json!({ "textDocument": { "uri": uri }, "position": { "line": 999, "character": 0 } });
    for method in [
        "textDocument/hover",
        "textDocument/definition",
        "textDocument/completion",
        "textDocument/references",
    ] {
        let mut params = past.clone();
        params["context"] = json!({ "includeDeclaration": true });
        assert_eq!(
            error_code(&mut client, method, params),
            Some(INVALID_PARAMS),
            "{method}"
        );
    }
    // A column past the end of its line is clamped to the line's end, as the protocol says.
    let long_column =
        json!({ "textDocument": { "uri": uri }, "position": { "line": 1, "character": 9999 } });
    assert_eq!(
        error_code(&mut client, "textDocument/hover", long_column),
        None
    );
    let never = piece_uri("never_opened.sot");
    let params =
        json!({ "textDocument": { "uri": never }, "position": { "line": 0, "character": 0 } });
    assert_eq!(
        error_code(&mut client, "textDocument/hover", params),
        Some(INVALID_PARAMS)
    );
    // An edit of a document that was never opened is logged and ignored.
    client.change(&never, 2, "robot");
    let log = client.notification("window/logMessage");
    assert!(
        log["message"]
            .as_str()
            .is_some_and(|m| m.contains("not open")),
        "{log}"
    );
    // An edit whose range is past the end is refused; the document keeps its text.
    client.notify(
        "textDocument/didChange",
        json!({
            "textDocument": { "uri": uri, "version": 3 },
            "contentChanges": [{
                "range": { "start": { "line": 500, "character": 0 }, "end": { "line": 501, "character": 0 } },
                "text": "x",
            }],
        }),
    );
    let log = client.notification("window/logMessage");
    assert!(
        log["message"]
            .as_str()
            .is_some_and(|m| m.contains("not in the document")),
        "{log}"
    );
    let hover = client.request("textDocument/hover", at(&uri, PIECE, "level com", 7));
    assert!(hover["contents"]["value"].as_str().is_some(), "{hover}");
    client.shutdown();
}

#[test]
fn a_urdf_that_disappears_gives_a_diagnostic_not_a_crash() {
    let directory = std::env::temp_dir().join(format!("sot-lsp-urdf-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("a temporary directory");
    let urdf = directory.join("robot.urdf");
    std::fs::copy(support::repo("models/humanoid30/humanoid30.urdf"), &urdf).expect("a copy");
    let piece = PIECE.replace("../models/humanoid30/humanoid30.urdf", "robot.urdf");
    let uri = support::uri(&directory.join("piece.sot"));
    let mut client = Client::start();
    assert!(client.open(&uri, &piece).is_empty());
    std::fs::remove_file(&urdf).expect("the copy is removed");
    client.notify(
        "workspace/didChangeWatchedFiles",
        json!({ "changes": [{ "uri": support::uri(&urdf), "type": 3 }] }),
    );
    let diagnostics = client.diagnostics(&uri);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    assert!(diagnostics[0]["message"]
        .as_str()
        .is_some_and(|message| message.contains("cannot read the URDF")));
    // It comes back: the diagnostic clears.
    std::fs::copy(support::repo("models/humanoid30/humanoid30.urdf"), &urdf).expect("a copy");
    client.notify(
        "workspace/didChangeWatchedFiles",
        json!({ "changes": [{ "uri": support::uri(&urdf), "type": 1 }] }),
    );
    assert!(client.diagnostics(&uri).is_empty());
    client.shutdown();
    let _ = std::fs::remove_dir_all(&directory);
}

#[test]
fn a_changed_srdf_rechecks_the_pieces_that_read_it() {
    let directory = std::env::temp_dir().join(format!("sot-lsp-srdf-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("a temporary directory");
    let srdf = directory.join("robot.srdf");
    let published = std::fs::read_to_string(support::repo("models/humanoid30/humanoid30.srdf"))
        .expect("the SRDF");
    std::fs::write(&srdf, &published).expect("a copy");
    let urdf = support::repo("models/humanoid30/humanoid30.urdf");
    let piece = PIECE.replace(
        "urdf \"../models/humanoid30/humanoid30.urdf\" { base: free_flyer }",
        &format!(
            "urdf \"{}\" {{ base: free_flyer, srdf: \"robot.srdf\", start: \"half_sitting\" }}",
            urdf.display()
        ),
    );
    assert!(piece.contains("half_sitting"), "{piece}");
    let uri = support::uri(&directory.join("piece.sot"));
    let mut client = Client::start();
    assert!(client.open(&uri, &piece).is_empty());
    // The state the piece starts in is renamed on disk: the piece is checked again.
    std::fs::write(
        &srdf,
        published.replace("name=\"half_sitting\"", "name=\"crouch\""),
    )
    .expect("the edit");
    client.notify(
        "workspace/didChangeWatchedFiles",
        json!({ "changes": [{ "uri": support::uri(&srdf), "type": 2 }] }),
    );
    let diagnostics = client.diagnostics(&uri);
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    let message = diagnostics[0]["message"].as_str().unwrap_or("");
    assert!(message.contains("half_sitting"), "{message}");
    // Put back: the diagnostic clears.
    std::fs::write(&srdf, &published).expect("the copy back");
    client.notify(
        "workspace/didChangeWatchedFiles",
        json!({ "changes": [{ "uri": support::uri(&srdf), "type": 2 }] }),
    );
    assert!(client.diagnostics(&uri).is_empty());
    client.shutdown();
    let _ = std::fs::remove_dir_all(&directory);
}

/// A small seeded generator (64-bit LCG, Knuth's MMIX constants), so the fuzz is reproducible.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }

    fn below(&mut self, bound: usize) -> usize {
        (self.next() % bound.max(1) as u64) as usize
    }
}

/// Fragments the fuzz inserts: pieces of the language, unbalanced brackets, non-ASCII text and
/// line ends of both kinds.
const FRAGMENTS: &[&str] = &[
    "",
    "{",
    "}",
    "(",
    ")",
    "\"",
    "rb.frame(\"",
    "l_",
    "level ",
    "task x = ",
    "com(",
    "3 cm",
    "é",
    "\u{1F9B6}",
    "\r\n",
    "\n",
    "#",
    "## doc\n",
    ":",
    ",",
    "..",
    "within urdf",
    "at 1 s: ",
];

#[test]
fn seeded_random_edits_never_crash_the_handler() {
    let mut client = Client::start();
    let uri = piece_uri("lsp_fuzz.sot");
    client.open(&uri, PIECE);
    let mut random = Lcg(0x5eed_0019);
    // The client's copy of the text, in UTF-16 units per line, to aim edits inside and outside.
    let mut text: Vec<u16> = PIECE.encode_utf16().collect();
    let methods = [
        "textDocument/hover",
        "textDocument/definition",
        "textDocument/completion",
        "textDocument/references",
        "textDocument/documentSymbol",
        "textDocument/formatting",
        "textDocument/semanticTokens/full",
        "textDocument/prepareRename",
    ];
    let mut next_id = 10_000;
    for version in 2..202 {
        // Edit a range of the text at a random place (sometimes past the end).
        let lines = String::from_utf16_lossy(&text).lines().count() as u32 + 2;
        let line = random.below(lines as usize) as u32;
        let character = random.below(90) as u32;
        let fragment = FRAGMENTS[random.below(FRAGMENTS.len())];
        let delete = random.below(4) as u32;
        client.notify(
            "textDocument/didChange",
            json!({
                "textDocument": { "uri": uri, "version": version },
                "contentChanges": [{
                    "range": {
                        "start": { "line": line, "character": character },
                        "end": { "line": line, "character": character + delete },
                    },
                    "text": fragment,
                }],
            }),
        );
        // Every few edits, resynchronise with a full text, so the fuzz keeps a known text.
        if version % 25 == 0 {
            let cut = random.below(text.len());
            text.truncate(cut);
            let full = String::from_utf16_lossy(&text);
            client.change(&uri, version, &full);
        }
        // Then a burst of requests at random positions; each must get a response that is not an
        // internal error (a panic caught by the server).
        for _ in 0..3 {
            let method = methods[random.below(methods.len())];
            next_id += 1;
            let params = json!({
                "textDocument": { "uri": uri },
                "position": { "line": random.below(lines as usize + 3), "character": random.below(120) },
                "context": { "includeDeclaration": true },
                "newName": "renamed",
                "options": { "tabSize": 4, "insertSpaces": true },
            });
            let id = RequestId::from(next_id);
            client.send(Message::Request(Request::new(
                id.clone(),
                method.to_string(),
                params,
            )));
            let response = client.response(id);
            if let Some(error) = response.error {
                assert_ne!(
                    error.code,
                    lsp_server::ErrorCode::InternalError as i32,
                    "`{method}` failed inside the server at version {version}: {}",
                    error.message
                );
            }
        }
    }
    // A notification the server does not know is ignored.
    client.send(Message::Notification(Notification::new(
        "$/unknown".to_string(),
        json!({}),
    )));
    let symbols = client.request_raw(
        "textDocument/documentSymbol",
        json!({ "textDocument": { "uri": uri } }),
    );
    assert!(symbols.error.is_none());
    client.shutdown();
}
