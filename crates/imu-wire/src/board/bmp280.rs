//! BMP280 barometer: id check, calibration, integer compensation (BMP280 datasheet 3.11.3,
//! 32-bit temperature and 64-bit pressure). Wrapping arithmetic: garbage calibration bytes give a
//! garbage reading, never a panic.

use super::bus::{read_reg, read_regs, write_reg, I2cBus};
use crate::baro::Baro;
use crate::status::{Status, StatusCode};

/// I2C addresses (SDO low, high).
pub const ADDRESSES: [u8; 2] = [0x76, 0x77];
/// Chip id register.
pub const ID: u8 = 0xD0;
/// The id of a BMP280.
pub const ID_VALUE: u8 = 0x58;
/// Start of the 24 calibration bytes dig_T1..dig_P9.
pub const CALIB: u8 = 0x88;
/// ctrl_meas: osrs_t, osrs_p, mode.
pub const CTRL_MEAS: u8 = 0xF4;
/// config: t_sb, filter.
pub const CONFIG: u8 = 0xF5;
/// Start of press_msb..temp_xlsb.
pub const DATA: u8 = 0xF7;
/// ctrl_meas: temperature x2, pressure x16, normal mode (datasheet "indoor navigation").
#[allow(clippy::unusual_byte_groupings)] // osrs_t 010, osrs_p 101, mode 11
pub const CTRL_MEAS_VALUE: u8 = 0b010_101_11;
/// config: standby 0.5 ms, IIR filter 16.
#[allow(clippy::unusual_byte_groupings)] // t_sb 000, filter 100, spi3w 00
pub const CONFIG_VALUE: u8 = 0b000_100_00;

/// Trimming parameters dig_T1..dig_P9.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Calibration {
    /// dig_T1..dig_T3.
    pub t1: u16,
    #[allow(missing_docs)]
    pub t2: i16,
    #[allow(missing_docs)]
    pub t3: i16,
    /// dig_P1..dig_P9.
    pub p1: u16,
    #[allow(missing_docs)]
    pub p: [i16; 8],
}

impl Calibration {
    /// From the 24 bytes at 0x88 (little-endian).
    pub fn parse(b: &[u8; 24]) -> Self {
        let u = |i: usize| u16::from_le_bytes([b[2 * i], b[2 * i + 1]]);
        let s = |i: usize| u(i) as i16;
        Self {
            t1: u(0),
            t2: s(1),
            t3: s(2),
            p1: u(3),
            p: core::array::from_fn(|k| s(4 + k)),
        }
    }

    /// Temperature in 0.01 degC and t_fine from the 20-bit adc_T.
    pub fn temperature(&self, adc_t: i32) -> (i32, i32) {
        let t1 = self.t1 as i32;
        let var1 = ((adc_t >> 3).wrapping_sub(t1 << 1)).wrapping_mul(self.t2 as i32) >> 11;
        let d = (adc_t >> 4).wrapping_sub(t1);
        let var2 = ((d.wrapping_mul(d) >> 12).wrapping_mul(self.t3 as i32)) >> 14;
        let t_fine = var1.wrapping_add(var2);
        (t_fine.wrapping_mul(5).wrapping_add(128) >> 8, t_fine)
    }

    /// Pressure in Pa/256 (Q24.8) from the 20-bit adc_P and t_fine; 0 if undefined.
    pub fn pressure_q8(&self, adc_p: i32, t_fine: i32) -> u32 {
        let [p2, p3, p4, p5, p6, p7, p8, p9] = self.p.map(|v| v as i64);
        let mut var1 = t_fine as i64 - 128_000;
        let mut var2 = var1.wrapping_mul(var1).wrapping_mul(p6);
        var2 = var2.wrapping_add(var1.wrapping_mul(p5) << 17);
        var2 = var2.wrapping_add(p4 << 35);
        var1 = (var1.wrapping_mul(var1).wrapping_mul(p3) >> 8)
            .wrapping_add(var1.wrapping_mul(p2) << 12);
        var1 = ((1i64 << 47).wrapping_add(var1)).wrapping_mul(self.p1 as i64) >> 33;
        if var1 == 0 {
            return 0;
        }
        let mut p = 1_048_576 - adc_p as i64;
        p = match ((p << 31).wrapping_sub(var2))
            .wrapping_mul(3125)
            .checked_div(var1)
        {
            Some(v) => v,
            None => return 0,
        };
        let var1 = p9.wrapping_mul(p >> 13).wrapping_mul(p >> 13) >> 25;
        let var2 = p8.wrapping_mul(p) >> 19;
        ((p.wrapping_add(var1).wrapping_add(var2) >> 8).wrapping_add(p7 << 4)) as u32
    }

    /// A compensated reading from the 6 data bytes at 0xF7.
    pub fn compensate(&self, data: &[u8; 6]) -> Baro {
        let (adc_p, adc_t) = parse_adc(data);
        let (t, t_fine) = self.temperature(adc_t);
        Baro {
            pressure_q8: self.pressure_q8(adc_p, t_fine),
            temp_centi_c: t,
        }
    }
}

