//! A generic extended Kalman filter that follows the ten steps of 5.3.3, with dynamic sizes.
//!
//! State model x[k] = A x[k-1] + n_p (Eq. 5.31 without control input; 5.40 linearised by 5.42),
//! observation z[k] = h(x[k]) + n_o linearised by H = dh/dx (Eq. 5.43). The caller evaluates h(x) and H
//! at the predicted state (steps 5 and 8) because the observation is what differs between uses.

use nalgebra::{DMatrix, DVector, SMatrix, SVector};
use thiserror::Error;

#[derive(Debug, Error, Clone, PartialEq)]
pub enum EkfError {
    #[error("EKF dimensions do not match: {0}")]
    Dimensions(String),
    #[error(
        "the innovation covariance H M H^T + R is singular: increase R or check the observation"
    )]
    SingularInnovation,
    #[error("the EKF state became non-finite: the filter diverged; lower Q or raise R")]
    Diverged,
}

/// EKF state: estimate x, its error covariance M (Eq. 5.38) and the process noise Q.
#[derive(Debug, Clone, PartialEq)]
pub struct Ekf {
    /// x[k|k], the state estimate.
    pub x: DVector<f64>,
    /// M[k|k], the minimum-MSE matrix (Eq. 5.38).
    pub m: DMatrix<f64>,
    /// Q, system noise covariance (Eq. 5.34).
    pub q: DMatrix<f64>,
}

impl Ekf {
    /// x[0], M[0] and Q (5.3.3: the initial values the filter needs).
    pub fn new(x0: DVector<f64>, m0: DMatrix<f64>, q: DMatrix<f64>) -> Result<Self, EkfError> {
        let n = x0.len();
        if m0.shape() != (n, n) || q.shape() != (n, n) {
            return Err(EkfError::Dimensions(format!(
                "state has {n} entries but M is {:?} and Q is {:?}",
                m0.shape(),
                q.shape()
            )));
        }
        Ok(Ekf { x: x0, m: m0, q })
    }

    /// Steps 1-4: transition matrix A (identity when `None`, as in Eq. 5.20 and 5.26), Q, and propagation of
    /// x (Eq. 5.33) and M (Eq. 5.34).
    pub fn predict(&mut self, a: Option<&DMatrix<f64>>) {
        match a {
            Some(a) => {
                self.x = a * &self.x;
                self.m = a * &self.m * a.transpose() + &self.q;
            }
            None => self.m += &self.q,
        }
    }

    /// Steps 5-10: with H (Eq. 5.43), R, the measurement z and h(x[k|k-1]), the gain (Eq. 5.35), the state
    /// update (Eq. 5.36) and the covariance update (Eq. 5.37, in Joseph form so M stays symmetric positive).
    pub fn update(
        &mut self,
        z: &DVector<f64>,
        h_x: &DVector<f64>,
        h: &DMatrix<f64>,
        r: &DMatrix<f64>,
    ) -> Result<(), EkfError> {
        let n = self.x.len();
        let p = z.len();
        if h_x.len() != p || h.shape() != (p, n) || r.shape() != (p, p) {
            return Err(EkfError::Dimensions(format!(
                "z has {p} entries, h(x) {}, H is {:?} (want ({p}, {n})), R is {:?}",
                h_x.len(),
                h.shape(),
                r.shape()
            )));
        }
        let mht = &self.m * h.transpose();
        let s = h * &mht + r;
        let s_inv = s.try_inverse().ok_or(EkfError::SingularInnovation)?;
        let k = &mht * s_inv;
        let innovation = z - h_x;
        let x_new = &self.x + &k * innovation;
        let i_kh = DMatrix::<f64>::identity(n, n) - &k * h;
        let m_new = &i_kh * &self.m * i_kh.transpose() + &k * r * k.transpose();
        if !x_new.iter().chain(m_new.iter()).all(|v| v.is_finite()) {
            return Err(EkfError::Diverged);
        }
        self.x = x_new;
        self.m = m_new;
        Ok(())
    }
}

