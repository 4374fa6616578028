//! Reference generators: how a task's desired value evolves over time.
//!
//! Every generator is evaluated at the *local time* `τ = t − since`, where `since` is the time at
//! which the reference took effect (the task's activation, or a reference change).

use serde::{Deserialize, Serialize};

use super::robot::FrameRef;

/// A task's reference: a generator and the absolute time from which its local time counts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// The absolute time, in seconds, at which this reference took effect. A task that keeps
    /// the same `since` and generator across phases keeps its resolved state (`initial`).
    pub since: f64,
    /// The generator.
    pub generator: Generator,
}

/// The generator kinds. Each gives a value with as many components as the task's feature, and
/// its first and second time derivatives (the feedforward).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Generator {
    /// A constant value.
    Constant {
        /// The value, one entry per component.
        value: Vec<f64>,
    },
    /// The feature's value when the reference takes effect, held constant.
    Initial,
    /// Keyframes joined by an interpolation law.
    Spline {
        /// How consecutive knots are joined.
        interpolation: Interpolation,
        /// The knots, at strictly increasing local times, the first at `t = 0`.
        knots: Vec<Knot>,
    },
    /// A trajectory sampled in a CSV file, interpolated between samples.
    Sampled {
        /// Path of the CSV file, relative to the schedule file, with `/` separators.
        path: String,
        /// SHA-256 of the file's bytes (see `robot::content_hash`).
        sha256: String,
        /// The name of the time column (local time, seconds, strictly increasing).
        time_column: String,
        /// The names of the value columns, one per component.
        columns: Vec<String>,
        /// How consecutive samples are joined.
        interpolation: Interpolation,
    },
    /// A closed-form function of local time per component.
    Expression {
        /// One expression per component.
        components: Vec<TimeExpr>,
    },
    /// A value resolved when the reference takes effect (its anchor), plus a generator of local
    /// time added component-wise.
    Anchored {
        /// What is resolved when the reference takes effect.
        anchor: Anchor,
        /// Added to the anchor's value; a constant, spline, sampled trajectory or expression
        /// without `initial` or anchors.
        plus: Box<Generator>,
    },
    /// A new reference reached from the previous one without a jump: `target`, plus a quintic
    /// in local time that starts with the difference between the task's previous reference and
    /// `target` (value, velocity and acceleration) when this reference takes effect, and comes to
    /// rest at zero at `duration` (`blend::quintic_to_rest`). The reference is then continuous in
    /// value, velocity and acceleration across the switch, and equals `target` after `duration`.
    /// A task without a previous reference (just inserted) follows `target` at once.
    Blend {
        /// The length of the blend, in seconds, greater than zero.
        duration: f64,
        /// The reference reached; any generator but a blend or an offset.
        target: Box<Generator>,
    },
    /// Another task's current reference plus an offset.
    Offset {
        /// The name of a task of the same phase, with a reference of the same dimension.
        task: String,
        /// The offset added to that task's reference; a constant, spline, sampled trajectory or
        /// expression without `initial`.
        offset: Box<Generator>,
    },
}

/// The interpolation laws between knots or samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Interpolation {
    /// Straight segments: continuous value, piecewise constant velocity.
    Linear,
    /// A C² cubic spline through all knots with zero velocity at the first and last knots.
    Cubic,
    /// A minimum-jerk quintic on each segment: zero velocity and acceleration at every knot.
    MinJerk,
    /// Piecewise constant: each knot's value holds until the next knot, zero derivatives.
    Step,
}

/// One keyframe of a spline.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Knot {
    /// Local time of the knot, in seconds.
    pub t: f64,
    /// The value at the knot.
    pub value: KnotValue,
}

/// The value of a knot: given, the feature's value when the reference takes effect, or another
/// value resolved then.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a list of numbers, the string \"initial\" or an object `{anchor, plus}`"
)]
pub enum KnotValue {
    /// The feature's value when the reference takes effect, written `"initial"`.
    Initial(InitialMarker),
    /// A given value, one entry per component.
    Value(Vec<f64>),
    /// A value resolved when the reference takes effect, plus a constant.
    Anchored(AnchoredKnot),
}

/// A knot resolved when the reference takes effect: the anchor's value plus `plus`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AnchoredKnot {
    /// What is resolved.
    pub anchor: Anchor,
    /// Added to the anchor's value, one entry per component.
    pub plus: Vec<f64>,
}

