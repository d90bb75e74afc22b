//! The PVHK descriptor `d ∈ R^L` (Sec. IV-A of GLSOR-3D): temperatures of the heat from a
//! source at the reference point, sampled at L points equally spaced along the outer boundary.

use crate::boundary::{LoopPoint, anchor_below, outer_boundary, sample_along};
use crate::heat::{HeatConfig, HeatSolution, diffuse};
use crate::{
    BoundaryLoop, LaplaceBeltrami, MeshConfig, OrganizedCloud, PartialViewMesh, PvhkError,
};
use serde::{Deserialize, Serialize};

/// A PVHK descriptor: L normalised boundary temperatures, counter-clockwise as seen from the
/// sensor, starting below the reference point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Pvhk {
    /// `d_1 … d_L`.
    pub values: Vec<f64>,
}

/// How boundary temperatures are made scale-free.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalisation {
    /// `d_i = u_i / max_j u_j ∈ [0, 1]` (the default).
    Max,
    /// `d_i = 1 + ln(max(u_i / max_j u_j, floor)) / ln(1 / floor) ∈ [0, 1]`: log-temperature,
    /// needed when t is small and the far boundary is orders of magnitude colder. With
    /// `floor = 1e-3` it classified 1.5–2.5 points better than `Max` on the real furniture
    /// meshes (92.5 / 98.5 / 97.5 % at camera heights 0.8 / 1.0 / 1.3 m).
    LogMax {
        /// The smallest relative temperature resolved.
        floor: f64,
    },
}

/// Every parameter of PVHK, with the defaults of DESIGN.md.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PvhkConfig {
    /// Meshing of the partial view.
    pub mesh: MeshConfig,
    /// Heat diffusion and its stopping rule.
    pub heat: HeatConfig,
    /// L, the number of boundary samples (80 in GLSOR-3D).
    pub boundary_points: usize,
    /// Normalisation of the samples.
    pub normalisation: Normalisation,
    /// Reject views whose mesh reaches within `border_margin_px` of the image border.
    pub reject_border_views: bool,
    /// Width of the border band (pixels).
    pub border_margin_px: usize,
    /// Smallest largest-component size accepted (vertices).
    pub min_vertices: usize,
}

impl Default for PvhkConfig {
    fn default() -> Self {
        Self {
            mesh: MeshConfig::default(),
            heat: HeatConfig::default(),
            boundary_points: 80,
            normalisation: Normalisation::Max,
            reject_border_views: true,
            border_margin_px: 1,
            min_vertices: 10,
        }
    }
}

/// A descriptor with everything computed on the way, for figures and diagnostics.
#[derive(Debug, Clone)]
pub struct PvhkView {
    /// The descriptor.
    pub descriptor: Pvhk,
    /// The partial-view mesh (largest component).
    pub mesh: PartialViewMesh,
    /// The reference vertex (heat source).
    pub reference: usize,
    /// The temperature field at the stopping time.
    pub heat: HeatSolution,
    /// The outer boundary loop.
    pub boundary: BoundaryLoop,
    /// Where the samples start.
    pub anchor: LoopPoint,
}

/// Computes the PVHK descriptor of a partial view.
pub fn compute_descriptor(cloud: &OrganizedCloud, cfg: &PvhkConfig) -> Result<Pvhk, PvhkError> {
    describe(cloud, cfg).map(|v| v.descriptor)
}

/// Computes the descriptor and keeps the intermediate results.
pub fn describe(cloud: &OrganizedCloud, cfg: &PvhkConfig) -> Result<PvhkView, PvhkError> {
    if cfg.boundary_points < 2 {
        return Err(PvhkError::InvalidConfig(format!(
            "boundary_points = {} (need ≥ 2)",
            cfg.boundary_points
        )));
    }
    let mesh = PartialViewMesh::from_cloud(cloud, &cfg.mesh)?;
    if mesh.vertices.len() < cfg.min_vertices.max(3) {
        return Err(PvhkError::TooFewVertices {
            vertices: mesh.vertices.len(),
            min: cfg.min_vertices.max(3),
        });
    }
    if cfg.reject_border_views {
        check_border(&mesh, cloud, cfg.border_margin_px)?;
    }
    let boundary = outer_boundary(&mesh)?;
    let reference = reference_vertex(&mesh);
    let ops = LaplaceBeltrami::assemble(&mesh, cfg.heat.mass)?;
    let heat = diffuse(&ops, mesh.area(), reference, &cfg.heat)?;
    let anchor = anchor_below(&mesh, &boundary, mesh.pixels[reference]);
    let samples = sample_along(&mesh, &boundary, &heat.u, anchor, cfg.boundary_points);
    let descriptor = Pvhk {
        values: normalise(&samples, cfg.normalisation)?,
    };
    Ok(PvhkView {
        descriptor,
        mesh,
        reference,
        heat,
        boundary,
        anchor,
    })
}

/// The reference point: the vertex whose image projection is closest to the centroid of the
/// view's 2D projection (the mean pixel of the mesh vertices; ties go to the lowest index).
#[must_use]
pub fn reference_vertex(mesh: &PartialViewMesh) -> usize {
    let n = mesh.pixels.len().max(1) as f64;
    let c = mesh
        .pixels
        .iter()
        .fold([0.0, 0.0], |a, p| [a[0] + p[0] / n, a[1] + p[1] / n]);
    let d2 = |p: &[f64; 2]| (p[0] - c[0]).powi(2) + (p[1] - c[1]).powi(2);
    (0..mesh.pixels.len())
        .min_by(|&a, &b| d2(&mesh.pixels[a]).total_cmp(&d2(&mesh.pixels[b])))
        .unwrap_or(0)
}

fn check_border(
    mesh: &PartialViewMesh,
    cloud: &OrganizedCloud,
    margin: usize,
) -> Result<(), PvhkError> {
    let m = margin.max(1) as f64;
    // With a stride s the last sampled column can be s − 1 pixels short of the border.
    let far = m + mesh.stride as f64 - 1.0;
    let (w, h) = (cloud.width as f64, cloud.height as f64);
    match mesh
        .pixels
        .iter()
        .find(|p| p[0] < m || p[1] < m || p[0] + far >= w || p[1] + far >= h)
    {
        Some(p) => Err(PvhkError::TouchesBorder {
            u: p[0] as usize,
            v: p[1] as usize,
        }),
        None => Ok(()),
    }
}

fn normalise(samples: &[f64], how: Normalisation) -> Result<Vec<f64>, PvhkError> {
    let max = samples.iter().copied().fold(0.0, f64::max);
    if !(max > 0.0 && max.is_finite()) {
        return Err(PvhkError::NoBoundary);
    }
    Ok(match how {
        Normalisation::Max => samples.iter().map(|u| u / max).collect(),
        Normalisation::LogMax { floor } => {
            if !(floor > 0.0 && floor < 1.0) {
                return Err(PvhkError::InvalidConfig(format!(
                    "log floor {floor} must be in (0, 1)"
                )));
            }
            samples
                .iter()
                .map(|u| 1.0 + (u / max).max(floor).ln() / (1.0 / floor).ln())
                .collect()
        }
    })
}
