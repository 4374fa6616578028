//! The declarations of a piece: one namespace for robots, lets, frames, contacts, tasks,
//! limits, stacks and imported names.

use std::collections::HashMap;

use sot_lang::ast::{ExprKind, Item, ItemKind, Piece};
use sot_lang::Span;

use super::error::CheckError;
use super::types::TaskKind;

/// What a name declares.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeclKind {
    /// `robot`.
    Robot,
    /// `let`, with the index of its item.
    Let(usize),
    /// `frame`.
    Frame,
    /// `contact`.
    Contact,
    /// `task`, with its kind when the value names one.
    Task(Option<TaskKind>),
    /// `limit`.
    Limit,
    /// `stack`.
    Stack,
    /// A name imported by `use`, or a module.
    Import,
}

impl DeclKind {
    /// A phrase naming the kind, e.g. "a task".
    pub fn describe(self) -> &'static str {
        match self {
            DeclKind::Robot => "a robot",
            DeclKind::Let(_) => "a constant",
            DeclKind::Frame => "a frame",
            DeclKind::Contact => "a contact",
            DeclKind::Task(_) => "a task",
            DeclKind::Limit => "a limit",
            DeclKind::Stack => "a stack",
            DeclKind::Import => "an imported name",
        }
    }

    /// The keyword of the kind, for the unused warning.
    pub fn keyword(self) -> &'static str {
        match self {
            DeclKind::Robot => "robot",
            DeclKind::Let(_) => "constant",
            DeclKind::Frame => "frame",
            DeclKind::Contact => "contact",
            DeclKind::Task(_) => "task",
            DeclKind::Limit => "limit",
            DeclKind::Stack => "stack",
            DeclKind::Import => "import",
        }
    }
}

/// One declared name.
#[derive(Clone, Debug)]
pub struct Decl {
    /// What it declares.
    pub kind: DeclKind,
    /// The span of the name in its declaration.
    pub span: Span,
    /// Whether anything refers to it.
    pub used: bool,
}

/// All names of a piece, with the order of declaration for stable suggestions.
#[derive(Debug, Default)]
pub struct Scope {
    /// The declarations by name.
    pub decls: HashMap<String, Decl>,
    /// The names in order of declaration.
    pub order: Vec<String>,
}

impl Scope {
    /// Collects the declarations of `piece`, reporting duplicates.
    pub fn collect(piece: &Piece, problems: &mut Vec<CheckError>) -> Scope {
        let mut scope = Scope::default();
        for (index, item) in piece.items.iter().enumerate() {
            match &item.kind {
                ItemKind::Use(use_item) => {
                    let imported = match (&use_item.names, &use_item.alias) {
                        (Some(names), _) => names.iter().collect(),
                        (None, Some(alias)) => vec![alias],
                        (None, None) => use_item.path.last().into_iter().collect(),
                    };
                    for name in imported {
                        scope.declare(&name.name, DeclKind::Import, name.span, problems);
                    }
                }
                _ => {
                    if let Some(name) = item.name() {
                        let kind = declared_kind(item, index);
                        scope.declare(&name.name, kind, name.span, problems);
                    }
                }
            }
        }
        scope
    }

    fn declare(&mut self, name: &str, kind: DeclKind, span: Span, problems: &mut Vec<CheckError>) {
        if let Some(first) = self.decls.get(name) {
            problems.push(CheckError::DuplicateName {
                name: name.to_string(),
                span,
                first: first.span,
            });
            return;
        }
        self.order.push(name.to_string());
        self.decls.insert(
            name.to_string(),
            Decl {
                kind,
                span,
                used: false,
            },
        );
    }

    /// Looks a name up and marks it used.
    pub fn use_name(&mut self, name: &str) -> Option<Decl> {
        let decl = self.decls.get_mut(name)?;
        decl.used = true;
        Some(decl.clone())
    }

    /// The declared names in order, for suggestions.
    pub fn names(&self) -> impl Iterator<Item = &str> {
        self.order.iter().map(String::as_str)
    }
}

fn declared_kind(item: &Item, index: usize) -> DeclKind {
    match &item.kind {
        ItemKind::Robot(_) => DeclKind::Robot,
        ItemKind::Let(_) => DeclKind::Let(index),
        ItemKind::Frame(_) => DeclKind::Frame,
        ItemKind::Contact(_) => DeclKind::Contact,
        ItemKind::Task(binding) => {
            let kind = match &binding.value.kind {
                ExprKind::Call(callee, _) => match &callee.kind {
                    ExprKind::Path(path) if path.len() == 1 => {
                        TaskKind::from_function(&path[0].name)
                    }
                    _ => None,
                },
                _ => None,
            };
            DeclKind::Task(kind)
        }
        ItemKind::Limit(_) => DeclKind::Limit,
        ItemKind::Stack(_) => DeclKind::Stack,
        ItemKind::Use(_) | ItemKind::Timeline(_) => DeclKind::Import,
    }
}
