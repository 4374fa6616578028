//! The server's main loop: the documents, the debounced analyses, the dispatch of requests and
//! notifications, in the order the client sent them.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use crossbeam_channel::RecvTimeoutError;
use lsp_server::{Connection, ErrorCode, Message, Notification, Request, RequestId, Response};
use lsp_types::notification::{
    DidChangeTextDocument, DidChangeWatchedFiles, DidCloseTextDocument, DidOpenTextDocument,
    DidSaveTextDocument, LogMessage, Notification as _, PublishDiagnostics,
};
use lsp_types::request::{
    Completion, DocumentSymbolRequest, Formatting, GotoDefinition, HoverRequest,
    PrepareRenameRequest, References, RegisterCapability, Rename, Request as _,
    SemanticTokensFullRequest,
};
use lsp_types::{
    DidChangeTextDocumentParams, DidChangeWatchedFilesParams,
    DidChangeWatchedFilesRegistrationOptions, DidCloseTextDocumentParams,
    DidOpenTextDocumentParams, FileSystemWatcher, GlobPattern, InitializeParams, LogMessageParams,
    MessageType, Position, PublishDiagnosticsParams, Registration, RegistrationParams, Uri,
};
use serde::de::DeserializeOwned;
use serde_json::Value;

use crate::analysis::{analyze, Analysis};
use crate::document::Document;
use crate::text::uri_to_path;
use crate::{capabilities, features};

/// How long the server waits after a change before it analyses and publishes diagnostics:
/// long enough that a burst of keystrokes gives one analysis, short enough to feel immediate.
pub const DEBOUNCE: Duration = Duration::from_millis(60);

/// A failed request: the error code and message of the response.
pub struct RequestError {
    /// The JSON-RPC error code.
    pub code: ErrorCode,
    /// The message.
    pub message: String,
}

impl RequestError {
    /// An invalid-params error.
    pub fn invalid(message: impl Into<String>) -> RequestError {
        RequestError {
            code: ErrorCode::InvalidParams,
            message: message.into(),
        }
    }
}

/// The state of the server.
pub struct Server {
    sender: crossbeam_channel::Sender<Message>,
    /// The open documents by URI text.
    documents: HashMap<String, Document>,
    /// When the dirty documents are analysed, if any is.
    deadline: Option<Instant>,
    /// The id of the next request the server sends.
    next_request: i32,
}

impl Server {
    /// A server that answers on `sender`.
    pub fn new(sender: crossbeam_channel::Sender<Message>) -> Server {
        Server {
            sender,
            documents: HashMap::new(),
            deadline: None,
            next_request: 0,
        }
    }

    /// Serves `connection` after the initialize handshake, until `shutdown` and `exit`.
    pub fn serve(
        mut self,
        connection: &Connection,
        params: &InitializeParams,
    ) -> Result<(), lsp_server::ProtocolError> {
        self.register_watchers(params);
        loop {
            let message = match self.deadline {
                Some(deadline) => {
                    let wait = deadline.saturating_duration_since(Instant::now());
                    match connection.receiver.recv_timeout(wait) {
                        Ok(message) => Some(message),
                        Err(RecvTimeoutError::Timeout) => None,
                        Err(RecvTimeoutError::Disconnected) => return Ok(()),
                    }
                }
                None => match connection.receiver.recv() {
                    Ok(message) => Some(message),
                    Err(_) => return Ok(()),
                },
            };
            match message {
                None => self.publish_dirty(),
                Some(Message::Request(request)) => {
                    if connection.handle_shutdown(&request)? {
                        return Ok(());
                    }
                    self.request(request);
                }
                Some(Message::Notification(notification)) => {
                    if notification.method == "exit" {
                        return Ok(());
                    }
                    self.notification(notification);
                }
                Some(Message::Response(_)) => {}
            }
        }
    }

