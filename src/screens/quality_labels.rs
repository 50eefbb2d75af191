//! Readable labels and units for the quality figures a calibration file carries (`meta.quality`, keyed as
//! the core's solvers write them, e.g. "spread_pct"), so the Library shows "magnetometer: spread of |m|
//! 0.81 %" rather than the raw key (issue 18 item 8). A figure computed on the measured values of a
//! calibration solved on data not in SI (an imucal session's raw counts: the file's `measured_unit`) is in
//! that unit, not the SI unit its key names, and says so (`measured_unit`, as `imu-lab calibrate` prints it).
//! Plain data, tested natively.

use std::collections::BTreeMap;

use imu_core::calibration::{CalibrationSet, SensorCalibration};

/// The label and unit of a quality key (without its "<sensor>." prefix).
pub fn label(key: &str) -> (String, &'static str) {
    let fixed = match key {
        "spread_pct" => Some(("spread of the field magnitude |m| (std / mean)", "%")),
        "gaps_pct" => Some(("coverage gaps (MotionCal's gap error)", "%")),
        "wobble_pct" => Some(("wobble (sphere centre offset / radius)", "%")),
        "fit_error_pct" => Some(("fit error (rms radial error / field)", "%")),
        "noise_ut" => Some(("noise per axis (from the ellipsoid fit)", "uT")),
        "residual_rms_ut" => Some(("rms residual of the rotated magnetometer vector", "uT")),
        "residual_rms_unit" => Some((
            "rms residual of the rotated gravity direction",
            "(unit vector)",
        )),
        "residual_rms_mps2" => Some(("rms residual of |a| against g", "m/s^2")),
        "poses" => Some(("still poses used", "")),
        "bias_spread_rad_s" => Some(("spread of the bias over the still poses", "rad/s")),
        _ => None,
    };
    if let Some((l, u)) = fixed {
        return (l.to_string(), u);
    }
    // "<sensor>_lag_ms", "<sensor>_lag_std_ms", "<sensor>_lag_explained" (gyro step's delay estimates).
    for (suffix, what, unit) in [
        ("_lag_std_ms", "lag uncertainty (1 sigma)", "ms"),
        ("_lag_ms", "lag behind the gyrometer", "ms"),
        (
            "_lag_explained",
            "share of its change the lag explains (0-1)",
            "",
        ),
    ] {
        if let Some(sensor) = key.strip_suffix(suffix) {
            let sensor = match sensor {
                "mag" => "magnetometer",
                "acc" => "accelerometer",
                s => s,
            };
            return (format!("{sensor} {what}"), unit);
        }
    }
    // Unknown keys (a file from a newer version): the key itself, with the unit its suffix names.
    let unit = if key.ends_with("_pct") {
        "%"
    } else if key.ends_with("_ms") {
        "ms"
    } else if key.ends_with("_ut") {
        "uT"
    } else if key.ends_with("_mps2") {
        "m/s^2"
    } else if key.ends_with("_rad_s") {
        "rad/s"
    } else {
        ""
    };
    (key.replace('_', " "), unit)
}

/// A value as the Library shows it: 3-4 significant digits.
pub fn number(v: f64) -> String {
    // Whole numbers (pose counts) and values of 100 or more: no decimals.
    if (v == v.trunc() && v.abs() < 1e6) || v.abs() >= 100.0 {
        format!("{v:.0}")
    } else if v.abs() >= 1.0 {
        format!("{v:.2}")
    } else {
        format!("{v:.4}")
    }
}

/// The unit quality figure `key` of `cal` is really in, when it is the measured unit rather than the SI unit its
/// key names (`imu_core::calibration::measured_unit::quality_unit`, the rule `imu-lab calibrate` follows too).
pub fn measured_unit<'a>(cal: &'a SensorCalibration, key: &str) -> Option<&'a str> {
    imu_core::calibration::measured_unit::quality_unit(cal, key)
}

