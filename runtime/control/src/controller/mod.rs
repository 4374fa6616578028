//! The operational-space inverse-dynamics (OSID) controller: one control cycle builds the
//! hierarchical QP of the current phase over `x = (q̈, f)` and returns `τ`, `q̈` and `f`.
//!
//! See `docs/controller.md` for the formulation. Everything is allocated by
//! [`Controller::new`]; [`Controller::step`] allocates nothing and is deterministic.

// Row kernels index the dynamics matrices and the problem rows side by side.
#![allow(clippy::needless_range_loop)]

pub mod contacts;
pub mod diagnostics;
mod error;
pub mod limits;
mod report;
pub mod stack;

use std::time::{Duration, Instant};

use nalgebra::{DVector, Matrix6xX, Vector3};

use crate::tasks::{FeatureOrder, KinematicsNeed, Measures};
use contacts::ContactLoads;
use sot_hqp::{AdaptiveDamping, RowKind, Status};
use sot_model::dynamics::{crba, forward_kinematics, nle, Data};
use sot_model::model::BaseKind;
use sot_model::model::{JointKind, Model};
use sot_model::spatial::Se3;
use sot_schedule::anchor::ActivationState;
use sot_schedule::blend::Activation;
use sot_schedule::eval::References;
use sot_schedule::sampled::Trajectories;
use sot_schedule::timeline::Timeline;
use sot_schedule::{Schedule, Tolerance};

pub use diagnostics::{Blocker, Counters, LevelDiagnostic, LevelStats, RowLabel, RowOwner};
pub use error::ControllerError;
pub use stack::{PhaseStack, StackLevel, TaskSlot};

/// The default HQP damping of the task levels (see [`ControllerOptions::task_damping`]): none.
/// Measured in `docs/controller.md` ("Damping"): a damped level keeps every direction that no
/// row of its own determines at the optimum of the levels above, so the contact forces that no
/// task sets (how the weight is shared between the feet) follow the solver's warm start instead
/// of the least-norm split; undamped, the strict stack passes every scenario. A piece damps the
/// levels that need it (`level reach damping 0.05`).
pub const DEFAULT_TASK_DAMPING: f64 = 0.0;

/// The adaptive damping of the task levels that the piece does not damp (see
/// [`ControllerOptions::adaptive_damping`] and `docs/controller.md`, "Damping"): it switches on
/// when the smallest pivot of a level's rows, projected onto what the levels above leave free,
/// falls under 5 % of the level's largest row norm, and reaches 5 % of that norm at an exact
/// singularity. Away from singularities the levels keep their strict optimum.
pub const DEFAULT_ADAPTIVE_DAMPING: AdaptiveDamping = AdaptiveDamping {
    threshold: 0.005,
    max: 0.01,
};

/// Options of the controller.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ControllerOptions {
    /// A level whose slack norm exceeds this is counted infeasible.
    pub slack_tolerance: f64,
    /// A torque within this fraction of its limit counts as saturated.
    pub saturation_fraction: f64,
    /// The margin (m) kept between the centre of pressure and the edges of a plane contact:
    /// its corner points are moved inwards by this much.
    pub sole_inset: f64,
    /// The HQP damping of a level with tasks whose schedule level leaves it unset
    /// (`hqp::Level::damping`); levels of limits only are not damped.
    pub task_damping: f64,
    /// The damping near singularities of a level with tasks whose schedule level leaves its
    /// damping unset (`hqp::Level::adaptive_damping`); `None` keeps every level strict.
    pub adaptive_damping: Option<AdaptiveDamping>,
}

impl Default for ControllerOptions {
    /// Sole inset 1 cm. Slack tolerance `1e-3` (m/s² or rad/s², scaled by the square root of the
    /// weight), saturation at 99.9 % of the limit. Task damping [`DEFAULT_TASK_DAMPING`].
    fn default() -> Self {
        ControllerOptions {
            slack_tolerance: 1e-3,
            saturation_fraction: 0.999,
            sole_inset: 0.01,
            task_damping: DEFAULT_TASK_DAMPING,
            adaptive_damping: Some(DEFAULT_ADAPTIVE_DAMPING),
        }
    }
}

