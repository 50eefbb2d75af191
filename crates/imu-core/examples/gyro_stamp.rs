//! The gyro sample convention on x-io's walks (issue 19): each walk tracked with the track defaults, the gyro
//! read as an interval mean (the filter's end-sample step, as before) and as a point sample (the trapezoid
//! between samples), and with what the file's format declares (`io::import::Format::gyro_stamp`). Per walk:
//! end point from the start, climb, and for the straight line the lateral deviation from its best straight line
//! (RMS and max), also with the magnetometer's heading updates.
//!
//! The convention was found on the NGIMU loops (short and long walk); the CalInertialAndMag walks (straight
//! line, stairs and corridor, spiral stairs) are the held-out check.
//!
//! `cargo run --release -p imu-core --example gyro_stamp` (`CONING=1`: with the two-sample coning term too;
//! `LAG=1`: also the accelerometer's and magnetometer's lag behind the gyro, `sensor_delay::estimate_lag` with the
//! gyro read as point samples)

#[path = "../benches/common/heading.rs"]
#[allow(dead_code)]
mod heading;
#[path = "../benches/common/pyshoe_trials.rs"]
#[allow(dead_code)]
mod trials;

use imu_core::calibration::sensor_delay::GyroStamp;
use imu_core::io::import::Format;
use imu_core::navigation::position::{track, TrackOptions};
use imu_core::Silent;

fn main() -> Result<(), String> {
    let walks: [(&str, Format); 5] = [
        ("short_walk.csv", Format::XioNgimu),
        ("long_walk.csv", Format::XioNgimu),
        (
            "straightLine_CalInertialAndMag.csv",
            Format::XioCalInertialAndMag,
        ),
        (
            "stairsAndCorridor_CalInertialAndMag.csv",
            Format::XioCalInertialAndMag,
        ),
        (
            "spiralStairs_CalInertialAndMag.csv",
            Format::XioCalInertialAndMag,
        ),
    ];
    println!("| walk | declared | gyro read as | magnetometer | end point m | climb m | lateral RMS m | lateral max m | distance m | heading updates |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for (name, format) in walks {
        let rec = match format {
            Format::XioNgimu => trials::xio_walk(name)?,
            _ => trials::xio_cal_walk(name)?,
        };
        if std::env::var("LAG").is_ok_and(|v| v == "1") {
            lags(name, &rec);
        }
        let mags: &[bool] = if rec.mag.is_some() {
            &[false, true]
        } else {
            &[false]
        };
        for stamp in [GyroStamp::IntervalMean, GyroStamp::Instant] {
            for &mag in mags {
                let o = TrackOptions {
                    gyro_stamp: Some(stamp),
                    magnetometer: Some(mag),
                    coning: std::env::var("CONING").is_ok_and(|v| v == "1"),
                    ..TrackOptions::default()
                };
                let t = track(&rec, None, &o, &mut Silent).map_err(|e| e.to_string())?;
                let (rms, max) = heading::lateral_deviation(&t.position_m);
                let straight = name.starts_with("straight");
                println!(
                    "| {name} | {:?} | {stamp:?} | {} | {:.3} | {:.3} | {} | {} | {:.2} | {} |",
                    format.gyro_stamp(),
                    if mag { "on" } else { "off" },
                    t.summary.end_to_start_m,
                    t.summary.climb_m,
                    if straight {
                        format!("{rms:.3}")
                    } else {
                        "-".into()
                    },
                    if straight {
                        format!("{max:.3}")
                    } else {
                        "-".into()
                    },
                    t.summary.distance_m,
                    t.summary.heading_updates,
                );
            }
        }
    }
    Ok(())
}

/// The lag of the accelerometer and of the magnetometer behind the gyro, ms (point-sampled gyro; the fit's
/// share of the stream's change explained beside it).
fn lags(name: &str, rec: &imu_core::Recording) {
    use imu_core::calibration::sensor_delay::{estimate_lag, DelayOptions};
    let o = DelayOptions {
        gyro_stamp: GyroStamp::Instant,
        min_explained: 0.0,
        ..DelayOptions::default()
    };
    let Some(gyr) = rec.gyr.as_deref() else {
        return;
    };
    for (label, v) in [("acc", rec.acc.as_deref()), ("mag", rec.mag.as_deref())] {
        let Some(v) = v else { continue };
        match estimate_lag(&rec.t_s, gyr, v, &o) {
            Ok(e) => println!(
                "{name}: {label} lags the gyro by {:.2} +- {:.2} ms ({:.0} % explained, {} samples; dt {:.2} ms)",
                1e3 * e.lag_s,
                1e3 * e.std_s,
                100.0 * e.explained,
                e.samples,
                1e3 * (rec.t_s[1] - rec.t_s[0])
            ),
            Err(e) => println!("{name}: {label}: {e}"),
        }
    }
}
