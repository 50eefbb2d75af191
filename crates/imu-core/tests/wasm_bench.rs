//! Wasm timings, run by `scripts/bench.sh wasm` in release mode: the improved magnetometer calibration on
//! 20000 samples (goal: under 50 ms), and the whole calibration table of `cargo bench --bench calibration`
//! (same cases, `benches/common/calibration_cases.rs`) timed in headless Chromium. Asserts correctness only;
//! times are printed, not asserted.
#![cfg(target_arch = "wasm32")]

use wasm_bindgen_test::*;

wasm_bindgen_test_configure!(run_in_browser);

#[path = "../benches/common/calibration_cases.rs"]
mod cases;

#[wasm_bindgen_test]
fn bench_calibration_table_in_wasm() {
    for line in cases::run("wasm ms").lines() {
        console_log!("{line}");
    }
}

#[wasm_bindgen_test]
fn bench_magnetometer_improved_20k() {
    use imu_core::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
    use imu_core::simulation::{simulate, Scenario, SimConfig};
    let t0 = js_sys::Date::now();
    let s = simulate(&SimConfig::preset(Scenario::Thesis631, 1)).unwrap();
    let sim_ms = js_sys::Date::now() - t0;
    let mag = s.recording.mag.as_ref().unwrap();
    let mut times = Vec::new();
    let mut passes = 0;
    for _ in 0..9 {
        let t = js_sys::Date::now();
        let r = calibrate_magnetometer(mag, &MagOptions::default(), &mut imu_core::Silent).unwrap();
        times.push(js_sys::Date::now() - t);
        passes = r.passes;
        let e = (r.calibration.model.bias - s.truth.distortions.mag.bias).amax();
        assert!(e < 0.1, "bias error {e}");
    }
    times.sort_by(|a, b| a.total_cmp(b));
    console_log!("| bench | wasm | simulate thesis631 (20000 samples) | {sim_ms:.1} ms |");
    console_log!(
        "| bench | wasm | magnetometer improved, 20000 samples, {passes} passes | median {:.1} ms (min {:.1}, max {:.1}; goal < 50 ms) |",
        times[times.len() / 2],
        times[0],
        times[times.len() - 1]
    );
}

/// The thesis magnetometer EKF's speed target (issue 11): 300 fixed passes over the 20000 samples of 6.3.1 at
/// 20 dB in under 3000 ms in wasm. Asserts the filter converged (not the time; the time is printed).
#[wasm_bindgen_test]
fn bench_magnetometer_thesis_ekf_300_passes() {
    use imu_core::calibration::mag_ekf::{calibrate_ekf, MagEkfOptions};
    use imu_core::simulation::{simulate, Scenario, SimConfig};
    let s = simulate(&SimConfig::preset(Scenario::Thesis631, 1)).unwrap();
    let mag = s.recording.mag.as_ref().unwrap();
    let o = MagEkfOptions {
        max_passes: 300,
        tol_k: 0.0,
        tol_bias_ut: 0.0,
        ..MagEkfOptions::default()
    };
    let t = js_sys::Date::now();
    let r = calibrate_ekf(mag, &o, &mut imu_core::Silent).unwrap();
    let ms = js_sys::Date::now() - t;
    let e = (r.bias - s.truth.distortions.mag.bias).amax();
    assert!(
        r.passes == 300 && e < 0.5,
        "{} passes, bias error {e} uT",
        r.passes
    );
    console_log!(
        "| bench | wasm | magnetometer thesis EKF, 20000 samples, 300 passes | {ms:.0} ms (target < 3000 ms); bias error {e:.3} uT |"
    );
}
