//! App-wide state shared by the screens (provided as a Leptos context): the live plot buffers, the
//! recording, the link's counters and messages, the active calibration and the calibration being built.
//! The screens' own state (Calibrate, Position, Thesis) lives in `screens::*_state`, provided by `app::App`
//! beside this one: nothing here imports a screen.
//!
//! Samples never go through a signal one by one: a batch from the source is folded into the decimated
//! buffers (`StoredValue`, no reactivity), a dirty flag is set, and the animation-frame loop bumps
//! `frame` at most once per display frame. Plots redraw in effects that track `frame`.

use std::collections::VecDeque;

use imu_core::calibration::{CalibrationSet, SensorModel};
use imu_core::{Recording, Sample};
use leptos::prelude::*;
use nalgebra::Vector3;

use crate::messages::{MessageLog, Topic};
use crate::plot::MinMaxBuffer;
use crate::provenance::{decide, CalibrationUse};
use crate::source::SerialState;

/// Seconds of live data shown by the Live plots.
pub const LIVE_WINDOW_S: f64 = 10.0;
/// Pixel columns of the Live plots (their canvas width minus the axis labels, roughly).
pub const LIVE_COLUMNS: usize = 600;
/// Most recent raw magnetometer samples kept for the live 3D scatter.
pub const SCATTER_POINTS: usize = 6000;
/// Board status messages kept on screen.
pub const MAX_MESSAGES: usize = 8;

/// Decimated live buffers: raw and (when a calibration is active) calibrated.
#[derive(Debug, Clone)]
pub struct LiveBuffers {
    /// m/s^2.
    pub acc: MinMaxBuffer<3>,
    /// rad/s.
    pub gyr: MinMaxBuffer<3>,
    /// uT.
    pub mag: MinMaxBuffer<3>,
    /// degC.
    pub temp: MinMaxBuffer<1>,
    /// Calibrated accelerometer, m/s^2.
    pub acc_cal: MinMaxBuffer<3>,
    /// Calibrated gyrometer, rad/s.
    pub gyr_cal: MinMaxBuffer<3>,
    /// Calibrated magnetometer, uT.
    pub mag_cal: MinMaxBuffer<3>,
    /// The last `SCATTER_POINTS` raw magnetometer samples, uT.
    pub recent_mag: VecDeque<Vector3<f64>>,
}

impl Default for LiveBuffers {
    fn default() -> Self {
        let b3 = || MinMaxBuffer::new(LIVE_WINDOW_S, LIVE_COLUMNS);
        LiveBuffers {
            acc: b3(),
            gyr: b3(),
            mag: b3(),
            temp: MinMaxBuffer::new(LIVE_WINDOW_S, LIVE_COLUMNS),
            acc_cal: b3(),
            gyr_cal: b3(),
            mag_cal: b3(),
            recent_mag: VecDeque::with_capacity(SCATTER_POINTS),
        }
    }
}

fn arr(v: &Vector3<f64>) -> [f64; 3] {
    [v.x, v.y, v.z]
}

impl LiveBuffers {
    /// Folds a batch in; `models` are the active calibration's (acc, gyr, mag) models.
    pub fn ingest(&mut self, samples: &[Sample], models: &[Option<SensorModel>; 3]) {
        for s in samples {
            if let Some(a) = s.acc {
                self.acc.push(s.t_s, arr(&a));
                if let Some(m) = &models[0] {
                    self.acc_cal.push(s.t_s, arr(&m.correct(&a)));
                }
            }
            if let Some(g) = s.gyr {
                self.gyr.push(s.t_s, arr(&g));
                if let Some(m) = &models[1] {
                    self.gyr_cal.push(s.t_s, arr(&m.correct(&g)));
                }
            }
            if let Some(b) = s.mag {
                self.mag.push(s.t_s, arr(&b));
                if let Some(m) = &models[2] {
                    self.mag_cal.push(s.t_s, arr(&m.correct(&b)));
                }
                if self.recent_mag.len() == SCATTER_POINTS {
                    self.recent_mag.pop_front();
                }
                self.recent_mag.push_back(b);
            }
            if let Some(t) = s.temp_c {
                self.temp.push(s.t_s, [t]);
            }
        }
    }

