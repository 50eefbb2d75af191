//! The configuration frame: what the app needs to turn counts into SI without guessing.

/// Config payload length in bytes.
pub const CONFIG_PAYLOAD_LEN: usize = 18;
/// Protocol version this crate writes and reads.
pub const PROTOCOL_VERSION: u8 = 1;

/// Sensors-present bit: MPU-9250 (accel, gyro, die temperature).
pub const SENSOR_MPU9250: u8 = 0x01;
/// Sensors-present bit: AK8963 magnetometer.
pub const SENSOR_AK8963: u8 = 0x02;
/// Sensors-present bit: BMP280 barometer.
pub const SENSOR_BMP280: u8 = 0x04;

/// MPU-9250 accelerometer full scale (ACCEL_CONFIG.ACCEL_FS_SEL).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u8)]
pub enum AccelRange {
    /// +-2 g, 16384 LSB/g.
    #[default]
    G2 = 0,
    /// +-4 g, 8192 LSB/g.
    G4 = 1,
    /// +-8 g, 4096 LSB/g.
    G8 = 2,
    /// +-16 g, 2048 LSB/g.
    G16 = 3,
}

impl AccelRange {
    /// From the 2-bit FS_SEL code.
    pub fn from_code(c: u8) -> Option<Self> {
        [Self::G2, Self::G4, Self::G8, Self::G16]
            .get(c as usize)
            .copied()
    }
    /// Sensitivity, LSB/g (MPU-9250 register map: 16384 at +-2 g, halving per step).
    pub fn lsb_per_g(self) -> f64 {
        16384.0 / (1u32 << self as u8) as f64
    }
    /// Full scale, g.
    pub fn full_scale_g(self) -> f64 {
        (2u32 << self as u8) as f64
    }
}

/// MPU-9250 gyroscope full scale (GYRO_CONFIG.GYRO_FS_SEL).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
#[repr(u8)]
pub enum GyroRange {
    /// +-250 deg/s, 131 LSB/(deg/s).
    #[default]
    Dps250 = 0,
    /// +-500 deg/s, 65.5 LSB/(deg/s).
    Dps500 = 1,
    /// +-1000 deg/s, 32.75 LSB/(deg/s).
    Dps1000 = 2,
    /// +-2000 deg/s, 16.375 LSB/(deg/s).
    Dps2000 = 3,
}

impl GyroRange {
    /// From the 2-bit FS_SEL code.
    pub fn from_code(c: u8) -> Option<Self> {
        [Self::Dps250, Self::Dps500, Self::Dps1000, Self::Dps2000]
            .get(c as usize)
            .copied()
    }
    /// Sensitivity, LSB/(deg/s): 131 at +-250 deg/s, halving per step. The register map rounds
    /// the last two to 32.8 and 16.4 (0.15 % apart, far inside the +-3 % sensitivity tolerance).
    pub fn lsb_per_dps(self) -> f64 {
        131.0 / (1u32 << self as u8) as f64
    }
    /// Full scale, deg/s.
    pub fn full_scale_dps(self) -> f64 {
        (250u32 << self as u8) as f64
    }
}

/// AK8963 output resolution (CNTL1.BIT).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum MagResolution {
    /// 14-bit output, 0.6 uT/LSB, +-8190 counts.
    Bits14,
    /// 16-bit output, 0.15 uT/LSB, +-32760 counts.
    #[default]
    Bits16,
}

impl MagResolution {
    /// From the wire byte (14 or 16).
    pub fn from_bits(b: u8) -> Option<Self> {
        match b {
            14 => Some(Self::Bits14),
            16 => Some(Self::Bits16),
            _ => None,
        }
    }
    /// The wire byte.
    pub fn bits(self) -> u8 {
        match self {
            Self::Bits14 => 14,
            Self::Bits16 => 16,
        }
    }
    /// Sensitivity, uT/LSB (AK8963 datasheet).
    pub fn ut_per_lsb(self) -> f64 {
        match self {
            Self::Bits14 => 0.6,
            Self::Bits16 => 0.15,
        }
    }
    /// Largest count magnitude the AK8963 outputs at this resolution.
    pub fn max_count(self) -> i16 {
        match self {
            Self::Bits14 => 8190,
            Self::Bits16 => 32760,
        }
    }
}

