//! Degenerate input to the three calibrations (accelerometer, gyrometer, magnetometer): empty, one orientation
//! only, fewer than 4 poses, NaN samples, constant data. Each gives a typed error, never a panic or a NaN result.

use imu_core::calibration::accel_calibration::{
    calibrate_accelerometer, AccelOptions, Formulation,
};
use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions, GyroVariant};
use imu_core::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
use imu_core::calibration::{CalibrationError, Method};
use imu_core::simulation::{simulate, Noise, Scenario, SimConfig};
use imu_core::{Recording, Silent};
use nalgebra::Vector3;

/// `n` samples at 100 Hz of one still orientation, with a little deterministic jitter (or none).
fn still(n: usize, jitter: f64) -> Recording {
    let j = |k: usize, a: usize| jitter * (((k * 7919 + a * 104729) % 1000) as f64 / 1000.0 - 0.5);
    Recording {
        t_s: (0..n).map(|k| k as f64 * 0.01).collect(),
        acc: Some(
            (0..n)
                .map(|k| Vector3::new(0.1 + j(k, 0), -0.2 + j(k, 1), 9.8 + j(k, 2)))
                .collect(),
        ),
        gyr: Some(
            (0..n)
                .map(|k| Vector3::new(0.01 + j(k, 3) * 0.01, -0.02, 0.005))
                .collect(),
        ),
        mag: Some(
            (0..n)
                .map(|k| Vector3::new(10.0 + j(k, 4), 20.0, -45.0))
                .collect(),
        ),
        temp_c: None,
    }
}

fn all_methods() -> Vec<Method> {
    vec![Method::Improved, Method::Thesis]
}

/// Runs every calibration on `rec` and checks each answer is a typed error or a finite model.
fn every_calibration(rec: &Recording) -> Vec<Result<(), CalibrationError>> {
    let mut out = Vec::new();
    for method in all_methods() {
        for formulation in [
            Formulation::Auto,
            Formulation::NormOnly,
            Formulation::GyroAided,
            Formulation::SixPosition,
        ] {
            let o = AccelOptions {
                method,
                formulation,
                particles: 50,
                pso_iterations: 20,
                ..Default::default()
            };
            out.push(
                calibrate_accelerometer(rec, None, &o, &mut Silent)
                    .map(|r| assert_finite(&r.calibration.model)),
            );
        }
        for variant in [
            GyroVariant::Magnetometer,
            GyroVariant::Gravity,
            GyroVariant::StaticBias,
        ] {
            let mut o = GyroOptions {
                method,
                variant,
                ..Default::default()
            };
            o.ekf.passes = 1;
            out.push(
                calibrate_gyrometer(rec, None, None, &o, &mut Silent)
                    .map(|r| assert_finite(&r.calibration.model)),
            );
        }
        let mag = rec.mag.clone().unwrap_or_default();
        let o = MagOptions {
            method,
            max_passes: 3,
            ..Default::default()
        };
        out.push(
            calibrate_magnetometer(&mag, &o, &mut Silent)
                .map(|r| assert_finite(&r.calibration.model)),
        );
    }
    out
}

fn assert_finite(m: &imu_core::SensorModel) {
    assert!(
        m.t.iter().chain(m.bias.iter()).all(|v| v.is_finite()),
        "non-finite model {m:?}"
    );
}

#[test]
fn empty_recording_is_an_error_everywhere() {
    let rec = Recording::default();
    for r in every_calibration(&rec) {
        assert!(r.is_err());
    }
    let acc =
        calibrate_accelerometer(&rec, None, &AccelOptions::default(), &mut Silent).unwrap_err();
    assert!(acc.to_string().contains("empty"), "{acc}");
}

