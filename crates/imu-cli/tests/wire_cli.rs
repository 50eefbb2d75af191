//! `imu-lab encode` / `imu-lab decode` end to end, on a real recording (PyShoe, 200 Hz).

mod common;

use common::run;
use imu_core::io::recording_csv::read_csv;
use std::path::PathBuf;

const PYSHOE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../tests/fixtures/pyshoe-vicon/2017-11-22-11-48-35.csv"
);

fn tmp(name: &str) -> PathBuf {
    common::tmp("wire-cli", name)
}

/// The PyShoe recording as a canonical recording CSV (t_s, acc m/s^2, gyr rad/s).
fn canonical_csv() -> String {
    let text = std::fs::read_to_string(PYSHOE).unwrap();
    let mut out = String::from("t_s,acc_x,acc_y,acc_z,gyr_x,gyr_y,gyr_z\n");
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').take(7).collect();
        out.push_str(&f.join(","));
        out.push('\n');
    }
    out
}

/// `imu-lab encode REC --out BIN` at the MPU-9250's widest ranges (16 g, 2000 deg/s).
fn encode(rec: &std::path::Path, bin: &std::path::Path) -> (bool, String, String) {
    run([
        "encode",
        rec.to_str().unwrap(),
        "--out",
        bin.to_str().unwrap(),
        "--accel-range",
        "16",
        "--gyro-range",
        "2000",
    ])
}

fn count(stdout: &str, label: &str) -> u64 {
    let line = stdout
        .lines()
        .find(|l| l.starts_with(label))
        .unwrap_or_else(|| panic!("no '{label}' in {stdout}"));
    line[label.len()..]
        .trim_start_matches([':', ' '])
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .unwrap()
        .parse()
        .unwrap()
}

#[test]
fn round_trip_is_within_half_a_count() {
    let rec_path = tmp("rec.csv");
    std::fs::write(&rec_path, canonical_csv()).unwrap();
    let bin = tmp("rec.bin");
    let back = tmp("back.csv");
    let (ok, out, err) = encode(&rec_path, &bin);
    assert!(ok, "{out}{err}");
    assert!(!out.contains("warning"), "{out}");
    let (ok, out, err) = run([
        "decode",
        bin.to_str().unwrap(),
        "--out",
        back.to_str().unwrap(),
    ]);
    assert!(ok, "{out}{err}");
    assert_eq!(count(&out, "CRC failures"), 0);
    assert_eq!(count(&out, "sequence gaps"), 0);
    let a = read_csv(&canonical_csv()).unwrap();
    let b = read_csv(&std::fs::read_to_string(&back).unwrap()).unwrap();
    assert_eq!(a.len(), 4102);
    assert_eq!(b.len(), a.len());
    let half_acc = 9.80665 / 2048.0 / 2.0 + 1e-9;
    let half_gyr = (1.0f64 / 16.375).to_radians() / 2.0 + 1e-9;
    let (aa, ba) = (a.acc.as_ref().unwrap(), b.acc.as_ref().unwrap());
    let (ag, bg) = (a.gyr.as_ref().unwrap(), b.gyr.as_ref().unwrap());
    for i in 0..a.len() {
        assert!(
            (a.t_s[i] - b.t_s[i]).abs() <= 0.5e-6 + 1e-12,
            "t at {i}: {} vs {}",
            a.t_s[i],
            b.t_s[i]
        );
        assert!((aa[i] - ba[i]).amax() <= half_acc, "acc at {i}");
        assert!((ag[i] - bg[i]).amax() <= half_gyr, "gyr at {i}");
    }
    assert!(
        b.mag.is_none() && b.temp_c.is_none(),
        "absent sensors stay absent"
    );
}

