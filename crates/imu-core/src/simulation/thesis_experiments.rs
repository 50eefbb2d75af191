//! The runs of the thesis's chapter 6 experiments on the simulator's presets, in one place: 6.3.1
//! (magnetometer EKF, 5.1.2), 6.3.2 (gyrometer EKF against the magnetometer, 5.1.3, Eq. 5.21-5.27), 6.3.3
//! (accelerometer particle swarm, 5.1.1, Eq. 5.8) and 6.4 (gravity removal and double integration, 5.2-5.5).
//! Each simulates its preset, runs the thesis's method as written and the improved method, and keeps the
//! truth, the estimates, passes, wall time and why a run failed. `imu-lab reproduce`
//! (docs/thesis-reproduction.md) formats tables from them; `thesis_figures` draws figures 6.1-6.12 from them.
//!
//! Time: `std::time::Instant` panics on wasm32 and these runs also run in the browser's worker, so the
//! caller passes a `Clock` (the CLI a wall clock, the worker `NoClock`).

use crate::calibration::accel_calibration::{calibrate_accelerometer, AccelOptions, Formulation};
use crate::calibration::gyro_calibration::{calibrate_gyrometer, GyroOptions};
use crate::calibration::mag_calibration::{
    calibrate_magnetometer, printed_start_distance_ut, MagOptions,
};
use crate::calibration::mag_ekf::MagEkfStart;
use crate::calibration::{
    CalibrationError, CalibrationMeta, Method, SensorCalibration, SensorKind, SensorModel,
};
use crate::navigation::position::{track, TrackMethod, TrackOptions};
use crate::progress::{Progress, Silent};
use crate::simulation::{
    simulate, Distortions, Noise, Scenario, SimConfig, Simulated, HELSINKI_FIELD_UT,
};
use nalgebra::{Matrix3, Vector3};

/// A clock the caller supplies: seconds from any fixed origin, or `None` where there is none.
pub trait Clock {
    fn now_s(&self) -> Option<f64>;
}

/// No clock (the browser's worker): every `elapsed_s` is `None`.
#[derive(Debug, Default, Clone, Copy)]
pub struct NoClock;

impl Clock for NoClock {
    fn now_s(&self) -> Option<f64> {
        None
    }
}

/// Which runs to make; the defaults are those of `imu-lab reproduce`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ExperimentOptions {
    /// Simulation seed (reproduce: 1).
    pub seed: u64,
    /// Passes of the thesis magnetometer EKF (6.3.1: 300).
    pub mag_passes: usize,
    /// Passes of the thesis gyrometer EKF (6.3.2: "a large number", its bias settling after 1000).
    pub gyro_passes: usize,
    /// Also run 6.3.1's EKF from x0 as printed (zero bias), which diverges on 6.3.1's own distortion (the
    /// tables show it; the figures do not draw it).
    pub mag_printed_start: bool,
}

impl Default for ExperimentOptions {
    fn default() -> Self {
        ExperimentOptions {
            seed: 1,
            mag_passes: 300,
            gyro_passes: 1000,
            mag_printed_start: true,
        }
    }
}

/// Why the experiments could not be run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExperimentError {
    #[error("the simulation of {0} failed: {1}")]
    Simulation(&'static str, String),
    #[error("cancelled")]
    Cancelled,
}

/// What one calibration method returned.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// measured = T . true + bias, in the sensor's unit (the thesis gyro EKF's bias_g is in uT: Eq. 5.23 adds
    /// it to the magnetometer vector). The magnetometer's and the norm-only PSO's T only up to a rotation.
    pub model: SensorModel,
    /// Passes over the data, or solver iterations (PSO plus LM, LM).
    pub passes: usize,
    /// RMS of the method's fit residual in the unit its cost compares (gyrometer: uT), where it reports one.
    pub residual_rms: Option<f64>,
    /// Wall time of the calibration, s (`None` without a clock).
    pub elapsed_s: Option<f64>,
}

/// A method's estimate, or why it gave none (the calibration's error, a sentence).
pub type Run = Result<Estimate, String>;

