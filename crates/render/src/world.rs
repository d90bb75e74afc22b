//! Scenes from objloc object maps: every map object `o_k = (c_k, [x_k, y_k], θ_k)` stands on
//! the floor as the model of its class, inside walls along the map bounds.
//!
//! Models come from a [`ClassMeshes`]: a mesh file `<class>.{ply,obj,off,stl}` in an optional
//! directory (e.g. `../shared/data/meshes` with classes such as `ChairA_01`), else the
//! built-in furniture of that name (`chair_a`, `sofa`, …; see
//! [`objloc_mesh::furniture::CATALOG`]).
//!
//! [`builtin_room`] is a ready-made furnished room for examples, tests and benchmarks.

use crate::scene::{Scene, SceneObject, Wall};
use objloc_core::Se2;
use objloc_core::error::FormatError;
use objloc_core::object_map::ObjectMap;
use objloc_mesh::furniture::{builtin, builtin_info};
use objloc_mesh::{TriMesh, furniture, load_mesh};
use std::collections::HashMap;
use std::f64::consts::FRAC_PI_2;
use std::path::PathBuf;
use std::sync::Arc;

/// Why a map could not be turned into a scene.
#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    /// No mesh file and no built-in model for a class.
    #[error(
        "object {id}: no model for class `{class}` (looked for {searched} and the built-ins {builtins:?})"
    )]
    UnknownModel {
        /// The map object's id.
        id: u32,
        /// Its class.
        class: String,
        /// The files looked for.
        searched: String,
        /// The built-in names.
        builtins: Vec<&'static str>,
    },
    /// An object id does not fit a 16-bit label (or is 0, the "no object" label).
    #[error("object id {0} cannot be a label: ids must be 1–65535")]
    BadId(u32),
    /// A mesh file was found but could not be read.
    // Not transparent: the FormatError must stay in the source chain (CLI exit code 3).
    #[error("{0}")]
    Mesh(#[from] FormatError),
}

/// Object models by class, loaded once and shared by every instance.
#[derive(Debug, Default)]
pub struct ClassMeshes {
    dir: Option<PathBuf>,
    cache: HashMap<String, Arc<TriMesh>>,
}

impl ClassMeshes {
    /// The built-in furniture only.
    #[must_use]
    pub fn builtin() -> Self {
        ClassMeshes::default()
    }

    /// Mesh files in `dir` first, then the built-ins.
    #[must_use]
    pub fn with_dir(dir: impl Into<PathBuf>) -> Self {
        ClassMeshes {
            dir: Some(dir.into()),
            cache: HashMap::new(),
        }
    }

    /// The model of `class`, or `None` when neither a file nor a built-in has it.
    ///
    /// # Errors
    /// [`FormatError`] when a mesh file exists but cannot be read.
    pub fn get(&mut self, class: &str) -> Result<Option<Arc<TriMesh>>, FormatError> {
        if let Some(m) = self.cache.get(class) {
            return Ok(Some(Arc::clone(m)));
        }
        let file = self.candidates(class).into_iter().find(|p| p.is_file());
        let mesh = match file {
            Some(path) => load_mesh(&path)?,
            None => match furniture::builtin(class) {
                Some(m) => m,
                None => return Ok(None),
            },
        };
        let mesh = Arc::new(mesh);
        self.cache.insert(class.to_string(), Arc::clone(&mesh));
        Ok(Some(mesh))
    }

    fn candidates(&self, class: &str) -> Vec<PathBuf> {
        // A class is a name, never a path: no separators, no `..`.
        if class.is_empty() || class.contains(['/', '\\']) || class.contains("..") {
            return Vec::new();
        }
        let Some(dir) = &self.dir else {
            return Vec::new();
        };
        ["ply", "obj", "off", "stl"]
            .iter()
            .map(|ext| dir.join(format!("{class}.{ext}")))
            .collect()
    }
}

/// The scene of `map`: its objects (instance id = object id) on the floor, walls
/// `wall_height` high along the map bounds, and a floor over the bounds.
///
/// # Errors
/// [`WorldError`] for a class without a model, an id that is not a valid label, or an
/// unreadable mesh file.
pub fn scene_from_map(
    map: &ObjectMap,
    models: &mut ClassMeshes,
    wall_height: f64,
) -> Result<Scene, WorldError> {
    let (min, max) = (map.bounds.min, map.bounds.max);
    let mut scene = Scene {
        objects: Vec::new(),
        walls: vec![Wall::rectangle(min, max, wall_height)],
        floor: Some([min, max]),
    };
    for o in &map.objects {
        let instance = u16::try_from(o.id)
            .ok()
            .filter(|&i| i != 0)
            .ok_or(WorldError::BadId(o.id))?;
        let Some(mesh) = models.get(&o.class)? else {
            let searched = models
                .candidates(&o.class)
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ");
            return Err(WorldError::UnknownModel {
                id: o.id,
                class: o.class.clone(),
                searched,
                builtins: furniture::builtin_names(),
            });
        };
        scene.add(SceneObject::on_floor(
            instance,
            o.class.clone(),
            mesh,
            Se2::new(o.x, o.y, o.theta),
            0.0,
        ));
    }
    Ok(scene)
}

