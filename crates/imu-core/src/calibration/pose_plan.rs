//! What each accelerometer method can do with the still poses at hand: the one function behind both the pose
//! counter's advice (the app's Calibrate screen) and the solvers' refusal (`accel_calibration`).
//!
//! - **thesis** (5.1.3, Eq. 5.8 squared, PSO 5.49): the norm |K(a - b)| = g only, one equation per pose; its 12
//!   parameters hold 3 unobservable (a rotation), so it needs `NORM_ONLY_MIN_POSES` = 9 distinct poses (the
//!   thesis's "at least four" counts neither the gauge nor the one-equation-per-pose; README, Accelerometer).
//! - **improved**, in order of preference: gyro-aided (Eq. 5.30, as the thesis's 6.3.3 in fact does: the
//!   calibrated gyro's rotation between poses gives three equations per pose, `GYRO_AIDED_MIN_POSES` = 6) when a
//!   gyrometer calibration is in use, the recording has its gyrometer and the poses are one continuous take;
//!   norm-only (gauge-fixed, upper-triangular T_a) with 9 or more; six-position (Ferraris) when the poses hold
//!   each axis up and each axis down.

use crate::calibration::accel_calibration::{
    Formulation, GYRO_AIDED_MIN_POSES, NORM_ONLY_MIN_POSES,
};
use crate::calibration::{CalibrationError, Method};

/// What the recording offers the accelerometer besides the number of its distinct poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PoseAids {
    /// The recording has a gyrometer column.
    pub gyro_column: bool,
    /// A gyrometer calibration is in use (the automatic choice takes gyro-aided only with the gyro in rad/s).
    pub gyro_calibration: bool,
    /// The poses lie in one take, without time gaps between them (the gyro must link them).
    pub continuous: bool,
    /// How many of the six signed axes (x up, x down, ...) the poses read, 0..6 (six-position needs all six).
    pub signed_axes: usize,
}

/// The formulations `method` would try with `distinct` poses, in order (the first whose fit is consistent
/// wins), or the refusal the solver returns: never empty when `Ok`.
pub fn plan(
    method: Method,
    requested: Formulation,
    distinct: usize,
    aids: &PoseAids,
) -> Result<Vec<Formulation>, CalibrationError> {
    let norm_only = || {
        if distinct >= NORM_ONLY_MIN_POSES {
            Ok(vec![Formulation::NormOnly])
        } else {
            Err(CalibrationError::TooFewPoses {
                found: distinct,
                needed: NORM_ONLY_MIN_POSES,
                formulation: "norm-only",
            })
        }
    };
    let six = || {
        if aids.signed_axes >= 6 {
            Ok(vec![Formulation::SixPosition])
        } else {
            Err(CalibrationError::TooFewPoses {
                found: aids.signed_axes,
                needed: 6,
                formulation: "six-position (each axis up, then down)",
            })
        }
    };
    let gyro_aided = || {
        if !aids.gyro_column {
            return Err(CalibrationError::NeedSensor("gyrometer"));
        }
        if !aids.continuous {
            return Err(CalibrationError::Degenerate(
                "the recording has time gaps between the poses, so the gyrometer cannot link them: record the poses in one continuous take".into(),
            ));
        }
        if distinct < GYRO_AIDED_MIN_POSES {
            return Err(CalibrationError::TooFewPoses {
                found: distinct,
                needed: GYRO_AIDED_MIN_POSES,
                formulation: "gyro-aided",
            });
        }
        Ok(vec![Formulation::GyroAided])
    };
    match (method, requested) {
        (Method::Thesis, _) => norm_only(),
        (_, Formulation::NormOnly) => norm_only(),
        (_, Formulation::SixPosition) => six(),
        (_, Formulation::GyroAided) => gyro_aided(),
        (_, Formulation::Auto) => {
            let mut c = Vec::new();
            if aids.gyro_calibration && gyro_aided().is_ok() {
                c.push(Formulation::GyroAided);
            }
            if norm_only().is_ok() {
                c.push(Formulation::NormOnly);
            }
            if six().is_ok() {
                c.push(Formulation::SixPosition);
            }
            if !c.is_empty() {
                return Ok(c);
            }
            let aided_possible = aids.gyro_column && aids.continuous;
            Err(if aids.gyro_calibration && aided_possible {
                CalibrationError::TooFewPoses {
                    found: distinct,
                    needed: GYRO_AIDED_MIN_POSES,
                    formulation: "gyro-aided",
                }
            } else {
                CalibrationError::TooFewPoses {
                    found: distinct,
                    needed: NORM_ONLY_MIN_POSES,
                    formulation: if aided_possible {
                        "norm-only (or gyro-aided with 6 once a gyrometer result is in use, or six-position: each axis up then down)"
                    } else {
                        "norm-only (or six-position: each axis up then down)"
                    },
                }
            })
        }
    }
}