/// 6.3.1: the magnetometer, preset `Thesis631` (20000 tumbling samples at 200 Hz, 20 dB SNR).
#[derive(Debug, Clone, PartialEq)]
pub struct MagExperiment {
    /// The recording and its truth.
    pub sim: Simulated,
    /// The simulated distortion: T_c (dimensionless) and bias_c (uT).
    pub truth: SensorModel,
    /// The thesis EKF (R = 1e6, Q = 1e-8 I, M0 = 1e-4 I), started at the data centroid with K0 scaled to the
    /// field (deviation: the printed start diverges here, see `thesis_as_printed`).
    pub thesis_centroid: Run,
    /// The thesis EKF from x0 as printed; `None` unless `ExperimentOptions::mag_printed_start`.
    pub thesis_as_printed: Option<Run>,
    /// The improved method: adjusted least-squares ellipsoid fit in the symmetric gauge.
    pub improved: Run,
    /// |K (0 - bias_m)| of the ellipsoid fit, uT: above the field B the printed start (zero bias) lies outside
    /// the data ellipsoid.
    pub printed_start_distance_ut: Result<f64, String>,
}

/// 6.3.2: the gyrometer against the magnetometer, preset `Thesis632` (20000 rotation samples, 20 dB).
#[derive(Debug, Clone, PartialEq)]
pub struct GyroExperiment {
    /// The recording and its truth.
    pub sim: Simulated,
    /// The simulated distortion: S_g (= T_g, dimensionless) and bias_g (rad/s).
    pub truth: SensorModel,
    /// The magnetometer taken as calibrated with its true model (6.3.2 uses "the calibrated magnetometer").
    pub mag: SensorCalibration,
    /// The thesis EKF of Eq. 5.21-5.27 (R = 1e8 I3, Q = 1e-10 I12); its bias_g in uT.
    pub thesis: Run,
    /// The improved fit: w = T_g^-1 (w_m - bias_g) rotates the calibrated magnetometer (Levenberg-Marquardt).
    pub improved: Run,
}

/// 6.3.3: the accelerometer on still poses at 1000 Hz (see `poses`).
#[derive(Debug, Clone, PartialEq)]
pub struct AccelExperiment {
    /// The six still poses of preset `Thesis633`, recording and truth.
    pub six: Simulated,
    /// The simulated distortion: T_a (dimensionless) and bias_a (m/s^2).
    pub truth: SensorModel,
    /// The thesis PSO (1000 particles, 12 parameters within +-2, x0 = identity / zero) on the six poses: its
    /// norm cost needs 9 or more, so it refuses.
    pub thesis_six: Run,
    /// The thesis PSO on 12 still poses (same seed, same distortions and noise).
    pub thesis_twelve: Run,
    /// The improved gyro-aided fit (Eq. 5.30's T_a^g, the calibrated gyro linking the six poses).
    pub improved: Run,
}

/// One track of 6.4.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracked {
    /// World position per sample, m.
    pub position_m: Vec<Vector3<f64>>,
    /// Largest |estimate - truth| over the run, m.
    pub max_error_m: f64,
    /// Wall time of the track, s (`None` without a clock).
    pub elapsed_s: Option<f64>,
}

/// 6.4 at one noise level: the 1 m stop-and-go (3 legs, 200 Hz) tracked both ways with `track`'s hand-held
/// settings, sensors already calibrated.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceRun {
    /// The noise added.
    pub noise: Noise,
    /// The recording and its truth.
    pub sim: Simulated,
    /// The thesis pipeline: gravity removal and double integration (5.2-5.5).
    pub thesis: Result<Tracked, String>,
    /// The improved method: the zero-velocity error-state filter.
    pub zupt: Result<Tracked, String>,
}

/// 6.4: noise-free first, then the MPU-9250's datasheet noise.
#[derive(Debug, Clone, PartialEq)]
pub struct DistanceExperiment {
    pub runs: Vec<DistanceRun>,
}

