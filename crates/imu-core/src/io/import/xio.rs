//! x-io Technologies recordings (Gait-Tracking repositories), both kinds:
//!
//! - `..._CalInertialAndMag.csv`: `Packet number, Gyroscope X..Z (deg/s), Accelerometer X..Z (g),
//!   Magnetometer X..Z (G)` at 256 Hz. The packet numbers skip (lost or merged packets) and x-io's own script
//!   ignores them, so time is the row index / 256 Hz, as x-io does.
//! - NGIMU exports: `Time (s), Gyroscope X..Z (deg/s), Accelerometer X..Z (g)` at about 400 Hz, with time from
//!   the file. These repeat some rows with the same time stamp; the repeats are dropped (and counted in the notes).
//!
//! Conversions: deg/s -> rad/s, g -> m/s^2 (x 9.80665), gauss -> uT (x 100).

use super::{number, vec3, ImportError, Table, DEG_TO_RAD, G0_MPS2, GAUSS_TO_UT};
use crate::io::recording::{Recording, Sample};

/// Sample rate of the CalInertialAndMag files, Hz.
pub const CAL_INERTIAL_RATE_HZ: f64 = 256.0;

const CAL_FORMAT: &str = "x-io CalInertialAndMag";
const NGIMU_FORMAT: &str = "x-io NGIMU";

const CAL_HEADER: [&str; 10] = [
    "Packet number",
    "Gyroscope X (deg/s)",
    "Gyroscope Y (deg/s)",
    "Gyroscope Z (deg/s)",
    "Accelerometer X (g)",
    "Accelerometer Y (g)",
    "Accelerometer Z (g)",
    "Magnetometer X (G)",
    "Magnetometer Y (G)",
    "Magnetometer Z (G)",
];

const NGIMU_HEADER: [&str; 7] = [
    "Time (s)",
    "Gyroscope X (deg/s)",
    "Gyroscope Y (deg/s)",
    "Gyroscope Z (deg/s)",
    "Accelerometer X (g)",
    "Accelerometer Y (g)",
    "Accelerometer Z (g)",
];

/// An x-io recording in SI units, with what the import did.
#[derive(Debug, Clone, PartialEq)]
pub struct XioRecording {
    /// acc m/s^2, gyr rad/s, mag uT (CalInertialAndMag only).
    pub recording: Recording,
    pub notes: Vec<String>,
}

/// True when a header line is a CalInertialAndMag file's.
pub fn looks_like_cal_inertial_and_mag(first_line: &str) -> bool {
    first_line
        .to_ascii_lowercase()
        .starts_with("packet number,gyroscope x")
}

/// True when a header line is an NGIMU export's.
pub fn looks_like_ngimu(first_line: &str) -> bool {
    first_line
        .to_ascii_lowercase()
        .starts_with("time (s),gyroscope x")
}

/// Reads a `..._CalInertialAndMag.csv` file: time = row index / 256 Hz.
pub fn read_cal_inertial_and_mag(text: &str) -> Result<XioRecording, ImportError> {
    let mut table = Table::open(CAL_FORMAT, text, &CAL_HEADER)?;
    let header = table.header.clone();
    let mut recording = Recording::with_columns(true, true, true, false);
    let mut row_index = 0usize;
    while let Some((line, row)) = table.next_row(CAL_HEADER.len())? {
        number(CAL_FORMAT, line, "Packet number", &row[0])?;
        let gyr = vec3(CAL_FORMAT, line, &header, row, 1)? * DEG_TO_RAD;
        let acc = vec3(CAL_FORMAT, line, &header, row, 4)? * G0_MPS2;
        let mag = vec3(CAL_FORMAT, line, &header, row, 7)? * GAUSS_TO_UT;
        super::push_sample(
            CAL_FORMAT,
            &mut recording,
            Sample {
                t_s: row_index as f64 / CAL_INERTIAL_RATE_HZ,
                acc: Some(acc),
                gyr: Some(gyr),
                mag: Some(mag),
                temp_c: None,
            },
        )?;
        row_index += 1;
    }
    if recording.is_empty() {
        return Err(ImportError::NoSamples { format: CAL_FORMAT });
    }
    Ok(XioRecording {
        recording,
        notes: vec![format!(
            "x-io CalInertialAndMag: time = row / {CAL_INERTIAL_RATE_HZ} Hz (packet numbers ignored, as x-io does); deg/s -> rad/s, g -> m/s^2, gauss -> uT"
        )],
    })
}