    /// Empties the calibrated buffers (the active calibration changed).
    pub fn clear_calibrated(&mut self) {
        self.acc_cal.clear();
        self.gyr_cal.clear();
        self.mag_cal.clear();
    }

    /// Empties everything (a new source started).
    pub fn clear(&mut self) {
        *self = LiveBuffers::default();
    }
}

/// The link's counters as the Live screen shows them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LinkView {
    /// Sample rate as the link estimates it (board clock), Hz.
    pub rate_hz: f64,
    /// Frames decoded.
    pub frames: u64,
    /// Runs of lost frames (sequence-counter gaps).
    pub dropped: u64,
    pub crc_errors: u64,
    pub resyncs: u64,
}

/// Least time between two updates of the Live screen's counters, ms: the text is read, not watched, and
/// every update costs the page a style and layout pass (the link reports 50 times a second).
pub const LINK_VIEW_PERIOD_MS: f64 = 250.0;

impl LinkView {
    /// Whether `next` should replace this view (shown at `shown_at_ms`) at `now_ms`: at once when an error
    /// counter moved, otherwise once `LINK_VIEW_PERIOD_MS` has passed.
    pub fn due(&self, shown_at_ms: f64, next: &LinkView, now_ms: f64) -> bool {
        next.dropped != self.dropped
            || next.crc_errors != self.crc_errors
            || next.resyncs != self.resyncs
            || now_ms - shown_at_ms >= LINK_VIEW_PERIOD_MS
    }
}

/// The simulated board's motion and distortion are the source module's own types.
pub use crate::source::{Distortion, Motion};

/// Everything the screens share. `Copy`: pass it around freely, or get it with `use_app_state()`.
#[derive(Clone, Copy)]
pub struct AppState {
    /// Bumped at most once per animation frame when new data arrived; plots track it.
    pub frame: RwSignal<u64>,
    dirty: StoredValue<bool>,
    pub live: StoredValue<LiveBuffers>,
    pub link: RwSignal<LinkView>,
    /// The newest counters and when `link` last changed, ms (see `show_link`).
    link_latest: StoredValue<(LinkView, f64)>,
    /// Board, source and recording messages, newest last (shown on every screen).
    pub messages: RwSignal<MessageLog>,
    /// Where the Web Serial connection stands (shown beside Connect).
    pub serial: RwSignal<SerialState>,
    /// Whether a source is streaming.
    pub connected: RwSignal<bool>,
    /// What the current source is ("Simulated board (tumble)", "Web Serial", a file name).
    pub source_name: RwSignal<String>,
    /// Whether incoming samples are appended to `recording`.
    pub recording_on: RwSignal<bool>,
    /// The recording (the last one made, or the imported file).
    pub recording: StoredValue<Recording>,
    /// Ground truth the recording's file carried (a PyShoe trial's Vicon track), one position per sample;
    /// `None` for recordings made here and files without truth.
    pub truth: StoredValue<Option<imu_core::navigation::ground_truth::GroundTruth>>,
    /// Samples in `recording` (updated per batch).
    pub recording_len: RwSignal<usize>,
    /// Bumped when `recording` is replaced or finished (Stop, import).
    pub recording_version: RwSignal<u64>,
    /// Which recording `recording` is: bumped when a new one starts (Record) or is imported.
    pub recording_id: RwSignal<u64>,
    /// The calibration applied to live data (the one selected in the library).
    pub active: RwSignal<Option<CalibrationSet>>,
    /// The library id of the active calibration.
    pub active_id: RwSignal<Option<String>>,
    /// The calibration being built on the Calibrate screen.
    pub draft: RwSignal<CalibrationSet>,
    /// Which board the live source's data comes from (`provenance`): the simulated board with its
    /// distortion, the firmware board its config frame names, or an imported file's source.
    pub data_board: RwSignal<String>,
    /// Which board `recording` was made on (or the imported file's source).
    pub recording_board: RwSignal<String>,
    /// The user's choice for the current data: `None` applies the active calibration only to data of its
    /// own board (`provenance::decide`), `Some(true)` applies it anyway, `Some(false)` shows raw data.
    /// Reset when the source or the recording's origin changes.
    pub cal_choice: RwSignal<Option<bool>>,
    /// Whether the stopped recording is kept somewhere else (exported, or imported from a file), so that
    /// Record may replace it without asking.
    pub recording_saved: RwSignal<bool>,
    /// Bumped when the library changed (save, import, rename, delete).
    pub library_version: RwSignal<u64>,
    /// What the simulated board does; changing it restarts the simulated source.
    pub motion: RwSignal<Motion>,
    pub distortion: RwSignal<Distortion>,
    /// Sample rate of the simulated board, Hz.
    pub sim_rate_hz: RwSignal<f64>,
}

