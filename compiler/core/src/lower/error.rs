//! The errors and warnings found while checking a piece against its robot and lowering it to a
//! schedule: names of the URDF, limits, trajectory files, the timeline's state and the budget.

use miette::Diagnostic;
use sot_lang::Span;
use thiserror::Error;

use super::urdf_site::UrdfSite;

/// A problem found against the robot model or while lowering. Warnings have severity `Warning`.
#[derive(Clone, Debug, PartialEq, Error, Diagnostic)]
pub enum LowerError {
    /// A link or frame name that the URDF does not define.
    #[error("the robot has no link or frame `{name}`")]
    #[diagnostic(code(E0501))]
    UnknownFrame {
        /// The name as written.
        name: String,
        /// The string in the piece.
        #[label("not in the URDF")]
        span: Span,
        /// The closest name, with where the URDF defines it.
        #[help]
        help: String,
        /// Where the URDF defines the name, shown as a second snippet.
        #[related]
        urdf: Option<UrdfSite>,
    },
    /// A joint name that the URDF does not define, or a joint that does not move.
    #[error("the robot has no moving joint `{name}`")]
    #[diagnostic(code(E0502))]
    UnknownJoint {
        /// The name as written.
        name: String,
        /// The string in the piece.
        #[label("not a moving joint of the URDF")]
        span: Span,
        /// The closest name, with where the URDF defines it.
        #[help]
        help: String,
        /// Where the URDF defines the name, shown as a second snippet.
        #[related]
        urdf: Option<UrdfSite>,
    },
    /// A posture reference angle outside the joint's URDF range.
    #[error("the posture reference of `{joint}` is outside its URDF range")]
    #[diagnostic(code(E0503))]
    PostureOutOfRange {
        /// The joint.
        joint: String,
        /// The angle, in rad.
        value: String,
        /// The angle in the piece.
        #[label("{value} is outside [{lower}, {upper}] rad")]
        span: Span,
        /// The URDF's lower limit, rad.
        lower: String,
        /// The URDF's upper limit, rad.
        upper: String,
        /// Where the URDF defines the joint.
        #[help]
        help: String,
        /// Where the URDF defines the name, shown as a second snippet.
        #[related]
        urdf: Option<UrdfSite>,
    },
    /// An explicit joint bound beyond the URDF's limit.
    #[error("the bound {value} on `{joint}` lies outside its URDF limit")]
    #[diagnostic(code(E0504))]
    BoundOutsideUrdf {
        /// The joint.
        joint: String,
        /// The bound with its unit.
        value: String,
        /// The bound in the piece.
        #[label("the URDF allows [{lower}, {upper}]")]
        span: Span,
        /// The URDF's lower limit.
        lower: String,
        /// The URDF's upper limit.
        upper: String,
        /// Where the URDF defines the joint.
        #[help]
        help: String,
        /// Where the URDF defines the name, shown as a second snippet.
        #[related]
        urdf: Option<UrdfSite>,
    },
    /// `within urdf` on a joint whose URDF has no such limit.
    #[error("`within urdf` needs the {what} limit of `{joint}`, which the URDF does not give")]
    #[diagnostic(code(E0505))]
    MissingUrdfLimit {
        /// The joint.
        joint: String,
        /// `position`, `velocity` or `effort`.
        what: &'static str,
        /// The `urdf` keyword.
        #[label("no {what} limit for `{joint}`")]
        span: Span,
        /// Where to add it.
        #[help]
        help: String,
        /// Where the URDF defines the name, shown as a second snippet.
        #[related]
        urdf: Option<UrdfSite>,
    },
    /// A trajectory file that cannot be used: unreadable, malformed, or without a column.
    #[error("cannot use trajectory `{file}`: {reason}")]
    #[diagnostic(code(E0506))]
    BadTrajectory {
        /// The file as written.
        file: String,
        /// What is wrong, with the line.
        reason: String,
        /// The `track(...)` call.
        #[label("this trajectory")]
        span: Span,
        /// What to change.
        #[help]
        help: String,
    },
    /// A trajectory shorter than the time it is used for.
    #[error("trajectory `{file}` ends at {last} but is used until {needed}")]
    #[diagnostic(
        code(E0507),
        help("record the trajectory for the whole span, or shorten the span it is used in")
    )]
    TrajectoryTooShort {
        /// The file.
        file: String,
        /// Its last time.
        last: String,
        /// The local time it must reach.
        needed: String,
        /// The `track(...)` call.
        #[label("covers only {last} of local time")]
        span: Span,
    },
    /// A reference with another number of components than its task.
    #[error("this reference has {found}, but the task has {expected}")]
    #[diagnostic(code(E0508))]
    ReferenceDimension {
        /// The components of the reference, e.g. "1 component".
        found: String,
        /// The components of the task.
        expected: String,
        /// The reference.
        #[label("{found}")]
        span: Span,
        /// What to change.
        #[help]
        help: String,
    },
    /// `remove` or `move` of a task or limit that is not in the stack at that time.
    #[error("`{name}` is not in the stack at {time}")]
    #[diagnostic(code(E0509))]
    NotPresent {
        /// The task or limit.
        name: String,
        /// The time.
        time: String,
        /// The action.
        #[label("nothing to {verb}")]
        span: Span,
        /// `remove` or `move`.
        verb: &'static str,
        /// What to change.
        #[help]
        help: String,
    },
    /// A walk starts while one of its feet is not in contact.
    #[error("the walk needs contact `{contact}` active at {time}")]
    #[diagnostic(
        code(E0530),
        help("make both feet's contacts before the walk, and release neither before it starts")
    )]
    WalkWithoutSupport {
        /// The contact.
        contact: String,
        /// When the walk starts.
        time: String,
        /// The contact's name in the walk.
        #[label("not in contact when the walk starts")]
        span: Span,
    },
    /// A footprint the leg cannot reach from the other foot.
    #[error(
        "footstep {step} lands {distance} from the other foot, beyond the legs' reach of {reach}"
    )]
    #[diagnostic(code(E0531), help("shorten the step, or split it into more steps"))]
    FootprintOutOfReach {
        /// The footstep's number in the walk, from 1.
        step: usize,
        /// The distance between the footprints.
        distance: String,
        /// The reach of the legs from the URDF.
        reach: String,
        /// The group of footsteps.
        #[label("footstep {step} is out of reach")]
        span: Span,
    },
    /// A footprint on the other foot's side, or overlapping it.
    #[error("footstep {step} puts the {foot} foot {gap} beside the other, closer than {width}")]
    #[diagnostic(
        code(E0532),
        help(
            "keep the feet apart by three quarters of a sole's width or more, each on its own side"
        )
    )]
    FeetOverlap {
        /// The footstep's number in the walk, from 1.
        step: usize,
        /// `left` or `right`.
        foot: &'static str,
        /// The lateral distance between the feet.
        gap: String,
        /// The width of the sole.
        width: String,
        /// The group of footsteps.
        #[label("the feet overlap at footstep {step}")]
        span: Span,
    },
    /// A support phase shorter than the model allows.
    #[error("`{what}` of {value} is shorter than {minimum}")]
    #[diagnostic(code(E0533), help("give the step more time"))]
    StepTooShort {
        /// `single_support` or `double_support`.
        what: &'static str,
        /// The value.
        value: String,
        /// The shortest allowed.
        minimum: String,
        /// The duration, or the walk.
        #[label("too short")]
        span: Span,
    },
    /// A walk that ends after the piece.
    #[error("the walk ends at {end}, after the piece's end at {horizon}")]
    #[diagnostic(code(E0534), help("move `end` after the walk, or take fewer steps"))]
    WalkPastEnd {
        /// When the walk ends.
        end: String,
        /// The piece's end.
        horizon: String,
        /// The walk.
        #[label("this walk outlasts the piece")]
        span: Span,
    },
    /// `release` of a contact that is not active, or `contact` of one already active.
    #[error("contact `{name}` is {state} at {time}")]
    #[diagnostic(code(E0510))]
    ContactState {
        /// The contact.
        name: String,
        /// `not active` or `already active`.
        state: &'static str,
        /// The time.
        time: String,
        /// The action.
        #[label("contact `{name}` is {state} here")]
        span: Span,
        /// What to change.
        #[help]
        help: String,
    },
    /// A contact on a frame that is welded to the world.
    #[error("contact `{name}` is on frame `{frame}`, which does not move")]
    #[diagnostic(
        code(E0511),
        help("put the contact on a frame of a body that moves, e.g. a sole of the robot")
    )]
    StaticContact {
        /// The contact.
        name: String,
        /// The frame.
        frame: String,
        /// The contact's shape.
        #[label("on a body welded to the world")]
        span: Span,
    },
    /// A construct that the schedule cannot express yet.
    #[error("{what} cannot be compiled yet")]
    #[diagnostic(code(E0512))]
    Unsupported {
        /// What, e.g. "the `step` interpolation".
        what: String,
        /// Where.
        #[label("not supported by the schedule yet")]
        span: Span,
        /// What to write instead.
        #[help]
        help: String,
    },
    /// A timeline without `end`.
    #[error("the timeline has no `end`")]
    #[diagnostic(
        code(E0513),
        help("finish the timeline with an entry like `at 10 s: end`, so the piece has a length")
    )]
    NoEnd {
        /// The timeline.
        #[label("the piece's length is unknown")]
        span: Span,
    },
    /// A joint named twice in one joint subset.
    #[error("joint `{name}` is listed twice in this set")]
    #[diagnostic(
        code(E0514),
        help("name each joint once: a posture or a limit has one component per joint")
    )]
    DuplicateJoint {
        /// The joint.
        name: String,
        /// The second mention.
        #[label("listed again here")]
        span: Span,
        /// The first mention.
        #[label("first listed here")]
        first: Span,
    },
    /// A free-flyer robot without any contact and without a declared flight.
    #[error("the robot has no contact from {from} to {until}")]
    #[diagnostic(
        code(W0501),
        severity(Warning),
        help("make a contact before this time, or release the last contact later; without contact a free-flyer robot falls; if the robot is meant to fly, declare it: `from {from} to {until}: flight`")
    )]
    NoContact {
        /// When the contact-free stretch starts.
        from: String,
        /// When it ends.
        until: String,
        /// The action that leaves the robot without contact.
        #[label("no contact after this")]
        span: Span,
    },
    /// `task.ref` references that come back to a task.
    #[error("the references form a cycle: {chain}")]
    #[diagnostic(
        code(E0109),
        help("give one task of the cycle its own reference, e.g. a constant or `initial`")
    )]
    CyclicReference {
        /// The tasks of the cycle, in backticks, joined by arrows.
        chain: String,
        /// The `task.ref` that closes the cycle.
        #[label("refers back here")]
        span: Span,
    },
    /// A contact active during a declared flight.
    #[error("contact `{contact}` is active at {time}, during a declared flight")]
    #[diagnostic(code(E0520))]
    FlightWithContact {
        /// The contact.
        contact: String,
        /// The first time of the flight at which it is active.
        time: String,
        /// The `flight` action.
        #[label("flight declared here")]
        span: Span,
        /// What to change.
        #[help]
        help: String,
    },
    /// A flight declared for a robot bolted to the world.
    #[error("a fixed-base robot cannot fly")]
    #[diagnostic(
        code(E0521),
        help("remove the `flight` action, or declare the robot with `base: free_flyer`")
    )]
    FlightOnFixedBase {
        /// The `flight` action.
        #[label("the robot's base is `fixed`")]
        span: Span,
    },
    /// A level that the levels above leave no freedom.
    #[error("level {level} gets no freedom at {time}: the levels above use all {dofs} degrees of freedom")]
    #[diagnostic(
        code(W0502),
        severity(Warning),
        help("select fewer axes above, move a task down, or merge levels with weights")
    )]
    OverConstrained {
        /// The level, counted from 1.
        level: usize,
        /// The first time it happens.
        time: String,
        /// The degrees of freedom left by the contacts.
        dofs: usize,
        /// The level.
        #[label("{rows} rows above, {dofs} degrees of freedom")]
        span: Span,
        /// Task rows in the levels above.
        rows: usize,
    },
    /// A timeline that ends at its start.
    #[error("the piece ends at 0 s")]
    #[diagnostic(
        code(E0513),
        help("end the piece after its first entry, e.g. `at 10 s: end`")
    )]
    ZeroLength {
        /// The `end` action.
        #[label("the piece has no length")]
        span: Span,
    },
    /// The SRDF that `srdf:` names cannot be read.
    #[error("cannot read the SRDF `{file}`")]
    #[diagnostic(code(E0601))]
    MissingSrdf {
        /// The path as written, relative to the piece.
        file: String,
        /// The path in the piece.
        #[label("no such SRDF")]
        span: Span,
        /// What to change.
        #[help]
        help: String,
    },
    /// The SRDF is not well-formed XML, or a `<group_state>` in it is malformed.
    #[error("the SRDF `{file}` is malformed at line {line}: {reason}")]
    #[diagnostic(code(E0602))]
    MalformedSrdf {
        /// The path as written.
        file: String,
        /// The 1-based line in the SRDF.
        line: u32,
        /// What is wrong.
        reason: String,
        /// The path in the piece.
        #[label("this SRDF")]
        span: Span,
        /// What to change in the SRDF.
        #[help]
        help: String,
    },
    /// `start:` names a state the SRDF does not define.
    #[error("the SRDF `{file}` has no `group_state` `{state}`")]
    #[diagnostic(code(E0603))]
    UnknownState {
        /// The SRDF.
        file: String,
        /// The state as written.
        state: String,
        /// The name in the piece.
        #[label("not a state of the SRDF")]
        span: Span,
        /// The closest state, or the states there are.
        #[help]
        help: String,
    },
    /// The start state sets a joint the URDF does not have (or one that does not move).
    #[error("the state `{state}` sets `{joint}`, which is not a moving joint of the robot")]
    #[diagnostic(code(E0604))]
    UnknownStateJoint {
        /// The state.
        state: String,
        /// The joint as the SRDF writes it.
        joint: String,
        /// The `start:` value in the piece.
        #[label("this state")]
        span: Span,
        /// Where the SRDF names the joint, and the closest URDF joint.
        #[help]
        help: String,
    },
    /// The start state puts a joint outside its URDF limits.
    #[error("the state `{state}` puts `{joint}` at {value} rad, outside its URDF range")]
    #[diagnostic(code(E0605))]
    StateOutsideLimits {
        /// The state.
        state: String,
        /// The joint.
        joint: String,
        /// The value, rad or m.
        value: String,
        /// The `start:` value in the piece.
        #[label("`{joint}` is limited to [{lower}, {upper}]")]
        span: Span,
        /// The URDF's lower limit.
        lower: String,
        /// The URDF's upper limit.
        upper: String,
        /// Where the SRDF sets it and where the URDF limits it.
        #[help]
        help: String,
    },
    /// `start:` without `srdf:`.
    #[error("`start` names a state, but the robot has no `srdf`")]
    #[diagnostic(
        code(E0606),
        help("add the SRDF that defines the state, e.g. `srdf: \"../models/humanoid30/humanoid30.srdf\"`, or remove `start`")
    )]
    StartWithoutSrdf {
        /// The `start:` value.
        #[label("a state of which SRDF?")]
        span: Span,
    },
    /// A `start: joints(...)` posture puts a joint outside its URDF range.
    #[error("the start posture puts `{joint}` at {value}, outside its URDF range")]
    #[diagnostic(code(E0607))]
    StartOutsideLimits {
        /// The joint.
        joint: String,
        /// The value with its unit, rad or m.
        value: String,
        /// The value in the piece.
        #[label("`{joint}` is limited to [{lower}, {upper}]")]
        span: Span,
        /// The URDF's lower limit.
        lower: String,
        /// The URDF's upper limit.
        upper: String,
        /// Where the URDF limits it.
        #[help]
        help: String,
    },
    /// A `start: joints(...)` posture gives a joint twice.
    #[error("the start posture gives `{joint}` twice")]
    #[diagnostic(code(E0608), help("keep one value for `{joint}`"))]
    StartJointTwice {
        /// The joint.
        joint: String,
        /// The second name.
        #[label("given again here")]
        span: Span,
        /// The first name.
        #[label("first given here")]
        first: Span,
    },
}

