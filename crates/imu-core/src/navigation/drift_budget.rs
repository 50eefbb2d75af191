//! Drift budget of unaided inertial position: how long until the position is a given distance off, from
//! a residual bias and the measured white noise of each sensor.
//!
//! Position error after t seconds of free integration (double integral of the acceleration error):
//! - residual accelerometer bias b (m/s^2): 1/2 b t^2;
//! - accelerometer white noise N_a (velocity random walk, m/s^2/sqrt(Hz)): N_a t^(3/2) / sqrt(3) (1 sigma);
//! - residual gyro bias b_g (rad/s): a tilt b_g t leaks g b_g t into the horizontal, so g b_g t^3 / 6;
//! - gyro white noise N_g (angle random walk, rad/s/sqrt(Hz)): g N_g t^(5/2) / sqrt(20) (1 sigma).
//!
//! The thesis's ch. 7 says 1 ug is a metre off after 1414 samples, about 6 s: the arithmetic mixed
//! samples and seconds. With 1/2 b t^2, 1 ug (9.80665e-6 m/s^2) takes sqrt(2 / b) = 452 s, and 1 mg 14.3 s.

use crate::navigation::strapdown::G_MPS2;
use crate::noise::allan::NoiseReport;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The error sources of the budget, SI units.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct DriftInputs {
    /// Residual accelerometer bias after calibration, m/s^2.
    pub acc_bias_mps2: f64,
    /// Accelerometer white-noise density, m/s^2/sqrt(Hz).
    pub acc_white_mps2_per_sqrt_hz: f64,
    /// Residual gyro bias, rad/s.
    pub gyr_bias_rad_s: f64,
    /// Gyro white-noise density, rad/s/sqrt(Hz).
    pub gyr_white_rad_s_per_sqrt_hz: f64,
}

impl DriftInputs {
    /// The MPU-9250's datasheet noise (300 ug/sqrt(Hz), 0.01 deg/s/sqrt(Hz)) with the given residual biases.
    pub fn datasheet(acc_bias_mps2: f64, gyr_bias_rad_s: f64) -> Self {
        DriftInputs {
            acc_bias_mps2,
            acc_white_mps2_per_sqrt_hz: 300e-6 * G_MPS2,
            gyr_bias_rad_s,
            gyr_white_rad_s_per_sqrt_hz: 0.01_f64.to_radians(),
        }
    }

    /// White noise from an Allan analysis (the mean of the axes' densities; absent figures count as zero),
    /// with the given residual biases.
    pub fn from_allan(report: &NoiseReport, acc_bias_mps2: f64, gyr_bias_rad_s: f64) -> Self {
        let mean = |s: Option<&crate::noise::allan::SensorNoise>| -> f64 {
            s.map(|s| {
                let v: Vec<f64> = s.axes.iter().filter_map(|a| a.white).collect();
                if v.is_empty() {
                    0.0
                } else {
                    v.iter().sum::<f64>() / v.len() as f64
                }
            })
            .unwrap_or(0.0)
        };
        DriftInputs {
            acc_bias_mps2,
            acc_white_mps2_per_sqrt_hz: mean(report.accelerometer.as_ref()),
            gyr_bias_rad_s,
            gyr_white_rad_s_per_sqrt_hz: mean(report.gyrometer.as_ref()),
        }
    }

    /// White noise measured on a still stretch too short for an Allan curve: the per-axis standard
    /// deviation divided by sqrt(rate) (white noise only), averaged over the axes.
    pub fn from_still(
        acc_mps2: &[Vector3<f64>],
        gyr_rad_s: &[Vector3<f64>],
        rate_hz: f64,
        acc_bias_mps2: f64,
        gyr_bias_rad_s: f64,
    ) -> Self {
        let density = |v: &[Vector3<f64>]| -> f64 {
            if v.len() < 2 || rate_hz.is_nan() || rate_hz <= 0.0 {
                return 0.0;
            }
            let n = v.len() as f64;
            let mean = v.iter().sum::<Vector3<f64>>() / n;
            let var = v
                .iter()
                .map(|x| (x - mean).component_mul(&(x - mean)))
                .sum::<Vector3<f64>>()
                / (n - 1.0);
            (var.x.sqrt() + var.y.sqrt() + var.z.sqrt()) / 3.0 / rate_hz.sqrt()
        };
        DriftInputs {
            acc_bias_mps2,
            acc_white_mps2_per_sqrt_hz: density(acc_mps2),
            gyr_bias_rad_s,
            gyr_white_rad_s_per_sqrt_hz: density(gyr_rad_s),
        }
    }
}

/// One term of the budget.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriftTerm {
    /// e.g. "accelerometer bias".
    pub name: String,
    /// Its value and unit, for display.
    pub value: f64,
    pub unit: String,
    /// Time until this term alone is `distance_m` off, s (infinite when the term is zero).
    pub time_s: f64,
}

/// The budget: each term's time to `distance_m` and the time for all terms together (root sum of squares).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DriftBudget {
    pub distance_m: f64,
    pub terms: Vec<DriftTerm>,
    /// s.
    pub combined_time_s: f64,
}

/// 1/2 b t^2, m.
pub fn bias_error_m(b_mps2: f64, t_s: f64) -> f64 {
    0.5 * b_mps2.abs() * t_s * t_s
}

/// N t^(3/2) / sqrt(3), m (1 sigma).
pub fn white_acc_error_m(n: f64, t_s: f64) -> f64 {
    n.abs() * t_s.powf(1.5) / 3f64.sqrt()
}

