//! Accelerometer calibration (5.1.1, 5.2, 5.6, 6.3.3): model a_m = T_a f + bias_a (Eq. 4.13/4.15), f the
//! specific force, |f| = g at rest. The still poses come from `static_detector` (E[a_m,i] over thousands of
//! samples each, Eq. 5.8).
//!
//! Formulations:
//! - **norm-only** (Eq. 5.4-5.8): |T_a^-1 (E[a_m,i] - bias_a)| = g for every pose. The cost of Eq. 5.8 as printed
//!   lacks the square of the per-pose error (it would reward norms below g); we minimise
//!   sum_i (||K (bias_a - E[a_m,i])||^2 - g^2)^2, K = T_a^-1. Two counting errors of 5.1.1 fixed: (a) norms are blind
//!   to a rotation of f, so only T_a T_a^T (6) and bias_a (3) are observable: 9 parameters, the gauge fixed by
//!   taking T_a upper-triangular with a positive diagonal (as imu_tk); (b) each pose gives one norm equation, not
//!   three, so at least 9 distinct poses are needed (not "at least four").
//! - **gyro-aided** (what 6.3.3 in fact does, with Eq. 5.30's T_a^g): the calibrated gyro gives the rotation C_i
//!   from pose 0 to pose i, so E[a_m,i] = T_a C_i f_0 + bias_a, three equations per pose: 6 poses determine the full
//!   T_a, including the accelerometer-to-gyrometer change of basis, plus the unknown f_0 (|f_0| = g).
//! - **six-position** (Ferraris et al. 1995, as imucal): the six poses with each axis up and down, known a priori,
//!   E[a_m,i] = T_a (+-g e_k) + bias_a: linear, 18 equations for 12 unknowns.
//!
//! `Method::Thesis` is the thesis's PSO on the norm-only cost with its 12 parameters (full K and bias, bounds +-2,
//! x0 identity, 1000 particles), no polish. `Method::Improved` is gauge-fixed PSO then Levenberg-Marquardt for
//! norm-only, and linear least squares then LM for the other two.

use crate::calibration::pose_plan::{plan, PoseAids};
use crate::calibration::static_detector::{
    detect_static, distinct_poses, StaticInterval, StaticOptions,
};
use crate::calibration::{
    CalibrationError, CalibrationMeta, Method, SensorCalibration, SensorKind, SensorModel,
};
use crate::io::recording::{Recording, RecordingError};
use crate::math::lm::{levenberg_marquardt, LeastSquares, LmOptions};
use crate::math::pso::{pso_minimize, PsoBounds, PsoOptions};
use crate::progress::Progress;
use nalgebra::{DMatrix, DVector, Matrix3, UnitQuaternion, Vector3};

/// Standard gravity, m/s^2 (the default g; the local value is a parameter).
pub const STANDARD_GRAVITY_MPS2: f64 = 9.80665;

/// Poses a norm-only calibration needs (one equation each, 9 observable parameters).
pub const NORM_ONLY_MIN_POSES: usize = 9;
/// Poses a gyro-aided calibration needs (three equations each, 12 + 2 unknowns).
pub const GYRO_AIDED_MIN_POSES: usize = 6;
/// Two mean accelerations closer than this angle are the same pose, degrees.
pub const DISTINCT_POSE_DEG: f64 = 10.0;

/// Which equations the poses give.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Formulation {
    /// Gyro-aided when the recording has a gyrometer, a gyrometer calibration is given and there are no time gaps
    /// between poses; else norm-only with 9 poses or more; else six-position when the poses are the six
    /// axis-up/axis-down ones.
    #[default]
    Auto,
    NormOnly,
    GyroAided,
    SixPosition,
}

impl Formulation {
    pub fn as_str(self) -> &'static str {
        match self {
            Formulation::Auto => "auto",
            Formulation::NormOnly => "norm-only",
            Formulation::GyroAided => "gyro-aided",
            Formulation::SixPosition => "six-position",
        }
    }
}

/// Settings of the accelerometer calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct AccelOptions {
    pub method: Method,
    pub formulation: Formulation,
    /// Local gravity g, m/s^2.
    pub g_mps2: f64,
    /// PSO seed (deterministic for a given seed).
    pub seed: u64,
    /// PSO swarm size (thesis: 1000).
    pub particles: usize,
    /// PSO iteration limit.
    pub pso_iterations: usize,
    /// How still poses are found.
    pub static_options: StaticOptions,
}

