//! Position screen: for the current recording (calibrated with the active calibration when one is
//! selected), `imu_core::navigation::position::track` with the thesis pipeline (5.2, 5.4: gravity removal and double
//! integration) or the zero-velocity-aided filter (ZUPT), or the plain double integration of
//! `dead_reckoning` with the gravity-removed acceleration shown; x/y/z against time, the path in the
//! horizontal plane, distance travelled, end-to-start gap and the drift budget. The thesis pipeline and
//! the filter run in the worker (`Track` job, `position_jobs`) with a progress bar and Cancel.

use std::sync::Arc;

use leptos::html::Canvas;
use leptos::prelude::*;
use nalgebra::Vector3;

use imu_core::navigation::ground_truth::TruthComparison;
use imu_core::navigation::motion_mode::{choose_mode, MotionMode};

use super::position_jobs::{
    parse_threshold, plain_result, track_job, track_result, Algo, PositionResult,
};
use super::shared_worker::ScreenJob;
use crate::plot::{decimate, draw_path, draw_series, Layer, LayerStyle, PlotCanvas, SeriesSpec};
use crate::state::use_app_state;
use crate::worker::client::measured;

fn cols(v: &[Vector3<f64>]) -> Vec<[f64; 3]> {
    v.iter().map(|p| [p.x, p.y, p.z]).collect()
}

