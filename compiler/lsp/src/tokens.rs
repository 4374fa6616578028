//! A lossless token list of a piece: every byte belongs to one token, so the text before the
//! cursor can be read even where the piece does not parse (completion while typing) and every
//! token can be highlighted, parsed or not.

use sot_lang::Span;

/// What a token is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum TokenKind {
    /// A name or a keyword.
    Ident,
    /// A number, `0.5`, `1e-3`.
    Number,
    /// A string, quotes included; an unterminated one runs to the end of its line.
    String,
    /// A `#` comment, to the end of its line.
    Comment,
    /// A `##` doc comment.
    DocComment,
    /// Spaces, tabs and line ends.
    Whitespace,
    /// Punctuation: one character, or `..`, `::`, `<=`, `>=`.
    Punct,
}

/// One token and its place.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Token {
    /// What it is.
    pub kind: TokenKind,
    /// Where it is.
    pub span: Span,
}

impl Token {
    /// Whether the token is whitespace or a comment.
    pub fn is_trivia(&self) -> bool {
        matches!(
            self.kind,
            TokenKind::Whitespace | TokenKind::Comment | TokenKind::DocComment
        )
    }

    /// The token's text in `source`.
    pub fn text<'s>(&self, source: &'s str) -> &'s str {
        &source[self.span.start..self.span.end]
    }
}

/// The tokens of `source`, covering every byte in order.
pub fn tokenize(source: &str) -> Vec<Token> {
    let bytes = source.as_bytes();
    let mut tokens = Vec::new();
    let mut start = 0;
    while start < bytes.len() {
        let byte = bytes[start];
        let rest = &source[start..];
        let (kind, length) = if byte.is_ascii_whitespace() {
            let length = rest
                .find(|c: char| !c.is_ascii_whitespace())
                .unwrap_or(rest.len());
            (TokenKind::Whitespace, length)
        } else if byte == b'#' {
            let length = rest.find(['\r', '\n']).unwrap_or(rest.len());
            let kind = if rest.starts_with("##") {
                TokenKind::DocComment
            } else {
                TokenKind::Comment
            };
            (kind, length)
        } else if byte == b'"' {
            let mut end = 1;
            while end < bytes.len() - start {
                match bytes[start + end] {
                    b'\\' => end += 2,
                    b'"' => {
                        end += 1;
                        break;
                    }
                    b'\n' | b'\r' => break,
                    _ => end += 1,
                }
            }
            (TokenKind::String, end.min(rest.len()))
        } else if byte.is_ascii_alphabetic() || byte == b'_' {
            let length = rest
                .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
                .unwrap_or(rest.len());
            (TokenKind::Ident, length)
        } else if byte.is_ascii_digit() {
            (TokenKind::Number, number_length(rest))
        } else if ["..", "::", "<=", ">="]
            .iter()
            .any(|op| rest.starts_with(op))
        {
            (TokenKind::Punct, 2)
        } else {
            let length = rest.chars().next().map_or(1, char::len_utf8);
            (TokenKind::Punct, length)
        };
        // Keep every token on char boundaries, also after an escape at the end of a string.
        let mut end = start + length.max(1);
        while end < source.len() && !source.is_char_boundary(end) {
            end += 1;
        }
        tokens.push(Token {
            kind,
            span: Span::new(start, end.min(source.len())),
        });
        start = end;
    }
    tokens
}

/// The length of the number at the start of `text`: digits, a fraction (not `..`), an
/// exponent.
fn number_length(text: &str) -> usize {
    let bytes = text.as_bytes();
    let digits = |from: usize| {
        bytes[from..]
            .iter()
            .take_while(|byte| byte.is_ascii_digit())
            .count()
    };
    let mut end = digits(0);
    if bytes.get(end) == Some(&b'.') && bytes.get(end + 1).is_some_and(u8::is_ascii_digit) {
        end += 1 + digits(end + 1);
    }
    if matches!(bytes.get(end), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(bytes.get(end + 1), Some(b'+' | b'-')));
        if bytes.get(end + 1 + sign).is_some_and(u8::is_ascii_digit) {
            end += 1 + sign + digits(end + 1 + sign);
        }
    }
    end
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tokens_cover_every_byte_of_broken_text() {
        let source = "task a = com(axes: xy) { kp: 1e-3 .. 2, ref: \"unterminated\r\n# é\r\n}";
        let tokens = tokenize(source);
        let mut end = 0;
        for token in &tokens {
            assert_eq!(token.span.start, end);
            end = token.span.end;
        }
        assert_eq!(end, source.len());
        let kinds: Vec<(TokenKind, &str)> = tokens
            .iter()
            .filter(|token| !token.is_trivia())
            .map(|token| (token.kind, token.text(source)))
            .collect();
        assert!(kinds.contains(&(TokenKind::Number, "1e-3")));
        assert!(kinds.contains(&(TokenKind::Punct, "..")));
        assert!(kinds.contains(&(TokenKind::String, "\"unterminated")));
        assert!(tokens
            .iter()
            .any(|token| token.kind == TokenKind::Comment && token.text(source) == "# é"));
    }
}
