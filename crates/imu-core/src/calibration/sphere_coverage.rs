//! Sphere coverage of a magnetometer recording: which directions of the calibrated field the board was
//! turned through. One definition, used by the solved result's quality (`mag_quality`) and by the live
//! gauge while recording (`live_mag_coverage`), so the two can be compared number for number.
//!
//! The sphere of directions is cut into 100 regions of equal area (MotionCal's layout, its quality.c): a
//! polar cap of 1 region above latitude asin(0.98) = 78.52 deg, a band of 15 down to asin(0.68) = 42.84 deg,
//! a band of 34 down to the equator, and the same mirrored south. A region is covered once it holds
//! `COVERED_POINTS` samples; the gap figure is MotionCal's (each empty region counts 1, one point 0.2, two
//! 0.01), so a region counts zero towards the gaps exactly when it is covered. The thesis (5.1.2, 6.3.1)
//! asks only for "all orientations"; this makes that measurable.

use nalgebra::Vector3;

/// Number of equal-area regions.
pub const REGIONS: usize = 100;

/// Samples a region needs to count as covered (and to add nothing to the gaps).
pub const COVERED_POINTS: u32 = 3;

/// Gaps below which the recording is good enough to solve, percent. MotionCal accepts 15 %; 10 % leaves
/// the ellipsoid fit well determined (the app's simulated tumble reaches it after 33-43 s of tumbling,
/// wherever in its loop the recording starts; see `live_mag_coverage`'s tests).
pub const GOAL_GAPS_PCT: f64 = 10.0;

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

/// Samples per region of a set of calibrated field vectors.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SphereCoverage {
    counts: [u32; REGIONS],
}

impl Default for SphereCoverage {
    fn default() -> Self {
        SphereCoverage {
            counts: [0; REGIONS],
        }
    }
}

impl SphereCoverage {
    /// The coverage of calibrated vectors (uT or any unit; only the direction counts). Non-finite and
    /// zero vectors are skipped.
    pub fn of<'a>(vectors: impl IntoIterator<Item = &'a Vector3<f64>>) -> Self {
        let mut c = SphereCoverage::default();
        for v in vectors {
            c.add(v);
        }
        c
    }

    /// Counts one calibrated vector.
    pub fn add(&mut self, v: &Vector3<f64>) {
        if v.iter().all(|x| x.is_finite()) && v.norm_squared() > 0.0 {
            let k = sphere_region(v);
            self.counts[k] = self.counts[k].saturating_add(1);
        }
    }

    /// Samples in each region.
    pub fn counts(&self) -> &[u32; REGIONS] {
        &self.counts
    }

    /// Keeps, region by region, the larger count of `self` and `other`: the union of what was visited.
    /// Never lowers a count, so neither the covered regions nor the gaps can get worse.
    pub fn merge_max(&mut self, other: &SphereCoverage) {
        for (a, b) in self.counts.iter_mut().zip(other.counts.iter()) {
            *a = (*a).max(*b);
        }
    }

    /// MotionCal's gap error, percent: 1 per empty region, 0.2 per region with one sample, 0.01 with two.
    pub fn gaps_pct(&self) -> f64 {
        self.counts
            .iter()
            .map(|&c| match c {
                0 => 1.0,
                1 => 0.2,
                2 => 0.01,
                _ => 0.0,
            })
            .sum::<f64>()
            * (100.0 / REGIONS as f64)
    }

    /// Whether each region is covered (holds `COVERED_POINTS` samples).
    pub fn covered(&self) -> Vec<bool> {
        self.counts.iter().map(|&c| c >= COVERED_POINTS).collect()
    }

    /// Number of covered regions (0..=100).
    pub fn regions_covered(&self) -> usize {
        self.counts.iter().filter(|&&c| c >= COVERED_POINTS).count()
    }

    /// Whether the gaps are below `GOAL_GAPS_PCT`: enough directions to solve.
    pub fn good_enough(&self) -> bool {
        self.gaps_pct() < GOAL_GAPS_PCT
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn regions_have_equal_area() {
        // A fine uniform grid in (z, longitude) is uniform on the sphere (Archimedes).
        let mut count = [0usize; REGIONS];
        let (nz, nl) = (2000, 2040); // 2040 columns split evenly into 15 and 34
        for i in 0..nz {
            let z = -1.0 + 2.0 * (i as f64 + 0.5) / nz as f64;
            let r = (1.0 - z * z).sqrt();
            for j in 0..nl {
                let l = std::f64::consts::TAU * (j as f64 + 0.5) / nl as f64;
                count[sphere_region(&Vector3::new(r * l.cos(), r * l.sin(), z))] += 1;
            }
        }
        let each = (nz * nl / REGIONS) as f64;
        for (k, c) in count.iter().enumerate() {
            assert!(
                ((*c as f64) - each).abs() < 0.01 * each,
                "region {k}: {c} vs {each}"
            );
        }
        for k in 0..REGIONS {
            assert_eq!(sphere_region(&region_centre(k)), k, "centre of {k}");
        }
    }

    #[test]
    fn gaps_count_empty_and_thin_regions_and_merging_never_loses_any() {
        let north: Vec<Vector3<f64>> = (0..50)
            .flat_map(|k| std::iter::repeat_n(region_centre(k) * 50.0, 3))
            .collect();
        let c = SphereCoverage::of(&north);
        assert_eq!(c.regions_covered(), 50);
        assert!((c.gaps_pct() - 50.0).abs() < 1e-9, "{}", c.gaps_pct());
        assert!(!c.good_enough());
        // One sample in region 60, two in region 61: 48 empty + 0.2 + 0.01.
        let mut thin = c.clone();
        thin.add(&region_centre(60));
        thin.add(&region_centre(61));
        thin.add(&region_centre(61));
        assert!(
            (thin.gaps_pct() - 48.21).abs() < 1e-9,
            "{}",
            thin.gaps_pct()
        );
        assert_eq!(thin.regions_covered(), 50);
        // The union of the north and the south covers everything; a merge never lowers a count.
        let south: Vec<Vector3<f64>> = (50..REGIONS)
            .flat_map(|k| std::iter::repeat_n(region_centre(k), 4))
            .collect();
        let mut all = thin.clone();
        all.merge_max(&SphereCoverage::of(&south));
        assert_eq!(all.regions_covered(), REGIONS);
        assert_eq!(all.gaps_pct(), 0.0);
        assert!(all.good_enough());
        let before = all.clone();
        all.merge_max(&SphereCoverage::default());
        assert_eq!(all, before);
        // Non-finite and zero vectors count nowhere.
        let c = SphereCoverage::of(&[Vector3::zeros(), Vector3::new(f64::NAN, 1.0, 0.0)]);
        assert_eq!(c.gaps_pct(), 100.0);
    }
}
