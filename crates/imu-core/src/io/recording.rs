//! A recording: time-stamped samples of the three sensors, in SI units, stored column by column.
//!
//! Units: `t_s` in s, accelerometer in m/s^2 (the measured specific force a_m of Eq. 4.13, which reads
//! about +9.81 on the axis pointing up at rest), gyrometer in rad/s, magnetometer in uT, temperature in degC.
//! A sensor that is absent has `None` for its whole column.

use nalgebra::Vector3;
use thiserror::Error;

/// One time step, as it arrives from a board or a file.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Sample {
    /// Time since the start of the recording, s.
    pub t_s: f64,
    /// Accelerometer a_m, m/s^2.
    pub acc: Option<Vector3<f64>>,
    /// Gyrometer w_m, rad/s.
    pub gyr: Option<Vector3<f64>>,
    /// Magnetometer m_m, uT.
    pub mag: Option<Vector3<f64>>,
    /// Temperature, degC.
    pub temp_c: Option<f64>,
}

impl Sample {
    /// An accelerometer + gyrometer sample at `t_s` (s): specific force `acc` (m/s^2), rate `gyr` (rad/s).
    pub fn inertial(t_s: f64, acc: Vector3<f64>, gyr: Vector3<f64>) -> Self {
        Sample {
            t_s,
            acc: Some(acc),
            gyr: Some(gyr),
            mag: None,
            temp_c: None,
        }
    }
}

