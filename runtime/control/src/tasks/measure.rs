//! A task's error in the measures a person reads and a piece's `tolerance:` states: a distance
//! and an angle.

use super::{TaskKernel, TaskSpace};

/// A task's error as a distance (m) and an angle (rad); `NaN` for a measure the feature has
/// not (a CoM has no angle, a posture no distance, a momentum neither).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Measures {
    /// The norm of the position rows of the error (m).
    pub distance: f64,
    /// The rotation's angle (the norm of the rotation rows), the gaze's angle off its target,
    /// or the largest joint error of a posture (rad).
    pub angle: f64,
}

impl Measures {
    /// Neither measure: the task is not active, or its feature has none.
    pub const NONE: Measures = Measures {
        distance: f64::NAN,
        angle: f64::NAN,
    };
}

impl TaskKernel {
    /// The measures of the error `e` of this kernel's feature (the rows of
    /// [`TaskSpace::error`], and its [`TaskSpace::angle`] for a gaze). Allocates nothing.
    pub fn measures(&self, space: &TaskSpace) -> Measures {
        let error = &space.error;
        match self {
            TaskKernel::Com(_) | TaskKernel::Distance(_) => Measures {
                distance: error.norm(),
                angle: f64::NAN,
            },
            TaskKernel::Placement(task) => {
                let (mut linear, mut angular) = (0.0, 0.0);
                for (row, &rotation) in task.order.iter().enumerate() {
                    let e2 = error[row] * error[row];
                    if rotation {
                        angular += e2;
                    } else {
                        linear += e2;
                    }
                }
                // A selection without position (or rotation) rows has no such measure.
                let has_linear = task.order.iter().any(|&r| !r);
                let has_angular = task.order.iter().any(|&r| r);
                Measures {
                    distance: if has_linear { linear.sqrt() } else { f64::NAN },
                    angle: if has_angular {
                        angular.sqrt()
                    } else {
                        f64::NAN
                    },
                }
            }
            // The largest joint error: each joint within the tolerance.
            TaskKernel::Posture(_) => Measures {
                distance: f64::NAN,
                angle: error.iter().fold(0.0, |m: f64, e| m.max(e.abs())),
            },
            // The angle θ between the optical axis and the target's direction, which the
            // evaluation keeps (NaN before it): the image-plane error `(s₁/s₃, s₂/s₃)` has the
            // norm `tan θ` inside the camera's cone only, and saturates outside it.
            TaskKernel::Gaze(_) => Measures {
                distance: f64::NAN,
                angle: space.angle,
            },
            TaskKernel::AngularMomentum(_) | TaskKernel::ContactForce(_) => Measures::NONE,
        }
    }
}