    /// Asks the client to tell the server when a robot description or trajectory changes on
    /// disk, when the client can.
    fn register_watchers(&mut self, params: &InitializeParams) {
        let dynamic = params
            .capabilities
            .workspace
            .as_ref()
            .and_then(|workspace| workspace.did_change_watched_files)
            .and_then(|watched| watched.dynamic_registration)
            .unwrap_or(false);
        if !dynamic {
            return;
        }
        let options = DidChangeWatchedFilesRegistrationOptions {
            watchers: vec![FileSystemWatcher {
                glob_pattern: GlobPattern::String("**/*.{urdf,srdf,csv,bvh}".to_string()),
                kind: None,
            }],
        };
        let registration = Registration {
            id: "sot-robot-files".to_string(),
            method: DidChangeWatchedFiles::METHOD.to_string(),
            register_options: serde_json::to_value(options).ok(),
        };
        self.next_request += 1;
        let request = Request::new(
            RequestId::from(self.next_request),
            RegisterCapability::METHOD.to_string(),
            RegistrationParams {
                registrations: vec![registration],
            },
        );
        self.send(request.into());
    }

    fn send(&self, message: Message) {
        // The client hung up: the main loop sees the closed channel next.
        let _ = self.sender.send(message);
    }

    /// Sends a log message to the client.
    pub fn log(&self, typ: MessageType, message: String) {
        self.send(
            Notification::new(
                LogMessage::METHOD.to_string(),
                LogMessageParams { typ, message },
            )
            .into(),
        );
    }

    fn request(&mut self, request: Request) {
        let id = request.id.clone();
        let method = request.method.clone();
        let outcome = catch_unwind(AssertUnwindSafe(|| self.dispatch(&request)));
        let response = match outcome {
            Ok(Ok(result)) => Response::new_ok(id, result),
            Ok(Err(error)) => Response::new_err(id, error.code as i32, error.message),
            Err(_) => Response::new_err(
                id,
                ErrorCode::InternalError as i32,
                format!("the server failed on `{method}`; please report it with the piece"),
            ),
        };
        self.send(response.into());
    }

    fn dispatch(&mut self, request: &Request) -> Result<Value, RequestError> {
        match request.method.as_str() {
            HoverRequest::METHOD => {
                let params: lsp_types::HoverParams = params(request)?;
                let position = params.text_document_position_params;
                let document = self.fresh(&position.text_document.uri)?;
                to_value(features::hover(document, position.position))
            }
            GotoDefinition::METHOD => {
                let params: lsp_types::GotoDefinitionParams = params(request)?;
                let position = params.text_document_position_params;
                let document = self.fresh(&position.text_document.uri)?;
                to_value(features::definition(document, position.position))
            }
            Completion::METHOD => {
                let params: lsp_types::CompletionParams = params(request)?;
                let position = params.text_document_position;
                // Completion reads the latest analysis, even of an older text: while the user
                // types, the names change less often than the text.
                let document = self.document(&position.text_document.uri)?;
                to_value(features::completion(document, position.position))
            }
            Formatting::METHOD => {
                let params: lsp_types::DocumentFormattingParams = params(request)?;
                let document = self.document(&params.text_document.uri)?;
                to_value(features::formatting(document))
            }
            DocumentSymbolRequest::METHOD => {
                let params: lsp_types::DocumentSymbolParams = params(request)?;
                let document = self.fresh(&params.text_document.uri)?;
                to_value(features::symbols(document))
            }
            References::METHOD => {
                let params: lsp_types::ReferenceParams = params(request)?;
                let position = params.text_document_position;
                let document = self.fresh(&position.text_document.uri)?;
                to_value(features::references(
                    document,
                    position.position,
                    params.context.include_declaration,
                ))
            }
            PrepareRenameRequest::METHOD => {
                let params: lsp_types::TextDocumentPositionParams = params(request)?;
                let document = self.fresh(&params.text_document.uri)?;
                to_value(features::prepare_rename(document, params.position))
            }
            Rename::METHOD => {
                let params: lsp_types::RenameParams = params(request)?;
                let position = params.text_document_position;
                let document = self.fresh(&position.text_document.uri)?;
                to_value(features::rename(
                    document,
                    position.position,
                    &params.new_name,
                ))
            }
            SemanticTokensFullRequest::METHOD => {
                let params: lsp_types::SemanticTokensParams = params(request)?;
                let document = self.fresh(&params.text_document.uri)?;
                to_value(Ok(features::semantic_tokens(document)))
            }
            other => Err(RequestError {
                code: ErrorCode::MethodNotFound,
                message: format!("the sot server does not answer `{other}`"),
            }),
        }
    }

