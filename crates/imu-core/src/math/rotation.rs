//! Rotation of vectors between the body and the world frame: the thesis's small-angle matrices (3.2,
//! Eq. 3.12-3.21) and the exact rotation they approximate, with a measure of the approximation's error.
//!
//! **One convention in imu-lab:** an orientation q is body->world, a body-frame vector is
//! v_body = q^-1 * v_world, the gyro rate omega is in the body frame, and the orientation propagates as
//! q_{k+1} = q_k * exp(omega dt) (`exact_rotation` gives exp(omega dt), an *active* body-frame increment).
//!
//! The thesis's matrices (Eq. 3.12-3.14: R_x has +sin above the diagonal) are the *passive* (frame)
//! convention: they re-express a body-frame vector in the rotated body frame, v_body,k = R(k) v_body,k-1
//! (Eq. 6.2, 6.3). The passive matrix of an increment is the transpose of the active one:
//! R(k) = exp(omega dt)^T, and to first order R(k) = I - [omega dt]x. `small_angle_matrix` returns the
//! thesis's passive form; `exact_frame_rotation` returns the exact passive matrix to compare it with.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};

/// Small-angle R_x(phi) of Eq. 3.12 (passive convention), phi in rad: cos -> 1, sin -> phi.
pub fn small_rx(phi_rad: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, phi_rad, 0.0, -phi_rad, 1.0)
}

/// Small-angle R_y(theta) of Eq. 3.13 (passive convention), theta in rad.
pub fn small_ry(theta_rad: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, 0.0, -theta_rad, 0.0, 1.0, 0.0, theta_rad, 0.0, 1.0)
}

/// Small-angle R_z(psi) of Eq. 3.14 (passive convention), psi in rad.
pub fn small_rz(psi_rad: f64) -> Matrix3<f64> {
    Matrix3::new(1.0, psi_rad, 0.0, -psi_rad, 1.0, 0.0, 0.0, 0.0, 1.0)
}

/// Eq. 3.21: R(t) = R_x(omega_x dt) R_y(omega_y dt) R_z(omega_z dt), the small angles of Eq. 3.20.
/// Passive convention: v_body(t) = R(t) v_body(t - dt). omega in rad/s (body frame), dt in s.
/// Not orthonormal: its determinant exceeds 1 by about |omega dt|^2, so repeated products grow vectors.
pub fn small_angle_matrix(omega_rad_s: &Vector3<f64>, dt_s: f64) -> Matrix3<f64> {
    let a = omega_rad_s * dt_s;
    small_rx(a.x) * small_ry(a.y) * small_rz(a.z)
}

/// The exact body-frame increment exp(omega dt) (axis-angle), active convention: q_{k+1} = q_k * this.
/// omega in rad/s (body frame), dt in s.
pub fn exact_rotation(omega_rad_s: &Vector3<f64>, dt_s: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(omega_rad_s * dt_s)
}

/// The exact passive (frame) matrix that `small_angle_matrix` approximates: exp(omega dt)^T, so that
/// v_body(t) = this * v_body(t - dt) exactly for a constant rate over the step.
pub fn exact_frame_rotation(omega_rad_s: &Vector3<f64>, dt_s: f64) -> Rotation3<f64> {
    exact_rotation(omega_rad_s, dt_s)
        .to_rotation_matrix()
        .inverse()
}

/// How far the small-angle form of one step is from the exact rotation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SmallAngleError {
    /// ||R_small - R_exact||_F, dimensionless.
    pub frobenius: f64,
    /// Angle of R_orth^T R_exact, rad, where R_orth is the rotation nearest R_small (its orthonormalised
    /// form): the direction error that remains after re-orthonormalisation.
    pub angle_rad: f64,
    /// det(R_small) - 1: the per-step growth of a vector's squared length, dimensionless.
    pub det_excess: f64,
}

/// Error of the small-angle matrix (Eq. 3.21) against the exact rotation, for one step omega dt.
pub fn small_angle_error(omega_rad_s: &Vector3<f64>, dt_s: f64) -> SmallAngleError {
    let small = small_angle_matrix(omega_rad_s, dt_s);
    let exact = exact_frame_rotation(omega_rad_s, dt_s);
    let frobenius = (small - exact.matrix()).norm();
    let orth = nearest_rotation(&small);
    let angle_rad = (orth.inverse() * exact).angle();
    SmallAngleError {
        frobenius,
        angle_rad,
        det_excess: small.determinant() - 1.0,
    }
}

