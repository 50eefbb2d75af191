//! The 16 PyShoe Vicon trials of `tests/fixtures/pyshoe-vicon` (gzip-compressed CSV) and PyShoe's per-trial
//! optimised results (`trials.json`), for the cross-validation bench and the tests.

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
