//! Comments of a piece, found by a scan that skips string literals.
//!
//! The grammar treats comments as whitespace; the formatter and the doc-comment attachment
//! need them, so they are collected here with their spans.

use crate::span::Span;

/// A `#` comment, or a `##` doc comment, up to the end of its line.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Comment {
    /// The comment text from `#` to the end of the line, without the newline.
    pub text: String,
    /// The span of `text`.
    pub span: Span,
}

impl Comment {
    /// Whether this is a `##` doc comment.
    pub fn is_doc(&self) -> bool {
        self.text.starts_with("##")
    }
}

/// All comments of `source`, in order.
pub fn scan_comments(source: &str) -> Vec<Comment> {
    let bytes = source.as_bytes();
    let mut comments = Vec::new();
    let mut index = 0;
    while index < bytes.len() {
        match bytes[index] {
            b'"' => {
                index += 1;
                while index < bytes.len() && bytes[index] != b'"' && bytes[index] != b'\n' {
                    index += if bytes[index] == b'\\' { 2 } else { 1 };
                }
                index += 1;
            }
            b'#' => {
                let end = source[index..]
                    .find('\n')
                    .map_or(source.len(), |offset| index + offset);
                let text = source[index..end].trim_end_matches('\r');
                comments.push(Comment {
                    text: text.to_string(),
                    span: Span::new(index, index + text.len()),
                });
                index = end;
            }
            _ => index += 1,
        }
    }
    comments
}

/// The text of a doc comment without its `##` marker and one following space.
pub fn doc_text(comment: &Comment) -> String {
    let text = &comment.text[2..];
    text.strip_prefix(' ').unwrap_or(text).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn comments_inside_strings_are_not_comments() {
        let comments = scan_comments("let a = \"x # y\" # real\n## doc\n");
        let texts: Vec<&str> = comments.iter().map(|c| c.text.as_str()).collect();
        assert_eq!(texts, ["# real", "## doc"]);
        assert!(comments[1].is_doc());
    }
}
