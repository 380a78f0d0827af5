//! Running the `pathregen` binary as a user would: exit code, messages, files written.

use std::path::Path;
use std::process::{Command, Output};

/// The binary with validation layers on.
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pathregen"));
    c.env("PATHREGEN_VALIDATION", "1");
    c
}

/// A fresh, empty temporary folder for one test.
pub fn tmp(name: &str) -> super::Scratch {
    super::Scratch::new(&format!("cli-{name}"))
}

/// Runs the binary with `args`.
pub fn run(args: &[&str]) -> Output {
    bin().args(args).output().unwrap()
}

/// Runs the binary in `dir` with `args`.
pub fn run_in(dir: &Path, args: &[&str]) -> Output {
    bin().current_dir(dir).args(args).output().unwrap()
}

/// Waits (up to 120 s, a guard against hangs) until `path` exists: e.g. a render's
/// first snapshot, after which its Ctrl-C handler is installed.
pub fn wait_for_file(path: &Path, what: &str) {
    let waited = std::time::Instant::now();
    while !path.exists() {
        assert!(
            waited.elapsed().as_secs() < 120,
            "no {what} ({}) within 2 minutes",
            path.display()
        );
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Asserts success and no validation message; returns stderr.
pub fn assert_ok(o: &Output, what: &str) -> String {
    let e = stderr(o);
    assert!(o.status.success(), "{what}: failed: {e}");
    assert!(
        !e.contains("[ERROR") && !e.contains("[WARNING") && !e.contains("panicked"),
        "{what}: {e}"
    );
    e
}

/// Asserts a non-zero exit without a panic and a message holding `needle`; returns stderr.
pub fn assert_fails(o: &Output, what: &str, needle: &str) -> String {
    let e = stderr(o);
    assert!(!o.status.success(), "{what}: succeeded: {e}");
    assert!(!e.contains("panicked"), "{what}: panicked: {e}");
    assert!(e.contains(needle), "{what}: stderr lacks '{needle}': {e}");
    e
}

/// The files in `dir`, sorted by name.
pub fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The paths of the "wrote PATH" lines in `text`, in order.
pub fn wrote(text: &str) -> Vec<String> {
    text.lines()
        .filter_map(|l| l.strip_prefix("wrote "))
        .map(|s| s.to_string())
        .collect()
}
