//! A dense grid over the map objects, so that the update only looks at objects near a
//! particle's predicted observation: its cost grows with the local object density, not with
//! the size of the map.

use crate::footprint_likelihood::Footprint;
use crate::observation_offset::{ObservationOffsets, OffsetError};
use objloc_core::object_map::ObjectMap;

/// A map object as the filter needs it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Landmark {
    /// Position x (metres).
    pub x: f64,
    /// Position y (metres).
    pub y: f64,
    /// Orientation θ_k (radians).
    pub theta: f64,
    /// Index of the object's class in [`LandmarkIndex::classes`].
    pub class: usize,
    /// Footprint radius (metres; 0 for a point object).
    pub radius: f64,
}

/// Map objects bucketed in square cells of side `cell` (compressed rows: `starts[c]..starts[c+1]`).
#[derive(Debug, Clone)]
pub struct LandmarkIndex {
    /// The objects, in map order.
    pub landmarks: Vec<Landmark>,
    /// Sorted class names; `Landmark::class` indexes this.
    pub classes: Vec<String>,
    grid: Grid,
    radius: f64,
    offsets: Option<ObservationOffsets>,
    /// Per class, the variance added to Eq. 4's σ_T² for the object's extent, and how much
    /// farther than `radius` the gate then reaches ([`Self::set_extent_variances`]).
    extents: Option<(Vec<f64>, f64)>,
    /// `(cos θ_k, sin θ_k)` per object, for [`Self::predicted_position`].
    heading: Vec<(f64, f64)>,
    /// Per class, its footprint ([`crate::footprint_likelihood`]), and the farthest any
    /// reaches from its object's origin.
    footprints: Option<(Vec<Option<Footprint>>, f64)>,
}

#[derive(Debug, Clone)]
struct Grid {
    origin: [f64; 2],
    inv_cell: f64,
    dims: [usize; 2],
    starts: Vec<u32>,
    members: Vec<u32>,
}

/// At most this many grid cells; a larger map gets larger cells.
const MAX_CELLS: usize = 1 << 22;

impl LandmarkIndex {
    /// Indexes `map`'s objects for queries of radius up to `radius` metres.
    #[must_use]
    pub fn new(map: &ObjectMap, radius: f64) -> Self {
        let classes = map.classes();
        let landmarks: Vec<Landmark> = map
            .objects
            .iter()
            .map(|o| Landmark {
                x: o.x,
                y: o.y,
                theta: o.theta,
                class: classes.binary_search(&o.class).unwrap_or(0),
                radius: o.radius.unwrap_or(0.0),
            })
            .collect();
        let heading = landmarks
            .iter()
            .map(|l| (l.theta.cos(), l.theta.sin()))
            .collect();
        LandmarkIndex {
            grid: Grid::new(&landmarks, radius),
            landmarks,
            classes,
            radius,
            offsets: None,
            extents: None,
            heading,
            footprints: None,
        }
    }

    /// Gives each class its footprint (one entry per class, `None` for a class without one),
    /// so that views with floor points are weighed against it
    /// ([`crate::footprint_likelihood`]). `None` goes back to Eq. 4 for every view. A table of
    /// the wrong length or with a footprint that is not finite is refused (`false`).
    pub fn set_footprints(&mut self, footprints: Option<Vec<Option<Footprint>>>) -> bool {
        if let Some(f) = &footprints
            && (f.len() != self.classes.len() || f.iter().flatten().any(|f| !f.is_valid()))
        {
            return false;
        }
        self.footprints = footprints.map(|f| {
            let reach = f.iter().flatten().map(Footprint::reach).fold(0.0, f64::max);
            (f, reach)
        });
        true
    }

    /// Object `k`'s footprint, if its class has one.
    #[inline]
    #[must_use]
    pub fn footprint(&self, k: usize) -> Option<&Footprint> {
        self.footprints
            .as_ref()
            .and_then(|(f, _)| f[self.landmarks[k].class].as_ref())
    }

    /// True when some class has a footprint.
    #[must_use]
    pub fn has_footprints(&self) -> bool {
        self.footprints
            .as_ref()
            .is_some_and(|(f, _)| f.iter().any(Option::is_some))
    }

    /// The farthest any footprint reaches from its object's origin (0 without footprints).
    #[must_use]
    pub fn footprint_reach(&self) -> f64 {
        self.footprints.as_ref().map_or(0.0, |(_, r)| *r)
    }

    /// `(cos θ_k, sin θ_k)` of object `k`.
    #[inline]
    #[must_use]
    pub fn heading(&self, k: usize) -> (f64, f64) {
        self.heading[k]
    }

