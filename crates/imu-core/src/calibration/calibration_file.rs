//! The calibration file users share (docs/calibration-format.md): JSON with a `version` and one object per
//! sensor holding T (3x3, list of rows) and bias (3) in the convention measured = T . true + bias
//! (Eq. 4.13, 4.20, 4.26), in SI units (m/s^2, rad/s, uT), plus how the calibration was obtained, and optionally
//! (magnetometer, accelerometer) the sensor's lag behind the gyrometer (`delay_s`, `delay_std_s`, thesis 6.6).
//!
//! Reading validates everything and rejects a bad file with a sentence naming the place:
//! size (at most 1 MB, checked before parsing), JSON syntax, version, dimensions, finite numbers, units,
//! invertible T, a plausible delay. Unknown fields are rejected (a misspelt `bais` must not silently drop a bias) except names
//! starting with `x-`, which are free for extensions and ignored; `quality` is a free map of numbers.

use crate::calibration::frame_consistency::FrameCheck;
use crate::calibration::{
    CalibrationMeta, CalibrationSet, SensorCalibration, SensorDelay, SensorKind, SensorModel,
};
use nalgebra::{Matrix3, Vector3};
use serde::Serialize;
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use thiserror::Error;

/// The version this code writes and reads.
pub const VERSION: u64 = 1;
/// Largest file accepted, bytes.
pub const MAX_BYTES: usize = 1_000_000;

const TOP_FIELDS: [&str; 7] = [
    "version",
    "name",
    "board",
    "accelerometer",
    "gyrometer",
    "magnetometer",
    "frame_check",
];
/// The fields of `frame_check` (`frame_consistency::FrameCheck`): counts, then angles in degrees.
const FRAME_FIELDS: [&str; 6] = [
    "moves",
    "gravity_rms_deg",
    "gravity_max_deg",
    "dip_poses",
    "dip_mean_deg",
    "dip_spread_deg",
];
const SENSOR_FIELDS: [&str; 12] = [
    "T",
    "bias",
    "unit",
    "method",
    "samples",
    "passes",
    "quality",
    "date",
    "notes",
    "delay_s",
    "delay_std_s",
    "measured_unit",
];
/// Largest lag a file may hold, s (a lag of seconds means the streams do not belong together).
pub const MAX_DELAY_S: f64 = 1.0;

/// What is wrong with a calibration file, and where.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CalibrationFileError {
    #[error("the file is {bytes} bytes; a calibration file is at most 1 MB: choose the .json calibration file, not a recording")]
    TooLarge { bytes: usize },
    #[error("the file is not UTF-8 text (byte {offset}): choose a .json calibration file")]
    NotText { offset: usize },
    #[error("the file is not valid JSON (line {line}, column {column}: {message}); a calibration file is a JSON object such as {{\"version\": 1, \"magnetometer\": {{...}}}}")]
    NotJson {
        line: usize,
        column: usize,
        message: String,
    },
    #[error("the file holds a number too large for a 64-bit float (line {line}, column {column}); every value must be a finite number")]
    NumberOutOfRange { line: usize, column: usize },
    #[error("the file is JSON but not an object: a calibration file is {{\"version\": 1, \"accelerometer\": {{...}}, ...}}")]
    NotAnObject,
    #[error("{path} is missing; {hint}")]
    Missing { path: String, hint: &'static str },
    #[error("{path} is {found}; it needs {expected}")]
    WrongType {
        path: String,
        found: &'static str,
        expected: &'static str,
    },
    #[error("{path} is not a field of a calibration file: check its spelling (extensions must start with x-)")]
    UnknownField { path: String },
    #[error("the file has version {found} but this imu-lab reads version 1: update imu-lab or export the calibration again")]
    UnsupportedVersion { found: String },
    #[error("{path} has {found} {what}; it needs {needed}")]
    WrongLength {
        path: String,
        what: &'static str,
        found: usize,
        needed: usize,
    },
    #[error("{path} is {found}, not a finite number; every entry of T and bias must be a number")]
    NotFinite { path: String, found: String },
    #[error("{sensor}.unit is '{found}' but {sensor} calibrations are in {expected}: convert T and bias to SI and write \"unit\": \"{expected}\"")]
    WrongUnit {
        sensor: &'static str,
        found: String,
        expected: &'static str,
    },
    #[error("{sensor}.T cannot be used: {reason}")]
    InvalidModel {
        sensor: &'static str,
        reason: String,
    },
    #[error("the file has no accelerometer, gyrometer or magnetometer calibration: calibrate a sensor first")]
    NoSensor,
    #[error("{path} is {found}; {hint}")]
    BadDelay {
        path: String,
        found: String,
        hint: &'static str,
    },
}

