//! A 3D scatter of vectors (magnetometer samples, uT) that the user rotates by dragging, with the
//! reference sphere and the sphere-coverage regions, as MotionCal and the thesis's fig. 6.13 show them.
//!
//! Drawn straight on the canvas 2D context: thousands of dots per frame are too many for plotters'
//! element-by-element drawing, and an orthographic projection needs no chart machinery.

use nalgebra::{Matrix3, Vector3};
use web_sys::{CanvasRenderingContext2d, HtmlCanvasElement};

use super::caption::wrap;
use super::plot_size::LEGEND_FONT_CSS_PX;
use super::resize::{mark_font, size_of};
use super::time_series::PlotError;

/// The viewing direction, changed by dragging.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View3d {
    /// Rotation about the vertical (z) axis, rad.
    pub yaw_rad: f64,
    /// Tilt of the view above the horizontal plane, rad, kept within +-89 deg.
    pub pitch_rad: f64,
}

impl Default for View3d {
    fn default() -> Self {
        View3d {
            yaw_rad: 0.6,
            pitch_rad: 0.35,
        }
    }
}

impl View3d {
    /// Radians of rotation per pixel dragged.
    pub const RAD_PER_PX: f64 = 0.01;

    /// Turns the view by a drag of (dx, dy) pixels: right turns about z, down tilts.
    pub fn drag(&mut self, dx_px: f64, dy_px: f64) {
        self.yaw_rad = (self.yaw_rad + dx_px * Self::RAD_PER_PX).rem_euclid(std::f64::consts::TAU);
        let lim = 89f64.to_radians();
        self.pitch_rad = (self.pitch_rad + dy_px * Self::RAD_PER_PX).clamp(-lim, lim);
    }

    /// Radians one arrow-key press turns the view (15 deg).
    pub const RAD_PER_KEY: f64 = std::f64::consts::PI / 12.0;

    /// Turns the view by a key: ArrowLeft/ArrowRight turn about z, ArrowUp/ArrowDown tilt. Returns whether
    /// the key turned it (other keys are left to the page).
    pub fn key(&mut self, key: &str) -> bool {
        let px = Self::RAD_PER_KEY / Self::RAD_PER_PX;
        match key {
            "ArrowLeft" => self.drag(-px, 0.0),
            "ArrowRight" => self.drag(px, 0.0),
            "ArrowUp" => self.drag(0.0, -px),
            "ArrowDown" => self.drag(0.0, px),
            _ => return false,
        }
        true
    }

    /// World -> view rotation: rows are the screen right, screen up and toward-the-viewer axes.
    pub fn rotation(&self) -> Matrix3<f64> {
        let (sy, cy) = self.yaw_rad.sin_cos();
        let (sp, cp) = self.pitch_rad.sin_cos();
        let right = Vector3::new(cy, sy, 0.0);
        let toward = Vector3::new(sy * cp, -cy * cp, sp);
        let up = toward.cross(&right);
        Matrix3::from_rows(&[right.transpose(), up.transpose(), toward.transpose()])
    }

    /// Projects a world point to canvas pixels (x right, y down) and its depth (positive = toward viewer).
    pub fn project(
        &self,
        p: &Vector3<f64>,
        center: &Vector3<f64>,
        scale_px: f64,
        origin: (f64, f64),
    ) -> (f64, f64, f64) {
        let v = self.rotation() * (p - center);
        (origin.0 + v.x * scale_px, origin.1 - v.y * scale_px, v.z)
    }
}

/// One set of points and its colour (a CSS colour string).
pub struct PointSet<'a> {
    pub name: &'a str,
    pub color: &'a str,
    pub points: &'a [Vector3<f64>],
}

/// The sphere-coverage display: one marker per region on the reference sphere.
pub struct Coverage<'a> {
    /// Unit vectors to the centre of each region.
    pub centers: &'a [Vector3<f64>],
    /// Whether each region has samples.
    pub covered: &'a [bool],
}

/// What the scatter shows.
pub struct ScatterSpec<'a> {
    pub sets: &'a [PointSet<'a>],
    /// Centre of the view, in the points' unit.
    pub center: Vector3<f64>,
    /// Reference sphere radius about `center` (the local field, uT), drawn as a circle; `None` for none.
    pub sphere_radius: Option<f64>,
    pub coverage: Option<Coverage<'a>>,
    pub unit: &'a str,
}

