//! Find references and rename of the names a piece declares.

use std::collections::HashMap;

use lsp_types::{Location, Position, PrepareRenameResponse, TextEdit, WorkspaceEdit};

use crate::document::Document;
use crate::server::{offset_of, RequestError};

/// The places that name the name at `position`.
pub fn references(
    document: &Document,
    position: Position,
    include_declaration: bool,
) -> Result<Option<Vec<Location>>, RequestError> {
    let offset = offset_of(document, position)?;
    let Some(analysis) = &document.analysis else {
        return Ok(None);
    };
    let Some(ident) = analysis.index.name_at(offset) else {
        return Ok(None);
    };
    let declaration = analysis.index.declaration(&ident.name).map(|d| d.name.span);
    let source = document.text.as_str();
    let locations = analysis
        .index
        .occurrences(&ident.name)
        .into_iter()
        .filter(|span| include_declaration || Some(*span) != declaration)
        .map(|span| {
            Location::new(
                document.uri.clone(),
                document.lines.range(source, span.start, span.end),
            )
        })
        .collect();
    Ok(Some(locations))
}

/// The range of the name at `position`, when it can be renamed: a name the piece declares.
pub fn prepare_rename(
    document: &Document,
    position: Position,
) -> Result<Option<PrepareRenameResponse>, RequestError> {
    let offset = offset_of(document, position)?;
    let Some(analysis) = &document.analysis else {
        return Ok(None);
    };
    let Some(ident) = analysis.index.name_at(offset) else {
        return Ok(None);
    };
    if analysis
        .index
        .declaration(&ident.name)
        .is_some_and(|declaration| declaration.imported)
    {
        return Err(RequestError::invalid(format!(
            "`{}` comes from the standard library; rename it in the piece by declaring your own",
            ident.name
        )));
    }
    let span = ident.span;
    Ok(Some(PrepareRenameResponse::Range(document.lines.range(
        &document.text,
        span.start,
        span.end,
    ))))
}

/// The edits that rename the name at `position` to `new_name`.
pub fn rename(
    document: &Document,
    position: Position,
    new_name: &str,
) -> Result<Option<WorkspaceEdit>, RequestError> {
    let valid = new_name.starts_with(|c: char| c.is_ascii_alphabetic() || c == '_')
        && new_name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !valid {
        return Err(RequestError::invalid(format!(
            "`{new_name}` is not a name: use letters, digits and `_`, starting with a letter"
        )));
    }
    prepare_rename(document, position)?;
    let offset = offset_of(document, position)?;
    let Some(analysis) = &document.analysis else {
        return Ok(None);
    };
    let Some(ident) = analysis.index.name_at(offset) else {
        return Ok(None);
    };
    if new_name != ident.name && analysis.index.declaration(new_name).is_some() {
        return Err(RequestError::invalid(format!(
            "the piece already declares `{new_name}`"
        )));
    }
    let source = document.text.as_str();
    let edits = analysis
        .index
        .occurrences(&ident.name)
        .into_iter()
        .map(|span| TextEdit {
            range: document.lines.range(source, span.start, span.end),
            new_text: new_name.to_string(),
        })
        .collect();
    Ok(Some(WorkspaceEdit {
        changes: Some(HashMap::from([(document.uri.clone(), edits)])),
        ..WorkspaceEdit::default()
    }))
}
