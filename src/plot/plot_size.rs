//! The size a plot is drawn at: its canvas's displayed (CSS) size times `window.devicePixelRatio`, so one
//! pixel of the backing store is one pixel of the screen (crisp at 1280 px on a 2x display, not stretched;
//! legible at 390 px on a 3x phone, not shrunk). Fonts, line widths and margins are given in CSS pixels and
//! multiplied by [`PlotSize::scale`], so a 12 px tick label reads 12 px on every screen.
//!
//! Pure arithmetic (no DOM): `super::resize` measures the canvas and applies the result.

/// The smallest displayed size a plot is laid out for, CSS px: below it the axes' label areas would not
/// leave a plotting area, so the plot is drawn at this size and the browser shrinks it.
pub const MIN_CSS_W: f64 = 160.0;
pub const MIN_CSS_H: f64 = 100.0;
/// The largest backing-store side, device px (a 4096 x 4096 canvas is 64 MB of pixels).
pub const MAX_BACKING_PX: f64 = 4096.0;
/// The range of device pixels per CSS pixel honoured (browser zoom 25 % .. a 4x display).
pub const SCALE_RANGE: (f64, f64) = (0.25, 4.0);

/// Tick-label font size, CSS px (issue 18 item 9: text >= 10 CSS px at 390 px width).
pub const TICK_FONT_CSS_PX: f64 = 12.0;
/// Legend font size, CSS px.
pub const LEGEND_FONT_CSS_PX: f64 = 12.0;
/// Height of a legend row, CSS px (the live plots' and the time series' row legends).
pub const LEGEND_ROW_CSS_PX: f64 = 17.0;
/// Caption font size, CSS px, and the smallest a long caption is shrunk to before it wraps.
pub const CAPTION_FONT_CSS_PX: f64 = 14.0;
pub const CAPTION_MIN_FONT_CSS_PX: f64 = 12.0;

/// A plot's backing store and the scale its drawing uses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotSize {
    /// Backing-store width (`canvas.width`), device px.
    pub width: u32,
    /// Backing-store height (`canvas.height`), device px.
    pub height: u32,
    /// Device px per CSS px: every font, line width and margin in CSS px is multiplied by it.
    pub scale: f64,
}

impl PlotSize {
    /// The size of a canvas whose backing store is `width` x `height` drawn at `scale` (1 for a canvas that
    /// was never measured, e.g. a detached one in a test).
    pub fn of_backing(width: u32, height: u32, scale: f64) -> Self {
        let scale = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        PlotSize {
            width,
            height,
            scale,
        }
    }

    /// `css_px` CSS pixels in device pixels.
    pub fn px(&self, css_px: f64) -> f64 {
        css_px * self.scale
    }

    /// `css_px` CSS pixels in whole device pixels, at least 1 (line widths, margins, radii).
    pub fn px_u(&self, css_px: f64) -> u32 {
        self.px(css_px).round().max(1.0) as u32
    }

    /// [`Self::px_u`] as the signed pixels plotters takes for margins and label areas.
    pub fn px_i(&self, css_px: f64) -> i32 {
        self.px_u(css_px) as i32
    }

    /// The displayed width, CSS px.
    pub fn css_width(&self) -> f64 {
        f64::from(self.width) / self.scale
    }

    /// The displayed height, CSS px.
    pub fn css_height(&self) -> f64 {
        f64::from(self.height) / self.scale
    }

    /// A CSS font string ("24px sans-serif") for `css_px` CSS pixels.
    pub fn font(&self, css_px: f64) -> String {
        format!("{}px sans-serif", self.px(css_px))
    }
}

/// The backing store for a canvas displayed at `css_w` x `css_h` CSS px on a screen of `device_pixel_ratio`
/// device px per CSS px. `None` when the canvas is not displayed (zero or no size: a hidden tab), so it keeps
/// what it has. The displayed size is raised to [`MIN_CSS_W`] x [`MIN_CSS_H`]; the scale is the ratio within
/// [`SCALE_RANGE`] (1 when the browser gives none), lowered so that no side exceeds [`MAX_BACKING_PX`].
pub fn plot_size(css_w: f64, css_h: f64, device_pixel_ratio: f64) -> Option<PlotSize> {
    if !(css_w.is_finite() && css_h.is_finite() && css_w >= 1.0 && css_h >= 1.0) {
        return None;
    }
    let (w, h) = (css_w.max(MIN_CSS_W), css_h.max(MIN_CSS_H));
    let dpr = if device_pixel_ratio.is_finite() && device_pixel_ratio > 0.0 {
        device_pixel_ratio.clamp(SCALE_RANGE.0, SCALE_RANGE.1)
    } else {
        1.0
    };
    let scale = dpr.min(MAX_BACKING_PX / w).min(MAX_BACKING_PX / h);
    Some(PlotSize {
        width: (w * scale).round() as u32,
        height: (h * scale).round() as u32,
        scale,
    })
}

