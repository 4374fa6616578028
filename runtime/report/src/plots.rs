//! The report's plots: the seed paper's figures (ZMP against the support, Fig. 5; desired
//! against performed joints, Fig. 10) and the control engineer's signals, decimated for display
//! by a min/max envelope so that no peak is lost.

use nalgebra::DVector;
use serde::Serialize;
use sot_model::dynamics::{forward_kinematics_positions, frame_placement, Data};
use sot_model::model::{FrameId, Model};
use sot_schedule::{Axis, Feature, Schedule};

use crate::log::Log;
use crate::scene::contact_corners;
use crate::series::{reference_column, tasks, Run, FIXED};

/// Joints shown in the joint and torque plots, at most.
pub const SHOWN_JOINTS: usize = 6;

/// One curve of a plot.
#[derive(Debug, Serialize)]
pub struct Curve {
    /// Its legend.
    pub label: String,
    /// Values at the plot's `x`, `null` where undefined.
    pub values: Vec<Option<f64>>,
    /// Drawn dashed (references, bounds).
    pub dashed: bool,
}

/// One plot: curves over a shared time axis.
#[derive(Debug, Serialize)]
pub struct Plot {
    /// Its title.
    pub title: String,
    /// The unit of the y axis.
    pub unit: String,
    /// Time (s).
    pub x: Vec<f64>,
    /// The curves.
    pub curves: Vec<Curve>,
}

fn round(x: f64) -> Option<f64> {
    x.is_finite().then(|| (x * FIXED).round() / FIXED)
}

/// The envelope decimation: buckets of consecutive rows, each giving two samples (its first and
/// last time) holding each curve's smallest and largest value in time order.
struct Decimation {
    buckets: Vec<(usize, usize)>,
}

impl Decimation {
    fn new(rows: usize, max_points: usize) -> Decimation {
        let size = rows.div_ceil((max_points / 2).max(1)).max(1);
        let buckets = (0..rows)
            .step_by(size)
            .map(|start| (start, (start + size).min(rows)))
            .collect();
        Decimation { buckets }
    }

    fn exact(&self) -> bool {
        self.buckets.iter().all(|(a, b)| b - a == 1)
    }

    fn x(&self, t: &[f64]) -> Vec<f64> {
        if self.exact() {
            return t.iter().map(|&t| round(t).unwrap_or(0.0)).collect();
        }
        self.buckets
            .iter()
            .flat_map(|&(a, b)| [t[a], t[b - 1]])
            .map(|t| round(t).unwrap_or(0.0))
            .collect()
    }

    fn values(&self, y: &[f64]) -> Vec<Option<f64>> {
        if self.exact() {
            return y.iter().map(|&y| round(y)).collect();
        }
        let mut out = Vec::with_capacity(2 * self.buckets.len());
        for &(a, b) in &self.buckets {
            let mut low: Option<(usize, f64)> = None;
            let mut high: Option<(usize, f64)> = None;
            for (k, &v) in y[a..b].iter().enumerate() {
                if !v.is_finite() {
                    continue;
                }
                if low.is_none_or(|(_, l)| v < l) {
                    low = Some((k, v));
                }
                if high.is_none_or(|(_, h)| v > h) {
                    high = Some((k, v));
                }
            }
            match (low, high) {
                (Some((kl, l)), Some((kh, h))) if kl <= kh => out.extend([round(l), round(h)]),
                (Some((_, l)), Some((_, h))) => out.extend([round(h), round(l)]),
                _ => out.extend([None, None]),
            }
        }
        out
    }
}

struct Builder<'a> {
    decimation: Decimation,
    t: &'a [f64],
    plots: Vec<Plot>,
}

impl Builder<'_> {
    fn plot(&mut self, title: &str, unit: &str, curves: Vec<(String, &[f64], bool)>) {
        if curves.is_empty() {
            return;
        }
        self.plots.push(Plot {
            title: title.to_string(),
            unit: unit.to_string(),
            x: self.decimation.x(self.t),
            curves: curves
                .into_iter()
                .map(|(label, values, dashed)| Curve {
                    label,
                    values: self.decimation.values(values),
                    dashed,
                })
                .collect(),
        });
    }
}

