//! Seedable synthetic recordings (thesis 6.1-6.3): a motion (angle signals of 6.2 or any `Trajectory`),
//! the true sensor signals it produces, each sensor's distortion and white Gaussian noise.
//!
//! Frames: the world is z up (x east, y north); gravity g_world = (0, 0, -9.80665) m/s^2, so at rest
//! the specific force is f_body = R^T (a_world - g_world) = (0, 0, +9.80665) when the body z axis is up,
//! as `Recording` expects. Orientation is body->world (see `rotation`).
//!
//! Adding a scenario written elsewhere (e.g. `stop_and_go.rs`): implement `Trajectory` and either pass it
//! as `Scenario::Custom`, or add a variant with a match arm in `Scenario::motion`.

pub mod angle_signal;
pub mod distortions;
pub mod gauge_alignment;
pub mod scripts;
pub mod stop_and_go;
pub mod thesis_experiments;
pub mod thesis_figures;
pub mod thesis_tables;
pub mod trajectory;

pub use angle_signal::{AngleSignal, Segment};
pub use distortions::Distortions;
pub use trajectory::{sample_trajectory, Motion, Trajectory};

use crate::io::recording::Recording;
use crate::math::rotation::small_angle_matrix;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use std::sync::Arc;
use thiserror::Error;

/// Standard gravity, m/s^2.
pub const G_MPS2: f64 = 9.80665;
/// Magnitude of the Earth's field in Helsinki used by the thesis (5.1.2), uT.
pub const HELSINKI_FIELD_UT: f64 = 52.0854;
/// Inclination (dip) of the field in Helsinki, deg (about 75 deg).
pub const HELSINKI_INCLINATION_DEG: f64 = 75.0;
/// Largest recording `simulate` makes (10 million samples).
pub const MAX_SAMPLES: usize = 10_000_000;

/// MPU-9250 accelerometer noise density (Table 1), ug/sqrt(Hz).
pub const ACC_NOISE_UG_PER_SQRT_HZ: f64 = 300.0;
/// MPU-9250 gyrometer noise density, deg/s/sqrt(Hz) (datasheet, cited in the issue).
pub const GYR_NOISE_DPS_PER_SQRT_HZ: f64 = 0.01;
/// AK8963 magnetometer noise, uT rms: its datasheet gives no density; 0.6 uT (4 LSB of 0.15 uT) is the
/// typical rms at 100 Hz and is used whatever the rate.
pub const MAG_NOISE_UT_RMS: f64 = 0.6;

/// The world-frame field in Helsinki: 52.0854 uT, pointing north and 75 deg down.
pub fn helsinki_field_ut() -> Vector3<f64> {
    let inc = HELSINKI_INCLINATION_DEG.to_radians();
    Vector3::new(0.0, inc.cos(), -inc.sin()) * HELSINKI_FIELD_UT
}

/// What moves the board.
#[derive(Clone)]
pub enum Scenario {
    /// Tumbling over the whole sphere for the config's duration (magnetometer calibration).
    Tumble,
    /// `n` distinct still poses of `scripts::POSE_HOLD_S` joined by `scripts::POSE_MOVE_S` rotations
    /// (accelerometer calibration). Its duration follows from n; the config's `duration_s` is not used.
    StaticPoses { n: usize },
    /// Turns about x, y, z and random axes at varying rates, with holds (gyrometer calibration).
    Rotations,
    /// 6.3.1: tumbling (use with `SimConfig::preset` for the thesis's 20000 samples, K, bias_m, 20 dB).
    Thesis631,
    /// 6.3.2: rotations (gyro), thesis S_g and bias_g with `SimConfig::preset`.
    Thesis632,
    /// 6.3.3: six still poses (accelerometer), thesis T and bias_a with `SimConfig::preset`.
    Thesis633,
    /// Thesis 6.6.4: by hand along a straight line on a table, `legs` moves of `distance_m` out and
    /// back with stops at the ends (`stop_and_go.rs`; its motion has its own length).
    StopAndGo { distance_m: f64, legs: usize },
    /// Any continuous trajectory (orientation and position; rates and specific force are derived).
    Custom(Arc<dyn Trajectory>),
}

impl std::fmt::Debug for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Scenario::Tumble => write!(f, "Tumble"),
            Scenario::StaticPoses { n } => write!(f, "StaticPoses {{ n: {n} }}"),
            Scenario::Rotations => write!(f, "Rotations"),
            Scenario::Thesis631 => write!(f, "Thesis631"),
            Scenario::Thesis632 => write!(f, "Thesis632"),
            Scenario::Thesis633 => write!(f, "Thesis633"),
            Scenario::StopAndGo { distance_m, legs } => {
                write!(f, "StopAndGo {{ distance_m: {distance_m}, legs: {legs} }}")
            }
            Scenario::Custom(t) => write!(f, "Custom({} s)", t.duration_s()),
        }
    }
}

