//! `sotc lsp` as editors run it: a process speaking LSP on stdin and stdout. One test frames
//! the JSON-RPC messages by hand; the other has Neovim's built-in client (Debian's `neovim`,
//! installed by `.ci/run`) open a piece with an error and receive its diagnostic.

use std::io::{BufRead, BufReader, Read, Write};
use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::time::Duration;

use serde_json::{json, Value};

fn root() -> PathBuf {
    std::fs::canonicalize(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../.."))
        .expect("the repository root")
}

/// A piece with one error: the frame `l_sol` is not in the URDF (`l_sole` is), on line 3.
fn misspelt_piece() -> String {
    let urdf = root().join("models/humanoid30/humanoid30.urdf");
    format!(
        "## A piece with one misspelt frame.\nrobot rb = urdf \"{}\" {{ base: free_flyer }}\n\nframe lsole = rb.frame(\"l_sol\")\ncontact left_foot = plane(lsole) {{ size: 23 cm x 13 cm, friction: 0.8 }}\ntask com = com(axes: xy) {{ kp: 30 }}\nstack main {{\n    level com\n}}\ntimeline {{\n    at 0 s: contact left_foot; stack main\n    at 2 s: end\n}}\n",
        urdf.display()
    )
}

fn scratch(name: &str, text: &str) -> PathBuf {
    let directory = std::env::temp_dir().join(format!("sotc-lsp-test-{}", std::process::id()));
    std::fs::create_dir_all(&directory).expect("a scratch directory");
    let path = directory.join(name);
    std::fs::write(&path, text).expect("a scratch file");
    path
}

fn write_message(stdin: &mut impl Write, message: &Value) {
    let body = message.to_string();
    write!(stdin, "Content-Length: {}\r\n\r\n{body}", body.len()).expect("the server reads");
    stdin.flush().expect("the server reads");
}

fn read_message(stdout: &mut impl BufRead) -> Value {
    let mut length = 0;
    loop {
        let mut line = String::new();
        stdout.read_line(&mut line).expect("a header line");
        assert!(!line.is_empty(), "the server closed its output");
        let line = line.trim_end();
        if line.is_empty() {
            break;
        }
        if let Some(value) = line.strip_prefix("Content-Length: ") {
            length = value.parse().expect("a length");
        }
    }
    let mut body = vec![0; length];
    stdout.read_exact(&mut body).expect("the body");
    serde_json::from_slice(&body).expect("JSON")
}

#[test]
fn lsp_over_stdio_publishes_the_diagnostic_of_an_opened_piece_and_exits_zero() {
    let piece = misspelt_piece();
    let path = scratch("stdio.sot", &piece);
    let mut server = Command::new(env!("CARGO_BIN_EXE_sotc"))
        .arg("lsp")
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
        .expect("sotc lsp starts");
    let mut stdin = server.stdin.take().expect("stdin");
    let mut stdout = BufReader::new(server.stdout.take().expect("stdout"));
    write_message(
        &mut stdin,
        &json!({ "jsonrpc": "2.0", "id": 1, "method": "initialize", "params": { "capabilities": {} } }),
    );
    let initialized = read_message(&mut stdout);
    assert_eq!(initialized["id"], 1);
    assert!(initialized["result"]["capabilities"]["hoverProvider"] == true);
    write_message(
        &mut stdin,
        &json!({ "jsonrpc": "2.0", "method": "initialized", "params": {} }),
    );
    let uri = format!("file://{}", path.display());
    write_message(
        &mut stdin,
        &json!({ "jsonrpc": "2.0", "method": "textDocument/didOpen", "params": {
            "textDocument": { "uri": uri, "languageId": "sot", "version": 1, "text": piece } } }),
    );
    let published = loop {
        let message = read_message(&mut stdout);
        if message["method"] == "textDocument/publishDiagnostics" {
            break message;
        }
    };
    let diagnostics = published["params"]["diagnostics"]
        .as_array()
        .expect("diagnostics");
    assert_eq!(diagnostics.len(), 1, "{diagnostics:?}");
    assert_eq!(diagnostics[0]["code"], "E0501");
    assert_eq!(diagnostics[0]["range"]["start"]["line"], 3);
    write_message(
        &mut stdin,
        &json!({ "jsonrpc": "2.0", "id": 2, "method": "shutdown", "params": null }),
    );
    let shutdown = read_message(&mut stdout);
    assert_eq!(shutdown["id"], 2);
    write_message(
        &mut stdin,
        &json!({ "jsonrpc": "2.0", "method": "exit", "params": null }),
    );
    drop(stdin);
    let status = server.wait().expect("sotc lsp exits");
    assert!(status.success(), "{status}");
}

/// Neovim, or why the test cannot run: set `SOT_SKIP_NVIM=1` to skip it knowingly where
/// Neovim is not installed (CI installs it, and never sets the variable).
fn neovim() -> Option<&'static str> {
    let found = Command::new("nvim")
        .arg("--version")
        .output()
        .is_ok_and(|output| output.status.success());
    if found {
        return Some("nvim");
    }
    assert!(
        std::env::var_os("SOT_SKIP_NVIM").is_some(),
        "Neovim is not installed: `apt-get install -y neovim` (as .ci/run does), or set \
         SOT_SKIP_NVIM=1 to skip this test knowingly"
    );
    None
}

#[test]
fn neovim_receives_the_diagnostic_of_a_piece_with_an_error() {
    let Some(nvim) = neovim() else {
        return;
    };
    let piece = scratch("neovim.sot", &misspelt_piece());
    let out = piece.with_file_name("neovim.out");
    let _ = std::fs::remove_file(&out);
    let script = root().join("editors/neovim/diagnostics_check.lua");
    let mut child = Command::new(nvim)
        .args(["--headless", "--clean", "-c"])
        .arg(format!("luafile {}", script.display()))
        .env("SOT_NVIM_SOTC", env!("CARGO_BIN_EXE_sotc"))
        .env("SOT_NVIM_PIECE", &piece)
        .env("SOT_NVIM_OUT", &out)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("nvim starts");
    // The script waits up to 30 s for diagnostics; give Neovim a little more before failing.
    let mut waited = Duration::ZERO;
    while child.try_wait().expect("nvim's status").is_none() {
        assert!(waited < Duration::from_secs(60), "nvim did not finish");
        std::thread::sleep(Duration::from_millis(100));
        waited += Duration::from_millis(100);
    }
    let mut stderr = String::new();
    if let Some(mut pipe) = child.stderr.take() {
        let _ = pipe.read_to_string(&mut stderr);
    }
    let written = std::fs::read_to_string(&out)
        .unwrap_or_else(|error| panic!("nvim wrote no result ({error}); stderr: {stderr}"));
    let lines: Vec<&str> = written.lines().collect();
    assert_eq!(lines.len(), 1, "{written}");
    // Neovim's lines and columns are 0-based: line 3 is `frame lsole = rb.frame("l_sol")`,
    // and column 23 is the opening quote of `"l_sol"`.
    assert!(
        lines[0].starts_with("3:23:E0501:") && lines[0].contains("l_sol"),
        "{written}"
    );
}
