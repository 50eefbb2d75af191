//! Position throughput in the browser (wasm32, headless Chromium), printed with `console_log!`: the
//! cases of `benches/common/position_cases.rs` (the stance detector, the zero-velocity filter and
//! `track()`) on x-io's short NGIMU walk. Goal: at least 1000 x real time at 200 Hz for the filter.
//! The results are checked too, so the numbers are for correct work; times are printed, not asserted.
#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[path = "../benches/common/position_cases.rs"]
mod cases;

#[wasm_bindgen_test]
fn position_throughput_in_the_browser() {
    let text = include_str!("../../../tests/fixtures/xio-gait/short_walk.csv");
    let rec = imu_core::io::import::xio::read_ngimu(text)
        .unwrap()
        .recording;
    for line in cases::run(&rec, "wasm32, headless Chromium, x-io short walk", 3, 10).lines() {
        console_log!("{line}");
    }
}
