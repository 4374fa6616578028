//! The generated ten-minute piece (over 5,000 lines, 1,200 timeline entries) of the benchmarks
//! of `sotc compile` and of `sotc lsp`, one generator for both (`#[path]` modules).

#![allow(dead_code)] // each benchmark uses a part

use std::fmt::Write;

/// The frames the generated tasks control, in turn.
pub const FRAMES: &[&str] = &[
    "l_hand",
    "r_hand",
    "gaze",
    "l_wrist_ft",
    "r_wrist_ft",
    "imu",
];
/// The number of position tasks of the generated piece.
pub const TASKS: usize = 24;
/// The number of timeline entries: one every half second for ten minutes.
pub const ENTRIES: usize = 1200;

/// Generates a ten-minute piece: each position task follows a short spline in turn, and every
/// tenth entry inserts or removes a task.
pub fn ten_minute_piece() -> String {
    let mut piece = String::new();
    piece.push_str("## A generated ten-minute piece for the benchmarks of sot.\n");
    piece.push_str(
        "robot rb = urdf \"../models/humanoid30/humanoid30.urdf\" { base: free_flyer }\n\n",
    );
    for index in 0..TASKS {
        let _ = writeln!(piece, "let amplitude_{index} = {} cm", 1 + index % 7);
    }
    piece.push_str("frame lsole = rb.frame(\"l_sole\")\nframe rsole = rb.frame(\"r_sole\")\n");
    for (index, frame) in FRAMES.iter().enumerate() {
        let _ = writeln!(piece, "frame f_{index} = rb.frame(\"{frame}\")");
    }
    piece.push_str("contact left_foot = plane(lsole) { size: 23 cm x 13 cm, friction: 0.8, normal_force: 5 N .. 800 N }\n");
    piece.push_str("contact right_foot = plane(rsole) { size: 23 cm x 13 cm, friction: 0.8, normal_force: 5 N .. 800 N }\n");
    piece.push_str("task com = com(axes: xy) { kp: 30, ref: above(left_foot, right_foot) }\n");
    piece.push_str("task posture = posture(rb.joints) { kp: 10, ref: initial }\n");
    piece.push_str("task extra = position(f_0) { kp: 40 }\n");
    for index in 0..TASKS {
        let _ = writeln!(
            piece,
            "task point_task_{index} = position(f_{}) {{\n    kp: {},\n    kv: {},\n    ref: initial,\n}}",
            index % FRAMES.len(),
            50 + index,
            10 + index % 5
        );
    }
    piece
        .push_str("limit joints = joint_position within urdf\nlimit torque = torque within urdf\n");
    piece.push_str("stack main {\n    level joints, torque\n    level com\n");
    for chunk in (0..TASKS).collect::<Vec<_>>().chunks(4) {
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
        if entry % 10 == 5 {
            if entry % 20 == 5 {
                let _ = writeln!(
                    piece,
                    "    at {} s: insert extra with com over 100 ms",
                    start + 0.1
                );
            } else {
                let _ = writeln!(piece, "    at {} s: remove extra over 100 ms", start + 0.1);
            }
        }
    }
    let _ = writeln!(piece, "    at {} s: end\n}}", 2.0 + ENTRIES as f64 * 0.5);
    piece
}
