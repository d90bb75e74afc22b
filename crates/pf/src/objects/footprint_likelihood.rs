//! Eq. 4 for objects of any size: the partial view's floor points against the object's
//! footprint.
//!
//! Eq. 4 of GLSOR-3D compares one point, `s ⊕ T̃_n`, with one point, the object's centre
//! `o_k`, under `N(·; 0, σ_T² I)`. That holds for a chair; a sofa or a bed is seen as a
//! partial view whose centroid lies up to a metre from the centre, on whichever side faces the
//! robot, and a view cut off by the image border or by other furniture lies wherever its part
//! happens to be. No single offset says where (see `crate::observation_offset`, which moves
//! the expected point by the mean offset per view angle, and
//! `crate::landmark_index::LandmarkIndex::set_extent_variances`, which widens σ_T by the
//! object's size): the view's own points do.
//!
//! **The model.** A partial view `n` gives, besides `T̃_n`, a few of its points projected on the
//! floor, `g_{n,1} … g_{n,M}` (robot frame, spread over the view:
//! `objloc_perception::partial_view::PartialView::ground_points`). Object `k` of class `c` has
//! a footprint: the rectangle `b_c ± h_c` in its own frame, the `xy` bounding box of its mesh
//! (`objloc_recognition::surface_offsets`). Every point of a view of `k` lies on `k`'s
//! visible surface — a side or a top — so its floor projection lies inside the footprint. For
//! a particle `s`, each point in the footprint's frame is
//!
//! `u_j = R(θ_k)ᵀ (s ⊕ g_j − o_k) − b_c`,   `d_{j,a} = max(|u_{j,a}| − h_{c,a}, 0)`, `a ∈ {x, y}`,
//!
//! `d_j` its distance outside the rectangle, and the position term of Eq. 4 becomes
//!
//! `log p(G_n | s, o_k) = (1/M) Σ_j log[(1 − ε) e^{−|d_j|²/2σ_T²} + ε e^{−g²/2}] − log A_c`,
//!
//! `A_c = (2h_{c,x} + √(2π) σ_T)(2h_{c,y} + √(2π) σ_T)`.
//!
//! - A point-sized object (`h_c = 0`, `b_c = 0`) seen as one point, `T̃_n`, with `ε = 0`, gives
//!   `−|s ⊕ T̃_n − o_k|²/2σ_T² − log 2πσ_T²`: **Eq. 4 as printed**.
//! - `1/A_c` is the peak density of a point spread uniformly over the footprint and blurred by
//!   σ_T (exact per axis for `h = 0`, and for `h ≫ σ_T` the uniform density `1/(4 h_x h_y)`): the
//!   larger the object, the less its view says where the robot is, by what its own mesh says.
//!   Inside the footprint a view may lie anywhere; outside it, each point is penalized as Eq. 4
//!   penalizes `T̃`.
//! - The mean over the points makes the view count as one observation, as in Eq. 5, however
//!   many points it has; a view wider than the footprint cannot fit it at any pose.
//! - `ε` (the point outlier share) keeps a few points of a neighbour, of the floor or of
//!   flying pixels from vetoing the true pose; `e^{−g²/2}` is Eq. 4's own gate.
//! - The gate: the candidate is ignored when `s ⊕ T̃_n` lies more than `g σ_T` outside the
//!   footprint, as Eq. 4 ignores objects farther than `g σ_T`.
//!
//! Observations without points (an external detector's, a dataset's without them) keep Eq. 4.
//!
//! **Views of the walls.** Segmentation leaves pieces of the building among the views — a
//! door jamb, a wall's end, a wall too short to be fitted as a plane — that no map object
//! explains: under Eq. 5 one such view makes the true pose impossible, or with a clutter term
//! costs it what clutter costs, while a wrong pose where a chair happens to stand there
//! gains. Where the map has walls (an occupancy grid), each view may instead be explained by
//! them, as one more column of Eq. 5's assignment (the clutter column):
//!
//! `p(G_n | s, walls) = ρ_w · exp((1/M) Σ_j log[(1 − ε) e^{−w_j²/2σ_T²} + ε e^{−g²/2}])`,
//!
//! `w_j` the distance from `s ⊕ g_j` to the nearest occupied cell and `ρ_w` a density per m²
//! ([`crate::object_update::ObjectUpdateConfig::structure_density`]): a view on a wall lies
//! within σ_T across it and anywhere along its visible length `L`, `ρ_w ≈ 1/(√(2π) σ_T L)`,
//! 1.3 m⁻² for `L` = 2 m. The walls are part of the map, seen like its objects with the
//! detection probability `P_D`; with a clutter term of density `ρ_c` the column is
//! `(1 − P_D) ρ_c + P_D ρ_w · fit`.

use crate::scan_distance_field::DistanceField;

use crate::landmark_index::Landmark;
use std::f64::consts::TAU;

/// The footprint of a class's objects: the rectangle `center ± half_extents` in the object's
/// frame (metres), the `xy` bounding box of its mesh.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// `b_c`: the rectangle's centre in the object frame.
    pub center: [f64; 2],
    /// `h_c`: its half side lengths along the object's `x` and `y` axes.
    pub half_extents: [f64; 2],
}

