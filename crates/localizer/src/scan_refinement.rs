//! The fine stage of coarse-to-fine: every hypothesis the objects proposed is refined by
//! matching the horizontal scan against the map's walls (point-to-point ICP from the
//! hypothesis mean, the local matcher of objloc-scanmatch), as the hybrid-map paper refines its
//! coarse pose by scan matching (Sec. 4.3), but against the floor plan rather than a stored
//! node scan.
//!
//! A refinement is kept only when it is small (a hypothesis is already within a cluster's
//! width of its answer) and raises the scan's likelihood-field score; the hypothesis' particles
//! are then moved by the same correction, so the filter carries the refined cloud forward
//! (the scan-matched proposal of Grisetti et al.'s improved Rao-Blackwellized filters).

use crate::error::LocalizerError;
use objloc_core::Se2;
use objloc_core::angle::angle_diff;
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_pf::Particles;
use objloc_pf::hypotheses::Hypotheses;
use objloc_pf::scan_beam_model::{BeamModel, BeamModelConfig};
use objloc_pf::scan_beams::BeamScan;
use objloc_pf::scan_distance_field::DistanceField;
use objloc_pf::scan_likelihood_field::{LikelihoodField, LikelihoodFieldConfig};
use objloc_scanmatch::nearest::KdTree2;
use objloc_scanmatch::{IcpConfig, IcpPointToPoint, Scan};

/// Settings of the refinement.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RefineConfig {
    /// Hypotheses refined per step (heaviest first); 0 turns the refinement off.
    pub max_hypotheses: usize,
    /// Largest accepted correction (metres).
    pub max_shift_m: f64,
    /// Largest accepted correction (degrees).
    pub max_turn_deg: f64,
    /// Particles within this distance (metres) and heading (degrees) of a hypothesis mean move
    /// with it.
    pub carry: (f64, f64),
    /// ICP settings.
    pub icp: IcpConfig,
}

impl Default for RefineConfig {
    /// Three hypotheses; corrections up to 0.5 m and 15°; the ICP of starts known to be close.
    fn default() -> Self {
        RefineConfig {
            max_hypotheses: 3,
            max_shift_m: 0.5,
            max_turn_deg: 15.0,
            carry: (0.75, 30.0),
            icp: IcpConfig::local(),
        }
    }
}

/// Everything the scan side needs of one floor plan, built once.
pub struct ScanMap {
    /// The likelihood field model.
    pub field: LikelihoodField,
    /// The beam model.
    pub beam: BeamModel,
    /// A likelihood field that scores every beam (the refinement's acceptance test).
    scorer: LikelihoodField,
    walls: Scan,
    tree: KdTree2,
}

impl std::fmt::Debug for ScanMap {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ScanMap")
            .field("field", self.field.config())
            .field("beam", self.beam.config())
            .field("wall_points", &self.walls.len())
            .finish()
    }
}

impl ScanMap {
    /// The scan models of `grid`'s occupied cells.
    pub fn new(
        grid: &OccupancyGrid,
        field: LikelihoodFieldConfig,
        beam: BeamModelConfig,
    ) -> Result<Self, LocalizerError> {
        // The simulated scene, like a building's outer walls, closes the window along its
        // bounds: the field must know those walls too.
        let closed = close_border(grid, 20);
        let grid = &closed;
        let distances = DistanceField::from_occupancy(grid, 2.0)?;
        let all_beams = LikelihoodFieldConfig {
            beams: usize::MAX,
            ..field
        };
        let points = occupied_points(grid);
        Ok(ScanMap {
            field: LikelihoodField::new(distances.clone(), field)?,
            beam: BeamModel::new(distances.clone(), beam)?,
            scorer: LikelihoodField::new(distances, all_beams)?,
            tree: KdTree2::new(&points),
            walls: Scan::new(points),
        })
    }

    /// The scan's log-likelihood at `pose`, over every beam with a return.
    #[must_use]
    pub fn score(&self, scan: &BeamScan, pose: Se2) -> f64 {
        let ends = self.scorer.end_points(scan);
        self.scorer
            .log_likelihood(pose.x, pose.y, pose.theta, &ends)
    }

