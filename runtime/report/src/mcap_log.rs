//! The run as an MCAP file for Foxglove (and Rerun, which imports MCAP): the log's signals on
//! named topics, JSON-encoded with JSON schemas, Foxglove's well-known ones where one fits.
//!
//! Topics (documented for users in `docs/logs.md`):
//! - `/joint_states` (`foxglove.JointStates`): name, position, velocity and (actuated joints)
//!   effort of each 1-dof joint;
//! - `/base_pose` (`foxglove.PoseInFrame`) and `/tf` (`foxglove.FrameTransform`, `world` to
//!   `base`): the free-flyer base, measured;
//! - `/contacts/NAME` (`sot.ContactWrench`): the controller's contact wrench of each contact in
//!   the world frame, about the contact frame's origin, while the contact is active;
//! - `/com` and `/zmp` (`foxglove.Point3`): the measured CoM and ZMP (the ZMP only with a normal
//!   force);
//! - `/task_errors` (`sot.TaskErrors`): each task's error norm, by name, while active;
//! - `/solver` (`sot.Timing`): the HQP solve and control-cycle times;
//! - `/events` (`foxglove.Log`): the start of each phase (info), the diagnostics (warning) and
//!   the fall (error), each at its time.
//!
//! Every message is stamped with the cycle's simulated time, `log_time = publish_time = t` in
//! nanoseconds. The file is written by [`McapWriter`], chunk by chunk.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::Path;

use nalgebra::{DVector, Vector3};
use serde_json::{json, Map, Value};
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_model::model::FrameId;

use crate::mcap_schemas::schemas;
use crate::mcap_writer::McapWriter;
use crate::scene::contact_corners;
use crate::series::Run;
use crate::{time_in, ReportError, RunDir};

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

struct Channels<W: Write> {
    writer: McapWriter<W>,
    /// The channel id of each topic.
    channels: BTreeMap<String, u16>,
    counts: McapCounts,
    /// The message being serialised, reused.
    data: Vec<u8>,
}

fn mcap_error(path: &Path) -> impl Fn(std::io::Error) -> ReportError + '_ {
    move |e| ReportError::Mcap {
        path: path.to_path_buf(),
        problem: e.to_string(),
    }
}

/// The time `t` (s) in nanoseconds, as MCAP stamps it.
fn nanos(t: f64) -> u64 {
    (t * 1e9).round().max(0.0) as u64
}

