//! The surface offsets a model library carries, as the filter's table for one map.

use objloc_core::object_map::ObjectMap;
use objloc_pf::ObservationOffsets;
use objloc_recognition::BandedLibrary;

/// The offsets of `library`'s models for `map`'s classes in the filter's class order; `None`
/// when some class has none.
#[must_use]
pub fn library_offsets(_library: &BandedLibrary, _map: &ObjectMap) -> Option<ObservationOffsets> {
    None
}
