//! The loader's typed errors on malformed schedules (each names its place), and the check of a
//! schedule against the robot model the runtime loads.

use crate::schedule_support;

use serde_json::{json, Value};
use sot_schedule::robot::content_hash;
use sot_schedule::{ModelMismatch, Schedule, ScheduleError, SCHEMA_VERSION};

use schedule_support::fixture_text;

fn yoga() -> Value {
    serde_json::from_str(&fixture_text("yoga.schedule.json")).expect("fixture is JSON")
}

fn load(value: &Value) -> Result<Schedule, ScheduleError> {
    Schedule::from_json_str(&serde_json::to_string_pretty(value).expect("serialisable"))
}

fn error_of(value: &Value) -> ScheduleError {
    load(value).expect_err("the mutated schedule must be refused")
}

#[test]
fn another_version_is_refused_before_any_other_check() {
    let mut value = yoga();
    value["schema_version"] = json!(SCHEMA_VERSION + 1);
    value["phases"] = json!("not even phases");
    assert_eq!(
        error_of(&value),
        ScheduleError::UnknownVersion {
            found: (SCHEMA_VERSION + 1).to_string(),
            supported: SCHEMA_VERSION
        }
    );
    value["schema_version"] = json!("1");
    assert!(matches!(
        error_of(&value),
        ScheduleError::UnknownVersion { .. }
    ));
    value
        .as_object_mut()
        .expect("object")
        .remove("schema_version");
    assert_eq!(error_of(&value), ScheduleError::MissingVersion);
}

