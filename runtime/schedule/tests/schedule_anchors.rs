//! References resolved when they take effect (schedule version 2 anchors): `initial` plus a
//! generator, a frame's placement composed with an offset, the point above contact frames, and
//! spline knots that are such values. Frame values are checked against nalgebra's isometries,
//! independently of the runtime's `Se3` and `log3`; the `step` law is checked too.

use nalgebra::{Isometry3, Translation3, UnitQuaternion, Vector3};
use sot_model::spatial::Se3;
use sot_schedule::eval::{ReferenceSample, References};
use sot_schedule::reference::InitialMarker;
use sot_schedule::robot::content_hash;
use sot_schedule::sampled::Trajectories;
use sot_schedule::{
    Anchor, AnchoredKnot, Axis, BaseKind, Contact, ContactShape, Feature, ForceBounds, FrameRef,
    Gains, Generator, Interpolation, Knot, KnotValue, Level, Phase, Reference, RigidOffset, Robot,
    Schedule, ScheduleError, Task, TimeExpr, SCHEMA_VERSION,
};

/// Agreement of resolved values with the independent computation.
const TOL: f64 = 1e-12;

/// The measured feature value given to every instance at activation.
const INITIAL: [f64; 6] = [0.11, -0.22, 0.33, 0.05, -0.04, 0.03];

fn sole() -> FrameRef {
    FrameRef {
        name: "l_sole".into(),
        index: 3,
    }
}

fn hand() -> FrameRef {
    FrameRef {
        name: "l_hand".into(),
        index: 7,
    }
}

const HAND_OFFSET: RigidOffset = RigidOffset {
    translation: [0.02, -0.09, 0.05],
    rotation: [0.4, -0.2, 0.9],
};

fn task(name: &str, feature: Feature, generator: Generator) -> Task {
    Task {
        name: name.into(),
        feature,
        gains: Gains::critically_damped(10.0),
        weight: 1.0,
        reference: Reference {
            since: 0.0,
            generator,
        },
        tolerance: None,
    }
}

fn all_axes() -> Vec<Axis> {
    vec![Axis::X, Axis::Y, Axis::Z, Axis::Rx, Axis::Ry, Axis::Rz]
}

fn tasks() -> Vec<Task> {
    vec![
        task(
            "hand",
            Feature::Placement {
                frame: hand(),
                axes: all_axes(),
            },
            Generator::Anchored {
                anchor: Anchor::Frame {
                    frame: hand(),
                    offset: HAND_OFFSET,
                },
                plus: Box::new(Generator::Constant {
                    value: vec![0.0; 6],
                }),
            },
        ),
        task(
            "sway",
            Feature::Position {
                frame: hand(),
                axes: vec![Axis::X, Axis::Z],
            },
            Generator::Anchored {
                anchor: Anchor::Initial,
                plus: Box::new(Generator::Expression {
                    components: vec![
                        TimeExpr::Sin {
                            amplitude: 0.05,
                            frequency: 0.5,
                            phase: 0.0,
                        },
                        TimeExpr::Const { value: 0.12 },
                    ],
                }),
            },
        ),
        task(
            "com",
            Feature::Com {
                axes: vec![Axis::X, Axis::Y, Axis::Z],
            },
            Generator::Anchored {
                anchor: Anchor::Above {
                    frames: vec![sole(), hand()],
                },
                plus: Box::new(Generator::Constant {
                    value: vec![0.0, 0.0, 0.01],
                }),
            },
        ),
        task(
            "reach",
            Feature::Position {
                frame: hand(),
                axes: vec![Axis::X, Axis::Y, Axis::Z],
            },
            Generator::Spline {
                interpolation: Interpolation::Cubic,
                knots: vec![
                    Knot {
                        t: 0.0,
                        value: KnotValue::Initial(InitialMarker::Initial),
                    },
                    Knot {
                        t: 1.5,
                        value: KnotValue::Anchored(AnchoredKnot {
                            anchor: Anchor::Frame {
                                frame: sole(),
                                offset: RigidOffset {
                                    translation: [0.0, 0.1, 0.0],
                                    rotation: [0.0; 3],
                                },
                            },
                            plus: vec![0.0, 0.0, 0.3],
                        }),
                    },
                ],
            },
        ),
        task(
            "steps",
            Feature::Com {
                axes: vec![Axis::Y],
            },
            Generator::Spline {
                interpolation: Interpolation::Step,
                knots: vec![
                    Knot {
                        t: 0.0,
                        value: KnotValue::Value(vec![0.0]),
                    },
                    Knot {
                        t: 0.5,
                        value: KnotValue::Value(vec![0.04]),
                    },
                    Knot {
                        t: 1.2,
                        value: KnotValue::Initial(InitialMarker::Initial),
                    },
                ],
            },
        ),
    ]
}