    /// Makes the position term expect each object at `o_k + R(θ_k)·δ_{c_k}(v)`
    /// ([`crate::observation_offset`]) instead of at its centre, and widens the grid so that
    /// queries still reach every object whose expected position is within the radius.
    pub fn set_observation_offsets(
        &mut self,
        offsets: Option<ObservationOffsets>,
    ) -> Result<(), OffsetError> {
        if let Some(o) = &offsets {
            o.validate(self.classes.len())?;
        }
        self.offsets = offsets;
        self.rebuild_grid();
        Ok(())
    }

    /// Makes Eq. 4 an object-size-aware Gaussian: object `k` of class `c_k` is compared with
    /// variance `σ_T² + variances[c_k]` (see `crate::object_update::log_likelihood`), and the
    /// grid widened by `extra_reach` so that the wider gates still find every object. `None`
    /// goes back to one σ_T for every object. Variances must be finite and non-negative, one
    /// per class; others are refused (`false`).
    pub fn set_extent_variances(&mut self, variances: Option<Vec<f64>>, extra_reach: f64) -> bool {
        if let Some(v) = &variances
            && (v.len() != self.classes.len()
                || v.iter().any(|x| !(x.is_finite() && *x >= 0.0))
                || !(extra_reach.is_finite() && extra_reach >= 0.0))
        {
            return false;
        }
        self.extents = variances.map(|v| (v, extra_reach));
        self.rebuild_grid();
        true
    }

    /// The variance object `k`'s extent adds to σ_T² (0 without extents).
    #[inline]
    #[must_use]
    pub fn extent_variance(&self, k: usize) -> f64 {
        self.extents
            .as_ref()
            .map_or(0.0, |(v, _)| v[self.landmarks[k].class])
    }

    /// The largest variance any class's extent adds to σ_T² (0 without extents).
    #[must_use]
    pub fn max_extent_variance(&self) -> f64 {
        self.extents
            .as_ref()
            .map_or(0.0, |(v, _)| v.iter().copied().fold(0.0, f64::max))
    }

    /// True when the objects' extents widen Eq. 4.
    #[must_use]
    pub fn has_extents(&self) -> bool {
        self.extents.is_some()
    }

    fn rebuild_grid(&mut self) {
        let reach = self.radius
            + self
                .offsets
                .as_ref()
                .map_or(0.0, ObservationOffsets::max_norm)
            + self.extents.as_ref().map_or(0.0, |(_, r)| *r);
        self.grid = Grid::new(&self.landmarks, reach);
    }

    /// The offset table, if the filter uses one.
    #[must_use]
    pub fn observation_offsets(&self) -> Option<&ObservationOffsets> {
        self.offsets.as_ref()
    }

    /// Where object `k` is expected to be observed from view angle `view` (Eq. 6, in
    /// `[0, 2π)`): its centre without an offset table.
    #[inline]
    #[must_use]
    pub fn predicted_position(&self, k: usize, view: f64) -> [f64; 2] {
        let o = &self.landmarks[k];
        match &self.offsets {
            None => [o.x, o.y],
            Some(t) => t.predicted_position(o.x, o.y, self.heading[k], o.class, view),
        }
    }

    /// Calls `f(k)` for every object within the query radius given at construction of `(x, y)`,
    /// and possibly a few beyond it (callers check the distance).
    #[inline]
    pub fn for_each_near(&self, x: f64, y: f64, mut f: impl FnMut(usize)) {
        if let Some((ci, cj)) = self.cell_of(x, y) {
            self.for_each_in_cells([ci - 1, ci + 1], [cj - 1, cj + 1], |k, _| f(k));
        }
    }

    /// Calls `f(k)` for every object within `radius` metres of `(x, y)` (and possibly a few
    /// beyond it): [`Self::for_each_near`] when `radius` is within the query radius given at
    /// construction, else as many cells around as `radius` spans.
    pub fn for_each_within(&self, x: f64, y: f64, radius: f64, mut f: impl FnMut(usize)) {
        let Some((ci, cj)) = self.cell_of(x, y) else {
            return;
        };
        // The cells are clipped to the grid, so a huge radius lists every object once.
        const MAX_SPAN: f64 = (1u64 << 40) as f64;
        let cells = (radius * self.grid.inv_cell).ceil();
        let span = if cells >= 1.0 {
            cells.min(MAX_SPAN) as i64
        } else {
            1
        };
        self.for_each_in_cells([ci - span, ci + span], [cj - span, cj + span], |k, _| f(k));
    }

    /// The grid cell `(i, j)` of `(x, y)`, which may lie outside the grid, or `None` for
    /// coordinates too far or not finite (which [`Self::for_each_near`] gives no objects).
    /// An object is near a point when its cell is within one of the point's in `i` and in `j`.
    #[inline]
    pub(crate) fn cell_of(&self, x: f64, y: f64) -> Option<(i64, i64)> {
        let g = &self.grid;
        let fi = (x - g.origin[0]) * g.inv_cell;
        let fj = (y - g.origin[1]) * g.inv_cell;
        (fi.abs() < 1e15 && fj.abs() < 1e15).then(|| (floor_i64(fi), floor_i64(fj)))
    }

