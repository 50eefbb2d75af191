//! How a track's heading wanders against its ground truth (issue 19): per stride, the direction of the
//! track's displacement from one footfall to the next against the truth's over the same samples, after
//! PyShoe's one-point alignment (`pyshoe_score`: the first 0.8 m sets the heading). A drift is the slope
//! of that error against time and against distance walked. Shared by `benches/position_cv.rs` and
//! `examples/heading_drift.rs`.

use imu_core::navigation::pyshoe_score::score_and_align;
use imu_core::navigation::track_metrics::align_least_squares;
use nalgebra::Vector3;

/// The heading error of one stride.
#[derive(Debug, Clone, Copy)]
pub struct StrideHeading {
    /// Time of the stride's end (the later footfall's middle), s.
    pub t_s: f64,
    /// Distance walked by the truth up to the stride's end, horizontal, m.
    pub walked_m: f64,
    /// Track stride direction minus truth stride direction after PyShoe's alignment, deg.
    pub error_deg: f64,
    /// The truth's heading turned since the first stride (signed, counter-clockwise in PyShoe's frame,
    /// unwrapped), deg.
    pub turned_deg: f64,
}

/// Heading figures of one track.
#[derive(Debug, Clone)]
pub struct HeadingReport {
    pub strides: Vec<StrideHeading>,
    /// PyShoe's alignment yaw minus the least-squares yaw, deg: how far off the first 0.8 m's heading is
    /// from the best overall rotation.
    pub at_align_deg: f64,
    /// Least-squares slope of the stride heading error over time, deg/min, and over distance, deg/100 m.
    pub drift_deg_per_min: f64,
    pub drift_deg_per_100m: f64,
    /// RMS of the stride heading errors, deg.
    pub rms_deg: f64,
    /// Slope of the stride heading error over the truth's heading turned, deg per 360 deg turned (a gyro
    /// scale error shows here, a bias over time).
    pub per_turn_deg: f64,
}

fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}

/// Slope of y over x by least squares (NaN with fewer than two distinct x).
pub fn slope(x: &[f64], y: &[f64]) -> f64 {
    let n = x.len().min(y.len()) as f64;
    if n < 2.0 {
        return f64::NAN;
    }
    let mx = x.iter().sum::<f64>() / n;
    let my = y.iter().sum::<f64>() / n;
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    if sxx <= 0.0 {
        f64::NAN
    } else {
        sxy / sxx
    }
}

/// Strides shorter than this (horizontal, truth) carry no usable direction, m.
pub const MIN_STRIDE_M: f64 = 0.3;

/// The heading report of `track_m` (right-handed, z up) against PyShoe's `vicon_m`, with the track's
/// footfalls (`Track::footfalls`) at times `t_s`.
pub fn heading_report(
    t_s: &[f64],
    track_m: &[Vector3<f64>],
    vicon_m: &[Vector3<f64>],
    footfalls: &[std::ops::Range<usize>],
) -> HeadingReport {
    let (s, aligned) = score_and_align(track_m, vicon_m);
    let est = imu_core::navigation::pyshoe_score::to_pyshoe_frame(track_m);
    let ls = align_least_squares(&est, vicon_m);
    let mids: Vec<usize> = footfalls
        .iter()
        .map(|r| (r.start + r.end) / 2)
        .filter(|&k| k < aligned.len().min(vicon_m.len()))
        .collect();
    let mut strides = Vec::new();
    let mut walked = 0.0;
    let mut last_dir: Option<f64> = None;
    let mut turned = 0.0;
    for w in mids.windows(2) {
        let (a, b) = (w[0], w[1]);
        let dv = (vicon_m[b] - vicon_m[a]).xy();
        let de = (aligned[b] - aligned[a]).xy();
        walked += dv.norm();
        if dv.norm() < MIN_STRIDE_M || de.norm() < MIN_STRIDE_M {
            continue;
        }
        let e = (dv.x * de.y - dv.y * de.x).atan2(dv.dot(&de)).to_degrees();
        let dir = dv.y.atan2(dv.x).to_degrees();
        if let Some(l) = last_dir {
            turned += wrap_deg(dir - l);
        }
        last_dir = Some(dir);
        strides.push(StrideHeading {
            t_s: t_s[b],
            walked_m: walked,
            error_deg: e,
            turned_deg: turned,
        });
    }
    let t: Vec<f64> = strides.iter().map(|s| s.t_s / 60.0).collect();
    let d: Vec<f64> = strides.iter().map(|s| s.walked_m / 100.0).collect();
    let e: Vec<f64> = strides.iter().map(|s| s.error_deg).collect();
    let turn: Vec<f64> = strides.iter().map(|s| s.turned_deg / 360.0).collect();
    let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len().max(1) as f64).sqrt();
    HeadingReport {
        at_align_deg: wrap_deg((s.yaw_rad - ls.yaw_rad).to_degrees()),
        drift_deg_per_min: slope(&t, &e),
        drift_deg_per_100m: slope(&d, &e),
        rms_deg: rms,
        per_turn_deg: slope(&turn, &e),
        strides,
    }
}

/// Lateral deviation of a walk from its best straight line (total least squares through the horizontal
/// track): RMS and max over the samples, m.
pub fn lateral_deviation(track_m: &[Vector3<f64>]) -> (f64, f64) {
    let n = track_m.len();
    if n < 2 {
        return (0.0, 0.0);
    }
    let c = track_m
        .iter()
        .map(|p| p.xy())
        .sum::<nalgebra::Vector2<f64>>()
        / n as f64;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for p in track_m {
        let d = p.xy() - c;
        sxx += d.x * d.x;
        sxy += d.x * d.y;
        syy += d.y * d.y;
    }
    // Principal direction of the 2 x 2 scatter.
    let ang = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let u = nalgebra::Vector2::new(ang.cos(), ang.sin());
    let dev: Vec<f64> = track_m
        .iter()
        .map(|p| {
            let d = p.xy() - c;
            d.x * u.y - d.y * u.x
        })
        .collect();
    let rms = (dev.iter().map(|x| x * x).sum::<f64>() / n as f64).sqrt();
    let max = dev.iter().map(|x| x.abs()).fold(0.0, f64::max);
    (rms, max)
}
