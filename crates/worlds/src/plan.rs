//! Path planning for world tours: a blocked/free raster, inflated by the clearance a path needs,
//! 8-connected A* between tour points, and line-of-sight shortening of the cells to waypoints.

use objloc_core::object_map::point_in_polygon;
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// A raster of blocked cells (axis-aligned, origin at the lower-left corner).
#[derive(Debug, Clone, PartialEq)]
pub struct Raster {
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Cell side (metres).
    pub resolution: f64,
    /// Lower-left corner `[x, y]`.
    pub origin: [f64; 2],
    /// Row-major, row 0 at the bottom.
    pub blocked: Vec<bool>,
}

impl Raster {
    /// An all-free raster over `[min, max]`.
    #[must_use]
    pub fn new(min: [f64; 2], max: [f64; 2], resolution: f64) -> Raster {
        let width = ((max[0] - min[0]) / resolution).ceil() as usize + 1;
        let height = ((max[1] - min[1]) / resolution).ceil() as usize + 1;
        Raster {
            width,
            height,
            resolution,
            origin: min,
            blocked: vec![false; width * height],
        }
    }

    /// Blocked where `grid` is occupied or unknown (`unknown_blocks`), axis-aligned grids only.
    #[must_use]
    pub fn from_grid(grid: &OccupancyGrid, unknown_blocks: bool) -> Raster {
        Raster {
            width: grid.width,
            height: grid.height,
            resolution: grid.resolution,
            origin: [grid.origin[0], grid.origin[1]],
            blocked: grid
                .cells
                .iter()
                .map(|c| *c == Cell::Occupied || (unknown_blocks && *c == Cell::Unknown))
                .collect(),
        }
    }