impl Default for AccelOptions {
    fn default() -> Self {
        AccelOptions {
            method: Method::Improved,
            formulation: Formulation::Auto,
            g_mps2: STANDARD_GRAVITY_MPS2,
            seed: 1,
            particles: 1000,
            pso_iterations: 500,
            static_options: StaticOptions::default(),
        }
    }
}

/// The calibration, the poses it used and the fit residual.
#[derive(Debug, Clone, PartialEq)]
pub struct AccelResult {
    pub calibration: SensorCalibration,
    pub poses: Vec<StaticInterval>,
    /// RMS of the fit residual, m/s^2 (norm error for norm-only, vector error otherwise).
    pub residual_rms: f64,
    /// The formulation actually used (resolves `Auto`).
    pub formulation: Formulation,
    /// PSO iterations plus LM iterations.
    pub passes: usize,
}

/// A solved model with its residual and iteration count.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AccelFit {
    pub model: SensorModel,
    /// m/s^2.
    pub residual_rms: f64,
    pub passes: usize,
}

fn check_means(means: &[Vector3<f64>]) -> Result<(), CalibrationError> {
    if means.iter().any(|m| m.iter().any(|v| !v.is_finite())) {
        return Err(CalibrationError::NotFinite(
            "a pose's mean acceleration".into(),
        ));
    }
    Ok(())
}

/// At least `needed` distinct poses for `formulation`, or the error that says how many more to hold.
fn enough_poses(
    means: &[Vector3<f64>],
    needed: usize,
    formulation: &'static str,
) -> Result<(), CalibrationError> {
    let found = distinct(means);
    if found < needed {
        return Err(CalibrationError::TooFewPoses {
            found,
            needed,
            formulation,
        });
    }
    Ok(())
}

fn distinct(means: &[Vector3<f64>]) -> usize {
    let ivs: Vec<StaticInterval> = means
        .iter()
        .map(|m| StaticInterval {
            start: 0,
            end: 1,
            mean_acc: *m,
            mean_gyr: None,
        })
        .collect();
    distinct_poses(&ivs, DISTINCT_POSE_DEG)
}

/// Upper-triangular U (positive diagonal) from its 6 entries u11 u12 u13 u22 u23 u33.
fn upper(p: &[f64]) -> Matrix3<f64> {
    Matrix3::new(p[0], p[1], p[2], 0.0, p[3], p[4], 0.0, 0.0, p[5])
}

/// The gauge-fixed form of any T_a for norm-only comparisons: the upper-triangular T_u with positive diagonal and
/// T_u T_u^T = T_a T_a^T (T_a = T_u Q for some rotation Q, which norms cannot see).
pub fn norm_gauge(t: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    // K = T^-1 = Q' U (QR), |K x| = |U x|, T_u = U^-1.
    let k = t.try_inverse()?;
    let qr = k.qr();
    let mut u = qr.r();
    for r in 0..3 {
        if u[(r, r)] < 0.0 {
            for c in 0..3 {
                u[(r, c)] = -u[(r, c)];
            }
        }
    }
    u.try_inverse()
}

/// The thesis's particle-swarm search box (5.49): every parameter of K and the bias (m/s^2) in +-2.
pub const THESIS_PSO_BOUND: f64 = 2.0;

/// Thesis norm-only PSO (Eq. 5.8 squared, 5.49): 12 parameters (K row-major, bias), bounds +-2, x0 = identity.
pub fn norm_only_thesis(
    means: &[Vector3<f64>],
    g: f64,
    pso: &PsoOptions,
    progress: &mut dyn Progress,
) -> Result<AccelFit, CalibrationError> {
    check_means(means)?;
    enough_poses(means, NORM_ONLY_MIN_POSES, "norm-only")?;
    let g2 = g * g;
    let cost = |p: &[f64]| {
        let k = Matrix3::from_row_slice(&p[..9]);
        let b = Vector3::new(p[9], p[10], p[11]);
        means
            .iter()
            .map(|a| ((k * (b - a)).norm_squared() - g2).powi(2))
            .sum::<f64>()
    };
    let mut x0 = DVector::zeros(12);
    x0[0] = 1.0;
    x0[4] = 1.0;
    x0[8] = 1.0;
    let rep = pso_minimize(
        &cost,
        &PsoBounds::symmetric(THESIS_PSO_BOUND, x0),
        pso,
        progress,
    )?;
    let k = Matrix3::from_row_slice(&rep.x.as_slice()[..9]);
    let b = Vector3::new(rep.x[9], rep.x[10], rep.x[11]);
    let t = k.try_inverse().ok_or_else(|| {
        CalibrationError::Degenerate("the swarm's correction matrix is singular".into())
    })?;
    let model = SensorModel::try_new(t, b)?;
    Ok(AccelFit {
        model,
        residual_rms: norm_rms(&k, &b, means, g),
        passes: rep.iterations,
    })
}