/// The result of one cycle.
#[derive(Debug, Clone, PartialEq)]
pub struct Output {
    /// The phase of the cycle.
    pub phase: usize,
    /// Torques of the actuated joints, in the order of [`Controller::actuated_v_index`],
    /// (n actuated).
    pub tau: DVector<f64>,
    /// Joint accelerations q̈, (nv).
    pub ddq: DVector<f64>,
    /// World force of each contact point of the phase, (points of the phase, ≤ capacity).
    pub forces: Vec<Vector3<f64>>,
    /// Number of entries of `forces` in use.
    pub point_count: usize,
    /// Whether the solve succeeded (false: the previous torque was held).
    pub solved: bool,
}

/// Wall-clock time of the parts of the last cycle.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CycleTiming {
    /// Kinematics, contacts, mass matrix and non-linear effects.
    pub dynamics: Duration,
    /// Reference evaluation and task kernels.
    pub tasks: Duration,
    /// Filling the problem's rows.
    pub problem: Duration,
    /// The HQP solve.
    pub solve: Duration,
}

/// The OSID controller executing a schedule on a robot model.
#[derive(Debug)]
pub struct Controller {
    model: Model,
    data: Data,
    timeline: Timeline,
    references: References,
    phases: Vec<PhaseStack>,
    entered: Option<usize>,
    period: f64,
    free_flyer: bool,
    actuated_v: Vec<usize>,
    effort: Vec<f64>,
    options: ControllerOptions,
    frame_jacobian: Matrix6xX<f64>,
    zero_nv: DVector<f64>,
    ddq_prev: DVector<f64>,
    /// q̈ of the stack without the tasks ramping out, this cycle, (nv).
    ddq_without: DVector<f64>,
    tau_full: DVector<f64>,
    /// The torques of the last solved cycle, for the torque-rate rows, (nv).
    tau_prev: DVector<f64>,
    /// Whether a cycle was solved yet (`tau_prev` holds its torques).
    has_tau_prev: bool,
    output: Output,
    counters: Counters,
    timing: CycleTiming,
    task_names: Vec<String>,
    task_errors: Vec<f64>,
    task_measures: Vec<Measures>,
    task_tolerances: Vec<Option<Tolerance>>,
    task_gave_way: Vec<bool>,
    /// The contacts' loads of the last cycle, from which releases ramp down.
    contact_loads: ContactLoads,
}

impl Controller {
    /// Builds the controller for a validated schedule whose indices match `model`, with its
    /// trajectory files loaded.
    pub fn new(
        model: Model,
        schedule: &Schedule,
        trajectories: &Trajectories,
        options: ControllerOptions,
    ) -> Result<Controller, ControllerError> {
        let mut model = model;
        schedule.add_derived_frames(&mut model)?;
        if model.base() != schedule.robot.base {
            let name = |base: BaseKind| match base {
                BaseKind::FreeFlyer => "free_flyer",
                BaseKind::Fixed => "fixed",
            };
            return Err(ControllerError::BaseMismatch {
                expected: name(schedule.robot.base),
                found: name(model.base()),
            });
        }
        let references = References::new(schedule, trajectories)?;
        let timeline = Timeline::new(schedule);
        let free_flyer = model.base() == BaseKind::FreeFlyer;
        let mut phases = schedule
            .phases
            .iter()
            .enumerate()
            .map(|(index, phase)| {
                PhaseStack::new(
                    &model,
                    phase,
                    index,
                    &references,
                    free_flyer,
                    options.sole_inset,
                    (options.task_damping, options.adaptive_damping),
                )
            })
            .collect::<Result<Vec<PhaseStack>, _>>()?;
        let actuated_v: Vec<usize> = (1..model.njoints())
            .filter(|&j| {
                model.joints()[j].kind != JointKind::FreeFlyer && model.joints()[j].nv == 1
            })
            .map(|j| model.joints()[j].idx_v)
            .collect();
        let effort = actuated_v
            .iter()
            .map(|&i| model.effort_limit()[i])
            .collect();
        let max_points = phases
            .iter()
            .map(|p| p.contacts.iter().map(|c| c.points.len()).sum::<usize>())
            .max()
            .unwrap_or(0);
        let mut task_names: Vec<String> = Vec::new();
        let mut task_tolerances: Vec<Option<Tolerance>> = Vec::new();
        for phase in &schedule.phases {
            for task in phase.levels.iter().flat_map(|l| &l.tasks) {
                if !task_names.contains(&task.name) {
                    task_names.push(task.name.clone());
                    task_tolerances.push(task.tolerance);
                }
            }
        }
        for slot in phases
            .iter_mut()
            .flat_map(|p| &mut p.levels)
            .flat_map(|l| &mut l.tasks)
        {
            slot.task = task_names
                .iter()
                .position(|n| *n == slot.name)
                .expect("every slot's task is in the schedule's phases");
        }
        let nv = model.nv();
        let contact_loads = ContactLoads::new(phases.iter().map(|p| &p.contacts[..]));
        Ok(Controller {
            data: Data::new(&model),
            timeline,
            references,
            phases,
            entered: None,
            period: schedule.control_period,
            free_flyer,
            effort,
            options,
            frame_jacobian: Matrix6xX::zeros(nv),
            zero_nv: DVector::zeros(nv),
            ddq_prev: DVector::zeros(nv),
            ddq_without: DVector::zeros(nv),
            tau_full: DVector::zeros(nv),
            tau_prev: DVector::zeros(nv),
            has_tau_prev: false,
            output: Output {
                phase: 0,
                tau: DVector::zeros(actuated_v.len()),
                ddq: DVector::zeros(nv),
                forces: vec![Vector3::zeros(); max_points],
                point_count: 0,
                solved: false,
            },
            actuated_v,
            counters: Counters::default(),
            timing: CycleTiming::default(),
            task_errors: vec![f64::NAN; task_names.len()],
            task_measures: vec![Measures::NONE; task_names.len()],
            task_gave_way: vec![false; task_names.len()],
            task_tolerances,
            task_names,
            contact_loads,
            model,
        })
    }