#[test]
fn a_frame_index_that_disagrees_with_the_table_is_a_bad_index() {
    let mut value = yoga();
    value["phases"][3]["levels"][2]["tasks"][0]["feature"]["frame"]["index"] = json!(7);
    match error_of(&value) {
        ScheduleError::BadIndex {
            at,
            name,
            index,
            expected,
            ..
        } => {
            assert_eq!(at, "phases[3].levels[2].tasks[0].feature");
            assert_eq!((name.as_str(), index, expected), ("r_sole", 7, 34));
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn a_joint_missing_from_the_table_is_an_unknown_name() {
    let mut value = yoga();
    value["phases"][0]["levels"][4]["tasks"][1]["feature"]["joints"][0]["name"] = json!("waist");
    assert!(matches!(
        error_of(&value),
        ScheduleError::UnknownName { what: "joint", .. }
    ));
}

#[test]
fn phases_out_of_order_overlapping_or_with_gaps_are_refused() {
    let mut swapped = yoga();
    let phases = swapped["phases"].as_array_mut().expect("array");
    phases.swap(1, 2);
    assert_eq!(
        error_of(&swapped),
        ScheduleError::PhasesOutOfOrder {
            index: 2,
            start: 2.0,
            previous_start: 2.1
        }
    );
    let mut reversed = yoga();
    reversed["phases"][2]["start"] = json!(1.0);
    reversed["phases"][2]["end"] = json!(1.5);
    assert!(matches!(
        error_of(&reversed),
        ScheduleError::PhasesOutOfOrder { index: 2, .. }
    ));
    let mut overlap = yoga();
    overlap["phases"][1]["start"] = json!(1.5);
    assert_eq!(
        error_of(&overlap),
        ScheduleError::PhasesOverlap {
            index: 1,
            start: 1.5,
            previous_end: 2.0
        }
    );
    let mut gap = yoga();
    gap["phases"][0]["end"] = json!(1.5);
    assert_eq!(
        error_of(&gap),
        ScheduleError::PhaseGap {
            index: 1,
            start: 2.0,
            previous_end: 1.5
        }
    );
    let mut late = yoga();
    late["phases"][0]["start"] = json!(0.5);
    assert_eq!(
        error_of(&late),
        ScheduleError::PhaseNotAtZero { start: 0.5 }
    );
    let mut short = yoga();
    short["horizon"] = json!(13.0);
    assert!(matches!(
        error_of(&short),
        ScheduleError::HorizonMismatch { .. }
    ));
}

#[test]
fn no_phases_or_an_empty_phase_are_refused() {
    let mut none = yoga();
    none["phases"] = json!([]);
    none["transitions"] = json!([]);
    assert_eq!(error_of(&none), ScheduleError::NoPhases);
    let mut empty = yoga();
    let start = empty["phases"][1]["start"].clone();
    empty["phases"][1]["end"] = start.clone();
    assert_eq!(
        error_of(&empty),
        ScheduleError::EmptyPhase {
            index: 1,
            start: start.as_f64().expect("a number")
        }
    );
}

#[test]
fn frame_and_joint_tables_must_be_sorted_by_index() {
    let mut value = yoga();
    let frames = value["frames"].as_array_mut().expect("a table");
    frames.swap(0, 1);
    assert_eq!(
        error_of(&value),
        ScheduleError::UnsortedTable {
            at: "frames".into()
        }
    );
    let mut value = yoga();
    let joints = value["joints"].as_array_mut().expect("a table");
    assert!(joints.len() >= 2, "the fixture names several joints");
    let index = joints[0]["index"].clone();
    joints[1]["index"] = index;
    assert_eq!(
        error_of(&value),
        ScheduleError::UnsortedTable {
            at: "joints".into()
        }
    );
}

#[test]
fn negative_durations_are_refused() {
    let mut phase = yoga();
    phase["phases"][0]["end"] = json!(-1.0);
    assert!(matches!(
        error_of(&phase),
        ScheduleError::NegativeDuration { at, .. } if at == "phases[0]"
    ));
    let mut transition = yoga();
    transition["transitions"][2]["end"] = json!(2.5);
    assert_eq!(
        error_of(&transition),
        ScheduleError::NegativeDuration {
            at: "transitions[2]".into(),
            duration: -0.5
        }
    );
}

#[test]
fn a_change_without_a_transition_is_refused() {
    let mut value = yoga();
    value["transitions"]
        .as_array_mut()
        .expect("array")
        .remove(1);
    match error_of(&value) {
        ScheduleError::UnexplainedChange { time, name, .. } => {
            assert_eq!((time, name.as_str()), (2.1, "rfoot"));
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn transitions_must_agree_with_the_phases_around_them() {
    let mut off_boundary = yoga();
    off_boundary["transitions"][2]["end"] = json!(3.4);
    assert!(matches!(
        error_of(&off_boundary),
        ScheduleError::BadTransition { index: 2, reason, .. } if reason.contains("not a phase boundary")
    ));
    let mut wrong_level = yoga();
    wrong_level["transitions"][1]["change"]["level"] = json!(3);
    assert!(matches!(
        error_of(&wrong_level),
        ScheduleError::BadTransition { index: 1, .. }
    ));
    let mut twice = yoga();
    let copy = twice["transitions"][2].clone();
    twice["transitions"]
        .as_array_mut()
        .expect("array")
        .insert(3, copy);
    assert!(matches!(
        error_of(&twice),
        ScheduleError::OverlappingTransitions {
            first: 2,
            second: 3,
            ..
        }
    ));
}

#[test]
fn feature_and_reference_dimensions_must_agree() {
    let mut value = yoga();
    value["phases"][0]["levels"][1]["tasks"][0]["reference"]["generator"]["knots"][1]["value"] =
        json!([0.0, 0.1, 0.2]);
    assert_eq!(
        error_of(&value),
        ScheduleError::DimensionMismatch {
            at: "phases[0].levels[1].tasks[0].reference.generator.knots[1].value".into(),
            expected: 2,
            found: 3
        }
    );
}

#[test]
fn physical_parameters_are_range_checked() {
    for (path, bad) in [
        ("/control_period", json!(0.0005)),
        ("/phases/0/contacts/0/friction", json!(0.0)),
        ("/phases/0/contacts/0/normal_force/max", json!(1.0)),
        ("/phases/0/levels/1/tasks/0/weight", json!(0.0)),
        ("/phases/0/levels/1/tasks/0/gains/kp", json!(-1.0)),
        ("/phases/0/contacts/0/points", json!(2)),
    ] {
        let mut value = yoga();
        *value.pointer_mut(path).expect("path exists") = bad;
        assert!(
            matches!(error_of(&value), ScheduleError::OutOfRange { .. }),
            "{path}"
        );
    }
}

#[test]
fn a_free_flyer_without_contacts_needs_a_declared_flight_phase() {
    let mut value: Value =
        serde_json::from_str(&fixture_text("hop_flight.schedule.json")).expect("JSON");
    value["phases"][2]["flight"] = json!(false);
    assert!(matches!(
        error_of(&value),
        ScheduleError::UndeclaredFlight { index: 2, .. }
    ));
}

#[test]
fn unknown_fields_and_bad_json_are_located() {
    let mut value = yoga();
    value["phases"][0]["colour"] = json!("red");
    assert!(
        matches!(error_of(&value), ScheduleError::Json { message, .. } if message.contains("unknown field `colour`"))
    );
    let error = Schedule::from_json_str("{\n  \"schema_version\": 1,\n  oops\n}").unwrap_err();
    assert!(
        matches!(
            error,
            ScheduleError::Json {
                line: 3,
                column: 3,
                ..
            }
        ),
        "{error:?}"
    );
}

#[test]
fn a_malformed_hash_is_refused() {
    let mut value = yoga();
    value["robot"]["sha256"] = json!("1234");
    assert!(matches!(error_of(&value), ScheduleError::BadHash { .. }));
}

#[test]
fn moves_and_limit_switches_must_match_their_phases() {
    let fixture = || -> Value {
        serde_json::from_str(&fixture_text("move_between_levels.schedule.json")).expect("JSON")
    };
    assert!(load(&fixture()).is_ok());
    let mut stays = fixture();
    let look = stays["phases"][1]["levels"][1]["tasks"][0].clone();
    stays["phases"][2]["levels"][1]["tasks"]
        .as_array_mut()
        .expect("array")
        .push(look);
    // Outside the move's window a task may be in one level only.
    assert!(
        matches!(
            error_of(&stays),
            ScheduleError::DuplicateName { what: "task", at, .. } if at == "phases[2].levels[2].tasks[1]"
        ),
        "{:?}",
        error_of(&stays)
    );
    let mut gone = fixture();
    for phase in 2..5 {
        gone["phases"][phase]["levels"][2]["tasks"]
            .as_array_mut()
            .expect("array")
            .pop();
    }
    assert!(
        matches!(
            error_of(&gone),
            ScheduleError::BadTransition { index: 0, reason, .. } if reason.contains("in level 2 after it ends")
        ),
        "{:?}",
        error_of(&gone)
    );
    let mut not_both = fixture();
    not_both["phases"][1]["levels"][2]["tasks"]
        .as_array_mut()
        .expect("array")
        .pop();
    assert!(matches!(
        error_of(&not_both),
        ScheduleError::BadTransition { index: 0, reason, .. } if reason.contains("during its window")
    ));
    let mut twice_without_move = fixture();
    twice_without_move["transitions"]
        .as_array_mut()
        .expect("array")
        .remove(0);
    assert!(matches!(
        error_of(&twice_without_move),
        ScheduleError::DuplicateName { what: "task", .. }
    ));
    let mut blended_limit = fixture();
    blended_limit["transitions"][1]["end"] = json!(2.5);
    assert!(matches!(
        error_of(&blended_limit),
        ScheduleError::BadTransition { index: 1, reason, .. } if reason.contains("limits switch instantly")
    ));
}

#[test]
fn the_schedule_is_checked_against_the_loaded_model() {
    let mut schedule = load(&yoga()).expect("valid");
    let urdf = b"<robot name=\"humanoid30\"/>";
    schedule.robot.sha256 = content_hash(urdf);
    let frame_of = |name: &str| {
        schedule
            .frames
            .iter()
            .find(|f| f.name == name)
            .map(|f| f.index)
    };
    let joint_of = |name: &str| {
        schedule
            .joints
            .iter()
            .find(|j| j.name == name)
            .map(|j| j.index)
    };
    assert_eq!(schedule.check_model(urdf, frame_of, joint_of), Ok(()));
    assert!(matches!(
        schedule.check_model(b"<robot/>", frame_of, joint_of),
        Err(ModelMismatch::UrdfChanged { .. })
    ));
    let shifted = |name: &str| joint_of(name).map(|index| index + 1);
    assert_eq!(
        schedule.check_model(urdf, frame_of, shifted),
        Err(ModelMismatch::IndexMismatch {
            what: "joint",
            name: "chest_yaw".into(),
            index: 14,
            found: "gives it index 15".into()
        })
    );
    let no_gaze = |name: &str| frame_of(name).filter(|_| name != "gaze");
    assert!(matches!(
        schedule.check_model(urdf, no_gaze, joint_of),
        Err(ModelMismatch::IndexMismatch { what: "frame", found, .. }) if found.contains("no frame")
    ));
}

#[test]
fn the_start_posture_names_table_joints_once_in_index_order() {
    let mut value = yoga();
    let chest_yaw = json!({"joint": {"name": "chest_yaw", "index": 14}, "value": 0.1});
    let chest_pitch = json!({"joint": {"name": "chest_pitch", "index": 15}, "value": -0.2});
    value["robot"]["start"] = json!([chest_yaw, chest_pitch]);
    let schedule = load(&value).expect("a sorted start posture of table joints is valid");
    assert_eq!(schedule.robot.start[1].value, -0.2);
    value["robot"]["start"] = json!([chest_pitch, chest_yaw]);
    match error_of(&value) {
        ScheduleError::Invalid { at, .. } => assert_eq!(at, "robot.start[1]"),
        other => panic!("unexpected {other:?}"),
    }
    value["robot"]["start"] = json!([{"joint": {"name": "waist", "index": 14}, "value": 0.1}]);
    match error_of(&value) {
        ScheduleError::UnknownName { at, name, .. } => {
            assert_eq!(
                (at.as_str(), name.as_str()),
                ("robot.start[0].joint", "waist")
            );
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn a_level_damping_is_null_or_at_least_zero() {
    let mut value = yoga();
    value["phases"][0]["levels"][1]["damping"] = json!(0.05);
    let schedule = load(&value).expect("a positive damping is valid");
    assert_eq!(schedule.phases[0].levels[1].damping, Some(0.05));
    value["phases"][0]["levels"][1]["damping"] = json!(-0.05);
    match error_of(&value) {
        ScheduleError::OutOfRange { at, value, .. } => {
            assert_eq!((at.as_str(), value), ("phases[0].levels[1].damping", -0.05));
        }
        other => panic!("unexpected {other:?}"),
    }
    value["phases"][0]["levels"][1]
        .as_object_mut()
        .expect("a level object")
        .remove("damping");
    assert!(matches!(error_of(&value), ScheduleError::Json { .. }));
}

#[test]
fn a_tolerance_states_a_positive_distance_or_angle() {
    let mut value = yoga();
    let task = &mut value["phases"][0]["levels"][1]["tasks"][0];
    task["tolerance"] = json!({"distance": 0.01});
    let schedule = load(&value).expect("a positive distance is valid");
    assert_eq!(
        schedule.phases[0].levels[1].tasks[0].tolerance,
        Some(sot_schedule::Tolerance {
            distance: Some(0.01),
            angle: None
        })
    );
    value["phases"][0]["levels"][1]["tasks"][0]["tolerance"] =
        json!({"distance": 0.01, "angle": -0.1});
    match error_of(&value) {
        ScheduleError::OutOfRange { at, value, .. } => {
            assert_eq!(
                (at.as_str(), value),
                ("phases[0].levels[1].tasks[0].tolerance.angle", -0.1)
            );
        }
        other => panic!("unexpected {other:?}"),
    }
    value["phases"][0]["levels"][1]["tasks"][0]["tolerance"] = json!({});
    match error_of(&value) {
        ScheduleError::Invalid { at, .. } => {
            assert_eq!(at, "phases[0].levels[1].tasks[0].tolerance");
        }
        other => panic!("unexpected {other:?}"),
    }
}

/// A footprint is the touch-down of its contact: the yoga figure puts its right foot back at
/// 8.7 s, on `r_sole`.
fn yoga_with_footprint() -> Value {
    let mut value = yoga();
    value["footprints"] = json!([{
        "contact": "right_foot",
        "frame": {"name": "r_sole", "index": 34},
        "time": 8.7,
        "position": [0.0, -0.06, 0.0],
        "yaw": 0.0
    }]);
    value
}

#[test]
fn a_footprint_loads_and_reads_back() {
    let schedule = load(&yoga_with_footprint()).expect("a footprint on a make_contact loads");
    assert_eq!(schedule.footprints.len(), 1);
    assert_eq!(schedule.footprints[0].position, [0.0, -0.06, 0.0]);
    let again = Schedule::from_json_str(&schedule.to_json_string()).expect("reads back");
    assert_eq!(again, schedule);
}

#[test]
fn a_footprint_without_its_touch_down_on_another_frame_or_out_of_order_is_refused() {
    let invalid_at = |value: &Value| match error_of(value) {
        ScheduleError::Invalid { at, reason, .. } => (at, reason),
        other => panic!("expected an invalid footprint, got {other:?}"),
    };
    let mut early = yoga_with_footprint();
    early["footprints"][0]["time"] = json!(8.6);
    let (at, reason) = invalid_at(&early);
    assert_eq!(at, "footprints[0]");
    assert!(
        reason.contains("no `make_contact` of `right_foot` starts at 8.6 s"),
        "{reason}"
    );

    let mut other_foot = yoga_with_footprint();
    other_foot["footprints"][0]["contact"] = json!("left_foot");
    assert_eq!(invalid_at(&other_foot).0, "footprints[0]");

    let mut wrong_frame = yoga_with_footprint();
    wrong_frame["footprints"][0]["frame"] = json!({"name": "l_sole", "index": 33});
    let (at, reason) = invalid_at(&wrong_frame);
    assert_eq!(at, "footprints[0].frame");
    assert!(
        reason.contains("`right_foot` is not on the frame `l_sole`"),
        "{reason}"
    );

    let mut unsorted = yoga_with_footprint();
    let first = unsorted["footprints"][0].clone();
    let mut later = first.clone();
    later["time"] = json!(8.8);
    unsorted["footprints"] = json!([later, first]);
    let (at, _) = invalid_at(&unsorted);
    assert!(
        at.starts_with("footprints[0]") || at.starts_with("footprints[1]"),
        "{at}"
    );

    let mut not_finite = load(&yoga_with_footprint()).expect("valid");
    not_finite.footprints[0].yaw = f64::NAN;
    match sot_schedule::validate::validate(&not_finite) {
        Err(ScheduleError::OutOfRange { at, .. }) => assert_eq!(at, "footprints[0].yaw"),
        other => panic!("expected a yaw out of range, got {other:?}"),
    }
}
