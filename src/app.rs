//! The root component: the source picker (simulated board by default, Web Serial, file), the tabs
//! between the four screens, and the start-up work (app state, animation-frame loop, share-link
//! import, the library's active calibration, the default simulated source).
//!
//! URL query parameters (for demos and the benchmark): `?motion=tumble|static-poses|rotations|stop-and-go`,
//! `rate=<Hz>` (simulated board), `tab=live|calibrate|library|position|thesis`.

use leptos::prelude::*;

use crate::messages::Topic;
use crate::screens::about::AboutPanel;
use crate::screens::calibrate::CalibrateScreen;
use crate::screens::library::{
    load_active_from_library, open_library, read_file_bytes, take_picked_file, LibraryScreen,
};
use crate::screens::live::LiveScreen;
use crate::screens::position::PositionScreen;
use crate::screens::source_glue::{self, SourceKind};
use crate::screens::thesis::ThesisScreen;
use crate::source::SerialState;
use crate::state::{AppState, Distortion, Motion};

/// The screens.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tab {
    Live,
    Calibrate,
    Library,
    Position,
    Thesis,
}

impl Tab {
    pub const ALL: [Tab; 5] = [
        Tab::Live,
        Tab::Calibrate,
        Tab::Library,
        Tab::Position,
        Tab::Thesis,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Tab::Live => "live",
            Tab::Calibrate => "calibrate",
            Tab::Library => "library",
            Tab::Position => "position",
            Tab::Thesis => "thesis",
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            Tab::Live => "Live",
            Tab::Calibrate => "Calibrate",
            Tab::Library => "Library",
            Tab::Position => "Position",
            Tab::Thesis => "Thesis ch. 6",
        }
    }
}

/// A query parameter of the page URL.
fn query_param(name: &str) -> Option<String> {
    let search = web_sys::window()?.location().search().ok()?;
    search.trim_start_matches('?').split('&').find_map(|kv| {
        let (k, v) = kv.split_once('=')?;
        (k == name).then(|| v.to_string())
    })
}

/// Imports a share link opened in this tab while the app runs (the fragment changes, `hashchange`).
fn listen_for_share_links(state: AppState) {
    use wasm_bindgen::prelude::*;
    use wasm_bindgen::JsCast;
    let Some(window) = web_sys::window() else {
        return;
    };
    let on_hash = Closure::<dyn FnMut(web_sys::Event)>::new(move |_ev: web_sys::Event| {
        import_share_link(state);
    });
    let _ = window.add_event_listener_with_callback("hashchange", on_hash.as_ref().unchecked_ref());
    // The listener lives as long as the page.
    on_hash.forget();
}

/// Imports a calibration carried by the page's `#cal=` fragment (a share link), then clears the fragment.
fn import_share_link(state: AppState) {
    let Some(window) = web_sys::window() else {
        return;
    };
    let hash = window.location().hash().unwrap_or_default();
    if hash.len() <= 1 {
        return;
    }
    match open_library().and_then(|mut l| l.import_share_fragment(&hash)) {
        Ok(Some(id)) => {
            state.message(format!(
                "the calibration from the share link was added to the library as {id}"
            ));
            state.library_version.update(|v| *v += 1);
            if let Ok(h) = window.history() {
                let path = window.location().pathname().unwrap_or_default()
                    + &window.location().search().unwrap_or_default();
                let _ = h.replace_state_with_url(&wasm_bindgen::JsValue::NULL, "", Some(&path));
            }
        }
        Ok(None) => {}
        Err(e) => state.message(e.to_string()),
    }
}

/// A change of the simulated board's settings, held while the user confirms it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum SimChange {
    Motion(Motion),
    Distortion(Distortion),
}

impl SimChange {
    fn label(self) -> String {
        match self {
            SimChange::Motion(m) => format!("the motion \"{}\"", m.label()),
            SimChange::Distortion(Distortion::None) => "ideal sensors".into(),
            SimChange::Distortion(Distortion::Thesis) => "the thesis's sensor errors".into(),
        }
    }

