//! Time series and x-y plots drawn with plotters on an HTML `<canvas>` (plotters-canvas backend).
//!
//! The input is always decimated first (`super::decimate`): one min/max bucket per pixel column, so a
//! redraw costs O(width) whatever the sample rate. Each channel is drawn as one polyline that visits the
//! min and the max of every column, which is exactly what a full-resolution trace would light up.
//!
//! Every plot is drawn at its canvas's backing size (`super::resize`: the displayed size times
//! devicePixelRatio) with fonts, line widths and margins in CSS px times the canvas's scale
//! (`super::plot_size::PlotSize`).

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters_canvas::CanvasBackend;
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement};

use super::caption::draw_caption;
use super::decimate::{value_range, Bucket};
use super::legend_layout::{layout, RowWidths};
use super::plot_size::{
    labels_along, PlotSize, LEGEND_FONT_CSS_PX, LEGEND_ROW_CSS_PX, TICK_FONT_CSS_PX,
};
use super::resize::{mark_font, size_of};
use super::ticks::{tick_decimals, tick_label};

/// Colours of the x, y and z channels (and of a fourth, e.g. a norm).
pub const CHANNEL_COLORS: [RGBColor; 4] = [
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(31, 119, 180),
    RGBColor(120, 120, 120),
];

/// How a layer of traces is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LayerStyle {
    /// Full colour, 2 CSS px: the main data (calibrated when a calibration is active).
    Solid,
    /// Pale, 1 CSS px: the data it is compared against (raw data under calibrated data, measured vs
    /// predicted).
    Faint,
}

impl LayerStyle {
    /// The trace's colour for `base` and its width in device px at `size`'s scale.
    pub(crate) fn trace(self, base: RGBColor, size: &PlotSize) -> (RGBColor, u32) {
        match self {
            LayerStyle::Solid => (base, size.px_u(2.0)),
            LayerStyle::Faint => (pale(base), size.px_u(1.0)),
        }
    }
}

/// One set of `N` channels on a plot.
pub struct Layer<'a, const N: usize> {
    /// What the layer is, appended to each channel name in the legend ("raw", "calibrated").
    pub name: &'a str,
    pub style: LayerStyle,
    pub buckets: &'a [Bucket<N>],
}

/// What a plot shows.
pub struct SeriesSpec<'a, const N: usize> {
    pub title: &'a str,
    /// Unit of the y axis ("m/s^2", "rad/s", "uT", "degC", "m").
    pub unit: &'a str,
    /// Channel names ("x", "y", "z").
    pub channels: [&'a str; N],
    /// Fixed x range, s; `None` fits the data.
    pub x_range: Option<(f64, f64)>,
}

/// Why a plot could not be drawn (the canvas is gone or has no 2D context).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlotError {
    #[error("this browser gave no 2D drawing context for the plot canvas; reload the page")]
    NoContext,
    #[error("the plot could not be drawn: {0}")]
    Draw(String),
}

pub(crate) fn draw_err<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError::Draw(format!("{e:?}"))
}

pub(crate) fn pale(c: RGBColor) -> RGBColor {
    let mix = |v: u8| ((v as u16 + 2 * 255) / 3) as u8;
    RGBColor(mix(c.0), mix(c.1), mix(c.2))
}

/// A white drawing area over the whole of `canvas`, and the canvas's 2D context (created with
/// `willReadFrequently` before plotters asks for it, `super::context`).
pub(crate) fn root_of(
    canvas: &HtmlCanvasElement,
) -> Result<(DrawingArea<CanvasBackend, Shift>, CanvasRenderingContext2d), PlotError> {
    let ctx = super::context::context_2d(canvas).ok_or(PlotError::NoContext)?;
    let backend = CanvasBackend::with_canvas_object(canvas.clone()).ok_or(PlotError::NoContext)?;
    let root = backend.into_drawing_area();
    root.fill(&WHITE).map_err(draw_err)?;
    Ok((root, ctx))
}

/// A line style of `css_px` CSS px in `color`.
fn line(color: RGBColor, css_px: f64, size: &PlotSize) -> ShapeStyle {
    color.stroke_width(size.px_u(css_px))
}

/// The tick-label font at `size`'s scale.
fn tick_font(size: &PlotSize) -> FontDesc<'static> {
    ("sans-serif", size.px(TICK_FONT_CSS_PX)).into_font()
}

