//! The emulator's truth file (`run.py --out-truth`): what the sensor models produced.

use serde::Deserialize;

/// One MPU-9250 sample: (global index, true time s, ACCEL_X, ACCEL_Y, ACCEL_Z, TEMP, GYRO_X,
/// GYRO_Y, GYRO_Z counts).
pub type MpuSample = (u64, f64, i16, i16, i16, i16, i16, i16, i16);
/// One AK8963 sample: (index, true time s, HX, HY, HZ counts, HOFL 0/1).
pub type MagSample = (u64, f64, i16, i16, i16, u8);

/// Everything run.py records.
#[derive(Debug, Clone, Deserialize)]
pub struct Truth {
    /// Scenario name.
    pub scenario: String,
    /// I2C NACK mode.
    pub mode: String,
    /// Emulated time asked for, s.
    pub seconds: f64,
    /// The MPU-9250 model.
    pub mpu9250: MpuTruth,
    /// The AK8963 model.
    pub ak8963: MagTruth,
    /// The BMP280 model.
    pub bmp280: BaroTruth,
    /// When the MPU-9250 left the bus (mpu-leaves), s.
    pub leave_s: Option<f64>,
    /// When it came back, s.
    pub back_s: Option<f64>,
    /// The scenario's and the models' events.
    pub events: Vec<TimedEvent>,
    /// A CPU fault or hang, if the run ended in one.
    pub fault: Option<String>,
    /// The emulator's own figures.
    pub emulator: EmulatorFigures,
    /// I2C figures.
    pub i2c: I2cFigures,
}

/// MPU-9250 truth.
#[derive(Debug, Clone, Deserialize)]
pub struct MpuTruth {
    /// Every sample the chip took, in order.
    pub samples: Vec<MpuSample>,
    /// Its I2C address.
    pub address: u8,
    /// Its WHO_AM_I.
    pub who_am_i: u8,
    /// Its clock's error (0.004: 0.4 % fast).
    pub clock_error: f64,
}

/// AK8963 truth.
#[derive(Debug, Clone, Deserialize)]
pub struct MagTruth {
    /// Whether the chip is on the board.
    pub present: bool,
    /// Every sample, in order.
    pub samples: Vec<MagSample>,
    /// Fuse-ROM ASA values.
    pub asa: Option<[u8; 3]>,
}

/// BMP280 truth.
#[derive(Debug, Clone, Deserialize)]
pub struct BaroTruth {
    /// Whether a chip answers at a BMP280 address.
    pub present: bool,
    /// Its address.
    pub address: Option<u8>,
    /// Its id register.
    pub id: Option<u8>,
    /// The pressure the adc value stands for (datasheet 8.1 compensation), Pa.
    pub pressure_pa: Option<f64>,
    /// The temperature the adc value stands for, degC.
    pub temperature_c: Option<f64>,
    /// Times of the conversions, s.
    #[serde(default)]
    pub conversions: Vec<f64>,
}

/// A logged event.
#[derive(Debug, Clone, Deserialize)]
pub struct TimedEvent {
    /// Emulated time, s.
    pub t: f64,
    /// What happened.
    pub what: String,
}

/// Speed and clock figures.
#[derive(Debug, Clone, Deserialize)]
pub struct EmulatorFigures {
    /// Emulated time reached, s.
    pub emulated_s: f64,
    /// Wall time, s.
    pub wall_s: f64,
    /// Executed basic blocks.
    pub blocks: u64,
    /// Clock jumps over polling loops.
    pub clock_jumps: u64,
}

/// I2C figures.
#[derive(Debug, Clone, Deserialize)]
pub struct I2cFigures {
    /// START commands.
    pub transfers: u64,
    /// Address NACKs.
    pub address_nacks: u64,
    /// SCL falling edges clocked by GPIO.
    pub gpio_scl_pulses: u64,
}

impl Truth {
    /// The MPU-9250's true sample period before and at sample `pos` (position in `samples`), s.
    pub fn mpu_interval_s(&self, pos: usize) -> Option<f64> {
        let s = &self.mpu9250.samples;
        (pos > 0 && pos < s.len()).then(|| s[pos].1 - s[pos - 1].1)
    }
}
