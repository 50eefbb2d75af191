//! The thesis's position pipeline (5.2, 5.4, 5.5), reproduced faithfully so its drift can be measured:
//!
//! 1. gravity from the accelerometer at rest: the mean reading over the initial still period (Eq. 5.28:
//!    at rest a_m = -g, so the reading is the specific force of gravity, +9.81 up);
//! 2. gravity carried into the gyrometer basis by T_a^g (Eq. 5.30) and propagated with the gyro's
//!    small-angle rotation matrices R(t) (Eq. 3.21, passive form), g(t) = R(t) g(t-1) (Eq. 5.29); the
//!    accumulated rotation matrix is re-orthonormalised by modified Gram-Schmidt at every step (5.5);
//! 3. gravity removed after the change of basis: a(t) = T_a^g a_m(t) - g(t) (Eq. 5.46, with g(t) the
//!    reading of gravity, which is why the sign differs from the printed equation's -R T g);
//! 4. velocity and position by one of the four quadratures of 3.5 (Eq. 5.44, 5.45).
//!
//! Deviation from the thesis: it integrates a(t) in the sensor's own (rotating) basis; here a(t) is first
//! expressed in the basis of the initial still pose with the same accumulated rotation, then levelled
//! (z up). For a board that does not rotate (6.6.4) the two coincide; for one that does, only this one can
//! match the truth. Nothing corrects the drift: that is the point (ch. 7).

use crate::math::gram_schmidt::modified_gram_schmidt;
use crate::math::quadrature::{cumulative, QuadratureError, Rule};
use crate::math::rotation::{exact_frame_rotation, small_angle_matrix};
use crate::navigation::strapdown::initial_attitude;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use thiserror::Error;

/// How each step's rotation is formed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RotationForm {
    /// Eq. 3.21: product of the small-angle matrices of Eq. 3.12-3.14 (the thesis).
    #[default]
    SmallAngle,
    /// The exact rotation of the same rate increment (`rotation::exact_frame_rotation`).
    Exact,
}

/// Settings of the thesis pipeline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ThesisOptions {
    /// Quadrature of 3.5 for both integrations.
    pub rule: Rule,
    pub rotation: RotationForm,
    /// Re-orthonormalise the accumulated rotation by modified Gram-Schmidt every step (5.5).
    pub gram_schmidt: bool,
    /// T_a^g, change of basis from the accelerometer to the gyrometer (Eq. 5.30); identity when the
    /// calibrated sensors share a basis.
    pub t_a_g: Matrix3<f64>,
    /// Rate of a step: the sample's own rate (Eq. 3.20, `false`) or the mean of the step's two samples.
    pub mean_rate: bool,
}

impl Default for ThesisOptions {
    fn default() -> Self {
        ThesisOptions {
            rule: Rule::Trapezoid,
            rotation: RotationForm::SmallAngle,
            gram_schmidt: true,
            t_a_g: Matrix3::identity(),
            mean_rate: false,
        }
    }
}

/// Why the thesis pipeline cannot run.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum ThesisError {
    #[error("the initial still period is empty: the recording must start with the board at rest")]
    NoRest,
    #[error(
        "the accelerometer reads no gravity at rest (|a| = {0} m/s^2): check the recording's units"
    )]
    NoGravity(f64),
    #[error("the accumulated rotation matrix collapsed at sample {0}: the gyro data is not finite or far too large")]
    Rotation(usize),
    #[error(transparent)]
    Quadrature(#[from] QuadratureError),
}

/// The pipeline's output at every sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ThesisTrack {
    /// Level frame of the initial pose (z up), m.
    pub position_m: Vec<Vector3<f64>>,
    /// m/s.
    pub velocity_mps: Vec<Vector3<f64>>,
    /// Acceleration with gravity removed, level frame, m/s^2.
    pub acceleration_mps2: Vec<Vector3<f64>>,
    /// The gravity reading propagated in the gyrometer basis (Eq. 5.30), m/s^2.
    pub gravity_body_mps2: Vec<Vector3<f64>>,
}

