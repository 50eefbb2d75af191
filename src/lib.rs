//! imu-lab browser app (Leptos, CSR): thin glue over imu-core and imu-wire.

// Screens, plots and app state (web-ui).
#[cfg(target_arch = "wasm32")]
pub mod app;
pub mod data_units;
pub mod messages;
pub mod plot;
pub mod provenance;
pub mod screens;
pub mod state;

// Sources, storage, worker (web-infra).
pub mod source;
pub mod storage;
pub mod worker;

/// Mounts the app (`app::App`) on the page's body.
#[cfg(target_arch = "wasm32")]
pub fn start() {
    console_error_panic_hook_set();
    leptos::mount::mount_to_body(app::App);
}

/// The app runs only in a browser: natively this says how to get it.
#[cfg(not(target_arch = "wasm32"))]
pub fn start() {
    eprintln!("imu-lab-web is a browser app: run scripts/serve.sh (trunk serve) and open http://127.0.0.1:8080");
}

/// Panics show in the browser console with their message (instead of "unreachable executed").
#[cfg(target_arch = "wasm32")]
fn console_error_panic_hook_set() {
    std::panic::set_hook(Box::new(|info| {
        web_sys::console::error_1(&format!("imu-lab panicked: {info}").into());
    }));
}
