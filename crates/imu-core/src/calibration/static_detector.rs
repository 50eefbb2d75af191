//! Static-pose detector: finds the intervals where the board is held still, for the accelerometer (5.1.1:
//! E[a_m,i] over a few thousand samples per pose) and the gyro bias.
//!
//! As imu_tk: the variance of the accelerometer (and the gyrometer when present) over a sliding window is
//! compared with an adaptive threshold k * (noise level), the noise level being the windowed variance over an
//! initial interval at rest, or, when no initial rest is declared, a low percentile of the windowed variance over
//! the recording. Runs shorter than a minimum duration are dropped; the edges (half a window) are trimmed so the
//! means see no motion; neighbouring intervals with the same orientation are merged.

use nalgebra::Vector3;

/// Detector settings. Durations in s.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticOptions {
    /// Sliding-window length, s.
    pub window_s: f64,
    /// Duration of the initial rest that gives the noise level, s; `None`: a low percentile of the whole record.
    pub init_s: Option<f64>,
    /// Threshold multiplier k: still when the windowed variance < k * noise level.
    pub k: f64,
    /// Shortest accepted interval after trimming, s.
    pub min_duration_s: f64,
    /// Neighbouring intervals closer than this (s) whose mean accelerations differ by less than
    /// `merge_angle_deg` are merged into one pose.
    pub merge_gap_s: f64,
    /// Largest angle between two mean accelerations still counted as the same pose, degrees.
    pub merge_angle_deg: f64,
}

impl Default for StaticOptions {
    fn default() -> Self {
        StaticOptions {
            window_s: 0.5,
            init_s: None,
            k: 6.0,
            min_duration_s: 1.0,
            merge_gap_s: 1.0,
            merge_angle_deg: 3.0,
        }
    }
}

/// One still interval: samples `start..end` and their means.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticInterval {
    /// First sample index.
    pub start: usize,
    /// One past the last sample index.
    pub end: usize,
    /// Mean accelerometer reading over the interval (the recording's unit, m/s^2).
    pub mean_acc: Vector3<f64>,
    /// Mean gyrometer reading (rad/s), when the gyrometer is present: its bias at rest.
    pub mean_gyr: Option<Vector3<f64>>,
}

impl StaticInterval {
    /// Number of samples averaged.
    pub fn len(&self) -> usize {
        self.end - self.start
    }

    pub fn is_empty(&self) -> bool {
        self.end <= self.start
    }
}

/// Windowed total variance (sum over the three axes) centred on each sample, computed with running sums.
fn moving_variance(v: &[Vector3<f64>], half: usize) -> Vec<f64> {
    let n = v.len();
    let mut s = vec![Vector3::zeros(); n + 1];
    let mut s2 = vec![Vector3::zeros(); n + 1];
    // Centre the data on its mean first so the running sums keep their precision.
    let mean = v.iter().fold(Vector3::zeros(), |a, x| a + x) / n.max(1) as f64;
    for i in 0..n {
        let x = v[i] - mean;
        s[i + 1] = s[i] + x;
        s2[i + 1] = s2[i] + x.component_mul(&x);
    }
    (0..n)
        .map(|i| {
            let a = i.saturating_sub(half);
            let b = (i + half + 1).min(n);
            let m = (b - a) as f64;
            let mu = (s[b] - s[a]) / m;
            let var = (s2[b] - s2[a]) / m - mu.component_mul(&mu);
            var.iter().map(|x| x.max(0.0)).sum()
        })
        .collect()
}

fn noise_level(var: &[f64], t_s: &[f64], init_s: Option<f64>) -> f64 {
    if let Some(d) = init_s {
        let t0 = t_s[0];
        let init: Vec<f64> = var
            .iter()
            .zip(t_s)
            .filter(|(_, t)| **t - t0 <= d)
            .map(|(v, _)| *v)
            .collect();
        if !init.is_empty() {
            return init.iter().sum::<f64>() / init.len() as f64;
        }
    }
    let mut sorted: Vec<f64> = var.iter().copied().filter(|v| v.is_finite()).collect();
    if sorted.is_empty() {
        return 0.0;
    }
    sorted.sort_by(|a, b| a.total_cmp(b));
    sorted[sorted.len() / 10]
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    let na = a.norm();
    let nb = b.norm();
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    (a.dot(b) / (na * nb)).clamp(-1.0, 1.0).acos().to_degrees()
}

fn mean_of(v: &[Vector3<f64>]) -> Vector3<f64> {
    v.iter().fold(Vector3::zeros(), |a, x| a + x) / v.len() as f64
}

