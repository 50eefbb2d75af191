//! Whether a solved calibration visibly failed, said in one sentence (not in the thesis, whose 6.3 reports
//! every run as a result): a magnetometer fit that leaves the field far from a sphere or saw too few
//! directions, a gyrometer T_g that never moved, mirrors the axes or scales beyond any gyro, the thesis
//! PSO's accelerometer pinned on its search box. The bounds are physical (sensor datasheets, the search box),
//! not fitted to recordings. The app flags such a result and does not offer it as an equal; the CLI says so.

use std::collections::BTreeMap;

use crate::calibration::accel_calibration::THESIS_PSO_BOUND;
use crate::calibration::{Method, SensorKind, SensorModel};
use nalgebra::Vector3;

/// White noise of a magnetometer recording over the field, percent: from second differences, which cancel
/// the slow motion of a hand-turned board (noise of variance s^2 per axis gives 6 s^2 per axis in
/// m[k+1] - 2 m[k] + m[k-1]). A right calibration's fit error (`MagQuality::fit_error_pct`, the rms radial
/// error over B) is about this figure; `None` below 3 samples.
pub fn mag_noise_pct(mag: &[Vector3<f64>], field_ut: f64) -> Option<f64> {
    if mag.len() < 3 || field_ut <= 0.0 {
        return None;
    }
    let sum: f64 = mag
        .windows(3)
        .map(|w| (w[2] - 2.0 * w[1] + w[0]).norm_squared())
        .sum();
    let per_axis_var = sum / (mag.len() - 2) as f64 / (3.0 * 6.0);
    let pct = per_axis_var.sqrt() / field_ut * 100.0;
    pct.is_finite().then_some(pct)
}

/// A magnetometer fit error above max(2 x noise, noise + this) percent is a failed fit: the calibrated
/// field is visibly not a sphere of radius B.
pub const MAG_FIT_MARGIN_PCT: f64 = 1.5;

/// Gaps at or above this (percent) make any magnetometer fit a guess beyond the directions visited.
pub const MAG_FAIL_GAPS_PCT: f64 = 50.0;

/// A gyro's T_g whose singular values (scale factors) leave [1/this, this] has failed: even the thesis's
/// deliberately large S_g of 6.3.2 spans about 0.6-1.8, and a MEMS gyro's sensitivity is within a few % of
/// nominal (MPU-9250: +-3 %).
pub const GYRO_SCALE_LIMIT: f64 = 3.0;

/// How well a magnetometer calibration makes the recorded field a sphere (`MagQuality`'s two figures that
/// decide failure), percent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MagFit {
    /// rms radial error over B (`MagQuality::fit_error_pct`), %.
    pub fit_error_pct: f64,
    /// MotionCal's gap error (`MagQuality::gaps_pct`), %.
    pub gaps_pct: f64,
}

impl MagFit {
    /// From a calibration's quality figures (`CalibrationMeta::quality`: `fit_error_pct`, `gaps_pct`).
    pub fn from_quality(quality: &BTreeMap<String, f64>) -> Option<Self> {
        Some(MagFit {
            fit_error_pct: *quality.get("fit_error_pct")?,
            gaps_pct: *quality.get("gaps_pct")?,
        })
    }
}

