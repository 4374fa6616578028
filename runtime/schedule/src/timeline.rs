//! The timeline of a validated schedule: which phase holds a time, and how present each task and
//! contact of a phase is (its blend), precomputed so the control cycle only looks them up.

use super::blend::Activation;
use super::transition::Change;
use super::Schedule;

/// Phase lookup and activations of a validated schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    /// Start of each phase, in seconds, (phases).
    starts: Vec<f64>,
    /// Activation of each task instance of each phase, level-major then in task order.
    tasks: Vec<Vec<Activation>>,
    /// Activation of each contact of each phase, in the phase's order.
    contacts: Vec<Vec<Activation>>,
}

impl Timeline {
    /// Builds the timeline of a schedule that passed [`Schedule::validate`].
    pub fn new(schedule: &Schedule) -> Timeline {
        let mut tasks = Vec::with_capacity(schedule.phases.len());
        let mut contacts = Vec::with_capacity(schedule.phases.len());
        for phase in &schedule.phases {
            let covering = schedule.transitions.iter().filter(|transition| {
                transition.duration() > 0.0
                    && transition.start <= phase.start
                    && phase.end <= transition.end
            });
            let covering: Vec<_> = covering.collect();
            let ramp = |rising: bool, start: f64, duration: f64| {
                if rising {
                    Activation::RampIn { start, duration }
                } else {
                    Activation::RampOut { start, duration }
                }
            };
            let mut phase_tasks = Vec::new();
            for (level_index, level) in phase.levels.iter().enumerate() {
                for task in &level.tasks {
                    let activation = covering
                        .iter()
                        .find_map(|transition| {
                            let rising = match &transition.change {
                                Change::InsertTask { task: name, level }
                                    if *level == level_index =>
                                {
                                    (name == &task.name).then_some(true)
                                }
                                Change::RemoveTask { task: name, level }
                                    if *level == level_index =>
                                {
                                    (name == &task.name).then_some(false)
                                }
                                Change::MoveTask {
                                    task: name,
                                    from,
                                    to,
                                } if name == &task.name => {
                                    if *to == level_index {
                                        Some(true)
                                    } else if *from == level_index {
                                        Some(false)
                                    } else {
                                        None
                                    }
                                }
                                _ => None,
                            }?;
                            Some(ramp(rising, transition.start, transition.duration()))
                        })
                        .unwrap_or(Activation::Steady);
                    phase_tasks.push(activation);
                }
            }
            let phase_contacts = phase
                .contacts
                .iter()
                .map(|contact| {
                    covering
                        .iter()
                        .find_map(|transition| match &transition.change {
                            Change::MakeContact { contact: name } if name == &contact.name => {
                                Some(ramp(true, transition.start, transition.duration()))
                            }
                            Change::ReleaseContact { contact: name } if name == &contact.name => {
                                Some(ramp(false, transition.start, transition.duration()))
                            }
                            _ => None,
                        })
                        .unwrap_or(Activation::Steady)
                })
                .collect();
            tasks.push(phase_tasks);
            contacts.push(phase_contacts);
        }
        Timeline {
            starts: schedule.phases.iter().map(|phase| phase.start).collect(),
            tasks,
            contacts,
        }
    }

    /// Number of phases.
    pub fn phase_count(&self) -> usize {
        self.starts.len()
    }

    /// The phase holding time `t`: the last phase starting at or before `t` (the first phase
    /// for negative `t`, the last one at and after the horizon). Allocates nothing.
    pub fn phase_at(&self, t: f64) -> usize {
        self.starts
            .partition_point(|&start| start <= t)
            .saturating_sub(1)
    }

    /// The activation of task instance `instance` (level-major, then task order) of `phase`.
    pub fn task_activation(&self, phase: usize, instance: usize) -> Activation {
        self.tasks[phase][instance]
    }

    /// The activation of contact `contact` (in the phase's order) of `phase`.
    pub fn contact_activation(&self, phase: usize, contact: usize) -> Activation {
        self.contacts[phase][contact]
    }
}
