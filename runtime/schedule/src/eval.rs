//! Reference evaluation over the phases of a schedule, on storage allocated once at load.
//!
//! [`References::new`] compiles every task's generator of every phase. In the control cycle the
//! runtime calls [`References::enter_phase`] when it enters a phase (resolving `initial` values
//! and anchors from the measured state, [`ActivationState`]) and [`References::evaluate`] for
//! each task; neither allocates.

use super::anchor::{selection, ActivationState, CompiledAnchor};
use super::blend::quintic_to_rest;
use super::jet::Jet;
use super::reference::{Generator, KnotValue, TimeExpr};
use super::sampled::{Trajectories, TrajectoryError};
use super::spline::Piecewise;
use super::{Phase, Schedule};

/// A reference value with its first and second time derivatives, one entry per component.
#[derive(Debug, Clone, PartialEq)]
pub struct ReferenceSample {
    /// The value, (dim).
    pub value: Vec<f64>,
    /// The first derivative, (dim).
    pub d1: Vec<f64>,
    /// The second derivative (the feedforward acceleration), (dim).
    pub d2: Vec<f64>,
}

impl ReferenceSample {
    /// A zeroed sample of `dim` components.
    pub fn new(dim: usize) -> ReferenceSample {
        ReferenceSample {
            value: vec![0.0; dim],
            d1: vec![0.0; dim],
            d2: vec![0.0; dim],
        }
    }

    fn set(&mut self, component: usize, jet: Jet) {
        self.value[component] = jet.value;
        self.d1[component] = jet.d1;
        self.d2[component] = jet.d2;
    }
}

/// A generator compiled for evaluation.
#[derive(Debug, Clone)]
enum Compiled {
    /// A constant value, (dim).
    Constant(Vec<f64>),
    /// The instance's resolved initial value, held.
    Initial,
    /// A spline or sampled trajectory; `resolved_knots` are the knots set at activation, with
    /// their anchor and the constant added to it, (dim).
    Piecewise {
        poly: Piecewise,
        resolved_knots: Vec<(usize, CompiledAnchor, Vec<f64>)>,
    },
    /// One time expression per component.
    Expression(Vec<TimeExpr>),
    /// The instance's resolved anchor value plus a generator (never `Initial`, `Anchored` nor
    /// `Offset`).
    Anchored {
        anchor: CompiledAnchor,
        plus: Box<Compiled>,
    },
    /// Another instance of the same phase plus an offset (never `Initial` nor `Offset`).
    Offset { base: usize, offset: Box<Compiled> },
    /// A target plus the decay of the instance's `delta` over `duration` (never `Blend` nor
    /// `Offset` inside).
    Blend {
        duration: f64,
        target: Box<Compiled>,
    },
}

/// One task's reference in one phase.
#[derive(Debug, Clone)]
struct Instance {
    /// The task's level.
    level: usize,
    /// The task's position in its level.
    position: usize,
    /// The absolute time from which local time counts, in seconds.
    since: f64,
    /// Number of components.
    dim: usize,
    /// The compiled generator.
    compiled: Compiled,
    /// The same reference in the previous phase, whose resolved state carries over.
    carry_from: Option<usize>,
    /// For a blend: the same task in the previous phase, whose reference the blend starts from.
    blend_from: Option<usize>,
    /// The feature's value when the reference took effect, (dim).
    initial: Vec<f64>,
    /// The anchor's value when the reference took effect, and work space for anchored knots,
    /// (dim).
    resolved: Vec<f64>,
    /// The index of each component in the full space of a pose, for frame anchors, (dim).
    selection: Vec<usize>,
    /// For a blend: the previous reference minus the target when the blend took effect, value
    /// and two derivatives, (dim).
    delta: Vec<Jet>,
}

/// The compiled references of every phase of a schedule.
#[derive(Debug, Clone)]
pub struct References {
    /// Instances per phase, level-major then in task order.
    phases: Vec<Vec<Instance>>,
    /// The phase entered last.
    entered: Option<usize>,
}

