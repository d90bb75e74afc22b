//! Object recognition (Sec. 4.1 of the hybrid-map paper): the features perceived by the robot
//! are matched to the object feature models of a node, then checked for geometric
//! consistency per object by spectral matching ([`crate::spectral`]).
//!
//! Matching: for every observed feature, the nearest and second-nearest model features of the
//! node (Euclidean distance between descriptors, over all the node's objects); kept when the
//! nearest is closer than `max_distance` and than `ratio` times the second (Lowe's ratio
//! test), so a descriptor shared by two objects of the node is ambiguous and dropped. An
//! object is recognized when at least `min_matches` of its candidate matches survive spectral
//! matching; its position is the mean of the matched points (Sec. 4.1: "averaging the 3D
//! coordinates of each object's PCA features"), in the robot frame and in the node frame.

use crate::node::{Node, mean_point};
use crate::observation::Observation;
use crate::spectral::{Candidate, SpectralConfig, spectral_match};
use crate::stereo::StereoConfig;
use serde::{Deserialize, Serialize};

/// Parameters of recognition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RecognitionConfig {
    /// Lowe's ratio: nearest / second-nearest distance below this.
    pub ratio: f64,
    /// Largest descriptor distance of a match (unit descriptors: 0…2).
    pub max_distance: f64,
    /// Fewest consistent matches for an object to count as recognized.
    pub min_matches: usize,
    /// Spectral matching.
    pub spectral: SpectralConfig,
}

impl Default for RecognitionConfig {
    fn default() -> Self {
        RecognitionConfig {
            ratio: 0.8,
            max_distance: 0.9,
            min_matches: 5,
            spectral: SpectralConfig::default(),
        }
    }
}

/// A feature match: observed feature ↔ model feature of one object.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FeatureMatch {
    /// Index into the observation's features.
    pub observed: usize,
    /// Index into the object model's features.
    pub model: usize,
    /// ^R p (robot frame).
    pub p: [f64; 3],
    /// ^N v (node frame).
    pub v: [f64; 3],
    /// Combined stereo σ of the two points (metres).
    pub sigma_m: f64,
}

/// An object of a node recognized by the robot ("identical object", Sec. 4.1).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RecognizedObject {
    /// The object id.
    pub id: u32,
    /// Its consistent matches.
    pub matches: Vec<FeatureMatch>,
    /// Mean of the matched observed points (robot frame).
    pub observed_location: [f64; 3],
    /// Mean of the matched model points (node frame).
    pub model_location: [f64; 3],
}

fn squared_distance(a: &[f32], b: &[f32]) -> f32 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Stereo σ of a point measured at `range` metres from the camera.
fn sigma_at(stereo: &StereoConfig, range: f64) -> f64 {
    stereo.depth_sigma(range).hypot(stereo.lateral_sigma(range))
}

/// The objects of `node` the robot recognizes in `obs`.
#[must_use]
pub fn recognize_in_node(
    node: &Node,
    obs: &Observation,
    cfg: &RecognitionConfig,
    stereo: &StereoConfig,
) -> Vec<RecognizedObject> {
    // (object index, feature index) of every model feature, and their descriptors.
    let index: Vec<(usize, usize)> = node
        .objects
        .iter()
        .enumerate()
        .flat_map(|(o, m)| (0..m.features.len()).map(move |j| (o, j)))
        .collect();
    if index.len() < 2 {
        return Vec::new();
    }
    let (ratio2, max2) = (
        (cfg.ratio * cfg.ratio) as f32,
        (cfg.max_distance * cfg.max_distance) as f32,
    );
    let mut per_object: Vec<Vec<Candidate>> = vec![Vec::new(); node.objects.len()];
    for (i, f) in obs.features.iter().enumerate() {
        let (mut best, mut second) = ((f32::INFINITY, 0usize), f32::INFINITY);
        for (k, &(o, j)) in index.iter().enumerate() {
            let d = squared_distance(&f.descriptor, &node.objects[o].features[j].descriptor);
            if d < best.0 {
                second = best.0;
                best = (d, k);
            } else if d < second {
                second = d;
            }
        }
        if best.0 > max2 || best.0 > ratio2 * second {
            continue;
        }
        let (o, j) = index[best.1];
        let v = node.objects[o].features[j].point;
        let model_range = (v[0] * v[0] + v[1] * v[1] + (v[2] - stereo.height_m).powi(2)).sqrt();
        per_object[o].push(Candidate {
            observed: i,
            model: j,
            p: f.point,
            v,
            sigma_m: sigma_at(stereo, f.range_m).hypot(sigma_at(stereo, model_range)),
        });
    }
    per_object
        .iter()
        .enumerate()
        .filter(|(_, c)| c.len() >= cfg.min_matches)
        .filter_map(|(o, cands)| {
            let kept = spectral_match(cands, &cfg.spectral);
            (kept.len() >= cfg.min_matches).then(|| {
                let matches: Vec<FeatureMatch> = kept
                    .iter()
                    .map(|&a| {
                        let c = cands[a];
                        FeatureMatch {
                            observed: c.observed,
                            model: c.model,
                            p: c.p,
                            v: c.v,
                            sigma_m: c.sigma_m,
                        }
                    })
                    .collect();
                RecognizedObject {
                    id: node.objects[o].id,
                    observed_location: mean_point(matches.iter().map(|m| m.p)),
                    model_location: mean_point(matches.iter().map(|m| m.v)),
                    matches,
                }
            })
        })
        .collect()
}
