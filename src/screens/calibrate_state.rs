//! The Calibrate screen's state, held by the app (provided as a context by `app::App`, beside `AppState`)
//! rather than by the screen, so that leaving Calibrate and coming back keeps the step, the results and the
//! live gauge, and a running solve keeps running (its future holds only these app-lived signals) and reports
//! while another tab is shown. The screen takes it from the context once, at setup (`use_calibrate_state`),
//! and hands it to its event handlers and job completions explicitly: those run without a reactive owner,
//! where `use_context` finds nothing.

use std::sync::Arc;

use imu_core::calibration::live_mag_coverage::LiveMagCoverage;
use imu_core::calibration::{Method, SensorKind, SensorModel};
use imu_core::Recording;
use leptos::prelude::*;

use super::calibrate_jobs::{Outcome, Step, FIELD_UT};

/// A solved result as the screen keeps it.
#[derive(Debug, Clone)]
pub struct Solved {
    pub outcome: Outcome,
    /// Why it visibly failed (`calibrate_jobs::failure_of`), one sentence; `None` when nothing shows it failed.
    pub failure: Option<String>,
    /// The recording it was solved on (for its before/after plots) and that recording's id.
    pub recording: Arc<Recording>,
    pub recording_id: u64,
    /// The board that recording came from (`AppState::recording_board`): its units (`data_units`).
    pub board: String,
    /// Wall time from Solve to the result, s.
    pub seconds: f64,
}

/// One method's box of one step.
#[derive(Debug, Clone, Default)]
pub enum Slot {
    #[default]
    Empty,
    /// In the worker (its progress is in `CalibrateState::progress`).
    Running,
    Solved(Arc<Solved>),
    /// The job failed or was cancelled: the sentence.
    Error(String),
}

/// Index of a method's box: 0 = thesis, 1 = improved.
pub fn method_index(m: Method) -> usize {
    match m {
        Method::Thesis => 0,
        Method::Improved => 1,
    }
}

/// Index of a sensor's results.
pub fn kind_index(k: SensorKind) -> usize {
    Step::of(k).index()
}

/// What the live magnetometer gauge shows (refreshed about once a second while recording).
#[derive(Debug, Clone, PartialEq)]
pub struct GaugeView {
    /// Covered regions of 100, and MotionCal's gaps, percent (`sphere_coverage`).
    pub regions: usize,
    pub gaps_pct: f64,
    /// Gaps below the goal: enough directions to solve.
    pub good_enough: bool,
    pub covered: Vec<bool>,
    /// The quick fit's model and its (spread, wobble, fit error), percent.
    pub model: Option<SensorModel>,
    pub fit: Option<(f64, f64, f64)>,
    /// Magnetometer samples in the recording.
    pub samples: usize,
}

/// Everything the Calibrate screen keeps. `Copy`; created once with the app state.
#[derive(Clone, Copy)]
pub struct CalibrateState {
    pub step: RwSignal<Step>,
    /// Per sensor (magnetometer, gyrometer, accelerometer) and method (thesis, improved): its box, and
    /// the progress (fraction 0..=1, stage) of its running job. One signal each, so that one box's progress
    /// never redraws the other box.
    pub slots: [[RwSignal<Slot>; 2]; 3],
    pub progress: [[RwSignal<(f64, String)>; 2]; 3],
    pub notice: RwSignal<Option<String>>,
    pub error: RwSignal<Option<String>>,
    /// The id (`AppState::recording_id`) and step of the last recording started on this screen.
    pub owner: RwSignal<Option<(u64, Step)>>,
    /// Per sensor: the id of the recording its results belong to (set by Record on the step, or by Solve);
    /// a result solved on another recording is stale.
    pub step_recording: RwSignal<[Option<u64>; 3]>,
    /// The live gauge of the recording `gauge_for`.
    pub gauge: StoredValue<LiveMagCoverage>,
    pub gauge_for: StoredValue<Option<u64>>,
    pub gauge_view: RwSignal<Option<GaugeView>>,
    /// Whether the screen is mounted (results that land while it is not are announced as messages).
    pub shown: RwSignal<bool>,
    /// Which method's result each after-plot shows.
    pub picks: [RwSignal<Method>; 3],
    pub save_name: RwSignal<String>,
}