/// The sampled sources of a schedule as `(path, sha256, time_column)`, in order of appearance.
pub fn sampled_sources(schedule: &Schedule) -> Vec<(&str, &str, &str)> {
    fn visit<'a>(generator: &'a Generator, out: &mut Vec<(&'a str, &'a str, &'a str)>) {
        match generator {
            Generator::Sampled {
                path,
                sha256,
                time_column,
                ..
            } => out.push((path, sha256, time_column)),
            Generator::Offset { offset: inner, .. }
            | Generator::Anchored { plus: inner, .. }
            | Generator::Blend { target: inner, .. } => visit(inner, out),
            _ => {}
        }
    }
    let mut out = Vec::new();
    for phase in &schedule.phases {
        for level in &phase.levels {
            for task in &level.tasks {
                visit(&task.reference.generator, &mut out);
            }
        }
    }
    out
}

fn compile(
    generator: &Generator,
    dim: usize,
    phase: &Phase,
    trajectories: &Trajectories,
) -> Result<Compiled, TrajectoryError> {
    Ok(match generator {
        Generator::Constant { value } => Compiled::Constant(value.clone()),
        Generator::Initial => Compiled::Initial,
        Generator::Spline {
            interpolation,
            knots,
        } => {
            let mut values = Vec::with_capacity(knots.len() * dim);
            let mut resolved_knots = Vec::new();
            for (index, knot) in knots.iter().enumerate() {
                match &knot.value {
                    KnotValue::Value(value) => values.extend_from_slice(value),
                    KnotValue::Initial(_) => {
                        resolved_knots.push((index, CompiledAnchor::Initial, vec![0.0; dim]));
                        values.extend(std::iter::repeat_n(0.0, dim));
                    }
                    KnotValue::Anchored(anchored) => {
                        let anchor = CompiledAnchor::new(&anchored.anchor);
                        resolved_knots.push((index, anchor, anchored.plus.clone()));
                        values.extend(std::iter::repeat_n(0.0, dim));
                    }
                }
            }
            let times = knots.iter().map(|knot| knot.t).collect();
            Compiled::Piecewise {
                poly: Piecewise::new(*interpolation, times, values, dim),
                resolved_knots,
            }
        }
        Generator::Sampled {
            path,
            time_column,
            columns,
            interpolation,
            ..
        } => {
            let table = trajectories
                .get(path, time_column)
                .ok_or_else(|| TrajectoryError::NotLoaded { file: path.clone() })?;
            let times = table.column(time_column, path)?.to_vec();
            let mut values = vec![0.0; times.len() * dim];
            for (component, column) in columns.iter().enumerate() {
                for (row, value) in table.column(column, path)?.iter().enumerate() {
                    values[row * dim + component] = *value;
                }
            }
            Compiled::Piecewise {
                poly: Piecewise::new(*interpolation, times, values, dim),
                resolved_knots: Vec::new(),
            }
        }
        Generator::Expression { components } => Compiled::Expression(components.clone()),
        Generator::Blend { duration, target } => Compiled::Blend {
            duration: *duration,
            target: Box::new(compile(target, dim, phase, trajectories)?),
        },
        Generator::Anchored { anchor, plus } => Compiled::Anchored {
            anchor: CompiledAnchor::new(anchor),
            plus: Box::new(compile(plus, dim, phase, trajectories)?),
        },
        Generator::Offset { task, offset } => {
            let base = phase
                .levels
                .iter()
                .flat_map(|level| level.tasks.iter())
                .position(|candidate| &candidate.name == task)
                .unwrap_or(0);
            Compiled::Offset {
                base,
                offset: Box::new(compile(offset, dim, phase, trajectories)?),
            }
        }
    })
}

fn eval_compiled(compiled: &Compiled, instance: &Instance, component: usize, tau: f64) -> Jet {
    match compiled {
        Compiled::Constant(value) => Jet::constant(value[component]),
        Compiled::Initial => Jet::constant(instance.initial[component]),
        Compiled::Piecewise { poly, .. } => poly.eval(component, tau),
        Compiled::Expression(components) => components[component].eval(tau),
        Compiled::Anchored { plus, .. } => {
            Jet::constant(instance.resolved[component])
                + eval_compiled(plus, instance, component, tau)
        }
        // Validation forbids nested offsets; an offset here contributes nothing further.
        Compiled::Offset { offset, .. } => eval_compiled(offset, instance, component, tau),
        Compiled::Blend { duration, target } => {
            eval_compiled(target, instance, component, tau)
                + quintic_to_rest(instance.delta[component], *duration, tau)
        }
    }
}

