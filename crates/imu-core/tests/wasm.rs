//! The core's key tests compiled to wasm32 and run in headless Chromium (wasm-bindgen-test).
//! Each asserts the same numbers as its native twin. Fixtures are embedded with include_str!.
#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[wasm_bindgen_test]
fn recording_rate_in_browser() {
    use imu_core::{Recording, Sample};
    let mut r = Recording::default();
    for i in 0..11 {
        r.push(Sample {
            t_s: i as f64 * 0.005,
            acc: Some(nalgebra::Vector3::new(0.0, 0.0, 9.81)),
            ..Default::default()
        })
        .unwrap();
    }
    assert!((r.sample_rate_hz().unwrap() - 200.0).abs() < 1e-6);
}

// ---- formats (H1): recording CSV, importers, calibration file, quadrature, Gram-Schmidt, Allan ----

#[wasm_bindgen_test]
fn formats_recording_csv_round_trip_in_browser() {
    use imu_core::io::recording_csv::{read_csv, write_csv};
    let text = "t_s,acc_x,acc_y,acc_z\n0,0.123456789123,-9.80665,1e-7\n0.005,1,2,3\n";
    let r = read_csv(text).unwrap();
    let back = read_csv(&write_csv(&r)).unwrap();
    let a = back.acc.as_ref().unwrap()[0];
    assert!((a.x - 0.123456789123).abs() <= 5e-10 * 0.123456789123);
    assert_eq!(back.t_s, r.t_s);
    let e = read_csv("t_s,acc_x,acc_y,acc_z\n0,1,2,3\n0.1,1,abc,3\n").unwrap_err();
    assert!(e.to_string().contains("line 3, column acc_y"));
}

#[wasm_bindgen_test]
fn formats_imucal_annotated_session_in_browser() {
    let text = include_str!("../../../tests/fixtures/imucal/annotated_session.csv");
    let s = imu_core::io::import::imucal::read_annotated(text).unwrap();
    assert_eq!(s.recording.len(), 9414);
    assert_eq!(s.part("x_a"), Some(1028..2089));
    assert_eq!(s.part("z_rot"), Some(7994..9414));
    assert_eq!(
        s.recording.acc.as_ref().unwrap()[1028],
        nalgebra::Vector3::new(-2052.0, -28.0, -73.0)
    );
}

#[wasm_bindgen_test]
fn formats_import_any_pyshoe_in_browser() {
    let text = include_str!("../../../tests/fixtures/pyshoe-vicon/2017-11-22-11-48-35.csv");
    let imp = imu_core::io::import::import_any("trial.csv", text.as_bytes()).unwrap();
    assert_eq!(imp.format, imu_core::io::import::Format::PyShoe);
    assert_eq!(imp.recording.len(), 4102);
    assert!(imu_core::io::import::import_any("x.csv", b"\xff\xfe").is_err());
}

#[wasm_bindgen_test]
fn formats_calibration_file_in_browser() {
    use imu_core::calibration::calibration_file::{from_json, to_json};
    let text = r#"{"version":1,"name":"b","magnetometer":{"T":[[1.376,0.01,-0.04],[0.01,0.98,-0.09],[0.04,-0.03,0.8123]],"bias":[-21.5,11.0,-50.3],"unit":"uT"}}"#;
    let set = from_json(text).unwrap();
    assert_eq!(from_json(&to_json(&set)).unwrap(), set);
    let bad = text.replace("[0.01,0.98,-0.09]", "[0.01,0.98]");
    assert_eq!(
        from_json(&bad).unwrap_err().to_string(),
        "magnetometer.T row 2 has 2 numbers; it needs 3"
    );
}

#[wasm_bindgen_test]
fn formats_quadrature_and_gram_schmidt_in_browser() {
    use imu_core::math::quadrature::{cumulative, Rule};
    let t: Vec<f64> = (0..1001).map(|i| i as f64 * 0.005).collect();
    let f: Vec<f64> = t.iter().map(|&x| (2.0 * x).cos()).collect();
    let v = cumulative(Rule::Simpson, &t, &f).unwrap();
    let worst = v
        .iter()
        .zip(&t)
        .map(|(v, &x)| (v - (2.0 * x).sin() / 2.0).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst}");
    let r = nalgebra::Rotation3::from_euler_angles(0.3, -1.1, 2.0);
    let a = r.matrix()
        + nalgebra::Matrix3::new(1e-4, -2e-4, 3e-5, 5e-5, -1e-4, 2e-4, -3e-4, 1e-4, 1e-4);
    let q = imu_core::math::gram_schmidt::reorthonormalize(&a).unwrap();
    assert!(imu_core::math::gram_schmidt::orthogonality_error(q.matrix()) < 1e-14);
}

