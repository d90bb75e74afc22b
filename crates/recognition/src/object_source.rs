//! What an object model is built from and what test views are rendered of: a class name, a
//! mesh in the object's frame (z up, standing on z = 0, origin on its vertical axis) and the
//! order of its rotational symmetry about z.

use crate::RecognitionError;
use objloc_mesh::furniture::{builtin, builtin_info, builtin_names};
use objloc_mesh::{TriMesh, load_mesh};
use std::path::Path;
use std::sync::Arc;

/// One object to model or to test on.
#[derive(Debug, Clone)]
pub struct ObjectSource {
    /// The class name `c` (the model's name in the library).
    pub class: String,
    /// The mesh, object frame.
    pub mesh: Arc<TriMesh>,
    /// 1 none, n ≥ 2 n-fold, 0 continuous (see `objloc_pvhk::ObjectModel::symmetry_order`).
    pub symmetry_order: u32,
}

/// Symmetry orders of the AWS small-house meshes in `../shared/data/meshes`, judged from the
/// mean surface distance of each mesh to itself rotated about z (as % of the bounding-box
/// diagonal): Trash_01 0.5 % at any angle (round), KitchenTable_01 0.35 % at 180° but 13 % at
/// 90° (2-fold); every other one ≥ 1.1 % at every angle (NightStand_01 is nearly 2-fold: 1.1 %
/// at 180°, front and back differ only by the drawer fronts — kept as 1, and the evaluation
/// also reports its errors modulo 180°).
pub const SHARED_MESH_SYMMETRY: &[(&str, u32)] = &[
    ("ChairA_01", 1),
    ("Sofa_01", 1),
    ("Trash_01", 0),
    ("KitchenTable_01", 2),
    ("NightStand_01", 1),
    ("Bed_01", 1),
    ("Refrigerator_01", 1),
];

/// The five classes of DESIGN.md's PVHK prototype.
pub const PROTOTYPE_MESHES: &[&str] = &[
    "ChairA_01",
    "Sofa_01",
    "Trash_01",
    "KitchenTable_01",
    "NightStand_01",
];

impl ObjectSource {
    /// A built-in furniture model (`objloc_mesh::furniture`), class = its name, with the
    /// catalogue's symmetry order.
    pub fn builtin(name: &str) -> Result<Self, RecognitionError> {
        let unknown = || RecognitionError::UnknownBuiltin {
            name: name.to_string(),
            known: builtin_names(),
        };
        let info = builtin_info(name).ok_or_else(unknown)?;
        let mesh = builtin(name).ok_or_else(unknown)?;
        Ok(Self {
            class: name.to_string(),
            mesh: Arc::new(mesh),
            symmetry_order: info.symmetry_order,
        })
    }

    /// Every built-in furniture model.
    pub fn all_builtins() -> Result<Vec<Self>, RecognitionError> {
        builtin_names().into_iter().map(Self::builtin).collect()
    }

    /// A mesh file (PLY/OBJ/OFF/STL), class = the file stem. The symmetry order is `symmetry`
    /// if given, else the [`SHARED_MESH_SYMMETRY`] entry of the stem, else 1.
    pub fn from_mesh_file(path: &Path, symmetry: Option<u32>) -> Result<Self, RecognitionError> {
        let mesh = load_mesh(path)?;
        if mesh.is_empty() {
            return Err(objloc_core::FormatError::file(path, "the mesh has no triangles").into());
        }
        let class = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        let symmetry_order = symmetry.unwrap_or_else(|| known_symmetry(&class).unwrap_or(1));
        Ok(Self {
            class,
            mesh: Arc::new(mesh),
            symmetry_order,
        })
    }

    /// The meshes `names` (file stems) from `dir`, each `<name>.ply` (or .obj/.off/.stl).
    pub fn from_mesh_dir(dir: &Path, names: &[&str]) -> Result<Vec<Self>, RecognitionError> {
        names
            .iter()
            .map(|name| {
                let path = ["ply", "obj", "off", "stl"]
                    .iter()
                    .map(|e| dir.join(format!("{name}.{e}")))
                    .find(|p| p.is_file())
                    .unwrap_or_else(|| dir.join(format!("{name}.ply")));
                Self::from_mesh_file(&path, None)
            })
            .collect()
    }
}

/// The objects to render test views of for each class of `library` (library order): the mesh
/// `<class>.{ply,obj,off,stl}` in `mesh_dir` if there is one, else the built-in of that name;
/// the symmetry order is the model's. A class with neither is [`RecognitionError::UnknownClass`].
pub fn sources_for(
    library: &crate::BandedLibrary,
    mesh_dir: Option<&Path>,
) -> Result<Vec<ObjectSource>, RecognitionError> {
    library
        .models()
        .iter()
        .map(|m| {
            let file = mesh_dir.and_then(|d| {
                ["ply", "obj", "off", "stl"]
                    .iter()
                    .map(|e| d.join(format!("{}.{e}", m.class)))
                    .find(|p| p.is_file())
            });
            let source = match file {
                Some(path) => ObjectSource::from_mesh_file(&path, Some(m.symmetry_order))?,
                None => ObjectSource::builtin(&m.class)
                    .map_err(|_| RecognitionError::UnknownClass(m.class.clone()))?,
            };
            Ok(ObjectSource {
                symmetry_order: m.symmetry_order,
                ..source
            })
        })
        .collect()
}

/// The [`SHARED_MESH_SYMMETRY`] order of a mesh name.
#[must_use]
pub fn known_symmetry(name: &str) -> Option<u32> {
    SHARED_MESH_SYMMETRY
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, s)| *s)
}
