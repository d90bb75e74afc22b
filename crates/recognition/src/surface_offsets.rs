//! Where a partial view's observed position `T̃` lies relative to the object's centre: the
//! visible-surface offset `δ_c(v)` of an object model, per view angle, in the object's frame.
//!
//! A partial view's `T̃` (GLSOR-3D Sec. III-A) is the floor-projected centroid of the object's
//! visible points: every point of the view, brought to the floor frame, `z` dropped, the mean
//! of `x` and of `y` (`objloc_glsor3d::partial_view::view_from_pixels` with
//! `PositionEstimator::SurfaceCentroid`). It lies on the surface turned to the sensor, not at
//! the centre the map stores (the mesh origin), so a localizer must expect each object at
//! `o + R(θ)·δ_c(v)` rather than at `o`. The offset is a property of the object model; here it
//! is measured on the very views the model is built from
//! ([`crate::model_from_mesh::build_model_from_mesh_with_report`]), each of which has a known
//! camera pose relative to the object.
//!
//! # The table
//!
//! For a rendered view with view angle `v` (Eq. 6 of GLSOR-3D: the direction from the object to
//! the camera in the object's frame, wrapped to `[0, 2π)`), of an object with centre
//! `o = (x, y)` and heading `θ`:
//!
//! ```text
//! c(v)  = (1/N) Σ_i (p_i.x, p_i.y)          p_i: the view's N points in the floor frame
//! δ(v)  = R(θ)ᵀ · (c(v) − o)                 (the object frame; [`object_frame_offset`])
//! b(v)  = ⌊v / (2π / bins)⌋                  bins = 36 (10° each)
//! δ̄_b   = mean of δ(v) over the views with b(v) = b
//! ```
//!
//! A bin no view fell in takes the linear interpolation, on the circle, between the nearest
//! filled bins on either side (by their distance in bins); a table with a single filled bin is
//! that bin everywhere. The table is read like `objloc_pf::ObservationOffsets`: `δ̄_b` belongs
//! to the bin centre `(b + ½)·2π/bins`, and [`SurfaceOffsets::offset`] interpolates linearly on
//! the circle between centres, so `offsets` can be copied into a filter's offset table as is.
//! `residual_rms = sqrt(mean over views of |δ(v) − δ̄_{b(v)}|²)`: how precisely an unoccluded
//! view places the object once its bin's offset is removed.
//!
//! An object with an `n`-fold symmetry (`n ≥ 2`) is rendered over one period only
//! ([`crate::view_sampling::ring_angles`]); each of its views also stands for the views at
//! `v + 2πk/n`, whose offsets are `R(2πk/n)·δ(v)` (`k = 1 … n − 1`), so the table covers the
//! whole circle. `views` counts the rendered views, not these copies, and so does
//! `residual_rms`. (A round object, order 0, is rendered all around and needs no copies.)
//!
//! The footprint of the mesh, for objects large enough that one offset per view angle does not
//! say where their parts are: `footprint_center ± footprint_half_extents` is the `xy` bounding
//! box of the mesh in the object frame, `footprint_radius` the radius of the smallest circle
//! about the object's vertical axis (the map's centre) that holds every vertex. A category
//! model built from several meshes (three chairs) has the footprint of all of them: the box
//! that holds every instance's box, since the map does not say which instance stands there.

use crate::RecognitionError;
use nalgebra::{Isometry3, Point3};
use objloc_core::angle::{interpolate_circular_bins, wrap_2pi};
use objloc_mesh::TriMesh;
use objloc_pvhk::OrganizedCloud;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// View-angle bins of a model's offset table (10° each, as the GLSOR-3D experiment's).
pub const SURFACE_OFFSET_BINS: usize = 36;

/// One rendered view's offset: its view angle and `δ(v)` in the object frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ViewOffset {
    /// View angle `v` (radians, object frame, Eq. 6).
    pub view_angle: f64,
    /// `δ(v)`: the floor-projected centroid of the view's points minus the object centre, in
    /// the object frame (metres).
    pub offset: [f64; 2],
}

