//! The PLY writer: `double` coordinates (lossless for f64) and `uchar uint` triangle lists.

use crate::trimesh::TriMesh;
use objloc_core::error::{FormatError, write_atomic};
use std::path::Path;

/// How a PLY file is written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyEncoding {
    /// Human-readable text.
    Ascii,
    /// Binary, little endian (the common choice).
    BinaryLittleEndian,
    /// Binary, big endian.
    BinaryBigEndian,
}

/// The bytes of a PLY file: `double` x, y, z (lossless) and `uchar uint` triangle lists.
#[must_use]
pub fn ply_bytes(mesh: &TriMesh, encoding: PlyEncoding) -> Vec<u8> {
    let format = match encoding {
        PlyEncoding::Ascii => "ascii",
        PlyEncoding::BinaryLittleEndian => "binary_little_endian",
        PlyEncoding::BinaryBigEndian => "binary_big_endian",
    };
    let mut out = format!(
        "ply\nformat {format} 1.0\ncomment objloc\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nelement face {}\nproperty list uchar uint vertex_indices\nend_header\n",
        mesh.vertices.len(),
        mesh.triangles.len()
    )
    .into_bytes();
    match encoding {
        PlyEncoding::Ascii => {
            use std::fmt::Write;
            let mut s = String::new();
            // `{}` prints the shortest decimal that reads back to the same f64.
            mesh.vertices
                .iter()
                .for_each(|v| writeln!(s, "{} {} {}", v[0], v[1], v[2]).unwrap_or(()));
            mesh.triangles
                .iter()
                .for_each(|t| writeln!(s, "3 {} {} {}", t[0], t[1], t[2]).unwrap_or(()));
            out.extend_from_slice(s.as_bytes());
        }
        PlyEncoding::BinaryLittleEndian | PlyEncoding::BinaryBigEndian => {
            let le = encoding == PlyEncoding::BinaryLittleEndian;
            let f = |x: f64| if le { x.to_le_bytes() } else { x.to_be_bytes() };
            let u = |x: u32| if le { x.to_le_bytes() } else { x.to_be_bytes() };
            mesh.vertices
                .iter()
                .flatten()
                .for_each(|&c| out.extend_from_slice(&f(c)));
            for t in &mesh.triangles {
                out.push(3);
                t.iter().for_each(|&i| out.extend_from_slice(&u(i)));
            }
        }
    }
    out
}

/// Writes a PLY file atomically.
///
/// # Errors
/// [`FormatError::Io`] when the file cannot be written.
pub fn write_ply(path: &Path, mesh: &TriMesh, encoding: PlyEncoding) -> Result<(), FormatError> {
    write_atomic(path, &ply_bytes(mesh, encoding))
}
