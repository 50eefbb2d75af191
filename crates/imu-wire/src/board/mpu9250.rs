//! MPU-9250 accelerometer, gyroscope and die temperature (register map rev. 1.6).

use super::bus::{read_reg, write_reg, Delay, I2cBus};
use crate::config::{AccelRange, GyroRange};
use crate::frame::FrameType;
use crate::status::{Status, StatusCode};

/// I2C addresses (AD0 low, high).
pub const ADDRESSES: [u8; 2] = [0x68, 0x69];
/// WHO_AM_I values accepted: MPU-9250 and MPU-9255.
pub const WHO_AM_I_VALUES: [u8; 2] = [0x71, 0x73];

/// SMPLRT_DIV: sample rate = internal rate / (1 + SMPLRT_DIV).
pub const SMPLRT_DIV: u8 = 0x19;
/// CONFIG: DLPF_CFG in bits 2:0.
pub const CONFIG: u8 = 0x1A;
/// GYRO_CONFIG: GYRO_FS_SEL in bits 4:3.
pub const GYRO_CONFIG: u8 = 0x1B;
/// ACCEL_CONFIG: ACCEL_FS_SEL in bits 4:3.
pub const ACCEL_CONFIG: u8 = 0x1C;
/// ACCEL_CONFIG2: A_DLPFCFG in bits 2:0.
pub const ACCEL_CONFIG2: u8 = 0x1D;
/// INT_PIN_CFG: BYPASS_EN is bit 1 (AK8963 on the main I2C bus).
pub const INT_PIN_CFG: u8 = 0x37;
/// INT_ENABLE: FIFO_OFLOW_EN is bit 4, RAW_RDY_EN bit 0.
pub const INT_ENABLE: u8 = 0x38;
/// INT_STATUS: FIFO_OFLOW_INT is bit 4, RAW_DATA_RDY_INT bit 0 (cleared on read).
pub const INT_STATUS: u8 = 0x3A;
/// ACCEL_XOUT_H: start of the 14 bytes accel, temp, gyro (big-endian), the order in which the
/// FIFO receives them too.
pub const ACCEL_XOUT_H: u8 = 0x3B;
/// USER_CTRL: FIFO_EN bit 6, I2C_MST_EN bit 5 (must be 0 for bypass), FIFO_RST bit 2.
pub const USER_CTRL: u8 = 0x6A;
/// PWR_MGMT_1: H_RESET bit 7, CLKSEL bits 2:0.
pub const PWR_MGMT_1: u8 = 0x6B;
/// PWR_MGMT_2: accel and gyro axis disables.
pub const PWR_MGMT_2: u8 = 0x6C;
/// WHO_AM_I.
pub const WHO_AM_I: u8 = 0x75;

/// Accel/gyro configuration.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MpuSettings {
    /// Accelerometer full scale.
    pub accel_range: AccelRange,
    /// Gyroscope full scale.
    pub gyro_range: GyroRange,
    /// DLPF_CFG (1..6 run the internal sample rate at 1 kHz).
    pub dlpf_cfg: u8,
    /// SMPLRT_DIV.
    pub smplrt_div: u8,
}

impl MpuSettings {
    /// Data-frame rate, Hz: 1000 / (1 + SMPLRT_DIV) with DLPF_CFG 1..6.
    pub fn sample_rate_hz(&self) -> u16 {
        (1000 / (1 + self.smplrt_div as u32)) as u16
    }

    /// The fastest rate the UART carries at `baud` together with the config, status and barometer
    /// frames ([`super::schedule::bytes_per_second`]), and a DLPF whose bandwidth stays under half
    /// that rate (no aliasing).
    pub fn for_baud(baud: u32, accel_range: AccelRange, gyro_range: GyroRange) -> Self {
        // The fastest rate whose data, config, two warnings and barometer frames fit in 95 % of
        // the link (the rest: UART jitter).
        let budget = baud / 10 * 19 / 20;
        let mut div = 0u32;
        while div < 255
            && super::schedule::bytes_per_second((1000 / (1 + div)) as u16, 2, true) > budget
        {
            div += 1;
        }
        let rate = 1000 / (1 + div);
        // DLPF_CFG gyro bandwidths: 1: 184 Hz, 2: 92 Hz, 3: 41 Hz, 4: 20 Hz, 5: 10 Hz, 6: 5 Hz.
        let bw = [(1u8, 184u32), (2, 92), (3, 41), (4, 20), (5, 10), (6, 5)];
        let dlpf_cfg = bw.iter().find(|(_, b)| 2 * b < rate).map_or(6, |(c, _)| *c);
        Self {
            accel_range,
            gyro_range,
            dlpf_cfg,
            smplrt_div: div as u8,
        }
    }

