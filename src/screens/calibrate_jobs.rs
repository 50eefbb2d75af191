//! What the Calibrate screen computes: the worker job for each sensor and method and how its result is
//! read back; whether a result visibly failed (and why, in one sentence); which recording belongs to which
//! step; the still-pose ticks of the accelerometer step. (The live magnetometer coverage is the core's
//! `live_mag_coverage`.)

use imu_core::calibration::accel_calibration::pose_aids;
use imu_core::calibration::mag_calibration::MagOptions;
use imu_core::calibration::mag_quality::region_centre;
use imu_core::calibration::pose_plan::{advise, PoseAids};
use imu_core::calibration::result_check::{failure, set_failure, MagFit};
use imu_core::calibration::sphere_coverage::REGIONS;
use imu_core::calibration::static_detector::{detect_static, distinct_poses, StaticOptions};
use imu_core::calibration::{CalibrationSet, Method, SensorCalibration, SensorKind};
use imu_core::Recording;
use nalgebra::Vector3;

use crate::worker::{Job, JobResult, MagQualityData, RecordingData};

/// Local geomagnetic field magnitude used as the sphere radius, uT (the thesis's 52.0854 uT, 6.3.1).
pub const FIELD_UT: f64 = 52.0854;

/// Two still poses closer than this are the same pose, deg (the core's `DISTINCT_POSE_DEG`).
pub const DISTINCT_DEG: f64 = imu_core::calibration::accel_calibration::DISTINCT_POSE_DEG;

/// One solved calibration, as the screen shows it.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub calibration: SensorCalibration,
    /// Passes over the data the solver made.
    pub passes: usize,
    /// Magnetometer only: the quality on the calibrated data.
    pub mag_quality: Option<MagQualityData>,
    /// When the step ran as part of calibrating all three (`calibrate_all`): the order that ran and why,
    /// and what each step gave, in sentences.
    pub chain: Option<String>,
    /// When the step ran as calibrate all: the whole set it gave (with its `frame_check`), which the screen
    /// spreads over the steps and into the calibration to save.
    pub set: Option<CalibrationSet>,
}

/// Unit vectors to the centres of the 100 sphere regions of `sphere_coverage`.
pub fn region_centers() -> Vec<Vector3<f64>> {
    (0..REGIONS).map(region_centre).collect()
}

/// The steps of the guided flow, in the thesis's order (fig. 5.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Step {
    #[default]
    Mag,
    Gyr,
    Acc,
    Save,
}

impl Step {
    /// The sensor the step calibrates (none for Save).
    pub fn kind(self) -> Option<SensorKind> {
        match self {
            Step::Mag => Some(SensorKind::Magnetometer),
            Step::Gyr => Some(SensorKind::Gyrometer),
            Step::Acc => Some(SensorKind::Accelerometer),
            Step::Save => None,
        }
    }

    /// The step of a sensor.
    pub fn of(kind: SensorKind) -> Step {
        match kind {
            SensorKind::Magnetometer => Step::Mag,
            SensorKind::Gyrometer => Step::Gyr,
            SensorKind::Accelerometer => Step::Acc,
        }
    }

    /// 0, 1, 2 for the sensor steps (the index of their results), 3 for Save.
    pub fn index(self) -> usize {
        self as usize
    }

    /// What the step buttons say.
    pub fn label(self) -> &'static str {
        match self {
            Step::Mag => "1. Magnetometer",
            Step::Gyr => "2. Gyrometer",
            Step::Acc => "3. Accelerometer",
            Step::Save => "4. Save",
        }
    }
}

/// Where the current recording was made: `Some(step)` when Record was pressed on that Calibrate step for
/// the recording `current_id` (`owner` holds the recording id and step of the last Calibrate recording), `None`
/// when it came from elsewhere (the Live screen's Record, an imported file).
pub fn recording_step(owner: Option<(u64, Step)>, current_id: u64) -> Option<Step> {
    owner.and_then(|(id, step)| (id == current_id).then_some(step))
}

/// Whether the current recording counts for `step` (its pose ticks, its sample counter): unless it was
/// recorded on another Calibrate step.
pub fn recording_counts_for(step: Step, owner: Option<(u64, Step)>, current_id: u64) -> bool {
    recording_step(owner, current_id).is_none_or(|s| s == step)
}

pub use imu_core::calibration::result_check::mag_noise_pct;

