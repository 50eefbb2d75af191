//! Record over a stopped recording that was neither exported nor imported (`AppState::recording_saved`)
//! asks first, on every screen with a Record button (Live, each Calibrate step): one decision
//! (`record_action`), one question (`replace_prompt`), one export (`export_recording`).

use leptos::prelude::*;

use crate::state::AppState;

/// What a press of Record does now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RecordAction {
    /// A recording is running: stop it.
    Stop,
    /// The stopped recording holds samples kept nowhere else: ask before replacing it.
    Ask,
    /// Nothing would be lost: start a new recording.
    Start,
}

/// The decision behind every Record button (reads untracked).
pub fn record_action(state: &AppState) -> RecordAction {
    if state.recording_on.get_untracked() {
        RecordAction::Stop
    } else if !state.recording_saved.get_untracked()
        && state.recording.with_value(|r| !r.is_empty())
    {
        RecordAction::Ask
    } else {
        RecordAction::Start
    }
}

/// Exports the recording as CSV (raw, or with the active calibration applied when `calibrated`), marks a
/// stopped recording as kept, and says so in the messages; the file's name on success.
pub fn export_recording(state: AppState, calibrated: bool) -> Result<String, String> {
    let cal = if calibrated {
        state.active.get_untracked()
    } else {
        None
    };
    let info = crate::source::file::ExportInfo {
        source: state.recording_board.get_untracked(),
        calibration: cal
            .as_ref()
            .map(crate::provenance::calibrated_label)
            .unwrap_or_else(|| "raw".into()),
        exported_utc: String::from(js_sys::Date::new_0().to_iso_string()),
    };
    let file = state.recording.with_value(|r| {
        (!r.is_empty()).then(|| match &cal {
            Some(c) => crate::source::file::export_csv(&c.apply(r), &info),
            None => crate::source::file::export_csv(r, &info),
        })
    });
    let Some(f) = file else {
        return Err("the recording is empty: press Record first, or import a file".into());
    };
    crate::source::file::download(&f)?;
    if !state.recording_on.get_untracked() {
        state.recording_saved.set(true);
    }
    state.message_about(
        crate::messages::Topic::Recording,
        format!("exported {} ({})", f.file_name, info.calibration),
    );
    Ok(f.file_name)
}

/// The question shown while `ask` is set and the stopped recording is still unsaved: export it first
/// (calibrated when `calibrated()` says so, as the screen's export would), discard it and record
/// (`start`), or cancel. Element ids
/// start with `id` ("record" on Live: `record-confirm`, `record-confirm-replace`, ...).
pub fn replace_prompt(
    state: AppState,
    ask: RwSignal<bool>,
    id: &'static str,
    calibrated: impl Fn() -> bool + Copy + Send + Sync + 'static,
    start: impl Fn() + Copy + Send + Sync + 'static,
) -> impl IntoView {
    let (export_error, set_export_error) = signal(None::<String>);
    move || {
        (ask.get() && !state.recording_saved.get()).then(|| {
            let (n, secs) = state.recording.with_value(|r| {
                (
                    r.len(),
                    match (r.t_s.first(), r.t_s.last()) {
                        (Some(a), Some(b)) => b - a,
                        _ => 0.0,
                    },
                )
            });
            let export = move |_| {
                set_export_error.set(export_recording(state, untrack(calibrated)).err());
            };
            view! {
                <p class="confirm" id=format!("{id}-confirm") role="alert">
                    {format!("The last recording ({n} samples, {secs:.1} s) was not exported. Record a new one over it? ")}
                    <button id=format!("{id}-confirm-export") class="small" on:click=export>"Export it first"</button>
                    <button id=format!("{id}-confirm-replace") class="small danger" on:click=move |_| {
                        ask.set(false);
                        start();
                    }>"Discard it and record"</button>
                    <button id=format!("{id}-confirm-cancel") class="small" on:click=move |_| ask.set(false)>"Cancel"</button>
                    {move || export_error.get().map(|e| view! { <span class="error">{e}</span> })}
                </p>
            }
        })
    }
}
