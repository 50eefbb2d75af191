//! Text alternatives of the plots: the caption plus the numbers a user would read off the plot (each
//! channel's range and newest value, a track's start, end and extent, a scatter's size and coverage), set
//! as the canvas's `aria-label` (`role="img"`), so a screen reader reads what the picture shows.

use nalgebra::Vector3;
use web_sys::HtmlCanvasElement;

use super::decimate::Bucket;

/// A number with three significant digits, no "-0" ("0.0123", "-4.56", "123", "1.23e4").
pub fn num(v: f64) -> String {
    if !v.is_finite() {
        return "n/a".into();
    }
    let a = v.abs();
    let s = if a == 0.0 {
        "0".to_string()
    } else if !(0.001..10_000.0).contains(&a) {
        format!("{v:.2e}")
    } else {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.decimals$}")
    };
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// "Title (unit), last 10 s: x from -1.2 to 3.4, now 0.5; y ...", or "... : no data yet".
pub fn series_alt<'a, const N: usize>(
    caption: &str,
    channels: [&str; N],
    buckets: impl Iterator<Item = &'a Bucket<N>>,
) -> String {
    let mut lo = [f64::INFINITY; N];
    let mut hi = [f64::NEG_INFINITY; N];
    let mut last = None;
    for b in buckets {
        for ch in 0..N {
            lo[ch] = lo[ch].min(b.min[ch]);
            hi[ch] = hi[ch].max(b.max[ch]);
        }
        last = Some(*b);
    }
    let Some(last) = last else {
        return format!("{caption}: no data yet");
    };
    let parts: Vec<String> = (0..N)
        .map(|ch| {
            format!(
                "{} from {} to {}, now {}",
                channels[ch],
                num(lo[ch]),
                num(hi[ch]),
                num((last.min[ch] + last.max[ch]) / 2.0)
            )
        })
        .collect();
    format!("{caption}: {}", parts.join("; "))
}

/// "Title (unit): N points from (x, y) to (x, y), the end 1.23 from the start; x from .. to .., y from .. to ..".
pub fn path_alt(caption: &str, axis_names: (&str, &str), points: &[(f64, f64)]) -> String {
    let finite: Vec<(f64, f64)> = points
        .iter()
        .copied()
        .filter(|p| p.0.is_finite() && p.1.is_finite())
        .collect();
    let (Some(first), Some(last)) = (finite.first(), finite.last()) else {
        return format!("{caption}: no track yet");
    };
    let (mut x0, mut x1, mut y0, mut y1) = (first.0, first.0, first.1, first.1);
    for p in &finite {
        x0 = x0.min(p.0);
        x1 = x1.max(p.0);
        y0 = y0.min(p.1);
        y1 = y1.max(p.1);
    }
    let gap = ((last.0 - first.0).powi(2) + (last.1 - first.1).powi(2)).sqrt();
    format!(
        "{caption}: {} points from ({}, {}) to ({}, {}), the end {} from the start; {} from {} to {}, {} from {} to {}",
        finite.len(),
        num(first.0),
        num(first.1),
        num(last.0),
        num(last.1),
        num(gap),
        axis_names.0,
        num(x0),
        num(x1),
        axis_names.1,
        num(y0),
        num(y1)
    )
}

/// "3-D scatter (uT) around (x, y, z): raw 6000 points at 21.3 to 60.2 from the centre; ...; sphere
/// regions covered 80 of 100. Turn it with the arrow keys or by dragging."
pub fn scatter_alt(
    unit: &str,
    center: &Vector3<f64>,
    sets: &[(&str, &[Vector3<f64>])],
    covered: Option<(usize, usize)>,
) -> String {
    let mut parts = Vec::new();
    for (name, points) in sets {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        let mut n = 0usize;
        for p in points.iter() {
            let d = (p - center).norm();
            if d.is_finite() {
                lo = lo.min(d);
                hi = hi.max(d);
                n += 1;
            }
        }
        if n == 0 {
            parts.push(format!("{name}: no points yet"));
        } else {
            parts.push(format!(
                "{name} {n} points at {} to {} {unit} from the centre",
                num(lo),
                num(hi)
            ));
        }
    }
    let cov = covered
        .map(|(c, t)| format!("; sphere regions covered {c} of {t}"))
        .unwrap_or_default();
    format!(
        "3-D scatter ({unit}) around ({}, {}, {}): {}{cov}. Turn it with the arrow keys or by dragging.",
        num(center.x),
        num(center.y),
        num(center.z),
        parts.join("; ")
    )
}