/// Copies the fitted state of a spline (its resolved knots) from the same reference of the
/// previous phase.
fn copy_state(compiled: &mut Compiled, source: &Compiled) {
    match (compiled, source) {
        (Compiled::Piecewise { poly, .. }, Compiled::Piecewise { poly: from, .. }) => {
            poly.copy_state_from(from);
        }
        (Compiled::Blend { target, .. }, Compiled::Blend { target: from, .. }) => {
            copy_state(target, from);
        }
        _ => {}
    }
}

/// Whether a compiled generator reads the robot's state when it takes effect.
fn needs_state(compiled: &Compiled) -> bool {
    match compiled {
        Compiled::Initial | Compiled::Anchored { .. } | Compiled::Blend { .. } => true,
        Compiled::Piecewise { resolved_knots, .. } => !resolved_knots.is_empty(),
        _ => false,
    }
}

/// Resolves the anchors and `initial` knots of a compiled generator from `initial` (the
/// feature's value) and `state`, with `resolved` as work space.
fn resolve(
    compiled: &mut Compiled,
    selection: &[usize],
    initial: &[f64],
    state: &mut dyn ActivationState,
    resolved: &mut [f64],
) {
    match compiled {
        Compiled::Anchored { anchor, .. } => {
            anchor.resolve(selection, initial, state, resolved);
        }
        Compiled::Piecewise {
            poly,
            resolved_knots,
        } => {
            for (knot, anchor, plus) in resolved_knots.iter() {
                anchor.resolve(selection, initial, state, resolved);
                for (value, delta) in resolved.iter_mut().zip(plus) {
                    *value += delta;
                }
                poly.set_knot(*knot, resolved);
            }
            poly.refit();
        }
        Compiled::Blend { target, .. } => resolve(target, selection, initial, state, resolved),
        _ => {}
    }
}

/// The start of a blend's decay for one component: the previous reference (instance `from` of
/// the previous phase) minus the blend's target, both when the blend takes effect; zero without
/// a previous reference.
fn blend_delta(
    instance: &Instance,
    previous: Option<(&[Instance], usize)>,
    component: usize,
) -> Jet {
    let (Compiled::Blend { target, .. }, Some((instances, from))) = (&instance.compiled, previous)
    else {
        return Jet::default();
    };
    let old = eval_instance(instances, from, component, instance.since);
    let new = eval_compiled(target, instance, component, 0.0);
    old + new.scale(-1.0)
}

fn eval_instance(instances: &[Instance], index: usize, component: usize, t: f64) -> Jet {
    let instance = &instances[index];
    let tau = t - instance.since;
    match &instance.compiled {
        Compiled::Offset { base, offset } if *base != index => {
            eval_instance(instances, *base, component, t)
                + eval_compiled(offset, instance, component, tau)
        }
        compiled => eval_compiled(compiled, instance, component, tau),
    }
}