/// Why a solved result visibly failed, in one sentence, or `None` (`result_check::failure` on the outcome).
pub fn failure_of(
    kind: SensorKind,
    method: Method,
    outcome: &Outcome,
    mag_noise_pct: Option<f64>,
) -> Option<String> {
    let mag_fit = outcome.mag_quality.as_ref().map(|q| MagFit {
        fit_error_pct: q.fit_error_pct,
        gaps_pct: q.gaps_pct,
    });
    failure(
        kind,
        method,
        &outcome.calibration.model,
        mag_fit,
        mag_noise_pct,
    )
    .or_else(|| outcome.set.as_ref().and_then(set_failure))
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

/// The still poses of a recording and what they allow (`pose_plan`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PoseCount {
    /// In time order, each marked new or repeated.
    pub ticks: Vec<PoseTick>,
    /// Distinct poses, as the solvers count them (`static_detector::distinct_poses`).
    pub distinct: usize,
    /// The recording's gyrometer, continuity and signed axes (the gyrometer result is added at display time).
    pub aids: PoseAids,
}

impl PoseCount {
    /// The counter's sentence: what each method can do with these poses, from the function the solvers refuse
    /// with (`pose_plan::advise`), given whether a gyrometer result is in use (the accelerometer job takes it).
    /// `whose` follows "captured" (which recording the poses come from).
    pub fn advice(&self, gyro_result_in_use: bool, whose: &str) -> String {
        let aids = PoseAids {
            gyro_calibration: gyro_result_in_use,
            ..self.aids
        };
        let a = advise(self.distinct, &aids);
        format!(
            "{} distinct still poses captured{whose}: {}; {}",
            self.distinct,
            a.thesis.clause(self.distinct),
            a.improved.clause(self.distinct)
        )
    }
}

/// The still poses of a recording, in time order, each marked new or repeated, and what they allow.
pub fn detect_poses(rec: &Recording) -> PoseCount {
    let Some(acc) = rec.acc.as_ref() else {
        return PoseCount::default();
    };
    let intervals = detect_static(&rec.t_s, acc, rec.gyr.as_deref(), &StaticOptions::default());
    let mut seen: Vec<Vector3<f64>> = Vec::new();
    let ticks = intervals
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
        .collect();
    PoseCount {
        ticks,
        distinct: distinct_poses(&intervals, DISTINCT_DEG),
        aids: pose_aids(rec, None, &intervals),
    }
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
                ekf_start: Default::default(),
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
                gyro_interval_mean: crate::provenance::gyro_interval_mean(&draft.board),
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
            job_all(method, rec, draft)
        }
    }
}

