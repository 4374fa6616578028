//! Transitions: timed changes between phases, with the blend laws the format defines.
//!
//! A transition covers the window `[start, end]`; both ends are phase boundaries, written as
//! times rather than a duration so that they match the phases' times exactly. Over
//! the window the changed item is blended with the minimum-jerk law of [`super::blend`]:
//!
//! - inserting a task ramps its activation from 0 to 1; removing it ramps from 1 to 0, and the
//!   task is gone from the phase that starts at the end of the window;
//! - moving a task between levels ramps it out of the old level and into the new one at once;
//! - making a contact ramps its normal-force bounds from zero to their values; releasing one
//!   ramps them to zero, and the contact is gone from the phase that starts at the window's end;
//! - limits switch instantly (their transitions have zero duration).

use serde::{Deserialize, Serialize};

/// A timed change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Transition {
    /// The start of the window, in seconds.
    pub start: f64,
    /// The end of the window, in seconds, at or after `start`; the blend lasts `end − start`.
    pub end: f64,
    /// What changes.
    pub change: Change,
}

/// What a transition changes. Levels are indices into a phase's `levels`.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Change {
    /// A task enters a level.
    InsertTask {
        /// The task's name.
        task: String,
        /// The level it enters.
        level: usize,
    },
    /// A task leaves a level.
    RemoveTask {
        /// The task's name.
        task: String,
        /// The level it leaves.
        level: usize,
    },
    /// A task moves from one level to another.
    MoveTask {
        /// The task's name.
        task: String,
        /// The level it leaves.
        from: usize,
        /// The level it enters.
        to: usize,
    },
    /// A limit enters a level (instantly).
    InsertLimit {
        /// The limit's name.
        limit: String,
        /// The level it enters.
        level: usize,
    },
    /// A limit leaves a level (instantly).
    RemoveLimit {
        /// The limit's name.
        limit: String,
        /// The level it leaves.
        level: usize,
    },
    /// A contact is made.
    MakeContact {
        /// The contact's name.
        contact: String,
    },
    /// A contact is released.
    ReleaseContact {
        /// The contact's name.
        contact: String,
    },
}

impl Transition {
    /// The length of the window, in seconds.
    pub fn duration(&self) -> f64 {
        self.end - self.start
    }
}

impl Change {
    /// The name of the task, limit or contact the change is about.
    pub fn subject(&self) -> &str {
        match self {
            Change::InsertTask { task, .. }
            | Change::RemoveTask { task, .. }
            | Change::MoveTask { task, .. } => task,
            Change::InsertLimit { limit, .. } | Change::RemoveLimit { limit, .. } => limit,
            Change::MakeContact { contact } | Change::ReleaseContact { contact } => contact,
        }
    }

    /// A short human description, as `sotc schedule show` prints it.
    pub fn describe(&self) -> String {
        match self {
            Change::InsertTask { task, level } => {
                format!("insert task `{task}` into level {level}")
            }
            Change::RemoveTask { task, level } => {
                format!("remove task `{task}` from level {level}")
            }
            Change::MoveTask { task, from, to } => {
                format!("move task `{task}` from level {from} to level {to}")
            }
            Change::InsertLimit { limit, level } => {
                format!("insert limit `{limit}` into level {level}")
            }
            Change::RemoveLimit { limit, level } => {
                format!("remove limit `{limit}` from level {level}")
            }
            Change::MakeContact { contact } => format!("make contact `{contact}`"),
            Change::ReleaseContact { contact } => format!("release contact `{contact}`"),
        }
    }
}
