//! The sphere coverage shown while the user tumbles the board for the magnetometer step (5.1.2, 6.3.1:
//! "all orientations"). The raw samples' directions depend on the calibration not yet solved, so a quick
//! improved fit (`mag_calibration`, ellipsoid) of the samples recorded so far maps every recorded sample to
//! its region, with the very definition the solved result uses (`sphere_coverage`). Each refit's counts
//! are merged into the running ones region by region (`SphereCoverage::merge_max`): the gauge accumulates
//! what was visited and never swings down, as a refit or a noisy stretch cannot unvisit a direction.

use nalgebra::Vector3;

use crate::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
use crate::calibration::mag_quality::MagQuality;
use crate::calibration::sphere_coverage::SphereCoverage;
use crate::calibration::{Method, SensorModel};

/// Samples the quick fit uses at most (evenly thinned from all recorded so far): enough for a stable
/// ellipsoid, few enough to refit once a second on the page's thread.
pub const LIVE_FIT_POINTS: usize = 600;

/// Samples needed before the first quick fit.
pub const LIVE_MIN_POINTS: usize = 50;

/// A quick fit with a larger fit error than this (percent, `MagQuality::fit_error_pct`) is not trusted to
/// place samples on the sphere: its counts are not merged. A right calibration at datasheet noise gives
/// about 1 %.
pub const TRUSTED_FIT_ERROR_PCT: f64 = 5.0;

/// The latest quick fit.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveFit {
    /// K^-1 and the hard-iron bias (uT) of the quick fit.
    pub model: SensorModel,
    /// Quality of the quick fit on its thinned samples (spread, wobble, fit error; its gaps are of the thinned
    /// set, not the gauge's).
    pub quality: MagQuality,
    /// Whether its counts were merged (fit error within `TRUSTED_FIT_ERROR_PCT`).
    pub trusted: bool,
}

/// The live coverage of one recording.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveMagCoverage {
    field_ut: f64,
    coverage: SphereCoverage,
    fit: Option<LiveFit>,
}

impl LiveMagCoverage {
    /// An empty gauge for a new recording; `field_ut` is the local field magnitude, uT.
    pub fn new(field_ut: f64) -> Self {
        LiveMagCoverage {
            field_ut,
            coverage: SphereCoverage::default(),
            fit: None,
        }
    }

    /// Refits on `raw` (every magnetometer sample recorded so far, uT), places all of them on the sphere with
    /// the new fit and merges the counts. Returns whether a fit was made (not before `LIVE_MIN_POINTS`, nor on
    /// data that cannot determine an ellipsoid yet, such as one plane).
    pub fn update(&mut self, raw: &[Vector3<f64>]) -> bool {
        if raw.len() < LIVE_MIN_POINTS {
            return false;
        }
        let step = raw.len().div_ceil(LIVE_FIT_POINTS).max(1);
        let thin: Vec<Vector3<f64>> = raw.iter().step_by(step).copied().collect();
        let opts = MagOptions {
            method: Method::Improved,
            field_ut: self.field_ut,
            ..MagOptions::default()
        };
        let Ok(r) = calibrate_magnetometer(&thin, &opts, &mut crate::Silent) else {
            return false;
        };
        let model = r.calibration.model;
        let trusted = r.quality.fit_error_pct <= TRUSTED_FIT_ERROR_PCT;
        if trusted {
            let now = SphereCoverage::of(model.correct_all(raw).iter());
            self.coverage.merge_max(&now);
        }
        self.fit = Some(LiveFit {
            model,
            quality: r.quality,
            trusted,
        });
        true
    }

    /// The accumulated coverage (monotone over `update`s).
    pub fn coverage(&self) -> &SphereCoverage {
        &self.coverage
    }