    /// ICP of the scan onto the walls from `initial`; the refined pose, if ICP ran.
    #[must_use]
    pub fn match_scan(&self, scan: &BeamScan, initial: Se2, icp: &IcpConfig) -> Option<Se2> {
        let points: Vec<[f64; 2]> = self.scorer.end_points(scan);
        if points.len() < icp.min_pairs || self.walls.is_empty() {
            return None;
        }
        let current = Scan::new(points);
        let r = IcpPointToPoint { config: *icp }.align_with_tree(
            &self.tree,
            &self.walls,
            &current,
            initial,
        );
        (r.iterations > 0 && r.pose.is_finite()).then_some(r.pose)
    }
}

/// Refines the heaviest hypotheses against the walls and moves their particles; returns the
/// hypotheses with refined means (unrefined ones keep theirs).
pub fn refine_hypotheses(
    map: &ScanMap,
    scan: &BeamScan,
    particles: &mut Particles,
    hypotheses: &Hypotheses,
    cfg: &RefineConfig,
) -> Hypotheses {
    let mut out = hypotheses.clone();
    for h in out.clusters.iter_mut().take(cfg.max_hypotheses) {
        let Some(refined) = map.match_scan(scan, h.mean, &cfg.icp) else {
            continue;
        };
        let shift = h.mean.distance(&refined);
        let turn = angle_diff(refined.theta, h.mean.theta).abs().to_degrees();
        if shift > cfg.max_shift_m
            || turn > cfg.max_turn_deg
            || map.score(scan, refined) <= map.score(scan, h.mean)
        {
            continue;
        }
        // The correction in the map frame: refined = correction ∘ mean.
        let correction = refined * h.mean.inverse();
        let (reach, reach_deg) = cfg.carry;
        for j in 0..particles.len() {
            let p = particles.pose(j);
            if p.distance(&h.mean) <= reach
                && angle_diff(p.theta, h.mean.theta).abs().to_degrees() <= reach_deg
            {
                let mut q = correction * p;
                q.theta = objloc_core::angle::wrap_pi(q.theta);
                particles.set_pose(j, q);
            }
        }
        h.mean = refined;
    }
    out
}

/// `grid` closed along its border by a ring of occupied cells just outside it (where the
/// simulated scene puts walls along the map bounds), inside `pad` free cells more, so that a
/// scan point a little beyond a bound still finds that wall.
#[must_use]
pub fn close_border(grid: &OccupancyGrid, pad: usize) -> OccupancyGrid {
    let ring = pad + 1;
    let (w, h) = (grid.width + 2 * ring, grid.height + 2 * ring);
    let mut cells = vec![Cell::Free; w * h];
    for j in 0..h {
        for i in 0..w {
            let inner =
                (ring..ring + grid.width).contains(&i) && (ring..ring + grid.height).contains(&j);
            cells[j * w + i] = if inner {
                grid.cells[(j - ring) * grid.width + i - ring]
            } else if i + 1 == ring
                || j + 1 == ring
                || i == ring + grid.width
                || j == ring + grid.height
            {
                Cell::Occupied
            } else {
                Cell::Free
            };
        }
    }
    let shift = ring as f64 * grid.resolution;
    let (s, c) = grid.origin[2].sin_cos();
    OccupancyGrid {
        width: w,
        height: h,
        resolution: grid.resolution,
        origin: [
            grid.origin[0] - c * shift + s * shift,
            grid.origin[1] - s * shift - c * shift,
            grid.origin[2],
        ],
        cells,
    }
}

/// The map-frame centres of the occupied cells.
#[must_use]
pub fn occupied_points(grid: &OccupancyGrid) -> Vec<[f64; 2]> {
    let mut out = Vec::new();
    for j in 0..grid.height {
        for i in 0..grid.width {
            if grid.cells[j * grid.width + i] == Cell::Occupied {
                out.push(grid.cell_center(i as i64, j as i64));
            }
        }
    }
    out
}
