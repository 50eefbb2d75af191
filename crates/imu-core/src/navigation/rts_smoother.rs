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
//! H selects states (unit rows), so an update costs 15 x M, a step without one only Phi^T (sparse): the
//! backward pass is cheaper than the forward one. Because the error state is reset to zero after every
//! injection, x_{k|k} is the forward filter's nominal state and the correction -P_{k|k} lambda_k applies to
//! it directly. The forward pass keeps the position and velocity rows of P_{k|k}, the linearisation of
//! Phi_k and, per update, K, S^-1 y and the selected states. Position and velocity are smoothed; the
//! orientation output stays the forward filter's.

use crate::navigation::zupt_eskf::{BA, BG, M3, P, TH, V};
use nalgebra::Vector3;

/// The most states one update selects (zero velocity + zero angular rate).
pub const MAX_M: usize = 6;

/// What one Kalman update leaves for the backward pass.
#[derive(Debug, Clone, PartialEq)]
pub struct UpdateRecord {
    /// Error-state indices H selects (the first `m`).
    pub idx: [usize; MAX_M],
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

/// y = Phi^T z for Phi = I + F dt of the error dynamics (blocks of `zupt_eskf::phi_vec`).
fn phi_t(z: &[f64; 15], r: &M3, fs: &M3, dt: f64) -> [f64; 15] {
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
            for a in 0..u.m {
                let kt: f64 = (0..15).map(|i| u.k[i][a] * lambda[i]).sum();
                lambda[u.idx[a]] -= kt + u.s_inv_y[a];
            }
        }
        lambda = phi_t(&lambda, &step.r, &step.fs, step.dt_s);
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::navigation::strapdown::G_MPS2;
    use crate::navigation::zupt_eskf::{run, EskfOptions};

    /// Phi^T by blocks equals the transpose of the dense I + F dt.
    #[test]
    fn phi_transpose_matches_dense() {
        let r: M3 = [[0.8, -0.6, 0.0], [0.6, 0.8, 0.0], [0.0, 0.0, 1.0]];
        let fs: M3 = [[0.0, -9.7, 1.2], [9.7, 0.0, -0.4], [-1.2, 0.4, 0.0]];
        let dt = 0.01;
        let mut phi = nalgebra::SMatrix::<f64, 15, 15>::identity();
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
    }

    /// A push along x between two still periods with a constant 0.3 m/s^2 error on the accelerometer during
    /// the push only (a model error the filter cannot see beforehand): the forward velocity drifts through
    /// the push and is corrected only when the stance comes; the smoothed one leans on both stances and is
    /// closer to the truth throughout the push.
    #[test]
    fn smoothing_beats_the_forward_filter_on_a_disturbed_push() {
        let dt = 0.005;
        let (mut t, mut acc, mut gyr, mut still, mut truth) =
            (vec![], vec![], vec![], vec![], vec![]);
        let mut v = 0.0;
        for k in 0..1200 {
            let ts = k as f64 * dt;
            // Still 0-2 s, a 1 s push (sine acceleration, 0.5 m), still 3-6 s.
            let push = (2.0..3.0).contains(&ts);
            let a = if push {
                std::f64::consts::PI * (std::f64::consts::TAU * (ts - 2.0)).sin()
            } else {
                0.0
            };
            t.push(ts);
            acc.push(Vector3::new(a + if push { 0.3 } else { 0.0 }, 0.0, G_MPS2));
            gyr.push(Vector3::zeros());
            still.push(!(2.0..3.05).contains(&ts));
            v += a * dt;
            truth.push(v);
        }
        let err = |smooth: bool| {
            let o = run(
                &t,
                &acc,
                &gyr,
                None,
                &still,
                &EskfOptions {
                    smooth,
                    ..EskfOptions::default()
                },
                &mut |_| true,
            )
            .unwrap();
            assert_eq!(o.smoothed, smooth);
            (400..610)
                .map(|k| (o.velocity_mps[k].x - truth[k]).abs())
                .sum::<f64>()
                / 210.0
        };
        let (fwd, sm) = (err(false), err(true));
        println!("mean velocity error during the push: forward {fwd} m/s, smoothed {sm} m/s");
        assert!(sm < 0.5 * fwd, "smoothed {sm} m/s, forward {fwd} m/s");
    }
}
