//! A y-axis range for live plots that does not move on every frame: "nice" bounds (multiples of 1, 2 or
//! 5 x 10^k) that grow at once when the data leaves them and shrink only after the data has used less than
//! half of them for a while. A still axis lets the plot keep its drawn axes (tick labels, grid) cached.

/// The tick step from 1, 2, 5 x 10^k nearest above `raw` (a positive span divided by the tick count).
pub fn nice_step(raw: f64) -> f64 {
    if !(raw.is_finite() && raw > 0.0) {
        return 1.0;
    }
    let mag = 10f64.powf(raw.log10().floor());
    let f = raw / mag;
    let nice = if f <= 1.0 + 1e-9 {
        1.0
    } else if f <= 2.0 + 1e-9 {
        2.0
    } else if f <= 5.0 + 1e-9 {
        5.0
    } else {
        10.0
    };
    nice * mag
}

/// Nice bounds around `[lo, hi]` with about `ticks` intervals: the data plus a small margin, rounded
/// outwards to the tick step. A flat signal gets a span of 10 % of its magnitude (at least 0.1).
pub fn nice_bounds(lo: f64, hi: f64, ticks: u32) -> (f64, f64) {
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (hi, lo) };
    let span = hi - lo;
    let pad = if span > 1e-9 {
        span * 0.05
    } else {
        (lo.abs().max(1.0)) * 0.05
    };
    let (lo, hi) = (lo - pad, hi + pad);
    let step = nice_step((hi - lo) / f64::from(ticks.max(1)));
    ((lo / step).floor() * step, (hi / step).ceil() * step)
}

/// The y range of one live plot, with hysteresis.
#[derive(Debug, Clone, PartialEq)]
pub struct StickyRange {
    /// Current bounds (the plot's unit).
    range: Option<(f64, f64)>,
    /// Consecutive updates in which the data used less than half of `range`.
    slack_updates: u32,
    /// Updates of slack before the range shrinks (at 60 updates per second, 90 is 1.5 s).
    shrink_after: u32,
    ticks: u32,
}

impl StickyRange {
    /// A range with about `ticks` tick intervals that shrinks after `shrink_after` updates of slack.
    pub fn new(ticks: u32, shrink_after: u32) -> Self {
        StickyRange {
            range: None,
            slack_updates: 0,
            shrink_after,
            ticks: ticks.max(1),
        }
    }

    /// The range to draw for data spanning `data` (`None`: no data; the range is forgotten).
    pub fn update(&mut self, data: Option<(f64, f64)>) -> Option<(f64, f64)> {
        let Some((lo, hi)) = data.filter(|(a, b)| a.is_finite() && b.is_finite()) else {
            self.range = None;
            self.slack_updates = 0;
            return None;
        };
        let fresh = nice_bounds(lo, hi, self.ticks);
        let next = match self.range {
            // The data left the range: grow at once (to the union, so nothing jumps back in a frame).
            Some((a, b)) if lo < a || hi > b => {
                self.slack_updates = 0;
                nice_bounds(lo.min(a), hi.max(b), self.ticks)
            }
            Some((a, b)) => {
                let fresh_span = fresh.1 - fresh.0;
                if fresh_span < 0.5 * (b - a) {
                    self.slack_updates += 1;
                } else {
                    self.slack_updates = 0;
                }
                if self.slack_updates > self.shrink_after {
                    self.slack_updates = 0;
                    fresh
                } else {
                    (a, b)
                }
            }
            None => fresh,
        };
        self.range = Some(next);
        self.range
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn steps_are_one_two_five() {
        assert_eq!(nice_step(0.7), 1.0);
        assert_eq!(nice_step(1.3), 2.0);
        assert_eq!(nice_step(3.0), 5.0);
        assert_eq!(nice_step(7.0), 10.0);
        assert!((nice_step(0.031) - 0.05).abs() < 1e-12);
        assert_eq!(nice_step(f64::NAN), 1.0);
    }

    #[test]
    fn bounds_contain_the_data_on_the_tick_grid() {
        // Gravity on one axis, noise on the others: -0.3..9.9 m/s^2 over 5 ticks -> steps of 5, -5..15.
        let (a, b) = nice_bounds(-0.3, 9.9, 5);
        assert_eq!((a, b), (-5.0, 15.0));
        // A flat 25 degC temperature still gets a visible span.
        let (a, b) = nice_bounds(25.0, 25.0, 5);
        assert!(a < 25.0 && b > 25.0 && b - a <= 5.0, "{a} {b}");
    }

    #[test]
    fn grows_at_once_and_shrinks_only_after_the_slack_lasts() {
        let mut r = StickyRange::new(5, 10);
        let first = r.update(Some((-1.0, 1.0))).unwrap();
        assert!(first.0 <= -1.0 && first.1 >= 1.0);
        // Small wiggles inside keep the same bounds.
        for k in 0..20 {
            let w = 0.8 + 0.01 * k as f64;
            assert_eq!(r.update(Some((-w, w))), Some(first));
        }
        // A spike outside grows the range in the same update.
        let grown = r.update(Some((-1.0, 30.0))).unwrap();
        assert!(grown.1 >= 30.0 && grown.0 <= -1.0, "{grown:?}");
        // Back to +-1: held for 10 updates, shrunk on the 11th.
        for _ in 0..10 {
            assert_eq!(r.update(Some((-1.0, 1.0))), Some(grown));
        }
        assert_eq!(r.update(Some((-1.0, 1.0))), Some(first));
        // No data forgets the range.
        assert_eq!(r.update(None), None);
        assert_eq!(
            r.update(Some((100.0, 101.0))).map(|(a, _)| a > 90.0),
            Some(true)
        );
    }
}
