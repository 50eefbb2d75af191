//! Glue between the app state and the sample sources of `crate::source` (simulated board, Web Serial,
//! file): starts and stops them, and turns their events into state (live buffers, recording, counters,
//! messages).

use std::cell::{Cell, RefCell};

use leptos::prelude::*;
use std::rc::Rc;

use crate::source::runner::{run_serial, run_simulated, Running};
use crate::source::serial::{serial_available, SerialConnection};
use crate::source::{self, Link, LinkStats, SimSettings, SimulatedBoard, SourceEvent};
use crate::state::{AppState, LinkView};

thread_local! {
    /// The running source and its kind.
    static RUNNING: RefCell<Option<(SourceKind, Running)>> = const { RefCell::new(None) };
    /// Bumped at every start, so the late `Disconnected` of a stopped source is not taken for the new one's.
    static GENERATION: Cell<u64> = const { Cell::new(0) };
    /// Whether a serial port was connected before (Reconnect then needs no port picker).
    static HAD_SERIAL: Cell<bool> = const { Cell::new(false) };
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

/// Stops the running source, if any.
pub fn stop(state: AppState) {
    if let Some((_, r)) = RUNNING.with(|r| r.borrow_mut().take()) {
        r.stop();
    }
    GENERATION.with(|g| g.set(g.get() + 1));
    state.connected.set(false);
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
    stop(state);
    let motion = state.motion.get_untracked();
    let settings = SimSettings {
        motion,
        distortion: state.distortion.get_untracked(),
        rate_hz: state.sim_rate_hz.get_untracked(),
        ..SimSettings::default()
    };
    match SimulatedBoard::new(&settings) {
        Ok(board) => {
            state.live.update_value(|l| l.clear());
            let link = Rc::new(RefCell::new(Link::new()));
            let running = run_simulated(board, link, handler(state));
            RUNNING.with(|r| *r.borrow_mut() = Some((SourceKind::Simulated, running)));
            state.connected.set(true);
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
    stop(state);
    let reconnect = HAD_SERIAL.with(|h| h.get());
    leptos::task::spawn_local(async move {
        let conn = if reconnect {
            match SerialConnection::reconnect(baud).await {
                Ok(c) => Ok(c),
                Err(_) => SerialConnection::connect(baud).await,
            }
        } else {
            SerialConnection::connect(baud).await
        };
        match conn {
            Ok(conn) => {
                HAD_SERIAL.with(|h| h.set(true));
                state.live.update_value(|l| l.clear());
                let link = Rc::new(RefCell::new(Link::new()));
                let running = run_serial(conn, link, handler(state));
                RUNNING.with(|r| *r.borrow_mut() = Some((SourceKind::Serial, running)));
                state.connected.set(true);
                state
                    .source_name
                    .set(format!("board on Web Serial, {baud} baud"));
                state.message(format!("connected to the board at {baud} baud"));
            }
            Err(e) => state.message(e.to_string()),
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
        SourceEvent::Samples(s) => state.ingest(&s),
        SourceEvent::Stats(s) => state.show_link(link_view(&s), crate::source::runner::now_ms()),
        SourceEvent::Config(c) => state.message(format!("board configuration: {c}")),
        SourceEvent::Status(m) => state.message(m),
        SourceEvent::Disconnected(why) => {
            state.flush_link();
            state.connected.set(false);
            let kept = state.recording.with_value(|r| r.len());
            state.message(format!(
                "{why} (the recording so far, {kept} samples, is kept; press Reconnect to go on)"
            ));
            if state.recording_on.get_untracked() {
                state.stop_recording();
            }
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
    state.live.update_value(|l| l.clear());
    state.ingest_live_only(&samples);
    state.set_recording(imported.recording);
    state.source_name.set(format!(
        "file: {file_name} ({}, {n} samples)",
        imported.format.name()
    ));
    for note in imported.notes {
        state.message(note);
    }
    Ok(())
}
