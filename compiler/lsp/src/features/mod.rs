//! The requests the server answers, one module per feature, and formatting.

mod completion;
mod definition;
mod highlight;
mod hover;
mod outline;
mod rename;

pub use completion::completion;
pub use definition::definition;
pub use highlight::{legend, semantic_tokens};
pub use hover::hover;
pub use outline::symbols;
pub use rename::{prepare_rename, references, rename};

use lsp_types::TextEdit;

use crate::document::Document;
use crate::server::RequestError;

/// The edit that formats the whole document as `sotc fmt` does; an error when it has syntax
/// errors (which `sotc fmt` refuses too).
pub fn formatting(document: &Document) -> Result<Option<Vec<TextEdit>>, RequestError> {
    let source = document.text.as_str();
    match sot_lang::format::format_source(source) {
        Ok(formatted) if formatted == source => Ok(Some(Vec::new())),
        Ok(formatted) => Ok(Some(vec![TextEdit {
            range: document.lines.range(source, 0, source.len()),
            new_text: formatted,
        }])),
        Err(errors) => Err(RequestError {
            code: lsp_server::ErrorCode::RequestFailed,
            message: format!(
                "the piece has {} syntax error(s); fix them before formatting",
                errors.len()
            ),
        }),
    }
}