/// What is wrong with a recording, said so a user knows what to do.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RecordingError {
    #[error("the recording is empty: record or import some samples first")]
    Empty,
    #[error("sample {index} has {field} but earlier samples do not (or the reverse): every sample must carry the same sensors")]
    InconsistentColumns { index: usize, field: &'static str },
    #[error("sample {index}: {field} is not a finite number; remove or repair that row")]
    NotFinite { index: usize, field: &'static str },
    #[error("sample {index}: time {t_s} s does not increase after the previous sample; timestamps must be strictly increasing")]
    TimeNotIncreasing { index: usize, t_s: f64 },
    #[error("the recording has no {0} data: this step needs a recording with that sensor")]
    MissingSensor(&'static str),
}

/// Samples column by column; all present columns have the same length as `t_s`.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Recording {
    /// s, strictly increasing.
    pub t_s: Vec<f64>,
    /// m/s^2.
    pub acc: Option<Vec<Vector3<f64>>>,
    /// rad/s.
    pub gyr: Option<Vec<Vector3<f64>>>,
    /// uT.
    pub mag: Option<Vec<Vector3<f64>>>,
    /// degC.
    pub temp_c: Option<Vec<f64>>,
}

impl Recording {
    /// An empty recording that will carry the given sensors.
    pub fn with_columns(acc: bool, gyr: bool, mag: bool, temp: bool) -> Self {
        Recording {
            t_s: Vec::new(),
            acc: acc.then(Vec::new),
            gyr: gyr.then(Vec::new),
            mag: mag.then(Vec::new),
            temp_c: temp.then(Vec::new),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// Appends one sample. The first sample of an empty recording with no columns fixes the columns;
    /// afterwards a sample must carry exactly the recording's sensors.
    pub fn push(&mut self, s: Sample) -> Result<(), RecordingError> {
        let index = self.len();
        if index == 0
            && self.acc.is_none()
            && self.gyr.is_none()
            && self.mag.is_none()
            && self.temp_c.is_none()
        {
            *self = Recording::with_columns(
                s.acc.is_some(),
                s.gyr.is_some(),
                s.mag.is_some(),
                s.temp_c.is_some(),
            );
        }
        fn check<T>(
            col: &Option<Vec<T>>,
            v: &Option<T>,
            index: usize,
            field: &'static str,
        ) -> Result<(), RecordingError> {
            if col.is_some() != v.is_some() {
                return Err(RecordingError::InconsistentColumns { index, field });
            }
            Ok(())
        }
        check(&self.acc, &s.acc, index, "acc")?;
        check(&self.gyr, &s.gyr, index, "gyr")?;
        check(&self.mag, &s.mag, index, "mag")?;
        check(&self.temp_c, &s.temp_c, index, "temp_c")?;
        if !s.t_s.is_finite() {
            return Err(RecordingError::NotFinite {
                index,
                field: "t_s",
            });
        }
        if let Some(&last) = self.t_s.last() {
            if s.t_s <= last {
                return Err(RecordingError::TimeNotIncreasing { index, t_s: s.t_s });
            }
        }
        for (v, field) in [(&s.acc, "acc"), (&s.gyr, "gyr"), (&s.mag, "mag")] {
            if let Some(v) = v {
                if !v.iter().all(|x| x.is_finite()) {
                    return Err(RecordingError::NotFinite { index, field });
                }
            }
        }
        if let Some(t) = s.temp_c {
            if !t.is_finite() {
                return Err(RecordingError::NotFinite {
                    index,
                    field: "temp_c",
                });
            }
        }
        self.t_s.push(s.t_s);
        if let (Some(c), Some(v)) = (self.acc.as_mut(), s.acc) {
            c.push(v);
        }
        if let (Some(c), Some(v)) = (self.gyr.as_mut(), s.gyr) {
            c.push(v);
        }
        if let (Some(c), Some(v)) = (self.mag.as_mut(), s.mag) {
            c.push(v);
        }
        if let (Some(c), Some(v)) = (self.temp_c.as_mut(), s.temp_c) {
            c.push(v);
        }
        Ok(())
    }

    /// The sample at `i`, or `None` past the end.
    pub fn sample(&self, i: usize) -> Option<Sample> {
        Some(Sample {
            t_s: *self.t_s.get(i)?,
            acc: self.acc.as_ref().map(|c| c[i]),
            gyr: self.gyr.as_ref().map(|c| c[i]),
            mag: self.mag.as_ref().map(|c| c[i]),
            temp_c: self.temp_c.as_ref().map(|c| c[i]),
        })
    }

    /// Checks the invariants: not empty, equal column lengths, finite values, increasing time.
    pub fn validate(&self) -> Result<(), RecordingError> {
        if self.is_empty() {
            return Err(RecordingError::Empty);
        }
        let n = self.len();
        let lens = [
            ("acc", self.acc.as_ref().map(Vec::len)),
            ("gyr", self.gyr.as_ref().map(Vec::len)),
            ("mag", self.mag.as_ref().map(Vec::len)),
            ("temp_c", self.temp_c.as_ref().map(Vec::len)),
        ];
        for (field, len) in lens {
            if let Some(len) = len {
                if len != n {
                    return Err(RecordingError::InconsistentColumns {
                        index: len.min(n),
                        field,
                    });
                }
            }
        }
        let mut check = Recording::with_columns(
            self.acc.is_some(),
            self.gyr.is_some(),
            self.mag.is_some(),
            self.temp_c.is_some(),
        );
        for i in 0..n {
            // push() carries every per-sample check; reuse it rather than repeat it.
            check.push(self.sample(i).expect("i < n"))?;
        }
        Ok(())
    }

    /// Median sample interval, s (robust to the varying dt the thesis saw in 6.5). `None` below 2 samples.
    pub fn median_dt_s(&self) -> Option<f64> {
        if self.len() < 2 {
            return None;
        }
        let mut d: Vec<f64> = self.t_s.windows(2).map(|w| w[1] - w[0]).collect();
        d.sort_by(|a, b| a.total_cmp(b));
        Some(d[d.len() / 2])
    }

    /// Median sample rate, Hz.
    pub fn sample_rate_hz(&self) -> Option<f64> {
        self.median_dt_s().map(|dt| 1.0 / dt)
    }

    /// The samples in `range`, as a new recording with the same columns.
    pub fn slice(&self, range: std::ops::Range<usize>) -> Recording {
        let r = range.start.min(self.len())..range.end.min(self.len());
        Recording {
            t_s: self.t_s[r.clone()].to_vec(),
            acc: self.acc.as_ref().map(|c| c[r.clone()].to_vec()),
            gyr: self.gyr.as_ref().map(|c| c[r.clone()].to_vec()),
            mag: self.mag.as_ref().map(|c| c[r.clone()].to_vec()),
            temp_c: self.temp_c.as_ref().map(|c| c[r.clone()].to_vec()),
        }
    }

    /// The accelerometer column or a typed error naming it.
    pub fn acc(&self) -> Result<&[Vector3<f64>], RecordingError> {
        self.acc
            .as_deref()
            .ok_or(RecordingError::MissingSensor("accelerometer"))
    }

    /// The gyrometer column or a typed error naming it.
    pub fn gyr(&self) -> Result<&[Vector3<f64>], RecordingError> {
        self.gyr
            .as_deref()
            .ok_or(RecordingError::MissingSensor("gyrometer"))
    }

    /// The magnetometer column or a typed error naming it.
    pub fn mag(&self) -> Result<&[Vector3<f64>], RecordingError> {
        self.mag
            .as_deref()
            .ok_or(RecordingError::MissingSensor("magnetometer"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn s(t: f64) -> Sample {
        Sample {
            t_s: t,
            acc: Some(Vector3::new(0.0, 0.0, 9.81)),
            ..Default::default()
        }
    }

    #[test]
    fn push_fixes_columns_and_rejects_mismatch() {
        let mut r = Recording::default();
        r.push(s(0.0)).unwrap();
        r.push(s(0.01)).unwrap();
        assert_eq!(r.len(), 2);
        assert!(r.gyr.is_none());
        let bad = Sample {
            gyr: Some(Vector3::zeros()),
            ..s(0.02)
        };
        assert_eq!(
            r.push(bad),
            Err(RecordingError::InconsistentColumns {
                index: 2,
                field: "gyr"
            })
        );
        assert_eq!(r.len(), 2, "a rejected sample changes nothing");
    }

    #[test]
    fn rejects_nan_and_backwards_time() {
        let mut r = Recording::default();
        r.push(s(1.0)).unwrap();
        assert!(matches!(
            r.push(s(0.5)),
            Err(RecordingError::TimeNotIncreasing { .. })
        ));
        let nan = Sample {
            acc: Some(Vector3::new(f64::NAN, 0.0, 0.0)),
            ..s(2.0)
        };
        assert_eq!(
            r.push(nan),
            Err(RecordingError::NotFinite {
                index: 1,
                field: "acc"
            })
        );
        assert_eq!(Recording::default().validate(), Err(RecordingError::Empty));
    }

    #[test]
    fn median_rate() {
        let mut r = Recording::default();
        for i in 0..11 {
            r.push(s(i as f64 * 0.005)).unwrap();
        }
        assert!((r.sample_rate_hz().unwrap() - 200.0).abs() < 1e-6);
        assert_eq!(r.slice(2..5).len(), 3);
        r.validate().unwrap();
    }
}
