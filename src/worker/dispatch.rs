//! Runs one [`Job`] with the numeric core; the worker binary calls this for every request, and the tests call it
//! directly (natively and in wasm) because it needs no worker.

use super::protocol::{finite_meta, finite_quality, Job, JobResult, MagQualityData};
use imu_core::calibration::accel_calibration::{
    calibrate_accelerometer, AccelOptions, Formulation,
};
use imu_core::calibration::calibrate_all::{calibrate_all, AllOptions};
use imu_core::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions, GyroVariant};
use imu_core::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
use imu_core::calibration::sensor_delay::{DelayOptions, GyroStamp};
use imu_core::navigation::position::track;
use imu_core::progress::Progress;
use imu_core::simulation::thesis_figures::thesis_figures;

/// Runs `job`, reporting progress; the error is the sentence to show the user.
///
/// `progress` returning `false` stops the solvers (`CalibrationError::Cancelled`); the real worker never does
/// that because it cannot hear a cancel while it computes: the page terminates it instead.
pub fn run_job(job: Job, progress: &mut dyn Progress) -> Result<JobResult, String> {
    match job {
        Job::Ping { echo, steps } => {
            for i in 1..=steps {
                if !progress.report(
                    f64::from(i) / f64::from(steps),
                    &format!("ping {i}/{steps}"),
                ) {
                    return Err(imu_core::CalibrationError::Cancelled.to_string());
                }
            }
            Ok(JobResult::Pong { echo })
        }
        Job::CalibrateMag {
            recording,
            method,
            field_ut,
            max_passes,
            ekf_start,
        } => {
            let rec = recording.into_recording().map_err(|e| e.to_string())?;
            let mag = rec.mag().map_err(|e| e.to_string())?;
            let opts = MagOptions {
                method,
                field_ut,
                max_passes,
                ekf_start,
                ..MagOptions::default()
            };
            let r = calibrate_magnetometer(mag, &opts, progress).map_err(|e| e.to_string())?;
            let mut calibration = r.calibration;
            finite_meta(&mut calibration);
            let q = r.quality;
            Ok(JobResult::Mag {
                calibration,
                quality: MagQualityData {
                    spread_pct: q.spread_pct,
                    gaps_pct: q.gaps_pct,
                    wobble_pct: q.wobble_pct,
                    fit_error_pct: q.fit_error_pct,
                    coverage: q.coverage,
                },
                passes: r.passes,
            })
        }
        Job::CalibrateGyro {
            recording,
            method,
            variant,
            mag,
            acc,
            gyro_interval_mean,
        } => {
            let rec = recording.into_recording().map_err(|e| e.to_string())?;
            let variant = match variant.as_str() {
                "magnetometer" => GyroVariant::Magnetometer,
                "gravity" => GyroVariant::Gravity,
                "static-bias" => GyroVariant::StaticBias,
                other => {
                    return Err(format!(
                    "unknown gyrometer variant '{other}': use magnetometer, gravity or static-bias"
                ))
                }
            };
            let opts = GyroOptions {
                method,
                variant,
                delay: Some(delay_options(gyro_interval_mean)),
                ..GyroOptions::default()
            };
            let r = calibrate_gyrometer(&rec, mag.as_ref(), acc.as_ref(), &opts, progress)
                .map_err(|e| e.to_string())?;
            let mut calibration = r.calibration;
            finite_meta(&mut calibration);
            Ok(JobResult::Gyro {
                calibration,
                residual_rms: r.residual_rms.is_finite().then_some(r.residual_rms),
                passes: r.passes,
            })
        }
        Job::CalibrateAccel {
            recording,
            method,
            formulation,
            particles,
            seed,
            gyro,
        } => {
            let rec = recording.into_recording().map_err(|e| e.to_string())?;
            let formulation = match formulation.as_str() {
                "auto" => Formulation::Auto,
                "norm-only" => Formulation::NormOnly,
                "gyro-aided" => Formulation::GyroAided,
                "six-position" => Formulation::SixPosition,
                other => {
                    return Err(format!(
                        "unknown accelerometer formulation '{other}': use auto, norm-only, gyro-aided or six-position"
                    ))
                }
            };
            let opts = AccelOptions {
                method,
                formulation,
                particles: particles.max(1),
                seed,
                ..AccelOptions::default()
            };
            let r = calibrate_accelerometer(&rec, gyro.as_ref(), &opts, progress)
                .map_err(|e| e.to_string())?;
            let mut calibration = r.calibration;
            finite_meta(&mut calibration);
            Ok(JobResult::Accel {
                calibration,
                poses: r.poses.len(),
                residual_rms: r.residual_rms.is_finite().then_some(r.residual_rms),
                formulation: r.formulation.as_str().to_string(),
                passes: r.passes,
            })
        }
        Job::CalibrateAll {
            recording,
            method,
            name,
            board,
            gyro_interval_mean,
        } => {
            let rec = recording.into_recording().map_err(|e| e.to_string())?;
            let mut opts = AllOptions::with_method(method);
            opts.gyro.delay = Some(delay_options(gyro_interval_mean));
            let r = calibrate_all(&rec, None, &opts, progress).map_err(|e| e.to_string())?;
            let mut set = r.set;
            set.name = name;
            set.board = board;
            finite_quality(&mut set);
            let steps = r
                .steps
                .iter()
                .map(|s| match &s.outcome {
                    Ok(c) => format!("{}: calibrated ({})", s.kind.name(), c.meta.method),
                    Err(e) => format!("{}: {e}", s.kind.name()),
                })
                .collect();
            Ok(JobResult::All {
                set,
                steps,
                order_reason: r.order_reason,
            })
        }
        Job::Track {
            recording,
            calibration,
            options,
        } => {
            let rec = recording.into_recording().map_err(|e| e.to_string())?;
            let t =
                track(&rec, calibration.as_ref(), &options, progress).map_err(|e| e.to_string())?;
            let arr = |v: &[nalgebra::Vector3<f64>]| {
                v.iter().map(|p| [p.x, p.y, p.z]).collect::<Vec<_>>()
            };
            Ok(JobResult::Track {
                position_m: arr(&t.position_m),
                velocity_mps: arr(&t.velocity_mps),
                distance_m: t.summary.distance_m,
                end_to_start_m: t.summary.end_to_start_m,
                summary: match t.summary.heading_note() {
                    Some(note) => format!("{}; {note}", t.summary),
                    None => t.summary.to_string(),
                },
                threshold: t.summary.threshold.clone(),
                north: t.summary.north,
                footfalls: t.footfalls.iter().map(|r| (r.start, r.end)).collect(),
                stance: t.stance,
                t_s: t.t_s,
            })
        }
        Job::ThesisFigures { options } => Ok(JobResult::ThesisFigures {
            figures: thesis_figures(&options, progress).map_err(|e| e.to_string())?,
        }),
    }
}

