//! Firmware in the loop (issue 17): the release ELF runs on the emulated LaunchPad +
//! CJMCU-10DOF (`firmware/emu`) in every scenario and in every I2C NACK mode; the UART bytes are
//! decoded with imu-wire and what the page would show is compared with the sensor models:
//! the config frame (rate, baud, sensors), the status sentences, a clean stream (no CRC error,
//! no sequence gap), every MPU-9250 sample equal to the moving model to the LSB and in order,
//! the fresh magnetometer triples equal to the AK8963's samples, the pressure within 1 Pa, the
//! per-frame dt within 1 % of the true sample period (the flagged first frame excepted),
//! recovery within 1 s after the MPU-9250 returns, and no "streaming" status before a stream.
//!
//! Each test runs its scenario in the three modes in parallel threads (at most two emulators
//! at once) and fails with every failed comparison of every mode. Outputs stay in
//! `target/board-emu/<scenario>-<mode>.{bin,json}`; `--nocapture` prints the numbers.

use board_emu::check::{check, Expect};
use board_emu::harness::{run_all_modes, Build};
use imu_wire::config::{SENSOR_AK8963, SENSOR_BMP280, SENSOR_MPU9250};
use imu_wire::StatusCode;

const ALL: u8 = SENSOR_MPU9250 | SENSOR_AK8963 | SENSOR_BMP280;
/// Emulated seconds of a streaming scenario: three config frames, 30 barometer frames.
const SECONDS: f64 = 3.0;

fn assert_scenario(scenario: &str, seconds: f64, build: Build, expect: Expect) {
    let mut failed = Vec::new();
    for (mode, result) in run_all_modes(scenario, seconds, build) {
        match result {
            Err(e) => failed.push(format!("{scenario}/{}: {e}", mode.name())),
            Ok(run) => {
                let rep = check(&run, &expect);
                println!("{scenario}/{}: {}", mode.name(), rep.summary());
                for f in &rep.failures {
                    failed.push(format!("{scenario}/{}: {f}", mode.name()));
                }
            }
        }
    }
    assert!(
        failed.is_empty(),
        "{} failure(s):\n{}",
        failed.len(),
        failed.join("\n")
    );
}

fn healthy(sensors: u8, mpu_addr: u8) -> Expect {
    let mut e = Expect::streaming(115_200, sensors);
    if sensors == ALL {
        e.statuses.push((StatusCode::Ok, 0, mpu_addr));
    }
    e
}

#[test]
fn all_sensors_stream_the_moving_board() {
    assert_scenario("all", SECONDS, Build::Baud115200, healthy(ALL, 0x68));
}

#[test]
fn without_ak8963_streams_and_says_so() {
    let mut e = healthy(SENSOR_MPU9250 | SENSOR_BMP280, 0x68);
    e.statuses.push((StatusCode::MagNotFound, 0, 0x0C));
    assert_scenario("no-ak8963", SECONDS, Build::Baud115200, e);
}

#[test]
fn without_bmp280_streams_and_says_so() {
    let mut e = healthy(SENSOR_MPU9250 | SENSOR_AK8963, 0x68);
    e.statuses.push((StatusCode::BaroNotFound, 0, 0x76));
    assert_scenario("no-bmp280", SECONDS, Build::Baud115200, e);
}

#[test]
fn bmp280_at_0x77_is_found_after_the_0x76_nack() {
    assert_scenario(
        "bmp280-0x77",
        SECONDS,
        Build::Baud115200,
        healthy(ALL, 0x68),
    );
}

#[test]
fn mpu9250_at_0x69_is_found_after_the_0x68_nack() {
    assert_scenario("mpu-0x69", SECONDS, Build::Baud115200, healthy(ALL, 0x69));
}

#[test]
fn a_bme280_is_reported_by_its_id() {
    let mut e = healthy(SENSOR_MPU9250 | SENSOR_AK8963, 0x68);
    e.statuses.push((StatusCode::BaroWrongId, 0x60, 0x76));
    assert_scenario("bme280-id", SECONDS, Build::Baud115200, e);
}

#[test]
fn a_wrong_who_am_i_never_streams_and_says_why() {
    let mut e = Expect::streaming(115_200, 0);
    e.streams = false;
    e.statuses.push((StatusCode::MpuWrongId, 0x70, 0x68));
    assert_scenario("whoami-0x70", 2.5, Build::Baud115200, e);
}

#[test]
fn the_mpu9250_leaving_the_bus_and_coming_back_recovers_within_a_second() {
    let mut e = healthy(ALL, 0x68);
    e.recovery = true;
    e.allowed = vec![StatusCode::I2cError, StatusCode::MpuNotFound];
    assert_scenario("mpu-leaves", 4.5, Build::Baud115200, e);
}

#[test]
fn data_never_ready_is_a_stall_status_without_streaming() {
    let mut e = Expect::streaming(115_200, ALL);
    e.no_data = true;
    e.statuses.push((StatusCode::I2cError, 1, 0x68));
    assert_scenario("no-data-ready", 2.0, Build::Baud115200, e);
}

#[test]
fn fast_build_streams_1khz_at_921600_baud() {
    let mut e = Expect::streaming(921_600, ALL);
    e.statuses.push((StatusCode::Ok, 0, 0x68));
    assert_scenario("fast", 2.0, Build::Baud921600, e);
}
