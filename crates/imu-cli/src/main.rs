//! `imu-lab`: the command line over imu-core and imu-wire. One file per subcommand.

use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod allan;
mod board_report;
mod calibrate;
mod convert;
mod decode;
mod encode;
mod reproduce;
mod simulate;
mod track;

/// Calibrate a $9 IMU and track its position, from recordings.
#[derive(Parser)]
#[command(name = "imu-lab", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Print what this build can do and the formats it reads.
    Info,
    /// Convert a recording from imucal, x-io, PyShoe, imu_tk or MotionCal to imu-lab's recording CSV.
    Convert(convert::Args),
    /// Allan deviation of a still recording: ARW, VRW, bias instability vs the MPU-9250 datasheet.
    Allan(allan::Args),
    /// Encode a recording CSV as an imu-wire byte stream (what the board sends).
    Encode(encode::Args),
    /// Decode an imu-wire stream or CSV/MotionCal text lines into a recording CSV; prints what the board
    /// reported. Exit code 3: the board sent no samples, only its status (e.g. "MPU-9250 not found").
    #[command(after_help = decode::EXIT_HELP)]
    Decode(decode::Args),
    /// Calibrate mag, gyro, accel or all (thesis order) from a recording; writes a calibration file.
    Calibrate(calibrate::Args),
    /// Track position (zero-velocity-aided filter or the thesis pipeline); summary and drift budget.
    Track(track::Args),
    /// Thesis chapter 6 (6.3.1-6.4) reproduced entry by entry: writes the Markdown tables.
    Reproduce(reproduce::Args),
    /// Simulate a recording with known truth (thesis 6.2-6.3): tumble, static poses, rotations, presets.
    Simulate(simulate::Args),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result: Result<(), String> = match cli.command {
        Command::Info => {
            println!("imu-lab {}", env!("CARGO_PKG_VERSION"));
            Ok(())
        }
        Command::Convert(args) => convert::run(args),
        Command::Allan(args) => allan::run(args),
        Command::Encode(args) => encode::run(args),
        Command::Decode(args) => match decode::run(args) {
            Ok(()) => Ok(()),
            Err(e) => {
                eprintln!("imu-lab: {e}");
                return ExitCode::from(e.exit_code());
            }
        },
        Command::Calibrate(args) => calibrate::run(args),
        Command::Track(args) => track::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Reproduce(args) => reproduce::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("imu-lab: {message}");
            ExitCode::FAILURE
        }
    }
}
