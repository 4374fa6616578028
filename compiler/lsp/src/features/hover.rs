//! Hover: a name's declaration and doc comment, a task kind's feature and dimension, a
//! quantity's SI value, a `within urdf` limit's bounds, a stdlib module's documentation, and
//! the URDF element a robot call names.

use lsp_types::{Hover, HoverContents, MarkupContent, MarkupKind, Position};
use sot_lang::ast::{Constraint, ExprKind, Item, ItemKind};
use sot_lang::units::{parse_unit, UNIT_SYMBOLS};
use sot_lang::Span;

use crate::document::Document;
use crate::index::NameKind;
use crate::robot::LoadedRobot;
use crate::server::{offset_of, RequestError};
use crate::tokens::{tokenize, TokenKind};

/// Each task kind: its function, its feature, its dimension (from the language reference).
pub const TASK_KINDS: &[(&str, &str, &str)] = &[
    ("com", "the centre of mass along the named axes", "1 to 3"),
    ("placement", "the position and orientation of a frame", "6"),
    ("position", "the position of a frame", "3"),
    ("orientation", "the orientation of a frame", "3"),
    (
        "posture",
        "joint positions, of all joints or a subset",
        "one per joint",
    ),
    ("gaze", "the frame's z axis pointing at a point", "2"),
    ("angular_momentum", "the centroidal angular momentum", "3"),
    ("force", "regularisation of a contact's force", "3 or 6"),
];

/// The hover at `position`, or `None` where there is nothing to say.
pub fn hover(document: &Document, position: Position) -> Result<Option<Hover>, RequestError> {
    let offset = offset_of(document, position)?;
    let Some(analysis) = &document.analysis else {
        return Ok(None);
    };
    let source = document.text.as_str();
    let found = name_hover(document, offset)
        .or_else(|| {
            let call = analysis.index.robot_call_at(offset)?;
            let robot = analysis.robot.as_ref()?;
            Some((call.span, urdf_element(robot, &call.method, &call.name)))
        })
        .or_else(|| token_hover(document, offset));
    Ok(found.map(|(span, value)| Hover {
        contents: HoverContents::Markup(MarkupContent {
            kind: MarkupKind::Markdown,
            value,
        }),
        range: Some(document.lines.range(source, span.start, span.end)),
    }))
}

/// The hover of a declared name: the declaration's first line, its docs and what it is.
fn name_hover(document: &Document, offset: usize) -> Option<(Span, String)> {
    let analysis = document.analysis.as_ref()?;
    let ident = match analysis.index.name_at(offset) {
        Some(ident) => ident.clone(),
        None => unparsed_name_at(document, offset)?,
    };
    let declaration = analysis.index.declaration(&ident.name)?;
    let (item, source) = if declaration.imported {
        let (module, item) = crate::stdlib::declaration(&ident.name)?;
        (item, module.source)
    } else {
        (
            analysis.piece.items.get(declaration.item)?,
            document.text.as_str(),
        )
    };
    let mut text = format!("```sot\n{}\n```", headline(item, source));
    if declaration.imported {
        if let Some((module, _)) = crate::stdlib::declaration(&ident.name) {
            text.push_str(&format!("\n\nfrom `std::{}`", module.name));
        }
    }
    if !item.docs.is_empty() {
        text.push_str("\n\n");
        text.push_str(&item.docs.join("\n"));
    }
    for fact in facts(item, declaration.kind, analysis.robot.as_ref()) {
        text.push_str("\n\n");
        text.push_str(&fact);
    }
    Some((ident.span, text))
}

/// The item's text up to its block (or its first line), as a signature.
fn headline(item: &Item, source: &str) -> String {
    let text = source.get(item.span.start..item.span.end).unwrap_or("");
    let cut = text.find('{').unwrap_or(text.len());
    let first = text[..cut].trim_end();
    let line = first.lines().next().unwrap_or("").trim_end();
    line.to_string()
}

