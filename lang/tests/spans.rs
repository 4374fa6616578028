//! Every node of the AST carries a byte span: non-empty, inside its parent, and without
//! surrounding whitespace or comments. Checked over every piece that parses.

mod pieces;

use sot_lang::ast::*;
use sot_lang::{Ident, Span};

struct SpanChecker<'a> {
    source: &'a str,
    name: String,
    count: usize,
}

impl SpanChecker<'_> {
    fn span(&mut self, span: Span, parent: Span, what: &str) {
        self.count += 1;
        let text = self
            .source
            .get(span.start..span.end)
            .unwrap_or_else(|| panic!("{}: {what} span {span:?} is not in the source", self.name));
        assert!(
            !text.is_empty(),
            "{}: empty {what} span at {span:?}",
            self.name
        );
        assert_eq!(
            text,
            text.trim(),
            "{}: {what} span {span:?} has surrounding whitespace",
            self.name
        );
        assert!(
            parent.start <= span.start && span.end <= parent.end,
            "{}: {what} {span:?} is outside its parent {parent:?}",
            self.name
        );
        let last_line = text.rsplit('\n').next().unwrap_or(text);
        assert!(
            !last_line.trim_start().starts_with('#'),
            "{}: {what} span {span:?} ends in a comment",
            self.name
        );
    }

    fn ident(&mut self, ident: &Ident, parent: Span) {
        self.span(ident.span, parent, "name");
        assert_eq!(&self.source[ident.span.start..ident.span.end], ident.name);
    }

    fn expr(&mut self, expr: &Expr, parent: Span) {
        self.span(expr.span, parent, "expression");
        let here = expr.span;
        match &expr.kind {
            ExprKind::Quantity { unit, .. } => {
                if let Some(unit) = unit {
                    self.span(unit.span, here, "unit");
                }
            }
            ExprKind::String(_) | ExprKind::Initial => {}
            ExprKind::Path(path) => path.iter().for_each(|ident| self.ident(ident, here)),
            ExprKind::Field(base, name) => {
                self.expr(base, here);
                self.ident(name, here);
            }
            ExprKind::Call(callee, arguments) => {
                self.expr(callee, here);
                for argument in arguments {
                    if let Some(name) = &argument.name {
                        self.ident(name, here);
                    }
                    self.expr(&argument.value, here);
                }
            }
            ExprKind::Tuple(items) | ExprKind::List(items) | ExprKind::Size(items) => {
                items.iter().for_each(|item| self.expr(item, here));
            }
            ExprKind::Paren(inner) | ExprKind::Neg(inner) => self.expr(inner, here),
            ExprKind::Binary(lhs, _, rhs) | ExprKind::Range(lhs, rhs) => {
                self.expr(lhs, here);
                self.expr(rhs, here);
            }
            ExprKind::Spline {
                interpolation,
                keys,
            } => {
                if let Some(kind) = interpolation {
                    self.ident(kind, here);
                }
                for key in keys {
                    self.expr(&key.time, here);
                    self.expr(&key.value, here);
                }
            }
        }
    }

    fn binding(&mut self, binding: &Binding, here: Span) {
        self.ident(&binding.name, here);
        self.expr(&binding.value, here);
        for property in &binding.properties {
            self.span(property.span, here, "property");
            self.ident(&property.key, property.span);
            self.expr(&property.value, property.span);
        }
    }

    fn item(&mut self, item: &Item, file: Span) {
        self.span(item.span, file, "item");
        let here = item.span;
        match &item.kind {
            ItemKind::Use(use_item) => {
                use_item
                    .path
                    .iter()
                    .for_each(|ident| self.ident(ident, here));
                use_item
                    .names
                    .iter()
                    .flatten()
                    .for_each(|ident| self.ident(ident, here));
                use_item
                    .alias
                    .iter()
                    .for_each(|ident| self.ident(ident, here));
            }
            ItemKind::Robot(robot) => {
                self.ident(&robot.name, here);
                self.span(robot.urdf.span, here, "string");
                for property in &robot.properties {
                    self.span(property.span, here, "property");
                    self.expr(&property.value, property.span);
                }
            }
            ItemKind::Let(binding)
            | ItemKind::Frame(binding)
            | ItemKind::Contact(binding)
            | ItemKind::Task(binding) => self.binding(binding, here),
            ItemKind::Limit(limit) => {
                self.ident(&limit.name, here);
                match &limit.constraint {
                    Constraint::WithinUrdf { feature, urdf_span } => {
                        self.expr(feature, here);
                        self.span(*urdf_span, here, "`urdf`");
                    }
                    Constraint::Within { feature, range } => {
                        self.expr(feature, here);
                        self.expr(range, here);
                    }
                    Constraint::Compare { first, rest } => {
                        self.expr(first, here);
                        rest.iter()
                            .for_each(|(_, operand)| self.expr(operand, here));
                    }
                }
            }
            ItemKind::Stack(stack) => {
                self.ident(&stack.name, here);
                for level in &stack.levels {
                    self.span(level.span, here, "level");
                    for entry in &level.entries {
                        self.span(entry.span, level.span, "level entry");
                        self.ident(&entry.name, entry.span);
                        entry
                            .weight
                            .iter()
                            .for_each(|weight| self.expr(weight, entry.span));
                    }
                }
            }
            ItemKind::Timeline(timeline) => {
                for entry in &timeline.entries {
                    self.span(entry.span, here, "timeline entry");
                    match &entry.when {
                        When::At(time) => self.expr(time, entry.span),
                        When::During(from, to) => {
                            self.expr(from, entry.span);
                            self.expr(to, entry.span);
                        }
                    }
                    for action in &entry.actions {
                        self.span(action.span, entry.span, "action");
                        if let ActionKind::Walk(properties) = &action.kind {
                            for property in properties {
                                self.span(property.span, action.span, "walk property");
                                self.ident(&property.key, property.span);
                                self.expr(&property.value, property.span);
                            }
                        }
                        action
                            .blend
                            .iter()
                            .for_each(|blend| self.expr(blend, action.span));
                    }
                }
            }
        }
    }
}

#[test]
fn every_node_has_a_tight_span_inside_its_parent() {
    let mut total = 0;
    for path in pieces::all_pieces() {
        let source = std::fs::read_to_string(&path).expect("a readable piece");
        let parsed = sot_lang::parse(&source);
        let mut checker = SpanChecker {
            source: &source,
            name: path.display().to_string(),
            count: 0,
        };
        for item in &parsed.piece.items {
            checker.item(item, parsed.piece.span);
        }
        total += checker.count;
    }
    assert!(total > 2000, "only {total} spans were checked");
}