/// The visible-surface offsets of one class (see the [module documentation](self) for the
/// math), with the footprint of its mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SurfaceOffsets {
    /// View-angle bins ([`SURFACE_OFFSET_BINS`] when built from a mesh).
    pub bins: usize,
    /// `δ̄_b`, `[x, y]` in the object frame (metres), one per bin, at the bin centres
    /// `(b + ½)·2π/bins`.
    pub offsets: Vec<[f64; 2]>,
    /// RMS distance (metres) of the views' offsets from their bin's mean.
    pub residual_rms: f64,
    /// Rendered views the table was measured on (symmetric copies not counted).
    pub views: usize,
    /// Centre of the mesh's `xy` bounding box in the object frame (metres).
    pub footprint_center: [f64; 2],
    /// Half-extents of the mesh's `xy` bounding box along the object's x and y axes (metres).
    pub footprint_half_extents: [f64; 2],
    /// Largest horizontal distance of a mesh vertex from the object's vertical axis (metres).
    pub footprint_radius: f64,
}

impl SurfaceOffsets {
    /// The table of `views` (rendered over one symmetry period of an object of order
    /// `symmetry_order`, see the module documentation) in `bins` bins, with the footprint of
    /// `meshes` (the class's instances, in the object frame). `None` without a view or a bin,
    /// or when a view's offset is not finite.
    #[must_use]
    pub fn from_views(
        views: &[ViewOffset],
        symmetry_order: u32,
        bins: usize,
        meshes: &[&TriMesh],
    ) -> Option<Self> {
        let finite = |v: &ViewOffset| {
            v.view_angle.is_finite() && v.offset[0].is_finite() && v.offset[1].is_finite()
        };
        if views.is_empty() || bins == 0 || !views.iter().all(finite) {
            return None;
        }
        let copies = if symmetry_order >= 2 {
            symmetry_order
        } else {
            1
        };
        let mut sum = vec![[0.0f64; 3]; bins];
        for v in views {
            for k in 0..copies {
                let turn = TAU * f64::from(k) / f64::from(copies);
                let (s, c) = turn.sin_cos();
                let d = [
                    c * v.offset[0] - s * v.offset[1],
                    s * v.offset[0] + c * v.offset[1],
                ];
                let b = bin_of(v.view_angle + turn, bins);
                sum[b] = [sum[b][0] + d[0], sum[b][1] + d[1], sum[b][2] + 1.0];
            }
        }
        let offsets = fill_bins(&sum);
        let squares: f64 = views
            .iter()
            .map(|v| {
                let m = offsets[bin_of(v.view_angle, bins)];
                (v.offset[0] - m[0]).powi(2) + (v.offset[1] - m[1]).powi(2)
            })
            .sum();
        let (footprint_center, footprint_half_extents, footprint_radius) = footprint(meshes);
        Some(Self {
            bins,
            offsets,
            residual_rms: (squares / views.len() as f64).sqrt(),
            views: views.len(),
            footprint_center,
            footprint_half_extents,
            footprint_radius,
        })
    }

    /// `δ(v)` in the object frame (metres) for any view angle `view` (radians, wrapped to
    /// `[0, 2π)`): the bin means interpolated linearly on the circle between bin centres, as
    /// `objloc_pf::ObservationOffsets::offset` reads its table.
    #[must_use]
    pub fn offset(&self, view: f64) -> [f64; 2] {
        if self.offsets.len() != self.bins {
            return [0.0, 0.0];
        }
        interpolate_circular_bins(&self.offsets, view)
    }

    /// The bin a view angle falls in, `⌊v / (2π / bins)⌋` with `v` wrapped to `[0, 2π)`.
    #[must_use]
    pub fn bin_of(&self, view: f64) -> usize {
        bin_of(view, self.bins.max(1))
    }

    /// The mean over bins of `|δ̄_b|` (metres).
    #[must_use]
    pub fn mean_norm(&self) -> f64 {
        let n = self.offsets.len().max(1) as f64;
        self.offsets.iter().map(|o| o[0].hypot(o[1])).sum::<f64>() / n
    }

