//! The names of a piece: each declaration with its kind, place and doc comment, each place
//! that refers to a name, and each robot call `rb.frame("...")` with the place of its string.
//! Hover, definition, references, rename, symbols and completion read it.

use sot_lang::ast::{
    ActionKind, Constraint, Expr, ExprKind, Item, ItemKind, Piece, Position as StackPosition,
    Property, When,
};
use sot_lang::{Ident, Span};

/// What a name declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NameKind {
    /// `robot`.
    Robot,
    /// `let`.
    Let,
    /// `frame`.
    Frame,
    /// `contact`.
    Contact,
    /// `task`.
    Task,
    /// `limit`.
    Limit,
    /// `stack`.
    Stack,
}

impl NameKind {
    /// The keyword that declares the kind.
    pub fn keyword(self) -> &'static str {
        match self {
            NameKind::Robot => "robot",
            NameKind::Let => "let",
            NameKind::Frame => "frame",
            NameKind::Contact => "contact",
            NameKind::Task => "task",
            NameKind::Limit => "limit",
            NameKind::Stack => "stack",
        }
    }

    fn of(item: &Item) -> Option<NameKind> {
        Some(match item.kind {
            ItemKind::Robot(_) => NameKind::Robot,
            ItemKind::Let(_) => NameKind::Let,
            ItemKind::Frame(_) => NameKind::Frame,
            ItemKind::Contact(_) => NameKind::Contact,
            ItemKind::Task(_) => NameKind::Task,
            ItemKind::Limit(_) => NameKind::Limit,
            ItemKind::Stack(_) => NameKind::Stack,
            ItemKind::Use(_) | ItemKind::Timeline(_) => return None,
        })
    }
}

/// One declaration.
#[derive(Clone, Debug)]
pub struct Declaration {
    /// The declared name and the span of it in the declaration.
    pub name: Ident,
    /// What it declares.
    pub kind: NameKind,
    /// The index of the item in the piece.
    pub item: usize,
    /// Whether the item comes from a `use std::...` (its spans are then the `use` item's).
    pub imported: bool,
}

/// A robot call whose argument names a URDF element.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotCall {
    /// `frame`, `link` or `joints`.
    pub method: String,
    /// The name written in the string.
    pub name: String,
    /// The span of the string, quotes included.
    pub span: Span,
}

/// The names of one piece.
#[derive(Clone, Debug, Default)]
pub struct Index {
    /// The declarations, in source order.
    pub declarations: Vec<Declaration>,
    /// Every single-segment name used in an expression, a level or the timeline (declared or
    /// not: a function name is one too), in source order.
    pub uses: Vec<Ident>,
    /// The robot calls naming URDF elements.
    pub robot_calls: Vec<RobotCall>,
}

impl Index {
    /// Indexes a piece parsed from `source`.
    pub fn new(piece: &Piece, source: &str) -> Index {
        let mut index = Index::default();
        for (position, item) in piece.items.iter().enumerate() {
            if let (Some(name), Some(kind)) = (item.name(), NameKind::of(item)) {
                let imported = source.get(name.span.start..name.span.end) != Some(&name.name);
                index.declarations.push(Declaration {
                    name: name.clone(),
                    kind,
                    item: position,
                    imported,
                });
            }
            index.visit_item(item);
        }
        // Items a `use std::...` brought in carry the span of the `use` item: what they use
        // is not written in the piece.
        let written = |span: Span, text: &str| source.get(span.start..span.end) == Some(text);
        index.uses.retain(|ident| written(ident.span, &ident.name));
        index.robot_calls.retain(|call| {
            source
                .get(call.span.start..call.span.end)
                .is_some_and(|text| text.starts_with('"') && text.contains(call.name.as_str()))
        });
        index.uses.sort_by_key(|ident| ident.span);
        index
    }

    /// The declaration of `name`, if the piece (or a module it uses) declares it.
    pub fn declaration(&self, name: &str) -> Option<&Declaration> {
        self.declarations.iter().find(|decl| decl.name.name == name)
    }

    /// The declared name at byte `offset`, as a declaration or as a use.
    pub fn name_at(&self, offset: usize) -> Option<&Ident> {
        let contains = |ident: &&Ident| ident.span.start <= offset && offset <= ident.span.end;
        self.declarations
            .iter()
            .filter(|decl| !decl.imported)
            .map(|decl| &decl.name)
            .find(contains)
            .or_else(|| {
                self.uses
                    .iter()
                    .filter(|ident| self.declaration(&ident.name).is_some())
                    .find(contains)
            })
    }

    /// The robot call whose string holds byte `offset`.
    pub fn robot_call_at(&self, offset: usize) -> Option<&RobotCall> {
        self.robot_calls
            .iter()
            .find(|call| call.span.start < offset && offset < call.span.end)
    }

