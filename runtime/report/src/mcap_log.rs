//! The run as an MCAP file for Foxglove (and Rerun, which imports MCAP): the log's signals on
//! named topics, JSON-encoded with JSON schemas, Foxglove's well-known ones where one fits.
//!
//! Topics (documented for users in `docs/logs.md`):
//! - `/joint_states` (`sot.JointState`): name, position, velocity and effort of each 1-dof joint;
//! - `/base_pose` (`foxglove.PoseInFrame`) and `/tf` (`foxglove.FrameTransform`, `world` to
//!   `base`): the free-flyer base, measured;
//! - `/contacts/NAME` (`sot.ContactWrench`): the controller's contact wrench of each contact in
//!   the world frame, about the contact frame's origin, while the contact is active;
//! - `/com` and `/zmp` (`foxglove.Point3`): the measured CoM and ZMP (the ZMP only with a normal
//!   force);
//! - `/task_errors` (`sot.TaskErrors`): each task's error norm, by name, while active;
//! - `/solver` (`sot.Timing`): the HQP solve and control-cycle times.
//!
//! Every message is stamped with the cycle's simulated time, `log_time = publish_time = t` in
//! nanoseconds.

use std::collections::BTreeMap;
use std::io::{Seek, Write};

use nalgebra::{DVector, Vector3};
use serde_json::{json, Map, Value};
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_model::model::FrameId;

use crate::scene::contact_corners;
use crate::series::Run;
use crate::{ReportError, RunDir};

