//! Checks of transitions against the phases around them, and of changes between phases.

use std::collections::BTreeSet;

use super::super::error::ScheduleError;
use super::super::transition::{Change, Transition};
use super::super::{Phase, Schedule};
use super::finite;

/// What the phases hold of a transition's subject.
fn has_subject(phase: &Phase, change: &Change, level: Option<usize>) -> bool {
    let name = change.subject();
    match change {
        Change::InsertTask { .. } | Change::RemoveTask { .. } | Change::MoveTask { .. } => level
            .is_some_and(|level| {
                phase
                    .levels
                    .get(level)
                    .is_some_and(|level| level.tasks.iter().any(|task| task.name == name))
            }),
        Change::InsertLimit { .. } | Change::RemoveLimit { .. } => level.is_some_and(|level| {
            phase
                .levels
                .get(level)
                .is_some_and(|level| level.limits.iter().any(|limit| limit.name == name))
        }),
        Change::MakeContact { .. } | Change::ReleaseContact { .. } => {
            phase.contacts.iter().any(|contact| contact.name == name)
        }
    }
}

/// The levels a change is about: (before the window, after the window).
fn levels_of(change: &Change) -> (Option<usize>, Option<usize>) {
    match change {
        Change::InsertTask { level, .. }
        | Change::RemoveTask { level, .. }
        | Change::InsertLimit { level, .. }
        | Change::RemoveLimit { level, .. } => (Some(*level), Some(*level)),
        Change::MoveTask { from, to, .. } => (Some(*from), Some(*to)),
        Change::MakeContact { .. } | Change::ReleaseContact { .. } => (None, None),
    }
}

pub(super) fn check_transitions(schedule: &Schedule) -> Result<(), ScheduleError> {
    let phases = &schedule.phases;
    let boundary = |time: f64| time == schedule.horizon || phases.iter().any(|p| p.start == time);
    for (index, transition) in schedule.transitions.iter().enumerate() {
        let at = format!("transitions[{index}]");
        finite(&at, "start", transition.start)?;
        finite(&at, "end", transition.end)?;
        if transition.duration() < 0.0 {
            return Err(ScheduleError::NegativeDuration {
                at,
                duration: transition.duration(),
            });
        }
        let bad = |reason: String| ScheduleError::BadTransition {
            index,
            description: transition.change.describe(),
            reason,
        };
        if index > 0 && transition.start < schedule.transitions[index - 1].start {
            return Err(bad(format!(
                "starts at {} s, before the previous transition at {} s",
                transition.start,
                schedule.transitions[index - 1].start
            )));
        }
        let (start, end) = (transition.start, transition.end);
        if start < 0.0 || end > schedule.horizon {
            return Err(bad(format!(
                "runs from {start} s to {end} s, outside the piece's [0, {}] s",
                schedule.horizon
            )));
        }
        for time in [start, end] {
            if !boundary(time) {
                return Err(bad(format!(
                    "has an end at {time} s, which is not a phase boundary"
                )));
            }
        }
        let is_limit = matches!(
            transition.change,
            Change::InsertLimit { .. } | Change::RemoveLimit { .. }
        );
        if is_limit && transition.duration() != 0.0 {
            return Err(bad(
                "blends a limit; limits switch instantly, with duration 0".into(),
            ));
        }
        check_transition_phases(phases, transition).map_err(bad)?;
        for (earlier_index, earlier) in schedule.transitions[..index].iter().enumerate() {
            if earlier.change.subject() != transition.change.subject() {
                continue;
            }
            let overlap = start.max(earlier.start) < end.min(earlier.end)
                || (start == earlier.start && end == earlier.end);
            if overlap {
                return Err(ScheduleError::OverlappingTransitions {
                    first: earlier_index,
                    second: index,
                    name: transition.change.subject().into(),
                });
            }
        }
    }
    Ok(())
}

