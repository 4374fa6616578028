//! Fall detection: the base too low, a body other than a foot on the ground, a foot slipping.
//!
//! Each event is reported once (per body, per foot), with the simulated time it happened. The
//! event list is allocated for its largest possible size up front, so detection never allocates.

use nalgebra::Vector3;

/// What made the robot fall.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FallKind {
    /// The base origin went below the threshold height above the ground.
    BaseLow {
        /// Height of the base above the ground (m).
        height: f64,
    },
    /// A body that is not a foot touched the ground.
    BodyTouch {
        /// Index of the body in [`crate::Simulator::body_names`].
        body: usize,
    },
    /// A foot moved along the ground by more than the threshold while in contact.
    FootSlip {
        /// Index of the foot in [`crate::SimOptions::feet`].
        foot: usize,
        /// Distance slid since touch-down (m).
        distance: f64,
    },
}

/// A fall event with its time.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FallEvent {
    /// Simulated time of the event (s).
    pub t: f64,
    /// What happened.
    pub kind: FallKind,
}

/// Watches the state step by step and records fall events.
#[derive(Debug, Clone)]
pub struct FallDetector {
    /// Base height under which the robot has fallen (m).
    base_height_min: f64,
    /// Slip distance beyond which a foot slips (m).
    slip_max: f64,
    /// Whether the base-low event was reported.
    base_reported: bool,
    /// Whether each body's touch was reported, (nbodies).
    touch_reported: Vec<bool>,
    /// Position of each foot at touch-down while in contact, (nfeet).
    foot_anchor: Vec<Option<Vector3<f64>>>,
    /// Whether each foot's slip was reported, (nfeet).
    slip_reported: Vec<bool>,
    /// The events so far, in time order; capacity 1 + nbodies + nfeet.
    events: Vec<FallEvent>,
}

impl FallDetector {
    /// A detector for `n_bodies` bodies and `n_feet` feet.
    pub fn new(base_height_min: f64, slip_max: f64, n_bodies: usize, n_feet: usize) -> Self {
        Self {
            base_height_min,
            slip_max,
            base_reported: false,
            touch_reported: vec![false; n_bodies],
            foot_anchor: vec![None; n_feet],
            slip_reported: vec![false; n_feet],
            events: Vec::with_capacity(1 + n_bodies + n_feet),
        }
    }

    /// The base height threshold (m).
    pub fn base_height_min(&self) -> f64 {
        self.base_height_min
    }

    /// Checks the base height above the ground.
    pub fn check_base(&mut self, t: f64, height: f64) {
        if !self.base_reported && height < self.base_height_min {
            self.base_reported = true;
            self.events.push(FallEvent {
                t,
                kind: FallKind::BaseLow { height },
            });
        }
    }

    /// Records that `body`, not a foot, touches the ground.
    pub fn body_touches(&mut self, t: f64, body: usize) {
        if !self.touch_reported[body] {
            self.touch_reported[body] = true;
            self.events.push(FallEvent {
                t,
                kind: FallKind::BodyTouch { body },
            });
        }
    }

    /// Checks foot `foot`, at world position `position`, in contact or not; `normal` is the
    /// ground normal, so that only motion along the ground counts as slip.
    pub fn check_foot(
        &mut self,
        t: f64,
        foot: usize,
        in_contact: bool,
        position: Vector3<f64>,
        normal: Vector3<f64>,
    ) {
        if !in_contact {
            self.foot_anchor[foot] = None;
            return;
        }
        let anchor = *self.foot_anchor[foot].get_or_insert(position);
        let d = position - anchor;
        let distance = (d - normal * normal.dot(&d)).norm();
        if !self.slip_reported[foot] && distance > self.slip_max {
            self.slip_reported[foot] = true;
            self.events.push(FallEvent {
                t,
                kind: FallKind::FootSlip { foot, distance },
            });
        }
    }

    /// The events so far, in time order.
    pub fn events(&self) -> &[FallEvent] {
        &self.events
    }

    /// Whether any fall event happened.
    pub fn fallen(&self) -> bool {
        !self.events.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_event_is_reported_once_with_its_time() {
        let mut detector = FallDetector::new(0.3, 0.01, 3, 2);
        detector.check_base(0.0, 0.5);
        assert!(!detector.fallen());
        detector.check_base(1.0, 0.2);
        detector.check_base(1.1, 0.1);
        detector.body_touches(1.2, 2);
        detector.body_touches(1.3, 2);
        assert_eq!(
            detector.events(),
            &[
                FallEvent {
                    t: 1.0,
                    kind: FallKind::BaseLow { height: 0.2 }
                },
                FallEvent {
                    t: 1.2,
                    kind: FallKind::BodyTouch { body: 2 }
                },
            ]
        );
    }

    #[test]
    fn slip_counts_motion_along_the_ground_since_touch_down() {
        let n = Vector3::z();
        let mut detector = FallDetector::new(0.0, 0.01, 1, 1);
        detector.check_foot(0.0, 0, true, Vector3::new(0.0, 0.0, 0.0), n);
        // Sinking or lifting along the normal is not slip.
        detector.check_foot(0.1, 0, true, Vector3::new(0.0, 0.0, 0.5), n);
        detector.check_foot(0.2, 0, true, Vector3::new(0.009, 0.0, 0.0), n);
        assert!(!detector.fallen());
        // A new touch-down re-anchors the foot.
        detector.check_foot(0.3, 0, false, Vector3::zeros(), n);
        detector.check_foot(0.4, 0, true, Vector3::new(1.0, 0.0, 0.0), n);
        detector.check_foot(0.5, 0, true, Vector3::new(1.005, 0.0, 0.0), n);
        assert!(!detector.fallen());
        detector.check_foot(0.6, 0, true, Vector3::new(1.0, 0.02, 0.0), n);
        assert_eq!(detector.events().len(), 1);
        assert_eq!(detector.events()[0].t, 0.6);
        assert!(matches!(
            detector.events()[0].kind,
            FallKind::FootSlip { foot: 0, distance } if (distance - 0.02).abs() < 1e-12
        ));
    }
}
