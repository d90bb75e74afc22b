//! Visual features in simulation: the stand-in for the paper's PCA-SIFT features (Sec. 3.1.2,
//! Eq. 2) on everyday objects.
//!
//! Every landmark object carries feature points sampled on its mesh surface (area-weighted,
//! no downward faces), each with a unit descriptor of [`DESCRIPTOR_DIM`] = 36 dimensions (the
//! length of a PCA-SIFT vector). A descriptor depends smoothly on the viewing direction,
//! `d(v) = normalize(d₀ + κ·(t₁·d₁ + t₂·d₂))`, where t₁, t₂ are the components of the unit
//! direction from the feature to the camera along the surface's tangent axes: seen head-on a
//! feature shows d₀, seen obliquely it drifts, so matching fails across large viewpoint
//! changes as SIFT does.
//!
//! Feature points are placed per *model* (the same surface points on two instances of one
//! model) and a fraction `shared_fraction` of the descriptors is seeded by the model, the rest
//! by the instance: two chairs of one make look partly alike, which makes recognition hard.

use nalgebra::{Point3, Vector3};
use objloc_core::rng::{label, stream};
use objloc_render::{Scene, SceneObject};
use rand::RngExt;
use rand_distr::StandardNormal;

/// Length of a descriptor (PCA-SIFT: 36).
pub const DESCRIPTOR_DIM: usize = 36;

/// Sub-streams of [`label::EXPERIMENT`].
const PLACEMENT_STREAM: u64 = 201;
const DESCRIPTOR_STREAM: u64 = 202;
const CLUTTER_STREAM: u64 = 203;

/// How features are laid on objects.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct FeatureConfig {
    /// Feature points per square metre of upward or sideways surface.
    pub density_per_m2: f64,
    /// Fewest features per object.
    pub min_features: usize,
    /// Most features per object.
    pub max_features: usize,
    /// Fraction of descriptors shared by all instances of one model.
    pub shared_fraction: f64,
    /// κ: how fast a descriptor drifts with the viewing direction.
    pub view_distortion: f64,
}

impl Default for FeatureConfig {
    fn default() -> Self {
        FeatureConfig {
            density_per_m2: 60.0,
            min_features: 40,
            max_features: 160,
            shared_fraction: 0.3,
            view_distortion: 0.6,
        }
    }
}

/// One feature point in the world.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldFeature {
    /// Position (world, metres).
    pub point: [f64; 3],
    /// Outward surface normal (world, unit).
    pub normal: [f64; 3],
    /// d₀, d₁, d₂ of the view-dependent descriptor.
    pub basis: [Vec<f32>; 3],
}

/// A landmark object and its features.
#[derive(Debug, Clone, PartialEq)]
pub struct FeatureObject {
    /// The scene instance (0 for background clutter).
    pub instance: u16,
    /// The object class.
    pub class: String,
    /// The features.
    pub features: Vec<WorldFeature>,
}

/// A random unit vector of [`DESCRIPTOR_DIM`] dimensions.
fn random_unit(rng: &mut objloc_core::rng::Rng) -> Vec<f32> {
    let mut v: Vec<f32> = (0..DESCRIPTOR_DIM)
        .map(|_| rng.sample::<f32, _>(StandardNormal))
        .collect();
    normalize(&mut v);
    v
}

/// Scales `v` to unit length (leaves a zero vector alone).
pub fn normalize(v: &mut [f32]) {
    let n = v.iter().map(|x| x * x).sum::<f32>().sqrt();
    if n > 0.0 {
        v.iter_mut().for_each(|x| *x /= n);
    }
}

impl WorldFeature {
    /// The descriptor seen from a camera at `eye` (world): d(v) of the module docs.
    #[must_use]
    pub fn descriptor_from(&self, eye: [f64; 3], kappa: f64) -> Vec<f32> {
        let n = Vector3::from(self.normal);
        let v = (Point3::from(eye) - Point3::from(self.point)).normalize();
        let (t1, t2) = tangents(&n);
        let (a, b) = ((kappa * v.dot(&t1)) as f32, (kappa * v.dot(&t2)) as f32);
        let [d0, d1, d2] = &self.basis;
        let mut d: Vec<f32> = (0..DESCRIPTOR_DIM)
            .map(|i| d0[i] + a * d1[i] + b * d2[i])
            .collect();
        normalize(&mut d);
        d
    }
}

