//! A place in the robot's URDF that a diagnostic points to: a second labelled snippet, shown
//! after the piece's snippet by miette and listed among the labels of the JSON output.

use std::fmt;
use std::sync::Arc;

use miette::{Diagnostic, LabeledSpan, NamedSource, Severity, SourceCode, SourceSpan};

/// The URDF text under the name that messages give it, shared by every site.
pub type UrdfSource = Arc<NamedSource<String>>;

/// Where in the URDF a name of the piece is defined, as a related diagnostic of severity
/// advice with its own source (the URDF) and one label.
#[derive(Clone)]
pub struct UrdfSite {
    /// The URDF text and its display path.
    source: UrdfSource,
    /// The byte range in the URDF text, e.g. the value of a `name` attribute.
    span: SourceSpan,
    /// The heading, e.g. "`l_sole` is defined in the URDF".
    message: String,
    /// The label at the span.
    label: String,
}

impl UrdfSite {
    /// A site at `start..end` of the URDF text.
    pub fn new(source: UrdfSource, start: usize, end: usize, message: String, label: &str) -> Self {
        UrdfSite {
            source,
            span: (start, end - start).into(),
            message,
            label: label.to_string(),
        }
    }

    /// The URDF path as messages name it.
    pub fn file(&self) -> &str {
        self.source.name()
    }

    /// The URDF text.
    pub fn text(&self) -> &str {
        self.source.inner()
    }

    /// The byte range in the URDF text.
    pub fn range(&self) -> (usize, usize) {
        (self.span.offset(), self.span.offset() + self.span.len())
    }

    /// The label at the span.
    pub fn label(&self) -> &str {
        &self.label
    }
}

impl PartialEq for UrdfSite {
    /// Sites are equal when they say the same thing at the same place of the same file.
    fn eq(&self, other: &Self) -> bool {
        self.file() == other.file()
            && self.span == other.span
            && self.message == other.message
            && self.label == other.label
    }
}

impl fmt::Debug for UrdfSite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("UrdfSite")
            .field("file", &self.file())
            .field("span", &self.span)
            .field("message", &self.message)
            .finish()
    }
}

impl fmt::Display for UrdfSite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for UrdfSite {}

impl Diagnostic for UrdfSite {
    fn severity(&self) -> Option<Severity> {
        Some(Severity::Advice)
    }

    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(&*self.source)
    }

    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        Some(Box::new(std::iter::once(LabeledSpan::new_with_span(
            Some(self.label.clone()),
            self.span,
        ))))
    }
}
