//! The whole board: start-up (probe, init, report what is missing) and one update.

use super::ak8963;
use super::bmp280::{self, Calibration};
use super::bus::{Delay, I2cBus};
use super::mpu9250::{self, MpuSettings};
use crate::baro::Baro;
use crate::config::{
    AccelRange, Config, GyroRange, MagResolution, PROTOCOL_VERSION, SENSOR_AK8963, SENSOR_BMP280,
    SENSOR_MPU9250,
};
use crate::status::{Status, StatusCode};

/// What the firmware asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct BoardSettings {
    /// Accel/gyro ranges, DLPF, rate.
    pub mpu: MpuSettings,
    /// Magnetometer resolution.
    pub mag_resolution: MagResolution,
    /// UART baud rate, bit/s (reported in the config frame).
    pub baud: u32,
    /// Firmware version major, minor, patch.
    pub firmware_version: [u8; 3],
}

impl BoardSettings {
    /// The accelerometer range the board streams: the widest. A foot's heel strikes at 5-8 g, which
    /// the chip's power-on +-2 g clips; its step (0.49 mg) stays under the sensor's own noise
    /// (300 ug/sqrt(Hz): about 3 mg at a 100 Hz bandwidth), so a calibration loses nothing to it.
    pub const ACCEL_RANGE: AccelRange = AccelRange::G16;
    /// The gyroscope range the board streams: the widest. A foot's swing turns at 500-900 deg/s and a
    /// hand's tumble passes 250 deg/s, which the chip's power-on +-250 deg/s clips; its step
    /// (0.061 deg/s) stays under the sensor's noise (0.01 deg/s/sqrt(Hz): about 0.1 deg/s at 100 Hz).
    pub const GYRO_RANGE: GyroRange = GyroRange::Dps2000;

    /// Defaults for a baud rate: [`Self::ACCEL_RANGE`] (+-16 g), [`Self::GYRO_RANGE`] (+-2000 deg/s),
    /// 16-bit magnetometer, the fastest rate the baud carries ([`MpuSettings::for_baud`]).
    pub fn for_baud(baud: u32, firmware_version: [u8; 3]) -> Self {
        Self {
            mpu: MpuSettings::for_baud(baud, Self::ACCEL_RANGE, Self::GYRO_RANGE),
            mag_resolution: MagResolution::Bits16,
            baud,
            firmware_version,
        }
    }
}

/// A started board.
#[derive(Debug, Clone, Copy)]
pub struct Board {
    settings: BoardSettings,
    mpu_addr: u8,
    asa: Option<[u8; 3]>,
    baro: Option<(u8, Calibration)>,
}

/// Up to two non-fatal problems found at start (magnetometer, barometer).
pub type Warnings = [Option<Status>; 2];

impl Board {
    /// Probes and configures the MPU-9250, the AK8963 and the BMP280. A missing MPU-9250 is an
    /// error (nothing to stream); a missing AK8963 or BMP280 is a warning: streaming goes on
    /// without it and the status is reported.
    pub fn start<B: I2cBus, D: Delay>(
        bus: &mut B,
        delay: &mut D,
        settings: BoardSettings,
    ) -> Result<(Self, Warnings), Status> {
        let mpu_addr = mpu9250::probe(bus)?;
        mpu9250::init(bus, delay, mpu_addr, &settings.mpu)?;
        let mut warnings: Warnings = [None, None];
        let asa = match ak8963::init(bus, delay, settings.mag_resolution) {
            Ok(a) => Some(a),
            Err(s) => {
                warnings[0] = Some(s);
                None
            }
        };
        let baro = match bmp280::init(bus) {
            Ok(b) => Some(b),
            Err(s) => {
                warnings[1] = Some(s);
                None
            }
        };
        let board = Self {
            settings,
            mpu_addr,
            asa,
            baro,
        };
        let sensors = board.sensors();
        for w in warnings.iter_mut().flatten() {
            w.sensors = sensors;
        }
        Ok((board, warnings))
    }

