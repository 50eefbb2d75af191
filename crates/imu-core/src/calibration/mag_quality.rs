//! Quality of a magnetometer calibration, judged from the calibrated data alone (no truth needed), with
//! MotionCal's four figures (its quality.c): gaps, variance (here `spread_pct`), wobble and fit error.
//!
//! Gaps and coverage are `sphere_coverage`'s, the same definition the live gauge uses while recording.

use nalgebra::Vector3;

pub use crate::calibration::sphere_coverage::{region_centre, sphere_region};
use crate::calibration::sphere_coverage::{SphereCoverage, REGIONS};

/// The quality figures, all in percent (0 is perfect).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MagQuality {
    /// Spread of the field magnitude: std(|m|) / mean(|m|) x 100 (MotionCal's "variance"). Near the noise
    /// over the field (about 6 % at 20 dB) when the calibration is right; larger when it is not.
    pub spread_pct: f64,
    /// MotionCal's gap error (`SphereCoverage::gaps_pct`): each of the 100 regions with no point counts 1,
    /// with one point 0.2, with two 0.01 (MotionCal asks for below 15 %, imu-lab for `GOAL_GAPS_PCT`).
    pub gaps_pct: f64,
    /// MotionCal's wobble: the length of the mean offset between each occupied region's centroid and the
    /// region's ideal centre on a sphere of the mean radius, over that radius (MotionCal: below 4 %).
    pub wobble_pct: f64,
    /// Fit error as Freescale's fit reports it: sqrt(mean((|m|^2 - B^2)^2)) / (2 B^2) x 100, about the
    /// rms radial error over B.
    pub fit_error_pct: f64,
    /// Whether each of the 100 regions is covered (`SphereCoverage::covered`: `COVERED_POINTS` samples).
    pub coverage: Vec<bool>,
}

/// The quality of calibrated field vectors (uT) against the expected magnitude `field_ut`. Non-finite
/// vectors are skipped; no points gives 100 % everywhere.
pub fn mag_quality(calibrated: &[Vector3<f64>], field_ut: f64) -> MagQuality {
    let pts: Vec<&Vector3<f64>> = calibrated
        .iter()
        .filter(|v| v.iter().all(|x| x.is_finite()))
        .collect();
    if pts.is_empty() {
        return MagQuality {
            spread_pct: 100.0,
            gaps_pct: 100.0,
            wobble_pct: 100.0,
            fit_error_pct: 100.0,
            coverage: vec![false; REGIONS],
        };
    }
    let n = pts.len() as f64;
    let mut count = [0usize; REGIONS];
    let mut sum = [Vector3::zeros(); REGIONS];
    let mut mag_sum = 0.0;
    let b2 = field_ut * field_ut;
    let mut fit_sq = 0.0;
    for v in &pts {
        let r = v.norm();
        mag_sum += r;
        fit_sq += (r * r - b2).powi(2);
        let k = sphere_region(v);
        count[k] += 1;
        sum[k] += **v;
    }
    let mean = mag_sum / n;
    // Second sweep for the variance: E[r^2] - E[r]^2 cancels catastrophically when the spread is tiny.
    let var = pts.iter().map(|v| (v.norm() - mean).powi(2)).sum::<f64>() / n;
    let spread_pct = if mean > 0.0 {
        var.sqrt() / mean * 100.0
    } else {
        100.0
    };
    let cover = SphereCoverage::of(pts.iter().copied());
    let mut off = Vector3::zeros();
    let mut occupied = 0;
    for k in 0..REGIONS {
        if count[k] > 0 {
            off += sum[k] / count[k] as f64 - region_centre(k) * mean;
            occupied += 1;
        }
    }
    let wobble_pct = if occupied > 0 && mean > 0.0 {
        (off / occupied as f64).norm() / mean * 100.0
    } else {
        100.0
    };
    let fit_error_pct = if b2 > 0.0 {
        (fit_sq / n).sqrt() / (2.0 * b2) * 100.0
    } else {
        100.0
    };
    MagQuality {
        spread_pct,
        gaps_pct: cover.gaps_pct(),
        wobble_pct,
        fit_error_pct,
        coverage: cover.covered(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_perfect_sphere_scores_zero_and_a_shifted_one_wobbles() {
        let mut pts = Vec::new();
        for k in 0..REGIONS {
            for _ in 0..3 {
                pts.push(region_centre(k) * 50.0);
            }
        }
        let q = mag_quality(&pts, 50.0);
        assert!(q.spread_pct < 1e-9 && q.gaps_pct == 0.0 && q.fit_error_pct < 1e-9);
        assert!(q.wobble_pct < 1e-9, "{}", q.wobble_pct);
        assert!(q.coverage.iter().all(|&c| c));
        let shifted: Vec<_> = pts
            .iter()
            .map(|p| p + Vector3::new(2.0, 0.0, 0.0))
            .collect();
        let q = mag_quality(&shifted, 50.0);
        assert!(q.wobble_pct > 2.0, "{}", q.wobble_pct);
        let half: Vec<_> = pts.iter().filter(|p| p.z > 0.0).cloned().collect();
        let q = mag_quality(&half, 50.0);
        assert!((q.gaps_pct - 50.0).abs() < 1e-9, "{}", q.gaps_pct);
        let q = mag_quality(&[], 50.0);
        assert_eq!(q.gaps_pct, 100.0);
    }
}