impl AppState {
    pub fn new() -> Self {
        AppState {
            frame: RwSignal::new(0),
            dirty: StoredValue::new(false),
            live: StoredValue::new(LiveBuffers::default()),
            link: RwSignal::new(LinkView::default()),
            link_latest: StoredValue::new((LinkView::default(), f64::NEG_INFINITY)),
            messages: RwSignal::new(MessageLog::default()),
            serial: RwSignal::new(SerialState::default()),
            connected: RwSignal::new(false),
            source_name: RwSignal::new(String::new()),
            recording_on: RwSignal::new(false),
            recording: StoredValue::new(Recording::default()),
            truth: StoredValue::new(None),
            recording_len: RwSignal::new(0),
            recording_version: RwSignal::new(0),
            recording_id: RwSignal::new(0),
            active: RwSignal::new(None),
            active_id: RwSignal::new(None),
            draft: RwSignal::new(CalibrationSet {
                name: "my board".into(),
                board: String::new(),
                ..Default::default()
            }),
            data_board: RwSignal::new(String::new()),
            recording_board: RwSignal::new(String::new()),
            cal_choice: RwSignal::new(None),
            recording_saved: RwSignal::new(true),
            library_version: RwSignal::new(0),
            motion: RwSignal::new(Motion::default()),
            distortion: RwSignal::new(Distortion::default()),
            sim_rate_hz: RwSignal::new(200.0),
        }
    }

    /// What is done with the active calibration on the live source's data (tracks the signals it reads).
    pub fn live_use(&self) -> CalibrationUse {
        let board = self.data_board.get();
        let choice = self.cal_choice.get();
        self.active.with(|a| decide(a.as_ref(), &board, choice))
    }

    /// What is done with the active calibration on the recording (tracks the signals it reads).
    pub fn recording_use(&self) -> CalibrationUse {
        let board = self.recording_board.get();
        let choice = self.cal_choice.get();
        self.active.with(|a| decide(a.as_ref(), &board, choice))
    }

    /// The active calibration if it is applied to the recording (`recording_use`), read untracked.
    pub fn recording_calibration(&self) -> Option<CalibrationSet> {
        untrack(|| self.recording_use().apply)
            .then(|| self.active.get_untracked())
            .flatten()
    }

    /// Sets the user's choice (`cal_choice`); the live calibrated traces restart.
    pub fn set_cal_choice(&self, choice: Option<bool>) {
        self.live.update_value(|l| l.clear_calibrated());
        self.cal_choice.set(choice);
        self.dirty.set_value(true);
    }

