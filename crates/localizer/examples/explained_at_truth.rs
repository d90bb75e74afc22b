//! At the true pose, does every view a depth frame gives have a map object to explain it?
//! For each segmented view, the nearest object by Eq. 4's distance (centre) and by the
//! footprint term's distance (the view's `T̃` outside the object's footprint), and how many
//! views no object explains within the gate (6 σ_T): one such view makes the true pose
//! impossible under Eq. 5 without a clutter term.
//!
//! ```sh
//! cargo run --release -p objloc-localizer --example explained_at_truth -- DATASET MODELS
//! ```

use objloc_core::dataset::Dataset;
use objloc_localizer::surface_offsets::library_footprints;
use objloc_localizer::{Localizer, LocalizerConfig, MapBundle};
use objloc_mesh::png16::{read_depth_png, read_label_png};
use objloc_perception::frame_perception::frame_camera;
use objloc_pf::landmark_index::LandmarkIndex;
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(
        args.next()
            .ok_or("usage: explained_at_truth DATASET MODELS")?,
    );
    let lib = objloc_recognition::load_library(&PathBuf::from(args.next().ok_or("MODELS")?))?;
    let (ds, frames) = Dataset::load_with_frames(&dir)?;
    let frames = frames.ok_or("not a frames dataset")?;
    let camera = frame_camera(&frames.camera);
    let truth = ds.true_poses().ok_or("no ground truth")?;
    let footprints = library_footprints(&lib, &ds.map).ok_or("no footprints")?;
    let mut index = LandmarkIndex::new(&ds.map, 1.0);
    index.set_footprints(Some(footprints));
    let loc = Localizer::new(
        MapBundle::objects(ds.map.clone()).with_models(lib),
        LocalizerConfig::default(),
        1,
    )?;
    let gate = 0.9;
    let (mut views, mut lost_centre, mut lost_footprint) = (0, 0, 0);
    for (t, files) in frames.files.iter().enumerate() {
        let depth = read_depth_png(&dir.join(&files.depth))?;
        let obs = loc.perceive(ds.odometry[t].stamp, &depth, &camera)?;
        let labels = match &files.labels {
            Some(l) => Some(read_label_png(&dir.join(l))?),
            None => None,
        };
        // The label most of each segment's pixels carry (0: walls, floor, unmapped).
        let seg = LocalizerConfig::default()
            .perception
            .segmentation_for(depth.width, depth.height);
        let segs = objloc_perception::segmentation::segment_frame(&depth, &camera, &seg)?;
        let ids: Vec<(i64, [f64; 2])> = segs
            .views
            .iter()
            .map(|v| {
                let mut votes = std::collections::BTreeMap::<u16, usize>::new();
                if let Some(l) = &labels {
                    for (k, d) in v.depth.data.iter().enumerate() {
                        if *d > 0.0 {
                            *votes.entry(l.data[k]).or_default() += 1;
                        }
                    }
                }
                let id = votes
                    .iter()
                    .max_by_key(|(_, n)| **n)
                    .map_or(-1, |(i, _)| i64::from(*i));
                (id, v.position)
            })
            .collect();
        let pose = truth[t];
        let mut line = String::new();
        for o in &obs {
            views += 1;
            let p = pose.transform_point(o.position);
            let (mut dc, mut df) = (f64::INFINITY, f64::INFINITY);
            for (k, l) in index.landmarks.iter().enumerate() {
                dc = dc.min((p[0] - l.x).hypot(p[1] - l.y));
                if let Some(f) = index.footprint(k) {
                    df = df.min(f.distance2_outside(p, l, index.heading(k)).sqrt());
                }
            }
            lost_centre += usize::from(dc > gate);
            lost_footprint += usize::from(df > gate);
            let id = ids
                .iter()
                .find(|(_, q)| *q == o.position)
                .map_or(-1, |(i, _)| *i);
            line.push_str(&format!(
                " [{:.2} {:.2} n{} id{}]",
                dc,
                df,
                o.ground_points.len(),
                id
            ));
        }
        println!("step {t:>3}: {line}");
    }
    println!(
        "{views} views; beyond the gate of every object: {lost_centre} by centre, {lost_footprint} by footprint"
    );
    Ok(())
}
