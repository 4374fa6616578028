//! Lowering of the timeline: the stack and contact state over time, as item lifetimes for
//! [`Plan`] and timed transitions, with the checks of that state (a task removed only while
//! present, a contact released only while active, the robot's support, the level budget).
//!
//! Levels are *slots* in one global priority order: a stack's levels, and the new levels that
//! `insert ... before/after` and `insert` without a position create, each get a slot placed in
//! that order. The schedule's level `k` is the `k`-th slot that holds anything, so a level keeps
//! its index for the whole piece (levels without items in a phase are empty).

use std::collections::{BTreeMap, HashMap};

use crate::plan::{Lifetime, Plan};
use sot_lang::ast::{Action, ActionKind, Entry, Expr, ExprKind, ItemKind, Position, When};
use sot_lang::Span;
use sot_model::model::FrameId;
use sot_schedule::{BaseKind, Change, Feature, Generator, Limit, Reference, Task, Transition};

use super::error::LowerError;
use super::{Lowered, Lowerer};
use crate::check::builtin::Builtin;
use crate::check::typed::Typed;
use crate::check::types::TaskKind;

mod walk;

/// How long a contact made while others hold the robot takes to carry its share of the load when
/// the piece gives no `over` (s): a foot put down with its force bounds switched on at once makes the
/// torques of the legs jump by more than 15 N·m in one 5 ms cycle; over 200 ms (40 cycles) the
/// minimum-jerk ramp of the bounds spreads that change, and the blend stays shorter than the
/// 300 ms a release usually takes.
pub const DEFAULT_CONTACT_RAMP: f64 = 0.2;

/// Where a task's reference comes from in one stretch of time.
#[derive(Clone, Copy)]
enum Source<'p> {
    /// The `ref` of the declaration, or the default.
    Declared,
    /// A `follows` target.
    Follows(&'p Expr),
    /// A `follows ... over d` target reached from the previous reference in `d` seconds.
    Blend(&'p Expr, f64),
    /// A generator a walk planned, by its index in [`State::planned`].
    Planned(usize),
}

/// A stretch of time in which a task or limit keeps its slot, weight and reference.
#[derive(Clone, Copy)]
struct Segment<'p> {
    slot: usize,
    weight: f64,
    from: f64,
    since: f64,
    source: Source<'p>,
}

/// The state of the timeline while it is walked.
#[derive(Default)]
struct State<'p> {
    /// The global order of slots.
    order: Vec<usize>,
    /// The slots of the current stack, highest priority first.
    current: Vec<usize>,
    /// The span that created each slot.
    slot_spans: Vec<Span>,
    /// The slots of each stack once it was first used.
    stack_slots: HashMap<String, Vec<usize>>,
    /// The open segment of each present task or limit.
    open: BTreeMap<String, Segment<'p>>,
    /// The end of the last transition of each task or limit (present until then when removed).
    closing: HashMap<String, f64>,
    /// Active contacts and since when.
    contacts: BTreeMap<String, f64>,
    /// Task lifetimes, with slot ids for levels.
    tasks: Vec<(usize, Lifetime<(usize, Task)>)>,
    /// Limit lifetimes.
    limits: Vec<(usize, Lifetime<(usize, Limit)>)>,
    /// Contact lifetimes.
    contact_lives: Vec<(usize, Lifetime<sot_schedule::Contact>)>,
    /// Transitions with slot ids for levels, and their order of creation.
    transitions: Vec<Transition>,
    /// The action that left the robot without contact, with its time.
    releases: Vec<(f64, Span)>,
    /// The damping of slots while their stack was current: `(slot, damping)` lifetimes.
    damping: Vec<Lifetime<(usize, f64)>>,
    /// The damping of the current stack's slots, `(slot, damping, since)`.
    open_damping: Vec<(usize, f64, f64)>,
    /// The declared flights: their windows and `flight` actions.
    flights: Vec<Flight>,
    /// The generators that walks planned, for [`Source::Planned`].
    planned: Vec<Generator>,
    /// The footprints that walks planned, in the order written.
    footprints: Vec<sot_schedule::Footprint>,
    /// Where the last walk left the feet and the CoM: a later walk of the same feet starts there.
    walked: Option<walk::WalkEnd>,
    /// The end of the piece (s).
    horizon: f64,
}

