//! Magnetometer calibration, the thesis's method and the improved one behind one call.
//!
//! Model (Eq. 4.26): m_m = T_c m + bias_c + n, |m| = B. Only |K (m_m - bias_c)| = B is observed
//! (K = T_c^-1), which fixes K up to a rotation on the left: K^T K has 6 degrees of freedom, not 9.
//! **Gauge:** the improved method returns the symmetric positive-definite K (so T_c = K^-1 is symmetric
//! too); the thesis's EKF returns whatever K its unobservable directions drifted to. Compare results
//! through K^T K (or T T^T), never entry by entry.
//!
//! - `Method::Thesis`: the EKF of 5.15-5.17 with the Jacobian of App. A (`mag_ekf`), R = 1e6,
//!   Q = 1e-8 I, passes repeated until the parameters stop changing; started inside the data (centroid)
//!   by default, or at 6.3.1's printed x0 (identity / zero) with `MagOptions::ekf_start`.
//! - `Method::Improved`: the adjusted least-squares ellipsoid fit (`ellipsoid_fit`, consistent under
//!   noise, noise level estimated from the data) gives K^T K = B^2 M and bias_c = centre; optionally
//!   refined by Gauss-Newton on the geometric residual |K (m_m - b)| - B (see `MagOptions::refine`).

use crate::calibration::ellipsoid_fit::{fit_als, spd_sqrt, Ellipsoid, FitError};
use crate::calibration::mag_ekf::{calibrate_ekf, MagEkfError, MagEkfOptions, MagEkfStart};
use crate::calibration::mag_quality::{mag_quality, MagQuality};
use crate::calibration::{
    CalibrationError, CalibrationMeta, Method, SensorCalibration, SensorKind, SensorModel,
};
use crate::progress::Progress;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use std::collections::BTreeMap;

/// Settings of `calibrate_magnetometer`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagOptions {
    pub method: Method,
    /// Local field magnitude B, uT (default: Helsinki, 52.0854, as the thesis).
    pub field_ut: f64,
    /// Most passes over the data: EKF passes (thesis; 300 in 6.3.1), or all passes of the improved
    /// method (2 for the ALS fit plus one per Gauss-Newton step).
    pub max_passes: usize,
    /// Improved method only: Gauss-Newton steps on the geometric residual after the ALS fit (within
    /// `max_passes`). Default 0: at 20 dB the geometric fit is itself biased by the noise (its
    /// radius comes out too large by about sigma^2 / B) and measurably worsens the consistent ALS
    /// estimate (see the `calibration` bench); at datasheet noise it changes nothing that matters.
    pub refine_steps: usize,
    /// Thesis method only: where the EKF starts (default: inside the data, the centroid).
    pub ekf_start: MagEkfStart,
}

impl Default for MagOptions {
    fn default() -> Self {
        MagOptions {
            method: Method::Improved,
            field_ut: 52.0854,
            max_passes: 300,
            refine_steps: 0,
            ekf_start: MagEkfStart::Centroid,
        }
    }
}

/// A magnetometer calibration with its quality on the calibrated data.
#[derive(Debug, Clone, PartialEq)]
pub struct MagResult {
    /// T_c = K^-1 and bias_c (uT) in `model`; method, passes and quality in `meta`.
    pub calibration: SensorCalibration,
    pub quality: MagQuality,
    /// Passes over the data the solver made.
    pub passes: usize,
    /// Thesis method: the EKF start used (also said in `meta.method`); `None` for the improved method.
    pub ekf_start: Option<MagEkfStart>,
}

fn fit_error(e: FitError) -> CalibrationError {
    match e {
        FitError::TooFewPoints(n) => CalibrationError::Degenerate(format!(
            "only {n} magnetometer samples: record at least 10 (a few thousand is better) while turning the board through all orientations"
        )),
        FitError::Constant => CalibrationError::Degenerate(
            "the magnetometer reads the same value throughout: check it is connected and turn the board through all orientations".into(),
        ),
        FitError::NotFinite(i) => CalibrationError::NotFinite(format!("magnetometer sample {i}")),
        FitError::Degenerate(s) => CalibrationError::Degenerate(s),
    }
}

/// Gauss-Newton on r_i = |K (m_i - b)| - B with K symmetric (parameters K_xx, K_yy, K_zz, K_xy, K_xz,
/// K_yz, b): one pass over the data per step, 9x9 normal equations.
fn gauss_newton_step(
    mag: &[Vector3<f64>],
    k: &mut Matrix3<f64>,
    b: &mut Vector3<f64>,
    field: f64,
) -> bool {
    let mut jtj = SMatrix::<f64, 9, 9>::zeros();
    let mut jtr = SVector::<f64, 9>::zeros();
    for m in mag {
        let d = m - *b;
        let x = *k * d;
        let r = x.norm();
        if r <= 0.0 {
            continue;
        }
        let u = x / r;
        let kb = -(*k * u); // K symmetric: K^T u = K u.
        let j = SVector::<f64, 9>::from_column_slice(&[
            u.x * d.x,
            u.y * d.y,
            u.z * d.z,
            u.x * d.y + u.y * d.x,
            u.x * d.z + u.z * d.x,
            u.y * d.z + u.z * d.y,
            kb.x,
            kb.y,
            kb.z,
        ]);
        jtj += j * j.transpose();
        jtr += j * (r - field);
    }
    let Some(step) = jtj.cholesky().map(|c| c.solve(&(-jtr))) else {
        return false;
    };
    if !step.iter().all(|v| v.is_finite()) {
        return false;
    }
    *k += Matrix3::new(
        step[0], step[3], step[4], step[3], step[1], step[5], step[4], step[5], step[2],
    );
    *b += Vector3::new(step[6], step[7], step[8]);
    true
}

