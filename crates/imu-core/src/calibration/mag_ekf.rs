//! The thesis's magnetometer calibration (5.1.2, App. A): a 12-state EKF whose observation is the
//! squared norm of the measured field, z = |m_m|^2 (Eq. 5.11), predicted by f(x) of Eq. 5.17.
//!
//! State x = (K row by row: K_x, K_xy, K_xz, K_yx, K_y, K_yz, K_zx, K_zy, K_z; bias_c,x, bias_c,y,
//! bias_c,z) with K = T_c^-1 (Eq. 5.12), the order of x0 in 6.3.1 and of the rows of App. A. State model
//! x[k] = x[k-1] + n_p (Eq. 5.20), so A = I. Settings of 6.3.1: R = 1e6 (uT^4), Q = 1e-8 I,
//! x0 = identity / zero. The thesis does not give M[0]; we use the identity.
//!
//! Note the problem is ill-posed: f depends on K only through K^T K, so a rotation Q K leaves every
//! observation unchanged; three directions of the state are unobservable and the filter's K drifts
//! along them. Compare results through K^T K.

use crate::math::ekf::{Ekf, EkfError};
use crate::progress::Progress;
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

/// The thesis's EKF settings (6.3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagEkfOptions {
    /// Field magnitude B, uT (Helsinki 52.0854).
    pub field_ut: f64,
    /// Observation noise variance R, uT^4 (thesis: 1e6).
    pub r: f64,
    /// Process noise Q = q I (thesis: 1e-8).
    pub q: f64,
    /// Initial covariance M[0] = m0 I (not given by the thesis).
    pub m0: f64,
    /// Most passes over the data (thesis: 300).
    pub max_passes: usize,
    /// Stop when no K entry moves more than this over one pass (dimensionless)...
    pub tol_k: f64,
    /// ...and no bias entry more than this, uT.
    pub tol_bias_ut: f64,
}

impl Default for MagEkfOptions {
    fn default() -> Self {
        MagEkfOptions {
            field_ut: 52.0854,
            r: 1e6,
            q: 1e-8,
            m0: 1e-4,
            max_passes: 300,
            tol_k: 1e-5,
            tol_bias_ut: 1e-3,
        }
    }
}

/// The EKF's estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct MagEkfResult {
    /// K = T_c^-1 (dimensionless), in whatever rotation gauge the filter drifted to.
    pub k: Matrix3<f64>,
    /// bias_c, uT.
    pub bias: Vector3<f64>,
    /// Passes over the data done.
    pub passes: usize,
    /// Whether the parameters stopped changing (within the tolerances) before `max_passes`.
    pub converged: bool,
}

/// Why the EKF stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum MagEkfError {
    Ekf(EkfError),
    Cancelled,
}

/// K and bias from the state vector.
pub fn unpack(x: &DVector<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let k = Matrix3::new(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]);
    (k, Vector3::new(x[9], x[10], x[11]))
}

/// f(x) of Eq. 5.17: |m|^2 - m^T (K^T K - I) m + 2 b^T K^T K m - b^T K^T K b with |m|^2 = B^2;
/// equal to |m_m|^2 + B^2 - |K (m_m - b)|^2.
pub fn observation(k: &Matrix3<f64>, b: &Vector3<f64>, m_m: &Vector3<f64>, field_ut: f64) -> f64 {
    let ktk = k.transpose() * k;
    field_ut * field_ut - (m_m.transpose() * (ktk - Matrix3::identity()) * m_m)[(0, 0)]
        + 2.0 * (b.transpose() * ktk * m_m)[(0, 0)]
        - (b.transpose() * ktk * b)[(0, 0)]
}

/// The Jacobian J_c of App. A (row of 12): df/dK_ij = -2 (K (m_m - b))_i (m_m - b)_j (App. A rows 1-9,
/// written there as 2 (m_j - b_j)(b . K_i - K_i . m)), df/db = 2 K^T K (m_m - b) (rows 10-12).
pub fn jacobian(k: &Matrix3<f64>, b: &Vector3<f64>, m_m: &Vector3<f64>, out: &mut [f64; 12]) {
    let d = m_m - b;
    let kd = k * d;
    for i in 0..3 {
        for j in 0..3 {
            out[3 * i + j] = -2.0 * kd[i] * d[j];
        }
    }
    let g = 2.0 * k.transpose() * kd;
    out[9] = g.x;
    out[10] = g.y;
    out[11] = g.z;
}

