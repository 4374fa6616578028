//! The typed errors of the schedule loader. Each names the place (a path into the document such
//! as `phases[2].levels[0].tasks[1]`) and says what to change.

use miette::{Diagnostic, SourceSpan};
use thiserror::Error;

/// Why a schedule cannot be loaded.
#[derive(Debug, Clone, PartialEq, Error, Diagnostic)]
pub enum ScheduleError {
    /// The text is not JSON, or not shaped like a schedule.
    #[error("invalid schedule JSON at line {line}, column {column}: {message}")]
    #[diagnostic(
        code(sot::schedule::json),
        help("a schedule is written by `sotc compile`; compile the piece again rather than editing it by hand")
    )]
    Json {
        /// serde's description of the problem.
        message: String,
        /// The 1-based line.
        line: usize,
        /// The 1-based column.
        column: usize,
        /// Where, in the text.
        #[label("here")]
        span: SourceSpan,
    },
    /// The document has no `schema_version`.
    #[error("the schedule has no `schema_version`")]
    #[diagnostic(
        code(sot::schedule::missing_version),
        help("compile the piece again with `sotc compile` to get a versioned schedule")
    )]
    MissingVersion,
    /// The document is of a version this runtime does not read.
    #[error("schedule version `{found}` is not supported; this runtime reads version {supported}")]
    #[diagnostic(
        code(sot::schedule::unknown_version),
        help("compile the piece again with the `sotc` that matches this runtime")
    )]
    UnknownVersion {
        /// The version found, as written.
        found: String,
        /// The version this runtime reads.
        supported: u32,
    },
    /// A number is outside its allowed range.
    #[error("`{at}` is {value}, but must be {expected}")]
    #[diagnostic(
        code(sot::schedule::out_of_range),
        help("use a value that is {expected}")
    )]
    OutOfRange {
        /// Where.
        at: String,
        /// The value found.
        value: f64,
        /// The allowed range, in words.
        expected: String,
    },
    /// A duration or interval is negative.
    #[error("`{at}` has a negative duration of {duration} s")]
    #[diagnostic(
        code(sot::schedule::negative_duration),
        help("make the end come after the start")
    )]
    NegativeDuration {
        /// Where.
        at: String,
        /// The duration, in seconds.
        duration: f64,
    },
    /// The schedule has no phase.
    #[error("the schedule has no phases")]
    #[diagnostic(
        code(sot::schedule::no_phases),
        help("give at least one phase covering `[0, horizon]`")
    )]
    NoPhases,
    /// A phase has zero length.
    #[error("`phases[{index}]` is empty: it starts and ends at {start} s")]
    #[diagnostic(
        code(sot::schedule::empty_phase),
        help("remove the phase or give it a length")
    )]
    EmptyPhase {
        /// The phase.
        index: usize,
        /// Its start and end, in seconds.
        start: f64,
    },
    /// The first phase does not start at zero.
    #[error("the first phase starts at {start} s instead of 0 s")]
    #[diagnostic(
        code(sot::schedule::phase_not_at_zero),
        help("start the first phase at 0 s")
    )]
    PhaseNotAtZero {
        /// Its start, in seconds.
        start: f64,
    },
    /// A phase starts before the phase listed before it.
    #[error("`phases[{index}]` starts at {start} s, before the previous phase's start at {previous_start} s")]
    #[diagnostic(
        code(sot::schedule::phases_out_of_order),
        help("list phases in time order")
    )]
    PhasesOutOfOrder {
        /// The phase.
        index: usize,
        /// Its start, in seconds.
        start: f64,
        /// The previous phase's start, in seconds.
        previous_start: f64,
    },
    /// A phase starts before the previous one ends.
    #[error(
        "`phases[{index}]` starts at {start} s, before the previous phase ends at {previous_end} s"
    )]
    #[diagnostic(
        code(sot::schedule::phases_overlap),
        help("start each phase exactly where the previous one ends")
    )]
    PhasesOverlap {
        /// The phase.
        index: usize,
        /// Its start, in seconds.
        start: f64,
        /// The previous phase's end, in seconds.
        previous_end: f64,
    },
    /// A phase starts after the previous one ends.
    #[error("`phases[{index}]` starts at {start} s, leaving a gap after the previous phase ends at {previous_end} s")]
    #[diagnostic(
        code(sot::schedule::phase_gap),
        help("start each phase exactly where the previous one ends")
    )]
    PhaseGap {
        /// The phase.
        index: usize,
        /// Its start, in seconds.
        start: f64,
        /// The previous phase's end, in seconds.
        previous_end: f64,
    },
    /// The last phase does not end at the horizon.
    #[error("the last phase ends at {end} s but the horizon is {horizon} s")]
    #[diagnostic(
        code(sot::schedule::horizon_mismatch),
        help("end the last phase at the horizon")
    )]
    HorizonMismatch {
        /// The last phase's end, in seconds.
        end: f64,
        /// The horizon, in seconds.
        horizon: f64,
    },
    /// A frame or joint reference disagrees with the schedule's table.
    #[error("`{at}` names {what} `{name}` with index {index}, but the `{what}s` table gives it index {expected}")]
    #[diagnostic(
        code(sot::schedule::bad_index),
        help("compile the piece again so every index comes from the same robot model")
    )]
    BadIndex {
        /// Where.
        at: String,
        /// `frame` or `joint`.
        what: &'static str,
        /// The name.
        name: String,
        /// The index found.
        index: u32,
        /// The index in the table.
        expected: u32,
    },
    /// A name refers to nothing.
    #[error("`{at}` names {what} `{name}`, which {place} does not have")]
    #[diagnostic(
        code(sot::schedule::unknown_name),
        help("name one that exists, or add it to {place}")
    )]
    UnknownName {
        /// Where.
        at: String,
        /// What kind of thing.
        what: &'static str,
        /// The name.
        name: String,
        /// Where it was looked up.
        place: String,
    },
    /// A name appears twice where names must be unique.
    #[error("`{at}` repeats {what} `{name}`")]
    #[diagnostic(
        code(sot::schedule::duplicate_name),
        help("give each {what} a distinct name")
    )]
    DuplicateName {
        /// Where.
        at: String,
        /// What kind of thing.
        what: &'static str,
        /// The name.
        name: String,
    },
    /// A table of frames or joints is not sorted by index.
    #[error("`{at}` is not sorted by strictly increasing index")]
    #[diagnostic(
        code(sot::schedule::unsorted_table),
        help("sort the table by index, each index once")
    )]
    UnsortedTable {
        /// Where.
        at: String,
    },
    /// A content hash is malformed.
    #[error("`{at}` is `{value}`, not a SHA-256 hash")]
    #[diagnostic(
        code(sot::schedule::bad_hash),
        help("write the hash as 64 lowercase hexadecimal digits, as `sotc compile` does")
    )]
    BadHash {
        /// Where.
        at: String,
        /// The value found.
        value: String,
    },
    /// A value has the wrong number of components.
    #[error("`{at}` has {found} components, but its feature has {expected}")]
    #[diagnostic(
        code(sot::schedule::dimension_mismatch),
        help("give one entry per selected component of the feature")
    )]
    DimensionMismatch {
        /// Where.
        at: String,
        /// The feature's dimension.
        expected: usize,
        /// The number found.
        found: usize,
    },
    /// Some other rule of the format is broken at a place.
    #[error("`{at}` is invalid: {reason}")]
    #[diagnostic(code(sot::schedule::invalid), help("{help}"))]
    Invalid {
        /// Where.
        at: String,
        /// What is wrong.
        reason: String,
        /// What to change.
        help: String,
    },
    /// A free-flyer phase has no contact and is not declared a flight phase.
    #[error("`phases[{index}]` (from {start} s) has no contact but is not a flight phase")]
    #[diagnostic(
        code(sot::schedule::undeclared_flight),
        help("add a contact, or set `flight` to true if the robot is meant to fly")
    )]
    UndeclaredFlight {
        /// The phase.
        index: usize,
        /// Its start, in seconds.
        start: f64,
    },
    /// Two consecutive phases differ in a way no transition explains.
    #[error("at {time} s, {what} `{name}` {change} without a transition")]
    #[diagnostic(
        code(sot::schedule::unexplained_change),
        help("add a transition for `{name}` {edge} at {time} s, so the change is blended")
    )]
    UnexplainedChange {
        /// The phase boundary, in seconds.
        time: f64,
        /// `task`, `limit` or `contact`.
        what: &'static str,
        /// The name.
        name: String,
        /// What happens to it, like `appears in level 2`.
        change: String,
        /// `starting` for an appearance, `ending` for a disappearance.
        edge: &'static str,
    },
    /// A transition does not match the phases around it.
    #[error("`transitions[{index}]` ({description}) {reason}")]
    #[diagnostic(
        code(sot::schedule::bad_transition),
        help("make the phases before, during and after the window agree with the transition")
    )]
    BadTransition {
        /// The transition.
        index: usize,
        /// What it does, in words.
        description: String,
        /// What is wrong.
        reason: String,
    },
    /// Two transitions of the same item overlap in time.
    #[error("`transitions[{first}]` and `transitions[{second}]` both blend `{name}` at once")]
    #[diagnostic(
        code(sot::schedule::overlapping_transitions),
        help("let one blend end before the next one of the same item starts")
    )]
    OverlappingTransitions {
        /// The earlier transition.
        first: usize,
        /// The later transition.
        second: usize,
        /// The item they both change.
        name: String,
    },
}

