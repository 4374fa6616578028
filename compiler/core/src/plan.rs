//! The phase planner: building phases from lifetimes, the lowering's helper that splits the piece into phases at
//! every boundary, so that the compiler states only when each item lives.

use sot_schedule::contact::Contact;
use sot_schedule::limit::Limit;
use sot_schedule::robot::BaseKind;
use sot_schedule::task::Task;
use sot_schedule::{Level, Phase};

/// An item alive over `[from, until)`, in seconds. For an item that ramps out, `until` is the
/// end of its ramp; for one that ramps in, `from` is the start of its ramp.
#[derive(Debug, Clone, PartialEq)]
pub struct Lifetime<T> {
    /// The item.
    pub item: T,
    /// When it appears, in seconds.
    pub from: f64,
    /// When it is gone, in seconds.
    pub until: f64,
}

/// Everything that lives during a piece, with the times at which phases must split besides the
/// lifetimes' ends (the starts and ends of every transition window).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Plan {
    /// The contacts, in the order phases list them.
    pub contacts: Vec<Lifetime<Contact>>,
    /// The tasks with their level, in the order levels list them.
    pub tasks: Vec<Lifetime<(usize, Task)>>,
    /// The limits with their level, in the order levels list them.
    pub limits: Vec<Lifetime<(usize, Limit)>>,
    /// The number of levels of the stack.
    pub levels: usize,
    /// The damping of levels `(level, damping)` while a stack that gives it is current; a
    /// level without one here has the runtime's default.
    pub damping: Vec<Lifetime<(usize, f64)>>,
    /// Further phase boundaries, in seconds: every transition's start and end.
    pub boundaries: Vec<f64>,
}

impl Plan {
    /// The phases of the plan over `[0, horizon]`: one per interval between consecutive
    /// boundaries (0, the horizon, every lifetime's ends and every extra boundary inside the
    /// horizon), each holding the items alive over the whole interval. A free-flyer phase without
    /// contacts is marked as flight; the compiler warns about it before lowering.
    pub fn phases(&self, horizon: f64, base: BaseKind) -> Vec<Phase> {
        self.views(horizon)
            .into_iter()
            .map(|view| view.to_phase(base))
            .collect()
    }

    /// The phases of [`Plan::phases`] with their tasks and limits borrowed from the plan: what
    /// the checks of the phases read, without copying every task into every phase.
    pub fn views(&self, horizon: f64) -> Vec<PhaseView<'_>> {
        let mut times: Vec<f64> = vec![0.0, horizon];
        let ends = |from: f64, until: f64| [from, until];
        times.extend(self.contacts.iter().flat_map(|c| ends(c.from, c.until)));
        times.extend(self.tasks.iter().flat_map(|t| ends(t.from, t.until)));
        times.extend(self.limits.iter().flat_map(|l| ends(l.from, l.until)));
        times.extend(self.damping.iter().flat_map(|d| ends(d.from, d.until)));
        times.extend(self.boundaries.iter().copied());
        times.retain(|time| (0.0..=horizon).contains(time));
        times.sort_by(f64::total_cmp);
        times.dedup();
        let mut views: Vec<PhaseView<'_>> = times
            .windows(2)
            .map(|span| PhaseView {
                start: span[0],
                end: span[1],
                contacts: Vec::new(),
                levels: vec![LevelView::default(); self.levels],
            })
            .collect();
        // The phases alive over `[from, until)`, those with `from <= start` and `end <= until`:
        // each lifetime visits its own phases, not every phase.
        let phases_of = |from: f64, until: f64| {
            if from.is_nan() || until.is_nan() {
                return 0..0;
            }
            let first = times.partition_point(|&time| time < from);
            let last = times
                .partition_point(|&time| time <= until)
                .saturating_sub(1);
            first..last.max(first)
        };
        for contact in &self.contacts {
            for view in &mut views[phases_of(contact.from, contact.until)] {
                view.contacts.push(contact.item.clone());
            }
        }
        for damping in &self.damping {
            for view in &mut views[phases_of(damping.from, damping.until)] {
                if let Some(level) = view.levels.get_mut(damping.item.0) {
                    level.damping = Some(damping.item.1);
                }
            }
        }
        for task in &self.tasks {
            for view in &mut views[phases_of(task.from, task.until)] {
                if let Some(level) = view.levels.get_mut(task.item.0) {
                    level.tasks.push(&task.item.1);
                }
            }
        }
        for limit in &self.limits {
            for view in &mut views[phases_of(limit.from, limit.until)] {
                if let Some(level) = view.levels.get_mut(limit.item.0) {
                    level.limits.push(&limit.item.1);
                }
            }
        }
        views
    }
}

/// A phase of a plan whose tasks and limits are borrowed from it.
#[derive(Debug, Clone, PartialEq)]
pub struct PhaseView<'a> {
    /// When the phase starts, in seconds.
    pub start: f64,
    /// When it ends, in seconds.
    pub end: f64,
    /// The contacts alive over the whole phase (few: copied).
    pub contacts: Vec<Contact>,
    /// The levels, in priority order.
    pub levels: Vec<LevelView<'a>>,
}

/// A level of a [`PhaseView`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LevelView<'a> {
    /// The tasks alive over the whole phase.
    pub tasks: Vec<&'a Task>,
    /// The limits alive over the whole phase.
    pub limits: Vec<&'a Limit>,
    /// The level's damping, when the current stack gives one.
    pub damping: Option<f64>,
}

impl PhaseView<'_> {
    /// The phase of the schedule, its tasks and limits copied. A free-flyer phase without
    /// contacts is a flight.
    pub fn to_phase(&self, base: BaseKind) -> Phase {
        Phase {
            start: self.start,
            end: self.end,
            flight: self.contacts.is_empty() && base == BaseKind::FreeFlyer,
            contacts: self.contacts.clone(),
            levels: self
                .levels
                .iter()
                .map(|level| Level {
                    tasks: level.tasks.iter().map(|&task| task.clone()).collect(),
                    limits: level.limits.iter().map(|&limit| limit.clone()).collect(),
                    damping: level.damping,
                })
                .collect(),
        }
    }
}
