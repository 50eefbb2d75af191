//! Level-floor height constraint for foot-mounted navigation (the "height update" of Abdulrahim, Hide,
//! Moore and Hill 2012, "Using constraints for shoe mounted indoor pedestrian navigation").
//!
//! Zero-velocity updates bound velocity and tilt but leave height a random walk with a systematic part:
//! on the x-io NGIMU walks the foot gains about 1.5 cm of false height per stride whatever the filter
//! tuning, because a tilt error of a fraction of a degree about the lateral axis turns the stride length
//! into height. Indoors most strides begin and end on the same floor, so when a stance starts within
//! `max_step_m` of the height of the previous stance (its height after its first zero-velocity update:
//! `ZuptEskf::run` steps this after that update), the foot is taken to be back on that floor and its
//! height is reset to it while it stays still (`ZuptEskf::reset_height`, z only). A larger change (a
//! stair: 0.13 m or more per step) starts a new level, so stairs keep their climb.
//!
//! The assumption is stated, not hidden: a ramp that rises less than `max_step_m` per stride is flattened.
//! Not in the thesis (its table experiment, 6.6.4, never leaves the table: the hand-held preset leaves
//! this off).

use serde::{Deserialize, Serialize};

/// Settings of the level-floor constraint.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LevelFloorOptions {
    /// Largest height change between consecutive stances still taken as the same floor, m.
    pub max_step_m: f64,
    /// Standard deviation of the floor height given to the filter at each reset (every still sample), m.
    pub sigma_m: f64,
}

impl Default for LevelFloorOptions {
    /// 8 cm: above the false height a stride gains (about 1.5 cm), below a stair rise (13-20 cm).
    fn default() -> Self {
        LevelFloorOptions {
            max_step_m: 0.08,
            sigma_m: 0.01,
        }
    }
}

/// Decides, sample by sample, whether the foot stands on the floor of the previous stance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LevelFloor {
    pub opts: LevelFloorOptions,
    /// Height of the floor the foot last stood on, m.
    pub reference_m: f64,
    /// Whether the current stance is on that floor.
    level: bool,
    in_stance: bool,
    /// Height at the last still sample, m (becomes the reference when a new level ends).
    last_still_m: f64,
    /// Stances that started a new level (stairs, a step up or down).
    pub new_levels: usize,
}

impl LevelFloor {
    /// Starting on the floor at height `z0_m` (m), still or not.
    pub fn new(opts: LevelFloorOptions, z0_m: f64, still: bool) -> Self {
        LevelFloor {
            opts,
            reference_m: z0_m,
            level: still,
            in_stance: still,
            last_still_m: z0_m,
            new_levels: 0,
        }
    }

    /// Called at every sample with the stance flag and the current (predicted) height, m. Returns the
    /// floor height to constrain to, when this sample is still on the reference floor.
    pub fn step(&mut self, still: bool, z_m: f64) -> Option<f64> {
        if still && !self.in_stance {
            self.level = (z_m - self.reference_m).abs() <= self.opts.max_step_m;
            if !self.level {
                self.new_levels += 1;
            }
        }
        if !still && self.in_stance && !self.level {
            self.reference_m = self.last_still_m;
        }
        self.in_stance = still;
        (still && self.level).then_some(self.reference_m)
    }

    /// Called after the still sample's updates with the corrected height, m.
    pub fn settled(&mut self, z_m: f64) {
        self.last_still_m = z_m;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds stance runs at the given heights; returns the constraint seen at each run's first sample.
    fn walk(heights: &[f64]) -> (Vec<Option<f64>>, LevelFloor) {
        let mut f = LevelFloor::new(LevelFloorOptions::default(), 0.0, true);
        let mut seen = Vec::new();
        for &z in heights {
            f.step(false, z);
            seen.push(f.step(true, z));
            f.settled(z);
            f.step(true, z);
            f.settled(z);
        }
        (seen, f)
    }

    #[test]
    fn small_drift_is_pulled_back_to_the_floor() {
        // 1.5 cm of false height per stride: every stance is constrained to the starting floor.
        let (seen, f) = walk(&[0.015, 0.03, 0.045]);
        assert_eq!(seen, vec![Some(0.0), Some(0.0), Some(0.0)]);
        assert_eq!(f.new_levels, 0);
    }

    #[test]
    fn stairs_start_new_levels() {
        // Two 17 cm steps per stride, then a landing: each stride is a new level, the landing is level.
        let (seen, f) = walk(&[0.34, 0.68, 1.02, 1.03]);
        assert_eq!(seen, vec![None, None, None, Some(1.02)]);
        assert_eq!(f.new_levels, 3);
        assert!((f.reference_m - 1.02).abs() < 1e-12);
    }

    #[test]
    fn moving_samples_are_never_constrained() {
        let mut f = LevelFloor::new(LevelFloorOptions::default(), 0.0, false);
        assert_eq!(f.step(false, 0.0), None);
        assert_eq!(f.step(true, 0.01), Some(0.0));
    }
}
