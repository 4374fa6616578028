//! The loader's checks: every rule of the format that a well-formed schedule obeys.
//!
//! Checked, in order: the control period and horizon; the robot's hash; the frame and joint
//! tables; the start posture; the phases (first at 0, contiguous, non-empty, the last ending at the horizon); the
//! contents of each phase (contacts, tasks, limits, references, indices against the tables);
//! the transitions (sorted, on phase boundaries, agreeing with the phases around them, not
//! overlapping for the same item); and that every change between consecutive phases is
//! explained by a transition.

mod anchor;
mod generator;
mod phase;
mod transitions;

use std::collections::BTreeMap;

use super::error::ScheduleError;
use super::robot::{is_content_hash, FrameRef, JointRef};
use super::{Schedule, MAX_CONTROL_PERIOD, MIN_CONTROL_PERIOD};
use phase::check_phase;
use transitions::{check_changes_explained, check_transitions};

/// The deepest time expression the loader accepts.
pub const MAX_EXPRESSION_DEPTH: usize = 32;

/// Checks `schedule` against every rule of the format.
pub fn validate(schedule: &Schedule) -> Result<(), ScheduleError> {
    let period = schedule.control_period;
    if !(MIN_CONTROL_PERIOD..=MAX_CONTROL_PERIOD).contains(&period) {
        return Err(out_of_range(
            "control_period",
            period,
            &format!("between {MIN_CONTROL_PERIOD} s and {MAX_CONTROL_PERIOD} s"),
        ));
    }
    positive("", "horizon", schedule.horizon)?;
    if !is_content_hash(&schedule.robot.sha256) {
        return Err(ScheduleError::BadHash {
            at: "robot.sha256".into(),
            value: schedule.robot.sha256.clone(),
        });
    }
    if schedule.robot.urdf.is_empty() {
        return Err(invalid(
            "robot.urdf",
            "the path is empty",
            "give the URDF's path",
        ));
    }
    let tables = Tables::new(schedule)?;
    check_start(schedule, &tables)?;
    check_phase_times(schedule)?;
    for (index, phase) in schedule.phases.iter().enumerate() {
        check_phase(schedule, &tables, index, phase)?;
    }
    check_transitions(schedule)?;
    check_changes_explained(schedule)?;
    check_footprints(schedule, &tables)?;
    Ok(())
}

/// The footprints: sorted by time, finite, each the touch-down of a `make_contact` transition
/// of its contact that starts at its time, on the contact's frame.
fn check_footprints(schedule: &Schedule, tables: &Tables) -> Result<(), ScheduleError> {
    for (index, footprint) in schedule.footprints.iter().enumerate() {
        let at = format!("footprints[{index}]");
        finite(&at, "time", footprint.time)?;
        finite(&at, "yaw", footprint.yaw)?;
        for (k, value) in footprint.position.iter().enumerate() {
            finite_item(&at, "position", k, *value)?;
        }
        tables.frame(&format!("{at}.frame"), &footprint.frame)?;
        if index > 0 && footprint.time < schedule.footprints[index - 1].time {
            return Err(invalid(
                &format!("{at}.time"),
                "the footprints are not sorted by time",
                "list the footprints in the order the feet land",
            ));
        }
        let made = schedule.transitions.iter().any(|transition| {
            transition.start == footprint.time
                && matches!(&transition.change, super::Change::MakeContact { contact } if *contact == footprint.contact)
        });
        if !made {
            return Err(invalid(
                &at,
                &format!(
                    "no `make_contact` of `{}` starts at {} s",
                    footprint.contact, footprint.time
                ),
                "a footprint is the touch-down of a contact: recompile the piece",
            ));
        }
        let on_frame = schedule
            .phases
            .iter()
            .flat_map(|phase| &phase.contacts)
            .filter(|contact| contact.name == footprint.contact)
            .all(|contact| contact.frame == footprint.frame);
        if !on_frame {
            return Err(invalid(
                &format!("{at}.frame"),
                &format!(
                    "the contact `{}` is not on the frame `{}`",
                    footprint.contact, footprint.frame.name
                ),
                "a footprint names its contact's frame: recompile the piece",
            ));
        }
    }
    Ok(())
}

