//! Malformed C3D and marker CSV files, and marker mappings with mistakes: each error names the
//! file, the byte offset or the line, what was expected and the fix.

mod support;

use sot_retarget::{c3d, marker_csv, markers, CaptureOptions, MappingSpec, RetargetError};

fn variant() -> Vec<u8> {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/markers/variant_intel_int.c3d");
    std::fs::read(path).expect("fixture")
}

fn binary_error(bytes: &[u8]) -> (usize, String, String) {
    match c3d::read(bytes, "take.c3d") {
        Err(RetargetError::Binary {
            file,
            offset,
            reason,
            help,
        }) => {
            assert_eq!(file, "take.c3d");
            (offset, reason, help)
        }
        other => panic!("expected a binary capture error, got {other:?}"),
    }
}

#[test]
fn a_file_without_the_c3d_key_is_named_at_byte_1() {
    let mut bytes = variant();
    bytes[1] = b'I';
    let (offset, reason, _) = binary_error(&bytes);
    assert_eq!(offset, 1);
    assert_eq!(reason, "the second byte is 0x49, not the C3D key 0x50");
}

#[test]
fn an_unknown_processor_type_is_named_at_its_byte() {
    let mut bytes = variant();
    bytes[512 + 3] = 90;
    let (offset, reason, _) = binary_error(&bytes);
    assert_eq!(offset, 515);
    assert_eq!(
        reason,
        "the processor type is 90, not 84 (Intel), 85 (DEC) or 86 (MIPS)"
    );
}

#[test]
fn a_truncated_data_section_says_how_many_bytes_it_needs() {
    let bytes = variant();
    let (offset, reason, help) = binary_error(&bytes[..1100]);
    assert_eq!(offset, 1100);
    assert!(
        reason.starts_with("the data section from byte 1024 holds 76 bytes, not the 192"),
        "{reason}"
    );
    assert!(help.contains("truncated"), "{help}");
}

#[test]
fn a_file_cut_in_its_parameters_names_the_byte() {
    let bytes = variant();
    let (offset, reason, _) = binary_error(&bytes[..530]);
    assert!(offset <= 530, "{offset}");
    assert!(
        reason.starts_with("the file ends at byte 530 inside"),
        "{reason}"
    );
}

fn csv_error(text: &str) -> (usize, String, String) {
    match marker_csv::read(text, "take.csv") {
        Err(RetargetError::Capture {
            file,
            line,
            reason,
            help,
        }) => {
            assert_eq!(file, "take.csv");
            (line, reason, help)
        }
        other => panic!("expected a capture error, got {other:?}"),
    }
}

const CSV: &str =
    "# a take\ntime,A_x,A_y,A_z,B_x,B_y,B_z\n0.0,1,2,3,4,5,6\n0.01,1,2,3,4,5,6\n0.02,1,2,3,,,\n";

#[test]
fn a_good_marker_csv_reads_with_its_gap() {
    let m = marker_csv::read(CSV, "take.csv").expect("reads");
    assert_eq!(m.names, ["A", "B"]);
    assert_eq!(m.nframes(), 3);
    assert!(m.p[5].x.is_nan());
    assert_eq!(m.unit, None);
}

#[test]
fn a_header_without_three_columns_per_marker_is_named() {
    let (line, reason, help) = csv_error(&CSV.replace("B_y,B_z", "B_z,B_y"));
    assert_eq!(line, 2);
    assert_eq!(
        reason,
        "columns 5 to 7 are `B_x,B_z,B_y`, not the x, y and z of one marker"
    );
    assert_eq!(
        help,
        "write three columns per marker: `LASI_x,LASI_y,LASI_z`"
    );
}

#[test]
fn a_field_that_is_no_number_names_its_line_and_field() {
    let (line, reason, _) = csv_error(&CSV.replace("0.01,1,2,3,4,5", "0.01,1,2,3,4,five"));
    assert_eq!(line, 4);
    assert_eq!(reason, "field 6 is `five`, not a number");
}

#[test]
fn a_short_row_and_an_uneven_step_are_named() {
    let (line, reason, _) = csv_error(&CSV.replace("0.01,1,2,3,4,5,6", "0.01,1,2,3"));
    assert_eq!(
        (line, reason.as_str()),
        (4, "the row has 4 fields, not the header's 7")
    );
    let (line, reason, _) = csv_error(&CSV.replace("0.02,", "0.05,"));
    assert_eq!(line, 4);
    assert_eq!(
        reason,
        "the time step 0.010000 s differs from the mean step 0.025000 s"
    );
}

#[test]
fn an_unknown_unit_is_named() {
    let text = CSV.replace("A_x,", "A_x [ft],");
    let (line, reason, _) = csv_error(&text);
    assert_eq!(line, 2);
    assert_eq!(reason, "the unit `ft` is not `mm`, `cm`, `m` or `in`");
}

const MAPPING: &str = "[feet]\nleft = \"l_sole\"\nright = \"r_sole\"\nsize = [0.23, 0.13]\n\n[[target]]\nframe = \"l_ankle_roll\"\nmarker = \"A\"\nposition = 1.0\n\n[[target]]\nframe = \"r_ankle_roll\"\nmarker = \"B\"\nposition = 1.0\n";

fn mapping_error(mapping: &str, csv: &str) -> (usize, String, String) {
    let model = support::humanoid30();
    let m = marker_csv::read(csv, "take.csv").expect("reads");
    let spec = MappingSpec::parse(mapping, "markers.toml").expect("parses");
    match markers::capture(&spec, &model, &m, &CaptureOptions::default()) {
        Err(RetargetError::Mapping {
            file,
            line,
            reason,
            help,
        }) => {
            assert_eq!(file, "markers.toml");
            (line, reason, help)
        }
        other => panic!("expected a mapping error, got {other:?}"),
    }
}

#[test]
fn a_misspelt_marker_suggests_the_marker() {
    let csv = CSV.replace("B_", "LKNE_");
    let (line, reason, help) = mapping_error(&MAPPING.replace("\"B\"", "\"LKEN\""), &csv);
    assert_eq!(line, 11);
    assert_eq!(reason, "the capture has no marker `LKEN`");
    assert_eq!(help, "did you mean `LKNE`?");
}

#[test]
fn an_orientation_from_one_marker_and_a_skeleton_joint_are_refused() {
    let text = MAPPING.replacen("position = 1.0", "position = 1.0\norientation = 1.0", 1);
    let (line, reason, help) = mapping_error(&text, CSV);
    assert_eq!(line, 6);
    assert_eq!(
        reason,
        "the target of `l_ankle_roll` has an orientation weight but 1 marker(s)"
    );
    assert!(help.starts_with("give three markers"), "{help}");
    let (_, reason, _) = mapping_error(&MAPPING.replace("marker = \"A\"", "joint = \"A\""), CSV);
    assert_eq!(
        reason,
        "the target of `l_ankle_roll` names a skeleton's joint, but the capture is of markers"
    );
}

#[test]
fn a_marker_never_seen_is_named() {
    let csv = "time,A_x,A_y,A_z,B_x,B_y,B_z\n0.0,1,2,3,,,\n0.01,1,2,3,,,\n";
    let (line, reason, _) = mapping_error(MAPPING, csv);
    assert_eq!(line, 11);
    assert_eq!(
        reason,
        "the marker `B` is not seen in any frame of the capture"
    );
}