/// Finds the still intervals. `t_s`, `acc` (and `gyr`) must have the same length; samples that are not finite
/// are never still. Returns the intervals in time order (empty when nothing is still or the input is too short).
pub fn detect_static(
    t_s: &[f64],
    acc: &[Vector3<f64>],
    gyr: Option<&[Vector3<f64>]>,
    opts: &StaticOptions,
) -> Vec<StaticInterval> {
    let n = acc.len();
    if n < 3 || t_s.len() != n || gyr.is_some_and(|g| g.len() != n) {
        return Vec::new();
    }
    let duration = t_s[n - 1] - t_s[0];
    if !duration.is_finite() || duration <= 0.0 {
        return Vec::new();
    }
    let dt = duration / (n - 1) as f64;
    let half = ((opts.window_s / dt / 2.0).round() as usize).max(1);
    let finite = |v: &Vector3<f64>| v.iter().all(|x| x.is_finite());
    let ok: Vec<bool> = (0..n)
        .map(|i| finite(&acc[i]) && gyr.is_none_or(|g| finite(&g[i])))
        .collect();
    // Replace non-finite samples by zero for the running sums; they are excluded by `ok` anyway.
    let clean = |v: &[Vector3<f64>]| -> Vec<Vector3<f64>> {
        v.iter()
            .map(|x| if finite(x) { *x } else { Vector3::zeros() })
            .collect()
    };
    let acc_c = clean(acc);
    let va = moving_variance(&acc_c, half);
    let ta = opts.k * noise_level(&va, t_s, opts.init_s);
    let gyr_c = gyr.map(clean);
    let vg = gyr_c.as_ref().map(|g| moving_variance(g, half));
    let tg = vg
        .as_ref()
        .map(|v| opts.k * noise_level(v, t_s, opts.init_s));
    // A window touching a non-finite sample is not still.
    let mut bad_near = vec![false; n];
    for i in (0..n).filter(|&i| !ok[i]) {
        for b in bad_near
            .iter_mut()
            .take((i + half + 1).min(n))
            .skip(i.saturating_sub(half))
        {
            *b = true;
        }
    }
    let still: Vec<bool> = (0..n)
        .map(|i| {
            !bad_near[i]
                && va[i] <= ta
                && match (&vg, tg) {
                    (Some(v), Some(t)) => v[i] <= t,
                    _ => true,
                }
        })
        .collect();
    let min_len = ((opts.min_duration_s / dt).ceil() as usize).max(2);
    let mut out: Vec<StaticInterval> = Vec::new();
    let mut i = 0;
    while i < n {
        if !still[i] {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < n && still[j] {
            j += 1;
        }
        // Trim half a window at each end (not at the ends of the record) so no motion leaks into the means.
        let a = if i == 0 { 0 } else { i + half };
        let b = if j == n { n } else { j.saturating_sub(half) };
        if b > a && b - a >= min_len {
            out.push(StaticInterval {
                start: a,
                end: b,
                mean_acc: mean_of(&acc[a..b]),
                mean_gyr: gyr.map(|g| mean_of(&g[a..b])),
            });
        }
        i = j;
    }
    // Merge neighbours that are the same pose interrupted by a short disturbance.
    let mut merged: Vec<StaticInterval> = Vec::new();
    for iv in out {
        if let Some(last) = merged.last_mut() {
            let gap = t_s[iv.start] - t_s[last.end - 1];
            if gap <= opts.merge_gap_s
                && angle_deg(&last.mean_acc, &iv.mean_acc) <= opts.merge_angle_deg
            {
                let (n1, n2) = (last.len() as f64, iv.len() as f64);
                last.mean_acc = (last.mean_acc * n1 + iv.mean_acc * n2) / (n1 + n2);
                last.mean_gyr = match (last.mean_gyr, iv.mean_gyr) {
                    (Some(a), Some(b)) => Some((a * n1 + b * n2) / (n1 + n2)),
                    _ => None,
                };
                last.end = iv.end;
                continue;
            }
        }
        merged.push(iv);
    }
    merged
}

/// Number of distinct orientations among the intervals: mean accelerations more than `min_angle_deg` apart.
pub fn distinct_poses(intervals: &[StaticInterval], min_angle_deg: f64) -> usize {
    let mut reps: Vec<Vector3<f64>> = Vec::new();
    for iv in intervals {
        if reps
            .iter()
            .all(|r| angle_deg(r, &iv.mean_acc) > min_angle_deg)
        {
            reps.push(iv.mean_acc);
        }
    }
    reps.len()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};

    /// Still at `poses[k]` for `hold_s`, then a 1 s smooth swing to the next pose; 100 Hz; noise std `sigma`.
    fn steps(
        poses: &[Vector3<f64>],
        hold_s: f64,
        sigma: f64,
    ) -> (Vec<f64>, Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
        let fs = 100.0;
        let mut rng = StdRng::seed_from_u64(7);
        let nd = Normal::new(0.0, sigma).unwrap();
        let mut t = Vec::new();
        let mut a = Vec::new();
        let mut g = Vec::new();
        let mut k = 0usize;
        let mut push = |v: Vector3<f64>,
                        w: Vector3<f64>,
                        t: &mut Vec<f64>,
                        a: &mut Vec<Vector3<f64>>,
                        g: &mut Vec<Vector3<f64>>,
                        rng: &mut StdRng| {
            t.push(k as f64 / fs);
            k += 1;
            a.push(v + Vector3::new(nd.sample(rng), nd.sample(rng), nd.sample(rng)));
            g.push(w + Vector3::new(nd.sample(rng), nd.sample(rng), nd.sample(rng)) * 0.01);
        };
        for (p, pose) in poses.iter().enumerate() {
            for _ in 0..(hold_s * fs) as usize {
                push(
                    *pose,
                    Vector3::new(0.01, -0.02, 0.03),
                    &mut t,
                    &mut a,
                    &mut g,
                    &mut rng,
                );
            }
            if let Some(next) = poses.get(p + 1) {
                for s in 0..fs as usize {
                    let u = s as f64 / fs;
                    let v = pose * (1.0 - u) + next * u;
                    push(
                        v.normalize() * 9.81,
                        Vector3::new(1.5, 0.0, 0.0),
                        &mut t,
                        &mut a,
                        &mut g,
                        &mut rng,
                    );
                }
            }
        }
        (t, a, g)
    }

    fn six() -> Vec<Vector3<f64>> {
        vec![
            Vector3::new(9.81, 0.0, 0.0),
            Vector3::new(-9.81, 0.0, 0.0),
            Vector3::new(0.0, 9.81, 0.0),
            Vector3::new(0.0, -9.81, 0.0),
            Vector3::new(0.0, 0.0, 9.81),
            Vector3::new(0.0, 0.0, -9.81),
        ]
    }

    #[test]
    fn finds_six_poses_with_their_means() {
        let poses = six();
        let (t, a, g) = steps(&poses, 5.0, 0.3);
        let iv = detect_static(&t, &a, Some(&g), &StaticOptions::default());
        assert_eq!(iv.len(), 6, "{iv:?}");
        for (k, i) in iv.iter().enumerate() {
            // 5 s minus the motion-affected and trimmed edges (a window at each end)
            assert!(i.len() >= 390, "{}", i.len());
            assert!((i.mean_acc - poses[k]).norm() < 0.1, "{:?}", i.mean_acc);
            let mg = i.mean_gyr.unwrap();
            assert!((mg - Vector3::new(0.01, -0.02, 0.03)).norm() < 1e-3);
        }
        assert_eq!(distinct_poses(&iv, 10.0), 6);
    }

    #[test]
    fn short_stops_are_dropped_and_a_repeated_pose_is_not_distinct() {
        let mut poses = six();
        poses.push(Vector3::new(9.81, 0.0, 0.0));
        let (t, a, g) = steps(&poses, 3.0, 0.2);
        let opts = StaticOptions {
            min_duration_s: 4.0,
            ..Default::default()
        };
        assert!(detect_static(&t, &a, Some(&g), &opts).is_empty());
        let iv = detect_static(&t, &a, None, &StaticOptions::default());
        assert_eq!(iv.len(), 7);
        assert_eq!(distinct_poses(&iv, 10.0), 6);
    }

    #[test]
    fn nan_samples_break_an_interval_and_bad_input_gives_nothing() {
        let (t, mut a, _) = steps(&six()[..2], 6.0, 0.2);
        a[300] = Vector3::new(f64::NAN, 0.0, 0.0);
        let iv = detect_static(&t, &a, None, &StaticOptions::default());
        assert!(iv.iter().all(|i| !(i.start..i.end).contains(&300)));
        assert!(iv.iter().all(|i| i.mean_acc.iter().all(|x| x.is_finite())));
        assert!(detect_static(&[], &[], None, &StaticOptions::default()).is_empty());
        assert!(detect_static(&t[..10], &a[..5], None, &StaticOptions::default()).is_empty());
    }
}
