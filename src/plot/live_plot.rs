//! A live time-series plot cheap enough to redraw on every animation frame.
//!
//! A full plotters chart costs milliseconds, most of it in laying out text: plotters measures every
//! caption, tick label and legend entry by adding a `<span>` to the page and reading its size, which forces
//! a layout of the whole document each time. So the plot is split in two:
//! - the **background** (white, caption, mesh, tick labels, "waiting for data") is drawn by plotters once
//!   on an offscreen canvas, and again only when its key changes (canvas size or scale, y range);
//! - each frame composites in wasm (`super::raster`): a copy of the background's pixels, the traces as one
//!   vertical run of pixels per column from the min to the max (in the background chart's pixel mapping),
//!   and the legend (drawn once per set of layers) on top; one `putImageData` hands the frame to the canvas.
//!
//! The x axis is relative, "s ago" over a fixed `-window..0`, and the y range sticks to nice bounds
//! (`super::sticky_range`), so the background is reused on nearly every frame.

use plotters::coord::CoordTranslate;
use wasm_bindgen::{Clamped, JsCast};
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement, ImageData};

use super::decimate::{value_range, MinMaxBuffer};
use super::plot_size::{PlotSize, LEGEND_FONT_CSS_PX, LEGEND_ROW_CSS_PX, TICK_FONT_CSS_PX};
use super::raster::{PixelRect, Rgba};
use super::resize::{mark_font, size_of};
use super::sticky_range::StickyRange;
use super::ticks::{tick_decimals, tick_label};
use super::time_series::{
    draw_axes, draw_err, root_of, LayerStyle, PlotError, CHANNEL_COLORS, X_LABELS, Y_LABELS,
};

/// Pixel mapping of a chart's plotting area: data (relative s, the unit) to canvas pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotArea {
    /// Pixel of (x.0, y.0), the lower left corner of the data range.
    pub px0: (f64, f64),
    /// Pixel of (x.1, y.1), the upper right corner.
    pub px1: (f64, f64),
    /// x range, s.
    pub x: (f64, f64),
    /// y range (the plot's unit).
    pub y: (f64, f64),
}

impl PlotArea {
    /// Canvas pixel of data point (`x` s, `y` unit); linear between the corners, as plotters maps.
    pub fn map(&self, x: f64, y: f64) -> (f64, f64) {
        let fx = (x - self.x.0) / (self.x.1 - self.x.0);
        let fy = (y - self.y.0) / (self.y.1 - self.y.0);
        (
            self.px0.0 + fx * (self.px1.0 - self.px0.0),
            self.px0.1 + fy * (self.px1.1 - self.px0.1),
        )
    }

    /// The plotting area as (left, top, width, height) pixels.
    pub fn rect(&self) -> (f64, f64, f64, f64) {
        let (l, r) = (self.px0.0.min(self.px1.0), self.px0.0.max(self.px1.0));
        let (t, b) = (self.px0.1.min(self.px1.1), self.px0.1.max(self.px1.1));
        (l, t, r - l + 1.0, b - t + 1.0)
    }
}

/// The pixels a trace lights in one pixel column: x is the column's left edge, top <= bottom (canvas
/// rows grow downwards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ColumnSpan {
    pub x: f64,
    pub top: f64,
    pub bottom: f64,
}

fn area_columns(area: &PlotArea) -> usize {
    area.rect().2.max(1.0) as usize + 2
}

