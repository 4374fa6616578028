//! Completion from the text before the cursor, read as tokens, so that it works in a piece
//! that does not parse: keywords in context, the piece's names of the right kind, properties
//! of the enclosing item, units after a number, URDF names inside `rb.frame("`, `rb.link("`
//! and `rb.joints("`. Names come from the latest analysis, which may be of an older text.

use lsp_types::{CompletionItem, CompletionItemKind, CompletionResponse, Position};
use sot_lang::units::UNIT_SYMBOLS;

use crate::document::Document;
use crate::index::NameKind;
use crate::server::{offset_of, RequestError};
use crate::tokens::{tokenize, Token, TokenKind};

/// The words that start a top-level item.
const ITEM_KEYWORDS: &[&str] = &[
    "use", "robot", "let", "frame", "contact", "task", "limit", "stack", "timeline",
];

/// The words that start a timeline action.
const ACTION_KEYWORDS: &[&str] = &[
    "contact", "release", "insert", "remove", "move", "stack", "end", "flight",
];

/// The properties of each item that takes a block: key and what it holds.
const PROPERTIES: &[(&str, &[(&str, &str)])] = &[
    (
        "task",
        &[
            ("kp", "the proportional gain, a positive plain number"),
            ("kv", "the derivative gain; default `2 * sqrt(kp)`"),
            ("ref", "the reference; default `initial`"),
            (
                "tolerance",
                "the largest error the piece promises: `1 cm`, `2 deg` or `(1 cm, 2 deg)`",
            ),
        ],
    ),
    (
        "contact",
        &[
            ("size", "the sole's size, `23 cm x 13 cm`"),
            ("friction", "the friction coefficient"),
            (
                "normal_force",
                "the range of the normal force, `5 N .. 800 N`",
            ),
            ("points", "the contact points, for a polygon"),
        ],
    ),
    (
        "robot",
        &[
            ("base", "`free_flyer` or `fixed`"),
            ("srdf", "the SRDF file, relative to the piece"),
            ("start", "the SRDF `group_state` the robot starts in"),
        ],
    ),
];

/// The completions at `position`.
pub fn completion(
    document: &Document,
    position: Position,
) -> Result<Option<CompletionResponse>, RequestError> {
    let offset = offset_of(document, position)?;
    let items = complete(document, offset);
    Ok(Some(CompletionResponse::Array(items)))
}

/// The completion items at byte `offset` of the document.
pub fn complete(document: &Document, offset: usize) -> Vec<CompletionItem> {
    let source = document.text.as_str();
    let tokens = tokenize(source);
    let before: Vec<Token> = tokens
        .iter()
        .copied()
        .take_while(|token| token.span.start < offset)
        .collect();
    let Some(last) = before.last() else {
        return keywords(ITEM_KEYWORDS);
    };
    match last.kind {
        TokenKind::String if offset < last.span.end || !closed(last.text(source)) => {
            return urdf_names(document, source, &before);
        }
        TokenKind::String if offset == last.span.end => return Vec::new(),
        TokenKind::Comment | TokenKind::DocComment => return Vec::new(),
        _ => {}
    }
    // The word being typed, and the significant tokens before it.
    let mut significant: Vec<Token> = before.iter().copied().filter(|t| !t.is_trivia()).collect();
    if last.kind == TokenKind::Ident && last.span.end >= offset {
        significant.pop();
    }
    let word_start = if last.kind == TokenKind::Ident && last.span.end >= offset {
        last.span.start
    } else {
        offset
    };
    let starts_line = source[..word_start]
        .rsplit('\n')
        .next()
        .is_none_or(|prefix| prefix.trim().is_empty());
    let previous = significant.last().map(|token| token.text(source));
    let context = Context::of(source, &significant);
    if significant
        .last()
        .is_some_and(|token| token.kind == TokenKind::Number)
    {
        return units();
    }
    if previous == Some(".") {
        let base = significant
            .len()
            .checked_sub(2)
            .map(|at| significant[at].text(source));
        return match base.and_then(|name| kind_of(document, name)) {
            Some(NameKind::Robot) => functions(&[
                (
                    "frame",
                    "rb.frame(\"name\")",
                    "a link or a fixed joint's frame",
                ),
                ("link", "rb.link(\"name\")", "a link"),
                (
                    "joints",
                    "rb.joints(\"a\", \"b\")",
                    "all joints, or the named ones",
                ),
            ]),
            _ => keywords(&["x", "y", "z"]),
        };
    }
    let Some(item) = context.item else {
        return keywords(ITEM_KEYWORDS);
    };
    if context.depth == 0 && starts_line {
        return keywords(ITEM_KEYWORDS);
    }
    match item {
        "stack" => match previous {
            Some("level" | ",") => names(document, &[NameKind::Task, NameKind::Limit]),
            Some("weight" | "damping") => Vec::new(),
            _ if starts_line && context.depth == 1 => keywords(&["level"]),
            Some("{") => keywords(&["level"]),
            _ => keywords(&["weight", "damping"]),
        },
        "timeline" => timeline(document, source, &significant, starts_line),
        "limit" => match previous {
            Some("within") => keywords(&["urdf"]),
            Some("=" | "<=" | ">=") => {
                let mut items = functions(&feature_functions());
                items.extend(names(document, &[NameKind::Task, NameKind::Let]));
                items
            }
            _ => keywords(&["within"]),
        },
        "task" | "contact" | "robot" if context.in_block && matches!(previous, Some("{" | ",")) => {
            properties(item)
        }
        "robot" if previous == Some(":") && context.key(source, &significant) == Some("base") => {
            keywords(&["free_flyer", "fixed"])
        }
        "use" => crate::stdlib::modules()
            .iter()
            .map(|module| CompletionItem {
                label: module.name.to_string(),
                kind: Some(CompletionItemKind::MODULE),
                detail: Some(module.docs.lines().next().unwrap_or("").to_string()),
                ..CompletionItem::default()
            })
            .collect(),
        _ => expression(document),
    }
}

