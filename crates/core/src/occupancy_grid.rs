//! ROS `map_server` occupancy grids: a YAML file naming a PGM image, its resolution, origin and
//! thresholds. objloc reads them as floor plans (walls for the simulator, free space for global
//! initialization, a likelihood field for scan updates) and writes them for ROS tools.
//!
//! Cell values follow map_server's `trinary` mode: with `p = (255 − v) / 255` (or `v / 255` when
//! `negate: 1`), a cell is occupied when `p > occupied_thresh`, free when `p < free_thresh`,
//! unknown otherwise. Row 0 of the image is the top (largest y), as map_server reads it.

use crate::error::{FormatError, read_limited, read_text_limited, write_atomic};
use std::path::{Path, PathBuf};

/// One cell's state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cell {
    /// Known to be free.
    Free,
    /// Known to be occupied.
    Occupied,
    /// Not observed.
    Unknown,
}

/// An occupancy grid in the map frame.
#[derive(Debug, Clone, PartialEq)]
pub struct OccupancyGrid {
    /// Cells per row.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Cell side (metres).
    pub resolution: f64,
    /// Map-frame pose of the lower-left corner of cell (0, 0) as `[x, y, yaw]`.
    pub origin: [f64; 3],
    /// Row-major cells, row 0 at the bottom (smallest y).
    pub cells: Vec<Cell>,
}

/// Largest image accepted (cells), so a header claiming absurd sizes fails before allocating.
pub const MAX_CELLS: usize = 1 << 28;

impl OccupancyGrid {
    /// The state of cell `(i, j)` (column, row from the bottom); out of range is `Unknown`.
    #[must_use]
    pub fn cell(&self, i: i64, j: i64) -> Cell {
        if i < 0 || j < 0 || i as usize >= self.width || j as usize >= self.height {
            return Cell::Unknown;
        }
        self.cells[j as usize * self.width + i as usize]
    }

    /// The cell holding map-frame point `(x, y)`.
    #[must_use]
    pub fn cell_of(&self, x: f64, y: f64) -> (i64, i64) {
        let (s, c) = (-self.origin[2]).sin_cos();
        let (dx, dy) = (x - self.origin[0], y - self.origin[1]);
        let (lx, ly) = (c * dx - s * dy, s * dx + c * dy);
        (
            (lx / self.resolution).floor() as i64,
            (ly / self.resolution).floor() as i64,
        )
    }

    /// The map-frame centre of cell `(i, j)`.
    #[must_use]
    pub fn cell_center(&self, i: i64, j: i64) -> [f64; 2] {
        let (lx, ly) = (
            (i as f64 + 0.5) * self.resolution,
            (j as f64 + 0.5) * self.resolution,
        );
        let (s, c) = self.origin[2].sin_cos();
        [
            self.origin[0] + c * lx - s * ly,
            self.origin[1] + s * lx + c * ly,
        ]
    }

    /// The state at map-frame point `(x, y)`.
    #[must_use]
    pub fn at(&self, x: f64, y: f64) -> Cell {
        let (i, j) = self.cell_of(x, y);
        self.cell(i, j)
    }

    /// Reads a map_server YAML file and the PGM image it names (relative to the YAML).
    pub fn load(yaml: &Path) -> Result<Self, FormatError> {
        let meta = MapYaml::parse(&read_text_limited(yaml, 1 << 20)?, yaml)?;
        let image = yaml.parent().unwrap_or(Path::new(".")).join(&meta.image);
        let (w, h, pixels) = read_pgm(&image)?;
        let mut cells = vec![Cell::Unknown; w * h];
        for row in 0..h {
            for col in 0..w {
                let v = f64::from(pixels[row * w + col]) / 255.0;
                let p = if meta.negate { v } else { 1.0 - v };
                let cell = if p > meta.occupied_thresh {
                    Cell::Occupied
                } else if p < meta.free_thresh {
                    Cell::Free
                } else {
                    Cell::Unknown
                };
                cells[(h - 1 - row) * w + col] = cell;
            }
        }
        Ok(OccupancyGrid {
            width: w,
            height: h,
            resolution: meta.resolution,
            origin: meta.origin,
            cells,
        })
    }

