//! The estimates of a run as an MCAP that Foxglove (and RViz through rosbag2) opens:
//!
//! | topic | type | what |
//! |---|---|---|
//! | `/objloc/pose` | `geometry_msgs/msg/PoseWithCovarianceStamped` | the estimate and its covariance, frame `map` |
//! | `/objloc/particles` | `geometry_msgs/msg/PoseArray` | the particles, at most [`EstimateOptions::max_particles`] of them, every [`EstimateOptions::particles_every`] steps |
//! | `/objloc/hypotheses` | `visualization_msgs/msg/MarkerArray` | one arrow per hypothesis (length and opacity by weight), after a DELETEALL |
//! | `/map` | `nav_msgs/msg/OccupancyGrid` | the grid, once, at the first step |
//! | `/tf` | `tf2_msgs/msg/TFMessage` | `map → odom` at every step: estimate ∘ odometry⁻¹ |

use crate::driver::Step;
use crate::msg::{Header, Pose, Time, write_header, write_pose, write_time};
use crate::schemas;
use crate::wire::{Encoding, WireWriter};
use crate::writer::{McapOut, WriteError};
use objloc_core::Se2;
use objloc_core::occupancy_grid::{Cell, OccupancyGrid};
use objloc_core::tum::quaternion_from_yaw;
use objloc_localizer::LocalizerEstimate;
use std::path::Path;

/// Topics of the estimate MCAP.
pub const POSE_TOPIC: &str = "/objloc/pose";
/// Particles.
pub const PARTICLES_TOPIC: &str = "/objloc/particles";
/// Hypotheses.
pub const HYPOTHESES_TOPIC: &str = "/objloc/hypotheses";
/// The grid.
pub const MAP_TOPIC: &str = "/map";
/// `map → odom`.
pub const TF_TOPIC: &str = "/tf";

/// What the estimate MCAP holds.
#[derive(Debug, Clone, PartialEq)]
pub struct EstimateOptions {
    /// The fixed frame.
    pub map_frame: String,
    /// Particles written per message, at most (evenly strided).
    pub max_particles: usize,
    /// Write the particles every this many steps (≥ 1).
    pub particles_every: usize,
}

impl Default for EstimateOptions {
    fn default() -> Self {
        EstimateOptions {
            map_frame: "map".into(),
            max_particles: 500,
            particles_every: 1,
        }
    }
}

/// Builds the estimate MCAP step by step.
#[derive(Debug)]
pub struct EstimateWriter {
    out: McapOut,
    options: EstimateOptions,
    grid: Option<OccupancyGrid>,
    steps: usize,
}

fn pose_of(p: Se2) -> Pose {
    Pose {
        position: [p.x, p.y, 0.0],
        orientation: quaternion_from_yaw(p.theta),
    }
}

impl EstimateWriter {
    /// A writer of `path`, with the grid to publish on `/map` at the first step.
    pub fn new(
        path: &Path,
        grid: Option<OccupancyGrid>,
        options: EstimateOptions,
    ) -> Result<Self, WriteError> {
        let mut out = McapOut::new(path)?;
        out.add_topic(
            POSE_TOPIC,
            "geometry_msgs/msg/PoseWithCovarianceStamped",
            &schemas::pose_with_covariance_stamped(),
        )?;
        out.add_topic(
            PARTICLES_TOPIC,
            "geometry_msgs/msg/PoseArray",
            &schemas::pose_array(),
        )?;
        out.add_topic(
            HYPOTHESES_TOPIC,
            "visualization_msgs/msg/MarkerArray",
            &schemas::marker_array(),
        )?;
        out.add_topic(
            MAP_TOPIC,
            "nav_msgs/msg/OccupancyGrid",
            &schemas::occupancy_grid(),
        )?;
        out.add_topic(TF_TOPIC, "tf2_msgs/msg/TFMessage", &schemas::tf_message())?;
        Ok(EstimateWriter {
            out,
            options,
            grid,
            steps: 0,
        })
    }

    fn header(&self, stamp: Time) -> Header {
        Header {
            stamp,
            frame_id: self.options.map_frame.clone(),
        }
    }

