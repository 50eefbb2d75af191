//! Calibrate all three sensors, in one of two orders:
//!
//! - **Accelerometer first** (`ChainOrder::AccelFirst`, chosen by `Auto` when the recording holds at least
//!   `NORM_ONLY_MIN_POSES` = 9 distinct still poses): the accelerometer from norms alone (Eq. 5.4-5.8, squared,
//!   gauge-fixed upper-triangular T_a), which needs no other sensor and so defines the body frame; the magnetometer
//!   from its own field norms (5.1.2); then the gyrometer against the gravity directions between successive poses
//!   in the accelerometer's frame (as imu_tk), so T_g is relative to the accelerometer frame. With fewer than
//!   `GRAVITY_MIN_POSES` joined poses the gyrometer is matched to the magnetometer instead (its frame then is the
//!   magnetometer's, said in the result). Deviation from fig. 5.1, why: in the thesis order the gyrometer's own
//!   calibration error flows into the gyro-aided accelerometer (2.5e-3 relative in T_a T_a^T against 2.3e-4
//!   norm-only on the same 12 poses).
//! - **Thesis order** (`ChainOrder::Thesis`, fig. 5.1; chosen by `Auto` with fewer poses): the magnetometer first,
//!   then the gyrometer using the calibrated magnetometer (5.1.3), then the accelerometer using the calibrated
//!   gyrometer (6.3.3). A magnetometer calibration from field norms fixes its own gauge (a symmetric K), so its
//!   calibrated frame is the body frame turned by a small rotation; the gyrometer calibrated against it, and the
//!   accelerometer calibrated gyro-aided after it, land in that same frame.
//!
//! In the accelerometer-first order, once the gyrometer is in the accelerometer's frame, the magnetometer's own
//! gauge is turned into it too (`frame_consistency::magnetometer_alignment`: the gyro's rotations between the
//! poses carry the field from pose to pose); without that the field-norm gauge leaves it several degrees off
//! (16 degrees of dip variation on the thesis's distortions, 0.05 after). Every set then carries the frame check
//! (`frame_consistency::check_frames`, in `CalibrationSet::frame_check`) when the recording has two or more poses.
//!
//! A sensor the recording lacks is skipped; a step that fails is reported and the later steps go on with what is
//! available (the gyrometer falls back to the gravity variant, then to the bias alone, when there is no
//! magnetometer calibration). The gyrometer step also estimates the lag of the magnetometer and the accelerometer
//! behind the gyrometer (`sensor_delay`), stored with those sensors' calibrations.

use crate::calibration::accel_calibration::{
    calibrate_accelerometer, AccelOptions, Formulation, DISTINCT_POSE_DEG, NORM_ONLY_MIN_POSES,
};
use crate::calibration::frame_consistency::{check_frames, magnetometer_alignment};
use crate::calibration::gyro_calibration::{
    calibrate_gyrometer, estimate_delays, GyroOptions, GyroResult, GyroVariant, GRAVITY_MIN_POSES,
};
use crate::calibration::mag_calibration::{calibrate_magnetometer, MagOptions};
use crate::calibration::static_detector::{detect_static, distinct_poses};
use crate::calibration::{
    CalibrationError, CalibrationSet, Method, SensorCalibration, SensorKind, SensorModel,
};
use crate::io::recording::{Recording, RecordingError};
use crate::progress::Progress;

/// Which sensor defines the body frame, and so the order of the steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ChainOrder {
    /// Accelerometer first when the recording has 9 or more distinct still poses (and an accelerometer and a
    /// gyrometer), else the thesis order.
    #[default]
    Auto,
    /// Fig. 5.1: magnetometer, gyrometer against it, gyro-aided accelerometer.
    Thesis,
    /// Accelerometer norm-only, magnetometer, gyrometer against gravity directions in the accelerometer frame.
    AccelFirst,
}

