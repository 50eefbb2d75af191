//! imu_tk (Pretto & Grisetti) ASCII files: one sensor per file, one line per sample `t x y z`, separated by
//! spaces (imu_tk's default) or commas, optional `#` comment lines.
//!
//! imu_tk itself does not fix the units: its sample app reads time in seconds and raw counts (accelerometer
//! around an offset of 32768, gyrometer 6258 counts per rad/s). So the conversion is an option:
//! SI value = (file value - offset) x scale, time = file time x time unit. [`ImuTkOptions::si`] takes the
//! file as SI already (m/s^2, rad/s, uT; seconds).

use super::{clip, ImportError};
use crate::io::recording::{Recording, Sample};
use nalgebra::Vector3;

const FORMAT: &str = "imu_tk four-column";

/// Which sensor an imu_tk file holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ImuTkSensor {
    Accelerometer,
    Gyrometer,
    Magnetometer,
}

impl ImuTkSensor {
    /// Guesses the sensor from a file name: `acc`, `gyr`/`gyro`, `mag` (case-insensitive); `None` when the
    /// name says none of them or more than one.
    pub fn from_file_name(name: &str) -> Option<Self> {
        let base = name
            .rsplit(['/', '\\'])
            .next()
            .unwrap_or(name)
            .to_ascii_lowercase();
        let hits: Vec<ImuTkSensor> = [
            ("acc", ImuTkSensor::Accelerometer),
            ("gyr", ImuTkSensor::Gyrometer),
            ("mag", ImuTkSensor::Magnetometer),
        ]
        .into_iter()
        .filter(|(k, _)| base.contains(k))
        .map(|(_, s)| s)
        .collect();
        match hits.as_slice() {
            [one] => Some(*one),
            _ => None,
        }
    }

    fn unit(self) -> &'static str {
        match self {
            ImuTkSensor::Accelerometer => "m/s^2",
            ImuTkSensor::Gyrometer => "rad/s",
            ImuTkSensor::Magnetometer => "uT",
        }
    }
}

/// How to turn an imu_tk file into SI.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ImuTkOptions {
    pub sensor: ImuTkSensor,
    /// Seconds per unit of the file's time column (1 for s, 1e-3 for ms, 1e-6 for us, 1e-9 for ns).
    pub time_unit_s: f64,
    /// Subtracted from each value before scaling, in the file's unit (32768 for imu_tk's raw accelerometer).
    pub offset: f64,
    /// SI unit per file unit (for raw counts: 1/counts-per-unit, e.g. 1/6258 rad/s per count).
    pub scale: f64,
}

impl ImuTkOptions {
    /// The file is already SI: seconds and the sensor's SI unit.
    pub fn si(sensor: ImuTkSensor) -> Self {
        ImuTkOptions {
            sensor,
            time_unit_s: 1.0,
            offset: 0.0,
            scale: 1.0,
        }
    }
}

/// An imu_tk file read into a one-sensor recording.
#[derive(Debug, Clone, PartialEq)]
pub struct ImuTkFile {
    pub recording: Recording,
    pub notes: Vec<String>,
}

fn split(line: &str) -> Vec<&str> {
    line.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|s| !s.is_empty())
        .collect()
}

/// True when a line is four numbers.
pub fn looks_like(first_line: &str) -> bool {
    let cells = split(first_line);
    cells.len() == 4 && cells.iter().all(|c| c.parse::<f64>().is_ok())
}

/// Reads one imu_tk file.
pub fn read(text: &str, opts: &ImuTkOptions) -> Result<ImuTkFile, ImportError> {
    for (what, v) in [
        ("time unit", opts.time_unit_s),
        ("scale", opts.scale),
        ("offset", opts.offset),
    ] {
        if !v.is_finite() || (what != "offset" && v <= 0.0) {
            return Err(ImportError::Invalid(format!(
                "the imu_tk {what} {v} is not usable: give a finite{} number",
                if what == "offset" { "" } else { ", positive" }
            )));
        }
    }
    if text.trim().is_empty() {
        return Err(ImportError::Empty);
    }
    let mut recording = match opts.sensor {
        ImuTkSensor::Accelerometer => Recording::with_columns(true, false, false, false),
        ImuTkSensor::Gyrometer => Recording::with_columns(false, true, false, false),
        ImuTkSensor::Magnetometer => Recording::with_columns(false, false, true, false),
    };
    let mut repeats = 0usize;
    for (k, raw) in text.lines().enumerate() {
        let line = k as u64 + 1;
        let l = raw.trim();
        if l.is_empty() || l.starts_with('#') || l.starts_with('%') {
            continue;
        }
        let cells = split(l);
        if cells.len() != 4 {
            return Err(ImportError::FieldCount {
                format: FORMAT,
                line,
                found: cells.len(),
                expected: 4,
            });
        }
        let mut v = [0.0; 4];
        for (i, (slot, cell)) in v.iter_mut().zip(&cells).enumerate() {
            *slot = super::number(FORMAT, line, ["t", "x", "y", "z"][i], cell)?;
        }
        let t = v[0] * opts.time_unit_s;
        let x = (Vector3::new(v[1], v[2], v[3]) - Vector3::repeat(opts.offset)) * opts.scale;
        if !super::time_advances(FORMAT, line, &recording, t)? {
            repeats += 1;
            continue; // a repeated timestamp: keep the first row
        }
        let s = Sample {
            t_s: t,
            acc: (opts.sensor == ImuTkSensor::Accelerometer).then_some(x),
            gyr: (opts.sensor == ImuTkSensor::Gyrometer).then_some(x),
            mag: (opts.sensor == ImuTkSensor::Magnetometer).then_some(x),
            temp_c: None,
        };
        super::push_sample(FORMAT, &mut recording, s)?;
    }
    if recording.is_empty() {
        return Err(ImportError::NoSamples { format: FORMAT });
    }
    let rate = recording.sample_rate_hz().unwrap_or(0.0);
    let mut notes = vec![format!(
        "imu_tk file read as {:?} in {} (value - {}) x {}; time x {} s; median rate {:.1} Hz",
        opts.sensor,
        opts.sensor.unit(),
        opts.offset,
        opts.scale,
        opts.time_unit_s,
        rate
    )];
    if recording.len() > 1 && !(1.0..=10_000.0).contains(&rate) {
        notes.push(format!(
            "the median rate {rate:.3} Hz is implausible: the time column is probably not in seconds (set the time unit)"
        ));
    }
    if repeats > 0 {
        notes.push(format!(
            "dropped {repeats} lines that repeat the previous time"
        ));
    }
    Ok(ImuTkFile { recording, notes })
}

