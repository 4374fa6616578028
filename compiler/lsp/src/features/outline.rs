//! Document symbols: the outline of a piece (robot, constants, frames, contacts, tasks,
//! limits, stacks with their levels, the timeline with its entries).

use lsp_types::{DocumentSymbol, DocumentSymbolResponse, SymbolKind};
use sot_lang::ast::{ItemKind, When};
use sot_lang::Span;

use crate::document::Document;
use crate::server::RequestError;

/// The outline of the document.
pub fn symbols(document: &Document) -> Result<Option<DocumentSymbolResponse>, RequestError> {
    let Some(analysis) = &document.analysis else {
        return Ok(None);
    };
    let source = document.text.as_str();
    let range = |span: Span| document.lines.range(source, span.start, span.end);
    let written = |span: Span, name: &str| source.get(span.start..span.end) == Some(name);
    let mut symbols = Vec::new();
    for item in &analysis.piece.items {
        // Items of a `use std::...` are not written in the piece.
        if let Some(name) = item.name() {
            if !written(name.span, &name.name) {
                continue;
            }
        }
        let (name, kind, selection, children) = match &item.kind {
            ItemKind::Use(_) => continue,
            ItemKind::Timeline(timeline) => {
                let children = timeline
                    .entries
                    .iter()
                    .map(|entry| {
                        let when = match &entry.when {
                            When::At(time) => format!("at {}", text(source, time.span)),
                            When::During(from, to) => format!(
                                "from {} to {}",
                                text(source, from.span),
                                text(source, to.span)
                            ),
                        };
                        symbol(
                            when,
                            SymbolKind::EVENT,
                            range(entry.span),
                            range(entry.span),
                            None,
                        )
                    })
                    .collect();
                (
                    "timeline".to_string(),
                    SymbolKind::EVENT,
                    item.span,
                    Some(children),
                )
            }
            ItemKind::Stack(stack) => {
                let children = stack
                    .levels
                    .iter()
                    .enumerate()
                    .map(|(index, level)| {
                        let entries: Vec<&str> =
                            level.entries.iter().map(|e| e.name.name.as_str()).collect();
                        symbol(
                            format!("level {}: {}", index + 1, entries.join(", ")),
                            SymbolKind::ARRAY,
                            range(level.span),
                            range(level.span),
                            None,
                        )
                    })
                    .collect();
                (
                    stack.name.name.clone(),
                    SymbolKind::STRUCT,
                    stack.name.span,
                    Some(children),
                )
            }
            ItemKind::Robot(robot) => (
                robot.name.name.clone(),
                SymbolKind::MODULE,
                robot.name.span,
                None,
            ),
            ItemKind::Let(binding) => (
                binding.name.name.clone(),
                SymbolKind::CONSTANT,
                binding.name.span,
                None,
            ),
            ItemKind::Frame(binding) => (
                binding.name.name.clone(),
                SymbolKind::OBJECT,
                binding.name.span,
                None,
            ),
            ItemKind::Contact(binding) => (
                binding.name.name.clone(),
                SymbolKind::INTERFACE,
                binding.name.span,
                None,
            ),
            ItemKind::Task(binding) => (
                binding.name.name.clone(),
                SymbolKind::FUNCTION,
                binding.name.span,
                None,
            ),
            ItemKind::Limit(limit) => (
                limit.name.name.clone(),
                SymbolKind::OPERATOR,
                limit.name.span,
                None,
            ),
        };
        let mut entry = symbol(name, kind, range(item.span), range(selection), children);
        entry.detail = Some(item.keyword().to_string());
        symbols.push(entry);
    }
    Ok(Some(DocumentSymbolResponse::Nested(symbols)))
}

fn text(source: &str, span: Span) -> &str {
    source.get(span.start..span.end).unwrap_or("")
}

#[allow(deprecated)]
fn symbol(
    name: String,
    kind: SymbolKind,
    range: lsp_types::Range,
    selection_range: lsp_types::Range,
    children: Option<Vec<DocumentSymbol>>,
) -> DocumentSymbol {
    DocumentSymbol {
        name,
        detail: None,
        kind,
        tags: None,
        deprecated: None,
        range,
        selection_range,
        children,
    }
}
