//! Wavefront OBJ meshes, read with `tobj` (polygons triangulated, all groups merged).
//!
//! Materials are ignored. `tobj` reports errors without a place, so on failure the first
//! failing line is found by bisection over line prefixes (a failing prefix stays failing).

use crate::trimesh::TriMesh;
use objloc_core::error::{FormatError, read_text_limited};
use std::io::Cursor;
use std::path::Path;

/// Reads an OBJ mesh.
///
/// # Errors
/// [`FormatError`] naming the file, the first bad line, and what was wrong.
pub fn read_obj(path: &Path) -> Result<TriMesh, FormatError> {
    let text = read_text_limited(path, crate::MESH_FILE_LIMIT)?;
    parse_obj(&text, path)
}

/// Parses the text of an OBJ file; `path` is only used in error messages.
///
/// # Errors
/// [`FormatError`] naming the file, the first bad line, and what was wrong.
pub fn parse_obj(text: &str, path: &Path) -> Result<TriMesh, FormatError> {
    let models = match load(text) {
        Ok(m) => m,
        Err(e) => {
            return Err(FormatError::line(
                path,
                first_bad_line(text),
                format!("OBJ: {e}"),
            ));
        }
    };
    let mut mesh = TriMesh::default();
    for model in &models {
        let m = &model.mesh;
        let vertices = m
            .positions
            .chunks_exact(3)
            .map(|p| [p[0], p[1], p[2]].map(f64::from))
            .collect();
        let triangles = m
            .indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect();
        let part = TriMesh::new(vertices, triangles)
            .map_err(|e| FormatError::field(path, format!("object `{}`", model.name), e))?;
        mesh.merge(&part);
    }
    if mesh.vertices.is_empty() {
        return Err(FormatError::file(path, "OBJ: no vertices (`v` lines)"));
    }
    Ok(mesh)
}

fn load(text: &str) -> Result<Vec<tobj::Model>, tobj::LoadError> {
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: false,
        ..Default::default()
    };
    let (models, _materials) =
        tobj::load_obj_buf(&mut Cursor::new(text.as_bytes()), &options, |_| {
            Ok(Default::default())
        })?;
    Ok(models)
}

/// The 1-based number of the first line whose prefix fails to load.
fn first_bad_line(text: &str) -> usize {
    let ends: Vec<usize> = text
        .match_indices('\n')
        .map(|(i, _)| i + 1)
        .chain([text.len()])
        .collect();
    let (mut lo, mut hi) = (0, ends.len() - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if load(&text[..ends[mid]]).is_err() {
            hi = mid
        } else {
            lo = mid + 1
        }
    }
    lo + 1
}
