//! Visiting every span and every expression of an item in the order of the text: an item
//! parsed alone, at offset 0, is moved to where its text now starts in the piece (the
//! incremental parse reuses items this way), and a piece's expressions are numbered.

use crate::ast::{
    Action, ActionKind, Argument, Binding, Constraint, Entry, Expr, ExprId, ExprKind, Item,
    ItemKind, Keyframe, Level, LevelEntry, Piece, Position, Property, StringLit,
};
use crate::span::{Ident, Span};

impl Item {
    /// Moves every span of the item, its own included, `offset` bytes to the right.
    pub fn shift(&mut self, offset: usize) {
        if offset == 0 {
            return;
        }
        let mut shift = Rewrite {
            span: |span: &mut Span| *span = span.shifted(offset),
            expr: |_: &mut Expr| {},
        };
        shift.span(&mut self.span);
        shift.item_kind(&mut self.kind);
    }
}

impl Piece {
    /// Numbers the piece's expressions 0, 1, 2, ... in the order of the text, an expression
    /// before the ones inside it. The parser numbers each piece; a piece whose items change
    /// afterwards (a `use` expanded) is numbered again, so that no two expressions share an id.
    pub fn number_expressions(&mut self) {
        let mut next = 0;
        let mut number = Rewrite {
            span: |_: &mut Span| {},
            expr: |expr: &mut Expr| {
                expr.id = ExprId(next);
                next += 1;
            },
        };
        for item in &mut self.items {
            number.item_kind(&mut item.kind);
        }
    }
}

/// The visitor that calls `span` on every span and `expr` on every expression it meets.
struct Rewrite<S: FnMut(&mut Span), E: FnMut(&mut Expr)> {
    span: S,
    expr: E,
}

impl<S: FnMut(&mut Span), E: FnMut(&mut Expr)> Rewrite<S, E> {
    fn span(&mut self, span: &mut Span) {
        (self.span)(span);
    }

    fn ident(&mut self, ident: &mut Ident) {
        self.span(&mut ident.span);
    }

    fn idents(&mut self, idents: &mut [Ident]) {
        for ident in idents {
            self.ident(ident);
        }
    }

    fn string(&mut self, string: &mut StringLit) {
        self.span(&mut string.span);
    }

    fn item_kind(&mut self, kind: &mut ItemKind) {
        match kind {
            ItemKind::Use(item) => {
                self.idents(&mut item.path);
                if let Some(names) = &mut item.names {
                    self.idents(names);
                }
                if let Some(alias) = &mut item.alias {
                    self.ident(alias);
                }
            }
            ItemKind::Robot(robot) => {
                self.ident(&mut robot.name);
                self.string(&mut robot.urdf);
                self.properties(&mut robot.properties);
            }
            ItemKind::Let(binding)
            | ItemKind::Frame(binding)
            | ItemKind::Contact(binding)
            | ItemKind::Task(binding) => self.binding(binding),
            ItemKind::Limit(limit) => {
                self.ident(&mut limit.name);
                self.constraint(&mut limit.constraint);
            }
            ItemKind::Stack(stack) => {
                self.ident(&mut stack.name);
                for level in &mut stack.levels {
                    self.level(level);
                }
            }
            ItemKind::Timeline(timeline) => {
                for entry in &mut timeline.entries {
                    self.entry(entry);
                }
            }
        }
    }

    fn binding(&mut self, binding: &mut Binding) {
        self.ident(&mut binding.name);
        self.expr(&mut binding.value);
        self.properties(&mut binding.properties);
    }

    fn properties(&mut self, properties: &mut [Property]) {
        for property in properties {
            self.ident(&mut property.key);
            self.expr(&mut property.value);
            self.span(&mut property.span);
        }
    }

    fn constraint(&mut self, constraint: &mut Constraint) {
        match constraint {
            Constraint::WithinUrdf { feature, urdf_span } => {
                self.expr(feature);
                self.span(urdf_span);
            }
            Constraint::Within { feature, range } => {
                self.expr(feature);
                self.expr(range);
            }
            Constraint::Compare { first, rest } => {
                self.expr(first);
                for (_, bound) in rest {
                    self.expr(bound);
                }
            }
        }
    }

    fn level(&mut self, level: &mut Level) {
        for LevelEntry { name, weight, span } in &mut level.entries {
            self.ident(name);
            if let Some(weight) = weight {
                self.expr(weight);
            }
            self.span(span);
        }
        if let Some(damping) = &mut level.damping {
            self.expr(damping);
        }
        self.span(&mut level.span);
    }

    fn entry(&mut self, entry: &mut Entry) {
        match &mut entry.when {
            crate::ast::When::At(time) => self.expr(time),
            crate::ast::When::During(from, to) => {
                self.expr(from);
                self.expr(to);
            }
        }
        for action in &mut entry.actions {
            self.action(action);
        }
        self.span(&mut entry.span);
    }

    fn action(&mut self, action: &mut Action) {
        match &mut action.kind {
            ActionKind::MakeContact(names) | ActionKind::Release(names) => self.idents(names),
            ActionKind::Insert { task, position } => {
                self.ident(task);
                if let Some(position) = position {
                    self.position(position);
                }
            }
            ActionKind::Remove(name) | ActionKind::SwitchStack(name) => self.ident(name),
            ActionKind::Move { task, position } => {
                self.ident(task);
                self.position(position);
            }
            ActionKind::Follow { task, reference } => {
                self.ident(task);
                self.expr(reference);
            }
            ActionKind::End | ActionKind::Flight => {}
            ActionKind::Walk(properties) => self.properties(properties),
        }
        if let Some(blend) = &mut action.blend {
            self.expr(blend);
        }
        self.span(&mut action.span);
    }

    fn position(&mut self, position: &mut Position) {
        match position {
            Position::Before(name) | Position::After(name) | Position::With(name) => {
                self.ident(name)
            }
            Position::AtLevel(level) => self.expr(level),
        }
    }

    fn exprs(&mut self, exprs: &mut [Expr]) {
        for expr in exprs {
            self.expr(expr);
        }
    }

    fn expr(&mut self, expr: &mut Expr) {
        (self.expr)(expr);
        self.span(&mut expr.span);
        match &mut expr.kind {
            ExprKind::Quantity { unit, .. } => {
                if let Some(unit) = unit {
                    self.span(&mut unit.span);
                }
            }
            ExprKind::String(_) | ExprKind::Initial => {}
            ExprKind::Path(path) => self.idents(path),
            ExprKind::Field(base, field) => {
                self.expr(base);
                self.ident(field);
            }
            ExprKind::Call(callee, arguments) => {
                self.expr(callee);
                for Argument { name, value } in arguments {
                    if let Some(name) = name {
                        self.ident(name);
                    }
                    self.expr(value);
                }
            }
            ExprKind::Tuple(items) | ExprKind::List(items) | ExprKind::Size(items) => {
                self.exprs(items)
            }
            ExprKind::Paren(inner) | ExprKind::Neg(inner) => self.expr(inner),
            ExprKind::Binary(left, _, right) | ExprKind::Range(left, right) => {
                self.expr(left);
                self.expr(right);
            }
            ExprKind::Spline {
                interpolation,
                keys,
            } => {
                if let Some(interpolation) = interpolation {
                    self.ident(interpolation);
                }
                for Keyframe { time, value } in keys {
                    self.expr(time);
                    self.expr(value);
                }
            }
        }
    }
}
