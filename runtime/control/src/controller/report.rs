//! Recording the solver's per-level reports each cycle, and the end-of-run summary.

use sot_hqp::{Bound, RowKind};

use super::diagnostics::{Blocker, LevelDiagnostic, RowLabel, RowOwner};
use super::Controller;
use crate::tasks::Measures;

/// Updates the level counters of `phase` from the last solution, and the task errors.
/// Allocates nothing.
pub(super) fn record(controller: &mut Controller, phase: usize, t: f64) {
    let tolerance = controller.options.slack_tolerance;
    controller.task_errors.fill(f64::NAN);
    controller.task_measures.fill(Measures::NONE);
    controller.task_gave_way.fill(false);
    {
        let stack = &controller.phases[phase];
        for level in &stack.levels {
            for slot in &level.tasks {
                if slot.activation > 0.0 {
                    controller.task_errors[slot.task] = slot.space.error.norm();
                    controller.task_measures[slot.task] = slot.kernel.measures(&slot.space);
                }
            }
        }
    }
    // The lowest HQP level with an active task: it is expected to give way.
    let lowest_with_tasks = {
        let stack = &controller.phases[phase];
        (0..stack.problem.levels.len())
            .filter(|&level| {
                stack.schedule_level_of[level].is_some_and(|schedule_level| {
                    stack.levels[schedule_level]
                        .tasks
                        .iter()
                        .any(|s| s.activation > 0.0)
                })
            })
            .max()
    };
    let mut any_infeasible = false;
    let levels = controller.phases[phase].problem.levels.len();
    for level in 0..levels {
        let stack = &controller.phases[phase];
        let report = &stack.solver.solution().levels[level];
        let slack = report.slack_norm;
        let active = report.active.len();
        let infeasible = slack > tolerance;
        let mut blocker = None;
        if infeasible {
            if let Some(conflict) = report.conflicts.first() {
                let above = &stack.solver.solution().levels[conflict.row.level];
                let bound = match conflict.row.kind {
                    RowKind::Equality => None,
                    RowKind::Inequality => above
                        .active
                        .iter()
                        .find(|a| a.row == conflict.row.row)
                        .map(|a| a.bound),
                };
                blocker = Some(Blocker {
                    level: conflict.row.level,
                    kind: conflict.row.kind,
                    label: controller.row_label(
                        phase,
                        conflict.row.level,
                        conflict.row.kind,
                        conflict.row.row,
                    ),
                    bound,
                    weight: conflict.weight,
                });
            }
        }
        let worst_task = if let Some(schedule_level) = stack.schedule_level_of[level] {
            stack.levels[schedule_level]
                .tasks
                .iter()
                .enumerate()
                .filter(|(_, s)| s.activation > 0.0)
                .map(|(i, s)| (i, task_residual(stack, level, schedule_level, i), s))
                .fold(
                    None,
                    |best: Option<(usize, f64, f64)>, (i, r, s)| match best {
                        Some((_, _, b)) if b >= r => best,
                        _ => Some((i, s.space.error.norm(), r)),
                    },
                )
                .map(|(slot, error, _)| (slot, error))
        } else {
            None
        };
        if infeasible && level > 0 && Some(level) != lowest_with_tasks {
            if let Some(schedule_level) = stack.schedule_level_of[level] {
                for slot in &stack.levels[schedule_level].tasks {
                    if slot.activation > 0.0 {
                        controller.task_gave_way[slot.task] = true;
                    }
                }
            }
        }
        let stats = &mut controller.phases[phase].stats[level];
        stats.cycles += 1;
        stats.last_slack = slack;
        stats.last_active = active;
        stats.max_active = stats.max_active.max(active);
        if infeasible {
            stats.infeasible_cycles += 1;
            if level == 0 {
                controller.counters.top_infeasible_cycles += 1;
            } else {
                any_infeasible = true;
            }
            if slack > stats.max_slack {
                stats.max_slack = slack;
                stats.max_slack_time = t;
                stats.blocker = blocker;
                stats.worst_task = worst_task;
            }
        }
    }
    if any_infeasible {
        controller.counters.infeasible_cycles += 1;
    }
}

