//! The two environments of Sec. 5 of the hybrid-map paper, rebuilt from walls and furniture:
//! a home-like flat (10 × 5 m, 5 nodes, 14 objects, Sec. 5.1, Fig. 10) and an office-like
//! floor of two rooms divided into similar cubicles (17 × 7 m, 22 nodes, 45 objects, Sec. 5.2,
//! Fig. 21). Models are objloc-mesh's built-ins and boxes (bed, wardrobe, bookshelf, fridge,
//! counter, cabinet, picture); repeated models (chairs, desks) make recognition hard.

use objloc_core::Se2;
use objloc_mesh::TriMesh;
use objloc_mesh::furniture::{builtin, primitives};
use objloc_render::{Scene, SceneObject, Wall};
use serde::{Deserialize, Serialize};
use std::f64::consts::FRAC_PI_2;
use std::sync::Arc;

/// Which environment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Environment {
    /// Sec. 5.1: 10 × 5 m, 5 nodes, 14 objects, 150 test positions.
    Home,
    /// Sec. 5.2: 17 × 7 m, 22 nodes, 45 objects, 220 test positions.
    Office,
}

impl Environment {
    /// The paper's number of test positions.
    #[must_use]
    pub fn paper_positions(self) -> usize {
        match self {
            Environment::Home => 150,
            Environment::Office => 220,
        }
    }
}

/// An environment: the scene, which objects are landmarks, and the nodes.
#[derive(Debug, Clone)]
pub struct HybridWorld {
    /// Walls, floor, furniture.
    pub scene: Scene,
    /// Instances that carry features (the landmark objects).
    pub landmarks: Vec<u16>,
    /// Node poses (world).
    pub node_poses: Vec<Se2>,
    /// Arcs between nodes (indices).
    pub arcs: Vec<(usize, usize)>,
    /// Floor rectangle [min, max].
    pub bounds: [[f64; 2]; 2],
}

const WALL_HEIGHT: f64 = 2.5;

fn wall(scene: &mut Scene, a: [f64; 2], b: [f64; 2], height: f64) {
    scene.walls.push(Wall::new(vec![a, b], height));
}

/// A box of size (x, y, z) standing on the floor, bottom centre at the origin, raised by `z0`.
fn box_mesh(size: [f64; 3], z0: f64) -> Arc<TriMesh> {
    Arc::new(primitives::block(0.0, 0.0, z0, size))
}

fn model(name: &str) -> Arc<TriMesh> {
    Arc::new(builtin(name).unwrap_or_else(|| primitives::block(0.0, 0.0, 0.0, [0.5, 0.5, 0.5])))
}

fn place(scene: &mut Scene, class: &str, mesh: &Arc<TriMesh>, x: f64, y: f64, theta: f64) -> u16 {
    let id = scene.objects.len() as u16 + 1;
    scene.add(SceneObject::on_floor(
        id,
        class,
        Arc::clone(mesh),
        Se2::new(x, y, theta),
        0.0,
    ));
    id
}

/// The home-like environment (Sec. 5.1).
#[must_use]
pub fn home() -> HybridWorld {
    let (min, max) = ([0.0, 0.0], [10.0, 5.0]);
    let mut s = Scene {
        objects: Vec::new(),
        walls: vec![Wall::rectangle(min, max, WALL_HEIGHT)],
        floor: Some([min, max]),
    };
    // Bedroom | living room | kitchen, doors 1 m and 1.4 m wide; a counter wall splits the kitchen.
    wall(&mut s, [3.5, 0.0], [3.5, 2.0], WALL_HEIGHT);
    wall(&mut s, [3.5, 3.0], [3.5, 5.0], WALL_HEIGHT);
    wall(&mut s, [7.0, 0.0], [7.0, 1.8], WALL_HEIGHT);
    wall(&mut s, [7.0, 3.2], [7.0, 5.0], WALL_HEIGHT);
    wall(&mut s, [8.8, 2.6], [10.0, 2.6], 1.2);
    let mut bed = primitives::block(0.0, 0.0, 0.0, [2.0, 1.4, 0.55]);
    bed.merge(&primitives::block(-0.95, 0.0, 0.0, [0.1, 1.4, 1.1]));
    let chair = model("chair_a");
    let table = model("table");
    let ids = [
        place(&mut s, "bed", &Arc::new(bed), 1.25, 4.2, 0.0),
        place(
            &mut s,
            "nightstand",
            &box_mesh([0.45, 0.45, 0.55], 0.0),
            2.65,
            4.65,
            0.0,
        ),
        place(
            &mut s,
            "wardrobe",
            &box_mesh([0.6, 1.4, 2.0], 0.0),
            0.35,
            1.0,
            0.0,
        ),
        place(
            &mut s,
            "picture",
            &box_mesh([0.04, 0.8, 0.6], 1.1),
            3.47,
            0.9,
            0.0,
        ),
        place(&mut s, "sofa", &model("sofa"), 5.2, 4.5, -FRAC_PI_2),
        place(&mut s, "table", &table, 5.2, 1.0, 0.0),
        place(&mut s, "chair", &chair, 5.2, 1.65, -FRAC_PI_2),
        place(&mut s, "chair", &chair, 4.3, 1.0, 0.0),
        place(
            &mut s,
            "bookshelf",
            &box_mesh([0.35, 1.0, 1.9], 0.0),
            6.8,
            4.0,
            0.0,
        ),
        place(
            &mut s,
            "counter",
            &box_mesh([0.6, 1.6, 0.9], 0.0),
            9.65,
            1.2,
            0.0,
        ),
        place(
            &mut s,
            "fridge",
            &box_mesh([0.7, 0.7, 1.8], 0.0),
            9.6,
            4.6,
            0.0,
        ),
        place(&mut s, "table", &table, 9.2, 3.5, FRAC_PI_2),
        place(&mut s, "chair", &model("chair_b"), 8.55, 3.3, 0.0),
        place(&mut s, "trash", &model("trash_square"), 7.4, 0.35, 0.0),
    ];
    HybridWorld {
        scene: s,
        landmarks: ids.to_vec(),
        node_poses: vec![
            Se2::new(1.8, 2.5, 0.0),
            Se2::new(4.6, 2.2, 0.0),
            Se2::new(5.6, 3.3, 0.0),
            Se2::new(8.0, 4.0, 0.0),
            Se2::new(8.3, 1.5, 0.0),
        ],
        arcs: vec![(0, 1), (1, 2), (2, 3), (2, 4)],
        bounds: [min, max],
    }
}