fn norm_rms(k: &Matrix3<f64>, b: &Vector3<f64>, means: &[Vector3<f64>], g: f64) -> f64 {
    (means
        .iter()
        .map(|a| ((k * (a - b)).norm() - g).powi(2))
        .sum::<f64>()
        / means.len() as f64)
        .sqrt()
}

/// Norm-only residuals |U (a_i - b)| - g over p = [u11 u12 u13 u22 u23 u33 b].
struct NormProblem<'a> {
    means: &'a [Vector3<f64>],
    g: f64,
}

impl LeastSquares for NormProblem<'_> {
    fn n_params(&self) -> usize {
        9
    }
    fn n_residuals(&self) -> usize {
        self.means.len()
    }
    fn residuals(&self, p: &DVector<f64>, r: &mut DVector<f64>) {
        let u = upper(p.as_slice());
        let b = Vector3::new(p[6], p[7], p[8]);
        for (i, a) in self.means.iter().enumerate() {
            r[i] = (u * (a - b)).norm() - self.g;
        }
    }
    fn jacobian(&self, p: &DVector<f64>, j: &mut DMatrix<f64>) {
        let u = upper(p.as_slice());
        let b = Vector3::new(p[6], p[7], p[8]);
        for (i, a) in self.means.iter().enumerate() {
            let d = a - b;
            let y = u * d;
            let n = y.norm().max(1e-300);
            let e = y / n;
            // d|y|/dU_rc = e_r d_c for the upper entries; d|y|/db = -U^T e.
            j[(i, 0)] = e[0] * d[0];
            j[(i, 1)] = e[0] * d[1];
            j[(i, 2)] = e[0] * d[2];
            j[(i, 3)] = e[1] * d[1];
            j[(i, 4)] = e[1] * d[2];
            j[(i, 5)] = e[2] * d[2];
            let gb = -(u.transpose() * e);
            j[(i, 6)] = gb[0];
            j[(i, 7)] = gb[1];
            j[(i, 8)] = gb[2];
        }
    }
}

/// Improved norm-only: PSO over the 9 gauge-fixed parameters (upper-triangular K = T_a^-1 and bias), then LM.
pub fn norm_only_improved(
    means: &[Vector3<f64>],
    g: f64,
    pso: &PsoOptions,
    progress: &mut dyn Progress,
) -> Result<AccelFit, CalibrationError> {
    check_means(means)?;
    enough_poses(means, NORM_ONLY_MIN_POSES, "norm-only")?;
    // Scale-aware box: K around 1/|a| * g, bias within half the largest reading (the data's own unit).
    let amax = means.iter().map(|m| m.norm()).fold(0.0, f64::max);
    if amax.is_nan() || amax <= 0.0 {
        return Err(CalibrationError::Degenerate(
            "every pose reads zero acceleration: is the accelerometer connected?".into(),
        ));
    }
    let ks = g / amax;
    let mut lower = DVector::zeros(9);
    let mut upper_b = DVector::zeros(9);
    for d in 0..6 {
        let diag = matches!(d, 0 | 3 | 5);
        lower[d] = if diag { 0.1 * ks } else { -ks };
        upper_b[d] = if diag { 3.0 * ks } else { ks };
    }
    for d in 6..9 {
        lower[d] = -0.5 * amax;
        upper_b[d] = 0.5 * amax;
    }
    let mut x0 = DVector::zeros(9);
    x0[0] = ks;
    x0[3] = ks;
    x0[5] = ks;
    let prob = NormProblem { means, g };
    let cost = |p: &[f64]| {
        let u = upper(p);
        let b = Vector3::new(p[6], p[7], p[8]);
        means
            .iter()
            .map(|a| ((u * (a - b)).norm_squared() - g * g).powi(2))
            .sum::<f64>()
    };
    let bounds = PsoBounds {
        lower,
        upper: upper_b,
        x0: Some(x0),
    };
    let rep = pso_minimize(&cost, &bounds, pso, progress)?;
    let lm = levenberg_marquardt(
        &prob,
        rep.x,
        &LmOptions {
            max_iterations: 200,
            ..Default::default()
        },
    );
    let u = upper(lm.p.as_slice());
    let b = Vector3::new(lm.p[6], lm.p[7], lm.p[8]);
    let t = u.try_inverse().ok_or_else(|| {
        CalibrationError::Degenerate(
            "the poses do not determine the accelerometer: hold it still in more varied orientations"
                .into(),
        )
    })?;
    let model = SensorModel::try_new(t, b)?;
    Ok(AccelFit {
        model,
        residual_rms: norm_rms(&u, &b, means, g),
        passes: rep.iterations + lm.iterations,
    })
}

