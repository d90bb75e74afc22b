//! The surface offsets a model library carries (`objloc model build` measures them on the ring
//! of views each model is built from: `objloc_recognition::surface_offsets`), as the filter's
//! table for one map.
//!
//! A partial view's `T̃` is the floor-projected centroid of the visible surface, not the
//! object's centre; with the table Eq. 4 compares `s ⊕ T̃_n` with `o_k + R(θ_k)·δ_{c_k}(v)`
//! for each particle's own view angle `v` (Eq. 6), `δ_c` the class's offset in its frame.
//!
//! The same measurement gives each class's footprint, the `xy` bounding box of its mesh, for
//! Eq. 4 against the footprint ([`library_footprints`], `objloc_pf::footprint_likelihood`).

use objloc_core::object_map::ObjectMap;
use objloc_pf::ObservationOffsets;
use objloc_pf::footprint_likelihood::Footprint;
use objloc_pf::landmark_index::LandmarkIndex;
use objloc_recognition::BandedLibrary;
use objloc_recognition::surface_offsets::SURFACE_OFFSET_BINS;
use std::f64::consts::TAU;

/// The offsets of `library`'s models for `map`'s classes, in the filter's class order, on
/// [`SURFACE_OFFSET_BINS`] view-angle bins (each class's table interpolated at the bin centres).
/// A class whose model carries none is expected at its centre; `None` when no class has any.
#[must_use]
pub fn library_offsets(library: &BandedLibrary, map: &ObjectMap) -> Option<ObservationOffsets> {
    let classes = LandmarkIndex::new(map, 1.0).classes;
    if classes.iter().all(|c| library.surface_offsets(c).is_none()) {
        return None;
    }
    let bins = SURFACE_OFFSET_BINS;
    let mut offsets = Vec::with_capacity(classes.len() * bins);
    for c in &classes {
        match library.surface_offsets(c) {
            Some(table) if table.bins == bins => offsets.extend_from_slice(&table.offsets),
            Some(table) => {
                offsets
                    .extend((0..bins).map(|b| table.offset((b as f64 + 0.5) * TAU / bins as f64)));
            }
            None => offsets.extend(std::iter::repeat_n([0.0, 0.0], bins)),
        }
    }
    Some(ObservationOffsets { bins, offsets })
}

/// The footprint of each of `map`'s classes (filter class order) that `library`'s model
/// measured (`None` for a class whose model carries no surface offsets, e.g. one built from a
/// depth folder); `None` when no class has one.
#[must_use]
pub fn library_footprints(
    library: &BandedLibrary,
    map: &ObjectMap,
) -> Option<Vec<Option<Footprint>>> {
    let classes = LandmarkIndex::new(map, 1.0).classes;
    let footprints: Vec<Option<Footprint>> = classes
        .iter()
        .map(|c| {
            library.surface_offsets(c).map(|t| Footprint {
                center: t.footprint_center,
                half_extents: t.footprint_half_extents,
            })
        })
        .collect();
    footprints.iter().any(Option::is_some).then_some(footprints)
}
