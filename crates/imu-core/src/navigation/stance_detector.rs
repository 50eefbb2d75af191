//! Stance (zero-velocity) detectors of Skog et al. 2010, "Zero-velocity detection: an algorithm
//! evaluation": the stance hypothesis optimal detector SHOE (a generalised likelihood ratio test), the
//! acceleration moving-variance detector and the angular-rate energy detector.
//!
//! Each computes a dimensionless test statistic T_k over a window of W samples centred on sample k, and
//! declares "still" where T_k < gamma. The noise figures sigma_a (m/s^2) and sigma_w (rad/s) normalise the
//! accelerometer and gyrometer terms, so one threshold scale serves the three detectors.
//!
//! Not in the thesis: it integrates through every still period (6.6.4), which is why it drifts.

use crate::navigation::adaptive_threshold::{self, AdaptiveThresholdOptions, ThresholdChoice};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Which test statistic decides "still".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Detector {
    /// SHOE: T = 1/W sum( |a - g mean(a)/|mean(a)||^2 / sigma_a^2 + |w|^2 / sigma_w^2 ).
    #[default]
    Shoe,
    /// Acceleration moving variance: T = 1/W sum |a - mean(a)|^2 / sigma_a^2.
    AccVariance,
    /// Angular-rate energy: T = 1/W sum |w|^2 / sigma_w^2.
    AngularRate,
}

impl Detector {
    pub fn as_str(self) -> &'static str {
        match self {
            Detector::Shoe => "shoe",
            Detector::AccVariance => "acc_variance",
            Detector::AngularRate => "angular_rate",
        }
    }

    /// A fixed threshold gamma of this detector, for the default noise figures and window: used by
    /// `detect_stance` and as the fallback of `detect_stance_adaptive` when a recording's statistic has no
    /// usable value (`track` chooses gamma from the recording: `adaptive_threshold.rs`). Historical: chosen
    /// on the PyShoe and x-io recordings of `tests/fixtures` by a sweep of gamma and the shortest still run
    /// (in-sample, hence replaced by the cross-validated adaptive choice): SHOE meets every target of `tests/position_real.rs` for gamma 4e4-5e4 with
    /// runs of 0.02-0.06 s, and the default sits in the middle of that region. Angular-rate energy meets
    /// them at 5e4. Acceleration moving variance (the weakest, as in Skog et al.) meets none with one
    /// setting; 300 is its best compromise.
    pub fn default_threshold(self) -> f64 {
        match self {
            Detector::Shoe => 4.5e4,
            Detector::AccVariance => 300.0,
            Detector::AngularRate => 5e4,
        }
    }
}

impl std::str::FromStr for Detector {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().replace('-', "_").as_str() {
            "shoe" => Ok(Detector::Shoe),
            "acc_variance" | "accvariance" | "amvd" | "variance" => Ok(Detector::AccVariance),
            "angular_rate" | "angularrate" | "ared" | "gyro" => Ok(Detector::AngularRate),
            other => Err(format!(
                "unknown detector '{other}': use 'shoe', 'acc-variance' or 'angular-rate'"
            )),
        }
    }
}

/// Detector settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StanceOptions {
    pub detector: Detector,
    /// gamma: still where T < gamma (dimensionless). `None`: the detector's default.
    pub threshold: Option<f64>,
    /// W, window length in samples (odd values centre the window).
    pub window: usize,
    /// sigma_a, accelerometer noise standard deviation used by the test, m/s^2.
    pub sigma_a_mps2: f64,
    /// sigma_w, gyrometer noise standard deviation used by the test, rad/s.
    pub sigma_w_rad_s: f64,
    /// g, gravity magnitude, m/s^2.
    pub g_mps2: f64,
    /// Still runs shorter than this are dropped as spurious (a foot is never still for less), s.
    pub min_still_s: f64,
    /// How gamma is chosen from the recording when `threshold` is `None` (`detect_stance_adaptive`).
    #[serde(default)]
    pub adaptive: AdaptiveThresholdOptions,
}

impl Default for StanceOptions {
    fn default() -> Self {
        StanceOptions {
            detector: Detector::Shoe,
            threshold: None,
            window: 5,
            sigma_a_mps2: 0.01,
            sigma_w_rad_s: 0.1_f64.to_radians(),
            g_mps2: crate::navigation::strapdown::G_MPS2,
            // A running foot is still for as little as 0.02-0.05 s in a stride; 0.02 s is the
            // leave-one-session-out choice over the PyShoe trials (0.02 or 0.04 s, `benches/position_cv.rs`).
            min_still_s: 0.02,
            adaptive: AdaptiveThresholdOptions::default(),
        }
    }
}

