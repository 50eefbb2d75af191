//! A sweep of a fixed threshold gamma and the shortest still run over the real recordings of
//! `tests/fixtures` (in-sample: how the old fixed defaults were chosen; the defaults are now the adaptive
//! threshold picked by leave-one-session-out cross-validation, `benches/position_cv.rs`), printing, for
//! each setting, the figures `tests/position_real.rs` asserts (x-io loop end points, PyShoe ARMSE, x-io
//! stairs climb, straightness).
//!
//! `cargo run --release -p imu-core --example detector_sweep -- [--detector shoe|acc-variance|angular-rate]
//!  [--min-still 0.02,0.04,...] [gamma ...]` (run from the repository root).

use imu_core::io::import::{pyshoe, xio};
use imu_core::navigation::position::{track, TrackOptions};
use imu_core::navigation::stance_detector::Detector;
use imu_core::navigation::track_metrics::{
    align_least_squares, armse, climb, end_to_start, straightness,
};
use imu_core::{Recording, Silent};
use nalgebra::Vector3;

fn read(p: &str) -> Result<String, String> {
    let path = format!("tests/fixtures/{p}");
    std::fs::read_to_string(&path)
        .map_err(|e| format!("cannot read {path}: {e} (run from the repository root)"))
}

fn list(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|x| x.trim().parse::<f64>().map_err(|e| format!("'{x}': {e}")))
        .collect()
}

fn main() -> Result<(), String> {
    let mut detector = Detector::Shoe;
    let mut min_still = vec![0.02, 0.04, 0.06];
    let mut gammas = Vec::new();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--detector" => detector = args.next().ok_or("--detector needs a name")?.parse()?,
            "--min-still" => min_still = list(&args.next().ok_or("--min-still needs seconds")?)?,
            g => gammas.extend(list(g)?),
        }
    }
    if gammas.is_empty() {
        gammas = vec![2e4, 3e4, 4e4, 4.5e4, 5e4, 7e4, 1e5];
    }
    let ngimu = |p: &str| -> Result<Recording, String> {
        Ok(xio::read_ngimu(&read(p)?)
            .map_err(|e| e.to_string())?
            .recording)
    };
    let cal_inertial = |p: &str| -> Result<Recording, String> {
        Ok(xio::read_cal_inertial_and_mag(&read(p)?)
            .map_err(|e| e.to_string())?
            .recording)
    };
    let short = ngimu("xio-gait/short_walk.csv")?;
    let long = ngimu("xio-gait/long_walk.csv")?;
    let stairs = cal_inertial("xio-gait/stairsAndCorridor_CalInertialAndMag.csv")?;
    let line = cal_inertial("xio-gait/straightLine_CalInertialAndMag.csv")?;
    let trial =
        pyshoe::read(&read("pyshoe-vicon/2017-11-22-11-48-35.csv")?).map_err(|e| e.to_string())?;
    println!("detector {}", detector.as_str());
    println!("| gamma | min still s | x-io short end m (0.082) | x-io long end m (0.421) | PyShoe ARMSE m (0.029) | stairs climb m (3) | straightness % | all met |");
    println!("|---|---|---|---|---|---|---|---|");
    for &gamma in &gammas {
        for &ms in &min_still {
            let o = TrackOptions {
                detector,
                threshold: Some(gamma),
                min_still_s: ms,
                ..TrackOptions::default()
            };
            let run = |r: &Recording| track(r, None, &o, &mut Silent).map_err(|e| e.to_string());
            let (s, l) = (
                end_to_start(&run(&short)?.position_m),
                end_to_start(&run(&long)?.position_m),
            );
            // PyShoe's ground truth is in its reflected (y -> -y) frame: see tests/position_real.rs.
            let est: Vec<Vector3<f64>> = run(&trial.recording)?
                .position_m
                .iter()
                .map(|v| Vector3::new(v.x, -v.y, v.z))
                .collect();
            let aligned = align_least_squares(&est, &trial.vicon_m).apply_all(&est);
            let ps = armse(&aligned, &trial.vicon_m, 2);
            let c = climb(&run(&stairs)?.position_m);
            let st = straightness(&run(&line)?.position_m).unwrap_or(f64::NAN);
            let ok = s <= 0.082 && l <= 0.421 && ps <= 0.029 && (c - 3.0).abs() < 0.3 && st < 0.05;
            println!(
                "| {gamma:.1e} | {ms:.3} | {s:.3} | {l:.3} | {ps:.4} | {c:.2} | {:.2} | {} |",
                100.0 * st,
                if ok { "yes" } else { "no" }
            );
        }
    }
    Ok(())
}