    /// The robot model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The control period (s).
    pub fn period(&self) -> f64 {
        self.period
    }

    /// The velocity index of each actuated joint, in the order of `Output::tau`.
    pub fn actuated_v_index(&self) -> &[usize] {
        &self.actuated_v
    }

    /// The stacks of every phase.
    pub fn phases(&self) -> &[PhaseStack] {
        &self.phases
    }

    /// Whole-run counters.
    pub fn counters(&self) -> &Counters {
        &self.counters
    }

    /// Timing of the last cycle.
    pub fn timing(&self) -> CycleTiming {
        self.timing
    }

    /// The output of the last cycle.
    pub fn output(&self) -> &Output {
        &self.output
    }

    /// Every task name of the schedule, in order of first appearance.
    pub fn task_names(&self) -> &[String] {
        &self.task_names
    }

    /// The error norm `‖e‖` of each task of [`Controller::task_names`] in the last cycle, NaN
    /// when the task was not active.
    pub fn task_errors(&self) -> &[f64] {
        &self.task_errors
    }

    /// The error of each task of [`Controller::task_names`] in the last cycle as a distance and
    /// an angle ([`Measures::NONE`] when the task was not active).
    pub fn task_measures(&self) -> &[Measures] {
        &self.task_measures
    }

    /// The tolerance each task of [`Controller::task_names`] states in the schedule, if any.
    pub fn task_tolerances(&self) -> &[Option<Tolerance>] {
        &self.task_tolerances
    }

    /// Whether each task of [`Controller::task_names`] gave way to a higher level in the last
    /// cycle: it was active, its level was infeasible, and its level was not the lowest level
    /// with active tasks of the phase (the lowest level is expected to give way).
    pub fn task_gave_way(&self) -> &[bool] {
        &self.task_gave_way
    }