/// The time `t` (s) as a `{sec, nsec}` timestamp.
fn stamp(t: f64) -> Value {
    let ns = nanos(t);
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

impl<W: Write> Channels<W> {
    fn write(&mut self, topic: &str, t: f64, message: &Value) -> std::io::Result<()> {
        let channel = self.channels[topic];
        self.data.clear();
        serde_json::to_writer(&mut self.data, message).expect("a JSON value serialises");
        self.writer.write_message(channel, nanos(t), &self.data)?;
        match self.counts.topics.get_mut(topic) {
            Some(count) => *count += 1,
            None => {
                self.counts.topics.insert(topic.to_string(), 1);
            }
        }
        Ok(())
    }
}

/// An event of `/events`: a phase's start, a diagnostic or the fall.
struct Event {
    t: f64,
    level: u8,
    name: &'static str,
    message: String,
}

/// The events of the run, in time order: the phases' starts from the schedule, the fall and
/// the diagnostics from `summary.json` (absent when the run ended in an error).
fn events(run_dir: &RunDir) -> Vec<Event> {
    let mut events: Vec<Event> = run_dir
        .schedule
        .phases
        .iter()
        .enumerate()
        .map(|(k, phase)| Event {
            t: phase.start,
            level: 2,
            name: "phase",
            message: if phase.contacts.is_empty() {
                format!("phase {k}: flight")
            } else {
                let names: Vec<&str> = phase.contacts.iter().map(|c| c.name.as_str()).collect();
                format!("phase {k}: {}", names.join(" + "))
            },
        })
        .collect();
    let summary = &run_dir.summary;
    for line in summary["diagnostics"].as_array().into_iter().flatten() {
        let text = line.as_str().unwrap_or("").to_string();
        events.push(Event {
            t: time_in(&text).unwrap_or(0.0),
            level: 3,
            name: "diagnostic",
            message: text,
        });
    }
    if let Some(fall) = summary.get("fall").filter(|f| !f.is_null()) {
        events.push(Event {
            t: fall["t"].as_f64().unwrap_or(0.0),
            level: 4,
            name: "fall",
            message: format!("fell: {}", fall["how"].as_str().unwrap_or("")),
        });
    }
    events.sort_by(|a, b| a.t.total_cmp(&b.t));
    events
}

/// Writes the run `run_dir` as MCAP to the file `path`; see [`write()`].
pub fn write_file(run_dir: &RunDir, path: &Path) -> Result<McapCounts, ReportError> {
    let file = std::fs::File::create(path).map_err(mcap_error(path))?;
    write(run_dir, std::io::BufWriter::new(file), path)
}

/// Writes the run `run_dir` as MCAP to `out`, every cycle of the log on every topic that has
/// a value then; returns the messages written per topic. `path` names `out` in errors.
///
/// A write that fails leaves the chunks written so far: the file reads without its summary.
pub fn write<W: Write>(run_dir: &RunDir, out: W, path: &Path) -> Result<McapCounts, ReportError> {
    let RunDir {
        schedule,
        log,
        model,
        ..
    } = run_dir;
    let run = Run::new(log, model, schedule)?;
    let error = mcap_error(path);
    let mut writer = McapWriter::new(out, "").map_err(&error)?;
    let mut schema_ids = BTreeMap::new();
    for (name, schema) in schemas() {
        let text = serde_json::to_vec(&schema).expect("a JSON value serialises");
        let id = writer
            .add_schema(name, "jsonschema", &text)
            .map_err(&error)?;
        schema_ids.insert(name, id);
    }
    // Every topic is declared before the first message, the contacts of every phase included.
    let mut topics: Vec<(String, &str)> = [
        ("/joint_states", "foxglove.JointStates"),
        ("/base_pose", "foxglove.PoseInFrame"),
        ("/tf", "foxglove.FrameTransform"),
        ("/com", "foxglove.Point3"),
        ("/zmp", "foxglove.Point3"),
        ("/task_errors", "sot.TaskErrors"),
        ("/solver", "sot.Timing"),
        ("/events", "foxglove.Log"),
    ]
    .into_iter()
    .map(|(topic, schema)| (topic.to_string(), schema))
    .collect();
    for contact in schedule.phases.iter().flat_map(|p| &p.contacts) {
        let topic = format!("/contacts/{}", contact.name);
        if !topics.iter().any(|(t, _)| *t == topic) {
            topics.push((topic, "sot.ContactWrench"));
        }
    }
    let mut channels = Channels {
        writer,
        channels: BTreeMap::new(),
        counts: McapCounts::default(),
        data: Vec::new(),
    };
    for (topic, schema) in &topics {
        let id = channels
            .writer
            .add_channel(schema_ids[schema], topic, "json")
            .map_err(&error)?;
        channels.channels.insert(topic.clone(), id);
    }
    write_rows(run_dir, &run, &mut channels).map_err(&error)?;
    channels.writer.finish().map_err(&error)?;
    Ok(channels.counts)
}

/// A 1-dof joint's columns of the log.
struct JointColumns<'a> {
    name: &'a str,
    /// `q:NAME`, (rows).
    position: &'a [f64],
    /// `v:NAME` and `tau:NAME`, when the log has them, (rows).
    velocity: Option<&'a [f64]>,
    effort: Option<&'a [f64]>,
}

