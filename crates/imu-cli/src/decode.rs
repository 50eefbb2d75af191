//! `imu-lab decode stream.bin --out REC.csv`: an imu-wire stream (or CSV / MotionCal `Raw:` text
//! lines) to a recording CSV, with what the decoder dropped and what the board reported. A recording of the
//! board's frames names the firmware board in its `# source:` line (as the page's export does: firmware
//! version, sensors and ASA from the config frame, `io::provenance::firmware_board`), which declares its
//! gyro samples point samples of the MPU-9250's output registers; text lines (CSV, MotionCal `Raw:`) may come
//! from any logger and name no source.
//!
//! Exit codes: 0 samples written; 1 an error (unreadable file, not a stream, text without
//! `--rate`, unwritable output); 2 a usage error (clap); [`EXIT_BOARD_SENT_NO_SAMPLES`] (3) the
//! stream is the board's (valid frames) but holds no sample: the message lists what the board
//! reported (e.g. "MPU-9250 not found ...", 12 times) and nothing is written.

use crate::board_report::BoardReport;
use clap::{Args as ClapArgs, ValueEnum};
use imu_core::io::provenance::{firmware_board, FIRMWARE_BOARD};
use imu_core::io::recording_csv::write_csv;
use imu_core::{Recording, Sample};
use imu_wire::{Config, CsvUnits, Decoder, Event, Stats, Timeline};
use nalgebra::Vector3;
use std::path::PathBuf;
use thiserror::Error;

/// Exit code of `imu-lab decode` when the stream holds the board's frames (status, config) but
/// no sample: the board reported a fault (or stopped) before streaming.
pub const EXIT_BOARD_SENT_NO_SAMPLES: u8 = 3;

/// The exit codes, for `imu-lab decode --help`.
pub const EXIT_HELP: &str = "Exit codes: 0 samples written; 1 error (unreadable file, not a stream, \
text lines without --rate, output not writable); 2 usage error; 3 the board sent no samples, only its \
status or config frames (e.g. \"MPU-9250 not found\"): the message lists each status with its count and \
nothing is written.";

/// Why a decode wrote nothing, said so the user knows what to do.
#[derive(Debug, Error)]
pub enum DecodeError {
    /// The file has no bytes.
    #[error("the stream is empty: record some data from the board first")]
    Empty,
    /// Neither frames nor text lines.
    #[error(
        "no samples found in {bytes} bytes ({crc_failures} CRC failures, {garbage_bytes} garbage bytes): \
         the file is neither an imu-wire stream nor CSV/MotionCal Raw: text lines"
    )]
    NotAStream {
        /// Bytes read.
        bytes: u64,
        /// Frame candidates with a bad CRC.
        crc_failures: u64,
        /// Bytes that were neither frames nor text.
        garbage_bytes: u64,
    },
    /// Text lines carry no time.
    #[error("the stream is text lines, which carry no time: pass --rate HZ with the board's sample rate")]
    TextNeedsRate,
    /// Valid frames of the board, but not one sample (exit code 3).
    #[error("{0}")]
    BoardSentNoSamples(NoSamples),
    /// The input file could not be read.
    #[error("cannot read {path}: {why}; check the path")]
    Read {
        /// The path given.
        path: String,
        /// The system's reason.
        why: String,
    },
    /// The output file could not be written.
    #[error("cannot write {path}: {why}; check that the folder exists and is writable")]
    Write {
        /// The path given.
        path: String,
        /// The system's reason.
        why: String,
    },
}

impl DecodeError {
    /// The process exit code for this error: [`EXIT_BOARD_SENT_NO_SAMPLES`] when the board
    /// reported instead of streaming, 1 otherwise.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::BoardSentNoSamples(_) => EXIT_BOARD_SENT_NO_SAMPLES,
            _ => 1,
        }
    }
}

/// A stream of the board's frames without a sample: what the board said instead.
#[derive(Debug, Clone, PartialEq)]
pub struct NoSamples {
    /// Bytes read.
    pub bytes: u64,
    /// The board's status frames, tallied.
    pub report: BoardReport,
    /// Config frames seen.
    pub config_frames: u64,
    /// The last config frame, if any.
    pub config: Option<Config>,
}

