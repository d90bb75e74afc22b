//! A lookup-table likelihood grid of a reference scan (Olson 2009, "Real-time correlative scan
//! matching"): each cell holds `exp(−d²/2σ²)`, d the distance from the cell centre to the
//! nearest reference point, so that scoring a pose is one table look-up per current point.
//!
//! It also keeps the max-pooled pyramid of Cartographer's fast correlative matcher (Hess et al.
//! 2016): level `h` stores, at cell (i, j), the maximum of level 0 over the 2ʰ × 2ʰ block
//! starting at (i, j). Every level has the full resolution, so the score of a level-`h`
//! candidate bounds the scores of all translations in its block from above.

/// Cells allowed per level; beyond this the resolution is coarsened (bounds memory).
pub const MAX_CELLS: usize = 8 << 20;

/// The likelihood grid and its max-pooled pyramid.
#[derive(Debug, Clone)]
pub struct LikelihoodGrid {
    origin: [f64; 2],
    resolution: f64,
    width: usize,
    height: usize,
    levels: Vec<Vec<f32>>,
}

impl LikelihoodGrid {
    /// Rasterises `points` with blur `sigma` (metres) at `resolution` (metres per cell), with
    /// `depth` extra pooled levels (depth 0: the plain grid).
    #[must_use]
    pub fn new(points: &[[f64; 2]], resolution: f64, sigma: f64, depth: usize) -> Self {
        let margin = 3.0 * sigma;
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for p in points {
            for a in 0..2 {
                lo[a] = lo[a].min(p[a] - margin);
                hi[a] = hi[a].max(p[a] + margin);
            }
        }
        if points.is_empty() {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        let mut resolution = resolution;
        let size = |r: f64| {
            (
                (((hi[0] - lo[0]) / r).ceil() as usize + 1),
                (((hi[1] - lo[1]) / r).ceil() as usize + 1),
            )
        };
        while size(resolution).0.saturating_mul(size(resolution).1) > MAX_CELLS {
            resolution *= 1.5;
        }
        let (width, height) = size(resolution);
        let mut grid = LikelihoodGrid {
            origin: lo,
            resolution,
            width,
            height,
            levels: vec![vec![0.0; width * height]],
        };
        grid.stamp(points, sigma);
        for h in 1..=depth {
            grid.pool(h);
        }
        grid
    }

    /// Writes the Gaussian of every point into level 0, keeping the maximum per cell.
    fn stamp(&mut self, points: &[[f64; 2]], sigma: f64) {
        let reach = (3.0 * sigma / self.resolution).ceil() as i64;
        for p in points {
            let (ci, cj) = self.cell(*p);
            for j in cj - reach..=cj + reach {
                for i in ci - reach..=ci + reach {
                    let Some(k) = self.index(i, j) else { continue };
                    let c = self.centre(i, j);
                    let d2 = (c[0] - p[0]).powi(2) + (c[1] - p[1]).powi(2);
                    let v = (-d2 / (2.0 * sigma * sigma)).exp() as f32;
                    if v > self.levels[0][k] {
                        self.levels[0][k] = v;
                    }
                }
            }
        }
    }

    /// Level h from level h − 1 by the doubling rule max over four shifted copies.
    fn pool(&mut self, h: usize) {
        let s = 1i64 << (h - 1);
        let prev = &self.levels[h - 1];
        let mut next = vec![0.0f32; prev.len()];
        for j in 0..self.height as i64 {
            for i in 0..self.width as i64 {
                let mut m = 0.0f32;
                for (di, dj) in [(0, 0), (s, 0), (0, s), (s, s)] {
                    if let Some(k) = self.index(i + di, j + dj) {
                        m = m.max(prev[k]);
                    }
                }
                next[(j as usize) * self.width + i as usize] = m;
            }
        }
        self.levels.push(next);
    }

    /// The cell containing `p` (may be outside the grid).
    #[must_use]
    pub fn cell(&self, p: [f64; 2]) -> (i64, i64) {
        (
            ((p[0] - self.origin[0]) / self.resolution).floor() as i64,
            ((p[1] - self.origin[1]) / self.resolution).floor() as i64,
        )
    }

    fn centre(&self, i: i64, j: i64) -> [f64; 2] {
        [
            self.origin[0] + (i as f64 + 0.5) * self.resolution,
            self.origin[1] + (j as f64 + 0.5) * self.resolution,
        ]
    }

    fn index(&self, i: i64, j: i64) -> Option<usize> {
        (i >= 0 && j >= 0 && (i as usize) < self.width && (j as usize) < self.height)
            .then(|| j as usize * self.width + i as usize)
    }

    /// The value of level `h` at cell (i, j); 0 outside the grid.
    #[must_use]
    pub fn value(&self, h: usize, i: i64, j: i64) -> f32 {
        self.index(i, j).map_or(0.0, |k| self.levels[h][k])
    }

    /// Metres per cell (may exceed the requested resolution, see [`MAX_CELLS`]).
    #[must_use]
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// Number of levels (depth + 1).
    #[must_use]
    pub fn levels(&self) -> usize {
        self.levels.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pooled_levels_bound_the_blocks_they_cover() {
        let pts: Vec<[f64; 2]> = (0..40)
            .map(|k| [k as f64 * 0.05, (k as f64 * 0.3).sin()])
            .collect();
        let g = LikelihoodGrid::new(&pts, 0.05, 0.05, 3);
        let (ci, cj) = g.cell(pts[7]);
        assert!(g.value(0, ci, cj) > 0.6, "a point's own cell is near 1");
        for h in 1..g.levels() {
            let s = 1i64 << h;
            for (i, j) in [(ci - 3, cj - 2), (ci, cj), (ci - 5, cj + 1)] {
                let block_max = (0..s)
                    .flat_map(|a| (0..s).map(move |b| (a, b)))
                    .map(|(a, b)| g.value(0, i + a, j + b))
                    .fold(0.0f32, f32::max);
                assert!((g.value(h, i, j) - block_max).abs() < 1e-6);
            }
        }
        assert_eq!(g.value(0, -10, -10), 0.0);
    }
}
