//! Parsing a piece: the whole file at once, or item by item to recover from syntax errors;
//! and again after an edit, reusing the items whose text did not change.

use std::collections::HashMap;

use pest::Parser;

use crate::ast::{Item, Piece};
use crate::comments::{doc_text, scan_comments, Comment};
use crate::lower::Lowerer;
use crate::parser::{Rule, SotParser};
use crate::span::Span;
use crate::syntax_error::SyntaxError;

/// The result of parsing: the items that parsed, all comments, and the syntax errors.
#[derive(Clone, Debug)]
pub struct Parsed {
    /// The items that parsed; items with a syntax error are left out.
    pub piece: Piece,
    /// The comments that are not doc comments of an item, in source order.
    pub comments: Vec<Comment>,
    /// The syntax errors, in source order. Empty when the piece parsed.
    pub errors: Vec<SyntaxError>,
}

/// The words that start a top-level item.
const ITEM_KEYWORDS: &[&str] = &[
    "use", "robot", "let", "frame", "contact", "task", "limit", "stack", "timeline",
];

/// Parses a piece. Never panics: a text that does not parse gives errors, one per broken item.
pub fn parse(source: &str) -> Parsed {
    let mut lowerer = Lowerer {
        offset: 0,
        errors: Vec::new(),
    };
    let mut items: Vec<Item> = Vec::new();
    let mut errors = Vec::new();
    match SotParser::parse(Rule::piece, source) {
        Ok(mut pairs) => {
            let piece = pairs.next().expect("the piece rule");
            for pair in piece.into_inner() {
                if pair.as_rule() != Rule::EOI {
                    items.push(lowerer.item(pair));
                }
            }
        }
        Err(_) => {
            for (start, end) in item_chunks(source) {
                let chunk = &source[start..end];
                lowerer.offset = start;
                match SotParser::parse(Rule::single_item, chunk) {
                    Ok(mut pairs) => {
                        let single = pairs.next().expect("the single item rule");
                        if let Some(pair) = single.into_inner().find(|p| p.as_rule() != Rule::EOI) {
                            items.push(lowerer.item(pair));
                        }
                    }
                    Err(error) => errors.push(SyntaxError::from_pest(&error, start, source)),
                }
            }
        }
    }
    errors.append(&mut lowerer.errors);
    errors.sort_by_key(|error| error.span());
    let comments = attach_docs(source, &mut items);
    let mut piece = Piece {
        items,
        span: Span::new(0, source.len()),
    };
    piece.number_expressions();
    Parsed {
        piece,
        comments,
        errors,
    }
}

/// The items of the last parse of a piece, each parsed alone (at offset 0), by their text:
/// what [`parse_reusing`] keeps from one version of a piece to the next.
#[derive(Clone, Debug, Default)]
pub struct ItemCache {
    items: HashMap<String, Item>,
}

/// Parses a piece as [`parse`] does, with the same result, reusing from `cache` the items whose
/// text is unchanged since the last call (an edit re-parses the items it touches only); the
/// cache is left holding this version's items.
///
/// Each top-level item is parsed alone. When one does not parse, or gives a lowering error,
/// the whole text goes through [`parse`], so that a piece with errors gets exactly its errors.
pub fn parse_reusing(source: &str, cache: &mut ItemCache) -> Parsed {
    let mut kept = HashMap::new();
    let mut items = Vec::new();
    for (start, end) in item_chunks(source) {
        let chunk = &source[start..end];
        let item = match cache
            .items
            .remove(chunk)
            .or_else(|| kept.get(chunk).cloned())
        {
            Some(item) => item,
            None => match parse_alone(chunk) {
                Some(item) => item,
                None => {
                    cache.items = kept;
                    return parse(source);
                }
            },
        };
        let mut placed = item.clone();
        placed.shift(start);
        items.push(placed);
        kept.insert(chunk.to_string(), item);
    }
    cache.items = kept;
    let comments = attach_docs(source, &mut items);
    let mut piece = Piece {
        items,
        span: Span::new(0, source.len()),
    };
    piece.number_expressions();
    Parsed {
        piece,
        comments,
        errors: Vec::new(),
    }
}

