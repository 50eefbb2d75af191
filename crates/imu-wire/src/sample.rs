//! The data frame payload: one update of the board, as the thesis's board sends it (6.5:
//! dt, accel x/y/z, gyro x/y/z, mag x/y/z, temperature) plus flags.

/// Data payload length in bytes.
pub const DATA_PAYLOAD_LEN: usize = 23;

/// Flag bit: the magnetometer triple is a new AK8963 sample (the AK8963 runs at 100 Hz, slower
/// than the MPU-9250, so most frames repeat the previous one with this bit clear).
pub const FLAG_MAG_FRESH: u8 = 0x01;
/// Flag bit: AK8963 magnetic sensor overflow (ST2.HOFL): |B| beyond 4912 uT, the triple is invalid.
pub const FLAG_MAG_OVERFLOW: u8 = 0x02;
/// Flag bit: no magnetometer on this board (AK8963 not found); the triple is zero.
pub const FLAG_MAG_ABSENT: u8 = 0x04;
/// Flag bit: dt did not fit in 16 bits and was clamped to 65535 us.
pub const FLAG_DT_SATURATED: u8 = 0x08;
/// Flag bit: no temperature (a recording without it, re-encoded); the word is zero.
pub const FLAG_TEMP_ABSENT: u8 = 0x10;
/// Flag bit: the first update after a (re)start of the board's sample stream (power-up, a
/// restart after a stall or an I2C error, a reset after a FIFO overflow): there is no earlier
/// sample to measure from, so dt is the nominal period 1 / sample rate. Integrate nothing across
/// it: the interval to the previous frame (if any) is unknown.
pub const FLAG_DT_NOMINAL: u8 = 0x20;

/// One update in sensor counts, little-endian on the wire. Axes are each chip's own.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct RawSample {
    /// Time since the previous update from the board's hardware timer, us (thesis 6.5, word 1).
    pub dt_us: u16,
    /// MPU-9250 ACCEL_XOUT..ZOUT, counts (LSB per g from [`crate::AccelRange`]).
    pub acc: [i16; 3],
    /// MPU-9250 GYRO_XOUT..ZOUT, counts (LSB per deg/s from [`crate::GyroRange`]).
    pub gyr: [i16; 3],
    /// AK8963 HX..HZ, counts, AK8963 axes, before the ASA adjustment.
    pub mag: [i16; 3],
    /// MPU-9250 TEMP_OUT, counts (degC = raw / 333.87 + 21).
    pub temp: i16,
    /// `FLAG_*` bits; unknown bits are kept and ignored.
    pub flags: u8,
}

impl RawSample {
    /// True if the magnetometer triple is a new AK8963 sample.
    pub fn mag_fresh(&self) -> bool {
        self.flags & FLAG_MAG_FRESH != 0
    }
    /// True if the AK8963 reported an overflow for this triple.
    pub fn mag_overflow(&self) -> bool {
        self.flags & FLAG_MAG_OVERFLOW != 0
    }
    /// True if the board has no magnetometer.
    pub fn mag_absent(&self) -> bool {
        self.flags & FLAG_MAG_ABSENT != 0
    }
    /// True if this update starts a stream and dt is the nominal period, not a measured interval.
    pub fn dt_nominal(&self) -> bool {
        self.flags & FLAG_DT_NOMINAL != 0
    }

    /// Writes the payload (see `docs/protocol.md`, "Data frame").
    pub fn write_payload(&self, p: &mut [u8; DATA_PAYLOAD_LEN]) {
        p[0..2].copy_from_slice(&self.dt_us.to_le_bytes());
        let words = self
            .acc
            .iter()
            .chain(&self.gyr)
            .chain(&self.mag)
            .chain(core::iter::once(&self.temp));
        for (i, w) in words.enumerate() {
            p[2 + 2 * i..4 + 2 * i].copy_from_slice(&w.to_le_bytes());
        }
        p[22] = self.flags;
    }

    /// Reads a payload of at least [`DATA_PAYLOAD_LEN`] bytes (longer: later fields ignored).
    pub fn read_payload(p: &[u8]) -> Option<Self> {
        if p.len() < DATA_PAYLOAD_LEN {
            return None;
        }
        let w = |i: usize| i16::from_le_bytes([p[2 + 2 * i], p[3 + 2 * i]]);
        Some(Self {
            dt_us: u16::from_le_bytes([p[0], p[1]]),
            acc: [w(0), w(1), w(2)],
            gyr: [w(3), w(4), w(5)],
            mag: [w(6), w(7), w(8)],
            temp: w(9),
            flags: p[22],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn payload_is_little_endian_in_thesis_order() {
        let s = RawSample {
            dt_us: 0x1234,
            acc: [1, -2, 0x7FFF],
            gyr: [-32768, 5, 6],
            mag: [7, 8, -9],
            temp: 0x0102,
            flags: FLAG_MAG_FRESH | FLAG_MAG_OVERFLOW,
        };
        let mut p = [0u8; DATA_PAYLOAD_LEN];
        s.write_payload(&mut p);
        assert_eq!(&p[0..4], &[0x34, 0x12, 0x01, 0x00]);
        assert_eq!(&p[4..6], &[0xFE, 0xFF]);
        assert_eq!(&p[8..10], &[0x00, 0x80]);
        assert_eq!(&p[20..23], &[0x02, 0x01, 0x03]);
        assert_eq!(RawSample::read_payload(&p), Some(s));
        assert_eq!(RawSample::read_payload(&p[..22]), None);
    }
}
