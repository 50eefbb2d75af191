//! An RGBA pixel buffer the live plots composite in wasm: the cached background, the traces (one vertical
//! run of pixels per column) and the legend on top, handed to the canvas with a single `putImageData`.
//!
//! Why not canvas strokes: in a browser without GPU raster (headless, many laptops' fallback) the canvas
//! rasterises every anti-aliased path on the main thread when the frame is committed; four plots of
//! 1200-segment strokes cost more than a frame. Writing a few thousand pixels here costs microseconds.

/// Pixels of a `width` x `height` image, 4 bytes each (R, G, B, A, not premultiplied, as `ImageData`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rgba {
    pub width: usize,
    pub height: usize,
    pub data: Vec<u8>,
}

/// A pixel rectangle: columns `x0..x1`, rows `y0..y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    pub x0: i64,
    pub y0: i64,
    pub x1: i64,
    pub y1: i64,
}

impl Rgba {
    /// An image of `width` x `height` pixels from `data` (RGBA rows); `None` if the sizes disagree.
    pub fn from_data(width: usize, height: usize, data: Vec<u8>) -> Option<Self> {
        (data.len() == width * height * 4).then_some(Rgba {
            width,
            height,
            data,
        })
    }

    /// Makes this image a copy of `other`, reusing the allocation.
    pub fn copy_from(&mut self, other: &Rgba) {
        self.width = other.width;
        self.height = other.height;
        self.data.clear();
        self.data.extend_from_slice(&other.data);
    }

    /// Copies `other`'s pixels inside `rect` (clipped to both images) into this image, which must be as
    /// large as `other` (else it becomes a copy of it): the live plots restore only the plotting area of
    /// their background each frame.
    pub fn copy_rect_from(&mut self, other: &Rgba, rect: PixelRect) {
        if (self.width, self.height) != (other.width, other.height)
            || self.data.len() != other.data.len()
        {
            self.copy_from(other);
            return;
        }
        let (x0, x1) = (
            rect.x0.max(0) as usize,
            (rect.x1.max(0) as usize).min(self.width),
        );
        let (y0, y1) = (
            rect.y0.max(0) as usize,
            (rect.y1.max(0) as usize).min(self.height),
        );
        if x0 >= x1 {
            return;
        }
        for y in y0..y1 {
            let (a, b) = ((y * self.width + x0) * 4, (y * self.width + x1) * 4);
            self.data[a..b].copy_from_slice(&other.data[a..b]);
        }
    }

    /// The pixel at column `x`, row `y`.
    pub fn pixel(&self, x: usize, y: usize) -> Option<[u8; 4]> {
        let i = (y * self.width + x) * 4;
        (x < self.width && y < self.height).then(|| {
            let p = &self.data[i..i + 4];
            [p[0], p[1], p[2], p[3]]
        })
    }

    /// Paints the opaque `rgb` over columns `x..x + width` and rows `top..bottom` (fractional pixels,
    /// rounded to the nearest row; at least one row), inside `clip`.
    pub fn fill_column(
        &mut self,
        x: f64,
        width: u32,
        top: f64,
        bottom: f64,
        rgb: [u8; 3],
        clip: PixelRect,
    ) {
        if !(x.is_finite() && top.is_finite() && bottom.is_finite()) {
            return;
        }
        let clip = PixelRect {
            x0: clip.x0.max(0),
            y0: clip.y0.max(0),
            x1: clip.x1.min(self.width as i64),
            y1: clip.y1.min(self.height as i64),
        };
        let c0 = (x.floor() as i64).max(clip.x0);
        let c1 = (x.floor() as i64 + i64::from(width)).min(clip.x1);
        let r0 = top.round() as i64;
        let r1 = (bottom.round() as i64).max(r0 + 1);
        let (r0, r1) = (r0.max(clip.y0), r1.min(clip.y1));
        if c0 >= c1 || r0 >= r1 {
            return;
        }
        let px = [rgb[0], rgb[1], rgb[2], 255];
        for r in r0..r1 {
            let row = r as usize * self.width;
            for c in c0..c1 {
                let i = (row + c as usize) * 4;
                self.data[i..i + 4].copy_from_slice(&px);
            }
        }
    }