/// A fixed orthonormal tangent pair of a unit normal.
fn tangents(n: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let helper = if n.z.abs() < 0.9 {
        Vector3::z()
    } else {
        Vector3::x()
    };
    let t1 = n.cross(&helper).normalize();
    (t1, n.cross(&t1))
}

/// A deterministic 64-bit key of an object's model: class, mesh size and vertex sums.
fn model_key(o: &SceneObject) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut eat = |x: u64| h = (h ^ x).wrapping_mul(0x0100_0000_01b3);
    o.class.bytes().for_each(|b| eat(u64::from(b)));
    eat(o.mesh.triangles.len() as u64);
    let s: f64 = o
        .mesh
        .vertices
        .iter()
        .map(|v| v[0] + 2.0 * v[1] + 3.0 * v[2])
        .sum();
    eat(s.to_bits());
    h
}

/// Area-weighted surface points (model frame) with normals, no downward-facing triangles.
fn sample_surface(o: &SceneObject, cfg: &FeatureConfig, key: u64) -> Vec<([f64; 3], [f64; 3])> {
    let mesh = &o.mesh;
    let normals: Vec<Vector3<f64>> = (0..mesh.len()).map(|t| mesh.area_normal(t)).collect();
    let areas: Vec<f64> = normals
        .iter()
        .map(|n| {
            if n.norm() > 0.0 && n.z / n.norm() > -0.5 {
                n.norm() / 2.0
            } else {
                0.0
            }
        })
        .collect();
    let total: f64 = areas.iter().sum();
    if total <= 0.0 {
        return Vec::new();
    }
    let count =
        ((cfg.density_per_m2 * total).round() as usize).clamp(cfg.min_features, cfg.max_features);
    let mut cumulative = Vec::with_capacity(areas.len());
    let mut c = 0.0;
    areas.iter().for_each(|a| {
        c += a;
        cumulative.push(c);
    });
    let mut rng = stream(key, &[label::EXPERIMENT, PLACEMENT_STREAM]);
    (0..count)
        .map(|_| {
            let r = rng.random::<f64>() * total;
            let t = cumulative.partition_point(|&x| x < r).min(areas.len() - 1);
            let [a, b, cc] = mesh.corners(t);
            let (mut u, mut v): (f64, f64) = (rng.random(), rng.random());
            if u + v > 1.0 {
                (u, v) = (1.0 - u, 1.0 - v);
            }
            let p = [0, 1, 2].map(|i| a[i] + u * (b[i] - a[i]) + v * (cc[i] - a[i]));
            (p, normals[t].normalize().into())
        })
        .collect()
}

/// The features of the scene objects `instances` (all objects when empty), placed in the
/// world. Descriptor bases come from `(seed, model or instance, feature)`.
#[must_use]
pub fn sample_feature_objects(
    scene: &Scene,
    instances: &[u16],
    cfg: &FeatureConfig,
    seed: u64,
) -> Vec<FeatureObject> {
    scene
        .objects
        .iter()
        .filter(|o| instances.is_empty() || instances.contains(&o.instance))
        .map(|o| {
            let key = model_key(o);
            let features = sample_surface(o, cfg, key)
                .into_iter()
                .enumerate()
                .map(|(j, (p, n))| {
                    let mut share = stream(key, &[label::EXPERIMENT, DESCRIPTOR_STREAM, j as u64]);
                    let shared = share.random::<f64>() < cfg.shared_fraction;
                    let owner = if shared { key } else { u64::from(o.instance) };
                    let mut rng = stream(
                        seed ^ owner,
                        &[label::EXPERIMENT, DESCRIPTOR_STREAM, j as u64],
                    );
                    let world = o.pose * Point3::from(p);
                    let normal = o.pose.rotation * Vector3::from(n);
                    WorldFeature {
                        point: world.coords.into(),
                        normal: normal.into(),
                        basis: [
                            random_unit(&mut rng),
                            random_unit(&mut rng),
                            random_unit(&mut rng),
                        ],
                    }
                })
                .collect();
            FeatureObject {
                instance: o.instance,
                class: o.class.clone(),
                features,
            }
        })
        .collect()
}

