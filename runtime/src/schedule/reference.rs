//! Reference generators: how a task's desired value evolves over time.
//!
//! Every generator is evaluated at the *local time* `τ = t − since`, where `since` is the time at
//! which the reference took effect (the task's activation, or a reference change).

use serde::{Deserialize, Serialize};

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

/// The value of a knot: given, or the feature's value when the reference takes effect.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged, expecting = "a list of numbers or the string \"initial\"")]
pub enum KnotValue {
    /// The feature's value when the reference takes effect, written `"initial"`.
    Initial(InitialMarker),
    /// A given value, one entry per component.
    Value(Vec<f64>),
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
            Generator::Offset { .. } => "offset",
        }
    }

    /// Whether the generator needs the feature's value when it takes effect.
    pub fn needs_initial(&self) -> bool {
        match self {
            Generator::Initial => true,
            Generator::Spline { knots, .. } => knots
                .iter()
                .any(|knot| matches!(knot.value, KnotValue::Initial(_))),
            _ => false,
        }
    }
}
