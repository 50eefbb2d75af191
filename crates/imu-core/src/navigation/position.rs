//! Position from a recording: the facade over the thesis pipeline (`thesis_pipeline`, drifts) and the
//! zero-velocity-aided error-state filter (`zupt_eskf`, the default), with the stance detector, the
//! track's summary (distance travelled, end-point distance from the start) and the drift budget.

use crate::calibration::{CalibrationSet, SensorKind};
use crate::io::gyro_stamp::GyroStamp;
use crate::io::recording::{Recording, RecordingError};
use crate::math::quadrature::Rule;
use crate::navigation::adaptive_threshold::{AdaptiveThresholdOptions, ThresholdChoice};
use crate::navigation::drift_budget::{drift_budget, DriftBudget, DriftInputs};
use crate::navigation::drift_elimination::{HdeCounts, HdeOptions};
pub use crate::navigation::gyro_saturation::{GyrSaturationOptions, SaturationReport};
use crate::navigation::level_floor::LevelFloorOptions;
use crate::navigation::mag_heading::MagCounts;
use crate::navigation::magnetic_north::MagneticNorth;
use crate::navigation::stance_detector::{
    detect_stances, stance_onsets, Detector, StanceDetection, StanceOptions, MIN_SWING_S,
};
use crate::navigation::thesis_pipeline::{thesis_track, RotationForm, ThesisError, ThesisOptions};
use crate::navigation::track_metrics;
use crate::navigation::zupt_eskf::{self, EskfNoise, EskfOptions};
use crate::progress::Progress;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// Which algorithm turns the recording into positions.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackMethod {
    /// The thesis (5.2, 5.4): gravity removal and double integration, no correction.
    Thesis,
    /// Zero-velocity-aided 15-state error-state Kalman filter.
    #[default]
    Zupt,
}

impl TrackMethod {
    pub fn as_str(self) -> &'static str {
        match self {
            TrackMethod::Thesis => "thesis",
            TrackMethod::Zupt => "zupt",
        }
    }
}

impl std::str::FromStr for TrackMethod {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s.to_ascii_lowercase().as_str() {
            "thesis" => Ok(TrackMethod::Thesis),
            "zupt" | "eskf" => Ok(TrackMethod::Zupt),
            other => Err(format!("unknown method '{other}': use 'thesis' or 'zupt'")),
        }
    }
}

