//! Where a gyro saturates, and what that does to the attitude's uncertainty (issue 19). A saturated
//! sample reads the ceiling while the true rate lies beyond it: the attitude step misses an unknown
//! rotation about that body axis. Not in the thesis (its board's +-2000 deg/s range is never reached).
//!
//! Where the recording's source declares its gyro's full scale (`io::provenance::
//! declared_gyro_full_scale_rad_s`), a side is on its ceiling where the rate comes within a band of it
//! (`GyrCeiling::at_full_scale`). Where it does not (PyShoe's trials, a firmware board known by name only),
//! the ceiling is found from the recording (`GyrCeiling::detect`), without a level read off one sensor:
//! per axis and sign, the samples within a band of that side's extreme, kept only where that side reaches
//! it again and again (a saturated axis piles stride after stride at one level; a genuine peak is
//! reached once, though a very regular gait or a constant turn can pass the test too: hence a declared
//! full scale comes first). The band, the runs and the spread are the leave-one-session-out choice of
//! `benches/position_cv.rs`.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The narrowest full scale of a MEMS gyro, rad/s (+-125 deg/s, the BMI160's smallest range; an
/// MPU-9250's is 250 deg/s): no side whose extreme stays under it can be a ceiling (a hand-moved board's
/// repeated pushes, a constant turn or the noise of a still one).
pub const NARROWEST_FULL_SCALE_RAD_S: f64 = 125.0 * std::f64::consts::PI / 180.0;

/// The sign of each side of an axis, in the order of `GyrCeiling::level_rad_s`: negative, positive.
const SIDES: [f64; 2] = [-1.0, 1.0];

/// Whether `w` reads at or beyond `level_rad_s` (a magnitude) on `side` of axis `ax`.
fn reaches(w: &Vector3<f64>, ax: usize, side: usize, level_rad_s: f64) -> bool {
    SIDES[side] * w[ax] >= level_rad_s
}

/// Per axis, the rates at or beyond which a sample counts as saturated: `[negative side, positive
/// side]`, rad/s (magnitudes; `f64::INFINITY` where that side never saturates).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GyrCeiling {
    pub level_rad_s: [[f64; 2]; 3],
}

impl GyrCeiling {
    /// The ceiling with `level_of(axis, side)` on each side that has one; `None` when no side does.
    fn from_sides(level_of: impl Fn(usize, usize) -> Option<f64>) -> Option<GyrCeiling> {
        let mut level_rad_s = [[f64::INFINITY; 2]; 3];
        let mut any = false;
        for (ax, levels) in level_rad_s.iter_mut().enumerate() {
            for (side, level) in levels.iter_mut().enumerate() {
                if let Some(l) = level_of(ax, side) {
                    *level = l;
                    any = true;
                }
            }
        }
        any.then_some(GyrCeiling { level_rad_s })
    }

    /// The ceiling of a recording's gyro: per axis and sign, `band` (a fraction) below that side's
    /// extreme, where at least `min_runs` separate runs of samples reach that band and the extreme is
    /// at least `NARROWEST_FULL_SCALE_RAD_S`; `None` when no side does.
    pub fn detect(gyr_rad_s: &[Vector3<f64>], band: f64, min_runs: usize) -> Option<GyrCeiling> {
        GyrCeiling::from_sides(|ax, side| {
            let m = gyr_rad_s
                .iter()
                .map(|w| SIDES[side] * w[ax])
                .filter(|v| v.is_finite())
                .fold(0.0, f64::max);
            if m < NARROWEST_FULL_SCALE_RAD_S {
                return None;
            }
            let at = m * (1.0 - band);
            let mut runs = 0;
            let mut on = false;
            for w in gyr_rad_s {
                let now = reaches(w, ax, side, at);
                if now && !on {
                    runs += 1;
                }
                on = now;
            }
            (runs >= min_runs).then_some(at)
        })
    }

