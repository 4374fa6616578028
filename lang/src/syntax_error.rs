//! Syntax errors: pest's first error at each top-level item, turned into words.

use miette::Diagnostic;
use pest::error::{ErrorVariant, InputLocation};
use thiserror::Error;

use crate::parser::Rule;
use crate::span::Span;
use crate::suggest::did_you_mean;
use crate::units::UNIT_SYMBOLS;

/// An error found while reading the text of a piece.
#[derive(Clone, Debug, PartialEq, Error, Diagnostic)]
pub enum SyntaxError {
    /// The text does not follow the grammar.
    #[error("expected {expected}, found {found}")]
    #[diagnostic(code(E0001))]
    Unexpected {
        /// What the grammar allows here, in words.
        expected: String,
        /// What the text has here, in words.
        found: String,
        /// Where the text goes wrong.
        #[label("expected {expected}")]
        span: Span,
        /// What to change.
        #[help]
        help: Option<String>,
    },
    /// A string literal runs to the end of its line.
    #[error("unterminated string")]
    #[diagnostic(
        code(E0002),
        help("close the string with `\"` on the same line; write `\\\"` for a quote inside it")
    )]
    UnterminatedString {
        /// From the opening quote to the end of the line.
        #[label("this string has no closing quote")]
        span: Span,
    },
    /// A number is followed by a word that is not a unit.
    #[error("unknown unit `{symbol}`")]
    #[diagnostic(code(E0003))]
    UnknownUnit {
        /// The unknown unit symbol.
        symbol: String,
        /// Where it is written.
        #[label("not a unit")]
        span: Span,
        /// What to change.
        #[help]
        help: String,
    },
    /// A number does not fit a 64-bit float.
    #[error("number `{text}` is too large")]
    #[diagnostic(code(E0004), help("write a number below 1e308 in magnitude"))]
    NumberTooLarge {
        /// The number as written.
        text: String,
        /// Where it is written.
        #[label("this number is infinite as a 64-bit float")]
        span: Span,
    },
}

impl SyntaxError {
    /// The primary span of the error.
    pub fn span(&self) -> Span {
        match self {
            SyntaxError::Unexpected { span, .. }
            | SyntaxError::UnterminatedString { span }
            | SyntaxError::UnknownUnit { span, .. }
            | SyntaxError::NumberTooLarge { span, .. } => *span,
        }
    }

    /// The error for an unknown unit symbol at `span`.
    pub(crate) fn unknown_unit(symbol: &str, span: Span) -> SyntaxError {
        let known: Vec<&str> = UNIT_SYMBOLS.iter().map(|unit| unit.0).collect();
        let help = match did_you_mean(symbol, known.iter().copied()) {
            Some(best) => format!("did you mean `{best}`? the units are {}", known.join(", ")),
            None => format!(
                "the units are {}; to multiply by a name, write `*`",
                known.join(", ")
            ),
        };
        SyntaxError::UnknownUnit {
            symbol: symbol.to_string(),
            span,
            help,
        }
    }

    /// Converts pest's error on the text starting at byte `offset` of `source`.
    pub(crate) fn from_pest(error: &pest::error::Error<Rule>, offset: usize, source: &str) -> Self {
        let position = offset
            + match error.location {
                InputLocation::Pos(position) => position,
                InputLocation::Span((start, _)) => start,
            };
        let mut positives: Vec<Rule> = match &error.variant {
            ErrorVariant::ParsingError { positives, .. } => positives.clone(),
            ErrorVariant::CustomError { .. } => Vec::new(),
        };
        // Every operand may start with `-`: the start of an operand reads "an expression".
        if positives.contains(&Rule::neg) {
            positives.retain(|rule| !OPERAND_STARTS.contains(rule));
            positives.push(Rule::expr);
        }
        // After a complete operand, an operator could always follow; when something else can
        // follow too (a `,` or a `}`), that is what the author most likely forgot.
        if positives.iter().any(|rule| !CONTINUATIONS.contains(rule)) {
            positives.retain(|rule| !CONTINUATIONS.contains(rule));
        }
        if positives.contains(&Rule::p_quote) {
            let line_start = source[..position].rfind('\n').map_or(0, |index| index + 1);
            let quote = source[line_start..position]
                .rfind('"')
                .map_or(position, |index| line_start + index);
            return SyntaxError::UnterminatedString {
                span: Span::new(quote, position.max(quote + 1)),
            };
        }
        let (found, found_len) = describe_found(source, position);
        let expected = describe_expected(&positives);
        let help = help_for(&positives, source, position);
        SyntaxError::Unexpected {
            expected,
            found,
            span: Span::new(position, position + found_len),
            help,
        }
    }
}