/// (adc_P, adc_T), 20 bits each, from press_msb..temp_xlsb.
pub fn parse_adc(d: &[u8; 6]) -> (i32, i32) {
    let w = |i: usize| ((d[i] as i32) << 12) | ((d[i + 1] as i32) << 4) | ((d[i + 2] as i32) >> 4);
    (w(0), w(3))
}

/// Finds the BMP280, reads its calibration and starts normal mode.
pub fn init<B: I2cBus>(bus: &mut B) -> Result<(u8, Calibration), Status> {
    for addr in ADDRESSES {
        let Ok(id) = read_reg(bus, addr, ID) else {
            continue;
        };
        if id != ID_VALUE {
            return Err(Status::new(StatusCode::BaroWrongId, id, addr, 0));
        }
        let err = |_| Status::new(StatusCode::I2cError, 0, addr, 0);
        let mut c = [0u8; 24];
        read_regs(bus, addr, CALIB, &mut c).map_err(err)?;
        write_reg(bus, addr, CONFIG, CONFIG_VALUE).map_err(err)?;
        write_reg(bus, addr, CTRL_MEAS, CTRL_MEAS_VALUE).map_err(err)?;
        return Ok((addr, Calibration::parse(&c)));
    }
    Err(Status::new(StatusCode::BaroNotFound, 0, ADDRESSES[0], 0))
}

/// adc_P / adc_T of a measurement that has not happened: the data registers' reset value
/// (0x80 0x00 0x00), also what a skipped measurement reads (datasheet 3.3.2 and 4.3.6-4.3.7).
pub const ADC_NONE: i32 = 0x80000;

/// Reads and compensates one measurement; `None` until the first one has completed (for ~40 ms
/// after `init` the registers still hold [`ADC_NONE`], which would compensate to a wrong
/// ~82 kPa).
pub fn read<B: I2cBus>(bus: &mut B, addr: u8, cal: &Calibration) -> Result<Option<Baro>, B::Error> {
    let mut d = [0u8; 6];
    read_regs(bus, addr, DATA, &mut d)?;
    let (adc_p, adc_t) = parse_adc(&d);
    Ok((adc_p != ADC_NONE && adc_t != ADC_NONE).then(|| cal.compensate(&d)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The datasheet's worked example (BMP280 datasheet 8.2 / 3.12).
    fn datasheet() -> Calibration {
        Calibration {
            t1: 27504,
            t2: 26435,
            t3: -1000,
            p1: 36477,
            p: [-10685, 3024, 2855, 140, -7, 15500, -14600, 6000],
        }
    }

    #[test]
    fn datasheet_example() {
        let c = datasheet();
        let (t, t_fine) = c.temperature(519_888);
        assert_eq!(t, 2508, "25.08 degC");
        assert_eq!(t_fine, 128_422);
        let p = c.pressure_q8(415_148, t_fine) as f64 / 256.0;
        assert!((p - 100_653.27).abs() < 0.5, "{p} Pa");
    }

    #[test]
    fn parses_calibration_and_adc_bytes() {
        let c = datasheet();
        let mut b = [0u8; 24];
        let words: [u16; 12] = [
            c.t1,
            c.t2 as u16,
            c.t3 as u16,
            c.p1,
            c.p[0] as u16,
            c.p[1] as u16,
            c.p[2] as u16,
            c.p[3] as u16,
            c.p[4] as u16,
            c.p[5] as u16,
            c.p[6] as u16,
            c.p[7] as u16,
        ];
        for (i, w) in words.iter().enumerate() {
            b[2 * i..2 * i + 2].copy_from_slice(&w.to_le_bytes());
        }
        assert_eq!(Calibration::parse(&b), c);
        // adc_P 415148 = 0x655AC, adc_T 519888 = 0x7EED0.
        assert_eq!(
            parse_adc(&[0x65, 0x5A, 0xC0, 0x7E, 0xED, 0x00]),
            (415_148, 519_888)
        );
        let baro = c.compensate(&[0x65, 0x5A, 0xC0, 0x7E, 0xED, 0x00]);
        assert_eq!(baro.temp_centi_c, 2508);
        assert_eq!(parse_adc(&[0x80, 0, 0, 0x80, 0, 0]), (ADC_NONE, ADC_NONE));
    }

    #[test]
    fn garbage_calibration_does_not_panic() {
        let mut x = 0x1234_5678u32;
        for _ in 0..2000 {
            let mut b = [0u8; 24];
            for v in b.iter_mut() {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                *v = x as u8;
            }
            let c = Calibration::parse(&b);
            let _ = c.compensate(&[
                x as u8,
                (x >> 8) as u8,
                (x >> 16) as u8,
                (x >> 24) as u8,
                0xFF,
                0x00,
            ]);
        }
    }
}
