//! Gyrometer calibration (5.1.3, 6.3.2): model w_m = T_g w + bias_g (Eq. 4.20), rad/s.
//!
//! - `Method::Thesis`: the EKF of Eq. 5.21-5.27 as written (`gyro_ekf`), reported as T_g = S_g, bias_g as estimated.
//! - `Method::Improved`, `GyroVariant::Magnetometer`: the physically consistent form. The calibrated rate
//!   w = T_g^-1 (w_m - bias_g) rotates the calibrated magnetometer vector (a world-fixed vector seen from the body)
//!   over short windows: m(t1) = C(t1, t0) m(t0), C integrated exactly from w. T_g^-1 (9) and bias_g (3) minimise the
//!   mismatch over all windows (Levenberg-Marquardt), started from the linear small-angle solution
//!   m(t1) - m(t0) = m_mid x theta, theta = T_g^-1 (sum w_m dt) - T_g^-1 bias_g * tau. The noise of m(t0) does not
//!   bias the fit because a rotation keeps its power.
//! - `GyroVariant::Gravity` (as imu_tk, for a disturbed magnetic field): bias_g from the still poses (at rest
//!   w = 0, so w_m = bias_g), then T_g^-1 (9) so that the integrated calibrated gyro carries the gravity direction of
//!   each still pose to the next one.
//! - `GyroVariant::StaticBias`: bias_g only, from the still poses (T_g = I): the quick calibration, and what
//!   imucal reports as the gyro bias.

use crate::calibration::gyro_ekf::{gyro_ekf_thesis, GyroEkfOptions};
use crate::calibration::sensor_delay::{estimate_lag, remove_lag, DelayEstimate, DelayOptions};
use crate::calibration::static_detector::{detect_static, StaticInterval, StaticOptions};
use crate::calibration::{
    CalibrationError, CalibrationMeta, Method, SensorCalibration, SensorKind, SensorModel,
};
use crate::io::recording::{Recording, RecordingError};
use crate::math::lm::{levenberg_marquardt, LeastSquares, LmOptions};
use crate::progress::Progress;
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, UnitQuaternion, Vector3};

/// Still poses the gravity variant needs: each move between poses gives two equations (a direction) for the 9
/// entries of T_g^-1, so 10 poses (9 moves, 18 equations) leave the fit over-determined twice over.
pub const GRAVITY_MIN_POSES: usize = 10;

/// Which reference the improved method matches the integrated gyro against.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum GyroVariant {
    /// The calibrated magnetometer's direction, over short windows (needs magnetometer data).
    #[default]
    Magnetometer,
    /// The accelerometer's gravity direction at successive still poses (needs still poses).
    Gravity,
    /// Only the bias, from still poses; T_g = I.
    StaticBias,
}

impl GyroVariant {
    pub fn as_str(self) -> &'static str {
        match self {
            GyroVariant::Magnetometer => "magnetometer",
            GyroVariant::Gravity => "gravity",
            GyroVariant::StaticBias => "static-bias",
        }
    }
}

/// Settings of the gyrometer calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct GyroOptions {
    pub method: Method,
    pub variant: GyroVariant,
    /// Window over which the magnetometer variant integrates the gyro, s (windows overlap by half; longer
    /// windows turn further, so the gyro's scale shows more against the magnetometer's noise).
    pub window_s: f64,
    /// LM iteration limit.
    pub max_iterations: usize,
    /// The thesis EKF's settings.
    pub ekf: GyroEkfOptions,
    /// How still poses are found (bias and gravity variant).
    pub static_options: StaticOptions,
    /// The lag of the magnetometer and accelerometer behind the gyrometer (`sensor_delay`), estimated after the
    /// improved fits when `Some`; the magnetometer variant is fitted again with the lag removed.
    pub delay: Option<DelayOptions>,
}

impl Default for GyroOptions {
    fn default() -> Self {
        GyroOptions {
            method: Method::Improved,
            variant: GyroVariant::Magnetometer,
            window_s: 1.0,
            max_iterations: 50,
            ekf: GyroEkfOptions::default(),
            static_options: StaticOptions::default(),
            delay: Some(DelayOptions::default()),
        }
    }
}

