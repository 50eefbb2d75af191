//! The thesis's magnetometer calibration (5.1.2, App. A): a 12-state EKF whose observation is the
//! squared norm of the measured field, z = |m_m|^2 (Eq. 5.11), predicted by f(x) of Eq. 5.17.
//!
//! State x = (K row by row: K_x, K_xy, K_xz, K_yx, K_y, K_yz, K_zx, K_zy, K_z; bias_c,x, bias_c,y,
//! bias_c,z) with K = T_c^-1 (Eq. 5.12), the order of x0 in 6.3.1 and of the rows of App. A. State model
//! x[k] = x[k-1] + n_p (Eq. 5.20), so A = I. Settings of 6.3.1: R = 1e6 (uT^4), Q = 1e-8 I,
//! x0 = identity / zero. The thesis does not give M[0]; we use 1e-4 I.
//!
//! **Start (`MagEkfStart`).** The printed x0 has zero bias. When the true bias is farther from the origin
//! than the field B (6.3.1's bias is 55.8 uT from it, B = 52.1 uT) the origin lies outside the data
//! ellipsoid and the filter slides to the degenerate big-sphere solution (K shrinks, the bias runs away).
//! The default start is therefore inside the data: bias at the centroid of the samples and K = s I with s
//! such that |K (m_m - b0)| equals B on average; everything else as printed. `AsPrinted` keeps x0 of 6.3.1.
//!
//! **Speed.** The observation is scalar, so the Joseph update (Eq. 5.37) is done with rank-one terms,
//! O(n^2) per sample: (I - k h^T) M (I - k h^T)^T + r k k^T = M - k (Mh)^T - (Mh) k^T + s k k^T = M - s k k^T
//! with s = h^T M h + r and M h = s k (`math::ekf::scalar_update`; the dense form is kept as a test oracle).
//!
//! Note the problem is ill-posed: f depends on K only through K^T K, so a rotation Q K leaves every
//! observation unchanged; three directions of the state are unobservable and the filter's K drifts
//! along them. Compare results through K^T K.

use crate::math::ekf::{scalar_update, Ekf, EkfError};
use crate::progress::Progress;
use nalgebra::{DMatrix, DVector, Matrix3, SMatrix, SVector, Vector3};
use serde::{Deserialize, Serialize};

/// Where the EKF starts (x[0] of 5.3.3).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum MagEkfStart {
    /// bias_c[0] = centroid of the samples (uT), K[0] = s I with mean |s (m_m - bias_c[0])| = B.
    /// Deviation from 6.3.1 (which starts at zero bias): the start must lie inside the data.
    #[default]
    Centroid,
    /// 6.3.1 as printed: K[0] = I, bias_c[0] = 0.
    AsPrinted,
}

impl MagEkfStart {
    pub fn as_str(self) -> &'static str {
        match self {
            MagEkfStart::Centroid => "centroid",
            MagEkfStart::AsPrinted => "as-printed",
        }
    }

    /// One line for results: which start, in words.
    pub fn describe(self) -> &'static str {
        match self {
            MagEkfStart::Centroid => {
                "start at the data centroid, K0 scaled to the field (deviation from 6.3.1's zero-bias start)"
            }
            MagEkfStart::AsPrinted => "start as printed in 6.3.1 (K0 = I, bias 0)",
        }
    }
}

impl std::str::FromStr for MagEkfStart {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "centroid" => Ok(MagEkfStart::Centroid),
            "as-printed" | "printed" => Ok(MagEkfStart::AsPrinted),
            other => Err(format!(
                "unknown EKF start '{other}': use 'centroid' or 'as-printed'"
            )),
        }
    }
}

/// The start inside the data: (K0 = s I, bias_c[0] = centroid, uT). `None` for empty or constant data.
pub fn centroid_start(
    mag_ut: &[Vector3<f64>],
    field_ut: f64,
) -> Option<(Matrix3<f64>, Vector3<f64>)> {
    if mag_ut.is_empty() {
        return None;
    }
    let n = mag_ut.len() as f64;
    let c = mag_ut.iter().sum::<Vector3<f64>>() / n;
    let mean_r = mag_ut.iter().map(|m| (m - c).norm()).sum::<f64>() / n;
    if !(mean_r > 0.0 && mean_r.is_finite()) {
        return None;
    }
    Some((Matrix3::identity() * (field_ut / mean_r), c))
}

