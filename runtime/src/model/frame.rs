//! Operational frames attached to joints: links, joints and the frames of fixed joints.

use crate::spatial::Se3;

use super::JointId;

/// What a frame stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// The frame of a moving joint (or of the universe).
    Joint,
    /// The frame of a fixed joint, which was merged into its parent body.
    FixedJoint,
    /// The frame of a URDF link.
    Body,
}

impl FrameKind {
    /// The lowercase name of the kind.
    pub fn name(&self) -> &'static str {
        match self {
            FrameKind::Joint => "joint",
            FrameKind::FixedJoint => "fixed_joint",
            FrameKind::Body => "body",
        }
    }
}

/// A frame rigidly attached to a joint.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The URDF name of the link or joint.
    pub name: String,
    /// What the frame stands for.
    pub kind: FrameKind,
    /// The joint the frame moves with.
    pub joint: JointId,
    /// `X_JF`: placement of the frame in its joint frame.
    pub placement: Se3,
}