impl References {
    /// Compiles the references of a validated schedule, with its trajectory files loaded.
    pub fn new(
        schedule: &Schedule,
        trajectories: &Trajectories,
    ) -> Result<References, TrajectoryError> {
        let mut phases: Vec<Vec<Instance>> = Vec::with_capacity(schedule.phases.len());
        for (phase_index, phase) in schedule.phases.iter().enumerate() {
            let mut instances = Vec::new();
            for (level_index, level) in phase.levels.iter().enumerate() {
                for (position, task) in level.tasks.iter().enumerate() {
                    let dim = task.feature.dim(&phase.contacts).unwrap_or(0);
                    // The same task, with the same dimension, in the previous phase, with
                    // `same_reference` when its reference must also be the same.
                    let in_previous = |same_reference: bool| {
                        let previous = phase_index.checked_sub(1)?;
                        schedule.phases[previous]
                            .levels
                            .iter()
                            .flat_map(|level| level.tasks.iter())
                            .position(|other| {
                                other.name == task.name
                                    && (!same_reference || other.reference == task.reference)
                                    && other.feature.dim(&schedule.phases[previous].contacts)
                                        == Some(dim)
                            })
                    };
                    let carry_from =
                        in_previous(true).filter(|_| task.reference.generator.needs_initial());
                    let blend_from = in_previous(false)
                        .filter(|_| matches!(task.reference.generator, Generator::Blend { .. }));
                    instances.push(Instance {
                        level: level_index,
                        position,
                        since: task.reference.since,
                        dim,
                        compiled: compile(&task.reference.generator, dim, phase, trajectories)?,
                        carry_from,
                        blend_from,
                        delta: vec![Jet::default(); dim],
                        initial: vec![0.0; dim],
                        resolved: vec![0.0; dim],
                        selection: selection(&task.feature, dim),
                    });
                }
            }
            phases.push(instances);
        }
        Ok(References {
            phases,
            entered: None,
        })
    }

    /// Number of task instances in `phase`.
    pub fn instance_count(&self, phase: usize) -> usize {
        self.phases[phase].len()
    }

    /// The instance index of the task at `position` in `level` of `phase`.
    pub fn instance_of(&self, phase: usize, level: usize, position: usize) -> Option<usize> {
        self.phases[phase]
            .iter()
            .position(|instance| instance.level == level && instance.position == position)
    }

    /// The `(level, position)` of instance `instance` of `phase`.
    pub fn task_of(&self, phase: usize, instance: usize) -> (usize, usize) {
        let found = &self.phases[phase][instance];
        (found.level, found.position)
    }

    /// The number of components of instance `instance` of `phase`.
    pub fn dim(&self, phase: usize, instance: usize) -> usize {
        self.phases[phase][instance].dim
    }

    /// Enters `phase`: references continuing from the previous phase (entered just before)
    /// keep their state, and every new reference that needs values resolved when it takes
    /// effect (`initial`, anchors) reads them from `state`: the task feature's current value,
    /// and frame placements. Allocates nothing.
    pub fn enter_phase(&mut self, phase: usize, state: &mut dyn ActivationState) {
        let continuing = phase > 0 && self.entered == Some(phase - 1);
        let (before, after) = self.phases.split_at_mut(phase);
        let previous = before.last();
        for (index, instance) in after[0].iter_mut().enumerate() {
            let source = match (continuing, instance.carry_from, previous) {
                (true, Some(from), Some(previous)) => Some(&previous[from]),
                _ => None,
            };
            if let Some(source) = source {
                instance.initial.copy_from_slice(&source.initial);
                instance.resolved.copy_from_slice(&source.resolved);
                instance.delta.copy_from_slice(&source.delta);
                copy_state(&mut instance.compiled, &source.compiled);
                continue;
            }
            if !needs_state(&instance.compiled) {
                continue;
            }
            state.feature_value(index, &mut instance.initial);
            let Instance {
                compiled,
                initial,
                resolved,
                selection,
                ..
            } = instance;
            resolve(compiled, selection, initial, state, resolved);
            let from = match (continuing, instance.blend_from, previous) {
                (true, Some(from), Some(previous)) => Some((previous.as_slice(), from)),
                _ => None,
            };
            for component in 0..instance.dim {
                let delta = blend_delta(instance, from, component);
                instance.delta[component] = delta;
            }
        }
        self.entered = Some(phase);
    }

    /// Evaluates instance `instance` of `phase` at absolute time `t` into `out`, which must have
    /// the instance's dimension. Allocates nothing.
    pub fn evaluate(&self, phase: usize, instance: usize, t: f64, out: &mut ReferenceSample) {
        let instances = &self.phases[phase];
        debug_assert_eq!(out.value.len(), instances[instance].dim);
        for component in 0..instances[instance].dim {
            out.set(component, eval_instance(instances, instance, component, t));
        }
    }
}
