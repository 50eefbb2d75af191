//! Adjusted least-squares (ALS) ellipsoid fit of Kukush, Markovsky and Van Huffel (2004), "Consistent
//! estimation in an implicit quadratic measurement model": the consistent estimator of an ellipsoid from
//! points with i.i.d. isotropic Gaussian noise of unknown variance.
//!
//! Plain algebraic least squares fits theta^T z(y) = 0 with z = (monomials of degree <= 2 of y) by the
//! smallest eigenvector of sum z z^T; with noisy y that moment matrix is biased by the noise (errors in
//! variables: about 1-2 % in K^T K at 20 dB). ALS replaces every monomial y^a of the moment matrix by its
//! unbiased counterpart (products of Hermite polynomials t_k(y; sigma^2), E[t_k(y)] = x^k), which gives
//! Psi(sigma^2) = Psi_0 + sigma^2 Psi_1 + sigma^4 Psi_2; the noise variance estimate is the smallest
//! sigma^2 at which Psi(sigma^2) becomes singular, and theta its null vector. The data are centred and
//! scaled first (as the paper recommends) so the 10x10 algebra is well conditioned.
//!
//! One pass over the data computes the 35 power sums of degree <= 4 (after a pass for the centre and
//! scale); everything after is 10x10 algebra, independent of the number of samples.

use nalgebra::{Matrix3, SMatrix, SVector, SymmetricEigen, Vector3};

/// The fitted ellipsoid {y : (y - center)^T M (y - center) = 1}, in the data's unit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ellipsoid {
    /// Centre, data unit (uT for the magnetometer).
    pub center: Vector3<f64>,
    /// Symmetric positive-definite shape matrix, 1/unit^2.
    pub m: Matrix3<f64>,
    /// Estimated noise standard deviation per axis, data unit.
    pub noise_std: f64,
}

/// Why an ellipsoid could not be fitted.
#[derive(Debug, Clone, PartialEq)]
pub enum FitError {
    /// Fewer than 10 points.
    TooFewPoints(usize),
    /// All points (nearly) equal: the board did not move or the sensor is stuck.
    Constant,
    /// Not finite input.
    NotFinite(usize),
    /// The data do not determine an ellipsoid (planar, a spot, or a hyperboloid came out).
    Degenerate(String),
}

type M10 = SMatrix<f64, 10, 10>;

/// Exponents (of u1, u2, u3) of the 10 monomials z = (u1^2, u2^2, u3^2, u1u2, u1u3, u2u3, u1, u2, u3, 1).
const Z_EXP: [[u8; 3]; 10] = [
    [2, 0, 0],
    [0, 2, 0],
    [0, 0, 2],
    [1, 1, 0],
    [1, 0, 1],
    [0, 1, 1],
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1],
    [0, 0, 0],
];

/// Index of monomial u^(a,b,c), a+b+c <= 4, in a 5x5x5 table.
fn idx(a: u8, b: u8, c: u8) -> usize {
    (a as usize) * 25 + (b as usize) * 5 + c as usize
}

/// Hermite polynomial t_k(u; s2) as (power of s2, coefficient, power of u) terms: E[t_k(x + n)] = x^k
/// for n ~ N(0, s2).
fn hermite(k: u8) -> &'static [(u8, f64, u8)] {
    match k {
        0 => &[(0, 1.0, 0)],
        1 => &[(0, 1.0, 1)],
        2 => &[(0, 1.0, 2), (1, -1.0, 0)],
        3 => &[(0, 1.0, 3), (1, -3.0, 1)],
        _ => &[(0, 1.0, 4), (1, -6.0, 2), (2, 3.0, 0)],
    }
}

/// The three moment matrices Psi_0, Psi_1, Psi_2 from the power sums S[idx(a,b,c)] = sum u^(a,b,c).
fn moment_matrices(s: &[f64; 125]) -> [M10; 3] {
    let mut psi = [M10::zeros(); 3];
    for p in 0..10 {
        for q in p..10 {
            let a = [
                Z_EXP[p][0] + Z_EXP[q][0],
                Z_EXP[p][1] + Z_EXP[q][1],
                Z_EXP[p][2] + Z_EXP[q][2],
            ];
            for &(m1, c1, e1) in hermite(a[0]) {
                for &(m2, c2, e2) in hermite(a[1]) {
                    for &(m3, c3, e3) in hermite(a[2]) {
                        let m = (m1 + m2 + m3) as usize;
                        let v = c1 * c2 * c3 * s[idx(e1, e2, e3)];
                        psi[m][(p, q)] += v;
                        if p != q {
                            psi[m][(q, p)] += v;
                        }
                    }
                }
            }
        }
    }
    psi
}

