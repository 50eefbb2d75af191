//! The body frame a calibration set defines, said where the set is shown (Calibrate's whole-board result
//! and Save step, Position when the set is applied). After the accelerometer-first whole-board calibration
//! (`calibrate_all`: norm-only accelerometer, gyrometer against the gravity directions between still poses,
//! magnetometer turned into that frame) the calibrated body frame is the accelerometer's, fixed up to its
//! rotation about the vertical (heading): the norm and the gravity directions leave that rotation free, so it
//! is a gauge. Measured in crates/imu-core/tests/calibrated_tracks.rs: the page's own whole-board calibration of
//! the simulated board tracks a stop-and-go line and a walk with turns within 0.30 % and 0.19 % of the path of
//! the ideal sensors' tracks after one rotation of 8.4 deg about the vertical.

use imu_core::calibration::CalibrationSet;

/// The sentence (one).
pub const HEADING_GAUGE_NOTE: &str = "Body frame: set by the accelerometer-first calibration; its heading (rotation about the vertical) is a gauge, left free: tracks match ideal sensors after one rotation about the vertical (0.30 % and 0.19 % of the path after one 8.4 deg yaw, simulated line and walk).";

/// Whether `set`'s gyrometer was fitted to the gravity directions between still poses, i.e. T_g (and the
/// magnetometer turned with it) is in the accelerometer's frame: the accelerometer-first whole-board order.
pub fn in_accelerometer_frame(set: &CalibrationSet) -> bool {
    set.accelerometer.is_some()
        && set
            .gyrometer
            .as_ref()
            .is_some_and(|g| g.meta.method.contains("gravity directions"))
}

/// The note for `set`, when its body frame is the accelerometer-first one.
pub fn heading_gauge_note(set: &CalibrationSet) -> Option<&'static str> {
    in_accelerometer_frame(set).then_some(HEADING_GAUGE_NOTE)
}

#[cfg(test)]
mod tests {
    use super::*;
    use imu_core::calibration::{CalibrationMeta, SensorCalibration, SensorKind, SensorModel};

    fn cal(kind: SensorKind, method: &str) -> SensorCalibration {
        SensorCalibration::new(
            kind,
            SensorModel::identity(),
            CalibrationMeta {
                method: method.into(),
                ..Default::default()
            },
        )
    }

    #[test]
    fn only_an_accelerometer_first_set_gets_the_heading_gauge_note() {
        let mut set = CalibrationSet::default();
        assert!(heading_gauge_note(&set).is_none());
        set.set(cal(
            SensorKind::Accelerometer,
            "improved: norm-only PSO + LM",
        ));
        set.set(cal(
            SensorKind::Gyrometer,
            "improved: gravity directions between still poses (imu_tk-like), Levenberg-Marquardt; bias from the poses",
        ));
        let note = heading_gauge_note(&set).unwrap();
        assert!(note.contains("gauge") && note.contains("0.30 %") && note.contains("8.4 deg"));
        // The thesis order: the gyro against the magnetometer, in the magnetometer's frame.
        set.set(cal(SensorKind::Gyrometer, "thesis: EKF (5.21-5.27)"));
        assert!(heading_gauge_note(&set).is_none());
    }
}
