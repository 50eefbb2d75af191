//! Counts <-> SI with the scale factors of a [`Config`]. Plain f64 arithmetic: works in no_std.
//!
//! Deviation from the thesis (6.5.2 keeps each chip's basis): the AK8963 axes are mapped into the
//! MPU-9250 accel/gyro axes here (x_m = y_ak, y_m = x_ak, z_m = -z_ak, MPU-9250 datasheet fig. of
//! axes), so an uncalibrated AHRS already sees one frame; the calibration still estimates the
//! remaining misalignment.

use crate::config::Config;
use crate::sample::{
    RawSample, FLAG_DT_SATURATED, FLAG_MAG_ABSENT, FLAG_MAG_FRESH, FLAG_MAG_OVERFLOW,
    FLAG_TEMP_ABSENT,
};

/// Standard gravity, m/s^2 (1 g of the accelerometer ranges).
pub const STANDARD_GRAVITY: f64 = 9.80665;
/// rad per degree.
pub const RAD_PER_DEG: f64 = core::f64::consts::PI / 180.0;
/// MPU-9250 temperature sensitivity, LSB/degC (register map 4.23).
pub const TEMP_LSB_PER_DEGC: f64 = 333.87;
/// MPU-9250 temperature at raw 0, degC.
pub const TEMP_OFFSET_DEGC: f64 = 21.0;
/// AK8963 measurement range, uT: beyond it ST2.HOFL is set.
pub const MAG_RANGE_UT: f64 = 4912.0;

/// One update in SI units, the shape of `imu_core::Sample`.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SiSample {
    /// Time since the previous update, s; `None` when the source has no timing (text lines).
    pub dt_s: Option<f64>,
    /// Specific force, m/s^2 (+9.81 up at rest), MPU-9250 axes.
    pub acc: [f64; 3],
    /// Angular rate, rad/s, MPU-9250 axes.
    pub gyr: [f64; 3],
    /// Magnetic field, uT, mapped into the MPU-9250 axes, ASA-adjusted; `None` if absent.
    pub mag: Option<[f64; 3]>,
    /// True if `mag` is a new magnetometer sample (false: repeat of the last one).
    pub mag_fresh: bool,
    /// True if the magnetometer overflowed (`mag` is then not a measurement).
    pub mag_overflow: bool,
    /// Die temperature, degC; `None` if the source has none.
    pub temp_c: Option<f64>,
}

/// Rounds to the nearest integer and clamps to [lo, hi]; NaN becomes 0. Returns (value, clamped).
fn quantize(x: f64, lo: i16, hi: i16) -> (i16, bool) {
    if x.is_nan() {
        return (0, true);
    }
    let r = if x >= 0.0 { x + 0.5 } else { x - 0.5 };
    if r >= hi as f64 + 1.0 {
        (hi, true)
    } else if r <= lo as f64 - 1.0 {
        (lo, true)
    } else {
        let v = r as i32; // truncation toward zero after the half offset = round half away from 0
        (
            (v.clamp(lo as i32, hi as i32)) as i16,
            v > hi as i32 || v < lo as i32,
        )
    }
}

impl Config {
    /// Accelerometer scale, m/s^2 per count.
    pub fn acc_scale(&self) -> f64 {
        STANDARD_GRAVITY / self.accel_range.lsb_per_g()
    }
    /// Gyroscope scale, rad/s per count.
    pub fn gyr_scale(&self) -> f64 {
        RAD_PER_DEG / self.gyro_range.lsb_per_dps()
    }
    /// Magnetometer scale of AK8963 axis `axis` (0..3), uT per count, ASA included.
    pub fn mag_scale(&self, axis: usize) -> f64 {
        self.mag_resolution.ut_per_lsb() * self.asa_factor(axis)
    }