/// The office-like environment (Sec. 5.2): two 8.5 × 7 m rooms joined by a door, each with
/// eight cubicles (four on each long wall, partitions 1.3 m high) along a central corridor.
/// Fifteen cubicles hold a desk, a swivel chair and a bookshelf or a bin (45 objects); nodes
/// sit in the 16 cubicles and at 6 places along the corridor.
#[must_use]
pub fn office() -> HybridWorld {
    let (min, max) = ([0.0, 0.0], [17.0, 7.0]);
    let mut s = Scene {
        objects: Vec::new(),
        walls: vec![Wall::rectangle(min, max, WALL_HEIGHT)],
        floor: Some([min, max]),
    };
    wall(&mut s, [8.5, 0.0], [8.5, 3.0], WALL_HEIGHT);
    wall(&mut s, [8.5, 4.0], [8.5, 7.0], WALL_HEIGHT);
    let (desk, chair, bin) = (model("table"), model("chair_b"), model("trash_round"));
    let shelf = box_mesh([0.35, 0.8, 1.6], 0.0);
    let width = 8.5 / 4.0;
    let mut landmarks = Vec::new();
    let (mut nodes, mut arcs) = (Vec::new(), Vec::new());
    let corridor: Vec<Se2> = [1.4, 4.25, 7.1, 9.9, 12.75, 15.6]
        .iter()
        .map(|&x| Se2::new(x, 3.5, 0.0))
        .collect();
    for room in 0..2 {
        let x0 = 8.5 * room as f64;
        for i in 0..=4 {
            let x = x0 + width * i as f64;
            if i > 0 && i < 4 {
                wall(&mut s, [x, 0.0], [x, 2.2], 1.3);
                wall(&mut s, [x, 4.8], [x, 7.0], 1.3);
            }
        }
        for row in 0..2 {
            let (wall_y, side) = if row == 0 { (0.0, 1.0) } else { (7.0, -1.0) };
            for i in 0..4 {
                let cx = x0 + width * (i as f64 + 0.5);
                let cubicle = nodes.len();
                nodes.push(Se2::new(cx, wall_y + side * 1.95, 0.0));
                let nearest = (0..3)
                    .map(|c| 3 * room + c)
                    .min_by(|&a, &b| {
                        (corridor[a].x - cx)
                            .abs()
                            .total_cmp(&(corridor[b].x - cx).abs())
                    })
                    .unwrap_or(0);
                arcs.push((16 + nearest, cubicle));
                if room == 1 && row == 1 && i == 3 {
                    continue; // the empty cubicle: 15 furnished, 45 objects
                }
                let face = if row == 0 { FRAC_PI_2 } else { -FRAC_PI_2 };
                landmarks.push(place(&mut s, "desk", &desk, cx, wall_y + side * 0.45, 0.0));
                landmarks.push(place(
                    &mut s,
                    "chair",
                    &chair,
                    cx + 0.2,
                    wall_y + side * 1.2,
                    -face,
                ));
                let third = if (i + row) % 2 == 0 {
                    place(
                        &mut s,
                        "bookshelf",
                        &shelf,
                        cx - 0.82,
                        wall_y + side * 1.6,
                        0.0,
                    )
                } else {
                    place(&mut s, "trash", &bin, cx + 0.8, wall_y + side * 1.55, 0.0)
                };
                landmarks.push(third);
            }
        }
    }
    nodes.extend(corridor);
    arcs.extend([(16, 17), (17, 18), (18, 19), (19, 20), (20, 21)]);
    HybridWorld {
        scene: s,
        landmarks,
        node_poses: nodes,
        arcs,
        bounds: [min, max],
    }
}

/// The environment `env`.
#[must_use]
pub fn world(env: Environment) -> HybridWorld {
    match env {
        Environment::Home => home(),
        Environment::Office => office(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_environments_have_the_papers_sizes() {
        let h = home();
        assert_eq!((h.node_poses.len(), h.landmarks.len()), (5, 14));
        let o = office();
        assert_eq!((o.node_poses.len(), o.landmarks.len()), (22, 45));
        assert_eq!(o.arcs.len(), 21);
        assert_eq!(o.bounds[1], [17.0, 7.0]);
    }
}
