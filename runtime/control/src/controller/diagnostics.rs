//! Per-cycle diagnostics of the controller, counted and never panicked.

use sot_hqp::{Bound, RowKind};

/// What a row of the stack stands for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RowOwner {
    /// A row not in use.
    Unused,
    /// The floating-base rows of the dynamics (seed paper, eq. 1).
    Dynamics,
    /// The acceleration rows of contact `c` of the phase (seed paper, eq. 3).
    ContactMotion(usize),
    /// The force rows of contact `c` of the phase (seed paper, eq. 2, and friction).
    ContactForce(usize),
    /// Task `slot` of schedule level `level`.
    Task {
        /// The schedule level.
        level: usize,
        /// The task's position in the level.
        slot: usize,
    },
    /// Limit `slot` of schedule level `level`.
    Limit {
        /// The schedule level.
        level: usize,
        /// The limit's position in the level.
        slot: usize,
    },
}

/// The owner of a row and the component within it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RowLabel {
    /// The owner.
    pub owner: RowOwner,
    /// The component (task axis, limited joint, point face…).
    pub component: usize,
}

impl RowLabel {
    /// A label.
    pub fn new(owner: RowOwner, component: usize) -> RowLabel {
        RowLabel { owner, component }
    }

    /// An unused row.
    pub const UNUSED: RowLabel = RowLabel {
        owner: RowOwner::Unused,
        component: 0,
    };
}

/// A row of a level above that blocks an infeasible level.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blocker {
    /// The hierarchical level of the row (0 is the top level).
    pub level: usize,
    /// Equality or inequality.
    pub kind: RowKind,
    /// What the row is.
    pub label: RowLabel,
    /// The bound it is held at, for an inequality.
    pub bound: Option<Bound>,
    /// The multiplier weight the solver reported.
    pub weight: f64,
}

/// The counters of one hierarchical level of one phase.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelStats {
    /// Cycles solved with this level in the stack.
    pub cycles: u64,
    /// Cycles in which its slack exceeded the tolerance.
    pub infeasible_cycles: u64,
    /// The slack norm of the last cycle.
    pub last_slack: f64,
    /// The largest slack norm seen.
    pub max_slack: f64,
    /// When the largest slack was seen (s).
    pub max_slack_time: f64,
    /// The largest task error norm of the level at that time, with the task's slot.
    pub worst_task: Option<(usize, f64)>,
    /// The strongest blocking row at that time, if the solver named one.
    pub blocker: Option<Blocker>,
    /// Active inequality rows in the last cycle.
    pub last_active: usize,
    /// Largest number of active inequality rows in a cycle.
    pub max_active: usize,
}

impl LevelStats {
    /// Zeroed counters.
    pub fn new() -> LevelStats {
        LevelStats {
            cycles: 0,
            infeasible_cycles: 0,
            last_slack: 0.0,
            max_slack: 0.0,
            max_slack_time: 0.0,
            worst_task: None,
            blocker: None,
            last_active: 0,
            max_active: 0,
        }
    }
}

impl Default for LevelStats {
    fn default() -> Self {
        LevelStats::new()
    }
}

/// Whole-run counters of the controller.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Counters {
    /// Control cycles run.
    pub cycles: u64,
    /// Solves that hit the iteration cap.
    pub iteration_limit: u64,
    /// Solves refused as ill-posed (the previous torque was held).
    pub invalid_input: u64,
    /// Cycles in which some level below the top was infeasible.
    pub infeasible_cycles: u64,
    /// Cycles in which the top level (dynamics and contacts) was infeasible.
    pub top_infeasible_cycles: u64,
    /// Actuated torques at their limit, summed over cycles.
    pub torque_saturations: u64,
    /// Task and limit features evaluated at a singular point (a gaze target outside the
    /// camera's cone, two frames at the same place), summed over cycles.
    pub singular_features: u64,
    /// Actuated torques whose change from the previous cycle exceeded a torque-rate limit of
    /// the phase, summed over cycles and joints.
    pub torque_rate_violations: u64,
}

/// One line of the end-of-run diagnostics summary.
#[derive(Debug, Clone, PartialEq)]
pub struct LevelDiagnostic {
    /// The phase index.
    pub phase: usize,
    /// The hierarchical level (0 is the top level).
    pub level: usize,
    /// The level's name (its tasks and limits).
    pub name: String,
    /// Cycles with the level infeasible.
    pub infeasible_cycles: u64,
    /// Cycles with the level in the stack.
    pub cycles: u64,
    /// The largest slack norm.
    pub max_slack: f64,
    /// A sentence naming the task, its residual and the rows in conflict.
    pub message: String,
}
