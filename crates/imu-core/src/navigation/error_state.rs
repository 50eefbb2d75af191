//! The 15-state error state of the zero-velocity-aided filter and what its forward pass leaves for the
//! smoother: the layout, the sparse transition Phi = I + F dt, and the per-step and per-update records.
//! Shared below both `zupt_eskf` (which fills them) and `rts_smoother` (which reads them), so that the
//! arrows run one way: zupt_eskf -> rts_smoother -> error_state.
//!
//! Error state: dx = [dp (m), dv (m/s), dtheta (rad, world frame: q_true = Exp(dtheta) q), db_a (m/s^2),
//! db_g (rad/s)].

use nalgebra::SMatrix;

/// 15 x 15 covariance.
pub type Cov15 = SMatrix<f64, 15, 15>;

/// Offsets of the blocks in the error state: position, velocity, attitude, accelerometer bias, gyro bias.
pub const P: usize = 0;
pub const V: usize = 3;
pub const TH: usize = 6;
pub const BA: usize = 9;
pub const BG: usize = 12;

/// A 3 x 3 matrix as row arrays (plain loops stay fast whatever the optimisation level, e.g. the
/// size-optimised wasm build).
pub type M3 = [[f64; 3]; 3];

/// The rows of a nalgebra 3 x 3 matrix.
#[inline]
pub fn rows(m: &nalgebra::Matrix3<f64>) -> M3 {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

/// x <- Phi x for one 15-vector, Phi = I + F dt of the error dynamics (dp' = dv,
/// dv' = -[f]x dtheta - R db_a, dtheta' = -R db_g). Order matters: each block uses blocks not yet updated.
#[inline]
pub fn phi_vec(x: &mut [f64], r: &M3, fs: &M3, dt: f64) {
    for i in 0..3 {
        x[P + i] += dt * x[V + i];
    }
    for i in 0..3 {
        let mut a = 0.0;
        for k in 0..3 {
            a += fs[i][k] * x[TH + k] + r[i][k] * x[BA + k];
        }
        x[V + i] -= dt * a;
    }
    for i in 0..3 {
        let mut a = 0.0;
        for k in 0..3 {
            a += r[i][k] * x[BG + k];
        }
        x[TH + i] -= dt * a;
    }
}

/// Columns of `m` in place: m <- Phi m (blocks as row arrays).
#[inline]
pub fn phi_left_rows(m: &mut Cov15, r: &M3, fs: &M3, dt: f64) {
    for col in m.as_mut_slice().chunks_exact_mut(15) {
        phi_vec(col, r, fs, dt);
    }
}

/// In-place transpose of the column-major 15 x 15 storage.
#[inline]
pub fn transpose15(d: &mut [f64]) {
    for c in 0..15 {
        for r in (c + 1)..15 {
            d.swap(c * 15 + r, r * 15 + c);
        }
    }
}

/// y = Phi^T z for Phi = I + F dt of the error dynamics (the transpose of `phi_vec`).
#[inline]
pub fn phi_t(z: &[f64; 15], r: &M3, fs: &M3, dt: f64) -> [f64; 15] {
    let mut y = *z;
    for i in 0..3 {
        y[V + i] += dt * z[P + i];
        let (mut a, mut b, mut c) = (0.0, 0.0, 0.0);
        for k in 0..3 {
            a += fs[k][i] * z[V + k];
            b += r[k][i] * z[V + k];
            c += r[k][i] * z[TH + k];
        }
        y[TH + i] -= dt * a;
        y[BA + i] -= dt * b;
        y[BG + i] -= dt * c;
    }
    y
}

/// The most measurement rows one update has (zero velocity + zero angular rate).
pub const MAX_M: usize = 6;
/// The most error-state entries one measurement row touches (a unit row: 1; a world-frame rate: 3).
pub const ROW_NNZ: usize = 3;

/// One sparse measurement row of H: `coef[j]` at error-state index `idx[j]`, for j < `n`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HRow {
    pub idx: [usize; ROW_NNZ],
    pub coef: [f64; ROW_NNZ],
    /// Entries used (1..=ROW_NNZ).
    pub n: usize,
}

impl HRow {
    /// The row selecting one state.
    #[inline]
    pub fn unit(i: usize) -> Self {
        HRow {
            idx: [i, i, i],
            coef: [1.0, 0.0, 0.0],
            n: 1,
        }
    }

    /// The row with three entries (e.g. a world-frame rate over the gyro-bias states).
    #[inline]
    pub fn three(idx: [usize; 3], coef: [f64; 3]) -> Self {
        HRow { idx, coef, n: 3 }
    }

    /// h . x for a 15-vector (or a column of P).
    #[inline]
    pub fn dot(&self, x: &[f64]) -> f64 {
        let mut v = self.coef[0] * x[self.idx[0]];
        for j in 1..self.n.min(ROW_NNZ) {
            v += self.coef[j] * x[self.idx[j]];
        }
        v
    }
}

/// What one Kalman update leaves for the backward pass.
#[derive(Debug, Clone, PartialEq)]
pub struct UpdateRecord {
    /// The rows of H (the first `m`).
    pub h: [HRow; MAX_M],
    pub m: usize,
    /// Gain K (15 x m, row-major).
    pub k: [[f64; MAX_M]; 15],
    /// S^-1 y (m).
    pub s_inv_y: [f64; MAX_M],
}

/// What one forward step k leaves for the backward pass.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// Position and velocity rows (6 x 15, row-major) of P_{k|k}.
    pub p_rows: [[f64; 15]; 6],
    /// Linearisation of Phi_k (the prediction from k-1 to k): body -> world rotation, [f_world]x (m/s^2),
    /// step (s). Unused at k = 0.
    pub r: M3,
    pub fs: M3,
    pub dt_s: f64,
    /// This step's updates: `updates[first_update..first_update + n_updates]` of the history.
    pub first_update: usize,
    pub n_updates: usize,
}

/// The forward filter's history (`steps[k]` is step k).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct History {
    pub steps: Vec<StepRecord>,
    pub updates: Vec<UpdateRecord>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Phi^T by blocks equals the transpose of the dense I + F dt.
    #[test]
    fn phi_transpose_matches_dense() {
        let r: M3 = [[0.8, -0.6, 0.0], [0.6, 0.8, 0.0], [0.0, 0.0, 1.0]];
        let fs: M3 = [[0.0, -9.7, 1.2], [9.7, 0.0, -0.4], [-1.2, 0.4, 0.0]];
        let dt = 0.01;
        let mut phi = SMatrix::<f64, 15, 15>::identity();
        for i in 0..3 {
            phi[(P + i, V + i)] = dt;
            for j in 0..3 {
                phi[(V + i, TH + j)] = -fs[i][j] * dt;
                phi[(V + i, BA + j)] = -r[i][j] * dt;
                phi[(TH + i, BG + j)] = -r[i][j] * dt;
            }
        }
        let z: [f64; 15] = std::array::from_fn(|i| (i as f64 * 0.7).sin());
        let want = phi.transpose() * nalgebra::SVector::<f64, 15>::from_column_slice(&z);
        let got = phi_t(&z, &r, &fs, dt);
        for i in 0..15 {
            assert!((got[i] - want[i]).abs() < 1e-12, "{i}");
        }
        // And phi_vec is Phi itself.
        let mut x = z;
        phi_vec(&mut x, &r, &fs, dt);
        let want = phi * nalgebra::SVector::<f64, 15>::from_column_slice(&z);
        for i in 0..15 {
            assert!((x[i] - want[i]).abs() < 1e-12, "{i}");
        }
    }
}
