//! Rauch-Tung-Striebel forward-backward smoothing over the zero-velocity-aided error-state filter
//! (`zupt_eskf`), for offline tracks (files and finished recordings), as Colomar, Nilsson & Handel 2012,
//! "Smoothing for ZUPT-aided INSs", propose. Not in the thesis (its pipeline has no filter to smooth).
//!
//! The RTS recursion x_{k|N} = x_{k|k} + C_k (x_{k+1|N} - x_{k+1|k}), C_k = P_{k|k} Phi^T P_{k+1|k}^-1,
//! is run in its equivalent adjoint (modified Bryson-Frazier) form, which needs no inverse of P_{k+1|k}:
//!
//!   lambda_N = 0,   x_{k|N} = x_{k|k} - P_{k|k} lambda_k,
//!   lambda~_k = (I - K_k H_k)^T lambda_k - H_k^T S_k^-1 y_k   (per update at k, last one first),
//!   lambda_{k-1} = Phi_k^T lambda~_k.
//!
//! H's rows are sparse (`error_state::HRow`: a unit row, or a world-frame rate over the three gyro-bias
//! states), so an update costs 15 x M, a step without one only Phi^T (sparse): the
//! backward pass is cheaper than the forward one. Because the error state is reset to zero after every
//! injection, x_{k|k} is the forward filter's nominal state and the correction -P_{k|k} lambda_k applies to
//! it directly. The forward pass keeps the position and velocity rows of P_{k|k}, the linearisation of
//! Phi_k and, per update, K, S^-1 y and the rows of H (`error_state::History`). Position and velocity are smoothed; the
//! orientation output stays the forward filter's.

use crate::navigation::error_state::{phi_t, History, MAX_M};
use nalgebra::Vector3;

/// Backward pass: corrects the forward `position_m` (m) and `velocity_mps` (m/s) in place; the height
/// (z) only when `smooth_height` (with level-floor resets the forward height is redefined at every
/// stance, which the smoother cannot see: spreading its corrections backwards would undo the floor).
/// Returns false (and changes nothing) when the history does not cover the track.
pub fn smooth(
    history: &History,
    smooth_height: bool,
    position_m: &mut [Vector3<f64>],
    velocity_mps: &mut [Vector3<f64>],
) -> bool {
    let n = position_m.len().min(velocity_mps.len());
    if history.steps.len() < n {
        return false;
    }
    let h = if smooth_height { 1.0 } else { 0.0 };
    let mut lambda = [0.0f64; 15];
    for k in (0..n).rev() {
        let step = &history.steps[k];
        let mut d = [0.0; 6];
        for (di, row) in d.iter_mut().zip(&step.p_rows) {
            *di = -row.iter().zip(&lambda).map(|(a, b)| a * b).sum::<f64>();
        }
        position_m[k] += Vector3::new(d[0], d[1], h * d[2]);
        velocity_mps[k] += Vector3::new(d[3], d[4], h * d[5]);
        if k == 0 {
            break;
        }
        let ups = &history.updates[step.first_update..step.first_update + step.n_updates];
        for u in ups.iter().rev() {
            // lambda~ = lambda - H^T (K^T lambda + S^-1 y): every K^T lambda from the lambda before this
            // update, then spread over the rows' states.
            let mut w = [0.0; MAX_M];
            for (a, wa) in w.iter_mut().enumerate().take(u.m) {
                *wa = (0..15).map(|i| u.k[i][a] * lambda[i]).sum::<f64>() + u.s_inv_y[a];
            }
            for (row, wa) in u.h.iter().zip(&w).take(u.m) {
                for j in 0..row.n.min(row.idx.len()) {
                    lambda[row.idx[j]] -= row.coef[j] * wa;
                }
            }
        }
        lambda = phi_t(&lambda, &step.r, &step.fs, step.dt_s);
    }
    true
}
