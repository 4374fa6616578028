//! Reads the workspace's Rust sources for the diagnostic codes they write in
//! `#[diagnostic(code(...))]` attributes, and for the tests that raise them.
//!
//! The walk starts at the workspace root (the first ancestor whose `Cargo.toml` has a
//! `[workspace]` table) and visits every directory but `target` and hidden ones, so it finds the
//! sources wherever a crate lives.

use std::path::{Path, PathBuf};

/// One `#[diagnostic(code(...))]` attribute of the sources.
#[derive(Debug, Clone)]
pub struct CodeSite {
    /// The code, as written, e.g. `sot::schedule::json`.
    pub code: String,
    /// `warning` when the attribute says `severity(Warning)`, else `error`.
    pub severity: &'static str,
    /// The item the attribute is on: `Enum::Variant` for a variant, `Struct` for a struct.
    pub item: String,
    /// The file, relative to the workspace root.
    pub file: PathBuf,
    /// The 1-based line of the attribute.
    pub line: usize,
}

/// The workspace root: the first ancestor of this crate whose `Cargo.toml` has `[workspace]`.
pub fn workspace_root() -> PathBuf {
    let mut dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    loop {
        let manifest = std::fs::read_to_string(dir.join("Cargo.toml")).unwrap_or_default();
        if manifest.lines().any(|line| line.trim() == "[workspace]") {
            return dir.to_path_buf();
        }
        dir = dir
            .parent()
            .expect("the tests crate is inside a Cargo workspace");
    }
}

pub use sot_tests::files_ending_with;

/// Every `#[diagnostic(...)]` attribute with a `code(...)` in the Rust files under `root`, but
/// for this scanner's own folder, whose tests hold made-up attributes.
pub fn code_sites(root: &Path) -> Vec<CodeSite> {
    let mut sites = Vec::new();
    for path in files_ending_with(root, ".rs") {
        let file = path.strip_prefix(root).unwrap_or(&path).to_path_buf();
        if file.starts_with("tests/tests/code_sources") {
            continue;
        }
        let text = std::fs::read_to_string(&path).expect("a readable source file");
        sites.extend(sites_in(&text, &file));
    }
    sites
}

/// The code sites of one file's text.
pub fn sites_in(text: &str, file: &Path) -> Vec<CodeSite> {
    // Written in two pieces so that this file does not match itself.
    const OPEN: &str = concat!("#[diag", "nostic(");
    let mut sites = Vec::new();
    let mut from = 0;
    while let Some(found) = text[from..].find(OPEN) {
        let start = from + found;
        let line_start = text[..start].rfind('\n').map_or(0, |at| at + 1);
        if !text[line_start..start].trim().is_empty() {
            // In a comment or a string, not an attribute.
            from = start + OPEN.len();
            continue;
        }
        let inner_start = start + OPEN.len();
        let Some(inner_end) = closing_paren(text, inner_start) else {
            panic!("{}: unbalanced `#[diagnostic(`", file.display());
        };
        from = inner_end;
        let inner = &text[inner_start..inner_end];
        let Some(code) = call_argument(inner, "code") else {
            continue;
        };
        let severity = match call_argument(inner, "severity").as_deref() {
            Some("Warning") => "warning",
            _ => "error",
        };
        sites.push(CodeSite {
            code,
            severity,
            item: item_after(text, inner_end, start),
            file: file.to_path_buf(),
            line: text[..start].matches('\n').count() + 1,
        });
    }
    sites
}

/// The byte index of the `)` closing the parenthesis opened just before `from`, skipping
/// string literals.
fn closing_paren(text: &str, from: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let (mut depth, mut i) = (1usize, from);
    while i < bytes.len() {
        match bytes[i] {
            b'"' => {
                i += 1;
                while i < bytes.len() && bytes[i] != b'"' {
                    i += if bytes[i] == b'\\' { 2 } else { 1 };
                }
            }
            b'(' => depth += 1,
            b')' => {
                depth -= 1;
                if depth == 0 {
                    return Some(i);
                }
            }
            _ => {}
        }
        i += 1;
    }
    None
}

/// The argument of `name(...)` at the top level of an attribute's arguments, e.g. `code`.
fn call_argument(inner: &str, name: &str) -> Option<String> {
    let bytes = inner.as_bytes();
    let mut from = 0;
    while let Some(found) = inner[from..].find(name) {
        let at = from + found;
        from = at + name.len();
        let before_ok =
            at == 0 || !(bytes[at - 1].is_ascii_alphanumeric() || bytes[at - 1] == b'_');
        let rest = inner[from..].trim_start();
        if before_ok && rest.starts_with('(') && !inside_string(inner, at) {
            let open = inner.len() - rest.len() + 1;
            let close = closing_paren(inner, open)?;
            return Some(inner[open..close].trim().to_owned());
        }
    }
    None
}

