//! The run's signals by meaning: the log's columns matched with the schedule's phases, tasks
//! and contacts, and the model's configuration layout.

use nalgebra::DVector;
use sot_model::model::Model;
use sot_schedule::{Axis, Feature, Schedule, Task};

use crate::log::Log;
use crate::ReportError;

/// The resolution of the report's numbers: 1e-4 (0.1 mm, 0.1 mrad, 0.1 mN).
pub const FIXED: f64 = 1e4;

/// The log's columns by meaning.
pub struct Run<'a> {
    /// Time (s), (rows).
    pub t: &'a [f64],
    /// Configuration columns, in the model's q order, (nq).
    pub q: Vec<&'a [f64]>,
    /// Measured ZMP x and y (m).
    pub zmp: [&'a [f64]; 2],
    /// Measured CoM x, y, z (m).
    pub com: [&'a [f64]; 3],
    /// Contact-point forces of the controller in the world, x y z per point (N).
    pub forces: Vec<[&'a [f64]; 3]>,
    /// World targets `x y z` of the CoM, position and placement tasks that select all three.
    pub targets: Vec<[&'a [f64]; 3]>,
    /// Phase index of each row, from the schedule's intervals.
    pub phase: Vec<usize>,
}

/// Every task of the schedule, once, by its first appearance.
pub fn tasks(schedule: &Schedule) -> Vec<&Task> {
    let mut tasks: Vec<&Task> = Vec::new();
    for task in schedule
        .phases
        .iter()
        .flat_map(|p| &p.levels)
        .flat_map(|l| &l.tasks)
    {
        if !tasks.iter().any(|t| t.name == task.name) {
            tasks.push(task);
        }
    }
    tasks
}

/// The reference column of component `axis` of a task with selected `axes`.
pub fn reference_column<'a>(
    log: &'a Log,
    task: &str,
    axes: &[Axis],
    axis: Axis,
) -> Option<&'a [f64]> {
    let k = axes.iter().position(|a| *a == axis)?;
    log.column(&format!("ref:{task}:{k}"))
}

impl<'a> Run<'a> {
    /// Matches the log with the model and the schedule; a missing column is an error that
    /// names it.
    pub fn new(log: &'a Log, model: &Model, schedule: &Schedule) -> Result<Run<'a>, ReportError> {
        let need = |name: &str| {
            log.column(name).ok_or_else(|| ReportError::MissingColumn {
                column: name.to_string(),
            })
        };
        let q: Vec<&[f64]> = log.with_prefix("q:").map(|(_, c)| c).collect();
        if q.len() != model.nq() {
            return Err(ReportError::ModelMismatch {
                log: q.len(),
                model: model.nq(),
            });
        }
        let mut forces = Vec::new();
        for point in 0.. {
            match (
                log.column(&format!("f:{point}:x")),
                log.column(&format!("f:{point}:y")),
                log.column(&format!("f:{point}:z")),
            ) {
                (Some(x), Some(y), Some(z)) => forces.push([x, y, z]),
                _ => break,
            }
        }
        let mut targets = Vec::new();
        for task in tasks(schedule) {
            let axes = match &task.feature {
                Feature::Com { axes }
                | Feature::Position { axes, .. }
                | Feature::Placement { axes, .. } => axes,
                _ => continue,
            };
            let columns = [Axis::X, Axis::Y, Axis::Z]
                .map(|axis| reference_column(log, &task.name, axes, axis));
            if let [Some(x), Some(y), Some(z)] = columns {
                targets.push([x, y, z]);
            }
        }
        let t = need("t")?;
        let phase = t
            .iter()
            .map(|&t| {
                schedule
                    .phases
                    .iter()
                    .position(|p| t < p.end)
                    .unwrap_or(schedule.phases.len().saturating_sub(1))
            })
            .collect();
        Ok(Run {
            t,
            q,
            zmp: [need("zmp:x")?, need("zmp:y")?],
            com: [need("com:x")?, need("com:y")?, need("com:z")?],
            forces,
            targets,
            phase,
        })
    }

    /// Writes row `row`'s configuration into `q` (nq).
    pub fn configuration(&self, row: usize, q: &mut DVector<f64>) {
        for (k, column) in self.q.iter().enumerate() {
            q[k] = column[row];
        }
    }
}
