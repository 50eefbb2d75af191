//! Heuristic drift elimination (HDE; Borenstein, Ojeda & Kwanmuang 2009): most indoor walking runs
//! along a building's few dominant directions (corridors at multiples of 90 degrees), so a stride that
//! runs straight and close to one of them is taken to run exactly along it, and the difference is heading
//! drift. Borenstein feeds that difference to a binary integral controller on the gyro's vertical bias; here
//! it is a heading update of the zero-velocity filter at the stance's end (the same row as the
//! magnetometer's, `ZuptEskf::update_heading_against`), so the filter's cross-covariance carries it to the
//! vertical gyro bias. Off by default (`TrackOptions::drift_elimination`): it is wrong wherever the walk
//! is not along dominant directions, which is why it only acts on strides that run straight (two in a row
//! within `straight_rad`) inside a narrow band about the axes.
//!
//! The building's axes are not known to the track: the first straight stride pair sets them (its heading
//! and every multiple of 90 degrees from it).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;

/// When a stride counts as walked along a dominant direction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HdeOptions {
    /// A stride within this angle of an axis is taken as along it, rad (10 deg). A physical bound: a
    /// foot-mounted filter drifts a few degrees per minute (issue 19's table, median 6.9 deg/min), so
    /// within the seconds between straight strides the heading cannot leave a 10-degree band; a walk at
    /// more than 10 degrees from every axis is left alone.
    pub band_rad: f64,
    /// Two consecutive strides whose headings differ by less than this walk straight, rad (5 deg): about
    /// three times the stride-to-stride heading scatter of a straight walk (1-2 deg RMS on the PyShoe
    /// trials' straight stretches); a turn changes heading by far more per stride.
    pub straight_rad: f64,
    /// Strides shorter than this (stamping, turning on the spot) have no heading worth the name, m.
    pub min_stride_m: f64,
    /// Standard deviation of the heading update, rad (2 deg): the stride heading's own scatter.
    pub sigma_rad: f64,
}

impl Default for HdeOptions {
    fn default() -> Self {
        HdeOptions {
            band_rad: 10f64.to_radians(),
            straight_rad: 5f64.to_radians(),
            min_stride_m: 0.4,
            sigma_rad: 2f64.to_radians(),
        }
    }
}

/// What one stance's stride said.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HdeVerdict {
    /// Along an axis: the filter may take `measured_rad` (the stride's heading) against `axis_rad`.
    Along { axis_rad: f64, measured_rad: f64 },
    /// The first straight stride pair: its heading sets the axes, no update.
    SetsAxes,
    /// Shorter than `min_stride_m` from the last stance that ended a stride (or the first stance): the
    /// stride goes on.
    Short,
    /// Not straight: its heading differs from the previous stride's by `straight_rad` or more.
    Turning,
    /// Straight but outside the band about every axis.
    OffAxis,
}

/// The stances' count, by verdict (`EskfTrack::drift_elimination`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct HdeCounts {
    /// Heading updates the filter took.
    pub taken: usize,
    /// Strides left alone: turning, off every axis, too short.
    pub turning: usize,
    pub off_axis: usize,
    pub short: usize,
}

impl std::fmt::Display for HdeCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} building-axis heading updates (heuristic drift elimination; {} strides turning, {} off every axis, {} too short)",
            self.taken, self.turning, self.off_axis, self.short
        )
    }
}

/// The angle `a` wrapped into [-pi, pi), rad.
fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (a + PI).rem_euclid(TAU) - PI
}

/// Follows the stances of one walk.
#[derive(Debug, Clone, Default)]
pub struct DriftElimination {
    opts: HdeOptions,
    /// Position at the previous stance's end, m.
    last_stance_m: Option<Vector3<f64>>,
    /// Heading of the previous stride, rad (None after a short one).
    last_stride_rad: Option<f64>,
    /// One of the building's axes, rad (the others are it plus multiples of 90 deg).
    axis_rad: Option<f64>,
    pub counts: HdeCounts,
}

impl DriftElimination {
    pub fn new(opts: HdeOptions) -> Self {
        DriftElimination {
            opts,
            ..Default::default()
        }
    }