/// All four experiments of chapter 6.
#[derive(Debug, Clone, PartialEq)]
pub struct ThesisExperiments {
    pub mag: MagExperiment,
    pub gyro: GyroExperiment,
    pub accel: AccelExperiment,
    pub distance: DistanceExperiment,
}

/// 6.3.1's printed estimate: K_est (dimensionless) and bias_m (uT).
pub fn printed_631() -> SensorModel {
    SensorModel {
        t: Matrix3::new(
            1.389, 0.014, -0.048, 0.015, 0.985, -0.094, 0.041, -0.028, 0.832,
        ),
        bias: Vector3::new(-21.658, 10.859, -49.891),
    }
}

/// 6.3.2's printed S_g and bias_g (no unit printed), which 6.3.3 prints again as T and bias_a.
pub fn printed_632() -> SensorModel {
    SensorModel {
        t: Matrix3::new(
            1.1785, 0.0091, -0.0404, -0.091, 0.9824, 0.0894, 0.3996, 0.0297, 0.7129,
        ),
        bias: Vector3::new(2.4952, 1.0556, -3.1352),
    }
}

/// Forwards a sub-step's progress into `[lo, hi]` of the whole job.
struct Scaled<'a> {
    inner: &'a mut dyn Progress,
    lo: f64,
    hi: f64,
    label: &'static str,
}

impl Progress for Scaled<'_> {
    fn report(&mut self, fraction: f64, stage: &str) -> bool {
        let f = self.lo + (self.hi - self.lo) * fraction.clamp(0.0, 1.0);
        self.inner.report(f, &format!("{}: {stage}", self.label))
    }
}

fn sim(cfg: &SimConfig, what: &'static str) -> Result<Simulated, ExperimentError> {
    simulate(cfg).map_err(|e| ExperimentError::Simulation(what, e.to_string()))
}

/// Seconds between two readings of the clock.
fn elapsed(t0: Option<f64>, clock: &dyn Clock) -> Option<f64> {
    Some(clock.now_s()? - t0?)
}

/// Runs one calibration under the clock; a cancellation stops the experiments, any other error is the run's.
fn timed<R>(
    clock: &dyn Clock,
    calibrate: impl FnOnce() -> Result<R, CalibrationError>,
    fields: impl FnOnce(R) -> (SensorModel, usize, Option<f64>),
) -> Result<Run, ExperimentError> {
    let t0 = clock.now_s();
    let r = calibrate();
    let elapsed_s = elapsed(t0, clock);
    match r {
        Ok(r) => {
            let (model, passes, residual_rms) = fields(r);
            Ok(Ok(Estimate {
                model,
                passes,
                residual_rms,
                elapsed_s,
            }))
        }
        Err(CalibrationError::Cancelled) => Err(ExperimentError::Cancelled),
        Err(e) => Ok(Err(e.to_string())),
    }
}

/// 6.3.1. Progress 0..0.15 (the thesis EKF).
pub fn mag_631(
    o: &ExperimentOptions,
    p: &mut dyn Progress,
    clock: &dyn Clock,
) -> Result<MagExperiment, ExperimentError> {
    let s = sim(&SimConfig::preset(Scenario::Thesis631, o.seed), "6.3.1")?;
    let truth = s.truth.distortions.mag;
    let mag = s.recording.mag.as_deref().ok_or_else(|| {
        ExperimentError::Simulation("6.3.1", "the preset has no magnetometer".into())
    })?;
    let thesis = |start| MagOptions {
        method: Method::Thesis,
        max_passes: o.mag_passes,
        ekf_start: start,
        ..MagOptions::default()
    };
    let centroid_hi = if o.mag_printed_start { 0.075 } else { 0.15 };
    let mut sp = Scaled {
        inner: p,
        lo: 0.0,
        hi: centroid_hi,
        label: "6.3.1 thesis EKF",
    };
    let thesis_centroid = timed(
        clock,
        || calibrate_magnetometer(mag, &thesis(MagEkfStart::Centroid), &mut sp),
        |r| (r.calibration.model, r.passes, None),
    )?;
    let thesis_as_printed = if o.mag_printed_start {
        let mut sp = Scaled {
            inner: p,
            lo: centroid_hi,
            hi: 0.15,
            label: "6.3.1 thesis EKF, printed start",
        };
        Some(timed(
            clock,
            || calibrate_magnetometer(mag, &thesis(MagEkfStart::AsPrinted), &mut sp),
            |r| (r.calibration.model, r.passes, None),
        )?)
    } else {
        None
    };
    let improved = timed(
        clock,
        || calibrate_magnetometer(mag, &MagOptions::default(), &mut Silent),
        |r| (r.calibration.model, r.passes, None),
    )?;
    let printed_start_distance_ut =
        printed_start_distance_ut(mag, HELSINKI_FIELD_UT).map_err(|e| e.to_string());
    Ok(MagExperiment {
        sim: s,
        truth,
        thesis_centroid,
        thesis_as_printed,
        improved,
        printed_start_distance_ut,
    })
}