/// g b_g t^3 / 6, m.
pub fn gyro_bias_error_m(b_rad_s: f64, t_s: f64) -> f64 {
    G_MPS2 * b_rad_s.abs() * t_s.powi(3) / 6.0
}

/// g N_g t^(5/2) / sqrt(20), m (1 sigma).
pub fn gyro_white_error_m(n: f64, t_s: f64) -> f64 {
    G_MPS2 * n.abs() * t_s.powf(2.5) / 20f64.sqrt()
}

/// Time until 1/2 b t^2 = d: sqrt(2 d / b), s.
pub fn time_to_distance_bias(b_mps2: f64, d_m: f64) -> f64 {
    if b_mps2 == 0.0 {
        f64::INFINITY
    } else {
        (2.0 * d_m / b_mps2.abs()).sqrt()
    }
}

/// The combined error of all terms at `t_s`, m (root sum of squares).
pub fn combined_error_m(i: &DriftInputs, t_s: f64) -> f64 {
    let e = [
        bias_error_m(i.acc_bias_mps2, t_s),
        white_acc_error_m(i.acc_white_mps2_per_sqrt_hz, t_s),
        gyro_bias_error_m(i.gyr_bias_rad_s, t_s),
        gyro_white_error_m(i.gyr_white_rad_s_per_sqrt_hz, t_s),
    ];
    e.iter().map(|x| x * x).sum::<f64>().sqrt()
}

/// First time `err(t)` reaches `d` (err increasing from 0), by bisection on [0, 1e9] s.
fn time_to(d: f64, err: impl Fn(f64) -> f64) -> f64 {
    if err(1e9) < d {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0.0, 1e9);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if err(mid) < d {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The budget for being `distance_m` off.
pub fn drift_budget(i: &DriftInputs, distance_m: f64) -> DriftBudget {
    let d = distance_m;
    let terms = vec![
        DriftTerm {
            name: "accelerometer bias (1/2 b t^2)".into(),
            value: i.acc_bias_mps2,
            unit: "m/s^2".into(),
            time_s: time_to_distance_bias(i.acc_bias_mps2, d),
        },
        DriftTerm {
            name: "accelerometer white noise (N t^1.5 / sqrt 3)".into(),
            value: i.acc_white_mps2_per_sqrt_hz,
            unit: "m/s^2/sqrt(Hz)".into(),
            time_s: time_to(d, |t| white_acc_error_m(i.acc_white_mps2_per_sqrt_hz, t)),
        },
        DriftTerm {
            name: "gyro bias (g b t^3 / 6)".into(),
            value: i.gyr_bias_rad_s,
            unit: "rad/s".into(),
            time_s: time_to(d, |t| gyro_bias_error_m(i.gyr_bias_rad_s, t)),
        },
        DriftTerm {
            name: "gyro white noise (g N t^2.5 / sqrt 20)".into(),
            value: i.gyr_white_rad_s_per_sqrt_hz,
            unit: "rad/s/sqrt(Hz)".into(),
            time_s: time_to(d, |t| gyro_white_error_m(i.gyr_white_rad_s_per_sqrt_hz, t)),
        },
    ];
    DriftBudget {
        distance_m: d,
        terms,
        combined_time_s: time_to(d, |t| combined_error_m(i, t)),
    }
}

impl std::fmt::Display for DriftBudget {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{:.1} s until {} m off (",
            self.combined_time_s, self.distance_m
        )?;
        for (k, t) in self.terms.iter().enumerate() {
            if k > 0 {
                write!(f, "; ")?;
            }
            write!(
                f,
                "{} {:.3e} {}: {:.1} s",
                t.name, t.value, t.unit, t.time_s
            )?;
        }
        write!(f, ")")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The numbers: 1 ug is 1 m off after about 452 s, 1 mg after about 14 s (not 6 s, ch. 7).
    #[test]
    fn one_microgram_and_one_milligram() {
        let ug = 1e-6 * G_MPS2;
        let t = time_to_distance_bias(ug, 1.0);
        assert!((t - 451.6).abs() < 0.1, "{t}");
        let t = time_to_distance_bias(1e3 * ug, 1.0);
        assert!((t - 14.28).abs() < 0.01, "{t}");
        let b = drift_budget(&DriftInputs::datasheet(ug, 0.0), 1.0);
        assert!((b.terms[0].time_s - 451.6).abs() < 0.1);
        // Datasheet white noise alone: (sqrt(3) / N)^(2/3) = 21.6 s for N = 2.94e-3 m/s^2/sqrt(Hz).
        let n = 300e-6 * G_MPS2;
        let want = (3f64.sqrt() / n).powf(2.0 / 3.0);
        assert!(
            (b.terms[1].time_s - want).abs() < 1e-6 * want,
            "{}",
            b.terms[1].time_s
        );
        assert!(
            b.combined_time_s
                <= b.terms
                    .iter()
                    .map(|t| t.time_s)
                    .fold(f64::INFINITY, f64::min)
        );
        assert!(b.to_string().contains("until 1 m off"));
    }

    #[test]
    fn white_density_from_still_samples() {
        // Alternating +-s has standard deviation s (n large): density s / sqrt(rate).
        let s = 0.02;
        let acc: Vec<Vector3<f64>> = (0..10000)
            .map(|k| Vector3::repeat(if k % 2 == 0 { s } else { -s }))
            .collect();
        let i = DriftInputs::from_still(&acc, &acc, 100.0, 0.0, 0.0);
        assert!((i.acc_white_mps2_per_sqrt_hz - s / 10.0).abs() < 1e-5);
    }
}
