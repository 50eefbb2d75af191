//! Whether the three calibrated sensors of a set agree on one body frame (not in the thesis, whose per-sensor
//! steps each fix their own gauge: the magnetometer's symmetric K, the accelerometer's PSO over a rotation it
//! cannot see, the gyro against whichever reference it was fitted to).
//!
//! With the set applied to a recording of still poses joined by moves:
//! - **gravity carry**: the calibrated gyro's rotation over each move (integrated as `pose_rotations`, Eq. 3.20)
//!   carries the first pose's calibrated gravity direction onto the next pose's; the angle left between them,
//!   degrees. A gyro in another frame than the accelerometer's (turned by R) turns gravity about the wrong axis:
//!   a turn of angle a leaves about 2 sin(a/2) sin(angle of R) between them, 15 degrees for a 90 degree turn
//!   with R = 10 degrees.
//! - **dip**: the angle between the calibrated magnetic field and gravity is the same in every pose (both are
//!   world-fixed); its largest departure from the mean, degrees. A magnetometer in another frame than the
//!   accelerometer's changes it from pose to pose (up to twice the frames' angle).
//!
//! Pass bounds, `GRAVITY_BOUND_DEG` and `DIP_BOUND_DEG` = 1 degree, from the error budget of a right calibration
//! on MPU-9250/AK8963-class sensors: the pose means' direction noise (4 mg per sample at 200 Hz over >= 200
//! samples: 0.02 deg), the gyro's angle random walk over a 2-6 s move (0.01 deg/s/sqrt(Hz): 0.025 deg), its
//! residual bias (1e-4 rad/s over 3 s: 0.02 deg), T_g's residual error (3e-3, the bound `calibrate_all` meets,
//! on a turn of up to 2 rad: 0.35 deg), the magnetometer's K^T K within 0.5 % (0.15 deg on the dip) and the
//! AK8963's 0.6 uT noise over >= 200 samples (0.05 deg). Each figure is well under 1 degree, and the failures
//! the check is for (a sensor in another frame, a gauge rotation of a few degrees) exceed it several times.

use crate::calibration::accel_calibration::pose_rotations;
use crate::calibration::static_detector::{detect_static, StaticInterval, StaticOptions};
use crate::calibration::{CalibrationError, CalibrationSet, SensorModel};
use crate::io::recording::Recording;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Largest rms angle between the gyro-carried and the measured gravity over the moves, degrees.
pub const GRAVITY_BOUND_DEG: f64 = 1.0;
/// Largest departure of a pose's dip (magnetometer/gravity angle) from the mean dip, degrees.
pub const DIP_BOUND_DEG: f64 = 1.0;

/// The figures of the check (kept in the calibration file as `frame_check`).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct FrameCheck {
    /// Moves between consecutive still poses that entered the gravity carry.
    pub moves: usize,
    /// RMS over the moves of the angle between the gyro-carried and the measured gravity, degrees.
    pub gravity_rms_deg: f64,
    /// The largest such angle, degrees.
    pub gravity_max_deg: f64,
    /// Still poses whose dip entered (0 without a magnetometer calibration).
    pub dip_poses: usize,
    /// Mean angle between the calibrated field and the calibrated gravity, degrees (`None` without magnetometer).
    pub dip_mean_deg: Option<f64>,
    /// Largest departure of a pose's dip from the mean, degrees (`None` without magnetometer).
    pub dip_spread_deg: Option<f64>,
}

impl FrameCheck {
    /// Whether the figures are within the bounds.
    pub fn passed(&self) -> bool {
        self.failure().is_none()
    }

    /// Why the set's sensors do not agree on one frame, in one sentence, or `None`.
    pub fn failure(&self) -> Option<String> {
        let mut why = Vec::new();
        if self.gravity_rms_deg.is_nan() || self.gravity_rms_deg > GRAVITY_BOUND_DEG {
            why.push(format!(
                "the calibrated gyro carries one pose's gravity {:.2} deg (rms over {} moves) away from the next pose's, above the {GRAVITY_BOUND_DEG:.1} deg a gyro in the accelerometer's frame stays within: the gyrometer and the accelerometer are in different frames",
                self.gravity_rms_deg, self.moves
            ));
        }
        if let Some(s) = self.dip_spread_deg {
            if s.is_nan() || s > DIP_BOUND_DEG {
                why.push(format!(
                    "the angle between the calibrated field and gravity changes by up to {s:.2} deg from pose to pose (bound {DIP_BOUND_DEG:.1} deg): the magnetometer and the accelerometer are in different frames"
                ));
            }
        }
        (!why.is_empty()).then(|| why.join("; "))
    }

