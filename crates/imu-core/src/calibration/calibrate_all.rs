//! Calibrate all three sensors in the thesis's order (fig. 5.1): the magnetometer first, then the gyrometer
//! using the calibrated magnetometer (5.1.3), then the accelerometer using the calibrated gyrometer (6.3.3).
//!
//! Frames: a magnetometer calibration from field norms fixes its own gauge (a symmetric K), so its calibrated
//! frame is the body frame turned by a small rotation; the gyrometer calibrated against it, and the accelerometer
//! calibrated gyro-aided after it, land in that same frame, so the three calibrated sensors agree with each other.
//!
//! A sensor the recording lacks is skipped; a step that fails is reported and the later steps go on with what is
//! available (the gyrometer falls back to the gravity variant, then to the bias alone, when there is no
//! magnetometer calibration).

use crate::calibration::accel_calibration::{calibrate_accelerometer, AccelOptions};
use crate::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions, GyroVariant};
use crate::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
use crate::calibration::{CalibrationError, CalibrationSet, Method, SensorCalibration, SensorKind};
use crate::io::recording::{Recording, RecordingError};
use crate::progress::Progress;

/// Settings of each step.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AllOptions {
    pub mag: MagOptions,
    pub gyro: GyroOptions,
    pub accel: AccelOptions,
}

impl AllOptions {
    /// The same method for all three steps.
    pub fn with_method(method: Method) -> Self {
        let mut o = AllOptions::default();
        o.mag.method = method;
        o.gyro.method = method;
        o.accel.method = method;
        o
    }
}

/// What one step did.
#[derive(Debug, Clone, PartialEq)]
pub struct StepReport {
    pub kind: SensorKind,
    /// The calibration, or why there is none (`NeedSensor` when the recording lacks the sensor).
    pub outcome: Result<SensorCalibration, CalibrationError>,
}

/// The calibrations found and the report of each step, in the order run.
#[derive(Debug, Clone, PartialEq)]
pub struct AllResult {
    pub set: CalibrationSet,
    pub steps: Vec<StepReport>,
}

/// Maps a step's progress 0..1 into `lo..hi` of the whole job.
struct Scaled<'a> {
    inner: &'a mut dyn Progress,
    lo: f64,
    hi: f64,
}

impl Progress for Scaled<'_> {
    fn report(&mut self, fraction: f64, stage: &str) -> bool {
        self.inner.report(
            self.lo + (self.hi - self.lo) * fraction.clamp(0.0, 1.0),
            stage,
        )
    }
}