impl std::fmt::Display for NoSamples {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let fatal = self.report.items.iter().any(|r| r.fatal);
        let configs = match self.config_frames {
            0 => String::new(),
            1 => ", 1 config frame".into(),
            n => format!(", {n} config frames"),
        };
        if self.report.is_empty() {
            write!(
                f,
                "the board sent no samples and no status in {} bytes, only its configuration{configs}",
                self.bytes
            )?;
            if let Some(c) = &self.config {
                write!(f, " ({c})")?;
            }
            return f.write_str(
                ": it started but its MPU-9250 delivered no sample; press the board's reset button, \
                 check the MPU-9250's wiring and record again. Nothing was written.",
            );
        }
        write!(
            f,
            "{} ({} status frames{configs} in {} bytes). The board said:",
            if fatal {
                "the board reported a fault and sent no samples"
            } else {
                "the board sent no samples, only its status reports"
            },
            self.report.frames(),
            self.bytes
        )?;
        for line in self.report.lines() {
            write!(f, "\n  {line}")?;
        }
        f.write_str(
            "\nDo what the board's sentence says, press its reset button and record again. Nothing was written.",
        )
    }
}

/// Units of CSV text lines.
#[derive(ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum Units {
    /// m/s^2, rad/s, uT.
    Si,
    /// g, deg/s, uT.
    GDps,
}

/// Decode an imu-wire byte stream or text lines into a recording CSV.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The stream: imu-wire frames, or text lines `ax,ay,az,gx,gy,gz,mx,my,mz` / MotionCal `Raw:...`.
    pub input: PathBuf,
    /// Where to write the recording CSV.
    #[arg(long)]
    pub out: PathBuf,
    /// Sample rate of a text stream, Hz (text lines carry no time).
    #[arg(long)]
    pub rate: Option<f64>,
    /// Units of CSV text lines.
    #[arg(long, value_enum, default_value_t = Units::Si)]
    pub csv_units: Units,
}

/// What a decode produced.
#[derive(Debug)]
pub struct Decoded {
    /// The samples.
    pub recording: Recording,
    /// The decoder's counters.
    pub stats: Stats,
    /// The board's status frames: distinct sentences with counts, in order of first appearance.
    pub statuses: BoardReport,
    /// True if a config frame was seen (else the default ranges were assumed).
    pub config_seen: bool,
    /// Samples left out because their time did not follow the previous one (text mixed with frames).
    pub skipped: usize,
    /// The board the samples came from (`source_name`): `Some` when the stream held data frames.
    pub source: Option<String>,
}

/// The name of the board that sent a stream's data frames: the firmware board as its last config frame
/// identifies it (the page's name for a live board), or the firmware board unidentified when the stream
/// holds no config frame.
pub fn source_name(config: Option<&Config>) -> String {
    match config {
        Some(c) => {
            let sensors: Vec<&str> = c.sensor_names().collect();
            firmware_board(c.firmware_version, &sensors, c.asa)
        }
        None => format!("{FIRMWARE_BOARD} (not identified: no config frame in the stream)"),
    }
}

