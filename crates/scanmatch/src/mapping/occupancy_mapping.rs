//! Occupancy grid mapping with known poses: a map_server grid ray-cast from a laser log's
//! (SLAM-corrected) poses.
//!
//! The method is the classic one of Moravec & Elfes (1985) in the log-odds form of
//! Probabilistic Robotics (Thrun, Burgard, Fox 2005), Table 9.1 (`occupancy_grid_mapping`) with
//! the inverse range-sensor model of Table 9.2: every cell a beam passes through before its end
//! point takes `l_free`, the cell holding the end point takes `l_occ`, each cell's log-odds is the
//! sum over beams (clamped, so a wall seen a thousand times can still be opened by later beams),
//! and the prior is 0 (p = 0.5). The cells a beam crosses are found by the exact grid traversal
//! of Amanatides & Woo (1987, "A fast voxel traversal algorithm for ray tracing"), so no cell
//! is skipped or visited twice.
//!
//! A beam without a return (at or above the log's "no return" range) or longer than
//! [`MappingConfig::max_range`] clears the cells up to `max_range` and marks nothing occupied
//! (the reading says only that the way is free that far).
//!
//! The log-odds become map_server's trinary cells with map_server's default thresholds
//! (`occupied_thresh` 0.65, `free_thresh` 0.196): occupied above 0.65, free below 0.196,
//! unknown between and where no beam reached.

use crate::carmen::{CarmenLog, beam_angle};
use objloc_core::Se2;
use objloc_core::occupancy_grid::{Cell, MAX_CELLS, OccupancyGrid};

/// How the grid is built.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MappingConfig {
    /// Cell side (metres).
    pub resolution: f64,
    /// Beams are used up to this range (metres): longer ones, and those without a return,
    /// clear the cells up to it and mark nothing occupied.
    pub max_range: f64,
    /// Shortest valid range (metres); shorter readings (the robot itself, dust) are skipped.
    pub min_range: f64,
    /// Log-odds added to the end point's cell (Table 9.2's `l_occ`).
    pub log_odds_hit: f64,
    /// Log-odds added to every cell the beam crosses before its end (Table 9.2's `l_free`).
    pub log_odds_miss: f64,
    /// Each cell's log-odds stays within ±this.
    pub log_odds_clamp: f64,
    /// Free space around every end point and pose kept inside the grid (metres).
    pub margin: f64,
}

impl Default for MappingConfig {
    /// 5 cm cells, 30 m of range (the SICK logs' indoor reach; the far returns of long
    /// corridors are the least accurate), `l_occ` = ln(0.7/0.3) ≈ 0.85, `l_free` = ln(0.4/0.6)
    /// ≈ −0.41 (Probabilistic Robotics' example values, as GMapping and Cartographer's
    /// hit/miss probabilities 0.55–0.7 / 0.4–0.49 are), clamp ±10, 1 m margin.
    fn default() -> Self {
        MappingConfig {
            resolution: 0.05,
            max_range: 30.0,
            min_range: 0.05,
            log_odds_hit: (0.7f64 / 0.3).ln(),
            log_odds_miss: (0.4f64 / 0.6).ln(),
            log_odds_clamp: 10.0,
            margin: 1.0,
        }
    }
}

/// map_server's default `occupied_thresh`.
pub const OCCUPIED_THRESH: f64 = 0.65;
/// map_server's default `free_thresh`.
pub const FREE_THRESH: f64 = 0.196;

/// Why a grid could not be built.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MappingError {
    /// A setting is out of range.
    #[error("mapping: {0}")]
    Config(String),
    /// The log holds no scan.
    #[error("the log holds no laser scan (FLASER) to build a map from")]
    NoScans,
    /// The grid would be too large.
    #[error(
        "the map would be {width} × {height} cells at {resolution} m, more than {MAX_CELLS}; use a coarser --resolution or a shorter --max-range"
    )]
    TooLarge {
        /// Cells per row.
        width: usize,
        /// Rows.
        height: usize,
        /// Cell side (metres).
        resolution: f64,
    },
}