#[derive(Serialize)]
struct SensorOut<'a> {
    #[serde(rename = "T")]
    t: [[f64; 3]; 3],
    bias: [f64; 3],
    unit: &'static str,
    method: &'a str,
    samples: usize,
    passes: usize,
    quality: &'a BTreeMap<String, f64>,
    date: &'a str,
    notes: &'a str,
    /// Lag behind the gyrometer, s (optional; magnetometer and accelerometer).
    #[serde(skip_serializing_if = "Option::is_none")]
    delay_s: Option<f64>,
    /// Its standard deviation, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    delay_std_s: Option<f64>,
    /// The unit T and bias map from when not SI (optional).
    #[serde(skip_serializing_if = "Option::is_none")]
    measured_unit: Option<&'a str>,
}

#[derive(Serialize)]
struct FileOut<'a> {
    version: u64,
    name: &'a str,
    board: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    accelerometer: Option<SensorOut<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    gyrometer: Option<SensorOut<'a>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    magnetometer: Option<SensorOut<'a>>,
    /// Whether the sensors agree on one body frame (optional; `frame_consistency`).
    #[serde(skip_serializing_if = "Option::is_none")]
    frame_check: Option<&'a FrameCheck>,
}

fn sensor_out(kind: SensorKind, c: &SensorCalibration) -> SensorOut<'_> {
    let t = &c.model.t;
    SensorOut {
        t: [
            [t[(0, 0)], t[(0, 1)], t[(0, 2)]],
            [t[(1, 0)], t[(1, 1)], t[(1, 2)]],
            [t[(2, 0)], t[(2, 1)], t[(2, 2)]],
        ],
        bias: [c.model.bias.x, c.model.bias.y, c.model.bias.z],
        unit: kind.unit(),
        method: &c.meta.method,
        samples: c.meta.samples,
        passes: c.meta.passes,
        quality: &c.meta.quality,
        date: &c.meta.date,
        notes: &c.meta.notes,
        delay_s: c.delay.map(|d| d.lag_s),
        delay_std_s: c.delay.map(|d| d.std_s),
        measured_unit: c.measured_unit.as_deref(),
    }
}

/// Writes a calibration set as a version-1 calibration file (pretty JSON; numbers round-trip exactly).
/// A sensor is written under its slot's name (`accelerometer`, ...) with its slot's unit.
pub fn to_json(set: &CalibrationSet) -> String {
    let file = FileOut {
        version: VERSION,
        name: &set.name,
        board: &set.board,
        accelerometer: set
            .accelerometer
            .as_ref()
            .map(|c| sensor_out(SensorKind::Accelerometer, c)),
        gyrometer: set
            .gyrometer
            .as_ref()
            .map(|c| sensor_out(SensorKind::Gyrometer, c)),
        magnetometer: set
            .magnetometer
            .as_ref()
            .map(|c| sensor_out(SensorKind::Magnetometer, c)),
        frame_check: set.frame_check.as_ref(),
    };
    // Serialising plain structs of numbers and strings cannot fail; keep a valid document regardless.
    serde_json::to_string_pretty(&file).unwrap_or_else(|_| "{\"version\": 1}".to_string())
}

/// Reads a calibration file from bytes (checks the size and UTF-8 first).
pub fn from_bytes(bytes: &[u8]) -> Result<CalibrationSet, CalibrationFileError> {
    if bytes.len() > MAX_BYTES {
        return Err(CalibrationFileError::TooLarge { bytes: bytes.len() });
    }
    let text = std::str::from_utf8(bytes).map_err(|e| CalibrationFileError::NotText {
        offset: e.valid_up_to(),
    })?;
    from_json(text)
}

