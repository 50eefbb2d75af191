//! Allan deviation of a static recording, and the noise figures read from it (issue 2, "Noise"): the
//! white-noise density (angle random walk for the gyrometer, velocity random walk for the accelerometer) from
//! the -1/2 slope at tau = 1 s, the bias instability from the curve's minimum / 0.664, the rate random walk
//! from the +1/2 slope at tau = 3 s, compared with the MPU-9250 datasheet (accelerometer 300 ug/sqrt(Hz),
//! gyrometer 0.01 deg/s/sqrt(Hz); the noise model of ch. 4 takes n as white).
//!
//! The overlapping estimator over log-spaced cluster sizes m (tau = m / rate): with theta the running sum
//! of the samples / rate, AVAR(tau) = sum_k (theta_{k+2m} - 2 theta_{k+m} + theta_k)^2 / (2 tau^2 (N + 1 - 2m)).
//! The white density N is in the sensor's unit per sqrt(Hz) (= unit x sqrt(s)): sigma(tau) = N / sqrt(tau).

use crate::io::recording::Recording;
use thiserror::Error;

/// MPU-9250 accelerometer noise density (datasheet), ug/sqrt(Hz).
pub const MPU9250_ACC_UG_PER_SQRT_HZ: f64 = 300.0;
/// MPU-9250 gyrometer noise density (datasheet), deg/s/sqrt(Hz).
pub const MPU9250_GYR_DPS_PER_SQRT_HZ: f64 = 0.01;
/// sqrt(2 ln 2 / pi): the flicker-floor factor, sigma_min = 0.664 B.
pub const BIAS_INSTABILITY_FACTOR: f64 = 0.664_282_4;
/// Fewest samples an Allan analysis accepts.
pub const MIN_SAMPLES: usize = 100;

const G0: f64 = 9.80665;

/// Why the Allan deviation cannot be computed.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum AllanError {
    #[error("{samples} samples are too few for an Allan deviation: record at least {needed} still samples (a few minutes is better)")]
    TooShort { samples: usize, needed: usize },
    #[error("the sample rate {0} Hz is not a positive number: the recording needs increasing time stamps")]
    BadRate(f64),
    #[error("sample {0} is not a finite number: repair the recording first")]
    NotFinite(usize),
    #[error("the recording has neither accelerometer nor gyrometer data: record a still board with its sensors on")]
    NoSensor,
}

/// One point of the Allan deviation curve.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AllanPoint {
    /// Cluster time, s.
    pub tau_s: f64,
    /// Allan deviation, in the signal's unit.
    pub adev: f64,
    /// Number of (overlapping) differences averaged.
    pub terms: usize,
}

/// The overlapping Allan deviation of `y` sampled at `rate_hz`, at about `per_decade` log-spaced cluster sizes
/// from one sample to a third of the record.
pub fn allan_deviation(
    y: &[f64],
    rate_hz: f64,
    per_decade: usize,
) -> Result<Vec<AllanPoint>, AllanError> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(AllanError::BadRate(rate_hz));
    }
    if y.len() < MIN_SAMPLES {
        return Err(AllanError::TooShort {
            samples: y.len(),
            needed: MIN_SAMPLES,
        });
    }
    if let Some(i) = y.iter().position(|v| !v.is_finite()) {
        return Err(AllanError::NotFinite(i));
    }
    let n = y.len();
    let dt = 1.0 / rate_hz;
    // Running sum about the mean, to keep the differences well conditioned.
    let mean = y.iter().sum::<f64>() / n as f64;
    let mut theta = Vec::with_capacity(n + 1);
    theta.push(0.0);
    let mut acc = 0.0;
    for v in y {
        acc += (v - mean) * dt;
        theta.push(acc);
    }
    let max_m = (n / 3).max(1);
    let per_decade = per_decade.max(1) as f64;
    let mut ms: Vec<usize> = Vec::new();
    let mut k = 0.0f64;
    loop {
        let m = 10f64.powf(k / per_decade).round() as usize;
        if m > max_m {
            break;
        }
        if ms.last() != Some(&m) {
            ms.push(m);
        }
        k += 1.0;
    }
    let mut out = Vec::with_capacity(ms.len());
    for m in ms {
        let tau = m as f64 * dt;
        let terms = n + 1 - 2 * m;
        let mut sum = 0.0;
        for j in 0..terms {
            let d = theta[j + 2 * m] - 2.0 * theta[j + m] + theta[j];
            sum += d * d;
        }
        let avar = sum / (2.0 * tau * tau * terms as f64);
        out.push(AllanPoint {
            tau_s: tau,
            adev: avar.sqrt(),
            terms,
        });
    }
    Ok(out)
}

