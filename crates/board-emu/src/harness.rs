//! Building the firmware and running `firmware/emu/run.py` for a scenario in an I2C NACK mode.
//!
//! The ELFs are built with the firmware's own cargo (it is a separate workspace for
//! thumbv7em-none-eabihf): `cargo build --release` in `firmware/` for 115200 baud, and with
//! `--features baud-921600 --target-dir target/baud-921600` for 921600 baud / 1 kHz. Cargo's
//! freshness check makes a build with nothing changed a no-op, so the test always runs the ELF
//! of the current sources. At most [`MAX_PARALLEL`] emulators run at once (the machine has two
//! cores); outputs go to `target/board-emu/` so a failing run can be replayed and decoded.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Condvar, Mutex, OnceLock};

use crate::error::EmuError;
use crate::truth::Truth;

/// Emulators running at once.
pub const MAX_PARALLEL: usize = 2;

/// What an I2C address NACK leaves behind in the I2C0 model (see `firmware/emu/tm4c/i2c.py`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Mode {
    /// ERROR and the bus are kept until STOP is written.
    Keep,
    /// The controller releases the bus by itself.
    Release,
    /// ERROR clears, BUSBSY is kept until STOP.
    Busy,
}

impl Mode {
    /// Every mode.
    pub const ALL: [Mode; 3] = [Mode::Keep, Mode::Release, Mode::Busy];

    /// The name run.py takes.
    pub fn name(self) -> &'static str {
        match self {
            Mode::Keep => "keep",
            Mode::Release => "release",
            Mode::Busy => "busy",
        }
    }
}

/// Which firmware build.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Build {
    /// `cargo build --release`: 115200 baud, 333 samples/s.
    Baud115200,
    /// `cargo build --release --features baud-921600`: 921600 baud, 1000 samples/s.
    Baud921600,
}

impl Build {
    /// The UART baud rate this build streams at, bit/s.
    pub fn baud(self) -> u32 {
        match self {
            Build::Baud115200 => 115_200,
            Build::Baud921600 => 921_600,
        }
    }

    fn target_dir(self) -> PathBuf {
        match self {
            Build::Baud115200 => repo_root().join("firmware/target"),
            Build::Baud921600 => repo_root().join("firmware/target/baud-921600"),
        }
    }

    /// The release ELF.
    pub fn elf(self) -> PathBuf {
        self.target_dir()
            .join("thumbv7em-none-eabihf/release/imu-lab-firmware")
    }

    fn args(self) -> Vec<String> {
        let mut a = vec!["build".to_string(), "--release".to_string()];
        if self == Build::Baud921600 {
            a.extend(
                ["--features", "baud-921600", "--target-dir"]
                    .iter()
                    .map(|s| s.to_string()),
            );
            a.push(self.target_dir().display().to_string());
        }
        a
    }
}

/// The repository root (two levels above this crate).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .canonicalize()
        .unwrap_or_else(|_| Path::new(env!("CARGO_MANIFEST_DIR")).join("../.."))
}

/// A finished build: the ELF, or the end of cargo's error output.
type BuildOutcome = (Build, Result<PathBuf, String>);

/// Environment variable naming an ELF to run instead of building one (115200-baud build).
pub const ELF_ENV: &str = "BOARD_EMU_ELF";
/// Environment variable naming the 921600-baud ELF to run instead of building one.
pub const ELF_921600_ENV: &str = "BOARD_EMU_ELF_921600";

/// Builds the firmware ELF (once per process and build) and returns its path; with
/// [`ELF_ENV`] / [`ELF_921600_ENV`] set, that file is run as it is (e.g. an older firmware).
pub fn ensure_built(build: Build) -> Result<PathBuf, EmuError> {
    let var = match build {
        Build::Baud115200 => ELF_ENV,
        Build::Baud921600 => ELF_921600_ENV,
    };
    if let Some(p) = std::env::var_os(var) {
        let p = PathBuf::from(p);
        return if p.exists() {
            Ok(p)
        } else {
            Err(EmuError::NoElf(p))
        };
    }
    static BUILT: OnceLock<Mutex<Vec<BuildOutcome>>> = OnceLock::new();
    let cell = BUILT.get_or_init(|| Mutex::new(Vec::new()));
    let mut done = cell.lock().unwrap_or_else(|p| p.into_inner());
    if let Some((_, r)) = done.iter().find(|(b, _)| *b == build) {
        return r.clone().map_err(|stderr| EmuError::Build {
            command: format!("cargo {}", build.args().join(" ")),
            stderr,
        });
    }
    let r = build_now(build);
    done.push((
        build,
        r.as_ref().map(|p| p.clone()).map_err(|e| match e {
            EmuError::Build { stderr, .. } => stderr.clone(),
            other => other.to_string(),
        }),
    ));
    r
}

fn build_now(build: Build) -> Result<PathBuf, EmuError> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".to_string());
    let mut cmd = Command::new(cargo);
    cmd.args(build.args())
        .current_dir(repo_root().join("firmware"));
    // The outer `cargo test` exports its own settings; the firmware is its own workspace.
    for (k, _) in std::env::vars() {
        if (k.starts_with("CARGO_") && k != "CARGO_HOME")
            || k.starts_with("RUSTFLAGS")
            || k == "RUSTDOCFLAGS"
        {
            cmd.env_remove(k);
        }
    }
    let out = cmd.output().map_err(|e| EmuError::Build {
        command: format!("cargo {}", build.args().join(" ")),
        stderr: e.to_string(),
    })?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let tail: Vec<&str> = err.lines().rev().take(15).collect();
        return Err(EmuError::Build {
            command: format!("cargo {}", build.args().join(" ")),
            stderr: tail.into_iter().rev().collect::<Vec<_>>().join("\n"),
        });
    }
    let elf = build.elf();
    if !elf.exists() {
        return Err(EmuError::NoElf(elf));
    }
    Ok(elf)
}