/// Reads and validates a calibration file.
pub fn from_json(text: &str) -> Result<CalibrationSet, CalibrationFileError> {
    if text.len() > MAX_BYTES {
        return Err(CalibrationFileError::TooLarge { bytes: text.len() });
    }
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let value: Value = serde_json::from_str(text).map_err(|e| {
        let (line, column) = (e.line(), e.column());
        let message = e.to_string();
        if message.contains("number out of range") {
            CalibrationFileError::NumberOutOfRange { line, column }
        } else {
            let message = message
                .split(" at line ")
                .next()
                .unwrap_or(&message)
                .to_string();
            CalibrationFileError::NotJson {
                line,
                column,
                message,
            }
        }
    })?;
    let top = value.as_object().ok_or(CalibrationFileError::NotAnObject)?;
    check_fields(top, &TOP_FIELDS, "")?;
    match top.get("version") {
        None => {
            return Err(CalibrationFileError::Missing {
                path: "version".into(),
                hint: "write \"version\": 1 at the top of the file",
            })
        }
        Some(v) if v.as_u64() == Some(VERSION) => {}
        Some(v) => {
            return Err(CalibrationFileError::UnsupportedVersion {
                found: clip(&v.to_string()),
            })
        }
    }
    let name = opt_string(top, "name", "name")?;
    let board = opt_string(top, "board", "board")?;
    let mut set = CalibrationSet {
        name,
        board,
        ..Default::default()
    };
    for kind in [
        SensorKind::Accelerometer,
        SensorKind::Gyrometer,
        SensorKind::Magnetometer,
    ] {
        match top.get(kind.name()) {
            None | Some(Value::Null) => {}
            Some(v) => set.set(sensor(kind, v)?),
        }
    }
    if set.accelerometer.is_none() && set.gyrometer.is_none() && set.magnetometer.is_none() {
        return Err(CalibrationFileError::NoSensor);
    }
    match top.get("frame_check") {
        None | Some(Value::Null) => {}
        Some(v) => set.frame_check = Some(frame_check(v)?),
    }
    Ok(set)
}

/// The optional `frame_check` object: whole counts and finite, non-negative angles (the dip's three may be null
/// or absent together, for a set without a magnetometer).
fn frame_check(v: &Value) -> Result<FrameCheck, CalibrationFileError> {
    let obj = v.as_object().ok_or(CalibrationFileError::WrongType {
        path: "frame_check".into(),
        found: type_name(v),
        expected: "an object of the frame check's figures",
    })?;
    check_fields(obj, &FRAME_FIELDS, "frame_check")?;
    let count = |key: &str| -> Result<usize, CalibrationFileError> {
        match obj.get(key) {
            None | Some(Value::Null) => Ok(0),
            Some(x) => x
                .as_u64()
                .map(|n| n as usize)
                .ok_or(CalibrationFileError::WrongType {
                    path: format!("frame_check.{key}"),
                    found: type_name(x),
                    expected: "a whole number",
                }),
        }
    };
    let angle = |key: &str| -> Result<Option<f64>, CalibrationFileError> {
        match obj.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(x) => match x.as_f64() {
                Some(a) if (0.0..=360.0).contains(&a) => Ok(Some(a)),
                _ => Err(CalibrationFileError::WrongType {
                    path: format!("frame_check.{key}"),
                    found: type_name(x),
                    expected: "an angle in degrees, 0 to 360",
                }),
            },
        }
    };
    let need = |key: &'static str| -> Result<f64, CalibrationFileError> {
        angle(key)?.ok_or(CalibrationFileError::Missing {
            path: format!("frame_check.{key}"),
            hint: "the frame check needs its gravity figures: remove frame_check, or write them",
        })
    };
    Ok(FrameCheck {
        moves: count("moves")?,
        gravity_rms_deg: need("gravity_rms_deg")?,
        gravity_max_deg: need("gravity_max_deg")?,
        dip_poses: count("dip_poses")?,
        dip_mean_deg: angle("dip_mean_deg")?,
        dip_spread_deg: angle("dip_spread_deg")?,
    })
}