/// A log-odds grid being filled.
#[derive(Debug, Clone)]
pub struct LogOddsGrid {
    origin: [f64; 2],
    resolution: f64,
    width: usize,
    height: usize,
    log_odds: Vec<f32>,
    cfg: MappingConfig,
}

impl LogOddsGrid {
    /// An empty (all unknown) grid covering the box `min`–`max` (map frame, axis-aligned).
    pub fn new(min: [f64; 2], max: [f64; 2], cfg: MappingConfig) -> Result<Self, MappingError> {
        check(&cfg)?;
        let (w, h) = (
            ((max[0] - min[0]) / cfg.resolution).ceil().max(1.0),
            ((max[1] - min[1]) / cfg.resolution).ceil().max(1.0),
        );
        if !(w.is_finite() && h.is_finite() && w * h <= MAX_CELLS as f64) {
            return Err(MappingError::TooLarge {
                width: if w.is_finite() {
                    w as usize
                } else {
                    usize::MAX
                },
                height: if h.is_finite() {
                    h as usize
                } else {
                    usize::MAX
                },
                resolution: cfg.resolution,
            });
        }
        let (width, height) = (w as usize, h as usize);
        Ok(LogOddsGrid {
            origin: min,
            resolution: cfg.resolution,
            width,
            height,
            log_odds: vec![0.0; width * height],
            cfg,
        })
    }

    /// Adds one beam from `from` (map frame) along `bearing` (map frame): free up to the end,
    /// occupied at the end when `hit`; the end is `range` metres away.
    pub fn add_beam(&mut self, from: [f64; 2], bearing: f64, range: f64, hit: bool) {
        let (s, c) = bearing.sin_cos();
        let to = [from[0] + range * c, from[1] + range * s];
        let (miss, occ, clamp) = (
            self.cfg.log_odds_miss as f32,
            self.cfg.log_odds_hit as f32,
            self.cfg.log_odds_clamp as f32,
        );
        let end = self.cell_index(to);
        let mut cells = Vec::new();
        self.traverse(from, to, &mut cells);
        // Table 9.2's obstacle thickness α (one cell): before a return, the cells whose centre
        // lies within α of the end are neither cleared nor marked, so beams grazing a wall do
        // not erode it.
        let keep_from = if hit {
            range - self.resolution
        } else {
            f64::INFINITY
        };
        for k in cells {
            if Some(k) == end {
                continue;
            }
            let (i, j) = ((k % self.width) as f64, (k / self.width) as f64);
            let centre = [
                self.origin[0] + (i + 0.5) * self.resolution - from[0],
                self.origin[1] + (j + 0.5) * self.resolution - from[1],
            ];
            if centre[0] * c + centre[1] * s < keep_from {
                self.log_odds[k] = (self.log_odds[k] + miss).max(-clamp);
            }
        }
        if hit && let Some(k) = end {
            self.log_odds[k] = (self.log_odds[k] + occ).min(clamp);
        }
    }

    /// Adds one scan taken at laser pose `pose` (map frame): `ranges[b]` along `bearings[b]`
    /// in the laser frame; readings at or above `no_return` are misses.
    pub fn add_scan(&mut self, pose: Se2, bearings: &[f64], ranges: &[f64], no_return: f64) {
        let from = [pose.x, pose.y];
        for (&a, &r) in bearings.iter().zip(ranges) {
            if !(r.is_finite() && r >= self.cfg.min_range) {
                continue;
            }
            let returned = r < no_return && r <= self.cfg.max_range;
            let reach = if returned { r } else { self.cfg.max_range };
            self.add_beam(from, pose.theta + a, reach, returned);
        }
    }

    /// The index of the cell holding `p`, if inside.
    fn cell_index(&self, p: [f64; 2]) -> Option<usize> {
        let (i, j) = (
            ((p[0] - self.origin[0]) / self.resolution).floor(),
            ((p[1] - self.origin[1]) / self.resolution).floor(),
        );
        (i >= 0.0 && j >= 0.0 && (i as usize) < self.width && (j as usize) < self.height)
            .then(|| j as usize * self.width + i as usize)
    }

