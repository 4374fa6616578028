//! The JSON schemas of the MCAP log's messages: Foxglove's well-known ones (`foxglove.*`, with
//! Foxglove's field names) where one fits, the project's own (`sot.*`) for the rest.

use serde_json::{json, Value};

/// The JSON schemas of the file, by name.
pub fn schemas() -> Vec<(&'static str, Value)> {
    let number = json!({ "type": "number" });
    let maybe_number = json!({ "type": ["number", "null"] });
    let time = json!({
        "type": "object",
        "properties": { "sec": { "type": "integer" }, "nsec": { "type": "integer" } },
    });
    let xyz = json!({
        "type": "object",
        "properties": { "x": number, "y": number, "z": number },
    });
    let quaternion = json!({
        "type": "object",
        "properties": { "x": number, "y": number, "z": number, "w": number },
    });
    vec![
        (
            "foxglove.JointStates",
            json!({
                "title": "foxglove.JointStates",
                "description": "The measured state of the robot's 1-dof joints: position (rad or m), velocity and, for an actuated joint, effort (N m or N)",
                "type": "object",
                "properties": {
                    "timestamp": time,
                    "joints": {
                        "type": "array",
                        "items": {
                            "title": "foxglove.JointState",
                            "type": "object",
                            "properties": {
                                "name": { "type": "string" },
                                "position": number,
                                "velocity": number,
                                "effort": number,
                            },
                            "required": ["name"],
                        },
                    },
                },
                "required": ["timestamp", "joints"],
            }),
        ),
        (
            "foxglove.PoseInFrame",
            json!({
                "title": "foxglove.PoseInFrame",
                "description": "A timestamped pose in a named frame",
                "type": "object",
                "properties": {
                    "timestamp": time,
                    "frame_id": { "type": "string" },
                    "pose": {
                        "type": "object",
                        "properties": { "position": xyz, "orientation": quaternion },
                    },
                },
            }),
        ),
        (
            "foxglove.FrameTransform",
            json!({
                "title": "foxglove.FrameTransform",
                "description": "The transform from a parent frame to a child frame",
                "type": "object",
                "properties": {
                    "timestamp": time,
                    "parent_frame_id": { "type": "string" },
                    "child_frame_id": { "type": "string" },
                    "translation": xyz,
                    "rotation": quaternion,
                },
            }),
        ),
        (
            "sot.ContactWrench",
            json!({
                "title": "sot.ContactWrench",
                "description": "The controller's contact wrench in the world frame (N, N m), about the contact frame's origin `point`",
                "type": "object",
                "properties": {
                    "timestamp": time,
                    "contact": { "type": "string" },
                    "frame_id": { "type": "string" },
                    "point": xyz,
                    "force": xyz,
                    "torque": xyz,
                },
            }),
        ),
        (
            "foxglove.Point3",
            json!({
                "title": "foxglove.Point3",
                "description": "A point in 3D space (m, world frame)",
                "type": "object",
                "properties": { "x": number, "y": number, "z": number },
            }),
        ),
        (
            "sot.TaskErrors",
            json!({
                "title": "sot.TaskErrors",
                "description": "The error norm of each active task, by task name (m or rad)",
                "type": "object",
                "properties": { "timestamp": time },
                "additionalProperties": number,
            }),
        ),
        (
            "foxglove.Log",
            json!({
                "title": "foxglove.Log",
                "description": "A log message: level 2 info, 3 warning, 4 error",
                "type": "object",
                "properties": {
                    "timestamp": time,
                    "level": { "type": "integer", "minimum": 0, "maximum": 5 },
                    "message": { "type": "string" },
                    "name": { "type": "string" },
                    "file": { "type": "string" },
                    "line": { "type": "integer", "minimum": 0 },
                },
            }),
        ),
        (
            "sot.Timing",
            json!({
                "title": "sot.Timing",
                "description": "Wall-clock time of the HQP solve and of the whole control cycle (µs)",
                "type": "object",
                "properties": {
                    "timestamp": time,
                    "solve_us": maybe_number,
                    "cycle_us": maybe_number,
                },
            }),
        ),
    ]
}
