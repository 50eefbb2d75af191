//! Helpers shared by the CLI's end-to-end tests: the built binary, the repository's fixtures, a scratch
//! directory per test binary, and running a command to (success, stdout, stderr).
#![allow(dead_code)] // each test binary uses its own subset

use std::ffi::OsStr;
use std::path::PathBuf;
use std::process::Command;

/// The `imu-lab` binary built for these tests.
pub fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_imu-lab"))
}

/// A file of `tests/fixtures/` at the repository root.
pub fn fixture(rel: &str) -> PathBuf {
    PathBuf::from(format!(
        "{}/../../tests/fixtures/{rel}",
        env!("CARGO_MANIFEST_DIR")
    ))
}

/// `name` in a scratch directory of the test suite `suite` (one per process, so runs do not collide).
pub fn tmp(suite: &str, name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("imu-lab-{suite}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Runs `imu-lab ARGS...`: whether it succeeded, its stdout and its stderr.
pub fn run<I, S>(args: I) -> (bool, String, String)
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let o = bin().args(args).output().unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}
