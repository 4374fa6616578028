//! The end-of-run summary: fall, ZMP margin, task errors, saturations, timing, diagnostics.

use std::fmt;
use std::time::Duration;

use serde::Serialize;

use super::footprints::{self, FootprintReport, FootprintTracker};
use super::judge::{Episode, Judge, TaskJudgement, PRINTED_EPISODES};
use super::start::MAX_SOLE_TILT;
use super::torque_jumps::{JumpTracker, TorqueJump, TransitionJumps};
use crate::controller::Controller;
use crate::tasks::Measures;
use sot_backend::FaultKind;
use sot_model::model::FrameId;

/// How the robot fell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FallReport {
    /// When (s).
    pub t: f64,
    /// What happened.
    pub how: String,
}

/// Error statistics of one task over the cycles it was active.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskSummary {
    /// The task's name.
    pub name: String,
    /// Cycles active.
    pub cycles: u64,
    /// RMS of the error norm.
    pub rms: f64,
    /// Largest error norm.
    pub max: f64,
}

/// The summary of a run, written as JSON and printed for people.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunSummary {
    /// Simulated time run (s).
    pub duration: f64,
    /// Control cycles run.
    pub cycles: u64,
    /// Whether the run was stopped by the user.
    pub interrupted: bool,
    /// Why the backend ended the run early (a robot that stopped obeying or went silent), if it
    /// did; the log and the summary cover the cycles run until then.
    pub stopped_by_backend: Option<String>,
    /// Whether the robot fell.
    pub fell: bool,
    /// The first fall event.
    pub fall: Option<FallReport>,
    /// Smallest signed margin of the measured ZMP to the support polygon (m), over cycles with
    /// a normal force.
    pub min_zmp_margin: Option<f64>,
    /// Per task.
    pub tasks: Vec<TaskSummary>,
    /// Actuated torques at their limit, summed over cycles.
    pub torque_saturations: u64,
    /// Control-cycle time median (µs).
    pub cycle_median_us: f64,
    /// Control-cycle time 99th percentile (µs).
    pub cycle_p99_us: f64,
    /// Control-cycle time maximum (µs).
    pub cycle_max_us: f64,
    /// HQP solve time median (µs).
    pub solve_median_us: f64,
    /// HQP solve time 99th percentile (µs).
    pub solve_p99_us: f64,
    /// HQP solve time maximum (µs).
    pub solve_max_us: f64,
    /// Simulated time over wall-clock time.
    pub real_time_factor: f64,
    /// Cycles past their wall-clock deadline with `--realtime`.
    pub deadline_misses: u64,
    /// Solves that hit the iteration cap.
    pub solver_iteration_limit: u64,
    /// Solves refused as ill-posed.
    pub solver_invalid_input: u64,
    /// Cycles with an infeasible level below the top.
    pub infeasible_cycles: u64,
    /// Cycles with the top level infeasible.
    pub top_infeasible_cycles: u64,
    /// One sentence per infeasible level of each phase, with its counts (in the JSON only: the
    /// text prints the episodes).
    pub diagnostics: Vec<String>,
    /// Backend faults by kind.
    pub faults: Vec<(String, u64)>,
    // The judgement against the piece's tolerances (`judge`), a block of its own.
    /// Each task's errors in its own measures, judged against its tolerance if it states one.
    pub judged: Vec<TaskJudgement>,
    /// Each episode of a task beyond its tolerance, or giving way above the lowest level, in
    /// order of start.
    pub episodes: Vec<Episode>,

    // Torque smoothness: the jumps of the commanded torques between consecutive cycles.
    /// The largest `|Δτ|` between consecutive cycles over the run, with its time and joint.
    pub max_torque_jump: Option<TorqueJump>,
    /// The largest `|Δτ|` around each transition time of the schedule.
    pub transition_torque_jumps: Vec<TransitionJumps>,
    /// Torques that moved faster than a torque-rate limit of their phase allows, summed over
    /// cycles and joints.
    pub torque_rate_violations: u64,
    /// The footprints of the schedule's walks: each planned touch-down, where the sole landed
    /// in the backend's state, and how far it slipped while it supported.
    pub footprints: Vec<FootprintReport>,
    /// The largest tilt of a plane contact's sole from the ground plane in the first cycle's
    /// state, once the start stance has levelled the base (`run::start`): what is left of a
    /// start posture whose soles are not flat.
    pub start_tilt: Option<StartTilt>,
}

/// The residual tilt of the start: the most tilted sole of the first phase's plane contacts.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StartTilt {
    /// The sole's frame.
    pub frame: String,
    /// The angle between its `z` axis and the vertical (rad).
    pub tilt: f64,
    /// The largest tilt a start accepts (rad, [`super::start::MAX_SOLE_TILT`]).
    pub tolerance: f64,
}

