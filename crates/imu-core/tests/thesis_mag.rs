//! Acceptance: thesis 6.3.1 reproduced (its K and bias_m, 20000 samples, 20 dB SNR), with the thesis's
//! EKF and the improved ALS fit, and the improved fit at datasheet noise. Errors are gauge-invariant:
//! K^T K (K = T^-1) against the truth's, relative Frobenius; bias per axis in uT.

use imu_core::calibration::mag_calibration::{
    calibrate_magnetometer, printed_start_distance_ut, MagOptions,
};
use imu_core::calibration::mag_ekf::MagEkfStart;
use imu_core::simulation::{simulate, Noise, Scenario, SimConfig};
use imu_core::{Method, Silent};
use nalgebra::{Matrix3, Vector3};
use std::time::Instant;

fn ktk(t: &Matrix3<f64>) -> Matrix3<f64> {
    let k = t.try_inverse().expect("invertible");
    k.transpose() * k
}

/// (relative Frobenius error of K^T K, largest bias error per axis uT, passes).
fn errors(
    mag: &[Vector3<f64>],
    truth_t: &Matrix3<f64>,
    truth_b: &Vector3<f64>,
    o: &MagOptions,
) -> (f64, f64, usize) {
    let r = calibrate_magnetometer(mag, o, &mut Silent).expect("calibrates");
    let m = r.calibration.model;
    let e = (ktk(&m.t) - ktk(truth_t)).norm() / ktk(truth_t).norm();
    let b = (m.bias - truth_b).amax();
    (e, b, r.passes)
}

fn thesis_631(seed: u64, noise: Noise) -> (Vec<Vector3<f64>>, Matrix3<f64>, Vector3<f64>) {
    let mut c = SimConfig::preset(Scenario::Thesis631, seed);
    c.noise = noise;
    let s = simulate(&c).expect("simulates");
    assert_eq!(s.recording.len(), 20000);
    let d = s.truth.distortions.mag;
    (s.recording.mag.expect("mag"), d.t, d.bias)
}

#[test]
fn improved_meets_the_acceptance_at_20_db() {
    // Four seeds, each held to the numbers (for scale: the per-axis statistical floor of the
    // bias is about sigma sqrt(3 / N) = 0.037 uT at 3 uT noise and 20000 samples).
    for seed in 1..=4 {
        let (mag, t, b) = thesis_631(seed, Noise::SnrDb(20.0));
        let o = MagOptions::default();
        let start = Instant::now();
        let (e, eb, passes) = errors(&mag, &t, &b, &o);
        let ms = start.elapsed().as_secs_f64() * 1e3;
        eprintln!("20 dB seed {seed}: improved (ALS) K^T K error {:.4} %, bias error {eb:.4} uT, {passes} passes, {ms:.1} ms", e * 100.0);
        assert!(e < 0.005, "K^T K error {e}");
        assert!(passes <= 3);
        assert!(eb < 0.1, "bias error {eb}");
        // Refinement by Gauss-Newton on the geometric residual, measured: it makes things worse at 20 dB.
        let g = MagOptions {
            refine_steps: 1,
            max_passes: 3,
            ..o
        };
        let (eg, ebg, pg) = errors(&mag, &t, &b, &g);
        eprintln!("20 dB seed {seed}: ALS + 1 Gauss-Newton: K^T K error {:.4} %, bias error {ebg:.4} uT, {pg} passes", eg * 100.0);
        assert!(
            eg > e,
            "the geometric refinement was expected to be biased at 20 dB"
        );
    }
}

#[test]
fn improved_is_five_times_tighter_at_datasheet_noise() {
    // 0.6 uT noise instead of 3 uT: five times less, so five times tighter than 0.5 % and 0.1 uT.
    for seed in 1..=4 {
        let (mag, t, b) = thesis_631(seed, Noise::Datasheet);
        let (e, eb, _) = errors(&mag, &t, &b, &MagOptions::default());
        eprintln!(
            "datasheet seed {seed}: improved K^T K error {:.5} %, bias error {eb:.5} uT",
            e * 100.0
        );
        assert!(e < 0.001, "K^T K error {e}");
        assert!(eb < 0.02, "bias error {eb}");
    }
}

#[test]
fn thesis_ekf_from_the_centroid_converges_on_6_3_1_at_20_db() {
    let (mag, t, b) = thesis_631(1, Noise::SnrDb(20.0));
    // Everything as printed (R = 1e6, Q = 1e-8 I, M0 = 1e-4 I) but the start, which lies inside the data.
    let o = MagOptions {
        method: Method::Thesis,
        max_passes: 150,
        ..MagOptions::default()
    };
    let start = Instant::now();
    let r = calibrate_magnetometer(&mag, &o, &mut Silent).expect("the EKF runs");
    let s = start.elapsed().as_secs_f64();
    assert_eq!(r.ekf_start, Some(MagEkfStart::Centroid));
    assert!(
        r.calibration.meta.method.contains("centroid"),
        "{}",
        r.calibration.meta.method
    );
    let m = r.calibration.model;
    let e = (ktk(&m.t) - ktk(&t)).norm() / ktk(&t).norm();
    let eb = (m.bias - b).amax();
    eprintln!("thesis EKF, centroid start: {} passes in {s:.1} s, K^T K error {:.3} %, bias error {eb:.3} uT, bias = {}", r.passes, e * 100.0, m.bias);
    assert!(e < 0.05, "K^T K error {e}");
    assert!(eb < 0.5, "bias error {eb} uT");
}

#[test]
fn thesis_ekf_as_printed_diverges_on_6_3_1_because_the_origin_is_outside_the_data() {
    let (mag, t, b) = thesis_631(1, Noise::SnrDb(20.0));
    // The reason, in numbers: the true bias is farther from the origin than the field radius, so the
    // printed zero-bias start lies outside the data ellipsoid (also measured from the data alone).
    assert!(b.norm() > 52.0854, "|bias| {} uT", b.norm());
    let truth_d = (t.try_inverse().unwrap() * b).norm();
    let d = printed_start_distance_ut(&mag, 52.0854).unwrap();
    eprintln!("origin |K (0 - bias)|: {truth_d:.2} uT (truth), {d:.2} uT (fitted), B = 52.0854 uT");
    assert!(
        d > 60.0 && (d - truth_d).abs() < 1.0,
        "origin {d} uT (truth {truth_d})"
    );
    let o = MagOptions {
        method: Method::Thesis,
        max_passes: 30,
        ekf_start: MagEkfStart::AsPrinted,
        ..MagOptions::default()
    };
    let r = calibrate_magnetometer(&mag, &o, &mut Silent).expect("the EKF runs");
    assert_eq!(r.ekf_start, Some(MagEkfStart::AsPrinted));
    assert!(
        r.calibration.meta.notes.contains("outside the data"),
        "{}",
        r.calibration.meta.notes
    );
    let m = r.calibration.model;
    let e = (ktk(&m.t) - ktk(&t)).norm() / ktk(&t).norm();
    let eb = (m.bias - b).amax();
    let scale = ktk(&m.t).trace() / ktk(&t).trace();
    eprintln!("thesis EKF as printed: {} passes, K^T K error {:.3} %, bias error {eb:.3} uT, trace(K^T K) / truth {scale:.3}, bias = {}", r.passes, e * 100.0, m.bias);
    // Diverges towards the big-sphere solution: K shrinks and the bias runs away from the truth.
    assert!(e > 0.3, "K^T K error {e}");
    assert!(eb > 10.0, "bias error {eb} uT");
    assert!(scale < 0.8, "K^T K did not shrink: {scale}");
}
