//! Live screen: the link's counters (sample rate, frames dropped, CRC errors, resyncs), time series of
//! accelerometer, gyrometer, magnetometer and temperature (raw, and calibrated
//! when a calibration is active), Record / Stop and CSV export of the recording.

use std::cell::{Cell, RefCell};
use std::rc::Rc;

use imu_core::calibration::SensorKind;
use leptos::html::Canvas;
use leptos::prelude::*;

use super::record_guard::{export_recording, record_action, replace_prompt, RecordAction};
use crate::plot::{LayerStyle, LiveLayer, LivePlot, MinMaxBuffer, PlotCanvas};
use crate::source::link_state::link_state;
use crate::state::{use_app_state, AppState, LiveBuffers, LIVE_WINDOW_S};

/// Which live buffer a plot shows.
#[derive(Clone, Copy)]
enum Channel3 {
    Acc,
    Gyr,
    Mag,
}

impl Channel3 {
    fn kind(self) -> SensorKind {
        match self {
            Channel3::Acc => SensorKind::Accelerometer,
            Channel3::Gyr => SensorKind::Gyrometer,
            Channel3::Mag => SensorKind::Magnetometer,
        }
    }
}

fn raw_and_cal(l: &LiveBuffers, c: Channel3) -> (&MinMaxBuffer<3>, &MinMaxBuffer<3>) {
    match c {
        Channel3::Acc => (&l.acc, &l.acc_cal),
        Channel3::Gyr => (&l.gyr, &l.gyr_cal),
        Channel3::Mag => (&l.mag, &l.mag_cal),
    }
}

/// Redraws a 3-channel live plot on every animation frame that brought data: calibrated over faint raw
/// when a calibration is active, raw alone otherwise.
fn live_plot3(
    state: AppState,
    node: NodeRef<Canvas>,
    title: &'static str,
    c: Channel3,
    err: WriteSignal<Option<String>>,
) {
    let kind = c.kind();
    let plot = Rc::new(RefCell::new(LivePlot::new(
        title,
        kind.unit(),
        ["x", "y", "z"],
        LIVE_WINDOW_S,
    )));
    let plot_unit = Cell::new(kind.unit());
    Effect::new(move |_| {
        state.frame.track();
        // Calibrated traces only where the calibration is applied (its own board, or ticked on).
        let calibrated = state.live_use().apply;
        // The unit the source states (an imucal session's raw counts are not m/s^2, `data_units`).
        let unit = {
            let cal_board = calibrated
                .then(|| {
                    state
                        .active
                        .with_untracked(|a| a.as_ref().map(|a| a.board.clone()))
                })
                .flatten();
            state
                .data_board
                .with(|b| crate::data_units::plot_unit(b, kind, cal_board.as_deref()))
        };
        if plot_unit.get() != unit {
            plot_unit.set(unit);
            *plot.borrow_mut() = LivePlot::new(title, unit, ["x", "y", "z"], LIVE_WINDOW_S);
        }
        let Some(canvas) = node.get() else { return };
        let result = state.live.with_value(|l| {
            let (raw, cal) = raw_and_cal(l, c);
            let mut plot = plot.borrow_mut();
            if calibrated && !cal.is_empty() {
                plot.draw(
                    &canvas,
                    &[
                        LiveLayer {
                            name: "raw",
                            style: LayerStyle::Faint,
                            buffer: raw,
                        },
                        LiveLayer {
                            name: "calibrated",
                            style: LayerStyle::Solid,
                            buffer: cal,
                        },
                    ],
                )
            } else {
                plot.draw(
                    &canvas,
                    &[LiveLayer {
                        name: "",
                        style: LayerStyle::Solid,
                        buffer: raw,
                    }],
                )
            }
        });
        if let Err(e) = result {
            err.set(Some(e.to_string()));
        }
    });
}

