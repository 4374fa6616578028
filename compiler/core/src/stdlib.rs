//! The standard library: `.sot` modules embedded in the binary, and the expansion of
//! `use std::...` items.
//!
//! `use std::m` (with or without `::{names}`) brings every declaration of module `m` into the
//! piece, as if written there; modules may use other modules. The imported items carry the span
//! of the `use` item, so a problem inside them (for example a parameter the piece does not
//! declare) points at the `use` line. Modules are parameterised by names the piece declares:
//! `std::humanoid` needs the sole frames `lsole` and `rsole`, `sole_size` and `friction`.

use sot_lang::ast::{
    Constraint, Expr, ExprKind, Item, ItemKind, Piece, Position, Property, StringLit,
};
use sot_lang::{Ident, Span};

use crate::check::error::CheckError;

/// One module of the standard library.
#[derive(Clone, Copy, Debug)]
pub struct Module {
    /// The name after `std::`.
    pub name: &'static str,
    /// The source text.
    pub source: &'static str,
}

/// Every module of the standard library.
pub const MODULES: &[Module] = &[
    Module {
        name: "gains",
        source: include_str!("../../../stdlib/gains.sot"),
    },
    Module {
        name: "humanoid",
        source: include_str!("../../../stdlib/humanoid.sot"),
    },
    Module {
        name: "limits",
        source: include_str!("../../../stdlib/limits.sot"),
    },
];

/// The module `std::name`.
pub fn module(name: &str) -> Option<&'static Module> {
    MODULES.iter().find(|module| module.name == name)
}

/// Replaces the `use std::...` items of a piece by the items of their modules, each module
/// once. Returns the spans of the replaced `use` items (imported items carry them) and the
/// problems: unknown modules.
pub(crate) fn expand(piece: &mut Piece) -> (Vec<Span>, Vec<CheckError>) {
    let mut included: Vec<&str> = Vec::new();
    let mut spans = Vec::new();
    let mut problems = Vec::new();
    let items = std::mem::take(&mut piece.items);
    for item in items {
        let ItemKind::Use(use_item) = &item.kind else {
            piece.items.push(item);
            continue;
        };
        if use_item.path.first().map(|p| p.name.as_str()) != Some("std") {
            piece.items.push(item);
            continue;
        }
        let name = use_item.path.get(1).map_or("", |p| p.name.as_str());
        let Some(module) = module(name) else {
            let names: Vec<String> = MODULES
                .iter()
                .map(|m| format!("`std::{}`", m.name))
                .collect();
            let span = use_item.path.get(1).map_or(item.span, |p| p.span);
            let help = match sot_lang::suggest::did_you_mean(name, MODULES.iter().map(|m| m.name)) {
                Some(best) => format!(
                    "did you mean `std::{best}`? the standard library has {}",
                    names.join(", ")
                ),
                None => format!("the standard library has {}", names.join(", ")),
            };
            problems.push(CheckError::UnknownModule {
                name: use_item
                    .path
                    .iter()
                    .map(|p| p.name.as_str())
                    .collect::<Vec<_>>()
                    .join("::"),
                span,
                help,
            });
            continue;
        };
        spans.push(item.span);
        include(module, item.span, &mut included, &mut piece.items);
    }
    (spans, problems)
}

/// Appends the items of `module` (and of the modules it uses) with their spans set to `span`.
fn include(
    module: &'static Module,
    span: Span,
    included: &mut Vec<&'static str>,
    out: &mut Vec<Item>,
) {
    if included.contains(&module.name) {
        return;
    }
    included.push(module.name);
    // The modules parse without error: a test checks it.
    let parsed = sot_lang::parse(module.source);
    for mut item in parsed.piece.items {
        if let ItemKind::Use(use_item) = &item.kind {
            if let Some(inner) = use_item.path.get(1).and_then(|p| self::module(&p.name)) {
                include(inner, span, included, out);
            }
            continue;
        }
        respan_item(&mut item, span);
        out.push(item);
    }
}