pub(super) struct Accumulator {
    names: Vec<String>,
    sum_sq: Vec<f64>,
    max: Vec<f64>,
    count: Vec<u64>,
    min_margin: Option<f64>,
    times: Vec<f64>,
    solves: Vec<f64>,
    pub(super) interrupted: bool,
    pub(super) stopped_by_backend: Option<String>,
    judge: Judge,
    pub(super) jumps: JumpTracker,
    pub(super) footprints: FootprintTracker,
    /// The most tilted sole of the first cycle and its tilt (rad).
    pub(super) start_tilt: Option<(FrameId, f64)>,
}

impl Accumulator {
    pub(super) fn new(
        controller: &Controller,
        cycles: usize,
        jumps: JumpTracker,
        footprints: FootprintTracker,
    ) -> Accumulator {
        let names = controller.task_names();
        Accumulator {
            names: names.to_vec(),
            sum_sq: vec![0.0; names.len()],
            max: vec![0.0; names.len()],
            count: vec![0; names.len()],
            min_margin: None,
            times: Vec::with_capacity(cycles),
            solves: Vec::with_capacity(cycles),
            interrupted: false,
            stopped_by_backend: None,
            judge: Judge::new(
                names,
                controller.task_tolerances(),
                controller.period(),
                cycles,
            ),
            jumps,
            footprints,
            start_tilt: None,
        }
    }

    /// Adds the cycle at `t`: the task errors (norms), their measures, which tasks gave way,
    /// the ZMP margin and the times.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn cycle(
        &mut self,
        t: f64,
        errors: &[f64],
        measures: &[Measures],
        gave_way: &[bool],
        margin: f64,
        time: Duration,
        solve: Duration,
    ) {
        self.judge.cycle(t, measures, gave_way);
        for (k, &e) in errors.iter().enumerate() {
            if e.is_finite() {
                self.sum_sq[k] += e * e;
                self.max[k] = self.max[k].max(e);
                self.count[k] += 1;
            }
        }
        if margin.is_finite() {
            self.min_margin = Some(self.min_margin.map_or(margin, |m| m.min(margin)));
        }
        self.times.push(time.as_secs_f64() * 1e6);
        self.solves.push(solve.as_secs_f64() * 1e6);
    }

    pub(super) fn finish(
        mut self,
        controller: &Controller,
        fall: Option<(f64, String)>,
        duration: f64,
        wall: f64,
        deadline_misses: u64,
        faults: Vec<(String, u64)>,
    ) -> RunSummary {
        self.times.sort_by(f64::total_cmp);
        self.solves.sort_by(f64::total_cmp);
        let of = |values: &[f64], p: f64| {
            if values.is_empty() {
                0.0
            } else {
                values[((values.len() - 1) as f64 * p).round() as usize]
            }
        };
        let quantile = |p: f64| of(&self.times, p);
        let counters = controller.counters();
        let (judged, episodes) = self.judge.finish(duration);
        let (max_torque_jump, transition_torque_jumps) = self.jumps.finish();
        let footprints = self.footprints.finish(duration);
        RunSummary {
            duration,
            cycles: self.times.len() as u64,
            interrupted: self.interrupted,
            stopped_by_backend: self.stopped_by_backend.take(),
            fell: fall.is_some(),
            fall: fall.map(|(t, how)| FallReport { t, how }),
            min_zmp_margin: self.min_margin,
            tasks: self
                .names
                .iter()
                .enumerate()
                .map(|(k, name)| TaskSummary {
                    name: name.clone(),
                    cycles: self.count[k],
                    rms: if self.count[k] > 0 {
                        (self.sum_sq[k] / self.count[k] as f64).sqrt()
                    } else {
                        0.0
                    },
                    max: self.max[k],
                })
                .collect(),
            torque_saturations: counters.torque_saturations,
            cycle_median_us: quantile(0.5),
            cycle_p99_us: quantile(0.99),
            cycle_max_us: quantile(1.0),
            solve_median_us: of(&self.solves, 0.5),
            solve_p99_us: of(&self.solves, 0.99),
            solve_max_us: of(&self.solves, 1.0),
            real_time_factor: if wall > 0.0 { duration / wall } else { 0.0 },
            deadline_misses,
            solver_iteration_limit: counters.iteration_limit,
            solver_invalid_input: counters.invalid_input,
            infeasible_cycles: counters.infeasible_cycles,
            top_infeasible_cycles: counters.top_infeasible_cycles,
            diagnostics: controller
                .diagnostics()
                .into_iter()
                .map(|d| d.message)
                .collect(),
            faults,
            judged,
            episodes,
            max_torque_jump,
            transition_torque_jumps,
            torque_rate_violations: counters.torque_rate_violations,
            footprints,
            start_tilt: self.start_tilt.map(|(frame, tilt)| StartTilt {
                frame: controller.model().frame(frame).name.clone(),
                tilt,
                tolerance: MAX_SOLE_TILT,
            }),
        }
    }
}

