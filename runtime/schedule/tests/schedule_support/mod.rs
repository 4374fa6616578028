//! Shared helpers of the schedule tests: fixture paths and a seeded generator of valid schedules.

#![allow(dead_code)]

use std::path::PathBuf;

use sot_schedule::jet::Jet;
use sot_schedule::reference::{InitialMarker, RampLaw};
use sot_schedule::robot::content_hash;
use sot_schedule::{
    Anchor, AnchoredKnot, Axis, BaseKind, Change, Contact, ContactShape, Feature, ForceBounds,
    FrameRef, Gains, Generator, Interpolation, JointBounds, JointRef, JointValue, Knot, KnotValue,
    Level, Limit, LimitKind, Phase, Reference, RigidOffset, Robot, Schedule, Task, TimeExpr,
    Tolerance, Transition, SCHEMA_VERSION,
};

/// Frame placements for schedules without frame anchors: the fixtures' references never ask,
/// so any placement asked for is a test failure.
pub fn no_frames(frame: usize) -> sot_model::spatial::Se3 {
    panic!("a reference asked for the placement of frame {frame}, but the test gives none")
}

/// Step of the central finite differences.
pub const FD_STEP: f64 = 1e-5;
/// Tolerance on first derivatives against finite differences, relative to the scale.
pub const FD_TOL_D1: f64 = 1e-4;
/// Tolerance on second derivatives against finite differences, relative to the scale.
pub const FD_TOL_D2: f64 = 1e-3;
/// Tolerance on identities that hold up to rounding.
pub const EXACT_TOL: f64 = 1e-12;

/// Checks `jet_at(t)`'s derivatives against central differences of its value and first
/// derivative.
pub fn check_derivatives(what: &str, t: f64, jet_at: &dyn Fn(f64) -> Jet) {
    let (before, at, after) = (jet_at(t - FD_STEP), jet_at(t), jet_at(t + FD_STEP));
    let d1 = (after.value - before.value) / (2.0 * FD_STEP);
    let d2 = (after.d1 - before.d1) / (2.0 * FD_STEP);
    let scale1 = 1.0 + at.d1.abs();
    let scale2 = 1.0 + at.d2.abs();
    assert!(
        (d1 - at.d1).abs() <= FD_TOL_D1 * scale1,
        "{what} at {t}: d1 {} vs finite difference {d1}",
        at.d1
    );
    assert!(
        (d2 - at.d2).abs() <= FD_TOL_D2 * scale2,
        "{what} at {t}: d2 {} vs finite difference {d2}",
        at.d2
    );
}

/// The directory of the hand-written schedules.
pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../tests/schedule")
}

/// The text of a fixture.
pub fn fixture_text(name: &str) -> String {
    std::fs::read_to_string(fixtures().join(name)).expect("fixture exists")
}

/// A xorshift64* generator: deterministic, seeded, dependency-free.
pub struct Rng {
    state: u64,
    /// Whether [`Rng::float`] may give tiny, huge and negative-zero values.
    extreme: bool,
}

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng {
            state: seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1,
            extreme: true,
        }
    }

    /// A generator whose [`Rng::float`] stays within ±10.
    pub fn moderate(seed: u64) -> Rng {
        Rng {
            extreme: false,
            ..Rng::new(seed)
        }
    }

    pub fn next_u64(&mut self) -> u64 {
        self.state ^= self.state >> 12;
        self.state ^= self.state << 25;
        self.state ^= self.state >> 27;
        self.state.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }

    /// Uniform in `[0, 1)` with a full 53-bit mantissa.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Uniform in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// A finite float with an arbitrary mantissa, sometimes tiny, huge or negative zero.
    pub fn float(&mut self) -> f64 {
        if !self.extreme {
            return self.range(-10.0, 10.0);
        }
        match self.below(8) {
            0 => -0.0,
            1 => self.range(-1.0, 1.0) * 1e-300,
            2 => self.range(-1.0, 1.0) * 1e300,
            _ => self.range(-10.0, 10.0),
        }
    }

    pub fn floats(&mut self, n: usize) -> Vec<f64> {
        (0..n).map(|_| self.float()).collect()
    }
}

fn frame(name: &str, index: u32) -> FrameRef {
    FrameRef {
        name: name.into(),
        index,
    }
}

fn random_expression(rng: &mut Rng, depth: usize) -> TimeExpr {
    let leaf = depth == 0;
    match rng.below(if leaf { 4 } else { 6 }) {
        0 => TimeExpr::Const { value: rng.float() },
        1 => TimeExpr::Time,
        2 => TimeExpr::Sin {
            amplitude: rng.float(),
            frequency: rng.range(0.0, 3.0),
            phase: rng.range(-3.0, 3.0),
        },
        3 => TimeExpr::Ramp {
            start: rng.range(0.0, 2.0),
            duration: rng.range(0.01, 2.0),
            law: if rng.below(2) == 0 {
                RampLaw::Linear
            } else {
                RampLaw::MinJerk
            },
        },
        4 => TimeExpr::Sum {
            terms: (0..1 + rng.below(3))
                .map(|_| random_expression(rng, depth - 1))
                .collect(),
        },
        _ => TimeExpr::Product {
            factors: (0..1 + rng.below(3))
                .map(|_| random_expression(rng, depth - 1))
                .collect(),
        },
    }
}

