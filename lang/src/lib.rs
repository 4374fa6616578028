//! The `.sot` language front end: source text in, an AST with byte spans and diagnostics out.
//!
//! This crate knows nothing of URDFs, nalgebra or the runtime. It holds the grammar, the parser
//! with error recovery at top-level items, the formatter, and the registry of every diagnostic
//! code of sot (later phases add their codes to the same registry).

pub mod ast;
pub mod codes;
pub mod comments;
pub mod format;
mod lower;
pub mod parse;
mod parser;
mod shift;
pub mod span;
pub mod suggest;
pub mod syntax_error;
pub mod units;

pub use parse::{parse, parse_reusing, ItemCache, Parsed};
pub use span::{Ident, Span};
pub use syntax_error::SyntaxError;
