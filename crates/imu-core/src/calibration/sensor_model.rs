//! A calibration: the sensor error model of ch. 4 (a matrix and a bias, with units) plus how it was obtained.
//! Kept apart from the solvers that estimate it (mag_calibration, gyro_calibration, accel_calibration).

use crate::io::recording::{Recording, RecordingError};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use thiserror::Error;

/// Which sensor a calibration belongs to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SensorKind {
    Accelerometer,
    Gyrometer,
    Magnetometer,
}

impl SensorKind {
    /// The SI unit of the sensor's measured and true values.
    pub fn unit(self) -> &'static str {
        match self {
            SensorKind::Accelerometer => "m/s^2",
            SensorKind::Gyrometer => "rad/s",
            SensorKind::Magnetometer => "uT",
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            SensorKind::Accelerometer => "accelerometer",
            SensorKind::Gyrometer => "gyrometer",
            SensorKind::Magnetometer => "magnetometer",
        }
    }
}

/// Which algorithm estimates a calibration: the thesis's as written, or imu-lab's improved one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    Thesis,
    #[default]
    Improved,
}

impl Method {
    pub fn as_str(self) -> &'static str {
        match self {
            Method::Thesis => "thesis",
            Method::Improved => "improved",
        }
    }
}

impl std::str::FromStr for Method {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "thesis" => Ok(Method::Thesis),
            "improved" => Ok(Method::Improved),
            other => Err(format!(
                "unknown method '{other}': use 'thesis' or 'improved'"
            )),
        }
    }
}

/// Why a calibration could not be computed, said so the user knows what to do.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum CalibrationError {
    #[error("found {found} distinct still poses but the {formulation} calibration needs at least {needed}: hold the board still in {} more orientations", needed.saturating_sub(*found))]
    TooFewPoses {
        found: usize,
        needed: usize,
        formulation: &'static str,
    },
    #[error("this calibration needs {0} data: record with that sensor connected")]
    NeedSensor(&'static str),
    #[error("the data cannot determine the calibration: {0}")]
    Degenerate(String),
    #[error("the data contains values that are not finite numbers ({0}): remove or repair those samples")]
    NotFinite(String),
    #[error("the calibration was cancelled")]
    Cancelled,
    #[error("the solver did not converge after {passes} passes: record more varied motion and try again")]
    DidNotConverge { passes: usize },
    #[error("the calibration model is invalid: {0}")]
    InvalidModel(String),
    #[error(transparent)]
    Recording(#[from] RecordingError),
}

impl From<crate::math::pso::PsoError> for CalibrationError {
    fn from(e: crate::math::pso::PsoError) -> Self {
        match e {
            crate::math::pso::PsoError::Degenerate(s) => CalibrationError::Degenerate(s),
            crate::math::pso::PsoError::Cancelled => CalibrationError::Cancelled,
        }
    }
}

/// The error model of a sensor: measured = T . true + bias (Eq. 4.13 for the accelerometer, where `true` is the
/// specific force a - g; Eq. 4.20 for the gyrometer; Eq. 4.26 for the magnetometer). Both in the sensor's SI unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorModel {
    /// T: scale factors on the diagonal, cross-coupling off it (Eq. 4.14, 4.21, 4.27). Dimensionless.
    pub t: Matrix3<f64>,
    /// bias, in the sensor's unit (m/s^2, rad/s or uT).
    pub bias: Vector3<f64>,
}

impl Default for SensorModel {
    fn default() -> Self {
        SensorModel::identity()
    }
}

impl SensorModel {
    /// A perfect sensor: T = I, bias = 0.
    pub fn identity() -> Self {
        SensorModel {
            t: Matrix3::identity(),
            bias: Vector3::zeros(),
        }
    }

    /// A model from T and bias, checked: finite and T invertible (well conditioned enough to apply).
    pub fn try_new(t: Matrix3<f64>, bias: Vector3<f64>) -> Result<Self, CalibrationError> {
        let m = SensorModel { t, bias };
        m.check()?;
        Ok(m)
    }

    /// Checks the model is usable: finite entries, T invertible.
    pub fn check(&self) -> Result<(), CalibrationError> {
        if !self.t.iter().chain(self.bias.iter()).all(|v| v.is_finite()) {
            return Err(CalibrationError::InvalidModel(
                "T or bias has a value that is not a finite number".into(),
            ));
        }
        let det = self.t.determinant();
        let scale = self.t.norm().powi(3).max(f64::MIN_POSITIVE);
        if det.abs() <= 1e-9 * scale {
            return Err(CalibrationError::InvalidModel(format!(
                "T is singular (det = {det:e}) and cannot be inverted"
            )));
        }
        Ok(())
    }

