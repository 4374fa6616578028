//! The footprints of a walk judged where the robot's soles actually landed: for each planned
//! touch-down of the schedule (`Schedule::footprints`), the sole frame's pose read from the
//! backend's state in the first cycle after the touch-down, its distance and yaw from the plan,
//! and how far the sole then slipped while it supported the robot (until its next release
//! starts, or the end of the run).
//!
//! With the built-in simulator, and with a robot behind the bridge, the backend's state is the
//! plant's own (the simulator's configuration, the robot's encoders and base estimate), never
//! the controller's belief.

use std::fmt;

use nalgebra::Vector3;
use serde::Serialize;

use sot_model::dynamics::{frame_placement, Data};
use sot_model::model::{FrameId, Model};
use sot_schedule::{Change, Schedule};

use super::judge::{degrees, millimetres};

/// Where and when one foot landed, against its plan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Landing {
    /// The time the sole's pose was read (s): the first cycle after the touch-down.
    pub t: f64,
    /// The sole frame's origin in the world (m).
    pub position: [f64; 3],
    /// The sole frame's yaw about the world's `z` (rad).
    pub yaw: f64,
    /// Horizontal distance from the planned position (m).
    pub error: f64,
    /// Height above the planned position (m, negative below).
    pub height_error: f64,
    /// `|yaw − planned yaw|`, wrapped to `[0, π]` (rad).
    pub yaw_error: f64,
    /// The largest horizontal displacement of the sole from where it landed while it
    /// supported the robot (m).
    pub slip: f64,
    /// The end of that support: the start of the contact's next release, or the end of the
    /// run (s).
    pub support_until: f64,
}

/// One planned footprint and, if the run got there, where the foot landed.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FootprintReport {
    /// The contact the touch-down makes.
    pub contact: String,
    /// The sole frame.
    pub frame: String,
    /// The planned touch-down time (s).
    pub t: f64,
    /// The planned position of the sole frame's origin (m).
    pub planned: [f64; 3],
    /// The planned yaw (rad).
    pub planned_yaw: f64,
    /// Where the foot landed; `None` when the run ended before it.
    pub landed: Option<Landing>,
}

/// Measures the footprints of a run on preallocated storage.
pub(super) struct FootprintTracker {
    reports: Vec<FootprintReport>,
    frames: Vec<Option<FrameId>>,
    /// The first cycle time at which each footprint is read.
    read_at: Vec<f64>,
    /// The cycle times before which each sole still supports (half a period before the end of
    /// its support, for the same reason).
    support_before: Vec<f64>,
    /// The first footprint that may still need a reading or a slip update.
    first_open: usize,
}

impl FootprintTracker {
    /// A tracker for `schedule`'s footprints, read one control `period` after each
    /// touch-down, on `model`'s frames.
    pub(super) fn new(schedule: &Schedule, model: &Model, period: f64) -> FootprintTracker {
        let mut reports = Vec::with_capacity(schedule.footprints.len());
        let mut frames = Vec::with_capacity(schedule.footprints.len());
        let mut read_at = Vec::with_capacity(schedule.footprints.len());
        let mut support_before = Vec::with_capacity(schedule.footprints.len());
        for footprint in &schedule.footprints {
            let index = footprint.frame.index as usize;
            frames.push((index < model.frames().len()).then_some(FrameId(index)));
            // Half a period early, so that rounding of the cycle times never skips a cycle.
            read_at.push(footprint.time + 0.5 * period);
            let support_until = schedule
                .transitions
                .iter()
                .filter(|t| t.start > footprint.time)
                .find(|t| {
                    matches!(&t.change, Change::ReleaseContact { contact } if *contact == footprint.contact)
                })
                .map_or(f64::INFINITY, |t| t.start);
            support_before.push(support_until - 0.5 * period);
            reports.push(FootprintReport {
                contact: footprint.contact.clone(),
                frame: footprint.frame.name.clone(),
                t: footprint.time,
                planned: footprint.position,
                planned_yaw: footprint.yaw,
                landed: None,
            });
            // The landing's storage, filled in the cycle without allocating.
            if let Some(report) = reports.last_mut() {
                report.landed = Some(Landing {
                    t: f64::NAN,
                    position: [f64::NAN; 3],
                    yaw: f64::NAN,
                    error: f64::NAN,
                    height_error: f64::NAN,
                    yaw_error: f64::NAN,
                    slip: 0.0,
                    support_until,
                });
            }
        }
        FootprintTracker {
            reports,
            frames,
            read_at,
            support_before,
            first_open: 0,
        }
    }

