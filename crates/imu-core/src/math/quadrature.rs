//! The four quadratures of 3.5: rectangle (Eq. 3.30), midpoint (Eq. 3.31), trapezoid (Eq. 3.32) and
//! Simpson (Eq. 3.33-3.34), on a function ([`integrate`]) and on a sampled signal ([`cumulative`], what the
//! strapdown integration uses for velocity and position).
//!
//! Two places where the printed equations cannot be used as written:
//! - Eq. 3.31 evaluates f at (t_{i+1} - t_i)/2, a width, not a time; the midpoint is (t_i + t_{i+1})/2.
//! - On samples there is no value between two samples. The midpoint rule therefore takes sample i as the
//!   midpoint of [t_{i-1}, t_{i+1}] (I_{i+1} = I_{i-1} + f_i (t_{i+1} - t_{i-1})), and Simpson fits the
//!   Lagrange parabola of Eq. 3.33 through three consecutive samples (composite Simpson, valid for uneven
//!   steps), instead of inventing a middle value.

use std::ops::{Add, Mul, Sub};
use thiserror::Error;

/// A quadrature rule of 3.5.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Rule {
    /// Eq. 3.30: f(t_i) (t_{i+1} - t_i), left endpoint. Error O(h).
    Rectangle,
    /// Eq. 3.31 (corrected): f at the interval's midpoint. Error O(h^2).
    Midpoint,
    /// Eq. 3.32: mean of the two endpoints. Error O(h^2).
    #[default]
    Trapezoid,
    /// Eq. 3.34: (h/6)(f(t_i) + 4 f(m) + f(t_{i+1})). Error O(h^4).
    Simpson,
}

impl Rule {
    pub const ALL: [Rule; 4] = [
        Rule::Rectangle,
        Rule::Midpoint,
        Rule::Trapezoid,
        Rule::Simpson,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            Rule::Rectangle => "rectangle",
            Rule::Midpoint => "midpoint",
            Rule::Trapezoid => "trapezoid",
            Rule::Simpson => "simpson",
        }
    }
}

impl std::str::FromStr for Rule {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Rule::ALL
            .into_iter()
            .find(|r| r.as_str() == s)
            .ok_or_else(|| {
                format!("unknown quadrature '{s}': use rectangle, midpoint, trapezoid or simpson")
            })
    }
}

/// Why a signal cannot be integrated.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum QuadratureError {
    #[error("{times} time stamps but {values} values: give one value per time stamp")]
    LengthMismatch { times: usize, values: usize },
    #[error("time stamp {index} ({t_s} s) does not increase after the one before: times must be strictly increasing and finite")]
    TimeNotIncreasing { index: usize, t_s: f64 },
    #[error("the interval count must be at least 1 and the bounds finite")]
    BadInterval,
}

/// What can be integrated: scalars and vectors (f64, `Vector3<f64>`, ...).
pub trait Integrand:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<f64, Output = Self>
{
}
impl<T: Copy + Add<Output = T> + Sub<Output = T> + Mul<f64, Output = T>> Integrand for T {}

/// The integral of f over [a, b] with `n` equal intervals by `rule` (Eq. 3.30-3.34 on a function).
pub fn integrate<T: Integrand>(
    rule: Rule,
    f: impl Fn(f64) -> T,
    a: f64,
    b: f64,
    n: usize,
) -> Result<T, QuadratureError> {
    if n == 0 || !a.is_finite() || !b.is_finite() {
        return Err(QuadratureError::BadInterval);
    }
    let h = (b - a) / n as f64;
    let t = |i: usize| a + h * i as f64;
    let mut sum = f(a) * 0.0;
    for i in 0..n {
        let (ti, tj) = (t(i), t(i + 1));
        let m = 0.5 * (ti + tj);
        let piece = match rule {
            Rule::Rectangle => f(ti) * h,
            Rule::Midpoint => f(m) * h,
            Rule::Trapezoid => (f(ti) + f(tj)) * (0.5 * h),
            Rule::Simpson => (f(ti) + f(tj) + f(m) * 4.0) * (h / 6.0),
        };
        sum = sum + piece;
    }
    Ok(sum)
}