impl Footprint {
    /// True when every number is finite and the half extents are not negative.
    #[must_use]
    pub fn is_valid(&self) -> bool {
        self.center.iter().all(|v| v.is_finite())
            && self.half_extents.iter().all(|h| h.is_finite() && *h >= 0.0)
    }

    /// How far from the object's origin the rectangle reaches (its farthest corner).
    #[must_use]
    pub fn reach(&self) -> f64 {
        self.center[0].hypot(self.center[1]) + self.half_extents[0].hypot(self.half_extents[1])
    }

    /// `log A_c` for σ (see the module documentation).
    #[must_use]
    pub fn log_area(&self, sigma: f64) -> f64 {
        let blur = TAU.sqrt() * sigma;
        ((2.0 * self.half_extents[0] + blur) * (2.0 * self.half_extents[1] + blur)).ln()
    }

    /// `|d|²`: the squared distance of `p` (map frame) outside the rectangle of the object
    /// at `o` with heading `(cos θ_k, sin θ_k)`; 0 inside.
    #[inline]
    #[must_use]
    pub fn distance2_outside(&self, p: [f64; 2], o: &Landmark, heading: (f64, f64)) -> f64 {
        let (c, s) = heading;
        let (dx, dy) = (p[0] - o.x, p[1] - o.y);
        let u = [
            c * dx + s * dy - self.center[0],
            -s * dx + c * dy - self.center[1],
        ];
        let ox = (u[0].abs() - self.half_extents[0]).max(0.0);
        let oy = (u[1].abs() - self.half_extents[1]).max(0.0);
        ox * ox + oy * oy
    }
}

/// One view's floor points and `T̃`, both already in the map frame for one particle.
#[derive(Debug, Clone, Copy)]
pub struct ViewInMap<'a> {
    /// `s ⊕ T̃_n`.
    pub position: [f64; 2],
    /// `s ⊕ g_{n,j}`.
    pub points: &'a [[f64; 2]],
}

/// The settings of the footprint term.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootprintTerm {
    /// σ_T (metres).
    pub sigma: f64,
    /// The gate `g` in σ_T.
    pub gate_sigmas: f64,
    /// `ε`, the share of a view's points that may lie off its object, in `[0, 1)`.
    pub outlier: f64,
}

impl FootprintTerm {
    /// `log p(G_n | s, o_k)` of the module documentation, or `None` when `s ⊕ T̃_n` lies
    /// outside the gate.
    #[must_use]
    pub fn log_likelihood(
        &self,
        view: ViewInMap<'_>,
        object: &Landmark,
        heading: (f64, f64),
        footprint: &Footprint,
    ) -> Option<f64> {
        let inv2s2 = 0.5 / (self.sigma * self.sigma);
        let gate_d2 = (self.gate_sigmas * self.sigma).powi(2);
        if !(footprint.distance2_outside(view.position, object, heading) <= gate_d2) {
            return None;
        }
        let log_area = footprint.log_area(self.sigma);
        if view.points.is_empty() {
            // No points: the centroid alone, as one point.
            let d2 = footprint.distance2_outside(view.position, object, heading);
            return Some(-d2 * inv2s2 - log_area);
        }
        let floor = -0.5 * self.gate_sigmas * self.gate_sigmas;
        let keep = (1.0 - self.outlier).ln();
        let stray = self.outlier.ln() + floor;
        // A point inside the footprint: log[(1 − ε) + ε e^{−g²/2}], the same for all.
        let inside = log_add(keep, stray);
        let sum: f64 = view
            .points
            .iter()
            .map(|&p| {
                let d2 = footprint.distance2_outside(p, object, heading);
                if d2 == 0.0 {
                    inside
                } else {
                    log_add(keep - d2 * inv2s2, stray)
                }
            })
            .sum();
        Some(sum / view.points.len() as f64 - log_area)
    }
}

impl FootprintTerm {
    /// `(1/M) Σ_j log[(1 − ε) e^{−w_j²/2σ_T²} + ε e^{−g²/2}]` of the module documentation: how
    /// well the view's points (map frame) lie on the walls of `walls`; at most 0.
    #[must_use]
    pub fn log_wall_fit(&self, points: &[[f64; 2]], walls: &DistanceField) -> f64 {
        if points.is_empty() {
            return f64::NEG_INFINITY;
        }
        let inv2s2 = 0.5 / (self.sigma * self.sigma);
        let keep = (1.0 - self.outlier).ln();
        let stray = self.outlier.ln() - 0.5 * self.gate_sigmas * self.gate_sigmas;
        let sum: f64 = points
            .iter()
            .map(|p| {
                let w = walls.distance_at(p[0], p[1]);
                log_add(keep - w * w * inv2s2, stray)
            })
            .sum();
        sum / points.len() as f64
    }
}