/// Everything `track` can be told.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrackOptions {
    pub method: TrackMethod,
    /// Stance detector (used by both methods: the filter's updates, the thesis pipeline's rest period).
    pub detector: Detector,
    /// Detector threshold gamma (an override); `None`: the mode's (`mode_threshold`), else chosen from the
    /// recording (`adaptive`).
    pub threshold: Option<f64>,
    /// The mounting mode's fixed gamma, used when `threshold` is `None` (`hand_held`: a board on a table is
    /// truly still, so no choice from the recording is needed); `None`: chosen from the recording.
    #[serde(default)]
    pub mode_threshold: Option<f64>,
    /// How the threshold is chosen from the recording when `threshold` is `None`.
    #[serde(default)]
    pub adaptive: AdaptiveThresholdOptions,
    /// Rauch-Tung-Striebel forward-backward smoothing (offline tracks); false: forward filter only.
    #[serde(default = "smooth_by_default")]
    pub smooth: bool,
    /// Detector window, samples.
    pub window: usize,
    /// Detector noise figures: accelerometer (m/s^2) and gyrometer (rad/s) standard deviations.
    pub detector_sigma_a_mps2: f64,
    pub detector_sigma_w_rad_s: f64,
    /// Shortest still period kept, s.
    pub min_still_s: f64,
    /// Moving gaps shorter than this between still periods get zero-velocity updates too, s
    /// (`StanceOptions::min_gap_s`; 0: off, the cross-validated default).
    #[serde(default = "crate::navigation::stance_detector::default_min_gap_s")]
    pub min_gap_s: f64,
    /// Filter noise settings.
    pub noise: EskfNoise,
    /// Zero-angular-rate pseudo-measurement while still (off by default: a foot rolls while in stance).
    pub zero_rate: bool,
    /// Heading hold in stance, rad/s (`EskfOptions::yaw_rate_hold_rad_s`); `None`: off.
    #[serde(default)]
    pub yaw_rate_hold_rad_s: Option<f64>,
    /// Floor of the initial gyro-bias uncertainty, rad/s (raised to the initial estimate's own scatter).
    pub gyr_bias_floor_rad_s: f64,
    /// Initial alignment over at most this many samples of the first still run; 0: all of it
    /// (`EskfOptions::align_samples`).
    #[serde(default)]
    pub align_samples: usize,
    /// Initial gyro bias from the mean rate at the start (false: zero; `EskfOptions::gyro_bias_from_rest`).
    #[serde(default)]
    pub gyro_bias_from_rest: bool,
    /// Zero-velocity updates leave heading alone (`EskfOptions::zupt_leaves_yaw`); false: the optimal update.
    #[serde(default)]
    pub zupt_leaves_yaw: bool,
    /// ... and the vertical gyro bias (`EskfOptions::zupt_leaves_yaw_bias`).
    #[serde(default)]
    pub zupt_leaves_yaw_bias: bool,
    /// Two-sample attitude step with the coning term (`EskfOptions::coning`); false: the end sample.
    #[serde(default)]
    pub coning: bool,
    /// What a gyro sample stands for (`EskfOptions::gyro_stamp`): the source's declaration
    /// (`io::import::Format::gyro_stamp`, set with `declared_by`); `None`: not declared, the interval mean
    /// (the filter's end-sample step as it always was).
    #[serde(default)]
    pub gyro_stamp: Option<GyroStamp>,
    /// Heading from the magnetometer where the field is clean: `None` = when a magnetometer calibration
    /// is given, `Some(true)` = whenever the recording has a magnetometer, `Some(false)` = never.
    pub magnetometer: Option<bool>,
    /// Heuristic drift elimination against building axes (`drift_elimination.rs`, Borenstein 2009);
    /// `None`: off, the default (it is wrong where a walk is not along dominant directions).
    #[serde(default)]
    pub drift_elimination: Option<HdeOptions>,
    /// Level-floor height resets at stances (`level_floor.rs`, foot-mounted walking indoors); `None`: off.
    #[serde(default)]
    pub level_floor: Option<LevelFloorOptions>,
    /// A saturated gyro (`gyro_saturation`): where the recording's gyro sits on a ceiling it hits stride
    /// after stride, the filter widens the attitude's uncertainty about that axis; `None`: off.
    #[serde(default = "saturation_by_default")]
    pub gyr_saturation: Option<GyrSaturationOptions>,
    /// The gyro full scale the recording's source declares, rad/s (`with_full_scale`): a ceiling is then
    /// only where the rate reaches it (within `GyrSaturationOptions::band`); `None`: not declared, the
    /// ceiling rule of `gyro_saturation` decides from the recording.
    #[serde(default)]
    pub gyro_full_scale_rad_s: Option<f64>,
    /// Thesis pipeline: quadrature of 3.5 and the form of the rotation.
    pub quadrature: Rule,
    pub rotation: RotationForm,
    /// Residual biases assumed for the drift budget: accelerometer m/s^2, gyrometer rad/s.
    pub residual_acc_bias_mps2: f64,
    pub residual_gyr_bias_rad_s: f64,
}

fn smooth_by_default() -> bool {
    true
}

/// On, with the leave-one-session-out choice over the PyShoe trials (`benches/position_cv.rs`): a side
/// hit by 4 runs within 5 % of its extreme is a ceiling, and the rate it did not read spreads by 1 rad/s.
fn saturation_by_default() -> Option<GyrSaturationOptions> {
    Some(GyrSaturationOptions {
        band: 0.05,
        min_runs: 4,
        sigma_rad_s: 1.0,
    })
}

