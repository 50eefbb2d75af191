//! Heuristic drift elimination (HDE; Borenstein, Ojeda & Kwanmuang 2009): most indoor walking runs
//! along a building's few dominant directions (corridors at multiples of 90 degrees), so a stride that
//! runs straight and close to one of them is taken to run exactly along it, and the difference is heading
//! drift. Borenstein feeds that difference to a binary integral controller on the gyro's vertical bias; here
//! it is a heading update of the zero-velocity filter at the stance's end (the same row as the
//! magnetometer's, `ZuptEskf::update_heading_against`), so the filter's cross-covariance carries it to the
//! vertical gyro bias. Off by default (`TrackOptions::drift_elimination`): it is wrong wherever the walk
//! is not along dominant directions, which is why it only acts on strides that run straight (three in a
//! row, each within `straight_rad` of the one before) inside a narrow band about the axes.
//!
//! The building's axes are not known to the track: the first straight stretch (`min_straight_strides`)
//! sets them (its last stride's heading and every multiple of 90 degrees from it). Offline tracks then take
//! a smoothing pass (`straighten`), our addition: the forward updates turn heading only from a stance on,
//! while the strides already walked keep the error they were walked with; the pass turns them onto the
//! axes as well.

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
    /// three times a stride heading's scatter (its error against Vicon's on the PyShoe trials: 0.6-3.2 deg
    /// RMS, median 1.4, `examples/heading_drift`); a turn changes heading by far more per stride.
    pub straight_rad: f64,
    /// Strides shorter than this (stamping, turning on the spot) have no heading worth the name, m.
    pub min_stride_m: f64,
    /// A stride is judged only once this many strides in a row (it included) walk straight: a corridor
    /// is longer than a stride or two, and a curve back to the start may hold two strides alike (3).
    pub min_straight_strides: usize,
    /// Standard deviation of the heading update, rad (2 deg): the stride heading's own scatter.
    pub sigma_rad: f64,
}

impl Default for HdeOptions {
    fn default() -> Self {
        HdeOptions {
            band_rad: 10f64.to_radians(),
            straight_rad: 5f64.to_radians(),
            min_stride_m: 0.4,
            min_straight_strides: 3,
            sigma_rad: 2f64.to_radians(),
        }
    }
}

/// What one stance's stride said.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum HdeVerdict {
    /// Along an axis: the filter may take `measured_rad` (the stride's heading) against `axis_rad`.
    Along { axis_rad: f64, measured_rad: f64 },
    /// The first straight stretch: its heading sets the axes, no update.
    SetsAxes,
    /// Shorter than `min_stride_m` from the last stance that ended a stride (or the first stance): the
    /// stride goes on.
    Short,
    /// Not straight: its heading differs from the previous stride's by `straight_rad` or more, or fewer
    /// than `min_straight_strides` in a row are straight.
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
    /// Strides along an axis that set the smoothing pass's correction (`straighten`; 0 forward-only).
    #[serde(default)]
    pub straightened: usize,
}

impl std::fmt::Display for HdeCounts {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} building-axis heading updates (heuristic drift elimination; {} strides turning, {} off every axis, {} too short; {} strides on an axis straighten the smoothed path)",
            self.taken, self.turning, self.off_axis, self.short, self.straightened
        )
    }
}

/// The angle `a` wrapped into [-pi, pi), rad.
fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    (a + PI).rem_euclid(TAU) - PI
}

