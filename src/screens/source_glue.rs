//! Glue between the app state and the sample sources of `crate::source` (simulated board, Web Serial,
//! file): starts and stops them, and turns their events into state (live buffers, recording, counters,
//! messages).

use std::cell::{Cell, RefCell};

use leptos::prelude::*;
use std::rc::Rc;

use crate::messages::Topic;
use crate::source::runner::{run_serial, run_simulated, Running};
use crate::source::serial::{serial_available, SerialConnection};
use crate::source::{self, Link, LinkStats, SerialState, SimSettings, SimulatedBoard, SourceEvent};
use crate::state::{AppState, LinkView};

thread_local! {
    /// The running source and its kind.
    static RUNNING: RefCell<Option<(SourceKind, Running)>> = const { RefCell::new(None) };
    /// Bumped at every start, so the late `Disconnected` of a stopped source is not taken for the new one's.
    static GENERATION: Cell<u64> = const { Cell::new(0) };
    /// Whether a serial port was connected before (Reconnect then needs no port picker).
    static HAD_SERIAL: Cell<bool> = const { Cell::new(false) };
    /// Whether a timer to show the newest link counters is pending (see `on_event`, `Stats`).
    static FLUSH_PENDING: Cell<bool> = const { Cell::new(false) };
}

/// The source picker's choices.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SourceKind {
    Simulated,
    Serial,
    File,
}

/// Whether this browser offers Web Serial (`navigator.serial`; Chromium-based browsers on https or localhost).
pub fn serial_supported() -> bool {
    serial_available().is_ok()
}

/// What the page says when Web Serial is missing (the source module's sentence).
pub fn serial_unsupported_text() -> String {
    serial_available()
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default()
}

/// Stops the running source, if any. A recording in progress is stopped with a sentence: one recording
/// holds one source's samples (two sources' clocks spliced would run backwards).
pub fn stop(state: AppState, next: &str) {
    if let Some((_, r)) = RUNNING.with(|r| r.borrow_mut().take()) {
        r.stop();
    }
    GENERATION.with(|g| g.set(g.get() + 1));
    state.connected.set(false);
    if state.recording_on.get_untracked() {
        state.stop_recording();
        let (n, secs) = state.recording.with_value(|r| {
            let secs = match (r.t_s.first(), r.t_s.last()) {
                (Some(a), Some(b)) => b - a,
                _ => 0.0,
            };
            (r.len(), secs)
        });
        state.message_about(
            Topic::Recording,
            format!(
                "Recording stopped because the source changed to {next}: {n} samples ({secs:.1} s) are kept. \
                 A recording holds one source only; press Record to start a new one."
            ),
        );
    }
}

/// Switches to Web Serial without connecting yet: the previous source stops, the counters, live plots and
/// header start empty, and the picker says what to do.
pub fn choose_serial(state: AppState) {
    stop(state, "Web Serial");
    state.live.update_value(|l| l.clear());
    state.reset_link();
    state.touch();
    state.serial.set(SerialState::NotConnected);
    state.source_name.set("Web Serial: not connected".into());
}

/// Switches to a file: the previous source stops; the header says no file is open yet.
pub fn choose_file(state: AppState) {
    stop(state, "a file");
    state.live.update_value(|l| l.clear());
    state.reset_link();
    state.touch();
    state.source_name.set("file: none opened yet".into());
}

/// Listens for boards this page may use being plugged in again (`navigator.serial` fires `connect`): an
/// unplugged connection then says "press Reconnect". Installed once.
pub fn watch_serial_plugging(state: AppState) {
    use wasm_bindgen::prelude::*;
    use wasm_bindgen::JsCast;
    let Ok(serial) = crate::source::serial::serial() else {
        return;
    };
    let on_connect = Closure::<dyn FnMut(JsValue)>::new(move |_ev: JsValue| {
        let now = state.serial.get_untracked();
        let next = now.plugged_back();
        if next != now {
            state.serial.set(next);
            state.clear_messages(Topic::Source);
            state.message_about(Topic::Source, SerialState::PluggedBack.sentence());
        }
    });
    if let Ok(add) = js_sys::Reflect::get(&serial, &"addEventListener".into())
        .and_then(|f| f.dyn_into::<js_sys::Function>())
    {
        let _ = add.call2(
            &serial,
            &"connect".into(),
            on_connect.as_ref().unchecked_ref(),
        );
    }
    // The listener lives as long as the page.
    on_connect.forget();
}