    /// The cell holding `p`, if inside.
    #[must_use]
    pub fn cell_of(&self, p: [f64; 2]) -> Option<(usize, usize)> {
        let i = ((p[0] - self.origin[0]) / self.resolution).floor();
        let j = ((p[1] - self.origin[1]) / self.resolution).floor();
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.width && (j as usize) < self.height)
            .then_some((i as usize, j as usize))
    }

    /// The centre of cell `(i, j)`.
    #[must_use]
    pub fn centre(&self, i: usize, j: usize) -> [f64; 2] {
        [
            self.origin[0] + (i as f64 + 0.5) * self.resolution,
            self.origin[1] + (j as f64 + 0.5) * self.resolution,
        ]
    }

    /// Whether `p` is blocked (outside counts as blocked).
    #[must_use]
    pub fn blocked_at(&self, p: [f64; 2]) -> bool {
        self.cell_of(p)
            .is_none_or(|(i, j)| self.blocked[j * self.width + i])
    }

    /// Blocks the cells along segment `ab`.
    pub fn block_segment(&mut self, a: [f64; 2], b: [f64; 2]) {
        let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / (self.resolution / 4.0)).ceil() as usize + 1;
        for k in 0..=n {
            let t = k as f64 / n as f64;
            if let Some((i, j)) = self.cell_of([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
            {
                self.blocked[j * self.width + i] = true;
            }
        }
    }

    /// Blocks a polygon: its outline and the cells whose centre is inside.
    pub fn block_polygon(&mut self, poly: &[[f64; 2]]) {
        for k in 0..poly.len() {
            self.block_segment(poly[k], poly[(k + 1) % poly.len()]);
        }
        for j in 0..self.height {
            for i in 0..self.width {
                let c = self.centre(i, j);
                if point_in_polygon(poly, c[0], c[1]) {
                    self.blocked[j * self.width + i] = true;
                }
            }
        }
    }

    /// Every cell within `radius` of a blocked cell, blocked.
    #[must_use]
    pub fn inflated(&self, radius: f64) -> Raster {
        let r = (radius / self.resolution).ceil() as i64;
        let r2 = (radius / self.resolution).powi(2);
        let mut out = self.clone();
        for j in 0..self.height as i64 {
            for i in 0..self.width as i64 {
                if !self.blocked[j as usize * self.width + i as usize] {
                    continue;
                }
                for dj in -r..=r {
                    for di in -r..=r {
                        let (x, y) = (i + di, j + dj);
                        if (di * di + dj * dj) as f64 <= r2
                            && x >= 0
                            && y >= 0
                            && (x as usize) < self.width
                            && (y as usize) < self.height
                        {
                            out.blocked[y as usize * self.width + x as usize] = true;
                        }
                    }
                }
            }
        }
        out
    }

    /// Whether the straight segment `ab` stays in free cells (sampled every quarter cell).
    #[must_use]
    pub fn line_of_sight(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / (self.resolution / 4.0)).ceil() as usize + 1;
        (0..=n).all(|k| {
            let t = k as f64 / n as f64;
            !self.blocked_at([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])])
        })
    }

    /// The free cells of the largest 4-connected free region.
    #[must_use]
    pub fn largest_region(&self) -> Vec<(usize, usize)> {
        let mut seen = self.blocked.clone();
        let mut best: Vec<(usize, usize)> = Vec::new();
        for start in 0..seen.len() {
            if seen[start] {
                continue;
            }
            seen[start] = true;
            let mut region = vec![(start % self.width, start / self.width)];
            let mut k = 0;
            while k < region.len() {
                let (i, j) = region[k];
                k += 1;
                let mut push = |x: usize, y: usize| {
                    let idx = y * self.width + x;
                    if !seen[idx] {
                        seen[idx] = true;
                        region.push((x, y));
                    }
                };
                if i > 0 {
                    push(i - 1, j);
                }
                if j > 0 {
                    push(i, j - 1);
                }
                if i + 1 < self.width {
                    push(i + 1, j);
                }
                if j + 1 < self.height {
                    push(i, j + 1);
                }
            }
            if region.len() > best.len() {
                best = region;
            }
        }
        best
    }

    /// The free cell nearest to `p` (ties: lowest index), by a ring search up to `max` metres.
    #[must_use]
    pub fn nearest_free(&self, p: [f64; 2], max: f64) -> Option<[f64; 2]> {
        let mut best: Option<(f64, [f64; 2])> = None;
        let r = (max / self.resolution).ceil() as i64;
        let (ci, cj) = (
            ((p[0] - self.origin[0]) / self.resolution).floor() as i64,
            ((p[1] - self.origin[1]) / self.resolution).floor() as i64,
        );
        for j in cj - r..=cj + r {
            for i in ci - r..=ci + r {
                if i < 0 || j < 0 || i as usize >= self.width || j as usize >= self.height {
                    continue;
                }
                if self.blocked[j as usize * self.width + i as usize] {
                    continue;
                }
                let c = self.centre(i as usize, j as usize);
                let d = (c[0] - p[0]).hypot(c[1] - p[1]);
                if d <= max && best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, c));
                }
            }
        }
        best.map(|(_, c)| c)
    }

    /// A* from `a` to `b` over free cells (8-connected), then shortened by line of sight:
    /// the waypoints after `a`, ending exactly at `b`. `None` when no path exists.
    #[must_use]
    pub fn plan(&self, a: [f64; 2], b: [f64; 2]) -> Option<Vec<[f64; 2]>> {
        let (sa, sb) = (self.cell_of(a)?, self.cell_of(b)?);
        let idx = |(i, j): (usize, usize)| j * self.width + i;
        if self.blocked[idx(sa)] || self.blocked[idx(sb)] {
            return None;
        }
        let h = |(i, j): (usize, usize)| {
            let (dx, dy) = (i as f64 - sb.0 as f64, j as f64 - sb.1 as f64);
            dx.hypot(dy)
        };
        let n = self.width * self.height;
        let mut g = vec![f64::INFINITY; n];
        let mut parent = vec![usize::MAX; n];
        let mut heap = BinaryHeap::new();
        g[idx(sa)] = 0.0;
        heap.push(Reverse(((h(sa) * 1000.0) as u64, idx(sa))));
        let goal = idx(sb);
        while let Some(Reverse((_, cur))) = heap.pop() {
            if cur == goal {
                break;
            }
            let (ci, cj) = ((cur % self.width) as i64, (cur / self.width) as i64);
            for (di, dj) in [
                (1, 0),
                (-1, 0),
                (0, 1),
                (0, -1),
                (1, 1),
                (1, -1),
                (-1, 1),
                (-1, -1),
            ] {
                let (x, y) = (ci + di, cj + dj);
                if x < 0 || y < 0 || x as usize >= self.width || y as usize >= self.height {
                    continue;
                }
                let next = y as usize * self.width + x as usize;
                if self.blocked[next] {
                    continue;
                }
                let cost = g[cur] + if di != 0 && dj != 0 { 2f64.sqrt() } else { 1.0 };
                if cost < g[next] {
                    g[next] = cost;
                    parent[next] = cur;
                    let f = cost + h((x as usize, y as usize));
                    heap.push(Reverse(((f * 1000.0) as u64, next)));
                }
            }
        }
        if !g[goal].is_finite() {
            return None;
        }
        let mut cells = vec![goal];
        while *cells.last().expect("non-empty") != idx(sa) {
            cells.push(parent[*cells.last().expect("non-empty")]);
        }
        cells.reverse();
        let mut pts: Vec<[f64; 2]> = cells
            .iter()
            .map(|&c| self.centre(c % self.width, c / self.width))
            .collect();
        pts[0] = a;
        *pts.last_mut().expect("non-empty") = b;
        // Line-of-sight shortening: from each kept point, jump to the farthest visible one.
        let mut out = Vec::new();
        let mut k = 0;
        while k + 1 < pts.len() {
            let mut j = pts.len() - 1;
            while j > k + 1 && !self.line_of_sight(pts[k], pts[j]) {
                j -= 1;
            }
            out.push(pts[j]);
            k = j;
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_star_goes_round_a_wall() {
        let mut r = Raster::new([0.0, 0.0], [4.0, 4.0], 0.05);
        r.block_segment([2.0, 0.0], [2.0, 3.0]);
        let path = r.plan([1.0, 1.0], [3.0, 1.0]).unwrap();
        assert_eq!(*path.last().unwrap(), [3.0, 1.0]);
        let mut prev = [1.0, 1.0];
        for p in &path {
            assert!(r.line_of_sight(prev, *p));
            prev = *p;
        }
        assert!(path.iter().any(|p| p[1] > 3.0));
        r.block_segment([2.0, 3.0], [2.0, 4.0]);
        assert!(r.plan([1.0, 1.0], [3.0, 1.0]).is_none());
    }
}
