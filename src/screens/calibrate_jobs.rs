//! What the Calibrate screen computes: the worker job for each sensor and method and how its result is
//! read back; the quick live magnetometer fit and coverage shown while tumbling; the still-pose ticks of the
//! accelerometer step.

use imu_core::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
use imu_core::calibration::mag_quality::{region_centre, MagQuality};
use imu_core::calibration::static_detector::{detect_static, StaticOptions};
use imu_core::calibration::{CalibrationSet, Method, SensorCalibration, SensorKind};
use imu_core::Recording;
use nalgebra::Vector3;

use crate::worker::{Job, JobResult, MagQualityData, RecordingData};

/// Local geomagnetic field magnitude used as the sphere radius, uT (the thesis's 52.0854 uT, 6.3.1).
pub const FIELD_UT: f64 = 52.0854;

/// Still poses each method needs: (thesis six-position, improved norm-only), as the core's
/// `accel_calibration` requires them.
pub const POSES_NEEDED: (usize, usize) = (6, 9);

/// Two still poses closer than this are the same pose, deg (the core's `DISTINCT_POSE_DEG`).
pub const DISTINCT_DEG: f64 = imu_core::calibration::accel_calibration::DISTINCT_POSE_DEG;

/// Points used by the live fit (evenly thinned), enough for a stable ellipsoid, small enough for a frame.
pub const LIVE_FIT_POINTS: usize = 600;

/// One solved calibration, as the screen shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub calibration: SensorCalibration,
    /// Passes over the data the solver made.
    pub passes: usize,
    /// Magnetometer only: the quality on the calibrated data.
    pub mag_quality: Option<MagQualityData>,
}

/// The live magnetometer picture while the user tumbles the board: a quick improved fit of the recent
/// samples and the quality of the data it calibrates.
#[derive(Debug, Clone, PartialEq)]
pub struct LiveMagQuality {
    pub quality: MagQuality,
    /// The recent samples corrected by the quick fit, uT.
    pub calibrated: Vec<Vector3<f64>>,
    /// Fitted hard-iron offset, uT.
    pub bias_ut: Vector3<f64>,
}

/// Unit vectors to the centres of the 100 sphere regions of `mag_quality`.
pub fn region_centers() -> Vec<Vector3<f64>> {
    (0..100).map(region_centre).collect()
}

/// The quick live fit: the improved (ellipsoid) calibration of at most `LIVE_FIT_POINTS` of the recent
/// samples, or `None` while the data cannot determine an ellipsoid yet (too few, one plane).
pub fn live_mag_quality(points: &[Vector3<f64>], field_ut: f64) -> Option<LiveMagQuality> {
    let step = (points.len() / LIVE_FIT_POINTS).max(1);
    let thin: Vec<Vector3<f64>> = points.iter().step_by(step).copied().collect();
    let opts = MagOptions {
        method: Method::Improved,
        field_ut,
        ..MagOptions::default()
    };
    let r = calibrate_magnetometer(&thin, &opts, &mut imu_core::Silent).ok()?;
    let calibrated = r.calibration.model.correct_all(&thin);
    Some(LiveMagQuality {
        quality: r.quality,
        calibrated,
        bias_ut: r.calibration.model.bias,
    })
}

/// One still pose found in the recording.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseTick {
    /// How long the board was still, s.
    pub duration_s: f64,
    /// Mean accelerometer reading, m/s^2.
    pub mean_acc: Vector3<f64>,
    /// Whether it is a new orientation (more than `DISTINCT_DEG` from every earlier pose).
    pub distinct: bool,
}

/// The still poses of a recording, in time order, each marked new or repeated.
pub fn detect_poses(rec: &Recording) -> Vec<PoseTick> {
    let Some(acc) = rec.acc.as_ref() else {
        return Vec::new();
    };
    let intervals = detect_static(&rec.t_s, acc, rec.gyr.as_deref(), &StaticOptions::default());
    let mut seen: Vec<Vector3<f64>> = Vec::new();
    intervals
        .iter()
        .map(|iv| {
            let distinct = seen
                .iter()
                .all(|s| s.angle(&iv.mean_acc).to_degrees() > DISTINCT_DEG);
            if distinct {
                seen.push(iv.mean_acc);
            }
            let end = iv.end.min(rec.t_s.len()).saturating_sub(1);
            PoseTick {
                duration_s: rec.t_s[end] - rec.t_s[iv.start.min(end)],
                mean_acc: iv.mean_acc,
                distinct,
            }
        })
        .collect()
}