impl StanceOptions {
    /// The threshold in use.
    pub fn gamma(&self) -> f64 {
        self.threshold
            .unwrap_or_else(|| self.detector.default_threshold())
    }
}

/// The test statistic T_k at every sample (window centred, clipped at the ends).
pub fn test_statistic(
    acc_mps2: &[Vector3<f64>],
    gyr_rad_s: &[Vector3<f64>],
    opts: &StanceOptions,
) -> Vec<f64> {
    let n = acc_mps2.len().min(gyr_rad_s.len());
    let w = opts.window.max(1);
    let inv_a = 1.0 / (opts.sigma_a_mps2 * opts.sigma_a_mps2).max(f64::MIN_POSITIVE);
    let inv_w = 1.0 / (opts.sigma_w_rad_s * opts.sigma_w_rad_s).max(f64::MIN_POSITIVE);
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        let start = k.saturating_sub(w / 2);
        let end = (start + w).min(n);
        let start = end.saturating_sub(w);
        let len = (end - start) as f64;
        let acc = &acc_mps2[start..end];
        let gyr = &gyr_rad_s[start..end];
        let mean_a = acc.iter().sum::<Vector3<f64>>() / len;
        let t = match opts.detector {
            Detector::Shoe => {
                let norm = mean_a.norm();
                let g_dir = if norm > 0.0 {
                    mean_a * (opts.g_mps2 / norm)
                } else {
                    mean_a
                };
                acc.iter()
                    .zip(gyr)
                    .map(|(a, g)| (a - g_dir).norm_squared() * inv_a + g.norm_squared() * inv_w)
                    .sum::<f64>()
            }
            Detector::AccVariance => {
                acc.iter().map(|a| (a - mean_a).norm_squared()).sum::<f64>() * inv_a
            }
            Detector::AngularRate => gyr.iter().map(|g| g.norm_squared()).sum::<f64>() * inv_w,
        };
        out.push(t / len);
    }
    out
}

/// Still (zero-velocity) flags: T_k < gamma, with still runs shorter than `min_still_s` removed
/// (`rate_hz`, the sample rate, converts it to samples).
pub fn detect_stance(
    acc_mps2: &[Vector3<f64>],
    gyr_rad_s: &[Vector3<f64>],
    rate_hz: f64,
    opts: &StanceOptions,
) -> Vec<bool> {
    let gamma = opts.gamma();
    let mut still: Vec<bool> = test_statistic(acc_mps2, gyr_rad_s, opts)
        .into_iter()
        .map(|t| t < gamma)
        .collect();
    let min_len = (opts.min_still_s * rate_hz).round().max(1.0) as usize;
    drop_short_runs(&mut still, min_len);
    still
}

/// Still flags with the threshold chosen from the recording itself (`adaptive_threshold.rs`) unless
/// `opts.threshold` overrides it; times from `t_s` (s), so jittered timestamps are fine. Returns the flags
/// and the threshold used, with the reason.
pub fn detect_stance_adaptive(
    acc_mps2: &[Vector3<f64>],
    gyr_rad_s: &[Vector3<f64>],
    t_s: &[f64],
    opts: &StanceOptions,
) -> (Vec<bool>, ThresholdChoice) {
    let stat = test_statistic(acc_mps2, gyr_rad_s, opts);
    let choice = match opts.threshold {
        Some(g) => ThresholdChoice::overridden(g),
        None => adaptive_threshold::choose(&stat, t_s, &opts.adaptive).unwrap_or_else(|| {
            let g = opts.detector.default_threshold();
            ThresholdChoice {
                gamma: g,
                source: adaptive_threshold::ThresholdSource::Adaptive,
                floor: None,
                reason: format!(
                    "threshold {g:.3e}: the detector's fixed default (the recording's times or statistic had no usable value)"
                ),
            }
        }),
    };
    let mut still: Vec<bool> = stat.iter().map(|&t| t < choice.gamma).collect();
    let dt = median_dt(t_s);
    let min_len = if dt > 0.0 {
        (opts.min_still_s / dt).round().max(1.0) as usize
    } else {
        1
    };
    drop_short_runs(&mut still, min_len);
    (still, choice)
}

/// Median sample interval of `t_s`, s (0 when there is none).
fn median_dt(t_s: &[f64]) -> f64 {
    let mut d: Vec<f64> = t_s
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| d.is_finite() && *d > 0.0)
        .collect();
    if d.is_empty() {
        return 0.0;
    }
    let m = d.len() / 2;
    *d.select_nth_unstable_by(m, f64::total_cmp).1
}

