//! Robot recordings on the command line (objloc-bag): `objloc localize --bag FILE` and
//! `objloc localize --carmen LOG` (one driver for both: the recording becomes stamped
//! messages, fed to the one `Localizer`), and `objloc bag info FILE`.

use super::localize::{Args, configuration, load_models};
use objloc_bag::carmen::carmen_events;
use objloc_bag::driver::{self, DriveOptions, Event, Topics};
use objloc_bag::estimates::{EstimateOptions, EstimateWriter};
use objloc_bag::msg::Message;
use objloc_bag::recording::{self, ReadOptions};
use objloc_core::object_map::ObjectMap;
use objloc_core::occupancy_grid::OccupancyGrid;
use objloc_core::tum::{StampedPose, write_tum};
use objloc_eval::run_steps::{StepRecord, steps_path, write_steps};
use objloc_localizer::{Localizer, MapBundle};
use objloc_scanmatch::carmen::{CarmenOptions, read_carmen};
use std::path::PathBuf;
use std::time::Instant;

/// Flags of `objloc localize` for `--bag` and `--carmen`.
#[derive(clap::Args, Debug, Clone)]
pub struct RecordingArgs {
    /// Bag: the `nav_msgs/Odometry` topic.
    #[arg(long, default_value = "/odom")]
    pub odom_topic: String,
    /// Bag: the `sensor_msgs/LaserScan` topic (`none`: no scan).
    #[arg(long, default_value = "/scan")]
    pub scan_topic: String,
    /// Bag: a `vision_msgs/Detection3DArray` topic, weighed against the object map.
    #[arg(long)]
    pub detections_topic: Option<String>,
    /// Bag: a `sensor_msgs/Image` depth topic (`16UC1` mm or `32FC1` m), perceived as a depth
    /// camera's frames: objects segmented and described (with `--models`), and its planar scan
    /// weighed against `--grid`.
    #[arg(long)]
    pub depth_topic: Option<String>,
    /// Bag: the depth frames' `sensor_msgs/CameraInfo` (with `--depth-topic`).
    #[arg(long, default_value = "/camera/depth/camera_info")]
    pub camera_info_topic: String,
    /// Bag: the dynamic transforms.
    #[arg(long, default_value = "/tf")]
    pub tf_topic: String,
    /// Bag: the static transforms (the laser's extrinsic, `base_link → laser`).
    #[arg(long, default_value = "/tf_static")]
    pub tf_static_topic: String,
    /// The robot's frame (the odometry's `child_frame_id` when omitted).
    #[arg(long)]
    pub base_frame: Option<String>,
    /// Take a laser frame with no transform to the robot's frame at the robot's origin
    /// (otherwise that is an error).
    #[arg(long)]
    pub laser_at_base: bool,
    /// A gap longer than this (seconds) between two messages of one topic is counted in the
    /// summary.
    #[arg(long, default_value_t = 5.0)]
    pub max_gap: f64,
    /// Write the estimates as an MCAP (pose, particles, hypotheses, map, map→odom) that
    /// Foxglove opens.
    #[arg(long)]
    pub out_bag: Option<PathBuf>,
    /// --out-bag: particles written per step, at most.
    #[arg(long, default_value_t = 500)]
    pub max_particles: usize,
    /// --out-bag: write the particles every this many steps.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u64).range(1..))]
    pub particles_every: u64,
    /// CARMEN: write the log's corrected poses (the reference) as TUM, at the same stamps as
    /// --out.
    #[arg(long)]
    pub gt_out: Option<PathBuf>,
}

