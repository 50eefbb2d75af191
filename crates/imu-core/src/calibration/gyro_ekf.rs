//! The thesis's gyrometer EKF as written (5.1.3, Eq. 5.21-5.27, Jacobian of App. B, settings of 6.3.2).
//!
//! State x = [S_g,x S_g,y S_g,z S_g,xy S_g,xz S_g,yx S_g,yz S_g,zx S_g,zy b_g,x b_g,y b_g,z] (Eq. 5.24), constant
//! (A = I, Eq. 5.26). Observation: the calibrated magnetometer m_m(t) = S_g R(t) (m_m(t-1) + bias_g) (Eq. 5.23),
//! with R(t) the small-angle matrix of the *raw* gyro rate (Eq. 3.21). R = 1e8 I3, Q = 1e-10 I12, x0 = identity and
//! zero (6.3.2). Kept as written to reproduce the thesis; the formulation is inconsistent: S_g multiplies the whole
//! rotated vector instead of correcting the rate inside R, so its truth is S_g ~ R_true R(t)^-1 ~ I whatever T_g is,
//! and bias_g is added to the magnetometer vector (uT), not to the rate. App. B prints (m_m(t-1) - b_g) where
//! Eq. 5.23 has + bias_g; we follow Eq. 5.23 and use its exact Jacobian (App. B's entries with that sign).
//! `gyro_calibration` has the consistent method.

use crate::calibration::CalibrationError;
use crate::math::ekf::{scalar_update, Ekf};
use crate::math::rotation::small_angle_matrix;
use crate::progress::Progress;
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};

/// The settings of 6.3.2.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GyroEkfOptions {
    /// Observation noise R (times I3), uT^2. Thesis: 1e8.
    pub r: f64,
    /// Process noise Q (times I12). Thesis: 1e-10.
    pub q: f64,
    /// Initial covariance M[0] (times I12); the thesis does not print it.
    pub m0: f64,
    /// Passes over the data (the thesis ran "a large number", its bias settling after 1000).
    pub passes: usize,
}

impl Default for GyroEkfOptions {
    fn default() -> Self {
        GyroEkfOptions {
            r: 1e8,
            q: 1e-10,
            m0: 1.0,
            passes: 20,
        }
    }
}

/// What the thesis EKF estimates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GyroEkfResult {
    /// S_g (Eq. 5.22), dimensionless.
    pub s_g: Matrix3<f64>,
    /// bias_g of Eq. 5.23 (added to the magnetometer vector, so in uT).
    pub bias_g: Vector3<f64>,
    pub passes: usize,
    /// RMS of the last pass's innovations m_m(t) - h(x), uT.
    pub residual_rms: f64,
}

/// S_g from the state order of Eq. 5.24.
pub fn s_from_state(x: &[f64]) -> Matrix3<f64> {
    Matrix3::new(x[0], x[3], x[4], x[5], x[1], x[6], x[7], x[8], x[2])
}

/// (row, col) of S_g for each of the first nine state entries (Eq. 5.24 order).
const S_INDEX: [(usize, usize); 9] = [
    (0, 0),
    (1, 1),
    (2, 2),
    (0, 1),
    (0, 2),
    (1, 0),
    (1, 2),
    (2, 0),
    (2, 1),
];