/// Checks once that python3 runs and imports unicorn.
pub fn ensure_python() -> Result<(), EmuError> {
    static OK: OnceLock<Result<(), String>> = OnceLock::new();
    let r = OK.get_or_init(|| {
        match Command::new("python3")
            .args([
                "-c",
                "import unicorn, sys; sys.exit(0 if unicorn.__version__.startswith('2.') else 3)",
            ])
            .output()
        {
            Err(e) => Err(format!("python:{e}")),
            Ok(o) if o.status.success() => Ok(()),
            Ok(_) => Err("unicorn".to_string()),
        }
    });
    match r {
        Ok(()) => Ok(()),
        Err(e) if e.starts_with("python:") => Err(EmuError::NoPython(e[7..].to_string())),
        Err(_) => Err(EmuError::NoUnicorn),
    }
}

/// One emulator run to do.
#[derive(Debug, Clone)]
pub struct RunSpec {
    /// Scenario name (see `firmware/emu/scenarios.py`).
    pub scenario: String,
    /// I2C NACK mode.
    pub mode: Mode,
    /// Emulated time, s.
    pub seconds: f64,
    /// Firmware build.
    pub build: Build,
}

/// A finished run: the UART bytes and the models' truth.
#[derive(Debug)]
pub struct Run {
    /// What was run.
    pub spec: RunSpec,
    /// UART0 bytes as they left the board.
    pub stream: Vec<u8>,
    /// The models' truth.
    pub truth: Truth,
    /// The stream file (for `imu-lab decode`).
    pub stream_path: PathBuf,
}

struct Slots {
    busy: Mutex<usize>,
    freed: Condvar,
}

fn slots() -> &'static Slots {
    static S: OnceLock<Slots> = OnceLock::new();
    S.get_or_init(|| Slots {
        busy: Mutex::new(0),
        freed: Condvar::new(),
    })
}

struct Slot;

impl Slot {
    fn take() -> Self {
        let s = slots();
        let mut n = s.busy.lock().unwrap_or_else(|p| p.into_inner());
        while *n >= MAX_PARALLEL {
            n = s.freed.wait(n).unwrap_or_else(|p| p.into_inner());
        }
        *n += 1;
        Slot
    }
}

impl Drop for Slot {
    fn drop(&mut self) {
        let s = slots();
        let mut n = s.busy.lock().unwrap_or_else(|p| p.into_inner());
        *n -= 1;
        s.freed.notify_one();
    }
}

/// Runs one scenario (building the ELF and checking python first).
pub fn run(spec: &RunSpec) -> Result<Run, EmuError> {
    ensure_python()?;
    let elf = ensure_built(spec.build)?;
    let out_dir = repo_root().join("target/board-emu");
    std::fs::create_dir_all(&out_dir).map_err(|source| EmuError::Io {
        what: "creating",
        path: out_dir.clone(),
        source,
    })?;
    let stem = format!("{}-{}", spec.scenario, spec.mode.name());
    let stream_path = out_dir.join(format!("{stem}.bin"));
    let truth_path = out_dir.join(format!("{stem}.json"));
    let _slot = Slot::take();
    let out = Command::new("python3")
        .arg(repo_root().join("firmware/emu/run.py"))
        .arg("--elf")
        .arg(&elf)
        .args(["--scenario", &spec.scenario, "--mode", spec.mode.name()])
        .args(["--seconds", &spec.seconds.to_string()])
        .arg("--out-stream")
        .arg(&stream_path)
        .arg("--out-truth")
        .arg(&truth_path)
        .output()
        .map_err(|e| EmuError::NoPython(e.to_string()))?;
    if !out.status.success() {
        return Err(EmuError::Emulator {
            scenario: spec.scenario.clone(),
            mode: spec.mode.name().to_string(),
            code: out.status.code(),
            stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
        });
    }
    let stream = std::fs::read(&stream_path).map_err(|source| EmuError::Io {
        what: "reading",
        path: stream_path.clone(),
        source,
    })?;
    let text = std::fs::read_to_string(&truth_path).map_err(|source| EmuError::Io {
        what: "reading",
        path: truth_path.clone(),
        source,
    })?;
    let truth: Truth = serde_json::from_str(&text).map_err(|source| EmuError::Truth {
        path: truth_path.clone(),
        source,
    })?;
    Ok(Run {
        spec: spec.clone(),
        stream,
        truth,
        stream_path,
    })
}

/// Runs a scenario in every mode, in parallel threads.
pub fn run_all_modes(
    scenario: &str,
    seconds: f64,
    build: Build,
) -> Vec<(Mode, Result<Run, EmuError>)> {
    std::thread::scope(|s| {
        let handles: Vec<_> = Mode::ALL
            .iter()
            .map(|&mode| {
                let spec = RunSpec {
                    scenario: scenario.to_string(),
                    mode,
                    seconds,
                    build,
                };
                (mode, s.spawn(move || run(&spec)))
            })
            .collect();
        handles
            .into_iter()
            .map(|(mode, h)| {
                let r = h.join().unwrap_or_else(|_| {
                    Err(EmuError::NoPython(
                        "the emulator thread panicked".to_string(),
                    ))
                });
                (mode, r)
            })
            .collect()
    })
}
