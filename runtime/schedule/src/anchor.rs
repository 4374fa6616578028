//! Anchors resolved when a reference takes effect: the feature's own value (`initial`), a
//! frame's placement with an offset, or the point above contact frames, read from the robot's
//! state at that instant through [`ActivationState`]. Resolution allocates nothing.

#![allow(non_snake_case)]

use nalgebra::{Rotation3, Vector3};

use super::reference::{Anchor, RigidOffset};
use super::task::{Axis, Feature};
use sot_model::spatial::{log3, Se3};

/// What the runtime measures when a reference takes effect (a phase is entered).
pub trait ActivationState {
    /// Writes the current value of the feature of task instance `instance` of the entered
    /// phase (its selected components) into `out`.
    fn feature_value(&mut self, instance: usize, out: &mut [f64]);
    /// The current world placement `X_WF` of the model frame with index `frame`.
    fn frame_placement(&mut self, frame: usize) -> Se3;
}

/// Two closures as an [`ActivationState`]: the feature values, then the frame placements.
impl<F, G> ActivationState for (F, G)
where
    F: FnMut(usize, &mut [f64]),
    G: FnMut(usize) -> Se3,
{
    fn feature_value(&mut self, instance: usize, out: &mut [f64]) {
        (self.0)(instance, out)
    }

    fn frame_placement(&mut self, frame: usize) -> Se3 {
        (self.1)(frame)
    }
}

/// The offset `X_FO` as a transform.
pub fn offset_transform(offset: &RigidOffset) -> Se3 {
    let [x, y, z] = offset.rotation;
    let R = Rotation3::new(Vector3::new(x, y, z));
    Se3::new(*R.matrix(), Vector3::from(offset.translation))
}

/// An anchor compiled for resolution, with model indices.
#[derive(Debug, Clone)]
pub(super) enum CompiledAnchor {
    /// The feature's value.
    Initial,
    /// `X_WF · X_FO` of model frame `frame`.
    Frame {
        /// The model frame.
        frame: usize,
        /// `X_FO`.
        offset: Se3,
    },
    /// The centre of the frames' origins, with the feature's own `z`.
    Above {
        /// The model frames.
        frames: Vec<usize>,
    },
}

impl CompiledAnchor {
    /// Compiles an anchor of the schedule.
    pub(super) fn new(anchor: &Anchor) -> CompiledAnchor {
        match anchor {
            Anchor::Initial => CompiledAnchor::Initial,
            Anchor::Frame { frame, offset } => CompiledAnchor::Frame {
                frame: frame.index as usize,
                offset: offset_transform(offset),
            },
            Anchor::Above { frames } => CompiledAnchor::Above {
                frames: frames.iter().map(|frame| frame.index as usize).collect(),
            },
        }
    }

    /// Writes the anchor's value into `out` (the feature's selected components): `initial` is
    /// the feature's measured value, `selection` the index of each component in the full space
    /// `[x y z rx ry rz]` of a frame's pose. Allocates nothing.
    pub(super) fn resolve(
        &self,
        selection: &[usize],
        initial: &[f64],
        state: &mut dyn ActivationState,
        out: &mut [f64],
    ) {
        match self {
            CompiledAnchor::Initial => out.copy_from_slice(initial),
            CompiledAnchor::Frame { frame, offset } => {
                // X_WO = X_WF X_FO.
                let X_WO = state.frame_placement(*frame).compose(offset);
                let r = log3(&X_WO.rotation);
                for (value, &index) in out.iter_mut().zip(selection) {
                    *value = if index < 3 {
                        X_WO.translation[index]
                    } else {
                        r[index - 3]
                    };
                }
            }
            CompiledAnchor::Above { frames } => {
                let mut centre = Vector3::zeros();
                for &frame in frames {
                    centre += state.frame_placement(frame).translation;
                }
                centre /= frames.len().max(1) as f64;
                for (component, (value, &index)) in out.iter_mut().zip(selection).enumerate() {
                    *value = if index < 2 {
                        centre[index]
                    } else {
                        initial[component]
                    };
                }
            }
        }
    }
}

/// The index of each of the feature's selected components in the full space `[x y z rx ry
/// rz]` of a pose (a point feature's components are `x y z`); identity for other features.
pub(super) fn selection(feature: &Feature, dim: usize) -> Vec<usize> {
    let full = |axis: &Axis| axis.pose_index();
    match feature {
        Feature::Com { axes }
        | Feature::Position { axes, .. }
        | Feature::Placement { axes, .. }
        | Feature::Orientation { axes, .. } => axes.iter().map(full).collect(),
        _ => (0..dim).collect(),
    }
}
