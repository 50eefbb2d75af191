//! The status frame: a coded board condition the app shows as a sentence.

/// Status payload length in bytes.
pub const STATUS_PAYLOAD_LEN: usize = 4;

/// What the board reports. The code travels as one byte; the sentence is looked up on the host.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum StatusCode {
    /// All sensors answered; streaming.
    Ok = 0,
    /// No device acknowledged at 0x68 or 0x69.
    MpuNotFound = 1,
    /// A device answered but WHO_AM_I was not 0x71 (MPU-9250) or 0x73 (MPU-9255); `arg` is the value.
    MpuWrongId = 2,
    /// The AK8963 did not acknowledge at 0x0C with the MPU-9250 bypass enabled.
    MagNotFound = 3,
    /// AK8963 WIA was not 0x48; `arg` is the value.
    MagWrongId = 4,
    /// No BMP280 at 0x76 or 0x77.
    BaroNotFound = 5,
    /// BMP280 id was not 0x58; `arg` is the value.
    BaroWrongId = 6,
    /// An I2C transfer to a sensor that had answered failed; `addr` says which.
    I2cError = 7,
}

impl StatusCode {
    /// From the code byte; `None` for a code this version does not know.
    pub fn from_byte(b: u8) -> Option<Self> {
        use StatusCode::*;
        [
            Ok,
            MpuNotFound,
            MpuWrongId,
            MagNotFound,
            MagWrongId,
            BaroNotFound,
            BaroWrongId,
            I2cError,
        ]
        .get(b as usize)
        .copied()
    }

    /// A sentence for the user saying what is wrong and what to do.
    pub fn message(self) -> &'static str {
        match self {
            Self::Ok => "All sensors answered: the board is streaming.",
            Self::MpuNotFound => "MPU-9250 not found on I2C0: check SDA/SCL wiring (PB3/PB2), 3.3 V and GND.",
            Self::MpuWrongId => "A device answered at the MPU-9250 address with an unexpected WHO_AM_I: check that the board is a genuine MPU-9250 (not an MPU-6500).",
            Self::MagNotFound => "AK8963 magnetometer not found behind the MPU-9250 bypass: the board is an MPU-6500 or the bypass failed; streaming without magnetometer.",
            Self::MagWrongId => "A device answered at the AK8963 address with an unexpected WIA: streaming without magnetometer.",
            Self::BaroNotFound => "BMP280 not found at 0x76 or 0x77: check the CJMCU-10DOF wiring; streaming without pressure.",
            Self::BaroWrongId => "A device answered at the BMP280 address with an unexpected id (a BME280 reports 0x60): streaming without pressure.",
            Self::I2cError => "An I2C transfer failed: check the wiring and the pull-ups; the board retries.",
        }
    }

    /// True if the board cannot stream samples in this condition.
    pub fn is_fatal(self) -> bool {
        matches!(self, Self::MpuNotFound | Self::MpuWrongId)
    }
}

/// One status report.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Status {
    /// The raw code byte (kept even if this version does not know it).
    pub code: u8,
    /// Code-specific value, e.g. the WHO_AM_I byte read.
    pub arg: u8,
    /// The 7-bit I2C address concerned (0 if none).
    pub addr: u8,
    /// `SENSOR_*` bits of the sensors that answered.
    pub sensors: u8,
}

impl Status {
    /// A report of `code` with argument `arg` about address `addr`.
    pub fn new(code: StatusCode, arg: u8, addr: u8, sensors: u8) -> Self {
        Self {
            code: code as u8,
            arg,
            addr,
            sensors,
        }
    }
    /// The known code, if any.
    pub fn kind(&self) -> Option<StatusCode> {
        StatusCode::from_byte(self.code)
    }
    /// The sentence for this report; unknown codes get a sentence too.
    pub fn message(&self) -> &'static str {
        match self.kind() {
            Some(k) => k.message(),
            None => "The board reported a status code this app does not know: update imu-lab.",
        }
    }
    /// Writes the payload.
    pub fn write_payload(&self, p: &mut [u8; STATUS_PAYLOAD_LEN]) {
        *p = [self.code, self.arg, self.addr, self.sensors];
    }
    /// Reads a payload of at least [`STATUS_PAYLOAD_LEN`] bytes.
    pub fn read_payload(p: &[u8]) -> Option<Self> {
        if p.len() < STATUS_PAYLOAD_LEN {
            return None;
        }
        Some(Self {
            code: p[0],
            arg: p[1],
            addr: p[2],
            sensors: p[3],
        })
    }
}

/// WHO_AM_I of the MPU-6500 (MPU-6500 register map, register 117): the MPU-9250's accelerometer and
/// gyrometer die without the AK8963, often sold as an MPU-9250.
pub const MPU6500_WHO_AM_I: u8 = 0x70;

