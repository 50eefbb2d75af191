//! PyShoe's own scoring of a track against its Vicon ground truth (Wagstaff et al. 2020, `ins_tools/util.py`:
//! `align_plots` and `compute_error`), so that our figures are comparable with PyShoe's published ones.
//!
//! 1. Frame: PyShoe's navigation frame is z down and its `vicon_*` columns are that frame with z negated, a
//!    reflected (left-handed) frame; a right-handed z-up track maps to it by y -> -y.
//! 2. Alignment (`align_plots`): both tracks are moved to start at the origin; `d_i` is the horizontal
//!    distance of the estimate's sample i+1 from its start, `ind` the first i with `d_i >= 0.8 m` (300 when the
//!    estimate never gets that far), and the estimate is turned about z so that its horizontal position at
//!    sample `ind` points the same way as the truth's at sample `ind`. (PyShoe indexes the positions with the
//!    index into the differences, so the sample used is the one just before the first beyond 0.8 m; kept so.)
//! 3. Error (`compute_error`, 2-D): per sample sqrt((dx^2 + dy^2) / 2), averaged over the trial, rounded to
//!    1 mm in PyShoe's printout (`armse_m` is unrounded, `armse_rounded_m` as PyShoe prints it).
//!
//! Least squares (`track_metrics::align_least_squares`, every sample, rotation and translation) is kinder:
//! it is reported beside, labelled, never as the headline.

use crate::navigation::track_metrics::{align_at_sample, align_least_squares, armse, Alignment};
use nalgebra::Vector3;

/// PyShoe's alignment distance, m (`align_plots(dist=0.8)`).
pub const ALIGN_DIST_M: f64 = 0.8;
/// PyShoe's fallback alignment sample when the estimate never gets `ALIGN_DIST_M` from its start.
pub const FALLBACK_INDEX: usize = 300;

/// A track scored against PyShoe's Vicon truth.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PyShoeScore {
    /// ARMSE (2-D) after PyShoe's one-point alignment, m: the headline figure.
    pub armse_m: f64,
    /// The same rounded to 1 mm, as PyShoe prints it, m.
    pub armse_rounded_m: f64,
    /// ARMSE (2-D) after the least-squares alignment (rotation about z and translation), m: beside, kinder.
    pub armse_least_squares_m: f64,
    /// The sample PyShoe's alignment used.
    pub align_index: usize,
    /// Whether that is PyShoe's fallback sample (`FALLBACK_INDEX`) because the estimate never gets
    /// `ALIGN_DIST_M` from its start: the turn is then set by whatever both tracks moved by that sample.
    pub fell_back: bool,
    /// The rotation about z PyShoe's alignment applied to the reflected estimate, rad.
    pub yaw_rad: f64,
}

/// Maps a right-handed z-up track into PyShoe's reflected Vicon frame: y -> -y.
pub fn to_pyshoe_frame(track_m: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
    track_m
        .iter()
        .map(|p| Vector3::new(p.x, -p.y, p.z))
        .collect()
}

/// PyShoe's `align_plots` on an estimate already in the truth's frame: the alignment that takes `est`
/// (start moved to the truth's start, rotated about z) onto `truth`, and the sample it used.
pub fn align_plots(est: &[Vector3<f64>], truth: &[Vector3<f64>]) -> (Alignment, usize) {
    let (al, ind, _) = align_plots_and_fallback(est, truth);
    (al, ind)
}

/// `align_plots`, and whether the sample is PyShoe's fallback (the estimate never `ALIGN_DIST_M` out).
fn align_plots_and_fallback(
    est: &[Vector3<f64>],
    truth: &[Vector3<f64>],
) -> (Alignment, usize, bool) {
    let n = est.len().min(truth.len());
    if n == 0 {
        let id = Alignment {
            yaw_rad: 0.0,
            translation_m: Vector3::zeros(),
        };
        return (id, 0, false);
    }
    let e0 = est[0];
    // d_i = |xy(est[i + 1] - est[0])|; ind = first i with d_i >= dist.
    let reached = (1..n)
        .find(|&j| (est[j] - e0).xy().norm() >= ALIGN_DIST_M)
        .map(|j| j - 1);
    // PyShoe would fail on a trial shorter than its fallback sample; we use the last one.
    let ind = reached.unwrap_or(FALLBACK_INDEX).min(n - 1);
    (align_at_sample(est, truth, ind), ind, reached.is_none())
}

/// Scores a right-handed z-up track (`track_m`, one position per sample) against PyShoe's `vicon_m`.
pub fn score(track_m: &[Vector3<f64>], vicon_m: &[Vector3<f64>]) -> PyShoeScore {
    score_and_align(track_m, vicon_m).0
}