#[test]
fn one_orientation_only_is_refused() {
    let rec = still(3000, 0.05);
    let e = calibrate_accelerometer(&rec, None, &AccelOptions::default(), &mut Silent).unwrap_err();
    assert!(
        matches!(e, CalibrationError::TooFewPoses { found: 1, .. }),
        "{e}"
    );
    let e =
        calibrate_gyrometer(&rec, None, None, &GyroOptions::default(), &mut Silent).unwrap_err();
    assert!(matches!(e, CalibrationError::Degenerate(_)), "{e}");
    assert!(calibrate_magnetometer(
        rec.mag.as_ref().unwrap(),
        &MagOptions::default(),
        &mut Silent
    )
    .is_err());
    // Only the gyro bias (a still board is all it needs) may succeed.
    // None of the 16 runs panics, and any model one returns is finite (checked inside).
    assert_eq!(every_calibration(&rec).len(), 16);
    let bias = calibrate_gyrometer(
        &rec,
        None,
        None,
        &GyroOptions {
            variant: GyroVariant::StaticBias,
            ..Default::default()
        },
        &mut Silent,
    )
    .unwrap();
    assert!((bias.calibration.model.bias - Vector3::new(0.01, -0.02, 0.005)).norm() < 1e-3);
}

#[test]
fn fewer_than_four_poses_are_refused() {
    let mut cfg = SimConfig::preset(Scenario::StaticPoses { n: 3 }, 4);
    cfg.noise = Noise::Datasheet;
    let rec = simulate(&cfg).unwrap().recording;
    for formulation in [
        Formulation::Auto,
        Formulation::NormOnly,
        Formulation::GyroAided,
        Formulation::SixPosition,
    ] {
        let o = AccelOptions {
            formulation,
            ..Default::default()
        };
        let e = calibrate_accelerometer(&rec, None, &o, &mut Silent).unwrap_err();
        // Six-position counts the axis-aligned poses, of which these random ones have none.
        let want = if formulation == Formulation::SixPosition {
            0
        } else {
            3
        };
        assert!(
            matches!(e, CalibrationError::TooFewPoses { found, .. } if found == want),
            "{formulation:?}: {e}"
        );
        assert!(e.to_string().contains("more orientations"), "{e}");
    }
    let o = GyroOptions {
        variant: GyroVariant::Gravity,
        ..Default::default()
    };
    let e = calibrate_gyrometer(&rec, None, None, &o, &mut Silent).unwrap_err();
    assert!(
        matches!(e, CalibrationError::TooFewPoses { found: 3, .. }),
        "{e}"
    );
    // None of the 16 runs panics, and any model one returns is finite (checked inside).
    assert_eq!(every_calibration(&rec).len(), 16);
}

#[test]
fn nan_samples_are_a_typed_error() {
    let mut rec = still(2000, 0.05);
    rec.acc.as_mut().unwrap()[500].x = f64::NAN;
    rec.gyr.as_mut().unwrap()[700].y = f64::INFINITY;
    rec.mag.as_mut().unwrap()[900].z = f64::NAN;
    for r in every_calibration(&rec) {
        assert!(r.is_err());
    }
    let e = calibrate_accelerometer(&rec, None, &AccelOptions::default(), &mut Silent).unwrap_err();
    assert!(matches!(e, CalibrationError::NotFinite(_)), "{e}");
    let e =
        calibrate_gyrometer(&rec, None, None, &GyroOptions::default(), &mut Silent).unwrap_err();
    assert!(matches!(e, CalibrationError::NotFinite(_)), "{e}");
}

#[test]
fn constant_data_is_refused() {
    let rec = still(2000, 0.0);
    for (i, r) in every_calibration(&rec).into_iter().enumerate() {
        // The gyro bias alone is well defined on constant data (entry 6: the improved StaticBias variant).
        if i != 6 {
            assert!(r.is_err(), "calibration {i} accepted constant data");
        }
    }
    let e =
        calibrate_gyrometer(&rec, None, None, &GyroOptions::default(), &mut Silent).unwrap_err();
    assert!(matches!(e, CalibrationError::Degenerate(_)), "{e}");
}