fn clip(s: &str) -> String {
    let mut out: String = s.chars().take(40).collect();
    if s.chars().count() > 40 {
        out.push_str("...");
    }
    out
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "true/false",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "a list",
        Value::Object(_) => "an object",
    }
}

fn join(prefix: &str, key: &str) -> String {
    if prefix.is_empty() {
        key.to_string()
    } else {
        format!("{prefix}.{key}")
    }
}

fn check_fields(
    obj: &Map<String, Value>,
    allowed: &[&str],
    prefix: &str,
) -> Result<(), CalibrationFileError> {
    for key in obj.keys() {
        if !allowed.contains(&key.as_str()) && !key.starts_with("x-") {
            return Err(CalibrationFileError::UnknownField {
                path: join(prefix, &clip(key)),
            });
        }
    }
    Ok(())
}

fn opt_string(
    obj: &Map<String, Value>,
    key: &str,
    path: &str,
) -> Result<String, CalibrationFileError> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(String::new()),
        Some(Value::String(s)) => Ok(s.clone()),
        Some(v) => Err(CalibrationFileError::WrongType {
            path: path.to_string(),
            found: type_name(v),
            expected: "a string",
        }),
    }
}

fn opt_count(
    obj: &Map<String, Value>,
    key: &str,
    path: &str,
) -> Result<usize, CalibrationFileError> {
    match obj.get(key) {
        None | Some(Value::Null) => Ok(0),
        Some(v) => v.as_u64().and_then(|n| usize::try_from(n).ok()).ok_or(
            CalibrationFileError::WrongType {
                path: path.to_string(),
                found: if v.is_number() {
                    "not a whole number from 0"
                } else {
                    type_name(v)
                },
                expected: "a whole number of 0 or more",
            },
        ),
    }
}

fn finite(v: &Value, path: String) -> Result<f64, CalibrationFileError> {
    match v.as_f64() {
        Some(x) if x.is_finite() && v.is_number() => Ok(x),
        _ => Err(CalibrationFileError::NotFinite {
            path,
            found: match v {
                Value::String(s) => format!("the string \"{}\"", clip(s)),
                other => clip(&other.to_string()),
            },
        }),
    }
}

fn three(v: &Value, path: &str, what: &'static str) -> Result<[f64; 3], CalibrationFileError> {
    let list = v.as_array().ok_or(CalibrationFileError::WrongType {
        path: path.to_string(),
        found: type_name(v),
        expected: "a list of 3 numbers",
    })?;
    if list.len() != 3 {
        return Err(CalibrationFileError::WrongLength {
            path: path.to_string(),
            what,
            found: list.len(),
            needed: 3,
        });
    }
    let mut out = [0.0; 3];
    for (k, (slot, x)) in out.iter_mut().zip(list).enumerate() {
        *slot = finite(x, format!("{path} entry {}", k + 1))?;
    }
    Ok(out)
}

