//! The typed messages between the page and the calibration worker, sent as JSON text over `postMessage`.
//!
//! Page -> worker: [`Request`] `{ id, job }`. Worker -> page: [`Response`]: `Ready` once (the wasm is loaded
//! and listening), then for each request any number of `Progress { id, fraction, stage }` and exactly one
//! `Done { id, result }` or `Failed { id, message }`.
//!
//! There is no cancel message: a job is a busy wasm loop that cannot read messages until it returns, so the
//! page cancels by terminating the worker and spawning a fresh one (`WorkerClient::cancel`).

use super::recording_data::RecordingData;
use imu_core::calibration::mag_ekf::MagEkfStart;
use imu_core::calibration::{CalibrationSet, Method, SensorCalibration};
use imu_core::navigation::position::TrackOptions;
use imu_core::simulation::thesis_figures::{FigureOptions, ThesisFigures};
use serde::{Deserialize, Serialize};

/// One job for the worker; `id` is chosen by the page and echoed in every response about it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Request {
    pub id: u64,
    pub job: Job,
}

/// What to compute.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
// Messages live only between a postMessage and its handler; boxing the big variants would buy nothing.
#[allow(clippy::large_enum_variant)]
pub enum Job {
    /// Answers `Pong { echo }` after reporting progress `steps` times (round-trip and progress check).
    Ping { echo: String, steps: u32 },
    /// Magnetometer calibration (thesis EKF 5.15-5.17 or the improved ellipsoid fit) from the mag column.
    CalibrateMag {
        recording: RecordingData,
        method: Method,
        /// Local field magnitude, uT (thesis: 52.0854 uT).
        field_ut: f64,
        /// Upper bound on passes over the data (thesis EKF: 300).
        max_passes: usize,
        /// Where the thesis EKF starts (centroid by default; "as-printed" = 6.3.1's x0, which diverges there).
        #[serde(default)]
        ekf_start: MagEkfStart,
    },
    /// Gyrometer calibration (thesis EKF 5.21-5.27 or improved) from rotations; `variant` is
    /// "magnetometer" (needs `mag`), "gravity" (needs `acc`) or "static-bias".
    CalibrateGyro {
        recording: RecordingData,
        method: Method,
        variant: String,
        mag: Option<SensorCalibration>,
        acc: Option<SensorCalibration>,
        /// The gyro samples are mean rates over the interval before their time stamps (the app's simulated
        /// board follows Eq. 6.1), not rates at them: the lag estimate then removes that half sample.
        #[serde(default)]
        gyro_interval_mean: bool,
    },
    /// Accelerometer calibration (thesis PSO or improved) from still poses; `formulation` is "auto",
    /// "norm-only", "gyro-aided" (needs `gyro`) or "six-position"; `particles` = PSO swarm size (thesis: 1000).
    CalibrateAccel {
        recording: RecordingData,
        method: Method,
        formulation: String,
        particles: usize,
        seed: u64,
        gyro: Option<SensorCalibration>,
    },
    /// All three calibrations in the thesis order (fig. 5.1: magnetometer, gyrometer, accelerometer).
    CalibrateAll {
        recording: RecordingData,
        method: Method,
        name: String,
        board: String,
        /// As in `CalibrateGyro`.
        #[serde(default)]
        gyro_interval_mean: bool,
    },
    /// Position over a recording (`imu_core::navigation::position::track`), with an optional calibration applied first.
    Track {
        recording: RecordingData,
        calibration: Option<CalibrationSet>,
        options: TrackOptions,
    },
    /// The series of the thesis's figures 6.1-6.12 from the runs of `imu-lab reproduce`
    /// (`imu_core::simulation::thesis_figures`); no recording: the worker simulates.
    ThesisFigures { options: FigureOptions },
}

