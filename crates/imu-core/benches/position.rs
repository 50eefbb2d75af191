//! Position throughput, natively: `cargo bench -p imu-core --bench position`. Prints a table of
//! samples/s and times real time at 200 Hz for the stance detector, the zero-velocity filter, the
//! whole `track` facade and the thesis pipeline, on x-io's long NGIMU walk (27880 samples, 70 s), with the
//! cases of `common/position_cases.rs` (shared with the wasm twin `tests/wasm_bench_position.rs`).
//! Goal: at least 1000 x real time at 200 Hz (200 000 samples/s) for the filter.

#[path = "common/position_cases.rs"]
mod cases;

fn main() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/fixtures/xio-gait/long_walk.csv"
    );
    let text = std::fs::read_to_string(path).expect("the x-io long walk fixture");
    let rec = imu_core::io::import::xio::read_ngimu(&text)
        .expect("readable NGIMU file")
        .recording;
    print!("{}", cases::run(&rec, "native, x-io long walk", 5, 1));
    // A walk with a magnetometer (x-io's calibrated straight line, 256 Hz), for the heading-update row.
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/fixtures/xio-gait/straightLine_CalInertialAndMag.csv"
    );
    let text = std::fs::read_to_string(path).expect("the x-io straight-line fixture");
    let rec = imu_core::io::import::xio::read_cal_inertial_and_mag(&text)
        .expect("readable CalInertialAndMag file")
        .recording;
    print!(
        "{}",
        cases::run(&rec, "native, x-io straight line with magnetometer", 5, 1)
    );
}