/// A random generator for `dim` components; `initial` allowed unless `in_offset`.
pub fn random_generator(rng: &mut Rng, dim: usize, in_offset: bool) -> Generator {
    let interpolation = [
        Interpolation::Linear,
        Interpolation::Cubic,
        Interpolation::MinJerk,
        Interpolation::Step,
    ][rng.below(4)];
    match rng.below(if in_offset { 4 } else { 5 }) {
        0 => Generator::Constant {
            value: rng.floats(dim),
        },
        1 => {
            let mut t = 0.0;
            let knots = (0..1 + rng.below(4))
                .map(|index| {
                    if index > 0 {
                        t += rng.range(0.01, 2.0);
                    }
                    let value = if !in_offset && rng.below(3) == 0 {
                        KnotValue::Initial(InitialMarker::Initial)
                    } else {
                        KnotValue::Value(rng.floats(dim))
                    };
                    Knot { t, value }
                })
                .collect();
            Generator::Spline {
                interpolation,
                knots,
            }
        }
        2 => Generator::Sampled {
            path: "data/track.csv".into(),
            sha256: content_hash(&rng.next_u64().to_le_bytes()),
            time_column: "t".into(),
            columns: (0..dim).map(|i| format!("c{i}")).collect(),
            interpolation,
        },
        3 => Generator::Expression {
            components: (0..dim).map(|_| random_expression(rng, 3)).collect(),
        },
        _ => Generator::Initial,
    }
}

/// A random valid schedule: a free-flyer with a left-foot contact throughout, a fixed set of
/// tasks with random references and a random task inserted at a random boundary.
pub fn random_schedule(seed: u64) -> Schedule {
    random_schedule_from(Rng::new(seed))
}

/// [`random_schedule`] with numbers within ±10, for evaluation tests.
pub fn moderate_random_schedule(seed: u64) -> Schedule {
    random_schedule_from(Rng::moderate(seed))
}