fn respan_ident(ident: &mut Ident, span: Span) {
    ident.span = span;
}

fn respan_properties(properties: &mut [Property], span: Span) {
    for property in properties {
        property.span = span;
        respan_ident(&mut property.key, span);
        respan_expr(&mut property.value, span);
    }
}

fn respan_item(item: &mut Item, span: Span) {
    item.span = span;
    match &mut item.kind {
        ItemKind::Use(_) => {}
        ItemKind::Robot(robot) => {
            respan_ident(&mut robot.name, span);
            let StringLit {
                span: string_span, ..
            } = &mut robot.urdf;
            *string_span = span;
            respan_properties(&mut robot.properties, span);
        }
        ItemKind::Let(binding)
        | ItemKind::Frame(binding)
        | ItemKind::Contact(binding)
        | ItemKind::Task(binding) => {
            respan_ident(&mut binding.name, span);
            respan_expr(&mut binding.value, span);
            respan_properties(&mut binding.properties, span);
        }
        ItemKind::Limit(limit) => {
            respan_ident(&mut limit.name, span);
            match &mut limit.constraint {
                Constraint::WithinUrdf { feature, urdf_span } => {
                    respan_expr(feature, span);
                    *urdf_span = span;
                }
                Constraint::Within { feature, range } => {
                    respan_expr(feature, span);
                    respan_expr(range, span);
                }
                Constraint::Compare { first, rest } => {
                    respan_expr(first, span);
                    for (_, expr) in rest {
                        respan_expr(expr, span);
                    }
                }
            }
        }
        ItemKind::Stack(stack) => {
            respan_ident(&mut stack.name, span);
            for level in &mut stack.levels {
                level.span = span;
                for entry in &mut level.entries {
                    entry.span = span;
                    respan_ident(&mut entry.name, span);
                    if let Some(weight) = &mut entry.weight {
                        respan_expr(weight, span);
                    }
                }
            }
        }
        ItemKind::Timeline(timeline) => {
            for entry in &mut timeline.entries {
                entry.span = span;
                for action in &mut entry.actions {
                    action.span = span;
                    if let Some(blend) = &mut action.blend {
                        respan_expr(blend, span);
                    }
                    if let sot_lang::ast::ActionKind::Insert {
                        position: Some(Position::AtLevel(expr)),
                        ..
                    } = &mut action.kind
                    {
                        respan_expr(expr, span);
                    }
                }
            }
        }
    }
}

fn respan_expr(expr: &mut Expr, span: Span) {
    expr.span = span;
    match &mut expr.kind {
        ExprKind::Quantity { unit, .. } => {
            if let Some(unit) = unit {
                unit.span = span;
            }
        }
        ExprKind::String(_) | ExprKind::Initial => {}
        ExprKind::Path(path) => path.iter_mut().for_each(|ident| respan_ident(ident, span)),
        ExprKind::Field(base, name) => {
            respan_expr(base, span);
            respan_ident(name, span);
        }
        ExprKind::Call(callee, arguments) => {
            respan_expr(callee, span);
            for argument in arguments {
                if let Some(name) = &mut argument.name {
                    respan_ident(name, span);
                }
                respan_expr(&mut argument.value, span);
            }
        }
        ExprKind::Tuple(items) | ExprKind::List(items) | ExprKind::Size(items) => {
            items.iter_mut().for_each(|item| respan_expr(item, span))
        }
        ExprKind::Paren(inner) | ExprKind::Neg(inner) => respan_expr(inner, span),
        ExprKind::Binary(a, _, b) | ExprKind::Range(a, b) => {
            respan_expr(a, span);
            respan_expr(b, span);
        }
        ExprKind::Spline {
            interpolation,
            keys,
        } => {
            if let Some(interpolation) = interpolation {
                respan_ident(interpolation, span);
            }
            for key in keys {
                respan_expr(&mut key.time, span);
                respan_expr(&mut key.value, span);
            }
        }
    }
}