fn sensor(kind: SensorKind, v: &Value) -> Result<SensorCalibration, CalibrationFileError> {
    let name = kind.name();
    let obj = v.as_object().ok_or(CalibrationFileError::WrongType {
        path: name.to_string(),
        found: type_name(v),
        expected: "an object with T, bias and unit",
    })?;
    check_fields(obj, &SENSOR_FIELDS, name)?;
    let t_path = format!("{name}.T");
    let t_val = obj.get("T").ok_or(CalibrationFileError::Missing {
        path: t_path.clone(),
        hint: "write T as a list of 3 rows of 3 numbers, e.g. [[1,0,0],[0,1,0],[0,0,1]]",
    })?;
    let rows = t_val.as_array().ok_or(CalibrationFileError::WrongType {
        path: t_path.clone(),
        found: type_name(t_val),
        expected: "a list of 3 rows of 3 numbers",
    })?;
    if rows.len() != 3 {
        return Err(CalibrationFileError::WrongLength {
            path: t_path,
            what: "rows",
            found: rows.len(),
            needed: 3,
        });
    }
    let mut t = Matrix3::zeros();
    for (r, row) in rows.iter().enumerate() {
        let vals = three(row, &format!("{name}.T row {}", r + 1), "numbers")?;
        for (c, x) in vals.iter().enumerate() {
            t[(r, c)] = *x;
        }
    }
    let bias_path = format!("{name}.bias");
    let bias_val = obj.get("bias").ok_or(CalibrationFileError::Missing {
        path: bias_path.clone(),
        hint: "write bias as a list of 3 numbers in the sensor's SI unit",
    })?;
    let bias = Vector3::from(three(bias_val, &bias_path, "numbers")?);
    match obj.get("unit") {
        None => {
            return Err(CalibrationFileError::Missing {
                path: format!("{name}.unit"),
                hint: "write the unit (m/s^2, rad/s or uT) so the file cannot be misread",
            })
        }
        Some(Value::String(u)) if u == kind.unit() => {}
        Some(Value::String(u)) => {
            return Err(CalibrationFileError::WrongUnit {
                sensor: name,
                found: clip(u),
                expected: kind.unit(),
            })
        }
        Some(other) => {
            return Err(CalibrationFileError::WrongType {
                path: format!("{name}.unit"),
                found: type_name(other),
                expected: "a string",
            })
        }
    }
    let model = SensorModel::try_new(t, bias).map_err(|e| CalibrationFileError::InvalidModel {
        sensor: name,
        reason: e.to_string(),
    })?;
    let mut quality = BTreeMap::new();
    match obj.get("quality") {
        None | Some(Value::Null) => {}
        Some(Value::Object(q)) => {
            for (k, x) in q {
                quality.insert(k.clone(), finite(x, format!("{name}.quality.{}", clip(k)))?);
            }
        }
        Some(other) => {
            return Err(CalibrationFileError::WrongType {
                path: format!("{name}.quality"),
                found: type_name(other),
                expected: "an object of named numbers",
            })
        }
    }
    let meta = CalibrationMeta {
        method: opt_string(obj, "method", &format!("{name}.method"))?,
        samples: opt_count(obj, "samples", &format!("{name}.samples"))?,
        passes: opt_count(obj, "passes", &format!("{name}.passes"))?,
        quality,
        date: opt_string(obj, "date", &format!("{name}.date"))?,
        notes: opt_string(obj, "notes", &format!("{name}.notes"))?,
    };
    let mut cal = SensorCalibration::new(kind, model, meta);
    cal.delay = delay(kind, obj)?;
    let measured = opt_string(obj, "measured_unit", &format!("{name}.measured_unit"))?;
    cal.measured_unit = (!measured.trim().is_empty()).then_some(measured);
    Ok(cal)
}

