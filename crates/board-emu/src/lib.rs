//! Firmware in the loop (issue 17): the release ELF a user flashes runs in `firmware/emu` (a
//! Unicorn Cortex-M4 with register models of the TM4C123GH6PM and of the MPU-9250, AK8963 and
//! BMP280); this crate builds the ELFs, runs a scenario in an I2C NACK mode, decodes the UART
//! bytes with `imu-wire` as the page does and compares what the page would show with the models'
//! truth.
//!
//! - [`harness`]: building the firmware, finding python3 + unicorn, running `firmware/emu/run.py`.
//! - [`truth`]: the emulator's truth file (every sensor sample, the scenario's events).
//! - [`stream`]: the decoded stream as the page sees it (frames in order, grouped in runs).
//! - [`check`]: the comparisons, each failure a sentence.

pub mod check;
pub mod error;
pub mod harness;
pub mod stream;
pub mod truth;

pub use error::EmuError;
pub use harness::{Build, Mode, Run, RunSpec};