    /// `SENSOR_*` bits of the sensors that answered.
    pub fn sensors(&self) -> u8 {
        SENSOR_MPU9250
            | if self.asa.is_some() { SENSOR_AK8963 } else { 0 }
            | if self.baro.is_some() {
                SENSOR_BMP280
            } else {
                0
            }
    }

    /// The MPU-9250's I2C address.
    pub fn mpu_addr(&self) -> u8 {
        self.mpu_addr
    }

    /// The config frame describing this board.
    pub fn config(&self) -> Config {
        Config {
            protocol_version: PROTOCOL_VERSION,
            accel_range: self.settings.mpu.accel_range,
            gyro_range: self.settings.mpu.gyro_range,
            mag_resolution: self.settings.mag_resolution,
            sample_rate_hz: self.settings.mpu.sample_rate_hz(),
            dlpf_cfg: self.settings.mpu.dlpf_cfg,
            asa: self.asa.unwrap_or([128; 3]),
            firmware_version: self.settings.firmware_version,
            sensors: self.sensors(),
            baud: self.settings.baud,
        }
    }

    /// True if the AK8963 answered.
    pub fn has_mag(&self) -> bool {
        self.asa.is_some()
    }

    /// The MPU-9250's nominal sample period, us: (1 + SMPLRT_DIV) ms at the 1 kHz internal rate
    /// of DLPF_CFG 1..6.
    pub fn nominal_period_us(&self) -> u32 {
        1000 * (1 + self.settings.mpu.smplrt_div as u32)
    }

    fn i2c_error(&self, addr: u8) -> Status {
        Status::new(StatusCode::I2cError, 0, addr, self.sensors())
    }

    /// A barometer reading: `Ok(None)` without a BMP280 or before its first measurement.
    pub fn read_baro<B: I2cBus>(&self, bus: &mut B) -> Result<Option<Baro>, Status> {
        let Some((addr, cal)) = self.baro else {
            return Ok(None);
        };
        bmp280::read(bus, addr, &cal).map_err(|_| self.i2c_error(addr))
    }
}

#[cfg(test)]
mod tests {
    use super::super::sim::{Sim, SimDelay};
    use super::*;
    use crate::config::Config;
    use core::cell::Cell;

    fn settings() -> BoardSettings {
        BoardSettings::for_baud(115_200, [0, 1, 0])
    }

    #[test]
    fn full_board_starts_configures_and_reads_the_barometer() {
        let clock = Cell::new(0);
        let mut bus = Sim::full(&clock);
        let mut d = SimDelay(&clock, 0);
        let (board, warnings) = Board::start(&mut bus, &mut d, settings()).unwrap();
        assert_eq!(warnings, [None, None]);
        assert!(d.1 >= 100, "waited after the reset");
        let (_, mpu) = bus.mpu.as_ref().unwrap();
        assert_eq!(mpu[mpu9250::SMPLRT_DIV as usize], 2);
        // The widest ranges: GYRO_FS_SEL and ACCEL_FS_SEL 3 (+-2000 deg/s, +-16 g).
        assert_eq!(mpu[mpu9250::GYRO_CONFIG as usize], 0x18);
        assert_eq!(mpu[mpu9250::ACCEL_CONFIG as usize], 0x18);
        assert_eq!(mpu[mpu9250::INT_PIN_CFG as usize], 0x02);
        assert_eq!(mpu[mpu9250::INT_ENABLE as usize], 0x10, "FIFO_OFLOW_EN");
        assert_eq!(
            mpu[mpu9250::USER_CTRL as usize],
            0x00,
            "no I2C master, FIFO off"
        );
        assert_eq!(
            bus.ak.unwrap()[ak8963::CNTL1 as usize],
            0x16,
            "16-bit continuous 100 Hz"
        );
        assert_eq!(bus.bmp.unwrap().1[0xF4], bmp280::CTRL_MEAS_VALUE);
        let cfg = board.config();
        assert_eq!(cfg.asa, [176, 128, 100], "ASA read in fuse-ROM mode");
        assert_eq!(
            (cfg.sample_rate_hz, cfg.sensors, cfg.baud),
            (333, 7, 115_200)
        );
        assert_eq!(board.nominal_period_us(), 3000);
        assert!(board.has_mag());
        let baro = board.read_baro(&mut bus).unwrap().unwrap();
        assert_eq!(baro.temp_centi_c, 2508);
        // before the first measurement the registers hold their reset value: no reading
        bus.bmp.as_mut().unwrap().1[0xF7..0xFD].copy_from_slice(&[0x80, 0, 0, 0x80, 0, 0]);
        assert_eq!(board.read_baro(&mut bus), Ok(None));
        assert!((baro.pressure_pa() - 100_653.27).abs() < 0.5);
    }