/// Checks the phases before, during and after a transition's window.
fn check_transition_phases(phases: &[Phase], transition: &Transition) -> Result<(), String> {
    let (start, end) = (transition.start, transition.end);
    let before = phases
        .iter()
        .position(|p| p.end == start)
        .map(|i| &phases[i]);
    let after = phases.iter().find(|p| p.start == end);
    let inside = phases.iter().filter(|p| p.start >= start && p.end <= end);
    let (level_before, level_after) = levels_of(&transition.change);
    let change = &transition.change;
    let (present_before, present_after, in_level_before_after) = match change {
        Change::InsertTask { .. } | Change::InsertLimit { .. } | Change::MakeContact { .. } => {
            (false, true, false)
        }
        Change::RemoveTask { .. } | Change::RemoveLimit { .. } | Change::ReleaseContact { .. } => {
            (true, false, false)
        }
        Change::MoveTask { .. } => (true, true, true),
    };
    let describe = |present: bool, when: &str, level: Option<usize>| {
        let place = level.map_or(String::new(), |level| format!(" in level {level}"));
        if present {
            format!("needs `{}`{place} {when}", change.subject())
        } else {
            format!("needs no `{}`{place} {when}", change.subject())
        }
    };
    if let Some(before) = before {
        if has_subject(before, change, level_before) != present_before {
            return Err(describe(present_before, "before it starts", level_before));
        }
        if in_level_before_after && has_subject(before, change, level_after) {
            return Err(describe(false, "before it starts", level_after));
        }
    }
    for phase in inside {
        for level in [level_before, level_after] {
            if !has_subject(phase, change, level) {
                return Err(describe(
                    true,
                    &format!("during its window (at {} s)", phase.start),
                    level,
                ));
            }
        }
    }
    if let Some(after) = after {
        if has_subject(after, change, level_after) != present_after {
            return Err(describe(present_after, "after it ends", level_after));
        }
        if in_level_before_after && has_subject(after, change, level_before) {
            return Err(describe(false, "after it ends", level_before));
        }
    }
    Ok(())
}

/// Names paired with their level.
type Leveled<'a> = BTreeSet<(&'a str, usize)>;

/// The items of a phase: tasks and limits by `(name, level)`, contacts by name.
fn items(phase: &Phase) -> (Leveled<'_>, Leveled<'_>, BTreeSet<&str>) {
    let mut tasks = BTreeSet::new();
    let mut limits = BTreeSet::new();
    for (level_index, level) in phase.levels.iter().enumerate() {
        tasks.extend(
            level
                .tasks
                .iter()
                .map(|task| (task.name.as_str(), level_index)),
        );
        limits.extend(
            level
                .limits
                .iter()
                .map(|limit| (limit.name.as_str(), level_index)),
        );
    }
    let contacts = phase
        .contacts
        .iter()
        .map(|contact| contact.name.as_str())
        .collect();
    (tasks, limits, contacts)
}

pub(super) fn check_changes_explained(schedule: &Schedule) -> Result<(), ScheduleError> {
    for pair in schedule.phases.windows(2) {
        let time = pair[1].start;
        let (tasks_before, limits_before, contacts_before) = items(&pair[0]);
        let (tasks_after, limits_after, contacts_after) = items(&pair[1]);
        let starts = |matches: &dyn Fn(&Change) -> bool| {
            schedule
                .transitions
                .iter()
                .any(|transition| transition.start == time && matches(&transition.change))
        };
        let ends = |matches: &dyn Fn(&Change) -> bool| {
            schedule
                .transitions
                .iter()
                .any(|transition| transition.end == time && matches(&transition.change))
        };
        let unexplained = |what: &'static str, name: &str, change: String| {
            let appears = change.starts_with("appears") || change == "is made";
            ScheduleError::UnexplainedChange {
                time,
                what,
                name: name.into(),
                change,
                edge: if appears { "starting" } else { "ending" },
            }
        };
        for &(name, level) in tasks_after.difference(&tasks_before) {
            let explained = starts(&|change| match change {
                Change::InsertTask { task, level: l } => task == name && *l == level,
                Change::MoveTask { task, to, .. } => task == name && *to == level,
                _ => false,
            });
            if !explained {
                return Err(unexplained(
                    "task",
                    name,
                    format!("appears in level {level}"),
                ));
            }
        }
        for &(name, level) in tasks_before.difference(&tasks_after) {
            let explained = ends(&|change| match change {
                Change::RemoveTask { task, level: l } => task == name && *l == level,
                Change::MoveTask { task, from, .. } => task == name && *from == level,
                _ => false,
            });
            if !explained {
                return Err(unexplained("task", name, format!("leaves level {level}")));
            }
        }
        for &(name, level) in limits_after.difference(&limits_before) {
            let explained = starts(
                &|change| matches!(change, Change::InsertLimit { limit, level: l } if limit == name && *l == level),
            );
            if !explained {
                return Err(unexplained(
                    "limit",
                    name,
                    format!("appears in level {level}"),
                ));
            }
        }
        for &(name, level) in limits_before.difference(&limits_after) {
            let explained = ends(
                &|change| matches!(change, Change::RemoveLimit { limit, level: l } if limit == name && *l == level),
            );
            if !explained {
                return Err(unexplained("limit", name, format!("leaves level {level}")));
            }
        }
        for &name in contacts_after.difference(&contacts_before) {
            if !starts(
                &|change| matches!(change, Change::MakeContact { contact } if contact == name),
            ) {
                return Err(unexplained("contact", name, "is made".into()));
            }
        }
        for &name in contacts_before.difference(&contacts_after) {
            if !ends(
                &|change| matches!(change, Change::ReleaseContact { contact } if contact == name),
            ) {
                return Err(unexplained("contact", name, "is released".into()));
            }
        }
    }
    Ok(())
}
