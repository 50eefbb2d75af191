//! Tick labels with as many decimals as the ticks plotters draws need, and never "-0.0".
//!
//! plotters' default f64 labels print a tick computed as -2.8e-17 as "-0.0" and vary the decimals from
//! tick to tick; a fixed precision (say 3) pads "0.800". The step of the ticks plotters will draw is
//! taken from plotters' own key points, so the decimals match what is on the axis.

use plotters::coord::ranged1d::Ranged;
use plotters::coord::types::RangedCoordf64;

/// Decimals the tick labels of `lo..hi` need when plotters draws at most `labels` of them.
pub fn tick_decimals(lo: f64, hi: f64, labels: usize) -> usize {
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo || labels == 0 {
        return 1;
    }
    let ticks = RangedCoordf64::from(lo..hi).key_points(labels);
    let step = match ticks.as_slice() {
        [a, b, ..] => b - a,
        _ => hi - lo,
    };
    // Steps are 1, 2 or 5 x 10^k: 10^k needs -k decimals (the 1e-9 absorbs rounding in the step).
    (-(step.log10() + 1e-9).floor()).clamp(0.0, 9.0) as usize
}

/// `v` with `decimals` decimals; a value that rounds to zero prints without a minus sign.
pub fn tick_label(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_owned(),
        _ => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimals_follow_the_tick_step_plotters_draws() {
        // -0.26..0.23 with 10 labels: steps of 0.05 (-0.25 .. 0.20, 10 ticks); -0.25..0.25 would need 11
        // ticks at 0.05, so plotters steps by 0.1.
        assert_eq!(tick_decimals(-0.26, 0.23, 10), 2);
        assert_eq!(tick_decimals(-0.25, 0.25, 10), 1);
        // 0..1 with 5 labels: steps of 0.5 (0.2 would need 6 ticks).
        assert_eq!(tick_decimals(0.0, 1.0, 5), 1);
        let ticks = RangedCoordf64::from(0.0..1.0).key_points(5);
        assert_eq!(ticks, vec![0.0, 0.5, 1.0]);
        // -100..50 with 5 labels: steps of 50.
        assert_eq!(tick_decimals(-100.0, 50.0, 5), 0);
        // 24..26 degC: steps of 0.5.
        assert_eq!(tick_decimals(24.0, 26.0, 5), 1);
        // Degenerate ranges fall back to one decimal.
        assert_eq!(tick_decimals(1.0, 1.0, 5), 1);
        assert_eq!(tick_decimals(f64::NAN, 1.0, 5), 1);
    }

    #[test]
    fn no_negative_zero() {
        assert_eq!(tick_label(-2.8e-17, 1), "0.0");
        assert_eq!(tick_label(-0.0, 0), "0");
        assert_eq!(tick_label(-0.05, 2), "-0.05");
        assert_eq!(tick_label(-0.004, 2), "0.00");
        assert_eq!(tick_label(12.5, 1), "12.5");
        assert_eq!(tick_label(-10.0, 0), "-10");
    }
}
