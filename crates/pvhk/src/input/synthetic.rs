//! Analytic objects ray-cast by a pinhole depth camera: exact partial views for tests,
//! benches and examples, independent of any mesh or renderer crate.
//!
//! Object frame: z up, the object standing on z = 0. A view angle `v` places the camera at
//! `(r cos v, r sin v, h)` looking at `(0, 0, target_z)`: `v` is the direction from the object to
//! the sensor in the object's frame, as in Eq. 6 of GLSOR-3D.

use crate::OrganizedCloud;
use crate::vec3::{cross, norm, sub};

/// A solid the ray caster intersects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Primitive {
    /// An axis-aligned box.
    Cuboid {
        /// Lower corner.
        min: [f64; 3],
        /// Upper corner.
        max: [f64; 3],
    },
    /// A vertical cylinder with caps.
    Cylinder {
        /// Axis position (x, y).
        center: [f64; 2],
        /// Radius.
        radius: f64,
        /// Bottom and top heights.
        z: [f64; 2],
    },
}

/// A union of primitives.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticObject {
    /// The solids.
    pub primitives: Vec<Primitive>,
}

impl SyntheticObject {
    /// A box of size `sx × sy × sz` centred on the z axis.
    #[must_use]
    pub fn cuboid(sx: f64, sy: f64, sz: f64) -> Self {
        Self {
            primitives: vec![Primitive::Cuboid {
                min: [-sx / 2.0, -sy / 2.0, 0.0],
                max: [sx / 2.0, sy / 2.0, sz],
            }],
        }
    }

    /// A vertical cylinder (a trash can).
    #[must_use]
    pub fn cylinder(radius: f64, height: f64) -> Self {
        Self {
            primitives: vec![Primitive::Cylinder {
                center: [0.0, 0.0],
                radius,
                z: [0.0, height],
            }],
        }
    }

    /// A chair facing +x: four legs, a seat, a backrest on the −x side.
    #[must_use]
    pub fn chair() -> Self {
        let (s, leg, seat_z) = (0.225, 0.04, 0.43);
        let mut p: Vec<Primitive> = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
            .iter()
            .map(|&(a, b): &(f64, f64)| {
                let (x, y) = (a * (s - leg / 2.0), b * (s - leg / 2.0));
                Primitive::Cuboid {
                    min: [x - leg / 2.0, y - leg / 2.0, 0.0],
                    max: [x + leg / 2.0, y + leg / 2.0, seat_z],
                }
            })
            .collect();
        p.push(Primitive::Cuboid {
            min: [-s, -s, seat_z],
            max: [s, s, seat_z + 0.05],
        });
        p.push(Primitive::Cuboid {
            min: [-s, -s, seat_z + 0.05],
            max: [-s + 0.04, s, 0.93],
        });
        Self { primitives: p }
    }

    /// A table: a 1.2 × 0.8 m top at 0.72–0.76 m on four 5 cm legs.
    #[must_use]
    pub fn table() -> Self {
        let (hx, hy, leg) = (0.6, 0.4, 0.05);
        let mut p: Vec<Primitive> = [(-1.0, -1.0), (-1.0, 1.0), (1.0, -1.0), (1.0, 1.0)]
            .iter()
            .map(|&(a, b): &(f64, f64)| {
                let (x, y) = (a * (hx - leg), b * (hy - leg));
                Primitive::Cuboid {
                    min: [x - leg / 2.0, y - leg / 2.0, 0.0],
                    max: [x + leg / 2.0, y + leg / 2.0, 0.72],
                }
            })
            .collect();
        p.push(Primitive::Cuboid {
            min: [-hx, -hy, 0.72],
            max: [hx, hy, 0.76],
        });
        Self { primitives: p }
    }

    /// Nearest hit `t > 0` of the ray `o + t·d`.
    #[must_use]
    pub fn intersect(&self, o: [f64; 3], d: [f64; 3]) -> Option<f64> {
        self.primitives
            .iter()
            .filter_map(|p| p.intersect(o, d))
            .min_by(f64::total_cmp)
    }
}

impl Primitive {
    fn intersect(&self, o: [f64; 3], d: [f64; 3]) -> Option<f64> {
        match *self {
            Primitive::Cuboid { min, max } => slab(o, d, min, max),
            Primitive::Cylinder { center, radius, z } => cylinder(o, d, center, radius, z),
        }
    }
}

fn slab(o: [f64; 3], d: [f64; 3], min: [f64; 3], max: [f64; 3]) -> Option<f64> {
    let (mut t0, mut t1) = (1e-9_f64, f64::INFINITY);
    for k in 0..3 {
        if d[k].abs() < 1e-15 {
            if o[k] < min[k] || o[k] > max[k] {
                return None;
            }
            continue;
        }
        let (a, b) = ((min[k] - o[k]) / d[k], (max[k] - o[k]) / d[k]);
        t0 = t0.max(a.min(b));
        t1 = t1.min(a.max(b));
    }
    (t0 <= t1).then_some(t0)
}

