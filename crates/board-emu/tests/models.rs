//! The emulator's register and chip models against datasheet facts (firmware/emu/test_models.py):
//! the BMP280 datasheet example, UART byte time and FIFO depth, I2C SCL period and the three NACK
//! modes, the SDA hold released by GPIO clocks, SysTick COUNTFLAG, the MPU-9250 rate and FIFO,
//! the AK8963 behind the bypass.

use board_emu::harness::{ensure_python, repo_root};
use std::process::Command;

#[test]
fn register_and_chip_models_match_their_datasheets() {
    if let Err(e) = ensure_python() {
        panic!("{e}");
    }
    let emu = repo_root().join("firmware/emu");
    let out = Command::new("python3")
        .args(["-m", "unittest", "discover", "-s"])
        .arg(&emu)
        .args(["-p", "test_*.py"])
        .output()
        .expect("python3 was found a moment ago");
    assert!(
        out.status.success(),
        "the emulator's model tests failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}