/// Why a schedule does not fit the robot model the runtime loaded.
#[derive(Debug, Clone, PartialEq, Eq, Error, Diagnostic)]
pub enum ModelMismatch {
    /// The URDF's bytes are not those the schedule was compiled against.
    #[error("the URDF `{urdf}` changed since the schedule was compiled")]
    #[diagnostic(
        code(sot::schedule::urdf_changed),
        help("compile the piece again with `sotc compile` against this URDF (the schedule expects SHA-256 {expected}, the file has {found})")
    )]
    UrdfChanged {
        /// The URDF path from the schedule.
        urdf: String,
        /// The hash in the schedule.
        expected: String,
        /// The hash of the bytes given.
        found: String,
    },
    /// A frame or joint of the schedule's tables is missing from the model or has another index.
    #[error("the schedule's {what} `{name}` has index {index}, but the model {found}")]
    #[diagnostic(
        code(sot::schedule::index_mismatch),
        help("compile the piece again against the model the runtime loads")
    )]
    IndexMismatch {
        /// `frame` or `joint`.
        what: &'static str,
        /// The name.
        name: String,
        /// The index in the schedule.
        index: u32,
        /// What the model has instead, in words.
        found: String,
    },
}

impl ScheduleError {
    /// Converts a serde_json error on `text`, locating it as a span of `text`.
    pub fn json(text: &str, error: &serde_json::Error) -> ScheduleError {
        let (line, column) = (error.line(), error.column());
        let offset = byte_offset(text, line, column);
        let message = error.to_string();
        // serde_json appends " at line L column C"; the variant prints the place itself.
        let message = match message.rfind(" at line ") {
            Some(cut) => message[..cut].to_owned(),
            None => message,
        };
        ScheduleError::Json {
            message,
            line,
            column,
            span: SourceSpan::from((offset, 0)),
        }
    }
}

/// The byte offset of 1-based `line` and `column` (in bytes) in `text`, clamped to the text.
fn byte_offset(text: &str, line: usize, column: usize) -> usize {
    let line_start: usize = text
        .split_inclusive('\n')
        .take(line.saturating_sub(1))
        .map(str::len)
        .sum();
    let mut offset = (line_start + column.saturating_sub(1)).min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    offset
}
