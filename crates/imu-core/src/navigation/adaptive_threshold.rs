//! The stance detector's threshold gamma chosen from the recording itself (not in the thesis, which has no
//! stance detection; after the adaptive-threshold idea of Wahlstrom, Skog et al. 2019 and the gait-aware
//! detectors reviewed by Wahlstrom & Skog 2020).
//!
//! A foot is still once per stride; how still depends on the gait (walking: the test statistic T of SHOE
//! drops to the sensor noise, 1e2-1e3; running: it bottoms out at 1e4-1e5) and not on how the sensor is
//! mounted (SHOE compares the specific force with its own window mean direction). So gamma follows the
//! recording's stance floor: in every window of `window_s` (about one stride) take the lowest T, take the
//! `quantile` of those minima over the recording (the level the foot gets below in nearly every stride),
//! and set gamma `margin_decades` above it in log10. Only windows with a stride in them count
//! (`motion_decades`): a wait before or after a walk would otherwise set the floor at the noise of a
//! foot at rest and miss every stance of the walk. Windows are in seconds of `t_s`, so timestamp jitter
//! and the sample rate do not move them. `quantile`, `margin_decades` and `window_s` were chosen by
//! leave-one-session-out cross-validation over the 16 PyShoe Vicon trials (`benches/position_cv.rs`).

use serde::{Deserialize, Serialize};

/// How gamma is chosen when no threshold is given.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveThresholdOptions {
    /// Window of the running minimum, s (about one stride).
    pub window_s: f64,
    /// Quantile of the per-window minima (0-1) that sets the stance floor.
    pub quantile: f64,
    /// gamma = floor x 10^margin_decades (log10 decades above the floor).
    pub margin_decades: f64,
    /// A window has a stride in it when its highest T is within this many decades of the recording's
    /// strongest motion (the 99th percentile of the window maxima); only those windows set the floor.
    /// 0: every window. A swing lifts SHOE's T 3-5 decades above a still foot; on the 14 PyShoe walks the
    /// windows wholly inside a labelled stance peak 2.8 or more decades below that percentile, the windows
    /// of the walk (5th percentile) 1.7 or fewer (`examples/stance_diagnostics.rs -- motion`).
    #[serde(default = "default_motion_decades")]
    pub motion_decades: f64,
    /// Bounds on gamma (dimensionless), so that a recording without strides cannot run away.
    pub min_gamma: f64,
    pub max_gamma: f64,
}

impl Default for AdaptiveThresholdOptions {
    /// The leave-one-session-out choice (see the module doc and `benches/position_cv.rs`).
    fn default() -> Self {
        AdaptiveThresholdOptions {
            window_s: 2.0,
            quantile: 0.75,
            margin_decades: 0.75,
            motion_decades: default_motion_decades(),
            min_gamma: 1e3,
            max_gamma: 1e7,
        }
    }
}

/// The default `motion_decades` (also for options serialised before it existed): 2.
pub fn default_motion_decades() -> f64 {
    2.0
}

/// Where the threshold in use came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ThresholdSource {
    /// Given by the user (an override).
    Override,
    /// Chosen from the recording's own detector statistic.
    Adaptive,
    /// Fixed by the mounting mode (`TrackOptions::mode_threshold`: a board moved by hand on a table).
    Mode,
}

/// The threshold a recording used, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ThresholdChoice {
    /// gamma (dimensionless): still where T < gamma.
    pub gamma: f64,
    pub source: ThresholdSource,
    /// The stance floor the adaptive rule found (the quantile of the per-window minima of T); `None` for an
    /// override.
    pub floor: Option<f64>,
    /// Why, as one sentence for the user.
    pub reason: String,
}

impl ThresholdChoice {
    /// A user-given threshold.
    pub fn overridden(gamma: f64) -> Self {
        ThresholdChoice {
            gamma,
            source: ThresholdSource::Override,
            floor: None,
            reason: format!("threshold {gamma:.3e} given by the user (override)"),
        }
    }

    /// The hand-on-a-table mode's fixed threshold (`TrackOptions::hand_held`).
    pub fn of_mode(gamma: f64) -> Self {
        ThresholdChoice {
            gamma,
            source: ThresholdSource::Mode,
            floor: None,
            reason: format!(
                "threshold {gamma:.3e}: the fixed threshold of the hand-on-a-table mode (a board on a table is truly still between pushes); give one to override it"
            ),
        }
    }
}