/// The calibration, the fit residual (uT for the magnetometer variant and the thesis EKF, unit-vector error for
/// the gravity variant, rad/s spread at rest for the bias only) and the passes or iterations.
#[derive(Debug, Clone, PartialEq)]
pub struct GyroResult {
    pub calibration: SensorCalibration,
    pub residual_rms: f64,
    pub passes: usize,
    /// Lag of the calibrated magnetometer behind this calibrated gyrometer, when estimated.
    pub mag_delay: Option<DelayEstimate>,
    /// Lag of the calibrated accelerometer behind this calibrated gyrometer, when estimated.
    pub acc_delay: Option<DelayEstimate>,
}

/// Parameters p = [K row-major (9), bias_g (3)] with K = T_g^-1.
fn unpack(p: &[f64]) -> (Matrix3<f64>, Vector3<f64>) {
    (
        Matrix3::from_row_slice(&p[..9]),
        Vector3::new(p[9], p[10], p[11]),
    )
}

/// Integrates the calibrated rate from sample `a` to `b` exactly: q maps body(b) vectors to body(a). Sample i+1
/// covers the interval (t_i, t_i+1], as Eq. 3.20 (phi(t) - phi(t-1) = w(t) dt) and Eq. 6.1.
fn integrate(
    t_s: &[f64],
    gyr: &[Vector3<f64>],
    k: &Matrix3<f64>,
    bias: &Vector3<f64>,
    a: usize,
    b: usize,
) -> UnitQuaternion<f64> {
    let mut q = UnitQuaternion::identity();
    for i in a..b {
        let w = k * (gyr[i + 1] - bias);
        q *= UnitQuaternion::from_scaled_axis(w * (t_s[i + 1] - t_s[i]));
    }
    q
}

/// Magnetometer windows: within each window (a, e), the checkpoints j (every `step` samples, a included) are
/// rotated back to the window's start, v_j = C(t_j, t_a) m(t_j); they should all be the same world-fixed vector.
/// Residuals v_j - mean(v): the mean is the least-squares anchor (variable projection), so no single noisy sample
/// anchors the window, and since rotations keep the noise's power the fit stays unbiased.
struct MagWindows<'a> {
    t_s: &'a [f64],
    gyr: &'a [Vector3<f64>],
    mag: &'a [Vector3<f64>],
    windows: Vec<(usize, usize)>,
    step: usize,
}

impl MagWindows<'_> {
    fn checkpoints(&self, a: usize, e: usize) -> usize {
        (e - a) / self.step + 1
    }
}

impl LeastSquares for MagWindows<'_> {
    fn n_params(&self) -> usize {
        12
    }
    fn n_residuals(&self) -> usize {
        3 * self
            .windows
            .iter()
            .map(|&(a, e)| self.checkpoints(a, e))
            .sum::<usize>()
    }
    fn residuals(&self, p: &DVector<f64>, r: &mut DVector<f64>) {
        let (k, b) = unpack(p.as_slice());
        let mut o = 0;
        let mut v = Vec::new();
        for &(a, e) in &self.windows {
            v.clear();
            v.push(self.mag[a]);
            let mut q = UnitQuaternion::identity();
            let mut i = a;
            for _ in 1..self.checkpoints(a, e) {
                let next = i + self.step;
                q *= integrate(self.t_s, self.gyr, &k, &b, i, next);
                i = next;
                v.push(q * self.mag[i]);
            }
            let mean = v.iter().fold(Vector3::zeros(), |s, x| s + x) / v.len() as f64;
            for x in &v {
                let d = x - mean;
                r[o] = d[0];
                r[o + 1] = d[1];
                r[o + 2] = d[2];
                o += 3;
            }
        }
    }
    /// Forward differences: half the passes of the default central ones, accurate enough for LM's steps on
    /// these smooth residuals (steps 1e-7 relative).
    fn jacobian(&self, p: &DVector<f64>, j: &mut DMatrix<f64>) {
        let mut r0 = DVector::zeros(self.n_residuals());
        self.residuals(p, &mut r0);
        let mut rp = DVector::zeros(self.n_residuals());
        let mut q = p.clone();
        for c in 0..12 {
            let h = 1e-7 * p[c].abs().max(1e-2);
            q[c] = p[c] + h;
            self.residuals(&q, &mut rp);
            q[c] = p[c];
            j.set_column(c, &((&rp - &r0) / h));
        }
    }
}

