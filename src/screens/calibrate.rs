//! Calibrate screen: the guided flow in the thesis's order (fig. 5.1): magnetometer, then gyrometer (which
//! uses the calibrated magnetometer, Eq. 5.21-5.27), then accelerometer (which uses the calibrated gyrometer,
//! Eq. 5.28-5.30), then save to the library.
//!
//! Each step: what to do with the board (and a button that makes the simulated board do it), Record / Stop,
//! live guidance (magnetometer: the 3D scatter with sphere coverage; accelerometer: the still poses captured
//! so far), then Solve in the worker with progress and Cancel, `thesis` and `improved` side by side, the
//! parameters and quality numbers, before/after plots, and "Use this result" into the calibration being built.

//! Everything the screen shows lives in the app state (`calibrate_state`, from the context at setup): the step,
//! each box, the live gauge; the jobs run in the page's workers (one per method, `shared_worker`).

use std::sync::Arc;

use imu_core::calibration::live_mag_coverage::LiveMagCoverage;
use imu_core::calibration::measured_unit::mark_measured_unit;
use imu_core::calibration::sphere_coverage::GOAL_GAPS_PCT;
use imu_core::calibration::{CalibrationSet, Method, SensorCalibration, SensorKind};
use imu_core::Recording;
use leptos::html::Canvas;
use leptos::prelude::*;
use nalgebra::{UnitQuaternion, Vector3};

use super::calibrate_jobs::{
    failure_of, job_all, job_for, mag_noise_pct, outcome_of, recording_counts_for, recording_step,
    Outcome, Step,
};
use super::calibrate_state::{
    kind_index, method_index, use_calibrate_state, CalibrateState, GaugeView, Slot, Solved,
};
use super::frame_note::heading_gauge_note;
use super::library::open_library;
use super::record_guard::{record_action, replace_prompt, RecordAction};
use super::shared_worker::{method_worker, method_worker_if_spawned};
use crate::plot::canvas::ScatterCanvas;
use crate::plot::{
    decimate, draw_scatter, draw_series, Coverage, Layer, LayerStyle, PlotCanvas, PointSet,
    ScatterSpec, SeriesSpec, View3d,
};
use crate::state::{use_app_state, AppState, Motion};
use crate::worker::RecordingData;

pub use super::calibrate_jobs::FIELD_UT;

/// The magnetometer vector propagated by the gyrometer from the measured (calibrated) one, restarted every
/// `restart_s` seconds: m[k] = R(w dt)^T m[k-1] (the body turns by w dt, a fixed field turns the other way;
/// Eq. 5.21 with S_g = I). Returns (propagated, measured), uT.
pub fn gyro_propagated_mag(
    rec: &Recording,
    gyr: &[Vector3<f64>],
    mag: &[Vector3<f64>],
    restart_s: f64,
) -> Vec<[f64; 3]> {
    let n = rec.len().min(gyr.len()).min(mag.len());
    let mut out = Vec::with_capacity(n);
    let mut m = Vector3::zeros();
    let mut t_start = f64::NEG_INFINITY;
    for i in 0..n {
        if rec.t_s[i] - t_start >= restart_s {
            t_start = rec.t_s[i];
            m = mag[i];
        } else {
            let dt = rec.t_s[i] - rec.t_s[i - 1];
            let w = (gyr[i] + gyr[i - 1]) * 0.5;
            m = UnitQuaternion::from_scaled_axis(-w * dt) * m;
        }
        out.push([m.x, m.y, m.z]);
    }
    out
}

fn arrays(v: &[Vector3<f64>]) -> Vec<[f64; 3]> {
    v.iter().map(|p| [p.x, p.y, p.z]).collect()
}

/// The parameter table of a sensor calibration solved on data from `board`: T (or K, S_g), bias (in the
/// unit the data was in, `data_units`), and its quality numbers.
fn params_view(cal: &SensorCalibration, o: &Outcome, board: &str) -> impl IntoView {
    let t = cal.model.t;
    let b = cal.model.bias;
    let raw = crate::data_units::raw_unit(board, cal.kind);
    // The thesis's gyro EKF adds its bias_g to the magnetometer vector (Eq. 5.23): it is in uT, not rad/s.
    let unit = if cal.kind == SensorKind::Gyrometer && cal.meta.method.starts_with("thesis: EKF") {
        "uT, added to the magnetometer vector (Eq. 5.23), not a gyro bias"
    } else {
        raw
    };
    let t_caption = if raw == cal.kind.unit() {
        "T (measured = T true + bias)".to_string()
    } else {
        format!(
            "T (measured = T true + bias), {raw} per {}",
            cal.kind.unit()
        )
    };
    let units_note = crate::data_units::calibration_units_note(board, cal.kind);
    let quality: Vec<(String, String)> = cal
        .meta
        .quality
        .iter()
        .map(|(k, v)| super::quality_labels::row_of(cal, k, *v))
        .collect();
    view! {
        <div class="params">
            <table class="matrix">
                <caption>{t_caption}</caption>
                {(0..3).map(|r| view! { <tr>{(0..3).map(|c| view! { <td>{format!("{:.4}", t[(r, c)])}</td> }).collect_view()}</tr> }).collect_view()}
            </table>
            <table class="matrix">
                <caption>{format!("bias ({unit})")}</caption>
                {(0..3).map(|r| view! { <tr><td>{format!("{:.4}", b[r])}</td></tr> }).collect_view()}
            </table>
            <table class="numbers">
                <tr><td>"samples"</td><td>{cal.meta.samples}</td></tr>
                <tr><td>"passes"</td><td>{o.passes}</td></tr>
                {cal.delay.map(|d| view! { <tr><td>"lag behind the gyrometer"</td><td>{format!("{:.1} ms (+-{:.1} ms)", d.lag_s * 1e3, d.std_s * 1e3)}</td></tr> })}
                {quality.into_iter().map(|(k, v)| view! { <tr><td>{k}</td><td>{v}</td></tr> }).collect_view()}
            </table>
            <p class="method-note">{cal.meta.method.clone()}</p>
            {units_note.map(|n| view! { <p class="method-note units-note">{n}</p> })}
            {o.chain.clone().map(|c| view! { <p class="method-note chain-note">{c}</p> })}
            {o.set.as_ref().and_then(heading_gauge_note).map(|t| view! { <p class="method-note heading-gauge">{t}</p> })}
        </div>
    }
}