/// The JSON schemas of the file, by name.
fn schemas() -> Vec<(&'static str, Value)> {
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
    let numbers = json!({ "type": "array", "items": maybe_number });
    vec![
        (
            "sot.JointState",
            json!({
                "title": "sot.JointState",
                "description": "Measured joint positions (rad or m), velocities and torques (N m or N) of the robot's 1-dof joints",
                "type": "object",
                "properties": {
                    "timestamp": time,
                    "name": { "type": "array", "items": { "type": "string" } },
                    "position": numbers,
                    "velocity": numbers,
                    "effort": numbers,
                },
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

/// Messages written, per topic.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct McapCounts {
    /// Messages of each topic, by topic name.
    pub topics: BTreeMap<String, u64>,
}

impl McapCounts {
    /// All messages.
    pub fn messages(&self) -> u64 {
        self.topics.values().sum()
    }
}

fn finite(x: f64) -> Value {
    if x.is_finite() {
        json!(x)
    } else {
        Value::Null
    }
}

fn xyz(v: &Vector3<f64>) -> Value {
    json!({ "x": v.x, "y": v.y, "z": v.z })
}

struct Channels<W: Write + Seek> {
    writer: mcap::Writer<W>,
    schemas: BTreeMap<&'static str, u16>,
    channels: BTreeMap<String, u16>,
    counts: McapCounts,
}

fn mcap_error(e: impl std::fmt::Display) -> ReportError {
    ReportError::Mcap {
        problem: e.to_string(),
    }
}

impl<W: Write + Seek> Channels<W> {
    fn write(
        &mut self,
        topic: &str,
        schema: &'static str,
        t: f64,
        message: &Value,
    ) -> Result<(), ReportError> {
        let channel = match self.channels.get(topic) {
            Some(&id) => id,
            None => {
                let schema_id = self.schemas[schema];
                let id = self
                    .writer
                    .add_channel(schema_id, topic, "json", &BTreeMap::new())
                    .map_err(mcap_error)?;
                self.channels.insert(topic.to_string(), id);
                id
            }
        };
        let count = self.counts.topics.entry(topic.to_string()).or_insert(0);
        let nanos = (t * 1e9).round().max(0.0) as u64;
        let data = serde_json::to_vec(message).expect("a JSON value serialises");
        self.writer
            .write_to_known_channel(
                &mcap::records::MessageHeader {
                    channel_id: channel,
                    sequence: *count as u32,
                    log_time: nanos,
                    publish_time: nanos,
                },
                &data,
            )
            .map_err(mcap_error)?;
        *count += 1;
        Ok(())
    }
}

/// Writes the run `run_dir` as MCAP to `out`, every cycle of the log on every topic that has
/// a value then; returns the messages written per topic.
pub fn write<W: Write + Seek>(run_dir: &RunDir, out: W) -> Result<McapCounts, ReportError> {
    let RunDir {
        schedule,
        log,
        model,
        ..
    } = run_dir;
    let run = Run::new(log, model, schedule)?;
    let writer = mcap::WriteOptions::new()
        .compression(None)
        .profile("")
        .create(out)
        .map_err(mcap_error)?;
    let mut channels = Channels {
        writer,
        schemas: BTreeMap::new(),
        channels: BTreeMap::new(),
        counts: McapCounts::default(),
    };
    for (name, schema) in schemas() {
        let text = serde_json::to_vec(&schema).expect("a JSON value serialises");
        let id = channels
            .writer
            .add_schema(name, "jsonschema", &text)
            .map_err(mcap_error)?;
        channels.schemas.insert(name, id);
    }

    // The 1-dof joints with their columns.
    let joints: Vec<(&str, &[f64], Option<&[f64]>, Option<&[f64]>)> = model
        .joints
        .iter()
        .skip(1)
        .filter(|j| j.nq == 1 && j.nv == 1)
        .map(|j| {
            (
                j.name.as_str(),
                run.q[j.idx_q],
                log.column(&format!("v:{}", j.name)),
                log.column(&format!("tau:{}", j.name)),
            )
        })
        .collect();
    let base = model.joints.iter().skip(1).find(|j| j.nq == 7);
    let errors: Vec<(&str, &[f64])> = log.with_prefix("error:").collect();
    let solve = log.column("solve_us");
    let cycle = log.column("cycle_us");

    let mut data = Data::new(model);
    let mut q = DVector::zeros(model.nq);
    for row in 0..log.rows() {
        let t = run.t[row];
        let stamp =
            json!({ "sec": t.floor() as i64, "nsec": ((t - t.floor()) * 1e9).round() as i64 });
        channels.write(
            "/joint_states",
            "sot.JointState",
            t,
            &json!({
                "timestamp": stamp,
                "name": joints.iter().map(|j| j.0).collect::<Vec<_>>(),
                "position": joints.iter().map(|j| finite(j.1[row])).collect::<Vec<_>>(),
                "velocity": joints.iter().map(|j| j.2.map_or(Value::Null, |c| finite(c[row]))).collect::<Vec<_>>(),
                "effort": joints.iter().map(|j| j.3.map_or(Value::Null, |c| finite(c[row]))).collect::<Vec<_>>(),
            }),
        )?;
        run.configuration(row, &mut q);
        if let Some(base) = base {
            let k = base.idx_q;
            let position = json!({ "x": q[k], "y": q[k + 1], "z": q[k + 2] });
            let orientation = json!({ "x": q[k + 3], "y": q[k + 4], "z": q[k + 5], "w": q[k + 6] });
            channels.write(
                "/base_pose",
                "foxglove.PoseInFrame",
                t,
                &json!({
                    "timestamp": stamp,
                    "frame_id": "world",
                    "pose": { "position": position, "orientation": orientation },
                }),
            )?;
            channels.write(
                "/tf",
                "foxglove.FrameTransform",
                t,
                &json!({
                    "timestamp": stamp,
                    "parent_frame_id": "world",
                    "child_frame_id": "base",
                    "translation": position,
                    "rotation": orientation,
                }),
            )?;
        }

        // Contact wrenches: the sum of the contact points' forces, and their moments about the
        // contact frame's origin, in the world frame.
        forward_kinematics_positions(model, &mut data, &q);
        let mut point = 0;
        for contact in &schedule.phases[run.phase[row]].contacts {
            let X_WF = frame_placement(model, &data, FrameId(contact.frame.index as usize));
            let origin = X_WF.translation;
            let mut force = Vector3::zeros();
            let mut torque = Vector3::zeros();
            for corner in contact_corners(&contact.shape) {
                if let Some(columns) = run.forces.get(point) {
                    let f = Vector3::new(columns[0][row], columns[1][row], columns[2][row]);
                    if f.iter().all(|x| x.is_finite()) {
                        force += f;
                        torque += (X_WF.act_point(&corner) - origin).cross(&f);
                    }
                }
                point += 1;
            }
            channels.write(
                &format!("/contacts/{}", contact.name),
                "sot.ContactWrench",
                t,
                &json!({
                    "timestamp": stamp,
                    "contact": contact.name,
                    "frame_id": "world",
                    "point": xyz(&origin),
                    "force": xyz(&force),
                    "torque": xyz(&torque),
                }),
            )?;
        }

        let com = Vector3::new(run.com[0][row], run.com[1][row], run.com[2][row]);
        if com.iter().all(|x| x.is_finite()) {
            channels.write("/com", "foxglove.Point3", t, &xyz(&com))?;
        }
        let (zx, zy) = (run.zmp[0][row], run.zmp[1][row]);
        if zx.is_finite() && zy.is_finite() {
            channels.write(
                "/zmp",
                "foxglove.Point3",
                t,
                &json!({ "x": zx, "y": zy, "z": 0.0 }),
            )?;
        }
        let mut task_errors = Map::new();
        task_errors.insert("timestamp".into(), stamp.clone());
        for (name, column) in &errors {
            if column[row].is_finite() {
                task_errors.insert(name.to_string(), json!(column[row]));
            }
        }
        channels.write(
            "/task_errors",
            "sot.TaskErrors",
            t,
            &Value::Object(task_errors),
        )?;
        channels.write(
            "/solver",
            "sot.Timing",
            t,
            &json!({
                "timestamp": stamp,
                "solve_us": solve.map_or(Value::Null, |c| finite(c[row])),
                "cycle_us": cycle.map_or(Value::Null, |c| finite(c[row])),
            }),
        )?;
    }
    channels.writer.finish().map_err(mcap_error)?;
    Ok(channels.counts)
}