    /// The live source now delivers data of `board`: a choice made for another board's data is forgotten.
    pub fn set_data_board(&self, board: String) {
        if self.data_board.get_untracked() != board {
            self.live.update_value(|l| l.clear_calibrated());
            self.data_board.set(board.clone());
            if self.cal_choice.get_untracked().is_some() {
                self.cal_choice.set(None);
            }
        }
        // A recording in progress (or not started yet) is the live board's.
        if (self.recording_on.get_untracked() || self.recording.with_value(|r| r.is_empty()))
            && self.recording_board.get_untracked() != board
        {
            self.recording_board.set(board);
        }
    }

    fn models(&self) -> [Option<SensorModel>; 3] {
        if !untrack(|| self.live_use().apply) {
            return [None, None, None];
        }
        self.active.with_untracked(|a| match a {
            Some(c) => [
                c.accelerometer.as_ref().map(|s| s.model),
                c.gyrometer.as_ref().map(|s| s.model),
                c.magnetometer.as_ref().map(|s| s.model),
            ],
            None => [None, None, None],
        })
    }

    /// Takes a batch of samples from the source: live buffers, recording, dirty flag.
    pub fn ingest(&self, samples: &[Sample]) {
        if samples.is_empty() {
            return;
        }
        let models = self.models();
        self.live.update_value(|l| l.ingest(samples, &models));
        if self.recording_on.get_untracked() {
            let mut rejected = None;
            let len = self.recording.try_update_value(|r| {
                for s in samples {
                    if let Err(e) = r.push(*s) {
                        rejected = Some(e.to_string());
                    }
                }
                r.len()
            });
            if let Some(len) = len {
                self.recording_len.set(len);
            }
            if let Some(e) = rejected {
                self.message_about(
                    Topic::Recording,
                    format!("a sample was left out of the recording: {e}"),
                );
            }
        }
        self.dirty.set_value(true);
    }

    /// Folds samples into the live plots only (not into the recording): an imported file's samples.
    pub fn ingest_live_only(&self, samples: &[Sample]) {
        let models = self.models();
        self.live.update_value(|l| l.ingest(samples, &models));
        self.dirty.set_value(true);
    }

    /// Starts a new recording (the previous one is discarded: the Live screen asks first when it was
    /// neither exported nor imported, `recording_saved`).
    pub fn start_recording(&self) {
        self.clear_messages(Topic::Recording);
        self.recording.set_value(Recording::default());
        self.recording_board.set(self.data_board.get_untracked());
        self.recording_saved.set(false);
        self.truth.set_value(None);
        self.recording_len.set(0);
        self.recording_id.update(|v| *v += 1);
        self.recording_on.set(true);
    }

    /// Stops recording and announces the finished recording.
    pub fn stop_recording(&self) {
        self.recording_on.set(false);
        self.recording_version.update(|v| *v += 1);
    }

    /// Replaces the recording (an imported file) with the ground truth it carried, if any.
    pub fn set_recording(
        &self,
        rec: Recording,
        truth: Option<imu_core::navigation::ground_truth::GroundTruth>,
        board: String,
    ) {
        self.recording_on.set(false);
        self.recording_saved.set(true);
        self.recording_board.set(board.clone());
        self.set_data_board(board);
        self.recording_len.set(rec.len());
        self.recording.set_value(rec);
        self.truth.set_value(truth);
        self.recording_id.update(|v| *v += 1);
        self.recording_version.update(|v| *v += 1);
    }

    /// Takes the link's counters at `now_ms`; `link` (and the text showing it) changes a few times a second,
    /// or at once when an error counter moved.
    pub fn show_link(&self, view: LinkView, now_ms: f64) {
        let (_, shown_at) = self.link_latest.get_value();
        let due = self
            .link
            .with_untracked(|shown| shown.due(shown_at, &view, now_ms));
        if due {
            self.link.set(view);
            self.link_latest.set_value((view, now_ms));
        } else {
            self.link_latest.set_value((view, shown_at));
        }
    }

