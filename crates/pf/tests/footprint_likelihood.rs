//! Eq. 4 against an object's footprint (`objloc_pf::footprint_likelihood`): a sofa's partial
//! view, whose centroid lies half the sofa's depth in front of its centre, supports the true
//! pose instead of one displaced onto the centre; a view wider than a chair fits no chair; a
//! view of a wall is explained by the walls instead of vetoing the true pose; without points
//! or footprints the update is Eq. 4, bit for bit.

use objloc_core::Se2;
use objloc_core::object_map::{Bounds, MapObject, ObjectMap};
use objloc_pf::footprint_likelihood::Footprint;
use objloc_pf::landmark_index::LandmarkIndex;
use objloc_pf::landmark_likelihood::Appearance;
use objloc_pf::object_update::{
    ObjectUpdateConfig, Observed, update_weights, update_weights_observed,
};
use objloc_pf::particles::Particles;
use objloc_pf::scan_distance_field::DistanceField;

/// A 2 × 1 m sofa at (5, 5), its long side along x, and a 0.5 m chair at (8, 8).
fn index() -> LandmarkIndex {
    let object = |id, class: &str, x, y| MapObject {
        id,
        class: class.into(),
        x,
        y,
        theta: 0.0,
        radius: None,
    };
    let map = ObjectMap {
        version: 1,
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [10.0, 10.0],
        },
        free_space: None,
        objects: vec![object(1, "sofa", 5.0, 5.0), object(2, "chair", 8.0, 8.0)],
    };
    let mut index = LandmarkIndex::new(&map, ObjectUpdateConfig::default().gate_radius());
    // Classes are sorted: chair, sofa.
    assert!(index.set_footprints(Some(vec![
        Some(Footprint {
            center: [0.0, 0.0],
            half_extents: [0.25, 0.25],
        }),
        Some(Footprint {
            center: [0.0, 0.0],
            half_extents: [1.0, 0.5],
        }),
    ])));
    index
}

/// The robot at (5, 2.5) facing +y sees the sofa's front face (y = 4.5) and its seat: points
/// (map frame) turned into the robot frame.
fn sofa_view() -> (Vec<[f64; 2]>, [f64; 2]) {
    let truth = Se2::new(5.0, 2.5, std::f64::consts::FRAC_PI_2);
    let mut pts = Vec::new();
    for i in 0..6 {
        let x = 4.1 + 0.36 * f64::from(i);
        pts.push([x, 4.5]);
        pts.push([x, 4.8]);
    }
    let to_robot = |p: &[f64; 2]| truth.inverse().transform_point(*p);
    let robot: Vec<[f64; 2]> = pts.iter().map(to_robot).collect();
    let n = robot.len() as f64;
    let centroid = [
        robot.iter().map(|p| p[0]).sum::<f64>() / n,
        robot.iter().map(|p| p[1]).sum::<f64>() / n,
    ];
    (robot, centroid)
}

fn particles(poses: &[Se2]) -> Particles {
    let mut p = Particles::with_len(poses.len());
    for (j, pose) in poses.iter().enumerate() {
        p.set_pose(j, *pose);
    }
    p.reset_weights();
    p
}

fn weigh(
    index: &LandmarkIndex,
    poses: &[Se2],
    view: &(Vec<[f64; 2]>, [f64; 2]),
    walls: Option<&DistanceField>,
) -> Vec<f64> {
    let mut p = particles(poses);
    let ground = vec![view.0.clone()];
    update_weights_observed(
        &mut p,
        index,
        Observed {
            positions: &[view.1],
            covariances: &[],
            ground_points: &ground,
            appearance: &Appearance::None,
            walls,
        },
        &ObjectUpdateConfig::default(),
    );
    p.weight
}

#[test]
fn a_sofa_seen_from_the_front_supports_the_true_pose_not_one_moved_onto_its_centre() {
    let h = std::f64::consts::FRAC_PI_2;
    // The truth; 0.35 m nearer, where Eq. 4 puts the view's centroid on the sofa's centre;
    // 0.35 m farther back; 0.4 m to the side, the view still on the sofa.
    let poses = [
        Se2::new(5.0, 2.5, h),
        Se2::new(5.0, 2.85, h),
        Se2::new(5.0, 2.15, h),
        Se2::new(5.4, 2.5, h),
    ];
    let view = sofa_view();
    let w = weigh(&index(), &poses, &view, None);
    assert!(w[0] >= w[1] * 0.999, "truth vs nearer: {w:?}");
    // The face's points 0.35 m off, the seat's 0.05 m: the mean term falls by
    // ½ (0.35² + 0.05²)/2σ_T².
    let want = (-0.5 * (0.35f64.powi(2) + 0.05f64.powi(2)) / 0.045).exp();
    assert!((w[2] / w[0] - want).abs() < 1e-3, "{w:?} {want}");
    assert!(w[3] < 0.8 * w[0], "to the side moves an end off it: {w:?}");
    // Eq. 4 (no footprints) prefers the pose that puts the centroid on the centre.
    let mut plain = index();
    assert!(plain.set_footprints(None));
    let w = weigh(&plain, &poses, &view, None);
    assert!(w[1] > 5.0 * w[0], "Eq. 4: {w:?}");
}

