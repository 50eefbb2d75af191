//! The MPU-9250 FIFO (register map rev. 1.6, registers 35, 106, 114-116, 58): the sensor writes
//! each sample into a 512-byte FIFO at its own sample clock, so the firmware can read samples in
//! bursts and still know exactly how many the sensor produced.

use super::bus::{read_reg, read_regs, write_reg, I2cBus};

/// FIFO_EN (register 35): which sensor registers each sample writes into the FIFO.
pub const FIFO_EN: u8 = 0x23;
/// FIFO_EN: TEMP_OUT (bit 7), GYRO_XOUT (6), GYRO_YOUT (5), GYRO_ZOUT (4), ACCEL (3). Written in
/// register order 0x3B..0x48: the same 14 bytes as the ACCEL_XOUT_H burst.
pub const FIFO_EN_VALUE: u8 = 0xF8;
/// USER_CTRL (register 106).
pub const USER_CTRL: u8 = 0x6A;
/// USER_CTRL.FIFO_EN (bit 6): the FIFO takes samples. I2C_MST_EN (bit 5) stays 0: the AK8963
/// sits on our bus through the bypass.
pub const USER_CTRL_FIFO_EN: u8 = 0x40;
/// USER_CTRL.FIFO_RST (bit 2): empties the FIFO (clears itself).
pub const USER_CTRL_FIFO_RST: u8 = 0x04;
/// FIFO_COUNTH (register 114): bits 4:0 are count bits 12:8; reading it latches FIFO_COUNTL.
pub const FIFO_COUNTH: u8 = 0x72;
/// FIFO_R_W (register 116): each read pops one byte.
pub const FIFO_R_W: u8 = 0x74;
/// INT_STATUS (register 58), cleared by reading.
pub const INT_STATUS: u8 = 0x3A;
/// INT_STATUS.FIFO_OFLOW_INT (bit 4): the FIFO filled and the oldest bytes were overwritten.
pub const INT_FIFO_OFLOW: u8 = 0x10;
/// INT_ENABLE.FIFO_OFLOW_EN (bit 4).
pub const INT_ENABLE_FIFO_OFLOW: u8 = 0x10;
/// FIFO size, bytes.
pub const FIFO_BYTES: usize = 512;
/// Bytes per sample: accel x/y/z, temperature, gyro x/y/z, big-endian.
pub const SAMPLE_BYTES: usize = 14;
/// Whole samples the FIFO holds (36 = 504 bytes). A count above 504 means a sample was cut by an
/// overflow: with CONFIG.FIFO_MODE = 0 the FIFO overwrites its oldest bytes, which breaks the
/// 14-byte alignment (512 is not a multiple of 14).
pub const MAX_SAMPLES: usize = FIFO_BYTES / SAMPLE_BYTES;

/// Empties the FIFO and starts it: FIFO_EN = 0 (no writes), USER_CTRL = FIFO_RST, INT_STATUS read
/// (clears a stale FIFO_OFLOW_INT), USER_CTRL = FIFO_EN, FIFO_EN = 0xF8. The first sample lands
/// within one sample period after the last write.
pub fn reset_and_enable<B: I2cBus>(bus: &mut B, addr: u8) -> Result<(), B::Error> {
    write_reg(bus, addr, FIFO_EN, 0x00)?;
    write_reg(bus, addr, USER_CTRL, USER_CTRL_FIFO_RST)?;
    read_reg(bus, addr, INT_STATUS)?;
    write_reg(bus, addr, USER_CTRL, USER_CTRL_FIFO_EN)?;
    write_reg(bus, addr, FIFO_EN, FIFO_EN_VALUE)
}

/// True if the FIFO overflowed since the last read of INT_STATUS (the read clears it).
pub fn overflowed<B: I2cBus>(bus: &mut B, addr: u8) -> Result<bool, B::Error> {
    Ok(read_reg(bus, addr, INT_STATUS)? & INT_FIFO_OFLOW != 0)
}

/// FIFO_COUNT, bytes (13 bits, FIFO_COUNTH then FIFO_COUNTL in one burst so they latch together).
pub fn count<B: I2cBus>(bus: &mut B, addr: u8) -> Result<u16, B::Error> {
    let mut b = [0u8; 2];
    read_regs(bus, addr, FIFO_COUNTH, &mut b)?;
    Ok(u16::from_be_bytes(b) & 0x1FFF)
}

/// Pops `out.len()` bytes from FIFO_R_W in one burst (the register address does not advance).
pub fn read<B: I2cBus>(bus: &mut B, addr: u8, out: &mut [u8]) -> Result<(), B::Error> {
    read_regs(bus, addr, FIFO_R_W, out)
}

/// Whole samples in a FIFO holding `count` bytes, or `None` if the count says the FIFO
/// overflowed (more than [`MAX_SAMPLES`] whole samples' worth).
pub fn whole_samples(count: u16) -> Option<usize> {
    let count = count as usize;
    (count <= MAX_SAMPLES * SAMPLE_BYTES).then_some(count / SAMPLE_BYTES)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_whole_samples_and_sees_a_cut_sample() {
        assert_eq!(MAX_SAMPLES, 36);
        assert_eq!(whole_samples(0), Some(0));
        assert_eq!(whole_samples(13), Some(0), "a sample being written");
        assert_eq!(whole_samples(28), Some(2));
        assert_eq!(whole_samples(504), Some(36));
        assert_eq!(whole_samples(505), None);
        assert_eq!(whole_samples(512), None, "full after an overflow");
    }
}