    #[test]
    fn missing_mpu_is_fatal_with_the_wiring_sentence() {
        let clock = Cell::new(0);
        let mut bus = Sim::full(&clock);
        bus.mpu = None;
        let err = Board::start(&mut bus, &mut SimDelay(&clock, 0), settings()).unwrap_err();
        assert_eq!(err.kind(), Some(StatusCode::MpuNotFound));
        assert!(err
            .message()
            .starts_with("MPU-9250 not found on I2C0: check SDA/SCL wiring"));
        let mut bus = Sim::full(&clock);
        bus.mpu.as_mut().unwrap().1[mpu9250::WHO_AM_I as usize] = 0x70;
        let err = Board::start(&mut bus, &mut SimDelay(&clock, 0), settings()).unwrap_err();
        assert_eq!(
            (err.kind(), err.arg, err.addr),
            (Some(StatusCode::MpuWrongId), 0x70, 0x68)
        );
        let mut bus = Sim::full(&clock);
        bus.mpu.as_mut().unwrap().0 = 0x69;
        bus.mpu.as_mut().unwrap().1[mpu9250::WHO_AM_I as usize] = 0x73;
        assert_eq!(
            Board::start(&mut bus, &mut SimDelay(&clock, 0), settings())
                .unwrap()
                .0
                .mpu_addr(),
            0x69
        );
    }

    #[test]
    fn missing_mag_and_baro_are_warnings() {
        let clock = Cell::new(0);
        let mut bus = Sim::full(&clock);
        bus.ak = None;
        bus.bmp.as_mut().unwrap().1[0xD0] = 0x60;
        let (board, w) = Board::start(&mut bus, &mut SimDelay(&clock, 0), settings()).unwrap();
        assert_eq!(w[0].unwrap().kind(), Some(StatusCode::MagNotFound));
        assert_eq!(
            (w[1].unwrap().kind(), w[1].unwrap().arg),
            (Some(StatusCode::BaroWrongId), 0x60)
        );
        assert_eq!(w[0].unwrap().sensors, SENSOR_MPU9250);
        assert!(!board.has_mag());
        assert_eq!(board.read_baro(&mut bus), Ok(None));
        assert_eq!(
            board.config(),
            Config {
                asa: [128; 3],
                sensors: SENSOR_MPU9250,
                sample_rate_hz: 333,
                dlpf_cfg: 2,
                accel_range: AccelRange::G16,
                gyro_range: GyroRange::Dps2000,
                ..Config::default()
            }
        );
    }

    #[test]
    fn bus_failure_on_the_barometer_is_an_i2c_status() {
        let clock = Cell::new(0);
        let mut bus = Sim::full(&clock);
        let (board, _) = Board::start(&mut bus, &mut SimDelay(&clock, 0), settings()).unwrap();
        bus.fail_after = Some(bus.transfers);
        let e = board.read_baro(&mut bus).unwrap_err();
        assert_eq!(
            (e.kind(), e.addr, e.sensors),
            (Some(StatusCode::I2cError), 0x77, 7)
        );
    }
}