/// The worker job that calibrates `kind` with `method` from `rec`; `draft` holds the calibrations of the
/// earlier steps (the gyrometer uses the magnetometer's, the accelerometer the gyrometer's).
pub fn job_for(
    kind: SensorKind,
    method: Method,
    rec: &RecordingData,
    draft: &CalibrationSet,
) -> Result<Job, String> {
    match kind {
        SensorKind::Magnetometer => {
            if rec.mag.is_none() {
                return Err(
                    "the recording has no magnetometer data: record with a board that has one"
                        .into(),
                );
            }
            let max_passes = MagOptions::default().max_passes;
            Ok(Job::CalibrateMag {
                recording: rec.clone(),
                method,
                field_ut: FIELD_UT,
                max_passes,
            })
        }
        // The thesis order (fig. 5.1): the gyrometer is calibrated against the magnetometer calibrated in
        // step 1, the accelerometer with the gyrometer of step 2. Without those earlier results, `calibrate_all`
        // runs the whole order on this recording instead.
        SensorKind::Gyrometer
            if rec.gyr.is_some() && rec.mag.is_some() && draft.magnetometer.is_some() =>
        {
            Ok(Job::CalibrateGyro {
                recording: rec.clone(),
                method,
                variant: "magnetometer".into(),
                mag: draft.magnetometer.clone(),
                acc: draft.accelerometer.clone(),
            })
        }
        SensorKind::Accelerometer if rec.acc.is_some() => Ok(Job::CalibrateAccel {
            recording: rec.clone(),
            method,
            formulation: "auto".into(),
            particles: imu_core::calibration::accel_calibration::AccelOptions::default().particles,
            seed: 1,
            gyro: draft.gyrometer.clone(),
        }),
        SensorKind::Gyrometer | SensorKind::Accelerometer => {
            if rec.acc.is_none() || rec.gyr.is_none() {
                return Err(format!(
                    "the {} step needs a recording with accelerometer and gyrometer data",
                    kind.name()
                ));
            }
            Ok(Job::CalibrateAll {
                recording: rec.clone(),
                method,
                name: draft.name.clone(),
                board: draft.board.clone(),
            })
        }
    }
}

/// Reads a finished job back as the calibration of `kind`.
pub fn outcome_of(kind: SensorKind, result: JobResult) -> Result<Outcome, String> {
    match result {
        JobResult::Mag {
            calibration,
            quality,
            passes,
        } if kind == SensorKind::Magnetometer => Ok(Outcome {
            calibration,
            passes,
            mag_quality: Some(quality),
        }),
        JobResult::Gyro {
            calibration,
            passes,
            ..
        } if kind == SensorKind::Gyrometer => Ok(Outcome {
            calibration,
            passes,
            mag_quality: None,
        }),
        JobResult::Accel {
            calibration,
            passes,
            ..
        } if kind == SensorKind::Accelerometer => Ok(Outcome {
            calibration,
            passes,
            mag_quality: None,
        }),
        JobResult::All { set, steps } => match set.get(kind) {
            Some(c) => Ok(Outcome {
                passes: c.meta.passes,
                calibration: c.clone(),
                mag_quality: None,
            }),
            None => Err(format!(
                "no {} calibration came out: {}",
                kind.name(),
                steps.join("; ")
            )),
        },
        other => Err(format!(
            "the worker answered a {} job with an unexpected result: {other:?}",
            kind.name()
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use imu_core::{CalibrationMeta, Recording, Sample, SensorCalibration, SensorModel};

    fn recording() -> RecordingData {
        let mut r = Recording::default();
        for i in 0..10 {
            r.push(Sample {
                t_s: i as f64 * 0.01,
                acc: Some(Vector3::new(0.0, 0.0, 9.81)),
                gyr: Some(Vector3::zeros()),
                mag: Some(Vector3::new(20.0, 0.0, -45.0)),
                temp_c: None,
            })
            .unwrap();
        }
        RecordingData::from(&r)
    }

    fn cal(kind: SensorKind) -> SensorCalibration {
        SensorCalibration::new(kind, SensorModel::identity(), CalibrationMeta::default())
    }

    /// Fig. 5.1: each step uses the calibrations of the steps before it, in the worker's per-sensor jobs.
    #[test]
    fn steps_follow_the_thesis_order() {
        let rec = recording();
        let mut draft = CalibrationSet::default();
        // Without a magnetometer calibration the gyro step runs the whole order on its recording.
        let j = job_for(SensorKind::Gyrometer, Method::Improved, &rec, &draft).unwrap();
        assert!(matches!(j, Job::CalibrateAll { .. }));
        draft.set(cal(SensorKind::Magnetometer));
        match job_for(SensorKind::Gyrometer, Method::Thesis, &rec, &draft).unwrap() {
            Job::CalibrateGyro {
                mag,
                method,
                variant,
                ..
            } => {
                assert_eq!(mag.unwrap().kind, SensorKind::Magnetometer);
                assert_eq!(method, Method::Thesis);
                assert_eq!(variant, "magnetometer");
            }
            other => panic!("expected a gyrometer job, got {other:?}"),
        }
        draft.set(cal(SensorKind::Gyrometer));
        match job_for(SensorKind::Accelerometer, Method::Improved, &rec, &draft).unwrap() {
            Job::CalibrateAccel {
                gyro, particles, ..
            } => {
                assert_eq!(gyro.unwrap().kind, SensorKind::Gyrometer);
                assert_eq!(particles, 1000);
            }
            other => panic!("expected an accelerometer job, got {other:?}"),
        }
    }
}