fn lambda_min(psi: &[M10; 3], s2: f64) -> (f64, SVector<f64, 10>) {
    let m = psi[0] + psi[1] * s2 + psi[2] * (s2 * s2);
    let e = SymmetricEigen::new(m);
    let mut i = 0;
    for j in 1..10 {
        if e.eigenvalues[j] < e.eigenvalues[i] {
            i = j;
        }
    }
    (e.eigenvalues[i], e.eigenvectors.column(i).into_owned())
}

/// Centre (mean) and scale (rms distance from the mean) of the points: the first pass.
pub fn centre_and_scale(points: &[Vector3<f64>]) -> (Vector3<f64>, f64) {
    let n = points.len().max(1) as f64;
    let mean = points.iter().sum::<Vector3<f64>>() / n;
    let ms = points
        .iter()
        .map(|p| (p - mean).norm_squared())
        .sum::<f64>()
        / n;
    (mean, ms.sqrt())
}

/// The ALS fit. `noise_std` of the result is estimated from the data. Passes over the data: two (centre
/// and scale, then the power sums).
pub fn fit_als(points: &[Vector3<f64>]) -> Result<Ellipsoid, FitError> {
    if points.len() < 10 {
        return Err(FitError::TooFewPoints(points.len()));
    }
    if let Some(i) = points.iter().position(|p| !p.iter().all(|v| v.is_finite())) {
        return Err(FitError::NotFinite(i));
    }
    let (c, scale) = centre_and_scale(points);
    if scale.is_nan() || scale <= 1e-9 * c.norm().max(1e-300) || !scale.is_finite() {
        return Err(FitError::Constant);
    }
    // Pass 2: power sums of degree <= 4 of u = (y - c) / scale, and the covariance.
    let mut s = [0.0f64; 125];
    let inv = 1.0 / scale;
    for p in points {
        let u = (p - c) * inv;
        let mut pw = [[1.0f64; 5]; 3];
        for j in 0..3 {
            for k in 1..5 {
                pw[j][k] = pw[j][k - 1] * u[j];
            }
        }
        for a in 0..=4u8 {
            for b in 0..=(4 - a) {
                let ab = pw[0][a as usize] * pw[1][b as usize];
                for cc in 0..=(4 - a - b) {
                    s[idx(a, b, cc)] += ab * pw[2][cc as usize];
                }
            }
        }
    }
    let n = points.len() as f64;
    let cov = Matrix3::new(
        s[idx(2, 0, 0)],
        s[idx(1, 1, 0)],
        s[idx(1, 0, 1)],
        s[idx(1, 1, 0)],
        s[idx(0, 2, 0)],
        s[idx(0, 1, 1)],
        s[idx(1, 0, 1)],
        s[idx(0, 1, 1)],
        s[idx(0, 0, 2)],
    ) / n;
    let ev = SymmetricEigen::new(cov).eigenvalues;
    let (lo, hi) = (ev.min(), ev.max());
    if lo.is_nan() || lo <= 0.02 * hi {
        return Err(FitError::Degenerate(format!(
            "the points span a plane or a line (spread ratio {:.4}): turn the board through all orientations, not about one axis",
            (lo / hi).max(0.0).sqrt()
        )));
    }
    let mut psi = moment_matrices(&s);
    for m in psi.iter_mut() {
        *m /= n;
    }
    // sigma^2 (scaled units) where lambda_min(Psi) crosses zero: bisection on [0, hi].
    let (l0, _) = lambda_min(&psi, 0.0);
    let (mut a, mut b) = (0.0, hi);
    let (lb, _) = lambda_min(&psi, b);
    let s2 = if l0 <= 0.0 {
        0.0
    } else if lb > 0.0 {
        return Err(FitError::Degenerate(
            "the noise is as large as the spread of the points: record while turning the board through all orientations".into(),
        ));
    } else {
        for _ in 0..80 {
            let mid = 0.5 * (a + b);
            if lambda_min(&psi, mid).0 > 0.0 {
                a = mid;
            } else {
                b = mid;
            }
        }
        0.5 * (a + b)
    };
    let (_, theta) = lambda_min(&psi, s2);
    let am = Matrix3::new(
        theta[0],
        theta[3] / 2.0,
        theta[4] / 2.0,
        theta[3] / 2.0,
        theta[1],
        theta[5] / 2.0,
        theta[4] / 2.0,
        theta[5] / 2.0,
        theta[2],
    );
    let bl = Vector3::new(theta[6], theta[7], theta[8]);
    let d = theta[9];
    let Some(a_inv) = am.try_inverse() else {
        return Err(FitError::Degenerate(
            "the fitted quadric has no centre: turn the board through all orientations".into(),
        ));
    };
    let uc = -(a_inv * bl) / 2.0;
    let rho = (uc.transpose() * am * uc)[(0, 0)] - d;
    let m_scaled = am / rho;
    let e = SymmetricEigen::new(m_scaled);
    if !e.eigenvalues.iter().all(|&l| l > 0.0 && l.is_finite()) {
        return Err(FitError::Degenerate(
            "the points do not lie on an ellipsoid: check for magnetic disturbances and turn the board through all orientations".into(),
        ));
    }
    let noise_std = s2.sqrt() * scale;
    if s2.sqrt() > 0.25 {
        return Err(FitError::Degenerate(format!(
            "the noise ({noise_std:.3}) is too large against the spread of the points ({scale:.3}): hold the board away from disturbances and turn it through all orientations"
        )));
    }
    Ok(Ellipsoid {
        center: c + uc * scale,
        m: m_scaled / (scale * scale),
        noise_std,
    })
}