    /// The largest `|δ̄_b|` (metres): how much farther than the centre a gate must reach.
    #[must_use]
    pub fn max_norm(&self) -> f64 {
        self.offsets
            .iter()
            .map(|o| o[0].hypot(o[1]))
            .fold(0.0, f64::max)
    }

    /// Checks the shape (at least one bin, one offset per bin) and that every number is finite
    /// (and the RMS and footprint are not negative).
    pub fn validate(&self) -> Result<(), RecognitionError> {
        let bad = |what: String| Err(RecognitionError::InvalidConfig(what));
        if self.bins == 0 || self.offsets.len() != self.bins {
            return bad(format!(
                "surface offsets: {} offsets for {} bins (need one per bin, at least one bin)",
                self.offsets.len(),
                self.bins
            ));
        }
        if let Some(i) = self
            .offsets
            .iter()
            .position(|o| !(o[0].is_finite() && o[1].is_finite()))
        {
            return bad(format!("surface offset {i} is not finite"));
        }
        let non_negative = [
            self.residual_rms,
            self.footprint_half_extents[0],
            self.footprint_half_extents[1],
            self.footprint_radius,
        ];
        let finite = self.footprint_center.iter().all(|x| x.is_finite());
        if !finite || !non_negative.iter().all(|x| x.is_finite() && *x >= 0.0) {
            return bad(format!(
                "surface offsets: residual_rms = {}, footprint centre {:?}, half-extents {:?}, \
                 radius {} must be finite and not negative",
                self.residual_rms,
                self.footprint_center,
                self.footprint_half_extents,
                self.footprint_radius
            ));
        }
        Ok(())
    }
}

/// The floor-projected centroid of a view's points: each point of `cloud` (optical frame)
/// brought to the floor frame by `floor_from_camera`, the mean of `x` and of `y` (`z` ignored).
/// Every point counts, as in the perception's `T̃`. `None` for a view without a point.
#[must_use]
pub fn floor_centroid(
    cloud: &OrganizedCloud,
    floor_from_camera: &Isometry3<f64>,
) -> Option<[f64; 2]> {
    let (mut sum, mut n) = ([0.0f64; 2], 0usize);
    for p in cloud.points.iter().flatten() {
        let q = floor_from_camera * Point3::new(p[0], p[1], p[2]);
        sum[0] += q.x;
        sum[1] += q.y;
        n += 1;
    }
    (n > 0).then(|| [sum[0] / n as f64, sum[1] / n as f64])
}

/// `δ = R(θ)ᵀ·(centroid − centre)`: a floor-frame point relative to an object at `centre` with
/// heading `theta`, in the object's frame.
#[must_use]
pub fn object_frame_offset(centroid: [f64; 2], centre: [f64; 2], theta: f64) -> [f64; 2] {
    let (s, c) = theta.sin_cos();
    let g = [centroid[0] - centre[0], centroid[1] - centre[1]];
    [c * g[0] + s * g[1], -s * g[0] + c * g[1]]
}

/// `⌊v / (2π / bins)⌋` for `v` wrapped to `[0, 2π)`. A view angle a rounding error below a bin
/// edge (e.g. a ring angle of exactly 10°) counts in the bin above, as its exact value would.
fn bin_of(view: f64, bins: usize) -> usize {
    let f = wrap_2pi(view) / TAU * bins as f64;
    ((f + 1e-9).floor() as usize) % bins
}

/// Bin means from `[Σx, Σy, count]`; an empty bin interpolates linearly on the circle between
/// the nearest filled bins on either side (all zero when no bin is filled).
fn fill_bins(sum: &[[f64; 3]]) -> Vec<[f64; 2]> {
    let n = sum.len();
    let mean = |i: usize| [sum[i][0] / sum[i][2], sum[i][1] / sum[i][2]];
    (0..n)
        .map(|b| {
            if sum[b][2] > 0.0 {
                return mean(b);
            }
            let after = (1..n).find(|&k| sum[(b + k) % n][2] > 0.0);
            let before = (1..n).find(|&k| sum[(b + n - k) % n][2] > 0.0);
            match (before, after) {
                (Some(kb), Some(ka)) => {
                    let (p, q) = (mean((b + n - kb) % n), mean((b + ka) % n));
                    let t = kb as f64 / (kb + ka) as f64;
                    [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]
                }
                _ => [0.0, 0.0],
            }
        })
        .collect()
}