/// A value of the feature resolved when the reference takes effect (at activation), from the
/// robot's state then. Its components are the feature's selected components.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Anchor {
    /// The feature's own value.
    Initial,
    /// The placement `X_WF · X_offset` of a frame of the model, in the feature's space: its
    /// position for a point feature (`com`, `position`, `gaze`), position and rotation vector
    /// for a `placement`, rotation vector for an `orientation`.
    Frame {
        /// The frame.
        frame: FrameRef,
        /// The offset, composed on the right (in the frame's axes).
        offset: RigidOffset,
    },
    /// The point above the centre of the frames' origins (contact frames): `x` and `y` of the
    /// centre, and the feature's own `z`, for a point feature.
    Above {
        /// The frames, at least one.
        frames: Vec<FrameRef>,
    },
}

/// A rigid offset `X_FO`: a translation and a rotation of frame `O` in frame `F`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RigidOffset {
    /// `p_FO`, the translation in `F`, m.
    pub translation: [f64; 3],
    /// The rotation `R_FO` as a rotation vector (axis times angle), rad.
    pub rotation: [f64; 3],
}

impl RigidOffset {
    /// The identity offset.
    pub const IDENTITY: RigidOffset = RigidOffset {
        translation: [0.0; 3],
        rotation: [0.0; 3],
    };
}

impl Anchor {
    /// The name of the anchor kind as written in the format.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Anchor::Initial => "initial",
            Anchor::Frame { .. } => "frame",
            Anchor::Above { .. } => "above",
        }
    }

    /// Every frame the anchor names.
    pub fn frames(&self) -> Vec<&FrameRef> {
        match self {
            Anchor::Initial => Vec::new(),
            Anchor::Frame { frame, .. } => vec![frame],
            Anchor::Above { frames } => frames.iter().collect(),
        }
    }
}

/// The marker string `"initial"`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum InitialMarker {
    /// `"initial"`.
    Initial,
}

/// A scalar function of local time `τ`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "op", rename_all = "snake_case", deny_unknown_fields)]
pub enum TimeExpr {
    /// A constant.
    Const {
        /// The value.
        value: f64,
    },
    /// The local time `τ` itself, in seconds.
    Time,
    /// `amplitude · sin(2π · frequency · τ + phase)`.
    Sin {
        /// The amplitude.
        amplitude: f64,
        /// The frequency, in hertz.
        frequency: f64,
        /// The phase at `τ = 0`, in radians.
        phase: f64,
    },
    /// A ramp from 0 (before `start`) to 1 (after `start + duration`) with the given law.
    Ramp {
        /// The local time at which the ramp starts, in seconds.
        start: f64,
        /// The ramp's duration, in seconds, greater than zero.
        duration: f64,
        /// The ramp's shape.
        law: RampLaw,
    },
    /// The sum of the terms.
    Sum {
        /// The terms, at least one.
        terms: Vec<TimeExpr>,
    },
    /// The product of the factors.
    Product {
        /// The factors, at least one.
        factors: Vec<TimeExpr>,
    },
}

/// The shape of a ramp in a time expression.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RampLaw {
    /// Constant slope: continuous value, jumps in velocity at both ends.
    Linear,
    /// The minimum-jerk law `10u³ − 15u⁴ + 6u⁵`: zero velocity and acceleration at both ends.
    MinJerk,
}

impl Generator {
    /// The name of the generator kind as written in the format.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Generator::Constant { .. } => "constant",
            Generator::Initial => "initial",
            Generator::Spline { .. } => "spline",
            Generator::Sampled { .. } => "sampled",
            Generator::Expression { .. } => "expression",
            Generator::Anchored { .. } => "anchored",
            Generator::Offset { .. } => "offset",
            Generator::Blend { .. } => "blend",
        }
    }

    /// Whether the generator needs values resolved when it takes effect (`initial`, an anchor,
    /// or the previous reference of a blend).
    pub fn needs_initial(&self) -> bool {
        match self {
            Generator::Initial | Generator::Anchored { .. } | Generator::Blend { .. } => true,
            Generator::Spline { knots, .. } => knots
                .iter()
                .any(|knot| !matches!(knot.value, KnotValue::Value(_))),
            _ => false,
        }
    }

    /// Every anchor of the generator (its own, and its knots').
    pub fn anchors(&self) -> Vec<&Anchor> {
        match self {
            Generator::Anchored { anchor, .. } => vec![anchor],
            Generator::Blend { target, .. } => target.anchors(),
            Generator::Spline { knots, .. } => knots
                .iter()
                .filter_map(|knot| match &knot.value {
                    KnotValue::Anchored(anchored) => Some(&anchored.anchor),
                    _ => None,
                })
                .collect(),
            _ => Vec::new(),
        }
    }
}