/// Why a solved calibration `model` of `kind` (found by `method`) visibly failed, in one sentence, or `None`
/// when nothing shows it failed. Magnetometer: `mag_fit` on the calibrated data and `mag_noise_pct`, the
/// recording's own noise (`mag_noise_pct`), which a right fit's error is about.
pub fn failure(
    kind: SensorKind,
    method: Method,
    model: &SensorModel,
    mag_fit: Option<MagFit>,
    mag_noise_pct: Option<f64>,
) -> Option<String> {
    if !(model.t.iter().all(|x| x.is_finite()) && model.bias.iter().all(|x| x.is_finite())) {
        return Some("the solver returned numbers that are not finite".into());
    }
    if (model.t - nalgebra::Matrix3::identity()).abs().max() < 1e-9
        && model.bias.abs().max() < 1e-12
    {
        return Some(format!(
            "the result does nothing (T is still the identity and the bias 0): applying it changes no {} reading",
            kind.name()
        ));
    }
    match kind {
        SensorKind::Magnetometer => {
            let q = mag_fit?;
            let noise = mag_noise_pct.unwrap_or(0.0);
            let limit = (2.0 * noise).max(noise + MAG_FIT_MARGIN_PCT);
            let bad_fit = q.fit_error_pct > limit;
            let few = q.gaps_pct >= MAG_FAIL_GAPS_PCT;
            match (bad_fit, few) {
                (true, true) => Some(format!(
                    "fit error {:.1} % (the noise explains {noise:.1} %) with {:.0} % gaps: the calibrated field is not a sphere and too few directions were recorded to make one",
                    q.fit_error_pct, q.gaps_pct
                )),
                (true, false) => Some(format!(
                    "fit error {:.1} % where the noise explains {noise:.1} %: the calibrated field is visibly not a sphere of the field's magnitude",
                    q.fit_error_pct
                )),
                (false, true) => Some(format!(
                    "{:.0} % gaps: too few directions were recorded for the fit to mean anything beyond them; tumble through more orientations",
                    q.gaps_pct
                )),
                (false, false) => None,
            }
        }
        SensorKind::Gyrometer => {
            let moved = (model.t - nalgebra::Matrix3::identity()).abs().max();
            if moved < 1e-9 {
                return Some("T_g is still the identity it started from: the solver learned no scale factor or misalignment".into());
            }
            let det = model.t.determinant();
            if det <= 0.0 {
                return Some(format!(
                    "T_g mirrors the axes (determinant {det:.2}), which no gyro does: the magnetometer reference it was fitted to is likely poor; calibrate step 1 on a tumble and use that result first"
                ));
            }
            let sv = model.t.singular_values();
            let (lo, hi) = (sv.min(), sv.max());
            (lo < 1.0 / GYRO_SCALE_LIMIT || hi > GYRO_SCALE_LIMIT).then(|| {
                format!(
                    "T_g's scale factors run from {lo:.2} to {hi:.2}, beyond the {:.2}-{GYRO_SCALE_LIMIT:.0} any gyro spans: the magnetometer reference it was fitted to is likely poor; calibrate step 1 on a tumble and use that result first",
                    1.0 / GYRO_SCALE_LIMIT
                )
            })
        }
        SensorKind::Accelerometer if method == Method::Thesis => {
            let edge = THESIS_PSO_BOUND * (1.0 - 1e-3);
            let axes = ["x", "y", "z"];
            if let Some(i) = (0..3).find(|&i| model.bias[i].abs() >= edge) {
                return Some(format!(
                    "bias_a,{} = {:.3} m/s^2 sits on the particle swarm's +-{THESIS_PSO_BOUND} bound: the search box ended the search, not a minimum",
                    axes[i], model.bias[i]
                ));
            }
            let k = model.t.try_inverse()?;
            k.iter().any(|x| x.abs() >= edge).then(|| {
                format!("an entry of K_a sits on the particle swarm's +-{THESIS_PSO_BOUND} bound: the search box ended the search, not a minimum")
            })
        }
        SensorKind::Accelerometer => None,
    }
}

/// How two calibrations of one sensor differ once the rotation gauge is set aside (K = T^-1 is fixed by norms
/// only up to a rotation on the left, so K^T K is what the data determine): ||K_a^T K_a - K_b^T K_b||_F /
/// ||K_b^T K_b||_F in percent, and the largest difference of the biases (the sensor's unit). `None` when a T is
/// not invertible.
pub fn gauge_difference(a: &SensorModel, b: &SensorModel) -> Option<(f64, f64)> {
    let (ka, kb) = (a.t.try_inverse()?, b.t.try_inverse()?);
    let (ga, gb) = (ka.transpose() * ka, kb.transpose() * kb);
    let pct = (ga - gb).norm() / gb.norm() * 100.0;
    let bias = (a.bias - b.bias).abs().max();
    (pct.is_finite() && bias.is_finite()).then_some((pct, bias))
}

/// Below this K^T K difference (percent) two results are the same calibration up to a rotation.
pub const SAME_UP_TO_ROTATION_PCT: f64 = 1.0;