    /// Writes `<stem>.yaml` and `<stem>.pgm` (free 254, occupied 0, unknown 205, as map_saver).
    pub fn save(&self, yaml: &Path) -> Result<(), FormatError> {
        let pgm: PathBuf = yaml.with_extension("pgm");
        let mut bytes = format!("P5\n# objloc\n{} {}\n255\n", self.width, self.height).into_bytes();
        for row in (0..self.height).rev() {
            for col in 0..self.width {
                bytes.push(match self.cells[row * self.width + col] {
                    Cell::Free => 254,
                    Cell::Occupied => 0,
                    Cell::Unknown => 205,
                });
            }
        }
        write_atomic(&pgm, &bytes)?;
        let name = pgm
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let text = format!(
            "image: {name}\nresolution: {}\norigin: [{}, {}, {}]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
            self.resolution, self.origin[0], self.origin[1], self.origin[2]
        );
        write_atomic(yaml, text.as_bytes())
    }
}

/// The fields of a map_server YAML file objloc uses.
#[derive(Debug, Clone, PartialEq)]
struct MapYaml {
    image: String,
    resolution: f64,
    origin: [f64; 3],
    negate: bool,
    occupied_thresh: f64,
    free_thresh: f64,
}

impl MapYaml {
    /// Parses the flat `key: value` YAML map_server writes (no nesting, `#` comments).
    fn parse(text: &str, path: &Path) -> Result<Self, FormatError> {
        let mut m = MapYaml {
            image: String::new(),
            resolution: 0.0,
            origin: [0.0; 3],
            negate: false,
            occupied_thresh: 0.65,
            free_thresh: 0.196,
        };
        let (mut has_image, mut has_res) = (false, false);
        for (n, raw) in text.lines().enumerate() {
            let line = raw.split(" #").next().unwrap_or("").trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let Some((key, value)) = line.split_once(':') else {
                return Err(FormatError::line(
                    path,
                    n + 1,
                    format!("`{line}` is not `key: value`"),
                ));
            };
            let value = value.trim().trim_matches(|c| c == '"' || c == '\'');
            let num = |v: &str| v.trim().parse::<f64>().ok().filter(|x| x.is_finite());
            let bad = |what: &str| {
                FormatError::line(
                    path,
                    n + 1,
                    format!("`{key}` is `{value}`, expected {what}"),
                )
            };
            match key.trim() {
                "image" => (m.image, has_image) = (value.to_string(), true),
                "resolution" => {
                    m.resolution = num(value)
                        .filter(|r| *r > 0.0)
                        .ok_or_else(|| bad("a positive number"))?;
                    has_res = true;
                }
                "origin" => {
                    let inner = value.trim_start_matches('[').trim_end_matches(']');
                    let parts: Vec<Option<f64>> = inner.split(',').map(num).collect();
                    if parts.len() != 3 || parts.iter().any(Option::is_none) {
                        return Err(bad("[x, y, yaw]"));
                    }
                    m.origin = [
                        parts[0].unwrap_or(0.0),
                        parts[1].unwrap_or(0.0),
                        parts[2].unwrap_or(0.0),
                    ];
                }
                "negate" => m.negate = num(value).ok_or_else(|| bad("0 or 1"))? != 0.0,
                "occupied_thresh" => {
                    m.occupied_thresh = num(value).ok_or_else(|| bad("a number in [0, 1]"))?
                }
                "free_thresh" => {
                    m.free_thresh = num(value).ok_or_else(|| bad("a number in [0, 1]"))?
                }
                _ => {}
            }
        }
        if !has_image {
            return Err(FormatError::field(
                path,
                "image",
                "is missing, expected the PGM file name",
            ));
        }
        if !has_res {
            return Err(FormatError::field(
                path,
                "resolution",
                "is missing, expected metres per cell",
            ));
        }
        Ok(m)
    }
}