    /// The grid's origin, inverse cell side and size, for [`crate::block_lanes`].
    pub(crate) fn grid_frame(&self) -> crate::block_lanes::GridFrame {
        let g = &self.grid;
        crate::block_lanes::GridFrame {
            origin: g.origin,
            inv_cell: g.inv_cell,
            dims: [g.dims[0] as f64, g.dims[1] as f64],
        }
    }

    /// The grid's size in cells, `(columns i, rows j)`.
    pub(crate) fn grid_dims(&self) -> (i64, i64) {
        (self.grid.dims[0] as i64, self.grid.dims[1] as i64)
    }

    /// Calls `f(k, (i, j))` for every object in the cells `i ∈ [i0, i1]`, `j ∈ [j0, j1]` (clipped
    /// to the grid), in one fixed order over all objects (row `j`, then column `i`, then map
    /// order), so that any set of cells lists its objects in the same relative order.
    #[inline]
    pub(crate) fn for_each_in_cells(
        &self,
        [i0, i1]: [i64; 2],
        [j0, j1]: [i64; 2],
        mut f: impl FnMut(usize, (i64, i64)),
    ) {
        let g = &self.grid;
        let (w, h) = self.grid_dims();
        let (i0, i1) = (i0.max(0), i1.min(w - 1));
        for j in j0.max(0)..=j1.min(h - 1) {
            let row = (j * w) as usize;
            for i in i0..=i1 {
                let (a, b) = (g.starts[row + i as usize], g.starts[row + i as usize + 1]);
                for &k in &g.members[a as usize..b as usize] {
                    f(k as usize, (i, j));
                }
            }
        }
    }
}

impl Grid {
    fn new(landmarks: &[Landmark], radius: f64) -> Self {
        let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for l in landmarks {
            lo = [lo[0].min(l.x), lo[1].min(l.y)];
            hi = [hi[0].max(l.x), hi[1].max(l.y)];
        }
        if landmarks.is_empty() {
            (lo, hi) = ([0.0; 2], [0.0; 2]);
        }
        let mut cell = radius.max(1e-3);
        let span = |c: f64| {
            [
                ((hi[0] - lo[0]) / c) as usize + 1,
                ((hi[1] - lo[1]) / c) as usize + 1,
            ]
        };
        while span(cell)[0].saturating_mul(span(cell)[1]) > MAX_CELLS {
            cell *= 2.0;
        }
        let dims = span(cell);
        let cell_of = |l: &Landmark| {
            let i = ((l.x - lo[0]) / cell) as usize;
            let j = ((l.y - lo[1]) / cell) as usize;
            j * dims[0] + i
        };
        let mut counts = vec![0u32; dims[0] * dims[1] + 1];
        for l in landmarks {
            counts[cell_of(l) + 1] += 1;
        }
        for c in 1..counts.len() {
            counts[c] += counts[c - 1];
        }
        let mut fill = counts.clone();
        let mut members = vec![0u32; landmarks.len()];
        for (k, l) in landmarks.iter().enumerate() {
            let c = cell_of(l);
            members[fill[c] as usize] = k as u32;
            fill[c] += 1;
        }
        Grid {
            origin: lo,
            inv_cell: 1.0 / cell,
            dims,
            starts: counts,
            members,
        }
    }
}

/// `⌊v⌋` for |v| < 2^53 without the libm call that `f64::floor` becomes on baseline x86-64.
#[inline]
fn floor_i64(v: f64) -> i64 {
    let t = v as i64;
    if (t as f64) > v { t - 1 } else { t }
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::object_map::{Bounds, MAP_VERSION, MapObject};
    use objloc_core::rng::stream;
    use rand::RngExt;

    #[test]
    fn finds_exactly_the_objects_within_the_radius() {
        let mut rng = stream(1, &[]);
        let objects = (0..500)
            .map(|i| MapObject {
                id: i,
                class: "c".into(),
                x: rng.random::<f64>() * 50.0,
                y: rng.random::<f64>() * 20.0,
                theta: 0.0,
                radius: None,
            })
            .collect();
        let map = ObjectMap {
            version: MAP_VERSION,
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [50.0, 20.0],
            },
            free_space: None,
            objects,
        };
        let index = LandmarkIndex::new(&map, 0.9);
        for _ in 0..200 {
            let (x, y) = (
                rng.random::<f64>() * 60.0 - 5.0,
                rng.random::<f64>() * 30.0 - 5.0,
            );
            let mut near = Vec::new();
            index.for_each_near(x, y, |k| near.push(k));
            let want: Vec<usize> = (0..500)
                .filter(|&k| (map.objects[k].x - x).hypot(map.objects[k].y - y) <= 0.9)
                .collect();
            for k in &want {
                assert!(near.contains(k), "missed {k} near ({x}, {y})");
            }
        }
    }
}