#[test]
fn a_view_wider_than_a_chair_is_not_the_chair() {
    // A 1.6 m wide view centred on the chair, from (8, 6) facing +y.
    let truth = Se2::new(8.0, 6.0, std::f64::consts::FRAC_PI_2);
    let pts: Vec<[f64; 2]> = (0..9)
        .map(|i| {
            truth
                .inverse()
                .transform_point([7.2 + 0.2 * f64::from(i), 7.8])
        })
        .collect();
    let wide = (pts, truth.inverse().transform_point([8.0, 7.8]));
    let narrow_pts: Vec<[f64; 2]> = (0..9)
        .map(|i| {
            truth
                .inverse()
                .transform_point([7.8 + 0.05 * f64::from(i), 7.8])
        })
        .collect();
    let narrow = (narrow_pts, wide.1);
    let index = index();
    let mut a = particles(&[truth]);
    let mut b = a.clone();
    let cfg = ObjectUpdateConfig::default();
    let evidence = |p: &mut Particles, v: &(Vec<[f64; 2]>, [f64; 2])| {
        let ground = vec![v.0.clone()];
        update_weights_observed(
            p,
            &index,
            Observed {
                positions: &[v.1],
                covariances: &[],
                ground_points: &ground,
                appearance: &Appearance::None,
                walls: None,
            },
            &cfg,
        )
        .log_evidence
    };
    let (la, lb) = (evidence(&mut a, &narrow), evidence(&mut b, &wide));
    // The mean of |d|²/2σ_T² over the wide view's points is 2.2.
    assert!(lb < la - 2.0, "wide {lb} vs narrow {la}");
}

#[test]
fn a_view_of_a_wall_is_explained_by_the_walls() {
    // A wall along y = 9 from x = 0 to 10; the robot at (2, 7) facing +y sees a 1 m piece of it.
    let walls = DistanceField::from_segments(
        &[[[0.0, 9.0], [10.0, 9.0]]],
        [0.0, 0.0],
        [10.0, 10.0],
        0.05,
        1.0,
    )
    .unwrap();
    let h = std::f64::consts::FRAC_PI_2;
    let truth = Se2::new(2.0, 7.0, h);
    let pts: Vec<[f64; 2]> = (0..6)
        .map(|i| {
            truth
                .inverse()
                .transform_point([1.5 + 0.2 * f64::from(i), 9.0])
        })
        .collect();
    let view = (pts, truth.inverse().transform_point([2.0, 9.0]));
    // The truth, and a pose 0.5 m back that puts the view in the open room.
    let poses = [truth, Se2::new(2.0, 6.5, h)];
    let w = weigh(&index(), &poses, &view, Some(&walls));
    assert!(w[0] > 0.99, "{w:?}");
    // Without the walls neither pose has an explanation: the weights are left as they were.
    let w = weigh(&index(), &poses, &view, None);
    assert_eq!(w, vec![0.5, 0.5]);
}

#[test]
fn without_points_the_update_is_eq4_bit_for_bit() {
    let index = index();
    let poses: Vec<Se2> = (0..40)
        .map(|j| {
            let f = f64::from(j) / 40.0;
            Se2::new(4.6 + f, 2.2 + 0.6 * f, 1.4 + 0.3 * f)
        })
        .collect();
    let t = [[2.1, 0.05]];
    let mut a = particles(&poses);
    let mut b = a.clone();
    let cfg = ObjectUpdateConfig::default();
    let mut plain = index.clone();
    assert!(plain.set_footprints(None));
    update_weights(&mut a, &plain, &t, &Appearance::None, &cfg);
    update_weights_observed(
        &mut b,
        &index,
        Observed {
            positions: &t,
            covariances: &[],
            ground_points: &[Vec::new()],
            appearance: &Appearance::None,
            walls: None,
        },
        &cfg,
    );
    assert_eq!(a.weight, b.weight);
}
