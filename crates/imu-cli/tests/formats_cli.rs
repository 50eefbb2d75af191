//! `imu-lab convert` and `imu-lab allan` end to end, on the fixtures and on synthetic noise.

mod common;

use common::{bin, fixture};
use imu_core::io::recording_csv::{read_csv, write_csv};
use imu_core::{Recording, Sample};
use nalgebra::Vector3;
use std::path::PathBuf;

fn tmp(name: &str) -> PathBuf {
    common::tmp("formats-cli", name)
}

#[test]
fn convert_xio_to_canonical_csv() {
    let out = tmp("straight.csv");
    let o = bin()
        .args(["convert"])
        .arg(fixture("xio-gait/straightLine_CalInertialAndMag.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("9963 samples"), "{stdout}");
    assert!(stdout.contains("256.0 Hz"), "{stdout}");
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(
        text.starts_with("# imported by imu-lab convert from straightLine_CalInertialAndMag.csv")
    );
    let rec = read_csv(&text).unwrap();
    assert_eq!(rec.len(), 9963);
    // 0.9711914 g on z in the first row, now m/s^2.
    assert!((rec.acc.as_ref().unwrap()[0].z - 0.9711914 * 9.80665).abs() < 1e-8);
}

#[test]
fn convert_pyshoe_and_imucal() {
    let out = tmp("pyshoe.csv");
    let o = bin()
        .arg("convert")
        .arg(fixture("pyshoe-vicon/2017-11-22-11-48-35.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert_eq!(
        read_csv(&std::fs::read_to_string(&out).unwrap())
            .unwrap()
            .len(),
        4102
    );
    let out = tmp("imucal.csv");
    let o = bin()
        .arg("convert")
        .arg(fixture("imucal/annotated_session.csv"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success());
    let text = std::fs::read_to_string(&out).unwrap();
    assert!(text.contains("# imucal annotated session: acc and gyr columns hold RAW COUNTS"));
    assert_eq!(read_csv(&text).unwrap().len(), 9414);
}

#[test]
fn convert_imu_tk_with_options_and_bad_input() {
    let input = tmp("board.txt");
    std::fs::write(&input, "0 0 0 6258\n10000 6258 0 0\n20000 0 6258 0\n").unwrap();
    let out = tmp("board.csv");
    // No sensor in the name: a sentence that says what to do.
    let o = bin()
        .arg("convert")
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--sensor acc|gyr|mag"), "{err}");
    let o = bin()
        .arg("convert")
        .arg(&input)
        .args(["--out"])
        .arg(&out)
        .args(["--sensor", "gyr", "--time-unit", "us", "--scale"])
        .arg((1.0 / 6258.0).to_string())
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rec = read_csv(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(rec.t_s, vec![0.0, 0.01, 0.02]);
    assert!((rec.gyr.as_ref().unwrap()[0].z - 1.0).abs() < 1e-9);
    // Garbage bytes.
    let junk = tmp("junk.bin");
    std::fs::write(&junk, [0u8, 159, 146, 150, 1, 2, 3]).unwrap();
    let o = bin()
        .arg("convert")
        .arg(&junk)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("imu-lab: "));
}

/// Standard normal numbers from xorshift64* and Box-Muller (the CLI crate has no rand dependency).
struct Gauss(u64);

impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let x = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d);
        ((x >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }
    fn next(&mut self) -> f64 {
        let (u1, u2) = (self.uniform(), self.uniform());
        (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
    }
}

#[test]
fn allan_recovers_datasheet_noise() {
    let rate: f64 = 100.0;
    let n = 40_000;
    let mut rng = Gauss(0x2545_f491_4f6c_dd1d);
    let acc = 300e-6 * 9.80665 * rate.sqrt();
    let gyr = 0.01f64.to_radians() * rate.sqrt();
    let mut rec = Recording::with_columns(true, true, false, false);
    for i in 0..n {
        let av = Vector3::new(acc * rng.next(), acc * rng.next(), 9.81 + acc * rng.next());
        let gv = Vector3::new(gyr * rng.next(), gyr * rng.next(), gyr * rng.next());
        rec.push(Sample {
            t_s: i as f64 / rate,
            acc: Some(av),
            gyr: Some(gv),
            mag: None,
            temp_c: None,
        })
        .unwrap();
    }
    let input = tmp("still.csv");
    std::fs::write(&input, write_csv(&rec)).unwrap();
    let o = bin().arg("allan").arg(&input).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    // Each axis row: the "x datasheet" ratio column is within 0.94-1.06.
    let ratios: Vec<f64> = out
        .lines()
        .filter(|l| l.trim_start().starts_with(['x', 'y', 'z']))
        .map(|l| l.split_whitespace().nth(3).unwrap().parse::<f64>().unwrap())
        .collect();
    assert_eq!(ratios.len(), 6, "{out}");
    for r in ratios {
        assert!((r - 1.0).abs() < 0.06, "ratio {r}\n{out}");
    }
    // A file that is too short: a sentence, non-zero exit.
    let short = tmp("short.csv");
    std::fs::write(&short, "t_s,gyr_x,gyr_y,gyr_z\n0,0,0,0\n0.01,0,0,0\n").unwrap();
    let o = bin().arg("allan").arg(&short).output().unwrap();
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("too few"));
}
