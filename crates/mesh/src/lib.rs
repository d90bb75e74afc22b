//! objloc's 3D geometry: the worlds the virtual depth camera looks at, and what it writes.
//!
//! - [`trimesh`]: [`TriMesh`], an indexed triangle mesh with bounding boxes, normals, rigid
//!   transforms and merging; [`topology`] checks that a mesh is closed and consistently oriented.
//! - [`ply`], [`obj`], [`off`], [`stl`]: readers (and a PLY writer); [`load_mesh`] dispatches on
//!   the file extension. Every reader checks header counts against the file size before it
//!   allocates, and returns [`FormatError`] naming file, line or element, and what was wrong.
//! - [`furniture`]: a built-in library of parametric furniture with known symmetry orders.
//! - [`depth_image`]: depth and label images, camera intrinsics; [`png16`]: 16-bit PNG files in the TUM convention (metres × 5000).
//!
//! # Example
//!
//! ```
//! use objloc_mesh::furniture::builtin;
//! use objloc_mesh::ply::{PlyEncoding, parse_ply, ply_bytes};
//! use std::path::Path;
//!
//! let chair = builtin("chair_a").expect("a built-in");
//! let bytes = ply_bytes(&chair, PlyEncoding::BinaryLittleEndian);
//! let back = parse_ply(&bytes, Path::new("chair.ply")).unwrap();
//! assert_eq!(back.triangles.len(), chair.triangles.len());
//! // A header claiming more vertices than the file holds is refused before allocating.
//! let lie = b"ply\nformat ascii 1.0\nelement vertex 1000000000000\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
//! assert!(parse_ply(lie, Path::new("lie.ply")).is_err());
//! ```

pub mod depth_image;
pub mod furniture;
mod load;
pub mod obj;
pub mod off;
pub mod ply;
pub mod png16;
pub mod stl;
pub mod topology;
pub mod trimesh;

pub use depth_image::{CameraIntrinsics, DepthImage, LabelImage};
pub use load::{MESH_FILE_LIMIT, load_mesh};
pub use objloc_core::FormatError;
pub use trimesh::{Aabb, TriMesh};
