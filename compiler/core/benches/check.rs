//! Benchmark of `sotc check` on a generated ten-minute piece (over 5,000 lines and 500
//! timeline events): parsing alone, parsing with the checks, and formatting.
//!
//! Run with `cargo bench -p sot-compiler --bench check`. The target is under 50 ms per check.

use std::fmt::Write;

/// The number of position tasks of the generated piece.
const TASKS: usize = 40;
/// The number of timeline entries: one every half second for ten minutes.
const ENTRIES: usize = 1200;

/// Generates a ten-minute piece in which each hand-like task follows a short spline in turn.
fn ten_minute_piece() -> String {
    let mut piece = String::new();
    piece.push_str("## A generated ten-minute piece for the benchmark of `sotc check`.\n");
    piece.push_str(
        "robot rb = urdf \"../models/humanoid30/humanoid30.urdf\" { base: free_flyer }\n\n",
    );
    for index in 0..TASKS {
        let _ = writeln!(piece, "let amplitude_{index} = {} cm", 1 + index % 7);
    }
    piece.push_str("frame lsole = rb.frame(\"l_sole\")\nframe rsole = rb.frame(\"r_sole\")\n");
    for index in 0..TASKS {
        let side = if index % 2 == 0 { "l" } else { "r" };
        let _ = writeln!(
            piece,
            "frame point_{index} = rb.frame(\"{side}_hand\") + translate(0 m, 0 m, {} mm) + rpy(0 deg, {} deg, 0 deg)",
            index,
            index % 90
        );
    }
    piece.push_str("contact left_foot = plane(lsole) { size: 23 cm x 13 cm, friction: 0.8, normal_force: 5 N .. 800 N }\n");
    piece.push_str("contact right_foot = plane(rsole) { size: 23 cm x 13 cm, friction: 0.8, normal_force: 5 N .. 800 N }\n");
    piece.push_str("task com = com(axes: xy) { kp: 30, ref: above(left_foot, right_foot) }\n");
    piece.push_str("task posture = posture(rb.joints) { kp: 10, ref: initial }\n");
    for index in 0..TASKS {
        let _ = writeln!(
            piece,
            "task point_task_{index} = position(point_{index}) {{\n    kp: {},\n    kv: {},\n    ref: initial,\n}}",
            50 + index,
            10 + index % 5
        );
    }
    piece
        .push_str("limit joints = joint_position within urdf\nlimit torque = torque within urdf\n");
    piece.push_str("stack main {\n    level joints, torque\n    level com\n");
    for chunk in (0..TASKS).collect::<Vec<_>>().chunks(8) {
        let names: Vec<String> = chunk
            .iter()
            .map(|index| format!("point_task_{index} weight 0.{}", 1 + index % 9))
            .collect();
        let _ = writeln!(piece, "    level {}", names.join(", "));
    }
    piece.push_str("    level posture\n}\n\ntimeline {\n    at 0 s: contact left_foot, right_foot; stack main\n");
    for entry in 0..ENTRIES {
        let start = 1.0 + entry as f64 * 0.5;
        let task = entry % TASKS;
        let _ = writeln!(
            piece,
            "    from {start} s to {} s: point_task_{task} follows spline cubic {{\n        0 s: initial,\n        0.2 s: initial + (0 m, amplitude_{task}, 0 m),\n        0.4 s: initial,\n    }}",
            start + 0.4
        );
    }
    let _ = writeln!(piece, "    at {} s: end\n}}", 2.0 + ENTRIES as f64 * 0.5);
    piece
}

fn main() {
    let piece = ten_minute_piece();
    let lines = piece.lines().count();
    assert!(lines >= 5000, "the piece has {lines} lines");
    let checked = sot_compiler::check_source(&piece);
    assert!(
        checked.problems.is_empty(),
        "the generated piece must check clean: {:?}",
        checked.problems.first()
    );
    let events: usize = checked
        .piece
        .items
        .iter()
        .map(|item| match &item.kind {
            sot_lang::ast::ItemKind::Timeline(timeline) => timeline
                .entries
                .iter()
                .map(|entry| entry.actions.len())
                .sum(),
            _ => 0,
        })
        .sum();
    assert!(events >= 500, "the piece has {events} events");
    println!(
        "generated piece: {lines} lines, {events} timeline events, {} bytes",
        piece.len()
    );
    divan::main();
}

/// Parsing alone.
#[divan::bench]
fn parse(bencher: divan::Bencher) {
    let piece = ten_minute_piece();
    bencher.bench(|| sot_lang::parse(divan::black_box(&piece)));
}

/// What `sotc check` does per file: parsing and every check.
#[divan::bench]
fn check(bencher: divan::Bencher) {
    let piece = ten_minute_piece();
    bencher.bench(|| sot_compiler::check_source(divan::black_box(&piece)));
}

/// What `sotc fmt` does per file.
#[divan::bench]
fn format(bencher: divan::Bencher) {
    let piece = ten_minute_piece();
    bencher.bench(|| sot_lang::format::format_source(divan::black_box(&piece)));
}
