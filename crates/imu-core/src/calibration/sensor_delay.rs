//! Inter-sensor delay (thesis 6.6 and ch. 7: "the gyrometer changes faster than the magnetometer"): the time by
//! which the magnetometer's (or the accelerometer's) samples lag the gyrometer's, estimated from the motion itself.
//!
//! A world-fixed vector v seen from the rotating body (the calibrated field; gravity while the board only turns)
//! obeys dv/dt = -w x v = v x w (Eq. 3.20 differentiated). When v lags by L, v_meas(t) = v(t - L), so
//! dv_meas/dt(t) = v_meas(t) x w(t - L). With the derivative over a symmetric baseline of h samples each side,
//! Dv_k = (v_k+h - v_k-h) / (t_k+h - t_k-h), which is the mean of dv/dt over (t_k-h, t_k+h), and w_k the mean of
//! the gyro over the same span (the trapezoid over samples k-h..k+h: the mean of the rate's linear interpolant over
//! exactly that span), the lag is the L whose shifted gyro explains most of Dv in the least-squares model
//!
//! Dv_k = v_k x (M w(t_k - L) + c),   M (3x3) and c (3) free at every L,
//!
//! i.e. the L that maximises the explained power b(L)^T A(L)^-1 b(L) of that linear fit (normal equations A, b).
//! M and c absorb what is left of the gyro's calibration error (scale, cross-axis, bias) and a rotation between
//! the frames of the two sensors, which would otherwise pull the peak (a plain mismatch |Dv - v x w_L|^2 slides
//! by a gyro scale error times the slope of sum |v x w_L|^2; a bare correlation follows the trend of |w|).
//! The noise of Dv_k (samples k +- h) is independent of the noise of v_k and of w; the baseline divides the
//! derivative's noise by h (the magnetometer's noise dominates), and the span-averaged gyro hardly changes its
//! noise power when interpolated at a sub-sample fraction. Both averages are symmetric about t_k (zero phase).
//! The explained power is evaluated at whole-sample shifts over +-`max_lag_s`, then on a fine grid (a tenth of a
//! sample, no finer than 0.5 ms) with cubic (Catmull-Rom) interpolation of w, and a parabola through the best
//! fine points gives the peak.
//! The uncertainty is a block bootstrap: the recording cut into segments, the segments' normal equations
//! resampled with replacement, the spread of the resampled peaks.
//!
//! Time convention (`GyroStamp`): by default every sample stands at its own time stamp, the gyro's rate as much as
//! the magnetometer's field (a MEMS gyro reports the rate it sees when sampled; x-io's and PyShoe's files, and
//! trajectories sampled at t_k, are of this kind). The thesis's simulation (Eq. 6.1, `simulation::angle_signal`)
//! instead makes gyro sample k the mean rate over (t_k-1, t_k], which stands at t_k - dt/2: read with the default,
//! such a recording's streams look dt/2 less late than they are, so its callers say `GyroStamp::IntervalMean`.
//! An earlier version assumed the interval mean for every recording and so read every real recording's lag half a
//! sample too late (2.5 ms at 200 Hz, 5 ms at 100 Hz, whatever the data).
//!
//! Not in the thesis (it names the delay but does not estimate it), nor in imu_tk, imucal or MotionCal.

use crate::calibration::CalibrationError;
/// What a gyro sample stands for: a property of the recording's source (`io::gyro_stamp`).
pub use crate::io::gyro_stamp::GyroStamp;
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// Settings of the delay estimate.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayOptions {
    /// Largest lag searched, either sign, s.
    pub max_lag_s: f64,
    /// Contiguous segments of the bootstrap.
    pub segments: usize,
    /// Bootstrap resamples.
    pub resamples: usize,
    /// Seed of the bootstrap (deterministic for a given seed).
    pub seed: u64,
    /// Half the baseline of the derivative (and of the gyro's average), s: h = this / dt samples (at least 1).
    pub half_span_s: f64,
    /// Least share of the stream's change the turning must explain, 0..1 (over the turning samples; the
    /// sensor's noise counts in the change, so a noisy magnetometer on slow turns explains less).
    pub min_explained: f64,
    /// Samples whose span-averaged gyro turns slower than this are left out, rad/s.
    pub min_rate_rad_s: f64,
    /// Which instant a gyro sample stands for.
    pub gyro_stamp: GyroStamp,
}

