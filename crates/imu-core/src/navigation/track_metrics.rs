//! How good a track is: error against ground truth after alignment (ARMSE, as PyShoe reports it), end-point
//! distance from the start for closed loops, distance travelled, climb and straightness.
//!
//! An INS track starts at an arbitrary origin with an arbitrary heading (heading is unobservable without a
//! magnetometer), so it is compared with ground truth after a rotation about z and a translation.

use nalgebra::{Matrix3, Rotation3, Vector3};

/// A rotation about z followed by a translation: aligned = R_z(yaw) p + t.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Alignment {
    /// rad.
    pub yaw_rad: f64,
    /// m.
    pub translation_m: Vector3<f64>,
}

impl Alignment {
    pub fn apply(&self, p: &Vector3<f64>) -> Vector3<f64> {
        Rotation3::from_axis_angle(&Vector3::z_axis(), self.yaw_rad) * p + self.translation_m
    }

    pub fn apply_all(&self, track: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        track.iter().map(|p| self.apply(p)).collect()
    }
}

/// The least-squares rotation about z and translation taking `est` onto `truth` (same length, same
/// times): the 2-D Procrustes solution on the centred horizontal coordinates, z by the mean offset.
/// Deviation from PyShoe: PyShoe aligns on a single point (see `align_pyshoe`); least squares uses every
/// sample and does not depend on which point is picked.
pub fn align_least_squares(est: &[Vector3<f64>], truth: &[Vector3<f64>]) -> Alignment {
    let n = est.len().min(truth.len());
    if n == 0 {
        return Alignment {
            yaw_rad: 0.0,
            translation_m: Vector3::zeros(),
        };
    }
    let ce = est[..n].iter().sum::<Vector3<f64>>() / n as f64;
    let ct = truth[..n].iter().sum::<Vector3<f64>>() / n as f64;
    let (mut sxx, mut sxy) = (0.0, 0.0);
    for (e, t) in est[..n].iter().zip(&truth[..n]) {
        let (e, t) = (e - ce, t - ct);
        sxx += e.x * t.x + e.y * t.y;
        sxy += e.x * t.y - e.y * t.x;
    }
    let yaw = sxy.atan2(sxx);
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
    Alignment {
        yaw_rad: yaw,
        translation_m: ct - r * ce,
    }
}

/// PyShoe's alignment (`align_plots`): both tracks moved to start at the origin, then the estimate turned
/// about z so that its horizontal displacement at the first sample `dist_m` (PyShoe: 0.8 m) from the start
/// points the same way as the truth's at that sample.
pub fn align_pyshoe(est: &[Vector3<f64>], truth: &[Vector3<f64>], dist_m: f64) -> Alignment {
    let n = est.len().min(truth.len());
    if n == 0 {
        return Alignment {
            yaw_rad: 0.0,
            translation_m: Vector3::zeros(),
        };
    }
    let e0 = est[0];
    let ind = (0..n)
        .find(|&i| (est[i] - e0).xy().norm() >= dist_m)
        .unwrap_or((n - 1).min(300));
    align_at_sample(est, truth, ind)
}

/// One-point alignment at sample `ind` (PyShoe's `align_plots` step): the estimate moved to start at the
/// truth's start and turned about z so that its horizontal displacement at `ind` points the same way as the
/// truth's (sign(cross) * arccos(cosine), written as atan2). Both slices must hold sample `ind`.
pub(crate) fn align_at_sample(
    est: &[Vector3<f64>],
    truth: &[Vector3<f64>],
    ind: usize,
) -> Alignment {
    let (e0, t0) = (est[0], truth[0]);
    let a = (est[ind] - e0).xy();
    let b = (truth[ind] - t0).xy();
    let yaw = if a.norm() > 0.0 && b.norm() > 0.0 {
        (a.x * b.y - a.y * b.x).atan2(a.dot(&b))
    } else {
        0.0
    };
    let r = Rotation3::from_axis_angle(&Vector3::z_axis(), yaw);
    Alignment {
        yaw_rad: yaw,
        translation_m: t0 - r * e0,
    }
}

/// PyShoe's ARMSE (`compute_error`): the mean over samples of sqrt(mean over the first `dims` axes of the
/// squared error), m. `dims` = 2 (horizontal, PyShoe's headline figure) or 3.
pub fn armse(aligned: &[Vector3<f64>], truth: &[Vector3<f64>], dims: usize) -> f64 {
    let n = aligned.len().min(truth.len());
    let d = dims.clamp(1, 3);
    if n == 0 {
        return 0.0;
    }
    aligned[..n]
        .iter()
        .zip(&truth[..n])
        .map(|(a, t)| {
            let e = a - t;
            ((0..d).map(|i| e[i] * e[i]).sum::<f64>() / d as f64).sqrt()
        })
        .sum::<f64>()
        / n as f64
}

/// Root-mean-square of the 3-D position error, m.
pub fn rmse_3d(aligned: &[Vector3<f64>], truth: &[Vector3<f64>]) -> f64 {
    let n = aligned.len().min(truth.len());
    if n == 0 {
        return 0.0;
    }
    (aligned[..n]
        .iter()
        .zip(&truth[..n])
        .map(|(a, t)| (a - t).norm_squared())
        .sum::<f64>()
        / n as f64)
        .sqrt()
}