    /// The register writes after the reset, in order.
    pub fn register_writes(&self) -> [(u8, u8); 9] {
        [
            (PWR_MGMT_1, 0x01), // clock: PLL with the gyro reference when ready
            (PWR_MGMT_2, 0x00), // all axes on
            (CONFIG, self.dlpf_cfg & 0x07),
            (SMPLRT_DIV, self.smplrt_div),
            (GYRO_CONFIG, (self.gyro_range as u8) << 3), // FCHOICE_B = 00: DLPF in use
            (ACCEL_CONFIG, (self.accel_range as u8) << 3),
            (ACCEL_CONFIG2, self.dlpf_cfg & 0x07), // ACCEL_FCHOICE_B = 0: A_DLPF in use
            (USER_CTRL, 0x00),                     // no I2C master: the bypass owns the aux bus
            (INT_PIN_CFG, 0x02),                   // BYPASS_EN: AK8963 on our bus
        ]
    }
}

/// Data frames per second a UART at `baud` (8N1: 10 bits a byte) carries.
pub fn max_data_frames_per_s(baud: u32) -> u32 {
    baud / 10 / FrameType::Data.frame_len() as u32
}

/// Finds the MPU-9250: its address and WHO_AM_I, or the status to report.
pub fn probe<B: I2cBus>(bus: &mut B) -> Result<u8, Status> {
    for addr in ADDRESSES {
        if let Ok(who) = read_reg(bus, addr, WHO_AM_I) {
            return if WHO_AM_I_VALUES.contains(&who) {
                Ok(addr)
            } else {
                Err(Status::new(StatusCode::MpuWrongId, who, addr, 0))
            };
        }
    }
    Err(Status::new(StatusCode::MpuNotFound, 0, ADDRESSES[0], 0))
}

/// Resets and configures the MPU-9250 at `addr` (enables the AK8963 bypass and the FIFO overflow
/// status; the FIFO itself starts with [`super::fifo::reset_and_enable`]).
pub fn init<B: I2cBus, D: Delay>(
    bus: &mut B,
    delay: &mut D,
    addr: u8,
    s: &MpuSettings,
) -> Result<(), Status> {
    let err = |_| Status::new(StatusCode::I2cError, 0, addr, 0);
    write_reg(bus, addr, PWR_MGMT_1, 0x80).map_err(err)?; // H_RESET
    delay.delay_ms(100);
    for (reg, val) in s.register_writes() {
        write_reg(bus, addr, reg, val).map_err(err)?;
    }
    write_reg(bus, addr, INT_ENABLE, super::fifo::INT_ENABLE_FIFO_OFLOW).map_err(err)?;
    delay.delay_ms(10);
    Ok(())
}

/// Accel, temperature and gyro counts from the 14 bytes of one sample (ACCEL_XOUT_H order,
/// big-endian), as a FIFO sample or a register burst.
pub fn parse_burst(b: &[u8; 14]) -> ([i16; 3], i16, [i16; 3]) {
    let w = |i: usize| i16::from_be_bytes([b[2 * i], b[2 * i + 1]]);
    ([w(0), w(1), w(2)], w(3), [w(4), w(5), w(6)])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn burst_is_big_endian_accel_temp_gyro() {
        let b = [
            0x40, 0x00, 0xC0, 0x00, 0x00, 0x01, 0x0D, 0x0B, 0x00, 0x83, 0xFF, 0x7D, 0x80, 0x00,
        ];
        let (acc, temp, gyr) = parse_burst(&b);
        assert_eq!(acc, [16384, -16384, 1]);
        assert_eq!(temp, 3339);
        assert_eq!(gyr, [131, -131, i16::MIN]);
    }

    #[test]
    fn rate_follows_the_baud() {
        assert_eq!(max_data_frames_per_s(115_200), 371);
        let s = MpuSettings::for_baud(115_200, AccelRange::G2, GyroRange::Dps250);
        assert_eq!((s.smplrt_div, s.sample_rate_hz(), s.dlpf_cfg), (2, 333, 2));
        assert!(s.sample_rate_hz() >= 230, "the thesis's 230 updates/s");
        let s = MpuSettings::for_baud(921_600, AccelRange::G2, GyroRange::Dps250);
        assert_eq!((s.smplrt_div, s.sample_rate_hz(), s.dlpf_cfg), (0, 1000, 1));
        let s = MpuSettings::for_baud(9_600, AccelRange::G2, GyroRange::Dps250);
        assert!(s.sample_rate_hz() as u32 <= max_data_frames_per_s(9_600));
        assert!(2 * 5 < s.sample_rate_hz() as u32 || s.dlpf_cfg == 6);
        let w = MpuSettings {
            accel_range: AccelRange::G16,
            gyro_range: GyroRange::Dps1000,
            dlpf_cfg: 3,
            smplrt_div: 4,
        }
        .register_writes();
        assert!(
            w.contains(&(ACCEL_CONFIG, 0x18))
                && w.contains(&(GYRO_CONFIG, 0x10))
                && w.contains(&(SMPLRT_DIV, 4))
        );
    }
}
