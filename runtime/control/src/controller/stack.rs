//! The preallocated stack of one phase: contacts, levels of tasks and limits, the HQP problem
//! and its solver.

use nalgebra::DMatrix;

use crate::tasks::{KernelError, TaskKernel, TaskSpace};
use sot_hqp::{AdaptiveDamping, LevelCapacity, Problem, Solver};
use sot_model::model::Model;
use sot_schedule::eval::{ReferenceSample, References};
use sot_schedule::task::{Feature, Gains};
use sot_schedule::Phase;

use super::contacts::ContactBlock;
use super::diagnostics::{LevelStats, RowLabel};
use super::error::ControllerError;
use super::limits::LimitBlock;

/// One task of a level, with its kernel and buffers.
#[derive(Debug, Clone)]
pub struct TaskSlot {
    /// The task's name.
    pub name: String,
    /// Its instance index in the phase (for references and activations).
    pub instance: usize,
    /// Its index in the controller's task list (`Controller::task_names`): where its errors and
    /// measures go.
    pub task: usize,
    /// The feature kernel.
    pub kernel: TaskKernel,
    /// The linearised feature.
    pub space: TaskSpace,
    /// The reference sample.
    pub sample: ReferenceSample,
    /// Gains of `ë* = ë_ref − kp e − kv ė`.
    pub gains: Gains,
    /// The weight in the level.
    pub weight: f64,
    /// The activation factor of the last cycle.
    pub activation: f64,
    /// Whether the task is ramping out this cycle (`0 < α < 1`, removal).
    pub leaving: bool,
}

/// One schedule level: weighted tasks (equalities) and limits (inequalities).
#[derive(Debug, Clone)]
pub struct StackLevel {
    /// The tasks.
    pub tasks: Vec<TaskSlot>,
    /// The limits.
    pub limits: Vec<LimitBlock>,
    /// Its HQP level, `None` for a level without rows (left out of the problem).
    pub hqp: Option<usize>,
    /// The HQP damping of the level (`hqp::Level::damping`).
    pub damping: f64,
    /// Its damping near singularities (`hqp::Level::adaptive_damping`).
    pub adaptive_damping: Option<AdaptiveDamping>,
}

/// Everything one phase needs, allocated when the controller is built.
#[derive(Debug)]
pub struct PhaseStack {
    /// The HQP problem: level 0 is the top level, level `k + 1` schedule level `k`.
    pub problem: Problem,
    /// Its solver (warm-started from cycle to cycle within the phase).
    pub solver: Solver,
    /// The active contacts.
    pub contacts: Vec<ContactBlock>,
    /// The schedule levels.
    pub levels: Vec<StackLevel>,
    /// `G`, the generalised force of each force variable: `Σ J_cᵀ w`, (nv × nf).
    pub force_map: DMatrix<f64>,
    /// Labels of the equality rows of each HQP level.
    pub equality_labels: Vec<Vec<RowLabel>>,
    /// Labels of the inequality rows of each HQP level.
    pub inequality_labels: Vec<Vec<RowLabel>>,
    /// Counters of each HQP level.
    pub stats: Vec<LevelStats>,
    /// `(schedule level, slot)` of each task instance.
    pub instance_slots: Vec<(usize, usize)>,
    /// The names of the HQP levels.
    pub level_names: Vec<String>,
    /// The schedule level of each HQP level (`None` for the top level).
    pub schedule_level_of: Vec<Option<usize>>,
}