/// "waiting for data" in the middle of an empty plot.
fn draw_waiting(
    root: &DrawingArea<CanvasBackend, Shift>,
    size: &PlotSize,
) -> Result<(), PlotError> {
    let style = ("sans-serif", size.px(14.0))
        .into_font()
        .into_text_style(root)
        .pos(Pos::new(HPos::Center, VPos::Center));
    root.draw(&Text::new(
        "waiting for data",
        (size.width as i32 / 2, size.height as i32 / 2),
        style,
    ))
    .map_err(draw_err)
}

/// Pads a value range so flat signals still get a visible axis.
fn padded(lo: f64, hi: f64) -> (f64, f64) {
    let span = hi - lo;
    let pad = if span > 1e-9 {
        span * 0.08
    } else {
        lo.abs().max(1.0) * 0.05
    };
    (lo - pad, hi + pad)
}

/// At most this many tick labels on a time-series chart's x axis (time) and y axis.
pub(crate) const X_LABELS: usize = 6;
pub(crate) const Y_LABELS: usize = 5;
/// The legend of the labelled series, upper left on a pale box (every chart draws it alike).
fn draw_legend(
    chart: &mut ChartContext<'_, CanvasBackend, Cartesian2d<RangedCoordf64, RangedCoordf64>>,
    size: &PlotSize,
) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.75))
        .border_style(line(RGBColor(200, 200, 200), 1.0, size))
        .label_font(("sans-serif", size.px(LEGEND_FONT_CSS_PX)))
        .legend_area_size(size.px_i(22.0))
        .margin(size.px_i(8.0))
        .draw()
        .map_err(draw_err)
}

/// One layer's line of a time-series legend: its name ("measured", "calibrated"; empty for a single layer)
/// and its channels' names, colours and line widths (device px).
struct LegendRow<'a> {
    name: &'a str,
    entries: Vec<(&'a str, RGBColor, u32)>,
}