impl Scenario {
    /// The instant a gyro sample of this scenario stands for (`sensor_delay::GyroStamp`): the angle-signal
    /// scenarios follow Eq. 6.1 (gyr(k) = Omega(k) / dt, the mean rate over (t_k-1, t_k], so the gyro reads half a
    /// sample late and a magnetometer "in step" leads it by dt/2); sampled trajectories read the rate at t_k.
    pub fn gyro_stamp(&self) -> crate::calibration::sensor_delay::GyroStamp {
        use crate::calibration::sensor_delay::GyroStamp;
        match self {
            Scenario::StopAndGo { .. } | Scenario::Custom(_) => GyroStamp::Instant,
            _ => GyroStamp::IntervalMean,
        }
    }

    /// The scenario named on the command line: tumble, static-poses[:N], rotations, thesis631,
    /// thesis632, thesis633.
    pub fn from_name(name: &str) -> Result<Scenario, SimError> {
        let lower = name.to_ascii_lowercase();
        match lower.as_str() {
            "tumble" => Ok(Scenario::Tumble),
            "rotations" => Ok(Scenario::Rotations),
            "thesis631" | "thesis-6.3.1" => Ok(Scenario::Thesis631),
            "thesis632" | "thesis-6.3.2" => Ok(Scenario::Thesis632),
            "thesis633" | "thesis-6.3.3" => Ok(Scenario::Thesis633),
            "stop-and-go" => Ok(Scenario::StopAndGo {
                distance_m: 1.0,
                legs: 4,
            }),
            "static-poses" => Ok(Scenario::StaticPoses { n: 12 }),
            other => {
                if let Some(n) = other.strip_prefix("static-poses:") {
                    let n: usize = n.parse().map_err(|_| {
                        SimError::InvalidConfig(format!(
                            "'{name}': write the number of poses after the colon, e.g. static-poses:12"
                        ))
                    })?;
                    return Ok(Scenario::StaticPoses { n });
                }
                Err(SimError::InvalidConfig(format!(
                    "unknown scenario '{name}': use tumble, static-poses[:N], rotations, thesis631, thesis632 or thesis633"
                )))
            }
        }
    }

    /// The sampled motion of this scenario (`rate_hz`, `duration_s` as in the config).
    fn motion(&self, rng: &mut StdRng, rate_hz: f64, duration_s: f64) -> Result<Motion, SimError> {
        let count = |d: f64| -> Result<usize, SimError> {
            let n = (d * rate_hz).round();
            if n.is_nan() || n < 1.0 || n > MAX_SAMPLES as f64 {
                return Err(SimError::InvalidConfig(format!(
                    "{d} s at {rate_hz} Hz gives {n} samples: choose a duration and rate giving 1 to {MAX_SAMPLES} samples"
                )));
            }
            Ok(n as usize)
        };
        let start = UnitQuaternion::identity();
        Ok(match self {
            Scenario::Tumble | Scenario::Thesis631 => {
                let n = count(duration_s)?;
                scripts::tumble(rng, duration_s, start).motion(rate_hz, n, start)
            }
            Scenario::Rotations | Scenario::Thesis632 => {
                let n = count(duration_s)?;
                scripts::rotations(rng, duration_s).motion(rate_hz, n, start)
            }
            Scenario::StaticPoses { n: poses } => {
                if *poses == 0 {
                    return Err(SimError::InvalidConfig(
                        "static-poses needs at least one pose: give N of 1 or more".into(),
                    ));
                }
                let (sig, q0) = scripts::static_poses(rng, *poses);
                let n = count(sig.duration_s())?;
                sig.motion(rate_hz, n, q0)
            }
            Scenario::Thesis633 => {
                let (sig, q0) = scripts::static_poses(rng, 6);
                let n = count(sig.duration_s())?;
                sig.motion(rate_hz, n, q0)
            }
            Scenario::StopAndGo { distance_m, legs } => {
                if !(distance_m.is_finite() && *distance_m > 0.0 && *legs >= 1) {
                    return Err(SimError::InvalidConfig(format!(
                        "stop-and-go needs a positive distance and at least one leg (got {distance_m} m, {legs} legs)"
                    )));
                }
                let traj = stop_and_go::StopAndGo::new(*distance_m, *legs);
                let n = count(traj.duration_s())?;
                sample_trajectory(&traj, rate_hz, n)
            }
            Scenario::Custom(traj) => {
                let d = traj.duration_s();
                if !d.is_finite() || d <= 0.0 {
                    return Err(SimError::InvalidConfig(format!(
                        "the trajectory's duration is {d} s: it must be a positive number"
                    )));
                }
                let n = count(d)?;
                sample_trajectory(traj.as_ref(), rate_hz, n)
            }
        })
    }
}

