//! The schedule: the versioned, deterministic contract between the compiler and the runtime.
//!
//! A schedule is what `sotc compile` emits and what the runtime executes. Its text form (pretty
//! JSON, see `docs/schedule.md`) is the contract: the runtime never parses `.sot`. The format is
//! split by noun:
//!
//! - [`robot`]: the robot and the resolved frame and joint names of its model;
//! - [`contact`], [`task`], [`limit`]: what a phase holds;
//! - [`reference`](mod@reference): the reference generators of tasks;
//! - [`transition`]: the timed changes between phases and their blend laws;
//! - [`validate`] and [`error`]: the loader's checks and its typed errors.
//!
//! The run-time side evaluates the format without allocating in the control cycle:
//! [`jet`] (values with two derivatives), [`blend`] (the blend laws), [`time_expr`],
//! [`spline`] (piecewise polynomials), [`sampled`] (CSV trajectories), [`eval`] (reference
//! evaluation over phases), [`timeline`] (phase lookup and activation factors).

pub mod anchor;
pub mod blend;
pub mod contact;
pub mod error;
pub mod eval;
pub mod footprint;
pub mod jet;
pub mod limit;
pub mod reference;
pub mod robot;
pub mod sampled;
pub mod spline;
pub mod task;
pub mod time_expr;
pub mod timeline;
pub mod transition;
pub mod validate;
pub mod wire;

use serde::{Deserialize, Serialize};

pub use contact::{Contact, ContactShape, ForceBounds};
pub use error::{ModelMismatch, ScheduleError};
pub use footprint::Footprint;
pub use limit::{JointBounds, Limit, LimitKind};
pub use reference::{
    Anchor, AnchoredKnot, Generator, Interpolation, Knot, KnotValue, Reference, RigidOffset,
    TimeExpr,
};
pub use robot::{BaseKind, DerivedFrame, FrameRef, JointRef, JointValue, Robot};
pub use task::{Axis, Feature, Gains, Task, Tolerance};
pub use transition::{Change, Transition};

/// The schema version this runtime reads and writes. A schedule of any other version is refused
/// with [`ScheduleError::UnknownVersion`]: the version changes whenever a field is added,
/// removed or changes meaning.
pub const SCHEMA_VERSION: u32 = 5;

/// The default control period, in seconds (5 ms).
pub const DEFAULT_CONTROL_PERIOD: f64 = 0.005;

/// The shortest control period a schedule may ask for, in seconds (1 ms).
pub const MIN_CONTROL_PERIOD: f64 = 0.001;

/// The longest control period a schedule may ask for, in seconds (50 ms).
pub const MAX_CONTROL_PERIOD: f64 = 0.05;

/// A compiled piece: the robot, the control period, and the phases and transitions over the
/// horizon `[0, horizon]`. Its text form writes each distinct contact, task and limit once, in
/// top-level tables that the phases index ([`wire`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(into = "wire::ScheduleWire", try_from = "wire::ScheduleWire")]
pub struct Schedule {
    /// The format version, always [`SCHEMA_VERSION`] for a schedule this runtime accepts.
    pub schema_version: u32,
    /// The robot the schedule was compiled against.
    pub robot: Robot,
    /// The control period, in seconds, within [`MIN_CONTROL_PERIOD`]..=[`MAX_CONTROL_PERIOD`].
    pub control_period: f64,
    /// The end of the piece, in seconds; the last phase ends here.
    pub horizon: f64,
    /// Every frame the schedule names, with its index in the robot model, sorted by index.
    pub frames: Vec<FrameRef>,
    /// Frames the runtime adds to the model at start-up, with consecutive indices after the
    /// model's own frames ([`Schedule::add_derived_frames`]). Always written; a document
    /// without it has none.
    pub derived_frames: Vec<DerivedFrame>,
    /// Every joint the schedule names, with its index in the robot model, sorted by index.
    pub joints: Vec<JointRef>,
    /// Contiguous time intervals covering `[0, horizon]`, in order.
    pub phases: Vec<Phase>,
    /// Timed changes between phases, sorted by start time; each starts and ends on a phase
    /// boundary.
    pub transitions: Vec<Transition>,
    /// The footprints the piece's walks plan, sorted by time: each touch-down's contact, time
    /// and planned sole pose. Always written; empty without a walk.
    pub footprints: Vec<Footprint>,
}

/// A time interval `[start, end)` during which the set of contacts and the stack do not change.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Phase {
    /// Start time, in seconds.
    pub start: f64,
    /// End time, in seconds, greater than `start`.
    pub end: f64,
    /// Whether this is a declared flight phase (no contacts on a free-flyer robot).
    pub flight: bool,
    /// The active contacts, with unique names.
    pub contacts: Vec<Contact>,
    /// The stack below the implicit top level (dynamics and contacts), highest priority first.
    pub levels: Vec<Level>,
}

/// One priority level of the stack: tasks weighted against each other, and inequalities.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Level {
    /// The tasks of the level, combined by their weights.
    pub tasks: Vec<Task>,
    /// The inequalities of the level.
    pub limits: Vec<Limit>,
    /// The damping of the level's least-squares problem (`hqp::Level::damping`), finite and at
    /// least zero; `None` (written `null`) leaves the runtime's default. The field is required.
    #[serde(deserialize_with = "Option::deserialize")]
    pub damping: Option<f64>,
}

impl Schedule {
    /// Parses and validates a schedule from its JSON text.
    ///
    /// The version is checked before anything else, so a schedule of another version gets
    /// [`ScheduleError::UnknownVersion`] rather than a confusing field error. Never panics.
    pub fn from_json_str(text: &str) -> Result<Schedule, ScheduleError> {
        #[derive(Deserialize)]
        struct VersionProbe {
            schema_version: Option<serde_json::Value>,
        }
        let probe: VersionProbe =
            serde_json::from_str(text).map_err(|error| ScheduleError::json(text, &error))?;
        match probe.schema_version {
            None => return Err(ScheduleError::MissingVersion),
            Some(value) => match value.as_u64() {
                Some(found) if found == u64::from(SCHEMA_VERSION) => {}
                _ => {
                    return Err(ScheduleError::UnknownVersion {
                        found: value.to_string(),
                        supported: SCHEMA_VERSION,
                    })
                }
            },
        }
        let schedule: Schedule =
            serde_json::from_str(text).map_err(|error| ScheduleError::json(text, &error))?;
        schedule.validate()?;
        Ok(schedule)
    }

    /// Serialises the schedule as pretty JSON (two-space indent, fields in declaration order,
    /// floats in their shortest round-trip form, a final newline). The same value always gives
    /// the same bytes, and [`Schedule::from_json_str`] reads them back to an equal value.
    pub fn to_json_string(&self) -> String {
        let mut text = serde_json::to_string_pretty(self)
            .expect("a schedule has only string keys, so serialising it cannot fail");
        text.push('\n');
        text
    }

    /// Checks every rule of the format; see [`validate`] for the list.
    pub fn validate(&self) -> Result<(), ScheduleError> {
        validate::validate(self)
    }
}