/// The rotation nearest a matrix in the Frobenius sense (polar decomposition via SVD); identity for a
/// matrix with no usable singular vectors.
pub fn nearest_rotation(m: &Matrix3<f64>) -> Rotation3<f64> {
    let svd = m.svd(true, true);
    match (svd.u, svd.v_t) {
        (Some(u), Some(v_t)) => {
            let mut d = Matrix3::identity();
            if (u * v_t).determinant() < 0.0 {
                d[(2, 2)] = -1.0;
            }
            Rotation3::from_matrix_unchecked(u * d * v_t)
        }
        _ => Rotation3::identity(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_matrices_are_first_order_of_the_passive_rotations() {
        let a = 1e-4;
        let ex = Rotation3::from_axis_angle(&Vector3::x_axis(), a).inverse();
        let ey = Rotation3::from_axis_angle(&Vector3::y_axis(), a).inverse();
        let ez = Rotation3::from_axis_angle(&Vector3::z_axis(), a).inverse();
        // Error is second order: 1 - cos(a) on two diagonal entries.
        assert!((small_rx(a) - ex.matrix()).norm() < a * a);
        assert!((small_ry(a) - ey.matrix()).norm() < a * a);
        assert!((small_rz(a) - ez.matrix()).norm() < a * a);
        // The thesis's R_x(phi) has +phi above the diagonal (Eq. 3.12).
        assert_eq!(small_rx(0.1)[(1, 2)], 0.1);
    }

    #[test]
    fn product_is_eq_3_15_to_first_order() {
        let (phi, theta, psi) = (0.01, -0.02, 0.015);
        let r = small_angle_matrix(&Vector3::new(phi, theta, psi), 1.0);
        // Eq. 3.15 entries.
        let expect = Matrix3::new(
            1.0,
            psi,
            -theta,
            phi * theta - psi,
            phi * theta * psi + 1.0,
            phi,
            theta + phi * psi,
            theta * psi - phi,
            1.0,
        );
        assert!((r - expect).norm() < 1e-15, "{r} vs {expect}");
    }

    #[test]
    fn exact_increment_moves_body_vectors_like_the_frame_matrix() {
        let w = Vector3::new(0.7, -1.3, 2.1);
        let dt = 0.005;
        let q0 = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0);
        let q1 = q0 * exact_rotation(&w, dt);
        let v_world = Vector3::new(15.0, 2.0, -48.0);
        let v0 = q0.inverse() * v_world;
        let v1 = q1.inverse() * v_world;
        let via_frame = exact_frame_rotation(&w, dt) * v0;
        assert!((v1 - via_frame).norm() < 1e-12);
        // The small-angle form agrees to second order in |w dt| = 0.0128 rad.
        let via_small = small_angle_matrix(&w, dt) * v0;
        let wdt = (w * dt).norm();
        assert!((v1 - via_small).norm() < wdt * wdt * v_world.norm());
        assert!(
            (v1 - via_small).norm() > 1e-6,
            "the approximation is not exact"
        );
    }

    #[test]
    fn small_angle_error_grows_quadratically() {
        let w = Vector3::new(1.0, 2.0, -0.5);
        let e1 = small_angle_error(&w, 0.01);
        let e2 = small_angle_error(&w, 0.02);
        let ratio = e2.frobenius / e1.frobenius;
        assert!((ratio - 4.0).abs() < 0.2, "Frobenius ratio {ratio}");
        // det excess is |w dt|^2 to leading order.
        let wdt2 = (w * 0.01).norm_squared();
        assert!(
            (e1.det_excess - wdt2).abs() < 0.05 * wdt2,
            "{} vs {wdt2}",
            e1.det_excess
        );
        // After orthonormalisation the ordering error of Eq. 3.18 remains: second order, below |w dt|^2.
        assert!(e1.angle_rad < wdt2, "angle {}", e1.angle_rad);
        assert!(e1.angle_rad > 0.0);
        let zero = small_angle_error(&Vector3::zeros(), 0.01);
        assert!(zero.frobenius == 0.0 && zero.angle_rad.abs() < 1e-15);
    }

    #[test]
    fn nearest_rotation_of_a_rotation_is_itself() {
        let r = Rotation3::from_euler_angles(0.4, 1.1, -2.0);
        let n = nearest_rotation(r.matrix());
        assert!((n.matrix() - r.matrix()).norm() < 1e-12);
        let n2 = nearest_rotation(&(r.matrix() * 1.3));
        assert!((n2.matrix() - r.matrix()).norm() < 1e-12);
    }
}