/// A declared flight: `from start to end: flight`.
#[derive(Clone, Copy)]
pub(super) struct Flight {
    /// Start of the window (s).
    pub start: f64,
    /// End of the window (s).
    pub end: f64,
    /// The `flight` action.
    pub span: Span,
}

impl State<'_> {
    /// Ends the damping of the current stack's levels at `until`.
    fn close_damping(&mut self, until: f64) {
        for (slot, damping, from) in self.open_damping.drain(..) {
            self.damping.push(Lifetime {
                item: (slot, damping),
                from,
                until,
            });
        }
    }

    fn new_slot(&mut self, span: Span) -> usize {
        self.slot_spans.push(span);
        self.slot_spans.len() - 1
    }

    /// Places `slot` right before (`after == false`) or after `anchor` in both orders.
    fn place(&mut self, slot: usize, anchor: usize, after: bool) {
        for list in [&mut self.order, &mut self.current] {
            let at = list.iter().position(|s| *s == anchor).unwrap_or(list.len());
            let at = if after { (at + 1).min(list.len()) } else { at };
            list.insert(at, slot);
        }
    }
}

fn seconds(value: f64) -> String {
    format!("{value} s")
}

/// Two times of the timeline closer than this (s) are the same instant (a nanosecond, the
/// schedule's resolution).
const TIME_EPSILON: f64 = 1e-9;