/// Runs the EKF over `mag_ut` (calibrated magnetometer) and the raw gyro `gyr_rad_s`, `passes` times.
///
/// R = r I3 is diagonal, so the 3-vector update (Eq. 5.35-5.37) is done as three scalar updates in turn,
/// each with the linearised innovation z_i - h_i(x[k|k-1]) - H_i (x - x[k|k-1]): the same posterior as
/// the 3x3 form (tested to 1e-9), in O(n^2) rank-one terms per component instead of dense 12x12 products.
pub fn gyro_ekf_thesis(
    t_s: &[f64],
    gyr_rad_s: &[Vector3<f64>],
    mag_ut: &[Vector3<f64>],
    opts: &GyroEkfOptions,
    progress: &mut dyn Progress,
) -> Result<GyroEkfResult, CalibrationError> {
    let n = t_s.len();
    if n < 2 || gyr_rad_s.len() != n || mag_ut.len() != n {
        return Err(CalibrationError::Degenerate(
            "the gyrometer EKF needs at least two samples of gyrometer and magnetometer data"
                .into(),
        ));
    }
    let mut x = SVector::<f64, 12>::zeros();
    x[0] = 1.0;
    x[1] = 1.0;
    x[2] = 1.0;
    // The generic filter checks the settings; the steps run on fixed-size matrices below.
    Ekf::new(
        DVector::from_column_slice(x.as_slice()),
        DMatrix::identity(12, 12) * opts.m0,
        DMatrix::identity(12, 12) * opts.q,
    )
    .map_err(|e| CalibrationError::Degenerate(e.to_string()))?;
    let mut mm = SMatrix::<f64, 12, 12>::identity() * opts.m0;
    let mut rms = 0.0;
    let passes = opts.passes.max(1);
    for pass in 0..passes {
        let mut sum2 = 0.0;
        for k in 1..n {
            let dt = t_s[k] - t_s[k - 1];
            let rot = small_angle_matrix(&gyr_rad_s[k], dt);
            for i in 0..12 {
                mm[(i, i)] += opts.q; // Steps 1-4 with A = I (Eq. 5.26).
            }
            let s = s_from_state(x.as_slice());
            let b = Vector3::new(x[9], x[10], x[11]);
            let v = rot * (mag_ut[k - 1] + b);
            let hx = s * v;
            let sr = s * rot;
            sum2 += (mag_ut[k] - hx).norm_squared();
            let x_pred = x;
            for rr in 0..3 {
                // Row rr of H: d h_r / d S_rc = v_c; d h / d b = S R (App. B).
                let mut h = SVector::<f64, 12>::zeros();
                for (col, &(r0, c0)) in S_INDEX.iter().enumerate() {
                    if r0 == rr {
                        h[col] = v[c0];
                    }
                }
                for cc in 0..3 {
                    h[9 + cc] = sr[(rr, cc)];
                }
                let innovation = mag_ut[k][rr] - hx[rr] - h.dot(&(x - x_pred));
                scalar_update(&mut x, &mut mm, &h, innovation, opts.r)
                    .map_err(|e| CalibrationError::Degenerate(e.to_string()))?;
            }
        }
        rms = (sum2 / (3 * (n - 1)) as f64).sqrt();
        if !progress.report(
            (pass + 1) as f64 / passes as f64,
            &format!("gyrometer EKF pass {}/{}", pass + 1, passes),
        ) {
            return Err(CalibrationError::Cancelled);
        }
    }
    Ok(GyroEkfResult {
        s_g: s_from_state(x.as_slice()),
        bias_g: Vector3::new(x[9], x[10], x[11]),
        passes,
        residual_rms: rms,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;
    use nalgebra::UnitQuaternion;

    /// The filter as first written: the generic dynamic EKF with the 3-vector update. Test oracle only.
    fn gyro_ekf_dense(
        t_s: &[f64],
        gyr_rad_s: &[Vector3<f64>],
        mag_ut: &[Vector3<f64>],
        opts: &GyroEkfOptions,
        progress: &mut dyn Progress,
    ) -> Result<GyroEkfResult, CalibrationError> {
        let n = t_s.len();
        if n < 2 || gyr_rad_s.len() != n || mag_ut.len() != n {
            return Err(CalibrationError::Degenerate(
                "the gyrometer EKF needs at least two samples of gyrometer and magnetometer data"
                    .into(),
            ));
        }
        let mut x0 = DVector::zeros(12);
        x0[0] = 1.0;
        x0[1] = 1.0;
        x0[2] = 1.0;
        let mut f = Ekf::new(
            x0,
            DMatrix::identity(12, 12) * opts.m0,
            DMatrix::identity(12, 12) * opts.q,
        )
        .map_err(|e| CalibrationError::Degenerate(e.to_string()))?;
        let r = DMatrix::identity(3, 3) * opts.r;
        let mut h = DMatrix::zeros(3, 12);
        let mut rms = 0.0;
        let passes = opts.passes.max(1);
        for pass in 0..passes {
            let mut sum2 = 0.0;
            for k in 1..n {
                let dt = t_s[k] - t_s[k - 1];
                let rot = small_angle_matrix(&gyr_rad_s[k], dt);
                f.predict(None);
                let s = s_from_state(f.x.as_slice());
                let b = Vector3::new(f.x[9], f.x[10], f.x[11]);
                let v = rot * (mag_ut[k - 1] + b);
                let hx = s * v;
                // d h_r / d S_rc = v_c; d h / d b = S R (App. B).
                h.fill(0.0);
                for (col, &(rr, cc)) in S_INDEX.iter().enumerate() {
                    h[(rr, col)] = v[cc];
                }
                let sr = s * rot;
                for rr in 0..3 {
                    for cc in 0..3 {
                        h[(rr, 9 + cc)] = sr[(rr, cc)];
                    }
                }
                let z = DVector::from_column_slice(mag_ut[k].as_slice());
                let hxd = DVector::from_column_slice(hx.as_slice());
                sum2 += (mag_ut[k] - hx).norm_squared();
                f.update(&z, &hxd, &h, &r)
                    .map_err(|e| CalibrationError::Degenerate(e.to_string()))?;
            }
            rms = (sum2 / (3 * (n - 1)) as f64).sqrt();
            if !progress.report(
                (pass + 1) as f64 / passes as f64,
                &format!("gyrometer EKF pass {}/{}", pass + 1, passes),
            ) {
                return Err(CalibrationError::Cancelled);
            }
        }
        Ok(GyroEkfResult {
            s_g: s_from_state(f.x.as_slice()),
            bias_g: Vector3::new(f.x[9], f.x[10], f.x[11]),
            passes,
            residual_rms: rms,
        })
    }

    /// Sequential scalar updates equal the 3-vector update of the generic filter to 1e-9 on a short
    /// run with a scaled, biased gyro and a noisy field (so the filter moves).
    #[test]
    fn sequential_scalar_updates_equal_the_dense_vector_update() {
        let n = 600;
        let dt = 0.005;
        let mut q = UnitQuaternion::identity();
        let field = Vector3::new(5.0, 20.0, -48.0);
        let (mut t, mut g, mut m) = (Vec::new(), Vec::new(), Vec::new());
        for k in 0..n {
            let w = Vector3::new(
                1.5 * (k as f64 * 0.01).sin(),
                -0.8,
                0.6 * (k as f64 * 0.03).cos(),
            );
            t.push(k as f64 * dt);
            g.push(w * 1.3 + Vector3::new(0.05, -0.02, 0.01));
            m.push(
                q.inverse() * field
                    + Vector3::new((k as f64).sin(), (k as f64 * 1.7).cos(), 0.3) * 0.5,
            );
            q *= UnitQuaternion::from_scaled_axis(w * dt);
        }
        let o = GyroEkfOptions {
            passes: 2,
            r: 1e2,
            ..Default::default()
        };
        let fast = gyro_ekf_thesis(&t, &g, &m, &o, &mut Silent).unwrap();
        let dense = gyro_ekf_dense(&t, &g, &m, &o, &mut Silent).unwrap();
        let ds = (fast.s_g - dense.s_g).amax() / dense.s_g.amax();
        let db = (fast.bias_g - dense.bias_g).amax() / dense.bias_g.amax();
        assert!(ds < 1e-9 && db < 1e-9, "S_g {ds:e}, bias_g {db:e}");
        assert!((fast.residual_rms - dense.residual_rms).abs() < 1e-9 * dense.residual_rms);
        let moved = (dense.s_g - Matrix3::identity())
            .amax()
            .max(dense.bias_g.amax());
        assert!(moved > 1e-2, "the filter moved only {moved}");
    }

    /// The Jacobian used above matches central differences of h(x) = S R (m + b).
    #[test]
    fn jacobian_matches_finite_differences() {
        let x: Vec<f64> = vec![
            1.1, 0.9, 1.05, 0.02, -0.03, 0.01, 0.04, -0.02, 0.03, 0.5, -0.2, 0.1,
        ];
        let rot = small_angle_matrix(&Vector3::new(0.3, -0.2, 0.5), 0.01);
        let m = Vector3::new(10.0, -20.0, 40.0);
        let h = |x: &[f64]| s_from_state(x) * rot * (m + Vector3::new(x[9], x[10], x[11]));
        let s = s_from_state(&x);
        let v = rot * (m + Vector3::new(x[9], x[10], x[11]));
        for col in 0..12 {
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[col] += 1e-6;
            xm[col] -= 1e-6;
            let d = (h(&xp) - h(&xm)) / 2e-6;
            for rr in 0..3 {
                let analytic = if col < 9 {
                    let (r0, c0) = S_INDEX[col];
                    if r0 == rr {
                        v[c0]
                    } else {
                        0.0
                    }
                } else {
                    (s * rot)[(rr, col - 9)]
                };
                assert!((d[rr] - analytic).abs() < 1e-6, "col {col} row {rr}");
            }
        }
    }

    /// With a perfect gyro and noise-free field the EKF stays at S_g = I, b = 0 (its fixed point): the printed
    /// formulation cannot see a gyro scale error inside R.
    #[test]
    fn perfect_data_keeps_identity() {
        let n = 400;
        let dt = 0.01;
        let w = Vector3::new(0.4, -0.3, 0.2);
        let mut q = UnitQuaternion::identity();
        let field = Vector3::new(0.0, 20.0, -48.0);
        let mut t = Vec::new();
        let mut g = Vec::new();
        let mut m = Vec::new();
        for k in 0..n {
            t.push(k as f64 * dt);
            g.push(w);
            m.push(q.inverse() * field);
            q *= UnitQuaternion::from_scaled_axis(w * dt);
        }
        let r = gyro_ekf_thesis(
            &t,
            &g,
            &m,
            &GyroEkfOptions {
                passes: 2,
                ..Default::default()
            },
            &mut Silent,
        )
        .unwrap();
        assert!(
            (r.s_g - Matrix3::identity()).abs().max() < 1e-3,
            "{}",
            r.s_g
        );
        assert!(r.bias_g.norm() < 0.05, "{}", r.bias_g);
    }
}
