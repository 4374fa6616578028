//! Mapping files and captures with mistakes: each error names the file, the line and the fix,
//! with "did you mean" for the robot's and the capture's names.

mod support;

use sot_retarget::{Capture, CaptureOptions, MappingSpec, RetargetError};

const CAPTURE: &str = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n  JOINT LeftForeArm\n  {\n    OFFSET 10 0 0\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 25 0 0\n    }\n  }\n}\nMOTION\nFrames: 1\nFrame Time: 0.01\n0 90 0 0 0 0 10 0 0\n";

const GOOD: &str = "[feet]\nleft = \"l_sole\"\nright = \"r_sole\"\nsize = [0.23, 0.13]\n\n[[target]]\nframe = \"l_elbow\"\njoint = \"LeftForeArm\"\nposition = 1.0\n\n[[target]]\nframe = \"l_ankle_roll\"\njoint = \"Hips\"\nposition = 1.0\n\n[[target]]\nframe = \"r_ankle_roll\"\njoint = \"Hips\"\nposition = 1.0\n";

fn resolve(text: &str) -> Result<sot_retarget::Mapping, RetargetError> {
    let model = support::humanoid30();
    let capture = Capture::from_bvh(CAPTURE, "c.bvh", &CaptureOptions::default()).expect("reads");
    MappingSpec::parse(text, "dance.map.toml")?.resolve(&model, &capture)
}

fn mapping_error(result: Result<sot_retarget::Mapping, RetargetError>) -> (usize, String, String) {
    match result {
        Err(RetargetError::Mapping {
            file,
            line,
            reason,
            help,
        }) => {
            assert_eq!(file, "dance.map.toml");
            (line, reason, help)
        }
        other => panic!("expected a mapping error, got {other:?}"),
    }
}

#[test]
fn a_good_mapping_resolves() {
    let mapping = resolve(GOOD).expect("resolves");
    assert_eq!(mapping.targets.len(), 3);
}

#[test]
fn a_misspelt_robot_frame_suggests_the_frame() {
    let (line, reason, help) = mapping_error(resolve(&GOOD.replace("\"l_elbow\"", "\"l_elbw\"")));
    assert_eq!(line, 6);
    assert_eq!(reason, "the robot has no frame `l_elbw`");
    assert_eq!(help, "did you mean `l_elbow`?");
}

#[test]
fn a_misspelt_capture_joint_suggests_the_joint() {
    let (line, reason, help) =
        mapping_error(resolve(&GOOD.replace("\"LeftForeArm\"", "\"LeftForArm\"")));
    assert_eq!(line, 6);
    assert_eq!(reason, "the capture has no joint `LeftForArm`");
    assert_eq!(help, "did you mean `LeftForeArm`?");
}

#[test]
fn a_misspelt_role_and_key_suggest_theirs() {
    let text = GOOD.replace("joint = \"LeftForeArm\"", "role = \"left_elbw\"");
    let (_, reason, help) = mapping_error(resolve(&text));
    assert_eq!(
        (reason.as_str(), help.as_str()),
        ("unknown role `left_elbw`", "did you mean `left_elbow`?")
    );
    let text = GOOD.replace(
        "position = 1.0\n\n[[target]]\nframe = \"l_ankle",
        "positon = 1.0\n\n[[target]]\nframe = \"l_ankle",
    );
    let (line, reason, help) = mapping_error(resolve(&text));
    assert_eq!(line, 9);
    assert_eq!(reason, "unknown key `positon` in a target");
    assert_eq!(help, "did you mean `position`?");
}

#[test]
fn bad_toml_and_bad_values_name_their_line() {
    let (line, reason, _) = mapping_error(resolve(
        &GOOD.replace("position = 1.0\n\n", "position = = 1\n\n"),
    ));
    assert_eq!(line, 9);
    assert!(reason.starts_with("it is not valid TOML"), "{reason}");
    let (line, reason, _) = mapping_error(resolve(&GOOD.replacen(
        "position = 1.0",
        "position = -1.0",
        1,
    )));
    assert_eq!((line, reason.as_str()), (9, "`position` is not a weight"));
    let (_, reason, _) = mapping_error(resolve(
        &GOOD.replace("size = [0.23, 0.13]", "size = [0.23]"),
    ));
    assert_eq!(reason, "`size` is not two positive lengths");
}

#[test]
fn a_robot_without_a_built_in_mapping_is_told_to_write_one() {
    match MappingSpec::built_in("talos") {
        Err(RetargetError::Mapping { reason, help, .. }) => {
            assert_eq!(reason, "no built-in mapping for the robot `talos`");
            assert!(help.contains("--map"), "{help}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn malformed_captures_name_the_file_and_line() {
    let error = |text: &str| match Capture::from_bvh(text, "dance.bvh", &CaptureOptions::default())
    {
        Err(RetargetError::Capture {
            file, line, reason, ..
        }) => {
            assert_eq!(file, "dance.bvh");
            (line, reason)
        }
        other => panic!("{other:?}"),
    };
    assert_eq!(
        error(&CAPTURE.replace("OFFSET 10 0 0", "OFFSET 10 0")),
        (8, "`OFFSET` needs three numbers".to_string())
    );
    assert_eq!(
        error(&CAPTURE.replace("Xrotation Yrotation\n    End", "Xrot Yrotation\n    End")).0,
        9
    );
    assert_eq!(
        error(&CAPTURE.replace("0 90 0 0 0 0 10 0 0", "0 90 0 0 0 0 10 0 x")),
        (19, "`x` is not a number".to_string())
    );
    assert!(error(&CAPTURE.replace("Frames: 1", "Frames: 2"))
        .1
        .contains("has 1 frames"));
}