    /// The options it judges by.
    pub fn opts(&self) -> &HdeOptions {
        &self.opts
    }

    /// A stance ended with the foot at `p_m` (world frame, z up): judges the stride since the previous one.
    pub fn stance(&mut self, p_m: &Vector3<f64>) -> HdeVerdict {
        let Some(prev) = self.last_stance_m else {
            self.last_stance_m = Some(*p_m);
            self.counts.short += 1;
            return HdeVerdict::Short;
        };
        let s = (p_m - prev).xy();
        if s.norm() < self.opts.min_stride_m {
            // One stance seen as several still runs (a rolling foot), or stamping: the stride goes on
            // from the last real stance.
            self.counts.short += 1;
            return HdeVerdict::Short;
        }
        self.last_stance_m = Some(*p_m);
        let heading = s.y.atan2(s.x);
        let before = self.last_stride_rad.replace(heading);
        let straight = before.is_some_and(|b| wrap(heading - b).abs() < self.opts.straight_rad);
        if !straight {
            self.counts.turning += 1;
            return HdeVerdict::Turning;
        }
        let Some(axis0) = self.axis_rad else {
            self.axis_rad = Some(heading);
            return HdeVerdict::SetsAxes;
        };
        // The nearest of axis0 + m * 90 deg.
        let m = (wrap(heading - axis0) / FRAC_PI_2).round();
        let axis = wrap(axis0 + m * FRAC_PI_2);
        if wrap(heading - axis).abs() >= self.opts.band_rad {
            self.counts.off_axis += 1;
            return HdeVerdict::OffAxis;
        }
        HdeVerdict::Along {
            axis_rad: axis,
            measured_rad: heading,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walk(hde: &mut DriftElimination, headings_deg: &[f64]) -> Vec<HdeVerdict> {
        let mut p = Vector3::zeros();
        let mut out = vec![hde.stance(&p)];
        for h in headings_deg {
            let a = h.to_radians();
            p += Vector3::new(a.cos(), a.sin(), 0.0) * 0.7;
            out.push(hde.stance(&p));
        }
        out
    }

    #[test]
    fn straight_strides_near_an_axis_are_taken_turns_and_diagonals_are_not() {
        let mut hde = DriftElimination::new(HdeOptions::default());
        // Corridor east at 20 deg (sets the axes), a drift to 23 deg, a turn left, north (110 deg),
        // then a diagonal at 65 deg (45 deg off both axes).
        let v = walk(
            &mut hde,
            &[20.0, 20.5, 23.0, 60.0, 110.0, 111.0, 65.0, 66.0],
        );
        assert_eq!(v[0], HdeVerdict::Short);
        assert_eq!(v[1], HdeVerdict::Turning); // no stride before it
        assert_eq!(v[2], HdeVerdict::SetsAxes);
        match v[3] {
            HdeVerdict::Along {
                axis_rad,
                measured_rad,
            } => {
                assert!((axis_rad.to_degrees() - 20.5).abs() < 1e-9);
                assert!((measured_rad.to_degrees() - 23.0).abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(v[4], HdeVerdict::Turning);
        assert_eq!(v[5], HdeVerdict::Turning);
        match v[6] {
            HdeVerdict::Along { axis_rad, .. } => {
                assert!((axis_rad.to_degrees() - 110.5).abs() < 1e-9)
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(v[7], HdeVerdict::Turning);
        assert_eq!(v[8], HdeVerdict::OffAxis);
        assert_eq!(
            hde.counts,
            HdeCounts {
                taken: 0,
                turning: 4,
                off_axis: 1,
                short: 1
            }
        );
    }

    #[test]
    fn axes_wrap_across_the_half_turn() {
        let mut hde = DriftElimination::new(HdeOptions::default());
        // Westward at 178 deg, then -179 deg (3 deg further on): the same axis across +-180.
        let v = walk(&mut hde, &[178.0, 178.0, -179.0]);
        match v[3] {
            HdeVerdict::Along {
                axis_rad,
                measured_rad,
            } => {
                assert!((wrap(measured_rad - axis_rad).to_degrees() - 3.0).abs() < 1e-9);
                assert!((wrap(axis_rad - 178f64.to_radians())).abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
    }
}