/// Reads a binary (P5) or ASCII (P2) 8-bit PGM.
fn read_pgm(path: &Path) -> Result<(usize, usize, Vec<u8>), FormatError> {
    let bytes = read_limited(path, MAX_CELLS as u64 * 4 + 4096)?;
    let mut pos = 0usize;
    let mut token = || -> Option<String> {
        loop {
            while pos < bytes.len() && bytes[pos].is_ascii_whitespace() {
                pos += 1;
            }
            if pos < bytes.len() && bytes[pos] == b'#' {
                while pos < bytes.len() && bytes[pos] != b'\n' {
                    pos += 1;
                }
                continue;
            }
            break;
        }
        let start = pos;
        while pos < bytes.len() && !bytes[pos].is_ascii_whitespace() {
            pos += 1;
        }
        (pos > start).then(|| String::from_utf8_lossy(&bytes[start..pos]).into_owned())
    };
    let magic = token().unwrap_or_default();
    if magic != "P5" && magic != "P2" {
        return Err(FormatError::file(
            path,
            format!("starts with `{magic}`, expected a PGM image (P5 or P2)"),
        ));
    }
    let mut header = [0usize; 3];
    for (k, name) in ["width", "height", "maxval"].iter().enumerate() {
        header[k] = token()
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| FormatError::file(path, format!("PGM header has no valid {name}")))?;
    }
    let [w, h, maxval] = header;
    if w == 0 || h == 0 || w.saturating_mul(h) > MAX_CELLS {
        return Err(FormatError::file(
            path,
            format!("PGM is {w} × {h}, expected 1 to {MAX_CELLS} cells"),
        ));
    }
    if maxval == 0 || maxval > 255 {
        return Err(FormatError::file(
            path,
            format!("PGM maxval is {maxval}, expected 1..=255 (8-bit)"),
        ));
    }
    let n = w * h;
    let scale = |v: usize| ((v * 255) / maxval).min(255) as u8;
    if magic == "P5" {
        let data = &bytes[(pos + 1).min(bytes.len())..];
        if data.len() < n {
            return Err(FormatError::file(
                path,
                format!("PGM is truncated: {} of {n} pixels", data.len()),
            ));
        }
        Ok((
            w,
            h,
            data[..n].iter().map(|&v| scale(usize::from(v))).collect(),
        ))
    } else {
        let mut out = Vec::with_capacity(n);
        for i in 0..n {
            let v: usize = token().and_then(|t| t.parse().ok()).ok_or_else(|| {
                FormatError::file(path, format!("PGM is truncated or bad at pixel {i} of {n}"))
            })?;
            out.push(scale(v.min(maxval)));
        }
        Ok((w, h, out))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shared_map() -> Option<PathBuf> {
        let p = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../../shared/data/maps/willow-full-0.05.yaml");
        p.exists().then_some(p)
    }

    #[test]
    fn reads_the_willow_garage_map() {
        let Some(p) = shared_map() else {
            eprintln!("skipped: ../shared/data not present");
            return;
        };
        let g = OccupancyGrid::load(&p).unwrap();
        assert_eq!((g.width, g.height), (1165, 945));
        assert_eq!(g.resolution, 0.05);
        let occupied = g.cells.iter().filter(|c| **c == Cell::Occupied).count();
        let free = g.cells.iter().filter(|c| **c == Cell::Free).count();
        assert!(
            occupied > 10_000 && free > 100_000,
            "{occupied} occupied, {free} free"
        );
    }

    #[test]
    fn save_then_load_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        let cells = (0..12)
            .map(|k| [Cell::Free, Cell::Occupied, Cell::Unknown][k % 3])
            .collect();
        let g = OccupancyGrid {
            width: 4,
            height: 3,
            resolution: 0.1,
            origin: [1.0, -2.0, 0.0],
            cells,
        };
        let y = dir.path().join("m.yaml");
        g.save(&y).unwrap();
        assert_eq!(OccupancyGrid::load(&y).unwrap(), g);
        assert_eq!(g.cell_of(1.05, -1.95), (0, 0));
        assert_eq!(g.at(1.15, -1.95), Cell::Occupied);
        let c = g.cell_center(2, 1);
        assert!((c[0] - 1.25).abs() < 1e-12 && (c[1] + 1.85).abs() < 1e-12);
    }

    #[test]
    fn malformed_maps_are_rejected_clearly() {
        let dir = tempfile::tempdir().unwrap();
        let y = dir.path().join("m.yaml");
        std::fs::write(&y, "image: m.pgm\nresolution: fine\n").unwrap();
        assert!(
            OccupancyGrid::load(&y)
                .unwrap_err()
                .to_string()
                .contains("m.yaml:2: `resolution` is `fine`")
        );
        std::fs::write(&y, "resolution: 0.05\n").unwrap();
        assert!(
            OccupancyGrid::load(&y)
                .unwrap_err()
                .to_string()
                .contains("field `image`")
        );
        std::fs::write(&y, "image: m.pgm\nresolution: 0.05\n").unwrap();
        std::fs::write(
            dir.path().join("m.pgm"),
            b"P5\n999999999 999999999\n255\n\0\0",
        )
        .unwrap();
        assert!(
            OccupancyGrid::load(&y)
                .unwrap_err()
                .to_string()
                .contains("expected 1 to")
        );
        std::fs::write(dir.path().join("m.pgm"), b"P5\n4 4\n255\n\0\0").unwrap();
        assert!(
            OccupancyGrid::load(&y)
                .unwrap_err()
                .to_string()
                .contains("truncated")
        );
        std::fs::write(dir.path().join("m.pgm"), b"P6\n4 4\n255\n").unwrap();
        assert!(
            OccupancyGrid::load(&y)
                .unwrap_err()
                .to_string()
                .contains("expected a PGM")
        );
    }
}
