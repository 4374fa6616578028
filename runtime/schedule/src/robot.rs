//! The robot a schedule is compiled against, and the resolved names of its frames and joints.

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use super::anchor::offset_transform;
use super::error::ModelMismatch;
use super::reference::RigidOffset;
use super::Schedule;
use sot_model::model::{FrameId, Model};

/// The robot: where its URDF is, which version of it, and how its base moves.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Robot {
    /// Path of the URDF, relative to the schedule file, with `/` separators.
    pub urdf: String,
    /// SHA-256 of the URDF's bytes, 64 lowercase hexadecimal digits (see [`content_hash`]).
    pub sha256: String,
    /// How the base is attached to the world.
    pub base: BaseKind,
    /// The start posture: joint positions (rad or m), sorted by joint index, each joint in the
    /// schedule's joint table; joints not listed start at their neutral position. Empty means
    /// the URDF's neutral posture. The compiler takes it from the SRDF `group_state` that the
    /// piece names with `start:`.
    pub start: Vec<JointValue>,
}

/// The position of one joint in the start posture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointValue {
    /// The joint, as in the schedule's joint table.
    pub joint: JointRef,
    /// Its position, rad or m, finite.
    pub value: f64,
}

/// How the robot's root link is attached to the world: the model's own base kind, written
/// `"fixed"` or `"free_flyer"`.
pub use sot_model::model::BaseKind;

/// A frame of the robot model: its name and its index in the model, resolved by the compiler.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameRef {
    /// The frame's name in the URDF (a link name, or the name of a fixed frame).
    pub name: String,
    /// The frame's index in the model (`FrameId`), which must agree with the schedule's table.
    pub index: u32,
}

/// A frame the schedule adds to the model at start-up: a frame of the `frames` table with a
/// rigid offset (a piece's `frame tip = rb.link(...) + translate(...)` used as a controlled or
/// bounded frame). Features name it by a [`FrameRef`] like any frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DerivedFrame {
    /// The frame's name, unique among the schedule's frames and absent from the model.
    pub name: String,
    /// The index it gets when added: the model's frame count, then consecutive.
    pub index: u32,
    /// The frame it is attached to, from the `frames` table.
    pub parent: FrameRef,
    /// `X_PF`: its placement in the parent frame.
    pub offset: RigidOffset,
}

/// A joint of the robot model: its name and its index in the model, resolved by the compiler.
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointRef {
    /// The joint's name in the URDF.
    pub name: String,
    /// The joint's index in the model (`JointId`), which must agree with the schedule's table.
    pub index: u32,
}

/// The content hash the schedule uses for files it refers to: SHA-256, as 64 lowercase
/// hexadecimal digits.
pub fn content_hash(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let mut text = String::with_capacity(64);
    for byte in digest {
        text.push(char::from_digit(u32::from(byte >> 4), 16).unwrap_or('0'));
        text.push(char::from_digit(u32::from(byte & 0xf), 16).unwrap_or('0'));
    }
    text
}

/// Whether `text` has the form of a [`content_hash`]: 64 lowercase hexadecimal digits.
pub fn is_content_hash(text: &str) -> bool {
    text.len() == 64
        && text
            .bytes()
            .all(|b| b.is_ascii_digit() || (b'a'..=b'f').contains(&b))
}

impl Schedule {
    /// Checks the schedule against the robot model the runtime loaded, once at start-up: the
    /// URDF's bytes must have the recorded hash, and every entry of the `frames` and `joints`
    /// tables must have the same index in the model. `frame_index` and `joint_index` look a
    /// name up in the model (`Model::frame_id`, `Model::joint_id`).
    pub fn check_model<F, J>(
        &self,
        urdf: &[u8],
        frame_index: F,
        joint_index: J,
    ) -> Result<(), ModelMismatch>
    where
        F: Fn(&str) -> Option<u32>,
        J: Fn(&str) -> Option<u32>,
    {
        let found = content_hash(urdf);
        if found != self.robot.sha256 {
            return Err(ModelMismatch::UrdfChanged {
                urdf: self.robot.urdf.clone(),
                expected: self.robot.sha256.clone(),
                found,
            });
        }
        let frames = self.frames.iter().map(|f| (&f.name, f.index));
        check_table("frame", frames, &frame_index)?;
        for derived in &self.derived_frames {
            if let Some(index) = frame_index(&derived.name) {
                return Err(ModelMismatch::IndexMismatch {
                    what: "derived frame",
                    name: derived.name.clone(),
                    index: derived.index,
                    found: format!("already has a frame of that name, at index {index}"),
                });
            }
        }
        let joints = self.joints.iter().map(|j| (&j.name, j.index));
        check_table("joint", joints, &joint_index)?;
        Ok(())
    }
}

impl Schedule {
    /// Adds the schedule's derived frames to `model` (after [`Schedule::check_model`]), so that
    /// their indices are valid `FrameId`s; frames already added (same name at the same index)
    /// are kept. Fails when the model's frame count does not give a derived frame its index.
    pub fn add_derived_frames(&self, model: &mut Model) -> Result<(), ModelMismatch> {
        for derived in &self.derived_frames {
            let index = derived.index as usize;
            if model
                .frames()
                .get(index)
                .is_some_and(|f| f.name == derived.name)
            {
                continue;
            }
            if model.frames().len() != index
                || derived.parent.index as usize >= model.frames().len()
            {
                return Err(ModelMismatch::IndexMismatch {
                    what: "derived frame",
                    name: derived.name.clone(),
                    index: derived.index,
                    found: format!(
                        "has {} frames, so it would get index {}",
                        model.frames().len(),
                        model.frames().len()
                    ),
                });
            }
            let parent = FrameId(derived.parent.index as usize);
            model.add_frame(&derived.name, parent, offset_transform(&derived.offset));
        }
        Ok(())
    }
}

/// Checks one table of names and indices against a model lookup.
fn check_table<'a>(
    what: &'static str,
    entries: impl Iterator<Item = (&'a String, u32)>,
    lookup: &dyn Fn(&str) -> Option<u32>,
) -> Result<(), ModelMismatch> {
    for (name, index) in entries {
        let found = match lookup(name) {
            Some(model_index) if model_index == index => continue,
            Some(model_index) => format!("gives it index {model_index}"),
            None => format!("has no {what} of that name"),
        };
        return Err(ModelMismatch::IndexMismatch {
            what,
            name: name.clone(),
            index,
            found,
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn content_hash_matches_the_sha256_test_vector() {
        // FIPS 180-2, appendix B.1: SHA-256("abc").
        assert_eq!(
            content_hash(b"abc"),
            "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
        );
        assert!(is_content_hash(&content_hash(b"")));
        assert!(!is_content_hash("ABC"));
    }
}
