//! Quality of a magnetometer calibration, judged from the calibrated data alone (no truth needed), with
//! MotionCal's four figures (its quality.c): gaps, variance (here `spread_pct`), wobble and fit error.
//!
//! The sphere of directions is cut into 100 regions of equal area: a polar cap of 1 region above
//! latitude asin(0.98) = 78.52 deg, a band of 15 down to asin(0.68) = 42.84 deg, a band of 34 down to the
//! equator, and the same mirrored south.

use nalgebra::Vector3;

/// The quality figures, all in percent (0 is perfect).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MagQuality {
    /// Spread of the field magnitude: std(|m|) / mean(|m|) x 100 (MotionCal's "variance"). Near the noise
    /// over the field (about 6 % at 20 dB) when the calibration is right; larger when it is not.
    pub spread_pct: f64,
    /// MotionCal's gap error: each of the 100 regions with no point counts 1, with one point 0.2, with two
    /// 0.01 (MotionCal asks for below 15 %).
    pub gaps_pct: f64,
    /// MotionCal's wobble: the length of the mean offset between each occupied region's centroid and the
    /// region's ideal centre on a sphere of the mean radius, over that radius (MotionCal: below 4 %).
    pub wobble_pct: f64,
    /// Fit error as Freescale's fit reports it: sqrt(mean((|m|^2 - B^2)^2)) / (2 B^2) x 100, about the
    /// rms radial error over B.
    pub fit_error_pct: f64,
    /// Whether each of the 100 regions holds at least one point.
    pub coverage: Vec<bool>,
}

/// Latitude of the polar caps' edge, rad (cap area 4 pi / 100).
const CAP_LAT: f64 = 1.370_461_484;
/// Latitude of the edge between the 15- and 34-region bands, rad.
const BAND_LAT: f64 = 0.747_584_71;

/// The region (0..100) of a direction: 0 north cap, 1-15 north band, 16-49 north tropic, 50-83 south
/// tropic, 84-98 south band, 99 south cap.
pub fn sphere_region(v: &Vector3<f64>) -> usize {
    let lon = v.y.atan2(v.x) + std::f64::consts::PI; // 0..2pi
    let lat = v.z.atan2((v.x * v.x + v.y * v.y).sqrt());
    let slot = |n: usize| -> usize {
        let i = (lon * n as f64 / std::f64::consts::TAU).floor();
        (i.max(0.0) as usize).min(n - 1)
    };
    if lat > CAP_LAT {
        0
    } else if lat < -CAP_LAT {
        99
    } else if lat > BAND_LAT {
        1 + slot(15)
    } else if lat < -BAND_LAT {
        84 + slot(15)
    } else if lat >= 0.0 {
        16 + slot(34)
    } else {
        50 + slot(34)
    }
}

/// The ideal centre direction of a region (unit vector): mid-longitude, mid-latitude of the band, as
/// MotionCal places them (MotionCal shifts its southern 15-region band by a slip of index; we do not).
pub fn region_centre(region: usize) -> Vector3<f64> {
    let dir = |n: usize, j: usize, lat: f64| {
        let lon = (j as f64 + 0.5) * std::f64::consts::TAU / n as f64 - std::f64::consts::PI;
        Vector3::new(lon.cos() * lat.cos(), lon.sin() * lat.cos(), lat.sin())
    };
    let band_mid = 0.5 * (CAP_LAT + BAND_LAT);
    let trop_mid = 0.5 * BAND_LAT;
    match region {
        0 => Vector3::z(),
        1..=15 => dir(15, region - 1, band_mid),
        16..=49 => dir(34, region - 16, trop_mid),
        50..=83 => dir(34, region - 50, -trop_mid),
        84..=98 => dir(15, region - 84, -band_mid),
        _ => -Vector3::z(),
    }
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
            coverage: vec![false; 100],
        };
    }
    let n = pts.len() as f64;
    let mut count = [0usize; 100];
    let mut sum = [Vector3::zeros(); 100];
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
    let gaps_pct = count
        .iter()
        .map(|&c| match c {
            0 => 1.0,
            1 => 0.2,
            2 => 0.01,
            _ => 0.0,
        })
        .sum::<f64>();
    let mut off = Vector3::zeros();
    let mut occupied = 0;
    for k in 0..100 {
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
        gaps_pct,
        wobble_pct,
        fit_error_pct,
        coverage: count.iter().map(|&c| c > 0).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_have_equal_area() {
        // A fine uniform grid in (z, longitude) is uniform on the sphere (Archimedes).
        let mut count = [0usize; 100];
        let (nz, nl) = (2000, 2040); // 2040 columns split evenly into 15 and 34
        for i in 0..nz {
            let z = -1.0 + 2.0 * (i as f64 + 0.5) / nz as f64;
            let r = (1.0 - z * z).sqrt();
            for j in 0..nl {
                let l = std::f64::consts::TAU * (j as f64 + 0.5) / nl as f64;
                count[sphere_region(&Vector3::new(r * l.cos(), r * l.sin(), z))] += 1;
            }
        }
        let each = (nz * nl / 100) as f64;
        for (k, c) in count.iter().enumerate() {
            assert!(
                ((*c as f64) - each).abs() < 0.01 * each,
                "region {k}: {c} vs {each}"
            );
        }
        for k in 0..100 {
            assert_eq!(sphere_region(&region_centre(k)), k, "centre of {k}");
        }
    }

    #[test]
    fn a_perfect_sphere_scores_zero_and_a_shifted_one_wobbles() {
        let mut pts = Vec::new();
        for k in 0..100 {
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