/// How many tick labels fit along `css_len` CSS px when each needs `per_label_css` CSS px: at most `max`,
/// at least 2 (the ends of the axis).
pub fn labels_along(css_len: f64, per_label_css: f64, max: usize) -> usize {
    if !(css_len.is_finite() && per_label_css > 0.0) {
        return 2.min(max.max(1));
    }
    ((css_len / per_label_css).floor() as usize).clamp(2.min(max.max(1)), max.max(1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_desktop_plot_on_a_2x_screen_gets_twice_its_css_pixels() {
        // The Calibrate plot as laid out at 1280 x 800: 1214.4 x 200 CSS px on a 2x display.
        let s = plot_size(1214.4, 200.0, 2.0).unwrap();
        assert_eq!((s.width, s.height), (2429, 400));
        assert_eq!(s.scale, 2.0);
        // A 12 px tick label is 24 device px, a 1 px line 2 device px.
        assert_eq!(s.px(TICK_FONT_CSS_PX), 24.0);
        assert_eq!(s.px_u(1.0), 2);
        assert_eq!(s.font(12.0), "24px sans-serif");
        assert!((s.css_width() - 1214.5).abs() < 1e-9);
        assert_eq!(s.css_height(), 200.0);
    }

    #[test]
    fn a_phone_plot_on_a_3x_screen_keeps_its_text_at_css_size() {
        // 390 px wide phone, the plot 364 x 200 CSS px inside the page's padding, 3 device px per CSS px.
        let s = plot_size(364.0, 200.0, 3.0).unwrap();
        assert_eq!((s.width, s.height), (1092, 600));
        // The tick font is 36 device px: 12 CSS px on the screen (was 640 px drawn into 364: 6.8 px).
        assert_eq!(s.px(TICK_FONT_CSS_PX) / s.scale, 12.0);
        assert_eq!(s.px_i(52.0), 156);
        // A fractional ratio (a 1.75x laptop) rounds the backing store, not the scale.
        let s = plot_size(601.3, 200.0, 1.75).unwrap();
        assert_eq!((s.width, s.height, s.scale), (1052, 350, 1.75));
    }

    #[test]
    fn hidden_tiny_and_huge_canvases() {
        // Not displayed (a hidden tab): keep what it has.
        assert_eq!(plot_size(0.0, 200.0, 2.0), None);
        assert_eq!(plot_size(300.0, 0.0, 2.0), None);
        assert_eq!(plot_size(f64::NAN, 200.0, 2.0), None);
        // Smaller than the minimum: laid out at 160 x 100 CSS px.
        let s = plot_size(90.0, 40.0, 2.0).unwrap();
        assert_eq!((s.width, s.height, s.scale), (320, 200, 2.0));
        // No ratio from the browser, or a nonsense one: 1. Beyond 4x: 4.
        assert_eq!(plot_size(640.0, 200.0, f64::NAN).unwrap().scale, 1.0);
        assert_eq!(plot_size(640.0, 200.0, 0.0).unwrap().scale, 1.0);
        assert_eq!(plot_size(640.0, 200.0, 8.0).unwrap().width, 2560);
        // A 2000 CSS px plot at 3x would be 6000 px wide: the scale drops to keep 4096.
        let s = plot_size(2000.0, 200.0, 3.0).unwrap();
        assert_eq!((s.width, s.height), (4096, 410));
        assert!((s.scale - 2.048).abs() < 1e-12);
    }

    #[test]
    fn a_backing_store_of_unknown_scale_draws_at_1() {
        let s = PlotSize::of_backing(640, 200, f64::NAN);
        assert_eq!((s.scale, s.css_width(), s.px_u(0.2)), (1.0, 640.0, 1));
    }

    #[test]
    fn tick_labels_thin_out_on_narrow_axes() {
        // The path plot's 10 labels need 55 CSS px each: 1100 px holds them all, a phone's 290 px holds 5.
        assert_eq!(labels_along(1100.0, 55.0, 10), 10);
        assert_eq!(labels_along(290.0, 55.0, 10), 5);
        assert_eq!(labels_along(50.0, 55.0, 10), 2);
        assert_eq!(labels_along(f64::NAN, 55.0, 10), 2);
        assert_eq!(labels_along(500.0, 55.0, 1), 1);
    }
}
