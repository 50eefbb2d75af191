//! `imu-lab calibrate` end to end: simulated recordings with known truth, the real imucal session, and bad input.

mod common;

use common::bin;
use imu_core::calibration::calibration_file::{from_json, to_json};
use imu_core::calibration::{CalibrationMeta, CalibrationSet, SensorCalibration, SensorKind};
use imu_core::io::recording_csv::write_csv;
use imu_core::simulation::{simulate, Noise, Scenario, SimConfig, Simulated};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    common::tmp("calibrate-cli", name)
}

fn sim(scenario: Scenario, seed: u64) -> Simulated {
    let mut cfg = SimConfig::preset(scenario, seed);
    cfg.noise = Noise::Datasheet;
    cfg.distortions = imu_core::simulation::Distortions::thesis();
    simulate(&cfg).unwrap()
}

/// `imu-lab calibrate SENSOR FILE REST...`
fn run(sensor: &str, file: &PathBuf, rest: &[&str]) -> (bool, String, String) {
    let o = bin()
        .arg("calibrate")
        .arg(sensor)
        .arg(file)
        .args(rest)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

#[test]
fn gyro_with_prior_mag_then_accel_with_prior_gyro() {
    // Gyro on the 6.3.2 rotations, with the true magnetometer calibration given by --with.
    let s = sim(Scenario::Thesis632, 1);
    let rec = tmp("rot.csv");
    std::fs::write(&rec, write_csv(&s.recording)).unwrap();
    let prior = tmp("prior.json");
    let set = CalibrationSet {
        magnetometer: Some(SensorCalibration::new(
            SensorKind::Magnetometer,
            s.truth.distortions.mag,
            CalibrationMeta::default(),
        )),
        ..Default::default()
    };
    std::fs::write(&prior, to_json(&set)).unwrap();
    let out = tmp("gyro.json");
    let mut c = bin();
    let o = c
        .args(["calibrate", "gyro"])
        .arg(&rec)
        .arg("--out")
        .arg(&out)
        .arg("--with")
        .arg(&prior)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("residual_rms_ut"), "{stdout}");
    let cal = from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let g = cal.gyrometer.expect("gyrometer written");
    assert!((g.model.t - s.truth.distortions.gyr.t).abs().max() < 0.01);
    assert!(
        cal.magnetometer.is_some(),
        "the prior magnetometer calibration is kept"
    );

    // Accelerometer, gyro-aided with that gyro calibration, on 6 still poses.
    let p = sim(Scenario::StaticPoses { n: 6 }, 2);
    let rec2 = tmp("poses.csv");
    std::fs::write(&rec2, write_csv(&p.recording)).unwrap();
    let out2 = tmp("accel.json");
    let o = bin()
        .args(["calibrate", "accel"])
        .arg(&rec2)
        .arg("--out")
        .arg(&out2)
        .arg("--with")
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(
        stdout.contains("6 still poses found, gyro-aided formulation"),
        "{stdout}"
    );
    let cal = from_json(&std::fs::read_to_string(&out2).unwrap()).unwrap();
    let a = cal.accelerometer.expect("accelerometer written");
    assert!(
        (a.model.t - p.truth.distortions.acc.t).abs().max() < 0.02,
        "{}",
        a.model.t
    );
    assert!((a.model.bias - p.truth.distortions.acc.bias).abs().max() < 0.05);
}