/// Whether byte `at` of `text` is inside a string literal.
fn inside_string(text: &str, at: usize) -> bool {
    let bytes = text.as_bytes();
    let (mut inside, mut i) = (false, 0);
    while i < at {
        match bytes[i] {
            b'\\' if inside => i += 1,
            b'"' => inside = !inside,
            _ => {}
        }
        i += 1;
    }
    inside
}

/// The item an attribute ending at `end` is on: the next identifier after further attributes,
/// doc comments and `pub`; qualified by the enclosing enum unless it is a struct.
fn item_after(text: &str, end: usize, start: usize) -> String {
    let mut rest = &text[end + 2..];
    loop {
        rest = rest.trim_start();
        if rest.starts_with("#[") {
            let close = closing_bracket(rest).unwrap_or(rest.len() - 1);
            rest = &rest[close + 1..];
        } else if rest.starts_with("//") {
            rest = rest.split_once('\n').map_or("", |(_, after)| after);
        } else if let Some(after) = rest.strip_prefix("pub ") {
            rest = after;
        } else {
            break;
        }
    }
    if let Some(after) = rest.strip_prefix("struct ") {
        return identifier(after).to_owned();
    }
    let variant = identifier(rest);
    match text[..start].rfind("enum ") {
        Some(at) => format!("{}::{variant}", identifier(&text[at + 5..])),
        None => variant.to_owned(),
    }
}

/// The index of the `]` closing the `[` at index 1 of `text`.
fn closing_bracket(text: &str) -> Option<usize> {
    let mut depth = 0usize;
    for (i, c) in text.char_indices() {
        match c {
            '[' => depth += 1,
            ']' => {
                depth -= 1;
                if depth == 0 {
                    return Some(i);
                }
            }
            _ => {}
        }
    }
    None
}

/// The identifier at the start of `text`.
fn identifier(text: &str) -> &str {
    let text = text.trim_start();
    let end = text
        .find(|c: char| !(c.is_ascii_alphanumeric() || c == '_'))
        .unwrap_or(text.len());
    &text[..end]
}

/// The test code of the workspace, as `(file, text)`: every Rust file under a `tests` directory,
/// the `#[cfg(test)]` part of every other Rust file, and every committed snapshot.
pub fn test_texts(root: &Path) -> Vec<(PathBuf, String)> {
    let mut texts = Vec::new();
    for path in files_ending_with(root, ".rs") {
        let text = std::fs::read_to_string(&path).expect("a readable source file");
        let relative = path.strip_prefix(root).unwrap_or(&path).to_path_buf();
        // The registry's meta-tests name codes without raising them.
        if relative.starts_with("tests/tests/codes.rs")
            || relative.starts_with("tests/tests/code_sources")
        {
            continue;
        }
        if relative
            .components()
            .any(|part| part.as_os_str() == "tests")
        {
            texts.push((relative, text));
        } else if let Some(at) = text.find("#[cfg(test)]") {
            texts.push((relative, text[at..].to_owned()));
        }
    }
    for path in files_ending_with(root, ".snap") {
        let text = std::fs::read_to_string(&path).expect("a readable snapshot");
        texts.push((path.strip_prefix(root).unwrap_or(&path).to_path_buf(), text));
    }
    texts
}

/// Whether `text` holds `word` with no identifier character on either side.
pub fn contains_word(text: &str, word: &str) -> bool {
    let is_ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    text.match_indices(word).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let after = text[at + word.len()..].chars().next();
        !before.is_some_and(is_ident) && !after.is_some_and(is_ident)
    })
}

#[test]
fn the_scanner_reads_multi_line_attributes_and_their_items() {
    let text = r#"
pub enum SomeError {
    /// A doc line (with parentheses).
    #[error("it failed (badly)")]
    #[diagnostic(
        code(sot::demo::first),
        help("write `code(x)` rather than (y)")
    )]
    First { at: String },
    #[diagnostic(severity(Warning), code(E9999))]
    Second,
}
#[derive(Debug)]
#[diagnostic(code(sot::demo::third), help("{help}"))]
pub struct ThirdError { help: String }
fn f() { report.with_source_code(source) }
"#;
    let sites = sites_in(text, Path::new("demo.rs"));
    let found: Vec<(&str, &str, &str, usize)> = sites
        .iter()
        .map(|s| (s.code.as_str(), s.severity, s.item.as_str(), s.line))
        .collect();
    assert_eq!(
        found,
        [
            ("sot::demo::first", "error", "SomeError::First", 5),
            ("E9999", "warning", "SomeError::Second", 10),
            ("sot::demo::third", "error", "ThirdError", 14),
        ]
    );
    assert!(contains_word("x SomeError::First {", "SomeError::First"));
    assert!(!contains_word("SomeError::FirstOne", "SomeError::First"));
}
