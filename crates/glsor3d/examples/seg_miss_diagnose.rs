//! Why `segment --evaluate` misses objects: for every object the segmentation does not find
//! (best IoU ≤ 0.5), the frame is segmented again with the keep tests off (every cluster
//! kept) and the object is classed by what became of its pixels:
//!
//! - `lost`: under half its pixels reach any cluster (floor band, wall removal, flying-pixel
//!   filter — the share each took is printed);
//! - `rejected`: a cluster matches it (IoU > 0.5) but the size, extent or height test dropped
//!   it;
//! - `merged`: one cluster holds most of it together with other surfaces (other objects,
//!   background = walls / floor, people), and how many of that cluster's pixels are off their
//!   true surface (flying pixels: measured depth far from the clean render's);
//! - `split`: no cluster holds half of it.
//!
//! `cargo run -p objloc-glsor3d --example seg_miss_diagnose -- kinect-v1 SEED [HEIGHT TILT]
//! [FRAMES]` (`-` for no sensor preset). Use it on the tuning seeds only.

use objloc_glsor3d::segmentation::{SegmentationConfig, segment_frame};
use objloc_glsor3d::segmentation_score::score_frame;
use objloc_glsor3d::simulate3d::{DepthSimConfig, render_step};
use objloc_perception::flying_pixels::remove_flying_pixels;
use objloc_perception::partial_view::{FrameCamera, robot_points};
use objloc_render::{NoiseModel, SensorPreset};
use objloc_sim::World;
use objloc_sim::scene3d::build_scene;
use std::collections::BTreeMap;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sensor = args.first().map_or("kinect-v1", String::as_str);
    let seed: u64 = args.get(1).map_or(Ok(1), |s| s.parse())?;
    let height: f64 = args.get(2).map_or(Ok(0.8), |s| s.parse())?;
    let tilt: f64 = args.get(3).map_or(Ok(0.0), |s| s.parse())?;
    let frames: usize = args.get(4).map_or(Ok(80), |s| s.parse())?;
    let verbose = std::env::var_os("SEG_VERBOSE").is_some();
    let oracle = std::env::var_os("SEG_ORACLE").is_some();
    let world = World::default_world();
    let mut cfg = DepthSimConfig {
        camera_height: height,
        camera_tilt: tilt,
        ..DepthSimConfig::default()
    };
    if sensor != "-" {
        cfg = cfg.with_sensor(sensor.parse::<SensorPreset>()?);
    }
    // Ablation: the frames rendered without one of the sensor's errors, segmented with the
    // full model's tolerances.
    let mut render_noise = cfg.noise;
    for what in std::env::var("SEG_ABLATE").unwrap_or_default().split(',') {
        match what {
            "shadow" => render_noise.image.baseline_m = 0.0,
            "flying" => render_noise.image.flying_pixel_prob = 0.0,
            "lateral" => {
                render_noise.image.lateral_sigma_px = 0.0;
                render_noise.image.lateral_sigma_angle = 0.0;
            }
            "holes" => render_noise.image.holes_per_mpx = 0.0,
            "dropout" => {
                render_noise.dropout = 0.0;
                render_noise.dropout_quad = 0.0;
            }
            "quant" => render_noise.quantization = objloc_render::Quantization::None,
            "sigma" => {
                render_noise.sigma_base = 0.0;
                render_noise.sigma_quad = 0.0;
                render_noise.sigma_angle = 0.0;
            }
            _ => {}
        }
    }
    let ds = objloc_sim::simulate(&world, seed)?;
    let scene = build_scene(&world, &world.base_dir)?;
    let camera = cfg.camera();
    let seg_cfg = cfg.segmentation_config();
    let relaxed = SegmentationConfig {
        min_points: 1,
        max_extent: f64::INFINITY,
        min_top: f64::NEG_INFINITY,
        ..seg_cfg.clone()
    };
    let clean_noise = NoiseModel::noiseless();
    let poses = ds.true_poses().unwrap_or_default();
    let n = frames.min(poses.len());
    let mut tally: BTreeMap<String, usize> = BTreeMap::new();
    let mut merged_with: BTreeMap<String, usize> = BTreeMap::new();
    let (mut objects, mut found) = (0, 0);
    for k in 0..n {
        let t = k * poses.len() / n.max(1);
        let mut frame = render_step(&scene, &world, &camera, &render_noise, poses[t], t, seed);
        let clean = render_step(&scene, &world, &camera, &clean_noise, poses[t], t, seed);
        if oracle {
            // Oracle: pixels on no true surface within 2 px (flying pixels, not lateral
            // shifts) are dropped before segmenting.
            let (w, h) = (frame.depth.width as usize, frame.depth.height as usize);
            let mut drop = vec![false; w * h];
            for v in 0..h {
                for u in 0..w {
                    let i = v * w + u;
                    let m = f64::from(frame.depth.data[i]);
                    if m <= 0.0 {
                        continue;
                    }
                    let tol = 0.005 + 4.0 * cfg.noise.spread(m);
                    let mut near = false;
                    for dv in -2i64..=2 {
                        for du in -2i64..=2 {
                            let (x, y) = (u as i64 + du, v as i64 + dv);
                            if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                                continue;
                            }
                            let c = f64::from(clean.depth.data[y as usize * w + x as usize]);
                            near |= c > 0.0 && (m - c).abs() <= tol;
                        }
                    }
                    drop[i] = !near;
                }
            }
            for (i, d) in drop.into_iter().enumerate() {
                if d {
                    frame.depth.data[i] = 0.0;
                    frame.labels.data[i] = 0;
                }
            }
        }
        let fc = FrameCamera::from_depth_camera(&camera, frame.depth.width);
        let seg = segment_frame(&frame.depth, &fc, &seg_cfg)?;
        let (score, matches) = score_frame(&seg.segments, &frame.labels, cfg.min_pixels);
        objects += score.objects;
        found += score.found;
        let all = segment_frame(&frame.depth, &fc, &relaxed)?;
        let filtered = if seg_cfg.flying_pixels.applies(&seg_cfg.noise) {
            remove_flying_pixels(
                &frame.depth,
                fc.intrinsics.fx,
                &seg_cfg.noise,
                &seg_cfg.flying_pixels,
                seg_cfg.window,
            )
            .0
        } else {
            frame.depth.clone()
        };
        let mut size: BTreeMap<u16, usize> = BTreeMap::new();
        frame
            .labels
            .data
            .iter()
            .filter(|&&g| g != 0)
            .for_each(|&g| *size.entry(g).or_default() += 1);
        let mut cluster_size: BTreeMap<u16, usize> = BTreeMap::new();
        all.segments
            .data
            .iter()
            .filter(|&&s| s != 0)
            .for_each(|&s| *cluster_size.entry(s).or_default() += 1);
        let off_surface = |i: usize| {
            let (m, c) = (
                f64::from(frame.depth.data[i]),
                f64::from(clean.depth.data[i]),
            );
            c > 0.0 && (m - c).abs() > 0.05 + 5.0 * cfg.noise.spread(c)
        };
        for (&g, &gn) in &size {
            if gn < cfg.min_pixels || matches.iter().any(|m| m.object == g) {
                continue;
            }
            let class = ds
                .map
                .objects
                .iter()
                .find(|o| o.id == u32::from(g))
                .map_or("person", |o| o.class.as_str());
            let pix: Vec<usize> = (0..frame.labels.data.len())
                .filter(|&i| frame.labels.data[i] == g)
                .collect();
            let flown = pix.iter().filter(|&&i| filtered.data[i] == 0.0).count();
            let kept = pix.iter().filter(|&&i| all.segments.data[i] != 0).count();
            let mut per: BTreeMap<u16, usize> = BTreeMap::new();
            pix.iter()
                .map(|&i| all.segments.data[i])
                .filter(|&s| s != 0)
                .for_each(|s| *per.entry(s).or_default() += 1);
            let best = per.iter().max_by_key(|(_, c)| **c).map(|(&s, &c)| (s, c));
            let kind;
            let detail;
            if 2 * kept < gn {
                kind = "lost";
                detail = format!(
                    "flying filter {:.2}, floor/wall {:.2}",
                    flown as f64 / gn as f64,
                    (gn - kept - flown) as f64 / gn as f64
                );
            } else if let Some((s, c)) = best.filter(|&(_, c)| 2 * c >= gn) {
                let cn = cluster_size[&s];
                let iou = c as f64 / (cn + gn - c) as f64;
                if iou > 0.5 {
                    kind = "rejected";
                    let v = all.views.iter().find(|v| v.instance == s);
                    detail = format!(
                        "cluster {cn} px, lateral {:.2} m",
                        v.map_or(f64::NAN, |v| v.lateral_extent)
                    );
                } else {
                    kind = "merged";
                    let mut with: BTreeMap<u16, usize> = BTreeMap::new();
                    let mut off = 0;
                    for i in 0..all.segments.data.len() {
                        if all.segments.data[i] == s {
                            let l = frame.labels.data[i];
                            if l != g {
                                *with.entry(l).or_default() += 1;
                            }
                            off += usize::from(off_surface(i));
                        }
                    }
                    let bg = with.get(&0).copied().unwrap_or(0);
                    let others: usize = with.iter().filter(|(l, _)| **l != 0).map(|e| e.1).sum();
                    let what = if others > bg { "object" } else { "background" };
                    let main = with
                        .iter()
                        .filter(|(l, _)| **l != 0)
                        .max_by_key(|(_, c)| **c)
                        .map_or(0, |(l, _)| *l);
                    let main_class = ds
                        .map
                        .objects
                        .iter()
                        .find(|o| o.id == u32::from(main))
                        .map_or("?", |o| o.class.as_str());
                    *merged_with.entry(what.to_string()).or_default() += 1;
                    let bridge = bridges(
                        &frame,
                        &clean,
                        &fc,
                        &all.segments.data,
                        s,
                        (g, main),
                        &seg_cfg,
                    );
                    detail = format!(
                        "{bridge}\n      cluster {cn} px: object {c}, others {others} ({} labels), background {bg}, off-surface {off}, mostly {main} {main_class}",
                        with.len() - usize::from(bg > 0)
                    );
                }
            } else {
                kind = "split";
                detail = format!("{} parts, largest {:?}", per.len(), best.map(|b| b.1));
            }
            *tally.entry(kind.to_string()).or_default() += 1;
            if verbose {
                println!("frame {k:2} object {g:5} {class:12} {gn:5} px {kind:8} {detail}");
            }
        }
    }
    println!(
        "{sensor} seed {seed} h {height} tilt {tilt}: objects {objects} found {found} missed {} {tally:?} merged with {merged_with:?}",
        objects - found
    );
    Ok(())
}