fn unpack_static(x: &SVector<f64, 12>) -> (Matrix3<f64>, Vector3<f64>) {
    let k = Matrix3::new(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]);
    (k, Vector3::new(x[9], x[10], x[11]))
}

/// Steps 5-10 of 5.3.3 for one scalar observation with innovation z - h(x) and variance r: gain
/// (Eq. 5.35), state (5.36) and covariance in Joseph form (5.37), as `Ekf::update` does.
pub fn scalar_update(
    x: &mut SVector<f64, 12>,
    m: &mut SMatrix<f64, 12, 12>,
    h: &SVector<f64, 12>,
    innovation: f64,
    r: f64,
) -> Result<(), EkfError> {
    let mh = *m * h;
    let s = h.dot(&mh) + r;
    if s == 0.0 || !s.is_finite() {
        return Err(EkfError::SingularInnovation);
    }
    let k = mh / s;
    let x_new = *x + k * innovation;
    let i_kh = SMatrix::<f64, 12, 12>::identity() - k * h.transpose();
    let m_new = i_kh * *m * i_kh.transpose() + k * (r * k.transpose());
    if !x_new.iter().chain(m_new.iter()).all(|v| v.is_finite()) {
        return Err(EkfError::Diverged);
    }
    *x = x_new;
    *m = m_new;
    Ok(())
}

