//! Streams a frames dataset — depth PNGs, the camera, odometry — into the [`Localizer`] one
//! input at a time, as a robot's driver would, and prints the pose and the hypotheses after
//! every frame.
//!
//! ```sh
//! objloc simulate --depth-camera --frames --seed 1 --out ds
//! objloc model build --out models
//! cargo run --release -p objloc-localizer --example online -- ds models
//! ```

use objloc_core::dataset::Dataset;
use objloc_localizer::{Localizer, LocalizerConfig, MapBundle};
use objloc_mesh::png16::read_depth_png;
use objloc_perception::frame_perception::frame_camera;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().ok_or("usage: online DATASET_DIR [MODELS]")?);
    let (ds, frames) = Dataset::load_with_frames(&dir)?;
    let frames =
        frames.ok_or("not a frames dataset: run `objloc simulate --depth-camera --frames`")?;
    let camera = frame_camera(&frames.camera);

    // The map: the dataset's object map, and the object models when given.
    let mut map = MapBundle::objects(ds.map.clone());
    if let Some(models) = args.next() {
        map = map.with_models(objloc_recognition::load_library(&PathBuf::from(models))?);
    }
    // The `objloc` preset, with the object sensor the dataset was recorded with.
    let mut cfg = LocalizerConfig::default();
    cfg.filter.health.view.sensor = ds.meta.sensor;
    cfg.filter.update.sigma_position = ds.meta.sensor.sigma_position;
    let mut localizer = Localizer::new(map, cfg, 1)?;
    println!(
        "update {:?}, evidence {:?}",
        localizer.object_update(),
        localizer.evidence()
    );

    for (t, (odometry, files)) in ds.odometry.iter().zip(&frames.files).enumerate() {
        let stamp = ds.frames[t].stamp;
        localizer.odometry(odometry.stamp.min(stamp), odometry.pose)?;
        let depth = read_depth_png(&dir.join(&files.depth))?;
        let e = localizer.depth(stamp, &depth, &camera)?;
        let health = if e.health.failure { "LOST" } else { "ok" };
        print!(
            "{stamp:8.2}  x {:6.2}  y {:6.2}  θ {:7.1}°  objects {}  {health:4}",
            e.pose.x,
            e.pose.y,
            e.pose.theta.to_degrees(),
            e.objects_used
        );
        for h in e.hypotheses.clusters.iter().take(3) {
            print!(
                "  [{:.2}: {:.2}, {:.2}, {:.0}°]",
                h.weight,
                h.mean.x,
                h.mean.y,
                h.mean.theta.to_degrees()
            );
        }
        println!();
    }
    Ok(())
}