fn cylinder(o: [f64; 3], d: [f64; 3], c: [f64; 2], r: f64, z: [f64; 2]) -> Option<f64> {
    let (ox, oy) = (o[0] - c[0], o[1] - c[1]);
    let a = d[0] * d[0] + d[1] * d[1];
    let mut best: Option<f64> = None;
    let mut consider = |t: f64, ok: bool| {
        if ok && t > 1e-9 && best.is_none_or(|b| t < b) {
            best = Some(t);
        }
    };
    if a > 1e-15 {
        let b = ox * d[0] + oy * d[1];
        let disc = b * b - a * (ox * ox + oy * oy - r * r);
        if disc >= 0.0 {
            for t in [(-b - disc.sqrt()) / a, (-b + disc.sqrt()) / a] {
                let zt = o[2] + t * d[2];
                consider(t, zt >= z[0] && zt <= z[1]);
            }
        }
    }
    if d[2].abs() > 1e-15 {
        for zc in z {
            let t = (zc - o[2]) / d[2];
            let (x, y) = (ox + t * d[0], oy + t * d[1]);
            consider(t, x * x + y * y <= r * r);
        }
    }
    best
}

/// A pinhole depth camera circling an object.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SyntheticCamera {
    /// Image columns.
    pub width: usize,
    /// Image rows.
    pub height: usize,
    /// Focal length (pixels), both axes.
    pub focal: f64,
    /// Horizontal distance from the object's axis (m).
    pub distance: f64,
    /// Sensor height above the floor (m).
    pub sensor_height: f64,
    /// Height of the point looked at (m).
    pub target_z: f64,
}

impl Default for SyntheticCamera {
    /// A Kinect-like sensor at 320×240 (f = 262.5 px), 2 m away, 1 m high, looking at z = 0.45 m.
    fn default() -> Self {
        Self {
            width: 320,
            height: 240,
            focal: 262.5,
            distance: 2.0,
            sensor_height: 1.0,
            target_z: 0.45,
        }
    }
}

impl SyntheticCamera {
    /// The principal point, the image centre, so that mirrored views are exact mirror images.
    #[must_use]
    pub fn principal_point(&self) -> [f64; 2] {
        [
            (self.width as f64 - 1.0) / 2.0,
            (self.height as f64 - 1.0) / 2.0,
        ]
    }

    /// Ray-casts `object` seen from view angle `v` (radians) into an organized cloud.
    #[must_use]
    pub fn render(&self, object: &SyntheticObject, v: f64) -> OrganizedCloud {
        let eye = [
            self.distance * v.cos(),
            self.distance * v.sin(),
            self.sensor_height,
        ];
        let fwd = unit(sub([0.0, 0.0, self.target_z], eye));
        let right = unit(cross(fwd, [0.0, 0.0, 1.0]));
        let down = cross(fwd, right);
        let [cx, cy] = self.principal_point();
        let mut points = Vec::with_capacity(self.width * self.height);
        for row in 0..self.height {
            for col in 0..self.width {
                let (x, y) = (
                    (col as f64 - cx) / self.focal,
                    (row as f64 - cy) / self.focal,
                );
                let d = [0, 1, 2].map(|k| fwd[k] + x * right[k] + y * down[k]);
                // With d = fwd + x·right + y·down the hit parameter t is the camera-frame depth z.
                points.push(object.intersect(eye, d).map(|t| [x * t, y * t, t]));
            }
        }
        OrganizedCloud {
            width: self.width,
            height: self.height,
            points,
        }
    }
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a).max(1e-300);
    [a[0] / n, a[1] / n, a[2] / n]
}

/// The library scan's benchmark case (issue #4 item 7): five synthetic classes (a chair, a
/// table, two boxes, a rotationally symmetric trash can) each stored over the full circle at
/// 1° — 5 × 360 views, rendered at 160×120 to keep the setup short — and a query view of the
/// chair from 1.8 m at 1.1 rad. Shared by `cargo bench -p objloc-pvhk` and `objloc bench`.
pub fn benchmark_library(
    cfg: &crate::PvhkConfig,
) -> Result<(crate::ModelLibrary, crate::Pvhk), crate::PvhkError> {
    let cam = SyntheticCamera {
        width: 160,
        height: 120,
        focal: 131.25,
        ..SyntheticCamera::default()
    };
    let objects = [
        ("chair", 1, SyntheticObject::chair()),
        ("table", 2, SyntheticObject::table()),
        ("box", 2, SyntheticObject::cuboid(0.8, 0.4, 0.5)),
        ("night_stand", 4, SyntheticObject::cuboid(0.45, 0.45, 0.6)),
        ("trash", 0, SyntheticObject::cylinder(0.15, 0.6)),
    ];
    let models = objects
        .iter()
        .map(|(name, order, obj)| {
            // Stored over the full circle whatever the symmetry, as a worst case of 360 views each.
            let views: Vec<(f64, _)> = (0..360)
                .map(|k| {
                    let v = f64::from(k).to_radians();
                    (v, cam.render(obj, v))
                })
                .collect();
            let mut m =
                crate::build_model(name, 1, &views, cfg, &crate::DistanceConfig::default())?;
            m.symmetry_order = if *order == 0 { 0 } else { 1 };
            Ok(m)
        })
        .collect::<Result<Vec<_>, crate::PvhkError>>()?;
    let query_cam = SyntheticCamera {
        distance: 1.8,
        ..cam
    };
    let query = crate::compute_descriptor(&query_cam.render(&SyntheticObject::chair(), 1.1), cfg)?;
    Ok((crate::ModelLibrary::new(models)?, query))
}
