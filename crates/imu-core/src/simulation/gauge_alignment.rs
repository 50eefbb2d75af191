//! Comparing an estimate known only up to an orthogonal factor with the truth (thesis 6.3.1, 6.3.3).
//!
//! A norm cost (the magnetometer's |K (m - b)| = B behind Eq. 5.11-5.17, the accelerometer's |T^-1 (a - b)| = g of
//! Eq. 5.8) cannot tell T from T Q for any orthogonal Q, so an estimate is shown in the gauge closest to the
//! truth (orthogonal Procrustes: the Q minimising |T Q - T_true|_F), and its error is also given gauge-free
//! (K^T K or T T^T, which no such Q changes).

use nalgebra::Matrix3;

/// Which orthogonal factors the gauge may take.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gauge {
    /// Any orthogonal Q, reflections included (what a norm cost really leaves free; the figures).
    Orthogonal,
    /// Rotations only, det Q = +1 (the reproduction's tables).
    Rotation,
}

/// T Q with Q the orthogonal matrix of `gauge` closest to aligning T with `truth` (orthogonal Procrustes:
/// SVD of T^T T_true = U S V^T, Q = U V^T; for `Gauge::Rotation` the last column of U is flipped when
/// det(U V^T) < 0). Returns T unchanged when the SVD fails.
pub fn align_in(t: &Matrix3<f64>, truth: &Matrix3<f64>, gauge: Gauge) -> Matrix3<f64> {
    let svd = (t.transpose() * truth).svd(true, true);
    let (Some(mut u), Some(v_t)) = (svd.u, svd.v_t) else {
        return *t;
    };
    if gauge == Gauge::Rotation && (u * v_t).determinant() < 0.0 {
        let c = -u.column(2);
        u.set_column(2, &c);
    }
    t * (u * v_t)
}

/// `align_in` over all orthogonal Q (reflections included).
pub fn align_gauge(t: &Matrix3<f64>, truth: &Matrix3<f64>) -> Matrix3<f64> {
    align_in(t, truth, Gauge::Orthogonal)
}

/// Relative Frobenius error of T^-T T^-1 (= K^T K with K = T^-1), the gauge-free magnetometer error.
/// A singular T counts as K = 0.
pub fn ktk_error(t: &Matrix3<f64>, truth: &Matrix3<f64>) -> f64 {
    let ktk = |t: &Matrix3<f64>| {
        let k = t.try_inverse().unwrap_or_else(Matrix3::zeros);
        k.transpose() * k
    };
    (ktk(t) - ktk(truth)).norm() / ktk(truth).norm()
}

/// Relative Frobenius error of T T^T, the gauge-free error of a norm-only fit.
pub fn ttt_error(t: &Matrix3<f64>, truth: &Matrix3<f64>) -> f64 {
    (t * t.transpose() - truth * truth.transpose()).norm() / (truth * truth.transpose()).norm()
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn k_631() -> Matrix3<f64> {
        Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123)
    }

    #[test]
    fn procrustes_undoes_a_gauge_rotation_and_gauge_free_errors_ignore_it() {
        let t = k_631();
        let q = *Rotation3::from_euler_angles(0.3, -1.1, 2.0).matrix();
        for gauge in [Gauge::Rotation, Gauge::Orthogonal] {
            let a = align_in(&(t * q), &t, gauge);
            assert!((a - t).amax() < 1e-12, "{gauge:?}: {a}");
        }
        assert!(ktk_error(&(t * q), &t) < 1e-12);
        assert!(ttt_error(&(t * q), &t) < 1e-12);
        // A 1 % scale error is 2 % on T T^T and about 2 % on K^T K.
        assert!((ttt_error(&(t * 1.01), &t) - 0.0201).abs() < 1e-12);
        assert!((ktk_error(&(t * 1.01), &t) - (1.0 - 1.0 / 1.0201)).abs() < 1e-12);
    }

    #[test]
    fn only_the_orthogonal_gauge_undoes_a_reflection() {
        let t = k_631();
        let reflect = Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, -1.0));
        let q = *Rotation3::from_euler_angles(-0.7, 0.4, 1.2).matrix() * reflect;
        assert!((align_gauge(&(t * q), &t) - t).amax() < 1e-12);
        let r = align_in(&(t * q), &t, Gauge::Rotation);
        assert!((r - t).amax() > 0.1, "{r}");
        assert!(
            r.determinant() < 0.0,
            "a rotation keeps the sign of det T Q"
        );
    }
}