    /// The cycle at `t`, with `data` holding the forward kinematics of the backend's
    /// configuration.
    pub(super) fn cycle(&mut self, t: f64, model: &Model, data: &Data) {
        for k in self.first_open..self.reports.len() {
            if t < self.read_at[k] {
                break;
            }
            let Some(frame) = self.frames[k] else {
                continue;
            };
            let report = &mut self.reports[k];
            let Some(landed) = report.landed.as_mut() else {
                continue;
            };
            let pose = frame_placement(model, data, frame);
            let p = pose.translation;
            if landed.t.is_nan() {
                let yaw = pose.rotation[(1, 0)].atan2(pose.rotation[(0, 0)]);
                let planned = Vector3::from(report.planned);
                landed.t = t;
                landed.position = [p.x, p.y, p.z];
                landed.yaw = yaw;
                landed.error = (p - planned).xy().norm();
                landed.height_error = p.z - planned.z;
                landed.yaw_error = wrap(yaw - report.planned_yaw).abs();
            } else if t < self.support_before[k] {
                let from = Vector3::from(landed.position);
                landed.slip = landed.slip.max((p - from).xy().norm());
            }
        }
        // Footprints whose support has ended need no more updates.
        while let Some(report) = self.reports.get(self.first_open) {
            match &report.landed {
                Some(landed) if !landed.t.is_nan() && t >= self.support_before[self.first_open] => {
                    self.first_open += 1
                }
                _ => break,
            }
        }
    }

    /// The reports, with `None` for the footprints the run did not reach; a support still
    /// going on at the end of the run ends at `end`.
    pub(super) fn finish(mut self, end: f64) -> Vec<FootprintReport> {
        for report in &mut self.reports {
            if report.landed.as_ref().is_some_and(|l| l.t.is_nan()) {
                report.landed = None;
            }
            if let Some(landed) = report.landed.as_mut() {
                landed.support_until = landed.support_until.min(end);
            }
        }
        self.reports
    }
}

/// An angle wrapped to `(−π, π]`.
fn wrap(angle: f64) -> f64 {
    let turn = 2.0 * std::f64::consts::PI;
    let wrapped = (angle + std::f64::consts::PI).rem_euclid(turn) - std::f64::consts::PI;
    if wrapped <= -std::f64::consts::PI {
        wrapped + turn
    } else {
        wrapped
    }
}

/// The worst of a run's landed footprints: the largest horizontal error, the largest yaw
/// error, the largest slip, each with its footprint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WorstFootprints<'a> {
    /// How many were planned.
    pub planned: usize,
    /// How many landed.
    pub landed: usize,
    /// The footprint farthest from its plan, and the distance (m).
    pub error: Option<(&'a FootprintReport, f64)>,
    /// The footprint with the largest yaw error, and the error (rad).
    pub yaw_error: Option<(&'a FootprintReport, f64)>,
    /// The footprint whose sole slipped most, and the slip (m).
    pub slip: Option<(&'a FootprintReport, f64)>,
}

/// The worst of `reports`.
pub fn worst(reports: &[FootprintReport]) -> WorstFootprints<'_> {
    let landed = || {
        reports
            .iter()
            .filter_map(|r| r.landed.as_ref().map(|l| (r, l)))
    };
    let max_by = |value: fn(&Landing) -> f64| {
        landed()
            .map(|(r, l)| (r, value(l)))
            .max_by(|a, b| a.1.total_cmp(&b.1))
    };
    WorstFootprints {
        planned: reports.len(),
        landed: landed().count(),
        error: max_by(|l| l.error),
        yaw_error: max_by(|l| l.yaw_error),
        slip: max_by(|l| l.slip),
    }
}

impl fmt::Display for WorstFootprints<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} of {} landed", self.landed, self.planned)?;
        if let (Some((at, error)), Some((_, yaw))) = (self.error, self.yaw_error) {
            write!(
                f,
                "; worst {} from the plan (`{}` at {:.3} s), yaw within {}",
                millimetres(error),
                at.contact,
                at.t,
                degrees(yaw)
            )?;
        }
        if let Some((at, slip)) = self.slip {
            write!(
                f,
                "; slip in support at most {} (`{}` from {:.3} s)",
                millimetres(slip),
                at.contact,
                at.t
            )?;
        }
        Ok(())
    }
}
