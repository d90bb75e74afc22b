//! Renders a chair 2 m in front of the camera into a 16-bit TUM depth PNG, a 16-bit label
//! PNG and an 8-bit preview (near = bright) for looking at.
//!
//! ```text
//! cargo run -p objloc-render --release --example render_chair -- [OUT_DIR] [--room]
//! ```
//! Uses the real `ChairA_01.ply` from `../shared/data/meshes` when present, else the
//! built-in `chair_a`. With `--room`, renders the built-in furnished room instead.

use objloc_core::Se2;
use objloc_render::world::{builtin_room, room_viewpoint};
use objloc_render::{DepthCamera, Frame, NoiseModel, Scene, SceneObject, render_frame};
use std::error::Error;
use std::path::{Path, PathBuf};
use std::sync::Arc;

fn chair() -> Result<(String, objloc_mesh::TriMesh), Box<dyn Error>> {
    let real = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../../shared/data/meshes/ChairA_01.ply"
    ));
    if real.is_file() {
        return Ok((real.display().to_string(), objloc_mesh::load_mesh(&real)?));
    }
    eprintln!("../shared/data not present: using the built-in chair_a");
    Ok((
        "builtin chair_a".into(),
        objloc_mesh::furniture::builtin("chair_a").ok_or("no chair_a")?,
    ))
}

fn preview(frame: &Frame, path: &Path) -> Result<(), Box<dyn Error>> {
    let valid: Vec<f32> = frame
        .depth
        .data
        .iter()
        .copied()
        .filter(|&z| z > 0.0)
        .collect();
    let (lo, hi) = valid
        .iter()
        .fold((f32::MAX, 0.0f32), |(a, b), &z| (a.min(z), b.max(z)));
    let gray: Vec<u8> = frame
        .depth
        .data
        .iter()
        .map(|&z| {
            if z > 0.0 {
                (255.0 - 200.0 * (z - lo) / (hi - lo).max(1e-6)) as u8
            } else {
                0
            }
        })
        .collect();
    let mut bytes = Vec::new();
    let mut enc = png::Encoder::new(&mut bytes, frame.depth.width, frame.depth.height);
    enc.set_color(png::ColorType::Grayscale);
    enc.set_depth(png::BitDepth::Eight);
    enc.write_header()?.write_image_data(&gray)?;
    std::fs::write(path, bytes)?;
    Ok(())
}

fn main() -> Result<(), Box<dyn Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let out = PathBuf::from(
        args.iter()
            .find(|a| !a.starts_with("--"))
            .map_or(".", String::as_str),
    );
    std::fs::create_dir_all(&out)?;
    let camera = DepthCamera::default();
    let (scene, pose, what) = if args.iter().any(|a| a == "--room") {
        (
            builtin_room(),
            room_viewpoint(),
            "built-in furnished room".to_string(),
        )
    } else {
        let (source, mesh) = chair()?;
        let mut scene = Scene::new();
        // The chair 2 m ahead of the robot, turned by 2.5 rad about its vertical axis.
        scene.add(SceneObject::on_floor(
            1,
            "chair",
            Arc::new(mesh),
            Se2::new(2.0, 0.0, 2.5),
            0.0,
        ));
        (scene, Se2::IDENTITY, source)
    };
    let t = std::time::Instant::now();
    let frame = render_frame(&scene, &camera, pose, &NoiseModel::default(), 1);
    let ms = t.elapsed().as_secs_f64() * 1e3;
    let (depth, labels) = (out.join("depth.png"), out.join("labels.png"));
    frame.write_pngs(&depth, Some(&labels))?;
    preview(&frame, &out.join("preview.png"))?;
    println!(
        "{what}: {} valid pixels, instances {:?}, rendered in {ms:.2} ms",
        frame.depth.valid_count(),
        frame.labels.instances()
    );
    println!(
        "wrote {}, {} and preview.png",
        depth.display(),
        labels.display()
    );
    Ok(())
}
