//! Qualified paths to the declarations of a standard-library module: after `use std::humanoid`
//! (or `use std::humanoid as h`), `humanoid::left_foot` (or `h::left_foot`) names the module's
//! `left_foot`. The paths are resolved to the plain name once the module is expanded, before
//! the checks, so the checks and the lowering see an ordinary name; a name the module does not
//! declare is E0102, with the closest name of the module.

use sot_lang::ast::{Constraint, Expr, ExprKind, Item, ItemKind, Piece};
use sot_lang::suggest::did_you_mean;

use super::error::CheckError;
use crate::stdlib;

/// A module qualifier of the piece: the name written before `::` and what it declares.
#[derive(Clone, Debug)]
pub(crate) struct Qualifier {
    /// The module's name or its `as` alias.
    name: String,
    /// `std::...`, for messages.
    module: String,
    /// The names the module declares, with those of the modules it uses.
    declared: Vec<String>,
}

/// The qualifiers of the `use std::...` items of a piece, read before they are expanded.
pub(crate) fn qualifiers(piece: &Piece) -> Vec<Qualifier> {
    let mut found = Vec::new();
    for item in &piece.items {
        let ItemKind::Use(use_item) = &item.kind else {
            continue;
        };
        if use_item.path.first().map(|p| p.name.as_str()) != Some("std") {
            continue;
        }
        let Some(module) = use_item.path.get(1) else {
            continue;
        };
        let mut declared = Vec::new();
        if !declarations(&module.name, &mut Vec::new(), &mut declared) {
            continue;
        }
        let name = use_item.alias.as_ref().unwrap_or(module);
        found.push(Qualifier {
            name: name.name.clone(),
            module: format!("std::{}", module.name),
            declared,
        });
    }
    found
}

/// Collects the names declared by module `name` and the modules it uses; false when the module
/// does not exist.
fn declarations(name: &str, seen: &mut Vec<String>, out: &mut Vec<String>) -> bool {
    let Some(module) = stdlib::module(name) else {
        return false;
    };
    if seen.iter().any(|s| s == name) {
        return true;
    }
    seen.push(name.to_string());
    for item in sot_lang::parse(module.source).piece.items {
        if let ItemKind::Use(inner) = &item.kind {
            if let Some(inner) = inner.path.get(1) {
                declarations(&inner.name, seen, out);
            }
        } else if let Some(declared) = item.name() {
            out.push(declared.name.clone());
        }
    }
    true
}

/// Replaces each `module::name` path of the piece by `name`, and reports the names a module
/// does not declare. Also returns the spans of the qualifiers of those names, where the checks
/// would report the module's name as undefined too (one problem gives one error).
pub(crate) fn resolve(
    piece: &mut Piece,
    qualifiers: &[Qualifier],
) -> (Vec<CheckError>, Vec<sot_lang::Span>) {
    let mut problems = Vec::new();
    let mut qualifier_spans = Vec::new();
    if qualifiers.is_empty() {
        return (problems, qualifier_spans);
    }
    let mut visit = |expr: &mut Expr| {
        let ExprKind::Path(path) = &mut expr.kind else {
            return;
        };
        let [first, name] = path.as_slice() else {
            return;
        };
        let Some(qualifier) = qualifiers.iter().find(|q| q.name == first.name) else {
            return;
        };
        if qualifier.declared.contains(&name.name) {
            let name = name.clone();
            *path = vec![name];
        } else {
            let help = match did_you_mean(&name.name, qualifier.declared.iter().map(String::as_str))
            {
                Some(best) => format!("did you mean `{}::{best}`?", first.name),
                None => format!(
                    "`{}` declares {}",
                    qualifier.module,
                    qualifier
                        .declared
                        .iter()
                        .map(|n| format!("`{n}`"))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            qualifier_spans.push(first.span);
            problems.push(CheckError::UndefinedName {
                name: format!("{}::{}", first.name, name.name),
                span: name.span,
                help: Some(help),
            });
        }
    };
    for item in &mut piece.items {
        item_exprs(item, &mut visit);
    }
    (problems, qualifier_spans)
}

/// Calls `visit` on every expression of `item`, inner expressions included.
fn item_exprs(item: &mut Item, visit: &mut dyn FnMut(&mut Expr)) {
    match &mut item.kind {
        ItemKind::Use(_) => {}
        ItemKind::Robot(robot) => {
            for property in &mut robot.properties {
                walk(&mut property.value, visit);
            }
        }
        ItemKind::Let(binding)
        | ItemKind::Frame(binding)
        | ItemKind::Contact(binding)
        | ItemKind::Task(binding) => {
            walk(&mut binding.value, visit);
            for property in &mut binding.properties {
                walk(&mut property.value, visit);
            }
        }
        ItemKind::Limit(limit) => match &mut limit.constraint {
            Constraint::WithinUrdf { feature, .. } => walk(feature, visit),
            Constraint::Within { feature, range } => {
                walk(feature, visit);
                walk(range, visit);
            }
            Constraint::Compare { first, rest } => {
                walk(first, visit);
                for (_, expr) in rest {
                    walk(expr, visit);
                }
            }
        },
        ItemKind::Stack(stack) => {
            for level in &mut stack.levels {
                for entry in &mut level.entries {
                    if let Some(weight) = &mut entry.weight {
                        walk(weight, visit);
                    }
                }
            }
        }
        ItemKind::Timeline(timeline) => {
            for entry in &mut timeline.entries {
                match &mut entry.when {
                    sot_lang::ast::When::At(time) => walk(time, visit),
                    sot_lang::ast::When::During(from, to) => {
                        walk(from, visit);
                        walk(to, visit);
                    }
                }
                for action in &mut entry.actions {
                    if let Some(blend) = &mut action.blend {
                        walk(blend, visit);
                    }
                    match &mut action.kind {
                        sot_lang::ast::ActionKind::Follow { reference, .. } => {
                            walk(reference, visit)
                        }
                        sot_lang::ast::ActionKind::Insert {
                            position: Some(sot_lang::ast::Position::AtLevel(level)),
                            ..
                        }
                        | sot_lang::ast::ActionKind::Move {
                            position: sot_lang::ast::Position::AtLevel(level),
                            ..
                        } => walk(level, visit),
                        _ => {}
                    }
                }
            }
        }
    }
}

fn walk(expr: &mut Expr, visit: &mut dyn FnMut(&mut Expr)) {
    visit(expr);
    match &mut expr.kind {
        ExprKind::Quantity { .. } | ExprKind::String(_) | ExprKind::Initial | ExprKind::Path(_) => {
        }
        ExprKind::Field(base, _) => walk(base, visit),
        ExprKind::Call(callee, arguments) => {
            walk(callee, visit);
            for argument in arguments {
                walk(&mut argument.value, visit);
            }
        }
        ExprKind::Tuple(items) | ExprKind::List(items) | ExprKind::Size(items) => {
            for item in items {
                walk(item, visit);
            }
        }
        ExprKind::Paren(inner) | ExprKind::Neg(inner) => walk(inner, visit),
        ExprKind::Binary(a, _, b) | ExprKind::Range(a, b) => {
            walk(a, visit);
            walk(b, visit);
        }
        ExprKind::Spline { keys, .. } => {
            for key in keys {
                walk(&mut key.time, visit);
                walk(&mut key.value, visit);
            }
        }
    }
}
