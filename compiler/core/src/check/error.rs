//! The errors and warnings of the checks that need no robot model.

use miette::Diagnostic;
use sot_lang::Span;
use thiserror::Error;

/// A problem found by the checks of a parsed piece. Warnings have severity `Warning`.
#[derive(Clone, Debug, PartialEq, Error, Diagnostic)]
pub enum CheckError {
    /// Two declarations share a name.
    #[error("`{name}` is declared twice")]
    #[diagnostic(code(E0101), help("rename one of the two declarations"))]
    DuplicateName {
        /// The name.
        name: String,
        /// The second declaration.
        #[label("declared again here")]
        span: Span,
        /// The first declaration.
        #[label("first declared here")]
        first: Span,
    },
    /// A name is used but never declared.
    #[error("cannot find `{name}` in this piece")]
    #[diagnostic(code(E0102))]
    UndefinedName {
        /// The name.
        name: String,
        /// Where it is used.
        #[label("not declared")]
        span: Span,
        /// A suggestion.
        #[help]
        help: Option<String>,
    },
    /// A call names no function of sot.
    #[error("unknown function `{name}`")]
    #[diagnostic(code(E0103))]
    UnknownFunction {
        /// The name.
        name: String,
        /// Where it is called.
        #[label("not a function of sot")]
        span: Span,
        /// A suggestion.
        #[help]
        help: String,
    },
    /// A name declares another kind of thing than the place needs.
    #[error("`{name}` is {found}, not {expected}")]
    #[diagnostic(code(E0104))]
    WrongKind {
        /// The name.
        name: String,
        /// What the place needs, e.g. "a task".
        expected: &'static str,
        /// What the name declares, e.g. "a contact".
        found: &'static str,
        /// Where it is used.
        #[label("expected {expected}")]
        span: Span,
        /// Its declaration.
        #[label("declared here")]
        declared: Span,
        /// The names of the expected kind.
        #[help]
        help: Option<String>,
    },
    /// A `{ ... }` block has a key its item does not take.
    #[error("unknown property `{key}` of {owner}")]
    #[diagnostic(code(E0105))]
    UnknownProperty {
        /// The key.
        key: String,
        /// The item kind, e.g. "a task".
        owner: &'static str,
        /// Where it is written.
        #[label("unknown property")]
        span: Span,
        /// The properties it takes.
        #[help]
        help: String,
    },
    /// An item lacks a property it needs.
    #[error("missing property `{key}` of {owner}")]
    #[diagnostic(code(E0106))]
    MissingProperty {
        /// The key.
        key: &'static str,
        /// The item kind.
        owner: &'static str,
        /// The item's name.
        #[label("needs `{key}`")]
        span: Span,
        /// What to add.
        #[help]
        help: String,
    },
    /// A property is given twice.
    #[error("property `{key}` is given twice")]
    #[diagnostic(code(E0107), help("remove one of the two"))]
    DuplicateProperty {
        /// The key.
        key: String,
        /// The second one.
        #[label("given again here")]
        span: Span,
        /// The first one.
        #[label("first given here")]
        first: Span,
    },
    /// A built-in function is called with the wrong arguments.
    #[error("wrong arguments to `{function}`")]
    #[diagnostic(code(E0108))]
    BadArguments {
        /// The function.
        function: String,
        /// What is wrong.
        problem: String,
        /// The call or the argument.
        #[label("{problem}")]
        span: Span,
        /// The signature.
        #[help]
        help: String,
    },
    /// A `let` refers to itself, directly or through other lets.
    #[error("`{name}` is defined in terms of itself")]
    #[diagnostic(code(E0109), help("give `{name}` a value that does not use `{name}`"))]
    CyclicDefinition {
        /// The name.
        name: String,
        /// The use that closes the cycle.
        #[label("refers back to `{name}`")]
        span: Span,
    },
    /// An arithmetic operation mixes incompatible dimensions.
    #[error("cannot {verb} {left} and {right}")]
    #[diagnostic(
        code(E0201),
        help("check the units: both sides must have the same dimension")
    )]
    MismatchedDimensions {
        /// "add", "subtract" or "combine".
        verb: &'static str,
        /// The left operand's dimension.
        left: String,
        /// The right operand's dimension.
        right: String,
        /// The left operand.
        #[label("{left}")]
        left_span: Span,
        /// The right operand.
        #[label("{right}")]
        right_span: Span,
    },
    /// A quantity has another dimension than its place needs.
    #[error("expected {expected}, found {found}")]
    #[diagnostic(code(E0202))]
    WrongDimension {
        /// What the place needs, e.g. "a duration like `200 ms`".
        expected: String,
        /// What the expression is.
        found: String,
        /// The expression.
        #[label("expected {expected}")]
        span: Span,
        /// What to change.
        #[help]
        help: Option<String>,
    },
    /// A value has another type than its place needs.
    #[error("expected {expected}, found {found}")]
    #[diagnostic(code(E0203))]
    WrongType {
        /// What the place needs.
        expected: String,
        /// What the expression is.
        found: String,
        /// The expression.
        #[label("expected {expected}")]
        span: Span,
        /// What to change.
        #[help]
        help: Option<String>,
    },
    /// A CoM task names axes other than `x`, `y` and `z`.
    #[error("unknown axes `{axes}`")]
    #[diagnostic(
        code(E0204),
        help("name the axes with `x`, `y` and `z`, each at most once, e.g. `axes: xy`")
    )]
    UnknownAxes {
        /// The axes as written.
        axes: String,
        /// Where they are written.
        #[label("not a set of axes")]
        span: Span,
    },
    /// A property or argument that takes one of a few words has another.
    #[error("unknown {what} `{value}`")]
    #[diagnostic(code(E0205))]
    UnknownOption {
        /// What the word chooses, e.g. "base type".
        what: &'static str,
        /// The word.
        value: String,
        /// Where it is written.
        #[label("unknown {what}")]
        span: Span,
        /// The choices.
        #[help]
        help: String,
    },
    /// A reference does not have the shape of the task's feature.
    #[error("a `{task_kind}` task cannot follow {found}")]
    #[diagnostic(code(E0206))]
    ReferenceMismatch {
        /// The task kind, e.g. "placement".
        task_kind: &'static str,
        /// What the reference is.
        found: String,
        /// The reference.
        #[label("{found}")]
        span: Span,
        /// What the task accepts.
        #[help]
        help: String,
    },
    /// A value that must be known before the piece runs depends on time or a reference.
    #[error("{what} must be a constant")]
    #[diagnostic(
        code(E0207),
        help("write a number with its unit, or a `let` name defined by one")
    )]
    NotConstant {
        /// What must be constant, e.g. "a timeline time".
        what: &'static str,
        /// The expression.
        #[label("not known before the piece runs")]
        span: Span,
    },
    /// A range or a limit has its lower bound above its upper bound.
    #[error("the lower bound is above the upper bound")]
    #[diagnostic(code(E0301), help("swap the two bounds"))]
    InvertedBounds {
        /// The lower bound.
        #[label("lower bound, {lower}")]
        lower_span: Span,
        /// Its value in SI units.
        lower: String,
        /// The upper bound.
        #[label("upper bound, {upper}")]
        upper_span: Span,
        /// Its value in SI units.
        upper: String,
    },
    /// A gain or a weight is zero or negative.
    #[error("{what} must be positive")]
    #[diagnostic(code(E0302))]
    NonPositiveGain {
        /// What, e.g. "the gain `kp`".
        what: String,
        /// The value.
        #[label("this is {value}")]
        span: Span,
        /// The value as text.
        value: String,
        /// What to write instead.
        #[help]
        help: String,
    },
    /// A physical parameter (friction, size, point count, duration) is zero or negative.
    #[error("{what} must be positive")]
    #[diagnostic(code(E0303))]
    NonPositiveParameter {
        /// What, e.g. "the friction coefficient".
        what: String,
        /// The value.
        #[label("this is {value}")]
        span: Span,
        /// The value as text.
        value: String,
        /// What to write instead.
        #[help]
        help: String,
    },
    /// A task's `tolerance:` is not a measure its feature has: a distance for a position, an
    /// angle for an orientation, a gaze or a posture, either or both for a placement.
    #[error("a `{kind}(...)` task's tolerance is {expected}, found {found}")]
    #[diagnostic(code(E0306))]
    ToleranceMismatch {
        /// The task kind, e.g. "com".
        kind: String,
        /// What the task's tolerance is, e.g. "a distance like `1 cm`".
        expected: String,
        /// What the piece wrote.
        found: String,
        /// The tolerance's value.
        #[label("expected {expected}")]
        span: Span,
        /// What to write instead.
        #[help]
        help: String,
    },
    /// A task that regularises the motion (`angular_momentum`, `force`) states a tolerance.
    #[error("a `{kind}(...)` task takes no tolerance")]
    #[diagnostic(
        code(E0306),
        help("remove the tolerance: such a task promises no error a person measures; state tolerances on the tasks it serves")
    )]
    ToleranceWithoutMeasure {
        /// The task kind, e.g. "angular_momentum".
        kind: String,
        /// The tolerance's value.
        #[label("this task regularises the motion")]
        span: Span,
    },
    /// A chain of comparisons goes up and then down.
    #[error("the comparisons of a limit must go in one direction")]
    #[diagnostic(
        code(E0304),
        help("write `lo <= feature <= hi`, `feature >= lo` or `feature <= hi`")
    )]
    MixedComparisons {
        /// The whole inequality.
        #[label("mixes `<=` and `>=`")]
        span: Span,
    },
    /// A timeline entry starts before the entry above it.
    #[error("timeline entries are out of order")]
    #[diagnostic(
        code(E0401),
        help("move this entry above the earlier ones: the timeline reads in time order")
    )]
    OutOfOrder {
        /// This entry's time.
        #[label("this entry starts at {time}")]
        span: Span,
        /// Its start in seconds.
        time: String,
        /// The entry above it.
        #[label("after this entry, which starts at {previous_time}")]
        previous: Span,
        /// That entry's start in seconds.
        previous_time: String,
    },
    /// A `from t0 to t1` entry with `t1 <= t0`.
    #[error("an interval must end after it starts")]
    #[diagnostic(code(E0402), help("write `from t0 to t1` with `t0` before `t1`"))]
    EmptyInterval {
        /// The start.
        #[label("starts at {from}")]
        from_span: Span,
        /// The start in seconds.
        from: String,
        /// The end.
        #[label("ends at {to}")]
        to_span: Span,
        /// The end in seconds.
        to: String,
    },
    /// Two transitions of the same task or contact run at the same time.
    #[error("transitions of `{name}` overlap")]
    #[diagnostic(
        code(E0403),
        help("start the second transition after the first ends, or shorten the first")
    )]
    OverlappingTransitions {
        /// The task or contact.
        name: String,
        /// The later transition.
        #[label("this one starts at {start}")]
        span: Span,
        /// Its start in seconds.
        start: String,
        /// The earlier transition.
        #[label("while this one runs until {end}")]
        previous: Span,
        /// The earlier one's end in seconds.
        end: String,
    },
    /// Spline keys are not in increasing time order.
    #[error("spline keys must be in increasing time order")]
    #[diagnostic(code(E0404), help("sort the keys by time, and give each time once"))]
    UnorderedKeys {
        /// The key.
        #[label("key at {time}")]
        span: Span,
        /// Its time in seconds.
        time: String,
        /// The key before it.
        #[label("comes after the key at {previous_time}")]
        previous: Span,
        /// Its time in seconds.
        previous_time: String,
    },
    /// A timeline entry comes after `end`.
    #[error("this entry comes after the end of the piece")]
    #[diagnostic(
        code(E0405),
        help("move `end` to the last entry, or remove this entry")
    )]
    AfterEnd {
        /// The entry.
        #[label("starts at {time}")]
        span: Span,
        /// Its start in seconds.
        time: String,
        /// The `end` action.
        #[label("the piece ends here")]
        end: Span,
    },
    /// A piece has two timelines.
    #[error("a piece has one timeline")]
    #[diagnostic(code(E0406), help("merge the entries into the first timeline"))]
    SecondTimeline {
        /// The second timeline.
        #[label("second timeline")]
        span: Span,
        /// The first one.
        #[label("first timeline")]
        first: Span,
    },
    /// A task or limit appears twice in one stack.
    #[error("`{name}` is listed twice in stack `{stack}`")]
    #[diagnostic(
        code(E0407),
        help("a task or limit has one level; remove one of the two entries")
    )]
    DuplicateEntry {
        /// The task or limit.
        name: String,
        /// The stack.
        stack: String,
        /// The second entry.
        #[label("listed again here")]
        span: Span,
        /// The first entry.
        #[label("first listed here")]
        first: Span,
    },
    /// A `use std::...` names no module of the standard library.
    #[error("there is no module `{name}`")]
    #[diagnostic(code(E0110))]
    UnknownModule {
        /// The path as written.
        name: String,
        /// The module name.
        #[label("not in the standard library")]
        span: Span,
        /// The modules there are.
        #[help]
        help: String,
    },
    /// A declaration is never used.
    #[error("{kind} `{name}` is never used")]
    #[diagnostic(
        code(W0001),
        severity(Warning),
        help("use it in a stack or the timeline, or remove it")
    )]
    Unused {
        /// The kind, e.g. "task".
        kind: &'static str,
        /// The name.
        name: String,
        /// The declaration.
        #[label("declared here")]
        span: Span,
    },
    /// A blend of zero duration makes the commanded torques jump.
    #[error("this transition is instantaneous")]
    #[diagnostic(
        code(W0002),
        severity(Warning),
        help("blend over a few control periods at least, e.g. `over 50 ms`")
    )]
    InstantBlend {
        /// The `over` duration.
        #[label("zero duration: the torques jump")]
        span: Span,
    },
    /// A plane contact with fewer than three points, which span no polygon.
    #[error("a plane contact needs at least 3 points, not {count}")]
    #[diagnostic(
        code(E0305),
        help("use `points: 4` (the sole's corners), or a `point(...)` contact for a single point")
    )]
    TooFewPoints {
        /// The number given.
        count: usize,
        /// The `points` value.
        #[label("{count} points span no support polygon")]
        span: Span,
    },
    /// `end` at time zero or before: the piece has no length.
    #[error("the piece ends before it starts")]
    #[diagnostic(
        code(E0421),
        help("end the piece after its last motion, e.g. `at 4 s: end`")
    )]
    EmptyPiece {
        /// The `end` action.
        #[label("the piece's length would be zero")]
        span: Span,
    },
    /// `flight` in an `at` entry, which has no window for the flight.
    #[error("`flight` needs a time window")]
    #[diagnostic(
        code(E0420),
        help("declare the flight over the time without contact, e.g. `from 2 s to 2.3 s: flight`")
    )]
    FlightAtInstant {
        /// The `flight` action.
        #[label("an `at` entry is an instant")]
        span: Span,
    },
}

