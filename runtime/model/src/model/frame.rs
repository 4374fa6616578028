//! Operational frames attached to joints: links, joints, the frames of fixed joints, and
//! operational frames added after loading (a frame with a rigid offset, named by a schedule).

#![allow(non_snake_case)]

use crate::spatial::Se3;

use super::{FrameId, JointId, Model};

/// What a frame stands for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameKind {
    /// The frame of a moving joint (or of the universe).
    Joint,
    /// The frame of a fixed joint, which was merged into its parent body.
    FixedJoint,
    /// The frame of a URDF link.
    Body,
    /// A frame added after loading, rigidly attached to another frame ([`Model::add_frame`]).
    Operational,
}

impl FrameKind {
    /// The lowercase name of the kind.
    pub fn name(&self) -> &'static str {
        match self {
            FrameKind::Joint => "joint",
            FrameKind::FixedJoint => "fixed_joint",
            FrameKind::Body => "body",
            FrameKind::Operational => "operational",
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

impl Model {
    /// Adds the operational frame `name`, rigidly attached to `parent` with the placement
    /// `X_PF` in it, and returns its id (the next free index). It moves with the parent's joint:
    /// `X_JF = X_JP X_PF`. Call it before `Data::new`, as the frame lists are sized from the
    /// model.
    pub fn add_frame(&mut self, name: &str, parent: FrameId, X_PF: Se3) -> FrameId {
        let parent = &self.frames[parent.0];
        let frame = Frame {
            name: name.to_string(),
            kind: FrameKind::Operational,
            joint: parent.joint,
            placement: parent.placement.compose(&X_PF),
        };
        self.frames.push(frame);
        FrameId(self.frames.len() - 1)
    }
}