/// The noise figures of one signal, read from its Allan curve.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseFigures {
    pub curve: Vec<AllanPoint>,
    /// White-noise density N (unit/sqrt(Hz)): the -1/2-slope line at tau = 1 s. `None` if no part of the
    /// curve has that slope.
    pub white: Option<f64>,
    /// Bias instability B = min(adev) / 0.664, in the unit.
    pub bias_instability: Option<f64>,
    /// tau of the minimum, s.
    pub bias_tau_s: Option<f64>,
    /// True when the minimum is the last point: the record is too short to reach the floor, so B is an upper bound.
    pub bias_is_upper_bound: bool,
    /// Rate random walk K (unit x sqrt(Hz)): the +1/2-slope line at tau = 3 s, when the curve rises.
    pub rate_random_walk: Option<f64>,
}

/// Local log-log slopes of the curve at each point (central where possible).
fn slopes(c: &[AllanPoint]) -> Vec<f64> {
    let l = |p: &AllanPoint| (p.tau_s.ln(), p.adev.max(f64::MIN_POSITIVE).ln());
    (0..c.len())
        .map(|i| {
            let a = i.saturating_sub(1);
            let b = (i + 1).min(c.len() - 1);
            if a == b {
                return 0.0;
            }
            let (x0, y0) = l(&c[a]);
            let (x1, y1) = l(&c[b]);
            (y1 - y0) / (x1 - x0)
        })
        .collect()
}

/// Fits the line of `slope` through the points whose local slope is within 0.2 of it (weighted by the number
/// of differences, i.e. the precision of each point) and returns its value at `tau_ref`; `None` with fewer
/// than `min_points` such points (one noisy upturn at the longest tau is not a random walk).
fn line_at(
    c: &[AllanPoint],
    s: &[f64],
    slope: f64,
    tau_ref: f64,
    range: std::ops::Range<usize>,
    min_points: usize,
) -> Option<f64> {
    let mut wsum = 0.0;
    let mut acc = 0.0;
    let mut used = 0;
    for i in range {
        if (s[i] - slope).abs() <= 0.2 && c[i].adev > 0.0 {
            let w = (c[i].terms as f64).sqrt();
            acc += w * (c[i].adev.ln() - slope * (c[i].tau_s / tau_ref).ln());
            wsum += w;
            used += 1;
        }
    }
    (wsum > 0.0 && used >= min_points).then(|| (acc / wsum).exp())
}

/// The noise figures of one signal.
pub fn noise_figures(y: &[f64], rate_hz: f64) -> Result<NoiseFigures, AllanError> {
    let curve = allan_deviation(y, rate_hz, 10)?;
    let s = slopes(&curve);
    let (imin, pmin) = curve
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.adev.total_cmp(&b.1.adev))
        .map(|(i, p)| (i, *p))
        .ok_or(AllanError::TooShort {
            samples: y.len(),
            needed: MIN_SAMPLES,
        })?;
    let white = line_at(&curve, &s, -0.5, 1.0, 0..imin.max(1), 1);
    let rate_random_walk = line_at(&curve, &s, 0.5, 3.0, imin..curve.len(), 3);
    let bias_is_upper_bound = imin + 1 == curve.len();
    Ok(NoiseFigures {
        white,
        bias_instability: (pmin.adev > 0.0).then_some(pmin.adev / BIAS_INSTABILITY_FACTOR),
        bias_tau_s: Some(pmin.tau_s),
        bias_is_upper_bound,
        rate_random_walk,
        curve,
    })
}