    /// The selector value of the setting now in force.
    fn current(self, state: AppState) -> String {
        match self {
            SimChange::Motion(_) => state.motion.get_untracked().as_str().into(),
            SimChange::Distortion(_) => state.distortion.get_untracked().as_str().into(),
        }
    }

    fn apply(self, state: AppState) {
        match self {
            SimChange::Motion(m) => state.motion.set(m),
            SimChange::Distortion(d) => state.distortion.set(d),
        }
    }
}

/// Source picker: simulated board (motion, distortion, rate), Web Serial (baud, connect), or a file.
#[component]
fn SourcePicker() -> impl IntoView {
    let state = crate::state::use_app_state();
    let kind = RwSignal::new(SourceKind::Simulated);
    let (baud, set_baud) = signal(115_200u32);
    let serial_supported = source_glue::serial_supported();
    let (file_error, set_file_error) = signal(None::<String>);

    let pick = move |ev: web_sys::Event| {
        let k = match event_target_value(&ev).as_str() {
            "serial" => SourceKind::Serial,
            "file" => SourceKind::File,
            _ => SourceKind::Simulated,
        };
        kind.set(k);
        match k {
            SourceKind::Simulated => source_glue::start_simulated(state),
            SourceKind::Serial => source_glue::choose_serial(state),
            SourceKind::File => source_glue::choose_file(state),
        }
    };
    let connect = move |_| source_glue::connect_serial(state, baud.get_untracked());
    // A change of the simulated board restarts it, which stops a recording: while recording it is asked
    // first (an arrow key on the selector must not end a recording at once).
    let pending = RwSignal::new(None::<SimChange>);
    let change_sim = move |ev: &web_sys::Event, c: SimChange| {
        if state.recording_on.get_untracked() {
            // Show the current setting again until the user confirms.
            if let Some(sel) = ev
                .target()
                .and_then(|t| wasm_bindgen::JsCast::dyn_into::<web_sys::HtmlSelectElement>(t).ok())
            {
                sel.set_value(&c.current(state));
            }
            pending.set(Some(c));
        } else {
            pending.set(None);
            c.apply(state);
        }
    };
    let on_file = move |ev: web_sys::Event| {
        let Some(file) = take_picked_file(&ev) else {
            return;
        };
        leptos::task::spawn_local(async move {
            let name = file.name();
            match read_file_bytes(&file).await {
                Err(e) => set_file_error.set(Some(e)),
                Ok(bytes) => {
                    set_file_error.set(source_glue::import_recording(state, &name, &bytes).err())
                }
            }
        });
    };

    view! {
        <div class="source-picker" id="source-picker">
            <label>"Source "
                <select id="source-kind" on:change=pick>
                    <option value="simulated" selected=true>"Simulated board"</option>
                    <option value="serial">"Web Serial (USB board)"</option>
                    <option value="file">"File"</option>
                </select>
            </label>
            {move || match kind.get() {
                SourceKind::Simulated => view! {
                    <span class="source-options">
                        <label>" motion "
                            <select id="sim-motion" on:change=move |ev| {
                                if let Some(m) = Motion::parse(&event_target_value(&ev)) { change_sim(&ev, SimChange::Motion(m)) }
                            }>
                                {Motion::ALL.into_iter().map(|m| view! {
                                    <option value=m.as_str() selected=move || state.motion.get() == m>{m.label()}</option>
                                }).collect_view()}
                            </select>
                        </label>
                        <label>" distortion "
                            <select id="sim-distortion" on:change=move |ev| change_sim(&ev, SimChange::Distortion(
                                if event_target_value(&ev) == "none" { Distortion::None } else { Distortion::Thesis }))>
                                <option value="thesis" selected=move || state.distortion.get() == Distortion::Thesis>"thesis's sensor errors (6.3)"</option>
                                <option value="none" selected=move || state.distortion.get() == Distortion::None>"none (ideal sensors)"</option>
                            </select>
                        </label>
                        {move || pending.get().map(|c| view! {
                            <span class="confirm" id="sim-confirm" role="alert">
                                {format!(" Switching the simulated board to {} stops the recording ({} samples). ",
                                    c.label(), state.recording_len.get())}
                                <button class="small" id="sim-confirm-switch" on:click=move |_| {
                                    pending.set(None);
                                    c.apply(state);
                                }>"Switch and stop recording"</button>
                                <button class="small" id="sim-confirm-keep" on:click=move |_| pending.set(None)>"Keep recording"</button>
                            </span>
                        })}
                        <span class="hint">{move || format!(" {} Hz", state.sim_rate_hz.get())}</span>
                    </span>
                }.into_any(),
                SourceKind::Serial => if serial_supported {
                    view! {
                        <span class="source-options">
                            <label>" baud "
                                <select id="serial-baud" on:change=move |ev| if let Ok(b) = event_target_value(&ev).parse() { set_baud.set(b) }>
                                    {[9600u32, 57_600, 115_200, 230_400, 460_800, 921_600].into_iter().map(|b| view! {
                                        <option value=b.to_string() selected=b == 115_200>{b.to_string()}</option>
                                    }).collect_view()}
                                </select>
                            </label>
                            <button id="serial-connect" on:click=connect
                                disabled=move || state.serial.get() == SerialState::Choosing>
                                {move || state.serial.get().button_label()}
                            </button>
                            <span id="serial-state" class="serial-state" role="status"
                                class:warning=move || matches!(state.serial.get(), SerialState::Unplugged | SerialState::Ended(_) | SerialState::BoardFault { .. })>
                                {move || state.serial.get().sentence()}
                            </span>
                        </span>
                    }.into_any()
                } else {
                    view! {
                        <span class="warning" id="serial-unsupported">
                            {source_glue::serial_unsupported_text()}
                        </span>
                    }.into_any()
                },
                SourceKind::File => view! {
                    <span class="source-options">
                        <label class="button">"Import a recording (CSV, imucal, x-io, PyShoe, imu_tk, MotionCal)"
                            <input id="recording-import" type="file" on:change=on_file />
                        </label>
                        {move || file_error.get().map(|e| view! { <span class="error" role="alert">{e}</span> })}
                    </span>
                }.into_any(),
            }}
            <span class="source-name" id="source-name">{move || state.source_name.get()}</span>
        </div>
    }
}

