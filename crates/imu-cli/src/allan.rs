//! `imu-lab allan REC`: Allan deviation of a still recording, with the white-noise density (VRW, ARW), bias
//! instability and rate random walk per axis, beside the MPU-9250 datasheet figures.

use clap::Args as ClapArgs;
use imu_core::io::import::import_any;
use imu_core::noise::allan::{analyze, SensorNoise};
use std::path::PathBuf;

/// Allan deviation and noise figures of a still recording (any format `convert` reads).
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// A recording of the board lying still (a few minutes or more).
    pub input: PathBuf,
    /// Also print the Allan deviation curve (tau, adev per axis).
    #[arg(long)]
    pub curve: bool,
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4e}")).unwrap_or_else(|| "-".into())
}

fn table(s: &SensorNoise, si_unit: &str, curve: bool) {
    println!(
        "{} (white density: the -1/2 slope at tau = 1 s; datasheet {} {})",
        s.sensor, s.datasheet, s.unit
    );
    println!(
        "  axis  white [{si_unit}/sqrt(Hz)]  white [{}]  x datasheet  bias instability [{si_unit}]  at tau [s]  rate random walk [{si_unit}*sqrt(Hz)]",
        s.unit
    );
    for (k, axis) in ["x", "y", "z"].iter().enumerate() {
        let f = &s.axes[k];
        let ds = s.white_datasheet_units[k];
        // A minimum at the longest tau is only an upper bound: the record is too short to reach the floor.
        let bound = if f.bias_is_upper_bound { "<=" } else { "" };
        println!(
            "  {axis}     {:>22}  {:>14}  {:>11}  {:>27}  {:>10}  {:>34}",
            opt(f.white),
            ds.map(|x| format!("{x:.4}")).unwrap_or_else(|| "-".into()),
            ds.map(|x| format!("{:.2}", x / s.datasheet))
                .unwrap_or_else(|| "-".into()),
            format!("{bound}{}", opt(f.bias_instability)),
            f.bias_tau_s
                .map(|t| format!("{t:.2}"))
                .unwrap_or_else(|| "-".into()),
            opt(f.rate_random_walk),
        );
    }
    if s.axes.iter().any(|f| f.bias_is_upper_bound) {
        println!(
            "  (<= : the curve has not reached its floor; record longer for the bias instability)"
        );
    }
    if curve {
        println!("  tau [s]      adev x       adev y       adev z   [{si_unit}]");
        for (i, p) in s.axes[0].curve.iter().enumerate() {
            println!(
                "  {:<10.4} {:.4e}  {:.4e}  {:.4e}",
                p.tau_s, p.adev, s.axes[1].curve[i].adev, s.axes[2].curve[i].adev
            );
        }
    }
}

pub fn run(args: Args) -> Result<(), String> {
    let bytes = std::fs::read(&args.input)
        .map_err(|e| format!("cannot read {}: {e}", args.input.display()))?;
    let imported = import_any(&args.input.to_string_lossy(), &bytes).map_err(|e| e.to_string())?;
    let report = analyze(&imported.recording).map_err(|e| e.to_string())?;
    println!(
        "{}: {} samples at {:.2} Hz, {:.1} s",
        args.input.display(),
        imported.recording.len(),
        report.rate_hz,
        report.duration_s
    );
    if let Some(a) = &report.accelerometer {
        table(a, "m/s^2", args.curve);
    }
    if let Some(g) = &report.gyrometer {
        table(g, "rad/s", args.curve);
    }
    Ok(())
}
