//! The modified Gram-Schmidt process of 5.5: re-orthonormalises the columns of a rotation matrix that rounding
//! and noise have pulled away from orthogonality (the strapdown integration applies it after each update).
//!
//! Eq. 5.47 as printed gives proj_u(v) = (u.v)/(u.u), a number; the projection is that number times u, as
//! used here. The classical process is kept beside the modified one to show the difference in orthogonality.

use nalgebra::{Matrix3, Rotation3, Vector3};
use thiserror::Error;

/// Why a matrix cannot be orthonormalised.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum GramSchmidtError {
    #[error("column {column} is (nearly) a combination of the columns before it, so no orthonormal basis follows from these columns")]
    Dependent { column: usize },
    #[error("the matrix has a value that is not a finite number")]
    NotFinite,
}

/// Eq. 5.47 (with the factor u): the projection of v on the line of u.
pub fn proj(u: &Vector3<f64>, v: &Vector3<f64>) -> Vector3<f64> {
    u * (u.dot(v) / u.dot(u))
}

fn check(a: &Matrix3<f64>) -> Result<f64, GramSchmidtError> {
    if !a.iter().all(|x| x.is_finite()) {
        return Err(GramSchmidtError::NotFinite);
    }
    Ok(a.column_iter().map(|c| c.norm()).fold(0.0, f64::max))
}

fn normalise(u: Vector3<f64>, column: usize, scale: f64) -> Result<Vector3<f64>, GramSchmidtError> {
    let n = u.norm();
    if n.is_nan() || n <= 1e-12 * scale {
        return Err(GramSchmidtError::Dependent { column });
    }
    Ok(u / n)
}

/// The classical process (Eq. 5.47-5.48): u_3 = v_3 - proj_{u_1}(v_3) - proj_{u_2}(v_3). Columns in, columns out.
pub fn classical_gram_schmidt(a: &Matrix3<f64>) -> Result<Matrix3<f64>, GramSchmidtError> {
    let scale = check(a)?;
    let (v1, v2, v3) = (
        a.column(0).into_owned(),
        a.column(1).into_owned(),
        a.column(2).into_owned(),
    );
    let u1 = v1;
    let u2 = v2 - proj(&u1, &v2);
    let u3 = v3 - proj(&u1, &v3) - proj(&u2, &v3);
    Ok(Matrix3::from_columns(&[
        normalise(u1, 1, scale)?,
        normalise(u2, 2, scale)?,
        normalise(u3, 3, scale)?,
    ]))
}

/// The modified process of 5.5: u_3 = w - proj_{u_2}(w) with w = v_3 - proj_{u_1}(v_3), each projection taken from
/// the already-corrected vector; then Eq. 5.48 normalises. Columns in, columns out; the first column keeps its
/// direction.
pub fn modified_gram_schmidt(a: &Matrix3<f64>) -> Result<Matrix3<f64>, GramSchmidtError> {
    let scale = check(a)?;
    let (v1, v2, v3) = (
        a.column(0).into_owned(),
        a.column(1).into_owned(),
        a.column(2).into_owned(),
    );
    let e1 = normalise(v1, 1, scale)?;
    // Projections on unit vectors: the same as Eq. 5.47 with u.u = 1, and better conditioned.
    let u2 = v2 - e1 * e1.dot(&v2);
    let e2 = normalise(u2, 2, scale)?;
    let w = v3 - e1 * e1.dot(&v3);
    let u3 = w - e2 * e2.dot(&w);
    let e3 = normalise(u3, 3, scale)?;
    Ok(Matrix3::from_columns(&[e1, e2, e3]))
}

/// A drifted rotation matrix brought back to a rotation: modified Gram-Schmidt on its columns. A reflection
/// (det < 0) is not a rotation and is refused.
pub fn reorthonormalize(r: &Matrix3<f64>) -> Result<Rotation3<f64>, GramSchmidtError> {
    let q = modified_gram_schmidt(r)?;
    if q.determinant() < 0.0 {
        return Err(GramSchmidtError::Dependent { column: 3 });
    }
    Ok(Rotation3::from_matrix_unchecked(q))
}

/// Orthogonality error ||Q^T Q - I||_F.
pub fn orthogonality_error(q: &Matrix3<f64>) -> f64 {
    (q.transpose() * q - Matrix3::identity()).norm()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restores_a_drifted_rotation() {
        let r = Rotation3::from_euler_angles(0.3, -1.1, 2.0);
        let drift = Matrix3::new(1e-4, -2e-4, 3e-5, 5e-5, -1e-4, 2e-4, -3e-4, 1e-4, 1e-4);
        let a = r.matrix() + drift;
        assert!(orthogonality_error(&a) > 1e-4);
        let q = reorthonormalize(&a).unwrap();
        assert!(orthogonality_error(q.matrix()) < 1e-14);
        assert!((q.matrix().determinant() - 1.0).abs() < 1e-14);
        // Close to the rotation it drifted from, and the first column keeps its direction.
        assert!((q.matrix() - r.matrix()).norm() < 1e-3);
        let c0 = a.column(0).normalize();
        assert!((q.matrix().column(0) - c0).norm() < 1e-15);
    }

    #[test]
    fn modified_beats_classical_on_nearly_dependent_columns() {
        // Columns nearly parallel: classical GS loses orthogonality, modified keeps it.
        let eps = 1e-7;
        let a = Matrix3::from_columns(&[
            Vector3::new(1.0, eps, 0.0),
            Vector3::new(1.0, 0.0, eps),
            Vector3::new(1.0, eps, eps * 1.5),
        ]);
        let c = classical_gram_schmidt(&a).unwrap();
        let m = modified_gram_schmidt(&a).unwrap();
        let (ec, em) = (orthogonality_error(&c), orthogonality_error(&m));
        assert!(em < 1e-7, "modified {em}");
        assert!(ec > 100.0 * em, "classical {ec} vs modified {em}");
    }

    #[test]
    fn dependent_and_non_finite_are_errors() {
        let a = Matrix3::new(1.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0);
        assert_eq!(
            modified_gram_schmidt(&a),
            Err(GramSchmidtError::Dependent { column: 2 })
        );
        let mut b = Matrix3::identity();
        b[(1, 1)] = f64::NAN;
        assert_eq!(modified_gram_schmidt(&b), Err(GramSchmidtError::NotFinite));
        let reflection = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0));
        assert!(reorthonormalize(&reflection).is_err());
        let p = proj(&Vector3::new(2.0, 0.0, 0.0), &Vector3::new(3.0, 4.0, 0.0));
        assert_eq!(p, Vector3::new(3.0, 0.0, 0.0));
    }
}