/// A time series' legend, drawn on the canvas at the plotting area's upper left (`at`, device px) on a
/// pale box, laid out by `legend_layout` (one line per layer, its name then its channels, wrapped to
/// `max_w`, device px). plotters' legend gave every series a line of its own: six of them covered half of
/// a plot on a phone. The caller saves and restores the context's state (font, alignment, colours).
fn draw_row_legend(
    ctx: &CanvasRenderingContext2d,
    size: &PlotSize,
    rows: &[LegendRow],
    at: (f64, f64),
    max_w: f64,
) -> Result<(), PlotError> {
    let row_px = size.px(LEGEND_ROW_CSS_PX);
    let (margin, pad, swatch, gap, space) = (
        size.px(8.0),
        size.px(6.0),
        size.px(14.0),
        size.px(4.0),
        size.px(10.0),
    );
    ctx.set_font(&size.font(LEGEND_FONT_CSS_PX));
    ctx.set_text_align("left");
    let text_w = |t: &str| ctx.measure_text(t).map(|m| m.width()).map_err(draw_err);
    let mut widths = Vec::with_capacity(rows.len());
    for row in rows {
        let name = if row.name.is_empty() {
            0.0
        } else {
            text_w(row.name)? + space
        };
        let mut entries = Vec::with_capacity(row.entries.len());
        for (label, _, _) in &row.entries {
            entries.push(swatch + gap + text_w(label)? + space);
        }
        widths.push(RowWidths { name, entries });
    }
    let l = layout(&widths, pad, (max_w - 2.0 * margin).max(swatch * 4.0));
    let (x0, y0) = (at.0 + margin, at.1 + margin);
    let h = l.lines as f64 * row_px + size.px(4.0);
    let w = l.width - space + pad;
    ctx.set_fill_style_str("rgba(255,255,255,0.8)");
    ctx.fill_rect(x0, y0, w, h);
    let border = f64::from(size.px_u(1.0));
    ctx.set_stroke_style_str("rgb(200,200,200)");
    ctx.set_line_width(border);
    ctx.stroke_rect(x0 + border / 2.0, y0 + border / 2.0, w - border, h - border);
    ctx.set_text_baseline("middle");
    let y_of = |line: usize| y0 + size.px(2.0) + (line as f64 + 0.5) * row_px;
    for (r, row) in rows.iter().enumerate() {
        if !row.name.is_empty() {
            let (line, x) = l.names[r];
            ctx.set_fill_style_str("rgb(90,90,90)");
            ctx.fill_text(row.name, x0 + x, y_of(line))
                .map_err(draw_err)?;
        }
        for (&(label, c, lw), &(line, x)) in row.entries.iter().zip(&l.entries[r]) {
            let (x, y, lw) = (x0 + x, y_of(line), f64::from(lw));
            ctx.set_fill_style_str(&format!("rgb({},{},{})", c.0, c.1, c.2));
            ctx.fill_rect(x, (y - lw / 2.0).round(), swatch, lw);
            ctx.set_fill_style_str("rgb(0,0,0)");
            ctx.fill_text(label, x + swatch + gap, y)
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// A legend entry's line sample, 14 CSS px long.
fn legend_line(
    style: ShapeStyle,
    size: &PlotSize,
) -> impl Fn((i32, i32)) -> PathElement<(i32, i32)> {
    let len = size.px_i(14.0);
    move |(x, y)| PathElement::new(vec![(x, y), (x + len, y)], style)
}

/// At most this many tick labels on each axis of a path chart, each needing this many CSS px across.
const PATH_LABELS: usize = 10;
const PATH_LABEL_CSS_PX: f64 = 50.0;

/// CSS px a time-series x tick label ("-10.5 s") needs, gap included.
const X_LABEL_CSS_PX: f64 = 50.0;
/// CSS px a tick label needs vertically, gap included.
const Y_LABEL_CSS_PX: f64 = 24.0;

/// A time-series chart on `root` (`ctx` its context, `size` its size): caption (wrapped to the width),
/// mesh with tick labels, over `x` (s) and `y` (the unit). Shared by [`draw_series`] and the live plots'
/// cached background (`super::live_plot`), so both look the same.
#[allow(clippy::too_many_arguments)]
pub(crate) fn draw_axes<'a>(
    root: &DrawingArea<CanvasBackend, Shift>,
    ctx: &CanvasRenderingContext2d,
    size: &PlotSize,
    caption: &str,
    x: (f64, f64),
    y: (f64, f64),
    x_label: &dyn Fn(&f64) -> String,
    y_label: &dyn Fn(&f64) -> String,
) -> Result<ChartContext<'a, CanvasBackend, Cartesian2d<RangedCoordf64, RangedCoordf64>>, PlotError>
{
    let margin = 6.0;
    let caption_px = draw_caption(ctx, size, caption, margin)?;
    let (x_area, y_area) = (24.0, 52.0);
    let mut chart = ChartBuilder::on(root)
        .margin(size.px_i(margin))
        .margin_top(size.px_i(2.0 * margin) + caption_px.round() as i32)
        // Room for half of the last x tick label ("0 s"), which sits on the right edge.
        .margin_right(size.px_i(16.0))
        .x_label_area_size(size.px_i(x_area))
        .y_label_area_size(size.px_i(y_area))
        .build_cartesian_2d(x.0..x.1, y.0..y.1)
        .map_err(draw_err)?;
    let plot_w = size.css_width() - y_area - 22.0;
    let plot_h = size.css_height() - x_area - 3.0 * margin - caption_px / size.scale;
    chart
        .configure_mesh()
        .x_labels(labels_along(plot_w, X_LABEL_CSS_PX, X_LABELS))
        .y_labels(labels_along(plot_h, Y_LABEL_CSS_PX, Y_LABELS))
        // Bold grid lines only: the light ones cost dozens of canvas strokes per redraw.
        .max_light_lines(0)
        .light_line_style(line(RGBColor(238, 238, 238), 1.0, size))
        .bold_line_style(line(RGBColor(220, 220, 220), 1.0, size))
        .axis_style(line(BLACK, 1.0, size))
        .set_all_tick_mark_size(size.px_i(4.0))
        .label_style(tick_font(size))
        .x_label_formatter(x_label)
        .y_label_formatter(y_label)
        .draw()
        .map_err(draw_err)?;
    Ok(chart)
}

/// Draws `layers` of `N`-channel min/max buckets against time. An empty plot shows its axes and
/// "waiting for data" so the user knows the plot is alive.
pub fn draw_series<const N: usize>(
    canvas: &HtmlCanvasElement,
    spec: &SeriesSpec<N>,
    layers: &[Layer<N>],
) -> Result<(), PlotError> {
    let size = size_of(canvas);
    let (root, ctx) = root_of(canvas)?;
    let all = layers.iter().flat_map(|l| l.buckets.iter());
    let (lo, hi) = value_range(all)
        .map(|(a, b)| padded(a, b))
        .unwrap_or((-1.0, 1.0));
    let (t0, t1) = spec
        .x_range
        .or_else(|| {
            let t0 = layers
                .iter()
                .filter_map(|l| l.buckets.first())
                .map(|b| b.t_s)
                .fold(f64::INFINITY, f64::min);
            let t1 = layers
                .iter()
                .filter_map(|l| l.buckets.last())
                .map(|b| b.t_s)
                .fold(f64::NEG_INFINITY, f64::max);
            (t0.is_finite() && t1 > t0).then_some((t0, t1))
        })
        .unwrap_or((0.0, 1.0));
    let caption = format!("{} ({})", spec.title, spec.unit);
    let (dx, dy) = (
        tick_decimals(t0, t1, X_LABELS),
        tick_decimals(lo, hi, Y_LABELS),
    );
    let x_label = |t: &f64| format!("{} s", tick_label(*t, dx));
    let y_label = |v: &f64| tick_label(*v, dy);
    let mut chart = draw_axes(
        &root,
        &ctx,
        &size,
        &caption,
        (t0, t1),
        (lo, hi),
        &x_label,
        &y_label,
    )?;
    let mut any = false;
    let mut legend = Vec::new();
    for layer in layers {
        let mut row = LegendRow {
            name: layer.name,
            entries: Vec::new(),
        };
        for ch in 0..N {
            let base = CHANNEL_COLORS[ch % CHANNEL_COLORS.len()];
            let (color, width) = layer.style.trace(base, &size);
            let points = layer
                .buckets
                .iter()
                .flat_map(|b| [(b.t_s, b.min[ch]), (b.t_s, b.max[ch])]);
            let style = ShapeStyle {
                color: color.to_rgba(),
                filled: false,
                stroke_width: width,
            };
            chart
                .draw_series(LineSeries::new(points, style))
                .map_err(draw_err)?;
            row.entries.push((spec.channels[ch], color, width));
            any |= !layer.buckets.is_empty();
        }
        legend.push(row);
    }
    if any {
        let (xs, ys) = chart.plotting_area().get_pixel_range();
        let at = (f64::from(xs.start), f64::from(ys.start));
        // Saved and restored around the legend, on an error too, so plotters' later text keeps its state.
        ctx.save();
        let drawn = draw_row_legend(&ctx, &size, &legend, at, f64::from(xs.end - xs.start));
        ctx.restore();
        drawn?;
    } else {
        draw_waiting(&root, &size)?;
    }
    root.present().map_err(draw_err)?;
    mark_font(canvas, &size, TICK_FONT_CSS_PX);
    let all = layers
        .iter()
        .rev()
        .find(|l| l.style == LayerStyle::Solid && !l.buckets.is_empty())
        .or(layers.first());
    super::alt_text::set_alt(
        canvas,
        &super::alt_text::series_alt(
            &caption,
            spec.channels,
            all.map(|l| l.buckets).unwrap_or(&[]).iter(),
        ),
    );
    Ok(())
}

/// Draws a path in a plane (e.g. the horizontal track x-y, m) with equal axis scales, its start marked
/// with a circle and its end with a cross; `reference` (a name and its points, e.g. the file's ground
/// truth) is drawn under it in grey, with a legend naming both; `marks` (e.g. the detected stances, the
/// footprints) are dots on the path.
pub fn draw_path(
    canvas: &HtmlCanvasElement,
    title: &str,
    axis_names: (&str, &str),
    unit: &str,
    points: &[(f64, f64)],
    reference: Option<(&str, &[(f64, f64)])>,
    marks: Option<(&str, &[(f64, f64)])>,
) -> Result<(), PlotError> {
    let size = size_of(canvas);
    let (root, ctx) = root_of(canvas)?;
    let finite_of = |pts: &[(f64, f64)]| -> Vec<(f64, f64)> {
        pts.iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .collect()
    };
    let finite = finite_of(points);
    let reference = reference.map(|(name, pts)| (name, finite_of(pts)));
    let (mut x0, mut x1, mut y0, mut y1) = finite
        .iter()
        .chain(reference.iter().flat_map(|(_, r)| r.iter()))
        .fold(
            (
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::INFINITY,
                f64::NEG_INFINITY,
            ),
            |(a, b, c, d), p| (a.min(p.0), b.max(p.0), c.min(p.1), d.max(p.1)),
        );
    if !x0.is_finite() {
        (x0, x1, y0, y1) = (-1.0, 1.0, -1.0, 1.0);
    }
    let margin = 6.0;
    let caption_px = draw_caption(&ctx, &size, &format!("{title} ({unit})"), margin)?;
    let caption_css = caption_px / size.scale;
    let (x_area, y_area) = (40.0, 62.0);
    // The plotting area, CSS px.
    let plot_w = (size.css_width() - y_area - 2.0 * margin).max(1.0);
    let plot_h = (size.css_height() - x_area - 3.0 * margin - caption_css).max(1.0);
    // Equal scales: widen the narrower axis to the plotting area's aspect ratio.
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let aspect = plot_w / plot_h;
    let half_y = ((y1 - y0) / 2.0).max((x1 - x0) / 2.0 / aspect).max(0.05) * 1.1;
    let half_x = half_y * aspect;
    let (xr, yr) = ((cx - half_x, cx + half_x), (cy - half_y, cy + half_y));
    let (dx, dy) = (
        tick_decimals(xr.0, xr.1, PATH_LABELS),
        tick_decimals(yr.0, yr.1, PATH_LABELS),
    );
    let mut chart = ChartBuilder::on(&root)
        .margin(size.px_i(margin))
        .margin_top(size.px_i(2.0 * margin) + caption_px.round() as i32)
        // Room for the tick labels and the axis names beside them.
        .x_label_area_size(size.px_i(x_area))
        .y_label_area_size(size.px_i(y_area))
        .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_labels(labels_along(plot_w, PATH_LABEL_CSS_PX, PATH_LABELS))
        .y_labels(labels_along(plot_h, Y_LABEL_CSS_PX, PATH_LABELS))
        .x_label_formatter(&|v| tick_label(*v, dx))
        .y_label_formatter(&|v| tick_label(*v, dy))
        .x_desc(axis_names.0)
        .y_desc(axis_names.1)
        // One light line between labels: ten (plotters' default) make a hatch on a phone's few labels.
        .max_light_lines(1)
        .light_line_style(line(RGBColor(238, 238, 238), 1.0, &size))
        .bold_line_style(line(RGBColor(210, 210, 210), 1.0, &size))
        .axis_style(line(BLACK, 1.0, &size))
        .set_all_tick_mark_size(size.px_i(4.0))
        .label_style(tick_font(&size))
        .axis_desc_style(tick_font(&size))
        .draw()
        .map_err(draw_err)?;
    // Long tracks are thinned to about two points per pixel of width.
    let step_of = |n: usize| (n / (2 * size.width.max(1) as usize)).max(1);
    if let Some((name, r)) = &reference {
        let style = line(CHANNEL_COLORS[3], 3.0, &size);
        chart
            .draw_series(LineSeries::new(
                r.iter().step_by(step_of(r.len())).copied(),
                style,
            ))
            .map_err(draw_err)?
            .label(*name)
            .legend(legend_line(style, &size));
    }
    let style = line(CHANNEL_COLORS[2], 2.0, &size);
    chart
        .draw_series(LineSeries::new(
            finite.iter().step_by(step_of(finite.len())).copied(),
            style,
        ))
        .map_err(draw_err)?
        .label("track")
        .legend(legend_line(style, &size));
    if let Some((name, m)) = marks {
        let dot = RGBColor(255, 127, 14);
        let (r, lr, lx) = (size.px_u(2.0), size.px_u(3.0), size.px_i(7.0));
        chart
            .draw_series(
                m.iter()
                    .filter(|p| p.0.is_finite() && p.1.is_finite())
                    .map(|&p| Circle::new(p, r, dot.filled())),
            )
            .map_err(draw_err)?
            .label(name)
            .legend(move |(x, y)| Circle::new((x + lx, y), lr, dot.filled()));
    }
    if let (Some(&first), Some(&last)) = (finite.first(), finite.last()) {
        chart
            .draw_series([Circle::new(
                first,
                size.px_u(5.0),
                CHANNEL_COLORS[1].filled(),
            )])
            .map_err(draw_err)?;
        chart
            .draw_series([Cross::new(
                last,
                size.px_u(6.0),
                line(CHANNEL_COLORS[0], 2.0, &size),
            )])
            .map_err(draw_err)?;
    }
    if reference.is_some() || marks.is_some() {
        draw_legend(&mut chart, &size)?;
    }
    root.present().map_err(draw_err)?;
    mark_font(canvas, &size, TICK_FONT_CSS_PX);
    let mut alt = super::alt_text::path_alt(&format!("{title} ({unit})"), axis_names, &finite);
    if let Some((name, r)) = &reference {
        alt.push_str("; ");
        alt.push_str(&super::alt_text::path_alt(name, axis_names, r));
    }
    if let Some((name, m)) = marks {
        alt.push_str(&format!("; {name}: {} marked", m.len()));
    }
    super::alt_text::set_alt(canvas, &alt);
    Ok(())
}
