//! How the board was moved, chosen from the recording: foot-mounted gait or pushed by hand on a table (not in
//! the thesis, whose position experiment 6.6.4 is hand-moved only; added so that a walk file is not tracked
//! with the table settings).
//!
//! A foot is still once per stride, so the SHOE statistic T (`stance_detector::test_statistic`) rises and
//! falls with the stride period, 0.6-1.8 s for walking and running. A hand pushing a board stops for a second
//! or more between moves of 1.5 s or more, so its period is above 2.5 s (`simulation::stop_and_go`: move
//! 1.5 s + 1 s/m, hold 1 s). The rule: autocorrelate log10(max(T, 1)) over lags `min_period_s`-`max_period_s`;
//! a peak of at least `min_peak` there is a gait.

use super::stance_detector::{test_statistic, StanceOptions};
use crate::io::recording::Recording;
use serde::{Deserialize, Serialize};

/// Shortest stride period looked for, s.
pub const MIN_PERIOD_S: f64 = 0.6;
/// Longest stride period looked for, s.
pub const MAX_PERIOD_S: f64 = 1.8;
/// Autocorrelation (-1..1) of log10 T at the stride period above which the recording is a gait.
pub const MIN_PEAK: f64 = 0.3;

/// How the board was moved.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MotionMode {
    /// Mounted on a shoe, walking or running.
    Foot,
    /// Pushed by hand on a table, with stops.
    HandHeld,
}

/// The mode chosen and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModeChoice {
    pub mode: MotionMode,
    /// Period of the strongest autocorrelation peak within the stride range, s (`None`: too short a recording).
    pub period_s: Option<f64>,
    /// Its autocorrelation (-1..1).
    pub peak: f64,
    /// One sentence for the user.
    pub reason: String,
}

/// Chooses the mode of `rec` (needs accelerometer and gyrometer; `None` without them or when empty).
pub fn choose_mode(rec: &Recording) -> Option<ModeChoice> {
    let (acc, gyr) = (rec.acc().ok()?, rec.gyr().ok()?);
    let dt = rec.median_dt_s()?;
    if !(dt.is_finite() && dt > 0.0) {
        return None;
    }
    let opts = StanceOptions::default();
    let x: Vec<f64> = test_statistic(acc, gyr, &opts)
        .into_iter()
        .map(|t| {
            if t.is_finite() {
                t.max(1.0).log10()
            } else {
                0.0
            }
        })
        .collect();
    let n = x.len();
    let lo = (MIN_PERIOD_S / dt).round().max(1.0) as usize;
    let hi = (MAX_PERIOD_S / dt).round() as usize;
    let hand = |period_s: Option<f64>, peak: f64, why: String| ModeChoice {
        mode: MotionMode::HandHeld,
        period_s,
        peak,
        reason: why,
    };
    if n < 2 * hi + 1 {
        return Some(hand(
            None,
            0.0,
            format!(
                "moved by hand on a table: the recording ({:.1} s) is too short to show a stride",
                n as f64 * dt
            ),
        ));
    }
    let mean = x.iter().sum::<f64>() / n as f64;
    let d: Vec<f64> = x.iter().map(|v| v - mean).collect();
    let var = d.iter().map(|v| v * v).sum::<f64>();
    if var <= 1e-12 * n as f64 {
        return Some(hand(
            None,
            0.0,
            "moved by hand on a table: the detector statistic is flat (no strides)".into(),
        ));
    }
    // Normalised autocorrelation at each lag in the stride range (a stride spans at most a few hundred lags).
    let (mut best_lag, mut best) = (lo, f64::NEG_INFINITY);
    for lag in lo..=hi {
        let r = d[..n - lag]
            .iter()
            .zip(&d[lag..])
            .map(|(a, b)| a * b)
            .sum::<f64>()
            / var;
        if r > best {
            best = r;
            best_lag = lag;
        }
    }
    let period = best_lag as f64 * dt;
    if best >= MIN_PEAK {
        Some(ModeChoice {
            mode: MotionMode::Foot,
            period_s: Some(period),
            peak: best,
            reason: format!(
                "foot-mounted: the detector statistic repeats every {period:.2} s (autocorrelation {best:.2} >= {MIN_PEAK}), a stride"
            ),
        })
    } else {
        Some(hand(
            Some(period),
            best,
            format!(
                "moved by hand on a table: no stride between {MIN_PERIOD_S} and {MAX_PERIOD_S} s in the detector statistic (best autocorrelation {best:.2} < {MIN_PEAK})"
            ),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::io::import::import_any;
    use crate::simulation::{simulate, Noise, Scenario, SimConfig};
    use std::io::Read;

    fn fixture(rel: &str) -> Recording {
        let path = format!("{}/../../tests/fixtures/{rel}", env!("CARGO_MANIFEST_DIR"));
        let raw = std::fs::read(&path).unwrap();
        let bytes = if rel.ends_with(".gz") {
            let mut out = Vec::new();
            flate2::read::GzDecoder::new(&raw[..])
                .read_to_end(&mut out)
                .unwrap();
            out
        } else {
            raw
        };
        import_any(rel, &bytes).unwrap().recording
    }

    #[test]
    fn walks_are_foot_mounted() {
        for rel in [
            "xio-gait/short_walk.csv",
            "pyshoe-vicon/2017-11-22-11-22-03.csv.gz",
        ] {
            let c = choose_mode(&fixture(rel)).unwrap();
            assert_eq!(c.mode, MotionMode::Foot, "{rel}: {c:?}");
            let p = c.period_s.unwrap();
            // A walking stride lasts about 1-1.4 s.
            assert!((0.8..1.6).contains(&p), "{rel}: {p}");
            assert!(c.reason.starts_with("foot-mounted"), "{}", c.reason);
        }
    }

    #[test]
    fn a_hand_moved_stop_and_go_is_hand_held() {
        for noise in [Noise::None, Noise::Datasheet] {
            let rec = simulate(&SimConfig {
                scenario: Scenario::StopAndGo {
                    distance_m: 0.5,
                    legs: 6,
                },
                noise,
                ..SimConfig::default()
            })
            .unwrap()
            .recording;
            let c = choose_mode(&rec).unwrap();
            assert_eq!(c.mode, MotionMode::HandHeld, "{c:?}");
            assert!(c.peak < MIN_PEAK, "{c:?}");
            assert!(c.reason.starts_with("moved by hand"), "{}", c.reason);
        }
        assert_eq!(choose_mode(&Recording::default()), None);
    }
}