/// 6.3.2. Progress 0.15..0.95 (the thesis EKF to 0.9, the improved fit to 0.95).
pub fn gyro_632(
    o: &ExperimentOptions,
    p: &mut dyn Progress,
    clock: &dyn Clock,
) -> Result<GyroExperiment, ExperimentError> {
    let s = sim(&SimConfig::preset(Scenario::Thesis632, o.seed), "6.3.2")?;
    let truth = s.truth.distortions.gyr;
    let mag = SensorCalibration::new(
        SensorKind::Magnetometer,
        s.truth.distortions.mag,
        CalibrationMeta::default(),
    );
    let mut thesis_opts = GyroOptions {
        method: Method::Thesis,
        ..GyroOptions::default()
    };
    thesis_opts.ekf.passes = o.gyro_passes;
    let fields = |r: crate::calibration::gyro_calibration::GyroResult| {
        (r.calibration.model, r.passes, Some(r.residual_rms))
    };
    let mut sp = Scaled {
        inner: p,
        lo: 0.15,
        hi: 0.9,
        label: "6.3.2 thesis EKF",
    };
    let thesis = timed(
        clock,
        || calibrate_gyrometer(&s.recording, Some(&mag), None, &thesis_opts, &mut sp),
        fields,
    )?;
    let mut sp = Scaled {
        inner: p,
        lo: 0.9,
        hi: 0.95,
        label: "6.3.2 improved",
    };
    let improved = timed(
        clock,
        || {
            calibrate_gyrometer(
                &s.recording,
                Some(&mag),
                None,
                &GyroOptions::default(),
                &mut sp,
            )
        },
        fields,
    )?;
    Ok(GyroExperiment {
        sim: s,
        truth,
        mag,
        thesis,
        improved,
    })
}

/// 6.3.3's still poses: `n` of them (6: preset `Thesis633`), the thesis's distortions, 1000 Hz so that a
/// pose's mean reaches the 1e-3 the entries need (the thesis does not print its rate; 6.3.3's 4 s poses give
/// 4000 samples), 20 dB SNR on the accelerometer and the gyrometer at datasheet noise (it is taken as
/// calibrated).
pub fn poses(n: usize, seed: u64) -> Result<Simulated, ExperimentError> {
    poses_with_noise(n, Noise::SnrDb(20.0), seed)
}

/// `poses` with the accelerometer at `acc_noise` (the gyrometer stays at datasheet noise, same motion).
pub fn poses_with_noise(
    n: usize,
    acc_noise: Noise,
    seed: u64,
) -> Result<Simulated, ExperimentError> {
    let scenario = if n == 6 {
        Scenario::Thesis633
    } else {
        Scenario::StaticPoses { n }
    };
    let mut cfg = SimConfig::preset(scenario, seed);
    cfg.distortions = Distortions::thesis();
    cfg.rate_hz = 1000.0;
    cfg.noise = acc_noise;
    let mut s = sim(&cfg, "6.3.3")?;
    cfg.noise = Noise::Datasheet;
    s.recording.gyr = sim(&cfg, "6.3.3")?.recording.gyr;
    Ok(s)
}