/// Runs the three calibrations in the thesis's order. `prior` calibrations (e.g. from a file) are used where
/// the recording cannot give one (a recording without magnetometer data can still use a prior magnetometer
/// calibration for the gyrometer step). Fails only when no step succeeds (with the first step's error), or
/// when cancelled.
pub fn calibrate_all(
    rec: &Recording,
    prior: Option<&CalibrationSet>,
    opts: &AllOptions,
    progress: &mut dyn Progress,
) -> Result<AllResult, CalibrationError> {
    if rec.is_empty() {
        return Err(RecordingError::Empty.into());
    }
    let mut set = prior.cloned().unwrap_or_default();
    let mut steps = Vec::new();

    // 1. Magnetometer.
    let mag = match rec.mag.as_deref() {
        Some(m) => calibrate_magnetometer(
            m,
            &opts.mag,
            &mut Scaled {
                inner: progress,
                lo: 0.0,
                hi: 0.4,
            },
        )
        .map(|r| r.calibration),
        None => Err(CalibrationError::NeedSensor("magnetometer")),
    };
    if mag == Err(CalibrationError::Cancelled) {
        return Err(CalibrationError::Cancelled);
    }
    if let Ok(c) = &mag {
        set.set(c.clone());
    }
    steps.push(StepReport {
        kind: SensorKind::Magnetometer,
        outcome: mag,
    });

    // 2. Gyrometer, with the magnetometer calibration when there is one.
    let gyro = if rec.gyr.is_none() {
        Err(CalibrationError::NeedSensor("gyrometer"))
    } else {
        let mag_cal = set.magnetometer.clone();
        let acc_cal = set.accelerometer.clone();
        let mut gopts = opts.gyro.clone();
        let variants: Vec<GyroVariant> = if gopts.method == Method::Thesis {
            vec![gopts.variant]
        } else if mag_cal.is_some() && rec.mag.is_some() {
            vec![gopts.variant, GyroVariant::Gravity, GyroVariant::StaticBias]
        } else {
            vec![GyroVariant::Gravity, GyroVariant::StaticBias]
        };
        let mut out = Err(CalibrationError::NeedSensor("magnetometer"));
        for v in variants {
            gopts.variant = v;
            out = calibrate_gyrometer(
                rec,
                mag_cal.as_ref(),
                acc_cal.as_ref(),
                &gopts,
                &mut Scaled {
                    inner: progress,
                    lo: 0.4,
                    hi: 0.7,
                },
            )
            .map(|r| r.calibration);
            if matches!(out, Ok(_) | Err(CalibrationError::Cancelled)) {
                break;
            }
        }
        out
    };
    if gyro == Err(CalibrationError::Cancelled) {
        return Err(CalibrationError::Cancelled);
    }
    if let Ok(c) = &gyro {
        set.set(c.clone());
    }
    steps.push(StepReport {
        kind: SensorKind::Gyrometer,
        outcome: gyro,
    });

    // 3. Accelerometer, with the gyrometer calibration (gyro-aided when the poses are linked).
    let acc = if rec.acc.is_none() {
        Err(CalibrationError::NeedSensor("accelerometer"))
    } else {
        calibrate_accelerometer(
            rec,
            set.gyrometer.as_ref(),
            &opts.accel,
            &mut Scaled {
                inner: progress,
                lo: 0.7,
                hi: 1.0,
            },
        )
        .map(|r| r.calibration)
    };
    if acc == Err(CalibrationError::Cancelled) {
        return Err(CalibrationError::Cancelled);
    }
    if let Ok(c) = &acc {
        set.set(c.clone());
    }
    steps.push(StepReport {
        kind: SensorKind::Accelerometer,
        outcome: acc,
    });

    if steps.iter().all(|s| s.outcome.is_err()) {
        let first = steps
            .iter()
            .find_map(|s| match &s.outcome {
                Err(CalibrationError::NeedSensor(_)) | Ok(_) => None,
                Err(e) => Some(e.clone()),
            })
            .or_else(|| steps[0].outcome.clone().err())
            .unwrap_or(CalibrationError::NeedSensor("sensor"));
        return Err(first);
    }
    Ok(AllResult { set, steps })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use crate::simulation::{simulate, Noise, Scenario, SimConfig};

    /// The thesis's chain on its 6.3.2 rotations: the estimated magnetometer calibration feeds the gyrometer.
    #[test]
    fn chains_mag_then_gyro_and_reports_the_missing_poses() {
        let mut cfg = SimConfig::preset(Scenario::Thesis632, 7);
        cfg.noise = Noise::Datasheet;
        let sim = simulate(&cfg).unwrap();
        let mut seen = Vec::new();
        let mut p = |f: f64, _: &str| {
            seen.push(f);
            true
        };
        let r = calibrate_all(&sim.recording, None, &AllOptions::default(), &mut p).unwrap();
        assert_eq!(r.steps.len(), 3);
        assert_eq!(r.steps[0].kind, SensorKind::Magnetometer);
        let g = r.set.gyrometer.as_ref().expect("gyrometer calibrated");
        // The magnetometer's calibration fixes its gauge (symmetric K), so its calibrated frame is the true body
        // frame turned by Q = T_c,est^-1 T_c; the gyrometer is calibrated into that frame: T_g,est Q = T_g.
        let m = r
            .set
            .magnetometer
            .as_ref()
            .expect("magnetometer calibrated");
        let q = m.model.t.try_inverse().unwrap() * sim.truth.distortions.mag.t;
        assert!(
            (q.transpose() * q - nalgebra::Matrix3::identity())
                .abs()
                .max()
                < 0.01
        );
        let t_err = (g.model.t * q - sim.truth.distortions.gyr.t).abs().max();
        let b_err = (g.model.bias - sim.truth.distortions.gyr.bias).abs().max();
        assert!(t_err < 0.01 && b_err < 0.01, "T_g {t_err}, bias {b_err}");
        // The rotations scenario holds for 0.3 s at most: no still pose for the accelerometer.
        assert!(matches!(
            r.steps[2].outcome,
            Err(CalibrationError::TooFewPoses { .. })
        ));
        assert!(seen.windows(2).all(|w| w[1] >= w[0] - 1e-12));
        // Cancelling stops the chain.
        let mut stop = |_: f64, _: &str| false;
        assert_eq!(
            calibrate_all(&sim.recording, None, &AllOptions::default(), &mut stop),
            Err(CalibrationError::Cancelled)
        );
        assert!(calibrate_all(
            &Recording::default(),
            None,
            &AllOptions::default(),
            &mut Silent
        )
        .is_err());
    }
}