/// Whether the simulated board is the running source.
pub fn simulated_running(_state: AppState) -> bool {
    RUNNING.with(
        |r| matches!(r.borrow().as_ref(), Some((SourceKind::Simulated, run)) if !run.finished()),
    )
}

/// The event callback for a source started now: events of an older source are dropped.
fn handler(state: AppState) -> Rc<dyn Fn(SourceEvent)> {
    let generation = GENERATION.with(|g| g.get());
    Rc::new(move |ev| {
        if GENERATION.with(|g| g.get()) == generation {
            on_event(state, ev);
        }
    })
}

/// (Re)starts the simulated board with the state's motion, distortion and rate.
pub fn start_simulated(state: AppState) {
    let motion = state.motion.get_untracked();
    stop(state, &format!("the simulated board ({})", motion.label()));
    let settings = SimSettings {
        motion,
        distortion: state.distortion.get_untracked(),
        rate_hz: state.sim_rate_hz.get_untracked(),
        ..SimSettings::default()
    };
    match SimulatedBoard::new(&settings) {
        Ok(board) => {
            state.live.update_value(|l| l.clear());
            state.reset_link();
            state.clear_messages(Topic::Source);
            if state.serial.get_untracked() != SerialState::NotConnected {
                state.serial.set(SerialState::NotConnected);
            }
            let link = Rc::new(RefCell::new(Link::new()));
            let running = run_simulated(board, link, handler(state));
            RUNNING.with(|r| *r.borrow_mut() = Some((SourceKind::Simulated, running)));
            state.connected.set(true);
            state.set_data_board(crate::provenance::simulated_board(settings.distortion));
            state.source_name.set(format!(
                "simulated board: {}, {} Hz",
                motion.label(),
                settings.rate_hz
            ));
        }
        Err(e) => state.message(e.to_string()),
    }
}

/// Connects the board over Web Serial (call from a click: the browser shows its port picker the first
/// time; a reconnect reuses the port granted before).
pub fn connect_serial(state: AppState, baud: u32) {
    stop(state, "Web Serial");
    let reconnect = HAD_SERIAL.with(|h| h.get());
    // Only the first connect shows the browser's port picker; a reconnect reopens the granted port.
    state.serial.set(if reconnect {
        SerialState::Opening { baud }
    } else {
        SerialState::Choosing
    });
    state.source_name.set("Web Serial: connecting".into());
    let generation = GENERATION.with(|g| g.get());
    leptos::task::spawn_local(async move {
        let conn = if reconnect {
            match SerialConnection::reconnect(baud).await {
                Ok(c) => Ok(c),
                Err(_) => {
                    state.serial.set(SerialState::Choosing);
                    SerialConnection::connect(baud).await
                }
            }
        } else {
            SerialConnection::connect(baud).await
        };
        // Another source was chosen while the picker was open: close this one again.
        if GENERATION.with(|g| g.get()) != generation {
            if let Ok(c) = conn {
                c.stop().await;
            }
            return;
        }
        match conn {
            Ok(conn) => {
                HAD_SERIAL.with(|h| h.set(true));
                state.live.update_value(|l| l.clear());
                state.reset_link();
                state.clear_messages(Topic::Source);
                let link = Rc::new(RefCell::new(Link::new()));
                let running = run_serial(conn, link, handler(state));
                RUNNING.with(|r| *r.borrow_mut() = Some((SourceKind::Serial, running)));
                state.connected.set(true);
                state.set_data_board(crate::provenance::SERIAL_UNIDENTIFIED.to_string());
                state
                    .serial
                    .set(SerialState::Connected { baud, config: None });
                state
                    .source_name
                    .set(format!("board on Web Serial, {baud} baud"));
            }
            Err(e) => {
                state.source_name.set("Web Serial: not connected".into());
                state.serial.set(SerialState::Ended(e.to_string()));
            }
        }
    });
}

/// The counters the Live screen shows, from the link's statistics.
pub fn link_view(s: &LinkStats) -> LinkView {
    LinkView {
        rate_hz: s.rate_hz,
        frames: s.frames,
        dropped: s.gaps,
        crc_errors: s.crc_errors,
        resyncs: s.resyncs,
    }
}