/// Record on a step: stops a running recording, asks (sets `ask`, `record_guard`) before replacing a
/// stopped one that was neither exported nor imported, else starts one for the current step.
fn record(state: AppState, cs: CalibrateState, ask: RwSignal<bool>) {
    match record_action(&state) {
        RecordAction::Stop => state.stop_recording(),
        RecordAction::Ask => ask.set(true),
        RecordAction::Start => start_step_recording(state, cs),
    }
}

/// Starts a recording for the current step: it makes this step's results stale and empties the live gauge.
fn start_step_recording(state: AppState, cs: CalibrateState) {
    state.start_recording();
    let id = state.recording_id.get_untracked();
    let step = cs.step.get_untracked();
    cs.owner.set(Some((id, step)));
    if let Some(kind) = step.kind() {
        cs.step_recording.update(|r| r[kind_index(kind)] = Some(id));
    }
    cs.notice.set(None);
}

/// A result solved on data that is not in SI (an imucal session's raw counts, `data_units`) says what its T
/// and bias are in: `measured_unit` (the saved file's `measured_unit`) and a sentence in its notes.
fn note_units(outcome: &mut Outcome, board: &str) {
    mark_measured_unit(&mut outcome.calibration, board);
    if let Some(set) = outcome.set.as_mut() {
        for c in [
            &mut set.magnetometer,
            &mut set.gyrometer,
            &mut set.accelerometer,
        ]
        .into_iter()
        .flatten()
        {
            mark_measured_unit(c, board);
        }
    }
}

/// Solves the current step with each of `methods`, each as its own job in its method's worker, so each
/// result shows as soon as it lands. A method whose job is still running is not started twice.
fn solve(state: AppState, cs: CalibrateState, methods: &[Method], whole: bool) {
    let Some(kind) = cs.step.get_untracked().kind() else {
        return;
    };
    if state.recording_on.get_untracked() {
        state.stop_recording();
    }
    let rec = state.recording.with_value(|r| r.clone());
    if rec.is_empty() {
        cs.error.set(Some(
            "the recording is empty: press Record, do the motion, press Stop, then Solve".into(),
        ));
        return;
    }
    cs.error.set(None);
    let ki = kind_index(kind);
    let id = state.recording_id.get_untracked();
    // The step's results now belong to the recording being solved.
    cs.step_recording.update(|r| r[ki] = Some(id));
    let noise = match kind {
        SensorKind::Magnetometer => rec.mag.as_deref().and_then(|m| mag_noise_pct(m, FIELD_UT)),
        _ => None,
    };
    let data = RecordingData::from(&rec);
    let rec = Arc::new(rec);
    let draft = state.draft.get_untracked();
    // Where the recording came from: its units (`data_units`) and the board the calibration belongs to.
    let board = state.recording_board.get_untracked();
    for &method in methods {
        let mi = method_index(method);
        let slot = cs.slots[ki][mi];
        let progress = cs.progress[ki][mi];
        if slot.with_untracked(|s| matches!(s, Slot::Running)) {
            continue;
        }
        let job = match if whole {
            job_all(method, &data, &draft)
        } else {
            job_for(kind, method, &data, &draft)
        } {
            Ok(j) => j,
            Err(e) => {
                slot.set(Slot::Error(e));
                continue;
            }
        };
        let client = match method_worker(mi) {
            Ok(c) => c,
            Err(e) => {
                slot.set(Slot::Error(e));
                continue;
            }
        };
        progress.set((0.0, "starting".into()));
        slot.set(Slot::Running);
        let rec = rec.clone();
        let board = board.clone();
        let t0 = js_sys::Date::now();
        leptos::task::spawn_local(async move {
            let r = client
                .run(job, move |f, stage| {
                    let _ = progress.try_set((f, stage.to_string()));
                })
                .await
                .map_err(|e| e.to_string())
                .and_then(|res| outcome_of(kind, res));
            let seconds = (js_sys::Date::now() - t0) / 1000.0;
            let label = format!("{} {}", method.as_str(), kind.name());
            let (new, summary) = match r {
                Ok(mut outcome) => {
                    note_units(&mut outcome, &board);
                    let failure = failure_of(kind, method, &outcome, noise);
                    let summary = match &failure {
                        Some(f) => format!("failed after {seconds:.1} s: {f}"),
                        None => format!("solved in {seconds:.1} s"),
                    };
                    let solved = Arc::new(Solved {
                        outcome,
                        failure,
                        recording: rec,
                        recording_id: id,
                        board,
                        seconds,
                    });
                    // A result that did not visibly fail goes straight into the calibration to save when it is
                    // the improved one or the first; "Use this result" switches.
                    let current = cs.step_recording.try_with_untracked(|r| r[ki] == Some(id));
                    let first = state
                        .draft
                        .try_with_untracked(|d| d.get(kind).is_none())
                        .unwrap_or(false);
                    if let Some(set) = solved.outcome.set.clone() {
                        spread_whole_set(state, cs, kind, method, &set, &solved);
                    } else if solved.failure.is_none()
                        && current == Some(true)
                        && (method == Method::Improved || first)
                    {
                        let cal = solved.outcome.calibration.clone();
                        // The calibration belongs to the board its recordings came from (`provenance`).
                        let board = state
                            .recording_board
                            .try_get_untracked()
                            .unwrap_or_default();
                        state.draft.try_update(|d| {
                            d.set(cal);
                            d.board = board;
                            // One sensor replaced: the set's frame check no longer describes it.
                            d.frame_check = None;
                        });
                    }
                    (Slot::Solved(solved), summary)
                }
                Err(e) => {
                    let summary = format!("stopped: {e}");
                    (Slot::Error(e), summary)
                }
            };
            if cs.shown.try_get_untracked() == Some(false) {
                state.message(format!("Calibrate: the {label} solve {summary}"));
            }
            let _ = slot.try_set(new);
        });
    }
}

