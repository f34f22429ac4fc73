//! Helpers shared by the CLI test files: run the binary, expect one-line
//! failures, parse JSON, find problem files.
#![allow(dead_code)]

use std::process::{Command, Output};

pub fn rlsp(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_rlsp"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// Runs a command expected to fail; returns its one-line stderr.
pub fn fails(args: &[&str]) -> String {
    let out = rlsp(args);
    assert!(!out.status.success(), "{args:?} succeeded");
    assert_eq!(out.status.code(), Some(2), "{args:?}: exit status");
    assert!(out.stdout.is_empty(), "{args:?} printed to stdout");
    let err = String::from_utf8(out.stderr).unwrap();
    assert_eq!(
        err.trim_end().lines().count(),
        1,
        "{args:?}: not one line: {err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    err
}

/// Runs `command` (arguments separated by spaces) expecting it to fail
/// with one line on stderr that says `expected`.
pub fn refuses(command: &str, expected: &str) {
    let args: Vec<&str> = command.split_whitespace().collect();
    let err = fails(&args);
    assert!(err.contains(expected), "{command}: {err}");
}

pub fn json(args: &[&str]) -> serde_json::Value {
    let out = rlsp(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

/// A shipped problem file, by absolute path.
pub fn problem_file(file: &str) -> String {
    format!("{}/../../problems/{file}", env!("CARGO_MANIFEST_DIR"))
}

/// Writes `text` to a fresh file under the temp directory.
pub fn temp_file(name: &str, text: &str) -> String {
    let dir = std::env::temp_dir().join(format!("rlsp-cli-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}