/// Writes every cycle of the log, and the events as the cycles reach them.
fn write_rows<W: Write>(
    run_dir: &RunDir,
    run: &Run,
    channels: &mut Channels<W>,
) -> std::io::Result<()> {
    let RunDir {
        schedule,
        log,
        model,
        ..
    } = run_dir;
    let events = events(run_dir);
    let mut next_event = 0;

    // The 1-dof joints with their columns.
    let joints: Vec<JointColumns> = model
        .joints()
        .iter()
        .skip(1)
        .filter(|j| j.nq == 1 && j.nv == 1)
        .map(|j| JointColumns {
            name: j.name.as_str(),
            position: run.q[j.idx_q],
            velocity: log.column(&format!("v:{}", j.name)),
            effort: log.column(&format!("tau:{}", j.name)),
        })
        .collect();
    let base = model.joints().iter().skip(1).find(|j| j.nq == 7);
    let errors: Vec<(&str, &[f64])> = log.with_prefix("error:").collect();
    let solve = log.column("solve_us");
    let cycle = log.column("cycle_us");

    let mut data = Data::new(model);
    let mut q = DVector::zeros(model.nq());
    // Events are written when the first cycle at or past their time is (half a period early,
    // against rounding); those past the last cycle did not happen.
    let half_period = 0.5 * schedule.control_period;
    for row in 0..log.rows() {
        let t = run.t[row];
        while let Some(event) = events.get(next_event).filter(|e| e.t <= t + half_period) {
            channels.write(
                "/events",
                event.t.max(0.0),
                &json!({
                    "timestamp": stamp(event.t.max(0.0)),
                    "level": event.level,
                    "message": event.message,
                    "name": event.name,
                    "file": "",
                    "line": 0,
                }),
            )?;
            next_event += 1;
        }
        let stamp = stamp(t);
        channels.write(
            "/joint_states",
            t,
            &json!({
                "timestamp": stamp,
                "joints": joints.iter().map(|j| {
                    let mut state = serde_json::Map::new();
                    state.insert("name".into(), json!(j.name));
                    // A field Foxglove's schema types as a number is left out when it has none.
                    let fields = [
                        ("position", finite(j.position[row])),
                        ("velocity", j.velocity.map_or(Value::Null, |c| finite(c[row]))),
                        ("effort", j.effort.map_or(Value::Null, |c| finite(c[row]))),
                    ];
                    for (key, value) in fields {
                        if !value.is_null() {
                            state.insert(key.into(), value);
                        }
                    }
                    Value::Object(state)
                }).collect::<Vec<_>>(),
            }),
        )?;
        run.configuration(row, &mut q);
        if let Some(base) = base {
            let k = base.idx_q;
            let position = json!({ "x": q[k], "y": q[k + 1], "z": q[k + 2] });
            let orientation = json!({ "x": q[k + 3], "y": q[k + 4], "z": q[k + 5], "w": q[k + 6] });
            channels.write(
                "/base_pose",
                t,
                &json!({
                    "timestamp": stamp,
                    "frame_id": "world",
                    "pose": { "position": position, "orientation": orientation },
                }),
            )?;
            channels.write(
                "/tf",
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
            channels.write("/com", t, &xyz(&com))?;
        }
        let (zx, zy) = (run.zmp[0][row], run.zmp[1][row]);
        if zx.is_finite() && zy.is_finite() {
            channels.write("/zmp", t, &json!({ "x": zx, "y": zy, "z": 0.0 }))?;
        }
        let mut task_errors = Map::new();
        task_errors.insert("timestamp".into(), stamp.clone());
        for (name, column) in &errors {
            if column[row].is_finite() {
                task_errors.insert(name.to_string(), json!(column[row]));
            }
        }
        channels.write("/task_errors", t, &Value::Object(task_errors))?;
        channels.write(
            "/solver",
            t,
            &json!({
                "timestamp": stamp,
                "solve_us": solve.map_or(Value::Null, |c| finite(c[row])),
                "cycle_us": cycle.map_or(Value::Null, |c| finite(c[row])),
            }),
        )?;
    }
    Ok(())
}