/// Gravity transitions: residual u(next) - C^T u(prev) between successive still poses (unit vectors), bias fixed.
struct GravityTransitions<'a> {
    t_s: &'a [f64],
    gyr: &'a [Vector3<f64>],
    bias: Vector3<f64>,
    /// (from sample, to sample, unit gravity direction at from, at to).
    legs: Vec<(usize, usize, Vector3<f64>, Vector3<f64>)>,
}

impl LeastSquares for GravityTransitions<'_> {
    fn n_params(&self) -> usize {
        9
    }
    fn n_residuals(&self) -> usize {
        3 * self.legs.len()
    }
    fn residuals(&self, p: &DVector<f64>, r: &mut DVector<f64>) {
        let k = Matrix3::from_row_slice(&p.as_slice()[..9]);
        for (i, (a, e, ua, ue)) in self.legs.iter().enumerate() {
            let q = integrate(self.t_s, self.gyr, &k, &self.bias, *a, *e);
            let d = q.inverse() * ua - ue;
            r[3 * i] = d[0];
            r[3 * i + 1] = d[1];
            r[3 * i + 2] = d[2];
        }
    }
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// Linear small-angle start for the magnetometer variant: m1 - m0 = [m_mid]x (K s - c tau), unknowns K (9), c = K b.
fn linear_start(w: &MagWindows) -> Option<(Matrix3<f64>, Vector3<f64>)> {
    let mut ata = SMatrix::<f64, 12, 12>::zeros();
    let mut atb = SVector::<f64, 12>::zeros();
    // Over the short checkpoint segments, where the small-angle form holds.
    let segments = w
        .windows
        .iter()
        .flat_map(|&(a, e)| {
            let seg = ((e - a) / 10).max(w.step);
            (a..e).step_by(seg).map(move |i| (i, i + seg))
        })
        .filter(|&(_, e)| e < w.t_s.len());
    for (a, e) in segments {
        let mut s = Vector3::zeros();
        for i in a..e {
            s += w.gyr[i + 1] * (w.t_s[i + 1] - w.t_s[i]);
        }
        let tau = w.t_s[e] - w.t_s[a];
        let m0 = w.mag[a];
        let m1 = w.mag[e];
        // A world-fixed vector in the body turns by -theta: m1 - m0 = -theta x m_mid = [m_mid]x theta.
        let sk = skew(&((m0 + m1) * 0.5));
        let mut rows = SMatrix::<f64, 3, 12>::zeros();
        for r in 0..3 {
            for c in 0..3 {
                // theta_r depends on K[r][c] s_c.
                for o in 0..3 {
                    rows[(o, 3 * r + c)] = sk[(o, r)] * s[c];
                }
            }
            for o in 0..3 {
                rows[(o, 9 + r)] = -sk[(o, r)] * tau;
            }
        }
        let d = m1 - m0;
        ata += rows.transpose() * rows;
        atb += rows.transpose() * d;
    }
    let sol = ata.cholesky()?.solve(&atb);
    let k = Matrix3::new(
        sol[0], sol[1], sol[2], sol[3], sol[4], sol[5], sol[6], sol[7], sol[8],
    );
    let c = Vector3::new(sol[9], sol[10], sol[11]);
    let b = k.try_inverse()? * c;
    Some((k, b))
}

fn finite_all(v: &[Vector3<f64>]) -> bool {
    v.iter().all(|x| x.iter().all(|c| c.is_finite()))
}

fn meta(method: String, samples: usize, passes: usize, notes: String) -> CalibrationMeta {
    CalibrationMeta {
        method,
        samples,
        passes,
        notes,
        ..Default::default()
    }
}

