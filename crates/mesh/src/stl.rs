//! STL meshes, ASCII and binary. Corners are welded by exact position into an indexed mesh.
//!
//! A file is binary when its size is exactly `84 + 50·n` for the triangle count `n` stored at
//! byte 80; otherwise it must be ASCII (`solid …`). A binary-looking file whose count does
//! not match its size is refused before anything is allocated. The stored facet normals are
//! ignored: orientation comes from the corner order, as every STL reader does.

use crate::trimesh::TriMesh;
use objloc_core::error::{FormatError, read_limited};
use std::collections::HashMap;
use std::path::Path;

/// Reads an STL mesh.
///
/// # Errors
/// [`FormatError`] naming the file, the line or triangle, and what was wrong.
pub fn read_stl(path: &Path) -> Result<TriMesh, FormatError> {
    let bytes = read_limited(path, crate::MESH_FILE_LIMIT)?;
    parse_stl(&bytes, path)
}

/// Parses the bytes of an STL file; `path` is only used in error messages.
///
/// # Errors
/// [`FormatError`] naming the file, the line or triangle, and what was wrong.
pub fn parse_stl(bytes: &[u8], path: &Path) -> Result<TriMesh, FormatError> {
    if bytes.len() >= 84 {
        let n = u64::from(u32::from_le_bytes([
            bytes[80], bytes[81], bytes[82], bytes[83],
        ]));
        if 84 + 50 * n == bytes.len() as u64 {
            let mesh = parse_binary(&bytes[84..]);
            mesh.validate()
                .map_err(|e| FormatError::file(path, format!("binary STL: {e}")))?;
            return Ok(mesh);
        }
        if !bytes.starts_with(b"solid") {
            return Err(FormatError::field(
                path,
                "triangle count",
                format!(
                    "binary STL claims {n} triangles ({} bytes) but the file has {} bytes",
                    84 + 50 * n,
                    bytes.len()
                ),
            ));
        }
    }
    let text = std::str::from_utf8(bytes).map_err(|e| {
        FormatError::file(
            path,
            format!(
                "neither binary STL nor ASCII text (invalid byte at offset {})",
                e.valid_up_to()
            ),
        )
    })?;
    parse_ascii(text, path)
}

fn parse_binary(body: &[u8]) -> TriMesh {
    let mut weld = Welder::default();
    for rec in body.chunks_exact(50) {
        let corner = |k: usize| {
            let at = 12 + 12 * k;
            [0, 1, 2].map(|i| {
                f32::from_le_bytes(rec[at + 4 * i..at + 4 * i + 4].try_into().unwrap_or([0; 4]))
            })
        };
        weld.triangle([corner(0), corner(1), corner(2)]);
    }
    weld.mesh
}

fn parse_ascii(text: &str, path: &Path) -> Result<TriMesh, FormatError> {
    let mut weld = Welder::default();
    let mut corners: Vec<[f32; 3]> = Vec::with_capacity(3);
    let mut solid = false;
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let mut t = raw.split_whitespace();
        let word = t.next();
        if word.is_some_and(|w| w != "solid") && !solid {
            return Err(FormatError::line(
                path,
                line,
                "expected `solid`: not an STL file",
            ));
        }
        match word {
            None | Some("facet" | "outer" | "endloop") => {}
            Some("solid") if !solid => solid = true,
            Some("vertex") => {
                let v: Vec<f32> = t.map_while(|s| s.parse().ok()).collect();
                if v.len() != 3 || v.iter().any(|c| !c.is_finite()) || corners.len() == 3 {
                    return Err(FormatError::line(
                        path,
                        line,
                        format!(
                            "expected `vertex x y z` (3 finite numbers, 3 per facet), found `{}`",
                            raw.trim()
                        ),
                    ));
                }
                corners.push([v[0], v[1], v[2]]);
            }
            Some("endfacet") => {
                if corners.len() != 3 {
                    return Err(FormatError::line(
                        path,
                        line,
                        format!("facet has {} vertices, expected 3", corners.len()),
                    ));
                }
                weld.triangle([corners[0], corners[1], corners[2]]);
                corners.clear();
            }
            Some("endsolid") => return Ok(weld.mesh),
            Some(word) => {
                return Err(FormatError::line(
                    path,
                    line,
                    format!("unexpected `{word}` in ASCII STL"),
                ));
            }
        }
    }
    Err(FormatError::file(
        path,
        "ASCII STL ends without `endsolid` (truncated?)",
    ))
}

/// Merges corners with identical coordinates into shared vertices.
#[derive(Default)]
struct Welder {
    mesh: TriMesh,
    index: HashMap<[u32; 3], u32>,
}

impl Welder {
    fn triangle(&mut self, corners: [[f32; 3]; 3]) {
        let t = corners.map(|c| self.vertex(c));
        self.mesh.triangles.push(t);
    }

    fn vertex(&mut self, c: [f32; 3]) -> u32 {
        // +0.0 and −0.0 are one point.
        let key = c.map(|x| (x + 0.0).to_bits());
        let next = self.mesh.vertices.len() as u32;
        *self.index.entry(key).or_insert_with(|| {
            self.mesh.vertices.push(c.map(f64::from));
            next
        })
    }
}