#[component]
pub fn PositionScreen() -> impl IntoView {
    let state = use_app_state();
    let (use_cal, set_use_cal) = signal(true);
    let (algo, set_algo) = signal(Algo::Zupt);
    // "auto" (chosen from the recording by `motion_mode::choose_mode`), "foot" or "hand".
    let (mode, set_mode) = signal(String::from("auto"));
    let (mode_reason, set_mode_reason) = signal(None::<String>);
    let (result, set_result) = signal(None::<Result<Arc<PositionResult>, String>>);
    // The stance threshold box: empty chooses it from the recording.
    let threshold_text = RwSignal::new(String::new());
    // The track against the file's ground truth (PyShoe trials), scored as its source scores.
    let truth = RwSignal::new(None::<Result<Arc<TruthComparison>, String>>);
    // Sets the result and, where the recording's file carried ground truth, compares the track with it.
    let finish = move |r: Result<PositionResult, String>| {
        let cmp = r.as_ref().ok().and_then(|d| {
            state.truth.with_value(|t| {
                t.as_ref().map(|t| {
                    t.compare(&d.position_m)
                        .map(Arc::new)
                        .map_err(|e| e.to_string())
                })
            })
        });
        truth.set(cmp);
        set_result.set(Some(r.map(Arc::new)));
    };
    let job = ScreenJob::default();
    let acc = NodeRef::<Canvas>::new();
    let vel = NodeRef::<Canvas>::new();
    let pos = NodeRef::<Canvas>::new();
    let path = NodeRef::<Canvas>::new();

    // The thesis pipeline and the ZUPT filter run in the worker (a filter pass over 20k samples would
    // freeze the page); the plain double integration is a single cheap loop and runs here.
    let compute = move |_| {
        let cal = if use_cal.get_untracked() {
            state.active.get_untracked()
        } else {
            None
        };
        let a = algo.get_untracked();
        let Some(method) = a.track_method() else {
            let r = state
                .recording
                .with_value(|rec| plain_result(rec, cal.as_ref()));
            finish(r);
            return;
        };
        let threshold = match parse_threshold(&threshold_text.get_untracked()) {
            Ok(t) => t,
            Err(e) => {
                truth.set(None);
                set_result.set(Some(Err(e)));
                return;
            }
        };
        let m = mode.get_untracked();
        let hand_held = match m.as_str() {
            "foot" => {
                set_mode_reason.set(Some("foot-mounted: chosen by the user".into()));
                false
            }
            "hand" => {
                set_mode_reason.set(Some("moved by hand on a table: chosen by the user".into()));
                true
            }
            _ => {
                let c = state.recording.with_value(choose_mode);
                let hand = c.as_ref().is_none_or(|c| c.mode == MotionMode::HandHeld);
                set_mode_reason.set(c.map(|c| format!("auto: {}", c.reason)));
                hand
            }
        };
        let track = measured("imu-lab:job-build", || {
            state
                .recording
                .with_value(|rec| track_job(rec, cal, method, hand_held, threshold))
        });
        let track = match track {
            Ok(j) => j,
            Err(e) => {
                set_result.set(Some(Err(e)));
                return;
            }
        };
        let label = match a {
            Algo::Thesis => "thesis pipeline",
            _ => "ZUPT filter",
        };
        job.start(track, Some(label), move |r| {
            let r = r.and_then(track_result);
            finish(r);
        });
    };

    Effect::new(move |_| {
        let Some(Ok(d)) = result.get() else { return };
        let columns = 600;
        let draw3 = |node: NodeRef<Canvas>, title: &str, unit: &str, v: &[Vector3<f64>]| {
            if let Some(c) = node.get() {
                let b = decimate(&d.t_s, &cols(v), columns);
                let spec = SeriesSpec {
                    title,
                    unit,
                    channels: ["x", "y", "z"],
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
        draw3(pos, "Position", "m", &d.position_m);
        draw3(vel, "Velocity", "m/s", &d.velocity_mps);
        if let Some(a) = &d.acc_world {
            draw3(
                acc,
                "Acceleration, gravity removed (world frame)",
                "m/s^2",
                a,
            );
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
                    &t.track_m,
                    Some(xy(&t.truth_m)),
                ),
                None => (
                    "Path in the horizontal plane".to_string(),
                    &d.position_m,
                    None,
                ),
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
                ("x (m)", "y (m)"),
                "m",
                &xy(track),
                reference.as_deref().map(|r| ("ground truth", r)),
                (!marks.is_empty()).then_some((marks_name.as_str(), marks.as_slice())),
            );
        }
    });

    let summary = move || match result.get() {
        None => {
            view! { <p class="hint">"Press Compute to track the current recording."</p> }.into_any()
        }
        Some(Err(e)) => view! { <p class="error" role="alert">{e}</p> }.into_any(),
        Some(Ok(d)) => {
            let duration = d.t_s.last().unwrap_or(&0.0) - d.t_s.first().unwrap_or(&0.0);
            let end = d.position_m.last().copied().unwrap_or_default();
            view! {
                <div>
                    <table class="numbers" id="position-summary">
                        <tr><td>"duration"</td><td>{format!("{duration:.2} s")}</td></tr>
                        <tr><td>"distance travelled"</td><td>{format!("{:.3} m", d.distance_m)}</td></tr>
                        <tr><td>"end to start"</td><td>{format!("{:.3} m", d.end_to_start_m)}</td></tr>
                        <tr><td>"end position x, y, z"</td><td>{format!("{:.3}, {:.3}, {:.3} m", end.x, end.y, end.z)}</td></tr>
                    </table>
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
                    <select id="position-method" on:change=move |ev| set_algo.set(Algo::parse(&event_target_value(&ev)))>
                        <option value="zupt" selected=true>"ZUPT filter (improved)"</option>
                        <option value="thesis">"thesis pipeline"</option>
                        <option value="plain">"plain double integration"</option>
                    </select>
                </label>
                <label>"mounting "
                    <select id="position-mode" on:change=move |ev| set_mode.set(event_target_value(&ev))>
                        <option value="auto" selected=true>"auto (from the recording)"</option>
                        <option value="foot">"foot-mounted"</option>
                        <option value="hand">"moved by hand on a table"</option>
                    </select>
                </label>
                <label>"stance threshold "
                    <input id="position-threshold" type="text" inputmode="decimal" size="9" placeholder="auto"
                        aria-describedby="position-threshold-help"
                        prop:value=move || threshold_text.get()
                        on:change=move |ev| threshold_text.set(event_target_value(&ev)) />
                </label>
                <span class="visually-hidden" id="position-threshold-help">"empty: chosen from the recording; a number such as 2.5e5 overrides it"</span>
                <label>
                    <input type="checkbox" prop:checked=use_cal on:change=move |ev| set_use_cal.set(event_target_checked(&ev)) />
                    " apply the active calibration"
                </label>
                <button id="position-compute" disabled=move || job.running.get() on:click=compute>"Compute"</button>
                {job.progress_view("position", move |e| set_result.set(Some(Err(e))))}
            </div>
            {move || mode_reason.get().map(|r| view! { <p class="hint" id="position-mode-reason">{r}</p> })}
            {summary}
            <div class="plots">
                <PlotCanvas id="position-xyz" node_ref=pos />
                <PlotCanvas id="position-path" node_ref=path height=320 />
                <PlotCanvas id="position-velocity" node_ref=vel />
                {move || (algo.get() == Algo::Plain).then(|| view! { <PlotCanvas id="position-acc" node_ref=acc /> })}
            </div>
        </section>
    }
}