#[wasm_bindgen_test]
fn formats_allan_white_noise_in_browser() {
    use rand::{rngs::StdRng, SeedableRng};
    use rand_distr::{Distribution, Normal};
    let rate: f64 = 200.0;
    let density = 0.01f64.to_radians();
    let mut rng = StdRng::seed_from_u64(1);
    let d = Normal::new(0.0, density * rate.sqrt()).unwrap();
    let y: Vec<f64> = (0..120_000).map(|_| d.sample(&mut rng) + 0.02).collect();
    let f = imu_core::noise::allan::noise_figures(&y, rate).unwrap();
    assert!((f.white.unwrap() / density - 1.0).abs() < 0.03);
}

// ---- end formats (H1) ----

// ---- sim-mag (H2): simulation and magnetometer calibration (twins of tests/thesis_mag.rs, tests/simulation.rs) ----

#[wasm_bindgen_test]
fn sim_mag_thesis_631_improved_in_browser() {
    use imu_core::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
    use imu_core::simulation::{simulate, Scenario, SimConfig};
    let s = simulate(&SimConfig::preset(Scenario::Thesis631, 1)).unwrap();
    assert_eq!(s.recording.len(), 20000);
    let mag = s.recording.mag.as_ref().unwrap();
    let truth = s.truth.distortions.mag;
    let r = calibrate_magnetometer(mag, &MagOptions::default(), &mut imu_core::Silent).unwrap();
    let ktk = |t: &nalgebra::Matrix3<f64>| {
        let k = t.try_inverse().unwrap();
        k.transpose() * k
    };
    let m = r.calibration.model;
    let e = (ktk(&m.t) - ktk(&truth.t)).norm() / ktk(&truth.t).norm();
    let eb = (m.bias - truth.bias).amax();
    console_log!(
        "wasm 6.3.1 20 dB: K^T K error {:.4} %, bias error {:.4} uT, {} passes",
        e * 100.0,
        eb,
        r.passes
    );
    assert!(e < 0.005, "K^T K error {e}");
    assert!(eb < 0.1, "bias error {eb}");
    assert!(r.passes <= 3);
}

#[wasm_bindgen_test]
fn sim_mag_degenerate_magnetometer_input_in_browser() {
    use imu_core::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
    let o = MagOptions::default();
    let constant = vec![nalgebra::Vector3::new(10.0, -20.0, 30.0); 500];
    assert!(calibrate_magnetometer(&constant, &o, &mut imu_core::Silent).is_err());
    assert!(calibrate_magnetometer(&[], &o, &mut imu_core::Silent).is_err());
}

// ---- position (H5): the PyShoe trial's ARMSE and the stop-and-go experiment, twins of position_real/position_sim ----

#[wasm_bindgen_test]
fn position_pyshoe_armse_in_browser() {
    use imu_core::navigation::position::{track, TrackOptions};
    use imu_core::navigation::track_metrics::{align_least_squares, armse};
    let text = include_str!("../../../tests/fixtures/pyshoe-vicon/2017-11-22-11-48-35.csv");
    let trial = imu_core::io::import::pyshoe::read(text).unwrap();
    let t = track(
        &trial.recording,
        None,
        &TrackOptions::default(),
        &mut imu_core::Silent,
    )
    .unwrap();
    // PyShoe's ground truth is in its reflected (y -> -y) frame: see position_real.rs.
    let est: Vec<_> = t
        .position_m
        .iter()
        .map(|v| nalgebra::Vector3::new(v.x, -v.y, v.z))
        .collect();
    let a = align_least_squares(&est, &trial.vicon_m).apply_all(&est);
    let e = armse(&a, &trial.vicon_m, 2);
    console_log!(
        "wasm PyShoe trial, default settings: ZUPT ARMSE 2-D {:.4} m (PyShoe 0.029 m)",
        e
    );
    assert!(e <= 0.029, "ARMSE {e}");
}