/// What one method can do (the automatic formulation).
#[derive(Debug, Clone, PartialEq)]
pub struct MethodAdvice {
    pub method: Method,
    /// The formulations it would try, or why it refuses (exactly what `calibrate_accelerometer` does).
    pub outcome: Result<Vec<Formulation>, CalibrationError>,
    /// When it refuses for want of a gyrometer result: the poses it would need with one in use.
    pub with_gyro_result: Option<usize>,
}

/// The counter's advice for both methods.
#[derive(Debug, Clone, PartialEq)]
pub struct PoseAdvice {
    pub distinct: usize,
    pub thesis: MethodAdvice,
    pub improved: MethodAdvice,
}

fn method_advice(method: Method, distinct: usize, aids: &PoseAids) -> MethodAdvice {
    let outcome = plan(method, Formulation::Auto, distinct, aids);
    let with_gyro_result = match (&outcome, method) {
        (Err(_), Method::Improved)
            if !aids.gyro_calibration && aids.gyro_column && aids.continuous =>
        {
            let aided = PoseAids {
                gyro_calibration: true,
                ..*aids
            };
            plan(method, Formulation::Auto, distinct, &aided)
                .map(|_| distinct)
                .or_else(|e| match e {
                    CalibrationError::TooFewPoses { needed, .. } => Ok(needed),
                    other => Err(other),
                })
                .ok()
        }
        _ => None,
    };
    MethodAdvice {
        method,
        outcome,
        with_gyro_result,
    }
}

/// The advice for `distinct` poses with `aids`.
pub fn advise(distinct: usize, aids: &PoseAids) -> PoseAdvice {
    PoseAdvice {
        distinct,
        thesis: method_advice(Method::Thesis, distinct, aids),
        improved: method_advice(Method::Improved, distinct, aids),
    }
}

impl MethodAdvice {
    /// One clause: "thesis (norm-only PSO): needs 9 (3 more)" or "improved: can solve (gyro-aided)".
    pub fn clause(&self, distinct: usize) -> String {
        let name = match self.method {
            Method::Thesis => "thesis method (norm-only PSO)",
            Method::Improved => "improved method",
        };
        match &self.outcome {
            Ok(f) => format!(
                "{name}: enough ({})",
                f.iter()
                    .map(|f| f.as_str())
                    .collect::<Vec<_>>()
                    .join(", then ")
            ),
            Err(CalibrationError::TooFewPoses {
                found,
                needed,
                formulation,
            }) => {
                let base = format!(
                    "{name}: {formulation} needs {needed} ({} more)",
                    needed.saturating_sub(*found)
                );
                match self.with_gyro_result {
                    Some(n) if n <= distinct => {
                        format!("{base}; with a gyrometer result in use (step 2, \"Use this result\") gyro-aided has enough")
                    }
                    Some(n) => format!(
                        "{base}; with a gyrometer result in use, gyro-aided needs {n} ({} more)",
                        n - distinct
                    ),
                    None => base,
                }
            }
            Err(e) => format!("{name}: {e}"),
        }
    }
}

