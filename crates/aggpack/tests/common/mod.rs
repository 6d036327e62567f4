//! Helpers shared by the CLI tests (each `tests/*.rs` says `mod common;`): run the `aggpack`
//! binary from the workspace root, read its output, make a scratch folder.
#![allow(dead_code)] // each test file uses only some of them

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The workspace root (the folder of `fixtures/`); the binary runs there.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// A path below the workspace root, e.g. `fixture("fixtures/examples/sgc/tiny.toml")`.
pub fn fixture(relative: &str) -> PathBuf {
    root().join(relative)
}

/// The `aggpack` binary as a [`Command`], run in the workspace root.
pub fn aggpack() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_aggpack"));
    c.current_dir(root());
    c
}

/// Runs `aggpack ARGS` and returns its whole output.
pub fn output(args: &[&str]) -> Output {
    aggpack().args(args).output().expect("run aggpack")
}

/// Runs `aggpack ARGS` and returns (exit code, stdout, stderr); -1 when killed by a signal.
pub fn run(args: &[&str]) -> (i32, String, String) {
    let o = output(args);
    (o.status.code().unwrap_or(-1), text(&o.stdout), text(&o.stderr))
}

/// Bytes as text (lossy UTF-8).
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A fresh scratch folder `<tmp>/aggpack-<tag>-<pid>` (created; the test removes it).
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("aggpack-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("create a scratch folder");
    d
}
