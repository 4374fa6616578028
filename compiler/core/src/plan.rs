//! The phase planner: building phases from lifetimes, the lowering's helper that splits the piece into phases at
//! every boundary, so that the compiler states only when each item lives.

use sot_schedule::contact::Contact;
use sot_schedule::limit::Limit;
use sot_schedule::robot::RobotBase;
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
    pub fn phases(&self, horizon: f64, base: RobotBase) -> Vec<Phase> {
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
        times
            .windows(2)
            .map(|span| {
                let (start, end) = (span[0], span[1]);
                let alive = |from: f64, until: f64| from <= start && end <= until;
                let contacts: Vec<Contact> = self
                    .contacts
                    .iter()
                    .filter(|c| alive(c.from, c.until))
                    .map(|c| c.item.clone())
                    .collect();
                let mut levels = vec![
                    Level {
                        tasks: Vec::new(),
                        limits: Vec::new(),
                        damping: None,
                    };
                    self.levels
                ];
                for damping in self.damping.iter().filter(|d| alive(d.from, d.until)) {
                    if let Some(level) = levels.get_mut(damping.item.0) {
                        level.damping = Some(damping.item.1);
                    }
                }
                for task in self.tasks.iter().filter(|t| alive(t.from, t.until)) {
                    if let Some(level) = levels.get_mut(task.item.0) {
                        level.tasks.push(task.item.1.clone());
                    }
                }
                for limit in self.limits.iter().filter(|l| alive(l.from, l.until)) {
                    if let Some(level) = levels.get_mut(limit.item.0) {
                        level.limits.push(limit.item.1.clone());
                    }
                }
                Phase {
                    start,
                    end,
                    flight: contacts.is_empty() && base == RobotBase::FreeFlyer,
                    contacts,
                    levels,
                }
            })
            .collect()
    }
}