    /// Draws `src` over this image with its top left corner at (`x`, `y`), blending by `src`'s alpha.
    pub fn blend(&mut self, src: &Rgba, x: i64, y: i64) {
        for sy in 0..src.height {
            let dy = y + sy as i64;
            if dy < 0 || dy >= self.height as i64 {
                continue;
            }
            for sx in 0..src.width {
                let dx = x + sx as i64;
                if dx < 0 || dx >= self.width as i64 {
                    continue;
                }
                let si = (sy * src.width + sx) * 4;
                let di = (dy as usize * self.width + dx as usize) * 4;
                let a = u32::from(src.data[si + 3]);
                if a == 0 {
                    continue;
                }
                for k in 0..3 {
                    let s = u32::from(src.data[si + k]);
                    let d = u32::from(self.data[di + k]);
                    self.data[di + k] = ((s * a + d * (255 - a) + 127) / 255) as u8;
                }
                let da = u32::from(self.data[di + 3]);
                self.data[di + 3] = (a + da * (255 - a) / 255).min(255) as u8;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn white(w: usize, h: usize) -> Rgba {
        Rgba::from_data(w, h, vec![255; w * h * 4]).unwrap()
    }

    const ALL: PixelRect = PixelRect {
        x0: 0,
        y0: 0,
        x1: 100,
        y1: 100,
    };

    #[test]
    fn a_column_lights_exactly_its_rows_and_columns() {
        let mut img = white(10, 10);
        img.fill_column(3.4, 2, 2.4, 5.6, [200, 10, 20], ALL);
        for y in 0..10 {
            for x in 0..10 {
                let lit = (3..5).contains(&x) && (2..6).contains(&y);
                let want = if lit { [200, 10, 20, 255] } else { [255; 4] };
                assert_eq!(img.pixel(x, y), Some(want), "({x}, {y})");
            }
        }
        // A flat signal still lights one row.
        let mut img = white(4, 4);
        img.fill_column(1.0, 1, 2.2, 2.2, [0, 0, 0], ALL);
        assert_eq!(img.data.chunks(4).filter(|p| p[0] == 0).count(), 1);
    }

    #[test]
    fn columns_stay_inside_the_clip_and_the_image() {
        let mut img = white(8, 8);
        let clip = PixelRect {
            x0: 2,
            y0: 2,
            x1: 6,
            y1: 6,
        };
        img.fill_column(0.0, 8, -50.0, 50.0, [0, 0, 0], clip);
        let dark = img.data.chunks(4).filter(|p| p[0] == 0).count();
        assert_eq!(dark, 16);
        img.fill_column(f64::NAN, 1, 0.0, 1.0, [0, 0, 0], clip);
        img.fill_column(100.0, 1, 0.0, 1.0, [0, 0, 0], ALL);
        assert_eq!(img.data.chunks(4).filter(|p| p[0] == 0).count(), 16);
    }

    #[test]
    fn a_rectangle_copy_restores_only_the_rectangle() {
        let bg = white(6, 4);
        let mut img = Rgba::from_data(6, 4, vec![0; 96]).unwrap();
        let rect = PixelRect {
            x0: 1,
            y0: 1,
            x1: 4,
            y1: 9,
        };
        img.copy_rect_from(&bg, rect);
        // Columns 1..4 of rows 1..4 (the rectangle clipped to the image) are white, the rest untouched.
        for y in 0..4 {
            for x in 0..6 {
                let want = if (1..4).contains(&x) && y >= 1 {
                    255
                } else {
                    0
                };
                assert_eq!(img.pixel(x, y).unwrap()[0], want, "({x}, {y})");
            }
        }
        // A different size becomes a full copy.
        let mut small = white(2, 2);
        small.copy_rect_from(&Rgba::from_data(6, 4, vec![7; 96]).unwrap(), rect);
        assert_eq!((small.width, small.height, small.data[95]), (6, 4, 7));
    }

    #[test]
    fn blending_mixes_by_alpha_and_clips() {
        let mut img = Rgba::from_data(2, 1, vec![0, 0, 0, 255, 100, 100, 100, 255]).unwrap();
        // 80 % white over black -> 204; fully transparent leaves the pixel alone.
        let src = Rgba::from_data(2, 1, vec![255, 255, 255, 204, 9, 9, 9, 0]).unwrap();
        img.blend(&src, 0, 0);
        assert_eq!(img.pixel(0, 0), Some([204, 204, 204, 255]));
        assert_eq!(img.pixel(1, 0), Some([100, 100, 100, 255]));
        img.blend(&src, 1, -3);
        img.blend(&src, 5, 0);
        assert_eq!(img.pixel(1, 0), Some([100, 100, 100, 255]));
        assert!(Rgba::from_data(2, 2, vec![0; 15]).is_none());
    }
}