    /// The slack norm of each HQP level of the current phase in the last cycle.
    pub fn level_slacks(&self) -> impl Iterator<Item = f64> + '_ {
        let phase = self.entered.unwrap_or(0);
        self.phases[phase].stats.iter().map(|s| s.last_slack)
    }

    /// Runs one control cycle at time `t` (s) for the measured state `(q, v)` and returns the
    /// torques, accelerations and forces. Allocates nothing.
    pub fn step(&mut self, t: f64, q: &DVector<f64>, v: &DVector<f64>) -> &Output {
        let start = Instant::now();
        let phase = self.timeline.phase_at(t);
        if self.entered != Some(phase) {
            self.enter(phase, q, v);
        }
        let Controller {
            model,
            data,
            timeline,
            references,
            phases,
            frame_jacobian,
            zero_nv,
            counters,
            ..
        } = self;
        let stack = &mut phases[phase];

        // Kinematics at (q, v, 0): Jacobians and drifts of the contacts and frame tasks.
        forward_kinematics(model, data, q, v, zero_nv);
        for contact in stack.contacts.iter_mut() {
            contact.update(model, data, &mut stack.force_map);
        }
        let after_kinematics = Instant::now();
        for pass in [KinematicsNeed::Frames, KinematicsNeed::OwnPasses] {
            for level in stack.levels.iter_mut() {
                for limit in level.limits.iter_mut() {
                    counters.singular_features +=
                        limit.evaluate(model, data, (q, v), pass, frame_jacobian);
                }
                for slot in level.tasks.iter_mut() {
                    if !slot.kernel.need().runs_in(pass) {
                        continue;
                    }
                    let activation = timeline.task_activation(phase, slot.instance);
                    slot.activation = activation.factor(t).value;
                    slot.leaving =
                        matches!(activation, Activation::RampOut { .. }) && slot.activation < 1.0;
                    references.evaluate(phase, slot.instance, t, &mut slot.sample);
                    let singular = slot.space.singular_evaluations;
                    slot.kernel.evaluate(
                        model,
                        data,
                        q,
                        v,
                        &slot.sample,
                        frame_jacobian,
                        &mut slot.space,
                    );
                    counters.singular_features += slot.space.singular_evaluations - singular;
                }
            }
        }
        let after_tasks = Instant::now();
        crba(model, data, q);
        nle(model, data, q, v);
        let after_dynamics = Instant::now();

        let leaving = self.phases[phase]
            .levels
            .iter()
            .flat_map(|level| &level.tasks)
            .any(|slot| slot.leaving);
        if leaving {
            // A task ramping out blends towards what the stack does without it: solve once
            // without the leaving tasks and take that q̈ as their `ẍ₀`.
            fill_problem(self, phase, t, q, v, Blend::WithoutLeaving);
            let stack = &mut self.phases[phase];
            let solution = stack.solver.solve(&stack.problem);
            if matches!(solution.status, Status::InvalidInput(_)) {
                self.ddq_without.copy_from(&self.ddq_prev);
            } else {
                for i in 0..self.model.nv() {
                    self.ddq_without[i] = solution.x[i];
                }
            }
        }
        fill_problem(self, phase, t, q, v, Blend::Full);
        let after_fill = Instant::now();
        let stack = &mut self.phases[phase];
        let solution = stack.solver.solve(&stack.problem);
        let solved = !matches!(solution.status, Status::InvalidInput(_));
        match solution.status {
            Status::Optimal => {}
            Status::IterationLimit { .. } => self.counters.iteration_limit += 1,
            Status::InvalidInput(_) => self.counters.invalid_input += 1,
        }
        let nv = self.model.nv();
        if solved {
            for i in 0..nv {
                self.output.ddq[i] = solution.x[i];
            }
            // τ = M q̈ + b − G f (seed paper, eq. 1), read on the actuated rows.
            self.tau_full.gemv(1.0, &self.data.M, &self.output.ddq, 0.0);
            self.tau_full += &self.data.nle;
            let x_f = &solution.x[nv..];
            let f = nalgebra::DVectorView::from_slice(x_f, x_f.len());
            self.tau_full
                .gemv(-1.0, &stack.force_map.columns(0, x_f.len()), &f, 1.0);
            for (k, &iv) in self.actuated_v.iter().enumerate() {
                self.output.tau[k] = self.tau_full[iv];
                if self.tau_full[iv].abs() >= self.options.saturation_fraction * self.effort[k] {
                    self.counters.torque_saturations += 1;
                }
            }
            if self.has_tau_prev {
                for limit in stack.levels.iter().flat_map(|level| &level.limits) {
                    self.counters.torque_rate_violations +=
                        limit.rate_violations(&self.tau_full, &self.tau_prev, self.period);
                }
            }
            self.tau_prev.copy_from(&self.tau_full);
            self.has_tau_prev = true;
            let mut point = 0;
            for contact in &stack.contacts {
                for k in 0..contact.points.len() {
                    self.output.forces[point] = contact.world_force(&solution.x, k);
                    point += 1;
                }
            }
            self.output.point_count = point;
            self.contact_loads
                .record(phase, &stack.contacts, &solution.x);
            self.ddq_prev.copy_from(&self.output.ddq);
            for slot in stack.levels.iter_mut().flat_map(|l| l.tasks.iter_mut()) {
                slot.kernel
                    .record_solution(x_f, &slot.sample.value, &mut slot.space);
            }
        }
        self.output.solved = solved;
        self.output.phase = phase;
        report::record(self, phase, t);
        self.counters.cycles += 1;
        let end = Instant::now();
        self.timing = CycleTiming {
            dynamics: (after_kinematics - start) + (after_dynamics - after_tasks),
            tasks: after_tasks - after_kinematics,
            problem: after_fill - after_dynamics,
            solve: end - after_fill,
        };
        &self.output
    }

    /// Enters `phase`: resolves `initial` references from the measured state.
    fn enter(&mut self, phase: usize, q: &DVector<f64>, v: &DVector<f64>) {
        let Controller {
            model,
            data,
            references,
            phases,
            ..
        } = self;
        let mut measured = Measured {
            model,
            data,
            stack: &phases[phase],
            q,
            v,
        };
        references.enter_phase(phase, &mut measured);
        self.entered = Some(phase);
    }

    /// The end-of-run diagnostics: one line per level of each phase that was infeasible in
    /// some cycle, naming the task, its residual and the rows in conflict.
    pub fn diagnostics(&self) -> Vec<LevelDiagnostic> {
        report::summarise(self)
    }
}

