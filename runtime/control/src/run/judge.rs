//! Each task judged against its tolerance: its errors in its own measures (mm, deg), the
//! stretches beyond its tolerance, and the episodes worth a person's attention.
//!
//! An **episode** is a contiguous stretch of cycles in which a task is beyond its tolerance or,
//! for a task without a tolerance, gives way to a higher level although its level is not the
//! lowest (the lowest level is expected to give way, and is never reported). Each episode is
//! reported once, with how much and for how long, never once per cycle.

use std::fmt;

use serde::Serialize;

use crate::tasks::Measures;
use sot_schedule::Tolerance;

/// The episodes of one task printed in the text summary; the JSON keeps them all.
pub const PRINTED_EPISODES: usize = 3;

/// One measure's statistics over the cycles the task was active.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeasureStats {
    /// RMS over the active cycles (m or rad).
    pub rms: f64,
    /// Largest value (m or rad).
    pub max: f64,
    /// When the largest value was seen (s).
    pub max_t: f64,
}

/// A stretch of time, `[start, end)` (s).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stretch {
    /// The first cycle's time (s).
    pub start: f64,
    /// The time after the last cycle (s).
    pub end: f64,
}

/// Why an episode is reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum EpisodeKind {
    /// The task was beyond its tolerance.
    BeyondTolerance,
    /// The task, without a tolerance and above the lowest level, gave way to a higher level.
    GaveWay,
}

/// One episode of one task.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Episode {
    /// The task.
    pub task: String,
    /// Why it is reported.
    pub kind: EpisodeKind,
    /// When.
    pub during: Stretch,
    /// Cycles in the episode.
    pub cycles: u64,
    /// The largest distance error in the episode (m), if the feature has the measure.
    pub max_distance: Option<f64>,
    /// The largest angle error in the episode (rad), if the feature has the measure.
    pub max_angle: Option<f64>,
}

/// One task judged against its tolerance (and, without one, described in its measures).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskJudgement {
    /// The task.
    pub name: String,
    /// What the piece promises, if it says.
    pub tolerance: Option<Tolerance>,
    /// The distance error, for a feature that has one.
    pub distance: Option<MeasureStats>,
    /// The angle error, for a feature that has one.
    pub angle: Option<MeasureStats>,
    /// Cycles beyond the tolerance.
    pub cycles_beyond: u64,
    /// Time beyond the tolerance, the cycles times the period (s).
    pub seconds_beyond: f64,
    /// The longest stretch beyond the tolerance.
    pub longest_beyond: Option<Stretch>,
    /// Whether the task stayed within its tolerance; `None` without a tolerance.
    pub within_tolerance: Option<bool>,
}

#[derive(Default, Clone, Copy)]
struct MeasureAccumulator {
    sum_sq: f64,
    max: f64,
    max_t: f64,
    count: u64,
}

impl MeasureAccumulator {
    fn add(&mut self, value: f64, t: f64) {
        if value.is_finite() {
            self.sum_sq += value * value;
            if self.count == 0 || value > self.max {
                self.max = value;
                self.max_t = t;
            }
            self.count += 1;
        }
    }

    fn stats(&self) -> Option<MeasureStats> {
        (self.count > 0).then(|| MeasureStats {
            rms: (self.sum_sq / self.count as f64).sqrt(),
            max: self.max,
            max_t: self.max_t,
        })
    }
}

/// An episode being built.
#[derive(Clone, Copy)]
struct Open {
    kind: EpisodeKind,
    start: f64,
    cycles: u64,
    max_distance: f64,
    max_angle: f64,
}

struct TaskAccumulator {
    distance: MeasureAccumulator,
    angle: MeasureAccumulator,
    cycles_beyond: u64,
    longest_beyond: Option<Stretch>,
    open: Option<Open>,
}

/// An episode that ended, its task by index: the names are joined at the end of the run, so
/// that the cycle never allocates.
struct Closed {
    task: usize,
    kind: EpisodeKind,
    during: Stretch,
    cycles: u64,
    max_distance: Option<f64>,
    max_angle: Option<f64>,
}

/// The per-cycle accumulator of the judgements, on storage reserved for the run: an episode
/// lasts at least a cycle and two of a task are a cycle apart, so a run of `n` cycles has at
/// most `n / 2 + 1` episodes per task; the storage holds that many for all tasks together
/// up to [`RESERVED_EPISODES`], beyond which a pathological run grows it.
pub(super) struct Judge {
    names: Vec<String>,
    tolerances: Vec<Option<Tolerance>>,
    tasks: Vec<TaskAccumulator>,
    episodes: Vec<Closed>,
    period: f64,
}

/// The most episodes reserved before a run: one every other cycle of a five-minute piece at
/// 5 ms, about 4.3 MB.
pub const RESERVED_EPISODES: usize = 60_001;

/// Whether measures are beyond a tolerance.
fn beyond(measures: &Measures, tolerance: &Tolerance) -> bool {
    tolerance.distance.is_some_and(|d| measures.distance > d)
        || tolerance.angle.is_some_and(|a| measures.angle > a)
}

