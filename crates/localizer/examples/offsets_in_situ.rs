//! Do the models' surface offsets predict where perception puts `T̃`? For every segmented view
//! of a frames dataset that its label PNG ties to a map object, the distance of `T̃` from the
//! object's centre and from the centre plus the model's offset for the true view angle, per
//! class, for complete views and for views cut by the image border; and how far the view's
//! floor points lie outside the footprint of the object's mesh (`objloc_pf::footprint_likelihood`):
//! the mean distance outside and the share of points inside.
//!
//! ```sh
//! objloc simulate --depth-camera --frames --seed 1 --out ds && objloc model build --out models
//! cargo run --release -p objloc-localizer --example offsets_in_situ -- ds models
//! ```

use objloc_core::dataset::Dataset;
use objloc_localizer::LocalizerConfig;
use objloc_mesh::png16::{read_depth_png, read_label_png};
use objloc_perception::frame_perception::{frame_camera, in_sensor_range};
use objloc_perception::segmentation::segment_frame;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Views, Σ|T̃ − centre|, Σ|T̃ − centre − offset|, Σ mean distance outside the footprint,
/// Σ share of points inside it.
type Sums = (usize, f64, f64, f64, f64);

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let dir = PathBuf::from(args.next().ok_or("usage: offsets_in_situ DATASET MODELS")?);
    let lib = objloc_recognition::load_library(&PathBuf::from(args.next().ok_or("MODELS")?))?;
    let (ds, frames) = Dataset::load_with_frames(&dir)?;
    let frames = frames.ok_or("not a frames dataset")?;
    let camera = frame_camera(&frames.camera);
    let truth = ds.true_poses().ok_or("no ground truth")?;
    let perception = LocalizerConfig::default().perception;
    // (class, cut) → (views, Σ|T̃ − centre|, Σ|T̃ − centre − offset|, Σ mean outside, Σ inside share)
    let mut stats: BTreeMap<(String, bool), Sums> = BTreeMap::new();
    for (t, files) in frames.files.iter().enumerate() {
        let depth = read_depth_png(&dir.join(&files.depth))?;
        let Some(l) = &files.labels else { continue };
        let labels = read_label_png(&dir.join(l))?;
        let seg = perception.segmentation_for(depth.width, depth.height);
        let pose = truth[t];
        for v in segment_frame(&depth, &camera, &seg)?.views {
            if !in_sensor_range(&ds.meta.sensor, &v) {
                continue;
            }
            let mut votes: BTreeMap<u16, usize> = BTreeMap::new();
            for (k, d) in v.depth.data.iter().enumerate() {
                if *d > 0.0 && labels.data[k] > 0 {
                    *votes.entry(labels.data[k]).or_default() += 1;
                }
            }
            let Some((&id, _)) = votes.iter().max_by_key(|(_, n)| **n) else {
                continue;
            };
            let Some(o) = ds.map.objects.iter().find(|o| o.id == u32::from(id)) else {
                continue;
            };
            let seen = pose.transform_point(v.position);
            let e0 = (seen[0] - o.x).hypot(seen[1] - o.y);
            let view = (pose.y - o.y).atan2(pose.x - o.x) - o.theta;
            let e1 = match lib.surface_offsets(&o.class) {
                Some(so) => {
                    let d = so.offset(view.rem_euclid(std::f64::consts::TAU));
                    let (s, c) = o.theta.sin_cos();
                    let ex = [o.x + c * d[0] - s * d[1], o.y + s * d[0] + c * d[1]];
                    (seen[0] - ex[0]).hypot(seen[1] - ex[1])
                }
                None => e0,
            };
            let (out, inside) = match lib.surface_offsets(&o.class) {
                Some(so) if !v.ground_points.is_empty() => {
                    let f = objloc_pf::footprint_likelihood::Footprint {
                        center: so.footprint_center,
                        half_extents: so.footprint_half_extents,
                    };
                    let l = objloc_pf::landmark_index::Landmark {
                        x: o.x,
                        y: o.y,
                        theta: o.theta,
                        class: 0,
                        radius: 0.0,
                    };
                    let d: Vec<f64> = v
                        .ground_points
                        .iter()
                        .map(|g| {
                            f.distance2_outside(
                                pose.transform_point(*g),
                                &l,
                                (o.theta.cos(), o.theta.sin()),
                            )
                            .sqrt()
                        })
                        .collect();
                    let n = d.len() as f64;
                    (
                        d.iter().sum::<f64>() / n,
                        d.iter().filter(|x| **x == 0.0).count() as f64 / n,
                    )
                }
                _ => (f64::NAN, f64::NAN),
            };
            let e = stats
                .entry((o.class.clone(), v.touches_border))
                .or_default();
            *e = (e.0 + 1, e.1 + e0, e.2 + e1, e.3 + out, e.4 + inside);
        }
    }
    println!(
        "{:<14} {:>5} {:>6} {:>12} {:>12} {:>12} {:>8}",
        "class", "cut", "views", "|T̃−o| m", "|T̃−o−δ| m", "outside m", "inside"
    );
    for ((class, cut), (n, a, b, c, d)) in &stats {
        let n = *n as f64;
        println!(
            "{class:<14} {:>5} {n:>6} {:>12.3} {:>12.3} {:>12.3} {:>8.2}",
            cut,
            a / n,
            b / n,
            c / n,
            d / n
        );
    }
    Ok(())
}