impl LowerError {
    /// The primary span of the problem, used to sort problems by place.
    pub fn span(&self) -> Span {
        use LowerError::*;
        match self {
            UnknownFrame { span, .. }
            | UnknownJoint { span, .. }
            | PostureOutOfRange { span, .. }
            | BoundOutsideUrdf { span, .. }
            | MissingUrdfLimit { span, .. }
            | BadTrajectory { span, .. }
            | TrajectoryTooShort { span, .. }
            | ReferenceDimension { span, .. }
            | NotPresent { span, .. }
            | ContactState { span, .. }
            | WalkWithoutSupport { span, .. }
            | FootprintOutOfReach { span, .. }
            | FeetOverlap { span, .. }
            | StepTooShort { span, .. }
            | WalkPastEnd { span, .. }
            | StaticContact { span, .. }
            | Unsupported { span, .. }
            | NoEnd { span }
            | DuplicateJoint { span, .. }
            | NoContact { span, .. }
            | FlightWithContact { span, .. }
            | FlightOnFixedBase { span }
            | CyclicReference { span, .. }
            | OverConstrained { span, .. }
            | MissingSrdf { span, .. }
            | MalformedSrdf { span, .. }
            | UnknownState { span, .. }
            | UnknownStateJoint { span, .. }
            | StateOutsideLimits { span, .. }
            | StartWithoutSrdf { span }
            | StartOutsideLimits { span, .. }
            | StartJointTwice { span, .. }
            | ZeroLength { span } => *span,
        }
    }
}

/// `n component` or `n components`.
pub(crate) fn components(count: usize) -> String {
    if count == 1 {
        "1 component".to_string()
    } else {
        format!("{count} components")
    }
}

impl LowerError {
    /// The URDF site of the problem, if it points into the URDF.
    pub fn urdf(&self) -> Option<&UrdfSite> {
        use LowerError::*;
        match self {
            UnknownFrame { urdf, .. }
            | UnknownJoint { urdf, .. }
            | PostureOutOfRange { urdf, .. }
            | BoundOutsideUrdf { urdf, .. }
            | MissingUrdfLimit { urdf, .. } => urdf.as_ref(),
            _ => None,
        }
    }
}
