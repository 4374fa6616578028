//! Checks of the timeline: time order, names of the actions, and overlapping transitions.

use std::collections::HashMap;

use sot_lang::ast::{ActionKind, ItemKind, Position, When};
use sot_lang::units::Dimension;
use sot_lang::{Ident, Span};

use super::error::CheckError;
use super::scope::DeclKind;
use super::types::si_text;
use super::Checker;

/// A transition of one task or contact: its name, start, end and span.
struct Transition {
    name: String,
    start: f64,
    end: f64,
    span: Span,
}

fn task_or_limit(kind: DeclKind) -> bool {
    matches!(kind, DeclKind::Task(_) | DeclKind::Limit)
}

impl Checker<'_> {
    /// Checks the timeline of the piece.
    pub(crate) fn timeline(&mut self) {
        let piece = self.piece;
        let mut timelines = piece.items.iter().filter_map(|item| match &item.kind {
            ItemKind::Timeline(timeline) => Some((item.span, timeline)),
            _ => None,
        });
        let Some((first_span, timeline)) = timelines.next() else {
            return;
        };
        for (span, _) in timelines {
            self.problems.push(CheckError::SecondTimeline {
                span,
                first: first_span,
            });
        }
        let seconds = |value: f64| si_text(value, Dimension::TIME);
        let mut previous: Option<(f64, Span)> = None;
        let mut end: Option<(f64, Span)> = None;
        let mut transitions: Vec<Transition> = Vec::new();
        for entry in &timeline.entries {
            let (start_expr, stop_expr) = match &entry.when {
                When::At(time) => (time, None),
                When::During(from, to) => (from, Some(to)),
            };
            let start = self.constant_time(start_expr, "a timeline time");
            let stop = stop_expr.and_then(|to| self.constant_time(to, "a timeline time"));
            if let (Some(from), Some(to), Some(to_expr)) = (start, stop, stop_expr) {
                if to <= from {
                    self.problems.push(CheckError::EmptyInterval {
                        from_span: start_expr.span,
                        from: seconds(from),
                        to_span: to_expr.span,
                        to: seconds(to),
                    });
                }
            }
            if let Some(start) = start {
                if let Some((previous_start, previous_span)) = previous {
                    if start < previous_start {
                        self.problems.push(CheckError::OutOfOrder {
                            span: start_expr.span,
                            time: seconds(start),
                            previous: previous_span,
                            previous_time: seconds(previous_start),
                        });
                    }
                }
                if let Some((end_time, end_span)) = end {
                    if start > end_time {
                        self.problems.push(CheckError::AfterEnd {
                            span: start_expr.span,
                            time: seconds(start),
                            end: end_span,
                        });
                    }
                }
                previous = Some((start, start_expr.span));
            }
            for action in &entry.actions {
                let blend = action.blend.as_ref().and_then(|blend| {
                    let duration = self.constant_time(blend, "a blend duration")?;
                    if duration == 0.0 {
                        self.problems
                            .push(CheckError::InstantBlend { span: blend.span });
                    } else if duration < 0.0 {
                        self.problems.push(CheckError::NonPositiveParameter {
                            what: "a blend duration".to_string(),
                            span: blend.span,
                            value: seconds(duration),
                            help: "use a positive duration, e.g. `over 200 ms`".to_string(),
                        });
                    }
                    Some(duration.max(0.0))
                });
                let interval = start.map(|start| match stop {
                    Some(stop) => (start, stop.max(start)),
                    None => (start, start + blend.unwrap_or(0.0)),
                });
                let mut targets: Vec<&Ident> = Vec::new();
                match &action.kind {
                    ActionKind::MakeContact(contacts) | ActionKind::Release(contacts) => {
                        for contact in contacts {
                            if self
                                .expect_decl(contact, "a contact", |k| k == DeclKind::Contact)
                                .is_some()
                            {
                                targets.push(contact);
                            }
                        }
                    }
                    ActionKind::Insert { task, position } => {
                        if self
                            .expect_decl(task, "a task or limit", task_or_limit)
                            .is_some()
                        {
                            targets.push(task);
                        }
                        if let Some(position) = position {
                            self.position(position);
                        }
                    }
                    ActionKind::Remove(task) => {
                        if self
                            .expect_decl(task, "a task or limit", task_or_limit)
                            .is_some()
                        {
                            targets.push(task);
                        }
                    }
                    ActionKind::Move { task, position } => {
                        if self
                            .expect_decl(task, "a task or limit", task_or_limit)
                            .is_some()
                        {
                            targets.push(task);
                        }
                        self.position(position);
                    }
                    ActionKind::Follow { task, reference } => {
                        match self.expect_decl(task, "a task", |k| matches!(k, DeclKind::Task(_))) {
                            Some(DeclKind::Task(Some(kind))) => {
                                self.reference(kind, reference);
                                targets.push(task);
                            }
                            _ => {
                                self.infer(reference);
                            }
                        }
                    }
                    ActionKind::SwitchStack(stack) => {
                        self.expect_decl(stack, "a stack", |k| k == DeclKind::Stack);
                    }
                    ActionKind::Walk(properties) => {
                        if stop_expr.is_some() {
                            self.problems.push(CheckError::WrongType {
                                expected: "`at TIME: walk { ... }`".to_string(),
                                found: "a `from ... to` window".to_string(),
                                span: action.span,
                                help: Some(
                                    "start the walk at an instant: its footsteps give its length"
                                        .to_string(),
                                ),
                            });
                        }
                        self.walk(properties, action.span);
                    }
                    ActionKind::Flight => {
                        if stop_expr.is_none() {
                            self.problems
                                .push(CheckError::FlightAtInstant { span: action.span });
                        }
                    }
                    ActionKind::End => {
                        if start.is_some_and(|start| start <= 0.0) {
                            self.problems
                                .push(CheckError::EmptyPiece { span: action.span });
                        }
                        if let (Some(start), None) = (start, end) {
                            end = Some((start, action.span));
                        }
                    }
                }
                if let Some((from, to)) = interval {
                    for target in targets {
                        transitions.push(Transition {
                            name: target.name.clone(),
                            start: from,
                            end: to,
                            span: action.span,
                        });
                    }
                }
            }
        }
        self.overlaps(transitions);
    }

    fn position(&mut self, position: &Position) {
        match position {
            Position::Before(task) | Position::After(task) | Position::With(task) => {
                self.expect_decl(task, "a task or limit", task_or_limit);
            }
            Position::AtLevel(index) => {
                let value = self.expect_dimension(index, Dimension::NONE);
                if let Some(level) = value.constant() {
                    if level.fract() != 0.0 {
                        self.problems.push(CheckError::WrongType {
                            expected: "a whole level number".to_string(),
                            found: format!("`{level}`"),
                            span: index.span,
                            help: Some(
                                "number the levels 1, 2, 3 from the highest priority".to_string(),
                            ),
                        });
                    } else if level < 1.0 {
                        self.problems.push(CheckError::NonPositiveParameter {
                            what: "a level number".to_string(),
                            span: index.span,
                            value: format!("{level}"),
                            help: "number the levels from 1, the highest priority".to_string(),
                        });
                    }
                }
            }
        }
    }

    /// Reports transitions of the same task or contact that run at the same time.
    fn overlaps(&mut self, transitions: Vec<Transition>) {
        let mut by_name: HashMap<&str, Vec<&Transition>> = HashMap::new();
        let mut names: Vec<&str> = Vec::new();
        for transition in &transitions {
            let list = by_name.entry(&transition.name).or_default();
            if list.is_empty() {
                names.push(&transition.name);
            }
            list.push(transition);
        }
        for name in names {
            let mut list = by_name.remove(name).unwrap_or_default();
            list.sort_by(|a, b| a.start.total_cmp(&b.start));
            for pair in list.windows(2) {
                let (first, second) = (pair[0], pair[1]);
                if second.start < first.end {
                    self.problems.push(CheckError::OverlappingTransitions {
                        name: name.to_string(),
                        span: second.span,
                        start: si_text(second.start, Dimension::TIME),
                        previous: first.span,
                        end: si_text(first.end, Dimension::TIME),
                    });
                }
            }
        }
    }

    /// Looks up a name that must declare a certain kind of thing; marks it used.
    pub(crate) fn expect_decl(
        &mut self,
        name: &Ident,
        expected: &'static str,
        accepts: fn(DeclKind) -> bool,
    ) -> Option<DeclKind> {
        match self.scope.use_name(&name.name) {
            None => {
                self.undefined(name, Some(accepts));
                None
            }
            Some(decl) if decl.kind == DeclKind::Import => Some(decl.kind),
            Some(decl) if !accepts(decl.kind) => {
                let candidates: Vec<String> = self
                    .scope
                    .order
                    .iter()
                    .filter(|candidate| accepts(self.scope.decls[candidate.as_str()].kind))
                    .map(|candidate| format!("`{candidate}`"))
                    .collect();
                let help = match candidates.len() {
                    0 => None,
                    1..=6 => Some(format!(
                        "{expected} is needed here: {}",
                        candidates.join(", ")
                    )),
                    _ => Some(format!(
                        "{expected} is needed here: {}, ...",
                        candidates[..6].join(", ")
                    )),
                };
                self.problems.push(CheckError::WrongKind {
                    help,
                    name: name.name.clone(),
                    expected,
                    found: decl.kind.describe(),
                    span: name.span,
                    declared: decl.span,
                });
                None
            }
            Some(decl) => Some(decl.kind),
        }
    }
}