/// What a least-squares fit of the improved methods found: the correction K = T_g^-1 and bias_g (rad/s),
/// with the final cost (half the sum of squared residuals), the residual count and the LM passes.
struct Fitted {
    k: Matrix3<f64>,
    bias: Vector3<f64>,
    cost: f64,
    residuals: usize,
    passes: usize,
}

/// Turns a fit into the result: T_g = K^-1 (a singular K gets a sentence ending in `hint`), the RMS
/// residual stored in the metadata under `quality_key`.
fn finish(
    fit: Fitted,
    hint: &str,
    mut me: CalibrationMeta,
    quality_key: &str,
    progress: &mut dyn Progress,
) -> Result<GyroResult, CalibrationError> {
    let t = fit.k.try_inverse().ok_or_else(|| {
        CalibrationError::Degenerate(format!("the estimated gyro correction is singular: {hint}"))
    })?;
    let model = SensorModel::try_new(t, fit.bias)?;
    let rms = (2.0 * fit.cost / fit.residuals as f64).sqrt();
    if !progress.report(1.0, "gyrometer calibrated") {
        return Err(CalibrationError::Cancelled);
    }
    me.quality.insert(quality_key.into(), rms);
    Ok(GyroResult {
        calibration: SensorCalibration::new(SensorKind::Gyrometer, model, me),
        residual_rms: rms,
        passes: fit.passes,
        mag_delay: None,
        acc_delay: None,
    })
}

/// Gyro bias from still poses: the sample-weighted mean of the gyro over them (rad/s), with the spread.
pub fn static_bias(poses: &[StaticInterval]) -> Option<Vector3<f64>> {
    let total: usize = poses
        .iter()
        .filter(|p| p.mean_gyr.is_some())
        .map(|p| p.len())
        .sum();
    if total == 0 {
        return None;
    }
    Some(
        poses
            .iter()
            .filter_map(|p| p.mean_gyr.map(|g| g * p.len() as f64))
            .fold(Vector3::zeros(), |a, b| a + b)
            / total as f64,
    )
}

/// The lags of the magnetometer and the accelerometer behind the gyrometer calibrated by `gyro` (each stream
/// corrected by its calibration; a stream without one, or that does not turn, gives `Err` with the reason).
pub fn estimate_delays(
    rec: &Recording,
    gyro: &SensorModel,
    mag: Option<&SensorCalibration>,
    acc: Option<&SensorCalibration>,
    opts: &DelayOptions,
) -> (
    Result<DelayEstimate, CalibrationError>,
    Result<DelayEstimate, CalibrationError>,
) {
    let Some(gyr) = rec.gyr.as_deref() else {
        let e = CalibrationError::NeedSensor("gyrometer");
        return (Err(e.clone()), Err(e));
    };
    let w = gyro.correct_all(gyr);
    let one =
        |col: Option<&[Vector3<f64>]>, cal: Option<&SensorCalibration>, name: &'static str| {
            let col = col.ok_or(CalibrationError::NeedSensor(name))?;
            let cal = cal.ok_or_else(|| {
                CalibrationError::Degenerate(format!(
                    "the {name} has no calibration yet, and its raw bias would hide the lag"
                ))
            })?;
            estimate_lag(&rec.t_s, &w, &cal.model.correct_all(col), opts)
        };
    (
        one(rec.mag.as_deref(), mag, "magnetometer"),
        one(rec.acc.as_deref(), acc, "accelerometer"),
    )
}

/// Writes a lag estimate (or why there is none) into a result's quality map and notes.
fn note_delay(r: &mut GyroResult, name: &str, d: &Result<DelayEstimate, CalibrationError>) {
    let me = &mut r.calibration.meta;
    match d {
        Ok(d) => {
            me.quality.insert(format!("{name}_lag_ms"), d.lag_s * 1e3);
            me.quality
                .insert(format!("{name}_lag_std_ms"), d.std_s * 1e3);
            me.quality
                .insert(format!("{name}_lag_explained"), d.explained);
            me.notes.push_str(&format!(
                "; {name} lags the gyrometer by {:.2} +- {:.2} ms ({:.0} % of its change explained)",
                d.lag_s * 1e3,
                d.std_s * 1e3,
                100.0 * d.explained
            ));
        }
        Err(CalibrationError::NeedSensor(_)) => {}
        Err(e) => me
            .notes
            .push_str(&format!("; {name} lag not estimated: {e}")),
    }
}