/// Two phases of the same references (the second continues the first), on a left-foot contact.
fn schedule() -> Schedule {
    let contact = Contact {
        name: "left_foot".into(),
        frame: sole(),
        shape: ContactShape::Plane { size: [0.23, 0.13] },
        friction: 0.8,
        normal_force: ForceBounds {
            min: 5.0,
            max: 800.0,
        },
        points: 4,
    };
    let phase = |start: f64, end: f64| Phase {
        start,
        end,
        flight: false,
        contacts: vec![contact.clone()],
        levels: vec![Level {
            tasks: tasks(),
            limits: Vec::new(),
            damping: Some(0.01),
        }],
    };
    Schedule {
        schema_version: SCHEMA_VERSION,
        robot: Robot {
            urdf: "robot.urdf".into(),
            sha256: content_hash(b"robot"),
            base: BaseKind::FreeFlyer,
            start: Vec::new(),
        },
        control_period: 0.005,
        horizon: 2.0,
        frames: vec![sole(), hand()],
        derived_frames: Vec::new(),
        joints: Vec::new(),
        phases: vec![phase(0.0, 1.0), phase(1.0, 2.0)],
        transitions: Vec::new(),
        footprints: Vec::new(),
    }
}

/// Frame placements at activation, as nalgebra isometries (the independent reference).
fn iso(frame: usize, shift: f64) -> Isometry3<f64> {
    match frame {
        3 => Isometry3::from_parts(
            Translation3::new(0.0 + shift, 0.1, 0.0),
            UnitQuaternion::from_scaled_axis(Vector3::new(0.0, 0.0, 0.2)),
        ),
        7 => Isometry3::from_parts(
            Translation3::new(0.3, 0.25 + shift, 0.9),
            UnitQuaternion::from_scaled_axis(Vector3::new(-0.6, 0.3, 1.1)),
        ),
        other => panic!("no frame {other} in the schedule"),
    }
}

fn se3(isometry: &Isometry3<f64>) -> Se3 {
    Se3::new(
        *isometry.rotation.to_rotation_matrix().matrix(),
        isometry.translation.vector,
    )
}

fn enter(references: &mut References, phase: usize, shift: f64) {
    let values = |_: usize, out: &mut [f64]| {
        let n = out.len();
        out.copy_from_slice(&INITIAL[..n]);
    };
    let frames = |frame: usize| se3(&iso(frame, shift));
    references.enter_phase(phase, &mut (values, frames));
}

fn sample(references: &References, phase: usize, instance: usize, t: f64) -> ReferenceSample {
    let mut out = ReferenceSample::new(references.dim(phase, instance));
    references.evaluate(phase, instance, t, &mut out);
    out
}

fn close(found: &[f64], expected: &[f64], what: &str) {
    assert_eq!(found.len(), expected.len(), "{what}");
    for (a, b) in found.iter().zip(expected) {
        assert!(
            (a - b).abs() < TOL,
            "{what}: {found:?} against {expected:?}"
        );
    }
}