pub(super) fn out_of_range(at: &str, value: f64, expected: &str) -> ScheduleError {
    ScheduleError::OutOfRange {
        at: at.into(),
        value,
        expected: expected.into(),
    }
}

pub(super) fn invalid(at: &str, reason: &str, help: &str) -> ScheduleError {
    ScheduleError::Invalid {
        at: at.into(),
        reason: reason.into(),
        help: help.into(),
    }
}

/// The path `at.field`, or either part when the other is empty; built only for errors.
fn join(at: &str, field: &str) -> String {
    match (at.is_empty(), field.is_empty()) {
        (true, _) => field.to_owned(),
        (_, true) => at.to_owned(),
        _ => format!("{at}.{field}"),
    }
}

pub(super) fn finite(at: &str, field: &str, value: f64) -> Result<(), ScheduleError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(out_of_range(&join(at, field), value, "a finite number"))
    }
}

/// [`finite`] for item `index` of the list `field`.
pub(super) fn finite_item(
    at: &str,
    field: &str,
    index: usize,
    value: f64,
) -> Result<(), ScheduleError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(out_of_range(
            &format!("{}[{index}]", join(at, field)),
            value,
            "a finite number",
        ))
    }
}

pub(super) fn positive(at: &str, field: &str, value: f64) -> Result<(), ScheduleError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(out_of_range(&join(at, field), value, "greater than zero"))
    }
}

pub(super) fn non_negative(at: &str, field: &str, value: f64) -> Result<(), ScheduleError> {
    if value.is_finite() && value >= 0.0 {
        Ok(())
    } else {
        Err(out_of_range(&join(at, field), value, "at least zero"))
    }
}

/// The frame and joint tables, by name.
pub(super) struct Tables {
    /// Frame indices by name.
    pub(super) frames: BTreeMap<String, u32>,
    /// Joint indices by name.
    pub(super) joints: BTreeMap<String, u32>,
}

impl Tables {
    fn new(schedule: &Schedule) -> Result<Tables, ScheduleError> {
        let mut frames = table(
            "frames",
            "frame",
            schedule.frames.iter().map(|f| (&f.name, f.index)),
        )?;
        let last = schedule.frames.last().map_or(0, |f| f.index);
        for (position, derived) in schedule.derived_frames.iter().enumerate() {
            let at = format!("derived_frames[{position}]");
            lookup(
                &format!("{at}.parent"),
                "frame",
                "the `frames` table",
                &frames,
                &derived.parent.name,
                derived.parent.index,
            )?;
            let expected_after = match position {
                0 => None,
                _ => Some(schedule.derived_frames[position - 1].index),
            };
            let in_order = match expected_after {
                None => derived.index > last,
                Some(previous) => derived.index == previous + 1,
            };
            if !in_order {
                return Err(invalid(
                    &format!("{at}.index"),
                    "derived frames have consecutive indices after every frame of the `frames` table",
                    "number them from the model's frame count on, in order",
                ));
            }
            for (index, value) in derived
                .offset
                .translation
                .iter()
                .chain(&derived.offset.rotation)
                .enumerate()
            {
                finite_item(&at, "offset", index, *value)?;
            }
            if frames.insert(derived.name.clone(), derived.index).is_some() {
                return Err(ScheduleError::DuplicateName {
                    at,
                    what: "frame",
                    name: derived.name.clone(),
                });
            }
        }
        let joints = table(
            "joints",
            "joint",
            schedule.joints.iter().map(|j| (&j.name, j.index)),
        )?;
        Ok(Tables { frames, joints })
    }

    pub(super) fn frame(&self, at: &str, frame: &FrameRef) -> Result<(), ScheduleError> {
        lookup(
            at,
            "frame",
            "the `frames` table",
            &self.frames,
            &frame.name,
            frame.index,
        )
    }

