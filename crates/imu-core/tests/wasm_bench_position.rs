//! Position throughput in the browser (wasm32, headless Chromium), printed with `console_log!`: the
//! cases of `benches/common/position_cases.rs` (the stance detector, the zero-velocity filter and
//! `track()`) on x-io's short NGIMU walk, and on its calibrated straight line with the magnetometer's heading
//! updates (smoother and magnetometer together). Goal: at least 1000 x real time at 200 Hz for the filter.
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
    // A walk with a magnetometer (x-io's calibrated straight line, 256 Hz), for the heading-update row
    // (the smoother and the magnetometer together: the speed target).
    let text = include_str!("../../../tests/fixtures/xio-gait/straightLine_CalInertialAndMag.csv");
    let rec = imu_core::io::import::xio::read_cal_inertial_and_mag(text)
        .unwrap()
        .recording;
    let label = "wasm32, headless Chromium, x-io straight line with magnetometer";
    for line in cases::run(&rec, label, 3, 3).lines() {
        console_log!("{line}");
    }
}
