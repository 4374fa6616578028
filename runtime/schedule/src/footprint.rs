//! The footprints a walk plans: where and when each foot lands, for the run's summary to judge
//! against where the robot's sole actually landed.

use serde::{Deserialize, Serialize};

use crate::robot::FrameRef;

/// One planned touch-down of a walk: the contact made, its frame, the time it is made, and the
/// sole frame's planned pose on the ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Footprint {
    /// The contact the touch-down makes (a `make_contact` transition starts at `time`).
    pub contact: String,
    /// The contact's frame (the sole), which lands on the footprint.
    pub frame: FrameRef,
    /// The touch-down time (s).
    pub time: f64,
    /// The frame origin's planned position in the world `[x, y, z]` (m).
    pub position: [f64; 3],
    /// The frame's planned yaw about the world's `z` (rad); roll and pitch are zero (flat).
    pub yaw: f64,
}