impl Default for DelayOptions {
    fn default() -> Self {
        DelayOptions {
            max_lag_s: 0.1,
            segments: 12,
            resamples: 200,
            seed: 1,
            half_span_s: 0.02,
            min_explained: 0.3,
            min_rate_rad_s: 0.1,
            gyro_stamp: GyroStamp::Instant,
        }
    }
}

/// The estimated lag of a stream behind the gyrometer.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DelayEstimate {
    /// Lag, s: positive when the stream's sample at t holds the value of t - lag_s (it is late).
    pub lag_s: f64,
    /// One standard deviation of the lag (block bootstrap), s.
    pub std_s: f64,
    /// Samples that entered the fit.
    pub samples: usize,
    /// Share of the stream's change (power of Dv) that the turning explains at the lag, 0..1: near 1 for a
    /// vector that only turns; low when the accelerometer also feels the board's own acceleration.
    pub explained: f64,
}

/// Catmull-Rom value of the gyro at fractional sample position `p` (sample j stands at position j).
fn gyro_at(w: &[Vector3<f64>], p: f64) -> Option<Vector3<f64>> {
    let j = p.floor();
    if j < 1.0 || j + 2.0 >= w.len() as f64 {
        return None;
    }
    let j = j as usize;
    let u = p - j as f64;
    let (p0, p1, p2, p3) = (w[j - 1], w[j], w[j + 1], w[j + 2]);
    let u2 = u * u;
    let u3 = u2 * u;
    Some(
        (p1 * 2.0
            + (p2 - p0) * u
            + (p0 * 2.0 - p1 * 5.0 + p2 * 4.0 - p3) * u2
            + (p1 * 3.0 - p0 - p2 * 3.0 + p3) * u3)
            * 0.5,
    )
}

/// Normal equations of the 12-parameter fit Dv = v x (M w + c): A (12x12) and b (12).
#[derive(Clone, Copy)]
struct Normal {
    a: SMatrix<f64, 12, 12>,
    b: SVector<f64, 12>,
}

impl Normal {
    fn zero() -> Self {
        Normal {
            a: SMatrix::zeros(),
            b: SVector::zeros(),
        }
    }

    fn add(&mut self, o: &Normal) {
        self.a += o.a;
        self.b += o.b;
    }

    /// One sample: X = [v]x [w1 I, w2 I, w3 I, I], so X^T X = [w;1][w;1]^T (x) S with S = |v|^2 I - v v^T,
    /// and X^T Dv = [w;1] (x) (Dv x v).
    fn push(&mut self, d: &Vector3<f64>, v: &Vector3<f64>, w: &Vector3<f64>) {
        let s = Matrix3::identity() * v.norm_squared() - v * v.transpose();
        let r = d.cross(v);
        let e = [w.x, w.y, w.z, 1.0];
        for i in 0..4 {
            for j in i..4 {
                let f = e[i] * e[j];
                for p in 0..3 {
                    for q in 0..3 {
                        self.a[(3 * i + p, 3 * j + q)] += f * s[(p, q)];
                    }
                }
            }
            for p in 0..3 {
                self.b[3 * i + p] += e[i] * r[p];
            }
        }
    }

    /// Explained power b^T A^-1 b (A completed from its upper blocks, a tiny ridge against a singular A).
    fn explained(&self) -> f64 {
        let mut a = self.a;
        for i in 0..12 {
            for j in 0..i {
                a[(i, j)] = a[(j, i)];
            }
        }
        let ridge = 1e-12 * (0..12).map(|i| a[(i, i)]).sum::<f64>() / 12.0;
        for i in 0..12 {
            a[(i, i)] += ridge;
        }
        match a.cholesky() {
            Some(c) => self.b.dot(&c.solve(&self.b)),
            None => 0.0,
        }
    }
}

