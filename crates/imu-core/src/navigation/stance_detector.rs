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
    /// Moving gaps shorter than this between two still runs are flagged still too (the filter then
    /// applies zero-velocity updates through them), s; 0: off. A foot rolling from heel to toe lifts T
    /// above gamma for 0.02-0.25 s within one stance (a swing lasts at least `MIN_SWING_S`). Counting
    /// stances joins such runs whatever this is (`stance_periods`). Not in the thesis (no stance
    /// detection there).
    #[serde(default = "default_min_gap_s")]
    pub min_gap_s: f64,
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
            min_gap_s: default_min_gap_s(),
            adaptive: AdaptiveThresholdOptions::default(),
        }
    }
}

/// The shortest swing of a foot, s: at walking and running paces the swing takes 35-60 % of a 0.7-1.3 s
/// stride, 0.3 s or more. Still runs closer than this belong to one stance (`stance_periods`,
/// `footfalls`): on the 14 PyShoe walks, out of sample, the footfalls so counted are within 10 % of
/// PyShoe's labels joined the same way on 12 and of the Vicon foot-speed stances on 12
/// (`benches/position_cv.rs`); on x-io's loops the gaps between still runs are either under 0.22 s or
/// over 0.81 s.
pub const MIN_SWING_S: f64 = 0.3;

/// The default `min_gap_s` (also for options serialised before it existed): 0, off, the
/// leave-one-session-out choice over the PyShoe trials among 0, 0.1, 0.2 and 0.3 s
/// (`benches/position_cv.rs`): zero-velocity updates through the foot's roll did not lower the error.
pub fn default_min_gap_s() -> f64 {
    0.0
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
    if opts.min_gap_s > 0.0 && rate_hz > 0.0 {
        let t: Vec<f64> = (0..still.len()).map(|k| k as f64 / rate_hz).collect();
        merge_short_gaps(&mut still, &t, opts.min_gap_s);
    }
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
    let d = detect_stances(acc_mps2, gyr_rad_s, t_s, opts);
    (d.still, d.threshold)
}

/// What the detector found in a recording (`detect_stances`).
#[derive(Debug, Clone)]
pub struct StanceDetection {
    /// Still flags, one per sample: where the filter applies zero-velocity updates (runs shorter than
    /// `min_still_s` dropped, gaps under `min_gap_s` filled).
    pub still: Vec<bool>,
    /// The stances, one per footfall, as index ranges (`footfalls`).
    pub stances: Vec<std::ops::Range<usize>>,
    /// The threshold used and why.
    pub threshold: ThresholdChoice,
}

/// `detect_stance_adaptive` with the stances counted too.
pub fn detect_stances(
    acc_mps2: &[Vector3<f64>],
    gyr_rad_s: &[Vector3<f64>],
    t_s: &[f64],
    opts: &StanceOptions,
) -> StanceDetection {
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
    let stances = footfalls(&still, t_s);
    drop_short_runs(&mut still, min_len);
    merge_short_gaps(&mut still, t_s, opts.min_gap_s);
    StanceDetection {
        still,
        stances,
        threshold: choice,
    }
}