/// The app's messages, on every screen: an ARIA live region (screen readers read new lines), a repeat
/// shown once with its count, each line dismissable.
#[component]
pub fn Messages() -> impl IntoView {
    let state = crate::state::use_app_state();
    view! {
        <ul class="messages" id="board-messages" role="log" aria-live="polite" aria-label="Messages"
            class:empty=move || state.messages.with(|m| m.is_empty())>
            {move || state.messages.get().items.into_iter().map(|m| {
                let id = m.id;
                let topic = match m.topic {
                    Topic::Source => "source",
                    Topic::Recording => "recording",
                    Topic::Other => "other",
                };
                view! {
                    <li data-topic=topic data-count=m.count.to_string()>
                        <span>{m.line()}</span>
                        <button class="small dismiss" aria-label=format!("Dismiss the message: {}", m.text)
                            title="Dismiss" on:click=move |_| state.messages.update(|l| l.dismiss(id))>"×"</button>
                    </li>
                }
            }).collect_view()}
        </ul>
    }
}

/// The whole app.
#[component]
pub fn App() -> impl IntoView {
    let state = AppState::new();
    provide_context(state);
    // The screens' own state lives as long as the app (leaving a tab keeps its settings, results and jobs).
    provide_context(crate::screens::calibrate_state::CalibrateState::new());
    provide_context(crate::screens::position_state::PositionState::new());
    provide_context(crate::screens::thesis_state::ThesisState::new());
    if let Some(m) = query_param("motion").and_then(|m| Motion::parse(&m)) {
        state.motion.set(m);
    }
    if let Some(r) = query_param("rate")
        .and_then(|r| r.parse::<f64>().ok())
        .filter(|r| *r >= 1.0 && *r <= 4000.0)
    {
        state.sim_rate_hz.set(r);
    }
    let initial = query_param("tab")
        .and_then(|t| Tab::ALL.into_iter().find(|x| x.as_str() == t))
        .unwrap_or(Tab::Live);
    let (tab, set_tab) = signal(initial);
    // A click on the tab already shown changes nothing (setting the same tab would rebuild its screen).
    let show = move |t: Tab| {
        if tab.get_untracked() != t {
            set_tab.set(t);
        }
    };
    // Arrow keys, Home and End move between the tabs (WAI-ARIA tabs pattern, automatic activation).
    let tab_keys = move |ev: web_sys::KeyboardEvent| {
        let i = Tab::ALL
            .iter()
            .position(|t| *t == tab.get_untracked())
            .unwrap_or(0);
        let n = Tab::ALL.len();
        let next = match ev.key().as_str() {
            "ArrowRight" => (i + 1) % n,
            "ArrowLeft" => (i + n - 1) % n,
            "Home" => 0,
            "End" => n - 1,
            _ => return,
        };
        ev.prevent_default();
        let t = Tab::ALL[next];
        show(t);
        if let Some(el) = web_sys::window()
            .and_then(|w| w.document())
            .and_then(|d| d.get_element_by_id(&format!("tab-{}", t.as_str())))
        {
            use wasm_bindgen::JsCast;
            if let Ok(el) = el.dyn_into::<web_sys::HtmlElement>() {
                let _ = el.focus();
            }
        }
    };
    state.start_frame_loop();
    import_share_link(state);
    listen_for_share_links(state);
    source_glue::watch_serial_plugging(state);
    if let Err(e) = load_active_from_library() {
        state.message(e.to_string());
    }
    // The simulated board starts with the page and restarts when its motion, distortion or rate change.
    Effect::new(move |prev: Option<()>| {
        state.motion.track();
        state.distortion.track();
        state.sim_rate_hz.track();
        if prev.is_none() || source_glue::simulated_running(state) {
            source_glue::start_simulated(state);
        }
    });

    view! {
        <a class="skip-link" href="#screen">"Skip to the screen"</a>
        <header>
            <h1>"imu-lab"</h1>
            <AboutPanel />
            <p class="tagline">"Calibrate a $9 IMU (MPU-9250 + AK8963) and track its position, in the browser."</p>
            <SourcePicker />
            <nav class="tabs" aria-label="Screens" role="tablist" on:keydown=tab_keys>
                {Tab::ALL.into_iter().map(|t| view! {
                    <button id=format!("tab-{}", t.as_str()) class="tab" class:current=move || tab.get() == t
                        role="tab" aria-controls="screen"
                        aria-current=move || (tab.get() == t).then_some("page")
                        aria-selected=move || if tab.get() == t { "true" } else { "false" }
                        tabindex=move || if tab.get() == t { "0" } else { "-1" }
                        on:click=move |_| show(t)>{t.label()}</button>
                }).collect_view()}
            </nav>
            <Messages />
        </header>
        <main id="screen" role="tabpanel" tabindex="-1"
            aria-labelledby=move || format!("tab-{}", tab.get().as_str())>
            {move || match tab.get() {
                Tab::Live => view! { <LiveScreen /> }.into_any(),
                Tab::Calibrate => view! { <CalibrateScreen /> }.into_any(),
                Tab::Library => view! { <LibraryScreen /> }.into_any(),
                Tab::Position => view! { <PositionScreen /> }.into_any(),
                Tab::Thesis => view! { <ThesisScreen /> }.into_any(),
            }}
        </main>
    }
}