/// `objloc localize --bag` / `--carmen`.
pub fn localize(a: &Args) -> anyhow::Result<()> {
    let r = &a.recording;
    let Some(grid_path) = &a.grid else {
        anyhow::bail!(
            "--bag and --carmen need --grid map.yaml (a ROS map_server map): the scan is weighed against its walls"
        );
    };
    let grid = OccupancyGrid::load(grid_path)?;
    let topics = Topics {
        odom: r.odom_topic.clone(),
        scan: (r.scan_topic != "none").then(|| r.scan_topic.clone()),
        detections: r.detections_topic.clone(),
        depth: r.depth_topic.clone(),
        camera_info: r.depth_topic.as_ref().map(|_| r.camera_info_topic.clone()),
        tf: r.tf_topic.clone(),
        tf_static: r.tf_static_topic.clone(),
    };
    let read_start = Instant::now();
    let (events, ordering, ground_truth, adjusted) = if let Some(log) = &a.carmen {
        if a.recording.detections_topic.is_some() || a.recording.depth_topic.is_some() {
            anyhow::bail!(
                "--detections-topic and --depth-topic are for --bag; a CARMEN log has scans only"
            );
        }
        let log = read_carmen(log, &CarmenOptions::default())?;
        let rec = carmen_events(&log);
        if rec.scans_without_odometry > 0 {
            super::progress::note(format!(
                "{} scans before the first ODOM line left out",
                rec.scans_without_odometry
            ));
        }
        let (events, ordering) = driver::order(rec.events, r.max_gap);
        (
            events,
            ordering,
            Some(rec.ground_truth),
            rec.stamps_adjusted,
        )
    } else {
        let path = a.bag.as_ref().expect("clap requires one input");
        let rec = recording::read(path, &|t: &str| topics.wants(t), &ReadOptions::default())?;
        let (events, ordering) = driver::bag_events(&rec, &topics, r.max_gap)?;
        (events, ordering, None, 0)
    };
    if r.gt_out.is_some() && ground_truth.is_none() {
        anyhow::bail!("--gt-out is for --carmen (a bag holds no reference poses)");
    }
    let read_s = read_start.elapsed().as_secs_f64();

    let cfg = configuration(a, None)?;
    let objects = match &a.map {
        Some(m) => ObjectMap::load(m)?,
        None => ObjectMap::over_grid(&grid),
    };
    let mut bundle = MapBundle::objects(objects).with_grid(grid.clone());
    if let Some(m) = &a.models {
        bundle.models = Some(load_models(m)?);
    }
    let mut localizer = Localizer::new(bundle, cfg, a.seed)?;
    super::localize::warn_model_gaps(&localizer);
    let mut writer = match &r.out_bag {
        Some(p) => Some(EstimateWriter::new(
            p,
            Some(grid),
            EstimateOptions {
                max_particles: r.max_particles,
                particles_every: usize::try_from(r.particles_every).unwrap_or(usize::MAX),
                ..EstimateOptions::default()
            },
        )?),
        None => None,
    };
    let (first, last) = span(&events);
    let bar = super::progress::bar(
        ((last - first).max(0.0) * 10.0).round() as usize,
        "localizing (bag time, 0.1 s)",
    );
    let mut estimates = Vec::new();
    let options = DriveOptions {
        base_frame: r.base_frame.clone(),
        laser_at_base: r.laser_at_base,
    };
    let run_start = Instant::now();
    // Particle snapshots, planned over the sensor messages (each scan, detection array or depth
    // frame is at most one step); unless the steps were listed, the last step is written after
    // the run when the plan's last is not reached.
    let sensor_messages = events
        .iter()
        .filter(|e| {
            matches!(
                e.message,
                Message::LaserScan(_) | Message::Detections(_) | Message::Image(_)
            )
        })
        .count();
    let snapshots = super::localize::snapshot_plan(a, sensor_messages)?;
    let mut summary = driver::drive(&events, &mut localizer, &options, &topics, |loc, step| {
        bar.set_position(((step.stamp.as_secs_f64() - first) * 10.0).max(0.0) as u64);
        if let Some(w) = writer.as_mut() {
            w.step(step, loc.particles()).map_err(|e| e.to_string())?;
        }
        if let Some(dir) = &a.particles_ply
            && snapshots.contains(&estimates.len())
        {
            super::localize::write_particles(dir, estimates.len(), loc.particles())
                .map_err(|e| super::one_line(&e))?;
        }
        estimates.push(step.estimate.clone());
        Ok(())
    })?;
    if let (Some(dir), Some(last)) = (&a.particles_ply, estimates.len().checked_sub(1))
        && a.snapshot_steps.is_none()
        && !snapshots.contains(&last)
    {
        super::localize::write_particles(dir, last, localizer.particles())?;
    }
    bar.finish_and_clear();
    let run_s = run_start.elapsed().as_secs_f64();
    summary.stamps_adjusted = adjusted;
    for (k, v) in ordering.skipped {
        *summary.skipped.entry(k).or_default() += v;
    }
    summary.gaps = ordering.gaps;

    let trajectory: Vec<StampedPose> = super::localize::trajectory(&estimates);
    write_tum(&a.out, &trajectory)?;
    // The same step file as a dataset's run, which `objloc report --recording` draws.
    let records: Vec<StepRecord> = estimates.iter().map(StepRecord::from).collect();
    write_steps(&steps_path(&a.out), &records)?;
    if let (Some(p), Some(gt)) = (&r.gt_out, &ground_truth) {
        write_tum(p, gt)?;
    }
    if let Some(w) = writer {
        w.finish()?;
    }
    outln!(
        "{} steps ({} scans, {} detection arrays, {} depth frames) from {} odometry messages, {} transform messages; {:.1} s of recording",
        estimates.len(),
        summary.scans,
        summary.detections,
        summary.depth_frames,
        summary.odometry,
        summary.transforms,
        summary.span.map_or(0.0, |(a, b)| b - a)
    );
    outln!(
        "read {:.2} s, localized {:.2} s ({:.2} ms per step)",
        read_s,
        run_s,
        1e3 * run_s / estimates.len().max(1) as f64
    );
    if summary.stamps_adjusted > 0 {
        outln!(
            "{} stamps moved 1 µs past the previous (the log repeats timestamps)",
            summary.stamps_adjusted
        );
    }
    for (why, n) in &summary.skipped {
        outln!("skipped {n}: {why}");
    }
    for (topic, n) in &summary.gaps {
        outln!(
            "{n} gaps over {} s on {topic} (carried on by odometry)",
            r.max_gap
        );
    }
    if let Some(line) = ground_truth
        .as_ref()
        .and_then(|gt| compare(&trajectory, gt))
    {
        outln!("{line}");
    }
    if a.json {
        super::print_json(&estimates)?;
    }
    Ok(())
}

