//! Strapdown mechanisation with quaternion attitude: the navigation equations of a body-fixed IMU.
//!
//! Convention: `q` rotates body to world (v_world = q v_body); world z points up; gravity
//! g_world = (0, 0, -9.80665) m/s^2; the accelerometer measures the specific force f = a - g (Eq. 4.13 with
//! T = I), which reads +9.81 m/s^2 on the up axis at rest. The gyrometer measures the body rate in rad/s.
//!
//! Deviation from the thesis (3.2): attitude is a unit quaternion updated with the exact exponential of the
//! rate increment, not a product of small-angle matrices (3.21), because the small-angle form is not a
//! rotation and its error grows with the rate (the thesis pipeline in `thesis_pipeline.rs` keeps 3.21).

use nalgebra::{UnitQuaternion, Vector3};

/// Standard gravity, m/s^2.
pub const G_MPS2: f64 = 9.80665;

/// The navigation state of the body.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NavState {
    /// Body -> world orientation.
    pub q: UnitQuaternion<f64>,
    /// Velocity in the world frame, m/s.
    pub v_mps: Vector3<f64>,
    /// Position in the world frame, m.
    pub p_m: Vector3<f64>,
}

impl NavState {
    /// At rest at the origin with orientation `q`.
    pub fn at_rest(q: UnitQuaternion<f64>) -> Self {
        NavState {
            q,
            v_mps: Vector3::zeros(),
            p_m: Vector3::zeros(),
        }
    }
}

/// Gravity in the world frame for a gravity magnitude `g_mps2` (m/s^2): (0, 0, -g).
pub fn gravity_world(g_mps2: f64) -> Vector3<f64> {
    Vector3::new(0.0, 0.0, -g_mps2)
}

/// Initial attitude from the mean specific force at rest (Eq. 5.28: at rest the accelerometer reads -g):
/// the rotation that takes `mean_acc_mps2` (body) onto world +z, then turned about world z so that the
/// body's heading is `heading_rad` (yaw of the body x axis projected on the horizontal plane, counter-
/// clockwise from world x). Roll and pitch are observable from gravity; heading is not (it needs the
/// magnetometer), so it is a free choice here.
pub fn initial_attitude(mean_acc_mps2: &Vector3<f64>, heading_rad: f64) -> UnitQuaternion<f64> {
    let up = Vector3::z();
    let tilt = UnitQuaternion::rotation_between(mean_acc_mps2, &up).unwrap_or_else(|| {
        // Exactly opposite (body -z up): half a turn about body x.
        UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI)
    });
    let yaw_now = heading_of(&tilt);
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), heading_rad - yaw_now) * tilt
}

/// Heading of an attitude: the angle about world z of the body x axis (or of body y when x is vertical),
/// rad, counter-clockwise from world x.
pub fn heading_of(q: &UnitQuaternion<f64>) -> f64 {
    let x = q * Vector3::x();
    if x.x.hypot(x.y) > 1e-6 {
        x.y.atan2(x.x)
    } else {
        let y = q * Vector3::y();
        y.y.atan2(y.x) - std::f64::consts::FRAC_PI_2
    }
}

/// The exact rotation of a constant body rate `omega_rad_s` over `dt_s` (the exponential map).
pub fn rotation_increment(omega_rad_s: &Vector3<f64>, dt_s: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(omega_rad_s * dt_s)
}

/// One step of the navigation equations over `dt_s`, with bias-corrected specific force `f_mps2` and rate
/// `omega_rad_s` (both body frame). Attitude: q <- q Exp(omega dt). The specific force is rotated with the
/// mid-step attitude, gravity added, then velocity and position integrated (trapezoid in velocity).
/// Returns the world-frame specific force used (m/s^2), which the error-state filter linearises about.
pub fn propagate(
    state: &mut NavState,
    f_mps2: &Vector3<f64>,
    omega_rad_s: &Vector3<f64>,
    dt_s: f64,
    g_mps2: f64,
) -> Vector3<f64> {
    let half = rotation_increment(omega_rad_s, 0.5 * dt_s);
    let q_mid = state.q * half;
    let f_world = q_mid * f_mps2;
    let a_world = f_world + gravity_world(g_mps2);
    let v_old = state.v_mps;
    state.v_mps += a_world * dt_s;
    state.p_m += (v_old + state.v_mps) * (0.5 * dt_s);
    state.q = q_mid * half;
    f_world
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_rest_stays_put() {
        // Body upside down (z down, as PyShoe's shoe IMU): the specific force reads -9.8 on body z.
        let f = Vector3::new(0.0, 0.0, -G_MPS2);
        let q0 = initial_attitude(&f, 0.3);
        assert!(((q0 * f) - Vector3::new(0.0, 0.0, G_MPS2)).norm() < 1e-12);
        assert!((heading_of(&q0) - 0.3).abs() < 1e-12);
        let mut s = NavState::at_rest(q0);
        for _ in 0..2000 {
            propagate(&mut s, &f, &Vector3::zeros(), 0.005, G_MPS2);
        }
        assert!(s.p_m.norm() < 1e-9 && s.v_mps.norm() < 1e-9);
    }

    #[test]
    fn constant_acceleration_and_rotation() {
        // Level body accelerating at 1 m/s^2 along world x for 2 s: p = 0.5 a t^2 = 2 m.
        let f = Vector3::new(1.0, 0.0, G_MPS2);
        let mut s = NavState::at_rest(UnitQuaternion::identity());
        for _ in 0..400 {
            propagate(&mut s, &f, &Vector3::zeros(), 0.005, G_MPS2);
        }
        assert!((s.p_m.x - 2.0).abs() < 1e-9, "{}", s.p_m.x);
        assert!((s.v_mps.x - 2.0).abs() < 1e-9);
        // A quarter turn about z at 0.5 pi rad/s for 1 s.
        let mut s = NavState::at_rest(UnitQuaternion::identity());
        for _ in 0..200 {
            propagate(
                &mut s,
                &Vector3::new(0.0, 0.0, G_MPS2),
                &Vector3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2),
                0.005,
                G_MPS2,
            );
        }
        assert!((heading_of(&s.q) - std::f64::consts::FRAC_PI_2).abs() < 1e-9);
    }
}
