//! Real data: imucal's annotated Ferraris session (raw counts, 204.8 Hz; six still poses and three turns).
//! imucal's Ferraris result on it (tests/fixtures/README.md): accelerometer scale diag 208.55 / 208.00 / 214.78
//! counts per m/s^2 (the row norms of T, its K_a, with g = 9.81 as imucal uses), bias -6.02 / -48.29 / -28.97
//! counts; gyro bias 1.96 / -4.47 / -3.65 counts (the mean over the still parts).
//!
//! The poses were recorded as separate parts (time gaps between them), so the gyrometer cannot link them and the
//! six poses are too few for norm-only: `Auto` picks the six-position (Ferraris) solution.

use imu_core::calibration::accel_calibration::{
    calibrate_accelerometer, AccelOptions, Formulation,
};
use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions, GyroVariant};
use imu_core::io::import::imucal::read_annotated;
use imu_core::Silent;
use nalgebra::Vector3;

const SESSION: &str = include_str!("../../../tests/fixtures/imucal/annotated_session.csv");

#[test]
fn accelerometer_matches_imucal_ferraris() {
    let s = read_annotated(SESSION).expect("fixture reads");
    let opts = AccelOptions {
        g_mps2: 9.81,
        ..Default::default()
    };
    let r = calibrate_accelerometer(&s.recording, None, &opts, &mut Silent).expect("calibrates");
    assert_eq!(r.formulation, Formulation::SixPosition);
    let t = r.calibration.model.t;
    let scale = Vector3::new(t.row(0).norm(), t.row(1).norm(), t.row(2).norm());
    let want_scale = Vector3::new(208.55, 208.00, 214.78);
    let want_bias = Vector3::new(-6.02, -48.29, -28.97);
    println!(
        "scale {scale:?} (imucal {want_scale:?}), bias {:?} (imucal {want_bias:?}), {} poses",
        r.calibration.model.bias,
        r.poses.len()
    );
    for i in 0..3 {
        let rel = (scale[i] - want_scale[i]).abs() / want_scale[i];
        assert!(
            rel < 0.005,
            "axis {i}: scale {} vs {} ({:.3} %)",
            scale[i],
            want_scale[i],
            rel * 100.0
        );
        let db = (r.calibration.model.bias[i] - want_bias[i]).abs();
        assert!(
            db < 2.0,
            "axis {i}: bias {} vs {} counts",
            r.calibration.model.bias[i],
            want_bias[i]
        );
    }
}

#[test]
fn gyro_bias_matches_imucal() {
    let s = read_annotated(SESSION).expect("fixture reads");
    let opts = GyroOptions {
        variant: GyroVariant::StaticBias,
        ..Default::default()
    };
    let r = calibrate_gyrometer(&s.recording, None, None, &opts, &mut Silent).expect("bias");
    let want = Vector3::new(1.96, -4.47, -3.65);
    println!(
        "gyro bias {:?} counts (imucal {want:?})",
        r.calibration.model.bias
    );
    for i in 0..3 {
        let d = (r.calibration.model.bias[i] - want[i]).abs();
        assert!(
            d < 1.0,
            "axis {i}: {} vs {} counts",
            r.calibration.model.bias[i],
            want[i]
        );
    }
}