/// A quality figure (key without its "<sensor>." prefix) as a table row: its label, and its value with the unit
/// ("spread_pct", 0.81 -> "spread of the field magnitude |m| (std / mean)", "0.8100 %"). `measured`: the unit
/// it is really in when computed on values not in SI (`measured_unit`): the value carries that unit and the
/// label says so.
pub fn row_in(key: &str, v: f64, measured: Option<&str>) -> (String, String) {
    let (l, unit) = label(key);
    match measured {
        Some(m) => (
            format!("{l} (computed on the measured values, not {unit})"),
            format!("{} {m}", number(v)),
        ),
        None => (l, format!("{} {unit}", number(v)).trim_end().to_string()),
    }
}

/// `row_in` for a figure in its key's unit.
pub fn row(key: &str, v: f64) -> (String, String) {
    row_in(key, v, None)
}

/// Quality figure `key` of `cal` as a table row, in the unit it is really in (`measured_unit`).
pub fn row_of(cal: &SensorCalibration, key: &str, v: f64) -> (String, String) {
    row_in(key, v, measured_unit(cal, key))
}

/// One stored quality entry ("magnetometer.spread_pct", 0.81) as a line:
/// "magnetometer: spread of the field magnitude |m| (std / mean) 0.8100 %"; `measured` as in `row_in`.
pub fn line_in(stored_key: &str, v: f64, measured: Option<&str>) -> String {
    let (sensor, key) = stored_key.split_once('.').unwrap_or(("", stored_key));
    let (l, value) = row_in(key, v, measured);
    if sensor.is_empty() {
        format!("{l}: {value}")
    } else {
        format!("{sensor}: {l} {value}")
    }
}

/// `line_in` for a figure in its key's unit.
pub fn line(stored_key: &str, v: f64) -> String {
    line_in(stored_key, v, None)
}