impl Default for TrackOptions {
    fn default() -> Self {
        let s = StanceOptions::default();
        TrackOptions {
            method: TrackMethod::Zupt,
            detector: s.detector,
            threshold: None,
            mode_threshold: None,
            adaptive: s.adaptive,
            smooth: true,
            window: s.window,
            detector_sigma_a_mps2: s.sigma_a_mps2,
            detector_sigma_w_rad_s: s.sigma_w_rad_s,
            min_still_s: s.min_still_s,
            min_gap_s: s.min_gap_s,
            // 3 mm/s zero-velocity sigma and 0.035 m/s^2/sqrt(Hz) accelerometer noise (PyShoe's 0.5 m/s^2
            // per sample at 200 Hz; its zero-velocity sigma is 10 mm/s, the other value in the grid): the
            // leave-one-session-out choice over the PyShoe trials, each also run with a 20 s wait before
            // and after (`benches/position_cv.rs`).
            // A rolling foot's pivot 5 cm (1 sigma per axis) from the IMU (`EskfNoise::pivot_lever_m`): the
            // leave-one-session-out choice among 0, 5 and 10 cm (a foot's reach).
            noise: EskfNoise {
                zero_velocity_mps: 0.003,
                acc_mps2_per_sqrt_hz: 0.035,
                pivot_lever_m: 0.05,
                ..EskfNoise::default()
            },
            zero_rate: false,
            yaw_rate_hold_rad_s: None,
            gyr_bias_floor_rad_s: EskfOptions::default().init_gyr_bias_rad_s,
            // The whole first still run and a zero initial gyro bias (as PyShoe): the leave-one-session-out
            // choice (`benches/position_cv.rs`); the mean rate of a foot's "still" start is no bias.
            align_samples: 0,
            gyro_bias_from_rest: false,
            zupt_leaves_yaw: false,
            zupt_leaves_yaw_bias: false,
            coning: false,
            gyro_stamp: None,
            magnetometer: None,
            drift_elimination: None,
            level_floor: Some(LevelFloorOptions::default()),
            gyr_saturation: saturation_by_default(),
            gyro_full_scale_rad_s: None,
            quadrature: Rule::Trapezoid,
            rotation: RotationForm::SmallAngle,
            // 1 mg and 0.01 deg/s: what a good six-position / still-bias calibration leaves.
            residual_acc_bias_mps2: 1e-3 * crate::navigation::strapdown::G_MPS2,
            residual_gyr_bias_rad_s: 0.01_f64.to_radians(),
        }
    }
}

impl TrackOptions {
    /// For a board moved by hand on a table with stops (thesis 6.6.4): the foot-mounted defaults expect
    /// hundreds of deg/s between stances; a hand moves slowly and smoothly, so the window is long (about
    /// 0.5 s at 200 Hz), the threshold low, and the board really is still (zero angular rate applies).
    pub fn hand_held() -> Self {
        TrackOptions {
            detector: Detector::Shoe,
            mode_threshold: Some(300.0),
            window: 101,
            min_still_s: 0.3,
            zero_rate: true,
            noise: EskfNoise {
                zero_rate_rad_s: 0.01,
                ..EskfNoise::default()
            },
            // A hand may lift the board between stops: no floor is assumed.
            level_floor: None,
            // A board on a table is truly still at the start: level over all of it, take the bias from it.
            align_samples: 0,
            gyro_bias_from_rest: true,
            ..TrackOptions::default()
        }
    }

    /// These options with the gyro sample convention the recording's source declares
    /// (`io::import::Format::gyro_stamp`, `simulation::Scenario::gyro_stamp`), unless one is already set (an
    /// override); `None` (a source that does not say) leaves the fallback, the interval mean.
    pub fn declared_by(self, stamp: Option<GyroStamp>) -> Self {
        TrackOptions {
            gyro_stamp: self.gyro_stamp.or(stamp),
            ..self
        }
    }

    /// These options with the gyro full scale the recording's source declares
    /// (`io::provenance::declared_gyro_full_scale_rad_s`), unless one is already set.
    pub fn with_full_scale(self, full_scale_rad_s: Option<f64>) -> Self {
        TrackOptions {
            gyro_full_scale_rad_s: self.gyro_full_scale_rad_s.or(full_scale_rad_s),
            ..self
        }
    }

