//! Semantic tokens: every token of the text classified, parsed or not; declared names by
//! what they declare, declarations marked.

use lsp_types::{
    SemanticToken, SemanticTokenModifier, SemanticTokenType, SemanticTokens, SemanticTokensLegend,
    SemanticTokensResult,
};

use crate::document::Document;
use crate::index::NameKind;
use crate::tokens::{tokenize, TokenKind};

/// The token types, in the order of the legend.
pub const TOKEN_TYPES: &[SemanticTokenType] = &[
    SemanticTokenType::KEYWORD,
    SemanticTokenType::NUMBER,
    SemanticTokenType::STRING,
    SemanticTokenType::COMMENT,
    SemanticTokenType::FUNCTION,
    SemanticTokenType::PROPERTY,
    SemanticTokenType::VARIABLE,
    SemanticTokenType::NAMESPACE,
    SemanticTokenType::STRUCT,
    SemanticTokenType::INTERFACE,
    SemanticTokenType::CLASS,
    SemanticTokenType::ENUM,
    SemanticTokenType::ENUM_MEMBER,
    SemanticTokenType::OPERATOR,
];

/// The token modifiers, in the order of the legend.
pub const TOKEN_MODIFIERS: &[SemanticTokenModifier] = &[
    SemanticTokenModifier::DECLARATION,
    SemanticTokenModifier::READONLY,
    SemanticTokenModifier::DOCUMENTATION,
];

/// The legend the server announces.
pub fn legend() -> SemanticTokensLegend {
    SemanticTokensLegend {
        token_types: TOKEN_TYPES.to_vec(),
        token_modifiers: TOKEN_MODIFIERS.to_vec(),
    }
}

/// The words that are keywords of the language.
pub const KEYWORDS: &[&str] = &[
    "use", "as", "robot", "urdf", "let", "frame", "contact", "task", "limit", "stack", "level",
    "weight", "damping", "timeline", "at", "from", "to", "over", "release", "insert", "remove",
    "move", "before", "after", "with", "follows", "end", "flight", "within", "initial", "spline",
];

fn type_index(kind: SemanticTokenType) -> u32 {
    TOKEN_TYPES.iter().position(|t| *t == kind).unwrap_or(0) as u32
}

const DECLARATION: u32 = 1;
const READONLY: u32 = 2;
const DOCUMENTATION: u32 = 4;

/// The semantic tokens of the whole document.
pub fn semantic_tokens(document: &Document) -> Option<SemanticTokensResult> {
    let source = document.text.as_str();
    let tokens = tokenize(source);
    let index = document.analysis.as_ref().map(|analysis| &analysis.index);
    let mut data = Vec::new();
    let (mut last_line, mut last_start) = (0u32, 0u32);
    let significant: Vec<_> = tokens
        .iter()
        .filter(|t| !t.is_trivia() || t.kind != TokenKind::Whitespace)
        .collect();
    for (at, token) in significant.iter().enumerate() {
        let text = token.text(source);
        let previous = significant[..at].iter().rev().find(|t| !t.is_trivia());
        let next = significant[at + 1..].iter().find(|t| !t.is_trivia());
        let (kind, modifiers) = match token.kind {
            TokenKind::Whitespace => continue,
            TokenKind::Comment => (SemanticTokenType::COMMENT, 0),
            TokenKind::DocComment => (SemanticTokenType::COMMENT, DOCUMENTATION),
            TokenKind::String => (SemanticTokenType::STRING, 0),
            TokenKind::Number => (SemanticTokenType::NUMBER, 0),
            TokenKind::Punct => match text {
                "+" | "-" | "*" | "/" | "<=" | ">=" | ".." | "=" => {
                    (SemanticTokenType::OPERATOR, 0)
                }
                _ => continue,
            },
            TokenKind::Ident => {
                let unit = previous.is_some_and(|p| {
                    p.kind == TokenKind::Number
                        || (p.text(source) == "/"
                            && significant[..at]
                                .iter()
                                .rev()
                                .filter(|t| !t.is_trivia())
                                .nth(1)
                                .is_some_and(|u| u.kind == TokenKind::Ident))
                });
                let declared = index.and_then(|index| index.declaration(text));
                let declaration = index.is_some_and(|index| {
                    index
                        .declarations
                        .iter()
                        .any(|decl| !decl.imported && decl.name.span == token.span)
                });
                let mark = if declaration { DECLARATION } else { 0 };
                if previous.is_some_and(|p| p.kind == TokenKind::Number)
                    || (unit
                        && declared.is_none()
                        && sot_lang::units::UNIT_SYMBOLS
                            .iter()
                            .any(|(symbol, _, _)| *symbol == text))
                {
                    (SemanticTokenType::ENUM_MEMBER, 0)
                } else if KEYWORDS.contains(&text) {
                    (SemanticTokenType::KEYWORD, 0)
                } else if let Some(declared) = declared {
                    match declared.kind {
                        NameKind::Robot => (SemanticTokenType::NAMESPACE, mark),
                        NameKind::Let => (SemanticTokenType::VARIABLE, mark | READONLY),
                        NameKind::Frame => (SemanticTokenType::STRUCT, mark),
                        NameKind::Contact => (SemanticTokenType::INTERFACE, mark),
                        NameKind::Task => (SemanticTokenType::CLASS, mark),
                        NameKind::Limit => (SemanticTokenType::ENUM, mark),
                        NameKind::Stack => (SemanticTokenType::NAMESPACE, mark),
                    }
                } else if next.is_some_and(|n| n.text(source) == "(") {
                    (SemanticTokenType::FUNCTION, 0)
                } else if next.is_some_and(|n| n.text(source) == ":") {
                    (SemanticTokenType::PROPERTY, 0)
                } else {
                    (SemanticTokenType::VARIABLE, 0)
                }
            }
        };
        let start = document.lines.position(source, token.span.start);
        let length = text.encode_utf16().count() as u32;
        let delta_line = start.line - last_line;
        let delta_start = if delta_line == 0 {
            start.character - last_start
        } else {
            start.character
        };
        data.push(SemanticToken {
            delta_line,
            delta_start,
            length,
            token_type: type_index(kind),
            token_modifiers_bitset: modifiers,
        });
        last_line = start.line;
        last_start = start.character;
    }
    Some(SemanticTokensResult::Tokens(SemanticTokens {
        result_id: None,
        data,
    }))
}