/// Reads an NGIMU export: time from the file, repeated time stamps dropped.
pub fn read_ngimu(text: &str) -> Result<XioRecording, ImportError> {
    let mut table = Table::open(NGIMU_FORMAT, text, &NGIMU_HEADER)?;
    let header = table.header.clone();
    let mut recording = Recording::with_columns(true, true, false, false);
    let mut repeats = 0usize;
    while let Some((line, row)) = table.next_row(NGIMU_HEADER.len())? {
        let t = number(NGIMU_FORMAT, line, "Time (s)", &row[0])?;
        let gyr = vec3(NGIMU_FORMAT, line, &header, row, 1)? * DEG_TO_RAD;
        let acc = vec3(NGIMU_FORMAT, line, &header, row, 4)? * G0_MPS2;
        if !super::time_advances(NGIMU_FORMAT, line, &recording, t)? {
            repeats += 1;
            continue; // a repeated timestamp: keep the first row
        }
        super::push_sample(NGIMU_FORMAT, &mut recording, Sample::inertial(t, acc, gyr))?;
    }
    if recording.is_empty() {
        return Err(ImportError::NoSamples {
            format: NGIMU_FORMAT,
        });
    }
    let mut notes = vec![format!(
        "x-io NGIMU: time from the file (median rate {:.1} Hz); deg/s -> rad/s, g -> m/s^2",
        recording.sample_rate_hz().unwrap_or(0.0)
    )];
    if repeats > 0 {
        notes.push(format!(
            "dropped {repeats} rows that repeat the previous time stamp"
        ));
    }
    Ok(XioRecording { recording, notes })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn converts_units_and_times_rows() {
        let text = format!(
            "{}\n3,90,0,-180,1,0,-0.5,0.25,0,-0.5\n5,0,0,0,0,1,0,0,0.5,0\n",
            CAL_HEADER.join(",")
        );
        let r = read_cal_inertial_and_mag(&text).unwrap().recording;
        assert_eq!(r.t_s, vec![0.0, 1.0 / 256.0]);
        let g = r.gyr.as_ref().unwrap()[0];
        assert!((g.x - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert!((g.z + std::f64::consts::PI).abs() < 1e-15);
        let a = r.acc.as_ref().unwrap()[0];
        assert_eq!(a.x, 9.80665);
        assert_eq!(a.z, -0.5 * 9.80665);
        let m = r.mag.as_ref().unwrap()[0];
        assert_eq!(m.x, 25.0);
        assert_eq!(m.z, -50.0);
    }

    #[test]
    fn ngimu_drops_repeated_time() {
        let text = format!(
            "{}\n0,1,2,3,0,0,1\n0,1,2,3,0,0,1\n0.0025,1,2,3,0,0,1\n",
            NGIMU_HEADER.join(",")
        );
        let r = read_ngimu(&text).unwrap();
        assert_eq!(r.recording.t_s, vec![0.0, 0.0025]);
        assert!(r.notes.iter().any(|n| n.contains("dropped 1 rows")));
        let back = format!(
            "{}\n1,1,2,3,0,0,1\n0.5,1,2,3,0,0,1\n",
            NGIMU_HEADER.join(",")
        );
        assert!(matches!(
            read_ngimu(&back),
            Err(ImportError::TimeBackwards { line: 3, .. })
        ));
    }
}