    /// The filter settings these options imply (`zupt_eskf::run`).
    pub fn eskf(&self) -> EskfOptions {
        EskfOptions {
            noise: self.noise,
            zero_rate: self.zero_rate,
            yaw_rate_hold_rad_s: self.yaw_rate_hold_rad_s,
            init_gyr_bias_rad_s: self.gyr_bias_floor_rad_s,
            align_samples: self.align_samples,
            gyro_bias_from_rest: self.gyro_bias_from_rest,
            zupt_leaves_yaw: self.zupt_leaves_yaw,
            zupt_leaves_yaw_bias: self.zupt_leaves_yaw_bias,
            coning: self.coning,
            gyro_stamp: self.gyro_stamp.unwrap_or(GyroStamp::IntervalMean),
            level_floor: self.level_floor,
            smooth: self.smooth,
            drift_elimination: self.drift_elimination,
            ..EskfOptions::default()
        }
    }

    /// The stance detector settings these options imply.
    pub fn stance(&self) -> StanceOptions {
        StanceOptions {
            detector: self.detector,
            threshold: self.threshold.or(self.mode_threshold),
            window: self.window,
            sigma_a_mps2: self.detector_sigma_a_mps2,
            sigma_w_rad_s: self.detector_sigma_w_rad_s,
            min_still_s: self.min_still_s,
            min_gap_s: self.min_gap_s,
            adaptive: self.adaptive,
            ..StanceOptions::default()
        }
    }
}

/// Why a track could not be computed, said so the user knows what to do.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum TrackError {
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error(
        "the recording has {0} samples: record at least 2 seconds, starting with the board still"
    )]
    TooShort(usize),
    #[error("the thesis pipeline could not run: {0}")]
    Thesis(#[from] ThesisError),
    #[error("the tracking was cancelled")]
    Cancelled,
    /// The integration left the finite numbers: no sensor reads what made it so.
    #[error(
        "the track could not be computed: it became infinite or undefined. The recording{} reads up to {acc_mps2:.3e} m/s^2 and {gyr_rad_s:.3e} rad/s (the most extreme reading at {t_s:.2} s), where an MPU-9250 reads at most {:.0} m/s^2 and {:.1} rad/s: {}",
        if *calibrated { " with the calibration applied" } else { "" },
        MPU9250_ACC_FULL_SCALE_MPS2,
        MPU9250_GYR_FULL_SCALE_RAD_S,
        if *calibrated { "check the calibration (track without it to compare), the file's units, and that neither is corrupted" } else { "check the file's units and that it is not corrupted" }
    )]
    Diverged {
        /// Whether a calibration was applied first (it may be the cause).
        calibrated: bool,
        /// Time of the most extreme reading against an MPU-9250's full scale (the likely cause; the
        /// smoother spreads a non-finite state back to the start), s since the first sample.
        t_s: f64,
        /// The largest accelerometer reading on any axis, m/s^2.
        acc_mps2: f64,
        /// The largest gyrometer reading on any axis, rad/s.
        gyr_rad_s: f64,
    },
}

/// An MPU-9250's widest accelerometer range, +-16 g, m/s^2 (`TrackError::Diverged` measures readings by it).
const MPU9250_ACC_FULL_SCALE_MPS2: f64 = 16.0 * 9.80665;
/// An MPU-9250's widest gyro range, +-2000 deg/s, rad/s.
const MPU9250_GYR_FULL_SCALE_RAD_S: f64 = 2000.0 * std::f64::consts::PI / 180.0;

/// Why a track cannot be turned north-up (`Track::turn_north_up`).
#[derive(Debug, Error, Clone, PartialEq)]
pub enum NorthUpError {
    #[error(
        "north-up needs the magnetometer: track with a magnetometer calibration applied, or turn the magnetometer on for a recording whose magnetometer is calibrated already (as x-io's CalInertialAndMag files)"
    )]
    NoMagnetometer,
    /// The start's field was not confirmed by a later stance (`MagneticNorth::sentence` says so).
    #[error("{0}")]
    Unconfirmed(String),
}