impl PoseAdvice {
    /// The counter's sentence.
    pub fn sentence(&self) -> String {
        format!(
            "{} distinct still poses: {}; {}",
            self.distinct,
            self.thesis.clause(self.distinct),
            self.improved.clause(self.distinct)
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::accel_calibration::{calibrate_accelerometer, AccelOptions};
    use crate::calibration::static_detector::{detect_static, distinct_poses};
    use crate::calibration::{CalibrationMeta, SensorCalibration, SensorKind};
    use crate::simulation::{simulate, Distortions, Noise, Scenario, SimConfig};
    use crate::Silent;

    /// For 4, 6, 9 and 12 simulated still poses (thesis distortions, datasheet noise), with and without a
    /// gyrometer result in use, the advice computed from the recording is exactly what the solvers then do:
    /// each method solves when the advice says "enough" and returns the advised refusal otherwise.
    #[test]
    fn the_advice_is_what_the_solvers_do_for_4_6_9_and_12_poses() {
        for n in [4usize, 6, 9, 12] {
            let mut cfg = SimConfig::preset(Scenario::StaticPoses { n }, 3);
            cfg.distortions = Distortions::thesis();
            cfg.noise = Noise::Datasheet;
            let sim = simulate(&cfg).unwrap();
            let rec = &sim.recording;
            let gyro_truth = SensorCalibration::new(
                SensorKind::Gyrometer,
                sim.truth.distortions.gyr,
                CalibrationMeta::default(),
            );
            let opts = AccelOptions {
                particles: 60,
                pso_iterations: 60,
                ..AccelOptions::default()
            };
            let poses = detect_static(
                &rec.t_s,
                rec.acc.as_deref().unwrap(),
                rec.gyr.as_deref(),
                &opts.static_options,
            );
            let distinct = distinct_poses(
                &poses,
                crate::calibration::accel_calibration::DISTINCT_POSE_DEG,
            );
            assert_eq!(distinct, n, "the simulation holds {n} distinct poses");
            for gyro in [None, Some(&gyro_truth)] {
                let aids = crate::calibration::accel_calibration::pose_aids(rec, gyro, &poses);
                let advice = advise(distinct, &aids);
                println!(
                    "{n} poses, gyro result {}: {}",
                    gyro.is_some(),
                    advice.sentence()
                );
                for (m, a) in [
                    (Method::Thesis, &advice.thesis),
                    (Method::Improved, &advice.improved),
                ] {
                    let o = AccelOptions {
                        method: m,
                        ..opts.clone()
                    };
                    let r = calibrate_accelerometer(rec, gyro, &o, &mut Silent);
                    match (&a.outcome, r) {
                        (Ok(f), Ok(r)) => assert!(
                            f.contains(&r.formulation),
                            "{n} poses, {m:?}: advised {f:?}, solved {:?}",
                            r.formulation
                        ),
                        (Err(e), Err(got)) => assert_eq!(e, &got, "{n} poses, {m:?}"),
                        (adv, got) => panic!(
                            "{n} poses, {m:?}, gyro {}: advised {adv:?}, the solver gave {:?}",
                            gyro.is_some(),
                            got.map(|r| r.formulation)
                        ),
                    }
                }
                // What the figures must say, pose count by pose count.
                assert_eq!(advice.thesis.outcome.is_ok(), n >= 9, "{n}");
                assert_eq!(
                    advice.improved.outcome.is_ok(),
                    n >= 9 || (n >= 6 && gyro.is_some()),
                    "{n}"
                );
            }
        }
    }

    #[test]
    fn six_poses_without_a_gyro_result_say_what_would_do() {
        let aids = PoseAids {
            gyro_column: true,
            gyro_calibration: false,
            continuous: true,
            signed_axes: 3,
        };
        let s = advise(6, &aids).sentence();
        assert_eq!(
            s,
            "6 distinct still poses: thesis method (norm-only PSO): norm-only needs 9 (3 more); improved method: \
             norm-only (or gyro-aided with 6 once a gyrometer result is in use, or six-position: each axis up then down) \
             needs 9 (3 more); with a gyrometer result in use (step 2, \"Use this result\") gyro-aided has enough"
        );
        let four = advise(4, &aids);
        assert_eq!(four.improved.with_gyro_result, Some(6));
        assert!(four
            .improved
            .clause(4)
            .ends_with("gyro-aided needs 6 (2 more)"));
        let six_axes = PoseAids {
            signed_axes: 6,
            gyro_column: false,
            ..aids
        };
        assert_eq!(
            plan(Method::Improved, Formulation::Auto, 6, &six_axes),
            Ok(vec![Formulation::SixPosition])
        );
        assert!(advise(12, &aids)
            .sentence()
            .ends_with("improved method: enough (norm-only)"));
    }
}