/// The running integral of a sampled signal: out[k] = integral of the signal from t_s[0] to t_s[k] by `rule`,
/// out[0] = 0 (the signal's zero). Steps may be uneven. See the module doc for midpoint and Simpson on samples.
pub fn cumulative<T: Integrand>(
    rule: Rule,
    t_s: &[f64],
    values: &[T],
) -> Result<Vec<T>, QuadratureError> {
    if t_s.len() != values.len() {
        return Err(QuadratureError::LengthMismatch {
            times: t_s.len(),
            values: values.len(),
        });
    }
    for (i, w) in t_s.windows(2).enumerate() {
        if w[0].is_nan() || w[1].is_nan() || w[1] <= w[0] || !w[1].is_finite() {
            return Err(QuadratureError::TimeNotIncreasing {
                index: i + 1,
                t_s: w[1],
            });
        }
    }
    let n = t_s.len();
    let Some(&v0) = values.first() else {
        return Ok(Vec::new());
    };
    if !t_s[0].is_finite() {
        return Err(QuadratureError::TimeNotIncreasing {
            index: 0,
            t_s: t_s[0],
        });
    }
    let zero = v0 * 0.0;
    let mut out = vec![zero; n];
    let h = |i: usize| t_s[i + 1] - t_s[i];
    match rule {
        Rule::Rectangle => {
            for i in 0..n - 1 {
                out[i + 1] = out[i] + values[i] * h(i);
            }
        }
        Rule::Trapezoid => {
            for i in 0..n - 1 {
                out[i + 1] = out[i] + (values[i] + values[i + 1]) * (0.5 * h(i));
            }
        }
        Rule::Midpoint => {
            if n > 1 {
                // The first interval has no sample at its middle: trapezoid there, then leapfrog.
                out[1] = (values[0] + values[1]) * (0.5 * h(0));
            }
            for i in 1..n.saturating_sub(1) {
                out[i + 1] = out[i - 1] + values[i] * (t_s[i + 1] - t_s[i - 1]);
            }
        }
        Rule::Simpson => {
            if n == 2 {
                out[1] = (values[0] + values[1]) * (0.5 * h(0));
            }
            // Pairs of intervals by Eq. 3.33-3.34 on the parabola through three samples; the odd samples get
            // the integral of the same parabola up to them.
            let mut i = 0;
            while i + 2 < n {
                let (a, b, c) = (t_s[i], t_s[i + 1], t_s[i + 2]);
                let (fa, fb, fc) = (values[i], values[i + 1], values[i + 2]);
                out[i + 1] = out[i] + parabola_integral(a, b, c, fa, fb, fc, a, b);
                out[i + 2] = out[i] + parabola_integral(a, b, c, fa, fb, fc, a, c);
                i += 2;
            }
            if i + 1 < n && n > 2 {
                // An odd interval left at the end: the parabola through the last three samples.
                let (a, b, c) = (t_s[n - 3], t_s[n - 2], t_s[n - 1]);
                let (fa, fb, fc) = (values[n - 3], values[n - 2], values[n - 1]);
                out[n - 1] = out[n - 2] + parabola_integral(a, b, c, fa, fb, fc, b, c);
            }
        }
    }
    Ok(out)
}