#[component]
pub fn LiveScreen() -> impl IntoView {
    let state = use_app_state();
    let (plot_error, set_plot_error) = signal(None::<String>);
    let acc = NodeRef::<Canvas>::new();
    let gyr = NodeRef::<Canvas>::new();
    let mag = NodeRef::<Canvas>::new();
    let temp = NodeRef::<Canvas>::new();
    live_plot3(state, acc, "Accelerometer", Channel3::Acc, set_plot_error);
    live_plot3(state, gyr, "Gyrometer", Channel3::Gyr, set_plot_error);
    live_plot3(state, mag, "Magnetometer", Channel3::Mag, set_plot_error);
    let temp_plot = Rc::new(RefCell::new(LivePlot::new(
        "Temperature",
        "degC",
        ["T"],
        LIVE_WINDOW_S,
    )));
    Effect::new(move |_| {
        state.frame.track();
        let Some(canvas) = temp.get() else { return };
        let result = state.live.with_value(|l| {
            temp_plot.borrow_mut().draw(
                &canvas,
                &[LiveLayer {
                    name: "",
                    style: LayerStyle::Solid,
                    buffer: &l.temp,
                }],
            )
        });
        if let Err(e) = result {
            set_plot_error.set(Some(e.to_string()));
        }
    });

    let link = state.link;
    // Seconds since the frame count last moved (checked once a second): a board that stops sending leaves
    // the counters still, which the link state then says.
    let silent_s = RwSignal::new(0u32);
    {
        let last_frames = Rc::new(Cell::new(0u64));
        let tick = move || {
            let Some(view) = link.try_get_untracked() else {
                return;
            };
            let same = view.frames == last_frames.get();
            last_frames.set(view.frames);
            let next = if same && view.frames > 0 {
                silent_s.get_untracked().saturating_add(1)
            } else {
                0
            };
            if silent_s.try_get_untracked() != Some(next) {
                silent_s.try_set(next);
            }
        };
        if let Ok(handle) = set_interval_with_handle(tick, std::time::Duration::from_secs(1)) {
            on_cleanup(move || handle.clear());
        }
    }
    let shown_state = move || {
        let v = link.get();
        link_state(state.connected.get(), v.frames, v.rate_hz, silent_s.get())
    };
    // Record over a stopped recording that was neither exported nor imported asks first (`record_guard`).
    let confirm_replace = RwSignal::new(false);
    let record = move |_| match record_action(&state) {
        RecordAction::Stop => state.stop_recording(),
        RecordAction::Ask => confirm_replace.set(true),
        RecordAction::Start => state.start_recording(),
    };
    let (export_error, set_export_error) = signal(None::<String>);
    // Export raw or calibrated: by default as the recording is shown (`AppState::recording_use`).
    let export_choice = RwSignal::new(None::<bool>);
    let export_calibrated = move || {
        state.active.with(|a| a.is_some())
            && export_choice
                .get()
                .unwrap_or_else(|| state.recording_use().apply)
    };
    let export_csv = move |_| {
        set_export_error.set(export_recording(state, untrack(export_calibrated)).err());
    };
    let rec_seconds = move || {
        state.recording_len.track();
        state
            .recording
            .with_value(|r| match (r.t_s.first(), r.t_s.last()) {
                (Some(a), Some(b)) => b - a,
                _ => 0.0,
            })
    };

    view! {
        <section class="screen live">
            <h2>"Live"</h2>
            <div class="stats" id="live-stats">
                <span class="stat"><b>{move || format!("{:.0}", link.get().rate_hz)}</b>" Hz"</span>
                <span class="stat">"frames "<b>{move || link.get().frames}</b></span>
                <span class="stat" class:bad=move || { link.get().dropped > 0 }>"dropped "<b>{move || link.get().dropped}</b></span>
                <span class="stat" class:bad=move || { link.get().crc_errors > 0 }>"CRC errors "<b>{move || link.get().crc_errors}</b></span>
                <span class="stat" class:bad=move || { link.get().resyncs > 0 }>"resyncs "<b>{move || link.get().resyncs}</b></span>
                <span class="stat" id="live-link-state" class:bad=move || shown_state().1>
                    {move || shown_state().0}
                </span>
                <span class="stat calibration" id="live-calibration">{move || {
                    let u = state.live_use();
                    if u.why.is_empty() { "raw data (no calibration selected in the Library)".to_string() } else { format!("{}: {}", u.label, u.why) }
                }}</span>
                {move || state.active.get().map(|c| view! {
                    <label class="stat">
                        <input id="live-apply-cal" type="checkbox" prop:checked=move || state.live_use().apply
                            on:change=move |ev| state.set_cal_choice(Some(event_target_checked(&ev))) />
                        {format!(" apply the calibration \"{}\"", c.name)}
                    </label>
                })}
            </div>
            <div class="toolbar">
                <button id="record" class:recording=move || state.recording_on.get() on:click=record>
                    {move || if state.recording_on.get() { "Stop" } else { "Record" }}
                </button>
                <span class="recording-info" id="recording-info">
                    {move || format!("recording: {} samples, {:.1} s", state.recording_len.get(), rec_seconds())}
                </span>
                <button id="export-recording" on:click=export_csv>"Export recording (.csv)"</button>
                {move || state.active.get().map(|c| view! {
                    <label>" as "
                        <select id="export-kind" prop:value=move || if export_calibrated() { "calibrated" } else { "raw" }
                            on:change=move |ev| export_choice.set(Some(event_target_value(&ev) == "calibrated"))>
                            <option value="raw" selected=move || !export_calibrated()>"raw data"</option>
                            <option value="calibrated" selected=export_calibrated>{format!("calibrated with {}", c.name)}</option>
                        </select>
                    </label>
                })}
                {move || export_error.get().map(|e| view! { <span class="error" role="alert">{e}</span> })}
            </div>
            {replace_prompt(state, confirm_replace, "record", export_calibrated, move || state.start_recording())}
            {move || plot_error.get().map(|e| view! { <p class="error">{e}</p> })}
            <div class="plots">
                <PlotCanvas id="live-acc" node_ref=acc />
                <PlotCanvas id="live-gyr" node_ref=gyr />
                <PlotCanvas id="live-mag" node_ref=mag />
                <PlotCanvas id="live-temp" node_ref=temp height=150 />
            </div>
        </section>
    }
}
