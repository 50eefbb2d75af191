//! Thesis 6.3.2 reproduced: the gyrometer's S_g and bias_g (Distortions::thesis, bias in rad/s as the simulator
//! documents), 20000 samples at 200 Hz, rotations scenario, 20 dB SNR and datasheet noise.
//! The magnetometer is taken as calibrated with its true model, so the gyro calibration is judged alone
//! (calibrate_all chains the estimated one).

use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions, GyroVariant};
use imu_core::calibration::{CalibrationMeta, Method, SensorCalibration, SensorKind};
use imu_core::simulation::{simulate, Noise, Scenario, SimConfig, Simulated};
use imu_core::Silent;

fn thesis632(noise: Noise, seed: u64) -> Simulated {
    let mut cfg = SimConfig::preset(Scenario::Thesis632, seed);
    cfg.noise = noise;
    simulate(&cfg).expect("simulation runs")
}

fn mag_truth(sim: &Simulated) -> SensorCalibration {
    SensorCalibration::new(
        SensorKind::Magnetometer,
        sim.truth.distortions.mag,
        CalibrationMeta::default(),
    )
}

fn errors(sim: &Simulated, cal: &SensorCalibration) -> (f64, f64) {
    let t_err = (cal.model.t - sim.truth.distortions.gyr.t).abs().max();
    let b_err = (cal.model.bias - sim.truth.distortions.gyr.bias)
        .abs()
        .max();
    (t_err, b_err)
}

fn improved(sim: &Simulated) -> (f64, f64, usize) {
    let mag = mag_truth(sim);
    let r = calibrate_gyrometer(
        &sim.recording,
        Some(&mag),
        None,
        &GyroOptions::default(),
        &mut Silent,
    )
    .expect("improved gyro calibration");
    let (t, b) = errors(sim, &r.calibration);
    println!("improved: T_g max err {t:.5}, bias max err {b:.6} rad/s, {} LM iterations, residual {:.3} uT\n{}", r.passes, r.residual_rms, r.calibration.model.t);
    (t, b, r.passes)
}

#[test]
fn improved_recovers_s_g_and_bias_g_at_20_db() {
    let sim = thesis632(Noise::SnrDb(20.0), 1);
    let (t, b, _) = improved(&sim);
    assert!(t < 0.01, "T_g max entry error {t}");
    assert!(b < 0.01, "bias_g max error {b} rad/s");
}

#[test]
fn improved_is_five_times_tighter_at_datasheet_noise() {
    let sim = thesis632(Noise::Datasheet, 2);
    let (t, b, _) = improved(&sim);
    assert!(t < 0.002, "T_g max entry error {t}");
    assert!(b < 0.002, "bias_g max error {b} rad/s");
}

#[test]
fn thesis_ekf_runs_and_shows_its_inconsistency() {
    let sim = thesis632(Noise::SnrDb(20.0), 1);
    let mag = mag_truth(&sim);
    let mut opts = GyroOptions {
        method: Method::Thesis,
        ..Default::default()
    };
    opts.ekf.passes = 3;
    let r = calibrate_gyrometer(&sim.recording, Some(&mag), None, &opts, &mut Silent)
        .expect("thesis EKF runs");
    let s = r.calibration.model.t;
    println!(
        "thesis EKF after {} passes: S_g =\n{s}bias_g = {}",
        r.passes, r.calibration.model.bias
    );
    // As written, S_g maps the raw-gyro-rotated vector to the next one, so it stays near I instead of the true
    // S_g (1.76 on x): the thesis's S_g,x = 1.1785 for a true 1.76 is this failure.
    assert!((s[(0, 0)] - 1.76).abs() > 0.3, "S_g,x {}", s[(0, 0)]);
    assert!(s.iter().all(|v| v.is_finite()));
}

#[test]
fn gravity_variant_recovers_t_g_from_many_poses() {
    let mut cfg = SimConfig::preset(Scenario::StaticPoses { n: 16 }, 5);
    cfg.noise = Noise::Datasheet;
    cfg.distortions = imu_core::simulation::Distortions::thesis();
    let sim = simulate(&cfg).unwrap();
    let opts = GyroOptions {
        variant: GyroVariant::Gravity,
        ..Default::default()
    };
    let acc = SensorCalibration::new(
        SensorKind::Accelerometer,
        sim.truth.distortions.acc,
        CalibrationMeta::default(),
    );
    let r = calibrate_gyrometer(&sim.recording, None, Some(&acc), &opts, &mut Silent)
        .expect("gravity variant");
    let (t, b) = errors(&sim, &r.calibration);
    println!(
        "gravity variant: T_g max err {t:.5}, bias max err {b:.6}\n{}",
        r.calibration.model.t
    );
    assert!(t < 0.02, "T_g max entry error {t}");
    assert!(b < 1e-3, "bias from still poses {b}");
}

#[test]
fn static_bias_is_the_mean_at_rest() {
    let mut cfg = SimConfig::preset(Scenario::StaticPoses { n: 6 }, 3);
    cfg.noise = Noise::Datasheet;
    cfg.distortions = imu_core::simulation::Distortions::thesis();
    let sim = simulate(&cfg).unwrap();
    let opts = GyroOptions {
        variant: GyroVariant::StaticBias,
        ..Default::default()
    };
    let r = calibrate_gyrometer(&sim.recording, None, None, &opts, &mut Silent).unwrap();
    let b = (r.calibration.model.bias - sim.truth.distortions.gyr.bias)
        .abs()
        .max();
    assert!(b < 2e-4, "bias error {b} rad/s");
}