/// The board's configuration, sent at start and periodically.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Config {
    /// Protocol version ([`PROTOCOL_VERSION`]).
    pub protocol_version: u8,
    /// Accelerometer full scale.
    pub accel_range: AccelRange,
    /// Gyroscope full scale.
    pub gyro_range: GyroRange,
    /// Magnetometer resolution.
    pub mag_resolution: MagResolution,
    /// Nominal data-frame rate, Hz (MPU-9250 sample rate after SMPLRT_DIV).
    pub sample_rate_hz: u16,
    /// MPU-9250 CONFIG.DLPF_CFG (gyro and temperature low-pass) code, 0..7.
    pub dlpf_cfg: u8,
    /// AK8963 sensitivity adjustment values ASAX/ASAY/ASAZ from its fuse ROM (128 = no adjustment).
    pub asa: [u8; 3],
    /// Firmware version major, minor, patch.
    pub firmware_version: [u8; 3],
    /// `SENSOR_*` bits of the sensors that answered.
    pub sensors: u8,
    /// UART baud rate, bit/s.
    pub baud: u32,
}

/// Each sensor's `SENSOR_*` bit and name.
pub const SENSOR_NAMES: [(u8, &str); 3] = [
    (SENSOR_MPU9250, "MPU-9250"),
    (SENSOR_AK8963, "AK8963"),
    (SENSOR_BMP280, "BMP280"),
];

impl Config {
    /// The names of the sensors that answered, in `SENSOR_NAMES` order.
    pub fn sensor_names(&self) -> impl Iterator<Item = &'static str> + '_ {
        SENSOR_NAMES
            .iter()
            .filter(|(bit, _)| self.sensors & bit != 0)
            .map(|(_, n)| *n)
    }
}

impl Default for Config {
    /// The firmware's defaults; used by a decoder until the first config frame arrives.
    fn default() -> Self {
        Self {
            protocol_version: PROTOCOL_VERSION,
            accel_range: AccelRange::G2,
            gyro_range: GyroRange::Dps250,
            mag_resolution: MagResolution::Bits16,
            sample_rate_hz: 333,
            dlpf_cfg: 3,
            asa: [128; 3],
            firmware_version: [0, 1, 0],
            sensors: SENSOR_MPU9250 | SENSOR_AK8963 | SENSOR_BMP280,
            baud: 115_200,
        }
    }
}

impl Config {
    /// Writes the payload (see `docs/protocol.md`, "Config frame").
    pub fn write_payload(&self, p: &mut [u8; CONFIG_PAYLOAD_LEN]) {
        p[0] = self.protocol_version;
        p[1] = self.accel_range as u8;
        p[2] = self.gyro_range as u8;
        p[3] = self.mag_resolution.bits();
        p[4..6].copy_from_slice(&self.sample_rate_hz.to_le_bytes());
        p[6] = self.dlpf_cfg;
        p[7..10].copy_from_slice(&self.asa);
        p[10..13].copy_from_slice(&self.firmware_version);
        p[13] = self.sensors;
        p[14..18].copy_from_slice(&self.baud.to_le_bytes());
    }

    /// Reads a payload; `None` if it is short or a range code is not one the protocol defines.
    pub fn read_payload(p: &[u8]) -> Option<Self> {
        if p.len() < CONFIG_PAYLOAD_LEN {
            return None;
        }
        Some(Self {
            protocol_version: p[0],
            accel_range: AccelRange::from_code(p[1])?,
            gyro_range: GyroRange::from_code(p[2])?,
            mag_resolution: MagResolution::from_bits(p[3])?,
            sample_rate_hz: u16::from_le_bytes([p[4], p[5]]),
            dlpf_cfg: p[6],
            asa: [p[7], p[8], p[9]],
            firmware_version: [p[10], p[11], p[12]],
            sensors: p[13],
            baud: u32::from_le_bytes([p[14], p[15], p[16], p[17]]),
        })
    }

    /// The AK8963 ASA factor of one axis: (ASA - 128) * 0.5 / 128 + 1 (AK8963 datasheet 8.3.11).
    pub fn asa_factor(&self, axis: usize) -> f64 {
        (self.asa[axis] as f64 - 128.0) * 0.5 / 128.0 + 1.0
    }
}

