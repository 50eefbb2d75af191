//! The importers and the recording CSV on the real recordings in tests/fixtures.

use imu_core::io::import::{self, imucal, pyshoe, xio, Format};
use imu_core::io::recording_csv::{read_csv, write_csv};

fn fixture(rel: &str) -> String {
    let path = format!("{}/../../tests/fixtures/{rel}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

fn mean_norm(v: &[nalgebra::Vector3<f64>]) -> f64 {
    v.iter().map(|x| x.norm()).sum::<f64>() / v.len() as f64
}

#[test]
fn imucal_annotated_session_keeps_counts_and_parts() {
    let s = imucal::read_annotated(&fixture("imucal/annotated_session.csv")).unwrap();
    assert_eq!(s.recording.len(), 9414);
    assert_eq!(s.units, imucal::ImucalUnits::RawCounts);
    let names: Vec<&str> = s.parts.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(
        names,
        ["x_p", "x_a", "y_p", "y_a", "z_p", "z_a", "x_rot", "y_rot", "z_rot"]
    );
    assert_eq!(s.part("x_p"), Some(0..1028));
    assert_eq!(s.part("x_a"), Some(1028..2089));
    assert_eq!(s.part("z_rot"), Some(7994..9414));
    // The ranges tile the recording.
    let mut end = 0;
    for (_, r) in &s.parts {
        assert_eq!(r.start, end);
        end = r.end;
    }
    assert_eq!(end, 9414);
    // Raw counts: about 2040 counts per g on the axis that points up or down.
    let acc = s.recording.acc.as_ref().unwrap();
    let xa = &acc[s.part("x_a").unwrap()];
    let mean_x = xa.iter().map(|v| v.x).sum::<f64>() / xa.len() as f64;
    assert!((-2100.0..-2000.0).contains(&mean_x), "{mean_x}");
    assert_eq!(acc[1028], nalgebra::Vector3::new(-2052.0, -28.0, -73.0));
    assert!((s.recording.sample_rate_hz().unwrap() - 204.8).abs() < 1e-9);
}

#[test]
fn imucal_ferraris_example_with_sections() {
    let s = imucal::read_ferraris(
        &fixture("imucal/example_ferraris_session.csv"),
        Some(&fixture("imucal/example_ferraris_session_list.json")),
    )
    .unwrap();
    assert_eq!(s.recording.len(), 10376);
    assert_eq!(s.parts.len(), 9);
    assert_eq!(s.part("x_p"), Some(540..1271));
    assert_eq!(s.parts[0].0, "x_p");
    assert_eq!(s.parts[8].0, "z_rot");
    // Static x_p: gravity along +x in m/s^2, gyro near zero in rad/s.
    let xp = s.part_recording("x_p").unwrap();
    let acc = xp.acc.as_ref().unwrap();
    let ax = acc.iter().map(|v| v.x).sum::<f64>() / acc.len() as f64;
    assert!((ax - 9.8).abs() < 0.8, "{ax}");
    let gyr = xp.gyr.as_ref().unwrap();
    assert!(
        mean_norm(gyr) < 0.05,
        "static gyro {} rad/s",
        mean_norm(gyr)
    );
    // A 360-degree turn about z: integrating gyr_z over z_rot gives about one turn (imucal's data is deg/s).
    let zr = s.part_recording("z_rot").unwrap();
    let dt = 1.0 / imucal::FERRARIS_RATE_HZ;
    let turn: f64 = zr.gyr.as_ref().unwrap().iter().map(|g| g.z * dt).sum();
    assert!(
        (turn.abs() - 2.0 * std::f64::consts::PI).abs() < 0.35,
        "z_rot turn {turn} rad"
    );
}

#[test]
fn xio_cal_inertial_and_mag_in_si() {
    let r = xio::read_cal_inertial_and_mag(&fixture("xio-gait/straightLine_CalInertialAndMag.csv"))
        .unwrap()
        .recording;
    assert_eq!(r.len(), 9963);
    assert!((r.sample_rate_hz().unwrap() - 256.0).abs() < 1e-9);
    assert!((r.t_s[9962] - 9962.0 / 256.0).abs() < 1e-12);
    // First second is still: |a| near 1 g, |m| a few tens of uT.
    let acc = &r.acc.as_ref().unwrap()[..200];
    let a = mean_norm(acc);
    assert!((a - 9.6).abs() < 0.4, "|a| = {a}");
    let m = mean_norm(&r.mag.as_ref().unwrap()[..200]);
    assert!((20.0..70.0).contains(&m), "|m| = {m} uT");
    // First row: 0.02685547 G -> 2.685547 uT; -0.25 deg/s -> rad/s; 0.9711914 g -> m/s^2.
    assert!((r.mag.as_ref().unwrap()[0].x - 2.685547).abs() < 1e-9);
    assert!((r.gyr.as_ref().unwrap()[0].y + 0.25f64.to_radians()).abs() < 1e-15);
    assert!((r.acc.as_ref().unwrap()[0].z - 0.9711914 * 9.80665).abs() < 1e-12);
}

#[test]
fn xio_ngimu_time_walks_at_400_hz() {
    let r = xio::read_ngimu(&fixture("xio-gait/short_walk.csv")).unwrap();
    let rec = &r.recording;
    assert_eq!(rec.len(), 16539 - 205, "repeated time stamps dropped");
    let rate = rec.sample_rate_hz().unwrap();
    assert!((380.0..420.0).contains(&rate), "{rate} Hz");
    assert!((rec.t_s.last().unwrap() - 41.61802959).abs() < 1e-9);
    assert!(r.notes.iter().any(|n| n.contains("dropped 205 rows")));
    let long = xio::read_ngimu(&fixture("xio-gait/long_walk.csv")).unwrap();
    assert_eq!(long.recording.len(), 28132 - 252);
}

#[test]
fn pyshoe_trial_with_vicon_and_labels() {
    let t = pyshoe::read(&fixture("pyshoe-vicon/2017-11-22-11-48-35.csv")).unwrap();
    assert_eq!(t.recording.len(), 4102);
    assert_eq!(t.vicon_m.len(), 4102);
    assert_eq!(t.zv.len(), 4102);
    let rate = t.recording.sample_rate_hz().unwrap();
    assert!((rate - 200.0).abs() < 5.0, "{rate} Hz");
    assert!(t.zv[0], "the trial starts standing");
    let stance = t.zv.iter().filter(|&&z| z).count() as f64 / t.zv.len() as f64;
    assert!((0.2..0.9).contains(&stance), "stance fraction {stance}");
    // Standing still at the start: |a| = g, body z down.
    let a0 = &t.recording.acc.as_ref().unwrap()[..100];
    assert!((mean_norm(a0) - 9.81).abs() < 0.2);
    assert!(a0[0].z < -9.0);
    // Path length of the Vicon track: about 18 m walked.
    let path: f64 = t.vicon_m.windows(2).map(|w| (w[1] - w[0]).norm()).sum();
    assert!((15.0..22.0).contains(&path), "path {path} m");
}

#[test]
fn import_any_recognises_every_fixture() {
    let cases = [
        ("imucal/annotated_session.csv", Format::ImucalAnnotated),
        (
            "imucal/example_ferraris_session.csv",
            Format::ImucalFerraris,
        ),
        (
            "xio-gait/straightLine_CalInertialAndMag.csv",
            Format::XioCalInertialAndMag,
        ),
        (
            "xio-gait/spiralStairs_CalInertialAndMag.csv",
            Format::XioCalInertialAndMag,
        ),
        (
            "xio-gait/stairsAndCorridor_CalInertialAndMag.csv",
            Format::XioCalInertialAndMag,
        ),
        ("xio-gait/short_walk.csv", Format::XioNgimu),
        ("xio-gait/long_walk.csv", Format::XioNgimu),
        ("pyshoe-vicon/2017-11-22-11-48-35.csv", Format::PyShoe),
    ];
    for (file, format) in cases {
        let imp = import::import_any(file, fixture(file).as_bytes()).unwrap();
        assert_eq!(imp.format, format, "{file}");
        imp.recording.validate().unwrap();
        assert!(!imp.notes.is_empty());
    }
}

/// `import_any` keeps a PyShoe trial's Vicon track as ground truth (only PyShoe files carry one), and
/// `GroundTruth::compare` scores the default track exactly as `pyshoe_score::score` does on the trial read
/// directly: within 1.2 x PyShoe's per-trial best for this trial (0.029 m, `trials.json`).
#[test]
fn import_any_keeps_pyshoe_truth_and_scores_as_pyshoe() {
    use imu_core::navigation::position::{track, TrackOptions};
    let file = "pyshoe-vicon/2017-11-22-11-48-35.csv";
    let text = fixture(file);
    let imp = import::import_any(file, text.as_bytes()).unwrap();
    let truth = imp
        .truth
        .as_ref()
        .expect("the PyShoe trial's truth is kept");
    assert_eq!(truth.len(), imp.recording.len());
    let trial = pyshoe::read(&text).unwrap();
    let t = track(
        &imp.recording,
        None,
        &TrackOptions::default(),
        &mut imu_core::Silent,
    )
    .unwrap();
    let c = truth.compare(&t.position_m).unwrap();
    let s = imu_core::navigation::pyshoe_score::score(&t.position_m, &trial.vicon_m);
    assert_eq!(
        (c.armse_m, c.armse_least_squares_m),
        (s.armse_m, s.armse_least_squares_m)
    );
    assert!(c.armse_m <= 1.2 * 0.029, "ARMSE {} m", c.armse_m);
    // The plotted truth is the Vicon track reflected (y -> -y), and the aligned track ends near it.
    assert_eq!(c.truth_m[100].y, -trial.vicon_m[100].y);
    let end_gap = (c.track_m.last().unwrap() - c.truth_m.last().unwrap())
        .xy()
        .norm();
    assert!(
        end_gap < 0.15,
        "aligned end {end_gap} m from the truth's end"
    );
    for file in ["xio-gait/short_walk.csv", "imucal/annotated_session.csv"] {
        let imp = import::import_any(file, fixture(file).as_bytes()).unwrap();
        assert!(imp.truth.is_none(), "{file}");
    }
}

#[test]
fn fixtures_round_trip_through_the_canonical_csv() {
    let r = xio::read_cal_inertial_and_mag(&fixture("xio-gait/straightLine_CalInertialAndMag.csv"))
        .unwrap()
        .recording;
    let text = write_csv(&r);
    assert!(text.starts_with("t_s,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z,mag_x,mag_y,mag_z\n"));
    let back = read_csv(&text).unwrap();
    assert_eq!(back.t_s, r.t_s);
    let worst = back
        .mag
        .as_ref()
        .unwrap()
        .iter()
        .zip(r.mag.as_ref().unwrap())
        .map(|(a, b)| (a - b).norm() / b.norm())
        .fold(0.0, f64::max);
    assert!(worst < 1e-9, "{worst}");
    let imp = import::import_any("rec.csv", text.as_bytes()).unwrap();
    assert_eq!(imp.format, Format::Canonical);
}

#[test]
fn cut_and_corrupted_fixtures_give_sentences() {
    let text = fixture("xio-gait/short_walk.csv");
    // Cut in the middle of a line.
    let cut = &text[..text.len() / 2];
    let cut = &cut[..cut.rfind(',').unwrap()];
    let last_line = cut.lines().count() as u64;
    let e = import::import_any("short_walk.csv", cut.as_bytes()).unwrap_err();
    assert!(
        matches!(e, import::ImportError::FieldCount { line, expected: 7, .. } if line == last_line),
        "{e}"
    );
    assert!(e.to_string().contains(&format!("line {last_line}:")), "{e}");
    // A value replaced by garbage.
    let long = fixture("xio-gait/long_walk.csv").replacen("0.2509459", "0.25x09459", 1);
    let e = xio::read_ngimu(&long).unwrap_err();
    assert!(
        e.to_string().contains("line 2, column Gyroscope X (deg/s)"),
        "{e}"
    );
    // Non-UTF-8 bytes.
    let mut bytes = fixture("pyshoe-vicon/2017-11-22-11-48-35.csv").into_bytes();
    bytes[500] = 0xff;
    let e = import::import_any("p.csv", &bytes).unwrap_err();
    assert!(e.to_string().contains("not UTF-8"), "{e}");
}
