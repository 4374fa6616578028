//! The VS Code extension (`editors/vscode/`), built and packaged with the npm tooling as a user
//! does: `npm ci`, its grammar test (`npm test`: the TextMate grammar through VS Code's own
//! tokenizer, every keyword of the language highlighted, every example tokenized), and
//! `npm run package`, whose `.vsix` must hold the compiled client, the grammar and the manifest.
//! Needs Node.js and npm (`.ci/run` installs them when absent) and the npm registry for `npm ci`.

use std::path::{Path, PathBuf};
use std::process::Command;

fn extension_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../editors/vscode")
}

fn npm(dir: &Path, args: &[&str]) -> String {
    let output = Command::new("npm")
        .args(args)
        .current_dir(dir)
        .env("NO_UPDATE_NOTIFIER", "1")
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run `npm {}`: {e}; install Node.js and npm",
                args.join(" ")
            )
        });
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&output.stdout),
        String::from_utf8_lossy(&output.stderr)
    );
    assert!(
        output.status.success(),
        "`npm {}` failed:\n{text}",
        args.join(" ")
    );
    text
}

#[test]
fn the_extension_builds_passes_its_grammar_test_and_packages() {
    let dir = extension_dir();
    if !dir.join("node_modules/vscode-textmate").exists() {
        npm(&dir, &["ci", "--no-audit", "--no-fund"]);
    }
    let tested = npm(&dir, &["test"]);
    assert!(tested.contains("checks passed"), "{tested}");
    let version = {
        let manifest: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(dir.join("package.json")).expect("package.json"),
        )
        .expect("package.json is JSON");
        manifest["version"].as_str().expect("a version").to_string()
    };
    let vsix = dir.join(format!("sot-{version}.vsix"));
    let _ = std::fs::remove_file(&vsix);
    npm(&dir, &["run", "package"]);
    // A .vsix is a zip archive: list it with Python's standard zipfile module.
    let listing = Command::new("python3")
        .args(["-m", "zipfile", "-l"])
        .arg(&vsix)
        .output()
        .expect("python3 lists the archive");
    assert!(listing.status.success(), "{vsix:?} is not a zip archive");
    let listing = String::from_utf8_lossy(&listing.stdout);
    for file in [
        "extension/package.json",
        "extension/out/extension.js",
        "extension/syntaxes/sot.tmLanguage.json",
        "extension/language-configuration.json",
        "extension/node_modules/vscode-languageclient/package.json",
    ] {
        assert!(
            listing.contains(file),
            "the package lacks `{file}`:\n{listing}"
        );
    }
    assert!(
        !listing.contains("extension/src/") && !listing.contains("extension/test/"),
        "sources and tests are not shipped:\n{listing}"
    );
}