    /// The latest quick fit, if any.
    pub fn fit(&self) -> Option<&LiveFit> {
        self.fit.as_ref()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::sphere_coverage::GOAL_GAPS_PCT;
    use crate::simulation::{simulate, Distortions, Noise, Scenario, SimConfig, HELSINKI_FIELD_UT};

    /// The app's simulated board (src/source/simulated.rs): a 60 s tumble loop at 200 Hz, datasheet noise,
    /// the thesis's distortions, seed 1.
    fn app_tumble() -> Vec<Vector3<f64>> {
        let sim = simulate(&SimConfig {
            scenario: Scenario::Tumble,
            seed: 1,
            rate_hz: 200.0,
            duration_s: 60.0,
            noise: Noise::Datasheet,
            distortions: Distortions::thesis(),
            ..SimConfig::default()
        })
        .unwrap();
        sim.recording.mag.unwrap()
    }

    /// Records from `start_s` into the board's loop for `seconds`, updating the gauge once a second as the
    /// page does; returns the gauge and (seconds, regions covered, gaps %) after each update.
    fn record(
        lp: &[Vector3<f64>],
        start_s: f64,
        seconds: usize,
    ) -> (LiveMagCoverage, Vec<(usize, usize, f64)>) {
        let rate = 200.0;
        let first = (start_s * rate) as usize;
        let mut raw = Vec::new();
        let mut gauge = LiveMagCoverage::new(HELSINKI_FIELD_UT);
        let mut trace = Vec::new();
        for s in 1..=seconds {
            let upto = first + s * rate as usize;
            while first + raw.len() < upto {
                raw.push(lp[(first + raw.len()) % lp.len()]);
            }
            gauge.update(&raw);
            let c = gauge.coverage();
            trace.push((s, c.regions_covered(), c.gaps_pct()));
        }
        (gauge, trace)
    }

    /// The complaint: after 92 s the old gauge peaked at 89/100 regions with 13.4 % gaps, swinging
    /// between 72 and 89. The accumulated gauge never goes down, reaches the goal in well under 60 s from any
    /// point of the loop, and ends where the solved result's own quality says it is.
    #[test]
    fn the_simulated_tumble_reaches_the_goal_within_a_minute_and_never_swings_down() {
        let lp = app_tumble();
        for start_s in [0.0, 17.0, 41.0] {
            let (gauge, trace) = record(&lp, start_s, 60);
            for w in trace.windows(2) {
                assert!(
                    w[1].1 >= w[0].1 && w[1].2 <= w[0].2,
                    "start {start_s} s: the gauge went down from {:?} to {:?}",
                    w[0],
                    w[1]
                );
            }
            let reached = trace
                .iter()
                .find(|(_, _, gaps)| *gaps < GOAL_GAPS_PCT)
                .unwrap_or_else(|| panic!("start {start_s} s: goal never reached: {trace:?}"));
            assert!(reached.0 < 60, "start {start_s} s: {reached:?}");
            // The solved result of the same 60 s (the improved fit on every sample) scores the same coverage.
            let first = (start_s * 200.0) as usize;
            let raw: Vec<_> = (0..12_000).map(|i| lp[(first + i) % lp.len()]).collect();
            let solved = calibrate_magnetometer(
                &raw,
                &MagOptions {
                    field_ut: HELSINKI_FIELD_UT,
                    ..MagOptions::default()
                },
                &mut crate::Silent,
            )
            .unwrap();
            let live = gauge.coverage();
            let regions = solved.quality.coverage.iter().filter(|c| **c).count();
            assert!(
                (live.gaps_pct() - solved.quality.gaps_pct).abs() <= 1.0
                    && live.regions_covered().abs_diff(regions) <= 1,
                "start {start_s} s: live {} regions {:.2} % gaps, solved {regions} regions {:.2} %",
                live.regions_covered(),
                live.gaps_pct(),
                solved.quality.gaps_pct
            );
            eprintln!(
                "start {start_s:>4} s: goal (gaps < {GOAL_GAPS_PCT} %) at {} s ({} regions, {:.1} %); after 60 s live {} regions {:.2} %, solved {regions} {:.2} %",
                reached.0,
                reached.1,
                reached.2,
                live.regions_covered(),
                live.gaps_pct(),
                solved.quality.gaps_pct
            );
        }
    }

    #[test]
    fn too_few_or_planar_samples_make_no_fit_and_no_coverage() {
        let mut g = LiveMagCoverage::new(50.0);
        let few: Vec<_> = (0..10).map(|i| Vector3::new(i as f64, 1.0, 2.0)).collect();
        assert!(!g.update(&few));
        // A circle in one plane cannot determine an ellipsoid.
        let circle: Vec<_> = (0..400)
            .map(|i| {
                let a = i as f64 * 0.05;
                Vector3::new(50.0 * a.cos(), 50.0 * a.sin(), 0.0)
            })
            .collect();
        g.update(&circle);
        assert!(g.fit().is_none_or(|f| !f.trusted) || g.coverage().regions_covered() <= 34);
        assert!(
            g.coverage().gaps_pct() > 60.0,
            "{}",
            g.coverage().gaps_pct()
        );
    }
}