/// Applies one source event to the state.
pub fn on_event(state: AppState, ev: SourceEvent) {
    match ev {
        SourceEvent::Samples(s) => {
            // Samples again after a fault (a restart that streams before its next config frame).
            if let SerialState::BoardFault { baud, .. } = state.serial.get_untracked() {
                state
                    .serial
                    .set(SerialState::Connected { baud, config: None });
            }
            state.ingest(&s)
        }
        SourceEvent::Stats(s) => {
            state.show_link(link_view(&s), crate::source::runner::now_ms());
            // The counters shown change at most every LINK_VIEW_PERIOD_MS: when the stream pauses or ends
            // (a board that stopped), the newest are shown one period later, not frozen a few frames behind.
            if !FLUSH_PENDING.with(|f| f.replace(true)) {
                set_timeout(
                    move || {
                        FLUSH_PENDING.with(|f| f.set(false));
                        if state.link.try_get_untracked().is_some() {
                            state.flush_link();
                        }
                    },
                    std::time::Duration::from_millis(crate::state::LINK_VIEW_PERIOD_MS as u64),
                );
            }
        }
        SourceEvent::Config(c) => {
            // The config sentence shows beside Connect (a simulated board's is in the header already).
            let (baud, config) = match state.serial.get_untracked() {
                SerialState::Connected { baud, config } => (Some(baud), config),
                // The board streams again after a fault (its config frame comes first).
                SerialState::BoardFault { baud, .. } => (Some(baud), None),
                _ => (None, None),
            };
            if let Some(baud) = baud {
                // The config frame identifies the board (firmware, sensors, ASA): calibrations are matched to it.
                state.set_data_board(crate::provenance::serial_board(&c));
                let sentence = c.to_string();
                if config.as_deref() != Some(sentence.as_str()) {
                    state.serial.set(SerialState::Connected {
                        baud,
                        config: Some(sentence),
                    });
                }
            }
        }
        SourceEvent::Board(s) => {
            // Every status frame is a message (a repeat counts); one that stops the stream (a fatal one, or a
            // data-ready stall) also says, beside Connect, that the board is not streaming and what to do.
            state.message_about(Topic::Source, s.to_string());
            let stall = s.kind() == Some(imu_wire::StatusCode::I2cError)
                && s.arg == imu_wire::status::I2C_STALL_ARG;
            if stall || s.kind().is_some_and(|k| k.is_fatal()) {
                if let SerialState::Connected { baud, .. } | SerialState::BoardFault { baud, .. } =
                    state.serial.get_untracked()
                {
                    let next = SerialState::BoardFault {
                        baud,
                        said: s.to_string(),
                    };
                    if state.serial.get_untracked() != next {
                        state.serial.set(next);
                    }
                }
            }
        }
        SourceEvent::Status(m) => state.message_about(Topic::Source, m),
        SourceEvent::Disconnected(why) => {
            state.flush_link();
            state.connected.set(false);
            if state.recording_on.get_untracked() {
                state.stop_recording();
            }
            let serial = state.serial.get_untracked();
            if serial.is_connected() {
                let unplugged = why.contains("unplugged") || why.contains("lost");
                state.serial.set(if unplugged {
                    SerialState::Unplugged
                } else {
                    SerialState::Ended(why.clone())
                });
                state.source_name.set(if unplugged {
                    "Web Serial: board unplugged".into()
                } else {
                    "Web Serial: not connected".into()
                });
            }
            let kept = state.recording.with_value(|r| r.len());
            state.message_about(
                Topic::Source,
                format!("{why} (the recording, {kept} samples, is kept)"),
            );
        }
    }
}

/// Imports a recording file (any format the core reads) as the current recording.
pub fn import_recording(state: AppState, file_name: &str, bytes: &[u8]) -> Result<(), String> {
    let imported = source::file::import_recording(file_name, bytes)
        .map_err(|e| format!("not imported: {e}"))?;
    let n = imported.recording.len();
    // The Live plots show the end of the file (the live buffers keep the last seconds).
    let samples: Vec<imu_core::Sample> = (0..n)
        .filter_map(|i| imported.recording.sample(i))
        .collect();
    stop(state, &format!("the file {file_name}"));
    // The notices of an earlier file are about that file.
    state.clear_messages(Topic::Source);
    state.live.update_value(|l| l.clear());
    state.reset_link();
    let board = crate::provenance::file_source(imported.format, bytes);
    state.set_data_board(board.clone());
    state.ingest_live_only(&samples);
    state.set_recording(imported.recording, imported.truth, board);
    state.source_name.set(format!(
        "file: {file_name} ({}, {n} samples)",
        imported.format.name()
    ));
    for note in imported.notes {
        state.message_about(Topic::Source, note);
    }
    Ok(())
}