    pub(super) fn joint(&self, at: &str, joint: &JointRef) -> Result<(), ScheduleError> {
        lookup(
            at,
            "joint",
            "the `joints` table",
            &self.joints,
            &joint.name,
            joint.index,
        )
    }
}

pub(super) fn table<'a>(
    at: &str,
    what: &'static str,
    entries: impl Iterator<Item = (&'a String, u32)>,
) -> Result<BTreeMap<String, u32>, ScheduleError> {
    let mut map = BTreeMap::new();
    let mut previous: Option<u32> = None;
    for (position, (name, index)) in entries.enumerate() {
        if previous.is_some_and(|previous| index <= previous) {
            return Err(ScheduleError::UnsortedTable { at: at.into() });
        }
        previous = Some(index);
        if map.insert(name.clone(), index).is_some() {
            return Err(ScheduleError::DuplicateName {
                at: format!("{at}[{position}]"),
                what,
                name: name.clone(),
            });
        }
    }
    Ok(map)
}

pub(super) fn lookup(
    at: &str,
    what: &'static str,
    place: &str,
    map: &BTreeMap<String, u32>,
    name: &str,
    index: u32,
) -> Result<(), ScheduleError> {
    match map.get(name) {
        None => Err(ScheduleError::UnknownName {
            at: at.into(),
            what,
            name: name.into(),
            place: place.into(),
        }),
        Some(&expected) if expected != index => Err(ScheduleError::BadIndex {
            at: at.into(),
            what,
            name: name.into(),
            index,
            expected,
        }),
        Some(_) => Ok(()),
    }
}

/// The start posture: joints of the table, in increasing index order, with finite values.
fn check_start(schedule: &Schedule, tables: &Tables) -> Result<(), ScheduleError> {
    let mut previous: Option<u32> = None;
    for (position, entry) in schedule.robot.start.iter().enumerate() {
        let at = format!("robot.start[{position}]");
        tables.joint(&format!("{at}.joint"), &entry.joint)?;
        if previous.is_some_and(|previous| entry.joint.index <= previous) {
            return Err(invalid(
                &at,
                "the start posture is not sorted by joint index, or names a joint twice",
                "list each joint once, in increasing `index` order",
            ));
        }
        previous = Some(entry.joint.index);
        finite(&at, "value", entry.value)?;
    }
    Ok(())
}

fn check_phase_times(schedule: &Schedule) -> Result<(), ScheduleError> {
    let phases = &schedule.phases;
    let Some(first) = phases.first() else {
        return Err(ScheduleError::NoPhases);
    };
    if first.start != 0.0 {
        return Err(ScheduleError::PhaseNotAtZero { start: first.start });
    }
    for (index, phase) in phases.iter().enumerate() {
        let at = format!("phases[{index}]");
        finite(&at, "start", phase.start)?;
        finite(&at, "end", phase.end)?;
        if phase.end < phase.start {
            return Err(ScheduleError::NegativeDuration {
                at,
                duration: phase.end - phase.start,
            });
        }
        if phase.end == phase.start {
            return Err(ScheduleError::EmptyPhase {
                index,
                start: phase.start,
            });
        }
        if index > 0 && phase.start < phases[index - 1].start {
            return Err(ScheduleError::PhasesOutOfOrder {
                index,
                start: phase.start,
                previous_start: phases[index - 1].start,
            });
        }
    }
    for (index, phase) in phases.iter().enumerate() {
        if index > 0 {
            let previous = &phases[index - 1];
            if phase.start < previous.end {
                return Err(ScheduleError::PhasesOverlap {
                    index,
                    start: phase.start,
                    previous_end: previous.end,
                });
            }
            if phase.start > previous.end {
                return Err(ScheduleError::PhaseGap {
                    index,
                    start: phase.start,
                    previous_end: previous.end,
                });
            }
        }
    }
    let end = phases[phases.len() - 1].end;
    if end != schedule.horizon {
        return Err(ScheduleError::HorizonMismatch {
            end,
            horizon: schedule.horizon,
        });
    }
    Ok(())
}
