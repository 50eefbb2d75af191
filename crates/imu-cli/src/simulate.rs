//! `imu-lab simulate`: a synthetic recording (thesis 6.2-6.3) written as imu-lab's recording CSV, and
//! optionally its truth (orientation, true signals, distortions, noise) as JSON. The CSV's `# source:` line
//! names the simulated board (`io::provenance::simulated_board`), whose gyro samples are the thesis's Eq. 6.1
//! interval means, so `imu-lab track` reads them so.

use clap::Args as ClapArgs;
use imu_core::io::provenance::simulated_board;
use imu_core::io::recording_csv::write_csv;
use imu_core::simulation::{simulate, Noise, RotationMode, Scenario, SimConfig};
use std::path::PathBuf;

/// Simulate a recording with known truth.
#[derive(ClapArgs, Debug)]
pub struct Args {
    /// tumble, static-poses[:N], rotations, thesis631, thesis632 or thesis633 (the thesis presets carry
    /// the thesis's distortions and 20 dB SNR; the others are undistorted and noise-free unless told).
    #[arg(long)]
    pub scenario: String,
    /// Seed of the motion and the noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// White Gaussian noise at this SNR, dB.
    #[arg(long, conflicts_with = "noise")]
    pub snr_db: Option<f64>,
    /// `datasheet` (MPU-9250 / AK8963 levels) or `none`.
    #[arg(long)]
    pub noise: Option<String>,
    /// Apply the thesis's distortions (6.3.1-6.3.3) to a non-thesis scenario.
    #[arg(long)]
    pub thesis_distortions: bool,
    /// Sample rate, Hz.
    #[arg(long)]
    pub rate_hz: Option<f64>,
    /// Duration, s (tumble, rotations, thesis631/632).
    #[arg(long)]
    pub duration_s: Option<f64>,
    /// Rotate by the thesis's small-angle matrices (Eq. 3.21) instead of exactly.
    #[arg(long)]
    pub small_angle: bool,
    /// Output recording CSV.
    #[arg(long)]
    pub out: PathBuf,
    /// Output truth JSON.
    #[arg(long)]
    pub truth: Option<PathBuf>,
}

pub fn run(a: Args) -> Result<(), String> {
    let scenario = Scenario::from_name(&a.scenario).map_err(|e| e.to_string())?;
    let mut c = SimConfig::preset(scenario, a.seed);
    if let Some(db) = a.snr_db {
        c.noise = Noise::SnrDb(db);
    }
    match a.noise.as_deref() {
        None => {}
        Some("datasheet") => c.noise = Noise::Datasheet,
        Some("none") => c.noise = Noise::None,
        Some(other) => {
            return Err(format!(
                "unknown noise '{other}': use --noise datasheet, --noise none or --snr-db X"
            ))
        }
    }
    if a.thesis_distortions {
        c.distortions = imu_core::simulation::Distortions::thesis();
    }
    if let Some(r) = a.rate_hz {
        c.rate_hz = r;
    }
    if let Some(d) = a.duration_s {
        c.duration_s = d;
    }
    if a.small_angle {
        c.rotation = RotationMode::SmallAngle;
    }
    let sim = simulate(&c).map_err(|e| e.to_string())?;
    let csv = format!(
        "# imu-lab recording (docs/recording-format.md), by imu-lab simulate --scenario {} --seed {}\n# source: {}\n{}",
        a.scenario.replace('\n', " "),
        a.seed,
        simulated_board(&c.distortions),
        write_csv(&sim.recording)
    );
    std::fs::write(&a.out, csv).map_err(|e| format!("cannot write {}: {e}", a.out.display()))?;
    if let Some(p) = &a.truth {
        let json = serde_json::to_string(&sim.truth)
            .map_err(|e| format!("cannot encode the truth: {e}"))?;
        std::fs::write(p, json).map_err(|e| format!("cannot write {}: {e}", p.display()))?;
    }
    let [sa, sg, sm] = sim.truth.noise_std;
    println!(
        "{} samples at {} Hz ({:?}); noise per axis: acc {sa:.4} m/s^2, gyr {sg:.5} rad/s, mag {sm:.3} uT -> {}",
        sim.recording.len(),
        c.rate_hz,
        c.scenario,
        a.out.display()
    );
    Ok(())
}
