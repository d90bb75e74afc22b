//! [`load_mesh`]: one entry point for every mesh format, chosen by extension.

use crate::trimesh::TriMesh;
use objloc_core::error::FormatError;
use std::path::Path;

/// 1 GiB: the largest mesh file any reader accepts.
pub const MESH_FILE_LIMIT: u64 = 1 << 30;

/// Reads a `.ply`, `.obj`, `.off` or `.stl` mesh (extension case-insensitive).
///
/// # Errors
/// [`FormatError`] for an unknown extension, or the reader's error.
pub fn load_mesh(path: &Path) -> Result<TriMesh, FormatError> {
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default();
    match ext.as_str() {
        "ply" => crate::ply::read_ply(path),
        "obj" => crate::obj::read_obj(path),
        "off" => crate::off::read_off(path),
        "stl" => crate::stl::read_stl(path),
        _ => Err(FormatError::file(
            path,
            format!("unknown mesh extension `.{ext}`: expected .ply, .obj, .off or .stl"),
        )),
    }
}