/// The pairs of pixels of objects `a` and `b` in cluster `s` that region growing joins (as
/// `grow_regions` tests them), and the nearest such pair in the clean render.
fn bridges(
    frame: &objloc_render::Frame,
    clean: &objloc_render::Frame,
    fc: &FrameCamera,
    segments: &[u16],
    s: u16,
    (a, b): (u16, u16),
    cfg: &SegmentationConfig,
) -> String {
    let w = frame.depth.width as usize;
    let h = frame.depth.height as usize;
    let pts = robot_points(&frame.depth, fc);
    let cpts = robot_points(&clean.depth, fc);
    let fx = fc.intrinsics.fx;
    let win = cfg.window as i64;
    let (mut joined, mut off) = (0, 0);
    // The true gap: clean pixels of `a` and `b` within the window, in the clean render.
    let mut true_gaps = Vec::new();
    for i in 0..w * h {
        if clean.labels.data[i] != a {
            continue;
        }
        let (u, v) = ((i % w) as i64, (i / w) as i64);
        let mut best = f64::INFINITY;
        for dv in -win..=win {
            for du in -win..=win {
                let (x, y) = (u + du, v + dv);
                if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                    continue;
                }
                let j = y as usize * w + x as usize;
                if clean.labels.data[j] == b
                    && let (Some(p), Some(q)) = (cpts[i], cpts[j])
                {
                    best = best.min(dist(p, q));
                }
            }
        }
        if best.is_finite() {
            true_gaps.push(best);
        }
    }
    true_gaps.sort_by(f64::total_cmp);
    let pct = |q: f64| {
        true_gaps
            .get(((true_gaps.len() as f64 - 1.0) * q) as usize)
            .copied()
            .unwrap_or(f64::NAN)
    };
    let min_clean = format!(
        "{} boundary px, gap p10 {:.3} p50 {:.3} p90 {:.3}",
        true_gaps.len(),
        pct(0.1),
        pct(0.5),
        pct(0.9)
    );
    let mut zs = Vec::new();
    for i in 0..w * h {
        if segments[i] != s || frame.labels.data[i] != a {
            continue;
        }
        let (u, v) = ((i % w) as i64, (i / w) as i64);
        for dv in -win..=win {
            for du in -win..=win {
                let (x, y) = (u + du, v + dv);
                if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                    continue;
                }
                let j = y as usize * w + x as usize;
                if frame.labels.data[j] != b {
                    continue;
                }
                if segments[j] != s {
                    continue;
                }
                let (Some(p), Some(q)) = (pts[i], pts[j]) else {
                    continue;
                };
                let z = f64::from(frame.depth.data[i].max(frame.depth.data[j]));
                let step = du.abs().max(dv.abs()) as f64;
                let join = cfg.join_threshold(z, step, fx);
                if dist(p, q) <= join {
                    joined += 1;
                    zs.push(z);
                    let fly = |k: usize| {
                        (f64::from(frame.depth.data[k]) - f64::from(clean.depth.data[k])).abs()
                            > 0.005 + 4.0 * cfg.noise.spread(z)
                    };
                    off += usize::from(fly(i) || fly(j));
                    if (fly(i) || fly(j)) && std::env::var_os("SEG_DUMP").is_some() && off <= 6 {
                        println!("pair ({},{})-({x},{y}) k {step}", u, v);
                        for yy in (v - 3).max(0)..(v + 4).min(h as i64) {
                            let mut line = String::new();
                            for xx in (u - 4).max(0)..(u + 5).min(w as i64) {
                                let k = yy as usize * w + xx as usize;
                                let mark = if k == i || k == j { '*' } else { ' ' };
                                line += &format!(
                                    "{mark}{:5.2}/{:5.2}{}{} ",
                                    frame.depth.data[k],
                                    clean.depth.data[k],
                                    frame.labels.data[k] % 10,
                                    if segments[k] == s { 'S' } else { '.' }
                                );
                            }
                            println!("   {line}");
                        }
                    }
                }
            }
        }
    }
    if std::env::var_os("SEG_PATH").is_some() {
        // Shortest chain of joins inside the cluster from an `a` pixel (on its own clean
        // surface) to a `b` pixel (on its own), printed with measured / clean depths.
        let on_own = |k: usize, l: u16| {
            frame.labels.data[k] == l
                && clean.labels.data[k] == l
                && (f64::from(frame.depth.data[k]) - f64::from(clean.depth.data[k])).abs()
                    <= 3.0 * cfg.noise.spread(f64::from(clean.depth.data[k])) + 0.005
        };
        let mut prev = vec![usize::MAX; w * h];
        let mut queue = std::collections::VecDeque::new();
        for k in 0..w * h {
            if segments[k] == s && on_own(k, a) {
                prev[k] = k;
                queue.push_back(k);
            }
        }
        let mut end = None;
        while let Some(i) = queue.pop_front() {
            if on_own(i, b) {
                end = Some(i);
                break;
            }
            let (u, v) = ((i % w) as i64, (i / w) as i64);
            for dv in -win..=win {
                for du in -win..=win {
                    let (x, y) = (u + du, v + dv);
                    if x < 0 || y < 0 || x >= w as i64 || y >= h as i64 {
                        continue;
                    }
                    let j = y as usize * w + x as usize;
                    if segments[j] != s || prev[j] != usize::MAX {
                        continue;
                    }
                    let (Some(p), Some(q)) = (pts[i], pts[j]) else {
                        continue;
                    };
                    let z = f64::from(frame.depth.data[i].max(frame.depth.data[j]));
                    let step = du.abs().max(dv.abs()) as f64;
                    let join = cfg.join_threshold(z, step, fx);
                    if dist(p, q) <= join {
                        prev[j] = i;
                        queue.push_back(j);
                    }
                }
            }
        }
        if let Some(mut k) = end {
            let mut chain = Vec::new();
            while prev[k] != k {
                chain.push(k);
                k = prev[k];
            }
            chain.push(k);
            chain.reverse();
            let txt: Vec<String> = chain
                .iter()
                .map(|&k| {
                    format!(
                        "({},{}) {:.3}/{:.3} L{}",
                        k % w,
                        k / w,
                        frame.depth.data[k],
                        clean.depth.data[k],
                        frame.labels.data[k]
                    )
                })
                .collect();
            println!("      path: {}", txt.join(" -> "));
        }
    }
    zs.sort_by(f64::total_cmp);
    format!(
        "      bridge {a}-{b}: {joined} joined pairs ({off} with a pixel off its surface), depth {:.2}-{:.2} m; in the clean render {min_clean} m",
        zs.first().copied().unwrap_or(f64::NAN),
        zs.last().copied().unwrap_or(f64::NAN),
    )
}

fn dist(p: [f64; 3], q: [f64; 3]) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}