    /// Shows the newest counters now (the source ended).
    pub fn flush_link(&self) {
        let (view, at) = self.link_latest.get_value();
        if self.link.get_untracked() != view {
            self.link.set(view);
            self.link_latest.set_value((view, at));
        }
    }

    /// Adds a status message (board status, disconnects, errors), keeping the last few; a repeat counts.
    pub fn message(&self, text: impl Into<String>) {
        self.message_about(Topic::Other, text);
    }

    /// Adds a message about `topic` (cleared by `clear_messages(topic)` when its cause is gone).
    pub fn message_about(&self, topic: Topic, text: impl Into<String>) {
        let text = text.into();
        self.messages.update(|m| m.push(topic, text, MAX_MESSAGES));
    }

    /// Removes the messages about `topic` (a new source streams, a new recording started).
    pub fn clear_messages(&self, topic: Topic) {
        if self
            .messages
            .with_untracked(|m| m.items.iter().any(|x| x.topic == topic))
        {
            self.messages.update(|m| m.clear(topic));
        }
    }

    /// Zeroes the link's counters (a new source, or none).
    pub fn reset_link(&self) {
        self.link.set(LinkView::default());
        self.link_latest
            .set_value((LinkView::default(), f64::NEG_INFINITY));
    }

    /// Makes `cal` the active calibration (or none); live calibrated traces restart.
    pub fn set_active(&self, id: Option<String>, cal: Option<CalibrationSet>) {
        self.live.update_value(|l| l.clear_calibrated());
        // A tick made for another calibration does not carry over to this one.
        if self.active_id.get_untracked() != id && self.cal_choice.get_untracked().is_some() {
            self.cal_choice.set(None);
        }
        self.active_id.set(id);
        self.active.set(cal);
        self.dirty.set_value(true);
    }

    /// Marks the plots as needing a redraw at the next animation frame.
    pub fn touch(&self) {
        self.dirty.set_value(true);
    }

    /// Runs the animation-frame loop: bumps `frame` once per display frame when data changed since the
    /// last frame (plots redraw then, all of them: a live plot redraw is a cached background plus traces).
    pub fn start_frame_loop(self) {
        fn tick(s: AppState) {
            if s.dirty.try_get_value() == Some(true) {
                s.dirty.set_value(false);
                s.frame.update(|f| *f += 1);
            }
            // The loop ends when the state is disposed (the app was unmounted).
            if s.dirty.try_get_value().is_some() {
                request_animation_frame(move || tick(s));
            }
        }
        request_animation_frame(move || tick(self));
    }
}

impl Default for AppState {
    fn default() -> Self {
        Self::new()
    }
}