/// Draws the scatter at the canvas's size (`super::resize`; text, dots and lines in CSS px times its
/// scale). At most `max_points` points per set are drawn (evenly thinned).
pub fn draw_scatter(
    canvas: &HtmlCanvasElement,
    spec: &ScatterSpec,
    view: &View3d,
    max_points: usize,
) -> Result<(), PlotError> {
    let ctx: CanvasRenderingContext2d =
        super::context::context_2d(canvas).ok_or(PlotError::NoContext)?;
    let size = size_of(canvas);
    let (w, h) = (f64::from(size.width), f64::from(size.height));
    let px = |css: f64| size.px(css);
    ctx.set_fill_style_str("#ffffff");
    ctx.fill_rect(0.0, 0.0, w, h);
    let origin = (w / 2.0, h / 2.0);
    // Scale: the farthest point (or the sphere) fills 45% of the shorter side.
    let mut reach = spec.sphere_radius.unwrap_or(0.0);
    for set in spec.sets {
        for p in set.points {
            let d = (p - spec.center).norm();
            if d.is_finite() {
                reach = reach.max(d);
            }
        }
    }
    let reach = if reach > 0.0 { reach } else { 1.0 };
    let scale = 0.45 * w.min(h) / reach;
    let rot = view.rotation();
    let proj = |p: &Vector3<f64>| {
        let v = rot * (p - spec.center);
        (origin.0 + v.x * scale, origin.1 - v.y * scale, v.z)
    };

    // Axes through the centre, labelled.
    ctx.set_line_width(f64::from(size.px_u(1.0)));
    ctx.set_font(&size.font(LEGEND_FONT_CSS_PX));
    for (axis, name, color) in [
        (Vector3::x(), "x", "#d62728"),
        (Vector3::y(), "y", "#2ca02c"),
        (Vector3::z(), "z", "#1f77b4"),
    ] {
        let a = proj(&(spec.center - axis * reach));
        let b = proj(&(spec.center + axis * reach));
        ctx.set_stroke_style_str(color);
        ctx.begin_path();
        ctx.move_to(a.0, a.1);
        ctx.line_to(b.0, b.1);
        ctx.stroke();
        ctx.set_fill_style_str(color);
        ctx.fill_text(name, b.0 + px(3.0), b.1 - px(3.0))
            .map_err(|e| PlotError::Draw(format!("{e:?}")))?;
    }

    if let Some(r) = spec.sphere_radius {
        ctx.set_stroke_style_str("#999999");
        ctx.begin_path();
        ctx.arc(origin.0, origin.1, r * scale, 0.0, std::f64::consts::TAU)
            .map_err(|e| PlotError::Draw(format!("{e:?}")))?;
        ctx.stroke();
        // The equator, to show the tilt.
        ctx.begin_path();
        for k in 0..=48 {
            let a = k as f64 / 48.0 * std::f64::consts::TAU;
            let p = proj(&(spec.center + Vector3::new(a.cos(), a.sin(), 0.0) * r));
            if k == 0 {
                ctx.move_to(p.0, p.1);
            } else {
                ctx.line_to(p.0, p.1);
            }
        }
        ctx.set_stroke_style_str("#cccccc");
        ctx.stroke();
    }

    for set in spec.sets {
        ctx.set_fill_style_str(set.color);
        let step = (set.points.len() / max_points.max(1)).max(1);
        let dot = f64::from(size.px_u(2.0));
        for p in set.points.iter().step_by(step) {
            let (x, y, _) = proj(p);
            if x.is_finite() && y.is_finite() {
                ctx.fill_rect(x - dot / 2.0, y - dot / 2.0, dot, dot);
            }
        }
    }

    if let (Some(cov), Some(r)) = (&spec.coverage, spec.sphere_radius) {
        for (c, &hit) in cov.centers.iter().zip(cov.covered) {
            let (x, y, z) = proj(&(spec.center + c * r));
            // Regions on the far side are drawn smaller and paler.
            let front = z >= 0.0;
            ctx.begin_path();
            ctx.arc(
                x,
                y,
                px(if front { 4.0 } else { 2.5 }),
                0.0,
                std::f64::consts::TAU,
            )
            .map_err(|e| PlotError::Draw(format!("{e:?}")))?;
            if hit {
                ctx.set_fill_style_str(if front {
                    "rgba(44,160,44,0.9)"
                } else {
                    "rgba(44,160,44,0.35)"
                });
                ctx.fill();
            } else {
                ctx.set_stroke_style_str(if front {
                    "rgba(214,39,40,0.9)"
                } else {
                    "rgba(214,39,40,0.3)"
                });
                ctx.stroke();
            }
        }
    }

    // Legend.
    let mut y = px(17.0);
    for set in spec.sets {
        ctx.set_fill_style_str(set.color);
        ctx.fill_rect(px(8.0), y - px(9.0), px(10.0), px(10.0));
        ctx.set_fill_style_str("#333333");
        ctx.fill_text(
            &format!("{} ({} points)", set.name, set.points.len()),
            px(24.0),
            y,
        )
        .map_err(|e| PlotError::Draw(format!("{e:?}")))?;
        y += px(17.0);
    }
    // The hint at the bottom, wrapped to the width (a phone's scatter is 360 CSS px).
    ctx.set_fill_style_str("#666666");
    let hint = format!(
        "drag or use the arrow keys to rotate; axes span +-{:.1} {}",
        reach, spec.unit
    );
    let lines = wrap(&hint, w - px(16.0), &|s| {
        ctx.measure_text(s).map(|m| m.width()).unwrap_or(0.0)
    });
    for (i, line) in lines.iter().rev().enumerate() {
        ctx.fill_text(line, px(8.0), h - px(8.0) - i as f64 * px(16.0))
            .map_err(|e| PlotError::Draw(format!("{e:?}")))?;
    }
    mark_font(canvas, &size, LEGEND_FONT_CSS_PX);
    let sets: Vec<(&str, &[Vector3<f64>])> = spec.sets.iter().map(|s| (s.name, s.points)).collect();
    let covered = spec
        .coverage
        .as_ref()
        .map(|c| (c.covered.iter().filter(|&&h| h).count(), c.covered.len()));
    super::alt_text::set_alt(
        canvas,
        &super::alt_text::scatter_alt(spec.unit, &spec.center, &sets, covered),
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_view_rotation_is_orthonormal_and_drag_turns_it() {
        let mut v = View3d::default();
        for _ in 0..5 {
            let r = v.rotation();
            assert!((r * r.transpose() - Matrix3::identity()).norm() < 1e-12);
            assert!((r.determinant() - 1.0).abs() < 1e-12);
            v.drag(37.0, -21.0);
        }
        // Looking from straight above (pitch 89 deg), world z points almost at the viewer.
        let mut top = View3d {
            yaw_rad: 0.0,
            pitch_rad: 0.0,
        };
        top.drag(0.0, 1e6);
        assert!((top.pitch_rad - 89f64.to_radians()).abs() < 1e-12);
        let (_, _, depth) = top.project(&Vector3::z(), &Vector3::zeros(), 1.0, (0.0, 0.0));
        assert!(depth > 0.99);
        // Yaw 0, pitch 0: world x is screen right, world z screen up (y down on the canvas).
        let front = View3d {
            yaw_rad: 0.0,
            pitch_rad: 0.0,
        };
        let (x, y, _) = front.project(&Vector3::x(), &Vector3::zeros(), 10.0, (100.0, 100.0));
        assert!((x - 110.0).abs() < 1e-12 && (y - 100.0).abs() < 1e-12);
        let (x, y, _) = front.project(&Vector3::z(), &Vector3::zeros(), 10.0, (100.0, 100.0));
        assert!((x - 100.0).abs() < 1e-12 && (y - 90.0).abs() < 1e-12);
    }

    #[test]
    fn arrow_keys_turn_the_view_15_degrees() {
        let mut v = View3d {
            yaw_rad: 1.0,
            pitch_rad: 0.2,
        };
        assert!(v.key("ArrowRight"));
        assert!((v.yaw_rad - (1.0 + 15f64.to_radians())).abs() < 1e-12);
        assert!(v.key("ArrowLeft") && v.key("ArrowLeft"));
        assert!((v.yaw_rad - (1.0 - 15f64.to_radians())).abs() < 1e-12);
        assert!(v.key("ArrowDown"));
        assert!((v.pitch_rad - (0.2 + 15f64.to_radians())).abs() < 1e-12);
        assert!(v.key("ArrowUp"));
        assert!((v.pitch_rad - 0.2).abs() < 1e-12);
        let before = v;
        assert!(!v.key("Tab"));
        assert_eq!(v, before);
        // Tilting stops at 89 deg, as dragging does.
        for _ in 0..10 {
            v.key("ArrowDown");
        }
        assert!((v.pitch_rad - 89f64.to_radians()).abs() < 1e-12);
    }
}