/// A whole-board result (`calibrate_all`) landed on the step of `kind`: the other steps' boxes of the same
/// method show their sensors' calibrations from it (solved on the same recording, so not stale), and when no
/// part of it visibly failed (nor the frame check) the whole set, with its frame check, becomes the calibration
/// to save.
fn spread_whole_set(
    state: AppState,
    cs: CalibrateState,
    kind: SensorKind,
    method: Method,
    set: &CalibrationSet,
    solved: &Solved,
) {
    let mi = method_index(method);
    let mut all_good = solved.failure.is_none();
    for other in [
        SensorKind::Magnetometer,
        SensorKind::Gyrometer,
        SensorKind::Accelerometer,
    ] {
        if other == kind {
            continue;
        }
        let Some(c) = set.get(other) else {
            continue;
        };
        let outcome = Outcome {
            calibration: c.clone(),
            passes: c.meta.passes,
            mag_quality: None,
            chain: solved.outcome.chain.clone(),
            set: Some(set.clone()),
        };
        let failure = failure_of(other, method, &outcome, None);
        all_good &= failure.is_none();
        let s = Arc::new(Solved {
            outcome,
            failure,
            recording: solved.recording.clone(),
            recording_id: solved.recording_id,
            board: solved.board.clone(),
            seconds: solved.seconds,
        });
        let _ = cs
            .step_recording
            .try_update(|r| r[kind_index(other)] = Some(solved.recording_id));
        let _ = cs.slots[kind_index(other)][mi].try_set(Slot::Solved(s));
    }
    if all_good {
        let board = state
            .recording_board
            .try_get_untracked()
            .unwrap_or_default();
        state.draft.try_update(|d| {
            for c in [&set.magnetometer, &set.gyrometer, &set.accelerometer]
                .into_iter()
                .flatten()
            {
                d.set(c.clone());
            }
            d.frame_check = set.frame_check.clone();
            d.board = board;
        });
    }
}

/// Cancels the current step's running jobs. A worker runs one job at a time, so cancelling terminates
/// that method's worker: a job of another step queued on it is cancelled too (and says so in its box).
fn cancel(cs: CalibrateState, kind: SensorKind) {
    for m in [Method::Thesis, Method::Improved] {
        let mi = method_index(m);
        if cs.slots[kind_index(kind)][mi].with_untracked(|s| matches!(s, Slot::Running)) {
            if let Some(c) = method_worker_if_spawned(mi) {
                if let Err(e) = c.cancel() {
                    cs.error.set(Some(e.to_string()));
                }
            }
        }
    }
}

/// Puts a result into the calibration being built.
fn use_result(state: AppState, cs: CalibrateState, kind: SensorKind, m: Method) {
    let solved = cs.slots[kind_index(kind)][method_index(m)].with_untracked(|s| match s {
        Slot::Solved(o) => Some(o.clone()),
        _ => None,
    });
    if let Some(o) = solved {
        let cal = o.outcome.calibration.clone();
        let board = state.recording_board.get_untracked();
        let whole = o.outcome.set.clone();
        state.draft.update(|d| {
            match whole.as_ref().filter(|w| w.get(kind) == Some(&cal)) {
                // A part of a whole-board result: the whole set goes in, with its frame check.
                Some(w) => {
                    for c in [&w.magnetometer, &w.gyrometer, &w.accelerometer]
                        .into_iter()
                        .flatten()
                    {
                        d.set(c.clone());
                    }
                    d.frame_check = w.frame_check.clone();
                }
                None => {
                    d.set(cal);
                    d.frame_check = None;
                }
            }
            d.board = board;
        });
        cs.notice.set(Some(format!(
            "the {} {} result is in the calibration to save",
            m.as_str(),
            kind.name()
        )));
    }
}