/// Gyro-aided residuals E[a_m,i] - (T_a C_i f_0 + b) over p = [T_a row-major (9), b (3), alpha, beta], where
/// f_0 = g normalize(u0 + alpha e1 + beta e2) with e1, e2 perpendicular to the start direction u0.
struct GyroAidedProblem<'a> {
    means: &'a [Vector3<f64>],
    rotations: &'a [Matrix3<f64>],
    g: f64,
    u0: Vector3<f64>,
    e1: Vector3<f64>,
    e2: Vector3<f64>,
}

impl GyroAidedProblem<'_> {
    fn f0(&self, alpha: f64, beta: f64) -> Vector3<f64> {
        (self.u0 + self.e1 * alpha + self.e2 * beta).normalize() * self.g
    }
}

impl LeastSquares for GyroAidedProblem<'_> {
    fn n_params(&self) -> usize {
        14
    }
    fn n_residuals(&self) -> usize {
        3 * self.means.len()
    }
    fn residuals(&self, p: &DVector<f64>, r: &mut DVector<f64>) {
        let t = Matrix3::from_row_slice(&p.as_slice()[..9]);
        let b = Vector3::new(p[9], p[10], p[11]);
        let f0 = self.f0(p[12], p[13]);
        for (i, (a, c)) in self.means.iter().zip(self.rotations).enumerate() {
            let e = a - (t * (c * f0) + b);
            r[3 * i] = e[0];
            r[3 * i + 1] = e[1];
            r[3 * i + 2] = e[2];
        }
    }
}

fn perpendiculars(u: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if u.x.abs() < 0.9 {
        Vector3::x()
    } else {
        Vector3::y()
    };
    let e1 = u.cross(&helper).normalize();
    let e2 = u.cross(&e1).normalize();
    (e1, e2)
}

/// Linear least squares for T_a and b given f_i = C_i f_0 (12 unknowns, 3 equations per pose).
fn solve_t_b(
    means: &[Vector3<f64>],
    forces: &[Vector3<f64>],
) -> Option<(Matrix3<f64>, Vector3<f64>)> {
    // a_i[r] = sum_c T[r][c] f_i[c] + b[r]: the same 4-column design for each row r.
    let n = means.len();
    let mut x = DMatrix::zeros(n, 4);
    for (i, f) in forces.iter().enumerate() {
        x[(i, 0)] = f[0];
        x[(i, 1)] = f[1];
        x[(i, 2)] = f[2];
        x[(i, 3)] = 1.0;
    }
    let xtx = x.transpose() * &x;
    let chol = xtx.cholesky()?;
    let mut t = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for r in 0..3 {
        let y = DVector::from_iterator(n, means.iter().map(|a| a[r]));
        let sol = chol.solve(&(x.transpose() * y));
        for c in 0..3 {
            t[(r, c)] = sol[c];
        }
        b[r] = sol[3];
    }
    Some((t, b))
}

fn vec_rms(model: &SensorModel, means: &[Vector3<f64>], forces: &[Vector3<f64>]) -> f64 {
    (means
        .iter()
        .zip(forces)
        .map(|(a, f)| (a - model.measure(f)).norm_squared())
        .sum::<f64>()
        / (3 * means.len()) as f64)
        .sqrt()
}

