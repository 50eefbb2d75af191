//! A plot's caption laid out for the plot's width: at its full size on one line when it fits, else a
//! little smaller, else wrapped at spaces onto as many lines as it needs. A phone's 364 CSS px plot cannot
//! hold "Norm of the accelerometer, before (pale) and after: 1 g when still (m/s^2)" on one line at a
//! legible size; shrinking it to fit (as a 640 px canvas squeezed into 364 px did) made it 5 px tall.

use web_sys::CanvasRenderingContext2d;

use super::plot_size::{PlotSize, CAPTION_FONT_CSS_PX, CAPTION_MIN_FONT_CSS_PX};
use super::time_series::{draw_err, PlotError};

/// Line height as a multiple of the font size.
pub const LINE_HEIGHT: f64 = 1.25;

/// A caption's lines and font size.
#[derive(Debug, Clone, PartialEq)]
pub struct CaptionLayout {
    /// Font size, CSS px.
    pub font_css_px: f64,
    pub lines: Vec<String>,
}

impl CaptionLayout {
    /// Height of the caption's lines, CSS px.
    pub fn height_css(&self) -> f64 {
        self.lines.len() as f64 * self.font_css_px * LINE_HEIGHT
    }
}

/// Greedy wrap of `text` at spaces into lines no wider than `max_w` by `width_of` (a word wider than
/// `max_w` gets a line of its own).
pub fn wrap(text: &str, max_w: f64, width_of: &dyn Fn(&str) -> f64) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    let mut line = String::new();
    for word in text.split_whitespace() {
        if line.is_empty() {
            line.push_str(word);
            continue;
        }
        let candidate = format!("{line} {word}");
        if width_of(&candidate) <= max_w {
            line = candidate;
        } else {
            lines.push(std::mem::replace(&mut line, word.to_string()));
        }
    }
    if !line.is_empty() {
        lines.push(line);
    }
    lines
}

/// Lays `text` out in `max_css_w` CSS px. `width_at(text, font_css_px)` measures in CSS px. One line at
/// [`CAPTION_FONT_CSS_PX`] if it fits, else one line at [`CAPTION_MIN_FONT_CSS_PX`], else wrapped at that size.
pub fn layout_caption(
    text: &str,
    max_css_w: f64,
    width_at: &dyn Fn(&str, f64) -> f64,
) -> CaptionLayout {
    for font in [CAPTION_FONT_CSS_PX, CAPTION_MIN_FONT_CSS_PX] {
        if width_at(text, font) <= max_css_w {
            return CaptionLayout {
                font_css_px: font,
                lines: vec![text.to_string()],
            };
        }
    }
    let font = CAPTION_MIN_FONT_CSS_PX;
    CaptionLayout {
        font_css_px: font,
        lines: wrap(text, max_css_w, &|s| width_at(s, font)),
    }
}

/// Draws `text` centred at the top of a `size` canvas, `top_css` CSS px down, measured with the canvas's
/// own font metrics (no page layout); returns the caption's height in device px.
pub fn draw_caption(
    ctx: &CanvasRenderingContext2d,
    size: &PlotSize,
    text: &str,
    top_css: f64,
) -> Result<f64, PlotError> {
    let side_css = 8.0;
    let width_at = |s: &str, font_css: f64| -> f64 {
        ctx.set_font(&size.font(font_css));
        ctx.measure_text(s)
            .map(|m| m.width() / size.scale)
            .unwrap_or(f64::INFINITY)
    };
    let layout = layout_caption(text, size.css_width() - 2.0 * side_css, &width_at);
    ctx.set_font(&size.font(layout.font_css_px));
    ctx.set_fill_style_str("rgb(0,0,0)");
    ctx.set_text_align("center");
    ctx.set_text_baseline("top");
    let line_px = size.px(layout.font_css_px * LINE_HEIGHT);
    for (i, line) in layout.lines.iter().enumerate() {
        ctx.fill_text(
            line,
            f64::from(size.width) / 2.0,
            size.px(top_css) + i as f64 * line_px,
        )
        .map_err(draw_err)?;
    }
    ctx.set_text_align("start");
    ctx.set_text_baseline("alphabetic");
    Ok(size.px(layout.height_css()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Sans-serif at about 0.55 em per character, CSS px.
    fn approx(s: &str, font: f64) -> f64 {
        s.chars().count() as f64 * 0.55 * font
    }

    #[test]
    fn a_short_caption_stays_on_one_line_at_full_size() {
        let c = layout_caption("Accelerometer (m/s^2), last 10 s", 348.0, &approx);
        // 32 characters at 14 px: 246 px.
        assert_eq!(c.font_css_px, 14.0);
        assert_eq!(c.lines, ["Accelerometer (m/s^2), last 10 s"]);
        assert_eq!(c.height_css(), 17.5);
    }

    #[test]
    fn a_caption_slightly_too_wide_shrinks_to_12_px() {
        // 50 characters: 385 px at 14, 330 px at 12, in 348 px.
        let text = "Fig. 6.3 gyrometer rate about x over the whole run";
        assert_eq!(text.len(), 50);
        let c = layout_caption(text, 348.0, &approx);
        assert_eq!((c.font_css_px, c.lines.len()), (12.0, 1));
    }

    #[test]
    fn a_long_caption_wraps_at_12_px_on_a_phone_and_not_on_a_desktop() {
        let text = "Norm of the accelerometer, before (pale) and after: 1 g when still (m/s^2)";
        // 74 characters: 488 px at 12 px; a phone plot has 348 px (52 characters), a desktop one 600.
        let phone = layout_caption(text, 348.0, &approx);
        assert_eq!(phone.font_css_px, 12.0);
        assert_eq!(
            phone.lines,
            [
                "Norm of the accelerometer, before (pale) and after:",
                "1 g when still (m/s^2)"
            ]
        );
        for l in &phone.lines {
            assert!(approx(l, 12.0) <= 348.0, "{l}");
        }
        assert_eq!(phone.height_css(), 30.0);
        let desk = layout_caption(text, 600.0, &approx);
        assert_eq!((desk.font_css_px, desk.lines.len()), (14.0, 1));
    }

    #[test]
    fn a_word_wider_than_the_line_gets_its_own_line() {
        let w = |s: &str| s.len() as f64;
        assert_eq!(
            wrap("a bb verylongword c", 5.0, &w),
            ["a bb", "verylongword", "c"]
        );
        assert!(wrap("   ", 5.0, &w).is_empty());
    }
}