    /// The ceiling of a gyro whose full scale is known: each side that reaches within `band` of
    /// `full_scale_rad_s`; `None` when none does (or the full scale is not a positive number).
    pub fn at_full_scale(
        gyr_rad_s: &[Vector3<f64>],
        full_scale_rad_s: f64,
        band: f64,
    ) -> Option<GyrCeiling> {
        if !(full_scale_rad_s.is_finite() && full_scale_rad_s > 0.0) {
            return None;
        }
        let at = full_scale_rad_s * (1.0 - band);
        GyrCeiling::from_sides(|ax, side| {
            gyr_rad_s
                .iter()
                .any(|w| reaches(w, ax, side, at))
                .then_some(at)
        })
    }

    /// The body axes on which `gyr_rad_s` sits at or beyond the ceiling.
    pub fn saturated(&self, gyr_rad_s: &Vector3<f64>) -> [bool; 3] {
        let l = &self.level_rad_s;
        [0, 1, 2].map(|ax| (0..2).any(|side| reaches(gyr_rad_s, ax, side, l[ax][side])))
    }
}

/// One side of a gyro axis found on a ceiling, for the track summary.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SaturatedSide {
    /// 0, 1, 2: x, y, z (body).
    pub axis: usize,
    /// The negative side (the rate at or below -level).
    pub negative: bool,
    /// Where the ceiling starts, rad/s (a magnitude).
    pub level_rad_s: f64,
    /// Samples on it.
    pub samples: usize,
}

/// What the track found of a saturated gyro: each side on a ceiling and its samples.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct SaturationReport {
    pub sides: Vec<SaturatedSide>,
}

impl SaturationReport {
    /// The sides of `ceiling` with their samples in `gyr_rad_s`.
    pub fn of(ceiling: &GyrCeiling, gyr_rad_s: &[Vector3<f64>]) -> SaturationReport {
        let mut sides = Vec::new();
        for ax in 0..3 {
            for side in 0..2 {
                let level_rad_s = ceiling.level_rad_s[ax][side];
                if level_rad_s.is_finite() {
                    sides.push(SaturatedSide {
                        axis: ax,
                        negative: side == 0,
                        level_rad_s,
                        samples: gyr_rad_s
                            .iter()
                            .filter(|w| reaches(w, ax, side, level_rad_s))
                            .count(),
                    });
                }
            }
        }
        SaturationReport { sides }
    }
}

impl std::fmt::Display for SaturationReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "gyro on a ceiling it hits stride after stride (")?;
        for (i, s) in self.sides.iter().enumerate() {
            let (axis, cmp) = (
                ["x", "y", "z"][s.axis.min(2)],
                if s.negative { "<= -" } else { ">= " },
            );
            if i > 0 {
                write!(f, ", ")?;
            }
            write!(
                f,
                "{axis} {cmp}{:.2} rad/s: {} samples",
                s.level_rad_s, s.samples
            )?;
        }
        write!(
            f,
            "): its attitude was held less certain there, so the next stance corrects the heading the unread rotation took"
        )
    }
}

/// How a track finds and treats a saturated gyro (`TrackOptions::gyr_saturation`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GyrSaturationOptions {
    /// How far below a side's extreme a sample still counts as on the ceiling (a fraction): a calibrated
    /// output's plateau spreads by its cross-axis terms times the other axes' rates (PyShoe's
    /// 2017-11-27 x axis: 9.37-9.60 rad/s, 2.4 %).
    pub band: f64,
    /// Separate runs on the ceiling before a side counts as saturated (strides that hit it).
    pub min_runs: usize,
    /// Spread of the rate a saturated sample did not read, rad/s (`GyrSaturation::sigma_rad_s`).
    pub sigma_rad_s: f64,
}

impl GyrSaturationOptions {
    /// The filter's treatment for this recording's gyro; `None` when no side saturates. With the
    /// source's declared `full_scale_rad_s` a side is on its ceiling where it reaches within `band` of
    /// it (`GyrCeiling::at_full_scale`), else where the ceiling rule finds one (`GyrCeiling::detect`).
    pub fn for_gyro(
        &self,
        gyr_rad_s: &[Vector3<f64>],
        full_scale_rad_s: Option<f64>,
    ) -> Option<GyrSaturation> {
        match full_scale_rad_s {
            Some(fs) => GyrCeiling::at_full_scale(gyr_rad_s, fs, self.band),
            None => GyrCeiling::detect(gyr_rad_s, self.band, self.min_runs),
        }
        .map(|ceiling| GyrSaturation {
            ceiling,
            sigma_rad_s: self.sigma_rad_s,
        })
    }
}