/// Which tasks a fill writes, and what a blending task blends with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Blend {
    /// Every active task; a leaving task blends towards [`Controller::ddq_without`], the others
    /// towards the previous cycle's q̈.
    Full,
    /// The tasks that are not ramping out.
    WithoutLeaving,
}

/// The measured state when a phase is entered, from which references resolve `initial` and
/// their anchors.
struct Measured<'a> {
    model: &'a Model,
    data: &'a mut Data,
    stack: &'a PhaseStack,
    q: &'a DVector<f64>,
    v: &'a DVector<f64>,
}

impl ActivationState for Measured<'_> {
    fn feature_value(&mut self, instance: usize, out: &mut [f64]) {
        let (level, slot) = self.stack.instance_slots[instance];
        self.stack.levels[level].tasks[slot]
            .kernel
            .value(self.model, self.data, self.q, self.v, out);
    }

    fn frame_placement(&mut self, frame: usize) -> Se3 {
        sot_model::dynamics::forward_kinematics_positions(self.model, self.data, self.q);
        sot_model::dynamics::frame_placement(
            self.model,
            self.data,
            sot_model::model::FrameId(frame),
        )
    }
}

/// Fills the HQP problem of `phase` for the cycle at `t`.
fn fill_problem(
    controller: &mut Controller,
    phase: usize,
    t: f64,
    q: &DVector<f64>,
    v: &DVector<f64>,
    blend: Blend,
) {
    let Controller {
        model,
        data,
        timeline,
        phases,
        period,
        free_flyer,
        ddq_prev,
        ddq_without,
        tau_prev,
        has_tau_prev,
        contact_loads,
        ..
    } = controller;
    let nv = model.nv();
    let stack = &mut phases[phase];
    let PhaseStack {
        problem,
        solver,
        contacts,
        levels,
        force_map,
        equality_labels,
        inequality_labels,
        ..
    } = stack;

    let x_prev = &solver.solution().x;

    // Top level: floating-base dynamics rows, contact accelerations, contact forces.
    let top = &mut problem.levels[0];
    let mut row = 0;
    if *free_flyer {
        for i in 0..6 {
            // M_u q̈ − G_u f = −b_u (seed paper, eq. 1, unactuated rows).
            let c = top.equalities.a.row_mut(row);
            for j in 0..nv {
                c[j] = data.M[(i, j)];
            }
            for j in 0..force_map.ncols() {
                c[nv + j] = -force_map[(i, j)];
            }
            top.equalities.b[row] = -data.nle[i];
            equality_labels[0][row] = RowLabel::new(RowOwner::Dynamics, i);
            row += 1;
        }
    }
    for (index, contact) in contacts.iter().enumerate() {
        row = contact.write_motion_rows(top, &mut equality_labels[0], index, row);
    }
    top.equalities.set_rows(row);
    let mut row = 0;
    for (index, contact) in contacts.iter().enumerate() {
        let bounds = contact_loads.bounds(
            phase,
            index,
            timeline.contact_activation(phase, index),
            contact.bounds,
            t,
        );
        row = contact.write_force_rows(top, &mut inequality_labels[0], index, bounds, row);
    }
    top.inequalities.set_rows(row);

    // Schedule levels: limits as inequalities, tasks as weighted equalities.
    for (level_index, level) in levels.iter().enumerate() {
        let Some(h) = level.hqp else {
            continue;
        };
        let hqp = &mut problem.levels[h];
        hqp.damping = level.damping;
        hqp.adaptive_damping = level.adaptive_damping;
        let mut row = 0;
        for (slot, limit) in level.limits.iter().enumerate() {
            row = limit.write_rows(
                hqp,
                &mut inequality_labels[h],
                RowOwner::Limit {
                    level: level_index,
                    slot,
                },
                (q, v, *period),
                (&data.M, &data.nle, force_map),
                has_tau_prev.then_some(&*tau_prev),
                row,
            );
        }
        hqp.inequalities.set_rows(row);
        let mut row = 0;
        for (slot, task) in level.tasks.iter().enumerate() {
            let alpha = task.activation;
            if alpha <= 0.0 || (task.leaving && blend == Blend::WithoutLeaving) {
                continue;
            }
            let before = if task.leaving {
                &*ddq_without
            } else {
                &*ddq_prev
            };
            // The rows keep their weight `√w` through a blend: with a damped level, rows scaled
            // by `√α` would yield to the damping near `α = 0` and lock their row values for the
            // levels below, which jump when the task leaves (docs/controller.md, "Blends").
            let scale = task.weight.sqrt();
            let space = &task.space;
            let nu = rate_saturation(task.gains.kp, task.gains.kv, space);
            for r in 0..space.dim() {
                // ẍ* = ẍ_ref − ν kp e − kv ė (seed paper, section II-A, with the velocity
                // saturation ν of `rate_saturation`); a first-order feature uses ẋ_ref − kp e, a
                // force its reference. Blend: ẍ_d = α ẍ* + (1 − α) ẍ₀ with
                // ẍ₀ = J q̈_prev + J̇ q̇ (+ W f_prev for forces).
                let desired = match space.order {
                    FeatureOrder::Acceleration => {
                        space.feedforward[r]
                            - nu * task.gains.kp * space.error[r]
                            - task.gains.kv * space.error_rate[r]
                    }
                    FeatureOrder::Rate => space.feedforward[r] - task.gains.kp * space.error[r],
                    FeatureOrder::Value => space.feedforward[r],
                };
                let c = hqp.equalities.a.row_mut(row);
                let mut previous = space.drift[r];
                for j in 0..nv {
                    let jij = space.jacobian[(r, j)];
                    c[j] = scale * jij;
                    previous += jij * before[j];
                }
                let forces = space.force_jacobian.ncols();
                for (j, cj) in c[nv..].iter_mut().enumerate() {
                    let wij = if j < forces {
                        space.force_jacobian[(r, j)]
                    } else {
                        0.0
                    };
                    *cj = scale * wij;
                    previous += wij * x_prev.get(nv + j).copied().unwrap_or(0.0);
                }
                let blended = alpha * desired + (1.0 - alpha) * previous;
                hqp.equalities.b[row] = scale * (blended - space.drift[r]);
                equality_labels[h][row] = RowLabel::new(
                    RowOwner::Task {
                        level: level_index,
                        slot,
                    },
                    r,
                );
                row += 1;
            }
        }
        hqp.equalities.set_rows(row);
    }
}

