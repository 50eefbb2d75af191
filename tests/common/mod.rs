//! Helpers shared by the browser component tests (`tests/web_ui_*.rs`, wasm-bindgen-test in headless
//! Chromium); each test binary includes this with `mod common;`.
#![allow(dead_code)] // each test binary uses its own subset

/// Waits `ms` milliseconds (lets effects, animation frames and timers run).
pub async fn sleep(ms: i32) {
    let p = js_sys::Promise::new(&mut |resolve, _| {
        web_sys::window()
            .unwrap()
            .set_timeout_with_callback_and_timeout_and_arguments_0(&resolve, ms)
            .unwrap();
    });
    wasm_bindgen_futures::JsFuture::from(p).await.unwrap();
}
