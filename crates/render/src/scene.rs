//! A [`Scene`]: posed object meshes with instance ids and classes, walls, and a floor.

use crate::camera::floor_pose;
use nalgebra::Isometry3;
use objloc_core::Se2;
use objloc_mesh::TriMesh;
use std::sync::Arc;

/// Label value of pixels that show no object (walls, floor, nothing).
pub const NO_INSTANCE: u16 = 0;

/// One object instance in the world.
#[derive(Debug, Clone)]
pub struct SceneObject {
    /// The instance id written into label images (non-zero to be distinguishable).
    pub instance: u16,
    /// The object class (e.g. `chair`).
    pub class: String,
    /// The model, in its own frame (shared between instances).
    pub mesh: Arc<TriMesh>,
    /// `world_T_object`.
    pub pose: Isometry3<f64>,
}

impl SceneObject {
    /// An object standing on the floor at planar pose `pose`, its model origin raised by `z`.
    #[must_use]
    pub fn on_floor(
        instance: u16,
        class: impl Into<String>,
        mesh: Arc<TriMesh>,
        pose: Se2,
        z: f64,
    ) -> Self {
        SceneObject {
            instance,
            class: class.into(),
            mesh,
            pose: floor_pose(pose, z),
        }
    }
}

/// A wall: a 2D polyline extruded from the floor up to `height`, seen from both sides.
#[derive(Debug, Clone, PartialEq)]
pub struct Wall {
    /// World (x, y) corners (metres).
    pub polyline: Vec<[f64; 2]>,
    /// Height (metres).
    pub height: f64,
    /// Label written for wall pixels ([`NO_INSTANCE`] by default).
    pub instance: u16,
}

impl Wall {
    /// A wall along `polyline`, `height` high, labelled [`NO_INSTANCE`].
    #[must_use]
    pub fn new(polyline: Vec<[f64; 2]>, height: f64) -> Self {
        Wall {
            polyline,
            height,
            instance: NO_INSTANCE,
        }
    }

    /// The closed rectangle of walls around `[min, max]`.
    #[must_use]
    pub fn rectangle(min: [f64; 2], max: [f64; 2], height: f64) -> Self {
        let corners = vec![min, [max[0], min[1]], max, [min[0], max[1]], min];
        Wall::new(corners, height)
    }

    /// The wall as vertical quads (two triangles per polyline segment).
    #[must_use]
    pub fn mesh(&self) -> TriMesh {
        let mut m = TriMesh::default();
        for (k, seg) in self.polyline.windows(2).enumerate() {
            let [a, b] = [seg[0], seg[1]];
            m.vertices.extend([
                [a[0], a[1], 0.0],
                [b[0], b[1], 0.0],
                [b[0], b[1], self.height],
                [a[0], a[1], self.height],
            ]);
            let i = 4 * k as u32;
            m.triangles.extend([[i, i + 1, i + 2], [i, i + 2, i + 3]]);
        }
        m
    }
}

/// Everything the sensors can see.
#[derive(Debug, Clone, Default)]
pub struct Scene {
    /// The objects.
    pub objects: Vec<SceneObject>,
    /// The walls.
    pub walls: Vec<Wall>,
    /// A floor rectangle `[min, max]` at z = 0, labelled [`NO_INSTANCE`], if any.
    pub floor: Option<[[f64; 2]; 2]>,
}

impl Scene {
    /// An empty scene.
    #[must_use]
    pub fn new() -> Self {
        Scene::default()
    }

    /// A `width × depth` room centred on the origin: four walls `height` high and a floor.
    #[must_use]
    pub fn room(width: f64, depth: f64, height: f64) -> Self {
        let (min, max) = ([-width / 2.0, -depth / 2.0], [width / 2.0, depth / 2.0]);
        Scene {
            objects: Vec::new(),
            walls: vec![Wall::rectangle(min, max, height)],
            floor: Some([min, max]),
        }
    }

    /// Adds an object.
    pub fn add(&mut self, object: SceneObject) -> &mut Self {
        self.objects.push(object);
        self
    }

    /// The object with instance id `instance`.
    #[must_use]
    pub fn object(&self, instance: u16) -> Option<&SceneObject> {
        self.objects.iter().find(|o| o.instance == instance)
    }

    /// The static geometry in world coordinates, each with its label: walls, then the floor.
    #[must_use]
    pub fn structure(&self) -> Vec<(u16, TriMesh)> {
        let mut parts: Vec<(u16, TriMesh)> =
            self.walls.iter().map(|w| (w.instance, w.mesh())).collect();
        if let Some([a, b]) = self.floor {
            let vertices = vec![
                [a[0], a[1], 0.0],
                [b[0], a[1], 0.0],
                [b[0], b[1], 0.0],
                [a[0], b[1], 0.0],
            ];
            parts.push((
                NO_INSTANCE,
                TriMesh {
                    vertices,
                    triangles: vec![[0, 1, 2], [0, 2, 3]],
                },
            ));
        }
        parts
    }
}
