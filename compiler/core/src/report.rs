//! Rendering of problems for people (miette's graphical report) and for editors (JSON).
//!
//! Rendering writes to strings; printing is left to the CLI.

use std::fmt;

use miette::{
    Diagnostic, GraphicalReportHandler, GraphicalTheme, LabeledSpan, NamedSource, Severity,
    SourceCode,
};
use serde_json::{json, Value};

use crate::Problem;

/// A problem together with the named source it points into, for miette.
struct WithSource<'a> {
    problem: &'a Problem,
    source: &'a NamedSource<String>,
}

impl fmt::Debug for WithSource<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Debug::fmt(self.problem, f)
    }
}

impl fmt::Display for WithSource<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self.problem, f)
    }
}

impl std::error::Error for WithSource<'_> {}

impl Diagnostic for WithSource<'_> {
    fn code<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.problem.code()
    }
    fn severity(&self) -> Option<Severity> {
        self.problem.severity()
    }
    fn help<'b>(&'b self) -> Option<Box<dyn fmt::Display + 'b>> {
        self.problem.help()
    }
    fn labels(&self) -> Option<Box<dyn Iterator<Item = LabeledSpan> + '_>> {
        self.problem.labels()
    }
    fn source_code(&self) -> Option<&dyn SourceCode> {
        Some(self.source)
    }
    fn related<'b>(&'b self) -> Option<Box<dyn Iterator<Item = &'b dyn Diagnostic> + 'b>> {
        self.problem.related()
    }
}

/// The place in the URDF that a problem points to, if any.
fn urdf_site(problem: &Problem) -> Option<&crate::lower::urdf_site::UrdfSite> {
    match problem {
        Problem::Lower(error) => error.urdf(),
        _ => None,
    }
}

/// How to render problems for people.
#[derive(Clone, Copy, Debug)]
pub struct HumanStyle {
    /// Whether to use colours.
    pub color: bool,
    /// The width of the terminal, in columns.
    pub width: usize,
}

/// Renders problems of the file `name` with miette's graphical handler.
pub fn render_human(problems: &[Problem], name: &str, source: &str, style: HumanStyle) -> String {
    let theme = if style.color {
        GraphicalTheme::unicode()
    } else {
        GraphicalTheme::unicode_nocolor()
    };
    let handler = GraphicalReportHandler::new_themed(theme)
        .with_width(style.width)
        .with_links(false);
    let named = NamedSource::new(name, source.to_string());
    let mut out = String::new();
    for problem in problems {
        let wrapped = WithSource {
            problem,
            source: &named,
        };
        if handler.render_report(&mut out, &wrapped).is_err() {
            out.push_str(&format!("{problem}\n"));
        }
    }
    out
}

/// A place in the source: 1-based line and column (in characters and in UTF-16 units).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Place {
    /// 1-based line.
    pub line: usize,
    /// 1-based column, counting Unicode scalar values.
    pub column: usize,
    /// 1-based column, counting UTF-16 code units (as LSP editors do).
    pub column_utf16: usize,
}

/// The place of byte `offset` in `source` (clamped to the source and to a char boundary).
pub fn place(source: &str, offset: usize) -> Place {
    let mut offset = offset.min(source.len());
    while !source.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &source[..offset];
    let line_start = before.rfind('\n').map_or(0, |index| index + 1);
    let line_text = &before[line_start..];
    Place {
        line: before.matches('\n').count() + 1,
        column: line_text.chars().count() + 1,
        column_utf16: line_text.encode_utf16().count() + 1,
    }
}

fn range_json(source: &str, start: usize, end: usize) -> Value {
    let from = place(source, start);
    let to = place(source, end);
    json!({
        "byte_start": start,
        "byte_end": end,
        "start": {"line": from.line, "column": from.column, "column_utf16": from.column_utf16},
        "end": {"line": to.line, "column": to.column, "column_utf16": to.column_utf16},
    })
}

/// The problems of the file `name` as JSON objects, one per problem. Each label names its
/// `file`: the piece, or the URDF for the label where the URDF defines a name.
pub fn render_json(problems: &[Problem], name: &str, source: &str) -> Vec<Value> {
    problems
        .iter()
        .map(|problem| {
            let span = problem.span();
            let mut labels: Vec<Value> = problem
                .labels()
                .into_iter()
                .flatten()
                .map(|label| {
                    let start = label.offset();
                    json!({
                        "file": name,
                        "message": label.label(),
                        "range": range_json(source, start, start + label.len()),
                    })
                })
                .collect();
            if let Some(site) = urdf_site(problem) {
                let (start, end) = site.range();
                labels.push(json!({
                    "file": site.file(),
                    "message": site.label(),
                    "range": range_json(site.text(), start, end),
                }));
            }
            json!({
                "file": name,
                "severity": if problem.is_error() { "error" } else { "warning" },
                "code": problem.code().map(|code| code.to_string()),
                "message": problem.to_string(),
                "range": range_json(source, span.start, span.end),
                "labels": labels,
                "help": problem.help().map(|help| help.to_string()),
            })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn places_count_characters_and_utf16_units() {
        let source = "a\n\u{e9}\u{1F600}x";
        let offset = source.find('x').expect("an x");
        let found = place(source, offset);
        assert_eq!(found.line, 2);
        assert_eq!(found.column, 3);
        assert_eq!(found.column_utf16, 4);
    }
}