/// How the filter treats saturated samples: an extra attitude uncertainty of `sigma_rad_s` (the spread
/// of the unread rate beyond the ceiling) times the step, about each saturated body axis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GyrSaturation {
    pub ceiling: GyrCeiling,
    /// Spread of the rate a saturated sample did not read, rad/s.
    pub sigma_rad_s: f64,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Strides of a gyro axis: each a half-sine of peak `peak_k` (rad/s), 40 samples long, between
    /// 20 still samples; read through a sensor clipping at `clip` rad/s.
    fn strides(peaks: &[f64], clip: f64) -> Vec<Vector3<f64>> {
        let mut g = Vec::new();
        for &p in peaks {
            g.extend(std::iter::repeat_n(Vector3::zeros(), 20));
            for i in 0..40 {
                let w = (p * (std::f64::consts::PI * i as f64 / 40.0).sin()).clamp(-clip, clip);
                g.push(Vector3::new(0.3 * w, -w, 0.0));
            }
        }
        g
    }

    #[test]
    fn a_ceiling_hit_stride_after_stride_is_found_and_a_genuine_peak_is_not() {
        // Peaks 8-14 rad/s through a sensor that clips at 9.1: every stride above 9.1 sits on it.
        let peaks: Vec<f64> = (0..12).map(|k| 8.0 + 0.5 * k as f64).collect();
        let c = GyrCeiling::detect(&strides(&peaks, 9.1), 0.05, 4).expect("a ceiling");
        // The y axis reads -w: its negative side is at the ceiling, 5 % under 9.1.
        assert!((c.level_rad_s[1][0] - 0.95 * 9.1).abs() < 1e-9, "{:?}", c);
        assert!(c.level_rad_s[1][1].is_infinite());
        // x reads 0.3 w: its top, 2.73 rad/s, is hit by every clipped stride as well.
        assert!((c.level_rad_s[0][1] - 0.95 * 0.3 * 9.1).abs() < 1e-9);
        assert!(c.level_rad_s[2].iter().all(|l| l.is_infinite()));
        assert_eq!(
            c.saturated(&Vector3::new(0.0, -9.1, 0.0)),
            [false, true, false]
        );
        assert_eq!(
            c.saturated(&Vector3::new(0.0, -8.0, 0.0)),
            [false, false, false]
        );
        // The same strides read by a sensor that does not clip: peaks 8-13.5 rad/s spread by 0.5 rad/s,
        // so only the largest lies within 5 % of the extreme: no ceiling.
        assert_eq!(GyrCeiling::detect(&strides(&peaks, 100.0), 0.05, 4), None);
        // A source that declares its full scale: the clipped strides reach it; the unclipped ones, read by
        // a sensor of +-34.9 rad/s, never come near.
        let at = GyrCeiling::at_full_scale(&strides(&peaks, 9.1), 9.1, 0.05).expect("declared");
        assert!((at.level_rad_s[1][0] - 0.95 * 9.1).abs() < 1e-9);
        assert!(
            at.level_rad_s[0][1].is_infinite(),
            "x reads 0.3 w: far under 9.1"
        );
        assert_eq!(
            GyrCeiling::at_full_scale(&strides(&peaks, 100.0), 34.9, 0.05),
            None
        );
        // Strides that all peak at 1.5 rad/s (a hand's repeated pushes): under any gyro's full scale.
        assert_eq!(
            GyrCeiling::detect(&strides(&[1.5; 8], 100.0), 0.05, 4),
            None
        );
        assert!(GyrCeiling::detect(&strides(&[2.5; 8], 100.0), 0.05, 4).is_some());
        // Too few strides on the ceiling (3 of them above 9.1) for 4 runs.
        let few: Vec<f64> = vec![6.0, 7.0, 8.0, 9.5, 10.0, 11.0];
        assert_eq!(GyrCeiling::detect(&strides(&few, 9.1), 0.05, 4), None);
    }
}