/// Runs the pipeline. `rest` is the initial still period (sample range) the gravity is read from.
pub fn thesis_track(
    t_s: &[f64],
    acc_mps2: &[Vector3<f64>],
    gyr_rad_s: &[Vector3<f64>],
    rest: std::ops::Range<usize>,
    opts: &ThesisOptions,
) -> Result<ThesisTrack, ThesisError> {
    let n = t_s.len().min(acc_mps2.len()).min(gyr_rad_s.len());
    let rest = rest.start.min(n)..rest.end.min(n);
    if rest.is_empty() {
        return Err(ThesisError::NoRest);
    }
    // Eq. 5.28 and the change of basis of Eq. 5.30.
    let g0_a = acc_mps2[rest.clone()].iter().sum::<Vector3<f64>>() / rest.len() as f64;
    let g0 = opts.t_a_g * g0_a;
    if g0.norm().is_nan() || g0.norm() <= 1.0 {
        return Err(ThesisError::NoGravity(g0.norm()));
    }
    // Level frame: the initial pose turned so that gravity's reading points up.
    let level = *initial_attitude(&g0, 0.0).to_rotation_matrix().matrix();
    // C_k: initial-pose basis -> current gyro basis (passive, v_k = C_k v_0).
    let mut c = Matrix3::identity();
    let mut acc_level = Vec::with_capacity(n);
    let mut gravity = Vec::with_capacity(n);
    for k in 0..n {
        if k > 0 {
            let dt = t_s[k] - t_s[k - 1];
            let w = if opts.mean_rate {
                (gyr_rad_s[k] + gyr_rad_s[k - 1]) * 0.5
            } else {
                gyr_rad_s[k]
            };
            let r = match opts.rotation {
                RotationForm::SmallAngle => small_angle_matrix(&w, dt),
                RotationForm::Exact => exact_frame_rotation(&w, dt).into_inner(),
            };
            c = r * c;
            if opts.gram_schmidt {
                c = modified_gram_schmidt(&c).map_err(|_| ThesisError::Rotation(k))?;
            }
        }
        // Eq. 5.29/5.30: gravity's reading in the current basis; Eq. 5.46: removed.
        let g_k = c * g0;
        let a_body = opts.t_a_g * acc_mps2[k] - g_k;
        gravity.push(g_k);
        acc_level.push(level * (c.transpose() * a_body));
    }
    // Eq. 5.44, 5.45 by the chosen quadrature.
    let velocity = cumulative(opts.rule, &t_s[..n], &acc_level)?;
    let position = cumulative(opts.rule, &t_s[..n], &velocity)?;
    Ok(ThesisTrack {
        position_m: position,
        velocity_mps: velocity,
        acceleration_mps2: acc_level,
        gravity_body_mps2: gravity,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A level board accelerating at a constant 0.2 m/s^2 along x after 1 s at rest: every quadrature
    /// gives p = 0.1 t^2 (exact for trapezoid and Simpson on a quadratic velocity, close for the others).
    #[test]
    fn constant_acceleration_all_rules() {
        let dt = 0.005;
        let n = 1200;
        let t: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let rest = 0..200;
        let acc: Vec<Vector3<f64>> = (0..n)
            .map(|k| {
                Vector3::new(
                    if k >= 200 { 0.2 } else { 0.0 },
                    0.0,
                    crate::navigation::strapdown::G_MPS2,
                )
            })
            .collect();
        let gyr = vec![Vector3::zeros(); n];
        for rule in Rule::ALL {
            let opts = ThesisOptions {
                rule,
                ..Default::default()
            };
            let tr = thesis_track(&t, &acc, &gyr, rest.clone(), &opts).unwrap();
            // The step starts between samples 199 and 200.
            let tm = t[n - 1] - 0.5 * (t[199] + t[200]);
            let want = 0.5 * 0.2 * tm * tm;
            let got = tr.position_m[n - 1].x;
            assert!((got - want).abs() < 5e-3, "{rule:?}: {got} vs {want}");
            assert!(tr.position_m[n - 1].z.abs() < 1e-9);
        }
    }

    #[test]
    fn empty_rest_is_an_error() {
        let t = [0.0, 0.01];
        let a = [Vector3::new(0.0, 0.0, 9.8); 2];
        let g = [Vector3::zeros(); 2];
        assert_eq!(
            thesis_track(&t, &a, &g, 0..0, &ThesisOptions::default()),
            Err(ThesisError::NoRest)
        );
    }
}