/// Calibrates the gyrometer. `mag` is the magnetometer calibration applied to the recording's magnetometer first
/// (thesis order, fig. 5.1); `acc` the accelerometer calibration used by the gravity variant (optional).
/// With `opts.delay`, the improved methods also estimate the lag of the magnetometer and the accelerometer behind
/// the calibrated gyrometer (`estimate_delays`); the magnetometer variant is then fitted again on the magnetometer
/// with its lag removed, and the lag re-estimated on it (the two lags add).
pub fn calibrate_gyrometer(
    rec: &Recording,
    mag: Option<&SensorCalibration>,
    acc: Option<&SensorCalibration>,
    opts: &GyroOptions,
    progress: &mut dyn Progress,
) -> Result<GyroResult, CalibrationError> {
    let mut r = calibrate_gyrometer_once(rec, mag, acc, opts, progress)?;
    let Some(dopts) = opts
        .delay
        .as_ref()
        .filter(|_| opts.method == Method::Improved)
    else {
        return Ok(r);
    };
    let (mut dm, da) = estimate_delays(rec, &r.calibration.model, mag, acc, dopts);
    if let (Ok(first), GyroVariant::Magnetometer, Some(m)) =
        (dm.clone(), opts.variant, rec.mag.as_deref())
    {
        let dt = (rec.t_s[rec.len() - 1] - rec.t_s[0]) / (rec.len() - 1) as f64;
        if first.lag_s.abs() > 0.05 * dt {
            let mut shifted = rec.clone();
            shifted.mag = Some(remove_lag(&rec.t_s, m, first.lag_s));
            let mut quiet = |_: f64, _: &str| true;
            let again = calibrate_gyrometer_once(&shifted, mag, acc, opts, &mut quiet)?;
            let (rest, _) = estimate_delays(&shifted, &again.calibration.model, mag, acc, dopts);
            r = again;
            dm = rest.map(|d| DelayEstimate {
                lag_s: first.lag_s + d.lag_s,
                ..d
            });
        }
    }
    note_delay(&mut r, "mag", &dm);
    note_delay(&mut r, "acc", &da);
    r.mag_delay = dm.ok();
    r.acc_delay = da.ok();
    Ok(r)
}

