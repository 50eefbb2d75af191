//! The Position screen's state, held by the app (provided as a context by `app::App`) rather than by the
//! screen, as the Calibrate screen's is (`calibrate_state`): leaving Position and coming back keeps the
//! method, mounting, threshold, heading hold, magnetometer and north-up ticks, calibration choice, result and a running track, and the method
//! shown is the method that runs (issue 18 items 1 and 4).

use std::sync::Arc;

use imu_core::navigation::ground_truth::TruthComparison;
use leptos::prelude::*;

use super::position_jobs::{Algo, PositionResult};
use super::shared_worker::ScreenJob;

/// What a shown result was computed with, said beside it.
#[derive(Debug, Clone, PartialEq)]
pub struct Computed {
    /// The method's words ("ZUPT filter (improved)").
    pub method: &'static str,
    /// "raw" or "calibrated with NAME (date)" (`provenance::CalibrationUse::label`).
    pub calibration: String,
    /// The recording it was computed on (`AppState::recording_id`).
    pub recording_id: u64,
}

/// Everything the Position screen keeps. `Copy`; created once with the app.
#[derive(Clone, Copy)]
pub struct PositionState {
    pub algo: RwSignal<Algo>,
    /// "auto" (chosen from the recording by `motion_mode::choose_mode`), "foot" or "hand".
    pub mode: RwSignal<String>,
    pub mode_reason: RwSignal<Option<String>>,
    /// The stance threshold box: empty chooses it from the recording.
    pub threshold_text: RwSignal<String>,
    /// "Hold heading to the building's corridors": heuristic drift elimination (Borenstein 2009,
    /// `imu_core::navigation::drift_elimination`) in the track; off by default.
    pub hold_heading: RwSignal<bool>,
    /// "Heading from the magnetometer": `None` follows the default (on when the calibration applied has a
    /// magnetometer, as `TrackOptions::magnetometer`), `Some` is the user's tick.
    pub use_mag: RwSignal<Option<bool>>,
    /// "Draw the path north-up": turns the plots by the track's magnetic north (`MagneticNorth`) when
    /// a later stance confirmed it.
    pub north_up: RwSignal<bool>,
    /// The track shown: the last one computed. A failed Compute leaves it (and its truth and `computed`)
    /// in place and says why in `error`: nothing the user had is lost.
    pub result: RwSignal<Option<Arc<PositionResult>>>,
    /// Why the last Compute gave no track (cleared by the next Compute).
    pub error: RwSignal<Option<String>>,
    /// The track against the file's ground truth (PyShoe trials), scored as its source scores.
    pub truth: RwSignal<Option<Result<Arc<TruthComparison>, String>>>,
    pub computed: RwSignal<Option<Computed>>,
    /// The track's worker job (app-lived: a track keeps running while another tab is shown).
    pub job: ScreenJob,
}

impl PositionState {
    pub fn new() -> Self {
        PositionState {
            algo: RwSignal::new(Algo::Zupt),
            mode: RwSignal::new("auto".into()),
            mode_reason: RwSignal::new(None),
            threshold_text: RwSignal::new(String::new()),
            hold_heading: RwSignal::new(false),
            use_mag: RwSignal::new(None),
            north_up: RwSignal::new(false),
            result: RwSignal::new(None),
            error: RwSignal::new(None),
            truth: RwSignal::new(None),
            computed: RwSignal::new(None),
            job: ScreenJob::default(),
        }
    }
}

impl Default for PositionState {
    fn default() -> Self {
        Self::new()
    }
}

/// The Position state from context (provided by `app::App`); a fresh one outside the app.
pub fn use_position_state() -> PositionState {
    use_context::<PositionState>().unwrap_or_default()
}

/// The method's words as the selector shows them.
pub fn algo_label(a: Algo) -> &'static str {
    match a {
        Algo::Zupt => "ZUPT filter (improved)",
        Algo::Thesis => "thesis pipeline",
        Algo::Plain => "plain double integration",
    }
}