/// `(centre, half-extents, radius)` of the mesh's `xy` footprint (see [`SurfaceOffsets`]).
fn footprint(meshes: &[&TriMesh]) -> ([f64; 2], [f64; 2], f64) {
    let mut lo = [f64::INFINITY; 2];
    let mut hi = [f64::NEG_INFINITY; 2];
    let mut radius = 0.0f64;
    for v in meshes.iter().flat_map(|m| &m.vertices) {
        for a in 0..2 {
            lo[a] = lo[a].min(v[a]);
            hi[a] = hi[a].max(v[a]);
        }
        radius = radius.max(v[0].hypot(v[1]));
    }
    if lo[0] > hi[0] {
        return ([0.0; 2], [0.0; 2], 0.0);
    }
    (
        [0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1])],
        [0.5 * (hi[0] - lo[0]), 0.5 * (hi[1] - lo[1])],
        radius,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_mesh::furniture::primitives::block;

    fn views(pairs: &[(f64, [f64; 2])]) -> Vec<ViewOffset> {
        pairs
            .iter()
            .map(|&(deg, offset)| ViewOffset {
                view_angle: deg.to_radians(),
                offset,
            })
            .collect()
    }

    #[test]
    fn bins_average_their_views_and_empty_bins_interpolate_on_the_circle() {
        let mesh = block(0.0, 0.0, 0.0, [1.0, 0.4, 0.5]);
        // Bin 0 gets two views, bin 3 one, bin 33 one; nothing else.
        let v = views(&[
            (0.0, [0.4, 0.0]),
            (5.0, [0.6, 0.2]),
            (30.0, [0.0, 0.3]),
            (335.0, [0.2, -0.4]),
        ]);
        let t = SurfaceOffsets::from_views(&v, 1, 36, &[&mesh]).unwrap();
        assert_eq!((t.bins, t.offsets.len(), t.views), (36, 36, 4));
        assert_eq!(t.offsets[0], [0.5, 0.1]);
        assert_eq!(t.offsets[3], [0.0, 0.3]);
        // Bin 1 is one third of the way from bin 0 to bin 3.
        let b1 = t.offsets[1];
        assert!((b1[0] - 0.5 * 2.0 / 3.0).abs() < 1e-12, "{b1:?}");
        assert!((b1[1] - (0.1 + (0.3 - 0.1) / 3.0)).abs() < 1e-12, "{b1:?}");
        // Across the wrap: bin 35 lies between bin 33 and bin 0, two thirds of the way.
        let b35 = t.offsets[35];
        assert!((b35[0] - (0.2 + 2.0 / 3.0 * 0.3)).abs() < 1e-12, "{b35:?}");
        assert!((b35[1] - (-0.4 + 2.0 / 3.0 * 0.5)).abs() < 1e-12, "{b35:?}");
        // The two views of bin 0 lie 0.1·√2 from its mean, the others on theirs.
        assert!((t.residual_rms - (2.0 * 0.02 / 4.0f64).sqrt()).abs() < 1e-12);
        // Read at a bin centre, the table gives the bin; halfway to the next, the mean of both.
        let at = t.offset(35.0f64.to_radians());
        assert!((at[0] - t.offsets[3][0]).abs() + (at[1] - t.offsets[3][1]).abs() < 1e-9);
        let mid = t.offset(0.0);
        let want = [0.5 * (b35[0] + 0.5), 0.5 * (b35[1] + 0.1)];
        assert!(
            (mid[0] - want[0]).abs() + (mid[1] - want[1]).abs() < 1e-9,
            "{mid:?}"
        );
        t.validate().unwrap();
    }

    #[test]
    fn a_ring_angle_on_a_bin_edge_counts_in_the_bin_above() {
        for k in 0..36 {
            let v = (10.0 * f64::from(k)).to_radians();
            assert_eq!(bin_of(v, 36), k as usize, "{k}");
        }
        assert_eq!(bin_of(-1e-3, 36), 35);
        assert_eq!(bin_of(TAU, 36), 0);
    }

    #[test]
    fn a_symmetric_object_fills_the_other_periods_with_turned_copies() {
        let mesh = block(0.0, 0.0, 0.0, [1.0, 0.4, 0.5]);
        let v = views(&[(0.0, [0.5, 0.0]), (90.0, [0.0, 0.2])]);
        let t = SurfaceOffsets::from_views(&v, 2, 36, &[&mesh]).unwrap();
        let close = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).abs() + (a[1] - b[1]).abs() < 1e-12;
        assert!(close(t.offsets[18], [-0.5, 0.0]), "{:?}", t.offsets[18]);
        assert!(close(t.offsets[27], [0.0, -0.2]), "{:?}", t.offsets[27]);
        assert_eq!(t.views, 2);
        assert!(t.residual_rms.abs() < 1e-12);
    }

    #[test]
    fn a_category_footprint_holds_every_instance() {
        // A long low bench and a short deep one: the class's box spans both.
        let bench = block(0.0, 0.0, 0.0, [1.6, 0.4, 0.5]);
        let deep = block(0.0, 0.1, 0.0, [0.6, 0.8, 0.5]);
        let one = views(&[(0.0, [0.5, 0.0])]);
        let t = SurfaceOffsets::from_views(&one, 1, 36, &[&bench, &deep]).unwrap();
        assert!((t.footprint_half_extents[0] - 0.8).abs() < 1e-12);
        // y spans the deep one's 0.1 ± 0.4, which holds the bench's ±0.2.
        assert!(
            (t.footprint_center[1] - 0.1).abs() < 1e-12,
            "{:?}",
            t.footprint_center
        );
        assert!((t.footprint_half_extents[1] - 0.4).abs() < 1e-12);
        assert!((t.footprint_radius - 0.8f64.hypot(0.2)).abs() < 1e-12);
        let alone = SurfaceOffsets::from_views(&one, 1, 36, &[&bench]).unwrap();
        assert!((alone.footprint_half_extents[1] - 0.2).abs() < 1e-12);
    }

    #[test]
    fn the_footprint_is_the_meshs_xy_box_and_circle_about_the_axis() {
        let mesh = block(0.1, 0.0, 0.0, [1.0, 0.4, 0.5]);
        let t = SurfaceOffsets::from_views(&views(&[(0.0, [0.5, 0.0])]), 1, 36, &[&mesh]).unwrap();
        assert!((t.footprint_center[0] - 0.1).abs() < 1e-12);
        assert!((t.footprint_half_extents[0] - 0.5).abs() < 1e-12);
        assert!((t.footprint_half_extents[1] - 0.2).abs() < 1e-12);
        assert!((t.footprint_radius - 0.6f64.hypot(0.2)).abs() < 1e-12);
        // One filled bin is the whole table.
        assert!(t.offsets.iter().all(|o| *o == [0.5, 0.0]));
    }

    #[test]
    fn no_view_or_a_non_finite_view_gives_no_table() {
        let mesh = block(0.0, 0.0, 0.0, [1.0, 0.4, 0.5]);
        assert!(SurfaceOffsets::from_views(&[], 1, 36, &[&mesh]).is_none());
        let nan = views(&[(0.0, [f64::NAN, 0.0])]);
        assert!(SurfaceOffsets::from_views(&nan, 1, 36, &[&mesh]).is_none());
        let mut t =
            SurfaceOffsets::from_views(&views(&[(0.0, [0.5, 0.0])]), 1, 36, &[&mesh]).unwrap();
        t.offsets[4][1] = f64::INFINITY;
        assert!(t.validate().is_err());
    }

    #[test]
    fn the_object_frame_offset_undoes_the_heading() {
        let d = object_frame_offset([1.0, 2.5], [1.0, 2.0], std::f64::consts::FRAC_PI_2);
        assert!((d[0] - 0.5).abs() < 1e-12 && d[1].abs() < 1e-12, "{d:?}");
    }
}