/// The one item `chunk` holds, with spans from the chunk's start; `None` when it does not
/// parse as one item or its lowering finds an error.
fn parse_alone(chunk: &str) -> Option<Item> {
    let mut lowerer = Lowerer {
        offset: 0,
        errors: Vec::new(),
    };
    let mut pairs = SotParser::parse(Rule::single_item, chunk).ok()?;
    let single = pairs.next()?;
    let pair = single.into_inner().find(|p| p.as_rule() != Rule::EOI)?;
    let item = lowerer.item(pair);
    lowerer.errors.is_empty().then_some(item)
}

/// Splits `source` into chunks that each hold one top-level item (or stray text).
///
/// A chunk starts at an item keyword that begins a line, either outside all brackets or in
/// the first column (so that an unclosed `{` does not swallow the rest of the file).
fn item_chunks(source: &str) -> Vec<(usize, usize)> {
    let bytes = source.as_bytes();
    let mut starts = Vec::new();
    let mut depth: usize = 0;
    let mut line_start = true;
    let mut index = 0;
    while index < bytes.len() {
        let byte = bytes[index];
        if line_start && byte != b' ' && byte != b'\t' && byte != b'\n' && byte != b'\r' {
            line_start = false;
            let at_column_zero = index == 0 || bytes[index - 1] == b'\n';
            if (depth == 0 || at_column_zero) && starts_item(&source[index..]) {
                starts.push(index);
                depth = 0;
            }
        }
        match byte {
            b'\n' => line_start = true,
            b'"' => {
                index += 1;
                while index < bytes.len() && bytes[index] != b'"' && bytes[index] != b'\n' {
                    index += if bytes[index] == b'\\' { 2 } else { 1 };
                }
                if index < bytes.len() && bytes[index] == b'\n' {
                    line_start = true;
                }
            }
            b'#' => {
                while index + 1 < bytes.len() && bytes[index + 1] != b'\n' {
                    index += 1;
                }
            }
            b'{' | b'(' | b'[' => depth += 1,
            b'}' | b')' | b']' => depth = depth.saturating_sub(1),
            _ => {}
        }
        index += 1;
    }
    let mut chunks = Vec::new();
    let first = starts.first().copied().unwrap_or(source.len());
    if !only_trivia(&source[..first]) {
        chunks.push((0, first));
    }
    for (position, &start) in starts.iter().enumerate() {
        let end = starts.get(position + 1).copied().unwrap_or(source.len());
        chunks.push((start, end));
    }
    chunks
}

/// Whether `text` starts with an item keyword followed by a non-name character.
fn starts_item(text: &str) -> bool {
    ITEM_KEYWORDS.iter().any(|keyword| {
        text.starts_with(keyword)
            && !text[keyword.len()..].starts_with(|c: char| c.is_ascii_alphanumeric() || c == '_')
    })
}

/// Whether `text` holds only whitespace and comments.
fn only_trivia(text: &str) -> bool {
    text.lines()
        .all(|line| line.trim().is_empty() || line.trim_start().starts_with('#'))
}

/// Moves the `##` comments right above each item into its docs; returns the other comments.
fn attach_docs(source: &str, items: &mut [Item]) -> Vec<Comment> {
    let comments = scan_comments(source);
    let mut attached = vec![false; comments.len()];
    for item in items.iter_mut() {
        let mut boundary = item.span.start;
        let mut docs = Vec::new();
        let before = comments.partition_point(|comment| comment.span.start < item.span.start);
        for index in (0..before).rev() {
            let comment = &comments[index];
            let gap = &source[comment.span.end..boundary];
            let adjacent = gap.trim().is_empty() && gap.matches('\n').count() <= 1;
            let starts_line = source[..comment.span.start]
                .rsplit('\n')
                .next()
                .is_none_or(|prefix| prefix.trim().is_empty());
            if !(comment.is_doc() && adjacent && starts_line) {
                break;
            }
            attached[index] = true;
            docs.push(doc_text(comment));
            boundary = comment.span.start;
        }
        docs.reverse();
        item.docs = docs;
    }
    comments
        .into_iter()
        .zip(attached)
        .filter(|(_, attached)| !attached)
        .map(|(comment, _)| comment)
        .collect()
}