/// Distance of the last point from the first, m (the loop-closure error of a closed walk).
pub fn end_to_start(track: &[Vector3<f64>]) -> f64 {
    match (track.first(), track.last()) {
        (Some(a), Some(b)) => (b - a).norm(),
        _ => 0.0,
    }
}

/// Path length, m: the sum of the distances between successive points.
pub fn distance_travelled(track: &[Vector3<f64>]) -> f64 {
    track.windows(2).map(|w| (w[1] - w[0]).norm()).sum()
}

/// Height gained from the first to the last point, m.
pub fn climb(track: &[Vector3<f64>]) -> f64 {
    match (track.first(), track.last()) {
        (Some(a), Some(b)) => b.z - a.z,
        _ => 0.0,
    }
}

/// Straightness of a walk: the largest horizontal distance of any point from the straight line through
/// the first and last points, divided by the horizontal distance between them (0 = perfectly straight).
/// `None` when the end points coincide horizontally.
pub fn straightness(track: &[Vector3<f64>]) -> Option<f64> {
    let (a, b) = (track.first()?.xy(), track.last()?.xy());
    let chord = b - a;
    let len = chord.norm();
    if len < 1e-9 {
        return None;
    }
    let u = chord / len;
    let max_dev = track
        .iter()
        .map(|p| {
            let d = p.xy() - a;
            (d.x * u.y - d.y * u.x).abs()
        })
        .fold(0.0, f64::max);
    Some(max_dev / len)
}

/// Principal direction spread: the ratio of the second to the first singular value of the centred
/// horizontal track (0 for a line), a straightness measure that does not depend on the end points.
pub fn planar_spread(track: &[Vector3<f64>]) -> f64 {
    if track.is_empty() {
        return 0.0;
    }
    let c = track.iter().sum::<Vector3<f64>>() / track.len() as f64;
    let mut m = Matrix3::zeros();
    for p in track {
        let d = p - c;
        let d = Vector3::new(d.x, d.y, 0.0);
        m += d * d.transpose();
    }
    let e = m.symmetric_eigenvalues();
    let mut v: Vec<f64> = e.iter().copied().collect();
    v.sort_by(|a, b| b.total_cmp(a));
    if v[0] <= 0.0 {
        0.0
    } else {
        (v[1].max(0.0) / v[0]).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn least_squares_alignment_recovers_a_known_motion() {
        let truth: Vec<Vector3<f64>> = (0..200)
            .map(|k| {
                let t = k as f64 * 0.05;
                Vector3::new(t.cos() * 2.0, (2.0 * t).sin(), 0.1 * t)
            })
            .collect();
        let a = Alignment {
            yaw_rad: 0.7,
            translation_m: Vector3::new(1.0, -2.0, 0.5),
        };
        let inv = Rotation3::from_axis_angle(&Vector3::z_axis(), -0.7);
        let est: Vec<Vector3<f64>> = truth.iter().map(|p| inv * (p - a.translation_m)).collect();
        let got = align_least_squares(&est, &truth);
        assert!((got.yaw_rad - 0.7).abs() < 1e-12);
        assert!((got.translation_m - a.translation_m).norm() < 1e-12);
        let aligned = got.apply_all(&est);
        assert!(armse(&aligned, &truth, 2) < 1e-12);
        // PyShoe's single-point alignment is exact too for a rigid motion.
        let py = align_pyshoe(&est, &truth, 0.8);
        assert!(armse(&py.apply_all(&est), &truth, 3) < 1e-9);
        // ARMSE of a constant 3-4-0 offset in 2-D: sqrt((9+16)/2).
        let off: Vec<Vector3<f64>> = truth
            .iter()
            .map(|p| p + Vector3::new(3.0, 4.0, 0.0))
            .collect();
        assert!((armse(&off, &truth, 2) - (12.5f64).sqrt()).abs() < 1e-12);
        assert!((rmse_3d(&off, &truth) - 5.0).abs() < 1e-12);
    }

    #[test]
    fn loop_line_and_climb_metrics() {
        let square = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(1.0, 1.0, 0.5),
            Vector3::new(0.0, 1.0, 0.5),
            Vector3::new(0.0, 0.1, 1.0),
        ];
        assert!((end_to_start(&square) - (0.01f64 + 1.0).sqrt()).abs() < 1e-12);
        let d = 1.0 + (1.0f64 + 0.25).sqrt() + 1.0 + (0.81f64 + 0.25).sqrt();
        assert!((distance_travelled(&square) - d).abs() < 1e-12);
        assert!((climb(&square) - 1.0).abs() < 1e-12);
        let line = [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(5.0, 0.2, 0.0),
            Vector3::new(10.0, 0.0, 0.0),
        ];
        assert!((straightness(&line).unwrap() - 0.02).abs() < 1e-12);
        assert!(planar_spread(&line) < 0.05);
        assert!(planar_spread(&square) > 0.5);
    }
}
