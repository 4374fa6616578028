//! An LSP client for the end-to-end tests: the server runs on a thread behind an in-memory
//! connection, and the client speaks JSON-RPC to it as an editor would.

#![allow(dead_code)]

use std::path::PathBuf;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use lsp_server::{Connection, Message, Notification, Request, RequestId, Response};
use serde_json::{json, Value};

/// How long a test waits for one message before it fails: generous, as the machine may be busy.
pub const PATIENCE: Duration = Duration::from_secs(30);

/// The path of a repository file, canonical.
pub fn repo(relative: &str) -> PathBuf {
    let root = std::fs::canonicalize(sot_testkit::repo_path(".")).expect("the repository root");
    root.join(relative)
}

/// The `file:` URI of a path (the tests' paths need no escapes).
pub fn uri(path: &std::path::Path) -> String {
    format!("file://{}", path.display())
}

/// The URI of a piece that lives (only in the editor) in the repository's `examples/`, so that
/// `../models/...` finds the robot.
pub fn piece_uri(name: &str) -> String {
    uri(&repo("examples").join(name))
}

/// A client connected to a running server.
pub struct Client {
    connection: Connection,
    server: Option<JoinHandle<()>>,
    next_id: i32,
    /// Notifications received while waiting for something else, in order.
    pending: Vec<Notification>,
}

impl Client {
    /// Starts a server and completes the initialize handshake.
    pub fn start() -> Client {
        Client::start_with(json!({ "capabilities": {} }))
    }

    /// Starts a server, initializing it with `params`.
    pub fn start_with(params: Value) -> Client {
        let (server_side, client_side) = Connection::memory();
        let server = std::thread::spawn(move || {
            sot_lsp::run(server_side).expect("the server ends cleanly");
        });
        let mut client = Client {
            connection: client_side,
            server: Some(server),
            next_id: 0,
            pending: Vec::new(),
        };
        let answer = client.request_raw("initialize", params);
        assert!(
            answer.error.is_none(),
            "initialize failed: {:?}",
            answer.error
        );
        client.notify("initialized", json!({}));
        client
    }

    /// Sends a notification.
    pub fn notify(&self, method: &str, params: Value) {
        self.connection
            .sender
            .send(Message::Notification(Notification::new(
                method.to_string(),
                params,
            )))
            .expect("the server is listening");
    }

    /// Sends any message, as it is.
    pub fn send(&self, message: Message) {
        self.connection
            .sender
            .send(message)
            .expect("the server is listening");
    }

    /// Sends a request and waits for its response, keeping notifications that come first.
    pub fn request_raw(&mut self, method: &str, params: Value) -> Response {
        self.next_id += 1;
        let id = RequestId::from(self.next_id);
        self.send(Message::Request(Request::new(
            id.clone(),
            method.to_string(),
            params,
        )));
        self.response(id)
    }

    /// Waits for the response to `id`.
    pub fn response(&mut self, id: RequestId) -> Response {
        let deadline = Instant::now() + PATIENCE;
        loop {
            match self.receive(deadline) {
                Message::Response(response) if response.id == id => return response,
                Message::Response(_) => {}
                Message::Notification(notification) => self.pending.push(notification),
                // The server's own requests (capability registration): answer them.
                Message::Request(request) => {
                    self.send(Message::Response(Response::new_ok(request.id, Value::Null)))
                }
            }
        }
    }

    /// Sends a request and returns its result, failing the test on an error response.
    pub fn request(&mut self, method: &str, params: Value) -> Value {
        let response = self.request_raw(method, params);
        if let Some(error) = response.error {
            panic!("`{method}` failed: {} {}", error.code, error.message);
        }
        response.result.unwrap_or(Value::Null)
    }

    fn receive(&self, deadline: Instant) -> Message {
        let wait = deadline.saturating_duration_since(Instant::now());
        self.connection
            .receiver
            .recv_timeout(wait)
            .expect("the server answered in time")
    }

    /// Waits for the next notification `method`, returning its parameters.
    pub fn notification(&mut self, method: &str) -> Value {
        if let Some(at) = self.pending.iter().position(|n| n.method == method) {
            return self.pending.remove(at).params;
        }
        let deadline = Instant::now() + PATIENCE;
        loop {
            match self.receive(deadline) {
                Message::Notification(notification) if notification.method == method => {
                    return notification.params
                }
                Message::Notification(notification) => self.pending.push(notification),
                Message::Request(request) => {
                    self.send(Message::Response(Response::new_ok(request.id, Value::Null)))
                }
                Message::Response(_) => {}
            }
        }
    }

    /// Waits for the diagnostics of `uri`, skipping those of other documents.
    pub fn diagnostics(&mut self, uri: &str) -> Vec<Value> {
        loop {
            let params = self.notification("textDocument/publishDiagnostics");
            if params["uri"] == uri {
                return params["diagnostics"]
                    .as_array()
                    .cloned()
                    .unwrap_or_default();
            }
        }
    }

    /// Opens a document and returns its first diagnostics.
    pub fn open(&mut self, uri: &str, text: &str) -> Vec<Value> {
        self.notify(
            "textDocument/didOpen",
            json!({ "textDocument": { "uri": uri, "languageId": "sot", "version": 1, "text": text } }),
        );
        self.diagnostics(uri)
    }

    /// Replaces the whole text of a document.
    pub fn change(&self, uri: &str, version: i32, text: &str) {
        self.notify(
            "textDocument/didChange",
            json!({
                "textDocument": { "uri": uri, "version": version },
                "contentChanges": [{ "text": text }],
            }),
        );
    }

    /// Shuts the server down and waits for its thread.
    pub fn shutdown(mut self) {
        let answer = self.request_raw("shutdown", Value::Null);
        assert!(answer.error.is_none());
        self.notify("exit", Value::Null);
        if let Some(server) = self.server.take() {
            server.join().expect("the server thread did not panic");
        }
    }
}

/// The position (line, UTF-16 column) of the first occurrence of `needle` in `text`, plus
/// `shift` UTF-16 units.
pub fn position_of(text: &str, needle: &str, shift: u32) -> Value {
    let offset = text
        .find(needle)
        .unwrap_or_else(|| panic!("`{needle}` is in the text"));
    let before = &text[..offset];
    let line = before.matches('\n').count();
    let line_start = before.rfind('\n').map_or(0, |at| at + 1);
    let column = text[line_start..offset].encode_utf16().count() as u32 + shift;
    json!({ "line": line, "character": column })
}

/// The parameters of a request at `needle` (plus `shift`) in the document.
pub fn at(uri: &str, text: &str, needle: &str, shift: u32) -> Value {
    json!({ "textDocument": { "uri": uri }, "position": position_of(text, needle, shift) })
}
