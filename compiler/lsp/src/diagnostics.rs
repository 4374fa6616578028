//! Problems as LSP diagnostics: the message with its `help:`, the code, the labels as related
//! information in the piece, and the URDF site as related information in the URDF.

use lsp_types::{
    Diagnostic, DiagnosticRelatedInformation, DiagnosticSeverity, Location, NumberOrString, Uri,
};
use miette::Diagnostic as _;
use sot_compiler::Problem;

use crate::analysis::Analysis;
use crate::text::{path_to_uri, LineIndex};

/// The diagnostics of an analysis of `source`, the text of the document `uri`.
pub fn diagnostics(analysis: &Analysis, source: &str, uri: &Uri) -> Vec<Diagnostic> {
    let lines = LineIndex::new(source);
    let urdf_uri = analysis
        .robot
        .as_ref()
        .and_then(|robot| path_to_uri(&robot.path));
    let mut out: Vec<Diagnostic> = analysis
        .problems
        .iter()
        .map(|problem| diagnostic(problem, source, &lines, uri, urdf_uri.as_ref()))
        .collect();
    if let Some((span, problem)) = &analysis.load_problem {
        out.push(Diagnostic {
            range: lines.range(source, span.start, span.end),
            severity: Some(DiagnosticSeverity::ERROR),
            source: Some("sotc".to_string()),
            message: format!("{}\nhelp: {}", problem.message, problem.help),
            ..Diagnostic::default()
        });
    }
    out
}

fn diagnostic(
    problem: &Problem,
    source: &str,
    lines: &LineIndex,
    uri: &Uri,
    urdf_uri: Option<&Uri>,
) -> Diagnostic {
    let span = problem.span();
    let mut message = problem.to_string();
    if let Some(help) = problem.help() {
        message.push_str(&format!("\nhelp: {help}"));
    }
    let mut related: Vec<DiagnosticRelatedInformation> = problem
        .labels()
        .into_iter()
        .flatten()
        .filter(|label| (label.offset(), label.offset() + label.len()) != (span.start, span.end))
        .filter_map(|label| {
            Some(DiagnosticRelatedInformation {
                location: Location::new(
                    uri.clone(),
                    lines.range(source, label.offset(), label.offset() + label.len()),
                ),
                message: label.label()?.to_string(),
            })
        })
        .collect();
    if let (Problem::Lower(error), Some(urdf_uri)) = (problem, urdf_uri) {
        if let Some(site) = error.urdf() {
            let (start, end) = site.range();
            let urdf_lines = LineIndex::new(site.text());
            related.push(DiagnosticRelatedInformation {
                location: Location::new(
                    urdf_uri.clone(),
                    urdf_lines.range(site.text(), start, end),
                ),
                message: site.label().to_string(),
            });
        }
    }
    Diagnostic {
        range: lines.range(source, span.start, span.end),
        severity: Some(if problem.is_error() {
            DiagnosticSeverity::ERROR
        } else {
            DiagnosticSeverity::WARNING
        }),
        code: problem
            .code()
            .map(|code| NumberOrString::String(code.to_string())),
        source: Some("sotc".to_string()),
        message,
        related_information: (!related.is_empty()).then_some(related),
        ..Diagnostic::default()
    }
}