/// The thesis result beside the improved one, for the sensors whose calibration norms fix only up to a rotation
/// (magnetometer, accelerometer): whether the two are the same calibration in another gauge.
fn equivalence_note(
    cs: CalibrateState,
    kind: SensorKind,
    m: Method,
    cal: &SensorCalibration,
    board: &str,
) -> Option<String> {
    use imu_core::calibration::result_check::{gauge_difference, SAME_UP_TO_ROTATION_PCT};
    if m != Method::Thesis || kind == SensorKind::Gyrometer {
        return None;
    }
    let improved =
        cs.slots[kind_index(kind)][method_index(Method::Improved)].with(|s| match s {
            Slot::Solved(o) => Some(o.outcome.calibration.model),
            _ => None,
        })?;
    let (pct, bias) = gauge_difference(&cal.model, &improved)?;
    let unit = crate::data_units::raw_unit(board, kind);
    Some(if pct < SAME_UP_TO_ROTATION_PCT {
        format!("same as improved up to a rotation (the gauge the norms leave free): K^T K differs by {pct:.2} %, the bias by {bias:.3} {unit}")
    } else {
        format!("not the same as improved, even up to a rotation: K^T K differs by {pct:.2} %, the bias by {bias:.3} {unit}")
    })
}

/// One method's box: not solved, running (progress, Cancel), error, failed (the reason; the numbers can be
/// inspected), stale, or solved with "Use this result".
fn result_box(state: AppState, cs: CalibrateState, kind: SensorKind, m: Method) -> impl IntoView {
    let slot = cs.slots[kind_index(kind)][method_index(m)];
    let progress = cs.progress[kind_index(kind)][method_index(m)];
    let in_use = move |cal: &SensorCalibration| state.draft.with(|d| d.get(kind) == Some(cal));
    view! {
        <div class="result" data-method=m.as_str()
            class:failed=move || slot.with(|s| matches!(s, Slot::Solved(o) if o.failure.is_some()))>
            <h4>{format!("{} method", m.as_str())}</h4>
            {move || match slot.get() {
                Slot::Empty => view! { <p class="hint">"not solved yet"</p> }.into_any(),
                Slot::Running => view! {
                    <div class="running">
                        <progress class="solve-progress" max="1" value=move || progress.get().0></progress>
                        <span class="stage">{move || { let (f, s) = progress.get(); format!("{:.0}% {s}", f * 100.0) }}</span>
                        <button class="small solve-cancel" on:click=move |_| cancel(cs, kind)>"Cancel"</button>
                    </div>
                }.into_any(),
                Slot::Error(e) => view! { <p class="error" role="alert">{e}</p> }.into_any(),
                Slot::Solved(o) => {
                    let stale = cs.is_stale(kind, &o);
                    let cal = o.outcome.calibration.clone();
                    let used = in_use(&cal);
                    let head = format!("solved in {:.1} s", o.seconds);
                    match (&o.failure, stale) {
                        (_, true) => view! {
                            <div class="solved stale">
                                <p class="warning stale-note">"Stale: solved on an earlier recording of this step. Solve again."</p>
                                <details><summary>"Inspect the old numbers"</summary>{params_view(&cal, &o.outcome, &o.board)}</details>
                            </div>
                        }.into_any(),
                        (Some(why), false) => view! {
                            <div class="solved failed">
                                <p class="failed-reason" role="status"><strong>"Failed: "</strong>{why.clone()}</p>
                                <details><summary>"Inspect the numbers"</summary>
                                    {params_view(&cal, &o.outcome, &o.board)}
                                    <button class="small use-anyway" on:click=move |_| use_result(state, cs, kind, m)>"Use it anyway"</button>
                                </details>
                            </div>
                        }.into_any(),
                        (None, false) => view! {
                            <div class="solved">
                                <p class="hint">{head}</p>
                                {equivalence_note(cs, kind, m, &cal, &o.board).map(|t| view! { <p class="equivalence-note">{t}</p> })}
                                {params_view(&cal, &o.outcome, &o.board)}
                                <button class="use-result" disabled=used on:click=move |_| use_result(state, cs, kind, m)>
                                    {if used { "In use" } else { "Use this result" }}
                                </button>
                            </div>
                        }.into_any(),
                    }
                }
            }}
        </div>
    }
}