/// Runs the EKF over `mag_ut` repeatedly (state and M carried from pass to pass) until the parameters
/// stop changing or `max_passes` is reached. Progress is reported once per pass.
pub fn calibrate_ekf(
    mag_ut: &[Vector3<f64>],
    opts: &MagEkfOptions,
    progress: &mut dyn Progress,
) -> Result<MagEkfResult, MagEkfError> {
    let mut x0 = DVector::zeros(12);
    x0[0] = 1.0;
    x0[4] = 1.0;
    x0[8] = 1.0;
    let mut ekf = Ekf::new(
        x0,
        DMatrix::identity(12, 12) * opts.m0,
        DMatrix::identity(12, 12) * opts.q,
    )
    .map_err(MagEkfError::Ekf)?;
    // The per-sample steps run on fixed-size 12x12 matrices (`scalar_update`, the same arithmetic as
    // `Ekf::update` for one observation, tested equal) because 300 passes of 20000 samples through the
    // dynamically sized filter take minutes; the state goes back into `ekf` after every pass.
    let mut x = SVector::<f64, 12>::from_column_slice(ekf.x.as_slice());
    let mut mm = SMatrix::<f64, 12, 12>::from_column_slice(ekf.m.as_slice());
    let q = SMatrix::<f64, 12, 12>::from_column_slice(ekf.q.as_slice());
    let mut row = [0.0; 12];
    let mut passes = 0;
    let mut converged = false;
    while passes < opts.max_passes {
        let before = x;
        for m in mag_ut {
            mm += q; // Steps 1-4 with A = I (Eq. 5.20).
            let (k, b) = unpack_static(&x);
            jacobian(&k, &b, m, &mut row);
            let h = SVector::<f64, 12>::from_column_slice(&row);
            let z = m.norm_squared();
            let hx = observation(&k, &b, m, opts.field_ut);
            scalar_update(&mut x, &mut mm, &h, z - hx, opts.r).map_err(MagEkfError::Ekf)?;
        }
        passes += 1;
        ekf.x.copy_from_slice(x.as_slice());
        ekf.m.copy_from_slice(mm.as_slice());
        let dk = (0..9).map(|i| (x[i] - before[i]).abs()).fold(0.0, f64::max);
        let db = (9..12)
            .map(|i| (x[i] - before[i]).abs())
            .fold(0.0, f64::max);
        let stage = format!("EKF pass {passes}/{}", opts.max_passes);
        if !progress.report(passes as f64 / opts.max_passes as f64, &stage) {
            return Err(MagEkfError::Cancelled);
        }
        if dk < opts.tol_k && db < opts.tol_bias_ut {
            converged = true;
            break;
        }
    }
    let (k, bias) = unpack(&ekf.x);
    Ok(MagEkfResult {
        k,
        bias,
        passes,
        converged,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_update_equals_the_generic_ekf() {
        let mut x = SVector::<f64, 12>::from_fn(|i, _| 0.1 * i as f64);
        let mut m = SMatrix::<f64, 12, 12>::from_fn(|i, j| if i == j { 2.0 } else { 0.01 });
        let mut ekf = Ekf::new(
            DVector::from_column_slice(x.as_slice()),
            DMatrix::from_column_slice(12, 12, m.as_slice()),
            DMatrix::zeros(12, 12),
        )
        .unwrap();
        for step in 0..5 {
            let h = SVector::<f64, 12>::from_fn(|i, _| ((i + step) as f64).sin() * 30.0);
            let (z, hx) = (100.0 + step as f64, 90.0);
            scalar_update(&mut x, &mut m, &h, z - hx, 1e3).unwrap();
            ekf.update(
                &DVector::from_element(1, z),
                &DVector::from_element(1, hx),
                &DMatrix::from_row_slice(1, 12, h.as_slice()),
                &DMatrix::from_element(1, 1, 1e3),
            )
            .unwrap();
        }
        let dx = (DVector::from_column_slice(x.as_slice()) - &ekf.x).amax();
        let dm = (DMatrix::from_column_slice(12, 12, m.as_slice()) - &ekf.m).amax();
        assert!(dx < 1e-12 && dm < 1e-12, "{dx} {dm}");
    }

    #[test]
    fn eq_5_17_equals_the_norm_form() {
        let k = Matrix3::new(0.73, 0.01, 0.03, -0.007, 1.02, 0.1, -0.04, 0.04, 1.23);
        let b = Vector3::new(-21.5, 11.0, -50.3);
        let m = Vector3::new(10.0, -30.0, 2.0);
        let f = observation(&k, &b, &m, 52.0854);
        let alt = m.norm_squared() + 52.0854f64.powi(2) - (k * (m - b)).norm_squared();
        assert!((f - alt).abs() < 1e-9 * alt.abs(), "{f} vs {alt}");
    }

    #[test]
    fn appendix_a_jacobian_matches_finite_differences() {
        let k = Matrix3::new(0.73, 0.01, 0.03, -0.007, 1.02, 0.1, -0.04, 0.04, 1.23);
        let b = Vector3::new(-21.5, 11.0, -50.3);
        let m = Vector3::new(10.0, -30.0, 2.0);
        let mut j = [0.0; 12];
        jacobian(&k, &b, &m, &mut j);
        let mut x = DVector::zeros(12);
        for i in 0..9 {
            x[i] = k[(i / 3, i % 3)];
        }
        for i in 0..3 {
            x[9 + i] = b[i];
        }
        for c in 0..12 {
            let h = 1e-5 * x[c].abs().max(1.0);
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[c] += h;
            xm[c] -= h;
            let (kp, bp) = unpack(&xp);
            let (km, bm) = unpack(&xm);
            let fd =
                (observation(&kp, &bp, &m, 52.0) - observation(&km, &bm, &m, 52.0)) / (2.0 * h);
            assert!(
                (fd - j[c]).abs() < 1e-5 * (1.0 + fd.abs()),
                "column {c}: {} vs finite difference {fd}",
                j[c]
            );
        }
        // App. A's printed first row: 2 (m_x - b_x)(b_x K_x + b_y K_xy + b_z K_xz - K_x m_x - K_xy m_y - K_xz m_z).
        let printed = 2.0
            * (m.x - b.x)
            * (b.x * k[(0, 0)] + b.y * k[(0, 1)] + b.z * k[(0, 2)]
                - k[(0, 0)] * m.x
                - k[(0, 1)] * m.y
                - k[(0, 2)] * m.z);
        assert!((printed - j[0]).abs() < 1e-9 * printed.abs());
    }
}