fn finite(value: f64) -> Option<f64> {
    value.is_finite().then_some(value)
}

impl Judge {
    pub(super) fn new(
        names: &[String],
        tolerances: &[Option<Tolerance>],
        period: f64,
        cycles: usize,
    ) -> Judge {
        Judge {
            names: names.to_vec(),
            tolerances: tolerances.to_vec(),
            tasks: names
                .iter()
                .map(|_| TaskAccumulator {
                    distance: MeasureAccumulator::default(),
                    angle: MeasureAccumulator::default(),
                    cycles_beyond: 0,
                    longest_beyond: None,
                    open: None,
                })
                .collect(),
            episodes: Vec::with_capacity((cycles / 2 + 1).min(RESERVED_EPISODES)),
            period,
        }
    }

    /// Adds the cycle at `t`: each task's measures and whether it gave way.
    pub(super) fn cycle(&mut self, t: f64, measures: &[Measures], gave_way: &[bool]) {
        for k in 0..self.tasks.len() {
            let m = measures[k];
            let task = &mut self.tasks[k];
            task.distance.add(m.distance, t);
            task.angle.add(m.angle, t);
            let kind = match &self.tolerances[k] {
                Some(tolerance) if beyond(&m, tolerance) => Some(EpisodeKind::BeyondTolerance),
                Some(_) => None,
                None if gave_way[k] => Some(EpisodeKind::GaveWay),
                None => None,
            };
            if kind == Some(EpisodeKind::BeyondTolerance) {
                task.cycles_beyond += 1;
            }
            match (kind, task.open.as_mut()) {
                (Some(kind), Some(open)) if open.kind == kind => {
                    open.cycles += 1;
                    open.max_distance = open.max_distance.max(m.distance);
                    open.max_angle = open.max_angle.max(m.angle);
                }
                (kind, _) => {
                    self.close(k, t);
                    if let Some(kind) = kind {
                        self.tasks[k].open = Some(Open {
                            kind,
                            start: t,
                            cycles: 1,
                            max_distance: m.distance,
                            max_angle: m.angle,
                        });
                    }
                }
            }
        }
    }

    /// Ends the open episode of task `k`, if any, at `end`.
    fn close(&mut self, k: usize, end: f64) {
        let Some(open) = self.tasks[k].open.take() else {
            return;
        };
        let during = Stretch {
            start: open.start,
            end,
        };
        if open.kind == EpisodeKind::BeyondTolerance {
            let task = &mut self.tasks[k];
            let longer = task
                .longest_beyond
                .is_none_or(|l| during.end - during.start > l.end - l.start + 1e-12);
            if longer {
                task.longest_beyond = Some(during);
            }
        }
        self.episodes.push(Closed {
            task: k,
            kind: open.kind,
            during,
            cycles: open.cycles,
            max_distance: finite(open.max_distance),
            max_angle: finite(open.max_angle),
        });
    }

    /// The judgements and the episodes, ordered by their start; `end` is the run's last time.
    pub(super) fn finish(mut self, end: f64) -> (Vec<TaskJudgement>, Vec<Episode>) {
        for k in 0..self.tasks.len() {
            if let Some(open) = self.tasks[k].open {
                let last = open.start + (open.cycles as f64 - 1.0) * self.period;
                self.close(k, end.max(last + self.period));
            }
        }
        self.episodes
            .sort_by(|a, b| a.during.start.total_cmp(&b.during.start));
        let episodes = self
            .episodes
            .iter()
            .map(|closed| Episode {
                task: self.names[closed.task].clone(),
                kind: closed.kind,
                during: closed.during,
                cycles: closed.cycles,
                max_distance: closed.max_distance,
                max_angle: closed.max_angle,
            })
            .collect();
        let judgements = self
            .names
            .iter()
            .zip(&self.tolerances)
            .zip(&self.tasks)
            .map(|((name, tolerance), task)| TaskJudgement {
                name: name.clone(),
                tolerance: *tolerance,
                distance: task.distance.stats(),
                angle: task.angle.stats(),
                cycles_beyond: task.cycles_beyond,
                seconds_beyond: task.cycles_beyond as f64 * self.period,
                longest_beyond: task.longest_beyond,
                within_tolerance: tolerance.map(|_| task.cycles_beyond == 0),
            })
            .collect();
        (judgements, episodes)
    }
}

/// A distance as a person reads it (mm).
pub fn millimetres(metres: f64) -> String {
    format!("{:.2} mm", metres * 1e3)
}

/// An angle as a person reads it (deg).
pub fn degrees(radians: f64) -> String {
    format!("{:.2} deg", radians.to_degrees())
}

/// The measures given, joined by ", " (`1.00 mm, 0.50 deg`).
fn both(distance: Option<f64>, angle: Option<f64>) -> String {
    let mut parts = Vec::new();
    if let Some(d) = distance {
        parts.push(millimetres(d));
    }
    if let Some(a) = angle {
        parts.push(degrees(a));
    }
    parts.join(", ")
}

impl TaskJudgement {
    /// The RMS errors, in the task's measures (empty for a feature without any).
    pub fn rms_text(&self) -> String {
        both(self.distance.map(|s| s.rms), self.angle.map(|s| s.rms))
    }

