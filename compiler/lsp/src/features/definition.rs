//! Go to definition: a name to its declaration (in the piece, or in the read-only copy of its
//! stdlib module), a robot call's string to the URDF element, `use std::m` to the module.

use lsp_types::{GotoDefinitionResponse, Location, Position, Range, Uri};

use crate::document::Document;
use crate::server::{offset_of, RequestError};
use crate::stdlib::StdModule;
use crate::text::{path_to_uri, LineIndex};
use crate::tokens::tokenize;

/// The definition at `position`, or `None`.
pub fn definition(
    document: &Document,
    position: Position,
) -> Result<Option<GotoDefinitionResponse>, RequestError> {
    let offset = offset_of(document, position)?;
    let Some(analysis) = &document.analysis else {
        return Ok(None);
    };
    let source = document.text.as_str();
    if let Some(ident) = analysis.index.name_at(offset) {
        if let Some(declaration) = analysis.index.declaration(&ident.name) {
            if !declaration.imported {
                let span = declaration.name.span;
                return Ok(Some(GotoDefinitionResponse::Scalar(Location::new(
                    document.uri.clone(),
                    document.lines.range(source, span.start, span.end),
                ))));
            }
            if let Some((module, item)) = crate::stdlib::declaration(&ident.name) {
                let span = item.name().map_or(item.span, |name| name.span);
                return Ok(module_location(module, span.start, span.end));
            }
        }
    }
    if let (Some(call), Some(robot)) = (analysis.index.robot_call_at(offset), &analysis.robot) {
        let Some((start, end)) = robot.element(&call.name) else {
            return Ok(None);
        };
        let Some(uri) = path_to_uri(&robot.path) else {
            return Ok(None);
        };
        let lines = LineIndex::new(&robot.text);
        return Ok(Some(GotoDefinitionResponse::Scalar(Location::new(
            uri,
            lines.range(&robot.text, start, end),
        ))));
    }
    // `use std::module`: the module's file.
    let tokens = tokenize(source);
    let significant: Vec<_> = tokens.iter().filter(|token| !token.is_trivia()).collect();
    for (at, token) in significant.iter().enumerate() {
        if token.span.start <= offset && offset <= token.span.end && at >= 2 {
            let qualified = significant[at - 1].text(source) == "::"
                && significant[at - 2].text(source) == "std";
            if qualified {
                if let Some(module) = crate::stdlib::module(token.text(source)) {
                    return Ok(module_location(module, 0, 0));
                }
            }
        }
    }
    Ok(None)
}

fn module_location(module: &StdModule, start: usize, end: usize) -> Option<GotoDefinitionResponse> {
    let path = module.file()?;
    let uri: Uri = path_to_uri(&path)?;
    let lines = LineIndex::new(module.source);
    let range: Range = lines.range(module.source, start, end);
    Some(GotoDefinitionResponse::Scalar(Location::new(uri, range)))
}