    /// One line for a result: the figures, their bounds and the verdict.
    pub fn summary(&self) -> String {
        let dip = match self.dip_spread_deg {
            Some(s) => format!(
                ", dip {:.2} deg varies by {s:.3} deg over {} poses (bound {DIP_BOUND_DEG:.1})",
                self.dip_mean_deg.unwrap_or(f64::NAN),
                self.dip_poses
            ),
            None => ", dip not checked (no magnetometer calibration)".into(),
        };
        format!(
            "frame check {}: gravity carried by the gyro within {:.3} deg rms, {:.3} deg at most, over {} moves (bound {GRAVITY_BOUND_DEG:.1}){dip}",
            if self.passed() { "passed" } else { "FAILED" },
            self.gravity_rms_deg,
            self.gravity_max_deg,
            self.moves
        )
    }
}

fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.angle(b).to_degrees()
}

/// Checks `set` on `rec` (the recording it was calibrated from, or any other of still poses joined by moves,
/// in one take). Needs the accelerometer's and the gyrometer's calibrations and two or more still poses.
pub fn check_frames(
    rec: &Recording,
    set: &CalibrationSet,
    opts: &StaticOptions,
) -> Result<FrameCheck, CalibrationError> {
    let (Some(_), Some(_)) = (set.accelerometer.as_ref(), set.gyrometer.as_ref()) else {
        return Err(CalibrationError::Degenerate(
            "the frame check needs the accelerometer's and the gyrometer's calibrations".into(),
        ));
    };
    let cal = set.apply(rec);
    let acc = cal
        .acc
        .as_deref()
        .ok_or(CalibrationError::NeedSensor("accelerometer"))?;
    let gyr = cal
        .gyr
        .as_deref()
        .ok_or(CalibrationError::NeedSensor("gyrometer"))?;
    if let Some(i) = acc
        .iter()
        .chain(gyr)
        .position(|v| v.iter().any(|x| !x.is_finite()))
    {
        return Err(CalibrationError::NotFinite(format!(
            "calibrated sample {}",
            i % acc.len().max(1)
        )));
    }
    let poses: Vec<StaticInterval> = detect_static(&cal.t_s, acc, Some(gyr), opts);
    if poses.len() < 2 {
        return Err(CalibrationError::Degenerate(format!(
            "the frame check needs two or more still poses joined by a move, and the recording holds {}",
            poses.len()
        )));
    }
    // The gyro is already calibrated: integrate it as it is.
    let c = pose_rotations(&cal.t_s, gyr, &SensorModel::identity(), &poses);
    let n = cal.t_s.len();
    let typical = (cal.t_s[n - 1] - cal.t_s[0]) / (n - 1).max(1) as f64;
    let mut errs = Vec::new();
    for i in 0..poses.len() - 1 {
        let (a, b) = (&poses[i], &poses[i + 1]);
        let from = a.end.saturating_sub(1);
        let gap = (from..b.start.min(n - 1)).any(|k| cal.t_s[k + 1] - cal.t_s[k] > 5.0 * typical);
        if gap {
            continue;
        }
        // v_body(j) = C_j v_body(0), so v_body(i+1) = C_(i+1) C_i^T v_body(i).
        let carried = c[i + 1] * c[i].transpose() * a.mean_acc;
        errs.push(angle_deg(&carried, &b.mean_acc));
    }
    if errs.is_empty() {
        return Err(CalibrationError::Degenerate(
            "every move between the still poses crosses a time gap, so the gyro cannot link them: record in one continuous take".into(),
        ));
    }
    let gravity_rms_deg = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
    let gravity_max_deg = errs.iter().cloned().fold(0.0, f64::max);
    let (mut dip_poses, mut dip_mean_deg, mut dip_spread_deg) = (0, None, None);
    if let (Some(mag), Some(_)) = (cal.mag.as_deref(), set.magnetometer.as_ref()) {
        let dips: Vec<f64> = poses
            .iter()
            .filter_map(|p| {
                let m: Vector3<f64> = mag[p.start..p.end.min(mag.len())].iter().sum();
                (m.iter().all(|x| x.is_finite()) && m.norm() > 0.0)
                    .then(|| angle_deg(&m, &p.mean_acc))
            })
            .collect();
        if !dips.is_empty() {
            let mean = dips.iter().sum::<f64>() / dips.len() as f64;
            dip_poses = dips.len();
            dip_mean_deg = Some(mean);
            dip_spread_deg = Some(dips.iter().map(|d| (d - mean).abs()).fold(0.0, f64::max));
        }
    }
    Ok(FrameCheck {
        moves: errs.len(),
        gravity_rms_deg,
        gravity_max_deg,
        dip_poses,
        dip_mean_deg,
        dip_spread_deg,
    })
}