/// Per-segment normal equations at lag `lag_samples` (in samples). `stamp`: how many samples before its own
/// time stamp a (span-averaged) gyro sample stands, so the gyro of instant t_k - L sits at position
/// k - L + stamp.
fn normals(
    w: &[Vector3<f64>],
    dv: &[(usize, Vector3<f64>, Vector3<f64>)],
    seg_of: &[usize],
    lag_samples: f64,
    stamp: f64,
    out: &mut [Normal],
) {
    out.iter_mut().for_each(|x| *x = Normal::zero());
    let segments = out.len();
    for (&(k, d, vk), &s) in dv.iter().zip(seg_of) {
        if let Some(wk) = gyro_at(w, k as f64 - lag_samples + stamp) {
            out[s.min(segments - 1)].push(&d, &vk, &wk);
        }
    }
}

fn total(parts: &[Normal]) -> Normal {
    let mut t = Normal::zero();
    for p in parts {
        t.add(p);
    }
    t
}

/// The gyro's mean over (t_k-h, t_k+h): the trapezoid over samples k-h..k+h (the ends weighted 1/2), which is
/// the mean of the rate's linear interpolant over exactly the span of Dv_k, symmetric about sample k. The ends
/// (fewer than h samples around) are kept raw.
fn span_mean(w: &[Vector3<f64>], h: usize) -> Vec<Vector3<f64>> {
    let n = w.len();
    let mut out = w.to_vec();
    if n < 2 * h + 1 {
        return out;
    }
    // acc = sum of w[k-h ..= k+h].
    let mut acc: Vector3<f64> = w[..=2 * h].iter().sum();
    for k in h..n - h {
        out[k] = (acc - (w[k - h] + w[k + h]) * 0.5) / (2 * h) as f64;
        if k + h + 1 < n {
            acc += w[k + h + 1] - w[k - h];
        }
    }
    out
}

/// Vertex of the parabola through (x-h, a), (x, b), (x+h, c); `x` when the three do not curve down.
fn vertex(x: f64, h: f64, a: f64, b: f64, c: f64) -> f64 {
    let den = a - 2.0 * b + c;
    if den < 0.0 {
        x + 0.5 * h * (a - c) / den
    } else {
        x
    }
}

/// Best fine-grid lag of a summed curve (refined by a parabola), in samples.
fn peak(grid: &[f64], curve: &[f64]) -> f64 {
    let mut best = 0;
    for i in 1..curve.len() {
        if curve[i] > curve[best] {
            best = i;
        }
    }
    if best == 0 || best + 1 == curve.len() {
        return grid[best];
    }
    let h = grid[1] - grid[0];
    vertex(grid[best], h, curve[best - 1], curve[best], curve[best + 1])
}

