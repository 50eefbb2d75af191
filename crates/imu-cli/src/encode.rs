//! `imu-lab encode REC.csv --out stream.bin`: a recording CSV to imu-wire frames, as the board
//! would send them (config frame first and about once a second, one data frame per sample).

use clap::Args as ClapArgs;
use imu_core::io::recording_csv::read_csv;
use imu_wire::{AccelRange, Config, Encoder, GyroRange, MagResolution, SiSample, MAX_FRAME};
use std::path::PathBuf;

/// Encode a recording CSV (canonical columns, SI units) as an imu-wire byte stream.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// The recording CSV to encode (header t_s,acc_x,...; accelerometer and gyrometer required).
    pub input: PathBuf,
    /// Where to write the byte stream.
    #[arg(long)]
    pub out: PathBuf,
    /// Accelerometer full scale, g: 2, 4, 8 or 16 (values beyond it saturate, like the chip).
    #[arg(long, default_value_t = 2)]
    pub accel_range: u32,
    /// Gyroscope full scale, deg/s: 250, 500, 1000 or 2000.
    #[arg(long, default_value_t = 250)]
    pub gyro_range: u32,
    /// Magnetometer resolution, bits: 14 or 16.
    #[arg(long, default_value_t = 16)]
    pub mag_bits: u8,
}

fn accel_range(g: u32) -> Result<AccelRange, String> {
    match g {
        2 => Ok(AccelRange::G2),
        4 => Ok(AccelRange::G4),
        8 => Ok(AccelRange::G8),
        16 => Ok(AccelRange::G16),
        _ => Err(format!(
            "--accel-range {g} is not an MPU-9250 range: use 2, 4, 8 or 16 (g)"
        )),
    }
}

fn gyro_range(dps: u32) -> Result<GyroRange, String> {
    match dps {
        250 => Ok(GyroRange::Dps250),
        500 => Ok(GyroRange::Dps500),
        1000 => Ok(GyroRange::Dps1000),
        2000 => Ok(GyroRange::Dps2000),
        _ => Err(format!(
            "--gyro-range {dps} is not an MPU-9250 range: use 250, 500, 1000 or 2000 (deg/s)"
        )),
    }
}

/// What an encode did.
#[derive(Debug, Default, PartialEq, Eq)]
pub struct Summary {
    /// Data frames written.
    pub data_frames: usize,
    /// Config frames written.
    pub config_frames: usize,
    /// Accelerometer values clamped to the range.
    pub acc_saturated: usize,
    /// Gyroscope values clamped to the range.
    pub gyr_saturated: usize,
    /// Intervals longer than 65.535 ms, clamped.
    pub dt_saturated: usize,
}

/// Encodes the CSV text; returns the stream and a summary.
pub fn encode(text: &str, cfg_in: Config) -> Result<(Vec<u8>, Summary), String> {
    let rec = read_csv(text).map_err(|e| format!("cannot read the recording: {e}"))?;
    let acc = rec.acc.as_ref().ok_or(
        "the recording has no accelerometer columns (acc_x,acc_y,acc_z): a data frame needs them",
    )?;
    let gyr = rec.gyr.as_ref().ok_or(
        "the recording has no gyrometer columns (gyr_x,gyr_y,gyr_z): a data frame needs them",
    )?;
    let rate = rec.sample_rate_hz().unwrap_or(0.0);
    let cfg = Config {
        sample_rate_hz: rate.round().clamp(0.0, 65535.0) as u16,
        ..cfg_in
    };
    let every = (rate.round() as usize).max(1);
    let mut enc = Encoder::new();
    let mut out = Vec::with_capacity(rec.len() * 31 + 64);
    let mut frame = [0u8; MAX_FRAME];
    let mut s = Summary::default();
    let (acc_fs, gyr_fs) = (
        cfg.accel_range.full_scale_g() * imu_wire::si::STANDARD_GRAVITY,
        cfg.gyro_range.full_scale_dps() * imu_wire::si::RAD_PER_DEG,
    );
    let mut prev_us: i64 = 0;
    for i in 0..rec.len() {
        if i % every == 0 {
            let n = enc.config(&cfg, &mut frame).map_err(|e| e.to_string())?;
            out.extend_from_slice(&frame[..n]);
            s.config_frames += 1;
        }
        // dt from rounded absolute times, so the decoded times do not drift by the rounding.
        let t_us = (rec.t_s[i] * 1e6).round() as i64;
        let dt = (t_us - prev_us).max(0) as f64 * 1e-6;
        prev_us = t_us;
        let si = SiSample {
            dt_s: Some(dt),
            acc: acc[i].into(),
            gyr: gyr[i].into(),
            mag: rec.mag.as_ref().map(|m| m[i].into()),
            mag_fresh: rec.mag.is_some(),
            mag_overflow: false,
            temp_c: rec.temp_c.as_ref().map(|t| t[i]),
        };
        s.acc_saturated += si.acc.iter().filter(|v| v.abs() > acc_fs).count();
        s.gyr_saturated += si.gyr.iter().filter(|v| v.abs() > gyr_fs).count();
        let raw = cfg.from_si(&si);
        if raw.flags & imu_wire::sample::FLAG_DT_SATURATED != 0 {
            s.dt_saturated += 1;
        }
        let n = enc.data(&raw, &mut frame).map_err(|e| e.to_string())?;
        out.extend_from_slice(&frame[..n]);
        s.data_frames += 1;
    }
    Ok((out, s))
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<(), String> {
    let cfg = Config {
        accel_range: accel_range(args.accel_range)?,
        gyro_range: gyro_range(args.gyro_range)?,
        mag_resolution: MagResolution::from_bits(args.mag_bits).ok_or_else(|| {
            format!(
                "--mag-bits {} is not an AK8963 resolution: use 14 or 16",
                args.mag_bits
            )
        })?,
        ..Config::default()
    };
    let text = std::fs::read_to_string(&args.input).map_err(|e| {
        format!(
            "cannot read {}: {e}; check the path and that it is a text CSV",
            args.input.display()
        )
    })?;
    let (bytes, s) = encode(&text, cfg)?;
    std::fs::write(&args.out, &bytes).map_err(|e| {
        format!(
            "cannot write {}: {e}; check that the folder exists and is writable",
            args.out.display()
        )
    })?;
    println!(
        "wrote {} bytes to {}: {} data frames, {} config frames",
        bytes.len(),
        args.out.display(),
        s.data_frames,
        s.config_frames
    );
    if s.acc_saturated > 0 {
        println!("warning: {} accelerometer values beyond +-{} g were clamped: pass a larger --accel-range", s.acc_saturated, args.accel_range);
    }
    if s.gyr_saturated > 0 {
        println!("warning: {} gyrometer values beyond +-{} deg/s were clamped: pass a larger --gyro-range", s.gyr_saturated, args.gyro_range);
    }
    if s.dt_saturated > 0 {
        println!(
            "warning: {} sample intervals longer than 65.535 ms were clamped",
            s.dt_saturated
        );
    }
    Ok(())
}
