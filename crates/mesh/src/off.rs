//! OFF meshes (Geomview Object File Format), ASCII.
//!
//! `OFF` (or `COFF`, `NOFF`, `CNOFF`: extra per-vertex values are ignored), then
//! `n_vertices n_faces n_edges`, then one vertex `x y z …` a line, then one face
//! `n i1 … in [colour]` a line, fan-triangulated. `#` starts a comment.

use crate::ply::fan_triangulate;
use crate::trimesh::TriMesh;
use objloc_core::error::{FormatError, read_text_limited};
use std::path::Path;

/// Reads an OFF mesh.
///
/// # Errors
/// [`FormatError`] naming the file, the line, and what was wrong.
pub fn read_off(path: &Path) -> Result<TriMesh, FormatError> {
    let text = read_text_limited(path, crate::MESH_FILE_LIMIT)?;
    parse_off(&text, path)
}

/// Parses the text of an OFF file; `path` is only used in error messages.
///
/// # Errors
/// [`FormatError`] naming the file, the line, and what was wrong.
pub fn parse_off(text: &str, path: &Path) -> Result<TriMesh, FormatError> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.split('#').next().unwrap_or("").trim()))
        .filter(|(_, l)| !l.is_empty());
    let (line, first) = lines
        .next()
        .ok_or_else(|| FormatError::file(path, "empty file, expected `OFF`"))?;
    let mut tokens = first.split_whitespace();
    let keyword = tokens.next().unwrap_or("");
    if !matches!(keyword, "OFF" | "COFF" | "NOFF" | "CNOFF") {
        return Err(FormatError::line(
            path,
            line,
            format!("expected `OFF`, found `{keyword}`"),
        ));
    }
    // The counts may follow the keyword on the same line.
    let rest: Vec<&str> = tokens.collect();
    let (line, counts) = if rest.is_empty() {
        let (l, c) = lines.next().ok_or_else(|| {
            FormatError::file(path, "missing the `n_vertices n_faces n_edges` line")
        })?;
        (l, c.split_whitespace().collect())
    } else {
        (line, rest)
    };
    let [nv, nf] = [0, 1].map(|k| counts.get(k).and_then(|c| c.parse::<u64>().ok()));
    let (Some(nv), Some(nf)) = (nv, nf) else {
        return Err(FormatError::line(
            path,
            line,
            "expected `n_vertices n_faces n_edges` (non-negative integers)",
        ));
    };
    // A vertex line takes at least 6 bytes ("0 0 0\n"), a face line at least 8 ("3 0 1 2\n").
    let bytes = text.len() as u64;
    if nv > u64::from(u32::MAX) || nv.saturating_mul(6).saturating_add(nf.saturating_mul(8)) > bytes
    {
        return Err(FormatError::line(
            path,
            line,
            format!(
                "header claims {nv} vertices and {nf} faces, more than a {bytes}-byte file can hold"
            ),
        ));
    }
    let mut vertices = Vec::with_capacity(nv as usize);
    for k in 0..nv {
        let (l, text) = lines.next().ok_or_else(|| {
            FormatError::file(path, format!("file ends after {k} of {nv} vertices"))
        })?;
        let v: Vec<f64> = text
            .split_whitespace()
            .take(3)
            .map_while(|t| t.parse().ok())
            .collect();
        if v.len() < 3 || v.iter().any(|c| !c.is_finite()) {
            return Err(FormatError::line(
                path,
                l,
                format!("vertex {k}: expected three finite numbers `x y z`, found `{text}`"),
            ));
        }
        vertices.push([v[0], v[1], v[2]]);
    }
    let mut faces = Vec::with_capacity(nf as usize);
    for k in 0..nf {
        let (l, text) = lines
            .next()
            .ok_or_else(|| FormatError::file(path, format!("file ends after {k} of {nf} faces")))?;
        faces.push(parse_face(text).ok_or_else(|| {
            FormatError::line(
                path,
                l,
                format!("face {k}: expected `n i1 … in`, found `{text}`"),
            )
        })?);
    }
    let triangles = fan_triangulate(faces.iter().map(Vec::as_slice), vertices.len(), path)?;
    TriMesh::new(vertices, triangles).map_err(|e| FormatError::file(path, e))
}

fn parse_face(text: &str) -> Option<Vec<i64>> {
    let mut t = text.split_whitespace();
    let n: usize = t.next()?.parse().ok()?;
    let idx: Vec<i64> = t.by_ref().take(n).map_while(|s| s.parse().ok()).collect();
    (idx.len() == n).then_some(idx)
}