/// What the server knows of an item beyond its text: a task's feature and dimension, a
/// frame's link, a `within urdf` limit's bounds.
fn facts(item: &Item, kind: NameKind, robot: Option<&LoadedRobot>) -> Vec<String> {
    let mut facts = Vec::new();
    match (&item.kind, kind) {
        (ItemKind::Task(binding), _) => {
            if let Some(function) = callee(&binding.value.kind) {
                if let Some((name, feature, dimension)) =
                    TASK_KINDS.iter().find(|(name, _, _)| *name == function)
                {
                    facts.push(format!(
                        "task kind `{name}`: {feature}; dimension {dimension}"
                    ));
                }
            }
        }
        (ItemKind::Frame(binding), _) => {
            if let (Some(robot), Some(name)) = (robot, robot_name(&binding.value.kind)) {
                facts.push(frame_fact(robot, &name));
            }
        }
        (ItemKind::Limit(limit), _) => {
            if let (Constraint::WithinUrdf { feature, .. }, Some(robot)) =
                (&limit.constraint, robot)
            {
                if let Some(function) = callee(&feature.kind) {
                    facts.push(urdf_bounds(robot, function));
                }
            }
        }
        _ => {}
    }
    facts
}

/// The function a value calls or names: `com` for `com(axes: xy)`, `torque` for `torque`.
fn callee(kind: &ExprKind) -> Option<&str> {
    match kind {
        ExprKind::Call(callee, _) => callee_name(&callee.kind),
        other => callee_name(other),
    }
}

fn callee_name(kind: &ExprKind) -> Option<&str> {
    match kind {
        ExprKind::Path(path) => path.last().map(|ident| ident.name.as_str()),
        _ => None,
    }
}

/// The URDF name of `rb.frame("x")` or `rb.link("x")`, also inside `+ translate(...)`.
fn robot_name(kind: &ExprKind) -> Option<String> {
    match kind {
        ExprKind::Call(callee, arguments) => match (&callee.kind, arguments.first()) {
            (ExprKind::Field(_, method), Some(argument))
                if matches!(method.name.as_str(), "frame" | "link") =>
            {
                match &argument.value.kind {
                    ExprKind::String(name) => Some(name.clone()),
                    _ => None,
                }
            }
            _ => None,
        },
        ExprKind::Binary(left, _, _) => robot_name(&left.kind),
        ExprKind::Paren(inner) => robot_name(&inner.kind),
        _ => None,
    }
}

/// A frame's link and where the URDF defines it.
fn frame_fact(robot: &LoadedRobot, name: &str) -> String {
    match robot.parent_link(name) {
        Some(link) if link == name => format!("`{name}` is a link of `{}`", robot.display),
        Some(link) => format!(
            "`{name}` moves with the link `{link}` of `{}`",
            robot.display
        ),
        None => format!("`{name}` is not a frame of `{}`", robot.display),
    }
}

/// The bounds `within urdf` takes for a joint feature, one line per joint.
fn urdf_bounds(robot: &LoadedRobot, feature: &str) -> String {
    let model = &robot.model;
    let mut lines = vec![format!("bounds from `{}`:", robot.display), String::new()];
    lines.push("| joint | lower | upper |".to_string());
    lines.push("| --- | --- | --- |".to_string());
    for joint in model.joints().iter().skip(1) {
        if joint.nv == 0 || joint.nq == 7 {
            continue;
        }
        let (q, v) = (joint.idx_q, joint.idx_v);
        let (lower, upper, unit) = match feature {
            "joint_position" => (
                model.lower_position_limit()[q],
                model.upper_position_limit()[q],
                "rad",
            ),
            "joint_velocity" => (
                -model.velocity_limit()[v],
                model.velocity_limit()[v],
                "rad/s",
            ),
            "torque" => (-model.effort_limit()[v], model.effort_limit()[v], "Nm"),
            _ => return format!("`{feature}` takes no bounds from the URDF"),
        };
        lines.push(format!(
            "| `{}` | {lower} {unit} | {upper} {unit} |",
            joint.name
        ));
    }
    lines.join("\n")
}

/// The hover of a URDF element named by a robot call.
pub fn urdf_element(robot: &LoadedRobot, method: &str, name: &str) -> String {
    let line = robot
        .model
        .urdf_index()
        .line(name)
        .map(|line| format!(" (`{}:{line}`)", robot.display))
        .unwrap_or_default();
    if method == "joints" {
        return match robot.model.joint_id(name) {
            Some(id) => {
                let joint = robot.model.joint(id);
                let q = joint.idx_q;
                format!(
                    "joint `{name}`{line}: {}, moves the link `{}`, position {} .. {} rad",
                    joint.kind.name(),
                    joint.child_link,
                    robot.model.lower_position_limit()[q],
                    robot.model.upper_position_limit()[q]
                )
            }
            None => format!("`{name}` is not a joint of `{}`", robot.display),
        };
    }
    format!("{}{line}", frame_fact(robot, name))
}