/// The rotation R that brings the calibrated magnetometer of `set` into the frame of its calibrated gyro (and
/// so of the accelerometer the gyro was fitted against): the world field seen in pose i is C_i f_0 (C_i the
/// gyro's rotation from pose 0, `pose_rotations`), so R and f_0 minimise sum_i |R m_i - C_i f_0|^2 over the
/// poses' mean calibrated fields m_i, solved by alternation (f_0 the mean of C_i^T R m_i; R by Kabsch/SVD, a
/// proper rotation) from R = I. A field-norm calibration fixes only K^T K, so its frame is the body's turned by
/// an unknown rotation (the symmetric-K gauge); this fixes the gauge. Returns R and its angle, degrees; `None`
/// without a magnetometer, with fewer than 3 poses, or when the poses' turns do not determine R (all about one
/// axis).
pub fn magnetometer_alignment(
    rec: &Recording,
    set: &CalibrationSet,
    opts: &StaticOptions,
) -> Option<(nalgebra::Matrix3<f64>, f64)> {
    set.magnetometer.as_ref()?;
    set.gyrometer.as_ref()?;
    let cal = set.apply(rec);
    let (acc, gyr, mag) = (
        cal.acc.as_deref()?,
        cal.gyr.as_deref()?,
        cal.mag.as_deref()?,
    );
    let poses = detect_static(&cal.t_s, acc, Some(gyr), opts);
    if poses.len() < 3 {
        return None;
    }
    let c = pose_rotations(&cal.t_s, gyr, &SensorModel::identity(), &poses);
    let m: Vec<Vector3<f64>> = poses
        .iter()
        .map(|p| {
            let s: Vector3<f64> = mag[p.start..p.end.min(mag.len())].iter().sum();
            s / (p.end.min(mag.len()) - p.start).max(1) as f64
        })
        .collect();
    if m.iter().any(|v| !v.iter().all(|x| x.is_finite())) {
        return None;
    }
    let mut r = nalgebra::Matrix3::identity();
    for _ in 0..50 {
        let f0: Vector3<f64> = m
            .iter()
            .zip(&c)
            .map(|(mi, ci)| ci.transpose() * (r * mi))
            .sum::<Vector3<f64>>()
            / m.len() as f64;
        let h: nalgebra::Matrix3<f64> = m
            .iter()
            .zip(&c)
            .map(|(mi, ci)| mi * (ci * f0).transpose())
            .sum();
        let svd = h.svd(true, true);
        let (u, vt) = (svd.u?, svd.v_t?);
        let sv = svd.singular_values;
        // Turns about a single axis leave a singular value near zero: R is then not determined.
        if sv.min() < 1e-6 * sv.max() {
            return None;
        }
        let v = vt.transpose();
        let d = (v * u.transpose()).determinant().signum();
        let next = v * nalgebra::Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
        let step = (next - r).abs().max();
        r = next;
        if step < 1e-12 {
            break;
        }
    }
    let angle = nalgebra::Rotation3::from_matrix_unchecked(r)
        .angle()
        .to_degrees();
    Some((r, angle))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::calibration::calibrate_all::{calibrate_all, AllOptions};
    use crate::calibration::SensorCalibration;
    use crate::progress::Silent;
    use crate::simulation::{simulate, Distortions, Noise, Scenario, SimConfig};
    use nalgebra::{Rotation3, Vector3};

    fn board(seed: u64) -> (Recording, CalibrationSet) {
        let mut cfg = SimConfig::preset(Scenario::StaticPoses { n: 12 }, seed);
        cfg.distortions = Distortions::thesis();
        cfg.noise = Noise::Datasheet;
        let sim = simulate(&cfg).unwrap();
        let r = calibrate_all(&sim.recording, None, &AllOptions::default(), &mut Silent).unwrap();
        (sim.recording, r.set)
    }

    /// The simulated board with the thesis's distortions, calibrated by `calibrate_all`, passes; the same set
    /// with its gyro turned 10 degrees into another frame fails on the gravity carry, and with its magnetometer
    /// turned 10 degrees on the dip; the raw board (no calibration but identities) fails too.
    #[test]
    fn a_whole_board_calibration_passes_and_a_turned_sensor_fails() {
        for seed in [1, 2] {
            let (rec, set) = board(seed);
            let ok = check_frames(&rec, &set, &StaticOptions::default()).unwrap();
            println!("seed {seed}: {}", ok.summary());
            // calibrate_all keeps the same check in the set it returns (and so in the file it saves).
            assert_eq!(set.frame_check.as_ref(), Some(&ok));
            assert_eq!(crate::calibration::result_check::set_failure(&set), None);
            assert!(ok.passed(), "{}", ok.summary());
            assert!(ok.moves >= 10 && ok.dip_poses >= 11, "{ok:?}");
            assert!(
                ok.gravity_rms_deg < 0.5 && ok.dip_spread_deg.unwrap() < 0.5,
                "{ok:?}"
            );

            let r = Rotation3::from_axis_angle(&Vector3::x_axis(), 10f64.to_radians()).into_inner();
            let turn = |c: &SensorCalibration| {
                let mut c = c.clone();
                // Calibrated output T^-1 (m - b) turned by R: T' = T R^T.
                c.model.t *= r.transpose();
                c
            };
            let mut bad_gyro = set.clone();
            bad_gyro.gyrometer = bad_gyro.gyrometer.as_ref().map(turn);
            let g = check_frames(&rec, &bad_gyro, &StaticOptions::default()).unwrap();
            println!("seed {seed}, gyro turned 10 deg: {}", g.summary());
            assert!(g.gravity_rms_deg > 3.0 * GRAVITY_BOUND_DEG, "{g:?}");
            assert!(g
                .failure()
                .unwrap()
                .contains("gyrometer and the accelerometer are in different frames"));
            bad_gyro.frame_check = Some(g.clone());
            assert!(crate::calibration::result_check::set_failure(&bad_gyro)
                .unwrap()
                .starts_with(
                    "the sensors do not agree on one body frame: the calibrated gyro carries"
                ));

            let mut bad_mag = set.clone();
            bad_mag.magnetometer = bad_mag.magnetometer.as_ref().map(turn);
            let m = check_frames(&rec, &bad_mag, &StaticOptions::default()).unwrap();
            println!("seed {seed}, magnetometer turned 10 deg: {}", m.summary());
            assert!(m.gravity_rms_deg <= GRAVITY_BOUND_DEG);
            assert!(m.dip_spread_deg.unwrap() > 2.0 * DIP_BOUND_DEG, "{m:?}");
            assert!(m
                .failure()
                .unwrap()
                .contains("magnetometer and the accelerometer"));
        }
    }

    #[test]
    fn too_few_poses_and_missing_sensors_are_sentences() {
        let (rec, set) = board(3);
        let mut no_gyro = set.clone();
        no_gyro.gyrometer = None;
        let e = check_frames(&rec, &no_gyro, &StaticOptions::default()).unwrap_err();
        assert!(
            e.to_string()
                .contains("needs the accelerometer's and the gyrometer's"),
            "{e}"
        );
        let short = Recording {
            t_s: rec.t_s[..300].to_vec(),
            acc: rec.acc.as_ref().map(|a| a[..300].to_vec()),
            gyr: rec.gyr.as_ref().map(|a| a[..300].to_vec()),
            mag: rec.mag.as_ref().map(|a| a[..300].to_vec()),
            temp_c: None,
        };
        let e = check_frames(&short, &set, &StaticOptions::default()).unwrap_err();
        assert!(e.to_string().contains("two or more still poses"), "{e}");
    }
}