/// Gyro-aided: `rotations[i]` = C_i maps a vector fixed in the world from the (gyro) body frame at pose 0 to the
/// body frame at pose i (C_0 = I). Alternating linear least squares for (T_a, b) and f_0, then LM on all 14.
pub fn gyro_aided(
    means: &[Vector3<f64>],
    rotations: &[Matrix3<f64>],
    g: f64,
) -> Result<AccelFit, CalibrationError> {
    check_means(means)?;
    if rotations.len() != means.len() {
        return Err(CalibrationError::Degenerate(
            "one rotation per pose is needed for the gyro-aided calibration".into(),
        ));
    }
    enough_poses(means, GYRO_AIDED_MIN_POSES, "gyro-aided")?;
    // Start: bias ~ the mean reading, f_0 along pose 0's reading minus it.
    let centre = means.iter().fold(Vector3::zeros(), |s, m| s + m) / means.len() as f64;
    let mut f0 = (means[0] - centre)
        .try_normalize(1e-12)
        .unwrap_or(Vector3::z())
        * g;
    let mut tb = None;
    let mut passes = 0;
    for _ in 0..50 {
        passes += 1;
        let forces: Vec<Vector3<f64>> = rotations.iter().map(|c| c * f0).collect();
        let Some((t, b)) = solve_t_b(means, &forces) else {
            break;
        };
        // f_0 given T_a, b: sum_i (T C_i)^T (a_i - b) = sum_i (T C_i)^T (T C_i) f_0.
        let mut lhs = Matrix3::zeros();
        let mut rhs = Vector3::zeros();
        for (a, c) in means.iter().zip(rotations) {
            let m = t * c;
            lhs += m.transpose() * m;
            rhs += m.transpose() * (a - b);
        }
        let new = lhs
            .try_inverse()
            .map(|inv| inv * rhs)
            .and_then(|v| v.try_normalize(1e-12))
            .map(|v| v * g);
        tb = Some((t, b));
        match new {
            Some(v) => {
                let change = (v - f0).norm();
                f0 = v;
                if change < 1e-12 * g {
                    break;
                }
            }
            None => break,
        }
    }
    let Some((t, b)) = tb else {
        return Err(CalibrationError::Degenerate(
            "the poses' rotations do not span enough directions: turn the board to more varied orientations"
                .into(),
        ));
    };
    let u0 = f0 / g;
    let (e1, e2) = perpendiculars(&u0);
    let prob = GyroAidedProblem {
        means,
        rotations,
        g,
        u0,
        e1,
        e2,
    };
    let mut p0 = DVector::zeros(14);
    for r in 0..3 {
        for c in 0..3 {
            p0[3 * r + c] = t[(r, c)];
        }
    }
    p0[9] = b[0];
    p0[10] = b[1];
    p0[11] = b[2];
    let lm = levenberg_marquardt(&prob, p0, &LmOptions::default());
    let t = Matrix3::from_row_slice(&lm.p.as_slice()[..9]);
    let b = Vector3::new(lm.p[9], lm.p[10], lm.p[11]);
    let f0 = prob.f0(lm.p[12], lm.p[13]);
    let model = SensorModel::try_new(t, b)?;
    let forces: Vec<Vector3<f64>> = rotations.iter().map(|c| c * f0).collect();
    Ok(AccelFit {
        model,
        residual_rms: vec_rms(&model, means, &forces),
        passes: passes + lm.iterations,
    })
}

/// The signed axis (0..6: +x, -x, +y, -y, +z, -z) a reading points along, when within 30 degrees of it.
fn signed_axis(a: &Vector3<f64>) -> Option<usize> {
    let n = a.norm();
    if n.is_nan() || n <= 0.0 {
        return None;
    }
    let k = a.iamax();
    let cos = a[k].abs() / n;
    (cos > 30f64.to_radians().cos()).then_some(2 * k + usize::from(a[k] < 0.0))
}

/// Six-position (Ferraris et al.; as imucal): each pose is assigned the signed axis it reads (poses on the same
/// axis are averaged, weighted by samples only through their means); all six must be present. Column k of T_a is
/// (a_k+ - a_k-) / 2g and bias_a,k = (a_k+[k] + a_k-[k]) / 2, each axis's bias from its own pair (Ferraris's
/// Eq. 20-22), which keeps the bias free of the other axes' pose errors.
pub fn six_position(means: &[Vector3<f64>], g: f64) -> Result<AccelFit, CalibrationError> {
    check_means(means)?;
    let mut sum = [Vector3::zeros(); 6];
    let mut count = [0usize; 6];
    for a in means {
        if let Some(s) = signed_axis(a) {
            sum[s] += a;
            count[s] += 1;
        }
    }
    let covered = count.iter().filter(|c| **c > 0).count();
    if covered < 6 {
        return Err(CalibrationError::TooFewPoses {
            found: covered,
            needed: 6,
            formulation: "six-position (each axis up, then down)",
        });
    }
    let mean = |s: usize| sum[s] / count[s] as f64;
    let mut t = Matrix3::zeros();
    let mut b = Vector3::zeros();
    for k in 0..3 {
        let (p, n) = (mean(2 * k), mean(2 * k + 1));
        t.set_column(k, &((p - n) / (2.0 * g)));
        b[k] = (p[k] + n[k]) / 2.0;
    }
    let model = SensorModel::try_new(t, b)?;
    let (used, forces): (Vec<Vector3<f64>>, Vec<Vector3<f64>>) = (0..6)
        .map(|s| {
            let mut f = Vector3::zeros();
            f[s / 2] = if s % 2 == 0 { g } else { -g };
            (mean(s), f)
        })
        .unzip();
    Ok(AccelFit {
        model,
        residual_rms: vec_rms(&model, &used, &forces),
        passes: 1,
    })
}