/// 6.3.3. Progress 0.95..0.98 (the thesis PSO on 12 poses).
pub fn accel_633(
    o: &ExperimentOptions,
    p: &mut dyn Progress,
    clock: &dyn Clock,
) -> Result<AccelExperiment, ExperimentError> {
    let six = poses(6, o.seed)?;
    let truth = six.truth.distortions.acc;
    let true_gyro = |s: &Simulated| {
        SensorCalibration::new(
            SensorKind::Gyrometer,
            s.truth.distortions.gyr,
            CalibrationMeta::default(),
        )
    };
    let gyro = true_gyro(&six);
    let thesis = AccelOptions {
        method: Method::Thesis,
        ..AccelOptions::default()
    };
    let fields = |r: crate::calibration::accel_calibration::AccelResult| {
        (r.calibration.model, r.passes, Some(r.residual_rms))
    };
    // Silent: on six poses the norm cost refuses before its first iteration.
    let thesis_six = timed(
        clock,
        || calibrate_accelerometer(&six.recording, Some(&gyro), &thesis, &mut Silent),
        fields,
    )?;
    let twelve = poses(12, o.seed)?;
    let gyro12 = true_gyro(&twelve);
    let mut sp = Scaled {
        inner: p,
        lo: 0.95,
        hi: 0.98,
        label: "6.3.3 thesis PSO",
    };
    let thesis_twelve = timed(
        clock,
        || calibrate_accelerometer(&twelve.recording, Some(&gyro12), &thesis, &mut sp),
        fields,
    )?;
    let improved_opts = AccelOptions {
        formulation: Formulation::GyroAided,
        ..AccelOptions::default()
    };
    let improved = timed(
        clock,
        || calibrate_accelerometer(&six.recording, Some(&gyro), &improved_opts, &mut Silent),
        fields,
    )?;
    Ok(AccelExperiment {
        six,
        truth,
        thesis_six,
        thesis_twelve,
        improved,
    })
}

/// 6.4: the 1 m stop-and-go (3 legs) noise-free and at datasheet noise, each tracked by the thesis pipeline
/// and by the zero-velocity filter.
pub fn distance_64(
    o: &ExperimentOptions,
    clock: &dyn Clock,
) -> Result<DistanceExperiment, ExperimentError> {
    let mut runs = Vec::new();
    for noise in [Noise::None, Noise::Datasheet] {
        let s = sim(
            &SimConfig {
                scenario: Scenario::StopAndGo {
                    distance_m: 1.0,
                    legs: 3,
                },
                noise,
                seed: o.seed,
                ..SimConfig::default()
            },
            "6.4",
        )?;
        let run = |method| {
            let opts = TrackOptions {
                method,
                ..TrackOptions::hand_held()
            };
            let t0 = clock.now_s();
            let t = track(&s.recording, None, &opts, &mut Silent).map_err(|e| e.to_string())?;
            let elapsed_s = elapsed(t0, clock);
            let max_error_m = t
                .position_m
                .iter()
                .zip(&s.truth.position_m)
                .map(|(e, t)| (e - t).norm())
                .fold(0.0, f64::max);
            Ok(Tracked {
                position_m: t.position_m,
                max_error_m,
                elapsed_s,
            })
        };
        let thesis = run(TrackMethod::Thesis);
        let zupt = run(TrackMethod::Zupt);
        runs.push(DistanceRun {
            noise,
            sim: s,
            thesis,
            zupt,
        });
    }
    Ok(DistanceExperiment { runs })
}