/// The support polygon's bounding box per row, `[x_min, x_max, y_min, y_max]` (m), from the
/// soles' corners of the row's phase at the measured configuration.
fn support_bounds(model: &Model, schedule: &Schedule, run: &Run) -> [Vec<f64>; 4] {
    let mut data = Data::new(model);
    let mut q = DVector::zeros(model.nq());
    let mut bounds: [Vec<f64>; 4] = Default::default();
    for row in 0..run.t.len() {
        run.configuration(row, &mut q);
        forward_kinematics_positions(model, &mut data, &q);
        let mut b = [
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        for contact in &schedule.phases[run.phase[row]].contacts {
            let X_WF = frame_placement(model, &data, FrameId(contact.frame.index as usize));
            for corner in contact_corners(&contact.shape) {
                let p = X_WF.act_point(&corner);
                b = [b[0].min(p.x), b[1].max(p.x), b[2].min(p.y), b[3].max(p.y)];
            }
        }
        for (column, value) in bounds.iter_mut().zip(b) {
            column.push(if value.is_finite() { value } else { f64::NAN });
        }
    }
    bounds
}

/// The normal force of each contact (by name) per row: the sum of its points' world `z`.
fn normal_forces(schedule: &Schedule, run: &Run) -> Vec<(String, Vec<f64>)> {
    let mut out: Vec<(String, Vec<f64>)> = Vec::new();
    for (row, &phase) in run.phase.iter().enumerate() {
        let mut point = 0;
        for contact in &schedule.phases[phase].contacts {
            let points = contact_corners(&contact.shape).len();
            let k = match out.iter().position(|(n, _)| *n == contact.name) {
                Some(k) => k,
                None => {
                    out.push((contact.name.clone(), vec![f64::NAN; run.t.len()]));
                    out.len() - 1
                }
            };
            out[k].1[row] = (point..point + points)
                .filter_map(|p| run.forces.get(p))
                .map(|f| f[2][row])
                .filter(|z| z.is_finite())
                .sum();
            point += points;
        }
    }
    out
}

fn spread(values: &[f64]) -> f64 {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    if hi >= lo {
        hi - lo
    } else {
        0.0
    }
}

/// Builds every plot, each with at most about `max_points` samples.
pub fn build(
    model: &Model,
    schedule: &Schedule,
    log: &Log,
    run: &Run,
    max_points: usize,
) -> Vec<Plot> {
    let mut b = Builder {
        decimation: Decimation::new(run.t.len(), max_points),
        t: run.t,
        plots: Vec::new(),
    };
    let bounds = support_bounds(model, schedule, run);
    for (axis, zmp, (lo, hi)) in [
        ("x", run.zmp[0], (&bounds[0], &bounds[1])),
        ("y", run.zmp[1], (&bounds[2], &bounds[3])),
    ] {
        b.plot(
            &format!("ZMP {axis} and the support polygon's bounds (Fig. 5)"),
            "m",
            vec![
                (format!("ZMP {axis}"), zmp, false),
                (format!("support {axis} min"), lo, true),
                (format!("support {axis} max"), hi, true),
            ],
        );
    }

    let all_tasks = tasks(schedule);
    let mut com_curves = Vec::new();
    for (k, axis) in [Axis::X, Axis::Y, Axis::Z].into_iter().enumerate() {
        let name = ["x", "y", "z"][k];
        com_curves.push((format!("CoM {name} measured"), run.com[k], false));
        let reference = all_tasks.iter().find_map(|task| match &task.feature {
            Feature::Com { axes } => reference_column(log, &task.name, axes, axis),
            _ => None,
        });
        if let Some(reference) = reference {
            com_curves.push((format!("CoM {name} reference"), reference, true));
        }
    }
    b.plot("CoM: reference and measured", "m", com_curves);

    b.plot(
        "Task errors ‖e‖",
        "m, rad",
        log.with_prefix("error:")
            .map(|(name, c)| (name.to_string(), c, false))
            .collect(),
    );

    // Desired against performed joints (Fig. 10): the posture references of the joints that
    // move most.
    let mut joints: Vec<(String, &[f64], &[f64])> = Vec::new();
    for task in &all_tasks {
        if let Feature::Posture { joints: refs } = &task.feature {
            for (k, joint) in refs.iter().enumerate() {
                let Some(reference) = log.column(&format!("ref:{}:{k}", task.name)) else {
                    continue;
                };
                let Some(measured) = model
                    .joints()
                    .get(joint.index as usize)
                    .map(|j| run.q[j.idx_q])
                else {
                    continue;
                };
                if !joints.iter().any(|(n, _, _)| *n == joint.name) {
                    joints.push((joint.name.clone(), reference, measured));
                }
            }
        }
    }
    joints.sort_by(|a, b| spread(b.2).total_cmp(&spread(a.2)).then(a.0.cmp(&b.0)));
    joints.truncate(SHOWN_JOINTS);
    b.plot(
        "Joints: desired and performed (Fig. 10)",
        "rad",
        joints
            .iter()
            .flat_map(|(name, reference, measured)| {
                [
                    (format!("{name} desired"), *reference, true),
                    (format!("{name} performed"), *measured, false),
                ]
            })
            .collect(),
    );

    // Torques as a share of their limit, for the joints that come closest to it.
    let mut torques: Vec<(String, Vec<f64>, f64)> = log
        .with_prefix("tau:")
        .filter_map(|(name, c)| {
            let joint = model.joints().iter().find(|j| j.name == name)?;
            let limit = model.effort_limit()[joint.idx_v];
            (limit.is_finite() && limit > 0.0).then(|| {
                let share: Vec<f64> = c.iter().map(|tau| 100.0 * tau / limit).collect();
                let peak = share.iter().fold(0.0f64, |m, s| m.max(s.abs()));
                (name.to_string(), share, peak)
            })
        })
        .collect();
    torques.sort_by(|a, b| b.2.total_cmp(&a.2).then(a.0.cmp(&b.0)));
    torques.truncate(SHOWN_JOINTS);
    let plus = vec![100.0; run.t.len()];
    let minus = vec![-100.0; run.t.len()];
    let mut curves: Vec<(String, &[f64], bool)> = torques
        .iter()
        .map(|(name, share, _)| (name.clone(), share.as_slice(), false))
        .collect();
    if !curves.is_empty() {
        curves.push(("limit".to_string(), &plus, true));
        curves.push(("−limit".to_string(), &minus, true));
    }
    b.plot("Torques against their limits", "% of effort limit", curves);

    let normals = normal_forces(schedule, run);
    b.plot(
        "Contact normal forces (controller)",
        "N",
        normals
            .iter()
            .map(|(name, c)| (name.clone(), c.as_slice(), false))
            .collect(),
    );

    let mut timing = Vec::new();
    if let Some(c) = log.column("solve_us") {
        timing.push(("HQP solve".to_string(), c, false));
    }
    if let Some(c) = log.column("cycle_us") {
        timing.push(("control cycle".to_string(), c, false));
    }
    b.plot("Solve time per cycle", "µs", timing);
    b.plots
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_keeps_every_peak_in_time_order() {
        // 1000 rows into 100 samples: each bucket of 20 rows gives its minimum and maximum.
        let t: Vec<f64> = (0..1000).map(|k| k as f64 * 0.005).collect();
        let mut y = vec![0.0; 1000];
        y[333] = 7.0;
        y[334] = -3.0;
        y[900] = f64::NAN;
        let decimation = Decimation::new(t.len(), 100);
        let x = decimation.x(&t);
        let values = decimation.values(&y);
        assert_eq!(x.len(), 100);
        assert_eq!(values.len(), 100);
        let peak = values
            .iter()
            .position(|v| *v == Some(7.0))
            .expect("the peak is kept");
        assert_eq!(
            values[peak + 1],
            Some(-3.0),
            "the maximum comes first, as in time"
        );
        assert!(values.contains(&Some(-3.0)));
        assert!(x.windows(2).all(|w| w[0] <= w[1]), "time is non-decreasing");
        // Short runs are shown exactly.
        let exact = Decimation::new(10, 100);
        assert_eq!(exact.values(&y[..10]).len(), 10);
    }
}
