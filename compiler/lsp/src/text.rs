//! Positions: LSP's line and UTF-16 column against byte offsets of a text, with `\n` and
//! `\r\n` line ends, and `file:` URIs against paths.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use lsp_types::{Position, Range, Uri};

/// The byte offset where each line starts, for converting positions both ways.
#[derive(Clone, Debug)]
pub struct LineIndex {
    /// The byte offset of the first byte of each line; the first is 0.
    starts: Vec<usize>,
}

impl LineIndex {
    /// Indexes the lines of `text`. A line ends after its `\n`; a `\r` before it belongs to no
    /// column, so a position past the end of a CRLF line lands before the `\r`.
    pub fn new(text: &str) -> LineIndex {
        let mut starts = vec![0];
        starts.extend(text.match_indices('\n').map(|(index, _)| index + 1));
        LineIndex { starts }
    }

    /// The LSP position of byte `offset` (clamped to the text and to a char boundary).
    pub fn position(&self, text: &str, offset: usize) -> Position {
        let mut offset = offset.min(text.len());
        while !text.is_char_boundary(offset) {
            offset -= 1;
        }
        let line = self.starts.partition_point(|&start| start <= offset) - 1;
        let column = text[self.starts[line]..offset].encode_utf16().count();
        Position::new(line as u32, column as u32)
    }

    /// The LSP range of the bytes `start..end`.
    pub fn range(&self, text: &str, start: usize, end: usize) -> Range {
        Range::new(self.position(text, start), self.position(text, end))
    }

    /// The byte offset of an LSP position, or `None` when its line is past the end of the text.
    /// A column past the end of its line is clamped to the line's end (before `\r\n`), as the
    /// protocol asks; a column inside a surrogate pair lands before the character.
    pub fn offset(&self, text: &str, position: Position) -> Option<usize> {
        let line = position.line as usize;
        let start = *self.starts.get(line)?;
        let end = self
            .starts
            .get(line + 1)
            .map_or(text.len(), |&next| next - 1);
        let line_text = text[start..end]
            .strip_suffix('\r')
            .unwrap_or(&text[start..end]);
        let mut units = 0usize;
        for (index, character) in line_text.char_indices() {
            let width = character.len_utf16();
            if units + width > position.character as usize {
                return Some(start + index);
            }
            units += width;
        }
        Some(start + line_text.len())
    }
}

/// The path of a `file:` URI, with percent escapes decoded; `None` for other schemes.
pub fn uri_to_path(uri: &Uri) -> Option<PathBuf> {
    let text = uri.as_str();
    let rest = text.strip_prefix("file://")?;
    let path = &rest[rest.find('/')?..];
    let bytes = path.as_bytes();
    let mut decoded = Vec::with_capacity(bytes.len());
    let mut index = 0;
    while index < bytes.len() {
        if bytes[index] == b'%' && index + 2 < bytes.len() {
            let hex = std::str::from_utf8(&bytes[index + 1..index + 3]).ok()?;
            decoded.push(u8::from_str_radix(hex, 16).ok()?);
            index += 3;
        } else {
            decoded.push(bytes[index]);
            index += 1;
        }
    }
    Some(PathBuf::from(String::from_utf8(decoded).ok()?))
}

/// The `file:` URI of an absolute path, with the characters a URI path may not hold escaped.
pub fn path_to_uri(path: &Path) -> Option<Uri> {
    let mut text = String::from("file://");
    for byte in path.to_str()?.bytes() {
        if byte.is_ascii_alphanumeric() || b"/-._~".contains(&byte) {
            text.push(char::from(byte));
        } else {
            text.push_str(&format!("%{byte:02X}"));
        }
    }
    Uri::from_str(&text).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn positions_count_utf16_units_and_skip_carriage_returns() {
        let text = "a \u{1F600}b\r\n\u{e9}x\r\n";
        let index = LineIndex::new(text);
        let b = text.find('b').expect("a b");
        assert_eq!(index.position(text, b), Position::new(0, 4));
        assert_eq!(index.offset(text, Position::new(0, 4)), Some(b));
        let x = text.find('x').expect("an x");
        assert_eq!(index.position(text, x), Position::new(1, 1));
        assert_eq!(index.offset(text, Position::new(1, 1)), Some(x));
        // Past the end of a CRLF line: before the `\r`.
        assert_eq!(index.offset(text, Position::new(0, 99)), Some(b + 1));
        // Inside the surrogate pair: before the emoji.
        assert_eq!(index.offset(text, Position::new(0, 3)), Some(2));
        assert_eq!(index.offset(text, Position::new(2, 0)), Some(text.len()));
        assert_eq!(index.offset(text, Position::new(3, 0)), None);
    }

    #[test]
    fn file_uris_round_trip_with_escapes() {
        let path = Path::new("/home/me/my pieces/é.sot");
        let uri = path_to_uri(path).expect("a uri");
        assert_eq!(uri.as_str(), "file:///home/me/my%20pieces/%C3%A9.sot");
        assert_eq!(uri_to_path(&uri).as_deref(), Some(path));
    }
}