/// Running minimum of `x` over a centred window of `half` samples either side (monotone deque, O(n)).
pub fn running_min(x: &[f64], half: usize) -> Vec<f64> {
    let n = x.len();
    let mut out = vec![0.0; n];
    let mut dq: std::collections::VecDeque<usize> = std::collections::VecDeque::new();
    let mut next = 0;
    for (k, o) in out.iter_mut().enumerate() {
        let hi = (k + half + 1).min(n);
        while next < hi {
            while dq.back().is_some_and(|&b| x[b] >= x[next]) {
                dq.pop_back();
            }
            dq.push_back(next);
            next += 1;
        }
        let lo = k.saturating_sub(half);
        while dq.front().is_some_and(|&f| f < lo) {
            dq.pop_front();
        }
        *o = dq.front().map_or(f64::INFINITY, |&f| x[f]);
    }
    out
}

/// Running maximum of `x` over a centred window of `half` samples either side (`running_min` of -x).
pub fn running_max(x: &[f64], half: usize) -> Vec<f64> {
    let neg: Vec<f64> = x.iter().map(|v| -v).collect();
    running_min(&neg, half).into_iter().map(|v| -v).collect()
}

/// The recording's strongest motion: the 99th percentile of the finite window peaks of T
/// (`running_max`); `None` when none is finite.
pub fn strongest_motion(peaks: &[f64]) -> Option<f64> {
    let mut p: Vec<f64> = peaks.iter().cloned().filter(|v| v.is_finite()).collect();
    if p.is_empty() {
        return None;
    }
    let i = ((p.len() - 1) as f64 * 0.99).round() as usize;
    Some(*p.select_nth_unstable_by(i, f64::total_cmp).1)
}

/// The finite window minima (`mins`) of the windows that hold a stride: their peak (`peaks`) within
/// `motion_decades` of the strongest motion. `None` when there is no such window.
fn stride_window_minima(mins: &[f64], peaks: &[f64], motion_decades: f64) -> Option<Vec<f64>> {
    let level = strongest_motion(peaks)? * 10f64.powf(-motion_decades);
    let moving: Vec<f64> = mins
        .iter()
        .zip(peaks)
        .filter(|(m, pk)| m.is_finite() && **pk >= level)
        .map(|(m, _)| *m)
        .collect();
    (!moving.is_empty()).then_some(moving)
}

