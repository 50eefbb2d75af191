//! `imu-lab track` end to end on the fixtures: the track CSV, the summary line and the drift budget.

mod common;

use common::{bin, fixture};
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    common::tmp("track-cli", name)
}

fn last_position(csv: &str) -> (f64, f64, f64) {
    let last = csv.lines().last().unwrap();
    let f: Vec<f64> = last
        .split(',')
        .take(4)
        .map(|v| v.parse().unwrap())
        .collect();
    (f[1], f[2], f[3])
}

/// Runs `imu-lab track FILE --out NAME EXTRA...`, which must succeed: the track CSV and the summary printed.
fn track_run(file: &std::path::Path, extra: &[&str], name: &str) -> (String, String) {
    let out = tmp(name);
    let o = bin()
        .arg("track")
        .arg(file)
        .arg("--out")
        .arg(&out)
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    (
        std::fs::read_to_string(&out).unwrap(),
        String::from_utf8_lossy(&o.stdout).to_string(),
    )
}

#[test]
fn zupt_on_the_xio_straight_line() {
    let out = tmp("straight.csv");
    let o = bin()
        .arg("track")
        .arg(fixture("xio-gait/straightLine_CalInertialAndMag.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    println!("{stdout}");
    assert!(stdout.contains("distance travelled"), "{stdout}");
    assert!(stdout.contains("from the start"), "{stdout}");
    assert!(stdout.contains("drift budget"), "{stdout}");
    assert!(stdout.contains("heading: unobservable"), "{stdout}");
    let csv = std::fs::read_to_string(&out).unwrap();
    assert!(csv.starts_with("t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,stance\n"));
    assert_eq!(csv.lines().count(), 9963 + 1);
    let (x, y, z) = last_position(&csv);
    let d = (x * x + y * y).sqrt();
    assert!((17.0..21.0).contains(&d), "walked {d} m");
    assert!(z.abs() < 0.5, "height {z}");
}

/// `--drift-elimination` on the same corridor walk: the summary counts the building-axis heading updates,
/// the heading note says what heading is held to, and the track bends less: its largest lateral distance
/// from the chord between its ends is smaller than without.
#[test]
fn drift_elimination_on_the_xio_straight_line() {
    let mut bends = Vec::new();
    for (flag, name) in [
        (None, "plain.csv"),
        (Some("--drift-elimination"), "hde.csv"),
    ] {
        let extra: Vec<&str> = flag.into_iter().collect();
        let (csv, stdout) = track_run(
            &fixture("xio-gait/straightLine_CalInertialAndMag.csv"),
            &extra,
            name,
        );
        println!("{stdout}");
        if flag.is_some() {
            assert!(stdout.contains("building-axis heading updates"), "{stdout}");
            assert!(
                stdout.contains("held to the first straight stretch"),
                "{stdout}"
            );
        } else {
            assert!(!stdout.contains("building-axis"), "{stdout}");
        }
        let xy: Vec<(f64, f64)> = csv
            .lines()
            .skip(1)
            .map(|l| {
                let f: Vec<f64> = l.split(',').take(3).map(|v| v.parse().unwrap()).collect();
                (f[1], f[2])
            })
            .collect();
        let (a, b) = (xy[0], xy[xy.len() - 1]);
        let len = (b.0 - a.0).hypot(b.1 - a.1);
        let (ux, uy) = ((b.0 - a.0) / len, (b.1 - a.1) / len);
        let bend = xy
            .iter()
            .map(|p| ((p.0 - a.0) * uy - (p.1 - a.1) * ux).abs())
            .fold(0.0, f64::max);
        bends.push(bend);
    }
    println!(
        "largest lateral distance from the chord: {:.3} m without, {:.3} m with",
        bends[0], bends[1]
    );
    assert!(bends[1] < 0.9 * bends[0], "{bends:?}");
}

#[test]
fn thesis_method_on_pyshoe_drifts_by_metres() {
    let out = tmp("pyshoe-thesis.csv");
    let o = bin()
        .arg("track")
        .arg(fixture("pyshoe-vicon/2017-11-22-11-48-35.csv"))
        .args(["--method", "thesis", "--quadrature", "simpson", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    println!("{stdout}");
    assert!(
        stdout.contains("thesis (forward only): distance travelled"),
        "{stdout}"
    );
    let (x, y, z) = last_position(&std::fs::read_to_string(&out).unwrap());
    assert!((x * x + y * y + z * z).sqrt() > 10.0);
}

#[test]
fn bad_arguments_say_what_to_do() {
    let o = bin()
        .arg("track")
        .arg(fixture("pyshoe-vicon/2017-11-22-11-48-35.csv"))
        .args(["--method", "kalman", "--out"])
        .arg(tmp("x.csv"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("use 'thesis' or 'zupt'"), "{err}");
    let o = bin()
        .arg("track")
        .arg(tmp("does-not-exist.csv"))
        .args(["--out"])
        .arg(tmp("y.csv"))
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("cannot read"));
}

/// A corrupted file whose readings reach 1e300 (finite, so the CSV reader takes them) makes the track
/// infinite: the command fails with a sentence and writes no track of NaN.
#[test]
fn a_corrupted_reading_fails_with_a_sentence_not_a_nan_track() {
    let mut text = String::from("t_s,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\n");
    for k in 0..1000 {
        let ax = if k == 600 { "1e300" } else { "0" };
        text.push_str(&format!("{},{ax},0,9.80665,0,0,0\n", k as f64 * 0.005));
    }
    let file = tmp("corrupted.csv");
    std::fs::write(&file, text).unwrap();
    let out = tmp("corrupted-track.csv");
    let _ = std::fs::remove_file(&out);
    let (ok, _, err) = common::run([
        "track".as_ref(),
        file.as_os_str(),
        "--out".as_ref(),
        out.as_os_str(),
    ]);
    assert!(!ok);
    assert!(
        err.contains("became infinite or undefined")
            && err.contains("up to 1.000e300 m/s^2")
            && err.contains("most extreme reading at 3.00 s"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn level_floor_closes_the_xio_short_walk_and_can_be_turned_off() {
    let run = |extra: &[&str], name: &str| {
        let (csv, stdout) = track_run(&fixture("xio-gait/short_walk.csv"), extra, name);
        (last_position(&csv), stdout)
    };
    let ((x, y, z), stdout) = run(&[], "walk.csv");
    println!("{stdout}");
    assert!(
        (x * x + y * y + z * z).sqrt() <= 0.082,
        "end point ({x}, {y}, {z})"
    );
    assert!(
        !stdout.contains(" 0 level-floor height updates"),
        "{stdout}"
    );
    let ((_, _, z_free), stdout) = run(&["--level-floor", "0"], "walk_free.csv");
    assert!(z_free > 0.2, "false climb without the floor: {z_free} m");
    assert!(stdout.contains(" 0 level-floor height updates"), "{stdout}");
    let o = bin()
        .arg("track")
        .arg(fixture("xio-gait/short_walk.csv"))
        .arg("--out")
        .arg(tmp("bad.csv"))
        .args(["--level-floor", "-1"])
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("0 turns the floor resets off"));
}

/// The summary names the stances found and the threshold the recording chose, with its reason; an
/// override is said to be one, and changes the stances.
#[test]
fn stances_and_threshold_are_printed_and_can_be_overridden() {
    let run = |extra: &[&str], name: &str| {
        let o = bin()
            .arg("track")
            .arg(fixture("pyshoe-vicon/2017-11-22-11-48-35.csv"))
            .arg("--out")
            .arg(tmp(name))
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).to_string()
    };
    let stances = |s: &str| -> usize {
        let at = s.find("stances: ").expect("a stances line") + "stances: ".len();
        s[at..].split(' ').next().unwrap().parse().unwrap()
    };
    let auto = run(&[], "auto.csv");
    println!("{auto}");
    // PyShoe's labels (zv_shoe_opt) have 17 still runs on this 20 s walk, 15 stances once runs closer
    // than a swing are joined (as the detector's are): within 10 %.
    let n = stances(&auto);
    assert!((14..=16).contains(&n), "{auto}");
    assert!(auto.contains("chosen from this recording"), "{auto}");
    assert!(auto.contains("zupt (smoothed forward-backward)"), "{auto}");
    let over = run(&["--threshold", "300", "--forward-only"], "over.csv");
    assert!(over.contains("given by the user (override)"), "{over}");
    assert!(over.contains("zupt (forward only)"), "{over}");
    assert!(stances(&over) < n, "{over}");
}

/// The gyro samples are read as the recording's source declares them (issue 19): x-io's NGIMU point
/// samples close the short walk to 21 mm (`benches/position.rs`, `examples/gyro_stamp`), read as interval
/// means (the filter's fallback, and what `--gyro-stamp interval-mean` asks for) it ends 40 mm off. The
/// same samples in imu-lab's own CSV take the convention of the source its `# source:` line names, not of
/// the format: x-io's or the firmware board's point samples, the simulated board's Eq. 6.1 interval means,
/// and no line declares nothing.
#[test]
fn the_gyro_samples_are_read_as_the_source_declares() {
    let run = |file: &std::path::Path, extra: &[&str], name: &str| {
        let (csv, stdout) = track_run(file, extra, name);
        let (x, y, z) = last_position(&csv);
        ((x * x + y * y + z * z).sqrt(), stdout)
    };
    let walk = fixture("xio-gait/short_walk.csv");
    let (declared, stdout) = run(&walk, &[], "declared.csv");
    println!("{stdout}");
    assert!((declared - 0.0205).abs() < 0.001, "{declared} m: {stdout}");
    assert!(
        stdout.contains("gyro samples read as point samples")
            && stdout.contains("the source declares them so (x-io's IMUs"),
        "{stdout}"
    );
    let (means, stdout) = run(&walk, &["--gyro-stamp", "interval-mean"], "means.csv");
    assert!((means - 0.0396).abs() < 0.001, "{means} m: {stdout}");
    assert!(
        stdout.contains("read as interval means") && stdout.contains("--gyro-stamp (override)"),
        "{stdout}"
    );
    let (ok, _, err) = common::run([
        "track".as_ref(),
        walk.as_os_str(),
        "--gyro-stamp".as_ref(),
        "midpoint".as_ref(),
        "--out".as_ref(),
        tmp("bad-stamp.csv").as_os_str(),
    ]);
    assert!(
        !ok && err.contains("say instant") && err.contains("interval-mean"),
        "{err}"
    );

    // The walk in imu-lab's CSV as convert writes it (naming x-io as its source), then with no source line,
    // then naming three sources.
    let converted = tmp("walk-converted.csv");
    let (ok, _, err) = common::run([
        "convert".as_ref(),
        walk.as_os_str(),
        "--out".as_ref(),
        converted.as_os_str(),
    ]);
    assert!(ok, "{err}");
    let written = std::fs::read_to_string(&converted).unwrap();
    assert!(
        written.contains("\n# source: x-io NGIMU file\n"),
        "{written}"
    );
    let (copy, stdout) = run(&converted, &[], "converted.csv");
    assert!((copy - declared).abs() < 1e-9, "{copy} m vs {declared} m");
    assert!(stdout.contains("the source declares them so"), "{stdout}");
    let body: String = written
        .lines()
        .filter(|l| !l.starts_with("# source:"))
        .map(|l| format!("{l}\n"))
        .collect();
    let canonical = tmp("walk-canonical.csv");
    std::fs::write(&canonical, &body).unwrap();
    let (none, stdout) = run(&canonical, &[], "canonical.csv");
    assert!((none - means).abs() < 1e-9, "{none} m vs {means} m");
    assert!(stdout.contains("the source does not say"), "{stdout}");
    for (source, expected, read_as) in [
        ("x-io NGIMU file", declared, "point samples"),
        (
            "TM4C123 + CJMCU-10DOF, firmware 0.1.0, MPU-9250+AK8963+BMP280, ASA 176/177/165",
            declared,
            "point samples",
        ),
        (
            "simulated board (thesis's sensor errors, 6.3)",
            means,
            "interval means",
        ),
    ] {
        let file = tmp("walk-stated.csv");
        std::fs::write(&file, format!("# source: {source}\n{body}")).unwrap();
        let (gap, stdout) = run(&file, &[], "stated.csv");
        assert!(
            (gap - expected).abs() < 1e-9,
            "{source}: {gap} m vs {expected} m"
        );
        assert!(stdout.contains(read_as), "{source}: {stdout}");
    }
}

/// `--north-up` (issue 19 item 2): on x-io's corridor walk with its calibrated magnetometer, a later
/// stance confirms the start's field, and the track is written turned about the vertical by 90 deg minus
/// the bearing it prints: the end point keeps its distance and turns by that angle. Where no later stance
/// agrees (the straight line's start field is disturbed) and without the magnetometer, it refuses and says
/// why.
#[test]
fn north_up_turns_the_track_or_says_why_not() {
    let corridor = fixture("xio-gait/stairsAndCorridor_CalInertialAndMag.csv");
    let (plain, _) = track_run(&corridor, &["--magnetometer", "true"], "mag.csv");
    let (up, stdout) = track_run(
        &corridor,
        &["--magnetometer", "true", "--north-up"],
        "north-up.csv",
    );
    println!("{stdout}");
    let line = stdout
        .lines()
        .find(|l| l.starts_with("written north-up"))
        .unwrap_or_else(|| panic!("{stdout}"));
    let bearing: f64 = line
        .split("bearing of ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("{line}"));
    assert!(stdout.contains("later stance agreed"), "{stdout}");
    let (a, b) = (last_position(&plain), last_position(&up));
    assert!(
        (a.0.hypot(a.1) - b.0.hypot(b.1)).abs() < 1e-3,
        "{a:?} {b:?}"
    );
    assert!(
        (a.2 - b.2).abs() < 1e-6,
        "the height is not turned: {a:?} {b:?}"
    );
    let turn = (b.1.atan2(b.0) - a.1.atan2(a.0)).to_degrees();
    let expected = 90.0 - bearing;
    let diff = (turn - expected + 540.0).rem_euclid(360.0) - 180.0;
    assert!(
        diff.abs() < 0.6,
        "turned {turn:.2} deg, expected {expected} deg"
    );

    for (file, extra, why) in [
        (
            "xio-gait/straightLine_CalInertialAndMag.csv",
            &["--magnetometer", "true", "--north-up"][..],
            "magnetic north unknown",
        ),
        (
            "xio-gait/straightLine_CalInertialAndMag.csv",
            &["--north-up"][..],
            "north-up needs the magnetometer",
        ),
    ] {
        let o = bin()
            .arg("track")
            .arg(fixture(file))
            .arg("--out")
            .arg(tmp("refused.csv"))
            .args(extra)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{extra:?} succeeded");
        assert!(stderr.contains(why), "{extra:?}: {stderr}");
    }
}