    /// Amanatides & Woo: the cells the segment `from`–`to` crosses, in order, clipped to the
    /// grid (the segment is walked from its start; cells outside the grid are left out).
    fn traverse(&self, from: [f64; 2], to: [f64; 2], out: &mut Vec<usize>) {
        let r = self.resolution;
        let (gx, gy) = (
            (from[0] - self.origin[0]) / r,
            (from[1] - self.origin[1]) / r,
        );
        let (ex, ey) = ((to[0] - self.origin[0]) / r, (to[1] - self.origin[1]) / r);
        let (mut i, mut j) = (gx.floor() as i64, gy.floor() as i64);
        let (ei, ej) = (ex.floor() as i64, ey.floor() as i64);
        let (dx, dy) = (ex - gx, ey - gy);
        let step_i = if dx > 0.0 { 1 } else { -1 };
        let step_j = if dy > 0.0 { 1 } else { -1 };
        let t_delta_x = if dx != 0.0 {
            1.0 / dx.abs()
        } else {
            f64::INFINITY
        };
        let t_delta_y = if dy != 0.0 {
            1.0 / dy.abs()
        } else {
            f64::INFINITY
        };
        let mut t_max_x = if dx > 0.0 {
            (gx.floor() + 1.0 - gx) * t_delta_x
        } else if dx < 0.0 {
            (gx - gx.floor()) * t_delta_x
        } else {
            f64::INFINITY
        };
        let mut t_max_y = if dy > 0.0 {
            (gy.floor() + 1.0 - gy) * t_delta_y
        } else if dy < 0.0 {
            (gy - gy.floor()) * t_delta_y
        } else {
            f64::INFINITY
        };
        let cells = (ei - i).unsigned_abs() + (ej - j).unsigned_abs() + 1;
        for _ in 0..cells {
            if i >= 0 && j >= 0 && (i as usize) < self.width && (j as usize) < self.height {
                out.push(j as usize * self.width + i as usize);
            }
            if i == ei && j == ej {
                break;
            }
            if t_max_x < t_max_y {
                t_max_x += t_delta_x;
                i += step_i;
            } else {
                t_max_y += t_delta_y;
                j += step_j;
            }
        }
    }

    /// The log-odds of every cell, row-major from the bottom row.
    #[must_use]
    pub fn log_odds(&self) -> &[f32] {
        &self.log_odds
    }

    /// The trinary map_server grid (thresholds [`OCCUPIED_THRESH`], [`FREE_THRESH`]).
    #[must_use]
    pub fn to_grid(&self) -> OccupancyGrid {
        let cells = self
            .log_odds
            .iter()
            .map(|&l| {
                let p = 1.0 - 1.0 / (1.0 + f64::from(l).exp());
                if p > OCCUPIED_THRESH {
                    Cell::Occupied
                } else if p < FREE_THRESH {
                    Cell::Free
                } else {
                    Cell::Unknown
                }
            })
            .collect();
        OccupancyGrid {
            width: self.width,
            height: self.height,
            resolution: self.resolution,
            origin: [self.origin[0], self.origin[1], 0.0],
            cells,
        }
    }
}

fn check(cfg: &MappingConfig) -> Result<(), MappingError> {
    let pos = |v: f64| v.is_finite() && v > 0.0;
    if !pos(cfg.resolution) {
        return Err(MappingError::Config(format!(
            "resolution is {}, expected a positive distance",
            cfg.resolution
        )));
    }
    if !(pos(cfg.max_range) && cfg.min_range >= 0.0 && cfg.min_range < cfg.max_range) {
        return Err(MappingError::Config(format!(
            "ranges {}–{} m: expected 0 ≤ min < max, finite",
            cfg.min_range, cfg.max_range
        )));
    }
    if !(pos(cfg.log_odds_hit)
        && cfg.log_odds_miss < 0.0
        && pos(cfg.log_odds_clamp)
        && cfg.margin.is_finite()
        && cfg.margin >= 0.0)
    {
        return Err(MappingError::Config(format!(
            "log-odds hit {} must be positive, miss {} negative, clamp {} positive, margin {} non-negative",
            cfg.log_odds_hit, cfg.log_odds_miss, cfg.log_odds_clamp, cfg.margin
        )));
    }
    Ok(())
}