    /// The open document `uri`.
    fn document(&self, uri: &Uri) -> Result<&Document, RequestError> {
        self.documents
            .get(uri.as_str())
            .ok_or_else(|| RequestError::invalid(format!("`{}` is not open", uri.as_str())))
    }

    /// The open document `uri`, analysed if it changed since its last analysis.
    fn fresh(&mut self, uri: &Uri) -> Result<&Document, RequestError> {
        self.document(uri)?;
        if self.documents[uri.as_str()].dirty {
            self.analyze(uri.as_str());
        }
        self.document(uri)
    }

    fn notification(&mut self, notification: Notification) {
        let method = notification.method.clone();
        let outcome = catch_unwind(AssertUnwindSafe(|| self.notify(notification)));
        match outcome {
            Ok(Ok(())) => {}
            Ok(Err(message)) => self.log(MessageType::WARNING, message),
            Err(_) => self.log(
                MessageType::ERROR,
                format!("the server failed on `{method}`; please report it with the piece"),
            ),
        }
    }

    fn notify(&mut self, notification: Notification) -> Result<(), String> {
        let method = notification.method.clone();
        let bad = |error: lsp_server::ExtractError<Notification>| {
            format!("ignored a malformed `{method}` notification: {error:?}")
        };
        match notification.method.as_str() {
            DidOpenTextDocument::METHOD => {
                let params: DidOpenTextDocumentParams = notification
                    .extract(DidOpenTextDocument::METHOD)
                    .map_err(bad)?;
                let document = params.text_document;
                let key = document.uri.as_str().to_string();
                self.documents.insert(
                    key.clone(),
                    Document::new(document.uri, document.text, document.version),
                );
                self.dependents_changed(&key);
                self.analyze(&key);
                self.publish(&key);
            }
            DidChangeTextDocument::METHOD => {
                let params: DidChangeTextDocumentParams = notification
                    .extract(DidChangeTextDocument::METHOD)
                    .map_err(bad)?;
                let key = params.text_document.uri.as_str().to_string();
                let Some(document) = self.documents.get_mut(&key) else {
                    return Err(format!("ignored a change of `{key}`, which is not open"));
                };
                document
                    .apply(params.content_changes, params.text_document.version)
                    .map_err(|error| format!("ignored a change of `{key}`: {}", error.0))?;
                self.dependents_changed(&key);
                self.deadline = Some(Instant::now() + DEBOUNCE);
            }
            DidCloseTextDocument::METHOD => {
                let params: DidCloseTextDocumentParams = notification
                    .extract(DidCloseTextDocument::METHOD)
                    .map_err(bad)?;
                let key = params.text_document.uri.as_str().to_string();
                if let Some(document) = self.documents.remove(&key) {
                    if document.is_piece() {
                        self.send_diagnostics(&document.uri, Vec::new(), None);
                    }
                    self.dependents_changed(&key);
                }
            }
            DidSaveTextDocument::METHOD => {}
            DidChangeWatchedFiles::METHOD => {
                let params: DidChangeWatchedFilesParams = notification
                    .extract(DidChangeWatchedFiles::METHOD)
                    .map_err(bad)?;
                for change in params.changes {
                    self.dependents_changed(change.uri.as_str());
                }
                self.publish_dirty();
            }
            _ => {}
        }
        Ok(())
    }

    /// Marks dirty the pieces that read the file `key` (a URI), and schedules their analysis.
    fn dependents_changed(&mut self, key: &str) {
        let Some(path) = key.parse::<Uri>().ok().and_then(|uri| uri_to_path(&uri)) else {
            return;
        };
        let mut any = false;
        for document in self.documents.values_mut() {
            let reads = document
                .analysis
                .as_ref()
                .is_some_and(|analysis| analysis.files.iter().any(|file| same_file(file, &path)));
            if reads {
                document.dirty = true;
                any = true;
            }
        }
        if any && self.deadline.is_none() {
            self.deadline = Some(Instant::now() + DEBOUNCE);
        }
    }

    /// Analyses the document `key` if it is a piece.
    fn analyze(&mut self, key: &str) {
        drop(self.analyze_keeping_old(key));
    }