    /// Applies the model: measured = T . true + bias.
    pub fn measure(&self, true_value: &Vector3<f64>) -> Vector3<f64> {
        self.t * true_value + self.bias
    }

    /// Inverts the model: true = T^-1 (measured - bias). A singular T (rejected by `try_new`) gives the input back.
    pub fn correct(&self, measured: &Vector3<f64>) -> Vector3<f64> {
        match self.t.try_inverse() {
            Some(k) => k * (measured - self.bias),
            None => *measured,
        }
    }

    /// The inverse model as a matrix K = T^-1 and the bias, for applying to many samples.
    pub fn inverse(&self) -> Option<(Matrix3<f64>, Vector3<f64>)> {
        self.t.try_inverse().map(|k| (k, self.bias))
    }

    /// Corrects a whole column of measured vectors.
    pub fn correct_all(&self, measured: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        match self.inverse() {
            Some((k, b)) => measured.iter().map(|m| k * (m - b)).collect(),
            None => measured.to_vec(),
        }
    }
}

/// How a calibration was obtained.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CalibrationMeta {
    /// e.g. "improved: adjusted least-squares ellipsoid + Gauss-Newton" or "thesis: EKF (5.15-5.17)".
    pub method: String,
    /// Number of samples the solver used.
    pub samples: usize,
    /// Passes over the data (EKF) or iterations (LM, PSO).
    pub passes: usize,
    /// Quality metrics by name (e.g. "spread_pct", "gaps_pct", "residual_rms_mps2").
    pub quality: BTreeMap<String, f64>,
    /// ISO 8601 date-time, or empty when unknown.
    pub date: String,
    /// Free text.
    pub notes: String,
}

/// How late a sensor's samples are behind the gyrometer's (thesis 6.6, ch. 7; estimated by `sensor_delay`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SensorDelay {
    /// Lag behind the gyrometer, s: the sample stamped t holds the value of t - lag_s.
    pub lag_s: f64,
    /// One standard deviation of the lag, s (0 when unknown).
    pub std_s: f64,
}

impl From<crate::calibration::sensor_delay::DelayEstimate> for SensorDelay {
    fn from(d: crate::calibration::sensor_delay::DelayEstimate) -> Self {
        SensorDelay {
            lag_s: d.lag_s,
            std_s: d.std_s,
        }
    }
}

/// One sensor's calibration: its model plus how it was obtained.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SensorCalibration {
    pub kind: SensorKind,
    pub model: SensorModel,
    pub meta: CalibrationMeta,
    /// The lag behind the gyrometer (magnetometer and accelerometer only), when estimated.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub delay: Option<SensorDelay>,
    /// The unit of the measured values when it is not the sensor's SI unit (e.g. "raw counts (unit unknown)":
    /// solved on an imucal session's raw counts): then T is in that unit per SI unit and the bias in that unit;
    /// the corrected values are SI. `None`: measured in SI, T dimensionless.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub measured_unit: Option<String>,
}

impl SensorCalibration {
    pub fn new(kind: SensorKind, model: SensorModel, meta: CalibrationMeta) -> Self {
        SensorCalibration {
            kind,
            model,
            meta,
            delay: None,
            measured_unit: None,
        }
    }

    /// Corrects a whole column sampled at `t_s`: the lag removed first (the value at t + lag_s, interpolated),
    /// then the model inverted.
    pub fn correct_stream(&self, t_s: &[f64], measured: &[Vector3<f64>]) -> Vec<Vector3<f64>> {
        match self.delay {
            Some(d) if d.lag_s != 0.0 && d.lag_s.is_finite() => {
                self.model
                    .correct_all(&crate::calibration::sensor_delay::remove_lag(
                        t_s, measured, d.lag_s,
                    ))
            }
            _ => self.model.correct_all(measured),
        }
    }
}

/// The calibrations of one board, as shared in a calibration file.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct CalibrationSet {
    pub name: String,
    pub board: String,
    pub accelerometer: Option<SensorCalibration>,
    pub gyrometer: Option<SensorCalibration>,
    pub magnetometer: Option<SensorCalibration>,
    /// Whether the three sensors agree on one body frame (`frame_consistency`), when it was checked.
    #[serde(default)]
    pub frame_check: Option<crate::calibration::frame_consistency::FrameCheck>,
}