impl ChainOrder {
    pub fn as_str(self) -> &'static str {
        match self {
            ChainOrder::Auto => "auto",
            ChainOrder::Thesis => "thesis",
            ChainOrder::AccelFirst => "accel-first",
        }
    }
}

impl std::str::FromStr for ChainOrder {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "auto" => Ok(ChainOrder::Auto),
            "thesis" => Ok(ChainOrder::Thesis),
            "accel-first" => Ok(ChainOrder::AccelFirst),
            other => Err(format!(
                "unknown order '{other}': use 'auto', 'thesis' or 'accel-first'"
            )),
        }
    }
}

/// Settings of each step, and the order.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct AllOptions {
    pub mag: MagOptions,
    pub gyro: GyroOptions,
    pub accel: AccelOptions,
    pub order: ChainOrder,
}

impl AllOptions {
    /// The same method for all three steps; the thesis's methods run in the thesis's order.
    pub fn with_method(method: Method) -> Self {
        let mut o = AllOptions::default();
        o.mag.method = method;
        o.gyro.method = method;
        o.accel.method = method;
        if method == Method::Thesis {
            o.order = ChainOrder::Thesis;
        }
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
    /// The order that ran (`Thesis` or `AccelFirst`, never `Auto`).
    pub order: ChainOrder,
    /// Why that order ran, in a sentence.
    pub order_reason: String,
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

/// Which order runs on `rec`, and why (a sentence).
fn resolve_order(rec: &Recording, opts: &AllOptions) -> (ChainOrder, String) {
    let poses = match (rec.acc.as_deref(), rec.gyr.as_deref()) {
        (Some(a), g) => {
            let p = detect_static(&rec.t_s, a, g, &opts.accel.static_options);
            distinct_poses(&p, DISTINCT_POSE_DEG)
        }
        (None, _) => 0,
    };
    match opts.order {
        ChainOrder::Thesis => (
            ChainOrder::Thesis,
            "thesis order (fig. 5.1: magnetometer, gyrometer, accelerometer), as asked".into(),
        ),
        ChainOrder::AccelFirst => (
            ChainOrder::AccelFirst,
            format!("accelerometer first, as asked ({poses} distinct still poses; the norm-only form needs {NORM_ONLY_MIN_POSES})"),
        ),
        ChainOrder::Auto if rec.acc.is_none() || rec.gyr.is_none() => (
            ChainOrder::Thesis,
            "thesis order (fig. 5.1), because the recording lacks the accelerometer or the gyrometer that the accelerometer-first order starts from".into(),
        ),
        ChainOrder::Auto if poses >= NORM_ONLY_MIN_POSES => (
            ChainOrder::AccelFirst,
            format!("accelerometer first, because the recording holds {poses} distinct still poses (at least {NORM_ONLY_MIN_POSES}): the norm-only accelerometer needs no other sensor and defines the body frame, and the gyrometer is fitted to the gravity directions between the poses"),
        ),
        ChainOrder::Auto => (
            ChainOrder::Thesis,
            format!("thesis order (fig. 5.1: magnetometer, gyrometer, gyro-aided accelerometer), because the recording holds {poses} distinct still poses, fewer than the {NORM_ONLY_MIN_POSES} the norm-only accelerometer needs"),
        ),
    }
}

/// The magnetometer step (its own field norms; needs no other sensor).
fn mag_step(
    rec: &Recording,
    opts: &AllOptions,
    progress: &mut dyn Progress,
    lo: f64,
    hi: f64,
) -> Result<SensorCalibration, CalibrationError> {
    match rec.mag.as_deref() {
        Some(m) => calibrate_magnetometer(
            m,
            &opts.mag,
            &mut Scaled {
                inner: progress,
                lo,
                hi,
            },
        )
        .map(|r| r.calibration),
        None => Err(CalibrationError::NeedSensor("magnetometer")),
    }
}

/// The gyrometer step: the variants in `variants` tried in turn (the first that succeeds wins).
fn gyro_step(
    rec: &Recording,
    set: &CalibrationSet,
    opts: &AllOptions,
    variants: &[GyroVariant],
    progress: &mut dyn Progress,
    lo: f64,
    hi: f64,
) -> Result<GyroResult, CalibrationError> {
    if rec.gyr.is_none() {
        return Err(CalibrationError::NeedSensor("gyrometer"));
    }
    let mut gopts = opts.gyro.clone();
    let mut out = Err(CalibrationError::NeedSensor("magnetometer"));
    for &v in variants {
        gopts.variant = v;
        out = calibrate_gyrometer(
            rec,
            set.magnetometer.as_ref(),
            set.accelerometer.as_ref(),
            &gopts,
            &mut Scaled {
                inner: progress,
                lo,
                hi,
            },
        );
        if matches!(out, Ok(_) | Err(CalibrationError::Cancelled)) {
            break;
        }
    }
    out
}

/// The accelerometer step with the formulation `formulation` (or the options' one when that is not `Auto`).
fn accel_step(
    rec: &Recording,
    set: &CalibrationSet,
    opts: &AllOptions,
    formulation: Formulation,
    progress: &mut dyn Progress,
    lo: f64,
    hi: f64,
) -> Result<SensorCalibration, CalibrationError> {
    if rec.acc.is_none() {
        return Err(CalibrationError::NeedSensor("accelerometer"));
    }
    let mut aopts = opts.accel.clone();
    if aopts.formulation == Formulation::Auto {
        aopts.formulation = formulation;
    }
    calibrate_accelerometer(
        rec,
        set.gyrometer.as_ref(),
        &aopts,
        &mut Scaled {
            inner: progress,
            lo,
            hi,
        },
    )
    .map(|r| r.calibration)
}

/// Records a step: a success goes into the set; a cancel stops the chain.
fn record(
    set: &mut CalibrationSet,
    steps: &mut Vec<StepReport>,
    kind: SensorKind,
    outcome: Result<SensorCalibration, CalibrationError>,
) -> Result<(), CalibrationError> {
    if outcome == Err(CalibrationError::Cancelled) {
        return Err(CalibrationError::Cancelled);
    }
    if let Ok(c) = &outcome {
        set.set(c.clone());
    }
    steps.push(StepReport { kind, outcome });
    Ok(())
}

/// Puts the gyrometer step's lag estimates on the magnetometer's and accelerometer's calibrations.
fn attach_delays(set: &mut CalibrationSet, g: &GyroResult) {
    if let (Some(m), Some(d)) = (set.magnetometer.as_mut(), g.mag_delay) {
        m.delay = Some(d.into());
    }
    if let (Some(a), Some(d)) = (set.accelerometer.as_mut(), g.acc_delay) {
        a.delay = Some(d.into());
    }
}

/// Runs the three calibrations in the order of `opts.order` (see the module). `prior` calibrations (e.g. from a
/// file) are used where the recording cannot give one (a recording without magnetometer data can still use a
/// prior magnetometer calibration for the gyrometer step). Fails only when no step succeeds (with the first
/// step's error), or when cancelled.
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
    let (mut order, mut order_reason) = resolve_order(rec, opts);

    if order == ChainOrder::AccelFirst {
        // 1. Accelerometer from norms alone: it needs no other sensor.
        let acc = accel_step(
            rec,
            &CalibrationSet::default(),
            opts,
            Formulation::NormOnly,
            progress,
            0.0,
            0.3,
        );
        if acc.is_err() && opts.order == ChainOrder::Auto {
            if acc == Err(CalibrationError::Cancelled) {
                return Err(CalibrationError::Cancelled);
            }
            order = ChainOrder::Thesis;
            order_reason = format!(
                "thesis order (fig. 5.1), because the accelerometer-first order's norm-only accelerometer failed ({})",
                acc.as_ref().err().map(|e| e.to_string()).unwrap_or_default()
            );
        } else {
            record(&mut set, &mut steps, SensorKind::Accelerometer, acc)?;
            // 2. Magnetometer from its own norms.
            let mag = mag_step(rec, opts, progress, 0.3, 0.6);
            record(&mut set, &mut steps, SensorKind::Magnetometer, mag)?;
            // 3. Gyrometer in the accelerometer's frame (gravity between poses), else against the magnetometer.
            let mut variants = vec![GyroVariant::Gravity];
            if set.magnetometer.is_some() && rec.mag.is_some() {
                variants.push(GyroVariant::Magnetometer);
            }
            variants.push(GyroVariant::StaticBias);
            let gyro = gyro_step(rec, &set, opts, &variants, progress, 0.6, 1.0);
            if let Ok(g) = &gyro {
                attach_delays(&mut set, g);
                let frame = if g.calibration.meta.method.contains("gravity") {
                    "T_g is relative to the accelerometer frame".to_string()
                } else {
                    format!(
                        "the gyrometer could not use gravity (fewer than {GRAVITY_MIN_POSES} joined poses), so T_g is relative to the magnetometer frame"
                    )
                };
                order_reason = format!("{order_reason}; {frame}");
            }
            let in_accel_frame = gyro
                .as_ref()
                .is_ok_and(|g| g.calibration.meta.method.contains("gravity"));
            record(
                &mut set,
                &mut steps,
                SensorKind::Gyrometer,
                gyro.map(|r| r.calibration),
            )?;
            // 4. The magnetometer's field-norm gauge (a symmetric K) turned into the accelerometer's frame,
            // through the gyro's rotations between the poses (`frame_consistency::magnetometer_alignment`).
            if in_accel_frame {
                if let Some((r, angle)) =
                    magnetometer_alignment(rec, &set, &opts.accel.static_options)
                {
                    if let Some(m) = set.magnetometer.as_mut() {
                        if let Ok(model) =
                            SensorModel::try_new(m.model.t * r.transpose(), m.model.bias)
                        {
                            m.model = model;
                            m.meta.notes.push_str(&format!(
                                "; turned {angle:.2} deg into the accelerometer's frame (through the gyro's rotations between the still poses)"
                            ));
                            order_reason = format!(
                                "{order_reason}; the magnetometer turned {angle:.2} deg into the accelerometer frame"
                            );
                        }
                    }
                }
            }
        }
    }

    if order == ChainOrder::Thesis {
        // 1. Magnetometer.
        let mag = mag_step(rec, opts, progress, 0.0, 0.4);
        record(&mut set, &mut steps, SensorKind::Magnetometer, mag)?;
        // 2. Gyrometer, with the magnetometer calibration when there is one.
        let variants: Vec<GyroVariant> = if opts.gyro.method == Method::Thesis {
            vec![opts.gyro.variant]
        } else if set.magnetometer.is_some() && rec.mag.is_some() {
            vec![
                opts.gyro.variant,
                GyroVariant::Gravity,
                GyroVariant::StaticBias,
            ]
        } else {
            vec![GyroVariant::Gravity, GyroVariant::StaticBias]
        };
        let gyro = gyro_step(rec, &set, opts, &variants, progress, 0.4, 0.7);
        let delays = gyro.as_ref().ok().cloned();
        record(
            &mut set,
            &mut steps,
            SensorKind::Gyrometer,
            gyro.map(|r| r.calibration),
        )?;
        // 3. Accelerometer, with the gyrometer calibration (gyro-aided when the poses are linked).
        let acc = accel_step(rec, &set, opts, Formulation::Auto, progress, 0.7, 1.0);
        record(&mut set, &mut steps, SensorKind::Accelerometer, acc)?;
        if let Some(mut g) = delays {
            // The accelerometer was calibrated after the gyrometer: its lag is estimated now.
            if let (None, Some(d)) = (g.acc_delay, opts.gyro.delay.as_ref()) {
                if opts.gyro.method == Method::Improved {
                    g.acc_delay = estimate_delays(
                        rec,
                        &g.calibration.model,
                        set.magnetometer.as_ref(),
                        set.accelerometer.as_ref(),
                        d,
                    )
                    .1
                    .ok();
                }
            }
            attach_delays(&mut set, &g);
        }
    }

    // The steps report the calibrations as they ended in the set (with the delays attached).
    for s in steps.iter_mut() {
        if let (Ok(c), Some(final_cal)) = (&mut s.outcome, set.get(s.kind)) {
            *c = final_cal.clone();
        }
    }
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
    // Whether the set's sensors agree on one body frame (needs two or more still poses).
    set.frame_check = check_frames(rec, &set, &opts.accel.static_options).ok();
    Ok(AllResult {
        set,
        steps,
        order,
        order_reason,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::sensor_delay::DelayOptions;
    use crate::progress::Silent;
    use crate::simulation::{simulate, Distortions, Noise, Scenario, SimConfig};
    use nalgebra::Matrix3;

    /// ||T T^T - T0 T0^T|| / ||T0 T0^T|| (Frobenius): the part of T_a that norms can see.
    fn ttt_rel(t: &Matrix3<f64>, t0: &Matrix3<f64>) -> f64 {
        (t * t.transpose() - t0 * t0.transpose()).norm() / (t0 * t0.transpose()).norm()
    }

    /// Every sensor distorted (`Distortions::thesis`), datasheet noise, 200 Hz, 12 still poses, the magnetometer
    /// 15 ms and the accelerometer 7 ms late. Auto runs accelerometer first; the thesis order on the same
    /// recordings for comparison.
    ///
    /// Bound on T_g (max entry, in the accelerometer frame), from the error budget of the gravity fit: each leg's
    /// end directions carry the pose means' noise (0.042 m/s^2 / sqrt(~700) = 1.6e-4 rad) and the accelerometer
    /// calibration's (T T^T within 5e-4), the gyro's angle random walk over a 6 s leg is 0.01 deg/s/sqrt(Hz) x
    /// sqrt(6 s) = 4.3e-4 rad; about 7e-4 rad per leg on turns of 1-2 rad, 22 equations for 9 unknowns: about
    /// 1e-3 on T_g. Held to 3e-3. bias_g: the still means of 12 x ~700 samples of 0.0025 rad/s noise, 3e-5 rad/s;
    /// held to 2e-4 rad/s.
    #[test]
    fn twelve_poses_run_accelerometer_first_and_recover_the_lags() {
        let mut first = Vec::new();
        let mut thesis = Vec::new();
        for seed in 1..=3 {
            let mut cfg = SimConfig::preset(Scenario::StaticPoses { n: 12 }, seed);
            cfg.distortions = Distortions::thesis();
            cfg.noise = Noise::Datasheet;
            cfg.mag_lag_s = 0.015;
            cfg.acc_lag_s = 0.007;
            let sim = simulate(&cfg).unwrap();
            let d = &sim.truth.distortions;
            // Eq. 6.1's gyro samples are interval means (`Scenario::gyro_stamp`): told so, the lags are the
            // simulator's; read as instant samples they would be half a sample (2.5 ms) less.
            let mut all_opts = AllOptions::default();
            all_opts.gyro.delay = Some(DelayOptions {
                gyro_stamp: cfg.scenario.gyro_stamp(),
                ..DelayOptions::default()
            });
            let r = calibrate_all(&sim.recording, None, &all_opts, &mut Silent).unwrap();
            assert_eq!(r.order, ChainOrder::AccelFirst, "{}", r.order_reason);
            assert!(
                r.order_reason.contains("12 distinct still poses")
                    && r.order_reason
                        .contains("relative to the accelerometer frame"),
                "{}",
                r.order_reason
            );
            assert_eq!(
                r.steps.iter().map(|s| s.kind).collect::<Vec<_>>(),
                [
                    SensorKind::Accelerometer,
                    SensorKind::Magnetometer,
                    SensorKind::Gyrometer
                ]
            );
            let a = r.set.accelerometer.as_ref().unwrap();
            let g = r.set.gyrometer.as_ref().unwrap();
            let m = r.set.magnetometer.as_ref().unwrap();
            let rel = ttt_rel(&a.model.t, &d.acc.t);
            // The accelerometer's frame: the body turned by Q = T_a,est^-1 T_a (a rotation), and T_g,est Q = T_g.
            let q = a.model.t.try_inverse().unwrap() * d.acc.t;
            assert!((q.transpose() * q - Matrix3::identity()).abs().max() < 2e-3);
            let tg = (g.model.t * q - d.gyr.t).abs().max();
            let bg = (g.model.bias - d.gyr.bias).abs().max();
            let (ml, al) = (m.delay.unwrap(), a.delay.unwrap());
            println!(
                "seed {seed}: accel first: T_a T_a^T rel {rel:.2e}, T_g {tg:.2e}, bias_g {bg:.2e} rad/s, mag lag {:.2} +- {:.2} ms, acc lag {:.2} +- {:.2} ms",
                ml.lag_s * 1e3, ml.std_s * 1e3, al.lag_s * 1e3, al.std_s * 1e3
            );
            assert!(rel < 1e-3, "T_a T_a^T relative error {rel}");
            assert!(tg < 3e-3 && bg < 2e-4, "T_g {tg}, bias_g {bg}");
            assert!((ml.lag_s - 0.015).abs() < 1e-3, "{ml:?}");
            assert!((al.lag_s - 0.007).abs() < 1e-3, "{al:?}");
            assert!(ml.std_s > 0.0 && ml.std_s < 2e-3 && al.std_s < 2e-3);
            first.push(rel);

            let opts = AllOptions {
                order: ChainOrder::Thesis,
                ..all_opts.clone()
            };
            let t = calibrate_all(&sim.recording, None, &opts, &mut Silent).unwrap();
            assert_eq!(t.order, ChainOrder::Thesis);
            assert_eq!(t.steps[0].kind, SensorKind::Magnetometer);
            let rel_t = ttt_rel(&t.set.accelerometer.as_ref().unwrap().model.t, &d.acc.t);
            let tl = |c: Option<&SensorCalibration>| c.and_then(|c| c.delay).unwrap().lag_s;
            let (tm, ta) = (
                tl(t.set.magnetometer.as_ref()),
                tl(t.set.accelerometer.as_ref()),
            );
            println!(
                "seed {seed}: thesis order: T_a T_a^T rel {rel_t:.2e}, mag lag {:.2} ms, acc lag {:.2} ms; explained: {:?}",
                tm * 1e3,
                ta * 1e3,
                g.meta.quality.iter().filter(|(k, _)| k.ends_with("explained")).collect::<Vec<_>>()
            );
            assert!((tm - 0.015).abs() < 1e-3 && (ta - 0.007).abs() < 1e-3);
            thesis.push(rel_t);
        }
        let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
        assert!(
            mean(&first) < mean(&thesis),
            "accelerometer first {first:?} vs thesis order {thesis:?}"
        );
    }

    /// Six poses are too few for the norm-only accelerometer: Auto keeps the thesis order and says why.
    #[test]
    fn six_poses_keep_the_thesis_order() {
        let mut cfg = SimConfig::preset(Scenario::StaticPoses { n: 6 }, 2);
        cfg.noise = Noise::Datasheet;
        let sim = simulate(&cfg).unwrap();
        let r = calibrate_all(&sim.recording, None, &AllOptions::default(), &mut Silent).unwrap();
        assert_eq!(r.order, ChainOrder::Thesis);
        assert!(
            r.order_reason
                .contains("6 distinct still poses, fewer than the 9"),
            "{}",
            r.order_reason
        );
        assert_eq!(r.steps[0].kind, SensorKind::Magnetometer);
    }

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
        assert_eq!(r.order, ChainOrder::Thesis, "{}", r.order_reason);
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