/// The summary line of a track.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrackSummary {
    pub method: TrackMethod,
    /// Path length, m.
    pub distance_m: f64,
    /// Distance of the last position from the first, m.
    pub end_to_start_m: f64,
    /// Height gained, m.
    pub climb_m: f64,
    /// s.
    pub duration_s: f64,
    /// Fraction of samples flagged still.
    pub stance_fraction: f64,
    /// Number of still runs detected (the periods of zero-velocity updates; a foot's stance may show as
    /// several when it rolls).
    #[serde(default)]
    pub stances: usize,
    /// Number of stance periods, one per footfall: the runs of T < gamma joined across moving gaps
    /// shorter than a swing (`MIN_SWING_S`; `stance_detector::footfalls`).
    #[serde(default)]
    pub stance_periods: usize,
    /// The detector threshold used and why (chosen from the recording, or the user's override).
    #[serde(default)]
    pub threshold: Option<ThresholdChoice>,
    /// Whether the track is RTS-smoothed (forward-backward, offline) or forward-only.
    #[serde(default)]
    pub smoothed: bool,
    /// Magnetometer heading updates applied, one per clean stance (0 when heading is unobservable: no
    /// clean magnetometer).
    pub heading_updates: usize,
    /// The magnetometer's stances: updates taken and stances refused, by reason (all zero without one).
    #[serde(default)]
    pub heading: MagCounts,
    /// Magnetic north from the start's field, when the magnetometer was used (`magnetic_north`): the
    /// track can be drawn north-up once a later stance confirmed it.
    #[serde(default)]
    pub north: Option<MagneticNorth>,
    /// Heuristic drift elimination's strides, when on (`None`: off).
    #[serde(default)]
    pub drift_elimination: Option<HdeCounts>,
    /// Level-floor height updates applied, one per still sample once its floor is known (0 when off or
    /// for the thesis pipeline).
    #[serde(default)]
    pub height_resets: usize,
    /// Time until 1 m off without aiding, from the recording's own still-period noise and the assumed
    /// residual biases.
    pub drift_budget: DriftBudget,
    /// A saturated gyro the filter allowed for (`gyro_saturation`; `None`: none found, or the rule off).
    #[serde(default)]
    pub gyr_saturation: Option<SaturationReport>,
}

impl TrackSummary {
    /// What to tell the user when no magnetometer heading update was applied: zero-velocity updates
    /// make tilt observable but not yaw, so the path's heading is arbitrary (it starts at zero).
    pub fn heading_note(&self) -> Option<&'static str> {
        (self.heading_updates == 0).then_some(
            if self.drift_elimination.is_some_and(|c| c.taken > 0) {
                "heading: held to the first straight stretch's axes (heuristic drift elimination), not to north"
            } else {
                "heading: unobservable without a clean, calibrated magnetometer (zero-velocity updates fix tilt, not yaw)"
            },
        )
    }
}

impl std::fmt::Display for TrackSummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} ({}): distance travelled {:.3} m, end point {:.3} m from the start, climb {:.3} m over {:.1} s, {} still runs ({:.0}% still), {} stances once runs closer than a swing ({} s) are joined, {}, {} level-floor height updates (one per still sample on a known floor); drift budget{}: {}",
            self.method.as_str(),
            if self.smoothed { "smoothed forward-backward" } else { "forward only" },
            self.distance_m,
            self.end_to_start_m,
            self.climb_m,
            self.duration_s,
            self.stances,
            100.0 * self.stance_fraction,
            self.stance_periods,
            MIN_SWING_S,
            self.heading,
            self.height_resets,
            match self.method {
                TrackMethod::Zupt => " of free integration (what each stride's zero-velocity updates bound)",
                TrackMethod::Thesis => " of free integration",
            },
            self.drift_budget
        )?;
        if let Some(c) = self.drift_elimination {
            write!(f, "; {c}")?;
        }
        if let Some(n) = self.north {
            write!(f, "; {}", n.sentence())?;
        }
        if let Some(s) = &self.gyr_saturation {
            write!(f, "; {s}")?;
        }
        Ok(())
    }
}

