//! Readable labels and units for the quality figures a calibration file carries (`meta.quality`, keyed as
//! the core's solvers write them, e.g. "spread_pct"), so the Library shows "magnetometer: spread of |m|
//! 0.81 %" rather than the raw key (issue 18 item 8). Plain data, tested natively.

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

/// A quality figure (key without its "<sensor>." prefix) as a table row: its label, and its value with the unit
/// ("spread_pct", 0.81 -> "spread of the field magnitude |m| (std / mean)", "0.8100 %").
pub fn row(key: &str, v: f64) -> (String, String) {
    let (l, unit) = label(key);
    let value = format!("{} {unit}", number(v)).trim_end().to_string();
    (l, value)
}

/// One stored quality entry ("magnetometer.spread_pct", 0.81) as a line:
/// "magnetometer: spread of the field magnitude |m| (std / mean) 0.8100 %".
pub fn line(stored_key: &str, v: f64) -> String {
    let (sensor, key) = stored_key.split_once('.').unwrap_or(("", stored_key));
    let (l, value) = row(key, v);
    if sensor.is_empty() {
        format!("{l}: {value}")
    } else {
        format!("{sensor}: {l} {value}")
    }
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
}