    /// Counts to SI (MPU-9250 register map scales; AK8963 0.15/0.6 uT/LSB with ASA; temperature
    /// raw / 333.87 + 21 degC).
    pub fn to_si(&self, raw: &RawSample) -> SiSample {
        let a = self.acc_scale();
        let g = self.gyr_scale();
        let mag = if raw.mag_absent() {
            None
        } else {
            let ak = [
                raw.mag[0] as f64 * self.mag_scale(0),
                raw.mag[1] as f64 * self.mag_scale(1),
                raw.mag[2] as f64 * self.mag_scale(2),
            ];
            Some([ak[1], ak[0], -ak[2]])
        };
        // A stream's first update (`FLAG_DT_NOMINAL`) has no measured interval: its dt is the
        // nominal period of the rate in force, whatever the word holds.
        let dt_s = if raw.dt_nominal() && self.sample_rate_hz > 0 {
            1.0 / f64::from(self.sample_rate_hz)
        } else {
            raw.dt_us as f64 * 1e-6
        };
        SiSample {
            dt_s: Some(dt_s),
            acc: [
                raw.acc[0] as f64 * a,
                raw.acc[1] as f64 * a,
                raw.acc[2] as f64 * a,
            ],
            gyr: [
                raw.gyr[0] as f64 * g,
                raw.gyr[1] as f64 * g,
                raw.gyr[2] as f64 * g,
            ],
            mag,
            mag_fresh: raw.mag_fresh(),
            mag_overflow: raw.mag_overflow(),
            temp_c: if raw.flags & FLAG_TEMP_ABSENT != 0 {
                None
            } else {
                Some(raw.temp as f64 / TEMP_LSB_PER_DEGC + TEMP_OFFSET_DEGC)
            },
        }
    }