#[wasm_bindgen_test]
fn position_xio_short_walk_closes_in_browser() {
    use imu_core::navigation::position::{track, TrackOptions};
    let text = include_str!("../../../tests/fixtures/xio-gait/short_walk.csv");
    let rec = imu_core::io::import::xio::read_ngimu(text)
        .unwrap()
        .recording;
    let t = track(&rec, None, &TrackOptions::default(), &mut imu_core::Silent).unwrap();
    let end = (t.position_m.last().unwrap() - t.position_m[0]).norm();
    console_log!(
        "wasm x-io short walk: end point {:.3} m from the start after {:.1} m (x-io 0.082 m)",
        end,
        t.summary.distance_m
    );
    assert!(end <= 0.082, "end point {end} m");
}

#[wasm_bindgen_test]
fn position_stop_and_go_in_browser() {
    use imu_core::navigation::position::{track, TrackOptions};
    use imu_core::simulation::{simulate, Noise, Scenario, SimConfig};
    let sim = simulate(&SimConfig {
        scenario: Scenario::StopAndGo {
            distance_m: 1.0,
            legs: 4,
        },
        noise: Noise::Datasheet,
        seed: 3,
        ..Default::default()
    })
    .unwrap();
    let t = track(
        &sim.recording,
        None,
        &TrackOptions::hand_held(),
        &mut imu_core::Silent,
    )
    .unwrap();
    let err = (t.position_m.last().unwrap() - sim.truth.position_m.last().unwrap()).norm();
    console_log!("wasm stop-and-go 4 x 1 m: end error {:.1} mm", err * 1e3);
    assert!(err <= 0.02 * 4.0, "end error {err}");
}

// ---- accel-gyro (H3): twins of tests/thesis_gyro.rs, thesis_accel.rs, real_imucal.rs, degenerate.rs ----

#[wasm_bindgen_test]
fn accel_gyro_thesis632_improved_gyro_in_browser() {
    use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions};
    use imu_core::calibration::{CalibrationMeta, SensorCalibration, SensorKind};
    use imu_core::simulation::{simulate, Noise, Scenario, SimConfig};
    let mut cfg = SimConfig::preset(Scenario::Thesis632, 1);
    cfg.noise = Noise::SnrDb(20.0);
    let sim = simulate(&cfg).unwrap();
    let mag = SensorCalibration::new(
        SensorKind::Magnetometer,
        sim.truth.distortions.mag,
        CalibrationMeta::default(),
    );
    let r = calibrate_gyrometer(
        &sim.recording,
        Some(&mag),
        None,
        &GyroOptions::default(),
        &mut imu_core::Silent,
    )
    .unwrap();
    let t = (r.calibration.model.t - sim.truth.distortions.gyr.t)
        .abs()
        .max();
    let b = (r.calibration.model.bias - sim.truth.distortions.gyr.bias)
        .abs()
        .max();
    assert!(t < 0.01 && b < 0.01, "T_g {t}, bias {b}");
}

/// The accelerometer at `noise`, the gyro at datasheet noise, 1000 Hz (`thesis_experiments::poses_with_noise`).
fn accel_gyro_poses(
    n: usize,
    noise: imu_core::simulation::Noise,
    seed: u64,
) -> imu_core::simulation::Simulated {
    imu_core::simulation::thesis_experiments::poses_with_noise(n, noise, seed).unwrap()
}

