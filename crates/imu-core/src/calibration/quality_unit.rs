//! The unit a calibration's quality figure is really in. A figure's key names an SI unit
//! (`residual_rms_mps2`, `bias_spread_rad_s`), but a calibration solved on values measured in another unit
//! (`SensorCalibration::measured_unit`, e.g. an imucal session's raw counts) computes some figures on those
//! values: the gyrometer's bias spread over the still poses (a spread of measured means) and the
//! accelerometer's residual of the six-position and gyro-aided fits (measured minus modelled). The norm-only
//! residual (|corrected| - g) is in m/s^2 whatever the data's unit. One rule for the command line and the page.

use crate::calibration::accel_calibration::Formulation;
use crate::calibration::SensorCalibration;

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
