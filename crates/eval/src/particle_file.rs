//! The particle snapshots of `objloc localize --particles-ply DIR` read back: the files
//! `particles_stepNNNN.ply` of `objloc_mesh::ply::point_cloud_ply_bytes` (binary little-endian
//! PLY, `double` x, y, z and the channels `theta` and `weight`).

use objloc_pf::Particles;
use std::path::{Path, PathBuf};

/// Why a snapshot could not be read.
#[derive(Debug, thiserror::Error)]
#[error("{path}: {message}")]
pub struct ParticleFileError {
    /// The file or directory.
    pub path: String,
    /// What went wrong.
    pub message: String,
}

/// The snapshots in `dir` as `(step, path)`, by step.
pub fn snapshot_files(dir: &Path) -> Result<Vec<(usize, PathBuf)>, ParticleFileError> {
    let entries = std::fs::read_dir(dir).map_err(|e| ParticleFileError {
        path: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut files: Vec<(usize, PathBuf)> = entries
        .filter_map(Result::ok)
        .filter_map(|d| {
            let name = d.file_name().to_string_lossy().to_string();
            let step = name
                .strip_prefix("particles_step")?
                .strip_suffix(".ply")?
                .parse()
                .ok()?;
            Some((step, d.path()))
        })
        .collect();
    files.sort();
    Ok(files)
}

/// Largest snapshot read (bytes).
const FILE_LIMIT: u64 = 1 << 30;

/// Reads one snapshot: positions, headings and weights (weight 1 for every particle when the
/// file has no `weight` channel, heading 0 without `theta`).
pub fn read_particles(path: &Path) -> Result<Particles, ParticleFileError> {
    let fail = |message: String| ParticleFileError {
        path: path.display().to_string(),
        message,
    };
    let bytes =
        objloc_core::error::read_limited(path, FILE_LIMIT).map_err(|e| fail(e.to_string()))?;
    let end = bytes
        .windows(11)
        .position(|w| w == b"end_header\n")
        .ok_or_else(|| fail("not a PLY file: no end_header".into()))?;
    let header =
        std::str::from_utf8(&bytes[..end]).map_err(|_| fail("header is not text".into()))?;
    let mut count = None;
    let mut names = Vec::new();
    let mut lines = header.lines();
    if lines.next() != Some("ply") {
        return Err(fail("not a PLY file".into()));
    }
    for line in lines {
        let words: Vec<&str> = line.split_whitespace().collect();
        match words.as_slice() {
            ["format", "binary_little_endian", _] | ["comment", ..] => {}
            ["format", other, _] => {
                return Err(fail(format!(
                    "format {other}: only objloc's binary_little_endian snapshots are read"
                )));
            }
            ["element", "vertex", n] if count.is_none() => {
                count = Some(
                    n.parse::<usize>()
                        .map_err(|_| fail(format!("vertex count `{n}`")))?,
                );
            }
            ["property", "double", name] if count.is_some() => names.push(*name),
            _ => return Err(fail(format!("unexpected header line `{line}`"))),
        }
    }
    let n = count.ok_or_else(|| fail("no vertex element".into()))?;
    let stride = names.len() * 8;
    let body = &bytes[end + 11..];
    if names.len() < 2 || names[0] != "x" || names[1] != "y" || body.len() != n * stride {
        return Err(fail(format!(
            "expected {n} vertices of double x, y, …: {} bytes for {} properties",
            body.len(),
            names.len()
        )));
    }
    let column = |name: &str, default: f64| -> Vec<f64> {
        match names.iter().position(|k| *k == name) {
            Some(c) => (0..n)
                .map(|i| {
                    let at = i * stride + c * 8;
                    let mut b = [0u8; 8];
                    b.copy_from_slice(&body[at..at + 8]);
                    f64::from_le_bytes(b)
                })
                .collect(),
            None => vec![default; n],
        }
    };
    let p = Particles {
        x: column("x", 0.0),
        y: column("y", 0.0),
        theta: column("theta", 0.0),
        weight: column("weight", 1.0),
    };
    if p.x
        .iter()
        .chain(&p.y)
        .chain(&p.weight)
        .any(|v| !v.is_finite())
    {
        return Err(fail("a position or weight is not finite".into()));
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn snapshots_read_back_and_bad_files_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("particles_step0007.ply");
        let pts = [[1.0, 2.0, 0.0], [3.0, -1.0, 0.0]];
        objloc_mesh::ply::write_point_cloud_ply(
            &path,
            &pts,
            &[("theta", &[0.5, -0.5]), ("weight", &[0.25, 0.75])],
        )
        .unwrap();
        let p = read_particles(&path).unwrap();
        assert_eq!(p.x, vec![1.0, 3.0]);
        assert_eq!(p.y, vec![2.0, -1.0]);
        assert_eq!(p.theta, vec![0.5, -0.5]);
        assert_eq!(p.weight, vec![0.25, 0.75]);
        assert_eq!(snapshot_files(dir.path()).unwrap(), vec![(7, path.clone())]);
        let bytes = std::fs::read(&path).unwrap();
        std::fs::write(&path, &bytes[..bytes.len() - 3]).unwrap();
        assert!(
            read_particles(&path)
                .unwrap_err()
                .to_string()
                .contains("expected 2 vertices")
        );
        std::fs::write(&path, b"ply\nformat ascii 1.0\nend_header\n").unwrap();
        assert!(
            read_particles(&path)
                .unwrap_err()
                .to_string()
                .contains("format ascii")
        );
    }
}