impl fmt::Display for RunSummary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "ran {:.3} s ({} cycles){}",
            self.duration,
            self.cycles,
            if self.interrupted {
                ", interrupted"
            } else {
                ""
            }
        )?;
        if let Some(reason) = &self.stopped_by_backend {
            writeln!(f, "stopped by the backend: {reason}")?;
        }
        match &self.fall {
            Some(fall) => writeln!(f, "FELL at {:.3} s: {}", fall.t, fall.how)?,
            None => writeln!(f, "no fall")?,
        }
        if let Some(m) = self.min_zmp_margin {
            writeln!(
                f,
                "min ZMP margin to the support polygon: {:.1} mm",
                m * 1e3
            )?;
        }
        if let Some(start) = &self.start_tilt {
            writeln!(
                f,
                "start: soles level within {:.2} mrad (`{}`; a start beyond {:.0} mrad is refused)",
                start.tilt * 1e3,
                start.frame,
                start.tolerance * 1e3
            )?;
        }
        if !self.footprints.is_empty() {
            writeln!(f, "footprints: {}", footprints::worst(&self.footprints))?;
        }
        for (task, judged) in self.tasks.iter().zip(&self.judged) {
            if judged.distance.is_some() || judged.angle.is_some() {
                writeln!(f, "task `{}`: {judged} ({} cycles)", task.name, task.cycles)?;
            } else {
                // A momentum or a force: no measure a person reads, the norm in SI units.
                writeln!(
                    f,
                    "task `{}`: RMS error {:.3e}, max {:.3e} (SI units, {} cycles)",
                    task.name, task.rms, task.max, task.cycles
                )?;
            }
        }
        writeln!(f, "torque saturations: {}", self.torque_saturations)?;
        self.fmt_torque_jumps(f)?;
        writeln!(
            f,
            "cycle time: median {:.0} µs, p99 {:.0} µs, max {:.0} µs; real-time factor {:.2}",
            self.cycle_median_us, self.cycle_p99_us, self.cycle_max_us, self.real_time_factor
        )?;
        writeln!(
            f,
            "solve time: median {:.0} µs, p99 {:.0} µs, max {:.0} µs",
            self.solve_median_us, self.solve_p99_us, self.solve_max_us
        )?;
        if self.deadline_misses > 0 {
            writeln!(f, "deadline misses: {}", self.deadline_misses)?;
        }
        writeln!(
            f,
            "solver: {} iteration-limit, {} invalid; {} cycles with an infeasible level",
            self.solver_iteration_limit, self.solver_invalid_input, self.infeasible_cycles
        )?;
        for (k, episode) in self.episodes.iter().enumerate() {
            let earlier = self.episodes[..k]
                .iter()
                .filter(|e| e.task == episode.task)
                .count();
            if earlier < PRINTED_EPISODES {
                writeln!(f, "  {episode}")?;
            } else if earlier == PRINTED_EPISODES {
                let more = self.episodes[k..]
                    .iter()
                    .filter(|e| e.task == episode.task)
                    .count();
                writeln!(
                    f,
                    "  `{}`: {more} more episodes (all in summary.json)",
                    episode.task
                )?;
            }
        }
        for (kind, n) in &self.faults {
            let meaning = FaultKind::ALL
                .iter()
                .find(|k| k.name() == kind)
                .map(|k| k.meaning())
                .unwrap_or("counted by the backend");
            writeln!(f, "backend fault `{kind}`: {n} ({meaning})")?;
        }
        Ok(())
    }
}

impl RunSummary {
    /// The torque-smoothness block of the text summary.
    fn fmt_torque_jumps(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.torque_rate_violations > 0 {
            writeln!(f, "torque-rate violations: {}", self.torque_rate_violations)?;
        }
        let Some(jump) = &self.max_torque_jump else {
            return Ok(());
        };
        writeln!(
            f,
            "max |Δτ| between cycles: {:.2} N·m at {:.3} s (`{}`)",
            jump.delta, jump.t, jump.joint
        )?;
        for around in &self.transition_torque_jumps {
            if let Some(jump) = &around.max {
                writeln!(
                    f,
                    "  around {:.3} s ({}): {:.2} N·m at {:.3} s (`{}`)",
                    around.t, around.what, jump.delta, jump.t, jump.joint
                )?;
            }
        }
        Ok(())
    }
}