/// The noise of one sensor, axis by axis, in SI and in datasheet units.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorNoise {
    /// "accelerometer" or "gyrometer".
    pub sensor: &'static str,
    /// Per axis x, y, z, in SI (m/s^2 or rad/s based).
    pub axes: [NoiseFigures; 3],
    /// White density per axis in datasheet units: ug/sqrt(Hz) or deg/s/sqrt(Hz).
    pub white_datasheet_units: [Option<f64>; 3],
    /// The datasheet's figure in the same unit.
    pub datasheet: f64,
    /// "ug/sqrt(Hz)" or "deg/s/sqrt(Hz)".
    pub unit: &'static str,
}

/// Allan analysis of a still recording: accelerometer (VRW) and gyrometer (ARW) per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct NoiseReport {
    pub rate_hz: f64,
    pub duration_s: f64,
    pub accelerometer: Option<SensorNoise>,
    pub gyrometer: Option<SensorNoise>,
}

fn sensor_noise(
    col: &[nalgebra::Vector3<f64>],
    rate: f64,
    sensor: &'static str,
    to_datasheet: f64,
    datasheet: f64,
    unit: &'static str,
) -> Result<SensorNoise, AllanError> {
    let axis = |k: usize| -> Result<NoiseFigures, AllanError> {
        let y: Vec<f64> = col.iter().map(|v| v[k]).collect();
        noise_figures(&y, rate)
    };
    let axes = [axis(0)?, axis(1)?, axis(2)?];
    let white_datasheet_units = [0, 1, 2].map(|k| axes[k].white.map(|w| w * to_datasheet));
    Ok(SensorNoise {
        sensor,
        axes,
        white_datasheet_units,
        datasheet,
        unit,
    })
}