/// Where the origin (6.3.1's printed zero-bias start) lies relative to the data, uT: |K (0 - bias_c)| on
/// the fitted ellipsoid (K^T K = B^2 M). Above B the origin is outside the data ellipsoid.
pub fn origin_in_field_units(ellipsoid: &Ellipsoid, field_ut: f64) -> f64 {
    let c = ellipsoid.center;
    field_ut * c.dot(&(ellipsoid.m * c)).max(0.0).sqrt()
}

/// `origin_in_field_units` from the samples (uT): the ALS fit, then the distance.
pub fn printed_start_distance_ut(
    mag_ut: &[Vector3<f64>],
    field_ut: f64,
) -> Result<f64, CalibrationError> {
    Ok(origin_in_field_units(
        &fit_als(mag_ut).map_err(fit_error)?,
        field_ut,
    ))
}

/// Calibrates the magnetometer from field samples (uT). Degenerate input (empty, fewer than 10 samples,
/// non-finite values, constant data, one orientation or one rotation axis only) gives a typed error.
pub fn calibrate_magnetometer(
    mag_ut: &[Vector3<f64>],
    opts: &MagOptions,
    progress: &mut dyn Progress,
) -> Result<MagResult, CalibrationError> {
    let field = opts.field_ut;
    if !field.is_finite() || field <= 0.0 {
        return Err(CalibrationError::InvalidModel(format!(
            "the field magnitude is {field} uT: give the local field strength, e.g. 52.0854 for Helsinki"
        )));
    }
    if mag_ut.is_empty() {
        return Err(CalibrationError::NeedSensor("magnetometer"));
    }
    if opts.max_passes == 0 {
        return Err(CalibrationError::DidNotConverge { passes: 0 });
    }
    // The ALS fit also validates the data (count, finiteness, spread) for both methods.
    let ellipsoid = fit_als(mag_ut).map_err(fit_error)?;
    if !progress.report(0.02, "ellipsoid fit") {
        return Err(CalibrationError::Cancelled);
    }
    let mut start_note = String::new();
    let (k, bias, passes, method_text, converged) = match opts.method {
        Method::Improved => {
            let mut k = spd_sqrt(&ellipsoid.m)
                .ok_or_else(|| CalibrationError::Degenerate("the fitted ellipsoid is not positive definite: turn the board through all orientations".into()))?
                * field;
            let mut b = ellipsoid.center;
            let mut passes = 2;
            let mut steps = 0;
            while steps < opts.refine_steps && passes < opts.max_passes {
                if !gauss_newton_step(mag_ut, &mut k, &mut b, field) {
                    break;
                }
                steps += 1;
                passes += 1;
                if !progress.report(
                    passes as f64 / (2 + opts.refine_steps) as f64,
                    "Gauss-Newton",
                ) {
                    return Err(CalibrationError::Cancelled);
                }
            }
            let text = if steps > 0 {
                format!("improved: adjusted least-squares ellipsoid (Kukush-Markovsky-Van Huffel) + {steps} Gauss-Newton steps; symmetric K")
            } else {
                "improved: adjusted least-squares ellipsoid (Kukush-Markovsky-Van Huffel); symmetric K".to_string()
            };
            (k, b, passes, text, true)
        }
        Method::Thesis => {
            let eo = MagEkfOptions {
                field_ut: field,
                max_passes: opts.max_passes,
                start: opts.ekf_start,
                ..MagEkfOptions::default()
            };
            let d = origin_in_field_units(&ellipsoid, field);
            if opts.ekf_start == MagEkfStart::AsPrinted && d > field {
                start_note = format!(
                    "; the printed start (zero bias) lies outside the data: |K (0 - bias_c)| = {d:.1} uT on the fitted ellipsoid, more than B = {field} uT, so the EKF slides to the degenerate big-sphere solution (use the centroid start)"
                );
            }
            let r = calibrate_ekf(mag_ut, &eo, progress).map_err(|e| match e {
                MagEkfError::Cancelled => CalibrationError::Cancelled,
                MagEkfError::Ekf(e) => CalibrationError::Degenerate(format!(
                    "the thesis EKF failed ({e}); try the improved method"
                )),
            })?;
            (
                r.k,
                r.bias,
                r.passes,
                format!(
                    "thesis: EKF on |m_m|^2 (Eq. 5.15-5.17, App. A), R = 1e6, Q = 1e-8 I; {}",
                    r.start.describe()
                ),
                r.converged,
            )
        }
    };
    let t = k.try_inverse().ok_or_else(|| {
        CalibrationError::Degenerate(
            "the estimated K is singular: turn the board through all orientations".into(),
        )
    })?;
    let model = SensorModel::try_new(t, bias)?;
    let calibrated = model.correct_all(mag_ut);
    let quality = mag_quality(&calibrated, field);
    if !progress.report(1.0, "done") {
        return Err(CalibrationError::Cancelled);
    }
    let mut q = BTreeMap::new();
    q.insert("spread_pct".to_string(), quality.spread_pct);
    q.insert("gaps_pct".to_string(), quality.gaps_pct);
    q.insert("wobble_pct".to_string(), quality.wobble_pct);
    q.insert("fit_error_pct".to_string(), quality.fit_error_pct);
    q.insert("noise_ut".to_string(), ellipsoid.noise_std);
    let notes = format!(
        "field {field} uT; K = T^-1 is determined only up to a rotation (compare K^T K); estimated noise {:.3} uT per axis{}{start_note}",
        ellipsoid.noise_std,
        if converged { "" } else { "; the EKF had not stopped changing at the last pass" }
    );
    let meta = CalibrationMeta {
        method: method_text,
        samples: mag_ut.len(),
        passes,
        quality: q,
        date: String::new(),
        notes,
    };
    Ok(MagResult {
        calibration: SensorCalibration::new(SensorKind::Magnetometer, model, meta),
        quality,
        passes,
        ekf_start: (opts.method == Method::Thesis).then_some(opts.ekf_start),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    #[test]
    fn degenerate_inputs_are_typed_errors() {
        let o = MagOptions::default();
        assert!(matches!(
            calibrate_magnetometer(&[], &o, &mut Silent),
            Err(CalibrationError::NeedSensor(_))
        ));
        let few = vec![Vector3::new(1.0, 2.0, 3.0); 5];
        let e = calibrate_magnetometer(&few, &o, &mut Silent).unwrap_err();
        assert!(e.to_string().contains("at least 10"), "{e}");
        let constant = vec![Vector3::new(10.0, -20.0, 30.0); 500];
        let e = calibrate_magnetometer(&constant, &o, &mut Silent).unwrap_err();
        assert!(e.to_string().contains("same value"), "{e}");
        let mut nan: Vec<_> = (0..100)
            .map(|i| Vector3::new((i as f64).sin(), (i as f64).cos(), 0.3) * 50.0)
            .collect();
        nan[3].x = f64::NAN;
        assert!(matches!(
            calibrate_magnetometer(&nan, &o, &mut Silent),
            Err(CalibrationError::NotFinite(_))
        ));
        let bad_field = MagOptions {
            field_ut: f64::NAN,
            ..o
        };
        assert!(matches!(
            calibrate_magnetometer(&nan, &bad_field, &mut Silent),
            Err(CalibrationError::InvalidModel(_))
        ));
    }

    #[test]
    fn cancel_stops_the_thesis_ekf() {
        let pts: Vec<_> = (0..2000)
            .map(|i| {
                let a = i as f64 * 0.37;
                let z = ((i as f64) * 0.011).sin();
                let r = (1.0 - z * z).sqrt();
                Vector3::new(r * a.cos(), r * a.sin(), z) * 52.0854 + Vector3::new(5.0, -3.0, 2.0)
            })
            .collect();
        let o = MagOptions {
            method: Method::Thesis,
            max_passes: 50,
            ..MagOptions::default()
        };
        let mut calls = 0;
        let mut p = |_f: f64, _s: &str| {
            calls += 1;
            calls < 3
        };
        assert_eq!(
            calibrate_magnetometer(&pts, &o, &mut p).unwrap_err(),
            CalibrationError::Cancelled
        );
    }
}

#[cfg(test)]
mod gn_tests {
    use super::*;

    #[test]
    fn gauss_newton_converges_on_exact_data() {
        let t = Matrix3::new(1.376, 0.01, -0.04, 0.01, 0.98, -0.09, 0.04, -0.03, 0.8123);
        let b0 = Vector3::new(-21.5, 11.0, -50.3);
        let pts: Vec<_> = (0..3000)
            .map(|i| {
                let z = -1.0 + 2.0 * (i as f64 + 0.5) / 3000.0;
                let r = (1.0 - z * z).sqrt();
                let a = i as f64 * 2.399_963;
                t * (Vector3::new(r * a.cos(), r * a.sin(), z) * 52.0854) + b0
            })
            .collect();
        let ki = t.try_inverse().unwrap();
        let truth = ki.transpose() * ki;
        let mut k = spd_sqrt(&truth).unwrap() * 1.02 + Matrix3::from_element(0.01);
        k = (k + k.transpose()) / 2.0;
        let mut b = b0 + Vector3::new(1.0, -2.0, 0.5);
        for _ in 0..8 {
            assert!(gauss_newton_step(&pts, &mut k, &mut b, 52.0854));
        }
        let e = (k.transpose() * k - truth).norm() / truth.norm();
        assert!(e < 1e-9, "{e}");
        assert!((b - b0).norm() < 1e-7, "{}", b - b0);
    }
}