/// Rotations C_i (pose 0 to pose i, for world-fixed vectors in body coordinates) from the calibrated gyro,
/// integrated exactly (quaternion exponential per sample, Eq. 3.20's convention) over the moves only: from the
/// end of each still pose to the start of the next. The board does not turn while still, so integrating there
/// would only add the gyro's angle random walk (about 3x more of it with 4 s holds and 2 s moves).
pub fn pose_rotations(
    t_s: &[f64],
    gyr_rad_s: &[Vector3<f64>],
    gyro: &SensorModel,
    poses: &[StaticInterval],
) -> Vec<Matrix3<f64>> {
    if poses.is_empty() {
        return Vec::new();
    }
    let w: Vec<Vector3<f64>> = gyro.correct_all(gyr_rad_s);
    let mut q = UnitQuaternion::identity(); // body(t) -> body(pose 0)
    let mut out = Vec::with_capacity(poses.len());
    out.push(Matrix3::identity());
    for pair in poses.windows(2) {
        let from = pair[0].end.saturating_sub(1);
        for k in from..pair[1].start.max(from) {
            let dt = t_s[k + 1] - t_s[k];
            // Sample k+1 covers (t_k, t_k+1] (Eq. 3.20).
            q *= UnitQuaternion::from_scaled_axis(w[k + 1] * dt);
        }
        // v_body(i) = q^-1 v_body(0).
        out.push(q.inverse().to_rotation_matrix().into_inner());
    }
    out
}

fn has_gaps(t_s: &[f64], from: usize, to: usize) -> bool {
    if to <= from + 1 {
        return false;
    }
    let n = t_s.len();
    let typical = (t_s[n - 1] - t_s[0]) / (n - 1) as f64;
    (from..to.min(n - 1)).any(|k| t_s[k + 1] - t_s[k] > 5.0 * typical)
}

/// What the recording offers the accelerometer besides its poses' count (`pose_plan::PoseAids`): its gyrometer,
/// whether `gyro` (a gyrometer calibration) is in use, whether the poses lie in one take, and how many of the
/// six signed axes they read.
pub fn pose_aids(
    rec: &Recording,
    gyro: Option<&SensorCalibration>,
    poses: &[StaticInterval],
) -> PoseAids {
    let continuous = match (poses.first(), poses.last()) {
        (Some(a), Some(b)) if !rec.t_s.is_empty() => {
            !has_gaps(&rec.t_s, a.start, b.end.saturating_sub(1))
        }
        _ => true,
    };
    let mut seen = [false; 6];
    for p in poses {
        if let Some(s) = signed_axis(&p.mean_acc) {
            seen[s] = true;
        }
    }
    PoseAids {
        gyro_column: rec.gyr.is_some(),
        gyro_calibration: gyro.is_some(),
        continuous,
        signed_axes: seen.iter().filter(|s| **s).count(),
    }
}