/// Turns min/max points (`x` s, min, max) into one vertical span per pixel column, drawn as filled
/// rectangles instead of a stroked polyline: it lights the same pixels (every column from the min to the
/// max, joined to the previous column) and costs the browser's rasteriser far less than a stroke of
/// 1200 anti-aliased segments. Points older than `x_min` are skipped; columns without data between two
/// points (a slow stream) get the straight line between the points' middles.
pub fn column_spans(
    points: impl Iterator<Item = (f64, f64, f64)>,
    area: &PlotArea,
    x_min: f64,
    out: &mut Vec<ColumnSpan>,
) {
    out.clear();
    // Raw extents per column first (several points can share a column).
    let mut cols: Vec<(f64, f64, f64)> = Vec::with_capacity(area_columns(area));
    for (x, lo, hi) in points {
        if x < x_min || !(lo.is_finite() && hi.is_finite()) {
            continue;
        }
        let (px, y_lo) = area.map(x, lo);
        let (_, y_hi) = area.map(x, hi);
        let col = px.floor();
        let (top, bottom) = (y_lo.min(y_hi), y_lo.max(y_hi));
        match cols.last_mut() {
            Some(c) if c.0 == col => {
                c.1 = c.1.min(top);
                c.2 = c.2.max(bottom);
            }
            _ => cols.push((col, top, bottom)),
        }
    }
    let mut prev: Option<(f64, f64, f64)> = None;
    for &(col, top, bottom) in &cols {
        if let Some((pc, pt, pb)) = prev {
            let gap = col - pc;
            if gap > 1.0 {
                let (pm, cm) = ((pt + pb) / 2.0, (top + bottom) / 2.0);
                let y_at = |f: f64| pm + f.clamp(0.0, 1.0) * (cm - pm);
                // Column j carries the segment's piece from (j - pc - 1) / gap to (j - pc) / gap, so the
                // columns share their end points.
                let mut j = pc + 1.0;
                while j < col {
                    let (a, b) = (y_at((j - pc - 1.0) / gap), y_at((j - pc) / gap));
                    out.push(ColumnSpan {
                        x: j,
                        top: a.min(b),
                        bottom: a.max(b),
                    });
                    j += 1.0;
                }
                let last = y_at(1.0 - 1.0 / gap);
                out.push(ColumnSpan {
                    x: col,
                    top: top.min(last),
                    bottom: bottom.max(last),
                });
            } else {
                // Touch the previous column so the trace has no vertical breaks.
                out.push(ColumnSpan {
                    x: col,
                    top: top.min(pb),
                    bottom: bottom.max(pt),
                });
            }
        } else {
            out.push(ColumnSpan {
                x: col,
                top,
                bottom,
            });
        }
        prev = Some((col, top, bottom));
    }
}

/// One set of channels on a live plot, read straight from its decimated buffer.
pub struct LiveLayer<'a, const N: usize> {
    /// Appended to each channel name in the legend ("raw", "calibrated"); empty for a single layer.
    pub name: &'a str,
    pub style: LayerStyle,
    pub buffer: &'a MinMaxBuffer<N>,
}

/// What the background was drawn for: a new key means a new background.
#[derive(Debug, Clone, PartialEq)]
struct BackgroundKey {
    /// The canvas's backing store and scale (`super::resize`).
    size: PlotSize,
    /// `None`: no data ("waiting for data" on a -1..1 axis).
    y: Option<(f64, f64)>,
}

struct Background {
    key: BackgroundKey,
    /// The offscreen canvas plotters draws on (kept for the next redraw of the same size).
    canvas: HtmlCanvasElement,
    pixels: Rgba,
    area: PlotArea,
}

struct Legend {
    /// Label and style of every entry, and the scale it was drawn at.
    key: (Vec<(String, LayerStyle)>, f64),
    pixels: Rgba,
}