/// The worker job that calibrates the whole board from `rec` in one flow (`calibrate_all`): one body frame,
/// with its frame check.
pub fn job_all(method: Method, rec: &RecordingData, draft: &CalibrationSet) -> Result<Job, String> {
    if rec.acc.is_none() || rec.gyr.is_none() {
        return Err(
            "calibrating the whole board needs a recording with accelerometer and gyrometer data (and the magnetometer for all three): hold the board still in 9 or more poses, turning it between them".into(),
        );
    }
    Ok(Job::CalibrateAll {
        recording: rec.clone(),
        method,
        name: draft.name.clone(),
        board: draft.board.clone(),
        gyro_interval_mean: crate::provenance::gyro_interval_mean(&draft.board),
    })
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
            chain: None,
            set: None,
        }),
        JobResult::Gyro {
            calibration,
            passes,
            ..
        } if kind == SensorKind::Gyrometer => Ok(Outcome {
            calibration,
            passes,
            mag_quality: None,
            chain: None,
            set: None,
        }),
        JobResult::Accel {
            calibration,
            passes,
            ..
        } if kind == SensorKind::Accelerometer => Ok(Outcome {
            calibration,
            passes,
            mag_quality: None,
            chain: None,
            set: None,
        }),
        JobResult::All {
            set,
            steps,
            order_reason,
        } => match set.get(kind) {
            Some(c) => Ok(Outcome {
                passes: c.meta.passes,
                calibration: c.clone(),
                mag_quality: None,
                chain: Some(format!(
                    "calibrated with the other two in one run, {order_reason}. {}. {}.",
                    steps.join("; "),
                    match &set.frame_check {
                        Some(f) => f.summary(),
                        None => "frame check not run: it needs the accelerometer's and the gyrometer's calibrations and two or more still poses".to_string(),
                    }
                )),
                set: Some(set.clone()),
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

    /// A gyro step without a magnetometer result runs all three in one job: its outcome says which order
    /// ran and why, and what each step gave.
    #[test]
    fn a_calibrate_all_outcome_says_the_order_and_each_step() {
        let rec = RecordingData::from(&tumble());
        let job = job_for(
            SensorKind::Gyrometer,
            Method::Improved,
            &rec,
            &CalibrationSet::default(),
        )
        .unwrap();
        assert!(matches!(job, Job::CalibrateAll { .. }));
        let r = crate::worker::run_job(job, &mut |_: f64, _: &str| true).unwrap();
        let o = outcome_of(SensorKind::Gyrometer, r).unwrap();
        let chain = o.chain.unwrap();
        assert!(
            chain.starts_with("calibrated with the other two in one run, "),
            "{chain}"
        );
        assert!(chain.contains("because"), "{chain}");
        for sensor in ["magnetometer: ", "gyrometer: ", "accelerometer: "] {
            assert!(chain.contains(sensor), "{sensor} missing: {chain}");
        }
    }

    /// The simulated board's gyro samples are Eq. 6.1's interval means: calibrating its recording says so, and
    /// its magnetometer (simulated in step with the gyro) reads no lag; told nothing, it reads half a sample
    /// (2.5 ms at 200 Hz) ahead.
    #[test]
    fn the_simulated_board_reads_no_lag() {
        let rec = RecordingData::from(&tumble());
        let draft = CalibrationSet {
            board: crate::provenance::simulated_board(crate::state::Distortion::Thesis),
            ..CalibrationSet::default()
        };
        let lag_ms = |job: Job| {
            let r = crate::worker::run_job(job, &mut imu_core::Silent).unwrap();
            let JobResult::All { set, .. } = r else {
                panic!("expected a calibrate-all result")
            };
            set.magnetometer.unwrap().delay.unwrap().lag_s * 1e3
        };
        let job = job_all(Method::Improved, &rec, &draft).unwrap();
        assert!(matches!(
            job,
            Job::CalibrateAll {
                gyro_interval_mean: true,
                ..
            }
        ));
        let told = lag_ms(job.clone());
        assert!(told.abs() < 0.3, "{told} ms");
        let Job::CalibrateAll {
            recording,
            method,
            name,
            board,
            ..
        } = job
        else {
            unreachable!()
        };
        let untold = lag_ms(Job::CalibrateAll {
            recording,
            method,
            name,
            board,
            gyro_interval_mean: false,
        });
        assert!((untold + 2.5).abs() < 0.5, "{untold} ms");
    }

    /// The app's simulated board: 60 s of tumble at 200 Hz, datasheet noise, the thesis's distortions.
    fn tumble() -> Recording {
        use imu_core::simulation::{simulate, Distortions, Noise, Scenario, SimConfig};
        simulate(&SimConfig {
            scenario: Scenario::Tumble,
            seed: 1,
            rate_hz: 200.0,
            duration_s: 60.0,
            noise: Noise::Datasheet,
            distortions: Distortions::thesis(),
            ..SimConfig::default()
        })
        .unwrap()
        .recording
    }

    fn solve_mag(rec: &Recording) -> Outcome {
        let data = RecordingData::from(rec);
        let job = job_for(
            SensorKind::Magnetometer,
            Method::Improved,
            &data,
            &CalibrationSet::default(),
        )
        .unwrap();
        let res = crate::worker::run_job(job, &mut imu_core::Silent).unwrap();
        outcome_of(SensorKind::Magnetometer, res).unwrap()
    }

    /// The AK8963's 0.6 uT rms over 52.0854 uT is 1.15 %: the second differences find it under the tumble.
    #[test]
    fn the_magnetometer_noise_is_read_from_the_recording() {
        let rec = tumble();
        let pct = mag_noise_pct(rec.mag.as_ref().unwrap(), FIELD_UT).unwrap();
        let truth = imu_core::simulation::MAG_NOISE_UT_RMS / FIELD_UT * 100.0;
        assert!((pct - truth).abs() < 0.1 * truth, "{pct} vs {truth}");
        assert!(mag_noise_pct(&[Vector3::zeros(); 2], FIELD_UT).is_none());
    }

    /// Issue 12 item 4: a result that visibly failed says why in one sentence; a good one is not flagged.
    #[test]
    fn failed_results_are_flagged_with_the_reason() {
        let rec = tumble();
        let mag = rec.mag.clone().unwrap();
        let noise = mag_noise_pct(&mag, FIELD_UT);
        // The improved fit of the whole tumble is right: not flagged.
        let good = solve_mag(&rec);
        let q = good.mag_quality.clone().unwrap();
        assert!(q.fit_error_pct < 2.0 && q.gaps_pct <= 1.0, "{q:?}");
        assert_eq!(
            failure_of(SensorKind::Magnetometer, Method::Improved, &good, noise),
            None
        );
        // A result that leaves the raw (uncalibrated) data as it is: flagged as doing nothing.
        let raw_q = imu_core::calibration::mag_quality::mag_quality(&mag, FIELD_UT);
        let mut raw = Outcome {
            calibration: SensorCalibration::new(
                SensorKind::Magnetometer,
                SensorModel::identity(),
                CalibrationMeta::default(),
            ),
            passes: 0,
            mag_quality: Some(MagQualityData {
                spread_pct: raw_q.spread_pct,
                gaps_pct: raw_q.gaps_pct,
                wobble_pct: raw_q.wobble_pct,
                fit_error_pct: raw_q.fit_error_pct,
                coverage: raw_q.coverage,
            }),
            chain: None,
            set: None,
        };
        let why = failure_of(SensorKind::Magnetometer, Method::Thesis, &raw, noise).unwrap();
        assert!(why.contains("does nothing"), "{why}");
        // Nearly the identity (0.1 uT of bias), the data still far from a sphere of B: flagged for its fit error.
        raw.calibration.model.bias = nalgebra::Vector3::new(0.1, 0.0, 0.0);
        let why = failure_of(SensorKind::Magnetometer, Method::Thesis, &raw, noise).unwrap();
        assert!(why.starts_with("fit error") && !why.contains(". "), "{why}");
        // Eight seconds of tumbling leave most of the sphere unvisited: flagged for its gaps.
        let mut short = Recording::default();
        for i in 0..1600 {
            short.push(rec.sample(i).unwrap()).unwrap();
        }
        let few = solve_mag(&short);
        let why = failure_of(SensorKind::Magnetometer, Method::Improved, &few, noise).unwrap();
        assert!(why.contains("% gaps"), "{why}");
        // A gyrometer T still the identity, an accelerometer bias pinned on the thesis's PSO bound.
        let g = Outcome {
            calibration: cal(SensorKind::Gyrometer),
            passes: 3,
            mag_quality: None,
            chain: None,
            set: None,
        };
        let why = failure_of(SensorKind::Gyrometer, Method::Thesis, &g, None).unwrap();
        assert!(why.contains("identity"), "{why}");
        let moved = SensorModel::try_new(
            nalgebra::Matrix3::identity() * 1.01,
            Vector3::new(0.01, 0.0, 0.0),
        )
        .unwrap();
        let g = Outcome {
            calibration: SensorCalibration::new(
                SensorKind::Gyrometer,
                moved,
                CalibrationMeta::default(),
            ),
            passes: 3,
            mag_quality: None,
            chain: None,
            set: None,
        };
        assert_eq!(
            failure_of(SensorKind::Gyrometer, Method::Thesis, &g, None),
            None
        );
        // A mirrored T_g (the thesis's S_g with z flipped) is named (the bounds: `result_check`).
        let mirror = Outcome {
            calibration: SensorCalibration::new(
                SensorKind::Gyrometer,
                SensorModel::try_new(
                    nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0))
                        * imu_core::simulation::distortions::thesis_s_g_632(),
                    Vector3::zeros(),
                )
                .unwrap(),
                CalibrationMeta::default(),
            ),
            ..g.clone()
        };
        let why = failure_of(SensorKind::Gyrometer, Method::Improved, &mirror, None).unwrap();
        assert!(why.contains("mirrors the axes"), "{why}");
        let pinned =
            SensorModel::try_new(nalgebra::Matrix3::identity(), Vector3::new(0.1, -2.0, 0.3))
                .unwrap();
        let a = Outcome {
            calibration: SensorCalibration::new(
                SensorKind::Accelerometer,
                pinned,
                CalibrationMeta::default(),
            ),
            passes: 100,
            mag_quality: None,
            chain: None,
            set: None,
        };
        let why = failure_of(SensorKind::Accelerometer, Method::Thesis, &a, None).unwrap();
        assert!(why.contains("bias_a,y = -2.000"), "{why}");
        let free = Outcome {
            calibration: SensorCalibration::new(
                SensorKind::Accelerometer,
                moved,
                CalibrationMeta::default(),
            ),
            ..a
        };
        assert_eq!(
            failure_of(SensorKind::Accelerometer, Method::Thesis, &free, None),
            None
        );
    }

    /// Issue 12 item 4: the pose counter counts only a recording made on its own step (or one from
    /// elsewhere: Live's Record, an imported file), never the magnetometer step's tumble.
    #[test]
    fn a_recording_belongs_to_the_step_it_was_made_on() {
        // Recording 7 was started on the magnetometer step.
        let owner = Some((7, Step::Mag));
        assert_eq!(recording_step(owner, 7), Some(Step::Mag));
        assert!(recording_counts_for(Step::Mag, owner, 7));
        assert!(!recording_counts_for(Step::Acc, owner, 7));
        // Recording 8 came from the Live screen or a file: it counts anywhere.
        assert_eq!(recording_step(owner, 8), None);
        assert!(recording_counts_for(Step::Acc, owner, 8));
        assert!(recording_counts_for(Step::Acc, None, 0));
        assert_eq!(Step::of(SensorKind::Accelerometer), Step::Acc);
        assert_eq!(Step::Acc.kind(), Some(SensorKind::Accelerometer));
        assert_eq!(Step::Save.index(), 3);
    }
}
