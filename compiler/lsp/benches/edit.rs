//! Latency of the language server on a generated ten-minute piece (over 5,000 lines, 1,200
//! timeline entries), measured as an editor sees it, over the in-memory connection: the
//! diagnostics after a one-character edit (time to `publishDiagnostics`, the debounce
//! subtracted) and a completion (request to response). Targets: 50 ms and 20 ms.
//!
//! Run with `cargo bench -p sot-lsp --bench edit`.

#[path = "../tests/support/mod.rs"]
mod support;

use std::fmt::Write;
use std::time::{Duration, Instant};

use serde_json::json;
use support::{piece_uri, position_of, Client};

/// The frames the generated tasks control, in turn.
const FRAMES: &[&str] = &[
    "l_hand",
    "r_hand",
    "gaze",
    "l_wrist_ft",
    "r_wrist_ft",
    "imu",
];
/// The number of position tasks of the generated piece.
const TASKS: usize = 24;
/// The number of timeline entries: one every half second for ten minutes.
const ENTRIES: usize = 1200;
/// The number of timed edits and completions.
const SAMPLES: usize = 30;

/// The ten-minute piece of `compiler/core/benches/compile.rs`, generated the same way: each
/// position task follows a short spline in turn.
fn ten_minute_piece() -> String {
    let mut piece = String::new();
    piece.push_str("## A generated ten-minute piece for the benchmark of `sotc lsp`.\n");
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
    }
    let _ = writeln!(piece, "    at {} s: end\n}}", 2.0 + ENTRIES as f64 * 0.5);
    piece
}

fn summary(name: &str, target: Duration, mut samples: Vec<Duration>) {
    samples.sort();
    let median = samples[samples.len() / 2];
    let max = samples[samples.len() - 1];
    println!(
        "{name}: median {:.1} ms, max {:.1} ms over {} samples (target {} ms)",
        median.as_secs_f64() * 1e3,
        max.as_secs_f64() * 1e3,
        samples.len(),
        target.as_millis()
    );
}

fn main() {
    let piece = ten_minute_piece();
    println!(
        "generated piece: {} lines, {} bytes",
        piece.lines().count(),
        piece.len()
    );
    let mut client = Client::start();
    let uri = piece_uri("lsp_bench.sot");
    // The generated piece has no error; it has budget warnings (levels below the 24 degrees of
    // freedom the ones above take), which are published after each edit like any diagnostic.
    let first = client.open(&uri, &piece);
    let errors = first
        .iter()
        .filter(|diagnostic| diagnostic["severity"] == 1)
        .count();
    assert_eq!(errors, 0, "the piece has no error: {first:?}");

    // One-character edits: the gain of the first task, 50 -> 51 -> 50 ..., each followed by
    // its diagnostics.
    let digit = position_of(&piece, "kp: 50", 5);
    let mut edits = Vec::new();
    for sample in 0..SAMPLES {
        let start = Instant::now();
        client.notify(
            "textDocument/didChange",
            json!({
                "textDocument": { "uri": uri, "version": sample + 2 },
                "contentChanges": [{
                    "range": { "start": digit, "end": { "line": digit["line"], "character": digit["character"].as_u64().unwrap_or(0) + 1 } },
                    "text": if sample % 2 == 0 { "1" } else { "0" },
                }],
            }),
        );
        let diagnostics = client.diagnostics(&uri);
        let elapsed = start.elapsed();
        assert_eq!(diagnostics.len(), first.len(), "{diagnostics:?}");
        edits.push(elapsed.saturating_sub(sot_lsp::DEBOUNCE));
    }
    summary(
        "diagnostics after a one-character edit (debounce subtracted)",
        Duration::from_millis(50),
        edits,
    );

    // Completion of a level's entry, in the stack.
    let level = position_of(&piece, "    level com\n", 10);
    let mut completions = Vec::new();
    for _ in 0..SAMPLES {
        let start = Instant::now();
        let answer = client.request(
            "textDocument/completion",
            json!({ "textDocument": { "uri": uri }, "position": level }),
        );
        completions.push(start.elapsed());
        assert!(answer.as_array().is_some_and(|items| !items.is_empty()));
    }
    summary("completion", Duration::from_millis(20), completions);

    // Completion inside `rb.frame("`, the URDF's names.
    let inside = position_of(&piece, "rb.frame(\"l_sole", 10);
    let mut urdf = Vec::new();
    for _ in 0..SAMPLES {
        let start = Instant::now();
        client.request(
            "textDocument/completion",
            json!({ "textDocument": { "uri": uri }, "position": inside }),
        );
        urdf.push(start.elapsed());
    }
    summary("completion of URDF names", Duration::from_millis(20), urdf);
    client.shutdown();
}
