//! The `# source:` line of the recording CSVs `imu-lab convert`, `simulate` and `decode` write, and what it
//! declares to `imu-lab track` (`io::provenance::declared_gyro_stamp`): a converted x-io walk is tracked as
//! the original (point samples), a simulated one as the thesis's Eq. 6.1 interval means, a decoded stream of
//! the board's frames as the firmware board's point samples.

mod common;

use common::{fixture, run, tmp};
use std::path::{Path, PathBuf};

fn scratch(name: &str) -> PathBuf {
    tmp("source-line-cli", name)
}

/// The `# source:` line's text in a recording CSV's opening comment lines, if any.
fn source_line(csv: &str) -> Option<String> {
    csv.lines()
        .take_while(|l| l.starts_with('#'))
        .find_map(|l| l.strip_prefix("# source: ").map(str::to_string))
}

/// `imu-lab track FILE`: the end point's distance from the start, m, and the "gyro samples read as ..." line.
fn track(file: &Path, name: &str) -> (f64, String) {
    let out = scratch(name);
    let (ok, stdout, err) = run([
        "track",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(&out).unwrap();
    let f: Vec<f64> = csv
        .lines()
        .last()
        .unwrap()
        .split(',')
        .take(4)
        .map(|v| v.parse().unwrap())
        .collect();
    let gyro = stdout
        .lines()
        .find(|l| l.starts_with("gyro samples read as"))
        .unwrap_or_else(|| panic!("no gyro line in {stdout}"))
        .to_string();
    ((f[1] * f[1] + f[2] * f[2] + f[3] * f[3]).sqrt(), gyro)
}

#[test]
fn a_converted_xio_walk_keeps_its_source_and_is_tracked_as_the_original() {
    let original = fixture("xio-gait/short_walk.csv");
    let converted = scratch("short_walk.csv");
    let (ok, _, err) = run([
        "convert",
        original.to_str().unwrap(),
        "--out",
        converted.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(&converted).unwrap();
    assert_eq!(source_line(&csv).as_deref(), Some("x-io NGIMU file"));
    let (end_original, gyro_original) = track(&original, "track-original.csv");
    let (end_converted, gyro_converted) = track(&converted, "track-converted.csv");
    // The original's end point, 0.0205 m from the start (0.0287 m before the rolling foot's pivot lever,
    // 0.048 m when the copy's gyro was read as interval means); the copy's values are rounded to 10
    // significant digits, which moves it by far less than 1 um.
    assert!((end_original - 0.0205).abs() < 5e-4, "{end_original}");
    assert!(
        (end_converted - end_original).abs() < 1e-5,
        "{end_converted} vs {end_original}"
    );
    for g in [&gyro_original, &gyro_converted] {
        assert!(
            g.starts_with("gyro samples read as point samples") && g.contains("declares"),
            "{g}"
        );
    }
    // A converted copy converted again keeps the source its own line names.
    let again = scratch("short_walk_again.csv");
    let (ok, _, err) = run([
        "convert",
        converted.to_str().unwrap(),
        "--out",
        again.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(&again).unwrap();
    assert_eq!(source_line(&csv).as_deref(), Some("x-io NGIMU file"));
}

#[test]
fn other_tools_files_name_their_format_as_the_source() {
    for (file, source) in [
        (
            "xio-gait/straightLine_CalInertialAndMag.csv",
            "x-io CalInertialAndMag file",
        ),
        (
            "imucal/annotated_session.csv",
            "imucal annotated session file",
        ),
    ] {
        let out = scratch("other.csv");
        let (ok, _, err) = run([
            "convert",
            fixture(file).to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(ok, "{file}: {err}");
        let csv = std::fs::read_to_string(&out).unwrap();
        assert_eq!(source_line(&csv).as_deref(), Some(source), "{file}");
    }
}

#[test]
fn a_simulated_recording_names_the_simulated_board_and_is_tracked_as_interval_means() {
    for (scenario, board) in [
        ("tumble", "simulated board (ideal sensors)"),
        ("thesis631", "simulated board (thesis's sensor errors, 6.3)"),
    ] {
        let out = scratch(&format!("sim-{scenario}.csv"));
        let (ok, _, err) = run([
            "simulate",
            "--scenario",
            scenario,
            "--duration-s",
            "4",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(ok, "{err}");
        let csv = std::fs::read_to_string(&out).unwrap();
        assert_eq!(source_line(&csv).as_deref(), Some(board), "{scenario}");
        let (_, gyro) = track(&out, &format!("track-{scenario}.csv"));
        assert!(
            gyro.starts_with("gyro samples read as interval means") && gyro.contains("Eq. 6.1"),
            "{scenario}: {gyro}"
        );
    }
}

#[test]
fn a_decoded_stream_of_the_boards_frames_names_the_firmware_board() {
    let rec = scratch("for-encode.csv");
    let (ok, _, err) = run([
        "simulate",
        "--scenario",
        "tumble",
        "--duration-s",
        "3",
        "--out",
        rec.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let stream = scratch("stream.bin");
    let (ok, _, err) = run([
        "encode",
        rec.to_str().unwrap(),
        "--out",
        stream.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let decoded = scratch("decoded.csv");
    let (ok, stdout, err) = run([
        "decode",
        stream.to_str().unwrap(),
        "--out",
        decoded.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    let csv = std::fs::read_to_string(&decoded).unwrap();
    let source = source_line(&csv).expect("a source line");
    // The encoder's config frame (`imu_wire::Config::default`): the firmware board with all three sensors.
    assert!(
        source.starts_with("TM4C123 + CJMCU-10DOF, firmware ")
            && source.contains(", MPU-9250+AK8963+BMP280, ASA "),
        "{source}"
    );
    assert!(stdout.contains(&format!("source: {source}")), "{stdout}");
    let (_, gyro) = track(&decoded, "track-decoded.csv");
    assert!(
        gyro.starts_with("gyro samples read as point samples") && gyro.contains("MPU-9250"),
        "{gyro}"
    );
    // Text lines (any board's MotionCal Raw: lines) name no source.
    let text = scratch("motioncal.txt");
    std::fs::write(
        &text,
        "Raw:0,0,8192,16,0,0,100,200,-300\r\nRaw:0,8192,0,0,16,0,100,200,-300\r\n",
    )
    .unwrap();
    let from_text = scratch("from-text.csv");
    let (ok, _, err) = run([
        "decode",
        text.to_str().unwrap(),
        "--rate",
        "100",
        "--out",
        from_text.to_str().unwrap(),
    ]);
    assert!(ok, "{err}");
    assert_eq!(
        source_line(&std::fs::read_to_string(&from_text).unwrap()),
        None
    );
}