    /// SI to counts, rounding to nearest and saturating at each sensor's range (what the chips do).
    /// A field beyond 4912 uT or a saturated magnetometer count sets the overflow flag; a missing
    /// `mag` sets the absent flag; a missing `dt_s` gives 0 us; a missing `temp_c` sets the
    /// temperature-absent flag.
    pub fn from_si(&self, si: &SiSample) -> RawSample {
        let mut flags = 0u8;
        let dt_us = match si.dt_s {
            Some(dt) => {
                let us = dt * 1e6;
                if us.is_nan() || us <= 0.0 {
                    0
                } else if us + 0.5 >= 65535.0 {
                    if us + 0.5 >= 65536.0 {
                        flags |= FLAG_DT_SATURATED;
                    }
                    65535
                } else {
                    (us + 0.5) as u16
                }
            }
            None => 0,
        };
        let q = |x: f64| quantize(x, i16::MIN, i16::MAX).0;
        let a = self.acc_scale();
        let g = self.gyr_scale();
        let mut mag = [0i16; 3];
        match si.mag {
            Some(m) => {
                let ak = [m[1], m[0], -m[2]];
                let max = self.mag_resolution.max_count();
                let norm2 = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
                let mut over = si.mag_overflow || norm2 > MAG_RANGE_UT * MAG_RANGE_UT;
                for i in 0..3 {
                    let (v, sat) = quantize(ak[i] / self.mag_scale(i), -max, max);
                    mag[i] = v;
                    over |= sat;
                }
                if over {
                    flags |= FLAG_MAG_OVERFLOW;
                }
                if si.mag_fresh {
                    flags |= FLAG_MAG_FRESH;
                }
            }
            None => flags |= FLAG_MAG_ABSENT,
        }
        let temp = match si.temp_c {
            Some(t) => q((t - TEMP_OFFSET_DEGC) * TEMP_LSB_PER_DEGC),
            None => {
                flags |= FLAG_TEMP_ABSENT;
                0
            }
        };
        RawSample {
            dt_us,
            acc: [q(si.acc[0] / a), q(si.acc[1] / a), q(si.acc[2] / a)],
            gyr: [q(si.gyr[0] / g), q(si.gyr[1] / g), q(si.gyr[2] / g)],
            mag,
            temp,
            flags,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::{AccelRange, GyroRange, MagResolution};

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    #[test]
    fn register_map_figures() {
        let c = Config::default();
        let raw = RawSample {
            dt_us: 4350,
            acc: [16384, 0, -16384],
            gyr: [131, -131, 0],
            mag: [1000, 0, 0],
            temp: 3339,
            flags: FLAG_MAG_FRESH,
        };
        let s = c.to_si(&raw);
        assert!(close(s.acc[0], 9.80665, 1e-12));
        assert!(close(s.acc[2], -9.80665, 1e-12));
        assert!(close(s.gyr[0], 1.0f64.to_radians(), 1e-15));
        assert!(close(s.gyr[1], -(1.0f64.to_radians()), 1e-15));
        // AK8963 x (1000 counts * 0.15 uT) lands on MPU y.
        let m = s.mag.unwrap();
        assert!(close(m[1], 150.0, 1e-12) && m[0] == 0.0 && m[2] == 0.0);
        assert!(close(s.temp_c.unwrap(), 3339.0 / 333.87 + 21.0, 1e-12));
        assert!(close(s.dt_s.unwrap(), 0.00435, 1e-15));
        // The first update of a stream: the nominal period of the config's rate, not the word.
        let first = RawSample {
            flags: crate::sample::FLAG_DT_NOMINAL,
            ..raw
        };
        assert_eq!(c.to_si(&first).dt_s, Some(1.0 / 333.0));
        let no_rate = Config {
            sample_rate_hz: 0,
            ..c
        };
        assert_eq!(
            no_rate.to_si(&first).dt_s,
            Some(0.00435),
            "no rate: the word as sent"
        );
        assert!(s.mag_fresh && !s.mag_overflow);

        let c16 = Config {
            accel_range: AccelRange::G16,
            gyro_range: GyroRange::Dps2000,
            mag_resolution: MagResolution::Bits14,
            asa: [176, 128, 128],
            ..c
        };
        let s = c16.to_si(&RawSample {
            acc: [2048, 0, 0],
            gyr: [0, 0, 131],
            mag: [10, 0, 0],
            ..raw
        });
        assert!(close(s.acc[0], 9.80665, 1e-12));
        assert!(close(s.gyr[2], 8.0f64.to_radians(), 1e-12));
        // ASA 176: factor (176-128)*0.5/128+1 = 1.1875; 10 counts * 0.6 uT * 1.1875.
        assert!(close(s.mag.unwrap()[1], 7.125, 1e-12));
    }

    #[test]
    fn si_round_trip_is_within_half_a_count_and_saturates() {
        let c = Config {
            asa: [150, 110, 128],
            ..Config::default()
        };
        for k in -40..=40 {
            let x = k as f64 * 0.37;
            let si = SiSample {
                dt_s: Some(0.004 + k as f64 * 1e-5),
                acc: [x, -x, 9.8],
                gyr: [x * 0.1, 0.2, -x * 0.05],
                mag: Some([x * 10.0, 20.0, -45.0]),
                mag_fresh: k % 2 == 0,
                mag_overflow: false,
                temp_c: Some(25.0 + x),
            };
            let raw = c.from_si(&si);
            let back = c.to_si(&raw);
            for i in 0..3 {
                if si.acc[i].abs() < 19.6 {
                    assert!(close(back.acc[i], si.acc[i], c.acc_scale() / 2.0 + 1e-12));
                }
                assert!(close(back.gyr[i], si.gyr[i], c.gyr_scale() / 2.0 + 1e-12));
                assert!(close(
                    back.mag.unwrap()[i],
                    si.mag.unwrap()[i],
                    0.15 * 1.1 / 2.0 + 1e-12
                ));
            }
            assert_eq!(back.mag_fresh, si.mag_fresh);
            assert!(close(
                back.temp_c.unwrap(),
                si.temp_c.unwrap(),
                0.5 / 333.87 + 1e-12
            ));
            assert!(close(back.dt_s.unwrap(), si.dt_s.unwrap(), 0.5e-6 + 1e-15));
        }
        let sat = c.from_si(&SiSample {
            dt_s: Some(1.0),
            acc: [100.0, -100.0, f64::NAN],
            gyr: [1e9, -1e9, 0.0],
            mag: Some([6000.0, 0.0, 0.0]),
            mag_fresh: true,
            mag_overflow: false,
            temp_c: None,
        });
        assert_eq!(sat.acc, [i16::MAX, i16::MIN, 0]);
        assert_eq!(sat.gyr, [i16::MAX, i16::MIN, 0]);
        assert_eq!(sat.dt_us, 65535);
        assert_ne!(sat.flags & FLAG_DT_SATURATED, 0);
        assert_ne!(sat.flags & FLAG_MAG_OVERFLOW, 0);
        assert_eq!(sat.mag[1], 32760);
        assert_eq!(sat.temp, 0);
        assert_ne!(sat.flags & FLAG_TEMP_ABSENT, 0);
        assert_eq!(c.to_si(&sat).temp_c, None);
        let absent = c.from_si(&SiSample {
            mag: None,
            ..SiSample::default()
        });
        assert!(absent.mag_absent());
        assert_eq!(c.to_si(&absent).mag, None);
    }
}