/// Analyses a still recording (rate from the median sample interval).
pub fn analyze(rec: &Recording) -> Result<NoiseReport, AllanError> {
    if rec.acc.is_none() && rec.gyr.is_none() {
        return Err(AllanError::NoSensor);
    }
    if rec.len() < MIN_SAMPLES {
        return Err(AllanError::TooShort {
            samples: rec.len(),
            needed: MIN_SAMPLES,
        });
    }
    let rate = rec.sample_rate_hz().unwrap_or(0.0);
    if !(rate.is_finite() && rate > 0.0) {
        return Err(AllanError::BadRate(rate));
    }
    let accelerometer = match &rec.acc {
        Some(a) => Some(sensor_noise(
            a,
            rate,
            "accelerometer",
            1.0 / (G0 * 1e-6),
            MPU9250_ACC_UG_PER_SQRT_HZ,
            "ug/sqrt(Hz)",
        )?),
        None => None,
    };
    let gyrometer = match &rec.gyr {
        Some(g) => Some(sensor_noise(
            g,
            rate,
            "gyrometer",
            180.0 / std::f64::consts::PI,
            MPU9250_GYR_DPS_PER_SQRT_HZ,
            "deg/s/sqrt(Hz)",
        )?),
        None => None,
    };
    Ok(NoiseReport {
        rate_hz: rate,
        duration_s: rec.t_s.last().copied().unwrap_or(0.0) - rec.t_s[0],
        accelerometer,
        gyrometer,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{rngs::StdRng, SeedableRng};
    use rand_distr::{Distribution, Normal};

    fn white(n: usize, sigma: f64, seed: u64) -> Vec<f64> {
        let mut rng = StdRng::seed_from_u64(seed);
        let d = Normal::new(0.0, sigma).unwrap();
        (0..n).map(|_| d.sample(&mut rng)).collect()
    }

    #[test]
    fn white_noise_density_is_recovered() {
        // Gyro at the datasheet density 0.01 deg/s/sqrt(Hz), 200 Hz, 10 minutes.
        let rate: f64 = 200.0;
        let density = 0.01f64.to_radians();
        let y: Vec<f64> = white(120_000, density * rate.sqrt(), 1)
            .iter()
            .map(|v| v + 0.02)
            .collect();
        let f = noise_figures(&y, rate).unwrap();
        let n = f.white.unwrap();
        assert!((n / density - 1.0).abs() < 0.03, "N = {n}, truth {density}");
        // At tau = 1 s the curve itself sits at N.
        let p = f
            .curve
            .iter()
            .find(|p| (p.tau_s - 1.0).abs() < 1e-9)
            .unwrap();
        assert!(
            (p.adev / density - 1.0).abs() < 0.05,
            "{}",
            p.adev / density
        );
        // Pure white noise has no floor: the minimum is at the longest tau.
        assert!(f.bias_is_upper_bound);
        assert!(f.rate_random_walk.is_none());
    }

    #[test]
    fn random_walk_gives_plus_half_slope() {
        // Rate random walk K = 1e-3 unit*sqrt(Hz) plus white noise N = 1e-3 unit/sqrt(Hz): curves cross at
        // tau = sqrt(3) N / K, about 1.7 s.
        let rate: f64 = 100.0;
        let (k, n_white) = (1e-3, 1e-3);
        let steps = white(200_000, k / rate.sqrt(), 2);
        let noise = white(200_000, n_white * rate.sqrt(), 3);
        let mut walk = 0.0;
        let y: Vec<f64> = steps
            .iter()
            .zip(&noise)
            .map(|(s, w)| {
                walk += s;
                walk + w
            })
            .collect();
        let f = noise_figures(&y, rate).unwrap();
        let kk = f.rate_random_walk.unwrap();
        assert!((kk / k - 1.0).abs() < 0.2, "K = {kk}, truth {k}");
        let nn = f.white.unwrap();
        assert!((nn / n_white - 1.0).abs() < 0.1, "N = {nn}");
        assert!(!f.bias_is_upper_bound);
        let tau = f.bias_tau_s.unwrap();
        assert!((0.5..6.0).contains(&tau), "minimum at {tau} s");
    }

    #[test]
    fn recording_report_in_datasheet_units() {
        let rate = 100.0;
        let n = 30_000;
        let acc_density = 300e-6 * G0; // m/s^2/sqrt(Hz)
        let gyr_density = 0.01f64.to_radians();
        let (ax, ay, az) = (
            white(n, acc_density * 10.0, 4),
            white(n, acc_density * 10.0, 5),
            white(n, acc_density * 10.0, 6),
        );
        let (gx, gy, gz) = (
            white(n, gyr_density * 10.0, 7),
            white(n, gyr_density * 10.0, 8),
            white(n, gyr_density * 10.0, 9),
        );
        let mut rec = Recording::with_columns(true, true, false, false);
        for i in 0..n {
            rec.push(crate::Sample {
                t_s: i as f64 / rate,
                acc: Some(nalgebra::Vector3::new(ax[i], ay[i], 9.81 + az[i])),
                gyr: Some(nalgebra::Vector3::new(gx[i], gy[i], gz[i])),
                mag: None,
                temp_c: None,
            })
            .unwrap();
        }
        let r = analyze(&rec).unwrap();
        assert!((r.rate_hz - 100.0).abs() < 1e-6);
        let a = r.accelerometer.unwrap();
        for w in a.white_datasheet_units {
            assert!((w.unwrap() / 300.0 - 1.0).abs() < 0.06, "{w:?} ug/sqrt(Hz)");
        }
        let g = r.gyrometer.unwrap();
        for w in g.white_datasheet_units {
            assert!(
                (w.unwrap() / 0.01 - 1.0).abs() < 0.06,
                "{w:?} deg/s/sqrt(Hz)"
            );
        }
        assert_eq!(g.datasheet, 0.01);
    }

    #[test]
    fn degenerate_inputs() {
        assert!(matches!(
            allan_deviation(&[1.0; 10], 100.0, 10),
            Err(AllanError::TooShort { .. })
        ));
        assert_eq!(
            allan_deviation(&[1.0; 200], 0.0, 10),
            Err(AllanError::BadRate(0.0))
        );
        let mut y = vec![0.0; 200];
        y[17] = f64::NAN;
        assert_eq!(
            allan_deviation(&y, 10.0, 10),
            Err(AllanError::NotFinite(17))
        );
        // Constant data: zero deviation, no figures, no NaN.
        let f = noise_figures(&[2.5; 500], 50.0).unwrap();
        assert!(f.curve.iter().all(|p| p.adev == 0.0));
        assert!(f.white.is_none() && f.bias_instability.is_none());
        assert_eq!(analyze(&Recording::default()), Err(AllanError::NoSensor));
    }
}