/// A computed track.
#[derive(Debug, Clone, PartialEq)]
pub struct Track {
    /// s.
    pub t_s: Vec<f64>,
    /// World frame, z up, starting at the origin; heading arbitrary (zero) unless the magnetometer is used.
    pub position_m: Vec<Vector3<f64>>,
    /// m/s.
    pub velocity_mps: Vec<Vector3<f64>>,
    /// Still flags of the stance detector (where zero-velocity updates applied).
    pub stance: Vec<bool>,
    /// The stances, one per footfall, as sample index ranges (`stance_detector::footfalls`).
    pub footfalls: Vec<std::ops::Range<usize>>,
    pub summary: TrackSummary,
}

impl Track {
    /// Turns positions and velocities about the vertical so that x is east and y magnetic north
    /// (`MagneticNorth::north_up`), once a later stance confirmed the start's field; returns that north.
    pub fn turn_north_up(&mut self) -> Result<MagneticNorth, NorthUpError> {
        let north = self.summary.north.ok_or(NorthUpError::NoMagnetometer)?;
        if !north.is_confirmed() {
            return Err(NorthUpError::Unconfirmed(north.sentence()));
        }
        self.position_m = north.rotate(&self.position_m);
        self.velocity_mps = north.rotate(&self.velocity_mps);
        Ok(north)
    }
}