/// The ten places of [`furnished_room`] in its 6 × 5 m room (x ∈ [−3, 3], y ∈ [−2.5, 2.5]),
/// with the built-in model each was chosen for.
pub const ROOM_SLOTS: [(&str, [f64; 3]); 10] = [
    ("sofa", [-2.45, 0.0, 0.0]),
    ("table", [0.5, 1.2, 0.0]),
    ("chair_a", [0.5, 0.55, FRAC_PI_2]),
    ("chair_a", [0.5, 1.85, -FRAC_PI_2]),
    ("chair_b", [2.2, -1.8, 2.5]),
    ("trash_square", [2.65, 2.15, 0.3]),
    ("trash_round", [-2.6, 2.1, 0.0]),
    ("robot", [1.5, -0.4, 3.0]),
    ("chair_b", [-1.0, -1.9, 1.2]),
    ("trash_round", [2.6, -2.2, 0.0]),
];

/// A 6 × 5 × 2.5 m room with a floor and the given `(class, model)` pairs placed in the
/// [`ROOM_SLOTS`] in order (instances 1, 2, …; at most ten).
#[must_use]
pub fn furnished_room(models: &[(String, Arc<TriMesh>)]) -> Scene {
    let mut scene = Scene::room(6.0, 5.0, 2.5);
    for (k, ((class, mesh), (_, [x, y, theta]))) in models.iter().zip(ROOM_SLOTS).enumerate() {
        let pose = Se2::new(x, y, theta);
        scene.add(SceneObject::on_floor(
            k as u16 + 1,
            class.clone(),
            Arc::clone(mesh),
            pose,
            0.0,
        ));
    }
    scene
}

/// [`furnished_room`] with the built-in furniture each slot names.
#[must_use]
pub fn builtin_room() -> Scene {
    let models: Vec<(String, Arc<TriMesh>)> = ROOM_SLOTS
        .iter()
        .filter_map(|(name, _)| {
            Some((
                builtin_info(name)?.class.to_string(),
                Arc::new(builtin(name)?),
            ))
        })
        .collect();
    furnished_room(&models)
}

/// A pose inside [`furnished_room`] that looks across the room at most of its objects.
#[must_use]
pub fn room_viewpoint() -> Se2 {
    Se2::new(-1.2, 0.3, 0.15)
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::object_map::{Bounds, MapObject};

    fn map(objects: Vec<MapObject>) -> ObjectMap {
        ObjectMap {
            version: 1,
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [6.0, 4.0],
            },
            free_space: None,
            objects,
        }
    }

    fn object(id: u32, class: &str) -> MapObject {
        MapObject {
            id,
            class: class.into(),
            x: 2.0,
            y: 1.0,
            theta: 0.5,
            radius: None,
        }
    }

    #[test]
    fn builtins_and_files_become_posed_instances() {
        let dir = tempfile::tempdir().unwrap();
        let cube = furniture::primitives::block(0.0, 0.0, 0.0, [0.5; 3]);
        objloc_mesh::ply::write_ply(
            &dir.path().join("cube.ply"),
            &cube,
            objloc_mesh::ply::PlyEncoding::Ascii,
        )
        .unwrap();
        let mut lib = ClassMeshes::with_dir(dir.path());
        let scene = scene_from_map(
            &map(vec![
                object(3, "sofa"),
                object(4, "cube"),
                object(5, "sofa"),
            ]),
            &mut lib,
            2.5,
        )
        .unwrap();
        assert_eq!(scene.objects.len(), 3);
        assert!(
            Arc::ptr_eq(&scene.objects[0].mesh, &scene.objects[2].mesh),
            "one model shared"
        );
        assert_eq!(*scene.objects[1].mesh, cube);
        assert!(
            (scene.objects[1].pose.translation.vector - nalgebra::Vector3::new(2.0, 1.0, 0.0))
                .norm()
                < 1e-12
        );
        assert_eq!(scene.walls[0].polyline.len(), 5);
    }

    #[test]
    fn unknown_classes_and_bad_ids_are_reported() {
        let mut lib = ClassMeshes::builtin();
        let e = scene_from_map(&map(vec![object(1, "wardrobe")]), &mut lib, 2.5)
            .unwrap_err()
            .to_string();
        assert!(e.contains("wardrobe") && e.contains("chair_a"), "{e}");
        assert!(matches!(
            scene_from_map(&map(vec![object(0, "sofa")]), &mut lib, 2.5),
            Err(WorldError::BadId(0))
        ));
        assert!(matches!(
            scene_from_map(&map(vec![object(70_000, "sofa")]), &mut lib, 2.5),
            Err(WorldError::BadId(70_000))
        ));
        assert!(lib.get("../etc/passwd").unwrap().is_none());
    }
}