    /// Analyses the document `key` if it is a piece, and returns its previous analysis: the
    /// caller drops it after publishing, as freeing a large piece's tree takes a few
    /// milliseconds that the diagnostics need not wait for.
    fn analyze_keeping_old(&mut self, key: &str) -> Option<Analysis> {
        let document = self.documents.get_mut(key)?;
        if !document.is_piece() {
            document.dirty = false;
            return None;
        }
        let cached = document
            .analysis
            .as_mut()
            .and_then(|analysis| analysis.robot.take());
        let path = document.path();
        let text = std::mem::take(&mut document.text);
        let mut items = std::mem::take(&mut document.items);
        let documents = &self.documents;
        let read = |file: &Path| -> std::io::Result<String> {
            let open = documents.values().find(|open| {
                open.path()
                    .is_some_and(|open_path| same_file(&open_path, file))
            });
            match open {
                Some(open) => Ok(open.text.clone()),
                None => std::fs::read_to_string(file),
            }
        };
        let analysis = analyze(&text, path.as_deref(), &read, cached, &mut items);
        let document = self.documents.get_mut(key).expect("the document analysed");
        document.text = text;
        document.items = items;
        document.dirty = false;
        document.analysis.replace(analysis)
    }

    /// Analyses every dirty piece and publishes its diagnostics.
    fn publish_dirty(&mut self) {
        self.deadline = None;
        let dirty: Vec<String> = self
            .documents
            .iter()
            .filter(|(_, document)| document.dirty)
            .map(|(key, _)| key.clone())
            .collect();
        for key in dirty {
            let old = self.analyze_keeping_old(&key);
            self.publish(&key);
            drop(old);
        }
    }

    fn publish(&self, key: &str) {
        let Some(document) = self.documents.get(key) else {
            return;
        };
        let Some(analysis) = &document.analysis else {
            return;
        };
        let diagnostics = crate::diagnostics::diagnostics(analysis, &document.text, &document.uri);
        self.send_diagnostics(&document.uri, diagnostics, Some(document.version));
    }

    fn send_diagnostics(
        &self,
        uri: &Uri,
        diagnostics: Vec<lsp_types::Diagnostic>,
        version: Option<i32>,
    ) {
        self.send(
            Notification::new(
                PublishDiagnostics::METHOD.to_string(),
                PublishDiagnosticsParams {
                    uri: uri.clone(),
                    diagnostics,
                    version,
                },
            )
            .into(),
        );
    }
}

/// Whether two paths name the same file (compared as written, then canonicalised).
fn same_file(a: &Path, b: &Path) -> bool {
    a == b || canonical(a).is_some_and(|a| Some(a) == canonical(b))
}

fn canonical(path: &Path) -> Option<PathBuf> {
    std::fs::canonicalize(path).ok()
}

/// A handler's answer as JSON.
fn to_value<T: serde::Serialize>(value: Result<T, RequestError>) -> Result<Value, RequestError> {
    value.map(|value| serde_json::to_value(value).unwrap_or(Value::Null))
}

/// The parameters of a request, or an invalid-params error.
fn params<P: DeserializeOwned>(request: &Request) -> Result<P, RequestError> {
    serde_json::from_value(request.params.clone()).map_err(|error| {
        RequestError::invalid(format!(
            "malformed `{}` parameters: {error}",
            request.method
        ))
    })
}

/// Serves `connection`: the initialize handshake with the server's capabilities, then the main
/// loop until `shutdown` and `exit`.
pub fn run(connection: Connection) -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let capabilities = serde_json::to_value(capabilities::capabilities())?;
    let params = connection.initialize(capabilities)?;
    let params: InitializeParams = serde_json::from_value(params).unwrap_or_default();
    Server::new(connection.sender.clone()).serve(&connection, &params)?;
    Ok(())
}

/// Offsets of a position in a document, or an invalid-params error when it is past the end.
pub fn offset_of(document: &Document, position: Position) -> Result<usize, RequestError> {
    document
        .lines
        .offset(&document.text, position)
        .ok_or_else(|| {
            RequestError::invalid(format!(
                "the position {}:{} is past the end of the document",
                position.line, position.character
            ))
        })
}
