//! What can stop a run before anything is checked, each as a sentence saying what to do.

use std::path::PathBuf;

/// A setup or run failure of the emulator harness.
#[derive(Debug, thiserror::Error)]
pub enum EmuError {
    /// python3 is not on PATH.
    #[error("python3 was not found ({0}): install Python 3 (Debian: apt-get install python3) to run the firmware emulator")]
    NoPython(String),
    /// python3 cannot import unicorn.
    #[error("python3 cannot import the unicorn module: install it with `pip install unicorn==2.1.4` (or run `bash scripts/setup.sh --firmware`)")]
    NoUnicorn,
    /// `cargo build` of the firmware failed.
    #[error("building the firmware failed (`{command}` in firmware/): {stderr}")]
    Build {
        /// The command line.
        command: String,
        /// The end of cargo's error output.
        stderr: String,
    },
    /// The ELF is missing after the build.
    #[error("no firmware ELF at {0}: build it with `cargo build --release` in firmware/")]
    NoElf(PathBuf),
    /// The emulator exited with an error.
    #[error(
        "the emulator failed for scenario {scenario} in mode {mode} (exit {code:?}): {stderr}"
    )]
    Emulator {
        /// Scenario name.
        scenario: String,
        /// I2C NACK mode.
        mode: String,
        /// Exit code, if any.
        code: Option<i32>,
        /// Its error output.
        stderr: String,
    },
    /// A file could not be read or written.
    #[error("{what} {path}: {source}")]
    Io {
        /// What was being done.
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
    /// The truth file is not what run.py writes.
    #[error("the emulator's truth file {path} could not be read: {source}; rerun the scenario")]
    Truth {
        /// The file.
        path: PathBuf,
        /// The cause.
        source: serde_json::Error,
    },
}
