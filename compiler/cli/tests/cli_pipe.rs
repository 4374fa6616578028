//! `sotc` ends quietly, without a panic, when the reader of its output closes the pipe.

use std::io::Read;
use std::process::{Command, Stdio};

/// States enough that the output of `sotc model eval` overflows any pipe buffer.
const STATES: usize = 200;

#[test]
fn a_closed_output_pipe_ends_the_command_without_a_panic() {
    let urdf = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../models/humanoid30/humanoid30.urdf"
    );
    let (nq, nv) = (37, 36);
    let mut q = vec![0.0; nq];
    q[6] = 1.0;
    let state = format!(
        r#"{{"q": {q:?}, "v": {v:?}, "a": {v:?}, "tau": {v:?}}}"#,
        v = vec![0.0; nv]
    );
    let states = format!("[{}]", vec![state; STATES].join(","));
    let path = std::env::temp_dir().join(format!("sotc-pipe-{}.json", std::process::id()));
    std::fs::write(&path, states).expect("the states file is written");

    let mut child = Command::new(env!("CARGO_BIN_EXE_sotc"))
        .args(["model", "eval", urdf, "--base", "free-flyer", "--states"])
        .arg(&path)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sotc starts");
    let mut first = [0u8; 16];
    child
        .stdout
        .take()
        .expect("stdout is piped")
        .read_exact(&mut first)
        .expect("sotc prints something");
    // The read end is dropped here, as `head -c 16` would do.
    let output = child.wait_with_output().expect("sotc ends");
    std::fs::remove_file(&path).ok();
    let stderr = String::from_utf8_lossy(&output.stderr);
    assert!(
        !stderr.contains("panicked"),
        "sotc panicked on a closed pipe:\n{stderr}"
    );
    assert!(
        !stderr.contains("error"),
        "sotc reported an error:\n{stderr}"
    );
}
