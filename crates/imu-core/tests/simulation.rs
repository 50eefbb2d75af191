//! The simulator against its own truth: frames, noise levels, distortions, rotation modes, coverage.

use imu_core::calibration::mag_quality::mag_quality;
use imu_core::simulation::{
    helsinki_field_ut, simulate, Distortions, Noise, RotationMode, Scenario, SimConfig, G_MPS2,
};
use nalgebra::{UnitQuaternion, Vector3};

fn std_of_error(meas: &[Vector3<f64>], truth: &[Vector3<f64>]) -> f64 {
    let n = meas.len() as f64 * 3.0;
    (meas
        .iter()
        .zip(truth)
        .map(|(m, t)| (m - t).norm_squared())
        .sum::<f64>()
        / n)
        .sqrt()
}

#[test]
fn same_seed_same_recording_other_seed_other_recording() {
    let a = simulate(&SimConfig::preset(Scenario::Thesis631, 7)).unwrap();
    let b = simulate(&SimConfig::preset(Scenario::Thesis631, 7)).unwrap();
    let c = simulate(&SimConfig::preset(Scenario::Thesis631, 8)).unwrap();
    assert_eq!(a.recording, b.recording);
    assert_ne!(a.recording.mag, c.recording.mag);
    assert_eq!(a.recording.len(), 20000);
    a.recording.validate().unwrap();
}

#[test]
fn still_poses_read_gravity_up_and_the_field() {
    let c = SimConfig::preset(Scenario::StaticPoses { n: 12 }, 2);
    let s = simulate(&c).unwrap();
    let acc = s.recording.acc.as_ref().unwrap();
    let mag = s.recording.mag.as_ref().unwrap();
    let mut still = 0;
    for k in 0..s.recording.len() {
        let q = s.truth.orientation[k];
        assert!((mag[k].norm() - 52.0854).abs() < 1e-9);
        assert!((mag[k] - q.inverse() * helsinki_field_ut()).norm() < 1e-9);
        if s.truth.static_mask[k] {
            still += 1;
            // Specific force at rest: +g along the body's view of world up (Recording's convention).
            assert!((acc[k] - q.inverse() * Vector3::new(0.0, 0.0, G_MPS2)).norm() < 1e-9);
        }
    }
    // 12 holds of 4 s at 200 Hz (the samples at the joins are moving).
    assert!(
        still > 12 * 790 && still <= 12 * 801,
        "{still} still samples"
    );
    // Field inclination: 75 deg below the horizon.
    let f = helsinki_field_ut();
    assert!(((-f.z / f.norm()).asin().to_degrees() - 75.0).abs() < 1e-9);
}

#[test]
fn twenty_db_gives_three_microtesla_and_datasheet_levels_hold() {
    let c = SimConfig {
        noise: Noise::SnrDb(20.0),
        ..SimConfig::preset(Scenario::Tumble, 3)
    };
    let s = simulate(&c).unwrap();
    let e = std_of_error(s.recording.mag.as_ref().unwrap(), &s.truth.mag);
    let want = 52.0854 / 300f64.sqrt();
    assert!((e - want).abs() < 0.03, "mag noise {e} vs {want}");
    assert!((s.truth.noise_std[2] - want).abs() < 1e-9);
    let c = SimConfig {
        noise: Noise::Datasheet,
        ..SimConfig::preset(Scenario::Tumble, 3)
    };
    let s = simulate(&c).unwrap();
    let acc_want = 300e-6 * G_MPS2 * 200f64.sqrt();
    let e = std_of_error(s.recording.acc.as_ref().unwrap(), &s.truth.acc);
    assert!(
        (e - acc_want).abs() < 0.02 * acc_want,
        "acc noise {e} vs {acc_want}"
    );
    let gyr_want = 0.01f64.to_radians() * 200f64.sqrt();
    let e = std_of_error(s.recording.gyr.as_ref().unwrap(), &s.truth.gyr);
    assert!(
        (e - gyr_want).abs() < 0.02 * gyr_want,
        "gyr noise {e} vs {gyr_want}"
    );
    let e = std_of_error(s.recording.mag.as_ref().unwrap(), &s.truth.mag);
    assert!((e - 0.6).abs() < 0.02, "mag noise {e}");
}

