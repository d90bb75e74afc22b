//! A few rooms of a real building: a window of a ROS map_server floor plan (the Willow Garage
//! map in `../shared/data/maps`), moved so that its lower-left corner is the map origin, and
//! what the localizer needs from it: the free space as rectangles (where particles may start)
//! and the occupied cell centres (the reference points scan matching refines against).

use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use serde::{Deserialize, Serialize};

/// A window of a grid, in cells of the source (column, row from the bottom).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct CropWindow {
    /// First column.
    pub col: usize,
    /// First row (from the bottom).
    pub row: usize,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
}

/// Why a window cannot be cut.
#[derive(Debug, thiserror::Error, PartialEq)]
#[error("crop window {window:?} does not fit the {width} × {height} grid")]
pub struct CropError {
    /// The window asked for.
    pub window: CropWindow,
    /// Grid width.
    pub width: usize,
    /// Grid height.
    pub height: usize,
}

/// The cells of `window`, with the origin at `[0, 0, 0]` (yaw of the source is dropped: the
/// window is taken in the grid's own axes).
pub fn crop(grid: &OccupancyGrid, window: CropWindow) -> Result<OccupancyGrid, CropError> {
    let fits = window.width > 0
        && window.height > 0
        && window.col + window.width <= grid.width
        && window.row + window.height <= grid.height;
    if !fits {
        return Err(CropError {
            window,
            width: grid.width,
            height: grid.height,
        });
    }
    let mut cells = Vec::with_capacity(window.width * window.height);
    for j in window.row..window.row + window.height {
        let start = j * grid.width + window.col;
        cells.extend_from_slice(&grid.cells[start..start + window.width]);
    }
    Ok(OccupancyGrid {
        width: window.width,
        height: window.height,
        resolution: grid.resolution,
        origin: [0.0, 0.0, 0.0],
        cells,
    })
}

/// The free space as axis-aligned rectangles (polygons for `ObjectMap::free_space`): blocks of
/// `block` × `block` cells that are all free, merged along rows. Coarse blocks keep the
/// polygon count in the hundreds, so the free-space test stays cheap; `margin` further cells
/// around a block must not be occupied (the robot's body).
#[must_use]
pub fn free_rectangles(grid: &OccupancyGrid, block: usize, margin: usize) -> Vec<Vec<[f64; 2]>> {
    let block = block.max(1);
    let m = margin as i64;
    let free_block = |bi: usize, bj: usize| {
        let (i0, j0) = ((bi * block) as i64, (bj * block) as i64);
        for j in j0..j0 + block as i64 {
            for i in i0..i0 + block as i64 {
                if grid.cell(i, j) != Cell::Free {
                    return false;
                }
            }
        }
        for j in j0 - m..j0 + block as i64 + m {
            for i in i0 - m..i0 + block as i64 + m {
                if grid.cell(i, j) == Cell::Occupied {
                    return false;
                }
            }
        }
        true
    };
    let side = block as f64 * grid.resolution;
    let (bw, bh) = (grid.width / block, grid.height / block);
    let mut out = Vec::new();
    for bj in 0..bh {
        let mut bi = 0;
        while bi < bw {
            if !free_block(bi, bj) {
                bi += 1;
                continue;
            }
            let start = bi;
            while bi < bw && free_block(bi, bj) {
                bi += 1;
            }
            let (x0, x1) = (start as f64 * side, bi as f64 * side);
            let (y0, y1) = (bj as f64 * side, (bj + 1) as f64 * side);
            out.push(vec![[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
        }
    }
    out
}

pub use objloc_localizer::scan_refinement::{close_border, occupied_points};

#[cfg(test)]
mod tests {
    use super::*;

    fn grid() -> OccupancyGrid {
        // 8 × 6 cells: a wall along row 3 from column 0 to 4, unknown column 7.
        let mut cells = vec![Cell::Free; 48];
        for i in 0..5 {
            cells[3 * 8 + i] = Cell::Occupied;
        }
        for j in 0..6 {
            cells[j * 8 + 7] = Cell::Unknown;
        }
        OccupancyGrid {
            width: 8,
            height: 6,
            resolution: 0.5,
            origin: [10.0, 20.0, 0.0],
            cells,
        }
    }

    #[test]
    fn a_crop_keeps_its_cells_and_starts_at_the_origin() {
        let g = grid();
        let w = CropWindow {
            col: 2,
            row: 2,
            width: 4,
            height: 3,
        };
        let c = crop(&g, w).unwrap();
        assert_eq!((c.width, c.height, c.origin), (4, 3, [0.0, 0.0, 0.0]));
        assert_eq!(c.cell(0, 1), Cell::Occupied);
        assert_eq!(c.cell(3, 1), Cell::Free);
        assert_eq!(
            occupied_points(&c),
            vec![[0.25, 0.75], [0.75, 0.75], [1.25, 0.75]]
        );
        assert!(crop(&g, CropWindow { col: 6, ..w }).is_err());
        let closed = close_border(&c, 2);
        assert_eq!((closed.width, closed.height), (10, 9));
        assert_eq!(closed.origin, [-1.5, -1.5, 0.0]);
        // The ring lies just outside the crop; the crop's own cells keep their places.
        assert_eq!(closed.at(-0.25, 0.5), Cell::Occupied);
        assert_eq!(closed.at(-0.75, 0.5), Cell::Free);
        assert_eq!(closed.at(0.25, 0.75), Cell::Occupied);
        assert_eq!(closed.at(1.75, 0.25), Cell::Free);
        assert_eq!(closed.at(2.25, 0.25), Cell::Occupied);
    }

    #[test]
    fn free_rectangles_avoid_walls_and_unknown_cells() {
        let g = grid();
        let rects = free_rectangles(&g, 1, 0);
        // Rows 0–2 and 4–5 free over columns 0–6 (7 unknown); row 3 free only at 5–6.
        assert_eq!(rects.len(), 6);
        assert!(rects.contains(&vec![[2.5, 1.5], [3.5, 1.5], [3.5, 2.0], [2.5, 2.0]]));
        for r in &rects {
            assert!(r[1][0] <= 3.5 + 1e-12);
        }
        // A one-cell margin leaves only column 6 in rows 2–4 next to the wall.
        let kept = free_rectangles(&g, 1, 1);
        assert_eq!(kept.len(), 6);
        assert!(
            kept.iter()
                .filter(|r| r[0][1] >= 1.0 && r[0][1] < 2.5)
                .all(|r| r[0][0] == 3.0 && r[1][0] == 3.5)
        );
    }
}