/// One gyrometer fit, without the delay estimate.
fn calibrate_gyrometer_once(
    rec: &Recording,
    mag: Option<&SensorCalibration>,
    acc: Option<&SensorCalibration>,
    opts: &GyroOptions,
    progress: &mut dyn Progress,
) -> Result<GyroResult, CalibrationError> {
    if rec.is_empty() {
        return Err(RecordingError::Empty.into());
    }
    let gyr = rec
        .gyr
        .as_deref()
        .ok_or(CalibrationError::NeedSensor("gyrometer"))?;
    if !finite_all(gyr) {
        return Err(CalibrationError::NotFinite("gyrometer samples".into()));
    }
    if rec.len() < 10 {
        return Err(CalibrationError::Degenerate(
            "ten or more samples are needed: record for longer".into(),
        ));
    }
    let t_s = &rec.t_s;
    let n = rec.len();
    // The magnetometer must turn for the thesis EKF and the magnetometer variant to see any rotation.
    let turns = |m: &[Vector3<f64>]| -> Result<(), CalibrationError> {
        let units: Vec<Vector3<f64>> = m.iter().filter_map(|v| v.try_normalize(1e-12)).collect();
        let mean = units.iter().fold(Vector3::zeros(), |a, u| a + u) / units.len().max(1) as f64;
        let spread = (units.iter().map(|u| (u - mean).norm_squared()).sum::<f64>()
            / units.len().max(1) as f64)
            .sqrt();
        if units.len() < m.len() / 2 || spread < 0.02 {
            return Err(CalibrationError::Degenerate(
                "the magnetometer's direction hardly changes, so the board did not turn: turn it about all three axes while recording".into(),
            ));
        }
        Ok(())
    };
    // The magnetometer samples (uT), checked (present, finite, turning) and calibrated when `mag` is given.
    let mag_samples = || -> Result<Vec<Vector3<f64>>, CalibrationError> {
        let m = rec
            .mag
            .as_deref()
            .ok_or(CalibrationError::NeedSensor("magnetometer"))?;
        if !finite_all(m) {
            return Err(CalibrationError::NotFinite("magnetometer samples".into()));
        }
        turns(m)?;
        Ok(match mag {
            Some(c) => c.model.correct_all(m),
            None => m.to_vec(),
        })
    };
    if opts.method == Method::Thesis {
        let m = mag_samples()?;
        let r = gyro_ekf_thesis(t_s, gyr, &m, &opts.ekf, progress)?;
        let model = SensorModel::try_new(r.s_g, r.bias_g)?;
        let mut me = meta(
            "thesis: EKF (5.21-5.27, App. B), R = 1e8 I3, Q = 1e-10 I12".into(),
            n,
            r.passes,
            "as written: S_g multiplies the rotated magnetometer vector and bias_g is added to it (uT), so the result is not T_g; see the improved method".into(),
        );
        me.quality.insert("residual_rms_ut".into(), r.residual_rms);
        return Ok(GyroResult {
            calibration: SensorCalibration::new(SensorKind::Gyrometer, model, me),
            residual_rms: r.residual_rms,
            passes: r.passes,
            mag_delay: None,
            acc_delay: None,
        });
    }
    let poses = || -> Vec<StaticInterval> {
        match rec.acc.as_deref() {
            Some(a) => detect_static(t_s, a, Some(gyr), &opts.static_options),
            None => Vec::new(),
        }
    };
    match opts.variant {
        GyroVariant::StaticBias => {
            let p = poses();
            let bias = static_bias(&p).ok_or(CalibrationError::TooFewPoses {
                found: 0,
                needed: 1,
                formulation: "gyrometer bias",
            })?;
            let samples: usize = p.iter().map(|i| i.len()).sum();
            let spread = (p
                .iter()
                .filter_map(|i| {
                    i.mean_gyr
                        .map(|g| (g - bias).norm_squared() * i.len() as f64)
                })
                .sum::<f64>()
                / samples as f64)
                .sqrt();
            let model = SensorModel::try_new(Matrix3::identity(), bias)?;
            let mut me = meta(
                "improved: bias from still poses (mean gyro at rest), T_g = I".into(),
                samples,
                1,
                format!("{} still poses", p.len()),
            );
            me.quality.insert("bias_spread_rad_s".into(), spread);
            Ok(GyroResult {
                calibration: SensorCalibration::new(SensorKind::Gyrometer, model, me),
                residual_rms: spread,
                passes: 1,
                mag_delay: None,
                acc_delay: None,
            })
        }
        GyroVariant::Magnetometer => {
            let m = mag_samples()?;
            let dt = (t_s[n - 1] - t_s[0]) / (n - 1) as f64;
            // Windows of `window_s`, overlapping by half, every sample a checkpoint (the linear start uses
            // segments of a tenth of a window).
            let step = 1;
            let len = ((opts.window_s / dt).round() as usize).max(10);
            let windows: Vec<(usize, usize)> = (0..)
                .map(|i| (i * len / 2, i * len / 2 + len))
                .take_while(|&(_, e)| e < n)
                .collect();
            if windows.len() < 4 {
                return Err(CalibrationError::Degenerate(
                    "the recording is too short for the gyrometer calibration: record turns for longer".into(),
                ));
            }
            let prob = MagWindows {
                t_s,
                gyr,
                mag: &m,
                windows,
                step,
            };
            let (k0, b0) = linear_start(&prob).ok_or_else(|| {
                CalibrationError::Degenerate(
                    "the motion does not turn about enough axes to calibrate the gyrometer: turn the board about all three axes".into(),
                )
            })?;
            if !progress.report(0.1, "gyrometer: linear start") {
                return Err(CalibrationError::Cancelled);
            }
            let mut p0 = DVector::zeros(12);
            for r in 0..3 {
                for c in 0..3 {
                    p0[3 * r + c] = k0[(r, c)];
                }
            }
            p0[9] = b0[0];
            p0[10] = b0[1];
            p0[11] = b0[2];
            let lm = levenberg_marquardt(
                &prob,
                p0,
                &LmOptions {
                    max_iterations: opts.max_iterations,
                    cost_tolerance: 1e-10,
                    ..Default::default()
                },
            );
            let (k, b) = unpack(lm.p.as_slice());
            let notes = format!(
                "{} windows of {:.3} s{}",
                prob.windows.len(),
                len as f64 * dt,
                if mag.is_some() {
                    ""
                } else {
                    "; magnetometer used uncalibrated"
                }
            );
            finish(
                Fitted {
                    k,
                    bias: b,
                    cost: lm.cost,
                    residuals: prob.n_residuals(),
                    passes: lm.iterations,
                },
                "turn the board about all three axes",
                meta(
                    "improved: magnetometer-matched rotation over windows, Levenberg-Marquardt"
                        .into(),
                    n,
                    lm.iterations,
                    notes,
                ),
                "residual_rms_ut",
                progress,
            )
        }
        GyroVariant::Gravity => {
            let p = poses();
            if p.len() < GRAVITY_MIN_POSES {
                return Err(CalibrationError::TooFewPoses {
                    found: p.len(),
                    needed: GRAVITY_MIN_POSES,
                    formulation: "gravity-based gyrometer",
                });
            }
            let bias = static_bias(&p).unwrap_or_else(Vector3::zeros);
            let dir = |iv: &StaticInterval| {
                let a = match acc {
                    Some(c) => c.model.correct(&iv.mean_acc),
                    None => iv.mean_acc,
                };
                a.try_normalize(1e-12)
            };
            let typical = (t_s[n - 1] - t_s[0]) / (n - 1) as f64;
            let mut legs = Vec::new();
            for w in p.windows(2) {
                let (a, e) = ((w[0].start + w[0].end) / 2, (w[1].start + w[1].end) / 2);
                let gap = (a..e).any(|i| t_s[i + 1] - t_s[i] > 5.0 * typical);
                if let (Some(ua), Some(ue), false) = (dir(&w[0]), dir(&w[1]), gap) {
                    legs.push((a, e, ua, ue));
                }
            }
            if legs.len() + 1 < GRAVITY_MIN_POSES {
                return Err(CalibrationError::TooFewPoses {
                    found: legs.len() + 1,
                    needed: GRAVITY_MIN_POSES,
                    formulation: "gravity-based gyrometer (poses joined without time gaps)",
                });
            }
            let prob = GravityTransitions {
                t_s,
                gyr,
                bias,
                legs,
            };
            let mut p0 = DVector::zeros(9);
            p0[0] = 1.0;
            p0[4] = 1.0;
            p0[8] = 1.0;
            let lm = levenberg_marquardt(
                &prob,
                p0,
                &LmOptions {
                    max_iterations: opts.max_iterations,
                    ..Default::default()
                },
            );
            finish(
                Fitted {
                    k: Matrix3::from_row_slice(&lm.p.as_slice()[..9]),
                    bias,
                    cost: lm.cost,
                    residuals: prob.n_residuals(),
                    passes: lm.iterations,
                },
                "turn between poses about all three axes",
                meta(
                    "improved: gravity directions between still poses (imu_tk-like), Levenberg-Marquardt; bias from the poses".into(),
                    n,
                    lm.iterations,
                    format!("{} still poses, {} legs", p.len(), prob.legs.len()),
                ),
                "residual_rms_unit",
                progress,
            )
        }
    }
}