/// The thesis's EKF settings (6.3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagEkfOptions {
    /// Field magnitude B, uT (Helsinki 52.0854).
    pub field_ut: f64,
    /// Observation noise variance R, uT^4 (thesis: 1e6).
    pub r: f64,
    /// Process noise Q = q I (thesis: 1e-8).
    pub q: f64,
    /// Initial covariance M[0] = m0 I (not given by the thesis).
    pub m0: f64,
    /// Most passes over the data (thesis: 300).
    pub max_passes: usize,
    /// Stop when no K entry moves more than this over one pass (dimensionless)...
    pub tol_k: f64,
    /// ...and no bias entry more than this, uT.
    pub tol_bias_ut: f64,
    /// x[0]: inside the data (default) or as printed.
    pub start: MagEkfStart,
}

impl Default for MagEkfOptions {
    fn default() -> Self {
        MagEkfOptions {
            field_ut: 52.0854,
            r: 1e6,
            q: 1e-8,
            m0: 1e-4,
            max_passes: 300,
            tol_k: 1e-5,
            tol_bias_ut: 1e-3,
            start: MagEkfStart::Centroid,
        }
    }
}

/// The EKF's estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct MagEkfResult {
    /// K = T_c^-1 (dimensionless), in whatever rotation gauge the filter drifted to.
    pub k: Matrix3<f64>,
    /// bias_c, uT.
    pub bias: Vector3<f64>,
    /// Passes over the data done.
    pub passes: usize,
    /// Whether the parameters stopped changing (within the tolerances) before `max_passes`.
    pub converged: bool,
    /// The start used.
    pub start: MagEkfStart,
}

/// Why the EKF stopped.
#[derive(Debug, Clone, PartialEq)]
pub enum MagEkfError {
    Ekf(EkfError),
    Cancelled,
}

/// K and bias from the state vector.
pub fn unpack(x: &DVector<f64>) -> (Matrix3<f64>, Vector3<f64>) {
    let k = Matrix3::new(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]);
    (k, Vector3::new(x[9], x[10], x[11]))
}

/// f(x) of Eq. 5.17: |m|^2 - m^T (K^T K - I) m + 2 b^T K^T K m - b^T K^T K b with |m|^2 = B^2;
/// equal to |m_m|^2 + B^2 - |K (m_m - b)|^2.
pub fn observation(k: &Matrix3<f64>, b: &Vector3<f64>, m_m: &Vector3<f64>, field_ut: f64) -> f64 {
    let ktk = k.transpose() * k;
    field_ut * field_ut - (m_m.transpose() * (ktk - Matrix3::identity()) * m_m)[(0, 0)]
        + 2.0 * (b.transpose() * ktk * m_m)[(0, 0)]
        - (b.transpose() * ktk * b)[(0, 0)]
}

/// The Jacobian J_c of App. A (row of 12): df/dK_ij = -2 (K (m_m - b))_i (m_m - b)_j (App. A rows 1-9,
/// written there as 2 (m_j - b_j)(b . K_i - K_i . m)), df/db = 2 K^T K (m_m - b) (rows 10-12).
pub fn jacobian(k: &Matrix3<f64>, b: &Vector3<f64>, m_m: &Vector3<f64>, out: &mut [f64; 12]) {
    let d = m_m - b;
    let kd = k * d;
    for i in 0..3 {
        for j in 0..3 {
            out[3 * i + j] = -2.0 * kd[i] * d[j];
        }
    }
    let g = 2.0 * k.transpose() * kd;
    out[9] = g.x;
    out[10] = g.y;
    out[11] = g.z;
}

fn unpack_static(x: &SVector<f64, 12>) -> (Matrix3<f64>, Vector3<f64>) {
    let k = Matrix3::new(x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]);
    (k, Vector3::new(x[9], x[10], x[11]))
}