fn random_schedule_from(mut rng: Rng) -> Schedule {
    let frames = vec![frame("l_sole", 3), frame("l_hand", 7), frame("gaze", 11)];
    let joints: Vec<JointRef> = (0..4)
        .map(|i| JointRef {
            name: format!("joint_{i}"),
            index: 2 + i,
        })
        .collect();
    let phase_count = 1 + rng.below(5);
    let mut times = vec![0.0];
    for _ in 0..phase_count {
        let last = *times.last().expect("non-empty");
        times.push(last + rng.range(0.01, 3.0));
    }
    let contact = Contact {
        name: "left_foot".into(),
        frame: frames[0].clone(),
        shape: ContactShape::Plane {
            size: [rng.range(0.01, 0.3), rng.range(0.01, 0.3)],
        },
        friction: rng.range(0.1, 1.5),
        normal_force: ForceBounds {
            min: rng.range(0.0, 10.0),
            max: rng.range(10.0, 1000.0),
        },
        points: 4,
    };
    let features = [
        Feature::Com {
            axes: vec![Axis::X, Axis::Y],
        },
        Feature::Placement {
            frame: frames[1].clone(),
            axes: vec![Axis::X, Axis::Y, Axis::Z, Axis::Rx, Axis::Ry, Axis::Rz],
        },
        Feature::Gaze {
            frame: frames[2].clone(),
            axis: [0.0, 0.0, 1.0],
        },
        Feature::Posture {
            joints: joints[..1 + rng.below(4)].to_vec(),
        },
        Feature::AngularMomentum {
            axes: vec![Axis::Z],
        },
        Feature::ContactForce {
            contact: "left_foot".into(),
        },
    ];
    let mut tasks: Vec<Task> = features
        .iter()
        .enumerate()
        .map(|(index, feature)| {
            let dim = feature.dim(std::slice::from_ref(&contact)).expect("known");
            Task {
                name: format!("task_{index}"),
                feature: feature.clone(),
                gains: Gains {
                    kp: rng.range(0.0, 500.0),
                    kv: rng.range(0.0, 50.0),
                },
                weight: rng.range(0.01, 10.0),
                reference: Reference {
                    since: 0.0,
                    generator: random_generator(&mut rng, dim, false),
                },
                // Every combination of the two measures, and none.
                tolerance: match index % 4 {
                    0 => None,
                    1 => Some(Tolerance {
                        distance: Some(rng.range(1e-4, 0.1)),
                        angle: None,
                    }),
                    2 => Some(Tolerance {
                        distance: None,
                        angle: Some(rng.range(1e-3, 0.5)),
                    }),
                    _ => Some(Tolerance {
                        distance: Some(rng.range(1e-4, 0.1)),
                        angle: Some(rng.range(1e-3, 0.5)),
                    }),
                },
            }
        })
        .collect();
    // References resolved at activation: a frame-anchored placement, the CoM above the sole and
    // the hand, and a gaze spline towards an anchored knot.
    if rng.below(2) == 0 {
        tasks[1].reference.generator = Generator::Anchored {
            anchor: Anchor::Frame {
                frame: frames[1].clone(),
                offset: RigidOffset {
                    translation: [rng.float(), rng.float(), rng.float()],
                    rotation: [rng.range(-1.0, 1.0), rng.range(-1.0, 1.0), rng.float()],
                },
            },
            plus: Box::new(random_generator(&mut rng, 6, true)),
        };
    }
    if rng.below(2) == 0 {
        tasks[0].reference.generator = Generator::Anchored {
            anchor: Anchor::Above {
                frames: vec![frames[0].clone(), frames[1].clone()],
            },
            plus: Box::new(random_generator(&mut rng, 2, true)),
        };
    }
    if rng.below(2) == 0 {
        tasks[2].reference.generator = Generator::Spline {
            interpolation: Interpolation::Cubic,
            knots: vec![
                Knot {
                    t: 0.0,
                    value: KnotValue::Initial(InitialMarker::Initial),
                },
                Knot {
                    t: rng.range(0.01, 2.0),
                    value: KnotValue::Anchored(AnchoredKnot {
                        anchor: Anchor::Frame {
                            frame: frames[1].clone(),
                            offset: RigidOffset::IDENTITY,
                        },
                        plus: rng.floats(3),
                    }),
                },
            ],
        };
    }
    let offset_dim = 2;
    tasks.push(Task {
        name: "com_offset".into(),
        feature: features[0].clone(),
        gains: Gains { kp: 1.0, kv: 2.0 },
        weight: 1.0,
        reference: Reference {
            since: 0.0,
            generator: Generator::Offset {
                task: "task_0".into(),
                offset: Box::new(random_generator(&mut rng, offset_dim, true)),
            },
        },
        tolerance: None,
    });
    let limits = vec![
        Limit {
            name: "joints".into(),
            kind: LimitKind::JointPosition {
                joints: Vec::new(),
                bounds: JointBounds::Urdf,
            },
        },
        Limit {
            name: "speed".into(),
            kind: LimitKind::JointVelocity {
                joints: joints.clone(),
                bounds: JointBounds::Explicit {
                    lower: vec![-1.0; 4],
                    upper: rng.floats(4).iter().map(|v| v.abs()).collect(),
                },
            },
        },
    ];
    let inserted_at = 1 + rng.below(phase_count);
    let extra = Task {
        name: "extra".into(),
        feature: Feature::Position {
            frame: frames[1].clone(),
            axes: vec![Axis::Z],
        },
        gains: Gains { kp: 10.0, kv: 1.0 },
        weight: 1.0,
        reference: Reference {
            since: times[inserted_at.min(phase_count - 1)],
            generator: Generator::Initial,
        },
        tolerance: None,
    };
    let phases = (0..phase_count)
        .map(|index| {
            let mut low = Level {
                tasks: tasks.clone(),
                limits: Vec::new(),
                damping: None,
            };
            if index >= inserted_at {
                low.tasks.push(extra.clone());
            }
            Phase {
                start: times[index],
                end: times[index + 1],
                flight: false,
                contacts: vec![contact.clone()],
                levels: vec![
                    Level {
                        tasks: Vec::new(),
                        limits: limits.clone(),
                        damping: Some(rng.range(0.0, 0.1)),
                    },
                    low,
                ],
            }
        })
        .collect();
    let transitions = if inserted_at < phase_count {
        vec![Transition {
            start: times[inserted_at],
            end: times[inserted_at + 1],
            change: Change::InsertTask {
                task: "extra".into(),
                level: 1,
            },
        }]
    } else {
        Vec::new()
    };
    Schedule {
        schema_version: SCHEMA_VERSION,
        robot: Robot {
            urdf: "../models/humanoid30/humanoid30.urdf".into(),
            sha256: content_hash(b"urdf"),
            base: BaseKind::FreeFlyer,
            start: joints
                .iter()
                .map(|joint| JointValue {
                    joint: joint.clone(),
                    value: rng.float(),
                })
                .collect(),
        },
        control_period: rng.range(0.001, 0.05),
        horizon: times[phase_count],
        frames,
        derived_frames: Vec::new(),
        joints,
        phases,
        transitions,
        footprints: Vec::new(),
    }
}