impl CalibrationSet {
    /// The recording with each present sensor corrected by its calibration (sensors without one are unchanged),
    /// the lag of a delayed stream removed (`SensorCalibration::correct_stream`).
    pub fn apply(&self, rec: &Recording) -> Recording {
        let mut out = rec.clone();
        let t_s = &rec.t_s;
        let fix = |col: &mut Option<Vec<Vector3<f64>>>, cal: &Option<SensorCalibration>| {
            if let (Some(c), Some(cal)) = (col.as_mut(), cal) {
                *c = cal.correct_stream(t_s, c);
            }
        };
        fix(&mut out.acc, &self.accelerometer);
        fix(&mut out.gyr, &self.gyrometer);
        fix(&mut out.mag, &self.magnetometer);
        out
    }

    /// The calibration for one sensor, if present.
    pub fn get(&self, kind: SensorKind) -> Option<&SensorCalibration> {
        match kind {
            SensorKind::Accelerometer => self.accelerometer.as_ref(),
            SensorKind::Gyrometer => self.gyrometer.as_ref(),
            SensorKind::Magnetometer => self.magnetometer.as_ref(),
        }
    }

    /// Sets the calibration of its sensor.
    pub fn set(&mut self, cal: SensorCalibration) {
        match cal.kind {
            SensorKind::Accelerometer => self.accelerometer = Some(cal),
            SensorKind::Gyrometer => self.gyrometer = Some(cal),
            SensorKind::Magnetometer => self.magnetometer = Some(cal),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn correct_inverts_measure() {
        let t = Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123);
        let m = SensorModel::try_new(t, Vector3::new(-21.5, 11.0, -50.3)).unwrap();
        let v = Vector3::new(30.0, -12.0, 40.0);
        let back = m.correct(&m.measure(&v));
        assert!((back - v).norm() < 1e-12);
    }

    #[test]
    fn singular_and_nan_models_are_rejected() {
        let e = SensorModel::try_new(Matrix3::zeros(), Vector3::zeros()).unwrap_err();
        assert!(e.to_string().contains("singular"));
        let e = SensorModel::try_new(Matrix3::identity(), Vector3::new(f64::NAN, 0.0, 0.0))
            .unwrap_err();
        assert!(e.to_string().contains("finite"));
    }

    #[test]
    fn apply_removes_a_stored_lag() {
        // A magnetometer 12.5 ms (2.5 samples) late at 200 Hz, with a known model and delay.
        let t_s: Vec<f64> = (0..400).map(|k| k as f64 / 200.0).collect();
        let field = |t: f64| Vector3::new(30.0 * (2.0 * t).sin(), 20.0 * (3.0 * t).cos(), -40.0);
        let model =
            SensorModel::try_new(Matrix3::identity() * 1.1, Vector3::new(5.0, 0.0, 0.0)).unwrap();
        let rec = Recording {
            t_s: t_s.clone(),
            mag: Some(
                t_s.iter()
                    .map(|&t| model.measure(&field(t - 0.0125)))
                    .collect(),
            ),
            ..Default::default()
        };
        let mut cal =
            SensorCalibration::new(SensorKind::Magnetometer, model, CalibrationMeta::default());
        let err = |set: &CalibrationSet| {
            let out = set.apply(&rec);
            out.mag.unwrap()[10..390]
                .iter()
                .zip(&t_s[10..390])
                .map(|(m, &t)| (m - field(t)).norm())
                .fold(0.0, f64::max)
        };
        let mut set = CalibrationSet::default();
        set.set(cal.clone());
        let without = err(&set);
        cal.delay = Some(SensorDelay {
            lag_s: 0.0125,
            std_s: 0.0,
        });
        set.set(cal);
        let with = err(&set);
        // Linear interpolation of a 3 rad/s, 20 uT signal over half a sample: under 0.003 uT.
        assert!(
            with < 3e-3 && without > 0.5,
            "with {with}, without {without}"
        );
    }

    #[test]
    fn too_few_poses_says_how_many_more() {
        let e = CalibrationError::TooFewPoses {
            found: 5,
            needed: 9,
            formulation: "norm-only",
        };
        assert!(
            e.to_string()
                .contains("hold the board still in 4 more orientations"),
            "{e}"
        );
    }
}