/// The lag estimate's settings for gyro samples that stand at their time stamps or, for the simulated
/// board's Eq. 6.1 recordings, half a sample before them.
fn delay_options(gyro_interval_mean: bool) -> DelayOptions {
    DelayOptions {
        gyro_stamp: if gyro_interval_mean {
            GyroStamp::IntervalMean
        } else {
            GyroStamp::Instant
        },
        ..DelayOptions::default()
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::worker::recording_data::RecordingData;
    use imu_core::calibration::Method;
    use imu_core::simulation::{simulate, Distortions, Noise, Scenario, SimConfig};

    /// A tumble through the thesis's magnetometer distortion (6.3.1: K, bias_m), noise-free, 2000 samples.
    pub(crate) fn tumble() -> (RecordingData, nalgebra::Vector3<f64>) {
        let cfg = SimConfig {
            scenario: Scenario::Tumble,
            rate_hz: 100.0,
            duration_s: 20.0,
            noise: Noise::None,
            distortions: Distortions::thesis(),
            ..SimConfig::default()
        };
        let sim = simulate(&cfg).unwrap();
        (
            RecordingData::from(&sim.recording),
            sim.truth.distortions.mag.bias,
        )
    }

    #[test]
    fn mag_job_recovers_the_thesis_bias() {
        let (recording, bias) = tumble();
        let mut reports = 0;
        let mut progress = |_f: f64, _s: &str| {
            reports += 1;
            true
        };
        let job = Job::CalibrateMag {
            recording,
            method: Method::Improved,
            field_ut: 52.0854,
            max_passes: 300,
            ekf_start: Default::default(),
        };
        let JobResult::Mag {
            calibration,
            quality,
            passes,
        } = run_job(job, &mut progress).unwrap()
        else {
            panic!("a mag job answers Mag")
        };
        let err = (calibration.model.bias - bias).norm();
        assert!(
            err < 0.05,
            "bias error {err} uT (truth {bias:?}, got {:?})",
            calibration.model.bias
        );
        assert!(quality.spread_pct < 0.5, "spread {}", quality.spread_pct);
        assert_eq!(quality.coverage.len(), 100);
        assert!(passes >= 1 && reports >= 1);
        // The result survives the JSON trip to the page.
        let json = serde_json::to_string(&JobResult::Mag {
            calibration,
            quality,
            passes,
        })
        .unwrap();
        assert!(serde_json::from_str::<JobResult>(&json).is_ok());
    }

    #[test]
    fn accel_job_recovers_the_thesis_bias_from_still_poses() {
        // The thesis's accelerometer distortion (6.3.3), a perfect gyro (the still-pose detector reads it), datasheet noise.
        let mut distortions = Distortions::thesis();
        distortions.gyr = imu_core::SensorModel::identity();
        let cfg = SimConfig {
            scenario: Scenario::StaticPoses { n: 12 },
            rate_hz: 200.0,
            noise: Noise::Datasheet,
            distortions,
            ..SimConfig::default()
        };
        let sim = simulate(&cfg).unwrap();
        let job = Job::CalibrateAccel {
            recording: RecordingData::from(&sim.recording),
            method: Method::Improved,
            formulation: "norm-only".into(),
            particles: 100,
            seed: 1,
            gyro: None,
        };
        let JobResult::Accel {
            calibration, poses, ..
        } = run_job(job, &mut imu_core::Silent).unwrap()
        else {
            panic!("an accel job answers Accel")
        };
        assert!(poses >= 9, "{poses} poses");
        let err = (calibration.model.bias - sim.truth.distortions.acc.bias).norm();
        assert!(err < 0.05, "bias error {err} m/s^2");
        let bad = Job::CalibrateAccel {
            recording: RecordingData::from(&sim.recording),
            method: Method::Improved,
            formulation: "magic".into(),
            particles: 1,
            seed: 1,
            gyro: None,
        };
        assert!(run_job(bad, &mut imu_core::Silent)
            .unwrap_err()
            .contains("norm-only"));
    }

    #[test]
    fn thesis_figures_job_answers_twelve_figures() {
        use imu_core::simulation::thesis_figures::FigureOptions;
        let job = Job::ThesisFigures {
            options: FigureOptions {
                mag_passes: 5,
                gyro_passes: 2,
                max_points: 800,
                ..FigureOptions::default()
            },
        };
        // The job crosses postMessage as JSON text.
        let text = serde_json::to_string(&job).unwrap();
        assert_eq!(serde_json::from_str::<Job>(&text).unwrap(), job);
        let mut last = 0.0;
        let JobResult::ThesisFigures { figures } = run_job(job, &mut |f: f64, _: &str| {
            last = f;
            true
        })
        .unwrap() else {
            panic!("a figures job answers ThesisFigures")
        };
        assert_eq!(last, 1.0);
        assert_eq!(figures.figures.len(), 12);
        assert_eq!(figures.figures[11].number, "6.12");
        assert!(figures.figures.iter().all(|f| f.t_s.len() <= 800));
        // 6.1: the improved fit brings the magnetometer x from tens of uT off to the 20 dB noise.
        let f = &figures.figures[0];
        let raw = f
            .traces
            .iter()
            .find(|t| t.name == "raw")
            .unwrap()
            .rms_vs_ideal;
        let imp = f.traces.last().unwrap().rms_vs_ideal;
        assert!(raw > 8.0 && imp < 4.0, "raw {raw} improved {imp}");
        let json = serde_json::to_string(&JobResult::ThesisFigures { figures }).unwrap();
        assert!(serde_json::from_str::<JobResult>(&json).is_ok());
    }

    #[test]
    fn job_errors_are_sentences() {
        let no_mag = RecordingData {
            t_s: vec![0.0, 0.01],
            acc: Some(vec![[0.0, 0.0, 9.8]; 2]),
            ..Default::default()
        };
        let job = Job::CalibrateMag {
            recording: no_mag,
            method: Method::Thesis,
            field_ut: 52.0854,
            max_passes: 10,
            ekf_start: Default::default(),
        };
        let msg = run_job(job, &mut imu_core::Silent).unwrap_err();
        assert!(msg.contains("magnetometer"), "{msg}");
        let cancel = run_job(
            Job::Ping {
                echo: String::new(),
                steps: 3,
            },
            &mut |_f: f64, _s: &str| false,
        )
        .unwrap_err();
        assert!(cancel.contains("cancelled"), "{cancel}");
    }
}
