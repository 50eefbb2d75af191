//! Position screen: for the current recording (calibrated with the active calibration when one is
//! selected), `imu_core::navigation::position::track` with the thesis pipeline (5.2, 5.4: gravity removal and double
//! integration) or the zero-velocity-aided filter (ZUPT), or the plain double integration of
//! `dead_reckoning` with the gravity-removed acceleration shown; x/y/z against time, the path in the
//! horizontal plane, distance travelled, end-to-start gap and the drift budget. The thesis pipeline and
//! the filter run in the worker (`Track` job, `position_jobs`) with a progress bar and Cancel. A tick holds
//! the filter's heading to the building's axes (heuristic drift elimination, off by default). The plots
//! appear with the first track (no empty frames before).

use std::sync::Arc;

use leptos::html::Canvas;
use leptos::prelude::*;
use nalgebra::Vector3;

use imu_core::navigation::magnetic_north::MagneticNorth;
use imu_core::navigation::motion_mode::{choose_mode, MotionMode};

use super::frame_note::heading_gauge_note;
use super::position_jobs::{
    failed_sentence, parse_threshold, plain_result, track_job, track_result, Algo, PositionResult,
    TrackChoices,
};
use super::position_state::{algo_label, use_position_state, Computed};
use crate::plot::{decimate, draw_path, draw_series, Layer, LayerStyle, PlotCanvas, SeriesSpec};
use crate::state::use_app_state;
use crate::worker::client::measured;

/// What the screen says before a track exists (no empty plot frames are shown).
const PLACEHOLDER: &str =
    "Press Compute to track the current recording: its position, path and velocity plots appear here.";

/// What the magnetometer tick does, beside it.
const MAG_HINT: &str = "Each stance's field must match the start's (norm within 3 %, dip within 2 deg), hold steady and pass \
    a chi-square gate before it turns heading; the summary counts the stances taken and refused. It needs a calibrated \
    magnetometer (a calibration with one applied, or a file calibrated already, as x-io's CalInertialAndMag): an \
    uncalibrated one's field changes with the board's attitude, and every stance is refused. ZUPT filter only.";

/// `s` with its first letter in capitals (the core's sentences start in lower case to follow a semicolon).
fn capitalised(s: &str) -> String {
    let mut c = s.chars();
    c.next()
        .map(|f| f.to_uppercase().chain(c).collect())
        .unwrap_or_default()
}

fn cols(v: &[Vector3<f64>]) -> Vec<[f64; 3]> {
    v.iter().map(|p| [p.x, p.y, p.z]).collect()
}

