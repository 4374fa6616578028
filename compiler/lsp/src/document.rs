//! An open document: its text, its line index, its latest analysis and the items of its last
//! parse.

use lsp_types::{TextDocumentContentChangeEvent, Uri};
use sot_lang::ItemCache;

use crate::analysis::Analysis;
use crate::text::{uri_to_path, LineIndex};

/// A document the editor has open.
pub struct Document {
    /// Its URI.
    pub uri: Uri,
    /// The text as the editor has it.
    pub text: String,
    /// The line starts of `text`.
    pub lines: LineIndex,
    /// The version the editor gave with the last change.
    pub version: i32,
    /// The latest analysis, of the current text unless `dirty`. Only pieces are analysed.
    pub analysis: Option<Analysis>,
    /// Whether the text changed since the analysis.
    pub dirty: bool,
    /// The items of the last parse, which the next one reuses where the text is unchanged.
    pub items: ItemCache,
}

/// Why a change could not be applied.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BadChange(pub String);

impl Document {
    /// A document opened with `text`.
    pub fn new(uri: Uri, text: String, version: i32) -> Document {
        Document {
            uri,
            lines: LineIndex::new(&text),
            text,
            version,
            analysis: None,
            dirty: true,
            items: ItemCache::default(),
        }
    }

    /// Whether the document is a piece (a `.sot` file), which the server analyses.
    pub fn is_piece(&self) -> bool {
        self.uri.as_str().ends_with(".sot")
    }

    /// The path of the document, for `file:` URIs.
    pub fn path(&self) -> Option<std::path::PathBuf> {
        uri_to_path(&self.uri)
    }

    /// Applies the editor's changes in order: whole-text replacements or ranged edits. A range
    /// past the end of the text is refused and the text left as it was before the change.
    pub fn apply(
        &mut self,
        changes: Vec<TextDocumentContentChangeEvent>,
        version: i32,
    ) -> Result<(), BadChange> {
        for change in changes {
            match change.range {
                None => self.text = change.text,
                Some(range) => {
                    let start = self.lines.offset(&self.text, range.start);
                    let end = self.lines.offset(&self.text, range.end);
                    match (start, end) {
                        (Some(start), Some(end)) if start <= end => {
                            self.text.replace_range(start..end, &change.text)
                        }
                        _ => {
                            return Err(BadChange(format!(
                                "the change range {}:{}..{}:{} is not in the document",
                                range.start.line,
                                range.start.character,
                                range.end.line,
                                range.end.character
                            )))
                        }
                    }
                }
            }
            self.lines = LineIndex::new(&self.text);
        }
        self.version = version;
        self.dirty = true;
        Ok(())
    }
}