/// The app state from context (provided by `app::App`); a fresh state when used outside the app.
pub fn use_app_state() -> AppState {
    use_context::<AppState>().unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(t: f64) -> Sample {
        Sample {
            t_s: t,
            acc: Some(Vector3::new(0.0, 0.0, 9.81)),
            gyr: Some(Vector3::new(0.01, 0.0, 0.0)),
            mag: Some(Vector3::new(20.0 + t, 0.0, -40.0)),
            temp_c: Some(25.0),
        }
    }

    #[test]
    fn link_counters_update_a_few_times_a_second_but_errors_at_once() {
        let shown = LinkView {
            rate_hz: 1000.0,
            frames: 100,
            ..Default::default()
        };
        let more = LinkView {
            frames: 120,
            ..shown
        };
        assert!(!shown.due(1000.0, &more, 1000.0 + 20.0));
        assert!(!shown.due(1000.0, &more, 1000.0 + LINK_VIEW_PERIOD_MS - 1.0));
        assert!(shown.due(1000.0, &more, 1000.0 + LINK_VIEW_PERIOD_MS));
        let crc = LinkView {
            crc_errors: 1,
            ..more
        };
        assert!(shown.due(1000.0, &crc, 1000.0 + 20.0));
        // Never shown yet.
        assert!(shown.due(f64::NEG_INFINITY, &more, 0.0));
    }

    #[test]
    fn show_link_holds_the_newest_counters_until_due() {
        let owner = Owner::new();
        owner.with(|| {
            let s = AppState::new();
            let v = |frames| LinkView {
                frames,
                ..Default::default()
            };
            s.show_link(v(10), 0.0);
            assert_eq!(s.link.get_untracked().frames, 10);
            s.show_link(v(20), 20.0);
            s.show_link(v(30), 40.0);
            assert_eq!(s.link.get_untracked().frames, 10);
            s.show_link(v(40), 260.0);
            assert_eq!(s.link.get_untracked().frames, 40);
            s.show_link(v(50), 280.0);
            s.flush_link();
            assert_eq!(s.link.get_untracked().frames, 50);
        });
    }

    #[test]
    fn live_buffers_fold_samples_and_apply_the_model() {
        let mut l = LiveBuffers::default();
        let mag = SensorModel::try_new(
            nalgebra::Matrix3::identity() * 2.0,
            Vector3::new(10.0, 0.0, 0.0),
        )
        .unwrap();
        let batch: Vec<Sample> = (0..5000).map(|i| sample(i as f64 * 1e-3)).collect();
        l.ingest(&batch, &[None, None, Some(mag)]);
        assert_eq!(l.acc.samples(), 5000);
        assert_eq!(l.acc_cal.samples(), 0);
        assert_eq!(l.mag_cal.samples(), 5000);
        // Calibrated = (raw - bias) / 2: the first sample's x is (20 - 10) / 2 = 5 uT.
        let first = l.mag_cal.buckets().next().unwrap();
        assert!((first.min[0] - 5.0).abs() < 1e-9, "{:?}", first);
        assert_eq!(l.recent_mag.len(), 5000);
    }

    /// Issue 18 item 2: the live calibrated traces and the recording's calibration follow
    /// `provenance::decide`: its own board's data only, unless ticked on; a new file forgets the tick.
    #[test]
    fn the_active_calibration_reaches_only_its_own_boards_data() {
        Owner::new().with(|| {
            let s = AppState::new();
            let sim = crate::provenance::simulated_board(Distortion::Thesis);
            let mag = SensorModel::try_new(
                nalgebra::Matrix3::identity() * 2.0,
                Vector3::new(10.0, 0.0, 0.0),
            )
            .unwrap();
            let mut cal = CalibrationSet {
                name: "sim".into(),
                board: sim.clone(),
                ..Default::default()
            };
            cal.set(imu_core::calibration::SensorCalibration::new(
                imu_core::calibration::SensorKind::Magnetometer,
                mag,
                Default::default(),
            ));
            s.set_active(Some("cal-1".into()), Some(cal));
            let batch: Vec<Sample> = (0..100).map(|i| sample(i as f64 * 1e-2)).collect();
            s.set_data_board(sim.clone());
            s.ingest(&batch);
            assert_eq!(s.live.with_value(|l| l.mag_cal.samples()), 100);
            assert!(s.recording_calibration().is_some());
            // An x-io file: raw, in the live traces and for the recording.
            let xio = "x-io NGIMU file".to_string();
            s.set_recording(Recording::default(), None, xio.clone());
            assert_eq!(s.data_board.get_untracked(), xio);
            s.ingest_live_only(&batch);
            assert_eq!(s.live.with_value(|l| l.mag_cal.samples()), 0);
            assert!(s.recording_calibration().is_none());
            assert!(s.recording_use().why.contains("was not applied"));
            // Ticked on: applied; the next file forgets the tick.
            s.set_cal_choice(Some(true));
            s.ingest_live_only(&batch);
            assert_eq!(s.live.with_value(|l| l.mag_cal.samples()), 100);
            assert!(s.recording_calibration().is_some());
            s.set_recording(Recording::default(), None, "PyShoe trial file".into());
            assert_eq!(s.cal_choice.get_untracked(), None);
            assert!(s.recording_calibration().is_none());
        });
    }
}
