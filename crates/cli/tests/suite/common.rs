//! Helpers shared by the integration tests: run the binary, read its JSON, check one-line errors.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The binary under test.
pub fn exe() -> &'static str {
    env!("CARGO_BIN_EXE_bucklebot")
}

/// Runs the binary with `args`.
pub fn bucklebot(args: &[&str]) -> Output {
    match Command::new(exe()).args(args).output() {
        Ok(out) => out,
        Err(e) => panic!("cannot run bucklebot: {e}"),
    }
}

/// Stdout of a successful run.
pub fn stdout(out: &Output) -> String {
    assert!(
        out.status.success(),
        "status {:?}, stderr: {}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// Parses `text` as JSON.
pub fn parse_json(text: &str) -> serde_json::Value {
    match serde_json::from_str(text) {
        Ok(v) => v,
        Err(e) => panic!("not JSON ({e}): {text}"),
    }
}

/// The JSON printed by a successful run.
pub fn json(args: &[&str]) -> serde_json::Value {
    parse_json(&stdout(&bucklebot(args)))
}

/// A number field.
pub fn field(v: &serde_json::Value, key: &str) -> f64 {
    match v.get(key).and_then(serde_json::Value::as_f64) {
        Some(x) => x,
        None => panic!("field {key} missing or not a number in {v}"),
    }
}

/// A non-negative integer field.
pub fn count(v: &serde_json::Value, key: &str) -> usize {
    match v.get(key).and_then(serde_json::Value::as_u64) {
        Some(x) => x as usize,
        None => panic!("field {key} missing or not a count in {v}"),
    }
}

/// Bad input: status 2, exactly one line on stderr containing `expect`, nothing on stdout.
pub fn assert_usage_error(out: &Output, what: &str, expect: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{what}: stderr {stderr}");
    assert_eq!(stderr.lines().count(), 1, "{what}: stderr {stderr:?}");
    assert!(stderr.ends_with('\n'), "{what}: stderr {stderr:?}");
    assert!(!stderr.contains("panicked"), "{what}: {stderr}");
    assert!(stderr.starts_with("bucklebot: error: "), "{what}: {stderr}");
    assert!(stderr.contains(expect), "{what}: expected {expect:?} in {stderr}");
    assert!(out.stdout.is_empty(), "{what}: stdout {:?}", String::from_utf8_lossy(&out.stdout));
}

/// A fresh, empty scratch directory for one test.
pub fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("bucklebot-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    if let Err(e) = std::fs::create_dir_all(&dir) {
        panic!("cannot create {}: {e}", dir.display());
    }
    dir
}

/// The repository's scenarios/ folder.
pub fn scenarios_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenarios")
}

/// Reads a file.
pub fn read(path: &Path) -> String {
    match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => panic!("cannot read {}: {e}", path.display()),
    }
}

/// A CSV file: its header and rows of numbers. Every complete line (ending in a newline) must
/// have the header's number of fields, each a finite number; a last line without its newline
/// (a write cut by SIGKILL) is dropped when `allow_partial_tail`.
pub fn read_csv(path: &Path, allow_partial_tail: bool) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = read(path);
    let mut lines: Vec<&str> = text.split('\n').collect();
    // After the last newline: "" for a complete file, else a partial line.
    let tail = lines.pop().unwrap_or("");
    assert!(allow_partial_tail || tail.is_empty(), "{}: last line has no newline: {tail:?}", path.display());
    let mut lines = lines.into_iter();
    let header: Vec<String> = lines.next().unwrap_or("").split(',').map(str::to_string).collect();
    assert!(header.len() >= 2, "{}: header {header:?}", path.display());
    let rows: Vec<Vec<f64>> = lines
        .enumerate()
        .map(|(k, line)| {
            let row: Vec<f64> = line.split(',').map(|x| x.parse::<f64>().unwrap_or(f64::NAN)).collect();
            assert_eq!(row.len(), header.len(), "{}: line {} {line:?}", path.display(), k + 2);
            assert!(row.iter().all(|x| x.is_finite()), "{}: line {} {line:?}", path.display(), k + 2);
            row
        })
        .collect();
    (header, rows)
}

/// The column named `name`.
pub fn column(header: &[String], rows: &[Vec<f64>], name: &str) -> Vec<f64> {
    match header.iter().position(|h| h == name) {
        Some(i) => rows.iter().map(|r| r[i]).collect(),
        None => panic!("no column {name} in {header:?}"),
    }
}
