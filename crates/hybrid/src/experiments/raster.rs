//! A minimal RGB canvas written as PNG (the `png` crate): lines, discs and a world-to-pixel
//! view, enough for the figures without a font.

use objloc_core::FormatError;
use objloc_core::error::write_atomic;
use std::path::Path;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// A palette for nodes and series.
pub const PALETTE: [Rgb; 8] = [
    [228, 26, 28],
    [55, 126, 184],
    [77, 175, 74],
    [152, 78, 163],
    [255, 127, 0],
    [166, 86, 40],
    [247, 129, 191],
    [0, 139, 139],
];

/// An image being drawn.
#[derive(Debug, Clone)]
pub struct Canvas {
    /// Width (pixels).
    pub width: usize,
    /// Height (pixels).
    pub height: usize,
    data: Vec<u8>,
}

impl Canvas {
    /// A `width × height` canvas filled with `background`.
    #[must_use]
    pub fn new(width: usize, height: usize, background: Rgb) -> Self {
        Canvas {
            width,
            height,
            data: background.repeat(width * height),
        }
    }

    /// Sets one pixel (ignored outside).
    pub fn set(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.width && (y as usize) < self.height {
            let i = 3 * (y as usize * self.width + x as usize);
            self.data[i..i + 3].copy_from_slice(&c);
        }
    }

    /// A straight line (Bresenham).
    pub fn line(&mut self, a: [f64; 2], b: [f64; 2], c: Rgb) {
        let (mut x, mut y) = (a[0].round() as i64, a[1].round() as i64);
        let (x1, y1) = (b[0].round() as i64, b[1].round() as i64);
        let (dx, dy) = ((x1 - x).abs(), -(y1 - y).abs());
        let (sx, sy) = (if x < x1 { 1 } else { -1 }, if y < y1 { 1 } else { -1 });
        let mut err = dx + dy;
        for _ in 0..=(dx - dy).min(100_000) {
            self.set(x, y, c);
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    /// A filled disc of radius `r` pixels.
    pub fn disc(&mut self, p: [f64; 2], r: f64, c: Rgb) {
        let ri = r.ceil() as i64;
        let (cx, cy) = (p[0].round() as i64, p[1].round() as i64);
        for dy in -ri..=ri {
            for dx in -ri..=ri {
                if ((dx * dx + dy * dy) as f64) <= r * r {
                    self.set(cx + dx, cy + dy, c);
                }
            }
        }
    }

    /// An axis-aligned rectangle outline.
    pub fn rect(&mut self, a: [f64; 2], b: [f64; 2], c: Rgb) {
        self.line(a, [b[0], a[1]], c);
        self.line([b[0], a[1]], b, c);
        self.line(b, [a[0], b[1]], c);
        self.line([a[0], b[1]], a, c);
    }

    /// Writes the canvas as an 8-bit RGB PNG, atomically.
    ///
    /// # Errors
    /// [`FormatError`] when encoding or writing fails.
    pub fn save_png(&self, path: &Path) -> Result<(), FormatError> {
        let mut bytes = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut bytes, self.width as u32, self.height as u32);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut w = enc
                .write_header()
                .map_err(|e| FormatError::file(path, e.to_string()))?;
            w.write_image_data(&self.data)
                .map_err(|e| FormatError::file(path, e.to_string()))?;
        }
        write_atomic(path, &bytes)
    }
}

/// Maps a world rectangle onto a pixel rectangle of a canvas, y up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    /// World corner shown at the bottom left.
    pub min: [f64; 2],
    /// Pixels per metre.
    pub scale: f64,
    /// Pixel offset of the panel (left, top) and its height.
    pub origin: [f64; 2],
    /// Panel height (pixels).
    pub height: f64,
}

impl View {
    /// A view fitting `[min, max]` into a `w × h` panel at `origin`, with a margin of 10 px.
    #[must_use]
    pub fn fit(min: [f64; 2], max: [f64; 2], origin: [f64; 2], w: f64, h: f64) -> Self {
        let scale = ((w - 20.0) / (max[0] - min[0]).max(1e-9))
            .min((h - 20.0) / (max[1] - min[1]).max(1e-9));
        View {
            min: [min[0] - 10.0 / scale, min[1] - 10.0 / scale],
            scale,
            origin,
            height: h,
        }
    }

    /// The pixel of a world point.
    #[must_use]
    pub fn px(&self, p: [f64; 2]) -> [f64; 2] {
        [
            self.origin[0] + (p[0] - self.min[0]) * self.scale,
            self.origin[1] + self.height - (p[1] - self.min[1]) * self.scale,
        ]
    }
}