/// The hover of a token the index does not know: a unit or a quantity's SI value, a task kind,
/// a stdlib module.
/// The declared name under the cursor in text that no parsed item covers (an item being
/// typed, which does not parse yet): the word of the token scan, when the piece declares it.
fn unparsed_name_at(document: &Document, offset: usize) -> Option<sot_lang::Ident> {
    let analysis = document.analysis.as_ref()?;
    let parsed = analysis
        .piece
        .items
        .iter()
        .any(|item| item.span.start <= offset && offset <= item.span.end);
    if parsed {
        return None;
    }
    let source = document.text.as_str();
    let token = tokenize(source).into_iter().find(|token| {
        token.kind == TokenKind::Ident && token.span.start <= offset && offset <= token.span.end
    })?;
    let name = token.text(source);
    analysis.index.declaration(name)?;
    Some(sot_lang::Ident {
        name: name.to_string(),
        span: token.span,
    })
}

fn token_hover(document: &Document, offset: usize) -> Option<(Span, String)> {
    let source = document.text.as_str();
    let tokens = tokenize(source);
    let at = tokens.iter().position(|token| {
        token.span.start <= offset && offset <= token.span.end && !token.is_trivia()
    })?;
    let token = tokens[at];
    let text = token.text(source);
    let previous = tokens[..at].iter().rev().find(|token| !token.is_trivia());
    let next = tokens[at + 1..].iter().find(|token| !token.is_trivia());
    let unit_after = |number: &crate::tokens::Token| {
        let mut end = number.span.end;
        let rest = &source[end..];
        let gap = rest.len() - rest.trim_start_matches([' ', '\t']).len();
        end += gap;
        let unit: String = source[end..]
            .chars()
            .take_while(|c| c.is_ascii_alphanumeric() || matches!(c, '/' | '^' | '-'))
            .collect();
        (unit.starts_with(|c: char| c.is_ascii_alphabetic())).then_some((end, unit))
    };
    match token.kind {
        TokenKind::Number => {
            let value: f64 = text.parse().ok()?;
            let (start, unit) = unit_after(&token)?;
            let parsed = parse_unit(&unit, Span::new(start, start + unit.len())).ok()?;
            Some((
                Span::new(token.span.start, start + unit.len()),
                format!(
                    "`{text} {unit}` = {} (SI, {})",
                    sot_compiler::check::types::si_text(value * parsed.scale, parsed.dimension),
                    parsed.dimension.describe()
                ),
            ))
        }
        TokenKind::Ident => {
            if let Some(number) = previous.filter(|p| p.kind == TokenKind::Number) {
                if let Some((start, unit)) = unit_after(number) {
                    if start <= token.span.start && token.span.start < start + unit.len() {
                        let parsed =
                            parse_unit(&unit, Span::new(start, start + unit.len())).ok()?;
                        let symbols: Vec<String> = UNIT_SYMBOLS
                            .iter()
                            .filter(|(symbol, _, _)| {
                                unit.split(['/', '^']).any(|part| part == *symbol)
                            })
                            .map(|(symbol, scale, _)| format!("`{symbol}` = {scale}"))
                            .collect();
                        return Some((
                            Span::new(start, start + unit.len()),
                            format!(
                                "unit `{unit}`: {}, {} in SI units ({})",
                                parsed.dimension.describe(),
                                parsed.scale,
                                symbols.join(", ")
                            ),
                        ));
                    }
                }
            }
            let after_std = previous.is_some_and(|p| p.text(source) == "::")
                && tokens[..at]
                    .iter()
                    .rev()
                    .filter(|t| !t.is_trivia())
                    .nth(1)
                    .is_some_and(|t| t.text(source) == "std");
            if after_std {
                let module = crate::stdlib::module(text)?;
                return Some((
                    token.span,
                    format!("module `std::{}`\n\n{}", module.name, module.docs),
                ));
            }
            let called = next.is_some_and(|n| n.text(source) == "(");
            if called {
                if let Some((name, feature, dimension)) =
                    TASK_KINDS.iter().find(|(name, _, _)| *name == text)
                {
                    return Some((
                        token.span,
                        format!("task kind `{name}`: {feature}; dimension {dimension}"),
                    ));
                }
                if let Some((_, signature, takes)) = sot_compiler::check::BUILTINS
                    .iter()
                    .find(|(name, _, _)| *name == text)
                {
                    return Some((
                        token.span,
                        format!("```sot\n{signature}\n```\n\ntakes {takes}"),
                    ));
                }
            }
            None
        }
        _ => None,
    }
}
