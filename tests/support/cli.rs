//! Running the `symdyn` binary from integration tests, in the package root (where the
//! `models/…` paths resolve). Shared so that each test file does not spell it again.

#![allow(dead_code)]

use std::ffi::OsStr;
use std::process::{Command, Output};

/// `symdyn ARGS…`, run to completion in the package root.
pub fn symdyn<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_symdyn"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap()
}

/// As [`symdyn`], failing the test with the command's stderr unless it exits 0.
pub fn symdyn_ok<S: AsRef<OsStr>>(args: &[S]) -> Output {
    let out = symdyn(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}