impl PhaseStack {
    /// Builds the stack of phase `index`.
    pub fn new(
        model: &Model,
        phase: &Phase,
        index: usize,
        references: &References,
        free_flyer: bool,
        sole_inset: f64,
        (task_damping, adaptive): (f64, Option<AdaptiveDamping>),
    ) -> Result<PhaseStack, ControllerError> {
        let nv = model.nv();
        let mut contacts = Vec::with_capacity(phase.contacts.len());
        let mut nf = 0;
        for contact in &phase.contacts {
            if contact.frame.index as usize >= model.frames().len() {
                return Err(ControllerError::BadIndex {
                    item: contact.name.clone(),
                    name: contact.frame.name.clone(),
                });
            }
            let block = ContactBlock::new(contact, nv + nf, nv, sole_inset);
            nf += block.force_dim();
            contacts.push(block);
        }
        let n = nv + nf;
        let top = LevelCapacity {
            equalities: if free_flyer { 6 } else { 0 }
                + contacts.iter().map(|c| c.motion_rows()).sum::<usize>(),
            inequalities: contacts.iter().map(|c| c.force_rows()).sum(),
        };
        let mut capacities = vec![top];
        let mut level_names = vec!["dynamics and contacts".to_string()];
        let mut levels = Vec::with_capacity(phase.levels.len());
        let mut schedule_level_of = vec![None];
        let mut instance_slots = vec![(0, 0); references.instance_count(index)];
        for (level_index, level) in phase.levels.iter().enumerate() {
            let mut tasks = Vec::with_capacity(level.tasks.len());
            for (position, task) in level.tasks.iter().enumerate() {
                let kernel = match &task.feature {
                    Feature::ContactForce { contact } => contacts
                        .iter()
                        .find(|c| &c.name == contact)
                        .map(|c| TaskKernel::contact_force(&c.points, c.plane, c.offset - nv, nf))
                        .ok_or_else(|| KernelError::UnknownContact(contact.clone())),
                    feature => TaskKernel::new(model, feature),
                }
                .map_err(|e| match e {
                    KernelError::Unsupported(kind) => ControllerError::UnsupportedFeature {
                        task: task.name.clone(),
                        kind,
                    },
                    KernelError::BadIndex(name) | KernelError::UnknownContact(name) => {
                        ControllerError::BadIndex {
                            item: task.name.clone(),
                            name,
                        }
                    }
                })?;
                let instance = references
                    .instance_of(index, level_index, position)
                    .expect("every task of a phase has an instance");
                instance_slots[instance] = (level_index, position);
                tasks.push(TaskSlot {
                    name: task.name.clone(),
                    instance,
                    task: usize::MAX,
                    space: kernel.new_space(nv),
                    sample: ReferenceSample::new(kernel.reference_dim()),
                    kernel,
                    gains: task.gains,
                    weight: task.weight,
                    activation: 0.0,
                    leaving: false,
                });
            }
            let limits = level
                .limits
                .iter()
                .map(|limit| LimitBlock::new(model, limit, &contacts, nf))
                .collect::<Result<Vec<_>, _>>()?;
            let capacity = LevelCapacity {
                equalities: tasks.iter().map(|t| t.space.dim()).sum(),
                inequalities: limits.iter().map(|l| l.rows()).sum(),
            };
            if capacity.equalities + capacity.inequalities == 0 {
                levels.push(StackLevel {
                    tasks,
                    limits,
                    hqp: None,
                    damping: 0.0,
                    adaptive_damping: None,
                });
                continue;
            }
            let hqp = capacities.len();
            capacities.push(capacity);
            schedule_level_of.push(Some(level_index));
            let names: Vec<&str> = tasks
                .iter()
                .map(|t| t.name.as_str())
                .chain(limits.iter().map(|l| l.name.as_str()))
                .collect();
            level_names.push(if names.is_empty() {
                format!("level {}", level_index + 1)
            } else {
                names.join(", ")
            });
            // The schedule's damping of the level, else the default for levels with tasks.
            // The piece's damping overrides the adaptive one.
            let (damping, adaptive_damping) = match level.damping {
                Some(damping) => (damping, None),
                None if tasks.is_empty() => (0.0, None),
                None => (task_damping, adaptive),
            };
            levels.push(StackLevel {
                tasks,
                limits,
                hqp: Some(hqp),
                damping,
                adaptive_damping,
            });
        }
        let mut problem = Problem::new(n, &capacities);
        for (level, name) in problem.levels.iter_mut().zip(&level_names) {
            level.name.clone_from(name);
        }
        let solver = Solver::for_problem(&problem);
        Ok(PhaseStack {
            equality_labels: capacities
                .iter()
                .map(|c| vec![RowLabel::UNUSED; c.equalities])
                .collect(),
            inequality_labels: capacities
                .iter()
                .map(|c| vec![RowLabel::UNUSED; c.inequalities])
                .collect(),
            stats: vec![LevelStats::new(); capacities.len()],
            problem,
            solver,
            contacts,
            levels,
            force_map: DMatrix::zeros(nv, nf),
            instance_slots,
            level_names,
            schedule_level_of,
        })
    }

    /// Number of variables: `nv` accelerations then the contact forces.
    pub fn n(&self) -> usize {
        self.problem.n()
    }
}