/// Error against the reference poses (same stamps), from the first step whose error is
/// under 0.2 m and 5° on.
fn compare(est: &[StampedPose], gt: &[StampedPose]) -> Option<String> {
    let by_stamp: std::collections::HashMap<u64, &StampedPose> =
        gt.iter().map(|p| (p.stamp.to_bits(), p)).collect();
    let pairs: Vec<(f64, f64)> = est
        .iter()
        .filter_map(|e| {
            let g = by_stamp.get(&e.stamp.to_bits())?;
            Some((
                e.pose.distance(&g.pose),
                e.pose.heading_error(&g.pose).abs(),
            ))
        })
        .collect();
    let converged = pairs
        .iter()
        .position(|&(d, h)| d < 0.2 && h < 5f64.to_radians())?;
    let after = &pairs[converged..];
    let ok = after
        .iter()
        .filter(|&&(d, h)| d < 0.2 && h < 5f64.to_radians())
        .count();
    let mut d: Vec<f64> = after.iter().map(|p| p.0).collect();
    d.sort_by(f64::total_cmp);
    Some(format!(
        "vs. corrected poses: converged at step {converged} of {}; after it {ok}/{} steps under 0.2 m and 5°, median error {:.3} m, max {:.3} m",
        pairs.len(),
        after.len(),
        d[d.len() / 2],
        d[d.len() - 1]
    ))
}

fn span(events: &[Event]) -> (f64, f64) {
    let first = events.first().map_or(0.0, |e| e.stamp().as_secs_f64());
    let last = events.last().map_or(first, |e| e.stamp().as_secs_f64());
    (first, last)
}

/// Robot recordings (ROS 2 MCAP bags, ROS 1 bags): what they hold and what objloc can use.
///
/// Example: `objloc bag info crates/bag/tests/data/tiny.mcap`
#[derive(clap::Args)]
pub struct BagArgs {
    #[command(subcommand)]
    pub command: BagCommand,
}