/// The footfalls in still flags taken straight from T < gamma: their runs joined across moving gaps
/// shorter than a swing (`stance_periods`, `MIN_SWING_S`), however short each run is. T is a statistic
/// over a window of W samples, so even one sample below gamma means W samples of a still foot, and a
/// slow walker's stance can show only as runs of 0.015-0.04 s while the foot rolls from heel to toe
/// (PyShoe's 2018-02-22, about 19 footfalls at a 1.4 s stride: counting after dropping the runs under
/// a `min_still_s` of 0.04 s found 15). The filter still skips runs under `min_still_s`: alone, a run
/// that short is as likely a dip in a swing; keeping every short run inside a stance for the filter
/// was tried and took the hand-carried 2018-02-09 trials from 1.8x to 6.0x PyShoe's error out of
/// sample (`benches/position_cv.rs`).
pub fn footfalls(raw_still: &[bool], t_s: &[f64]) -> Vec<std::ops::Range<usize>> {
    stance_periods(raw_still, t_s, MIN_SWING_S)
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

/// Fills every moving gap between two still runs that lasts less than `min_gap_s` (from the last still
/// sample before it to the first after it, in seconds of `t_s`), so that one stance split by a brief
/// rise of the statistic (the foot rolling) counts and is updated as one. Runs at the ends are not
/// extended. Run it after `drop_short_runs`, so that a lone flicker in a swing is not joined to a stance.
pub fn merge_short_gaps(flags: &mut [bool], t_s: &[f64], min_gap_s: f64) {
    let n = flags.len().min(t_s.len());
    if min_gap_s <= 0.0 || n == 0 {
        return;
    }
    let runs = still_runs(&flags[..n]);
    for w in runs.windows(2) {
        let (last, next) = (w[0].end - 1, w[1].start);
        let gap = t_s[next] - t_s[last];
        // A NaN or decreasing time leaves the gap as it is.
        if (0.0..min_gap_s).contains(&gap) {
            flags[w[0].end..next].iter_mut().for_each(|f| *f = true);
        }
    }
}

/// The stances: still runs joined across moving gaps shorter than `min_swing_s` (s of `t_s`; normally
/// `MIN_SWING_S`), as index ranges from the first still sample to the last. A foot's stance shows as
/// several still runs when T rises above gamma while the foot rolls; a swing never lasts that little.
pub fn stance_periods(
    flags: &[bool],
    t_s: &[f64],
    min_swing_s: f64,
) -> Vec<std::ops::Range<usize>> {
    let mut f = flags.to_vec();
    merge_short_gaps(&mut f, t_s, min_swing_s);
    still_runs(&f)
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

    /// A synthetic gait at 200 Hz with jittered times: 6 strides of 1.1 s, each stance 0.3 s long but
    /// split in three still runs by two 0.05 s and 0.1 s rises of the statistic (the foot rolling), each
    /// swing 0.8 s. 18 still runs, 6 stances; joining across 0.3 s recovers them, start and end exact.
    #[test]
    fn stances_join_runs_split_by_a_rolling_foot() {
        let dt = 0.005;
        let n = 6 * 220;
        let t: Vec<f64> = (0..n)
            .map(|k| k as f64 * dt + 0.0015 * (((k * 7919) % 5) as f64 / 4.0 - 0.5))
            .collect();
        // Within each 220-sample stride: still 0-19, moving 20-29 (0.05 s), still 30-39, moving 40-59
        // (0.1 s), still 60-79, then the swing 80-219 (0.7 s moving).
        let still_at = |k: usize| {
            let p = k % 220;
            p < 20 || (30..40).contains(&p) || (60..80).contains(&p)
        };
        let flags: Vec<bool> = (0..n).map(still_at).collect();
        assert_eq!(stance_onsets(&flags), 18);
        let periods = stance_periods(&flags, &t, MIN_SWING_S);
        assert_eq!(periods.len(), 6);
        for (i, p) in periods.iter().enumerate() {
            assert_eq!(*p, 220 * i..220 * i + 80, "stance {i}");
        }
        // Only the gaps shorter than the limit are filled: at 0.08 s the 0.05 s gap goes, the 0.1 s stays.
        let mut f = flags.clone();
        merge_short_gaps(&mut f, &t, 0.08);
        assert_eq!(stance_onsets(&f), 12);
        assert!(f[25] && !f[50] && !f[100]);
        // 0 is off; a NaN time leaves its gap; runs at the ends are not extended.
        let mut g = flags.clone();
        merge_short_gaps(&mut g, &t, 0.0);
        assert_eq!(g, flags);
        let mut t_nan = t.clone();
        t_nan[30] = f64::NAN;
        let mut h = flags.clone();
        merge_short_gaps(&mut h, &t_nan, MIN_SWING_S);
        assert!(
            !h[25] && h[50],
            "the NaN-timed gap stays, the next is filled"
        );
        let mut e = vec![false, false, true, true, false, true, false, false];
        merge_short_gaps(&mut e, &[0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7], 0.25);
        assert_eq!(e, vec![false, false, true, true, true, true, false, false]);
        // The 0.7 s swing is never bridged, whatever the limit up to it.
        assert_eq!(stance_periods(&flags, &t, 0.69).len(), 6);
        assert_eq!(stance_periods(&flags, &t, 0.72).len(), 1);
    }

    /// A slow walker's stance seen only in glimpses: 200 Hz, still 1 s, then 4 strides of a 1 s swing and
    /// a 0.18 s stance in which the foot rolls (still 6 samples, moving 6, three times over), a last
    /// swing, then still 1 s. With W = 5 each glimpse leaves 2 samples below gamma, short of `min_still_s` (0.04 s, 8
    /// samples): the filter's flags keep only the two long still periods, while `footfalls` counts
    /// every stance once, each inside its stance, none in a swing.
    #[test]
    fn footfalls_count_a_stance_of_short_glimpses() {
        let dt = 0.005;
        let g = crate::navigation::strapdown::G_MPS2;
        let (mut moving, mut stance_at) = (Vec::new(), Vec::new());
        moving.extend(std::iter::repeat_n(false, 200));
        for _ in 0..4 {
            moving.extend(std::iter::repeat_n(true, 200));
            stance_at.push(moving.len());
            for _ in 0..3 {
                moving.extend(std::iter::repeat_n(false, 6));
                moving.extend(std::iter::repeat_n(true, 6));
            }
        }
        moving.extend(std::iter::repeat_n(true, 200));
        moving.extend(std::iter::repeat_n(false, 200));
        let n = moving.len();
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let acc: Vec<Vector3<f64>> = (0..n)
            .map(|k| Vector3::new(if moving[k] { 4.0 } else { 0.0 }, 0.0, g))
            .collect();
        let gyr: Vec<Vector3<f64>> = (0..n)
            .map(|k| Vector3::new(0.0, if moving[k] { 2.0 } else { 1e-4 }, 0.0))
            .collect();
        let opts = StanceOptions {
            threshold: Some(1e3),
            min_still_s: 0.04,
            ..Default::default()
        };
        let d = detect_stances(&acc, &gyr, &t, &opts);
        assert_eq!(still_runs(&d.still), vec![0..198, n - 198..n]);
        assert_eq!(d.stances.len(), 6, "{:?}", d.stances);
        assert_eq!(d.stances[0], 0..198);
        for (i, &s) in stance_at.iter().enumerate() {
            let f = &d.stances[i + 1];
            assert!(
                f.start >= s && f.end <= s + 36,
                "stance {i} at {s}: footfall {f:?}"
            );
        }
        assert_eq!(d.stances[5], n - 198..n);
        assert_eq!(
            detect_stance_adaptive(&acc, &gyr, &t, &opts).0,
            d.still,
            "the same flags as detect_stance_adaptive"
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