/// Steps 5-10 of 5.3.3 for one scalar observation with innovation z - h(x) and variance r: gain
/// (Eq. 5.35), state (5.36) and the Joseph covariance (5.37) in rank-one terms, O(n^2), in place.
/// With s = h^T M h + r and k = M h / s, (I - k h^T) M (I - k h^T)^T + r k k^T
/// = M - k (Mh)^T - (Mh) k^T + s k k^T = M - s k k^T, since M h = s k. Each entry of the upper
/// triangle is M_ij - s (k_i k_j) and is copied to the lower one, so M stays exactly symmetric (it must
/// be symmetric on entry). Divergence is caught on x, k and M's diagonal: for a positive
/// semi-definite M, |M_ij| <= sqrt(M_ii M_jj), so finite diagonals bound the rest. On an error the
/// filter has diverged and `m` is left part-updated (`x` untouched).
pub fn scalar_update<const N: usize>(
    x: &mut SVector<f64, N>,
    m: &mut SMatrix<f64, N, N>,
    h: &SVector<f64, N>,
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
    if !(k.sum() + x_new.sum()).is_finite() {
        return Err(EkfError::Diverged);
    }
    let ka: [f64; N] = k.into();
    // Column-major storage: cols[j][i] is M_ij.
    let cols = &mut m.data.0;
    for j in 0..N {
        let kj = ka[j];
        for i in 0..=j {
            let v = cols[j][i] - s * (ka[i] * kj);
            cols[j][i] = v;
            cols[i][j] = v;
        }
    }
    if !(0..N).map(|i| cols[i][i]).sum::<f64>().is_finite() {
        return Err(EkfError::Diverged);
    }
    *x = x_new;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A constant scalar observed through noise: the EKF with A = I, Q = 0 is the running mean.
    #[test]
    fn constant_state_converges_to_the_mean() {
        let mut f = Ekf::new(
            DVector::from_element(1, 0.0),
            DMatrix::from_element(1, 1, 1e6),
            DMatrix::zeros(1, 1),
        )
        .unwrap();
        let zs = [4.9, 5.2, 5.1, 4.8, 5.0, 5.0];
        for z in zs {
            f.predict(None);
            let h = DMatrix::from_element(1, 1, 1.0);
            f.update(
                &DVector::from_element(1, z),
                &f.x.clone(),
                &h,
                &DMatrix::from_element(1, 1, 0.01),
            )
            .unwrap();
        }
        let mean: f64 = zs.iter().sum::<f64>() / zs.len() as f64;
        assert!((f.x[0] - mean).abs() < 1e-6, "{} vs {mean}", f.x[0]);
        // M tends to R / N.
        assert!((f.m[(0, 0)] - 0.01 / 6.0).abs() < 1e-6);
    }

    /// A 2-state linear system (position, velocity) with A != I tracks a constant-velocity truth.
    #[test]
    fn tracks_constant_velocity_with_transition_matrix() {
        let dt = 0.1;
        let a = DMatrix::from_row_slice(2, 2, &[1.0, dt, 0.0, 1.0]);
        let mut f = Ekf::new(
            DVector::from_vec(vec![0.0, 0.0]),
            DMatrix::identity(2, 2) * 100.0,
            DMatrix::identity(2, 2) * 1e-9,
        )
        .unwrap();
        let h = DMatrix::from_row_slice(1, 2, &[1.0, 0.0]);
        for k in 1..=200 {
            f.predict(Some(&a));
            let z = DVector::from_element(1, 2.0 * k as f64 * dt + 1.0);
            let hx = &h * &f.x;
            f.update(&z, &hx, &h, &DMatrix::from_element(1, 1, 1e-4))
                .unwrap();
        }
        assert!((f.x[1] - 2.0).abs() < 1e-3, "velocity {}", f.x[1]);
    }

    #[test]
    fn wrong_dimensions_are_an_error() {
        assert!(Ekf::new(
            DVector::zeros(3),
            DMatrix::zeros(2, 2),
            DMatrix::zeros(3, 3)
        )
        .is_err());
        let mut f = Ekf::new(
            DVector::zeros(2),
            DMatrix::identity(2, 2),
            DMatrix::zeros(2, 2),
        )
        .unwrap();
        let e = f.update(
            &DVector::zeros(1),
            &DVector::zeros(1),
            &DMatrix::zeros(1, 3),
            &DMatrix::identity(1, 1),
        );
        assert!(matches!(e, Err(EkfError::Dimensions(_))));
    }
}