/// Describes the token at `position`, with its length in bytes (0 at the end of the file).
fn describe_found(source: &str, position: usize) -> (String, usize) {
    let rest = &source[position.min(source.len())..];
    let Some(first) = rest.chars().next() else {
        return ("end of file".to_string(), 0);
    };
    if first.is_alphanumeric() || first == '_' {
        let len = rest
            .char_indices()
            .find(|(_, c)| !(c.is_alphanumeric() || *c == '_' || *c == '.'))
            .map_or(rest.len(), |(index, _)| index);
        let word = rest[..len].trim_end_matches('.');
        return (format!("`{word}`"), word.len());
    }
    if first == '\n' || first == '\r' {
        return ("end of line".to_string(), 1);
    }
    (format!("`{first}`"), first.len_utf8())
}

/// The words for one grammar rule, or `None` for rules that never name what is expected.
fn rule_words(rule: Rule) -> Option<&'static str> {
    Some(match rule {
        Rule::EOI => "end of file",
        Rule::ident | Rule::word | Rule::path => "a name",
        Rule::use_list => "`{` with the names to import",
        Rule::properties => "a `{ ... }` block of properties",
        Rule::property => "a property like `kp: 10`",
        Rule::within_constraint | Rule::bound_constraint => "an inequality",
        Rule::comparison => "`<=` or `>=`",
        Rule::level => "a level like `level posture`",
        Rule::level_entry => "a task or limit name",
        Rule::level_damping => "`damping` and a number like `0.05`",
        Rule::at_entry | Rule::during_entry => "a timeline entry (`at 2 s:` or `from 2 s to 4 s:`)",
        Rule::make_contact
        | Rule::release
        | Rule::insert
        | Rule::remove
        | Rule::move_task
        | Rule::follow
        | Rule::switch_stack
        | Rule::end_piece
        | Rule::flight
        | Rule::walk => "an action",
        Rule::position => "a position (`before`, `after`, `with` or `at level`)",
        Rule::blend => "`over` and a duration like `200 ms`",
        Rule::time => "a time like `2 s`",
        Rule::expr | Rule::tuple | Rule::paren | Rule::list | Rule::spline | Rule::kw_initial => {
            "an expression"
        }
        Rule::field => "`.`",
        Rule::call => "`(`",
        Rule::argument => "an argument",
        Rule::infix => "an operator",
        Rule::neg => "`-`",
        Rule::quantity | Rule::number => "a number",
        Rule::unit | Rule::unit_atom => "a unit",
        Rule::string => "a string in double quotes",
        Rule::keyframe => "a keyframe like `2 s: initial`",
        Rule::kw_use => "`use`",
        Rule::kw_as => "`as`",
        Rule::kw_robot => "`robot`",
        Rule::kw_urdf => "`urdf`",
        Rule::kw_let => "`let`",
        Rule::kw_frame => "`frame`",
        Rule::kw_contact => "`contact`",
        Rule::kw_task => "`task`",
        Rule::kw_limit => "`limit`",
        Rule::kw_stack => "`stack`",
        Rule::kw_level => "`level`",
        Rule::kw_weight => "`weight`",
        Rule::kw_damping => "`damping`",
        Rule::kw_timeline => "`timeline`",
        Rule::kw_at => "`at`",
        Rule::kw_from => "`from`",
        Rule::kw_to => "`to`",
        Rule::kw_over => "`over`",
        Rule::kw_release => "`release`",
        Rule::kw_insert => "`insert`",
        Rule::kw_remove => "`remove`",
        Rule::kw_move => "`move`",
        Rule::kw_before => "`before`",
        Rule::kw_after => "`after`",
        Rule::kw_with => "`with`",
        Rule::kw_follows => "`follows`",
        Rule::kw_end => "`end`",
        Rule::kw_flight => "`flight`",
        Rule::kw_walk => "`walk`",
        Rule::kw_within => "`within`",
        Rule::kw_spline => "`spline`",
        Rule::p_eq => "`=`",
        Rule::p_colon => "`:`",
        Rule::p_path => "`::`",
        Rule::p_comma => "`,`",
        Rule::p_semicolon => "`;`",
        Rule::p_lbrace => "`{`",
        Rule::p_rbrace => "`}`",
        Rule::p_lparen => "`(`",
        Rule::p_rparen => "`)`",
        Rule::p_lbracket => "`[`",
        Rule::p_rbracket => "`]`",
        Rule::p_dot => "`.`",
        Rule::p_range => "`..`",
        Rule::p_quote => "`\"`",
        _ => return None,
    })
}