/// One pass of steps 1-10 over the data: M += Q (A = I, Eq. 5.20), then the update with the Jacobian
/// of App. A and f(x) of Eq. 5.17 (in its norm form, `observation`'s equal).
fn ekf_pass(
    x: &mut SVector<f64, 12>,
    mm: &mut SMatrix<f64, 12, 12>,
    mag_ut: &[Vector3<f64>],
    field_ut: f64,
    q: f64,
    r: f64,
) -> Result<(), EkfError> {
    let b2 = field_ut * field_ut;
    for m in mag_ut {
        for i in 0..12 {
            mm[(i, i)] += q;
        }
        let (k, b) = unpack_static(x);
        let d = m - b;
        let kd = k * d;
        let g = 2.0 * k.transpose() * kd;
        let h = SVector::<f64, 12>::from_column_slice(&[
            -2.0 * kd.x * d.x,
            -2.0 * kd.x * d.y,
            -2.0 * kd.x * d.z,
            -2.0 * kd.y * d.x,
            -2.0 * kd.y * d.y,
            -2.0 * kd.y * d.z,
            -2.0 * kd.z * d.x,
            -2.0 * kd.z * d.y,
            -2.0 * kd.z * d.z,
            g.x,
            g.y,
            g.z,
        ]);
        let z = m.norm_squared();
        let hx = z + b2 - kd.norm_squared();
        scalar_update(x, mm, &h, z - hx, r)?;
    }
    Ok(())
}

