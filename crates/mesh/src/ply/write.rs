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

/// The bytes of a binary little-endian PLY point cloud: `double` x, y, z and one `double`
/// vertex property per named channel (e.g. a particle's `theta` and `weight`), which
/// CloudCompare, MeshLab and Open3D show as scalar fields.
///
/// # Errors
/// A message when a channel's length differs from the number of points or its name is not a
/// PLY identifier.
pub fn point_cloud_ply_bytes(
    points: &[[f64; 3]],
    channels: &[(&str, &[f64])],
) -> Result<Vec<u8>, String> {
    for (name, values) in channels {
        if values.len() != points.len() {
            return Err(format!(
                "channel `{name}` has {} values for {} points",
                values.len(),
                points.len()
            ));
        }
        if name.is_empty() || !name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
            return Err(format!(
                "channel name `{name}` is not a PLY property name (letters, digits, _)"
            ));
        }
    }
    let mut header = format!(
        "ply\nformat binary_little_endian 1.0\ncomment objloc\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\n",
        points.len()
    );
    for (name, _) in channels {
        header.push_str(&format!("property double {name}\n"));
    }
    header.push_str("end_header\n");
    let mut out = header.into_bytes();
    out.reserve(points.len() * 8 * (3 + channels.len()));
    for (i, p) in points.iter().enumerate() {
        p.iter()
            .for_each(|c| out.extend_from_slice(&c.to_le_bytes()));
        channels
            .iter()
            .for_each(|(_, v)| out.extend_from_slice(&v[i].to_le_bytes()));
    }
    Ok(out)
}

/// Writes a point-cloud PLY (see [`point_cloud_ply_bytes`]) atomically.
///
/// # Errors
/// [`FormatError`] when a channel does not fit the points or the file cannot be written.
pub fn write_point_cloud_ply(
    path: &Path,
    points: &[[f64; 3]],
    channels: &[(&str, &[f64])],
) -> Result<(), FormatError> {
    let bytes = point_cloud_ply_bytes(points, channels).map_err(|m| FormatError::file(path, m))?;
    write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use ply_rs_bw::parser::Parser;
    use ply_rs_bw::ply::{DefaultElement, Property};

    #[test]
    fn point_clouds_read_back_with_their_channels() {
        let pts = [[1.0, 2.0, 0.0], [-0.5, 1e-9, 3.25]];
        let theta = [0.1, -3.0];
        let bytes = point_cloud_ply_bytes(&pts, &[("theta", &theta)]).unwrap();
        let ply = Parser::<DefaultElement>::new()
            .read_ply(&mut std::io::Cursor::new(&bytes))
            .unwrap();
        let v = &ply.payload["vertex"];
        assert_eq!(v.len(), 2);
        let get = |i: usize, k: &str| match v[i].get(k) {
            Some(Property::Double(x)) => *x,
            other => panic!("{k}: {other:?}"),
        };
        assert_eq!(get(1, "z"), 3.25);
        assert_eq!(get(1, "y"), 1e-9);
        assert_eq!(get(0, "theta"), 0.1);
        assert!(point_cloud_ply_bytes(&pts, &[("w", &[1.0])]).is_err());
        assert!(point_cloud_ply_bytes(&pts, &[("a b", &theta)]).is_err());
    }
}
