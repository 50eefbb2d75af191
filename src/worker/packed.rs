//! A recording as one flat `f64` array, so a big job's columns cross `postMessage` as a transferred
//! `Float64Array` (a memory copy) instead of inside its JSON text (every number formatted and parsed).
//!
//! Recording layout: `[PACK_VERSION, n, flags, t_s (n), acc (3n)?, gyr (3n)?, mag (3n)?, temp_c (n)?]`,
//! vectors as x, y, z per sample; `flags` has bit 0 acc, 1 gyr, 2 mag, 3 temp_c. Units as in
//! [`RecordingData`]. A track result (worker to page) packs the same way:
//! `[PACK_VERSION, n, t_s (n), position_m (3n), velocity_mps (3n), stance (n, 0 or 1)]`.
//!
//! On the wire the message is `{ json, columns }`: the JSON text with the packed arrays left empty, and
//! the `Float64Array`, transferred ([`to_message`], [`from_message`]).

use super::protocol::{Job, JobResult};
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
    /// The recording the job works on (every job but `Ping` and `ThesisFigures` has one).
    pub fn recording_mut(&mut self) -> Option<&mut RecordingData> {
        match self {
            Job::Ping { .. } | Job::ThesisFigures { .. } => None,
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

impl JobResult {
    /// Takes a big track's arrays out, packed (see the module doc); other results stay whole.
    pub fn take_packed(&mut self) -> Option<Vec<f64>> {
        let JobResult::Track {
            t_s,
            position_m,
            velocity_mps,
            stance,
            ..
        } = self
        else {
            return None;
        };
        let n = t_s.len();
        if n < PACK_MIN_SAMPLES
            || position_m.len() != n
            || velocity_mps.len() != n
            || stance.len() != n
        {
            return None;
        }
        let mut out = Vec::with_capacity(2 + 8 * n);
        out.extend_from_slice(&[PACK_VERSION, n as f64]);
        out.append(t_s);
        out.extend(position_m.iter().flatten());
        out.extend(velocity_mps.iter().flatten());
        out.extend(stance.iter().map(|&s| f64::from(u8::from(s))));
        position_m.clear();
        velocity_mps.clear();
        stance.clear();
        Some(out)
    }

    /// Puts a packed track back into the result.
    pub fn put_packed(&mut self, data: &[f64]) -> Result<(), PackError> {
        let JobResult::Track {
            t_s,
            position_m,
            velocity_mps,
            stance,
            ..
        } = self
        else {
            return Err(PackError::Layout(
                "arrays came with a result that has none".into(),
            ));
        };
        if data.len() < 2 || data[0] != PACK_VERSION || !(data[1] >= 0.0 && data[1].fract() == 0.0)
        {
            return Err(PackError::Layout(
                "the track does not start with the version and a length".into(),
            ));
        }
        let n = data[1] as usize;
        if data.len() != 2 + 8 * n {
            return Err(PackError::Layout(format!(
                "{} values where a track of {n} samples needs {}",
                data.len(),
                2 + 8 * n
            )));
        }
        let v3 = |c: &[f64]| c.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
        *t_s = data[2..2 + n].to_vec();
        *position_m = v3(&data[2 + n..2 + 4 * n]);
        *velocity_mps = v3(&data[2 + 4 * n..2 + 7 * n]);
        *stance = data[2 + 7 * n..].iter().map(|&s| s != 0.0).collect();
        Ok(())
    }
}

/// The `{ json, columns }` message for `postMessage`, and the transfer list (the array's buffer).
#[cfg(target_arch = "wasm32")]
pub fn to_message(text: &str, columns: &[f64]) -> (wasm_bindgen::JsValue, js_sys::Array) {
    use wasm_bindgen::JsValue;
    let array = js_sys::Float64Array::new_with_length(columns.len() as u32);
    array.copy_from(columns);
    let message = js_sys::Object::new();
    let _ = js_sys::Reflect::set(&message, &"json".into(), &JsValue::from_str(text));
    let _ = js_sys::Reflect::set(&message, &"columns".into(), &array);
    // Transferred, not cloned: the sender's copy is detached, the receiver gets the memory as is.
    (message.into(), js_sys::Array::of1(&array.buffer()))
}

/// The JSON text and the packed arrays of a `{ json, columns }` message; `None` for anything else.
#[cfg(target_arch = "wasm32")]
pub fn from_message(data: &wasm_bindgen::JsValue) -> Option<(String, Vec<f64>)> {
    use wasm_bindgen::JsCast;
    let field = |k: &str| js_sys::Reflect::get(data, &wasm_bindgen::JsValue::from_str(k)).ok();
    let text = field("json")?.as_string()?;
    let columns = field("columns")?
        .dyn_into::<js_sys::Float64Array>()
        .ok()?
        .to_vec();
    Some((text, columns))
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

    fn track(n: usize) -> JobResult {
        JobResult::Track {
            t_s: (0..n).map(|i| i as f64 * 1e-3).collect(),
            position_m: (0..n).map(|i| [i as f64, 0.5, -1e-9]).collect(),
            velocity_mps: (0..n).map(|i| [0.1, i as f64 * 1e-6, 0.0]).collect(),
            stance: (0..n).map(|i| i % 3 == 0).collect(),
            footfalls: vec![(0, 1), (3, 4)],
            distance_m: 1.5,
            end_to_start_m: 1.25,
            summary: "zupt: 1.5 m".into(),
            threshold: None,
            north: None,
        }
    }

    #[test]
    fn a_big_track_result_packs_and_unpacks_exactly() {
        let whole = track(PACK_MIN_SAMPLES + 7);
        let mut light = whole.clone();
        let packed = light.take_packed().unwrap();
        assert_eq!(packed.len(), 2 + 8 * (PACK_MIN_SAMPLES + 7));
        // The JSON part keeps the scalars and the summary, not the arrays.
        let text = serde_json::to_string(&light).unwrap();
        assert!(text.len() < 300 && text.contains("zupt: 1.5 m"), "{text}");
        let mut back: JobResult = serde_json::from_str(&text).unwrap();
        back.put_packed(&packed).unwrap();
        assert_eq!(back, whole);
        // Small tracks and other results stay whole; broken arrays are refused.
        assert!(track(10).take_packed().is_none());
        assert!(JobResult::Pong { echo: "x".into() }.take_packed().is_none());
        assert!(back.put_packed(&packed[..packed.len() - 1]).is_err());
        assert!(JobResult::Pong { echo: "x".into() }
            .put_packed(&packed)
            .is_err());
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
