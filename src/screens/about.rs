//! The "About, help and board" panel in the header (issue 18 item 11): the app's version, how to use the
//! page in four steps, and what the data comes from (source, the board as identified, its firmware config,
//! the active calibration and whether it is applied).

use leptos::prelude::*;

use crate::source::SerialState;
use crate::state::use_app_state;

/// The app's version (the crate's, from Cargo.toml).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

#[component]
pub fn AboutPanel() -> impl IntoView {
    let state = use_app_state();
    let config = move || match state.serial.get() {
        SerialState::Connected {
            config: Some(c), ..
        } => c,
        SerialState::Connected { config: None, .. } => {
            "connected; waiting for the board's config frame".into()
        }
        _ => "no board on Web Serial".into(),
    };
    view! {
        <details class="about" id="about">
            <summary>{format!("About, help and board (imu-lab {VERSION})")}</summary>
            <div class="about-body">
                <p>{format!("imu-lab {VERSION}: Leporcq (2018), Position Estimation Using an Inertial Measurement Unit Without Tracking System, in the browser, each method beside an improved one.")}</p>
                <ol class="help">
                    <li>"Pick a source: the simulated board (no hardware needed), a board on Web Serial, or a recording file."</li>
                    <li>"Calibrate: record each step's motion and press Solve; save the result to the Library."</li>
                    <li>"Library: select the calibration to apply. It is applied by default only to data from the board it was made on; every result says \"raw\" or which calibration it used."</li>
                    <li>"Position: track a recording (stop-and-go on a table, or a foot-mounted walk)."</li>
                </ol>
                <table class="numbers" id="about-board">
                    <tr><td>"source"</td><td>{move || state.source_name.get()}</td></tr>
                    <tr><td>"board (live data)"</td><td id="about-data-board">{move || state.data_board.get()}</td></tr>
                    <tr><td>"recording made on"</td><td id="about-recording-board">{move || state.recording_board.get()}</td></tr>
                    <tr><td>"firmware config"</td><td>{config}</td></tr>
                    <tr><td>"calibration"</td><td>{move || {
                        let u = state.live_use();
                        if u.why.is_empty() { "none selected: raw data".to_string() } else { format!("{}: {}", u.label, u.why) }
                    }}</td></tr>
                </table>
                <p class="hint">"Formats: docs/recording-format.md, docs/calibration-format.md, docs/protocol.md in the repository."</p>
            </div>
        </details>
    }
}