/// Rules that can start an operand of an expression.
const OPERAND_STARTS: &[Rule] = &[
    Rule::neg,
    Rule::quantity,
    Rule::number,
    Rule::string,
    Rule::kw_initial,
    Rule::spline,
    Rule::kw_spline,
    Rule::tuple,
    Rule::paren,
    Rule::list,
    Rule::path,
    Rule::ident,
    Rule::p_lparen,
    Rule::p_lbracket,
];

/// Rules that continue a complete operand.
const CONTINUATIONS: &[Rule] = &[
    Rule::infix,
    Rule::call,
    Rule::field,
    Rule::p_dot,
    Rule::p_lparen,
    Rule::p_range,
    Rule::unit,
    Rule::unit_atom,
];

/// Rules that start a top-level item.
const ITEM_KEYWORDS: &[Rule] = &[
    Rule::kw_use,
    Rule::kw_robot,
    Rule::kw_let,
    Rule::kw_frame,
    Rule::kw_contact,
    Rule::kw_task,
    Rule::kw_limit,
    Rule::kw_stack,
    Rule::kw_timeline,
];

/// Words for the set of expected rules, e.g. "a name or `=`".
fn describe_expected(positives: &[Rule]) -> String {
    let mut words: Vec<&str> = Vec::new();
    let item_keywords = positives
        .iter()
        .filter(|rule| ITEM_KEYWORDS.contains(rule))
        .count();
    if item_keywords >= 3 {
        words.push("an item (`robot`, `let`, `frame`, `contact`, `task`, `limit`, `stack`, `timeline` or `use`)");
    }
    for rule in positives {
        if item_keywords >= 3 && ITEM_KEYWORDS.contains(rule) {
            continue;
        }
        if *rule == Rule::EOI && item_keywords >= 3 {
            continue;
        }
        if let Some(word) = rule_words(*rule) {
            if !words.contains(&word) {
                words.push(word);
            }
        }
    }
    match words.len() {
        0 => "something else".to_string(),
        1 => words[0].to_string(),
        count => format!("{} or {}", words[..count - 1].join(", "), words[count - 1]),
    }
}

/// A `help:` for common mistakes, given what was expected.
fn help_for(positives: &[Rule], source: &str, position: usize) -> Option<String> {
    let rest = source.get(position..).unwrap_or("");
    if positives.contains(&Rule::p_semicolon) && rest.starts_with(|c: char| c.is_alphabetic()) {
        return Some("separate the actions of one entry with `;`".to_string());
    }
    if positives.contains(&Rule::p_comma) && positives.contains(&Rule::p_rbrace) {
        return Some("separate properties with `,` and close the block with `}`".to_string());
    }
    if positives.contains(&Rule::time) {
        return Some("write a time with its unit, e.g. `2 s` or `500 ms`".to_string());
    }
    if positives.contains(&Rule::blend) {
        return Some("write the blend duration as `over 200 ms`".to_string());
    }
    if positives.contains(&Rule::ident) && rest.starts_with(|c: char| c.is_alphabetic()) {
        let word: String = rest
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect();
        return Some(format!("`{word}` is a keyword; choose another name"));
    }
    None
}