/// Which noise is added to every sensor.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Noise {
    /// Noise-free signals.
    None,
    /// White Gaussian noise at this SNR, dB: per sensor, sigma^2 = P / 10^(SNR/10) with P the true
    /// signal's power per axis averaged over the three axes (mean of s_i^2 over samples and axes), so the
    /// noise is isotropic like a real sensor's. 20 dB on a 52 uT field gives about 3 uT per axis.
    SnrDb(f64),
    /// MPU-9250 datasheet levels: density x sqrt(rate) for the accelerometer (300 ug/sqrt(Hz)) and the
    /// gyrometer (0.01 deg/s/sqrt(Hz)); the AK8963's 0.6 uT rms for the magnetometer.
    Datasheet,
}

/// How the per-sample rotations move the body-frame vectors.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum RotationMode {
    /// As the thesis (6.2, Eq. 6.2-6.3): v(k) = R_small(k) v(k-1) with the small-angle matrix of Eq. 3.21.
    /// Not orthonormal, so vector lengths drift; the truth's vectors are these drifted ones.
    SmallAngle,
    /// Exact rotation by the orientation quaternion (default).
    #[default]
    Exact,
}

/// Everything that defines a simulated recording.
#[derive(Debug, Clone)]
pub struct SimConfig {
    pub scenario: Scenario,
    /// Seed of the motion and noise generators (same seed, same recording).
    pub seed: u64,
    /// Hz.
    pub rate_hz: f64,
    /// s (not used by `StaticPoses`, `Thesis633` and `Custom`, whose motion has its own length).
    pub duration_s: f64,
    pub noise: Noise,
    pub distortions: Distortions,
    /// World-frame magnetic field, uT.
    pub field_ut: Vector3<f64>,
    pub rotation: RotationMode,
    /// Lag of the magnetometer's samples behind the gyrometer's, s (thesis 6.6, ch. 7): the magnetometer
    /// sample stamped t_k reads the field of t_k - mag_lag_s. 0 = in step with the orientation at t_k (for the
    /// Eq. 6.1 scenarios, whose gyro sample is the mean over (t_k-1, t_k], the lag behind the gyro reading is
    /// mag_lag_s - dt/2: `Scenario::gyro_stamp`).
    pub mag_lag_s: f64,
    /// Lag of the accelerometer's samples behind the gyrometer's, s (as `mag_lag_s`).
    pub acc_lag_s: f64,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            scenario: Scenario::Tumble,
            seed: 1,
            rate_hz: 200.0,
            duration_s: 100.0,
            noise: Noise::None,
            distortions: Distortions::none(),
            field_ut: helsinki_field_ut(),
            rotation: RotationMode::Exact,
            mag_lag_s: 0.0,
            acc_lag_s: 0.0,
        }
    }
}

impl SimConfig {
    /// The settings a scenario is meant to be run with. The thesis presets: 20000 samples at 200 Hz
    /// (6.3.1, 6.3.2; 6.3.3 takes its poses' length), the thesis's distortions for all three sensors
    /// (`Distortions::thesis`) and 20 dB SNR. Tumble, rotations and static poses: 20000 samples at
    /// 200 Hz, no distortion, no noise.
    pub fn preset(scenario: Scenario, seed: u64) -> SimConfig {
        let thesis = matches!(
            scenario,
            Scenario::Thesis631 | Scenario::Thesis632 | Scenario::Thesis633
        );
        SimConfig {
            scenario,
            seed,
            noise: if thesis {
                Noise::SnrDb(20.0)
            } else {
                Noise::None
            },
            distortions: if thesis {
                Distortions::thesis()
            } else {
                Distortions::none()
            },
            ..SimConfig::default()
        }
    }
}