/// Joins an accelerometer file and a gyrometer file recorded together (imu_tk's usual pair) into one
/// recording; their time columns must match sample for sample.
pub fn read_pair(
    acc_text: &str,
    acc: &ImuTkOptions,
    gyr_text: &str,
    gyr: &ImuTkOptions,
) -> Result<ImuTkFile, ImportError> {
    if acc.sensor != ImuTkSensor::Accelerometer || gyr.sensor != ImuTkSensor::Gyrometer {
        return Err(ImportError::Invalid(
            "read_pair needs accelerometer options first and gyrometer options second".into(),
        ));
    }
    let a = read(acc_text, acc)?;
    let g = read(gyr_text, gyr)?;
    let (ra, rg) = (a.recording, g.recording);
    if ra.len() != rg.len() {
        return Err(ImportError::Invalid(format!(
            "the accelerometer file has {} samples and the gyrometer file {}: give two files recorded together",
            ra.len(),
            rg.len()
        )));
    }
    let dt = ra.median_dt_s().unwrap_or(1.0);
    if let Some(i) = (0..ra.len()).find(|&i| (ra.t_s[i] - rg.t_s[i]).abs() > 0.01 * dt) {
        return Err(ImportError::Invalid(format!(
            "sample {} is at {} s in the accelerometer file but {} s in the gyrometer file: the times must match",
            i + 1,
            clip(&ra.t_s[i].to_string(), 20),
            clip(&rg.t_s[i].to_string(), 20)
        )));
    }
    let recording = Recording {
        t_s: ra.t_s,
        acc: ra.acc,
        gyr: rg.gyr,
        mag: None,
        temp_c: None,
    };
    let mut notes = a.notes;
    notes.extend(g.notes);
    Ok(ImuTkFile { recording, notes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_space_and_comma_files_with_scaling() {
        let acc = "# t ax ay az\n0.00 32768 32768 34768\n0.01 32769 32768 34768\n";
        let opts = ImuTkOptions {
            sensor: ImuTkSensor::Accelerometer,
            time_unit_s: 1.0,
            offset: 32768.0,
            scale: 9.81 / 2000.0,
        };
        let f = read(acc, &opts).unwrap();
        let a = f.recording.acc.as_ref().unwrap();
        assert!((a[0].z - 9.81).abs() < 1e-12);
        assert!(f.recording.gyr.is_none());
        let gyr = "0, 0, 0, 6258\n10000, 6258, 0, 0\n";
        let g = read(
            gyr,
            &ImuTkOptions {
                time_unit_s: 1e-6,
                scale: 1.0 / 6258.0,
                ..ImuTkOptions::si(ImuTkSensor::Gyrometer)
            },
        )
        .unwrap();
        assert_eq!(g.recording.t_s, vec![0.0, 0.01]);
        assert_eq!(g.recording.gyr.as_ref().unwrap()[0].z, 1.0);
        let pair = read_pair(
            acc,
            &opts,
            gyr,
            &ImuTkOptions {
                time_unit_s: 1e-6,
                ..ImuTkOptions::si(ImuTkSensor::Gyrometer)
            },
        )
        .unwrap();
        assert!(pair.recording.acc.is_some() && pair.recording.gyr.is_some());
        assert!(matches!(
            read("0 1 2\n", &ImuTkOptions::si(ImuTkSensor::Magnetometer)),
            Err(ImportError::FieldCount {
                line: 1,
                found: 3,
                ..
            })
        ));
        let slow = read(
            "0 1 2 3\n1000 1 2 3\n",
            &ImuTkOptions::si(ImuTkSensor::Magnetometer),
        )
        .unwrap();
        assert!(slow.notes.iter().any(|n| n.contains("implausible")));
        assert_eq!(
            ImuTkSensor::from_file_name("data/xsens_acc.mat"),
            Some(ImuTkSensor::Accelerometer)
        );
        assert_eq!(
            ImuTkSensor::from_file_name("gyro.txt"),
            Some(ImuTkSensor::Gyrometer)
        );
        assert_eq!(ImuTkSensor::from_file_name("acc_and_gyro.txt"), None);
    }
}