#[test]
fn all_on_the_real_imucal_session() {
    let fixture = PathBuf::from(format!(
        "{}/../../tests/fixtures/imucal/annotated_session.csv",
        env!("CARGO_MANIFEST_DIR")
    ));
    let out = tmp("imucal.json");
    let (ok, stdout, stderr) = run("all", &fixture, &["--out"]);
    // `--out` needs its value: clap refuses with a usage sentence.
    assert!(!ok && stderr.contains("--out"), "{stdout}{stderr}");
    let o = bin()
        .args(["calibrate", "all"])
        .arg(&fixture)
        .args(["--out"])
        .arg(&out)
        .args(["--g", "9.81"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(stdout.contains("magnetometer: skipped"), "{stdout}");
    let cal = from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let a = cal.accelerometer.expect("accelerometer");
    assert!((a.model.t.row(0).norm() - 208.55).abs() / 208.55 < 0.005);
    let g = cal.gyrometer.expect("gyrometer bias");
    assert!((g.model.bias[0] - 1.96).abs() < 1.0);
}

/// `all` on 12 still poses with a late magnetometer and accelerometer: it says which order ran and why, and
/// prints the lags (the simulator's 15 ms and 7 ms, within 1 ms, told that its gyro samples are interval
/// means: read as instant samples they lead by half a sample, 2.5 ms), which the file keeps.
#[test]
fn all_says_the_order_and_the_delays() {
    let mut cfg = SimConfig::preset(Scenario::StaticPoses { n: 12 }, 2);
    cfg.noise = Noise::Datasheet;
    cfg.distortions = imu_core::simulation::Distortions::thesis();
    cfg.mag_lag_s = 0.015;
    cfg.acc_lag_s = 0.007;
    let s = simulate(&cfg).unwrap();
    let rec = tmp("poses12.csv");
    std::fs::write(&rec, write_csv(&s.recording)).unwrap();
    let out = tmp("poses12.json");
    let (ok, stdout, stderr) = run(
        "all",
        &rec,
        &[
            "--out",
            out.to_str().unwrap(),
            "--gyro-stamp",
            "interval-mean",
        ],
    );
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("order: accel-first: accelerometer first, because the recording holds 12 distinct still poses"),
        "{stdout}"
    );
    let lag = |name: &str| -> f64 {
        let key = format!("delay: the {name} lags the gyrometer by ");
        let line = stdout.lines().find(|l| l.starts_with(&key)).unwrap_or("");
        line[key.len().min(line.len())..]
            .split(' ')
            .next()
            .and_then(|x| x.parse().ok())
            .unwrap_or(f64::NAN)
    };
    assert!((lag("magnetometer") - 15.0).abs() < 1.0, "{stdout}");
    assert!((lag("accelerometer") - 7.0).abs() < 1.0, "{stdout}");
    let cal = from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let m = cal
        .magnetometer
        .expect("magnetometer")
        .delay
        .expect("delay kept");
    assert!((m.lag_s - 0.015).abs() < 1e-3);
    // The thesis order on request.
    let (ok, stdout, _) = run(
        "all",
        &rec,
        &["--out", out.to_str().unwrap(), "--order", "thesis"],
    );
    assert!(
        ok && stdout.contains("order: thesis: thesis order"),
        "{stdout}"
    );
}

#[test]
fn bad_input_exits_non_zero_with_a_sentence() {
    let out = tmp("never.json");
    let missing = tmp("does-not-exist.csv");
    let (ok, _, err) = run("mag", &missing, &["--out", out.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("cannot read"), "{err}");

    // A recording without a magnetometer.
    let p = sim(Scenario::StaticPoses { n: 3 }, 3);
    let mut r = p.recording.clone();
    r.mag = None;
    let rec = tmp("nomag.csv");
    std::fs::write(&rec, write_csv(&r)).unwrap();
    let (ok, _, err) = run("mag", &rec, &["--out", out.to_str().unwrap()]);
    assert!(!ok);
    assert!(err.contains("no magnetometer"), "{err}");

    // Too few poses for the accelerometer: the sentence says how many more.
    let (ok, _, err) = run(
        "accel",
        &rec,
        &["--out", out.to_str().unwrap(), "--formulation", "norm-only"],
    );
    assert!(!ok);
    assert!(err.contains("more orientations"), "{err}");

    // A broken prior calibration file.
    let bad = tmp("bad.json");
    std::fs::write(&bad, "{ not json").unwrap();
    let (ok, _, err) = run(
        "accel",
        &rec,
        &[
            "--out",
            out.to_str().unwrap(),
            "--with",
            bad.to_str().unwrap(),
        ],
    );
    assert!(!ok);
    assert!(err.contains("bad.json"), "{err}");
    assert!(!out.exists(), "nothing written on failure");
}

#[test]
fn thesis_mag_ekf_says_which_start_it_used() {
    // 6.3.1's distortion on 4000 samples (20 s at 200 Hz): enough to see both starts.
    let mut cfg = SimConfig::preset(Scenario::Thesis631, 3);
    cfg.duration_s = 20.0;
    let s = simulate(&cfg).unwrap();
    let rec = tmp("tumble-631.csv");
    std::fs::write(&rec, write_csv(&s.recording)).unwrap();
    let out = tmp("mag-centroid.json");
    let (ok, stdout, stderr) = run(
        "mag",
        &rec,
        &["--method", "thesis", "--out", out.to_str().unwrap()],
    );
    assert!(ok, "{stderr}");
    assert!(stdout.contains("start at the data centroid"), "{stdout}");
    let cal = from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    let m = cal.magnetometer.expect("magnetometer written");
    assert!(m.meta.method.contains("centroid"), "{}", m.meta.method);
    assert!(
        (m.model.bias - s.truth.distortions.mag.bias).amax() < 1.0,
        "{}",
        m.model.bias
    );

    let out = tmp("mag-printed.json");
    let (ok, stdout, stderr) = run(
        "mag",
        &rec,
        &[
            "--method",
            "thesis",
            "--ekf-start",
            "as-printed",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(ok, "{stderr}");
    assert!(stdout.contains("start as printed"), "{stdout}");
    assert!(stdout.contains("lies outside the data"), "{stdout}");
}

/// `calibrate all` on 25 s of rotations alone (no tumble): the magnetometer sees too few directions
/// (79 % gaps, against a 50 % limit), and the gyrometer fitted to that poor reference mirrors the axes.
/// Both are written but flagged as failed; a full tumble's magnetometer is not.
#[test]
fn visibly_failed_results_are_flagged() {
    let mut cfg = SimConfig::preset(Scenario::Rotations, 1);
    cfg.noise = Noise::Datasheet;
    cfg.distortions = imu_core::simulation::Distortions::thesis();
    cfg.duration_s = 25.0;
    let rot = tmp("rotations-only.csv");
    std::fs::write(&rot, write_csv(&simulate(&cfg).unwrap().recording)).unwrap();
    let out = tmp("rotations-only.json");
    // An Eq. 6.1 simulation: its gyro samples are interval means.
    let (ok, stdout, stderr) = run(
        "all",
        &rot,
        &[
            "--out",
            out.to_str().unwrap(),
            "--gyro-stamp",
            "interval-mean",
        ],
    );
    assert!(ok, "{stderr}");
    assert!(stdout.contains("FAILED: 79 % gaps"), "{stdout}");
    assert!(stdout.contains("FAILED: T_g mirrors the axes"), "{stdout}");
    assert!(out.exists());
    let tumble = tmp("tumble-for-flags.csv");
    std::fs::write(&tumble, write_csv(&sim(Scenario::Tumble, 1).recording)).unwrap();
    let (ok, stdout, stderr) = run("mag", &tumble, &["--out", tmp("t.json").to_str().unwrap()]);
    assert!(ok && !stdout.contains("FAILED"), "{stdout}{stderr}");
}

/// An imucal annotated session keeps the sensor's raw counts (no scale in the file): the result lines say the
/// values were measured in "raw counts (unit unknown)", not m/s^2 or rad/s, and the file's `measured_unit`
/// says it, as the page does; a calibration brought by --with from SI data keeps its own unit; data in SI
/// says SI and writes no `measured_unit`.
#[test]
fn imucal_raw_counts_are_labelled_raw_counts_in_the_lines_and_the_file() {
    let fixture = common::fixture("imucal/annotated_session.csv");
    let counts = "raw counts (unit unknown)";
    let out = tmp("imucal-units.json");
    let (ok, stdout, stderr) = run(
        "all",
        &fixture,
        &["--out", out.to_str().unwrap(), "--g", "9.81"],
    );
    assert!(ok, "{stderr}");
    for line in [
        "the accelerometer is in raw counts (unit unknown), not m/s^2 (source: imucal annotated session file)",
        "measured = T . true + bias: measured in raw counts (unit unknown), true in m/s^2 (T in counts per m/s^2, bias in counts)",
        "measured = T . true + bias: measured in raw counts (unit unknown), true in rad/s (T in counts per rad/s, bias in counts)",
    ] {
        assert!(stdout.contains(line), "no '{line}' in {stdout}");
    }
    // The six-position residual and the gyro bias spread are figures of the measured counts.
    for (key, si) in [
        ("residual_rms_mps2", "m/s^2"),
        ("bias_spread_rad_s", "rad/s"),
    ] {
        let line = stdout
            .lines()
            .find(|l| l.trim_start().starts_with(&format!("{key} = ")))
            .unwrap_or_else(|| panic!("no {key} in {stdout}"));
        assert!(
            line.ends_with(&format!(
                "(in raw counts (unit unknown), not {si}: computed on the measured values)"
            )),
            "{line}"
        );
    }
    assert!(!stdout.contains("bias, in m/s^2"), "{stdout}");
    assert!(!stdout.contains("bias, in rad/s"), "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert_eq!(
        text.matches("\"measured_unit\": \"raw counts (unit unknown)\"")
            .count(),
        2,
        "{text}"
    );
    let cal = from_json(&text).unwrap();
    let a = cal.accelerometer.expect("accelerometer");
    let g = cal.gyrometer.expect("gyrometer");
    assert_eq!(a.measured_unit.as_deref(), Some(counts));
    assert_eq!(g.measured_unit.as_deref(), Some(counts));
    // T in counts per m/s^2: about 2048 counts per g (a 16-bit sensor at +-16 g) over 9.81 m/s^2.
    assert!((a.model.t[(0, 0)] - 208.5).abs() < 1.0, "{}", a.model.t);
    assert!(
        a.meta.notes.contains("T is in counts per m/s^2"),
        "{}",
        a.meta.notes
    );

    // The gyrometer alone, with that accelerometer (counts) and a simulated magnetometer (uT) brought by --with.
    let mut prior = CalibrationSet {
        accelerometer: Some(a.clone()),
        ..Default::default()
    };
    prior.set(SensorCalibration::new(
        SensorKind::Magnetometer,
        sim(Scenario::Thesis631, 1).truth.distortions.mag,
        CalibrationMeta::default(),
    ));
    let prior_path = tmp("imucal-prior.json");
    std::fs::write(&prior_path, to_json(&prior)).unwrap();
    let out = tmp("imucal-gyro.json");
    let (ok, stdout, stderr) = run(
        "gyro",
        &fixture,
        &[
            "--out",
            out.to_str().unwrap(),
            "--variant",
            "static-bias",
            "--with",
            prior_path.to_str().unwrap(),
        ],
    );
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("measured in raw counts (unit unknown), true in rad/s"),
        "{stdout}"
    );
    let cal = from_json(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(
        cal.gyrometer.unwrap().measured_unit.as_deref(),
        Some(counts)
    );
    assert_eq!(cal.magnetometer.unwrap().measured_unit, None);
    assert_eq!(cal.accelerometer.unwrap(), a);

    // SI data: SI in the lines, no measured_unit in the file.
    let s = sim(Scenario::StaticPoses { n: 12 }, 3);
    let rec = tmp("si-poses.csv");
    std::fs::write(&rec, write_csv(&s.recording)).unwrap();
    let out = tmp("si-accel.json");
    let (ok, stdout, stderr) = run("accel", &rec, &["--out", out.to_str().unwrap()]);
    assert!(ok, "{stderr}");
    assert!(
        stdout.contains("measured = T . true + bias, in m/s^2") && !stdout.contains("raw counts"),
        "{stdout}"
    );
    assert!(!std::fs::read_to_string(&out)
        .unwrap()
        .contains("measured_unit"));
}
