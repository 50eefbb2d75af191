//! `imu-lab decode` on streams where the board reports instead of streaming (built with imu-wire's
//! Encoder, as the firmware writes them): the exit code 3 and the sentence with each status and its
//! count; and the board's statuses on a normal decode.

mod common;

use imu_core::io::recording_csv::read_csv;
use imu_wire::{Config, Encoder, RawSample, Status, StatusCode, MAX_FRAME};
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    common::tmp("decode-status-cli", name)
}

/// `imu-lab decode IN --out OUT`: exit code, stdout, stderr.
fn decode(input: &Path, out: &Path) -> (i32, String, String) {
    let o = common::bin()
        .args([
            "decode",
            input.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    (
        o.status.code().expect("exited, not killed"),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

/// A stream builder over imu-wire's Encoder.
struct Stream {
    enc: Encoder,
    bytes: Vec<u8>,
}

impl Stream {
    fn new() -> Self {
        Self {
            enc: Encoder::new(),
            bytes: Vec::new(),
        }
    }
    fn status(&mut self, code: StatusCode, arg: u8, addr: u8, sensors: u8) -> &mut Self {
        let mut buf = [0u8; MAX_FRAME];
        let n = self
            .enc
            .status(&Status::new(code, arg, addr, sensors), &mut buf)
            .unwrap();
        self.bytes.extend_from_slice(&buf[..n]);
        self
    }
    fn config(&mut self, cfg: &Config) -> &mut Self {
        let mut buf = [0u8; MAX_FRAME];
        let n = self.enc.config(cfg, &mut buf).unwrap();
        self.bytes.extend_from_slice(&buf[..n]);
        self
    }
    fn data(&mut self, raw: &RawSample) -> &mut Self {
        let mut buf = [0u8; MAX_FRAME];
        let n = self.enc.data(raw, &mut buf).unwrap();
        self.bytes.extend_from_slice(&buf[..n]);
        self
    }
    fn write(&self, name: &str) -> PathBuf {
        let p = tmp(name);
        std::fs::write(&p, &self.bytes).unwrap();
        p
    }
}

#[test]
fn mpu_not_found_stream_exits_3_with_the_boards_sentence() {
    let mut s = Stream::new();
    for _ in 0..12 {
        s.status(StatusCode::MpuNotFound, 0, 0x68, 0);
    }
    let input = s.write("not-found.bin");
    let out = tmp("not-found.csv");
    let (code, stdout, err) = decode(&input, &out);
    assert_eq!(code, 3, "{stdout}{err}");
    assert!(
        err.starts_with(
            "imu-lab: the board reported a fault and sent no samples (12 status frames in 144 bytes). The board said:\n"
        ),
        "{err}"
    );
    assert!(
        err.contains(&format!(
            "  \"{}\" (12 times)\n",
            StatusCode::MpuNotFound.message()
        )),
        "{err}"
    );
    assert!(err.contains("Nothing was written."), "{err}");
    assert!(!err.contains("neither an imu-wire stream"), "{err}");
    assert!(!out.exists(), "no recording is written");
}

#[test]
fn each_distinct_status_is_listed_once_with_its_count_and_detail() {
    let mut s = Stream::new();
    // A board that first answered with an MPU-6500's WHO_AM_I, then not at all.
    for _ in 0..3 {
        s.status(StatusCode::MpuWrongId, 0x70, 0x68, 0);
    }
    for _ in 0..5 {
        s.status(StatusCode::MpuNotFound, 0, 0x68, 0);
    }
    s.status(StatusCode::MpuWrongId, 0x70, 0x68, 0);
    let input = s.write("mixed.bin");
    let (code, _, err) = decode(&input, &tmp("mixed.csv"));
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("(9 status frames in 108 bytes)"), "{err}");
    let wrong = format!(
        "  \"{} (id read 0x70 at address 0x68: an MPU-6500's id, a part without the AK8963).\" (4 times)",
        StatusCode::MpuWrongId.message().trim_end_matches('.')
    );
    let missing = format!("  \"{}\" (5 times)", StatusCode::MpuNotFound.message());
    let (a, b) = (err.find(&wrong), err.find(&missing));
    assert!(a.is_some() && b.is_some(), "{err}");
    assert!(a < b, "in order of first appearance: {err}");
    assert_eq!(err.matches("times)").count(), 2, "{err}");
}

#[test]
fn config_without_samples_exits_3_and_names_the_configuration() {
    let cfg = Config::default();
    let mut s = Stream::new();
    s.config(&cfg).config(&cfg);
    let input = s.write("config-only.bin");
    let (code, _, err) = decode(&input, &tmp("config-only.csv"));
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains("the board sent no samples and no status in 52 bytes, only its configuration, 2 config frames (firmware 0.1.0 (protocol 1): 333 Hz"),
        "{err}"
    );
    assert!(err.contains("press the board's reset button"), "{err}");
}

#[test]
fn non_fatal_status_only_is_not_called_a_fault() {
    let mut s = Stream::new();
    s.status(StatusCode::Ok, 0, 0x68, 7);
    let input = s.write("ok-only.bin");
    let (code, _, err) = decode(&input, &tmp("ok-only.csv"));
    assert_eq!(code, 3, "{err}");
    assert!(
        err.contains(
            "the board sent no samples, only its status reports (1 status frames in 12 bytes)"
        ),
        "{err}"
    );
    assert!(err.contains("(once)"), "{err}");
}

#[test]
fn a_normal_decode_prints_the_boards_statuses_with_counts() {
    let cfg = Config {
        sensors: imu_wire::config::SENSOR_MPU9250 | imu_wire::config::SENSOR_BMP280,
        ..Config::default()
    };
    let mut s = Stream::new();
    for block in 0..2 {
        s.config(&cfg)
            .status(StatusCode::MagNotFound, 0, 0x0C, cfg.sensors);
        for i in 0..50 {
            s.data(&RawSample {
                dt_us: 3000,
                acc: [0, 0, 16384],
                gyr: [131 * (block * 50 + i) as i16 / 10, 0, 0],
                flags: imu_wire::sample::FLAG_MAG_ABSENT,
                ..RawSample::default()
            });
        }
    }
    s.status(StatusCode::I2cError, 0, 0x68, cfg.sensors);
    let input = s.write("partial.bin");
    let out = tmp("partial.csv");
    let (code, stdout, err) = decode(&input, &out);
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(stdout.contains("100 samples written"), "{stdout}");
    assert!(
        stdout.contains(&format!(
            "board status: \"{}\" (2 times)",
            StatusCode::MagNotFound.message()
        )),
        "{stdout}"
    );
    assert!(
        stdout.contains(&format!(
            "board status: \"{} (address 0x68).\" (once)",
            StatusCode::I2cError.message().trim_end_matches('.')
        )),
        "{stdout}"
    );
    let rec = read_csv(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(rec.len(), 100);
    assert!((rec.t_s[99] - rec.t_s[0] - 99.0 * 0.003).abs() < 1e-9);
    let g = rec.gyr.as_ref().unwrap();
    // Sample 99: 131 * 99 / 10 = 1296 counts = 1296 / 131 deg/s.
    assert!(
        (g[99].x - (1296.0f64 / 131.0).to_radians()).abs() < 1e-9,
        "{}",
        g[99].x
    );
}

#[test]
fn help_documents_the_exit_codes() {
    let (ok, out, err) = common::run(["decode", "--help"]);
    assert!(ok, "{err}");
    assert!(
        out.contains("Exit codes: 0 samples written; 1 error"),
        "{out}"
    );
    assert!(out.contains("3 the board sent no samples"), "{out}");
}
