//! A built-in library of parametric furniture: metres, z up, origin at the bottom centre of
//! the bounding box, front facing +x.
//!
//! The set mirrors the GLSOR-3D experiments (two chairs, a sofa, a trash can, a robot) plus a
//! table and a square trash can, and includes the symmetries that make recognition hard: a
//! 4-fold square bin, a 2-fold table and a rotationally symmetric round bin, whose view angle
//! (Eq. 6 of GLSOR-3D) is only defined modulo `2π / order`. Every model is a union of closed,
//! outward-oriented solids.

mod models;
pub mod primitives;

use crate::trimesh::TriMesh;
use serde::Serialize;

/// What the library says about one built-in model.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct BuiltinInfo {
    /// The name [`builtin`] takes.
    pub name: &'static str,
    /// The object class (several models can share one).
    pub class: &'static str,
    /// Rotational symmetry order about z: 1 = none, k = looks the same every 2π/k,
    /// 0 = continuous (any rotation).
    pub symmetry_order: u32,
    /// One line describing the model.
    pub description: &'static str,
}

/// Every built-in model.
pub const CATALOG: &[BuiltinInfo] = &[
    BuiltinInfo {
        name: "chair_a",
        class: "chair",
        symmetry_order: 1,
        description: "four-legged chair with seat and backrest, 0.44 × 0.47 × 0.91 m",
    },
    BuiltinInfo {
        name: "chair_b",
        class: "chair",
        symmetry_order: 1,
        description: "swivel office chair: five-star base on casters, armrests, 0.62 × 0.62 × 1.00 m",
    },
    BuiltinInfo {
        name: "sofa",
        class: "sofa",
        symmetry_order: 1,
        description: "three-seat sofa with arms and back, 0.88 × 1.90 × 0.85 m",
    },
    BuiltinInfo {
        name: "trash_square",
        class: "trash",
        symmetry_order: 4,
        description: "square open-top trash can, 0.28 × 0.28 × 0.34 m",
    },
    BuiltinInfo {
        name: "trash_round",
        class: "trash",
        symmetry_order: 0,
        description: "round open-top trash can, Ø 0.30 × 0.35 m",
    },
    BuiltinInfo {
        name: "table",
        class: "table",
        symmetry_order: 2,
        description: "four-legged table, 1.20 × 0.80 × 0.75 m",
    },
    BuiltinInfo {
        name: "robot",
        class: "robot",
        symmetry_order: 1,
        description: "mobile robot: round base, mast, head with a sensor facing +x, Ø 0.50 × 1.18 m",
    },
];

/// The names of the built-in models.
#[must_use]
pub fn builtin_names() -> Vec<&'static str> {
    CATALOG.iter().map(|b| b.name).collect()
}

/// The catalogue entry of a built-in model.
#[must_use]
pub fn builtin_info(name: &str) -> Option<&'static BuiltinInfo> {
    CATALOG.iter().find(|b| b.name == name)
}

/// A built-in model by name, or `None` for an unknown name.
#[must_use]
pub fn builtin(name: &str) -> Option<TriMesh> {
    let mesh = match name {
        "chair_a" => models::chair_a(),
        "chair_b" => models::chair_b(),
        "sofa" => models::sofa(),
        "trash_square" => models::trash_square(),
        "trash_round" => models::trash_round(),
        "table" => models::table(),
        "robot" => models::robot(),
        _ => return None,
    };
    Some(mesh.bottom_centred())
}

#[cfg(test)]
mod tests;