/// `log(e^a + e^b)`.
#[inline]
fn log_add(a: f64, b: f64) -> f64 {
    let m = a.max(b);
    if m == f64::NEG_INFINITY {
        return m;
    }
    m + ((a - m).exp() + (b - m).exp()).ln()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::landmark_likelihood::log_position_likelihood;

    fn object(x: f64, y: f64, theta: f64) -> (Landmark, (f64, f64)) {
        (
            Landmark {
                x,
                y,
                theta,
                class: 0,
                radius: 0.0,
            },
            (theta.cos(), theta.sin()),
        )
    }

    const TERM: FootprintTerm = FootprintTerm {
        sigma: 0.15,
        gate_sigmas: 6.0,
        outlier: 0.0,
    };

    #[test]
    fn a_point_footprint_seen_as_its_centroid_is_eq_4_as_printed() {
        let (o, h) = object(1.0, 2.0, 0.7);
        let point = Footprint {
            center: [0.0, 0.0],
            half_extents: [0.0, 0.0],
        };
        for p in [[1.0, 2.0], [1.1, 1.95], [1.3, 2.4]] {
            let got = TERM
                .log_likelihood(
                    ViewInMap {
                        position: p,
                        points: &[p],
                    },
                    &o,
                    h,
                    &point,
                )
                .unwrap();
            let d2 = (p[0] - 1.0f64).powi(2) + (p[1] - 2.0f64).powi(2);
            let eq4 = log_position_likelihood(d2, 0.15);
            assert!((got - eq4).abs() < 1e-12, "{got} vs {eq4}");
        }
    }

    #[test]
    fn points_anywhere_inside_the_footprint_score_alike_and_a_larger_footprint_scores_less() {
        let (o, h) = object(0.0, 0.0, std::f64::consts::FRAC_PI_2);
        // 2 m along the object's x (the map's y), 1 m along its y (the map's −x).
        let sofa = Footprint {
            center: [0.0, 0.0],
            half_extents: [1.0, 0.5],
        };
        let front = [[-0.45, -0.8], [-0.45, 0.0], [-0.45, 0.8]];
        let back = [[0.45, -0.8], [0.45, 0.0], [0.45, 0.8]];
        let score = |pts: &[[f64; 2]], f: &Footprint| {
            TERM.log_likelihood(
                ViewInMap {
                    position: pts[1],
                    points: pts,
                },
                &o,
                h,
                f,
            )
        };
        let a = score(&front, &sofa).unwrap();
        assert_eq!(a, score(&back, &sofa).unwrap());
        assert!((a + sofa.log_area(0.15)).abs() < 1e-12);
        let bigger = Footprint {
            half_extents: [2.0, 1.0],
            ..sofa
        };
        assert!(score(&front, &bigger).unwrap() < a);
        // Shifted 0.25 m off the footprint along map x: penalized by 0.25²/2σ², not vetoed.
        let off: Vec<[f64; 2]> = front.iter().map(|p| [p[0] - 0.3, p[1]]).collect();
        let b = score(&off, &sofa).unwrap();
        assert!((a - b - 0.0625 / 0.045).abs() < 1e-9, "{b} vs {a}");
        // Beyond the gate: no term.
        let far: Vec<[f64; 2]> = front.iter().map(|p| [p[0] - 2.0, p[1]]).collect();
        assert_eq!(score(&far, &sofa), None);
    }

    #[test]
    fn a_view_wider_than_the_footprint_fits_nowhere_and_outliers_are_bounded() {
        let (o, h) = object(0.0, 0.0, 0.0);
        let chair = Footprint {
            center: [0.0, 0.0],
            half_extents: [0.25, 0.25],
        };
        let wide: Vec<[f64; 2]> = (0..9).map(|i| [0.0, -1.0 + 0.25 * f64::from(i)]).collect();
        let narrow: Vec<[f64; 2]> = (0..9).map(|i| [0.0, -0.2 + 0.05 * f64::from(i)]).collect();
        fn view(points: &[[f64; 2]]) -> ViewInMap<'_> {
            ViewInMap {
                position: [0.0, 0.0],
                points,
            }
        }
        let a = TERM.log_likelihood(view(&narrow), &o, h, &chair).unwrap();
        let b = TERM.log_likelihood(view(&wide), &o, h, &chair).unwrap();
        // Mean of |d|²/2σ² over the points: 2 (0.75² + 0.5² + 0.25²) / 9 / 0.045.
        assert!((a - b - 1.75 / 9.0 / 0.045).abs() < 1e-9, "{b} vs {a}");
        // One stray point of nine with ε = 0.2 costs at most its share of the floor.
        let robust = FootprintTerm {
            outlier: 0.2,
            ..TERM
        };
        let mut stray = narrow.clone();
        stray[0] = [5.0, 5.0];
        let c = robust.log_likelihood(view(&stray), &o, h, &chair).unwrap();
        let d = robust.log_likelihood(view(&narrow), &o, h, &chair).unwrap();
        let worst = ((0.2f64).ln() - 18.0 - (0.8f64 + 0.2 * (-18.0f64).exp()).ln()) / 9.0;
        assert!(c < d && c >= d + worst - 1e-12, "{c} {d} {worst}");
    }
}