/// The velocity saturation of an acceleration task (Khatib 1987, "A unified approach for motion
/// and force control of robot manipulators: the operational space formulation", section 5):
/// written `ẍ* = ẍ_ref − kv (ė − ν ė_d)` with the desired rate `ė_d = −(kp / kv) e`, the
/// factor `ν = min(1, V / ‖ė_d‖)` keeps the rate the feedback asks for within the feature's
/// [`TaskSpace::rate_bound`] `V`, so a large error (a target that was out of reach) is closed
/// at a bounded rate instead of accelerating the whole body as hard as the error is large.
/// Exactly 1 for features without a bound and for errors within it, so their law is unchanged
/// bit for bit; continuous in `e`.
fn rate_saturation(kp: f64, kv: f64, space: &crate::tasks::TaskSpace) -> f64 {
    if space.order != FeatureOrder::Acceleration || !space.rate_bound.is_finite() || kv <= 0.0 {
        return 1.0;
    }
    let wanted = kp / kv * space.error.norm();
    if wanted > space.rate_bound {
        space.rate_bound / wanted
    } else {
        1.0
    }
}

impl Controller {
    /// The kind of a conflict row, for reports.
    fn row_label(&self, phase: usize, level: usize, kind: RowKind, row: usize) -> RowLabel {
        let stack = &self.phases[phase];
        let labels = match kind {
            RowKind::Equality => &stack.equality_labels[level],
            RowKind::Inequality => &stack.inequality_labels[level],
        };
        labels.get(row).copied().unwrap_or(RowLabel::UNUSED)
    }
}