/// What `objloc bag` does.
#[derive(clap::Subcommand)]
pub enum BagCommand {
    /// List a recording's topics: type, encoding, count, rate, span, and what objloc does
    /// with each. MCAP (ROS 2) and ROS 1 bags, told apart by their magic bytes.
    ///
    /// Example: `objloc bag info crates/bag/tests/data/tiny.bag`
    Info {
        /// The recording.
        file: PathBuf,
        /// Print the same as JSON: `{file, format, messages, span_s, topics: [{name, type,
        /// encoding, count, rate_hz, first_s, last_s, objloc}]}` (`objloc` is `null` for a
        /// topic objloc does not use).
        #[arg(long)]
        json: bool,
    },
}

/// One topic of `objloc bag info --json`.
#[derive(serde::Serialize)]
struct TopicInfo<'a> {
    name: &'a str,
    #[serde(rename = "type")]
    type_name: &'a str,
    encoding: &'a str,
    count: u64,
    rate_hz: f64,
    first_s: f64,
    last_s: f64,
    objloc: Option<String>,
}

/// `objloc bag info --json`.
#[derive(serde::Serialize)]
struct RecordingInfo<'a> {
    file: String,
    format: &'static str,
    messages: u64,
    span_s: f64,
    topics: Vec<TopicInfo<'a>>,
}

/// Runs `objloc bag`.
pub fn run_bag(a: &BagArgs) -> anyhow::Result<()> {
    match &a.command {
        BagCommand::Info { file, json } => info(file, *json),
    }
}

/// What objloc does with a topic, `None` when nothing.
fn use_of(t: &recording::Topic) -> Option<String> {
    match (t.message_type(), t.wire()) {
        (Some(ty), Some(_)) => Some(ty.use_in_objloc().to_string()),
        (Some(_), None) => Some(format!("not decoded (encoding `{}`)", t.encoding)),
        (None, _) => None,
    }
}

fn info(file: &std::path::Path, json: bool) -> anyhow::Result<()> {
    let rec = recording::read(file, &|_: &str| false, &ReadOptions::default())?;
    let total: u64 = rec.topics.iter().map(|t| t.count).sum();
    let first = rec
        .topics
        .iter()
        .filter(|t| t.count > 0)
        .map(|t| t.first_ns)
        .min();
    let last = rec.topics.iter().map(|t| t.last_ns).max();
    let span_s = match (first, last) {
        (Some(a), Some(b)) => b.saturating_sub(a) as f64 * 1e-9,
        _ => 0.0,
    };
    if json {
        return super::print_json(&RecordingInfo {
            file: file.display().to_string(),
            format: rec.format.name(),
            messages: total,
            span_s,
            topics: rec
                .topics
                .iter()
                .map(|t| TopicInfo {
                    name: &t.name,
                    type_name: &t.type_name,
                    encoding: &t.encoding,
                    count: t.count,
                    rate_hz: t.rate_hz(),
                    first_s: t.first_ns as f64 * 1e-9,
                    last_s: t.last_ns as f64 * 1e-9,
                    objloc: use_of(t),
                })
                .collect(),
        });
    }
    outln!("{}: {}", file.display(), rec.format.name());
    outln!(
        "{} topics, {} messages, {:.3} s",
        rec.topics.len(),
        total,
        span_s
    );
    let w = rec
        .topics
        .iter()
        .map(|t| t.name.len())
        .max()
        .unwrap_or(5)
        .max(5);
    let tw = rec
        .topics
        .iter()
        .map(|t| t.type_name.len())
        .max()
        .unwrap_or(4)
        .max(4);
    outln!(
        "{:<w$}  {:<tw$}  {:<8}  {:>8}  {:>8}  objloc",
        "topic",
        "type",
        "encoding",
        "count",
        "rate Hz"
    );
    for t in &rec.topics {
        let usable = use_of(t).unwrap_or_else(|| "not used".into());
        outln!(
            "{:<w$}  {:<tw$}  {:<8}  {:>8}  {:>8.2}  {}",
            t.name,
            t.type_name,
            t.encoding,
            t.count,
            t.rate_hz(),
            usable
        );
    }
    Ok(())
}