    /// Writes one step: pose, hypotheses, `map → odom`, every few steps the particles, and
    /// at the first step the map.
    pub fn step(
        &mut self,
        step: &Step<'_>,
        particles: &objloc_pf::Particles,
    ) -> Result<(), WriteError> {
        let stamp = step.stamp;
        let header = self.header(stamp);
        if let Some(grid) = self.grid.take() {
            let data = occupancy_grid(&header, &grid);
            self.out.write(MAP_TOPIC, stamp, &data)?;
        }
        let e = step.estimate;
        self.out
            .write(POSE_TOPIC, stamp, &pose_with_covariance(&header, e))?;
        self.out
            .write(HYPOTHESES_TOPIC, stamp, &markers(&header, e))?;
        if let Some((odom_frame, odom)) = step.odometry {
            let map_from_odom = e.pose * odom.inverse();
            let mut w = WireWriter::new(Encoding::Cdr);
            w.count(1);
            write_header(&mut w, &header);
            w.string(if odom_frame.is_empty() {
                "odom"
            } else {
                odom_frame
            });
            w.f64s(&[map_from_odom.x, map_from_odom.y, 0.0]);
            w.f64s(&quaternion_from_yaw(map_from_odom.theta));
            self.out.write(TF_TOPIC, stamp, &w.finish())?;
        }
        if self
            .steps
            .is_multiple_of(self.options.particles_every.max(1))
        {
            let n = particles.x.len();
            let stride = n.div_ceil(self.options.max_particles.max(1)).max(1);
            let mut w = WireWriter::new(Encoding::Cdr);
            write_header(&mut w, &header);
            w.count(n.div_ceil(stride));
            for i in (0..n).step_by(stride) {
                write_pose(
                    &mut w,
                    &pose_of(Se2::new(particles.x[i], particles.y[i], particles.theta[i])),
                );
            }
            self.out.write(PARTICLES_TOPIC, stamp, &w.finish())?;
        }
        self.steps += 1;
        Ok(())
    }

    /// Finishes and writes the file (atomically).
    pub fn finish(self) -> Result<(), WriteError> {
        self.out.finish()
    }
}

/// The 6×6 pose covariance of ROS (x, y, z, roll, pitch, yaw) from objloc's 3×3 (x, y, θ).
#[must_use]
pub fn covariance_6x6(c: &[f64; 9]) -> [f64; 36] {
    let mut out = [0.0; 36];
    let idx = [0usize, 1, 5];
    for (a, &ra) in idx.iter().enumerate() {
        for (b, &rb) in idx.iter().enumerate() {
            out[ra * 6 + rb] = c[a * 3 + b];
        }
    }
    out
}

fn pose_with_covariance(header: &Header, e: &LocalizerEstimate) -> Vec<u8> {
    let mut w = WireWriter::new(Encoding::Cdr);
    write_header(&mut w, header);
    write_pose(&mut w, &pose_of(e.pose));
    w.f64s(&covariance_6x6(&e.covariance));
    w.finish()
}

fn markers(header: &Header, e: &LocalizerEstimate) -> Vec<u8> {
    let mut w = WireWriter::new(Encoding::Cdr);
    let clusters = &e.hypotheses.clusters;
    w.count(clusters.len() + 1);
    // A DELETEALL first, so hypotheses of earlier steps disappear.
    marker(
        &mut w,
        header,
        0,
        3,
        3,
        &Pose::default(),
        [0.0; 3],
        [0.0; 4],
    );
    for (k, h) in clusters.iter().enumerate() {
        let weight = h.weight.clamp(0.0, 1.0) as f32;
        let length = 0.3 + 0.7 * h.weight.clamp(0.0, 1.0);
        let color = if k == 0 {
            [0.1, 0.8, 0.2, 0.4 + 0.6 * weight]
        } else {
            [0.9, 0.5, 0.1, 0.3 + 0.7 * weight]
        };
        marker(
            &mut w,
            header,
            k as i32 + 1,
            0,
            0,
            &pose_of(h.mean),
            [length, 0.08, 0.08],
            color,
        );
    }
    w.finish()
}

#[allow(clippy::too_many_arguments)]
fn marker(
    w: &mut WireWriter,
    header: &Header,
    id: i32,
    kind: i32,
    action: i32,
    pose: &Pose,
    scale: [f64; 3],
    color: [f32; 4],
) {
    write_header(w, header);
    w.string("objloc/hypotheses");
    w.i32(id);
    w.i32(kind);
    w.i32(action);
    write_pose(w, pose);
    w.f64s(&scale);
    for c in color {
        w.f32(c);
    }
    write_time(w, Time::default()); // lifetime: forever
    w.bool(false); // frame_locked
    w.count(0); // points
    w.count(0); // colors
    w.string(""); // text
    w.string(""); // mesh_resource
    w.bool(false); // mesh_use_embedded_materials
}

/// `nav_msgs/OccupancyGrid` of `grid`: free 0, occupied 100, unknown −1.
#[must_use]
pub fn occupancy_grid(header: &Header, grid: &OccupancyGrid) -> Vec<u8> {
    let mut w = WireWriter::new(Encoding::Cdr);
    write_header(&mut w, header);
    write_time(&mut w, header.stamp);
    w.f32(grid.resolution as f32);
    w.u32(grid.width as u32);
    w.u32(grid.height as u32);
    write_pose(
        &mut w,
        &pose_of(Se2::new(grid.origin[0], grid.origin[1], grid.origin[2])),
    );
    let cells: Vec<u8> = grid
        .cells
        .iter()
        .map(|c| match c {
            Cell::Free => 0u8,
            Cell::Occupied => 100,
            Cell::Unknown => 0xff,
        })
        .collect();
    w.bytes(&cells);
    w.finish()
}