/// The grid of the scans of `log` whose indices `keep` accepts, ray-cast from their printed
/// (corrected) laser poses; the grid covers every pose and every end point used, plus
/// [`MappingConfig::margin`] (beams without a return clear cells up to its edge).
pub fn map_from_log(
    log: &CarmenLog,
    cfg: &MappingConfig,
    keep: impl Fn(usize) -> bool,
) -> Result<OccupancyGrid, MappingError> {
    check(cfg)?;
    let no_return = log.max_range_m;
    let (mut min, mut max) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let mut used = 0usize;
    for (k, s) in log.scans.iter().enumerate() {
        if !keep(k) {
            continue;
        }
        used += 1;
        let n = s.ranges.len();
        let p = s.laser_pose;
        let mut grow = |x: f64, y: f64| {
            min = [min[0].min(x), min[1].min(y)];
            max = [max[0].max(x), max[1].max(y)];
        };
        grow(p.x, p.y);
        for (b, &r) in s.ranges.iter().enumerate() {
            if !(r.is_finite() && r >= cfg.min_range) {
                continue;
            }
            // Only end points bound the grid: a beam without a return clears up to the grid's
            // edge, not out to max_range.
            if r < no_return && r <= cfg.max_range {
                let a = p.theta + beam_angle(b, n);
                grow(p.x + r * a.cos(), p.y + r * a.sin());
            }
        }
    }
    if used == 0 {
        return Err(MappingError::NoScans);
    }
    // Cell boundaries on multiples of the resolution, so maps of one log line up.
    let r = cfg.resolution;
    let lo = [
        ((min[0] - cfg.margin) / r).floor() * r,
        ((min[1] - cfg.margin) / r).floor() * r,
    ];
    let hi = [max[0] + cfg.margin, max[1] + cfg.margin];
    let mut grid = LogOddsGrid::new(lo, hi, *cfg)?;
    let mut bearings = Vec::new();
    for (k, s) in log.scans.iter().enumerate() {
        if !keep(k) {
            continue;
        }
        let n = s.ranges.len();
        bearings.clear();
        bearings.extend((0..n).map(|b| beam_angle(b, n)));
        grid.add_scan(s.laser_pose, &bearings, &s.ranges, no_return);
    }
    Ok(grid.to_grid())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn traversal_visits_every_crossed_cell_once_in_order() {
        let cfg = MappingConfig {
            resolution: 1.0,
            margin: 0.0,
            ..MappingConfig::default()
        };
        let g = LogOddsGrid::new([0.0, 0.0], [10.0, 10.0], cfg).unwrap();
        let mut out = Vec::new();
        // y = 0.5 + 0.7 (x − 0.5) / 3 crosses y = 1 at x ≈ 2.64, inside column 2.
        g.traverse([0.5, 0.5], [3.5, 1.2], &mut out);
        assert_eq!(out, vec![0, 1, 2, 12, 13]);
        out.clear();
        g.traverse([5.5, 5.5], [5.5, 2.2], &mut out);
        assert_eq!(out, vec![55, 45, 35, 25]);
        out.clear();
        // Leaving the grid: only the cells inside are listed.
        g.traverse([8.5, 0.5], [12.5, 0.5], &mut out);
        assert_eq!(out, vec![8, 9]);
    }

    #[test]
    fn a_beam_clears_its_way_and_marks_its_end() {
        let cfg = MappingConfig {
            resolution: 0.1,
            margin: 0.0,
            ..MappingConfig::default()
        };
        let mut g = LogOddsGrid::new([0.0, 0.0], [2.0, 1.0], cfg).unwrap();
        // Four misses take a cell below map_server's free threshold (4 × −0.41 < ln(0.196/0.804)).
        for _ in 0..4 {
            g.add_beam([0.05, 0.55], 0.0, 1.5, true);
        }
        let grid = g.to_grid();
        assert_eq!(grid.cell(15, 5), Cell::Occupied);
        assert!((0..14).all(|i| grid.cell(i, 5) == Cell::Free));
        // The obstacle thickness: the cell just before the end is left alone.
        assert_eq!(grid.cell(14, 5), Cell::Unknown);
        assert_eq!(grid.cell(16, 5), Cell::Unknown);
        assert_eq!(grid.cell(5, 4), Cell::Unknown);
        // A miss clears but marks nothing.
        let mut g = LogOddsGrid::new([0.0, 0.0], [2.0, 1.0], cfg).unwrap();
        for _ in 0..4 {
            g.add_beam([0.05, 0.55], 0.0, 1.5, false);
        }
        assert_eq!(g.to_grid().cell(15, 5), Cell::Unknown);
    }

    #[test]
    fn bad_settings_are_refused() {
        let bad = MappingConfig {
            resolution: 0.0,
            ..MappingConfig::default()
        };
        assert!(LogOddsGrid::new([0.0; 2], [1.0; 2], bad).is_err());
        let huge = MappingConfig {
            resolution: 1e-4,
            ..MappingConfig::default()
        };
        assert!(matches!(
            LogOddsGrid::new([0.0; 2], [1e3; 2], huge),
            Err(MappingError::TooLarge { .. })
        ));
    }

    fn intel() -> Option<CarmenLog> {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/data/laser/intel-corrected.log.gz");
        if !p.exists() {
            eprintln!("skipped: ../shared/data/laser/intel-corrected.log.gz not present");
            return None;
        }
        Some(crate::carmen::read_carmen(&p, &crate::carmen::CarmenOptions::default()).unwrap())
    }

    /// The walls of a map built from the even scans are where the odd scans (held out) end.
    #[test]
    fn held_out_scans_end_on_the_intel_maps_walls() {
        let Some(log) = intel() else { return };
        let cfg = MappingConfig::default();
        let grid = map_from_log(&log, &cfg, |k| k % 2 == 0).unwrap();
        let (mut near, mut total) = (0usize, 0usize);
        for s in log.scans.iter().skip(1).step_by(2) {
            let n = s.ranges.len();
            for (b, &r) in s.ranges.iter().enumerate() {
                if !(r > cfg.min_range && r < cfg.max_range.min(log.max_range_m)) {
                    continue;
                }
                let a = s.laser_pose.theta + beam_angle(b, n);
                let (i, j) =
                    grid.cell_of(s.laser_pose.x + r * a.cos(), s.laser_pose.y + r * a.sin());
                total += 1;
                let hit = (-1..=1)
                    .any(|di| (-1..=1).any(|dj| grid.cell(i + di, j + dj) == Cell::Occupied));
                near += usize::from(hit);
            }
        }
        let share = near as f64 / total as f64;
        eprintln!("{near} of {total} held-out end points on or next to a wall ({share:.3})");
        assert!(total > 50_000 && share >= 0.9, "{share}");
        // Not trivially so: most of the grid is free or unknown, walls are few.
        let occupied = grid.cells.iter().filter(|c| **c == Cell::Occupied).count();
        let free = grid.cells.iter().filter(|c| **c == Cell::Free).count();
        assert!(occupied * 10 < free, "{occupied} occupied, {free} free");
        // Written and read back, the grid is the same.
        let dir = tempfile::tempdir().unwrap();
        let y = dir.path().join("intel.yaml");
        grid.save(&y).unwrap();
        assert_eq!(OccupancyGrid::load(&y).unwrap(), grid);
    }
}