/// Tracks the position of the board over a recording (accelerometer and gyrometer needed; the
/// calibration, when given, is applied first).
pub fn track(
    rec: &Recording,
    cal: Option<&CalibrationSet>,
    opts: &TrackOptions,
    progress: &mut dyn Progress,
) -> Result<Track, TrackError> {
    rec.validate()?;
    let rec: std::borrow::Cow<Recording> = match cal {
        Some(c) => std::borrow::Cow::Owned(c.apply(rec)),
        None => std::borrow::Cow::Borrowed(rec),
    };
    let acc = rec.acc()?;
    let gyr = rec.gyr()?;
    let n = rec.len();
    let rate = rec.sample_rate_hz().unwrap_or(0.0);
    if n < 10 || rate.is_nan() || rate <= 0.0 {
        return Err(TrackError::TooShort(n));
    }
    if !progress.report(0.0, "detecting still periods") {
        return Err(TrackError::Cancelled);
    }
    let StanceDetection {
        still: stance,
        stances: footfalls,
        mut threshold,
    } = detect_stances(acc, gyr, &rec.t_s, &opts.stance());
    if let (None, Some(g)) = (opts.threshold, opts.mode_threshold) {
        threshold = ThresholdChoice::of_mode(g);
    }
    let init = zupt_eskf::initial_window(&stance, n);
    let use_mag = match opts.magnetometer {
        None => cal.is_some_and(|c| c.get(SensorKind::Magnetometer).is_some()),
        Some(b) => b,
    };
    let mag = if use_mag { rec.mag.as_deref() } else { None };
    let mut saturation = None;
    let (position_m, velocity_mps, heading, north, hde, height_resets, smoothed) = match opts.method
    {
        TrackMethod::Zupt => {
            let mut eo = opts.eskf();
            eo.gyr_saturation = opts
                .gyr_saturation
                .and_then(|s| s.for_gyro(gyr, opts.gyro_full_scale_rad_s));
            saturation = eo
                .gyr_saturation
                .map(|s| SaturationReport::of(&s.ceiling, gyr));
            let mut cancelled = false;
            let mut report = |k: usize| {
                let ok = progress.report(k as f64 / n as f64, "zero-velocity-aided filter");
                cancelled = !ok;
                ok
            };
            let out = zupt_eskf::run(&rec.t_s, acc, gyr, mag, &stance, &eo, &mut report);
            match out {
                Some(o) => (
                    o.position_m,
                    o.velocity_mps,
                    o.heading,
                    o.mag_ref
                        .map(|r| MagneticNorth::new(&r, o.heading_confirmations)),
                    opts.drift_elimination.map(|_| o.drift_elimination),
                    o.height_updates,
                    o.smoothed,
                ),
                None => return Err(TrackError::Cancelled),
            }
        }
        TrackMethod::Thesis => {
            if !stance.first().copied().unwrap_or(false) {
                return Err(TrackError::Thesis(ThesisError::NoRest));
            }
            if !progress.report(0.1, "thesis pipeline") {
                return Err(TrackError::Cancelled);
            }
            let to = ThesisOptions {
                rule: opts.quadrature,
                rotation: opts.rotation,
                ..ThesisOptions::default()
            };
            let out = thesis_track(&rec.t_s, acc, gyr, init.clone(), &to)?;
            (
                out.position_m,
                out.velocity_mps,
                MagCounts::default(),
                None,
                None,
                0,
                false,
            )
        }
    };
    progress.report(1.0, "done");
    if position_m
        .iter()
        .chain(&velocity_mps)
        .any(|p| !p.iter().all(|x| x.is_finite()))
    {
        let peak = |v: &[Vector3<f64>]| v.iter().map(|x| x.amax()).fold(0.0, f64::max);
        let extreme = |k: usize| {
            (acc[k].amax() / MPU9250_ACC_FULL_SCALE_MPS2)
                .max(gyr[k].amax() / MPU9250_GYR_FULL_SCALE_RAD_S)
        };
        let k = (0..n)
            .max_by(|&a, &b| extreme(a).total_cmp(&extreme(b)))
            .unwrap_or(0);
        return Err(TrackError::Diverged {
            calibrated: cal.is_some(),
            t_s: rec.t_s[k] - rec.t_s[0],
            acc_mps2: peak(acc),
            gyr_rad_s: peak(gyr),
        });
    }
    let inputs = DriftInputs::from_still(
        &acc[init.clone()],
        &gyr[init.clone()],
        rate,
        opts.residual_acc_bias_mps2,
        opts.residual_gyr_bias_rad_s,
    );
    let summary = TrackSummary {
        method: opts.method,
        distance_m: track_metrics::distance_travelled(&position_m),
        end_to_start_m: track_metrics::end_to_start(&position_m),
        climb_m: track_metrics::climb(&position_m),
        duration_s: rec.t_s[n - 1] - rec.t_s[0],
        stance_fraction: stance.iter().filter(|&&s| s).count() as f64 / n as f64,
        stances: stance_onsets(&stance),
        stance_periods: footfalls.len(),
        threshold: Some(threshold),
        smoothed,
        heading_updates: heading.taken,
        heading,
        north,
        drift_elimination: hde,
        height_resets,
        drift_budget: drift_budget(&inputs, 1.0),
        gyr_saturation: saturation,
    };
    Ok(Track {
        t_s: rec.t_s.clone(),
        position_m,
        velocity_mps,
        stance,
        footfalls,
        summary,
    })
}

