//! PJRC MotionCal serial logs: lines `Raw:ax,ay,az,gx,gy,gz,mx,my,mz` of integers.
//!
//! MotionCal's fixed scale factors (its imuread.h): accelerometer 8192 counts per g, gyrometer 16 counts per
//! deg/s, magnetometer 10 counts per uT. The lines carry no time, so samples are placed at a chosen rate
//! (default 100 Hz, the rate of the usual Arduino sketches that feed MotionCal). Other lines (`Uni:`, `Cal1:`,
//! debug prints) are skipped and counted in the notes.

use super::{clip, ImportError, DEG_TO_RAD, G0_MPS2};
use crate::io::recording::{Recording, Sample};
use nalgebra::Vector3;

const FORMAT: &str = "MotionCal Raw: log";
/// Accelerometer counts per g.
pub const ACC_COUNTS_PER_G: f64 = 8192.0;
/// Gyrometer counts per deg/s.
pub const GYR_COUNTS_PER_DPS: f64 = 16.0;
/// Magnetometer counts per uT.
pub const MAG_COUNTS_PER_UT: f64 = 10.0;
/// Assumed sample rate when none is given, Hz.
pub const DEFAULT_RATE_HZ: f64 = 100.0;

/// A MotionCal log in SI units, with what the import did.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionCalLog {
    /// acc m/s^2, gyr rad/s, mag uT; t = line index / rate.
    pub recording: Recording,
    pub notes: Vec<String>,
}

/// True when some line of the text starts with `Raw:`.
pub fn looks_like(text: &str) -> bool {
    text.lines()
        .take(50)
        .any(|l| l.trim_start().starts_with("Raw:"))
}

/// Reads a log at the default rate.
pub fn read(text: &str) -> Result<MotionCalLog, ImportError> {
    read_at(text, DEFAULT_RATE_HZ)
}

/// Reads a log, placing the `Raw:` samples at `rate_hz`.
pub fn read_at(text: &str, rate_hz: f64) -> Result<MotionCalLog, ImportError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(ImportError::Invalid(format!(
            "the MotionCal sample rate {rate_hz} Hz is not a positive number: give the rate the board sends at"
        )));
    }
    if text.trim().is_empty() {
        return Err(ImportError::Empty);
    }
    let mut recording = Recording::with_columns(true, true, true, false);
    let mut skipped = 0usize;
    for (k, raw_line) in text.lines().enumerate() {
        let line = k as u64 + 1;
        let Some(body) = raw_line.trim().strip_prefix("Raw:") else {
            if !raw_line.trim().is_empty() {
                skipped += 1;
            }
            continue;
        };
        let cells: Vec<&str> = body.split(',').map(str::trim).collect();
        if cells.len() != 9 {
            return Err(ImportError::FieldCount {
                format: FORMAT,
                line,
                found: cells.len(),
                expected: 9,
            });
        }
        let mut v = [0.0f64; 9];
        for (i, (slot, cell)) in v.iter_mut().zip(&cells).enumerate() {
            let n: i32 = cell.parse().map_err(|_| ImportError::NotANumber {
                format: FORMAT,
                line,
                column: ["ax", "ay", "az", "gx", "gy", "gz", "mx", "my", "mz"][i].to_string(),
                value: clip(cell, 40),
            })?;
            *slot = n as f64;
        }
        let acc = Vector3::new(v[0], v[1], v[2]) * (G0_MPS2 / ACC_COUNTS_PER_G);
        let gyr = Vector3::new(v[3], v[4], v[5]) * (DEG_TO_RAD / GYR_COUNTS_PER_DPS);
        let mag = Vector3::new(v[6], v[7], v[8]) / MAG_COUNTS_PER_UT;
        let t = recording.len() as f64 / rate_hz;
        super::push_sample(
            FORMAT,
            &mut recording,
            Sample {
                t_s: t,
                acc: Some(acc),
                gyr: Some(gyr),
                mag: Some(mag),
                temp_c: None,
            },
        )?;
    }
    if recording.is_empty() {
        return Err(ImportError::NoSamples { format: FORMAT });
    }
    let mut notes = vec![format!(
        "MotionCal Raw: lines: 8192 counts/g, 16 counts per deg/s, 10 counts/uT; no time in the file, samples placed at {rate_hz} Hz"
    )];
    if skipped > 0 {
        notes.push(format!("skipped {skipped} lines that are not Raw: samples"));
    }
    Ok(MotionCalLog { recording, notes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scales_counts_to_si() {
        let text =
            "hello\nRaw:8192,0,-4096,16,0,-32,500,-100,0\nUni:1,2,3\nRaw:0,8192,0,0,0,0,0,0,10\n";
        let log = read(text).unwrap();
        let r = &log.recording;
        assert_eq!(r.len(), 2);
        assert_eq!(r.t_s, vec![0.0, 0.01]);
        let a = r.acc.as_ref().unwrap()[0];
        assert_eq!(a.x, 9.80665);
        assert_eq!(a.z, -0.5 * 9.80665);
        let g = r.gyr.as_ref().unwrap()[0];
        assert!((g.x - 1f64.to_radians()).abs() < 1e-15);
        assert!((g.z + 2f64.to_radians()).abs() < 1e-15);
        assert_eq!(r.mag.as_ref().unwrap()[0], Vector3::new(50.0, -10.0, 0.0));
        assert!(log.notes.iter().any(|n| n.contains("skipped 2 lines")));
        assert!(matches!(
            read("Raw:1,2,3\n"),
            Err(ImportError::FieldCount {
                line: 1,
                found: 3,
                ..
            })
        ));
        assert!(matches!(
            read("Raw:1,2,3,4,5,6,7,8,9.5\n"),
            Err(ImportError::NotANumber { line: 1, .. })
        ));
        assert!(matches!(
            read("Cal1:1,2\n"),
            Err(ImportError::NoSamples { .. })
        ));
        assert!(read_at("Raw:1,2,3,4,5,6,7,8,9\n", 0.0).is_err());
    }
}
