//! A recording as one flat `f64` array, so a big job's columns cross `postMessage` as a transferred
//! `Float64Array` (a memory copy) instead of inside its JSON text (every number formatted and parsed).
//!
//! Layout: `[PACK_VERSION, n, flags, t_s (n), acc (3n)?, gyr (3n)?, mag (3n)?, temp_c (n)?]`, vectors as
//! x, y, z per sample; `flags` has bit 0 acc, 1 gyr, 2 mag, 3 temp_c. Units as in [`RecordingData`].

use super::protocol::Job;
use super::recording_data::RecordingData;
use thiserror::Error;

/// First value of a packed recording (bumped if the layout changes).
pub const PACK_VERSION: f64 = 1.0;

/// Recordings with at least this many samples are sent packed; smaller ones stay in the JSON text, where
/// they cost less than a millisecond.
pub const PACK_MIN_SAMPLES: usize = 1000;

/// Why a packed recording could not be read.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PackError {
    #[error("the recording sent to the worker is not in the expected layout ({0}); reload the page so the page and the worker are the same version")]
    Layout(String),
}

const ACC: u32 = 1;
const GYR: u32 = 2;
const MAG: u32 = 4;
const TEMP: u32 = 8;

/// The flat form of `rec`.
pub fn pack(rec: &RecordingData) -> Vec<f64> {
    let n = rec.t_s.len();
    let mut flags = 0;
    let mut out = Vec::with_capacity(3 + 11 * n);
    out.extend_from_slice(&[PACK_VERSION, n as f64, 0.0]);
    out.extend_from_slice(&rec.t_s);
    for (col, bit) in [(&rec.acc, ACC), (&rec.gyr, GYR), (&rec.mag, MAG)] {
        if let Some(c) = col {
            flags |= bit;
            out.extend(c.iter().flatten());
        }
    }
    if let Some(t) = &rec.temp_c {
        flags |= TEMP;
        out.extend_from_slice(t);
    }
    out[2] = f64::from(flags);
    out
}

/// The recording packed by [`pack`]. Column lengths are checked here; values are checked by
/// `RecordingData::into_recording` as for any recording.
pub fn unpack(data: &[f64]) -> Result<RecordingData, PackError> {
    let bad = |why: String| Err(PackError::Layout(why));
    if data.len() < 3 || data[0] != PACK_VERSION {
        return bad(format!(
            "it does not start with version {PACK_VERSION} and a length"
        ));
    }
    let (n, flags) = (data[1], data[2]);
    if !(n >= 0.0 && n.fract() == 0.0 && (0.0..16.0).contains(&flags) && flags.fract() == 0.0) {
        return bad(format!("length {n} and flags {flags}"));
    }
    let (n, flags) = (n as usize, flags as u32);
    let width = |bit: u32, w: usize| if flags & bit != 0 { w } else { 0 };
    let expected = 3 + n * (1 + width(ACC, 3) + width(GYR, 3) + width(MAG, 3) + width(TEMP, 1));
    if data.len() != expected {
        return bad(format!(
            "{} values where {n} samples need {expected}",
            data.len()
        ));
    }
    let mut rest = &data[3..];
    let mut take = |k: usize| {
        let (a, b) = rest.split_at(k);
        rest = b;
        a
    };
    let t_s = take(n).to_vec();
    let mut vec3 = |bit: u32| {
        (flags & bit != 0).then(|| {
            take(3 * n)
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect()
        })
    };
    let acc = vec3(ACC);
    let gyr = vec3(GYR);
    let mag = vec3(MAG);
    let temp_c = (flags & TEMP != 0).then(|| take(n).to_vec());
    Ok(RecordingData {
        t_s,
        acc,
        gyr,
        mag,
        temp_c,
    })
}

