//! The 16 PyShoe Vicon trials of `tests/fixtures/pyshoe-vicon` (gzip-compressed CSV) and PyShoe's per-trial
//! optimised results (`trials.json`), for the cross-validation bench and the tests; and x-io's two closed
//! NGIMU loops (`tests/fixtures/xio-gait`), which the same bench and examples check beside them.

use imu_core::io::import::pyshoe::{self, PyShoeTrial};
use std::io::Read;

/// PyShoe's per-trial optimised result (`trials.json`, other fields not needed here): thresholds tuned on
/// that trial's own ground truth.
#[derive(Debug, Clone, serde::Deserialize)]
pub struct TrialInfo {
    pub trial: String,
    /// PyShoe's lowest ARMSE over its detectors and thresholds, m.
    pub best_error_m: f64,
}

/// One trial with its PyShoe result; `session` is the date prefix (yyyy-mm-dd).
pub struct Trial {
    pub info: TrialInfo,
    pub session: String,
    pub data: PyShoeTrial,
}

pub fn fixture_dir() -> String {
    format!(
        "{}/../../tests/fixtures/pyshoe-vicon",
        env!("CARGO_MANIFEST_DIR")
    )
}

/// Reads one gzip-compressed trial.
pub fn read_trial(name: &str) -> Result<PyShoeTrial, String> {
    let path = format!("{}/{name}.csv.gz", fixture_dir());
    let file = std::fs::File::open(&path).map_err(|e| format!("{path}: {e}"))?;
    let mut text = String::new();
    flate2::read::GzDecoder::new(file)
        .read_to_string(&mut text)
        .map_err(|e| format!("{path}: not a readable gzip CSV: {e}"))?;
    pyshoe::read(&text).map_err(|e| format!("{path}: {e}"))
}

/// Every trial listed in `trials.json`, in its order.
pub fn load_all() -> Result<Vec<Trial>, String> {
    let path = format!("{}/trials.json", fixture_dir());
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    let infos: Vec<TrialInfo> = serde_json::from_str(&text).map_err(|e| format!("{path}: {e}"))?;
    infos
        .into_iter()
        .map(|info| {
            let data = read_trial(&info.trial)?;
            let session = info.trial.get(..10).unwrap_or(&info.trial).to_string();
            Ok(Trial {
                info,
                session,
                data,
            })
        })
        .collect()
}

/// Still flags from the Vicon track itself (an independent count of the stances, not PyShoe's SHOE
/// labels): the shoe's speed over +-20 ms (central difference of `vicon_m`, m, at `t_s`, s) below
/// `max_speed_mps` (0.2 m/s: a swinging foot moves at 1-5 m/s). Vicon dropouts only add moving samples.
pub fn vicon_still(
    t_s: &[f64],
    vicon_m: &[nalgebra::Vector3<f64>],
    max_speed_mps: f64,
) -> Vec<bool> {
    let n = t_s.len().min(vicon_m.len());
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(4), (k + 4).min(n - 1));
            let dt = t_s[b] - t_s[a];
            dt > 0.0 && (vicon_m[b] - vicon_m[a]).norm() / dt < max_speed_mps
        })
        .collect()
}

/// x-io's closed-loop walk `name` (`short_walk.csv` or `long_walk.csv`), with x-io's published end-to-start
/// distance for it, m.
pub const XIO_LOOPS: [(&str, f64); 2] = [("short_walk.csv", 0.082), ("long_walk.csv", 0.421)];

/// Reads x-io's NGIMU walk `name` from `tests/fixtures/xio-gait`.
pub fn xio_walk(name: &str) -> Result<imu_core::Recording, String> {
    let path = format!(
        "{}/../../tests/fixtures/xio-gait/{name}",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).map_err(|e| format!("{path}: {e}"))?;
    Ok(imu_core::io::import::xio::read_ngimu(&text)
        .map_err(|e| format!("{path}: {e}"))?
        .recording)
}