/// `arg` of an [`StatusCode::I2cError`] sent because no sample came for 200 ms (a data-ready
/// stall: no transfer failed).
pub const I2C_STALL_ARG: u8 = 1;

/// The sentence with what the frame carries beyond its code (docs/protocol.md, status table):
/// the id byte read for the wrong-id codes, the address for an I2C failure, e.g. "A device
/// answered at the MPU-9250 address with an unexpected WHO_AM_I: ... (id read 0x70 at address
/// 0x68)". A data-ready stall (code 7, `arg` [`I2C_STALL_ARG`]) gets its own sentence.
impl core::fmt::Display for Status {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        if self.kind() == Some(StatusCode::I2cError) && self.arg == I2C_STALL_ARG {
            return write!(
                f,
                "The MPU-9250 at 0x{:02X} answers but delivered no sample for 200 ms: the board restarts \
                 its sensors. If this repeats, unplug the board for a few seconds (a power cycle resets \
                 the MPU-9250) and check its 3.3 V supply.",
                self.addr
            );
        }
        // The detail goes inside the sentence, before its full stop.
        let m = self.message();
        let body = m.strip_suffix('.').unwrap_or(m);
        match self.kind() {
            Some(StatusCode::MpuWrongId) if self.arg == MPU6500_WHO_AM_I => write!(
                f,
                "{body} (id read 0x{:02X} at address 0x{:02X}: an MPU-6500's id, a part without the AK8963).",
                self.arg, self.addr
            ),
            Some(StatusCode::MpuWrongId | StatusCode::MagWrongId | StatusCode::BaroWrongId) => write!(
                f,
                "{body} (id read 0x{:02X} at address 0x{:02X}).",
                self.arg, self.addr
            ),
            Some(StatusCode::I2cError) => write!(f, "{body} (address 0x{:02X}).", self.addr),
            Some(_) => f.write_str(m),
            None => write!(f, "{body} (code {}).", self.code),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip_and_have_sentences() {
        for b in 0..=255u8 {
            if let Some(c) = StatusCode::from_byte(b) {
                assert_eq!(c as u8, b);
                assert!(c.message().ends_with('.'));
            }
        }
        assert_eq!(StatusCode::from_byte(8), None);
        assert!(StatusCode::MpuNotFound
            .message()
            .starts_with("MPU-9250 not found on I2C0: check SDA/SCL wiring"));
        let s = Status::new(StatusCode::MpuWrongId, 0x70, 0x68, 0);
        let mut p = [0u8; STATUS_PAYLOAD_LEN];
        s.write_payload(&mut p);
        assert_eq!(p, [2, 0x70, 0x68, 0]);
        assert_eq!(Status::read_payload(&p), Some(s));
        assert!(Status {
            code: 200,
            arg: 0,
            addr: 0,
            sensors: 0
        }
        .message()
        .contains("update"));
    }

    #[test]
    fn display_adds_what_the_frame_carries() {
        extern crate std;
        use std::string::ToString;
        let wrong = Status::new(StatusCode::MpuWrongId, 0x70, 0x68, 0).to_string();
        assert!(wrong.starts_with(StatusCode::MpuWrongId.message().trim_end_matches('.')));
        assert!(
            wrong.ends_with(
                "(not an MPU-6500) (id read 0x70 at address 0x68: an MPU-6500's id, a part without the AK8963)."
            ),
            "{wrong}"
        );
        let baro = Status::new(StatusCode::BaroWrongId, 0x60, 0x76, 1).to_string();
        assert!(
            baro.ends_with(
                "reports 0x60): streaming without pressure (id read 0x60 at address 0x76)."
            ),
            "{baro}"
        );
        let stall = Status::new(StatusCode::I2cError, I2C_STALL_ARG, 0x69, 1).to_string();
        assert!(
            stall.starts_with("The MPU-9250 at 0x69 answers but delivered no sample for 200 ms"),
            "{stall}"
        );
        assert!(
            stall.contains("unplug the board for a few seconds"),
            "{stall}"
        );
        assert!(Status::new(StatusCode::I2cError, 0, 0x76, 1)
            .to_string()
            .ends_with("the board retries (address 0x76)."));
        assert_eq!(
            Status::new(StatusCode::MpuNotFound, 0, 0x68, 0).to_string(),
            StatusCode::MpuNotFound.message()
        );
        let unknown = Status {
            code: 42,
            arg: 0,
            addr: 0,
            sensors: 0,
        };
        assert!(unknown.to_string().ends_with("update imu-lab (code 42)."));
    }
}