/// The truth behind a simulated recording.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Truth {
    /// Body->world orientation per sample.
    pub orientation: Vec<UnitQuaternion<f64>>,
    /// World position, m.
    pub position_m: Vec<Vector3<f64>>,
    /// World velocity, m/s.
    pub velocity_mps: Vec<Vector3<f64>>,
    /// True specific force in the body frame, m/s^2 (before distortion and noise).
    pub acc: Vec<Vector3<f64>>,
    /// True body angular rate, rad/s.
    pub gyr: Vec<Vector3<f64>>,
    /// True field in the body frame, uT.
    pub mag: Vec<Vector3<f64>>,
    /// Whether the board is still at each sample.
    pub static_mask: Vec<bool>,
    /// The distortions applied (measured = T . true + bias).
    pub distortions: Distortions,
    /// World-frame field, uT.
    pub field_ut: Vector3<f64>,
    /// Noise standard deviation per axis, [acc m/s^2, gyr rad/s, mag uT].
    pub noise_std: [f64; 3],
    /// The magnetometer's and accelerometer's lags behind the gyrometer, s (`acc` and `mag` above are the
    /// un-lagged values at t_k; the recording's are those of t_k - lag).
    #[serde(default)]
    pub mag_lag_s: f64,
    #[serde(default)]
    pub acc_lag_s: f64,
}

/// A simulated recording and its truth.
#[derive(Debug, Clone, PartialEq)]
pub struct Simulated {
    pub recording: Recording,
    pub truth: Truth,
}

/// Why a simulation could not run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum SimError {
    #[error("invalid simulation settings: {0}")]
    InvalidConfig(String),
}

fn check_config(c: &SimConfig) -> Result<(), SimError> {
    if !c.rate_hz.is_finite() || c.rate_hz <= 0.0 {
        return Err(SimError::InvalidConfig(format!(
            "the rate is {} Hz: give a positive number of samples per second",
            c.rate_hz
        )));
    }
    if !c.duration_s.is_finite() || c.duration_s <= 0.0 {
        return Err(SimError::InvalidConfig(format!(
            "the duration is {} s: give a positive number of seconds",
            c.duration_s
        )));
    }
    if !c.field_ut.iter().all(|v| v.is_finite()) {
        return Err(SimError::InvalidConfig(
            "the magnetic field has a value that is not a finite number".into(),
        ));
    }
    for (name, lag) in [
        ("magnetometer", c.mag_lag_s),
        ("accelerometer", c.acc_lag_s),
    ] {
        if !(lag.is_finite() && lag.abs() <= 1.0) {
            return Err(SimError::InvalidConfig(format!(
                "the {name} lag is {lag} s: give a finite lag of at most 1 s either way"
            )));
        }
    }
    if let Noise::SnrDb(db) = c.noise {
        if !db.is_finite() {
            return Err(SimError::InvalidConfig(format!(
                "the SNR is {db} dB: give a finite number, e.g. 20"
            )));
        }
    }
    for (name, m) in [
        ("accelerometer", &c.distortions.acc),
        ("gyrometer", &c.distortions.gyr),
        ("magnetometer", &c.distortions.mag),
    ] {
        m.check()
            .map_err(|e| SimError::InvalidConfig(format!("the {name} distortion: {e}")))?;
    }
    Ok(())
}

/// Noise sigma per axis for one sensor's true signal.
fn sigma(noise: Noise, truth: &[Vector3<f64>], datasheet: f64) -> f64 {
    match noise {
        Noise::None => 0.0,
        Noise::Datasheet => datasheet,
        Noise::SnrDb(db) => {
            if truth.is_empty() {
                return 0.0;
            }
            let p = truth.iter().map(|v| v.norm_squared()).sum::<f64>() / (3 * truth.len()) as f64;
            (p / 10f64.powf(db / 10.0)).sqrt()
        }
    }
}