impl Job {
    /// The recording the job works on (every job but `Ping` has one).
    pub fn recording_mut(&mut self) -> Option<&mut RecordingData> {
        match self {
            Job::Ping { .. } => None,
            Job::CalibrateMag { recording, .. }
            | Job::CalibrateGyro { recording, .. }
            | Job::CalibrateAccel { recording, .. }
            | Job::CalibrateAll { recording, .. }
            | Job::Track { recording, .. } => Some(recording),
        }
    }

    /// Takes the recording out of the job, packed, when it is big enough to be worth it (see
    /// [`PACK_MIN_SAMPLES`]); the job keeps an empty recording for [`Job::put_packed`] to fill.
    pub fn take_packed(&mut self) -> Option<Vec<f64>> {
        let rec = self
            .recording_mut()
            .filter(|r| r.t_s.len() >= PACK_MIN_SAMPLES)?;
        let packed = pack(rec);
        *rec = RecordingData::default();
        Some(packed)
    }

    /// Puts a packed recording back into the job.
    pub fn put_packed(&mut self, data: &[f64]) -> Result<(), PackError> {
        let rec = unpack(data)?;
        match self.recording_mut() {
            Some(r) => {
                *r = rec;
                Ok(())
            }
            None => Err(PackError::Layout(
                "a recording came with a job that takes none".into(),
            )),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rec(n: usize, mag: bool) -> RecordingData {
        let v = |k: f64| (0..n).map(|i| [i as f64 * k, -(i as f64), 0.5]).collect();
        RecordingData {
            t_s: (0..n).map(|i| i as f64 * 1e-3).collect(),
            acc: Some(v(0.1)),
            gyr: Some(v(0.01)),
            mag: mag.then(|| v(2.0)),
            temp_c: Some((0..n).map(|i| 25.0 + i as f64 * 1e-4).collect()),
        }
    }

    #[test]
    fn pack_and_unpack_round_trip_bit_for_bit() {
        for (n, mag) in [(0, true), (1, false), (2500, true), (20_000, false)] {
            let r = rec(n, mag);
            let p = pack(&r);
            assert_eq!(p.len(), 3 + n * (1 + 3 + 3 + usize::from(mag) * 3 + 1));
            assert_eq!(unpack(&p), Ok(r), "n = {n}");
        }
        let none = RecordingData {
            t_s: vec![0.0, 1.0],
            ..Default::default()
        };
        assert_eq!(unpack(&pack(&none)), Ok(none));
    }

    #[test]
    fn broken_layouts_are_rejected_with_a_reason() {
        let p = pack(&rec(10, true));
        assert!(unpack(&p[..p.len() - 1]).is_err());
        assert!(unpack(&[]).is_err());
        let mut v = p.clone();
        v[0] = 2.0;
        assert!(unpack(&v).is_err());
        let mut v = p.clone();
        v[1] = f64::NAN;
        let e = unpack(&v).unwrap_err().to_string();
        assert!(e.contains("reload the page"), "{e}");
        let mut v = p;
        v[2] = 99.0;
        assert!(unpack(&v).is_err());
    }

    #[test]
    fn only_big_recordings_leave_the_json() {
        let mut small = Job::Track {
            recording: rec(PACK_MIN_SAMPLES - 1, true),
            calibration: None,
            options: Default::default(),
        };
        assert!(small.take_packed().is_none());
        assert_eq!(small.recording_mut().map(|r| r.t_s.len()), Some(999));
        let full = rec(PACK_MIN_SAMPLES, true);
        let mut big = Job::Track {
            recording: full.clone(),
            calibration: None,
            options: Default::default(),
        };
        let packed = big.take_packed().unwrap();
        assert_eq!(big.recording_mut().map(|r| r.t_s.len()), Some(0));
        big.put_packed(&packed).unwrap();
        assert_eq!(big.recording_mut(), Some(&mut full.clone()));
        let mut ping = Job::Ping {
            echo: String::new(),
            steps: 1,
        };
        assert!(ping.take_packed().is_none());
        assert!(ping.put_packed(&packed).is_err());
    }
}