#[wasm_bindgen_test]
fn accel_gyro_thesis633_gyro_aided_and_norm_only_in_browser() {
    use imu_core::calibration::accel_calibration::{
        calibrate_accelerometer, norm_gauge, AccelOptions, Formulation,
    };
    use imu_core::calibration::{CalibrationError, CalibrationMeta, SensorCalibration, SensorKind};
    use imu_core::simulation::Noise;
    let sim = accel_gyro_poses(6, Noise::SnrDb(20.0), 1);
    let gyro = SensorCalibration::new(
        SensorKind::Gyrometer,
        sim.truth.distortions.gyr,
        CalibrationMeta::default(),
    );
    let r = calibrate_accelerometer(
        &sim.recording,
        Some(&gyro),
        &AccelOptions::default(),
        &mut imu_core::Silent,
    )
    .unwrap();
    assert_eq!(r.formulation, Formulation::GyroAided);
    let t = (r.calibration.model.t - sim.truth.distortions.acc.t)
        .abs()
        .max();
    let b = (r.calibration.model.bias - sim.truth.distortions.acc.bias)
        .abs()
        .max();
    assert!(t < 0.005 && b < 0.02, "gyro-aided T {t}, bias {b}");

    let sim = accel_gyro_poses(12, Noise::SnrDb(20.0), 2);
    let o = AccelOptions {
        formulation: Formulation::NormOnly,
        ..Default::default()
    };
    let r = calibrate_accelerometer(&sim.recording, None, &o, &mut imu_core::Silent).unwrap();
    let t = (r.calibration.model.t - norm_gauge(&sim.truth.distortions.acc.t).unwrap())
        .abs()
        .max();
    let b = (r.calibration.model.bias - sim.truth.distortions.acc.bias)
        .abs()
        .max();
    assert!(t < 0.005 && b < 0.02, "norm-only T {t}, bias {b}");

    let sim = accel_gyro_poses(8, Noise::SnrDb(20.0), 5);
    let e = calibrate_accelerometer(&sim.recording, None, &o, &mut imu_core::Silent).unwrap_err();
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
}

#[wasm_bindgen_test]
fn accel_gyro_imucal_ferraris_in_browser() {
    use imu_core::calibration::accel_calibration::{calibrate_accelerometer, AccelOptions};
    use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions, GyroVariant};
    let text = include_str!("../../../tests/fixtures/imucal/annotated_session.csv");
    let s = imu_core::io::import::imucal::read_annotated(text).unwrap();
    let o = AccelOptions {
        g_mps2: 9.81,
        ..Default::default()
    };
    let r = calibrate_accelerometer(&s.recording, None, &o, &mut imu_core::Silent).unwrap();
    let t = r.calibration.model.t;
    let want = [208.55, 208.00, 214.78];
    let bias = [-6.02, -48.29, -28.97];
    for i in 0..3 {
        assert!((t.row(i).norm() - want[i]).abs() / want[i] < 0.005);
        assert!((r.calibration.model.bias[i] - bias[i]).abs() < 2.0);
    }
    let g = GyroOptions {
        variant: GyroVariant::StaticBias,
        ..Default::default()
    };
    let r = calibrate_gyrometer(&s.recording, None, None, &g, &mut imu_core::Silent).unwrap();
    let want = [1.96, -4.47, -3.65];
    for (got, want) in r.calibration.model.bias.iter().zip(want) {
        assert!((got - want).abs() < 1.0, "gyro bias {got} vs imucal {want}");
    }
}

#[wasm_bindgen_test]
fn accel_gyro_degenerate_in_browser() {
    use imu_core::calibration::accel_calibration::{calibrate_accelerometer, AccelOptions};
    use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions};
    use imu_core::calibration::CalibrationError;
    let n = 1000;
    let mut rec = imu_core::Recording {
        t_s: (0..n).map(|k| k as f64 * 0.01).collect(),
        acc: Some(vec![nalgebra::Vector3::new(0.1, -0.2, 9.8); n]),
        gyr: Some(vec![nalgebra::Vector3::new(0.01, -0.02, 0.005); n]),
        mag: Some(vec![nalgebra::Vector3::new(10.0, 20.0, -45.0); n]),
        temp_c: None,
    };
    let e = calibrate_accelerometer(&rec, None, &AccelOptions::default(), &mut imu_core::Silent)
        .unwrap_err();
    assert!(
        matches!(e, CalibrationError::TooFewPoses { found: 1, .. }),
        "{e}"
    );
    let e = calibrate_gyrometer(
        &rec,
        None,
        None,
        &GyroOptions::default(),
        &mut imu_core::Silent,
    )
    .unwrap_err();
    assert!(matches!(e, CalibrationError::Degenerate(_)), "{e}");
    rec.acc.as_mut().unwrap()[10].x = f64::NAN;
    let e = calibrate_accelerometer(&rec, None, &AccelOptions::default(), &mut imu_core::Silent)
        .unwrap_err();
    assert!(matches!(e, CalibrationError::NotFinite(_)), "{e}");
}

// ---- end accel-gyro (H3) ----