#[component]
pub fn PositionScreen() -> impl IntoView {
    let state = use_app_state();
    // Settings, result and the running job live in the app (`position_state`): they outlive the screen.
    let ps = use_position_state();
    let (algo, mode, mode_reason, result, threshold_text, truth, job) = (
        ps.algo,
        ps.mode,
        ps.mode_reason,
        ps.result,
        ps.threshold_text,
        ps.truth,
        ps.job,
    );
    let (hold_heading, use_mag, north_up) = (ps.hold_heading, ps.use_mag, ps.north_up);
    let error = ps.error;
    // Whether the recording has a magnetometer, and the magnetometer tick as it stands (the user's, or the
    // default: on when the calibration applied has a magnetometer).
    let has_mag = move || {
        state.recording_len.track();
        state.recording_version.track();
        state.recording.with_value(|r| r.mag.is_some())
    };
    let mag_on = move || {
        has_mag()
            && use_mag.get().unwrap_or_else(|| {
                state
                    .recording_calibration()
                    .is_some_and(|c| c.magnetometer.is_some())
            })
    };
    // Whether the path is drawn aligned to a file's ground truth (then it is not turned north-up).
    let truth_aligned = move || truth.with(|t| matches!(t, Some(Ok(_))));
    // The north north-up is offered with: the shown track's, once a later stance confirmed it, unless the
    // path is drawn aligned to a truth.
    let offered_north = move || {
        result
            .with(|r| r.as_ref().and_then(|d| d.north))
            .filter(|n| n.is_confirmed() && !truth_aligned())
    };
    // The north the plots are turned by: the offered one, when the tick is on.
    let turned_by = move || offered_north().filter(|_| north_up.get());
    // Whether a track is shown (the plots exist only then).
    let has_track = Memo::new(move |_| result.with(Option::is_some));
    // A failed Compute: says why and keeps the track already shown.
    let fail = move |e: String| {
        let _ = error.try_set(Some(e));
    };
    // Sets the result and, where the recording's file carried ground truth, compares the track with it.
    let finish = move |r: Result<PositionResult, String>, c: Computed| {
        let d = match r {
            Ok(d) => d,
            Err(e) => return fail(e),
        };
        let cmp = state.truth.try_with_value(|t| {
            t.as_ref().map(|t| {
                t.compare(&d.position_m)
                    .map(Arc::new)
                    .map_err(|e| e.to_string())
            })
        });
        let _ = truth.try_set(cmp.flatten());
        let _ = ps.computed.try_set(Some(c));
        let _ = error.try_set(None);
        let _ = result.try_set(Some(Arc::new(d)));
    };
    let acc = NodeRef::<Canvas>::new();
    let vel = NodeRef::<Canvas>::new();
    let pos = NodeRef::<Canvas>::new();
    let path = NodeRef::<Canvas>::new();

    // The thesis pipeline and the ZUPT filter run in the worker (a filter pass over 20k samples would
    // freeze the page); the plain double integration is a single cheap loop and runs here.
    let compute = move |_| {
        // The calibration is applied only where it belongs, or where the user ticked it on (`provenance`).
        let cal = state.recording_calibration();
        let a = algo.get_untracked();
        // What the track will have been computed with, said beside it once it is shown.
        let computed = Computed {
            method: algo_label(a),
            calibration: untrack(|| state.recording_use().label),
            recording_id: state.recording_id.get_untracked(),
        };
        error.set(None);
        let Some(method) = a.track_method() else {
            let r = state
                .recording
                .with_value(|rec| plain_result(rec, cal.as_ref()));
            finish(r, computed);
            return;
        };
        let threshold = match parse_threshold(&threshold_text.get_untracked()) {
            Ok(t) => t,
            Err(e) => return fail(e),
        };
        let m = mode.get_untracked();
        let hand_held = match m.as_str() {
            "foot" => {
                mode_reason.set(Some("foot-mounted: chosen by the user".into()));
                false
            }
            "hand" => {
                mode_reason.set(Some("moved by hand on a table: chosen by the user".into()));
                true
            }
            _ => {
                let c = state.recording.with_value(choose_mode);
                let hand = c.as_ref().is_none_or(|c| c.mode == MotionMode::HandHeld);
                mode_reason.set(c.map(|c| format!("auto: {}", c.reason)));
                hand
            }
        };
        // The gyro samples are read as the recording's source declares them (`provenance::gyro_stamp`).
        let board = state.recording_board.get_untracked();
        let hold = ps.hold_heading.get_untracked();
        // The tick as shown (its default is the core's own, so the job says it either way).
        let magnetometer = Some(untrack(mag_on));
        let track = measured("imu-lab:job-build", || {
            state.recording.with_value(|rec| {
                track_job(
                    rec,
                    cal,
                    &TrackChoices {
                        method,
                        hand_held,
                        threshold,
                        board: &board,
                        hold_heading: hold,
                        magnetometer,
                    },
                )
            })
        });
        let track = match track {
            Ok(j) => j,
            Err(e) => return fail(e),
        };
        job.start(track, Some(algo_label(a)), move |r| {
            finish(r.and_then(track_result), computed);
        });
    };

    // Data whose accelerometer or gyrometer is not in SI (an imucal session's raw counts, `data_units`).
    let units_warning = move || {
        let board = state.recording_board.get();
        let cal_board = state
            .recording_use()
            .apply
            .then(|| state.active.with(|a| a.as_ref().map(|a| a.board.clone())))
            .flatten();
        crate::data_units::tracking_units_warning(&board, cal_board.as_deref())
    };
    Effect::new(move |_| {
        let Some(d) = result.get() else { return };
        let north = turned_by();
        let columns = 600;
        // Not metres when the data was not in SI: the axes say so.
        let not_si = untrack(units_warning).is_some();
        let (m, mps, mps2) = if not_si {
            (
                "not m: raw counts read as m/s^2",
                "not m/s: raw counts read as m/s^2",
                "raw counts (unit unknown)",
            )
        } else {
            ("m", "m/s", "m/s^2")
        };
        let draw3 = |node: NodeRef<Canvas>, title: &str, unit: &str, v: &[Vector3<f64>]| {
            if let Some(c) = node.get() {
                let b = decimate(&d.t_s, &cols(v), columns);
                let spec = SeriesSpec {
                    title,
                    unit,
                    channels: if north.is_some() {
                        ["east", "north", "up"]
                    } else {
                        ["x", "y", "z"]
                    },
                    x_range: None,
                };
                let _ = draw_series(
                    &c,
                    &spec,
                    &[Layer {
                        name: "",
                        style: LayerStyle::Solid,
                        buckets: &b,
                    }],
                );
            }
        };
        // North-up turns positions and velocities about the vertical (x east, y magnetic north).
        fn turn<'a>(
            north: Option<MagneticNorth>,
            v: &'a [Vector3<f64>],
        ) -> std::borrow::Cow<'a, [Vector3<f64>]> {
            match north {
                Some(n) => std::borrow::Cow::Owned(n.rotate(v)),
                None => std::borrow::Cow::Borrowed(v),
            }
        }
        let shown = turn(north, &d.position_m);
        draw3(pos, "Position", m, &shown);
        draw3(vel, "Velocity", mps, &turn(north, &d.velocity_mps));
        if let Some(a) = &d.acc_world {
            draw3(acc, "Acceleration, gravity removed (world frame)", mps2, a);
        }
        if let Some(c) = path.get() {
            let xy = |v: &[Vector3<f64>]| v.iter().map(|p| (p.x, p.y)).collect::<Vec<_>>();
            let t = truth.get().and_then(Result::ok);
            let (title, track, reference) = match &t {
                Some(t) => (
                    format!(
                        "Path in the horizontal plane, aligned to the {} truth as its source aligns it",
                        t.source.name()
                    ),
                    t.track_m.as_slice(),
                    Some(xy(&t.truth_m)),
                ),
                None => (
                    if north.is_some() {
                        "Path in the horizontal plane, magnetic north up"
                            .to_string()
                    } else {
                        "Path in the horizontal plane".to_string()
                    },
                    &*shown,
                    None,
                ),
            };
            let axes = if north.is_some() {
                ("east (m)", "north (m)")
            } else {
                ("x (m)", "y (m)")
            };
            let marks: Vec<(f64, f64)> = d
                .stance_mid
                .iter()
                .filter_map(|&k| track.get(k).map(|p| (p.x, p.y)))
                .collect();
            let marks_name = format!("stances ({})", marks.len());
            let _ = draw_path(
                &c,
                &title,
                axes,
                "m",
                &xy(track),
                reference.as_deref().map(|r| ("ground truth", r)),
                (!marks.is_empty()).then_some((marks_name.as_str(), marks.as_slice())),
            );
        }
    });

    let north_available = move || offered_north().is_some();
    let north_hint = move || {
        let north = result.with(|r| r.as_ref().map(|d| d.north));
        match north {
            None => "Compute a track with the magnetometer first: north comes from the field at the start, once a later stance's field agrees with it.".to_string(),
            Some(None) => "This track did not use the magnetometer: tick it above and Compute again.".to_string(),
            Some(Some(n)) if n.is_confirmed() && truth_aligned() => {
                format!("The path is drawn aligned to the file's ground truth. {}", capitalised(&n.sentence()))
            }
            Some(Some(n)) => capitalised(&n.sentence()),
        }
    };

    // Why the last Compute failed; a track already shown stays, and says it is the earlier one.
    let error_view = move || {
        error.get().map(|e| {
            let kept = result.with(Option::is_some);
            view! { <p class="error" id="position-error" role="alert">{failed_sentence(&e, kept)}</p> }
        })
    };
    let summary = move || match result.get() {
        None => error
            .with(Option::is_none)
            .then(|| view! { <p class="hint" id="position-placeholder">{PLACEHOLDER}</p> })
            .into_any(),
        Some(d) => {
            let duration = d.t_s.last().unwrap_or(&0.0) - d.t_s.first().unwrap_or(&0.0);
            let end = d.position_m.last().copied().unwrap_or_default();
            let (end, end_label) = match turned_by() {
                Some(n) => (n.north_up() * end, "end position east, north, up"),
                None => (end, "end position x, y, z"),
            };
            view! {
                <div>
                    <table class="numbers" id="position-summary">
                        <tr><td>"duration"</td><td>{format!("{duration:.2} s")}</td></tr>
                        <tr><td>"distance travelled"</td><td>{format!("{:.3} m", d.distance_m)}</td></tr>
                        <tr><td>"end to start"</td><td>{format!("{:.3} m", d.end_to_start_m)}</td></tr>
                        <tr><td>{end_label}</td><td>{format!("{:.3}, {:.3}, {:.3} m", end.x, end.y, end.z)}</td></tr>
                    </table>
                    <p class="hint" id="position-computed">{move || ps.computed.get().map(|c| {
                        let stale = c.recording_id != state.recording_id.get();
                        format!("computed with the {}, data {}{}", c.method, c.calibration,
                            if stale { "; on an earlier recording: press Compute to track the current one" } else { "" })
                    })}</p>
                    <p class="hint" id="position-summary-line">{d.summary.clone()}</p>
                    {d.threshold_reason.clone().map(|r| view! { <p class="hint" id="position-threshold-reason">{format!("stance threshold: {r}")}</p> })}
                    {move || truth.get().map(|t| match t {
                        Ok(t) => view! { <p id="position-truth">{t.sentence()}</p> }.into_any(),
                        Err(e) => view! { <p class="error" id="position-truth">{format!("not scored against the file's truth: {e}")}</p> }.into_any(),
                    })}
                </div>
            }
            .into_any()
        }
    };

    view! {
        <section class="screen position">
            <h2>"Position"</h2>
            <p class="hint">
                "The thesis pipeline removes gravity and integrates twice (5.2, 5.4) and drifts; the zero-velocity-aided "
                "filter (ZUPT) resets the velocity whenever the board stands still. Plain double integration shows the "
                "gravity-removed acceleration it integrates."
            </p>
            <div class="toolbar">
                <span>{move || { state.recording_len.track(); state.recording_version.track(); format!("recording: {} samples", state.recording.with_value(|r| r.len())) }}</span>
                <label>"method "
                    <select id="position-method" prop:value=move || algo.get().as_str()
                        on:change=move |ev| algo.set(Algo::parse(&event_target_value(&ev)))>
                        {[Algo::Zupt, Algo::Thesis, Algo::Plain].into_iter().map(|a| view! {
                            <option value=a.as_str() selected=move || algo.get() == a>{algo_label(a)}</option>
                        }).collect_view()}
                    </select>
                </label>
                <label>"mounting "
                    <select id="position-mode" prop:value=move || mode.get()
                        on:change=move |ev| mode.set(event_target_value(&ev))>
                        {[("auto", "auto (from the recording)"), ("foot", "foot-mounted"), ("hand", "moved by hand on a table")]
                            .into_iter().map(|(v, l)| view! {
                                <option value=v selected=move || mode.get() == v>{l}</option>
                            }).collect_view()}
                    </select>
                </label>
                <label>"stance threshold "
                    <input id="position-threshold" type="text" inputmode="decimal" size="9" placeholder="auto"
                        aria-describedby="position-threshold-help"
                        prop:value=move || threshold_text.get()
                        on:change=move |ev| threshold_text.set(event_target_value(&ev)) />
                </label>
                <span class="visually-hidden" id="position-threshold-help">"empty: chosen from the recording; a number such as 2.5e5 overrides it"</span>
                {move || state.active.get().map(|c| view! {
                    <label>
                        <input id="position-apply-cal" type="checkbox" prop:checked=move || state.recording_use().apply
                            on:change=move |ev| state.set_cal_choice(Some(event_target_checked(&ev))) />
                        {format!(" apply the calibration \"{}\"", c.name)}
                    </label>
                })}
                <button id="position-compute" disabled=move || job.running.get() on:click=compute>"Compute"</button>
                {job.progress_view("position", fail)}
            </div>
            <div class="hold-heading">
                <input id="position-hold-heading" type="checkbox" aria-describedby="position-hold-heading-help"
                    prop:checked=move || hold_heading.get()
                    disabled=move || algo.get() != Algo::Zupt
                    on:change=move |ev| hold_heading.set(event_target_checked(&ev)) />
                <label for="position-hold-heading">" Hold heading to the building's corridors (heuristic drift elimination)"</label>
                <p class="hint" id="position-hold-heading-help">
                    "Straight strides within 10 deg of a building axis (set by the first straight stretch, every 90 deg from it) "
                    "pull heading onto it; it bends any walk that is not along corridors: leave it off there. ZUPT filter only."
                </p>
            </div>
            <div class="hold-heading">
                <input id="position-magnetometer" type="checkbox" aria-describedby="position-magnetometer-help"
                    prop:checked=mag_on
                    disabled=move || algo.get() != Algo::Zupt || !has_mag()
                    on:change=move |ev| use_mag.set(Some(event_target_checked(&ev))) />
                <label for="position-magnetometer">" Heading from the magnetometer where its field is clean"</label>
                <p class="hint" id="position-magnetometer-help">{move || if has_mag() {
                    MAG_HINT
                } else if state.recording.with_value(|r| r.is_empty()) {
                    "No recording yet: the tick is offered for one with a magnetometer."
                } else {
                    "This recording has no magnetometer."
                }}</p>
            </div>
            <div class="hold-heading">
                <input id="position-north-up" type="checkbox" aria-describedby="position-north-up-help"
                    prop:checked=move || north_up.get() && north_available()
                    disabled=move || !north_available()
                    on:change=move |ev| north_up.set(event_target_checked(&ev)) />
                <label for="position-north-up">" Draw the track north-up (x east, y magnetic north)"</label>
                <p class="hint" id="position-north-up-help">{north_hint}</p>
            </div>
            <p class="hint calibration-use" id="position-calibration">{move || {
                let u = state.recording_use();
                if u.why.is_empty() { "data: raw (no calibration selected in the Library)".to_string() } else { format!("data: {}: {}", u.label, u.why) }
            }}</p>
            {move || state.recording_use().apply.then(|| state.active.with(|a| a.as_ref().and_then(heading_gauge_note))).flatten()
                .map(|t| view! { <p class="hint" id="position-heading-gauge">{t}</p> })}
            {move || units_warning().map(|w| view! { <p class="warning" id="position-units" role="status">{w}</p> })}
            {move || mode_reason.get().map(|r| view! { <p class="hint" id="position-mode-reason">{r}</p> })}
            {error_view}
            {summary}
            // No empty frames before a track exists: the plots come with the first result (the draw effect
            // follows the canvases' node refs, so it draws once they are mounted).
            {move || has_track.get().then(|| view! {
                <div class="plots">
                    <PlotCanvas id="position-xyz" node_ref=pos />
                    <PlotCanvas id="position-path" node_ref=path height=320 />
                    <PlotCanvas id="position-velocity" node_ref=vel />
                    {move || result.with(|r| r.as_ref().is_some_and(|d| d.acc_world.is_some())).then(|| view! { <PlotCanvas id="position-acc" node_ref=acc /> })}
                </div>
            })}
        </section>
    }
}