/// Runs the EKF over `mag_ut` repeatedly (state and M carried from pass to pass) until the parameters
/// stop changing or `max_passes` is reached. Progress is reported once per pass.
pub fn calibrate_ekf(
    mag_ut: &[Vector3<f64>],
    opts: &MagEkfOptions,
    progress: &mut dyn Progress,
) -> Result<MagEkfResult, MagEkfError> {
    let (k0, b0) = match opts.start {
        MagEkfStart::AsPrinted => (Matrix3::identity(), Vector3::zeros()),
        MagEkfStart::Centroid => centroid_start(mag_ut, opts.field_ut).ok_or(MagEkfError::Ekf(
            EkfError::Dimensions("no spread in the magnetometer data to start the EKF from".into()),
        ))?,
    };
    let mut x = SVector::<f64, 12>::zeros();
    for i in 0..9 {
        x[i] = k0[(i / 3, i % 3)];
    }
    for i in 0..3 {
        x[9 + i] = b0[i];
    }
    // The generic filter checks the settings; the per-sample steps run on fixed-size 12x12 matrices
    // (`ekf_pass`, the same arithmetic as `Ekf::update` for one observation, tested equal).
    Ekf::new(
        DVector::from_column_slice(x.as_slice()),
        DMatrix::identity(12, 12) * opts.m0,
        DMatrix::identity(12, 12) * opts.q,
    )
    .map_err(MagEkfError::Ekf)?;
    let mut mm = SMatrix::<f64, 12, 12>::identity() * opts.m0;
    let mut passes = 0;
    let mut converged = false;
    while passes < opts.max_passes {
        let before = x;
        ekf_pass(&mut x, &mut mm, mag_ut, opts.field_ut, opts.q, opts.r)
            .map_err(MagEkfError::Ekf)?;
        passes += 1;
        let dk = (0..9).map(|i| (x[i] - before[i]).abs()).fold(0.0, f64::max);
        let db = (9..12)
            .map(|i| (x[i] - before[i]).abs())
            .fold(0.0, f64::max);
        let stage = format!("EKF pass {passes}/{}", opts.max_passes);
        if !progress.report(passes as f64 / opts.max_passes as f64, &stage) {
            return Err(MagEkfError::Cancelled);
        }
        if dk < opts.tol_k && db < opts.tol_bias_ut {
            converged = true;
            break;
        }
    }
    let (k, bias) = unpack_static(&x);
    Ok(MagEkfResult {
        k,
        bias,
        passes,
        converged,
        start: opts.start,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The dense Joseph form (5.37) as first written: two 12x12 products per sample. Test oracle only.
    fn dense_joseph_update(
        x: &mut SVector<f64, 12>,
        m: &mut SMatrix<f64, 12, 12>,
        h: &SVector<f64, 12>,
        innovation: f64,
        r: f64,
    ) {
        let mh = *m * h;
        let s = h.dot(&mh) + r;
        let k = mh / s;
        *x += k * innovation;
        let i_kh = SMatrix::<f64, 12, 12>::identity() - k * h.transpose();
        *m = i_kh * *m * i_kh.transpose() + k * (r * k.transpose());
    }

    /// A tilted, shifted ellipsoid of `n` points (the 6.3.1 distortion, noise-free).
    fn ellipsoid_points(n: usize) -> Vec<Vector3<f64>> {
        let t = Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123);
        let b = Vector3::new(-21.5, 11.0, -50.3);
        (0..n)
            .map(|i| {
                let z = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
                let r = (1.0 - z * z).sqrt();
                let a = i as f64 * 2.399_963;
                t * (Vector3::new(r * a.cos(), r * a.sin(), z) * 52.0854) + b
            })
            .collect()
    }

    /// The rank-one pass equals the dense Joseph loop with `observation` and `jacobian` (the filter as
    /// first written) to 1e-9, relative, after 3 passes of 2000 samples.
    #[test]
    fn rank_one_pass_equals_the_dense_joseph_loop() {
        let pts = ellipsoid_points(2000);
        let mut x;
        let mut m = SMatrix::<f64, 12, 12>::identity() * 1e-4;
        // From the printed start, which moves far in these passes (the hardest case for rounding).
        x = SVector::<f64, 12>::zeros();
        x[0] = 1.0;
        x[4] = 1.0;
        x[8] = 1.0;
        let (mut xd, mut md, x0) = (x, m, x);
        let q = SMatrix::<f64, 12, 12>::identity() * 1e-8;
        let mut row = [0.0; 12];
        for _ in 0..3 {
            ekf_pass(&mut x, &mut m, &pts, 52.0854, 1e-8, 1e6).unwrap();
            for p in &pts {
                md += q;
                let (k, b) = unpack_static(&xd);
                jacobian(&k, &b, p, &mut row);
                let h = SVector::<f64, 12>::from_column_slice(&row);
                let innov = p.norm_squared() - observation(&k, &b, p, 52.0854);
                dense_joseph_update(&mut xd, &mut md, &h, innov, 1e6);
            }
        }
        let dx = (x - xd).amax() / xd.amax();
        let dm = (m - md).amax() / md.amax();
        assert!(dx < 1e-9 && dm < 1e-9, "state {dx:e}, covariance {dm:e}");
        // The filter moved (the comparison is not between two untouched starts).
        let moved = (x - x0).amax();
        assert!(moved > 1e-2, "the state moved only {moved}");
    }

    /// From the centroid start the EKF converges on the noise-free 6.3.1 ellipsoid; from the printed start
    /// (whose zero bias lies outside the data there) it does not.
    #[test]
    fn centroid_start_converges_where_the_printed_one_diverges() {
        let pts = ellipsoid_points(3000);
        let t = Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123);
        let ki = t.try_inverse().unwrap();
        let truth = ki.transpose() * ki;
        let run = |start| {
            let o = MagEkfOptions {
                start,
                max_passes: 40,
                ..MagEkfOptions::default()
            };
            let r = calibrate_ekf(&pts, &o, &mut crate::progress::Silent).unwrap();
            let e = (r.k.transpose() * r.k - truth).norm() / truth.norm();
            let eb = (r.bias - Vector3::new(-21.5, 11.0, -50.3)).amax();
            (e, eb, r.start)
        };
        let (e, eb, s) = run(MagEkfStart::Centroid);
        assert_eq!(s, MagEkfStart::Centroid);
        assert!(
            e < 0.05 && eb < 0.5,
            "centroid start: K^T K {e}, bias {eb} uT"
        );
        // The origin lies outside the data: |K (0 - bias)| = 63.6 uT > B.
        assert!((ki * Vector3::new(-21.5, 11.0, -50.3)).norm() > 60.0);
        let (e, eb, s) = run(MagEkfStart::AsPrinted);
        assert_eq!(s, MagEkfStart::AsPrinted);
        assert!(
            e > 0.2 || eb > 5.0,
            "printed start: K^T K {e}, bias {eb} uT"
        );
    }

    #[test]
    fn start_round_trips_through_text_and_serde() {
        for s in [MagEkfStart::Centroid, MagEkfStart::AsPrinted] {
            assert_eq!(s.as_str().parse::<MagEkfStart>().unwrap(), s);
            let j = serde_json::to_string(&s).unwrap();
            assert_eq!(j, format!("\"{}\"", s.as_str()));
            assert_eq!(serde_json::from_str::<MagEkfStart>(&j).unwrap(), s);
        }
        assert!("zero".parse::<MagEkfStart>().is_err());
    }

    #[test]
    fn scalar_update_equals_the_generic_ekf() {
        let mut x = SVector::<f64, 12>::from_fn(|i, _| 0.1 * i as f64);
        let mut m = SMatrix::<f64, 12, 12>::from_fn(|i, j| if i == j { 2.0 } else { 0.01 });
        let mut ekf = Ekf::new(
            DVector::from_column_slice(x.as_slice()),
            DMatrix::from_column_slice(12, 12, m.as_slice()),
            DMatrix::zeros(12, 12),
        )
        .unwrap();
        for step in 0..5 {
            let h = SVector::<f64, 12>::from_fn(|i, _| ((i + step) as f64).sin() * 30.0);
            let (z, hx) = (100.0 + step as f64, 90.0);
            scalar_update(&mut x, &mut m, &h, z - hx, 1e3).unwrap();
            ekf.update(
                &DVector::from_element(1, z),
                &DVector::from_element(1, hx),
                &DMatrix::from_row_slice(1, 12, h.as_slice()),
                &DMatrix::from_element(1, 1, 1e3),
            )
            .unwrap();
        }
        let dx = (DVector::from_column_slice(x.as_slice()) - &ekf.x).amax();
        let dm = (DMatrix::from_column_slice(12, 12, m.as_slice()) - &ekf.m).amax();
        assert!(dx < 1e-12 && dm < 1e-12, "{dx} {dm}");
    }

    #[test]
    fn eq_5_17_equals_the_norm_form() {
        let k = Matrix3::new(0.73, 0.01, 0.03, -0.007, 1.02, 0.1, -0.04, 0.04, 1.23);
        let b = Vector3::new(-21.5, 11.0, -50.3);
        let m = Vector3::new(10.0, -30.0, 2.0);
        let f = observation(&k, &b, &m, 52.0854);
        let alt = m.norm_squared() + 52.0854f64.powi(2) - (k * (m - b)).norm_squared();
        assert!((f - alt).abs() < 1e-9 * alt.abs(), "{f} vs {alt}");
    }

    #[test]
    fn appendix_a_jacobian_matches_finite_differences() {
        let k = Matrix3::new(0.73, 0.01, 0.03, -0.007, 1.02, 0.1, -0.04, 0.04, 1.23);
        let b = Vector3::new(-21.5, 11.0, -50.3);
        let m = Vector3::new(10.0, -30.0, 2.0);
        let mut j = [0.0; 12];
        jacobian(&k, &b, &m, &mut j);
        let mut x = DVector::zeros(12);
        for i in 0..9 {
            x[i] = k[(i / 3, i % 3)];
        }
        for i in 0..3 {
            x[9 + i] = b[i];
        }
        for c in 0..12 {
            let h = 1e-5 * x[c].abs().max(1.0);
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[c] += h;
            xm[c] -= h;
            let (kp, bp) = unpack(&xp);
            let (km, bm) = unpack(&xm);
            let fd =
                (observation(&kp, &bp, &m, 52.0) - observation(&km, &bm, &m, 52.0)) / (2.0 * h);
            assert!(
                (fd - j[c]).abs() < 1e-5 * (1.0 + fd.abs()),
                "column {c}: {} vs finite difference {fd}",
                j[c]
            );
        }
        // App. A's printed first row: 2 (m_x - b_x)(b_x K_x + b_y K_xy + b_z K_xz - K_x m_x - K_xy m_y - K_xz m_z).
        let printed = 2.0
            * (m.x - b.x)
            * (b.x * k[(0, 0)] + b.y * k[(0, 1)] + b.z * k[(0, 2)]
                - k[(0, 0)] * m.x
                - k[(0, 1)] * m.y
                - k[(0, 2)] * m.z);
        assert!((printed - j[0]).abs() < 1e-9 * printed.abs());
    }
}