impl CalibrateState {
    pub fn new() -> Self {
        CalibrateState {
            step: RwSignal::new(Step::Mag),
            slots: std::array::from_fn(|_| std::array::from_fn(|_| RwSignal::new(Slot::Empty))),
            progress: std::array::from_fn(|_| {
                std::array::from_fn(|_| RwSignal::new((0.0, String::new())))
            }),
            notice: RwSignal::new(None),
            error: RwSignal::new(None),
            owner: RwSignal::new(None),
            step_recording: RwSignal::new([None; 3]),
            gauge: StoredValue::new(LiveMagCoverage::new(FIELD_UT)),
            gauge_for: StoredValue::new(None),
            gauge_view: RwSignal::new(None),
            shown: RwSignal::new(false),
            picks: std::array::from_fn(|_| RwSignal::new(Method::Improved)),
            save_name: RwSignal::new("my board".into()),
        }
    }

    /// Whether a job of `kind` is in the worker.
    pub fn running(&self, kind: SensorKind) -> bool {
        self.slots[kind_index(kind)]
            .iter()
            .any(|s| s.with(|x| matches!(x, Slot::Running)))
    }

    /// Whether `solved` belongs to an earlier recording than the one its step now holds.
    pub fn is_stale(&self, kind: SensorKind, solved: &Solved) -> bool {
        self.step_recording
            .with(|r| r[kind_index(kind)].is_some_and(|id| id != solved.recording_id))
    }

    /// The result a step's after-plot shows: the picked method's, else the other's.
    pub fn shown_result(&self, kind: SensorKind) -> Option<Arc<Solved>> {
        let m = self.picks[kind_index(kind)].get();
        let slots = &self.slots[kind_index(kind)];
        let solved = |s: &RwSignal<Slot>| {
            s.with(|x| match x {
                Slot::Solved(o) => Some(o.clone()),
                _ => None,
            })
        };
        solved(&slots[method_index(m)]).or_else(|| slots.iter().find_map(solved))
    }
}

impl Default for CalibrateState {
    fn default() -> Self {
        Self::new()
    }
}

/// The Calibrate state from context (provided by `app::App`); a fresh one outside the app. Call it in
/// component setup only, never in an event handler or a job's completion (no owner there).
pub fn use_calibrate_state() -> CalibrateState {
    use_context::<CalibrateState>().unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use imu_core::calibration::{CalibrationMeta, SensorCalibration};

    fn solved(recording_id: u64) -> Solved {
        Solved {
            outcome: Outcome {
                calibration: SensorCalibration::new(
                    SensorKind::Accelerometer,
                    SensorModel::identity(),
                    CalibrationMeta::default(),
                ),
                passes: 1,
                mag_quality: None,
                chain: None,
                set: None,
            },
            failure: None,
            recording: Arc::new(Recording::default()),
            recording_id,
            board: String::new(),
            seconds: 0.1,
        }
    }

    /// Issue 12 item 4: a new recording on a step makes that step's results stale, not the other steps'.
    #[test]
    fn a_new_recording_on_a_step_makes_only_its_results_stale() {
        Owner::new().with(|| {
            let c = CalibrateState::new();
            let a = SensorKind::Accelerometer;
            c.step_recording.update(|r| r[kind_index(a)] = Some(3));
            c.slots[kind_index(a)][1].set(Slot::Solved(Arc::new(solved(3))));
            let s = c.shown_result(a).unwrap();
            assert!(!c.is_stale(a, &s));
            // Record again on the accelerometer step.
            c.step_recording.update(|r| r[kind_index(a)] = Some(4));
            assert!(c.is_stale(a, &s));
            assert!(!c.is_stale(SensorKind::Magnetometer, &s));
            assert!(!c.running(a));
            c.slots[kind_index(a)][0].set(Slot::Running);
            assert!(c.running(a) && !c.running(SensorKind::Gyrometer));
            // The thesis box is running: the after-plot shows the improved result.
            c.picks[kind_index(a)].set(Method::Thesis);
            assert_eq!(c.shown_result(a).unwrap().recording_id, 3);
        });
    }
}