#[test]
fn anchors_resolve_from_the_state_when_the_reference_takes_effect() {
    let schedule = Schedule::from_json_str(&schedule().to_json_string()).expect("valid");
    let mut references = References::new(&schedule, &Trajectories::new()).expect("compiles");
    enter(&mut references, 0, 0.0);

    // X_WO = X_WF X_FO, with the rotation vector of R_WO.
    let offset = Isometry3::from_parts(
        Translation3::from(Vector3::from(HAND_OFFSET.translation)),
        UnitQuaternion::from_scaled_axis(Vector3::from(HAND_OFFSET.rotation)),
    );
    let target = iso(7, 0.0) * offset;
    let r = target.rotation.scaled_axis();
    let p = target.translation.vector;
    let hand = sample(&references, 0, 0, 0.4);
    close(
        &hand.value,
        &[p.x, p.y, p.z, r.x, r.y, r.z],
        "hand placement",
    );
    close(&hand.d1, &[0.0; 6], "a held placement has no velocity");

    // initial + (0.05 sin(π τ), 0.12) on the x and z axes.
    let t = 0.3;
    let sway = sample(&references, 0, 1, t);
    let wave = 0.05 * (std::f64::consts::PI * t).sin();
    close(&sway.value, &[INITIAL[0] + wave, INITIAL[1] + 0.12], "sway");
    let rate = 0.05 * std::f64::consts::PI * (std::f64::consts::PI * t).cos();
    close(&sway.d1, &[rate, 0.0], "sway rate");

    // Above the centre of the sole and the hand, at the measured height plus 1 cm.
    let centre = (iso(3, 0.0).translation.vector + iso(7, 0.0).translation.vector) / 2.0;
    let com = sample(&references, 0, 2, 0.1);
    close(
        &com.value,
        &[centre.x, centre.y, INITIAL[2] + 0.01],
        "above",
    );

    // The spline runs from the measured value to 10 cm beside the sole, 30 cm up.
    let knot = iso(3, 0.0) * nalgebra::Point3::new(0.0, 0.1, 0.0);
    let reach_end = [knot.x, knot.y, knot.z + 0.3];
    close(
        &sample(&references, 0, 3, 0.0).value,
        &INITIAL[..3],
        "reach start",
    );
    close(
        &sample(&references, 0, 3, 1.5).value,
        &reach_end,
        "reach end",
    );

    // Step: each knot holds until the next, the last one resolved at activation.
    for (t, expected) in [
        (0.2, 0.0),
        (0.5, 0.04),
        (1.1, 0.04),
        (1.2, INITIAL[0]),
        (1.9, INITIAL[0]),
    ] {
        let steps = sample(&references, 0, 4, t);
        close(&steps.value, &[expected], &format!("step at {t}"));
        close(&[steps.d1[0], steps.d2[0]], &[0.0, 0.0], "step derivatives");
    }

    // The next phase continues the same references: the values resolved at 0 s are kept, even
    // though the frames have moved since.
    enter(&mut references, 1, 0.5);
    close(
        &sample(&references, 1, 0, 1.4).value,
        &hand.value,
        "carried placement",
    );
    close(
        &sample(&references, 1, 2, 1.4).value,
        &com.value,
        "carried above",
    );
    close(
        &sample(&references, 1, 3, 1.5).value,
        &reach_end,
        "carried spline",
    );
}

#[test]
fn a_reentered_phase_resolves_its_anchors_again() {
    let schedule = schedule();
    let mut references = References::new(&schedule, &Trajectories::new()).expect("compiles");
    enter(&mut references, 1, 0.5);
    let p = iso(7, 0.5).translation.vector;
    let centre = (iso(3, 0.5).translation.vector + p) / 2.0;
    close(
        &sample(&references, 1, 2, 1.2).value,
        &[centre.x, centre.y, INITIAL[2] + 0.01],
        "above the moved frames",
    );
}

fn refused(schedule: &Schedule) -> ScheduleError {
    Schedule::from_json_str(&schedule.to_json_string()).expect_err("an invalid anchor")
}

#[test]
fn anchors_that_do_not_fit_their_feature_are_refused_with_their_place() {
    let mut wrong = schedule();
    wrong.phases[0].levels[0].tasks[4].reference.generator = Generator::Anchored {
        anchor: Anchor::Frame {
            frame: hand(),
            offset: RigidOffset::IDENTITY,
        },
        plus: Box::new(Generator::Constant { value: vec![0.0] }),
    };
    wrong.phases[0].levels[0].tasks[4].feature = Feature::AngularMomentum {
        axes: vec![Axis::Y],
    };
    match refused(&wrong) {
        ScheduleError::Invalid { at, .. } => {
            assert_eq!(
                at,
                "phases[0].levels[0].tasks[4].reference.generator.anchor"
            )
        }
        other => panic!("unexpected {other:?}"),
    }

    let mut unknown = schedule();
    if let Generator::Anchored { anchor, .. } =
        &mut unknown.phases[1].levels[0].tasks[2].reference.generator
    {
        *anchor = Anchor::Above {
            frames: vec![FrameRef {
                name: "r_sole".into(),
                index: 4,
            }],
        };
    }
    match refused(&unknown) {
        ScheduleError::UnknownName { at, name, .. } => {
            assert_eq!(name, "r_sole");
            assert_eq!(
                at,
                "phases[1].levels[0].tasks[2].reference.generator.anchor.frames[0]"
            );
        }
        other => panic!("unexpected {other:?}"),
    }

    let mut nested = schedule();
    nested.phases[0].levels[0].tasks[1].reference.generator = Generator::Anchored {
        anchor: Anchor::Initial,
        plus: Box::new(Generator::Initial),
    };
    assert!(matches!(refused(&nested), ScheduleError::Invalid { .. }));

    let mut short = schedule();
    if let Generator::Spline { knots, .. } =
        &mut short.phases[0].levels[0].tasks[3].reference.generator
    {
        if let KnotValue::Anchored(anchored) = &mut knots[1].value {
            anchored.plus.pop();
        }
    }
    assert!(matches!(
        refused(&short),
        ScheduleError::DimensionMismatch { .. }
    ));
}