/// One line a person can read, e.g. "firmware 0.1.0 (protocol 1): 200 Hz, accelerometer +-8 g,
/// gyrometer +-1000 deg/s, magnetometer 16-bit (ASA 128/128/128), DLPF 3, 115200 baud;
/// sensors: MPU-9250, AK8963, BMP280".
impl core::fmt::Display for Config {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        let [ma, mi, pa] = self.firmware_version;
        write!(
            f,
            "firmware {ma}.{mi}.{pa} (protocol {}): {} Hz, accelerometer +-{} g, gyrometer +-{} deg/s, \
             magnetometer {}-bit (ASA {}/{}/{}), DLPF {}, {} baud; sensors:",
            self.protocol_version,
            self.sample_rate_hz,
            self.accel_range.full_scale_g(),
            self.gyro_range.full_scale_dps(),
            self.mag_resolution.bits(),
            self.asa[0],
            self.asa[1],
            self.asa[2],
            self.dlpf_cfg,
            self.baud,
        )?;
        let names = SENSOR_NAMES;
        let mut any = false;
        for (bit, name) in names {
            if self.sensors & bit != 0 {
                write!(f, "{} {name}", if any { "," } else { "" })?;
                any = true;
            }
        }
        if !any {
            f.write_str(" none answered")?;
        }
        let mut missing = 0;
        for (bit, name) in names {
            if self.sensors & bit == 0 {
                write!(
                    f,
                    "{}{name}",
                    if missing == 0 { " (missing: " } else { ", " }
                )?;
                missing += 1;
            }
        }
        if missing > 0 {
            f.write_str(")")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_reads_as_a_sentence() {
        extern crate std;
        use std::string::ToString;
        let c = Config {
            accel_range: AccelRange::G8,
            gyro_range: GyroRange::Dps1000,
            sample_rate_hz: 200,
            ..Config::default()
        };
        assert_eq!(
            c.to_string(),
            "firmware 0.1.0 (protocol 1): 200 Hz, accelerometer +-8 g, gyrometer +-1000 deg/s, \
             magnetometer 16-bit (ASA 128/128/128), DLPF 3, 115200 baud; sensors: MPU-9250, AK8963, BMP280"
        );
        let no_baro = Config {
            sensors: SENSOR_MPU9250 | SENSOR_AK8963,
            ..c
        };
        assert!(no_baro
            .to_string()
            .ends_with("sensors: MPU-9250, AK8963 (missing: BMP280)"));
        let mut names = no_baro.sensor_names();
        assert_eq!(
            (names.next(), names.next(), names.next()),
            (Some("MPU-9250"), Some("AK8963"), None)
        );
        let none = Config { sensors: 0, ..c };
        assert_eq!(none.sensor_names().count(), 0);
        assert!(none
            .to_string()
            .ends_with("sensors: none answered (missing: MPU-9250, AK8963, BMP280)"));
    }

    #[test]
    fn register_map_sensitivities() {
        let a: [f64; 4] = [16384.0, 8192.0, 4096.0, 2048.0];
        let g: [f64; 4] = [131.0, 65.5, 32.75, 16.375];
        for c in 0..4u8 {
            assert_eq!(AccelRange::from_code(c).unwrap().lsb_per_g(), a[c as usize]);
            assert_eq!(
                GyroRange::from_code(c).unwrap().lsb_per_dps(),
                g[c as usize]
            );
        }
        assert_eq!(AccelRange::G16.full_scale_g(), 16.0);
        assert_eq!(GyroRange::Dps2000.full_scale_dps(), 2000.0);
        assert_eq!(AccelRange::from_code(4), None);
        assert_eq!(MagResolution::from_bits(15), None);
    }

    #[test]
    fn asa_factor_formula() {
        let c = Config {
            asa: [128, 0, 255],
            ..Config::default()
        };
        assert_eq!(c.asa_factor(0), 1.0);
        assert_eq!(c.asa_factor(1), 0.5);
        assert!((c.asa_factor(2) - (1.0 + 127.0 * 0.5 / 128.0)).abs() < 1e-15);
    }

    #[test]
    fn config_round_trip_every_range() {
        for code in 0..4u8 {
            for res in [MagResolution::Bits14, MagResolution::Bits16] {
                let c = Config {
                    accel_range: AccelRange::from_code(code).unwrap(),
                    gyro_range: GyroRange::from_code(3 - code).unwrap(),
                    mag_resolution: res,
                    sample_rate_hz: 1000 - code as u16,
                    dlpf_cfg: code,
                    asa: [code, 170, 255],
                    firmware_version: [1, 2, code],
                    sensors: code,
                    baud: 921_600 + code as u32,
                    ..Config::default()
                };
                let mut p = [0u8; CONFIG_PAYLOAD_LEN];
                c.write_payload(&mut p);
                assert_eq!(Config::read_payload(&p), Some(c));
            }
        }
        let mut p = [0u8; CONFIG_PAYLOAD_LEN];
        Config::default().write_payload(&mut p);
        p[1] = 9;
        assert_eq!(Config::read_payload(&p), None);
    }
}