impl CheckError {
    /// The primary span of the problem, used to sort problems by place.
    pub fn span(&self) -> Span {
        use CheckError::*;
        match self {
            DuplicateName { span, .. }
            | UndefinedName { span, .. }
            | UnknownFunction { span, .. }
            | WrongKind { span, .. }
            | UnknownProperty { span, .. }
            | MissingProperty { span, .. }
            | DuplicateProperty { span, .. }
            | BadArguments { span, .. }
            | CyclicDefinition { span, .. }
            | WrongDimension { span, .. }
            | WrongType { span, .. }
            | UnknownAxes { span, .. }
            | UnknownOption { span, .. }
            | ReferenceMismatch { span, .. }
            | NotConstant { span, .. }
            | NonPositiveGain { span, .. }
            | NonPositiveParameter { span, .. }
            | ToleranceMismatch { span, .. }
            | ToleranceWithoutMeasure { span, .. }
            | MixedComparisons { span }
            | OutOfOrder { span, .. }
            | OverlappingTransitions { span, .. }
            | UnorderedKeys { span, .. }
            | AfterEnd { span, .. }
            | SecondTimeline { span, .. }
            | DuplicateEntry { span, .. }
            | UnknownModule { span, .. }
            | Unused { span, .. }
            | InstantBlend { span }
            | FlightAtInstant { span }
            | EmptyPiece { span }
            | TooFewPoints { span, .. } => *span,
            MismatchedDimensions { left_span, .. } => *left_span,
            InvertedBounds { lower_span, .. } => *lower_span,
            EmptyInterval { from_span, .. } => *from_span,
        }
    }
}