/// A library entry's quality figures (keyed "<sensor>.<metric>") as lines, each in the unit it is really in:
/// the sensor's calibration in `set` (the entry's file, if it reads) says what it was measured in.
pub fn entry_lines(quality: &BTreeMap<String, f64>, set: Option<&CalibrationSet>) -> Vec<String> {
    quality
        .iter()
        .map(|(stored_key, v)| {
            let (sensor, key) = stored_key.split_once('.').unwrap_or(("", stored_key));
            let measured = set.and_then(|s| {
                [&s.magnetometer, &s.gyrometer, &s.accelerometer]
                    .into_iter()
                    .flatten()
                    .find(|c| c.kind.name() == sensor)
                    .and_then(|c| measured_unit(c, key))
            });
            line_in(stored_key, *v, measured)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_key_the_solvers_write_has_a_label_and_its_unit() {
        assert_eq!(
            line("magnetometer.spread_pct", 0.8123),
            "magnetometer: spread of the field magnitude |m| (std / mean) 0.8123 %"
        );
        assert_eq!(
            line("gyrometer.mag_lag_ms", 7.512),
            "gyrometer: magnetometer lag behind the gyrometer 7.51 ms"
        );
        assert_eq!(
            line("gyrometer.mag_lag_explained", 0.885),
            "gyrometer: magnetometer share of its change the lag explains (0-1) 0.8850"
        );
        assert_eq!(
            line("accelerometer.poses", 12.0),
            "accelerometer: still poses used 12"
        );
        assert_eq!(label("residual_rms_mps2").1, "m/s^2");
        assert_eq!(
            row("noise_ut", 0.6009),
            (
                "noise per axis (from the ellipsoid fit)".to_string(),
                "0.6009 uT".to_string()
            )
        );
        assert_eq!(
            label("acc_lag_std_ms").0,
            "accelerometer lag uncertainty (1 sigma)"
        );
        // A key from a newer file: readable, its unit from the suffix.
        assert_eq!(label("drift_ms"), ("drift ms".to_string(), "ms"));
    }

    /// A calibration solved on an imucal session's raw counts: its bias spread and its six-position or
    /// gyro-aided residual are in counts (the file's `measured_unit`), on the Calibrate box and in the Library;
    /// the norm-only residual, the pose count and an SI calibration's figures keep their SI units.
    #[test]
    fn figures_computed_on_raw_counts_say_the_measured_unit() {
        use imu_core::calibration::accel_calibration::Formulation;
        use imu_core::calibration::calibration_file::{from_json, to_json};
        use imu_core::calibration::{CalibrationMeta, SensorKind, SensorModel};
        use imu_core::io::provenance::RAW_COUNTS;

        let cal = |kind: SensorKind, notes: String, key: &str, v: f64, counts: bool| {
            let mut meta = CalibrationMeta {
                notes,
                ..CalibrationMeta::default()
            };
            meta.quality.insert(key.into(), v);
            meta.quality.insert("poses".into(), 12.0);
            let mut c = SensorCalibration::new(kind, SensorModel::identity(), meta);
            c.measured_unit = counts.then(|| RAW_COUNTS.to_string());
            c
        };
        let notes =
            |f: Formulation| format!("{} formulation, 12 still poses (12 distinct)", f.as_str());
        let six = cal(
            SensorKind::Accelerometer,
            notes(Formulation::SixPosition),
            "residual_rms_mps2",
            41.5,
            true,
        );
        assert_eq!(
            row_of(&six, "residual_rms_mps2", 41.5),
            (
                "rms residual of |a| against g (computed on the measured values, not m/s^2)"
                    .to_string(),
                "41.50 raw counts (unit unknown)".to_string()
            )
        );
        assert_eq!(row_of(&six, "poses", 12.0).1, "12");
        let aided = cal(
            SensorKind::Accelerometer,
            notes(Formulation::GyroAided),
            "residual_rms_mps2",
            0.5,
            true,
        );
        assert_eq!(measured_unit(&aided, "residual_rms_mps2"), Some(RAW_COUNTS));
        // The norm-only residual is |corrected| - g: m/s^2 though the data was counts.
        let norm = cal(
            SensorKind::Accelerometer,
            notes(Formulation::NormOnly),
            "residual_rms_mps2",
            0.0123,
            true,
        );
        assert_eq!(row_of(&norm, "residual_rms_mps2", 0.0123).1, "0.0123 m/s^2");
        let gyr = cal(
            SensorKind::Gyrometer,
            "improved".into(),
            "bias_spread_rad_s",
            3.25,
            true,
        );
        assert_eq!(
            row_of(&gyr, "bias_spread_rad_s", 3.25).1,
            "3.25 raw counts (unit unknown)"
        );
        // The same calibration solved on SI data: SI units.
        let si = cal(
            SensorKind::Gyrometer,
            "improved".into(),
            "bias_spread_rad_s",
            0.0012,
            false,
        );
        assert_eq!(
            row_of(&si, "bias_spread_rad_s", 0.0012),
            (
                "spread of the bias over the still poses".to_string(),
                "0.0012 rad/s".to_string()
            )
        );
        // The Library reads the entry's file: measured_unit survives the file, each sensor its own.
        let set = CalibrationSet {
            name: "imucal".into(),
            accelerometer: Some(six),
            gyrometer: Some(gyr),
            ..Default::default()
        };
        let read = from_json(&to_json(&set)).unwrap();
        let quality: BTreeMap<String, f64> = [
            ("accelerometer.residual_rms_mps2".to_string(), 41.5),
            ("accelerometer.poses".to_string(), 12.0),
            ("gyrometer.bias_spread_rad_s".to_string(), 3.25),
        ]
        .into_iter()
        .collect();
        assert_eq!(
            entry_lines(&quality, Some(&read)),
            vec![
                "accelerometer: still poses used 12".to_string(),
                "accelerometer: rms residual of |a| against g (computed on the measured values, not m/s^2) 41.50 raw counts (unit unknown)".to_string(),
                "gyrometer: spread of the bias over the still poses (computed on the measured values, not rad/s) 3.25 raw counts (unit unknown)".to_string(),
            ]
        );
        // An entry whose file does not read: the key's units.
        assert_eq!(
            entry_lines(&quality, None)[2],
            "gyrometer: spread of the bias over the still poses 3.25 rad/s"
        );
    }
}
