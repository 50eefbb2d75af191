//! `imu-lab decode stream.bin --out REC.csv`: an imu-wire stream (or CSV / MotionCal `Raw:` text
//! lines) to a recording CSV, with what the decoder dropped.

use clap::{Args as ClapArgs, ValueEnum};
use imu_core::io::recording_csv::write_csv;
use imu_core::{Recording, Sample};
use imu_wire::{CsvUnits, Decoder, Event, Stats, Timeline};
use nalgebra::Vector3;
use std::path::PathBuf;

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
    /// Distinct status sentences the board sent, in order of first appearance.
    pub statuses: Vec<String>,
    /// True if a config frame was seen (else the default ranges were assumed).
    pub config_seen: bool,
    /// Samples left out because their time did not follow the previous one (text mixed with frames).
    pub skipped: usize,
}

/// Builds the recording: times from [`Timeline`] (the frames' dt; lost frames, counted by the
/// sequence numbers, get the previous interval each so the timeline does not shrink), or from
/// `rate` for text lines. Columns follow the first sample; a later sample without magnetometer repeats
/// the last field (temperature likewise), a later one with a magnetometer the recording lacks
/// drops it.
pub fn decode(bytes: &[u8], rate: Option<f64>, units: CsvUnits) -> Result<Decoded, String> {
    if bytes.is_empty() {
        return Err("the stream is empty: record some data from the board first".into());
    }
    let mut dec = Decoder::with_csv_units(units);
    let mut events = Vec::new();
    dec.feed(bytes, |e| events.push(e));
    dec.finish(|e| events.push(e));
    let stats = *dec.stats();
    let mut statuses: Vec<String> = Vec::new();
    for e in &events {
        if let Event::Status { status, .. } = e {
            let m = status.message().to_string();
            if !statuses.contains(&m) {
                statuses.push(m);
            }
        }
    }
    let first = events
        .iter()
        .find(|e| matches!(e, Event::Data { .. } | Event::Text(_)));
    let text_rate = match (first, rate) {
        (None, _) => {
            return Err(format!(
                "no samples found in {} bytes ({} CRC failures, {} garbage bytes): the file is neither an imu-wire stream nor CSV/MotionCal Raw: text lines",
                bytes.len(),
                stats.crc_failures,
                stats.garbage_bytes
            ))
        }
        (Some(Event::Text(_)), Some(r)) if r.is_finite() && r > 0.0 => r,
        (Some(Event::Text(_)), _) => return Err("the stream is text lines, which carry no time: pass --rate HZ with the board's sample rate".into()),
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
    })
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), String> {
    let bytes = std::fs::read(&args.input)
        .map_err(|e| format!("cannot read {}: {e}; check the path", args.input.display()))?;
    let units = match args.csv_units {
        Units::Si => CsvUnits::Si,
        Units::GDps => CsvUnits::GDps,
    };
    let d = decode(&bytes, args.rate, units)?;
    let csv = write_csv(&d.recording);
    std::fs::write(&args.out, csv).map_err(|e| {
        format!(
            "cannot write {}: {e}; check that the folder exists and is writable",
            args.out.display()
        )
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
    for m in &d.statuses {
        println!("board status: {m}");
    }
    Ok(())
}