/// Follows the stances of one walk.
/// Deviation from Borenstein: a Kalman heading update instead of his binary bias controller (the filter
/// already carries the vertical bias and its covariance).
#[derive(Debug, Clone, Default)]
pub struct DriftElimination {
    opts: HdeOptions,
    /// Position at the previous stance's end, m.
    last_stance_m: Option<Vector3<f64>>,
    /// Heading of the previous stride, rad.
    last_stride_rad: Option<f64>,
    /// Strides in a row, the last included, each within `straight_rad` of the one before.
    straight_run: usize,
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
        self.straight_run = if straight { self.straight_run + 1 } else { 1 };
        if self.straight_run < self.opts.min_straight_strides.max(2) {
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

/// The smoothing pass over a finished track (offline tracks, after the forward filter's updates and the
/// RTS pass): its strides are judged again, and each one along an axis gives the heading error left at
/// its middle, delta_i = stride heading - axis; delta(t) is interpolated linearly between them (held
/// before the first and after the last) and every step of the path, p_k - p_k-1, is turned about the
/// vertical by -delta at the step's middle, and each velocity by -delta at its sample. The forward updates
/// can only turn the heading from a stance on; this puts the strides already walked on the axis too.
/// Returns how many strides set the correction.
pub fn straighten(
    t_s: &[f64],
    position_m: &mut [Vector3<f64>],
    velocity_mps: &mut [Vector3<f64>],
    stance: &[bool],
    opts: &HdeOptions,
) -> usize {
    let n = t_s.len().min(position_m.len()).min(stance.len());
    let mut judge = DriftElimination::new(*opts);
    let mut knots: Vec<(f64, f64)> = Vec::new();
    let mut anchor_t: Option<f64> = None;
    for k in 0..n {
        let ends = stance[k] && !stance.get(k + 1).copied().unwrap_or(false);
        if !ends {
            continue;
        }
        let verdict = judge.stance(&position_m[k]);
        if verdict == HdeVerdict::Short {
            anchor_t.get_or_insert(t_s[k]);
            continue;
        }
        if let (
            HdeVerdict::Along {
                axis_rad,
                measured_rad,
            },
            Some(t0),
        ) = (verdict, anchor_t)
        {
            knots.push((0.5 * (t0 + t_s[k]), wrap(measured_rad - axis_rad)));
        }
        anchor_t = Some(t_s[k]);
    }
    if knots.is_empty() {
        return 0;
    }
    let delta = |t: f64| -> f64 {
        let i = knots.partition_point(|&(tk, _)| tk <= t);
        if i == 0 {
            knots[0].1
        } else if i == knots.len() {
            knots[knots.len() - 1].1
        } else {
            let ((ta, da), (tb, db)) = (knots[i - 1], knots[i]);
            da + (db - da) * (t - ta) / (tb - ta)
        }
    };
    // v turned about the vertical by -angle.
    let turn = |v: Vector3<f64>, angle: f64| {
        let (s, c) = (-angle).sin_cos();
        Vector3::new(c * v.x - s * v.y, s * v.x + c * v.y, v.z)
    };
    let mut prev = position_m[0];
    for k in 1..n {
        let step = position_m[k] - prev;
        prev = position_m[k];
        // The step from k-1 to k, turned by the correction at its middle.
        position_m[k] = position_m[k - 1] + turn(step, delta(0.5 * (t_s[k - 1] + t_s[k])));
    }
    for (v, &t) in velocity_mps.iter_mut().zip(t_s) {
        *v = turn(*v, delta(t));
    }
    knots.len()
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
        // Corridor east at about 20 deg (three straight strides set the axes), a drift to 23 deg, a turn
        // left, north (110 deg: three straight again), then a diagonal at 65 deg (45 deg off both axes).
        let v = walk(
            &mut hde,
            &[
                20.0, 20.5, 20.2, 23.0, 60.0, 110.0, 111.0, 110.5, 65.0, 66.0, 65.5,
            ],
        );
        assert_eq!(v[0], HdeVerdict::Short);
        assert_eq!(v[1], HdeVerdict::Turning); // no stride before it
        assert_eq!(v[2], HdeVerdict::Turning); // two in a row are not yet a corridor
        assert_eq!(v[3], HdeVerdict::SetsAxes);
        match v[4] {
            HdeVerdict::Along {
                axis_rad,
                measured_rad,
            } => {
                assert!((axis_rad.to_degrees() - 20.2).abs() < 1e-9);
                assert!((measured_rad.to_degrees() - 23.0).abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
        for i in [5, 6, 7] {
            assert_eq!(v[i], HdeVerdict::Turning, "stride {i}");
        }
        match v[8] {
            HdeVerdict::Along { axis_rad, .. } => {
                assert!((axis_rad.to_degrees() - 110.2).abs() < 1e-9)
            }
            other => panic!("{other:?}"),
        }
        assert_eq!(v[9], HdeVerdict::Turning);
        assert_eq!(v[10], HdeVerdict::Turning);
        assert_eq!(v[11], HdeVerdict::OffAxis);
        assert_eq!(
            hde.counts,
            HdeCounts {
                taken: 0,
                turning: 7,
                off_axis: 1,
                short: 1,
                straightened: 0
            }
        );
    }

    #[test]
    fn a_stride_too_short_does_not_break_a_corridor() {
        let mut hde = DriftElimination::new(HdeOptions::default());
        let mut p = Vector3::zeros();
        hde.stance(&p);
        let mut verdicts = Vec::new();
        for k in 0..4 {
            p.x += 0.7;
            verdicts.push(hde.stance(&p));
            if k == 1 {
                // The same stance seen as a second still run 2 cm on.
                p.x += 0.02;
                verdicts.push(hde.stance(&p));
            }
        }
        assert_eq!(
            verdicts,
            [
                HdeVerdict::Turning,
                HdeVerdict::Turning,
                HdeVerdict::Short,
                HdeVerdict::SetsAxes,
                HdeVerdict::Along {
                    axis_rad: 0.0,
                    measured_rad: 0.0
                }
            ]
        );
    }

    #[test]
    fn straighten_puts_a_drifting_corridor_walk_on_its_axis() {
        // Twelve 0.7 m strides, 20 samples each, the last still; the heading drifts 0.5 deg per stride
        // (the track curves), as a gyro bias would turn it.
        let (per, strides) = (20, 12);
        let mut t_s = vec![0.0];
        let mut p = vec![Vector3::zeros()];
        let mut stance = vec![true];
        for i in 0..strides {
            let a = (0.5 * i as f64).to_radians();
            for j in 1..=per {
                let q =
                    *p.last().unwrap() + Vector3::new(a.cos(), a.sin(), 0.0) * (0.7 / per as f64);
                p.push(q);
                t_s.push(t_s.last().unwrap() + 0.05);
                stance.push(j == per);
            }
        }
        let heading = |p: &[Vector3<f64>], i: usize| {
            let d = (p[(i + 1) * per] - p[i * per]).xy();
            d.y.atan2(d.x).to_degrees()
        };
        assert!((heading(&p, 11) - heading(&p, 2) - 4.5).abs() < 1e-9);
        // Velocity along each step (m/s), as the filter's would be.
        let mut v: Vec<Vector3<f64>> = (0..p.len())
            .map(|k| (p[k.max(1)] - p[k.max(1) - 1]) / 0.05)
            .collect();
        let knots = straighten(&t_s, &mut p, &mut v, &stance, &HdeOptions::default());
        // Strides 1 and 2 make the first straight stretch with stride 0 (the axis: stride 2's 1.0 deg);
        // strides 3..11 set the correction.
        assert_eq!(knots, 9);
        // Between knots (stride middles) the correction is the drift itself; the first and last knots'
        // strides hold it constant over their outer half (0.0625 deg of the 0.5 deg per stride).
        for i in 3..=11 {
            let tol = if i == 3 || i == 11 { 0.07 } else { 1e-6 };
            assert!(
                (heading(&p, i) - 1.0).abs() < tol,
                "stride {i}: {}",
                heading(&p, i)
            );
        }
        // The velocities turn with the path: over a stride their mean runs along the axis too (each turned
        // at its sample, half a step from its step's middle: 0.0125 deg of the drift's 0.5 deg per stride).
        for i in 4..=10 {
            let m: Vector3<f64> = v[i * per + 1..=(i + 1) * per].iter().sum();
            let h = m.y.atan2(m.x).to_degrees();
            assert!((h - 1.0).abs() < 0.02, "velocity over stride {i}: {h} deg");
        }
    }

    #[test]
    fn axes_wrap_across_the_half_turn() {
        let mut hde = DriftElimination::new(HdeOptions::default());
        // Westward at 178.5 deg, then -179 deg (2.5 deg further on): the same axis across +-180.
        let v = walk(&mut hde, &[178.0, 178.0, 178.5, -179.0]);
        match v[4] {
            HdeVerdict::Along {
                axis_rad,
                measured_rad,
            } => {
                assert!((wrap(measured_rad - axis_rad).to_degrees() - 2.5).abs() < 1e-9);
                assert!((wrap(axis_rad - 178.5f64.to_radians())).abs() < 1e-9);
            }
            other => panic!("{other:?}"),
        }
    }
}
