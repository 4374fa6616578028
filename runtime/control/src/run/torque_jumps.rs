//! The largest jumps of the commanded torques between consecutive cycles, overall and around
//! each transition of the schedule.
//!
//! A torque that jumps by tens of N·m from one 5 ms cycle to the next is what breaks a gearbox
//! on hardware, even when the motion looks smooth: the run summary names the worst jump, its
//! time and its joint, and the worst jump in a window around every transition time, named by
//! what happens there, so a jump can be traced to the change that caused it.

use serde::Serialize;

use sot_schedule::transition::Transition;

/// Half-width of the window around a transition's time in which its jumps are counted (s): the
/// blends of the format last a few hundred milliseconds, and a jump caused by a change shows
/// within half a second of its start or its end.
pub const TRANSITION_WINDOW: f64 = 0.5;

/// One jump of a commanded torque between consecutive cycles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TorqueJump {
    /// `|τ(t) − τ(t − period)|` (N·m, or N for a prismatic joint).
    pub delta: f64,
    /// The time of the later cycle (s).
    pub t: f64,
    /// The actuated joint.
    pub joint: String,
}

/// The largest jump within the window around one transition time.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TransitionJumps {
    /// The time at which the changes start (s).
    pub t: f64,
    /// What happens there: the changes starting at `t`, joined by "; ".
    pub what: String,
    /// The window searched, `[t − 0.5 s, end of the longest blend + 0.5 s]`.
    pub window: [f64; 2],
    /// The largest jump in the window, if a cycle ran there.
    pub max: Option<TorqueJump>,
}

/// Accumulates the jumps of a run on preallocated storage.
pub(super) struct JumpTracker {
    joints: Vec<String>,
    previous: Vec<f64>,
    has_previous: bool,
    overall: Option<(f64, f64, usize)>,
    windows: Vec<(f64, String, [f64; 2])>,
    window_max: Vec<Option<(f64, f64, usize)>>,
}

impl JumpTracker {
    /// A tracker for the backend's actuated `joints` and a schedule's `transitions`, grouped by
    /// their start time.
    pub(super) fn new(joints: &[String], transitions: &[Transition]) -> JumpTracker {
        let mut windows: Vec<(f64, String, [f64; 2])> = Vec::new();
        for transition in transitions {
            let what = transition.change.describe();
            let hi = transition.end + TRANSITION_WINDOW;
            match windows
                .iter_mut()
                .find(|(t, _, _)| (*t - transition.start).abs() < 1e-9)
            {
                Some((_, name, window)) => {
                    name.push_str("; ");
                    name.push_str(&what);
                    window[1] = window[1].max(hi);
                }
                None => windows.push((
                    transition.start,
                    what,
                    [transition.start - TRANSITION_WINDOW, hi],
                )),
            }
        }
        windows.sort_by(|a, b| a.0.total_cmp(&b.0));
        JumpTracker {
            joints: joints.to_vec(),
            previous: vec![0.0; joints.len()],
            has_previous: false,
            overall: None,
            window_max: vec![None; windows.len()],
            windows,
        }
    }

    /// Records the torques `tau` commanded at time `t` (no allocation).
    pub(super) fn cycle(&mut self, t: f64, tau: &[f64]) {
        debug_assert_eq!(tau.len(), self.previous.len());
        if self.has_previous {
            for (k, (&now, &before)) in tau.iter().zip(&self.previous).enumerate() {
                let delta = (now - before).abs();
                if !delta.is_finite() {
                    continue;
                }
                if self.overall.is_none_or(|(d, _, _)| delta > d) {
                    self.overall = Some((delta, t, k));
                }
                for (w, (_, _, [lo, hi])) in self.windows.iter().enumerate() {
                    if t >= *lo && t <= *hi && self.window_max[w].is_none_or(|(d, _, _)| delta > d)
                    {
                        self.window_max[w] = Some((delta, t, k));
                    }
                }
            }
        }
        self.previous.copy_from_slice(tau);
        self.has_previous = true;
    }

    /// The overall largest jump, and the largest around each transition time.
    pub(super) fn finish(&self) -> (Option<TorqueJump>, Vec<TransitionJumps>) {
        let jump = |m: Option<(f64, f64, usize)>| {
            m.map(|(delta, t, k)| TorqueJump {
                delta,
                t,
                joint: self.joints[k].clone(),
            })
        };
        let around = self
            .windows
            .iter()
            .zip(&self.window_max)
            .map(|((t, what, window), max)| TransitionJumps {
                t: *t,
                what: what.clone(),
                window: *window,
                max: jump(*max),
            })
            .collect();
        (jump(self.overall), around)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use sot_schedule::transition::Change;

    #[test]
    fn the_largest_jump_is_found_overall_and_in_its_window() {
        let joints = vec!["a".to_string(), "b".to_string()];
        let make = |start: f64, end: f64, contact: &str| Transition {
            start,
            end,
            change: Change::MakeContact {
                contact: contact.to_string(),
            },
        };
        // Two changes at 1 s (grouped, the window reaching 0.5 s past the longer blend) and one at
        // 3 s.
        let transitions = [
            make(1.0, 1.2, "x"),
            make(1.0, 1.0, "y"),
            make(3.0, 3.0, "z"),
        ];
        let mut tracker = JumpTracker::new(&joints, &transitions);
        // Joint `b` jumps by 4 at 1.6 s (inside [0.5, 1.7]), joint `a` by 9 at 2.4 s (outside
        // every window), joint `a` by 2 at 3.2 s.
        let cycles: [(f64, [f64; 2]); 6] = [
            (1.55, [0.0, 1.0]),
            (1.6, [0.5, 5.0]),
            (2.35, [0.5, 5.0]),
            (2.4, [9.5, 5.0]),
            (3.15, [9.5, 5.0]),
            (3.2, [7.5, 5.0]),
        ];
        for (t, tau) in cycles {
            tracker.cycle(t, &tau);
        }
        let (overall, around) = tracker.finish();
        let overall = overall.expect("a jump");
        assert_eq!(
            (overall.delta, overall.t, overall.joint.as_str()),
            (9.0, 2.4, "a")
        );
        assert_eq!(around.len(), 2);
        assert_eq!(around[0].what, "make contact `x`; make contact `y`");
        assert_eq!(around[0].window, [0.5, 1.7]);
        let first = around[0].max.as_ref().expect("a jump near 1 s");
        assert_eq!(
            (first.delta, first.t, first.joint.as_str()),
            (4.0, 1.6, "b")
        );
        let second = around[1].max.as_ref().expect("a jump near 3 s");
        assert_eq!(
            (second.delta, second.t, second.joint.as_str()),
            (2.0, 3.2, "a")
        );
    }
}