#[test]
fn distortions_apply_the_model_exactly() {
    let c = SimConfig {
        distortions: Distortions::thesis(),
        ..SimConfig::preset(Scenario::Rotations, 4)
    };
    let s = simulate(&c).unwrap();
    let d = Distortions::thesis();
    for k in (0..s.recording.len()).step_by(97) {
        let r = s.recording.sample(k).unwrap();
        assert!((r.mag.unwrap() - d.mag.measure(&s.truth.mag[k])).norm() < 1e-9);
        assert!((r.gyr.unwrap() - d.gyr.measure(&s.truth.gyr[k])).norm() < 1e-12);
        assert!((r.acc.unwrap() - d.acc.measure(&s.truth.acc[k])).norm() < 1e-9);
    }
    // Thesis bias_g read as deg/s.
    assert!((d.gyr.bias.x - 2.5f64.to_radians()).abs() < 1e-15);
}

#[test]
fn the_gyro_rate_chains_the_orientation_exactly() {
    let s = simulate(&SimConfig::preset(Scenario::Rotations, 5)).unwrap();
    let gyr = s.recording.gyr.as_ref().unwrap();
    let dt = 1.0 / 200.0;
    let mut max_rate: f64 = 0.0;
    for (k, w) in gyr.iter().enumerate().skip(1) {
        let q = s.truth.orientation[k - 1] * UnitQuaternion::from_scaled_axis(w * dt);
        assert!(q.angle_to(&s.truth.orientation[k]) < 1e-9, "sample {k}");
        max_rate = max_rate.max(w.norm());
    }
    // Rotations run up to about 700 deg/s (180 deg in 0.5 s with the quintic profile).
    assert!(max_rate > 3.0 && max_rate < 15.0, "{max_rate}");
}

#[test]
fn small_angle_mode_drifts_the_field_length_as_the_thesis_would() {
    let exact = simulate(&SimConfig::preset(Scenario::Tumble, 6)).unwrap();
    let small = simulate(&SimConfig {
        rotation: RotationMode::SmallAngle,
        ..SimConfig::preset(Scenario::Tumble, 6)
    })
    .unwrap();
    let last = exact.recording.len() - 1;
    let exact_norm = exact.truth.mag[last].norm();
    let small_norm = small.truth.mag[last].norm();
    assert!((exact_norm - 52.0854).abs() < 1e-9);
    // det(R_small) > 1 at every step: the chained field grows well past the 0.5 % acceptance band.
    assert!(small_norm > 52.0854 * 1.05, "{small_norm}");
    assert!(small.truth.mag[1].norm() > 52.0854);
}

#[test]
fn tumbling_covers_the_sphere() {
    let s = simulate(&SimConfig::preset(Scenario::Tumble, 1)).unwrap();
    let q = mag_quality(&s.truth.mag, 52.0854);
    assert!(q.gaps_pct < 1.0, "gaps {} %", q.gaps_pct);
    assert!(q.spread_pct < 1e-9 && q.wobble_pct < 3.0, "{q:?}");
}

#[test]
fn bad_settings_are_refused_with_a_sentence() {
    let e = simulate(&SimConfig {
        rate_hz: 0.0,
        ..SimConfig::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("positive"), "{e}");
    let e = simulate(&SimConfig {
        scenario: Scenario::StaticPoses { n: 0 },
        ..SimConfig::default()
    })
    .unwrap_err();
    assert!(e.to_string().contains("at least one pose"), "{e}");
    assert!(Scenario::from_name("static-poses:9").is_ok());
    assert!(Scenario::from_name("wobble").is_err());
}