/// Whether a string token has its closing quote.
fn closed(text: &str) -> bool {
    text.len() >= 2 && text.ends_with('"') && !text.ends_with("\\\"")
}

/// Where the cursor is: the enclosing item's keyword, the bracket depth in it, and whether the
/// innermost open bracket is the item's `{ ... }` block.
struct Context<'s> {
    item: Option<&'s str>,
    depth: usize,
    in_block: bool,
}

impl<'s> Context<'s> {
    fn of(source: &'s str, significant: &[Token]) -> Context<'s> {
        let mut item = None;
        let mut depth = 0usize;
        let mut open: Vec<&str> = Vec::new();
        for token in significant {
            let text = token.text(source);
            let at_column_zero =
                token.span.start == 0 || source.as_bytes()[token.span.start - 1] == b'\n';
            let line_start = source[..token.span.start]
                .rsplit('\n')
                .next()
                .is_none_or(|prefix| prefix.trim().is_empty());
            if token.kind == TokenKind::Ident
                && ITEM_KEYWORDS.contains(&text)
                && line_start
                && (depth == 0 || at_column_zero)
            {
                item = Some(text);
                depth = 0;
                open.clear();
                continue;
            }
            match text {
                "{" | "(" | "[" => {
                    depth += 1;
                    open.push(text);
                }
                "}" | ")" | "]" => {
                    depth = depth.saturating_sub(1);
                    open.pop();
                }
                _ => {}
            }
        }
        Context {
            item,
            depth,
            in_block: depth == 1 && open.last() == Some(&"{"),
        }
    }

    /// The key of the property whose value is being typed (`base` in `base: `).
    fn key(&self, source: &'s str, significant: &[Token]) -> Option<&'s str> {
        let at = significant.len().checked_sub(2)?;
        Some(significant[at].text(source))
    }
}

/// The URDF names for the string at the end of `before`, when it is the argument of
/// `rb.frame(`, `rb.link(` or `rb.joints(`.
fn urdf_names(document: &Document, source: &str, before: &[Token]) -> Vec<CompletionItem> {
    let significant: Vec<&Token> = before.iter().filter(|t| !t.is_trivia()).collect();
    let mut at = significant.len() - 1;
    // Skip the earlier arguments of `rb.joints("a", "b", "`.
    while at >= 2
        && significant[at - 1].text(source) == ","
        && significant[at - 2].kind == TokenKind::String
    {
        at -= 2;
    }
    if at < 3 || significant[at - 1].text(source) != "(" || significant[at - 3].text(source) != "."
    {
        return Vec::new();
    }
    let method = significant[at - 2].text(source);
    let Some(robot) = document
        .analysis
        .as_ref()
        .and_then(|analysis| analysis.robot.as_ref())
    else {
        return Vec::new();
    };
    let (names, kind, detail) = match method {
        "frame" => (robot.frames(), CompletionItemKind::REFERENCE, "frame"),
        "link" => (robot.links(), CompletionItemKind::REFERENCE, "link"),
        "joints" => (robot.moving_joints(), CompletionItemKind::FIELD, "joint"),
        _ => return Vec::new(),
    };
    names
        .into_iter()
        .map(|name| CompletionItem {
            label: name.to_string(),
            kind: Some(kind),
            detail: Some(format!("{detail} of {}", robot.display)),
            ..CompletionItem::default()
        })
        .collect()
}

/// Completions in the timeline.
fn timeline(
    document: &Document,
    source: &str,
    significant: &[Token],
    starts_line: bool,
) -> Vec<CompletionItem> {
    let previous = significant.last().map(|token| token.text(source));
    // The word that started the current action: after the last `:` or `;`.
    let action = significant
        .iter()
        .rev()
        .take_while(|token| !matches!(token.text(source), ":" | ";" | "{"))
        .last()
        .map(|token| token.text(source));
    match previous {
        Some("contact" | "release") => names(document, &[NameKind::Contact]),
        Some(",") if matches!(action, Some("contact" | "release")) => {
            names(document, &[NameKind::Contact])
        }
        Some("insert" | "remove" | "move" | "before" | "after" | "with") => {
            names(document, &[NameKind::Task, NameKind::Limit])
        }
        Some("stack") => names(document, &[NameKind::Stack]),
        Some("follows" | "over" | "at" | "from" | "to") => expression(document),
        Some(":" | ";") => {
            let mut items = keywords(ACTION_KEYWORDS);
            items.extend(names(document, &[NameKind::Task]));
            items
        }
        _ if starts_line => keywords(&["at", "from"]),
        _ if matches!(action, Some("insert" | "move")) => {
            keywords(&["before", "after", "with", "over"])
        }
        _ => keywords(&["follows", "over", "to"]),
    }
}

/// The declared names of the given kinds, in declaration order.
fn names(document: &Document, kinds: &[NameKind]) -> Vec<CompletionItem> {
    let Some(analysis) = &document.analysis else {
        return Vec::new();
    };
    analysis
        .index
        .declarations
        .iter()
        .filter(|decl| kinds.contains(&decl.kind))
        .map(|decl| CompletionItem {
            label: decl.name.name.clone(),
            kind: Some(match decl.kind {
                NameKind::Let => CompletionItemKind::CONSTANT,
                NameKind::Robot => CompletionItemKind::MODULE,
                NameKind::Stack => CompletionItemKind::STRUCT,
                _ => CompletionItemKind::VARIABLE,
            }),
            detail: Some(decl.kind.keyword().to_string()),
            ..CompletionItem::default()
        })
        .collect()
}

fn kind_of(document: &Document, name: &str) -> Option<NameKind> {
    let analysis = document.analysis.as_ref()?;
    analysis.index.declaration(name).map(|decl| decl.kind)
}

/// An expression: the piece's values and the built-in functions.
fn expression(document: &Document) -> Vec<CompletionItem> {
    let mut items = names(
        document,
        &[
            NameKind::Let,
            NameKind::Frame,
            NameKind::Contact,
            NameKind::Robot,
            NameKind::Task,
        ],
    );
    items.extend(functions(
        &sot_compiler::check::BUILTINS
            .iter()
            .map(|&(name, signature, takes)| (name, signature, takes))
            .collect::<Vec<_>>(),
    ));
    items.extend(keywords(&["initial", "spline", "t", "pi"]));
    items
}

fn feature_functions() -> Vec<(&'static str, &'static str, &'static str)> {
    sot_compiler::check::BUILTINS
        .iter()
        .copied()
        .filter(|(name, _, _)| {
            matches!(
                *name,
                "joint_position" | "joint_velocity" | "torque" | "torque_rate" | "distance"
            )
        })
        .collect()
}

fn functions(list: &[(&str, &str, &str)]) -> Vec<CompletionItem> {
    list.iter()
        .map(|(name, signature, takes)| CompletionItem {
            label: name.to_string(),
            kind: Some(CompletionItemKind::FUNCTION),
            detail: Some(signature.to_string()),
            documentation: Some(lsp_types::Documentation::String(format!("takes {takes}"))),
            ..CompletionItem::default()
        })
        .collect()
}

fn keywords(words: &[&str]) -> Vec<CompletionItem> {
    words
        .iter()
        .map(|word| CompletionItem {
            label: word.to_string(),
            kind: Some(CompletionItemKind::KEYWORD),
            ..CompletionItem::default()
        })
        .collect()
}

fn properties(item: &str) -> Vec<CompletionItem> {
    PROPERTIES
        .iter()
        .find(|(keyword, _)| *keyword == item)
        .map(|(_, keys)| {
            keys.iter()
                .map(|(key, what)| CompletionItem {
                    label: key.to_string(),
                    kind: Some(CompletionItemKind::PROPERTY),
                    detail: Some(what.to_string()),
                    insert_text: Some(format!("{key}: ")),
                    ..CompletionItem::default()
                })
                .collect()
        })
        .unwrap_or_default()
}

fn units() -> Vec<CompletionItem> {
    UNIT_SYMBOLS
        .iter()
        .map(|(symbol, scale, dimension)| CompletionItem {
            label: symbol.to_string(),
            kind: Some(CompletionItemKind::UNIT),
            detail: Some(format!("{}, {scale} in SI units", dimension.describe())),
            ..CompletionItem::default()
        })
        .collect()
}
