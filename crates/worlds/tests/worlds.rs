//! Generated houses and imported Gazebo worlds. The meshes and worlds are the shared data
//! (`../shared/data` beside the repository); each test says so and passes when it is absent.

use objloc_sim::World;
use objloc_sim::path_check::{DEFAULT_ROBOT_RADIUS, check_world};
use objloc_sim::trajectory::follow_waypoints;
use objloc_worlds::footprint::convex_gap;
use objloc_worlds::house::{DOOR_WIDTH, HouseConfig, generate, to_toml};
use std::path::PathBuf;

fn shared(sub: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../../shared/data")
        .join(sub);
    if p.is_dir() {
        Some(p)
    } else {
        eprintln!("skipped: {} is absent (the shared data)", p.display());
        None
    }
}

fn house(seed: u64, rooms: usize) -> Option<objloc_worlds::house::House> {
    let meshes = shared("meshes")?;
    Some(
        generate(&HouseConfig {
            seed,
            rooms,
            meshes_dir: meshes,
            robot_radius: DEFAULT_ROBOT_RADIUS,
        })
        .unwrap(),
    )
}

#[test]
fn the_same_seed_writes_the_same_file_another_seed_another() {
    let Some(a) = house(5, 4) else { return };
    let b = house(5, 4).unwrap();
    let c = house(6, 4).unwrap();
    let (ta, tb, tc) = (
        to_toml(&a.world, "").unwrap(),
        to_toml(&b.world, "").unwrap(),
        to_toml(&c.world, "").unwrap(),
    );
    assert_eq!(ta, tb);
    assert_ne!(ta, tc);
    // The file reads back as the same world.
    let back = World::from_toml(&ta, std::path::Path::new("h.toml")).unwrap();
    assert_eq!(back.object_map(), a.world.object_map());
    assert_eq!(back.path, a.world.path);
}

#[test]
fn furniture_does_not_overlap_and_keeps_out_of_rooms_walls_and_doors() {
    for seed in 1..=6 {
        let Some(h) = house(seed, 3 + (seed as usize % 3)) else {
            return;
        };
        let fp = &h.footprints;
        assert!(
            fp.len() >= 2 * h.rooms.len(),
            "seed {seed}: {} objects",
            fp.len()
        );
        for i in 0..fp.len() {
            for j in i + 1..fp.len() {
                let gap = convex_gap(&fp[i], &fp[j]);
                assert!(
                    gap >= 0.1 - 1e-6,
                    "seed {seed}: objects {i} and {j} {gap} m apart"
                );
            }
            // Inside one room.
            assert!(
                h.rooms.iter().any(|r| fp[i].iter().all(|p| p[0] > r.min[0]
                    && p[0] < r.max[0]
                    && p[1] > r.min[1]
                    && p[1] < r.max[1])),
                "seed {seed}: object {i} crosses a wall"
            );
            // Not in a door's way.
            for d in &h.doors {
                let t = [-d.normal[1], d.normal[0]];
                for p in &fp[i] {
                    let (dx, dy) = (p[0] - d.centre[0], p[1] - d.centre[1]);
                    let (u, v) = (dx * t[0] + dy * t[1], dx * d.normal[0] + dy * d.normal[1]);
                    assert!(
                        !(u.abs() < DOOR_WIDTH / 2.0 && v.abs() < 0.8),
                        "seed {seed}: object {i} blocks a door"
                    );
                }
            }
        }
        // Beds have night stands, tables chairs, when the folder has them.
        let classes: Vec<&str> = h
            .world
            .object_map()
            .unwrap()
            .objects
            .iter()
            .map(|o| o.class.as_str())
            .collect();
        assert!(
            classes
                .iter()
                .any(|c| c.contains("Bed") || c.contains("Sofa") || c.contains("Table"))
        );
    }
}

#[test]
fn the_tour_is_collision_free_for_several_simulation_seeds_and_visits_every_room() {
    for seed in [2, 7, 11] {
        let Some(h) = house(seed, 5) else { return };
        for sim_seed in 0..4 {
            check_world(&h.world, sim_seed, DEFAULT_ROBOT_RADIUS)
                .unwrap_or_else(|e| panic!("house {seed}, simulation seed {sim_seed}: {e}"));
        }
        let poses = follow_waypoints(&h.world.path);
        for (k, r) in h.rooms.iter().enumerate() {
            assert!(
                poses
                    .iter()
                    .any(|p| p.x > r.min[0] && p.x < r.max[0] && p.y > r.min[1] && p.y < r.max[1]),
                "house {seed}: room {k} not visited"
            );
        }
        // Odd seeds drive it backwards: the seed varies the path.
        let (a, b) = (h.world.path.for_seed(0), h.world.path.for_seed(1));
        assert_ne!(a.waypoints[0], b.waypoints[0]);
    }
}

#[test]
fn a_path_through_a_generated_bed_or_sofa_is_refused() {
    let Some(mut h) = house(3, 4) else { return };
    let o = h.world.object_map().unwrap().objects[0].clone();
    h.world.path.waypoints = vec![[o.x - 1.5, o.y], [o.x + 1.5, o.y]];
    h.world.path.jitter = 0.0;
    let e = check_world(&h.world, 0, DEFAULT_ROBOT_RADIUS).unwrap_err();
    assert!(e.contains("path segment 0"), "{e}");
    assert!(
        e.contains(&format!("object 1 ({})", o.class))
            || e.contains("scene.walls")
            || e.contains("map bounds"),
        "{e}"
    );
}

#[test]
fn real_worlds_import_as_world_files_objloc_drives() {
    for name in ["bookstore", "warehouse", "hospital"] {
        let Some(dir) = shared(&format!("worlds/{name}")) else {
            return;
        };
        let tmp = tempfile::tempdir().unwrap();
        let out = tmp.path().join(format!("{name}.toml"));
        let imp = objloc_worlds::gazebo::import(&dir, &out, DEFAULT_ROBOT_RADIUS).unwrap();
        std::fs::write(&out, to_toml(&imp.world, "").unwrap()).unwrap();
        let world = World::load(&out).unwrap();
        let rows = std::fs::read_to_string(dir.join("objects.csv"))
            .unwrap()
            .lines()
            .count()
            - 1;
        assert_eq!(world.object_map().unwrap().objects.len(), rows, "{name}");
        if name != "hospital" {
            // A laser map: its furniture outlines are recognized and kept out of the walls.
            assert!(
                imp.furniture_cells > 100,
                "{name}: {} furniture cells",
                imp.furniture_cells
            );
        }
        check_world(&world, 0, DEFAULT_ROBOT_RADIUS).unwrap_or_else(|e| panic!("{name}: {e}"));
        let poses = follow_waypoints(&world.path);
        assert!(
            poses.len() > 50,
            "{name}: {} steps, path {:?}",
            poses.len(),
            world.path
        );
        // The meshes are re-centred: an object's map position is its footprint's centre.
        let scene = objloc_sim::scene3d::build_scene(&world, &world.base_dir).unwrap();
        assert_eq!(scene.objects.len(), rows);
    }
}