/// Estimates the lag of `v` (a calibrated world-fixed vector in the body frame, any unit) behind the calibrated
/// gyro `w` (rad/s), both sampled at `t_s`. Samples across time gaps (more than 3 typical steps) are left out.
pub fn estimate_lag(
    t_s: &[f64],
    w: &[Vector3<f64>],
    v: &[Vector3<f64>],
    opts: &DelayOptions,
) -> Result<DelayEstimate, CalibrationError> {
    let n = t_s.len();
    if w.len() != n || v.len() != n || n < 50 {
        return Err(CalibrationError::Degenerate(
            "the delay estimate needs 50 or more samples of both streams: record for longer".into(),
        ));
    }
    if !(opts.max_lag_s.is_finite() && opts.max_lag_s > 0.0) || opts.segments < 2 {
        return Err(CalibrationError::Degenerate(
            "the delay search needs a positive largest lag and two or more segments".into(),
        ));
    }
    let dt = (t_s[n - 1] - t_s[0]) / (n - 1) as f64;
    if !(dt.is_finite() && dt > 0.0) {
        return Err(CalibrationError::Degenerate(
            "the sample times do not increase: repair the recording's time column".into(),
        ));
    }
    let h = ((opts.half_span_s / dt).round() as usize).max(1);
    let max_k = (opts.max_lag_s / dt).ceil() as usize + 2 * h + 2;
    let ws = span_mean(w, h);
    // (k, Dv_k, v_k) for samples whose baseline has no gap and whose shifted gyro exists.
    let dv: Vec<(usize, Vector3<f64>, Vector3<f64>)> = (max_k + 2..n.saturating_sub(max_k + 3))
        .filter(|&k| {
            let span = t_s[k + h] - t_s[k - h];
            span > 0.0 && span < (2 * h + 1) as f64 * dt
        })
        .map(|k| (k, (v[k + h] - v[k - h]) / (t_s[k + h] - t_s[k - h]), v[k]))
        .filter(|(_, d, b)| d.iter().chain(b.iter()).all(|x| x.is_finite()))
        // Only where the board turns: still samples carry nothing but noise.
        .filter(|&(k, _, _)| ws[k].norm() >= opts.min_rate_rad_s)
        .collect();
    if dv.len() < 50 {
        return Err(CalibrationError::Degenerate(
            "too few evenly spaced samples for the delay estimate: record for longer without gaps"
                .into(),
        ));
    }
    let stamp = opts.gyro_stamp.offset_samples();
    let segments = opts.segments;
    let seg_of: Vec<usize> = (0..dv.len()).map(|i| i * segments / dv.len()).collect();
    let mut buf = vec![Normal::zero(); segments];
    // Whole-sample shifts.
    let max_s = opts.max_lag_s / dt;
    let reach = max_s.floor() as i64;
    let mut best = (f64::NEG_INFINITY, 0.0);
    for s in -reach..=reach {
        normals(&ws, &dv, &seg_of, s as f64, stamp, &mut buf);
        let q = total(&buf).explained();
        if q > best.0 {
            best = (q, s as f64);
        }
    }
    // A board that did not turn has nothing to align, and a vector that is not world-fixed (the accelerometer
    // while the board is carried about) does not follow the gyro: the best shift must explain most of Dv's power.
    let power: f64 = dv.iter().map(|(_, d, _)| d.norm_squared()).sum();
    if !(power > 0.0 && best.0 >= opts.min_explained * power) {
        return Err(CalibrationError::Degenerate(format!(
            "the turning explains {:.0} % of the stream's change (at least {:.0} % needed), so no delay can be seen: turn the board in place, without moving it about",
            if power > 0.0 { 100.0 * best.0.max(0.0) / power } else { 0.0 },
            100.0 * opts.min_explained
        )));
    }
    if best.1.abs() >= (reach - 1) as f64 {
        return Err(CalibrationError::Degenerate(format!(
            "the best delay lies at the edge of the +-{:.0} ms searched: the streams may not belong together",
            opts.max_lag_s * 1e3
        )));
    }
    // Fine grid over +-2 samples around the best whole shift, per segment, in steps of a tenth of a sample but
    // no finer than 0.5 ms (the explained power is smooth on the motion's time scale, not the rate's: finer steps
    // at 1000 Hz would only cost time).
    let steps = ((4.0 * dt / (0.1 * dt).max(5e-4)).ceil() as usize).max(4);
    let grid: Vec<f64> = (0..=steps)
        .map(|i| best.1 - 2.0 + 4.0 * i as f64 / steps as f64)
        .collect();
    let per_grid: Vec<Vec<Normal>> = grid
        .iter()
        .map(|&s| {
            normals(&ws, &dv, &seg_of, s, stamp, &mut buf);
            buf.clone()
        })
        .collect();
    let curve = |pick: &[usize]| -> Vec<f64> {
        per_grid
            .iter()
            .map(|parts| {
                let mut t = Normal::zero();
                for &b in pick {
                    t.add(&parts[b]);
                }
                t.explained()
            })
            .collect()
    };
    let all: Vec<usize> = (0..segments).collect();
    let full = curve(&all);
    let lag = peak(&grid, &full);
    let explained = full.iter().cloned().fold(0.0, f64::max) / power;
    let mut rng = StdRng::seed_from_u64(opts.seed);
    let boots: Vec<f64> = (0..opts.resamples)
        .map(|_| {
            let pick: Vec<usize> = (0..segments)
                .map(|_| rng.random_range(0..segments))
                .collect();
            peak(&grid, &curve(&pick))
        })
        .collect();
    let mean = boots.iter().sum::<f64>() / boots.len().max(1) as f64;
    let var =
        boots.iter().map(|b| (b - mean).powi(2)).sum::<f64>() / (boots.len().max(2) - 1) as f64;
    Ok(DelayEstimate {
        lag_s: lag * dt,
        std_s: var.sqrt() * dt,
        samples: dv.len(),
        explained,
    })
}