/// The track as CSV: `t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,stance` (stance 1 = still).
pub fn track_csv(t: &Track) -> String {
    let mut s = String::with_capacity(t.t_s.len() * 80);
    s.push_str("t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,stance\n");
    for k in 0..t.t_s.len() {
        let (p, v) = (t.position_m[k], t.velocity_mps[k]);
        s.push_str(&format!(
            "{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{}\n",
            t.t_s[k],
            p.x,
            p.y,
            p.z,
            v.x,
            v.y,
            v.z,
            u8::from(t.stance[k])
        ));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigation::adaptive_threshold::ThresholdSource;
    use crate::progress::Silent;

    fn still_then_push() -> Recording {
        let sim = crate::simulation::simulate(&crate::simulation::SimConfig {
            scenario: crate::simulation::Scenario::StopAndGo {
                distance_m: 0.5,
                legs: 1,
            },
            ..Default::default()
        })
        .unwrap();
        sim.recording
    }

    #[test]
    fn both_methods_follow_a_push() {
        let r = still_then_push();
        for method in [TrackMethod::Zupt, TrackMethod::Thesis] {
            let opts = TrackOptions {
                method,
                ..TrackOptions::hand_held()
            };
            let t = track(&r, None, &opts, &mut Silent).unwrap();
            // The hand mode's fixed gamma is said to be the mode's, not the user's.
            let c = t.summary.threshold.as_ref().unwrap();
            assert_eq!((c.gamma, c.source), (300.0, ThresholdSource::Mode));
            assert!(c.reason.contains("hand-on-a-table mode"), "{}", c.reason);
            // One leg of 0.5 m along x (noise-free simulation).
            let end = t.position_m.last().unwrap();
            assert!((end.norm() - 0.5).abs() < 0.005, "{method:?}: {end}");
            assert!((t.summary.end_to_start_m - end.norm()).abs() < 1e-12);
            assert!(t.stance[100] && !t.stance[600] && *t.stance.last().unwrap());
        }
        let csv = track_csv(&track(&r, None, &TrackOptions::hand_held(), &mut Silent).unwrap());
        assert!(csv.starts_with("t_s,x_m,y_m,z_m,vx_mps,vy_mps,vz_mps,stance\n"));
        assert_eq!(csv.lines().count(), r.len() + 1);
    }

    #[test]
    fn cancel_and_errors() {
        let r = still_then_push();
        let mut stop = |_: f64, _: &str| false;
        assert_eq!(
            track(&r, None, &TrackOptions::default(), &mut stop),
            Err(TrackError::Cancelled)
        );
        let mut no_gyr = r.clone();
        no_gyr.gyr = None;
        assert!(matches!(
            track(&no_gyr, None, &TrackOptions::default(), &mut Silent),
            Err(TrackError::Recording(RecordingError::MissingSensor(_)))
        ));
        assert_eq!("thesis".parse::<TrackMethod>(), Ok(TrackMethod::Thesis));
    }

    /// A reading far beyond any sensor (a corrupted file) makes the track infinite: a typed error that
    /// says when and what the recording reads, never a track of NaN.
    #[test]
    fn a_reading_beyond_any_sensor_is_an_error_not_a_nan_track() {
        let mut r = still_then_push();
        let k = 700;
        r.acc.as_mut().unwrap()[k] = Vector3::new(1e300, -1e300, 1e300);
        let err = track(&r, None, &TrackOptions::default(), &mut Silent).unwrap_err();
        let TrackError::Diverged {
            calibrated: false,
            t_s,
            acc_mps2,
            gyr_rad_s,
        } = err
        else {
            panic!("{err:?}");
        };
        assert_eq!(t_s, r.t_s[k] - r.t_s[0]);
        assert_eq!(acc_mps2, 1e300);
        assert!(gyr_rad_s < 10.0, "{gyr_rad_s}");
        assert!(err.to_string().contains("check the file's units"), "{err}");
        // The same recording without the spike tracks.
        r.acc.as_mut().unwrap()[k] = r.acc.as_ref().unwrap()[k - 1];
        assert!(track(&r, None, &TrackOptions::default(), &mut Silent).is_ok());
        // A calibration file whose gyro bias is corrupted (1e298 rad/s): the sentence names it.
        use crate::calibration::{CalibrationMeta, SensorCalibration, SensorModel};
        let mut cal = CalibrationSet::default();
        cal.set(SensorCalibration::new(
            SensorKind::Gyrometer,
            SensorModel::try_new(
                nalgebra::Matrix3::identity(),
                Vector3::new(-1.15e298, 0.0, 0.0),
            )
            .unwrap(),
            CalibrationMeta::default(),
        ));
        let err = track(&r, Some(&cal), &TrackOptions::default(), &mut Silent).unwrap_err();
        assert!(
            matches!(err, TrackError::Diverged { calibrated: true, gyr_rad_s, .. } if gyr_rad_s > 1e298),
            "{err:?}"
        );
        assert!(
            err.to_string().contains("with the calibration applied")
                && err.to_string().contains("check the calibration"),
            "{err}"
        );
    }
}