/// Calibrates the accelerometer of a recording: detects still poses, picks the formulation and solves. `gyro`
/// is the gyrometer calibration used by the gyro-aided form (without one, the raw gyro with its bias from the
/// still poses is used).
pub fn calibrate_accelerometer(
    rec: &Recording,
    gyro: Option<&SensorCalibration>,
    opts: &AccelOptions,
    progress: &mut dyn Progress,
) -> Result<AccelResult, CalibrationError> {
    if rec.is_empty() {
        return Err(RecordingError::Empty.into());
    }
    let acc = rec
        .acc
        .as_deref()
        .ok_or(CalibrationError::NeedSensor("accelerometer"))?;
    if !(opts.g_mps2 > 0.0 && opts.g_mps2.is_finite()) {
        return Err(CalibrationError::Degenerate(
            "the local gravity g must be a positive number of m/s^2".into(),
        ));
    }
    if let Some(i) = acc.iter().position(|a| a.iter().any(|v| !v.is_finite())) {
        return Err(CalibrationError::NotFinite(format!(
            "accelerometer sample {i}"
        )));
    }
    if let Some(i) = rec
        .gyr
        .as_deref()
        .and_then(|g| g.iter().position(|a| a.iter().any(|v| !v.is_finite())))
    {
        return Err(CalibrationError::NotFinite(format!("gyrometer sample {i}")));
    }
    let gyr = rec.gyr.as_deref();
    let poses = detect_static(&rec.t_s, acc, gyr, &opts.static_options);
    let means: Vec<Vector3<f64>> = poses.iter().map(|p| p.mean_acc).collect();
    let found = distinct_poses(&poses, DISTINCT_POSE_DEG);
    let aids = pose_aids(rec, gyro, &poses);
    // The pose counter's advice and this refusal are one function (`pose_plan::plan`).
    let candidates = plan(opts.method, opts.formulation, found, &aids)?;
    let g = opts.g_mps2;
    let pso = PsoOptions {
        particles: opts.particles,
        iterations: opts.pso_iterations,
        seed: opts.seed,
        ..Default::default()
    };
    let solve = |f: Formulation,
                 progress: &mut dyn Progress|
     -> Result<(AccelFit, &'static str), CalibrationError> {
        match (opts.method, f) {
            (Method::Thesis, _) => Ok((
                norm_only_thesis(&means, g, &pso, progress)?,
                "thesis: PSO (5.49) on the norm cost of Eq. 5.8 (squared), 12 parameters, bounds +-2",
            )),
            (_, Formulation::NormOnly) => Ok((
                norm_only_improved(&means, g, &pso, progress)?,
                "improved: norm-only, gauge-fixed (upper-triangular T_a) PSO then Levenberg-Marquardt",
            )),
            (_, Formulation::SixPosition) => Ok((
                six_position(&means, g)?,
                "improved: six-position (Ferraris) linear least squares",
            )),
            (_, _) => {
                let gyr = gyr.ok_or(CalibrationError::NeedSensor("gyrometer"))?;
                let gyro_model = match gyro {
                    Some(c) => c.model,
                    None => SensorModel {
                        t: Matrix3::identity(),
                        bias: crate::calibration::gyro_calibration::static_bias(&poses)
                            .unwrap_or_else(Vector3::zeros),
                    },
                };
                let rot = pose_rotations(&rec.t_s, gyr, &gyro_model, &poses);
                Ok((
                    gyro_aided(&means, &rot, g)?,
                    "improved: gyro-aided (Eq. 5.30) linear least squares then Levenberg-Marquardt",
                ))
            }
        }
    };
    // Candidates in order of preference; the first whose fit is consistent (vector or norm residual below 2 %
    // of the pose readings) wins, else the best of those that solved.
    let scale = means.iter().map(|m| m.norm()).sum::<f64>() / means.len().max(1) as f64;
    let mut best: Option<(Formulation, (AccelFit, &'static str))> = None;
    let mut first_err = None;
    for f in candidates {
        match solve(f, progress) {
            Ok(fit) => {
                let good = fit.0.residual_rms <= 0.02 * scale;
                if best
                    .as_ref()
                    .is_none_or(|b| fit.0.residual_rms < b.1 .0.residual_rms)
                {
                    best = Some((f, fit));
                }
                if good {
                    break;
                }
            }
            Err(CalibrationError::Cancelled) => return Err(CalibrationError::Cancelled),
            Err(e) => {
                first_err.get_or_insert(e);
            }
        }
    }
    let Some((formulation, (fit, description))) = best else {
        return Err(first_err.unwrap_or_else(|| {
            CalibrationError::Degenerate("no accelerometer formulation solved".into())
        }));
    };
    if !progress.report(1.0, "accelerometer calibrated") {
        return Err(CalibrationError::Cancelled);
    }
    let samples: usize = poses.iter().map(|p| p.len()).sum();
    let mut meta = CalibrationMeta {
        method: description.to_string(),
        samples,
        passes: fit.passes,
        notes: format!(
            "{} formulation, {} still poses ({} distinct), g = {} m/s^2",
            formulation.as_str(),
            poses.len(),
            found,
            g
        ),
        ..Default::default()
    };
    meta.quality
        .insert("residual_rms_mps2".into(), fit.residual_rms);
    meta.quality.insert("poses".into(), poses.len() as f64);
    let _ = found;
    Ok(AccelResult {
        calibration: SensorCalibration::new(SensorKind::Accelerometer, fit.model, meta),
        poses,
        residual_rms: fit.residual_rms,
        formulation,
        passes: fit.passes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    fn thesis_t() -> Matrix3<f64> {
        Matrix3::new(1.76, 0.01, -0.04, -0.09, 0.98, 0.09, 0.4, 0.03, 0.7123)
    }

    fn directions(n: usize) -> Vec<Vector3<f64>> {
        // Fibonacci sphere: well-spread pose directions.
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        (0..n)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let th = golden * i as f64;
                Vector3::new(r * th.cos(), r * th.sin(), z)
            })
            .collect()
    }

    #[test]
    fn norm_gauge_keeps_t_tt_and_is_upper() {
        let t = thesis_t();
        let u = norm_gauge(&t).unwrap();
        assert!((u * u.transpose() - t * t.transpose()).norm() < 1e-12);
        assert!(u[(1, 0)].abs() < 1e-12 && u[(2, 0)].abs() < 1e-12 && u[(2, 1)].abs() < 1e-12);
        assert!(u[(0, 0)] > 0.0 && u[(1, 1)] > 0.0 && u[(2, 2)] > 0.0);
    }

    #[test]
    fn exact_poses_norm_only_recovers_the_gauge_fixed_model() {
        let g = STANDARD_GRAVITY_MPS2;
        let t = thesis_t();
        let b = Vector3::new(2.5, -1.1, -3.1);
        let means: Vec<Vector3<f64>> = directions(12).iter().map(|d| t * (d * g) + b).collect();
        let pso = PsoOptions {
            particles: 300,
            ..Default::default()
        };
        let fit = norm_only_improved(&means, g, &pso, &mut Silent).unwrap();
        let tu = norm_gauge(&t).unwrap();
        assert!(
            (fit.model.t - tu).abs().max() < 1e-6,
            "{} vs {}",
            fit.model.t,
            tu
        );
        assert!((fit.model.bias - b).abs().max() < 1e-6);
        assert!(fit.residual_rms < 1e-8);
    }

    #[test]
    fn exact_poses_gyro_aided_recovers_the_full_model() {
        let g = STANDARD_GRAVITY_MPS2;
        let t = thesis_t();
        let b = Vector3::new(2.5, -1.1, -3.1);
        // Pose i: body rotated by C_i from pose 0; f_0 = g * direction.
        let f0 = Vector3::new(0.2, -0.3, 0.93).normalize() * g;
        let rots: Vec<Matrix3<f64>> = (0..6)
            .map(|i| {
                let axis = Vector3::new((i as f64).sin(), 1.0, (2.0 * i as f64).cos());
                UnitQuaternion::from_scaled_axis(axis.normalize() * (1.1 * i as f64))
                    .to_rotation_matrix()
                    .into_inner()
            })
            .collect();
        let means: Vec<Vector3<f64>> = rots.iter().map(|c| t * (c * f0) + b).collect();
        let fit = gyro_aided(&means, &rots, g).unwrap();
        assert!((fit.model.t - t).abs().max() < 1e-8, "{}", fit.model.t);
        assert!((fit.model.bias - b).abs().max() < 1e-8);
    }

    #[test]
    fn six_position_is_ferraris() {
        let g = 9.81;
        let t = Matrix3::new(1.02, 0.01, -0.02, 0.005, 0.98, 0.01, -0.01, 0.02, 1.01);
        let b = Vector3::new(0.1, -0.2, 0.3);
        let means: Vec<Vector3<f64>> = [
            Vector3::x(),
            -Vector3::x(),
            Vector3::y(),
            -Vector3::y(),
            Vector3::z(),
            -Vector3::z(),
        ]
        .iter()
        .map(|e| t * (e * g) + b)
        .collect();
        let fit = six_position(&means, g).unwrap();
        assert!((fit.model.t - t).abs().max() < 1e-12);
        assert!((fit.model.bias - b).abs().max() < 1e-12);
        assert!(matches!(
            six_position(&means[..5], g),
            Err(CalibrationError::TooFewPoses {
                found: 5,
                needed: 6,
                ..
            })
        ));
    }

    #[test]
    fn fewer_than_nine_poses_refused_for_norm_only() {
        let g = STANDARD_GRAVITY_MPS2;
        let means: Vec<Vector3<f64>> = directions(8).iter().map(|d| d * g).collect();
        let e = norm_only_improved(&means, g, &PsoOptions::default(), &mut Silent).unwrap_err();
        assert_eq!(
            e,
            CalibrationError::TooFewPoses {
                found: 8,
                needed: 9,
                formulation: "norm-only"
            }
        );
        assert!(e.to_string().contains("1 more orientations"));
        assert!(norm_only_thesis(&means, g, &PsoOptions::default(), &mut Silent).is_err());
    }
}