/// Chooses gamma from the detector statistic `stat` (T_k at every sample) of a recording sampled at
/// `t_s` (s). Returns `None` when the statistic has no finite value.
pub fn choose(
    stat: &[f64],
    t_s: &[f64],
    opts: &AdaptiveThresholdOptions,
) -> Option<ThresholdChoice> {
    let n = stat.len().min(t_s.len());
    if n == 0 {
        return None;
    }
    // Samples per window from the median interval of t_s (robust to jitter and gaps).
    let mut dts: Vec<f64> = t_s[..n]
        .windows(2)
        .map(|w| w[1] - w[0])
        .filter(|d| d.is_finite() && *d > 0.0)
        .collect();
    let dt = if dts.is_empty() {
        return None;
    } else {
        let m = dts.len() / 2;
        *dts.select_nth_unstable_by(m, f64::total_cmp).1
    };
    let half = ((0.5 * opts.window_s / dt).round() as usize).max(1);
    let mins = running_min(&stat[..n], half);
    let all: Vec<f64> = mins.iter().cloned().filter(|v| v.is_finite()).collect();
    if all.is_empty() {
        return None;
    }
    let moving = if opts.motion_decades > 0.0 {
        stride_window_minima(&mins, &running_max(&stat[..n], half), opts.motion_decades)
    } else {
        None
    };
    let (mut finite, windows) = match moving {
        Some(m) if m.len() < all.len() => {
            let w = format!(
                "the {:.1} s windows that hold a stride ({:.0}% of its windows; the rest are still throughout, their peak more than {:.1} decades below the recording's strongest motion)",
                opts.window_s,
                100.0 * m.len() as f64 / all.len() as f64,
                opts.motion_decades
            );
            (m, w)
        }
        _ => (
            all,
            format!("its {:.1} s windows (a stride or two)", opts.window_s),
        ),
    };
    let q = opts.quantile.clamp(0.0, 1.0);
    let idx = ((finite.len() - 1) as f64 * q).round() as usize;
    let floor = *finite.select_nth_unstable_by(idx, f64::total_cmp).1;
    let raw = floor.max(f64::MIN_POSITIVE) * 10f64.powf(opts.margin_decades);
    let gamma = raw.clamp(opts.min_gamma, opts.max_gamma);
    let bound = if raw < opts.min_gamma {
        format!(", raised to the lower bound {:.1e}", opts.min_gamma)
    } else if raw > opts.max_gamma {
        format!(", lowered to the upper bound {:.1e}", opts.max_gamma)
    } else {
        String::new()
    };
    let reason = format!(
        "threshold {gamma:.3e} chosen from this recording: in {:.0}% of {windows}, the detector statistic \
         falls below {floor:.3e} at least once (the stance floor), and the threshold sits {:.2} decade above \
         that floor{bound}",
        100.0 * q,
        opts.margin_decades
    );
    Some(ThresholdChoice {
        gamma,
        source: ThresholdSource::Adaptive,
        floor: Some(floor),
        reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn running_min_matches_brute_force() {
        let x: Vec<f64> = (0..200).map(|k| ((k * 7919) % 101) as f64).collect();
        for half in [1, 3, 10, 250] {
            let got = running_min(&x, half);
            for (k, g) in got.iter().enumerate() {
                let lo = k.saturating_sub(half);
                let hi = (k + half + 1).min(x.len());
                let want = x[lo..hi].iter().cloned().fold(f64::INFINITY, f64::min);
                assert_eq!(*g, want, "k {k}, half {half}");
            }
        }
    }

    /// A synthetic gait at 200 Hz with jittered timestamps: a stance floor of `floor` once per 1.1 s
    /// stride, the swing at 1e7, over 20 s; with `wait_s` of a still foot (T at 30) before and after.
    fn gait(floor: f64, wait_s: f64) -> (Vec<f64>, Vec<f64>) {
        let mut t = Vec::new();
        let mut stat = Vec::new();
        let n = ((20.0 + 2.0 * wait_s) / 0.005) as usize;
        for k in 0..n {
            let jitter = 0.002 * (((k * 7919) % 7) as f64 / 6.0 - 0.5);
            let ts = k as f64 * 0.005 + jitter;
            t.push(ts);
            let walk = ts - wait_s;
            let phase = (walk / 1.1).fract();
            stat.push(if !(0.0..20.0).contains(&walk) {
                30.0 * (1.0 + 0.5 * ((k * 31 % 11) as f64 / 10.0))
            } else if phase < 0.3 {
                floor * (1.0 + phase)
            } else {
                1e7
            });
        }
        (t, stat)
    }

    /// A wait of 60 s before and after a 20 s walk (six still windows for every one of the walk) leaves
    /// the floor where the walk puts it; counting every window, it falls to the still foot's noise.
    #[test]
    fn a_wait_does_not_move_the_floor() {
        let opts = AdaptiveThresholdOptions {
            min_gamma: 1.0,
            ..Default::default()
        };
        for floor in [1e2, 1e4] {
            let (t, stat) = gait(floor, 0.0);
            let walk = choose(&stat, &t, &opts).unwrap();
            let (tw, sw) = gait(floor, 60.0);
            let waited = choose(&sw, &tw, &opts).unwrap();
            assert!(
                (waited.gamma / walk.gamma - 1.0).abs() < 0.05,
                "{floor}: {} against {}; {}",
                waited.gamma,
                walk.gamma,
                waited.reason
            );
            assert!(
                waited.reason.contains("that hold a stride"),
                "{}",
                waited.reason
            );
            let all = choose(
                &sw,
                &tw,
                &AdaptiveThresholdOptions {
                    motion_decades: 0.0,
                    ..opts
                },
            )
            .unwrap();
            assert!(
                all.floor.unwrap() < 50.0,
                "every window: floor {:?}",
                all.floor
            );
        }
    }

    /// The synthetic gait alone: gamma follows the floor, one margin above it.
    #[test]
    fn threshold_follows_the_stance_floor() {
        for floor in [1e2, 1e4] {
            let (t, stat) = gait(floor, 0.0);
            let opts = AdaptiveThresholdOptions {
                min_gamma: 1.0,
                ..Default::default()
            };
            let c = choose(&stat, &t, &opts).unwrap();
            let f = c.floor.unwrap();
            assert!(f >= floor && f < 1.35 * floor, "floor {f} for {floor}");
            assert!((c.gamma / f - 10f64.powf(opts.margin_decades)).abs() < 1e-9);
            assert_eq!(c.source, ThresholdSource::Adaptive);
            assert!(c.reason.contains("stance floor"), "{}", c.reason);
        }
        // Bounds and degenerate input.
        let c = choose(
            &[1e9; 10],
            &(0..10).map(|k| k as f64).collect::<Vec<_>>(),
            &Default::default(),
        );
        assert_eq!(
            c.unwrap().gamma,
            AdaptiveThresholdOptions::default().max_gamma
        );
        assert!(choose(&[], &[], &Default::default()).is_none());
        assert!(choose(&[1.0, 2.0], &[0.0, 0.0], &Default::default()).is_none());
        assert_eq!(
            ThresholdChoice::overridden(5.0).source,
            ThresholdSource::Override
        );
    }
}
