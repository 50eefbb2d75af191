//! Thesis 6.3.3 reproduced: the accelerometer's T and bias_a (Distortions::thesis), 20 dB SNR on the accelerometer
//! (noise std |f|/sqrt(3)/10 = 0.57 m/s^2 per axis per sample) and at datasheet noise.
//!
//! Pose length: the simulator holds each pose 4 s; at 20 dB a pose mean needs thousands of samples to reach the
//! 0.005 needed on T, so these recordings are simulated at 1000 Hz (4000 samples per pose, the mean's noise
//! 0.57/sqrt(4000) = 0.009 m/s^2). The gyrometer that links the poses in the gyro-aided form is a real MPU-9250's
//! (datasheet noise; 20 dB of the turn rates would be 0.2 rad/s of noise, which no real gyro has) and is taken
//! as calibrated with its true model, so the accelerometer step is judged alone.

use imu_core::calibration::accel_calibration::{
    calibrate_accelerometer, norm_gauge, AccelOptions, Formulation,
};
use imu_core::calibration::{
    CalibrationError, CalibrationMeta, Method, SensorCalibration, SensorKind,
};
use imu_core::simulation::{Noise, Simulated};
use imu_core::Silent;

/// The recording with the accelerometer at `acc_noise` and the gyrometer at datasheet noise (same motion),
/// at 1000 Hz (`thesis_experiments::poses_with_noise`).
fn poses(n: usize, acc_noise: Noise, seed: u64) -> Simulated {
    imu_core::simulation::thesis_experiments::poses_with_noise(n, acc_noise, seed)
        .expect("simulation runs")
}

fn gyro_truth(sim: &Simulated) -> SensorCalibration {
    SensorCalibration::new(
        SensorKind::Gyrometer,
        sim.truth.distortions.gyr,
        CalibrationMeta::default(),
    )
}

fn run(
    sim: &Simulated,
    formulation: Formulation,
    method: Method,
) -> Result<(f64, f64, SensorCalibration), CalibrationError> {
    let opts = AccelOptions {
        formulation,
        method,
        ..Default::default()
    };
    let g = gyro_truth(sim);
    let r = calibrate_accelerometer(&sim.recording, Some(&g), &opts, &mut Silent)?;
    let truth = sim.truth.distortions.acc;
    let t_ref = if r.formulation == Formulation::NormOnly {
        norm_gauge(&truth.t).unwrap()
    } else {
        truth.t
    };
    let t_err = (r.calibration.model.t - t_ref).abs().max();
    let b_err = (r.calibration.model.bias - truth.bias).abs().max();
    println!(
        "{:?} {:?}: {} poses, T max err {t_err:.5}, bias max err {b_err:.5} m/s^2, residual {:.4} m/s^2, {} passes",
        method, r.formulation, r.poses.len(), r.residual_rms, r.passes
    );
    Ok((t_err, b_err, r.calibration))
}

#[test]
fn gyro_aided_six_poses_at_20_db() {
    let sim = poses(6, Noise::SnrDb(20.0), 1);
    let (t, b, _) = run(&sim, Formulation::Auto, Method::Improved).unwrap();
    assert!(t < 0.005, "T max entry error {t}");
    assert!(b < 0.02, "bias max error {b}");
}

#[test]
fn norm_only_twelve_poses_at_20_db() {
    let sim = poses(12, Noise::SnrDb(20.0), 2);
    let (t, b, _) = run(&sim, Formulation::NormOnly, Method::Improved).unwrap();
    assert!(t < 0.005, "gauge-fixed T max entry error {t}");
    assert!(b < 0.02, "bias max error {b}");
}

#[test]
fn datasheet_noise_is_five_times_tighter() {
    let sim = poses(6, Noise::Datasheet, 3);
    let (t, b, _) = run(&sim, Formulation::GyroAided, Method::Improved).unwrap();
    assert!(t < 0.001 && b < 0.004, "gyro-aided: T {t}, bias {b}");
    let sim = poses(12, Noise::Datasheet, 4);
    let (t, b, _) = run(&sim, Formulation::NormOnly, Method::Improved).unwrap();
    assert!(t < 0.001 && b < 0.004, "norm-only: T {t}, bias {b}");
}

#[test]
fn norm_only_with_eight_poses_is_refused() {
    let sim = poses(8, Noise::SnrDb(20.0), 5);
    let e = run(&sim, Formulation::NormOnly, Method::Improved).unwrap_err();
    assert!(
        matches!(
            e,
            CalibrationError::TooFewPoses {
                found: 8,
                needed: 9,
                ..
            }
        ),
        "{e}"
    );
    assert!(
        e.to_string()
            .contains("hold the board still in 1 more orientations"),
        "{e}"
    );
}

#[test]
fn thesis_pso_cannot_reach_the_thesis_bias() {
    // As written: 12 parameters bounded to +-2, while the thesis's own bias_a has 2.5 and -3.1.
    let sim = poses(12, Noise::SnrDb(20.0), 2);
    let (_, b, cal) = run(&sim, Formulation::Auto, Method::Thesis).unwrap();
    assert!(
        cal.model.bias.abs().max() <= 2.0 + 1e-12,
        "{}",
        cal.model.bias
    );
    assert!(b >= 0.5, "bias error {b}");
}
