//! Ready-made scenes for examples, tests and benchmarks.

use crate::scene::{Scene, SceneObject};
use objloc_core::Se2;
use objloc_mesh::TriMesh;
use objloc_mesh::furniture::{builtin, builtin_info};
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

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