/// Describes a row label with names.
fn describe(
    controller: &Controller,
    phase: usize,
    label: RowLabel,
    bound: Option<Bound>,
) -> String {
    let stack = &controller.phases[phase];
    let side = match bound {
        Some(Bound::Lower) => " lower",
        Some(Bound::Upper) => " upper",
        _ => "",
    };
    match label.owner {
        RowOwner::Unused => "an unlabelled row".to_string(),
        RowOwner::Dynamics => format!("the floating-base dynamics row {}", label.component),
        RowOwner::ContactMotion(c) => {
            format!(
                "`{}` contact acceleration row {}",
                stack.contacts[c].name, label.component
            )
        }
        RowOwner::ContactForce(c) => {
            format!(
                "`{}` contact force row {}{side}",
                stack.contacts[c].name, label.component
            )
        }
        RowOwner::Task { level, slot } => {
            let task = &stack.levels[level].tasks[slot];
            format!("`{}` row {}", task.name, label.component)
        }
        RowOwner::Limit { level, slot } => {
            let limit = &stack.levels[level].limits[slot];
            let joint = limit
                .joints
                .get(label.component)
                .map(String::as_str)
                .unwrap_or("?");
            format!("`{}` rows `{joint}`{side}", limit.name)
        }
    }
}

/// One line per infeasible level of each phase.
pub(super) fn summarise(controller: &Controller) -> Vec<LevelDiagnostic> {
    let mut out = Vec::new();
    for (phase, stack) in controller.phases.iter().enumerate() {
        for (level, stats) in stack.stats.iter().enumerate() {
            if stats.infeasible_cycles == 0 {
                continue;
            }
            let subject = match (stats.worst_task, stack.schedule_level_of[level]) {
                // The worst task's error norm when the slack was largest; a zero error (a task
                // on its target whose acceleration gives way) is not worth a number.
                (Some((slot, error)), Some(schedule_level)) if error > 0.0 => {
                    let task = &stack.levels[schedule_level].tasks[slot];
                    format!(
                        "`{}` (level {level}) gives way to a higher level: error norm {error:.3e} (SI units)",
                        task.name
                    )
                }
                (Some((slot, _)), Some(schedule_level)) => {
                    let task = &stack.levels[schedule_level].tasks[slot];
                    format!(
                        "`{}` (level {level}) gives way to a higher level, on its target",
                        task.name
                    )
                }
                _ => format!("level {level} `{}` is infeasible", stack.level_names[level]),
            };
            let cause = match stats.blocker {
                Some(b) => format!(
                    "; blocked by {}",
                    describe(controller, phase, b.label, b.bound)
                ),
                None => "; its own rows conflict".to_string(),
            };
            out.push(LevelDiagnostic {
                phase,
                level,
                name: stack.level_names[level].clone(),
                infeasible_cycles: stats.infeasible_cycles,
                cycles: stats.cycles,
                max_slack: stats.max_slack,
                message: format!(
                    "{subject}{cause} (phase {phase}, {} of {} cycles, max slack {:.3e} at t = {:.3} s)",
                    stats.infeasible_cycles, stats.cycles, stats.max_slack, stats.max_slack_time
                ),
            });
        }
    }
    out
}

/// The residual norm `‖b − A x‖` of the rows of task `slot` of `schedule_level` in HQP level
/// `level` at the last solution: the task's share of the level's slack, in its weighted row
/// units. Allocates nothing.
fn task_residual(
    stack: &super::PhaseStack,
    level: usize,
    schedule_level: usize,
    slot: usize,
) -> f64 {
    let equalities = &stack.problem.levels[level].equalities;
    let x = &stack.solver.solution().x;
    let mut sum = 0.0;
    for row in 0..equalities.rows() {
        let owned = matches!(
            stack.equality_labels[level][row].owner,
            RowOwner::Task { level: l, slot: s } if l == schedule_level && s == slot
        );
        if owned {
            let a = equalities.a.row(row);
            let ax: f64 = a.iter().zip(x.iter()).map(|(a, x)| a * x).sum();
            sum += (equalities.b[row] - ax).powi(2);
        }
    }
    sum.sqrt()
}