/// The four experiments. Progress runs 0..1 over them (the thesis gyro EKF is most of it); a `false` from
/// `progress` stops with `ExperimentError::Cancelled`.
pub fn thesis_experiments(
    o: &ExperimentOptions,
    progress: &mut dyn Progress,
    clock: &dyn Clock,
) -> Result<ThesisExperiments, ExperimentError> {
    let mag = mag_631(o, progress, clock)?;
    let gyro = gyro_632(o, progress, clock)?;
    let accel = accel_633(o, progress, clock)?;
    if !progress.report(0.98, "6.4 thesis pipeline") {
        return Err(ExperimentError::Cancelled);
    }
    let distance = distance_64(o, clock)?;
    progress.report(1.0, "done");
    Ok(ThesisExperiments {
        mag,
        gyro,
        accel,
        distance,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulation::gauge_alignment::{ktk_error, ttt_error};
    use std::cell::Cell;

    /// A clock that advances 0.5 s each time it is read.
    struct Ticks(Cell<f64>);

    impl Clock for Ticks {
        fn now_s(&self) -> Option<f64> {
            self.0.set(self.0.get() + 0.5);
            Some(self.0.get())
        }
    }

    #[test]
    fn few_pass_runs_keep_truth_estimates_failures_and_the_callers_time() {
        let o = ExperimentOptions {
            mag_passes: 20,
            gyro_passes: 3,
            ..ExperimentOptions::default()
        };
        let clock = Ticks(Cell::new(0.0));
        let e = thesis_experiments(&o, &mut Silent, &clock).unwrap();
        // 6.3.1: the ALS fit meets 0.5 % on K^T K and 0.1 uT on the bias (README); the printed start is
        // outside the data ellipsoid (|K (0 - bias_m)| > B = 52.09 uT).
        let imp = e.mag.improved.as_ref().unwrap();
        assert!(ktk_error(&imp.model.t, &e.mag.truth.t) < 0.005);
        assert!((imp.model.bias - e.mag.truth.bias).amax() < 0.1);
        assert_eq!(imp.elapsed_s, Some(0.5));
        assert!(e.mag.thesis_as_printed.is_some());
        let d = *e.mag.printed_start_distance_ut.as_ref().unwrap();
        assert!(d > HELSINKI_FIELD_UT, "{d}");
        assert_eq!(e.mag.thesis_centroid.as_ref().unwrap().passes, 20);
        // 6.3.2: the improved fit recovers S_g,x = 1.76 to 0.01; the thesis EKF reports its residual (uT).
        let g = e.gyro.improved.as_ref().unwrap();
        assert!((g.model.t[(0, 0)] - 1.76).abs() < 0.01, "{}", g.model.t);
        assert!(e.gyro.thesis.as_ref().unwrap().residual_rms.unwrap() > 0.0);
        // 6.3.3: the norm-only PSO refuses six poses and says how many more it needs; on 12 it runs.
        let why = e.accel.thesis_six.as_ref().unwrap_err();
        assert!(why.contains("at least 9"), "{why}");
        let t12 = e.accel.thesis_twelve.as_ref().unwrap();
        assert!(ttt_error(&t12.model.t, &e.accel.truth.t).is_finite());
        let a = e.accel.improved.as_ref().unwrap();
        assert!((a.model.t - e.accel.truth.t).amax() < 0.01, "{}", a.model.t);
        // 6.4: noise-free the thesis pipeline stays within 2 cm; the filter within 1 cm of the 1 m legs.
        let clean = &e.distance.runs[0];
        assert_eq!(clean.noise, Noise::None);
        assert!(clean.thesis.as_ref().unwrap().max_error_m < 0.02);
        assert!(clean.zupt.as_ref().unwrap().max_error_m < 0.01);
        let noisy = &e.distance.runs[1];
        assert!(
            noisy.thesis.as_ref().unwrap().max_error_m > clean.thesis.as_ref().unwrap().max_error_m
        );
    }

    #[test]
    fn without_the_printed_start_the_mag_ekf_is_not_run_and_no_clock_gives_no_time() {
        let o = ExperimentOptions {
            mag_passes: 5,
            mag_printed_start: false,
            ..ExperimentOptions::default()
        };
        let m = mag_631(&o, &mut Silent, &NoClock).unwrap();
        assert!(m.thesis_as_printed.is_none());
        assert_eq!(m.improved.as_ref().unwrap().elapsed_s, None);
        let e = accel_633(&o, &mut |_: f64, _: &str| false, &NoClock).unwrap_err();
        assert_eq!(e, ExperimentError::Cancelled);
    }
}