/// Runs a simulation: deterministic for a given config (seed included).
pub fn simulate(config: &SimConfig) -> Result<Simulated, SimError> {
    check_config(config)?;
    let mut motion_rng = StdRng::seed_from_u64(config.seed);
    let mut noise_rng = StdRng::seed_from_u64(config.seed ^ 0x9E37_79B9_7F4A_7C15);
    let motion = config
        .scenario
        .motion(&mut motion_rng, config.rate_hz, config.duration_s)?;
    let n = motion.len();
    let g_world = Vector3::new(0.0, 0.0, -G_MPS2);

    // Frame matrices C_k (world -> body): exact, or chained small-angle matrices (Eq. 6.2, 6.3).
    let mut acc_true = Vec::with_capacity(n);
    let mut mag_true = Vec::with_capacity(n);
    let mut c: Matrix3<f64> = match motion.orientation.first() {
        Some(q) => q.inverse().to_rotation_matrix().into_inner(),
        None => Matrix3::identity(),
    };
    for k in 0..n {
        match config.rotation {
            RotationMode::Exact => {
                c = motion.orientation[k]
                    .inverse()
                    .to_rotation_matrix()
                    .into_inner();
            }
            RotationMode::SmallAngle => {
                if k > 0 {
                    let dt = motion.t_s[k] - motion.t_s[k - 1];
                    c = small_angle_matrix(&motion.gyr_rad_s[k], dt) * c;
                }
            }
        }
        acc_true.push(c * (motion.acc_world_mps2[k] - g_world));
        mag_true.push(c * config.field_ut);
    }

    // Lagged streams: the value at t_k - lag, from the samples around it (orientation by slerp, which is exact
    // for the angle signals' constant rate over each step; the small-angle mode interpolates its vectors).
    let lagged =
        |lag: f64, exact: &dyn Fn(usize, usize, f64) -> Vector3<f64>, own: &[Vector3<f64>]| {
            if lag == 0.0 {
                return own.to_vec();
            }
            let t = &motion.t_s;
            (0..n)
                .map(|k| {
                    let target = t[k] - lag;
                    let j = t.partition_point(|&x| x <= target).clamp(1, n.max(2) - 1) - 1;
                    if n < 2 {
                        return own[k];
                    }
                    let u = ((target - t[j]) / (t[j + 1] - t[j])).clamp(0.0, 1.0);
                    match config.rotation {
                        RotationMode::Exact => exact(j, j + 1, u),
                        RotationMode::SmallAngle => own[j] * (1.0 - u) + own[j + 1] * u,
                    }
                })
                .collect::<Vec<_>>()
        };
    let frame = |j: usize, e: usize, u: f64| -> Matrix3<f64> {
        motion.orientation[j]
            .slerp(&motion.orientation[e], u)
            .inverse()
            .to_rotation_matrix()
            .into_inner()
    };
    let mag_seen = lagged(
        config.mag_lag_s,
        &|j, e, u| frame(j, e, u) * config.field_ut,
        &mag_true,
    );
    let acc_seen = lagged(
        config.acc_lag_s,
        &|j, e, u| {
            let a = motion.acc_world_mps2[j] * (1.0 - u) + motion.acc_world_mps2[e] * u;
            frame(j, e, u) * (a - g_world)
        },
        &acc_true,
    );

    let acc_ds = ACC_NOISE_UG_PER_SQRT_HZ * 1e-6 * G_MPS2 * config.rate_hz.sqrt();
    let gyr_ds = GYR_NOISE_DPS_PER_SQRT_HZ.to_radians() * config.rate_hz.sqrt();
    let s_acc = sigma(config.noise, &acc_true, acc_ds);
    let s_gyr = sigma(config.noise, &motion.gyr_rad_s, gyr_ds);
    let s_mag = sigma(config.noise, &mag_true, MAG_NOISE_UT_RMS);

    let d = &config.distortions;
    let mut measure = |model: &crate::calibration::SensorModel, v: &Vector3<f64>, s: f64| {
        let mut m = model.measure(v);
        if s > 0.0 {
            // s > 0 and finite here, so Normal::new cannot fail; fall back to no noise regardless.
            if let Ok(dist) = Normal::new(0.0, s) {
                for i in 0..3 {
                    m[i] += dist.sample(&mut noise_rng);
                }
            }
        }
        m
    };
    let acc: Vec<Vector3<f64>> = acc_seen.iter().map(|v| measure(&d.acc, v, s_acc)).collect();
    let gyr: Vec<Vector3<f64>> = motion
        .gyr_rad_s
        .iter()
        .map(|v| measure(&d.gyr, v, s_gyr))
        .collect();
    let mag: Vec<Vector3<f64>> = mag_seen.iter().map(|v| measure(&d.mag, v, s_mag)).collect();

    let recording = Recording {
        t_s: motion.t_s.clone(),
        acc: Some(acc),
        gyr: Some(gyr),
        mag: Some(mag),
        temp_c: None,
    };
    let truth = Truth {
        orientation: motion.orientation,
        position_m: motion.position_m,
        velocity_mps: motion.velocity_mps,
        acc: acc_true,
        gyr: motion.gyr_rad_s,
        mag: mag_true,
        static_mask: motion.static_mask,
        distortions: *d,
        field_ut: config.field_ut,
        noise_std: [s_acc, s_gyr, s_mag],
        mag_lag_s: config.mag_lag_s,
        acc_lag_s: config.acc_lag_s,
    };
    Ok(Simulated { recording, truth })
}