/// The stream as it would read without its lag: the value at t_k + lag_s, linearly interpolated in time
/// (held at the first or last sample beyond the ends).
pub fn remove_lag(t_s: &[f64], v: &[Vector3<f64>], lag_s: f64) -> Vec<Vector3<f64>> {
    let n = t_s.len().min(v.len());
    if n == 0 || lag_s == 0.0 || !lag_s.is_finite() {
        return v.to_vec();
    }
    let mut j = 0usize;
    let mut out = Vec::with_capacity(v.len());
    for k in 0..n {
        let t = t_s[k] + lag_s;
        if t <= t_s[0] {
            out.push(v[0]);
            continue;
        }
        if t >= t_s[n - 1] {
            out.push(v[n - 1]);
            continue;
        }
        // t_s increases with k, so the bracket only moves forward.
        while j + 1 < n && t_s[j + 1] < t {
            j += 1;
        }
        while j > 0 && t_s[j] > t {
            j -= 1;
        }
        let span = t_s[j + 1] - t_s[j];
        let u = if span > 0.0 { (t - t_s[j]) / span } else { 0.0 };
        out.push(v[j] * (1.0 - u) + v[j + 1] * u);
    }
    out.extend_from_slice(&v[n..]);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::UnitQuaternion;

    /// A body turning about a wandering axis (up to 2 rad/s); v = the world field seen from the body, sampled
    /// `lag_s` late. The attitude is integrated on a grid 20 times finer than the samples (midpoint rule), so it
    /// can be read at any instant; the gyro is the rate at t_k (`Instant`) or the mean rate over (t_k-1, t_k]
    /// (`IntervalMean`, integrated on the same fine grid).
    fn turning(
        lag_s: f64,
        rate_hz: f64,
        n: usize,
        stamp: GyroStamp,
    ) -> (Vec<f64>, Vec<Vector3<f64>>, Vec<Vector3<f64>>) {
        let field = Vector3::new(0.0, 13.5, -50.3);
        let rate = |t: f64| {
            Vector3::new(
                2.0 * (1.3 * t).sin(),
                1.5 * (0.7 * t + 1.0).cos(),
                1.8 * (0.45 * t).sin(),
            )
        };
        let dt = 1.0 / rate_hz;
        let sub = 20;
        let h = dt / sub as f64;
        let mut q = UnitQuaternion::identity();
        let mut qs = vec![q];
        // From t = 0 to past the last sample (the first stands at 0.2 s).
        let steps = ((0.2 + (n + 20) as f64 * dt) / h).ceil() as usize;
        for i in 0..steps {
            q *= UnitQuaternion::from_scaled_axis(rate((i as f64 + 0.5) * h) * h);
            qs.push(q);
        }
        let at = |t: f64| -> Vector3<f64> {
            let x = (t / h).clamp(0.0, (qs.len() - 2) as f64);
            let i = x.floor() as usize;
            qs[i].slerp(&qs[i + 1], x - i as f64).inverse() * field
        };
        let t_s: Vec<f64> = (0..n).map(|k| 0.2 + k as f64 * dt).collect();
        let w = t_s
            .iter()
            .map(|&t| match stamp {
                GyroStamp::Instant => rate(t),
                GyroStamp::IntervalMean => {
                    (0..sub)
                        .map(|i| rate(t - dt + (i as f64 + 0.5) * h))
                        .sum::<Vector3<f64>>()
                        / sub as f64
                }
            })
            .collect();
        let v = t_s.iter().map(|&t| at(t - lag_s)).collect();
        (t_s, w, v)
    }

    /// Rates and attitudes both sampled at t_k: no lag reads 0 within 0.3 ms and 15 ms reads 15 within 0.3 ms,
    /// at 100, 200 and 1000 Hz (the half-sample bias of the interval-mean reading was 5, 2.5 and 0.5 ms), and
    /// sub-sample lags of either sign likewise.
    #[test]
    fn zero_and_known_lags_at_100_200_and_1000_hz() {
        for rate_hz in [100.0, 200.0, 1000.0] {
            let n = (20.0 * rate_hz) as usize;
            for lag in [0.0, 0.015, 0.0123, -0.0071] {
                let (t, w, v) = turning(lag, rate_hz, n, GyroStamp::Instant);
                let e = estimate_lag(&t, &w, &v, &DelayOptions::default()).unwrap();
                println!(
                    "{rate_hz} Hz, lag {:.1} ms: estimated {:.3} +- {:.3} ms",
                    lag * 1e3,
                    e.lag_s * 1e3,
                    e.std_s * 1e3
                );
                assert!(
                    (e.lag_s - lag).abs() < 3e-4,
                    "{rate_hz} Hz, lag {lag}: estimated {} +- {}",
                    e.lag_s,
                    e.std_s
                );
                assert!(e.std_s < 3e-4, "{}", e.std_s);
                assert!(e.explained > 0.99, "{}", e.explained);
            }
        }
    }

    /// The thesis's simulation stamps the gyro as the interval mean: told so, the lag is found; read as instant
    /// samples, the streams look half a sample less late (the convention, not the data, moves the estimate).
    #[test]
    fn an_interval_mean_gyro_is_half_a_sample_early() {
        let (t, w, v) = turning(0.015, 200.0, 4000, GyroStamp::IntervalMean);
        let told = DelayOptions {
            gyro_stamp: GyroStamp::IntervalMean,
            ..DelayOptions::default()
        };
        let e = estimate_lag(&t, &w, &v, &told).unwrap();
        assert!((e.lag_s - 0.015).abs() < 3e-4, "{e:?}");
        let plain = estimate_lag(&t, &w, &v, &DelayOptions::default()).unwrap();
        assert!((plain.lag_s - (0.015 - 0.0025)).abs() < 3e-4, "{plain:?}");
    }

    /// The magnetometer's noise (AK8963, 0.6 uT rms) on a 200 Hz recording: still within 0.3 ms, and the
    /// bootstrap's spread covers the error.
    #[test]
    fn a_noisy_magnetometer_keeps_the_lag_within_its_uncertainty() {
        use rand::rngs::StdRng;
        use rand_distr::{Distribution, Normal as Gauss};
        let (t, w, mut v) = turning(0.0, 200.0, 4000, GyroStamp::Instant);
        let mut rng = StdRng::seed_from_u64(7);
        let g = Gauss::new(0.0, 0.6).unwrap();
        for x in &mut v {
            for i in 0..3 {
                x[i] += g.sample(&mut rng);
            }
        }
        let e = estimate_lag(&t, &w, &v, &DelayOptions::default()).unwrap();
        assert!(e.lag_s.abs() < 3e-4, "{e:?}");
        assert!(e.lag_s.abs() < 4.0 * e.std_s.max(1e-5), "{e:?}");
    }

    #[test]
    fn remove_lag_shifts_back_and_a_still_board_is_refused() {
        let (t, _, v) = turning(0.0, 200.0, 400, GyroStamp::Instant);
        let (_, _, late) = turning(0.01, 200.0, 400, GyroStamp::Instant);
        let back = remove_lag(&t, &late, 0.01);
        // 2 samples exactly: equal to the unlagged stream except at the end, where it is held.
        for k in 0..390 {
            assert!(
                (back[k] - v[k]).norm() < 1e-6,
                "{k}: {} vs {}",
                back[k],
                v[k]
            );
        }
        let still = vec![Vector3::new(0.0, 20.0, -40.0); 400];
        let w = vec![Vector3::zeros(); 400];
        assert!(matches!(
            estimate_lag(&t, &w, &still, &DelayOptions::default()),
            Err(CalibrationError::Degenerate(_))
        ));
    }
}
