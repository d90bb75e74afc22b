//! A world the CLI tests simulate in seconds in debug: a 7 × 5 m room with five objects of
//! three built-in classes in no symmetric layout, and a 10 m loop through it (about 32 steps).

use std::path::{Path, PathBuf};

/// The classes of [`WORLD`], as `objloc model build --builtin` takes them.
pub const CLASSES: &str = "sofa,chair_a,trash_square";

/// The world file.
pub const WORLD: &str = r#"
version = 1
name = "small"

[map]
version = 1
bounds = { min = [0.0, 0.0], max = [7.0, 5.0] }
objects = [
  { id = 1, class = "sofa", x = 5.9, y = 4.2, theta = -1.5708, radius = 0.5 },
  { id = 2, class = "chair_a", x = 1.1, y = 3.9, theta = -0.8, radius = 0.3 },
  { id = 3, class = "trash_square", x = 6.3, y = 0.8, theta = 0.0, radius = 0.2 },
  { id = 4, class = "chair_a", x = 3.4, y = 2.5, theta = 0.4, radius = 0.3 },
  { id = 5, class = "trash_square", x = 0.8, y = 0.7, theta = 0.3, radius = 0.2 },
]

[path]
waypoints = [[1.6, 1.3], [5.0, 1.5], [5.2, 3.2], [2.2, 3.5], [2.0, 1.8]]
step_length = 0.3
max_turn_deg = 25.0

[odometry]
alpha1 = 0.02
alpha2 = 0.005
alpha3 = 0.005
alpha4 = 0.005
"#;

/// Writes [`WORLD`] as `dir/small.toml` and returns its path.
pub fn write_world(dir: &Path) -> PathBuf {
    let path = dir.join("small.toml");
    std::fs::write(&path, WORLD).expect("the world file is written");
    path
}