/// The integral over [lo, hi] of the Lagrange parabola (Eq. 3.33) through (a, fa), (b, fb), (c, fc), written in
/// Newton form about a for stability: p(t) = fa + d1 s + d2 s (s - (b - a)), s = t - a.
#[allow(clippy::too_many_arguments)]
fn parabola_integral<T: Integrand>(
    a: f64,
    b: f64,
    c: f64,
    fa: T,
    fb: T,
    fc: T,
    lo: f64,
    hi: f64,
) -> T {
    let h0 = b - a;
    let h1 = c - b;
    let d_ab = (fb - fa) * (1.0 / h0);
    let d_bc = (fc - fb) * (1.0 / h1);
    let d2 = (d_bc - d_ab) * (1.0 / (h0 + h1));
    // p(s) = fa + (d_ab - d2 h0) s + d2 s^2
    let c1 = d_ab - d2 * h0;
    let (s0, s1) = (lo - a, hi - a);
    fa * (s1 - s0) + c1 * (0.5 * (s1 * s1 - s0 * s0)) + d2 * ((s1 * s1 * s1 - s0 * s0 * s0) / 3.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn function_rules_have_their_orders() {
        // integral of exp on [0, 1] = e - 1.
        let exact = std::f64::consts::E - 1.0;
        let err = |rule, n| (integrate(rule, f64::exp, 0.0, 1.0, n).unwrap() - exact).abs();
        // Halving h divides the error by 2 (rectangle), 4 (midpoint, trapezoid), 16 (Simpson).
        for (rule, ratio) in [
            (Rule::Rectangle, 2.0),
            (Rule::Midpoint, 4.0),
            (Rule::Trapezoid, 4.0),
            (Rule::Simpson, 16.0),
        ] {
            let r = err(rule, 20) / err(rule, 40);
            assert!((r / ratio - 1.0).abs() < 0.05, "{rule:?}: ratio {r}");
        }
        assert!(err(Rule::Simpson, 10) < 1e-6);
        // Midpoint's error is half the trapezoid's, of the other sign.
        let m = integrate(Rule::Midpoint, f64::exp, 0.0, 1.0, 50).unwrap() - exact;
        let t = integrate(Rule::Trapezoid, f64::exp, 0.0, 1.0, 50).unwrap() - exact;
        assert!((m / t + 0.5).abs() < 0.01, "{m} {t}");
        assert_eq!(
            integrate(Rule::Simpson, f64::exp, 0.0, 1.0, 0),
            Err(QuadratureError::BadInterval)
        );
    }

    #[test]
    fn cumulative_on_samples_matches_antiderivative() {
        // v(t) = integral of cos = sin, sampled at 200 Hz over 5 s.
        let n = 1001;
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.005).collect();
        let f: Vec<f64> = t.iter().map(|&x| (2.0 * x).cos()).collect();
        let worst = |rule| {
            let v = cumulative(rule, &t, &f).unwrap();
            v.iter()
                .zip(&t)
                .map(|(v, &x)| (v - (2.0 * x).sin() / 2.0).abs())
                .fold(0.0, f64::max)
        };
        assert!(worst(Rule::Rectangle) < 6e-3 && worst(Rule::Rectangle) > 1e-3);
        assert!(worst(Rule::Trapezoid) < 1e-5);
        assert!(worst(Rule::Midpoint) < 2e-5);
        assert!(worst(Rule::Simpson) < 1e-9, "{}", worst(Rule::Simpson));
    }

    #[test]
    fn simpson_is_exact_on_cubics_with_uneven_steps() {
        // Uneven steps, odd interval count: exact for a parabola; pairs exact for a cubic.
        let t = [0.0, 0.1, 0.25, 0.3, 0.5, 0.55, 0.9, 1.0];
        let f: Vec<f64> = t.iter().map(|&x| 3.0 * x * x - x + 2.0).collect();
        let v = cumulative(Rule::Simpson, &t, &f).unwrap();
        for (k, &x) in t.iter().enumerate() {
            let exact = x * x * x - 0.5 * x * x + 2.0 * x;
            assert!((v[k] - exact).abs() < 1e-13, "{k}: {} vs {exact}", v[k]);
        }
        let vec: Vec<Vector3<f64>> = f.iter().map(|&y| Vector3::new(y, -y, 0.0)).collect();
        let vv = cumulative(Rule::Simpson, &t, &vec).unwrap();
        assert!((vv[7].y + 2.5).abs() < 1e-13, "{}", vv[7].y);
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert_eq!(
            cumulative(Rule::Trapezoid, &[0.0, 1.0], &[1.0]),
            Err(QuadratureError::LengthMismatch {
                times: 2,
                values: 1
            })
        );
        assert!(matches!(
            cumulative(Rule::Rectangle, &[0.0, 1.0, 1.0], &[1.0, 1.0, 1.0]),
            Err(QuadratureError::TimeNotIncreasing { index: 2, .. })
        ));
        assert!(cumulative(Rule::Simpson, &[0.0, f64::NAN], &[1.0, 1.0]).is_err());
        assert_eq!(cumulative::<f64>(Rule::Simpson, &[], &[]), Ok(vec![]));
        assert_eq!(cumulative(Rule::Midpoint, &[0.0], &[2.0]), Ok(vec![0.0]));
        assert_eq!(
            cumulative(Rule::Simpson, &[0.0, 2.0], &[1.0, 3.0]),
            Ok(vec![0.0, 4.0])
        );
        assert_eq!("simpson".parse::<Rule>(), Ok(Rule::Simpson));
        assert!("euler".parse::<Rule>().is_err());
    }
}
