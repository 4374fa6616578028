//! Errors found when the controller is built from a schedule and a model.

use sot_schedule::sampled::TrajectoryError;
use sot_schedule::ModelMismatch;

/// A schedule the controller cannot execute on the given model.
#[derive(Debug, thiserror::Error, miette::Diagnostic)]
pub enum ControllerError {
    /// A task feature without a kernel.
    #[error("task `{task}` has a `{kind}` feature, which the controller cannot execute yet")]
    #[diagnostic(
        code(sot::controller::unsupported_feature),
        help("use a `com`, `placement`, `position`, `orientation`, `posture` or `angular_momentum` feature")
    )]
    UnsupportedFeature {
        /// The task's name.
        task: String,
        /// The feature kind.
        kind: &'static str,
    },
    /// A limit kind the controller cannot enforce.
    #[error("limit `{limit}` is a `{kind}` limit, which the controller cannot enforce yet")]
    #[diagnostic(
        code(sot::controller::unsupported_limit),
        help("bound joints, or a `com`, `position`, `posture`, `distance`, `angular_momentum` or `contact_force` feature")
    )]
    UnsupportedLimit {
        /// The limit's name.
        limit: String,
        /// The limit kind.
        kind: &'static str,
    },
    /// A frame or joint of the schedule is not in the model.
    #[error(
        "`{item}` names `{name}`, which is not a frame or one-degree-of-freedom joint of the model"
    )]
    #[diagnostic(
        code(sot::controller::bad_index),
        help("recompile the piece against this robot model")
    )]
    BadIndex {
        /// The task, limit or contact.
        item: String,
        /// The frame or joint.
        name: String,
    },
    /// The schedule's base kind differs from the model's.
    #[error("the schedule expects a `{expected}` base but the model has a `{found}` base")]
    #[diagnostic(
        code(sot::controller::base_mismatch),
        help("load the model with the base the schedule names")
    )]
    BaseMismatch {
        /// The schedule's base.
        expected: &'static str,
        /// The model's base.
        found: &'static str,
    },
    /// A sampled trajectory could not be compiled.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Trajectory(#[from] TrajectoryError),
    /// The schedule's derived frames do not fit the model.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Model(#[from] ModelMismatch),
}