/// Symmetric positive-definite square root of a symmetric positive-definite matrix.
pub fn spd_sqrt(m: &Matrix3<f64>) -> Option<Matrix3<f64>> {
    let e = SymmetricEigen::new(*m);
    if !e.eigenvalues.iter().all(|&l| l > 0.0 && l.is_finite()) {
        return None;
    }
    let d = Matrix3::from_diagonal(&e.eigenvalues.map(f64::sqrt));
    Some(e.eigenvectors * d * e.eigenvectors.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::rngs::StdRng;
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal, StandardNormal};

    fn ellipsoid_points(
        n: usize,
        noise: f64,
        seed: u64,
    ) -> (Vec<Vector3<f64>>, Matrix3<f64>, Vector3<f64>) {
        let mut rng = StdRng::seed_from_u64(seed);
        let t = Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123);
        let b = Vector3::new(-21.5, 11.0, -50.3);
        let nd = Normal::new(0.0, noise.max(1e-300)).unwrap();
        let pts = (0..n)
            .map(|_| {
                let v = Vector3::<f64>::new(
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                    StandardNormal.sample(&mut rng),
                )
                .normalize()
                    * 52.0854;
                let mut m = t * v + b;
                if noise > 0.0 {
                    for i in 0..3 {
                        m[i] += nd.sample(&mut rng);
                    }
                }
                m
            })
            .collect();
        // (y - b)^T M (y - b) = 1 with M = T^-T T^-1 / B^2.
        let k = t.try_inverse().unwrap();
        (pts, k.transpose() * k / (52.0854 * 52.0854), b)
    }

    #[test]
    fn exact_points_give_the_exact_ellipsoid() {
        let (pts, m, b) = ellipsoid_points(500, 0.0, 1);
        let e = fit_als(&pts).unwrap();
        assert!((e.center - b).norm() < 1e-8, "{}", e.center);
        assert!((e.m - m).norm() / m.norm() < 1e-9);
        assert!(e.noise_std < 1e-6);
    }

    #[test]
    fn noisy_points_are_fitted_consistently_and_the_noise_is_estimated() {
        let (pts, m, b) = ellipsoid_points(20000, 3.0, 2);
        let e = fit_als(&pts).unwrap();
        let rel = (e.m - m).norm() / m.norm();
        assert!((e.center - b).amax() < 0.1, "{}", e.center - b);
        assert!(rel < 0.005, "relative error {rel}");
        assert!((e.noise_std - 3.0).abs() < 0.1, "noise {}", e.noise_std);
    }

    #[test]
    fn degenerate_inputs_are_rejected() {
        assert!(matches!(
            fit_als(&[Vector3::zeros(); 5]),
            Err(FitError::TooFewPoints(5))
        ));
        assert_eq!(
            fit_als(&[Vector3::new(1.0, 2.0, 3.0); 50]),
            Err(FitError::Constant)
        );
        let circle: Vec<_> = (0..100)
            .map(|i| {
                let a = i as f64 * 0.1;
                Vector3::new(a.cos(), a.sin(), 0.0) * 50.0
            })
            .collect();
        assert!(matches!(fit_als(&circle), Err(FitError::Degenerate(_))));
        let mut bad = ellipsoid_points(50, 0.0, 3).0;
        bad[7].y = f64::NAN;
        assert_eq!(fit_als(&bad), Err(FitError::NotFinite(7)));
    }
}