    /// The largest errors, in the task's measures.
    pub fn max_text(&self) -> String {
        both(self.distance.map(|s| s.max), self.angle.map(|s| s.max))
    }
}

impl fmt::Display for TaskJudgement {
    /// `RMS 0.03 mm, max 0.09 mm; tolerance 5.00 mm: met` (without the task's name).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "RMS {}, max {}", self.rms_text(), self.max_text())?;
        if let Some(tolerance) = &self.tolerance {
            write!(
                f,
                "; tolerance {}",
                both(tolerance.distance, tolerance.angle)
            )?;
            match self.longest_beyond {
                None => write!(f, ": met")?,
                Some(longest) => write!(
                    f,
                    ": EXCEEDED for {:.3} s, longest from t = {:.3} s to {:.3} s",
                    self.seconds_beyond, longest.start, longest.end
                )?,
            }
        }
        Ok(())
    }
}

impl fmt::Display for Episode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let how_much = both(self.max_distance, self.max_angle);
        let what = match self.kind {
            EpisodeKind::BeyondTolerance => "was beyond its tolerance",
            EpisodeKind::GaveWay => "gave way to a higher level",
        };
        write!(
            f,
            "`{}` {what} for {:.3} s (t = {:.3} s to {:.3} s, {} cycles)",
            self.task,
            self.during.end - self.during.start,
            self.during.start,
            self.during.end,
            self.cycles
        )?;
        if !how_much.is_empty() {
            write!(f, ": error up to {how_much}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const PERIOD: f64 = 0.005;

    fn distance(d: f64) -> Measures {
        Measures {
            distance: d,
            angle: f64::NAN,
        }
    }

    /// A known sequence: two stretches beyond a 1 cm tolerance (3 cycles, then 5 to the end),
    /// and a task without tolerance giving way for 2 cycles.
    #[test]
    fn episodes_are_reported_once_with_the_longest_stretch() {
        let names = ["hand".to_string(), "head".to_string()];
        let tolerances = [
            Some(Tolerance {
                distance: Some(0.01),
                angle: None,
            }),
            None,
        ];
        let mut judge = Judge::new(&names, &tolerances, PERIOD, 100);
        let hand = [
            0.0, 0.02, 0.03, 0.02, 0.0, 0.0, 0.011, 0.012, 0.05, 0.012, 0.011,
        ];
        let head_gave_way = [
            false, false, true, true, false, false, false, false, false, false, false,
        ];
        for (k, (&h, &g)) in hand.iter().zip(&head_gave_way).enumerate() {
            let t = k as f64 * PERIOD;
            judge.cycle(t, &[distance(h), distance(0.001)], &[false, g]);
        }
        let (judged, episodes) = judge.finish(hand.len() as f64 * PERIOD);
        assert_eq!(episodes.len(), 3, "{episodes:?}");
        let hand_episodes: Vec<&Episode> = episodes.iter().filter(|e| e.task == "hand").collect();
        assert_eq!(hand_episodes[0].cycles, 3);
        assert_eq!(hand_episodes[0].max_distance, Some(0.03));
        assert_eq!(hand_episodes[1].cycles, 5);
        let head = episodes.iter().find(|e| e.task == "head").expect("head");
        assert_eq!(head.kind, EpisodeKind::GaveWay);
        assert_eq!(head.cycles, 2);
        assert!((head.during.start - 2.0 * PERIOD).abs() < 1e-12);
        assert!((head.during.end - 4.0 * PERIOD).abs() < 1e-12);
        let hand = &judged[0];
        assert_eq!(hand.cycles_beyond, 8);
        assert_eq!(hand.within_tolerance, Some(false));
        let longest = hand.longest_beyond.expect("a stretch beyond");
        assert!((longest.start - 6.0 * PERIOD).abs() < 1e-12);
        assert!((longest.end - 11.0 * PERIOD).abs() < 1e-12);
        let stats = hand.distance.expect("a distance");
        assert_eq!(stats.max, 0.05);
        assert!((stats.max_t - 8.0 * PERIOD).abs() < 1e-12);
        assert!(hand.angle.is_none());
        assert_eq!(judged[1].within_tolerance, None);
    }

    #[test]
    fn a_placement_is_beyond_when_either_measure_is() {
        let tolerance = Tolerance {
            distance: Some(0.01),
            angle: Some(0.02),
        };
        let m = |distance, angle| Measures { distance, angle };
        assert!(!beyond(&m(0.005, 0.01), &tolerance));
        assert!(beyond(&m(0.02, 0.01), &tolerance));
        assert!(beyond(&m(0.005, 0.03), &tolerance));
        let distance_only = Tolerance {
            distance: Some(0.01),
            angle: None,
        };
        assert!(!beyond(&m(0.005, 3.0), &distance_only));
    }

    #[test]
    fn measures_print_in_millimetres_and_degrees() {
        assert_eq!(millimetres(0.0012), "1.20 mm");
        assert_eq!(degrees(std::f64::consts::PI / 2.0), "90.00 deg");
    }
}