/// The optional lag behind the gyrometer (`delay_s`, `delay_std_s`), checked.
fn delay(
    kind: SensorKind,
    obj: &Map<String, Value>,
) -> Result<Option<SensorDelay>, CalibrationFileError> {
    let name = kind.name();
    let get = |key: &str| -> Result<Option<f64>, CalibrationFileError> {
        match obj.get(key) {
            None | Some(Value::Null) => Ok(None),
            Some(v) => finite(v, format!("{name}.{key}")).map(Some),
        }
    };
    let (lag, std) = (get("delay_s")?, get("delay_std_s")?);
    let Some(lag) = lag else {
        if std.is_some() {
            return Err(CalibrationFileError::Missing {
                path: format!("{name}.delay_s"),
                hint: "delay_std_s is the uncertainty of delay_s: write both or neither",
            });
        }
        return Ok(None);
    };
    if kind == SensorKind::Gyrometer {
        return Err(CalibrationFileError::BadDelay {
            path: format!("{name}.delay_s"),
            found: format!("{lag}"),
            hint: "delays are measured against the gyrometer, so only the magnetometer and accelerometer carry one: remove it",
        });
    }
    if lag.abs() > MAX_DELAY_S {
        return Err(CalibrationFileError::BadDelay {
            path: format!("{name}.delay_s"),
            found: format!("{lag} s"),
            hint: "a lag is at most 1 s either way (it is in seconds, not milliseconds)",
        });
    }
    let std = std.unwrap_or(0.0);
    if std < 0.0 {
        return Err(CalibrationFileError::BadDelay {
            path: format!("{name}.delay_std_s"),
            found: format!("{std}"),
            hint: "a standard deviation is 0 or more",
        });
    }
    Ok(Some(SensorDelay {
        lag_s: lag,
        std_s: std,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn set() -> CalibrationSet {
        let mut quality = BTreeMap::new();
        quality.insert("spread_pct".to_string(), 0.8123456789012345);
        let t = Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123);
        CalibrationSet {
            name: "desk".into(),
            board: "TM4C123 + CJMCU-10DOF".into(),
            frame_check: None,
            accelerometer: None,
            gyrometer: Some(SensorCalibration::new(
                SensorKind::Gyrometer,
                SensorModel::try_new(Matrix3::identity() * 1.01, Vector3::new(0.01, -0.02, 0.003))
                    .unwrap(),
                CalibrationMeta::default(),
            )),
            magnetometer: Some(SensorCalibration::new(
                SensorKind::Magnetometer,
                SensorModel::try_new(t, Vector3::new(-21.5, 11.0, -50.3)).unwrap(),
                CalibrationMeta {
                    method: "improved".into(),
                    samples: 20000,
                    passes: 2,
                    quality,
                    date: "2026-12-12T22:00:00Z".into(),
                    notes: "tumble".into(),
                },
            )),
        }
    }

    fn mag_file(t: &str, bias: &str, unit: &str) -> String {
        format!(r#"{{"version": 1, "magnetometer": {{"T": {t}, "bias": {bias}, "unit": {unit}}}}}"#)
    }
    const I: &str = "[[1,0,0],[0,1,0],[0,0,1]]";

    #[test]
    fn round_trip_is_exact() {
        let s = set();
        let text = to_json(&s);
        assert!(text.contains("\"version\": 1"));
        assert!(text.contains("\"unit\": \"uT\""));
        assert!(
            !text.contains("accelerometer"),
            "absent sensors are left out"
        );
        assert_eq!(from_json(&text).unwrap(), s);
        assert_eq!(from_bytes(text.as_bytes()).unwrap(), s);
    }

    /// A calibration solved on raw counts says so: `measured_unit` round-trips, is absent for SI, and a
    /// non-string is refused.
    #[test]
    fn measured_unit_round_trips_and_is_optional() {
        let mut s = set();
        assert!(!to_json(&s).contains("measured_unit"));
        if let Some(m) = s.magnetometer.as_mut() {
            m.measured_unit = Some("raw counts (unit unknown)".into());
        }
        let text = to_json(&s);
        assert!(
            text.contains("\"measured_unit\": \"raw counts (unit unknown)\""),
            "{text}"
        );
        assert_eq!(from_json(&text).unwrap(), s);
        let bad = text.replace("\"raw counts (unit unknown)\"", "3");
        assert!(from_json(&bad)
            .unwrap_err()
            .to_string()
            .contains("magnetometer.measured_unit"));
    }

    #[test]
    fn delay_round_trips_and_old_files_still_load() {
        let mut s = set();
        if let Some(m) = s.magnetometer.as_mut() {
            m.delay = Some(SensorDelay {
                lag_s: 0.0153,
                std_s: 0.00041,
            });
        }
        let text = to_json(&s);
        assert!(text.contains("\"delay_s\": 0.0153") && text.contains("\"delay_std_s\": 0.00041"));
        assert_eq!(from_json(&text).unwrap(), s);
        // A file without the field (every file before it) loads with no delay.
        let old = from_json(&mag_file(I, "[0,0,0]", "\"uT\"")).unwrap();
        assert_eq!(old.magnetometer.unwrap().delay, None);
        let with = |extra: &str| from_json(&mag_file(I, "[0,0,0]", &format!("\"uT\", {extra}")));
        let d = with("\"delay_s\": -0.002")
            .unwrap()
            .magnetometer
            .unwrap()
            .delay
            .unwrap();
        assert_eq!((d.lag_s, d.std_s), (-0.002, 0.0));
        let e = with("\"delay_s\": 15").unwrap_err();
        assert!(e.to_string().contains("seconds, not milliseconds"), "{e}");
        let e = with("\"delay_std_s\": 0.001").unwrap_err();
        assert!(
            e.to_string().starts_with("magnetometer.delay_s is missing"),
            "{e}"
        );
        let e = with("\"delay_s\": 0.01, \"delay_std_s\": -1").unwrap_err();
        assert!(e.to_string().contains("0 or more"), "{e}");
        let e = with("\"delay_s\": \"x\"").unwrap_err();
        assert!(
            e.to_string().contains("magnetometer.delay_s is the string"),
            "{e}"
        );
        let gyro = r#"{"version":1,"gyrometer":{"T":[[1,0,0],[0,1,0],[0,0,1]],"bias":[0,0,0],"unit":"rad/s","delay_s":0.01}}"#;
        let e = from_json(gyro).unwrap_err();
        assert!(
            e.to_string().contains("measured against the gyrometer"),
            "{e}"
        );
    }

    #[test]
    fn minimal_file_and_extensions() {
        let s = from_json(&mag_file(I, "[1,2,3]", "\"uT\"")).unwrap();
        assert_eq!(
            s.magnetometer.unwrap().model.bias,
            Vector3::new(1.0, 2.0, 3.0)
        );
        let ext = r#"{"version":1,"x-app":{"any":"thing"},"gyrometer":{"T":[[1,0,0],[0,1,0],[0,0,1]],"bias":[0,0,0],"unit":"rad/s","x-temp":25}}"#;
        assert!(from_json(ext).unwrap().gyrometer.is_some());
    }

    #[test]
    fn each_rejection_says_where() {
        use CalibrationFileError as E;
        let msg = |text: &str| from_json(text).unwrap_err();
        let e = msg(&mag_file("[[1,0,0],[0,1],[0,0,1]]", "[0,0,0]", "\"uT\""));
        assert_eq!(
            e.to_string(),
            "magnetometer.T row 2 has 2 numbers; it needs 3"
        );
        let e = msg(&mag_file("[[1,0,0],[0,1,0]]", "[0,0,0]", "\"uT\""));
        assert!(
            matches!(
                e,
                E::WrongLength {
                    what: "rows",
                    found: 2,
                    ..
                }
            ),
            "{e}"
        );
        let e = msg(&mag_file(I, "[0,0]", "\"uT\""));
        assert_eq!(e.to_string(), "magnetometer.bias has 2 numbers; it needs 3");
        let e = msg(&mag_file(
            "[[1,0,0],[0,null,0],[0,0,1]]",
            "[0,0,0]",
            "\"uT\"",
        ));
        assert!(
            e.to_string()
                .starts_with("magnetometer.T row 2 entry 2 is null"),
            "{e}"
        );
        let e = msg(&mag_file(I, "[0,\"NaN\",0]", "\"uT\""));
        assert!(
            e.to_string().contains("bias entry 2 is the string \"NaN\""),
            "{e}"
        );
        let e = msg(&mag_file(I, "[0,1e999,0]", "\"uT\""));
        assert!(matches!(e, E::NumberOutOfRange { line: 1, .. }), "{e:?}");
        let e = msg(&mag_file("[[1,0,0],[2,0,0],[0,0,1]]", "[0,0,0]", "\"uT\""));
        assert!(
            matches!(
                e,
                E::InvalidModel {
                    sensor: "magnetometer",
                    ..
                }
            ),
            "{e}"
        );
        assert!(e.to_string().contains("singular"));
        let e = msg(&mag_file(I, "[0,0,0]", "\"G\""));
        assert!(e.to_string().contains("magnetometer.unit is 'G'"), "{e}");
        let e = msg(&mag_file(I, "[0,0,0]", "5"));
        assert!(matches!(e, E::WrongType { .. }));
        let e =
            msg(r#"{"version":1,"magnetometer":{"T":[[1,0,0],[0,1,0],[0,0,1]],"bias":[0,0,0]}}"#);
        assert!(
            e.to_string().starts_with("magnetometer.unit is missing"),
            "{e}"
        );
        let e = msg(
            r#"{"version":1,"magnetometer":{"T":[[1,0,0],[0,1,0],[0,0,1]],"bais":[0,0,0],"unit":"uT"}}"#,
        );
        assert_eq!(
            e,
            E::UnknownField {
                path: "magnetometer.bais".into()
            }
        );
        let e = msg(r#"{"version":2,"magnetometer":{}}"#);
        assert!(e.to_string().contains("version 2"), "{e}");
        let e = msg(r#"{"magnetometer":{}}"#);
        assert!(e.to_string().starts_with("version is missing"));
        assert_eq!(msg(r#"{"version":1}"#), E::NoSensor);
        assert_eq!(msg("[1,2]"), E::NotAnObject);
        assert!(matches!(
            msg("{\"version\": 1,"),
            E::NotJson { line: 1, .. }
        ));
        assert!(matches!(msg(""), E::NotJson { .. }));
        let e = msg(r#"{"version":1,"name":3,"magnetometer":null}"#);
        assert!(
            e.to_string()
                .contains("name is a number; it needs a string"),
            "{e}"
        );
        let e = msg(&mag_file(I, "[0,0,0]", "\"uT\"").replace("\"uT\"", "\"uT\", \"samples\": -3"));
        assert!(e.to_string().contains("magnetometer.samples"), "{e}");
        let e = msg(&mag_file(I, "[0,0,0]", "\"uT\"")
            .replace("\"uT\"", "\"uT\", \"quality\": {\"gaps_pct\": \"x\"}"));
        assert!(
            e.to_string().contains("magnetometer.quality.gaps_pct"),
            "{e}"
        );
        let big = " ".repeat(MAX_BYTES + 1);
        assert_eq!(
            msg(&big),
            E::TooLarge {
                bytes: MAX_BYTES + 1
            }
        );
        assert_eq!(from_bytes(b"{\xff}"), Err(E::NotText { offset: 1 }));
    }

    /// The optional frame check round-trips; a file without it (every older file) loads with none; a set
    /// without a magnetometer writes no dip; a wrong figure is named.
    #[test]
    fn the_frame_check_is_optional_and_checked() {
        let mut s = set();
        s.frame_check = Some(FrameCheck {
            moves: 11,
            gravity_rms_deg: 0.022,
            gravity_max_deg: 0.04,
            dip_poses: 12,
            dip_mean_deg: Some(153.15),
            dip_spread_deg: Some(0.031),
        });
        let text = to_json(&s);
        assert!(
            text.contains("\"frame_check\"") && text.contains("\"gravity_rms_deg\": 0.022"),
            "{text}"
        );
        assert_eq!(from_json(&text).unwrap(), s);
        s.frame_check = None;
        let old = to_json(&s);
        assert!(!old.contains("frame_check"));
        assert_eq!(from_json(&old).unwrap().frame_check, None);
        let gyro_only = r#"{"version":1,"gyrometer":{"T":[[1,0,0],[0,1,0],[0,0,1]],"bias":[0,0,0],"unit":"rad/s"},
            "frame_check":{"moves":3,"gravity_rms_deg":0.5,"gravity_max_deg":0.9,"dip_poses":0,"dip_mean_deg":null,"dip_spread_deg":null}}"#;
        let f = from_json(gyro_only).unwrap().frame_check.unwrap();
        assert_eq!(
            (f.moves, f.gravity_rms_deg, f.dip_spread_deg),
            (3, 0.5, None)
        );
        let bad = gyro_only.replace("0.5,", "-1,");
        assert!(from_json(&bad)
            .unwrap_err()
            .to_string()
            .starts_with("frame_check.gravity_rms_deg is"));
        let typo = gyro_only.replace("\"moves\"", "\"move\"");
        assert!(from_json(&typo)
            .unwrap_err()
            .to_string()
            .starts_with("frame_check.move is not a field"));
    }
}
