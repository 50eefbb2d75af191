//! A calibration solved on values measured in a unit other than the sensor's SI one (an imucal session's raw
//! counts: `io::provenance::source_unit`): the mark it carries (`SensorCalibration::measured_unit` and a
//! sentence in its notes, so the saved file says what T and the bias are in), and the unit each quality
//! figure is really in. A figure's key names an SI unit (`residual_rms_mps2`, `bias_spread_rad_s`), but some
//! are computed on the measured values: the gyrometer's bias spread over the still poses (a spread of
//! measured means) and the accelerometer's residual of the six-position and gyro-aided fits (measured minus
//! modelled). The norm-only residual (|corrected| - g) is in m/s^2 whatever the data's unit. One rule for the
//! command line and the page.

use crate::calibration::accel_calibration::Formulation;
use crate::calibration::{SensorCalibration, SensorKind};
use crate::io::provenance::source_unit;

/// What a calibration of `kind` solved on data from `source` is in, when that is not SI; `None` for SI data.
pub fn units_note(source: &str, kind: SensorKind) -> Option<String> {
    let measured = source_unit(source, kind);
    let si = kind.unit();
    (measured != si).then(|| {
        format!(
            "solved on {measured} ({}): T is in counts per {si} and the bias in counts; the corrected values are in {si}",
            source.trim()
        )
    })
}

/// Marks `cal`, solved on data from `source`, with the unit its values were measured in when that is not
/// SI: `measured_unit` (the file's field) and `units_note` in its notes (once).
pub fn mark_measured_unit(cal: &mut SensorCalibration, source: &str) {
    let Some(note) = units_note(source, cal.kind) else {
        return;
    };
    cal.measured_unit = Some(source_unit(source, cal.kind).to_string());
    if !cal.meta.notes.contains(&note) {
        if !cal.meta.notes.is_empty() {
            cal.meta.notes.push_str("; ");
        }
        cal.meta.notes.push_str(&note);
    }
}

/// The unit quality figure `key` of `cal` is in when that is the measured unit rather than the SI unit its
/// key names; `None`: the key's own unit.
pub fn quality_unit<'a>(cal: &'a SensorCalibration, key: &str) -> Option<&'a str> {
    let m = cal
        .measured_unit
        .as_deref()
        .filter(|m| *m != cal.kind.unit())?;
    let measured_space = match key {
        "bias_spread_rad_s" => true,
        "residual_rms_mps2" => !cal
            .meta
            .notes
            .starts_with(&format!("{} formulation", Formulation::NormOnly.as_str())),
        _ => false,
    };
    measured_space.then_some(m)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::{CalibrationMeta, SensorKind, SensorModel};
    use crate::io::provenance::RAW_COUNTS;

    fn cal(kind: SensorKind, f: &str, counts: bool) -> SensorCalibration {
        let meta = CalibrationMeta {
            notes: format!("{f} formulation, 12 still poses (12 distinct)"),
            ..CalibrationMeta::default()
        };
        let mut c = SensorCalibration::new(kind, SensorModel::identity(), meta);
        c.measured_unit = counts.then(|| RAW_COUNTS.to_string());
        c
    }

    #[test]
    fn a_calibration_on_raw_counts_is_marked_once_and_an_si_one_not_at_all() {
        let imucal = "imucal annotated session file";
        let mut c = cal(SensorKind::Accelerometer, "six-position", false);
        mark_measured_unit(&mut c, imucal);
        mark_measured_unit(&mut c, imucal);
        assert_eq!(c.measured_unit.as_deref(), Some(RAW_COUNTS));
        let note = units_note(imucal, SensorKind::Accelerometer).unwrap();
        assert_eq!(
            note,
            "solved on raw counts (unit unknown) (imucal annotated session file): T is in counts per m/s^2 and \
             the bias in counts; the corrected values are in m/s^2"
        );
        assert_eq!(c.meta.notes.matches(&note).count(), 1);
        assert!(c
            .meta
            .notes
            .starts_with("six-position formulation, 12 still poses (12 distinct); solved on"));
        // The magnetometer of the same session is in uT; an x-io file's accelerometer in m/s^2.
        let mut m = cal(SensorKind::Magnetometer, "ellipsoid", false);
        mark_measured_unit(&mut m, imucal);
        let mut x = cal(SensorKind::Accelerometer, "six-position", false);
        mark_measured_unit(&mut x, "x-io NGIMU file");
        for c in [&m, &x] {
            assert_eq!(c.measured_unit, None);
            assert!(!c.meta.notes.contains("solved on"));
        }
    }

    #[test]
    fn figures_on_measured_values_carry_the_measured_unit() {
        let acc = SensorKind::Accelerometer;
        for f in [Formulation::SixPosition, Formulation::GyroAided] {
            let c = cal(acc, f.as_str(), true);
            assert_eq!(quality_unit(&c, "residual_rms_mps2"), Some(RAW_COUNTS));
            assert_eq!(quality_unit(&c, "poses"), None);
        }
        let norm = cal(acc, Formulation::NormOnly.as_str(), true);
        assert_eq!(quality_unit(&norm, "residual_rms_mps2"), None);
        let gyr = cal(SensorKind::Gyrometer, "gyrometer bias", true);
        assert_eq!(quality_unit(&gyr, "bias_spread_rad_s"), Some(RAW_COUNTS));
        // Solved in SI (or a measured unit equal to the SI one): every figure in its key's unit.
        let si = cal(acc, Formulation::SixPosition.as_str(), false);
        assert_eq!(quality_unit(&si, "residual_rms_mps2"), None);
        let mut same = cal(acc, Formulation::SixPosition.as_str(), true);
        same.measured_unit = Some(acc.unit().to_string());
        assert_eq!(quality_unit(&same, "residual_rms_mps2"), None);
    }
}
