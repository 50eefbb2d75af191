//! Rauch-Tung-Striebel forward-backward smoothing over the zero-velocity-aided error-state filter
//! (`zupt_eskf`), for offline tracks (files and finished recordings), as Colomar, Nilsson & Handel 2012,
//! "Smoothing for ZUPT-aided INSs", propose. Not in the thesis (its pipeline has no filter to smooth).
//!
//! The forward filter records, at every step k, its corrected covariance P_{k-1|k-1} before the
//! prediction, the linearisation of Phi_k (rotation, [f]x, dt) and the correction u_k it injected into the
//! nominal state at k (zero-velocity, heading and level-floor updates). Because the error state is reset
//! to zero after every injection, the RTS recursion x_{k|N} = x_{k|k} + C_k (x_{k+1|N} - x_{k+1|k}),
//! C_k = P_{k|k} Phi^T P_{k+1|k}^-1, becomes on the smoothed error d_k (relative to the filtered state):
//!
//!   d_N = 0,   d_k = P_{k|k} Phi_{k+1}^T P_{k+1|k}^-1 (d_{k+1} + u_{k+1}),
//!
//! with P_{k+1|k} recomputed from P_{k|k} (no inverse is formed: one Cholesky solve per sample). Position
//! and velocity are corrected by d_k; the swing between two stances then leans on both stances, not only
//! the one before it. The orientation output stays the forward filter's.

use crate::navigation::zupt_eskf::{propagate_cov, Cov15, EskfNoise, M3};
use nalgebra::Vector3;

/// What one forward step leaves for the backward pass.
#[derive(Debug, Clone, PartialEq)]
pub struct StepRecord {
    /// Upper triangle (row-major, i <= j) of P_{k-1|k-1}.
    pub p_prev: [f64; 120],
    /// Linearisation of Phi_k: body -> world rotation, [f_world]x (m/s^2), step (s).
    pub r: M3,
    pub fs: M3,
    pub dt_s: f64,
    /// Correction injected into the nominal state at step k (error-state order).
    pub u: [f64; 15],
}

/// The forward filter's history (`steps[k - 1]` is step k).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct History {
    pub steps: Vec<StepRecord>,
}

pub(crate) fn pack(p: &Cov15) -> [f64; 120] {
    let mut out = [0.0; 120];
    let mut n = 0;
    for i in 0..15 {
        for j in i..15 {
            out[n] = p[(i, j)];
            n += 1;
        }
    }
    out
}

fn unpack(u: &[f64; 120]) -> Cov15 {
    let mut p = Cov15::zeros();
    let mut n = 0;
    for i in 0..15 {
        for j in i..15 {
            p[(i, j)] = u[n];
            p[(j, i)] = u[n];
            n += 1;
        }
    }
    p
}

/// Solves A x = b in place for a symmetric positive definite 15 x 15 A (Cholesky); false when A is not
/// positive definite (then b is left unusable).
fn cholesky_solve(a: &mut Cov15, b: &mut [f64; 15]) -> bool {
    // Lower factor in place (column-major storage: a[(i, j)], i >= j).
    for j in 0..15 {
        let mut d = a[(j, j)];
        for k in 0..j {
            d -= a[(j, k)] * a[(j, k)];
        }
        if d.is_nan() || d <= 0.0 {
            return false;
        }
        let d = d.sqrt();
        a[(j, j)] = d;
        for i in (j + 1)..15 {
            let mut s = a[(i, j)];
            for k in 0..j {
                s -= a[(i, k)] * a[(j, k)];
            }
            a[(i, j)] = s / d;
        }
    }
    for i in 0..15 {
        let mut s = b[i];
        for k in 0..i {
            s -= a[(i, k)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    for i in (0..15).rev() {
        let mut s = b[i];
        for k in (i + 1)..15 {
            s -= a[(k, i)] * b[k];
        }
        b[i] = s / a[(i, i)];
    }
    true
}

/// y = Phi^T z for Phi = I + F dt of the error dynamics (blocks of `zupt_eskf::phi_vec`).
fn phi_t(z: &[f64; 15], r: &M3, fs: &M3, dt: f64) -> [f64; 15] {
    use crate::navigation::zupt_eskf::{BA, BG, P, TH, V};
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

/// Backward pass: corrects the forward `position_m` (m) and `velocity_mps` (m/s) in place; the height
/// (z) only when `smooth_height` (with level-floor resets the forward height is redefined at every
/// stance, which the smoother cannot see: spreading its corrections backwards would undo the floor).
/// Returns the number of steps whose predicted covariance could not be factorised (their correction is
/// carried through unchanged; 0 on a healthy run).
pub fn smooth(
    history: &History,
    noise: &EskfNoise,
    smooth_height: bool,
    position_m: &mut [Vector3<f64>],
    velocity_mps: &mut [Vector3<f64>],
) -> usize {
    let n = position_m.len().min(velocity_mps.len());
    if n < 2 || history.steps.len() + 1 < n {
        return 0;
    }
    let mut d = [0.0f64; 15];
    let mut failed = 0;
    for k in (0..n - 1).rev() {
        let step = &history.steps[k];
        let mut v = [0.0; 15];
        for i in 0..15 {
            v[i] = d[i] + step.u[i];
        }
        let p_kk = unpack(&step.p_prev);
        let mut p_pred = p_kk;
        propagate_cov(&mut p_pred, &step.r, &step.fs, step.dt_s, noise);
        let mut z = v;
        if !cholesky_solve(&mut p_pred, &mut z) {
            failed += 1;
            continue;
        }
        let w = phi_t(&z, &step.r, &step.fs, step.dt_s);
        let mut next = [0.0; 15];
        for (i, out) in next.iter_mut().enumerate() {
            let mut s = 0.0;
            for (j, wj) in w.iter().enumerate() {
                s += p_kk[(i, j)] * wj;
            }
            *out = s;
        }
        d = next;
        let h = if smooth_height { 1.0 } else { 0.0 };
        position_m[k] += Vector3::new(d[0], d[1], h * d[2]);
        velocity_mps[k] += Vector3::new(d[3], d[4], h * d[5]);
    }
    failed
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cholesky_and_transpose_are_right() {
        let m = Cov15::from_fn(|i, j| ((i * 31 + j * 17) % 11) as f64 - 5.0);
        let mut a = m * m.transpose() + Cov15::identity();
        let x: [f64; 15] = std::array::from_fn(|i| i as f64 - 7.0);
        let xv = nalgebra::SVector::<f64, 15>::from_column_slice(&x);
        let bv = a * xv;
        let mut b: [f64; 15] = std::array::from_fn(|i| bv[i]);
        assert!(cholesky_solve(&mut a, &mut b));
        for i in 0..15 {
            assert!((b[i] - x[i]).abs() < 1e-9, "{i}: {} vs {}", b[i], x[i]);
        }
        assert_eq!(unpack(&pack(&(m * m.transpose()))), m * m.transpose());
        let mut neg = -Cov15::identity();
        assert!(!cholesky_solve(&mut neg, &mut [1.0; 15]));
    }
}