/// Number of stance onsets (a still run starting after a moving sample; a recording that starts still
/// counts its first stance too).
pub fn stance_onsets(flags: &[bool]) -> usize {
    still_runs(flags).len()
}

/// Clears every run of `true` shorter than `min_len`.
pub fn drop_short_runs(flags: &mut [bool], min_len: usize) {
    let mut i = 0;
    while i < flags.len() {
        if flags[i] {
            let start = i;
            while i < flags.len() && flags[i] {
                i += 1;
            }
            if i - start < min_len {
                flags[start..i].iter_mut().for_each(|f| *f = false);
            }
        } else {
            i += 1;
        }
    }
}

/// The still runs as index ranges.
pub fn still_runs(flags: &[bool]) -> Vec<std::ops::Range<usize>> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < flags.len() {
        if flags[i] {
            let s = i;
            while i < flags.len() && flags[i] {
                i += 1;
            }
            out.push(s..i);
        } else {
            i += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Still, then a swing with rotation and acceleration, then still again: every detector finds the
    /// two still periods and not the swing. The swing is a pendulum, as a foot's is: the rate (up to
    /// 3 rad/s, 170 deg/s) peaks where the acceleration crosses zero.
    #[test]
    fn detects_still_and_moving() {
        let dt = 0.005;
        let mut acc = Vec::new();
        let mut gyr = Vec::new();
        for k in 0..600 {
            let t = k as f64 * dt;
            let moving = (1.0..2.0).contains(&t);
            let wob = if moving {
                (t * 20.0).sin() * 3.0
            } else {
                1e-3 * ((k * 7919 % 13) as f64 - 6.0)
            };
            acc.push(Vector3::new(
                wob,
                0.5 * wob,
                crate::navigation::strapdown::G_MPS2 + 0.3 * wob,
            ));
            let rate = if moving {
                3.0 * (t * 20.0).cos()
            } else {
                0.02 * wob
            };
            gyr.push(Vector3::new(0.0, rate, 0.0));
        }
        for det in [Detector::Shoe, Detector::AccVariance, Detector::AngularRate] {
            // The fixed default thresholds were chosen with 0.04 s still runs (the weak acceleration
            // variance lets 0.02 s runs through in the swing).
            let opts = StanceOptions {
                detector: det,
                min_still_s: 0.04,
                ..Default::default()
            };
            let z = detect_stance(&acc, &gyr, 200.0, &opts);
            let still_ok = z[..190].iter().filter(|&&s| s).count();
            let moving_wrong = z[210..390].iter().filter(|&&s| s).count();
            assert!(
                still_ok >= 185,
                "{det:?}: {still_ok} of 190 still samples found"
            );
            assert!(
                moving_wrong <= 10,
                "{det:?}: {moving_wrong} moving samples called still"
            );
            assert!(z[420..].iter().all(|&s| s), "{det:?}: final still period");
        }
        // The adaptive threshold (SHOE, all defaults) finds the same two still periods, from jittered times.
        let t: Vec<f64> = (0..acc.len())
            .map(|k| k as f64 * dt + 0.001 * ((k * 31 % 5) as f64 - 2.0) / 2.0)
            .collect();
        let (z, c) = detect_stance_adaptive(&acc, &gyr, &t, &StanceOptions::default());
        assert_eq!(
            c.source,
            adaptive_threshold::ThresholdSource::Adaptive,
            "{}",
            c.reason
        );
        assert!(
            z[..190].iter().filter(|&&s| s).count() >= 185,
            "{}",
            c.reason
        );
        assert!(
            z[210..390].iter().filter(|&&s| s).count() <= 10,
            "{}",
            c.reason
        );
        assert!(z[420..].iter().all(|&s| s), "{}", c.reason);
        assert_eq!(stance_onsets(&z), 2);
        let (_, o) = detect_stance_adaptive(
            &acc,
            &gyr,
            &t,
            &StanceOptions {
                threshold: Some(123.0),
                ..Default::default()
            },
        );
        assert_eq!(
            (o.gamma, o.source),
            (123.0, adaptive_threshold::ThresholdSource::Override)
        );
    }

    #[test]
    fn short_runs_are_dropped() {
        let mut f = vec![true, false, true, true, false, true, true, true];
        drop_short_runs(&mut f, 3);
        assert_eq!(f, vec![false, false, false, false, false, true, true, true]);
        assert_eq!(still_runs(&f), vec![5..8]);
        assert_eq!("ared".parse::<Detector>(), Ok(Detector::AngularRate));
        assert!("bogus".parse::<Detector>().is_err());
    }
}
