//! Every file reader of objloc behind one signature, for the fuzz targets (`fuzz_targets/*.rs`)
//! and for the corpus replay test (`crates/objloc/tests/fuzz_corpus.rs`), which both include
//! this file.
//!
//! Readers take paths, so the input bytes are written to files in `dir` first. A format made of
//! several files takes them from one input split at NUL bytes, in the order of [`parts_of`].

use std::path::Path;

/// The fuzz targets, one per parser.
#[allow(dead_code)] // The corpus replay test walks them all; each fuzz target names its own.
pub const TARGETS: &[&str] = &[
    "ply",
    "obj",
    "off",
    "stl",
    "png16",
    "carmen",
    "object_map",
    "occupancy_grid",
    "world",
    "dataset",
    "object_model",
    "mcap",
    "ros1_bag",
    "cdr",
];

/// The file names an input of `target` is split into (at NUL bytes, the last part taking the
/// rest); one name means the input is the whole file.
#[must_use]
pub fn parts_of(target: &str) -> &'static [&'static str] {
    match target {
        "ply" => &["mesh.ply"],
        "obj" => &["mesh.obj"],
        "off" => &["mesh.off"],
        "stl" => &["mesh.stl"],
        "png16" => &["image.png"],
        "carmen" => &["log.clf"],
        "object_map" => &["map.json"],
        // The YAML names `image: map.pgm`; the image is binary, so it takes all after the YAML.
        "occupancy_grid" => &["map.yaml", "map.pgm"],
        // A world may name `map_file = "map.json"`.
        "world" => &["world.toml", "map.json"],
        "dataset" => &[
            "dataset.json",
            "map.json",
            "odometry.tum",
            "observations.json",
            "groundtruth.tum",
        ],
        "object_model" => &["library.json"],
        "mcap" => &["recording.mcap"],
        "ros1_bag" => &["recording.bag"],
        // Not a file: the first byte picks the message type, the rest is the message.
        "cdr" => &["message.cdr"],
        other => panic!("no fuzz target `{other}`"),
    }
}

/// Splits `bytes` into at most `n` parts at NUL bytes.
fn split(bytes: &[u8], n: usize) -> Vec<&[u8]> {
    bytes.splitn(n, |&b| b == 0).collect()
}

/// Writes `bytes` as the files of `target` in `dir` (removing stale ones) and runs its reader;
/// the error's one-line text on failure. Must never panic, hang or allocate without bound.
pub fn parse(target: &str, bytes: &[u8], dir: &Path) -> Result<(), String> {
    let names = parts_of(target);
    for name in names {
        let _ = std::fs::remove_file(dir.join(name));
    }
    for (name, part) in names.iter().zip(split(bytes, names.len())) {
        std::fs::write(dir.join(name), part).map_err(|e| format!("cannot write input: {e}"))?;
    }
    let first = dir.join(names[0]);
    let text = |e: &dyn std::fmt::Display| e.to_string();
    match target {
        "ply" | "obj" | "off" | "stl" => objloc_mesh::load_mesh(&first)
            .map(drop)
            .map_err(|e| text(&e)),
        "png16" => {
            let depth = objloc_mesh::png16::read_depth_png(&first).map(drop);
            let gray = objloc_mesh::png16::read_gray_png(&first).map(drop);
            depth.and(gray).map_err(|e| text(&e))
        }
        "carmen" => objloc_scanmatch::carmen::read_carmen(
            &first,
            &objloc_scanmatch::carmen::CarmenOptions::default(),
        )
        .map(drop)
        .map_err(|e| text(&e)),
        "object_map" => objloc_core::object_map::ObjectMap::load(&first)
            .map(drop)
            .map_err(|e| text(&e)),
        "occupancy_grid" => objloc_core::occupancy_grid::OccupancyGrid::load(&first)
            .map(drop)
            .map_err(|e| text(&e)),
        "world" => objloc_sim::World::load(&first)
            .map(drop)
            .map_err(|e| text(&e)),
        "dataset" => objloc_core::dataset::Dataset::load(dir)
            .map(drop)
            .map_err(|e| text(&e)),
        "object_model" => objloc_recognition::library::load_library(&first)
            .map(drop)
            .map_err(|e| text(&e)),
        // The container read with every topic kept, then the default topics (/odom, /scan,
        // /tf, /tf_static) decoded and put in stamp order, as `objloc localize --bag` does.
        "mcap" | "ros1_bag" => {
            let rec = objloc_bag::read(&first, &|_| true, &objloc_bag::ReadOptions::default())
                .map_err(|e| text(&e))?;
            objloc_bag::driver::bag_events(&rec, &objloc_bag::Topics::default(), 5.0)
                .map(drop)
                .map_err(|e| text(&e))
        }
        "cdr" => cdr_message(bytes),
        other => panic!("no fuzz target `{other}`"),
    }
}

/// The message types of the `cdr` target, picked by an input's first byte.
const MESSAGE_TYPES: [objloc_bag::msg::MessageType; 6] = {
    use objloc_bag::msg::MessageType as T;
    [
        T::Odometry,
        T::Tf,
        T::LaserScan,
        T::Image,
        T::CameraInfo,
        T::Detections,
    ]
};

/// The `cdr` target: `bytes[0] % 6` picks the type, `bytes[1..]` is decoded as CDR (and, the
/// same bytes, as a ROS 1 message, the other wire format of [`objloc_bag::wire`]). Decoded
/// messages are encoded again and must decode to the same message.
fn cdr_message(bytes: &[u8]) -> Result<(), String> {
    use objloc_bag::msg::Message;
    use objloc_bag::wire::Encoding;
    let Some((&pick, body)) = bytes.split_first() else {
        return Err("empty input: no message type byte".into());
    };
    let ty = MESSAGE_TYPES[usize::from(pick) % MESSAGE_TYPES.len()];
    // The ROS 1 decoding only has to come back without a panic.
    let _ = Message::decode(ty, body, Encoding::Ros1);
    let m = Message::decode(ty, body, Encoding::Cdr).map_err(|e| e.to_string())?;
    let again = Message::decode(ty, &m.encode(Encoding::Cdr), Encoding::Cdr)
        .map_err(|e| format!("a decoded message does not decode again: {e}"))?;
    // NaN fields compare unequal; compare the re-encoded bytes instead.
    assert_eq!(
        again.encode(Encoding::Cdr),
        m.encode(Encoding::Cdr),
        "a decoded message changed through encode and decode"
    );
    Ok(())
}

/// A directory of this process's own for the input files (fuzzers run several processes).
#[must_use]
pub fn scratch_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("objloc-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&d).expect("temp dir is writable");
    d
}