/// A job's result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
// Messages live only between a postMessage and its handler; boxing the big variants would buy nothing.
#[allow(clippy::large_enum_variant)]
pub enum JobResult {
    Pong {
        echo: String,
    },
    /// Magnetometer calibration and its MotionCal-style quality (percent).
    Mag {
        calibration: SensorCalibration,
        quality: MagQualityData,
        passes: usize,
    },
    /// Gyrometer calibration; `residual_rms` in the residual's unit (None when not a finite number).
    Gyro {
        calibration: SensorCalibration,
        residual_rms: Option<f64>,
        passes: usize,
    },
    /// Accelerometer calibration from `poses` still poses; `residual_rms` m/s^2.
    Accel {
        calibration: SensorCalibration,
        poses: usize,
        residual_rms: Option<f64>,
        formulation: String,
        passes: usize,
    },
    /// The calibrations that could be computed; `steps` says, per sensor, what happened (a sentence).
    All {
        set: CalibrationSet,
        steps: Vec<String>,
        /// Which order ran (fig. 5.1's or accelerometer first) and why, in a sentence.
        #[serde(default)]
        order_reason: String,
    },
    /// A track: positions m and velocities m/s in the world frame (z up), still flags, and the summary.
    Track {
        t_s: Vec<f64>,
        position_m: Vec<[f64; 3]>,
        velocity_mps: Vec<[f64; 3]>,
        stance: Vec<bool>,
        /// The stances, one per footfall, as sample index ranges [start, end) (`Track::footfalls`).
        #[serde(default)]
        footfalls: Vec<(usize, usize)>,
        /// Path length, m.
        distance_m: f64,
        /// Distance of the last position from the first, m.
        end_to_start_m: f64,
        /// The summary line as the CLI prints it, with the heading note when heading was unobservable.
        summary: String,
        /// The stance detector's threshold and why (chosen from the recording, or the user's override).
        #[serde(default)]
        threshold: Option<imu_core::navigation::adaptive_threshold::ThresholdChoice>,
        /// Magnetic north from the start's field, when the magnetometer was used (`TrackSummary::north`).
        #[serde(default)]
        north: Option<imu_core::navigation::magnetic_north::MagneticNorth>,
    },
    /// Figures 6.1-6.12 and the notes on runs that failed or differ from the thesis.
    ThesisFigures {
        figures: ThesisFigures,
    },
}

/// `imu_core::calibration::mag_quality::MagQuality` as plain data (all in percent).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct MagQualityData {
    pub spread_pct: f64,
    pub gaps_pct: f64,
    pub wobble_pct: f64,
    pub fit_error_pct: f64,
    /// 100 equal-area sphere regions, true = at least one calibrated sample points there.
    pub coverage: Vec<bool>,
}

/// A message from the worker.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "snake_case")]
// Messages live only between a postMessage and its handler; boxing the big variants would buy nothing.
#[allow(clippy::large_enum_variant)]
pub enum Response {
    /// The worker is loaded and listening; the client sends queued requests after this.
    Ready,
    /// `fraction` in 0..=1 of the job; `stage` names the step ("EKF pass 3/300").
    Progress {
        id: u64,
        fraction: f64,
        stage: String,
    },
    Done {
        id: u64,
        result: JobResult,
    },
    /// The job failed; `message` is the sentence to show (from the core's typed error).
    Failed {
        id: u64,
        message: String,
    },
}

impl Response {
    /// The request id this response is about (`None` for `Ready`).
    pub fn id(&self) -> Option<u64> {
        match self {
            Response::Ready => None,
            Response::Progress { id, .. }
            | Response::Done { id, .. }
            | Response::Failed { id, .. } => Some(*id),
        }
    }
}

/// Makes a calibration set's quality maps JSON-safe (JSON has no NaN or infinity): non-finite values are dropped.
pub fn finite_quality(set: &mut CalibrationSet) {
    for cal in [
        &mut set.accelerometer,
        &mut set.gyrometer,
        &mut set.magnetometer,
    ]
    .into_iter()
    .flatten()
    {
        finite_meta(cal);
    }
}

/// As [`finite_quality`], for one sensor.
pub fn finite_meta(cal: &mut SensorCalibration) {
    cal.meta.quality.retain(|_, v| v.is_finite());
}