#[component]
pub fn CalibrateScreen() -> impl IntoView {
    let state = use_app_state();
    let cs = use_calibrate_state();
    let step = cs.step;
    // Record over a stopped, unexported recording asks first, as on Live (`record_guard`).
    let ask_replace = RwSignal::new(false);
    let export_calibrated =
        move || state.active.with(|a| a.is_some()) && state.recording_use().apply;
    cs.shown.set(true);
    on_cleanup(move || {
        let _ = cs.shown.try_set(false);
    });

    // --- Magnetometer: the live gauge (core's `live_mag_coverage`) over the step's recording, redrawn per
    // frame, refitted about once a second while samples arrive. ---
    let live_scatter = NodeRef::<Canvas>::new();
    let live_view = RwSignal::new(View3d::default());
    let last_fit = StoredValue::new(0.0f64);
    let centers = StoredValue::new(super::calibrate_jobs::region_centers());
    Effect::new(move |_| {
        state.frame.track();
        state.recording_version.track();
        let view = live_view.get();
        if step.get() != Step::Mag {
            return;
        }
        let rid = state.recording_id.get_untracked();
        let ours = recording_counts_for(Step::Mag, cs.owner.get_untracked(), rid);
        if cs.gauge_for.get_value() != Some(rid) {
            cs.gauge.set_value(LiveMagCoverage::new(FIELD_UT));
            cs.gauge_for.set_value(Some(rid));
            cs.gauge_view.set(None);
            last_fit.set_value(0.0);
        }
        let now = js_sys::Date::now();
        let samples = state.recording_len.get_untracked();
        let changed = cs
            .gauge_view
            .with_untracked(|g| g.as_ref().map(|g| g.samples))
            != Some(samples);
        if ours && changed && now - last_fit.get_value() > 1000.0 {
            last_fit.set_value(now);
            let mut gauge = cs.gauge.get_value();
            let n = state.recording.with_value(|r| {
                let m = r.mag.as_deref().unwrap_or(&[]);
                gauge.update(m);
                m.len()
            });
            let c = gauge.coverage();
            cs.gauge_view.set(Some(GaugeView {
                regions: c.regions_covered(),
                gaps_pct: c.gaps_pct(),
                good_enough: c.good_enough(),
                covered: c.covered(),
                model: gauge.fit().map(|f| f.model),
                fit: gauge.fit().map(|f| {
                    (
                        f.quality.spread_pct,
                        f.quality.wobble_pct,
                        f.quality.fit_error_pct,
                    )
                }),
                samples: n.max(samples),
            }));
            cs.gauge.set_value(gauge);
        }
        let Some(canvas) = live_scatter.get() else {
            return;
        };
        let raw: Vec<Vector3<f64>> = state
            .live
            .with_value(|l| l.recent_mag.iter().copied().collect());
        let g = cs.gauge_view.get_untracked().filter(|_| ours);
        let c = centers.get_value();
        let model = g.as_ref().and_then(|g| g.model);
        let calibrated = model.map(|m| m.correct_all(&raw));
        let sets = [PointSet {
            name: if calibrated.is_some() {
                "recent samples, quick-fit calibrated"
            } else {
                "recent raw samples"
            },
            color: if calibrated.is_some() {
                "rgba(31,119,180,0.55)"
            } else {
                "rgba(120,120,120,0.55)"
            },
            points: calibrated.as_deref().unwrap_or(&raw),
        }];
        let center = if calibrated.is_some() {
            Vector3::zeros()
        } else {
            raw.iter().fold(Vector3::zeros(), |s, p| s + p) / raw.len().max(1) as f64
        };
        let spec = ScatterSpec {
            sets: &sets,
            center,
            sphere_radius: calibrated.as_ref().map(|_| FIELD_UT),
            coverage: g.as_ref().map(|g| Coverage {
                centers: &c,
                covered: &g.covered,
            }),
            unit: "uT",
        };
        let _ = draw_scatter(&canvas, &spec, &view, 4000);
    });

    let mag_after = NodeRef::<Canvas>::new();
    let after_view = RwSignal::new(View3d::default());
    Effect::new(move |_| {
        let view = after_view.get();
        let shown = cs.shown_result(SensorKind::Magnetometer);
        let Some(canvas) = mag_after.get() else {
            return;
        };
        let Some(o) = shown else { return };
        let raw: Vec<Vector3<f64>> = o.recording.mag.clone().unwrap_or_default();
        let corrected = o.outcome.calibration.model.correct_all(&raw);
        let sets = [
            PointSet {
                name: "raw (before)",
                color: "rgba(150,150,150,0.6)",
                points: &raw,
            },
            PointSet {
                name: "calibrated (after)",
                color: "rgba(31,119,180,0.8)",
                points: &corrected,
            },
        ];
        let c = centers.get_value();
        let coverage = o.outcome.mag_quality.as_ref().map(|q| Coverage {
            centers: &c,
            covered: &q.coverage,
        });
        let spec = ScatterSpec {
            sets: &sets,
            center: Vector3::zeros(),
            sphere_radius: Some(FIELD_UT),
            coverage,
            unit: "uT",
        };
        let _ = draw_scatter(&canvas, &spec, &view, 3000);
    });

    // --- Gyrometer: propagated vs measured magnetometer vector, before and after (figs 6.14-6.16). ---
    let gyr_before = NodeRef::<Canvas>::new();
    let gyr_after = NodeRef::<Canvas>::new();
    Effect::new(move |_| {
        let shown = cs.shown_result(SensorKind::Gyrometer);
        let draft = state.draft.get();
        state.recording_version.track();
        let (Some(cb), Some(ca)) = (gyr_before.get(), gyr_after.get()) else {
            return;
        };
        let draw_on = |rec: &Recording| {
            let (Some(g), Some(mm)) = (rec.gyr.as_ref(), rec.mag.as_ref()) else {
                return;
            };
            let mag_cal = match &draft.magnetometer {
                Some(c) => c.model.correct_all(mm),
                None => mm.clone(),
            };
            let measured = decimate(&rec.t_s, &arrays(&mag_cal), 600);
            let draw = |canvas: &web_sys::HtmlCanvasElement, title: &str, gyr: &[Vector3<f64>]| {
                let p = decimate(&rec.t_s, &gyro_propagated_mag(rec, gyr, &mag_cal, 5.0), 600);
                let spec = SeriesSpec {
                    title,
                    unit: "uT",
                    channels: ["x", "y", "z"],
                    x_range: None,
                };
                let _ = draw_series(
                    canvas,
                    &spec,
                    &[
                        Layer {
                            name: "measured",
                            style: LayerStyle::Faint,
                            buckets: &measured,
                        },
                        Layer {
                            name: "gyro-propagated",
                            style: LayerStyle::Solid,
                            buckets: &p,
                        },
                    ],
                );
            };
            draw(
                &cb,
                "Before: raw gyrometer propagates the magnetometer vector",
                g,
            );
            if let Some(o) = &shown {
                let corrected = o.outcome.calibration.model.correct_all(g);
                draw(&ca, "After: calibrated gyrometer", &corrected);
            }
        };
        // The result's own recording once solved; the current one before.
        match &shown {
            Some(o) => draw_on(o.recording.as_ref()),
            None => state.recording.with_value(draw_on),
        }
    });

    // --- Accelerometer: still poses captured on this step, and |a| before/after. ---
    let poses = RwSignal::new(super::calibrate_jobs::PoseCount::default());
    let poses_ours = RwSignal::new(true);
    let last_detect = StoredValue::new(0.0f64);
    Effect::new(move |_| {
        state.frame.track();
        state.recording_version.track();
        if step.get() != Step::Acc {
            return;
        }
        let now = js_sys::Date::now();
        if now - last_detect.get_value() < 500.0 {
            return;
        }
        last_detect.set_value(now);
        let ours = recording_counts_for(
            Step::Acc,
            cs.owner.get_untracked(),
            state.recording_id.get_untracked(),
        );
        poses_ours.set(ours);
        let p = if ours {
            state
                .recording
                .with_value(super::calibrate_jobs::detect_poses)
        } else {
            super::calibrate_jobs::PoseCount::default()
        };
        poses.set(p);
    });
    let acc_plot = NodeRef::<Canvas>::new();
    Effect::new(move |_| {
        let shown = cs.shown_result(SensorKind::Accelerometer);
        state.recording_version.track();
        let Some(canvas) = acc_plot.get() else { return };
        let draw_on = |rec: &Recording| {
            let Some(a) = rec.acc.as_ref() else { return };
            let before: Vec<[f64; 1]> = a.iter().map(|v| [v.norm()]).collect();
            let b = decimate(&rec.t_s, &before, 600);
            let aft = shown
                .as_ref()
                .map(|o| {
                    let after: Vec<[f64; 1]> = o
                        .outcome
                        .calibration
                        .model
                        .correct_all(a)
                        .iter()
                        .map(|v| [v.norm()])
                        .collect();
                    decimate(&rec.t_s, &after, 600)
                })
                .unwrap_or_default();
            // Before in the data's unit, after in m/s^2 (a calibration maps its data's unit to SI, `data_units`).
            let board = match &shown {
                Some(o) => o.board.clone(),
                None => state.recording_board.get_untracked(),
            };
            let unit = crate::data_units::plot_unit(
                &board,
                SensorKind::Accelerometer,
                shown.as_ref().map(|_| board.as_str()),
            );
            let spec = SeriesSpec {
                title: "Norm of the accelerometer, before (pale) and after: 1 g when still",
                unit,
                channels: ["|a|"],
                x_range: None,
            };
            let _ = draw_series(
                &canvas,
                &spec,
                &[
                    Layer {
                        name: "before",
                        style: LayerStyle::Faint,
                        buckets: &b,
                    },
                    Layer {
                        name: "after",
                        style: LayerStyle::Solid,
                        buckets: &aft,
                    },
                ],
            );
        };
        match &shown {
            Some(o) => draw_on(o.recording.as_ref()),
            None => state.recording.with_value(draw_on),
        }
    });

    // --- Save. ---
    let save_name = cs.save_name;
    let save = move |_| {
        let mut set: CalibrationSet = state.draft.get_untracked();
        set.name = save_name.get_untracked().trim().to_string();
        if set.magnetometer.is_none() && set.gyrometer.is_none() && set.accelerometer.is_none() {
            cs.error.set(Some(
                "nothing to save yet: solve at least one sensor and press \"Use this result\""
                    .into(),
            ));
            return;
        }
        match open_library().and_then(|mut l| l.save(&set)) {
            Ok(id) => {
                state.library_version.update(|v| *v += 1);
                cs.error.set(None);
                cs.notice.set(Some(format!(
                    "saved as {id} ({}); select it in the Library to apply it to the live data",
                    set.name
                )));
            }
            Err(e) => cs.error.set(Some(e.to_string())),
        }
    };

    let step_button = move |s: Step, id: &'static str| {
        view! {
            <button id=id class="step" class:current=move || step.get() == s
                aria-current=move || (step.get() == s).then_some("step")
                on:click=move |_| { step.set(s); cs.error.set(None); ask_replace.set(false); }>{s.label()}</button>
        }
    };
    let motion_button = move |m: Motion, label: &'static str| {
        view! {
            <button class="small" title="Make the simulated board do this motion" on:click=move |_| state.motion.set(m)>{label}</button>
        }
    };
    let capture_bar = move |here: Step| {
        view! {
            <>
            <div class="toolbar capture">
                <button id="calibrate-record" class:recording=move || state.recording_on.get() on:click=move |_| record(state, cs, ask_replace)>
                    {move || if state.recording_on.get() { "Stop" } else { "Record" }}
                </button>
                <span id="calibrate-samples">{move || {
                    let n = state.recording_len.get();
                    match recording_step(cs.owner.get(), state.recording_id.get()) {
                        Some(s) if s != here => format!("no recording on this step yet (the current one, {n} samples, is step {})", s.label()),
                        Some(_) => format!("{n} samples recorded on this step"),
                        None => format!("{n} samples in the current recording"),
                    }
                }}</span>
            </div>
            {replace_prompt(state, ask_replace, "calibrate-record", export_calibrated, move || start_step_recording(state, cs))}
            </>
        }
    };
    let solve_bar = move |kind: SensorKind| {
        let busy = move || cs.running(kind);
        view! {
            <div class="toolbar solve">
                <button id="solve-both" disabled=busy on:click=move |_| solve(state, cs, &[Method::Thesis, Method::Improved], false)>"Solve: thesis and improved"</button>
                <button id="solve-improved" disabled=busy on:click=move |_| solve(state, cs, &[Method::Improved], false)>"Solve: improved only"</button>
                <button id="solve-thesis" disabled=busy on:click=move |_| solve(state, cs, &[Method::Thesis], false)>"Solve: thesis only"</button>
                {(kind != SensorKind::Magnetometer).then(|| view! {
                    <button id="solve-all" disabled=busy title="calibrate_all: accelerometer first with 9 or more still poses (it defines the body frame), then the magnetometer turned into that frame, then the gyrometer against gravity; the frame check says whether the three agree"
                        on:click=move |_| solve(state, cs, &[Method::Improved], true)>"Calibrate the whole board (one frame)"</button>
                })}
                {move || busy().then(|| view! {
                    <button id="solve-cancel" on:click=move |_| cancel(cs, kind)>"Cancel"</button>
                })}
            </div>
        }
    };
    let results_view = move |kind: SensorKind| {
        view! {
            <div class="side-by-side">
                {result_box(state, cs, kind, Method::Thesis)}
                {result_box(state, cs, kind, Method::Improved)}
            </div>
        }
    };
    let pick = move |kind: SensorKind| {
        let sig = cs.picks[kind_index(kind)];
        view! {
            <label>"show after-plot for "
                <select on:change=move |ev| sig.set(if event_target_value(&ev) == "thesis" { Method::Thesis } else { Method::Improved })>
                    <option value="improved" selected=move || sig.get() == Method::Improved>"improved"</option>
                    <option value="thesis" selected=move || sig.get() == Method::Thesis>"thesis"</option>
                </select>
            </label>
        }
    };

    let mag_gauge = move || {
        let ours = recording_counts_for(Step::Mag, cs.owner.get(), state.recording_id.get());
        if !ours {
            return view! {
                <p class="hint" id="mag-coverage-state">"The current recording was made on another step: press Record and tumble the board to measure its coverage here."</p>
            }.into_any();
        }
        match cs.gauge_view.get() {
            None => view! {
                <p class="hint" id="mag-coverage-state">{move || if state.recording_on.get() {
                    "Measuring the coverage: keep tumbling...".to_string()
                } else {
                    format!("Press Record and tumble the board: the gauge counts the sphere regions the field has pointed to (goal: gaps below {GOAL_GAPS_PCT:.0} %).")
                }}</p>
            }.into_any(),
            Some(g) => {
                let fit = g.fit;
                view! {
                    <div class="gauge">
                        <p id="mag-coverage-state" class:good=g.good_enough class:keep-going=!g.good_enough role="status">
                            {if g.good_enough {
                                format!("Good enough to solve: {} of 100 regions, gaps {:.1} % (goal below {GOAL_GAPS_PCT:.0} %). Press Stop, then Solve; all 100 regions is better still.", g.regions, g.gaps_pct)
                            } else {
                                format!("Keep tumbling: {} of 100 regions, gaps {:.1} % (goal below {GOAL_GAPS_PCT:.0} %).", g.regions, g.gaps_pct)
                            }}
                        </p>
                        <meter id="mag-coverage-meter" min="0" max="100" low="80" high="95" optimum="100" value=g.regions.to_string()
                            aria-label="sphere regions covered"></meter>
                        <table class="numbers" id="mag-live-quality">
                            <tr><td>"sphere regions covered"</td><td id="mag-live-regions">{format!("{} / 100", g.regions)}</td></tr>
                            <tr><td>"gaps"</td><td id="mag-live-gaps">{format!("{:.1} %", g.gaps_pct)}</td></tr>
                            {fit.map(|(spread, wobble, err)| view! {
                                <tr><td>"variance (spread), quick fit"</td><td>{format!("{spread:.1} %")}</td></tr>
                                <tr><td>"wobble, quick fit"</td><td>{format!("{wobble:.1} %")}</td></tr>
                                <tr><td>"fit error, quick fit"</td><td>{format!("{err:.1} %")}</td></tr>
                            })}
                        </table>
                    </div>
                }.into_any()
            }
        }
    };

    view! {
        <section class="screen calibrate">
            <h2>"Calibrate"</h2>
            <nav class="steps">
                {step_button(Step::Mag, "step-mag")}
                {step_button(Step::Gyr, "step-gyr")}
                {step_button(Step::Acc, "step-acc")}
                {step_button(Step::Save, "step-save")}
            </nav>
            {move || cs.notice.get().map(|n| view! { <p class="notice" id="calibrate-notice">{n}</p> })}
            {move || cs.error.get().map(|e| view! { <p class="error" role="alert" id="calibrate-error">{e}</p> })}
            {move || match step.get() {
                Step::Mag => view! {
                    <div class="step-body" id="step-body-mag">
                        <p>{format!("Tumble the board slowly through every orientation, away from iron and electronics, until the gauge says \"good enough to solve\" (gaps below {GOAL_GAPS_PCT:.0} %, the sphere's regions turning green). ")}
                           {motion_button(Motion::Tumble, "Simulated board: tumble")}</p>
                        {capture_bar(Step::Mag)}
                        <div class="row">
                            <ScatterCanvas id="mag-live-scatter" node_ref=live_scatter view=live_view />
                            {mag_gauge}
                        </div>
                        {solve_bar(SensorKind::Magnetometer)}
                        {results_view(SensorKind::Magnetometer)}
                        {pick(SensorKind::Magnetometer)}
                        <ScatterCanvas id="mag-before-after" node_ref=mag_after view=after_view />
                    </div>
                }.into_any(),
                Step::Gyr => view! {
                    <div class="step-body" id="step-body-gyr">
                        <p>"Rotate the board about all three axes, at various speeds, with the calibrated magnetometer from step 1 "
                           "as the reference (Eq. 5.21-5.27): the gyro-propagated vector should follow the measured one. "
                           {motion_button(Motion::Rotations, "Simulated board: rotations")}</p>
                        {move || state.draft.get().magnetometer.is_none().then(|| view! {
                            <p class="warning" id="gyr-no-mag">"No magnetometer result is in use yet: solve step 1 and press \"Use this result\" first, "
                               "or solve here to calibrate all three sensors from this one recording (the result says which order ran and why)."</p>
                        })}
                        {capture_bar(Step::Gyr)}
                        {solve_bar(SensorKind::Gyrometer)}
                        {results_view(SensorKind::Gyrometer)}
                        {pick(SensorKind::Gyrometer)}
                        <PlotCanvas id="gyr-before" node_ref=gyr_before />
                        <PlotCanvas id="gyr-after" node_ref=gyr_after />
                    </div>
                }.into_any(),
                Step::Acc => view! {
                    <div class="step-body" id="step-body-acc">
                        <p>"Hold the board still in one pose for two seconds, turn it to another pose, hold still again... "
                           "Each still pose is ticked off below. "
                           {motion_button(Motion::StaticPoses, "Simulated board: still poses")}</p>
                        {capture_bar(Step::Acc)}
                        <div class="poses" id="acc-poses">
                            {move || {
                                let p = poses.get();
                                let whose = if poses_ours.get() { "" } else { " on this step (the current recording was made on another step: press Record)" };
                                let advice = p.advice(state.draft.get().gyrometer.is_some(), whose);
                                view! {
                                    <p id="acc-pose-count">{advice}</p>
                                    <ul>{p.ticks.into_iter().map(|t| view! {
                                        <li class:distinct=t.distinct>{format!("{} {:.1} s still, a = ({:.2}, {:.2}, {:.2}) {}",
                                            if t.distinct { "[x]" } else { "[=]" }, t.duration_s, t.mean_acc.x, t.mean_acc.y, t.mean_acc.z,
                                            state.recording_board.with(|b| crate::data_units::raw_unit(b, SensorKind::Accelerometer)))}</li>
                                    }).collect_view()}</ul>
                                }
                            }}
                        </div>
                        {solve_bar(SensorKind::Accelerometer)}
                        {results_view(SensorKind::Accelerometer)}
                        {pick(SensorKind::Accelerometer)}
                        <PlotCanvas id="acc-before-after" node_ref=acc_plot />
                    </div>
                }.into_any(),
                Step::Save => view! {
                    <div class="step-body" id="step-body-save">
                        <p>"The calibration to save holds: "
                            {move || {
                                let d = state.draft.get();
                                let parts: Vec<&str> = [("magnetometer", d.magnetometer.is_some()), ("gyrometer", d.gyrometer.is_some()), ("accelerometer", d.accelerometer.is_some())]
                                    .into_iter().filter(|(_, on)| *on).map(|(n, _)| n).collect();
                                if parts.is_empty() { "nothing yet".to_string() } else { parts.join(", ") }
                            }}</p>
                        <p id="save-frame-check" class=move || if state.draft.with(|d| d.frame_check.as_ref().is_some_and(|f| !f.passed())) { "warning" } else { "hint" }>
                            {move || state.draft.with(|d| match &d.frame_check {
                                Some(f) => f.summary(),
                                None if d.accelerometer.is_some() as u8 + d.gyrometer.is_some() as u8 + d.magnetometer.is_some() as u8 > 1 =>
                                    "frame check: not run. Results of separate steps may each be in their own frame (the magnetometer's symmetric-K gauge, the accelerometer's); \"Calibrate the whole board\" puts the three in one frame and checks it.".to_string(),
                                None => String::new(),
                            })}
                        </p>
                        {move || state.draft.with(|d| d.frame_check.as_ref().and(heading_gauge_note(d)))
                            .map(|t| view! { <p class="hint" id="save-heading-gauge">{t}</p> })}
                        <label>"Name "<input id="save-name" prop:value=save_name on:input=move |ev| save_name.set(event_target_value(&ev)) /></label>
                        <p id="save-board">"Board (where its recordings came from; the calibration is applied by default only to this board's data): "<b>{move || state.draft.get().board}</b></p>
                        <button id="save-calibration" on:click=save>"Save to the library"</button>
                    </div>
                }.into_any(),
            }}
        </section>
    }
}
