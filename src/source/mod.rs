//! Where samples come from: the board over Web Serial, the simulated board (the default), or a file. Every
//! byte stream goes through the same [`Link`] (the `imu_wire` decoder), so the simulated board exercises the
//! code path the real one uses.
//!
//! # API (used by the Live and Calibrate screens)
//! - [`SourceEvent`]: `Samples(Vec<imu_core::Sample>)`, `Stats(LinkStats)`, `Config(imu_wire::Config)`,
//!   `Board(imu_wire::Status)` (a status frame of the board: `to_string()` is its sentence),
//!   `Status(String)` (a sentence from the link), `Disconnected(String)` (what happened and what to do).
//! - [`Link`]: `feed(bytes, &mut |ev| ..)`, `start_recording()`, `stop_recording() -> Recording`,
//!   `recording()` (kept after a disconnect), `stats()`, `config()`.
//! - [`simulated::SimulatedBoard`]: `SimulatedBoard::new(&SimSettings { motion, distortion, noise, rate_hz })`,
//!   `bytes_until(board_time_s) -> Vec<u8>` (wire frames, looping forever).
//! - [`file`]: `import_recording(file_name, bytes) -> Imported`, `export_csv(&Recording, name) -> ExportFile`;
//!   wasm: `read_file(&web_sys::File).await -> Vec<u8>`, `download(&ExportFile)`.
//! - wasm, [`serial`]: `serial_available() -> Result<(), SourceError>` (a plain sentence when Web Serial is
//!   missing), `SerialConnection::connect(baud).await` (call from the click handler: it shows the port
//!   picker), `SerialConnection::reconnect(baud).await` (the port granted before, no picker), `conn.stop().await`.
//! - wasm, [`runner`]: `run_serial(conn, link, on_event) -> Running` and `run_simulated(board, link, on_event)
//!   -> Running` drive a source in the background (`spawn_local`) until `Running::stop()` or a disconnect;
//!   `link: Rc<RefCell<Link>>` is shared so the page can start/stop recording and read the recording at any time.

pub mod file;
pub mod link;
pub mod link_state;
#[cfg(target_arch = "wasm32")]
pub mod runner;
#[cfg(target_arch = "wasm32")]
pub mod serial;
pub mod serial_state;
pub mod simulated;

pub use link::Link;
pub use serial_state::SerialState;
pub use simulated::{Distortion, Motion, SimSettings, SimulatedBoard};
use thiserror::Error;

/// Link counters for the Live screen.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkStats {
    /// Bytes received.
    pub bytes: u64,
    /// Good data frames.
    pub frames: u64,
    /// Samples read from text lines (CSV or MotionCal `Raw:`).
    pub text_samples: u64,
    /// Frames whose CRC failed.
    pub crc_errors: u64,
    /// Times the decoder had to find the frame sync again.
    pub resyncs: u64,
    /// Sequence-counter jumps (each a run of lost frames).
    pub gaps: u64,
    /// Frames lost according to the sequence counter.
    pub frames_lost: u64,
    /// Bytes that were neither frames nor text lines.
    pub garbage_bytes: u64,
    /// Magnetometer overflows (the previous triple was repeated).
    pub mag_overflows: u64,
    /// Sample rate over the last 256 samples, Hz (board time).
    pub rate_hz: f64,
}

/// What a source reports.
#[derive(Debug, Clone, PartialEq)]
pub enum SourceEvent {
    /// New samples, SI units, time in s since the connection started (board clock).
    Samples(Vec<imu_core::Sample>),
    Stats(LinkStats),
    /// The board's configuration (ranges, rate, firmware version).
    Config(imu_wire::Config),
    /// A status frame of the board (its sentence is `to_string()`; `kind().is_fatal()`: it cannot stream).
    Board(imu_wire::Status),
    /// A sentence from the link.
    Status(String),
    /// The source ended; the sentence says why and what to do. The recording so far is kept.
    Disconnected(String),
}

/// Why a source could not start or stopped, said so the user knows what to do.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SourceError {
    #[error(
        "this browser has no Web Serial (navigator.serial is missing): use Chrome, Edge or Opera on https or on \
         localhost (Firefox and Safari do not have it), or use the simulated board or import a recording file"
    )]
    SerialUnavailable,
    #[error(
        "no serial port was chosen: press Connect again and pick the board in the browser's list"
    )]
    NoPortChosen,
    #[error("no board that this page was allowed to use is plugged in: plug the board in and press Connect")]
    NoPreviousPort,
    #[error(
        "the serial port could not be opened ({0}): close other programs using it (a serial monitor, another \
         tab), check the cable, then press Connect"
    )]
    Open(String),
    #[error(
        "reading the serial port failed ({0}): unplug and replug the board, then press Reconnect"
    )]
    Read(String),
    #[error("the simulated board could not start: {0}")]
    Simulation(String),
    #[error("{0}")]
    Import(String),
}