/// `score`, and the estimate as PyShoe's alignment left it (in PyShoe's reflected frame, beside `vicon_m`).
pub fn score_and_align(
    track_m: &[Vector3<f64>],
    vicon_m: &[Vector3<f64>],
) -> (PyShoeScore, Vec<Vector3<f64>>) {
    let est = to_pyshoe_frame(track_m);
    let (al, ind, fell_back) = align_plots_and_fallback(&est, vicon_m);
    let aligned = al.apply_all(&est);
    let armse_m = armse(&aligned, vicon_m, 2);
    let ls = align_least_squares(&est, vicon_m);
    let s = PyShoeScore {
        armse_m,
        armse_rounded_m: (armse_m * 1e3).round() / 1e3,
        armse_least_squares_m: armse(&ls.apply_all(&est), vicon_m, 2),
        align_index: ind,
        fell_back,
        yaw_rad: al.yaw_rad,
    };
    (s, aligned)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    /// A figure-of-eight walk of truth; the estimate is the truth reflected (y -> -y, as our right-handed
    /// track is against PyShoe's frame), turned by 0.9 rad and shifted: PyShoe's scoring undoes it exactly.
    #[test]
    fn recovers_a_reflected_rotated_track() {
        let truth: Vec<Vector3<f64>> = (0..2000)
            .map(|k| {
                let t = k as f64 * 0.005;
                Vector3::new(2.0 * t.sin(), (2.0 * t).sin(), 0.05 * t)
            })
            .collect();
        let rot = Rotation3::from_axis_angle(&Vector3::z_axis(), 0.9);
        let ours: Vec<Vector3<f64>> = truth
            .iter()
            .map(|p| {
                let q = rot * p + Vector3::new(3.0, -1.0, 0.2);
                Vector3::new(q.x, -q.y, q.z)
            })
            .collect();
        let s = score(&ours, &truth);
        assert!(s.armse_m < 1e-12, "{s:?}");
        assert!(s.armse_least_squares_m < 1e-12, "{s:?}");
        // Without the reflection no rotation fits: metres off.
        let (al, _) = align_plots(&ours, &truth);
        assert!(armse(&al.apply_all(&ours), &truth, 2) > 0.3);
    }

    /// The alignment sample is the one before the first beyond 0.8 m, as in PyShoe; an error there turns
    /// the whole track, which least squares does not: the two scores differ, PyShoe's is the larger.
    #[test]
    fn one_point_alignment_index_and_cost() {
        // Straight walk along x, 10.3 mm a sample: sample 78 is the first at >= 0.8 m (0.8034 m), so ind = 77.
        let truth: Vec<Vector3<f64>> = (0..1000)
            .map(|k| Vector3::new(k as f64 * 0.0103, 0.0, 0.0))
            .collect();
        let (al, ind) = align_plots(&truth, &truth);
        assert_eq!(ind, 77);
        assert!(al.yaw_rad.abs() < 1e-15);
        // The estimate wobbles 5 cm sideways at the alignment sample only (y reflected: -0.05 in ours).
        let mut ours = truth.clone();
        ours[77].y = -0.05;
        let s = score(&ours, &truth);
        assert_eq!(s.align_index, 77);
        assert!(!s.fell_back);
        // Turned by atan(0.05 / 0.7931) about the start: lateral error 0.063 m per metre out.
        let yaw = (0.05f64 / (77.0 * 0.0103)).atan();
        assert!((s.yaw_rad + yaw).abs() < 1e-12, "{}", s.yaw_rad);
        let expect = truth
            .iter()
            .map(|p| {
                let q = Rotation3::from_axis_angle(&Vector3::z_axis(), -yaw) * p;
                ((q - p).xy().norm_squared() / 2.0).sqrt()
            })
            .sum::<f64>()
            / 1000.0;
        assert!(
            (s.armse_m - expect).abs() < 1e-4,
            "{} vs {expect}",
            s.armse_m
        );
        assert!(s.armse_least_squares_m < 1e-3, "{s:?}");
        assert_eq!(s.armse_rounded_m, (s.armse_m * 1e3).round() / 1e3);
        // Never 0.8 m from the start: PyShoe's sample 300.
        let still: Vec<Vector3<f64>> = (0..500)
            .map(|k| Vector3::new(k as f64 * 1e-4, 0.0, 0.0))
            .collect();
        assert_eq!(align_plots(&still, &still).1, FALLBACK_INDEX);
        let s = score(&still, &still);
        assert!(s.fell_back && s.align_index == FALLBACK_INDEX, "{s:?}");
        assert_eq!(align_plots(&still[..100], &still[..100]).1, 99);
    }
}