#[test]
fn corrupted_stream_exits_zero_and_reports_drops() {
    let rec_path = tmp("rec2.csv");
    std::fs::write(&rec_path, canonical_csv()).unwrap();
    let bin = tmp("rec2.bin");
    let (ok, out, err) = encode(&rec_path, &bin);
    assert!(ok, "{out}{err}");
    let mut bytes = std::fs::read(&bin).unwrap();
    // The stream is a 26-byte config frame then 200 data frames of 31 bytes, repeated: flip a
    // payload byte in data frames 10, 20, .., 100 of the first block, and add noise at the end.
    for k in 1..=10 {
        bytes[26 + 31 * 10 * k + 12] ^= 0xFF;
    }
    bytes.extend_from_slice(b"\x00\x13noise\xA5\x5A\x01");
    let bad = tmp("bad.bin");
    std::fs::write(&bad, &bytes).unwrap();
    let back = tmp("bad.csv");
    let (ok, out, err) = run([
        "decode",
        bad.to_str().unwrap(),
        "--out",
        back.to_str().unwrap(),
    ]);
    assert!(ok, "a corrupted stream is not an error: {out}{err}");
    assert_eq!(count(&out, "CRC failures"), 10);
    assert_eq!(count(&out, "resyncs"), 10);
    assert_eq!(count(&out, "sequence gaps"), 10);
    assert!(out.contains("(10 frames lost)"), "{out}");
    let b = read_csv(&std::fs::read_to_string(&back).unwrap()).unwrap();
    assert_eq!(b.len(), 4102 - 10);
    // Lost frames keep their place in time: the last sample is still at the end of the walk.
    let a = read_csv(&canonical_csv()).unwrap();
    assert!(
        (a.t_s[a.len() - 1] - b.t_s[b.len() - 1]).abs() < 0.002,
        "{} vs {}",
        a.t_s[a.len() - 1],
        b.t_s[b.len() - 1]
    );
}

#[test]
fn text_streams_need_a_rate() {
    let text = tmp("motioncal.txt");
    std::fs::write(
        &text,
        "Raw:0,0,8192,16,0,0,100,200,-300\r\nRaw:0,8192,0,0,16,0,100,200,-300\r\nUni:1,2,3\r\n",
    )
    .unwrap();
    let back = tmp("motioncal.csv");
    let (ok, _, err) = run([
        "decode",
        text.to_str().unwrap(),
        "--out",
        back.to_str().unwrap(),
    ]);
    assert!(!ok);
    assert!(err.contains("--rate"), "{err}");
    let (ok, out, err) = run([
        "decode",
        text.to_str().unwrap(),
        "--out",
        back.to_str().unwrap(),
        "--rate",
        "100",
    ]);
    assert!(ok, "{out}{err}");
    let b = read_csv(&std::fs::read_to_string(&back).unwrap()).unwrap();
    assert_eq!(b.len(), 2);
    assert_eq!(b.t_s, vec![0.0, 0.01]);
    assert!((b.acc.as_ref().unwrap()[0].z - 9.80665).abs() < 1e-9);
    assert!((b.gyr.as_ref().unwrap()[0].x - 1f64.to_radians()).abs() < 1e-9);
    assert!((b.mag.as_ref().unwrap()[1] - nalgebra::Vector3::new(10.0, 20.0, -30.0)).norm() < 1e-9);
}

#[test]
fn unreadable_or_unknown_input_is_an_error_with_a_sentence() {
    let out = tmp("never.csv");
    let (ok, _, err) = run([
        "decode",
        "/nonexistent/stream.bin",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        !ok && err.contains("cannot read") && err.contains("check the path"),
        "{err}"
    );
    let prose = tmp("prose.txt");
    std::fs::write(&prose, "This is not a stream.\nNor is this.\n").unwrap();
    let (ok, _, err) = run([
        "decode",
        prose.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("neither an imu-wire stream"), "{err}");
    let empty = tmp("empty.bin");
    std::fs::write(&empty, b"").unwrap();
    let (ok, _, err) = run([
        "decode",
        empty.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("empty"), "{err}");
    let (ok, _, err) = run([
        "encode",
        prose.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!ok && err.contains("cannot read the recording"), "{err}");
    let (ok, _, err) = run([
        "encode",
        PYSHOE,
        "--out",
        out.to_str().unwrap(),
        "--accel-range",
        "3",
    ]);
    assert!(!ok && err.contains("use 2, 4, 8 or 16"), "{err}");
}