impl<'p> Lowerer<'p, '_> {
    /// The frames of the contacts made at time zero.
    pub(super) fn contacts_at_start(&self) -> Vec<(FrameId, bool)> {
        let mut frames = Vec::new();
        for item in &self.piece.items {
            let ItemKind::Timeline(timeline) = &item.kind else {
                continue;
            };
            for entry in &timeline.entries {
                let start = match &entry.when {
                    When::At(time) | When::During(time, _) => time,
                };
                if !matches!(&start.kind, ExprKind::Quantity { value, .. } if *value == 0.0) {
                    continue;
                }
                for action in &entry.actions {
                    if let ActionKind::MakeContact(names) = &action.kind {
                        for name in names {
                            if let Some((contact, _, _)) = self.contacts.get(&name.name) {
                                let plane = matches!(
                                    contact.shape,
                                    sot_schedule::contact::ContactShape::Plane { .. }
                                );
                                frames.push((FrameId(contact.frame.index as usize), plane));
                            }
                        }
                    }
                }
            }
        }
        frames
    }

    /// Walks the timeline and builds the phases and transitions.
    pub(super) fn timeline(&mut self) -> Option<Lowered> {
        let piece = self.piece;
        let (timeline_span, timeline) = piece.items.iter().find_map(|item| match &item.kind {
            ItemKind::Timeline(timeline) => Some((item.span, timeline)),
            _ => None,
        })?;
        let mut horizon = None;
        for entry in &timeline.entries {
            for action in &entry.actions {
                if matches!(action.kind, ActionKind::End) && horizon.is_none() {
                    horizon = self.entry_times(entry).map(|(t, _)| (t, action.span));
                }
            }
        }
        let Some((horizon, end_span)) = horizon else {
            self.report(LowerError::NoEnd {
                span: timeline_span,
            });
            return None;
        };
        if horizon <= 0.0 {
            self.report(LowerError::ZeroLength { span: end_span });
            return None;
        }
        let mut state = State {
            horizon,
            ..State::default()
        };
        for entry in &timeline.entries {
            let Some((start, stop)) = self.entry_times(entry) else {
                continue;
            };
            for action in &entry.actions {
                let blend = action
                    .blend
                    .as_ref()
                    .and_then(|blend| self.typed.constant(blend))
                    .unwrap_or(0.0)
                    .max(0.0);
                // A contact made beside others ramps its share of the load in, by default over
                // `DEFAULT_CONTACT_RAMP`; one made at the start is already carrying the robot,
                // and a landing (no contact before) must carry it at once.
                let blend = match &action.kind {
                    ActionKind::MakeContact(_)
                        if action.blend.is_none() && start > 0.0 && !state.contacts.is_empty() =>
                    {
                        DEFAULT_CONTACT_RAMP
                    }
                    _ => blend,
                };
                let end = match stop {
                    Some(stop) => stop,
                    None => start + blend,
                }
                .min(horizon);
                self.action(&mut state, action, start, end, stop.is_some(), blend);
            }
        }
        // Close everything still open at the horizon.
        let open: Vec<String> = state.open.keys().cloned().collect();
        for name in open {
            self.close(&mut state, &name, horizon);
        }
        let contacts: Vec<(String, f64)> =
            std::mem::take(&mut state.contacts).into_iter().collect();
        for (name, from) in contacts {
            self.close_contact(&mut state, &name, from, horizon);
        }
        Some(self.build(state, horizon))
    }

    fn entry_times(&mut self, entry: &Entry) -> Option<(f64, Option<f64>)> {
        match &entry.when {
            When::At(time) => Some((self.typed.constant(time)?, None)),
            When::During(from, to) => {
                Some((self.typed.constant(from)?, Some(self.typed.constant(to)?)))
            }
        }
    }

    fn action(
        &mut self,
        state: &mut State<'p>,
        action: &'p Action,
        start: f64,
        end: f64,
        during: bool,
        blend: f64,
    ) {
        match &action.kind {
            ActionKind::End => {}
            ActionKind::Walk(properties) => {
                let horizon = state.horizon;
                self.walk(state, properties, action.span, start, horizon);
            }
            ActionKind::Flight => {
                // `flight` in an `at` entry is an error of the checks before lowering.
                if during {
                    state.flights.push(Flight {
                        start,
                        end,
                        span: action.span,
                    });
                }
            }
            ActionKind::MakeContact(names) => {
                for name in names {
                    if state.contacts.contains_key(&name.name) {
                        self.report(LowerError::ContactState {
                            name: name.name.clone(),
                            state: "already active",
                            time: seconds(start),
                            span: name.span,
                            help:
                                "release the contact before making it again, or remove this action"
                                    .to_string(),
                        });
                        continue;
                    }
                    state.contacts.insert(name.name.clone(), start);
                    if start > 0.0 {
                        state.transitions.push(Transition {
                            start,
                            end,
                            change: Change::MakeContact {
                                contact: name.name.clone(),
                            },
                        });
                    }
                }
            }
            ActionKind::Release(names) => {
                for name in names {
                    // A contact still ramping in, or made at this instant, cannot start ramping
                    // out: the schedule would release a contact it does not hold yet.
                    let making = state
                        .transitions
                        .iter()
                        .rev()
                        .find_map(|t| match &t.change {
                            Change::MakeContact { contact } if *contact == name.name => {
                                Some((t.start, t.end))
                            }
                            _ => None,
                        });
                    if let Some((_, made)) = making.filter(|&(from, made)| {
                        state.contacts.contains_key(&name.name)
                            && (made > start + TIME_EPSILON || from >= start - TIME_EPSILON)
                    }) {
                        self.report(LowerError::ContactState {
                            name: name.name.clone(),
                            state: "still being made",
                            time: seconds(start),
                            span: name.span,
                            help: if made > start + TIME_EPSILON {
                                format!(
                                    "release the contact once its ramp ends, at {}, or make it \
                                     with a shorter ramp (`contact {} over …`)",
                                    seconds(made),
                                    name.name
                                )
                            } else {
                                "release the contact after the instant it is made, or remove \
                                 this release"
                                    .to_string()
                            },
                        });
                        continue;
                    }
                    let Some(from) = state.contacts.remove(&name.name) else {
                        self.report(LowerError::ContactState {
                            name: name.name.clone(),
                            state: "not active",
                            time: seconds(start),
                            span: name.span,
                            help: format!(
                                "make the contact first (`contact {}`), or remove this release",
                                name.name
                            ),
                        });
                        continue;
                    };
                    self.close_contact(state, &name.name, from, end);
                    state.transitions.push(Transition {
                        start,
                        end,
                        change: Change::ReleaseContact {
                            contact: name.name.clone(),
                        },
                    });
                    if state.contacts.is_empty() {
                        state.releases.push((end, action.span));
                    }
                }
            }
            ActionKind::SwitchStack(stack) => {
                self.switch_stack(state, &stack.name, action.span, start, end)
            }
            ActionKind::Insert { task, position } => {
                if state.open.contains_key(&task.name) {
                    return;
                }
                let slot = match position {
                    None => {
                        let slot = state.new_slot(action.span);
                        match state.current.last().copied() {
                            Some(last) => state.place(slot, last, true),
                            None => {
                                state.order.push(slot);
                                state.current.push(slot);
                            }
                        }
                        slot
                    }
                    Some(position) => match self.position_slot(state, position, action.span, start)
                    {
                        Some(slot) => slot,
                        None => return,
                    },
                };
                self.open(state, task, slot, 1.0, start, end, Source::Declared);
            }
            ActionKind::Remove(task) => {
                if !state.open.contains_key(&task.name) {
                    self.not_present(&task.name, task.span, start, "remove");
                    return;
                }
                let limit = self.limits.contains_key(&task.name);
                let until = if limit { start } else { end };
                let slot = state.open[&task.name].slot;
                self.close(state, &task.name, until);
                state.transitions.push(Transition {
                    start,
                    end: until,
                    change: if limit {
                        Change::RemoveLimit {
                            limit: task.name.clone(),
                            level: slot,
                        }
                    } else {
                        Change::RemoveTask {
                            task: task.name.clone(),
                            level: slot,
                        }
                    },
                });
            }
            ActionKind::Move { task, position } => {
                let Some(segment) = state.open.get(&task.name).copied() else {
                    self.not_present(&task.name, task.span, start, "move");
                    return;
                };
                let Some(slot) = self.position_slot(state, position, action.span, start) else {
                    return;
                };
                if slot == segment.slot {
                    return;
                }
                self.move_to(state, &task.name, segment, slot, start, end);
            }
            ActionKind::Follow { task, reference } => {
                let Some(segment) = state.open.get(&task.name).copied() else {
                    self.not_present(&task.name, task.span, start, "change the reference of");
                    return;
                };
                let source = if !during && blend > 0.0 {
                    Source::Blend(reference, blend)
                } else {
                    Source::Follows(reference)
                };
                self.close(state, &task.name, start);
                state.open.insert(
                    task.name.clone(),
                    Segment {
                        from: start,
                        since: start,
                        source,
                        ..segment
                    },
                );
            }
        }
    }

    fn limit_span(&self, name: &str) -> Span {
        self.piece
            .items
            .iter()
            .find_map(|item| match &item.kind {
                ItemKind::Limit(limit) if limit.name.name == name => Some(limit.name.span),
                _ => None,
            })
            .unwrap_or(Span::new(0, 0))
    }

    fn not_present(&mut self, name: &str, span: Span, time: f64, verb: &'static str) {
        self.report(LowerError::NotPresent {
            name: name.to_string(),
            time: seconds(time),
            span,
            verb,
            help: format!("insert `{name}` before this time, or put it in the active stack"),
        });
    }

    /// The slot a position names at this time, creating a new one for `before` and `after`.
    fn position_slot(
        &mut self,
        state: &mut State<'p>,
        position: &Position,
        span: Span,
        time: f64,
    ) -> Option<usize> {
        match position {
            Position::Before(anchor) | Position::After(anchor) | Position::With(anchor) => {
                let Some(anchor_slot) = state.open.get(&anchor.name).map(|s| s.slot) else {
                    self.not_present(&anchor.name, anchor.span, time, "place a task next to");
                    return None;
                };
                if matches!(position, Position::With(_)) {
                    return Some(anchor_slot);
                }
                let slot = state.new_slot(span);
                state.place(slot, anchor_slot, matches!(position, Position::After(_)));
                Some(slot)
            }
            Position::AtLevel(index) => {
                let level = self.typed.constant(index)? as usize;
                match state.current.get(level.saturating_sub(1)) {
                    Some(slot) => Some(*slot),
                    None => {
                        let slot = state.new_slot(span);
                        match state.current.last().copied() {
                            Some(last) => state.place(slot, last, true),
                            None => {
                                state.order.push(slot);
                                state.current.push(slot);
                            }
                        }
                        Some(slot)
                    }
                }
            }
        }
    }

    /// Opens a task or limit in `slot` from `start`, with an insertion transition after zero.
    #[allow(clippy::too_many_arguments)]
    fn open(
        &mut self,
        state: &mut State<'p>,
        name: &sot_lang::Ident,
        slot: usize,
        weight: f64,
        start: f64,
        end: f64,
        source: Source<'p>,
    ) {
        let limit = self.limits.contains_key(&name.name);
        state.open.insert(
            name.name.clone(),
            Segment {
                slot,
                weight,
                from: start,
                since: start,
                source,
            },
        );
        if start > 0.0 {
            state.transitions.push(Transition {
                start,
                end: if limit { start } else { end },
                change: if limit {
                    Change::InsertLimit {
                        limit: name.name.clone(),
                        level: slot,
                    }
                } else {
                    Change::InsertTask {
                        task: name.name.clone(),
                        level: slot,
                    }
                },
            });
        }
    }

    fn move_to(
        &mut self,
        state: &mut State<'p>,
        name: &str,
        segment: Segment<'p>,
        slot: usize,
        start: f64,
        end: f64,
    ) {
        let limit = self.limits.contains_key(name);
        let until = if limit { start } else { end };
        self.close(state, name, until);
        state.open.insert(
            name.to_string(),
            Segment {
                slot,
                from: if limit { end } else { start },
                ..segment
            },
        );
        if limit {
            // A limit switches instantly and cannot be in two levels at once: it leaves its
            // level at the start of the window and enters the new one at its end.
            if end <= start {
                let span = self.limit_span(name);
                self.report(LowerError::Unsupported {
                    what: format!("moving limit `{name}` to another level instantly"),
                    span,
                    help: "give the move a duration, e.g. `over 100 ms`, or keep the limit at its level".to_string(),
                });
                return;
            }
            state.transitions.push(Transition {
                start,
                end: start,
                change: Change::RemoveLimit {
                    limit: name.to_string(),
                    level: segment.slot,
                },
            });
            state.transitions.push(Transition {
                start: end,
                end,
                change: Change::InsertLimit {
                    limit: name.to_string(),
                    level: slot,
                },
            });
        } else {
            state.transitions.push(Transition {
                start,
                end,
                change: Change::MoveTask {
                    task: name.to_string(),
                    from: segment.slot,
                    to: slot,
                },
            });
        }
    }

    fn switch_stack(
        &mut self,
        state: &mut State<'p>,
        name: &str,
        span: Span,
        start: f64,
        end: f64,
    ) {
        let Some(stack) = self.stacks.get(name).copied() else {
            return;
        };
        let slots = match state.stack_slots.get(name) {
            Some(slots) => slots.clone(),
            None => {
                let slots = Self::match_slots(state, stack);
                state.stack_slots.insert(name.to_string(), slots.clone());
                slots
            }
        };
        let mut wanted: BTreeMap<String, (usize, f64, &'p sot_lang::Ident)> = BTreeMap::new();
        for (level, slot) in stack.levels.iter().zip(&slots) {
            for entry in &level.entries {
                let weight = entry
                    .weight
                    .as_ref()
                    .and_then(|weight| self.typed.constant(weight))
                    .unwrap_or(1.0);
                wanted.insert(entry.name.name.clone(), (*slot, weight, &entry.name));
            }
        }
        let present: Vec<String> = state.open.keys().cloned().collect();
        for name in present {
            if !wanted.contains_key(&name) {
                let slot = state.open[&name].slot;
                let limit = self.limits.contains_key(&name);
                let until = if limit { start } else { end };
                self.close(state, &name, until);
                state.transitions.push(Transition {
                    start,
                    end: until,
                    change: if limit {
                        Change::RemoveLimit {
                            limit: name.clone(),
                            level: slot,
                        }
                    } else {
                        Change::RemoveTask {
                            task: name.clone(),
                            level: slot,
                        }
                    },
                });
            }
        }
        state.close_damping(start);
        for (level, slot) in stack.levels.iter().zip(&slots) {
            if let Some(damping) = level.damping.as_ref().and_then(|d| self.typed.constant(d)) {
                state.open_damping.push((*slot, damping, start));
            }
        }
        state.current = slots;
        for (name, (slot, weight, ident)) in wanted {
            match state.open.get(&name).copied() {
                Some(segment) if segment.slot != slot => self.move_to(
                    state,
                    &name,
                    Segment { weight, ..segment },
                    slot,
                    start,
                    end,
                ),
                Some(_) => {}
                None => self.open(state, ident, slot, weight, start, end, Source::Declared),
            }
        }
        let _ = span;
    }

    /// The slots of a stack used for the first time. A level reuses the slot that holds most
    /// of its entries now, if that keeps the priority order, so that what does not change
    /// level does not move; otherwise it gets a new slot right below the previous level's.
    fn match_slots(state: &mut State<'p>, stack: &sot_lang::ast::StackItem) -> Vec<usize> {
        let mut slots: Vec<usize> = Vec::with_capacity(stack.levels.len());
        for level in &stack.levels {
            let mut votes: BTreeMap<usize, usize> = BTreeMap::new();
            for entry in &level.entries {
                if let Some(segment) = state.open.get(&entry.name.name) {
                    *votes.entry(segment.slot).or_default() += 1;
                }
            }
            let position = |slot: usize, order: &[usize]| order.iter().position(|s| *s == slot);
            let previous = slots.last().copied();
            let best = votes
                .iter()
                .filter(|(slot, _)| !slots.contains(slot))
                .filter(|(slot, _)| match previous {
                    None => true,
                    Some(previous) => {
                        position(**slot, &state.order) > position(previous, &state.order)
                    }
                })
                .max_by_key(|(slot, count)| (**count, std::cmp::Reverse(**slot)))
                .map(|(slot, _)| *slot);
            let slot = match best {
                Some(slot) => slot,
                None => {
                    let slot = state.new_slot(level.span);
                    let at = match previous {
                        Some(previous) => {
                            position(previous, &state.order).map_or(state.order.len(), |i| i + 1)
                        }
                        None => 0,
                    };
                    state.order.insert(at, slot);
                    slot
                }
            };
            slots.push(slot);
        }
        slots
    }

    /// Ends the open segment of a task or limit at `until` and records its lifetime.
    fn close(&mut self, state: &mut State<'p>, name: &str, until: f64) {
        let Some(segment) = state.open.remove(name) else {
            return;
        };
        state.closing.insert(name.to_string(), until);
        if let Some((limit, order)) = self.limits.get(name) {
            state.limits.push((
                *order,
                Lifetime {
                    item: (segment.slot, limit.clone()),
                    from: segment.from,
                    until,
                },
            ));
            return;
        }
        let Some(task) = self.tasks.get(name) else {
            return;
        };
        let (order, binding) = (task.order, task.binding);
        let Some(feature) = task.feature.clone() else {
            return;
        };
        let gains = task.gains;
        let tolerance = task.tolerance;
        let span = until - segment.since;
        let generator = match segment.source {
            Source::Declared => match binding.properties.iter().find(|p| p.key.name == "ref") {
                Some(reference) => self.generator(&feature, &reference.value, span),
                None => match gaze_target(self.typed, &binding.value) {
                    // A gaze without `ref` looks at its `at:` point.
                    Some(target) => self.generator(&feature, target, span),
                    None => Some(self.default_generator(&feature)),
                },
            },
            Source::Follows(expr) => self.generator(&feature, expr, span),
            Source::Blend(expr, duration) => self.blend_generator(&feature, expr, duration, span),
            Source::Planned(index) => state.planned.get(index).cloned(),
        };
        let Some(generator) = generator else {
            return;
        };
        state.tasks.push((
            order,
            Lifetime {
                item: (
                    segment.slot,
                    Task {
                        name: name.to_string(),
                        feature,
                        gains,
                        weight: segment.weight,
                        reference: Reference {
                            since: segment.since,
                            generator,
                        },
                        tolerance,
                    },
                ),
                from: segment.from,
                until,
            },
        ));
    }

    /// `follows target over d`: the target, reached from the task's previous reference with a
    /// quintic decay of their difference (value, velocity and acceleration) over `d`, which the
    /// runtime resolves when the reference takes effect ([`Generator::Blend`]).
    fn blend_generator(
        &mut self,
        feature: &Feature,
        expr: &'p Expr,
        duration: f64,
        span: f64,
    ) -> Option<Generator> {
        let target = self.generator(feature, expr, span)?;
        Some(Generator::Blend {
            duration,
            target: Box::new(target),
        })
    }

    fn close_contact(&mut self, state: &mut State<'p>, name: &str, from: f64, until: f64) {
        if let Some((contact, _, order)) = self.contacts.get(name) {
            state.contact_lives.push((
                *order,
                Lifetime {
                    item: contact.clone(),
                    from,
                    until,
                },
            ));
        }
    }

    /// Builds the phases, maps slots to level indices, and runs the phase checks.
    fn build(&mut self, mut state: State<'p>, horizon: f64) -> Lowered {
        state.close_damping(horizon);
        let used: std::collections::HashSet<usize> = state
            .tasks
            .iter()
            .map(|(_, life)| life.item.0)
            .chain(state.limits.iter().map(|(_, life)| life.item.0))
            .collect();
        let levels: Vec<usize> = state
            .order
            .iter()
            .copied()
            .filter(|slot| used.contains(slot))
            .collect();
        let index: HashMap<usize, usize> = levels
            .iter()
            .enumerate()
            .map(|(i, slot)| (*slot, i))
            .collect();
        let level_of = |slot: usize| index.get(&slot).copied().unwrap_or(0);
        state
            .tasks
            .sort_by(|a, b| a.0.cmp(&b.0).then(a.1.from.total_cmp(&b.1.from)));
        state
            .limits
            .sort_by(|a, b| a.0.cmp(&b.0).then(a.1.from.total_cmp(&b.1.from)));
        state
            .contact_lives
            .sort_by(|a, b| a.0.cmp(&b.0).then(a.1.from.total_cmp(&b.1.from)));
        for transition in &mut state.transitions {
            match &mut transition.change {
                Change::InsertTask { level, .. }
                | Change::RemoveTask { level, .. }
                | Change::InsertLimit { level, .. }
                | Change::RemoveLimit { level, .. } => *level = level_of(*level),
                Change::MoveTask { from, to, .. } => {
                    *from = level_of(*from);
                    *to = level_of(*to);
                }
                Change::MakeContact { .. } | Change::ReleaseContact { .. } => {}
            }
        }
        let mut transitions = std::mem::take(&mut state.transitions);
        transitions.sort_by(|a, b| a.start.total_cmp(&b.start).then(a.end.total_cmp(&b.end)));
        let plan = Plan {
            contacts: state
                .contact_lives
                .into_iter()
                .map(|(_, life)| life)
                .collect(),
            tasks: state
                .tasks
                .into_iter()
                .map(|(_, life)| Lifetime {
                    item: (level_of(life.item.0), life.item.1),
                    from: life.from,
                    until: life.until,
                })
                .collect(),
            limits: state
                .limits
                .into_iter()
                .map(|(_, life)| Lifetime {
                    item: (level_of(life.item.0), life.item.1),
                    from: life.from,
                    until: life.until,
                })
                .collect(),
            levels: levels.len(),
            damping: state
                .damping
                .iter()
                .filter(|life| life.from < life.until)
                .filter_map(|life| {
                    let level = *index.get(&life.item.0)?;
                    Some(Lifetime {
                        item: (level, life.item.1),
                        from: life.from,
                        until: life.until,
                    })
                })
                .collect(),
            boundaries: transitions.iter().flat_map(|t| [t.start, t.end]).collect(),
        };
        let base = self.robot.input.model.base();
        let views = plan.views(horizon);
        if base == BaseKind::Fixed {
            for flight in &state.flights {
                self.report(LowerError::FlightOnFixedBase { span: flight.span });
            }
        }
        // The phase warnings wait until the errors are fixed: a contact or task that failed to
        // lower would make them wrong.
        let errors = self.problems.iter().any(|problem| {
            !matches!(
                miette::Diagnostic::severity(problem),
                Some(miette::Severity::Warning)
            )
        });
        if !errors {
            if base == BaseKind::FreeFlyer {
                self.support(&views, &state.releases, &state.flights, horizon);
            }
            let spans: Vec<Span> = levels.iter().map(|slot| state.slot_spans[*slot]).collect();
            self.budget(&views, &spans, &transitions);
        }
        // Copying every task into every phase is most of the lowering's time: only a schedule
        // needs it, not the checks.
        let phases = if self.schedule {
            views.iter().map(|view| view.to_phase(base)).collect()
        } else {
            Vec::new()
        };
        let mut footprints = std::mem::take(&mut state.footprints);
        footprints.sort_by(|a, b| a.time.total_cmp(&b.time));
        Lowered {
            horizon,
            phases,
            transitions,
            footprints,
        }
    }
}

/// The `at:` argument of `gaze(frame, at: point)`.
fn gaze_target<'e>(typed: &Typed, value: &'e Expr) -> Option<&'e Expr> {
    let (Builtin::Task(TaskKind::Gaze), arguments) = typed.builtin_call(value)? else {
        return None;
    };
    arguments
        .iter()
        .find(|argument| argument.name.as_ref().is_some_and(|name| name.name == "at"))
        .map(|argument| &argument.value)
}