    /// Every place that names `name` in the piece: its declaration (when written in the
    /// piece) and its uses, in source order.
    pub fn occurrences(&self, name: &str) -> Vec<Span> {
        let mut spans: Vec<Span> = self
            .declarations
            .iter()
            .filter(|decl| decl.name.name == name && !decl.imported)
            .map(|decl| decl.name.span)
            .chain(
                self.uses
                    .iter()
                    .filter(|ident| ident.name == name)
                    .map(|ident| ident.span),
            )
            .collect();
        spans.sort();
        spans.dedup();
        spans
    }

    fn visit_item(&mut self, item: &Item) {
        match &item.kind {
            ItemKind::Use(_) => {}
            ItemKind::Robot(robot) => self.visit_properties(&robot.properties),
            ItemKind::Let(binding)
            | ItemKind::Frame(binding)
            | ItemKind::Contact(binding)
            | ItemKind::Task(binding) => {
                self.visit_expr(&binding.value);
                self.visit_properties(&binding.properties);
            }
            ItemKind::Limit(limit) => match &limit.constraint {
                Constraint::WithinUrdf { feature, .. } => self.visit_expr(feature),
                Constraint::Within { feature, range } => {
                    self.visit_expr(feature);
                    self.visit_expr(range);
                }
                Constraint::Compare { first, rest } => {
                    self.visit_expr(first);
                    for (_, expr) in rest {
                        self.visit_expr(expr);
                    }
                }
            },
            ItemKind::Stack(stack) => {
                for level in &stack.levels {
                    for entry in &level.entries {
                        self.uses.push(entry.name.clone());
                        if let Some(weight) = &entry.weight {
                            self.visit_expr(weight);
                        }
                    }
                    if let Some(damping) = &level.damping {
                        self.visit_expr(damping);
                    }
                }
            }
            ItemKind::Timeline(timeline) => {
                for entry in &timeline.entries {
                    match &entry.when {
                        When::At(time) => self.visit_expr(time),
                        When::During(from, to) => {
                            self.visit_expr(from);
                            self.visit_expr(to);
                        }
                    }
                    for action in &entry.actions {
                        self.visit_action(&action.kind);
                        if let Some(blend) = &action.blend {
                            self.visit_expr(blend);
                        }
                    }
                }
            }
        }
    }

    fn visit_action(&mut self, action: &ActionKind) {
        match action {
            ActionKind::MakeContact(names) | ActionKind::Release(names) => {
                self.uses.extend(names.iter().cloned());
            }
            ActionKind::Insert { task, position } => {
                self.uses.push(task.clone());
                if let Some(position) = position {
                    self.visit_position(position);
                }
            }
            ActionKind::Move { task, position } => {
                self.uses.push(task.clone());
                self.visit_position(position);
            }
            ActionKind::Remove(task) | ActionKind::SwitchStack(task) => {
                self.uses.push(task.clone());
            }
            ActionKind::Follow { task, reference } => {
                self.uses.push(task.clone());
                self.visit_expr(reference);
            }
            ActionKind::Walk(properties) => {
                for property in properties {
                    self.visit_expr(&property.value);
                }
            }
            ActionKind::End | ActionKind::Flight => {}
        }
    }

    fn visit_position(&mut self, position: &StackPosition) {
        match position {
            StackPosition::Before(name)
            | StackPosition::After(name)
            | StackPosition::With(name) => {
                self.uses.push(name.clone());
            }
            StackPosition::AtLevel(expr) => self.visit_expr(expr),
        }
    }

    fn visit_properties(&mut self, properties: &[Property]) {
        for property in properties {
            self.visit_expr(&property.value);
        }
    }

    fn visit_expr(&mut self, expr: &Expr) {
        match &expr.kind {
            ExprKind::Quantity { .. } | ExprKind::String(_) | ExprKind::Initial => {}
            ExprKind::Path(path) => {
                if let [name] = path.as_slice() {
                    self.uses.push(name.clone());
                }
            }
            ExprKind::Field(base, _) => self.visit_expr(base),
            ExprKind::Call(callee, arguments) => {
                if let ExprKind::Field(_, method) = &callee.kind {
                    if matches!(method.name.as_str(), "frame" | "link" | "joints") {
                        for argument in arguments {
                            if let ExprKind::String(name) = &argument.value.kind {
                                self.robot_calls.push(RobotCall {
                                    method: method.name.clone(),
                                    name: name.clone(),
                                    span: argument.value.span,
                                });
                            }
                        }
                    }
                }
                self.visit_expr(callee);
                for argument in arguments {
                    self.visit_expr(&argument.value);
                }
            }
            ExprKind::Tuple(items) | ExprKind::List(items) | ExprKind::Size(items) => {
                for item in items {
                    self.visit_expr(item);
                }
            }
            ExprKind::Paren(inner) | ExprKind::Neg(inner) => self.visit_expr(inner),
            ExprKind::Binary(left, _, right) | ExprKind::Range(left, right) => {
                self.visit_expr(left);
                self.visit_expr(right);
            }
            ExprKind::Spline { keys, .. } => {
                for key in keys {
                    self.visit_expr(&key.time);
                    self.visit_expr(&key.value);
                }
            }
        }
    }
}