/// Background texture on the walls (posters, sockets, door frames): `count` features with
/// random descriptors that belong to no landmark, between 0.5 m and 1.8 m high.
#[must_use]
pub fn wall_clutter(scene: &Scene, count: usize, seed: u64) -> FeatureObject {
    let segments: Vec<[[f64; 2]; 2]> = scene
        .walls
        .iter()
        .flat_map(|w| {
            w.polyline
                .windows(2)
                .map(|s| [s[0], s[1]])
                .collect::<Vec<_>>()
        })
        .collect();
    let lengths: Vec<f64> = segments
        .iter()
        .map(|[a, b]| (b[0] - a[0]).hypot(b[1] - a[1]))
        .collect();
    let total: f64 = lengths.iter().sum();
    let mut rng = stream(seed, &[label::EXPERIMENT, CLUTTER_STREAM]);
    let mut features = Vec::with_capacity(count);
    for _ in 0..count {
        if total <= 0.0 {
            break;
        }
        let mut r = rng.random::<f64>() * total;
        let k = lengths.iter().position(|l| {
            r -= l;
            r <= 0.0
        });
        let [a, b] = segments[k.unwrap_or(segments.len() - 1)];
        let s: f64 = rng.random();
        let len = lengths[k.unwrap_or(0)].max(1e-9);
        // Walls are seen from both sides: the clutter faces a random side.
        let side = if rng.random::<bool>() { 1.0 } else { -1.0 };
        let normal = [-(b[1] - a[1]) / len * side, (b[0] - a[0]) / len * side, 0.0];
        let point = [
            a[0] + s * (b[0] - a[0]) + 0.01 * normal[0],
            a[1] + s * (b[1] - a[1]) + 0.01 * normal[1],
            0.5 + 1.3 * rng.random::<f64>(),
        ];
        let basis = [
            random_unit(&mut rng),
            random_unit(&mut rng),
            random_unit(&mut rng),
        ];
        features.push(WorldFeature {
            point,
            normal,
            basis,
        });
    }
    FeatureObject {
        instance: 0,
        class: "clutter".into(),
        features,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use objloc_core::Se2;
    use std::sync::Arc;

    fn two_chairs() -> Scene {
        let mut scene = Scene::room(6.0, 4.0, 2.5);
        let chair = Arc::new(objloc_mesh::furniture::builtin("chair_a").unwrap());
        scene.add(SceneObject::on_floor(
            1,
            "chair",
            Arc::clone(&chair),
            Se2::new(1.0, 0.0, 0.0),
            0.0,
        ));
        scene.add(SceneObject::on_floor(
            2,
            "chair",
            chair,
            Se2::new(-1.0, 0.0, 1.0),
            0.0,
        ));
        scene
    }

    #[test]
    fn instances_of_one_model_share_about_the_configured_fraction() {
        let cfg = FeatureConfig::default();
        let objs = sample_feature_objects(&two_chairs(), &[], &cfg, 7);
        assert_eq!(objs.len(), 2);
        let (a, b) = (&objs[0].features, &objs[1].features);
        assert_eq!(a.len(), b.len());
        let same = a
            .iter()
            .zip(b)
            .filter(|(x, y)| x.basis[0] == y.basis[0])
            .count();
        let frac = same as f64 / a.len() as f64;
        assert!((frac - 0.3).abs() < 0.15, "shared fraction {frac}");
        // Unit descriptors; head-on view gives d₀ exactly.
        let f = &a[0];
        let eye = [
            f.point[0] + f.normal[0],
            f.point[1] + f.normal[1],
            f.point[2] + f.normal[2],
        ];
        let d = f.descriptor_from(eye, cfg.view_distortion);
        let err: f32 = d.iter().zip(&f.basis[0]).map(|(x, y)| (x - y).abs()).sum();
        assert!(err < 1e-4, "{err}");
    }

    #[test]
    fn clutter_lies_on_the_walls() {
        let scene = Scene::room(6.0, 4.0, 2.5);
        let c = wall_clutter(&scene, 50, 3);
        assert_eq!(c.features.len(), 50);
        for f in &c.features {
            let on_x = (f.point[0].abs() - 3.0).abs() < 0.02;
            let on_y = (f.point[1].abs() - 2.0).abs() < 0.02;
            assert!(on_x || on_y, "{:?}", f.point);
        }
    }
}