/// Why a whole calibration set visibly failed: its sensors do not agree on one body frame
/// (`frame_consistency::FrameCheck`, kept in the set when it was checked), in one sentence, or `None`.
pub fn set_failure(set: &crate::calibration::CalibrationSet) -> Option<String> {
    let why = set.frame_check.as_ref()?.failure()?;
    Some(format!("the sensors do not agree on one body frame: {why}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::simulation::distortions::thesis_s_g_632;
    use nalgebra::Matrix3;

    fn gyro(t: Matrix3<f64>) -> Option<String> {
        let m = SensorModel::try_new(t, Vector3::zeros()).unwrap();
        failure(SensorKind::Gyrometer, Method::Improved, &m, None, None)
    }

    /// The thesis's own S_g (6.3.2) is a plausible gyro; the identity it starts from, a mirrored T_g and one
    /// scaling by 4 are not.
    #[test]
    fn implausible_gyro_models_are_named() {
        let s_g = thesis_s_g_632();
        assert_eq!(gyro(s_g), None);
        assert!(gyro(Matrix3::identity())
            .unwrap()
            .contains("still the identity"));
        let mirror = Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, -1.0)) * s_g;
        assert!(gyro(mirror).unwrap().contains("mirrors the axes"));
        let why = gyro(s_g * 4.0).unwrap();
        assert!(why.contains("scale factors run from"), "{why}");
    }

    /// A magnetometer fit: within max(2 x noise, noise + 1.5) % and with gaps below 50 % passes; else the
    /// sentence says which.
    /// A result that changes nothing is flagged for every sensor; T and the bias of a rotated K are the same
    /// calibration up to the gauge.
    #[test]
    fn a_result_that_does_nothing_is_flagged_and_a_rotation_is_the_same() {
        let id = SensorModel::identity();
        for kind in [SensorKind::Magnetometer, SensorKind::Accelerometer] {
            let why = failure(kind, Method::Thesis, &id, None, None).unwrap();
            assert!(why.starts_with("the result does nothing"), "{why}");
        }
        let t = Matrix3::new(1.2, 0.05, 0.0, 0.05, 0.9, 0.02, 0.0, 0.02, 1.1);
        let a = SensorModel::try_new(t, Vector3::new(3.0, -2.0, 1.0)).unwrap();
        let r = nalgebra::Rotation3::from_euler_angles(0.1, -0.2, 0.3).into_inner();
        // K' = R K, so T' = T R^T.
        let b = SensorModel::try_new(t * r.transpose(), a.bias).unwrap();
        let (pct, db) = gauge_difference(&b, &a).unwrap();
        assert!(pct < 1e-10 && db == 0.0, "{pct} {db}");
        let c = SensorModel::try_new(t * 1.02, a.bias).unwrap();
        let (pct, _) = gauge_difference(&c, &a).unwrap();
        assert!((pct - 3.9).abs() < 0.1, "{pct}");
    }

    #[test]
    fn magnetometer_fit_and_gaps_decide() {
        let m =
            SensorModel::try_new(Matrix3::identity() * 1.01, Vector3::new(1.0, 0.0, 0.0)).unwrap();
        let mag = |fit, gaps, noise| {
            failure(
                SensorKind::Magnetometer,
                Method::Improved,
                &m,
                Some(MagFit {
                    fit_error_pct: fit,
                    gaps_pct: gaps,
                }),
                Some(noise),
            )
        };
        assert_eq!(mag(1.2, 1.0, 1.15), None);
        assert!(mag(8.5, 62.0, 1.15).unwrap().contains("with 62 % gaps"));
        assert!(mag(8.5, 10.0, 1.15).unwrap().starts_with("fit error 8.5 %"));
        assert!(mag(1.3, 79.0, 1.15).unwrap().starts_with("79 % gaps"));
        let mut q = BTreeMap::new();
        q.insert("fit_error_pct".to_string(), 1.3);
        assert_eq!(MagFit::from_quality(&q), None);
        q.insert("gaps_pct".to_string(), 79.0);
        assert_eq!(MagFit::from_quality(&q).unwrap().gaps_pct, 79.0);
    }
}