/// Builds the recording: times from [`Timeline`] (the frames' dt; lost frames, counted by the
/// sequence numbers, get the previous interval each so the timeline does not shrink), or from
/// `rate` for text lines. Columns follow the first sample; a later sample without magnetometer repeats
/// the last field (temperature likewise), a later one with a magnetometer the recording lacks
/// drops it.
///
/// A stream of valid frames without a sample is [`DecodeError::BoardSentNoSamples`], carrying what
/// the board reported.
pub fn decode(bytes: &[u8], rate: Option<f64>, units: CsvUnits) -> Result<Decoded, DecodeError> {
    if bytes.is_empty() {
        return Err(DecodeError::Empty);
    }
    let mut dec = Decoder::with_csv_units(units);
    let mut events = Vec::new();
    dec.feed(bytes, |e| events.push(e));
    dec.finish(|e| events.push(e));
    let stats = *dec.stats();
    let mut statuses = BoardReport::default();
    for e in &events {
        if let Event::Status { status, .. } = e {
            statuses.add(status);
        }
    }
    let first = events
        .iter()
        .find(|e| matches!(e, Event::Data { .. } | Event::Text(_)));
    let text_rate = match (first, rate) {
        (None, _) if stats.status_frames > 0 || stats.config_frames > 0 => {
            return Err(DecodeError::BoardSentNoSamples(NoSamples {
                bytes: stats.bytes,
                report: statuses,
                config_frames: stats.config_frames,
                config: dec.config().copied(),
            }))
        }
        (None, _) => {
            return Err(DecodeError::NotAStream {
                bytes: stats.bytes,
                crc_failures: stats.crc_failures,
                garbage_bytes: stats.garbage_bytes,
            })
        }
        (Some(Event::Text(_)), Some(r)) if r.is_finite() && r > 0.0 => r,
        (Some(Event::Text(_)), _) => return Err(DecodeError::TextNeedsRate),
        (Some(_), _) => 1.0,
    };
    let mut timeline = Timeline::new(text_rate);
    let mut rec = Recording::default();
    let mut last_mag: Option<[f64; 3]> = None;
    let mut last_temp: Option<f64> = None;
    let mut skipped = 0usize;
    let mut first_sample = true;
    for e in &events {
        let Some(t_s) = timeline.time_of(e) else {
            continue;
        };
        let si = match e {
            Event::Data { si, .. } | Event::Text(si) => si,
            _ => continue,
        };
        if si.mag.is_some() {
            last_mag = si.mag;
        }
        if si.temp_c.is_some() {
            last_temp = si.temp_c;
        }
        let want_mag = if first_sample {
            si.mag.is_some()
        } else {
            rec.mag.is_some()
        };
        let want_temp = if first_sample {
            si.temp_c.is_some()
        } else {
            rec.temp_c.is_some()
        };
        first_sample = false;
        let sample = Sample {
            t_s,
            acc: Some(Vector3::from(si.acc)),
            gyr: Some(Vector3::from(si.gyr)),
            mag: if want_mag {
                si.mag.or(last_mag).map(Vector3::from)
            } else {
                None
            },
            temp_c: if want_temp {
                si.temp_c.or(last_temp)
            } else {
                None
            },
        };
        // Only a stream mixing text lines and frames (whose times do not line up) fails here.
        if rec.push(sample).is_err() {
            skipped += 1;
        }
    }
    Ok(Decoded {
        recording: rec,
        stats,
        statuses,
        config_seen: dec.config().is_some(),
        skipped,
        source: (stats.data_frames > 0).then(|| source_name(dec.config())),
    })
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), DecodeError> {
    let bytes = std::fs::read(&args.input).map_err(|e| DecodeError::Read {
        path: args.input.display().to_string(),
        why: e.to_string(),
    })?;
    let units = match args.csv_units {
        Units::Si => CsvUnits::Si,
        Units::GDps => CsvUnits::GDps,
    };
    let d = decode(&bytes, args.rate, units)?;
    let csv = match &d.source {
        Some(board) => format!(
            "# imu-lab recording (docs/recording-format.md), by imu-lab decode\n# source: {}\n{}",
            board.replace('\n', " "),
            write_csv(&d.recording)
        ),
        None => write_csv(&d.recording),
    };
    std::fs::write(&args.out, csv).map_err(|e| DecodeError::Write {
        path: args.out.display().to_string(),
        why: e.to_string(),
    })?;
    let s = &d.stats;
    println!(
        "decoded {} bytes: {} samples written to {}",
        s.bytes,
        d.recording.len(),
        args.out.display()
    );
    println!(
        "frames decoded: {} (data {}, config {}, status {}, baro {})",
        s.frames(),
        s.data_frames,
        s.config_frames,
        s.status_frames,
        s.baro_frames
    );
    if s.text_samples > 0 || s.text_invalid > 0 {
        println!(
            "text lines: {} samples, {} skipped, {} unreadable",
            s.text_samples, s.text_skipped, s.text_invalid
        );
    }
    if let Some(board) = &d.source {
        println!("source: {board}");
    }
    println!("CRC failures: {}", s.crc_failures);
    println!("resyncs: {}", s.resyncs);
    println!(
        "sequence gaps: {} ({} frames lost)",
        s.seq_gaps, s.frames_lost
    );
    println!(
        "garbage bytes: {}, truncated bytes at the end: {}",
        s.garbage_bytes, s.truncated_bytes
    );
    if s.data_frames > 0 && !d.config_seen {
        println!("warning: no config frame in the stream: assumed +-2 g, +-250 deg/s, 16-bit magnetometer, ASA 128");
    }
    if d.skipped > 0 {
        println!("warning: {} samples left out: the stream mixes text lines and frames whose times do not line up", d.skipped);
    }
    for line in d.statuses.lines() {
        println!("board status: {line}");
    }
    Ok(())
}