/// Sets `text` as the canvas's accessible name (`role="img"`, `aria-label`), touching the DOM only when
/// it changed.
pub fn set_alt(canvas: &HtmlCanvasElement, text: &str) {
    if canvas.get_attribute("role").as_deref() != Some("img") {
        let _ = canvas.set_attribute("role", "img");
    }
    if canvas.get_attribute("aria-label").as_deref() != Some(text) {
        let _ = canvas.set_attribute("aria-label", text);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_three_significant_digits() {
        assert_eq!(num(9.80665), "9.81");
        assert_eq!(num(-0.012345), "-0.0123");
        assert_eq!(num(123.456), "123");
        assert_eq!(num(0.0), "0");
        assert_eq!(num(-0.0001), "-1.00e-4");
        assert_eq!(num(-0.0004999), "-5.00e-4");
        assert_eq!(num(52_085.4), "5.21e4");
        assert_eq!(num(f64::NAN), "n/a");
    }

    #[test]
    fn series_text_reads_ranges_and_newest_values() {
        let b = |t: f64, lo: [f64; 2], hi: [f64; 2]| Bucket {
            t_s: t,
            min: lo,
            max: hi,
            count: 3,
        };
        let buckets = [
            b(0.0, [-1.0, 9.7], [1.0, 9.9]),
            b(0.1, [-3.0, 9.8], [0.5, 9.8]),
            b(0.2, [0.2, 9.6], [0.4, 9.8]),
        ];
        let text = series_alt(
            "Accelerometer (m/s^2), last 10 s",
            ["x", "z"],
            buckets.iter(),
        );
        assert_eq!(
            text,
            "Accelerometer (m/s^2), last 10 s: x from -3.00 to 1.00, now 0.300; z from 9.60 to 9.90, now 9.70"
        );
        assert_eq!(
            series_alt("Gyrometer (rad/s)", ["x"], std::iter::empty::<&Bucket<1>>()),
            "Gyrometer (rad/s): no data yet"
        );
    }

    #[test]
    fn path_text_reads_start_end_gap_and_extent() {
        let pts = [(0.0, 0.0), (3.0, 0.0), (3.0, 4.0), (f64::NAN, 1.0)];
        assert_eq!(
            path_alt("Track (m)", ("x", "y"), &pts),
            "Track (m): 3 points from (0, 0) to (3.00, 4.00), the end 5.00 from the start; x from 0 to 3.00, y from 0 to 4.00"
        );
        assert_eq!(
            path_alt("Track (m)", ("x", "y"), &[]),
            "Track (m): no track yet"
        );
    }

    #[test]
    fn scatter_text_reads_counts_radii_and_coverage() {
        let c = Vector3::new(10.0, 0.0, 0.0);
        let pts = [
            Vector3::new(10.0, 50.0, 0.0),
            Vector3::new(10.0, 0.0, -30.0),
        ];
        let text = scatter_alt(
            "uT",
            &c,
            &[("raw", &pts), ("calibrated", &[])],
            Some((80, 100)),
        );
        assert_eq!(
            text,
            "3-D scatter (uT) around (10.0, 0, 0): raw 2 points at 30.0 to 50.0 uT from the centre; calibrated: no \
             points yet; sphere regions covered 80 of 100. Turn it with the arrow keys or by dragging."
        );
    }
}
