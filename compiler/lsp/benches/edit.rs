//! Latency of the language server on a generated ten-minute piece (over 5,000 lines, 1,200
//! timeline entries), measured as an editor sees it, over the in-memory connection: the
//! diagnostics after a one-character edit (time to `publishDiagnostics`, the debounce
//! subtracted), with the processor time those edits took (which a busy machine does not
//! inflate), and a completion (request to response). Targets: 50 ms and 20 ms.
//!
//! Run with `cargo bench -p sot-lsp --bench edit`.

#[path = "../tests/support/mod.rs"]
mod support;

use std::time::{Duration, Instant};

use serde_json::json;
use support::{piece_uri, position_of, Client};

#[path = "../../core/benches/ten_minute/mod.rs"]
mod ten_minute;
use ten_minute::ten_minute_piece;

/// The number of timed edits and completions.
const SAMPLES: usize = 30;

/// The processor time of this process (the server's thread and the client's), from the
/// scheduler's per-thread figures: on a busy machine the wall time measures the other
/// processes too, the processor time only the work. `None` where `/proc` does not say.
fn cpu_time() -> Option<Duration> {
    let mut total = 0u64;
    for task in std::fs::read_dir("/proc/self/task").ok()? {
        let stat = std::fs::read_to_string(task.ok()?.path().join("schedstat")).ok()?;
        total += stat.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(Duration::from_nanos(total))
}

/// Prints the median and maximum of `samples` against `target`.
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
    let mut cpu = Vec::new();
    for sample in 0..SAMPLES {
        let start = Instant::now();
        let cpu_start = cpu_time();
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
        if let (Some(before), Some(after)) = (cpu_start, cpu_time()) {
            cpu.push(after.saturating_sub(before));
        }
        assert_eq!(diagnostics.len(), first.len(), "{diagnostics:?}");
        edits.push(elapsed.saturating_sub(sot_lsp::DEBOUNCE));
    }
    summary(
        "diagnostics after a one-character edit (debounce subtracted)",
        Duration::from_millis(50),
        edits,
    );
    if cpu.len() == SAMPLES {
        summary(
            "processor time of the same edits (server and client)",
            Duration::from_millis(50),
            cpu,
        );
    }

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