/// A live plot of `N` channels over the last `window_s` seconds; keep one per canvas and call
/// [`LivePlot::draw`] on each animation frame.
pub struct LivePlot<const N: usize> {
    title: &'static str,
    unit: &'static str,
    channels: [&'static str; N],
    window_s: f64,
    y: StickyRange,
    background: Option<Background>,
    legend: Option<Legend>,
    /// The frame being composited (reused allocation).
    frame: Rgba,
    /// The canvas the whole frame was last handed to, and the background it held (its redraw number):
    /// while both hold, only the plotting area changes from frame to frame, and only it is handed over.
    shown: Option<(HtmlCanvasElement, u64)>,
    spans: Vec<ColumnSpan>,
    /// Backgrounds drawn so far (cache misses).
    redraws: u64,
    /// When the text alternative was last set, ms (it is read, not watched: once a second).
    alt_at_ms: f64,
}

fn offscreen(width: u32, height: u32) -> Result<HtmlCanvasElement, PlotError> {
    let canvas: HtmlCanvasElement = web_sys::window()
        .and_then(|w| w.document())
        .and_then(|d| d.create_element("canvas").ok())
        .and_then(|e| e.dyn_into().ok())
        .ok_or(PlotError::NoContext)?;
    canvas.set_width(width);
    canvas.set_height(height);
    Ok(canvas)
}

fn context_of(canvas: &HtmlCanvasElement) -> Result<CanvasRenderingContext2d, PlotError> {
    super::context::context_2d(canvas).ok_or(PlotError::NoContext)
}

fn pixels_of(ctx: &CanvasRenderingContext2d, width: u32, height: u32) -> Result<Rgba, PlotError> {
    let data = ctx
        .get_image_data(0, 0, width as i32, height as i32)
        .map_err(draw_err)?
        .data()
        .0;
    Rgba::from_data(width as usize, height as usize, data).ok_or_else(|| {
        PlotError::Draw("the canvas returned a pixel buffer of the wrong size".into())
    })
}

/// Colour and width (device px at `size`'s scale) of a channel's trace.
fn trace_of(style: LayerStyle, ch: usize, size: &PlotSize) -> ([u8; 3], u32) {
    let (c, w) = style.trace(CHANNEL_COLORS[ch % CHANNEL_COLORS.len()], size);
    ([c.0, c.1, c.2], w)
}

impl<const N: usize> LivePlot<N> {
    pub fn new(
        title: &'static str,
        unit: &'static str,
        channels: [&'static str; N],
        window_s: f64,
    ) -> Self {
        LivePlot {
            title,
            unit,
            channels,
            window_s,
            // Five tick intervals; shrink after 1.5 s (90 frames at 60 Hz) of using less than half the axis.
            y: StickyRange::new(5, 90),
            background: None,
            legend: None,
            frame: Rgba::default(),
            shown: None,
            spans: Vec::new(),
            redraws: 0,
            alt_at_ms: f64::NEG_INFINITY,
        }
    }

    /// The pixel mapping of the last drawn frame (`None` before the first draw).
    pub fn area(&self) -> Option<PlotArea> {
        self.background.as_ref().map(|b| b.area)
    }

    /// Backgrounds drawn so far: one per change of size or y range, not one per frame.
    pub fn background_redraws(&self) -> u64 {
        self.redraws
    }

    fn ensure_background(&mut self, key: BackgroundKey) -> Result<(), PlotError> {
        if self.background.as_ref().map(|b| &b.key) == Some(&key) {
            return Ok(());
        }
        let size = key.size;
        let canvas = match self.background.take() {
            Some(b) if (b.key.size.width, b.key.size.height) == (size.width, size.height) => {
                b.canvas
            }
            _ => offscreen(size.width, size.height)?,
        };
        let x = (-self.window_s, 0.0);
        let y = key.y.unwrap_or((-1.0, 1.0));
        let (p0, p1) = {
            let (root, ctx) = root_of(&canvas)?;
            let caption = format!(
                "{} ({}), last {:.0} s",
                self.title, self.unit, self.window_s
            );
            // As many decimals as the tick step needs (steps of 0.05 -> 2, of 5 -> 0).
            let dx = tick_decimals(x.0, x.1, X_LABELS);
            let dy = tick_decimals(y.0, y.1, Y_LABELS);
            let chart = draw_axes(
                &root,
                &ctx,
                &size,
                &caption,
                x,
                y,
                &|t| format!("{} s", tick_label(*t, dx)),
                &|v| tick_label(*v, dy),
            )?;
            let spec = chart.as_coord_spec();
            let corners = (spec.translate(&(x.0, y.0)), spec.translate(&(x.1, y.1)));
            root.present().map_err(draw_err)?;
            corners
        };
        let ctx = context_of(&canvas)?;
        if key.y.is_none() {
            ctx.set_font(&size.font(14.0));
            ctx.set_fill_style_str("rgb(0,0,0)");
            ctx.set_text_align("center");
            ctx.fill_text(
                "waiting for data",
                f64::from(size.width) / 2.0,
                f64::from(size.height) / 2.0,
            )
            .map_err(draw_err)?;
            ctx.set_text_align("start");
        }
        let pixels = pixels_of(&ctx, size.width, size.height)?;
        self.redraws += 1;
        self.background = Some(Background {
            key,
            canvas,
            pixels,
            area: PlotArea {
                px0: (f64::from(p0.0), f64::from(p0.1)),
                px1: (f64::from(p1.0), f64::from(p1.1)),
                x,
                y,
            },
        });
        Ok(())
    }

    fn ensure_legend(
        &mut self,
        entries: Vec<(String, LayerStyle)>,
        max_w: f64,
        size: &PlotSize,
    ) -> Result<(), PlotError> {
        let key = (entries, size.scale);
        if self.legend.as_ref().map(|l| &l.key) == Some(&key) {
            return Ok(());
        }
        let entries = &key.0;
        let font = size.font(LEGEND_FONT_CSS_PX);
        let row_px = size.px(LEGEND_ROW_CSS_PX);
        let (pad, swatch, gap) = (size.px(4.0), size.px(14.0), size.px(4.0));
        // Lay the entries out in rows as wide as the plotting area allows.
        let probe = offscreen(1, 1)?;
        let pctx = context_of(&probe)?;
        pctx.set_font(&font);
        let mut rows: Vec<Vec<(usize, f64)>> = vec![Vec::new()];
        let mut x = pad;
        let mut width = 0.0f64;
        for (i, (label, _)) in entries.iter().enumerate() {
            let w =
                swatch + gap + pctx.measure_text(label).map_err(draw_err)?.width() + size.px(10.0);
            let row_used = rows.last().is_some_and(|r| !r.is_empty());
            if x + w > max_w && row_used {
                rows.push(Vec::new());
                x = pad;
            }
            if let Some(r) = rows.last_mut() {
                r.push((i, x));
            }
            x += w;
            width = width.max(x);
        }
        let (w, h) = (
            width.ceil() as u32,
            (rows.len() as f64 * row_px + size.px(4.0)).ceil() as u32,
        );
        let canvas = offscreen(w, h)?;
        let ctx = context_of(&canvas)?;
        ctx.set_fill_style_str("rgba(255,255,255,0.8)");
        ctx.fill_rect(0.0, 0.0, f64::from(w), f64::from(h));
        let border = f64::from(size.px_u(1.0));
        ctx.set_stroke_style_str("rgb(200,200,200)");
        ctx.set_line_width(border);
        ctx.stroke_rect(
            border / 2.0,
            border / 2.0,
            f64::from(w) - border,
            f64::from(h) - border,
        );
        ctx.set_font(&font);
        ctx.set_text_baseline("middle");
        for (r, row) in rows.iter().enumerate() {
            let y = size.px(2.0) + (r as f64 + 0.5) * row_px;
            for &(i, x) in row {
                let (label, style) = &entries[i];
                let (rgb, lw) = trace_of(*style, i % N.max(1), size);
                ctx.set_fill_style_str(&format!("rgb({},{},{})", rgb[0], rgb[1], rgb[2]));
                ctx.fill_rect(x, (y - f64::from(lw) / 2.0).round(), swatch, f64::from(lw));
                ctx.set_fill_style_str("rgb(0,0,0)");
                ctx.fill_text(label, x + swatch + gap, y)
                    .map_err(draw_err)?;
            }
        }
        let pixels = pixels_of(&ctx, w, h)?;
        self.legend = Some(Legend { key, pixels });
        Ok(())
    }

    /// Draws `layers` (oldest sample on the left, newest at 0 s) on `canvas`. The time reference is the
    /// end of the first layer's newest bucket. An empty plot shows its axes and "waiting for data".
    pub fn draw(
        &mut self,
        canvas: &HtmlCanvasElement,
        layers: &[LiveLayer<N>],
    ) -> Result<(), PlotError> {
        let t_end = layers
            .first()
            .and_then(|l| l.buffer.time_range())
            .map(|(_, t1)| t1);
        let data = t_end.and_then(|_| value_range(layers.iter().flat_map(|l| l.buffer.buckets())));
        // The backing store and scale cached on the canvas by the resize observer: no layout read here.
        let size = size_of(canvas);
        let key = BackgroundKey {
            size,
            y: self.y.update(data),
        };
        let before = self.redraws;
        self.ensure_background(key)?;
        if self.redraws != before {
            mark_font(canvas, &size, TICK_FONT_CSS_PX);
        }
        let Some(bg) = self.background.as_ref() else {
            return Err(PlotError::NoContext);
        };
        let area = bg.area;
        let (l, t, w, h) = area.rect();
        // The plotting area's pixels (traces, legend); the rest is the background's, unchanged.
        let dirty = PixelRect {
            x0: l.floor() as i64,
            y0: t.floor() as i64,
            x1: (l + w).ceil() as i64,
            y1: (t + h).ceil() as i64,
        };
        let whole = !matches!(&self.shown, Some((c, n)) if c == canvas && *n == self.redraws);
        if whole {
            self.frame.copy_from(&bg.pixels);
        } else {
            self.frame.copy_rect_from(&bg.pixels, dirty);
        }
        if let (Some(t_end), Some(_)) = (t_end, data) {
            let clip = PixelRect {
                x0: l as i64,
                y0: t as i64,
                x1: (l + w) as i64,
                y1: (t + h) as i64,
            };
            for layer in layers {
                for ch in 0..N {
                    let (rgb, lw) = trace_of(layer.style, ch, &size);
                    column_spans(
                        layer
                            .buffer
                            .buckets()
                            .map(|b| (b.t_s - t_end, b.min[ch], b.max[ch])),
                        &area,
                        -self.window_s - layer.buffer.bucket_s(),
                        &mut self.spans,
                    );
                    let half = f64::from(lw) / 2.0;
                    for sp in &self.spans {
                        self.frame.fill_column(
                            sp.x,
                            lw,
                            sp.top - half,
                            sp.bottom + half,
                            rgb,
                            clip,
                        );
                    }
                }
            }
            let legend_key: Vec<(String, LayerStyle)> = layers
                .iter()
                .flat_map(|layer| {
                    self.channels.iter().map(move |c| {
                        let label = if layer.name.is_empty() {
                            (*c).to_string()
                        } else {
                            format!("{c} {}", layer.name)
                        };
                        (label, layer.style)
                    })
                })
                .collect();
            self.ensure_legend(legend_key, w - size.px(12.0), &size)?;
            if let Some(lg) = &self.legend {
                self.frame.blend(
                    &lg.pixels,
                    (l + size.px(6.0)) as i64,
                    (t + size.px(4.0)) as i64,
                );
            }
        }
        let img = ImageData::new_with_u8_clamped_array_and_sh(
            Clamped(&self.frame.data[..]),
            self.frame.width as u32,
            self.frame.height as u32,
        )
        .map_err(draw_err)?;
        let ctx = context_of(canvas)?;
        if whole {
            ctx.put_image_data(&img, 0, 0).map_err(draw_err)?;
            self.shown = Some((canvas.clone(), self.redraws));
        } else {
            ctx.put_image_data_with_dirty_x_and_dirty_y_and_dirty_width_and_dirty_height(
                &img,
                0,
                0,
                dirty.x0 as i32,
                dirty.y0 as i32,
                (dirty.x1 - dirty.x0) as i32,
                (dirty.y1 - dirty.y0) as i32,
            )
            .map_err(draw_err)?;
        }
        let now = js_sys::Date::now();
        if now - self.alt_at_ms >= 1000.0 {
            self.alt_at_ms = now;
            // The solid layer (calibrated when a calibration is active) is what the user reads.
            let main = layers
                .iter()
                .rev()
                .find(|l| l.style == LayerStyle::Solid)
                .or(layers.first());
            let caption = format!(
                "{} ({}), last {:.0} s",
                self.title, self.unit, self.window_s
            );
            let text = match main {
                Some(l) => super::alt_text::series_alt(&caption, self.channels, l.buffer.buckets()),
                None => format!("{caption}: no data yet"),
            };
            super::alt_text::set_alt(canvas, &text);
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_area_maps_corners_and_midpoints_linearly() {
        // As plotters maps a 600 x 150 px area: x to the right, y upwards (pixel rows grow downwards).
        let a = PlotArea {
            px0: (58.0, 172.0),
            px1: (658.0, 22.0),
            x: (-10.0, 0.0),
            y: (-5.0, 15.0),
        };
        assert_eq!(a.map(-10.0, -5.0), (58.0, 172.0));
        assert_eq!(a.map(0.0, 15.0), (658.0, 22.0));
        assert_eq!(a.map(-5.0, 5.0), (358.0, 97.0));
        // 9.81 m/s^2 sits 14.81 / 20 of the way up.
        let (_, y) = a.map(-1.0, 9.81);
        assert!((y - (172.0 - 150.0 * 14.81 / 20.0)).abs() < 1e-9);
        assert_eq!(a.rect(), (58.0, 22.0, 601.0, 151.0));
    }

    /// 100 px wide over -10..0 s (10 px per s), 100 px tall over 0..100 (1 px per unit), y up.
    const AREA: PlotArea = PlotArea {
        px0: (0.0, 100.0),
        px1: (100.0, 0.0),
        x: (-10.0, 0.0),
        y: (0.0, 100.0),
    };

    #[test]
    fn spans_hold_each_columns_extremes_and_join_the_neighbours() {
        let mut out = Vec::new();
        // Two points in column 10 (merged), then a jump up in column 11, then one too old to show.
        let pts = [
            (-9.0, 40.0, 50.0),
            (-8.95, 45.0, 55.0),
            (-8.85, 80.0, 90.0),
            (-20.0, 0.0, 100.0),
        ];
        column_spans(pts.into_iter(), &AREA, -10.1, &mut out);
        assert_eq!(out.len(), 2, "{out:?}");
        let close = |s: ColumnSpan, x: f64, top: f64, bottom: f64| {
            s.x == x && (s.top - top).abs() < 1e-9 && (s.bottom - bottom).abs() < 1e-9
        };
        assert!(close(out[0], 10.0, 45.0, 60.0), "{out:?}");
        // Column 11 lights 10..20 (values 80..90) and reaches down to the previous column's top (45).
        assert!(close(out[1], 11.0, 10.0, 45.0), "{out:?}");
        // NaN points are skipped, not drawn.
        column_spans([(-5.0, f64::NAN, 1.0)].into_iter(), &AREA, -10.1, &mut out);
        assert!(out.is_empty());
    }

    #[test]
    fn a_slow_stream_gets_straight_lines_between_its_points() {
        let mut out = Vec::new();
        // 1 Hz: points 10 columns apart, value 0 then 50.
        column_spans(
            [(-5.0, 0.0, 0.0), (-4.0, 50.0, 50.0)].into_iter(),
            &AREA,
            -10.1,
            &mut out,
        );
        assert_eq!(out.len(), 11, "{out:?}");
        let xs: Vec<f64> = out.iter().map(|s| s.x).collect();
        assert_eq!(xs, (50..=60).map(f64::from).collect::<Vec<_>>());
        // Every column between covers the line y = 100 - 5 (x - 50) over its width, joined without holes.
        for w in out.windows(2) {
            let joined = w[1].top <= w[0].bottom + 1e-9 && w[1].bottom >= w[0].top - 1e-9;
            assert!(joined, "{w:?}");
        }
        // Column 55 carries the line from 4/10 to 5/10 of the way: values 20..25, pixels 75..80.
        let mid = out[5];
        assert!(
            (mid.top - 75.0).abs() < 1e-9 && (mid.bottom - 80.0).abs() < 1e-9,
            "{mid:?}"
        );
        assert!((out[10].top - 50.0).abs() < 1e-9 && (out[10].bottom - 55.0).abs() < 1e-9);
    }
}
