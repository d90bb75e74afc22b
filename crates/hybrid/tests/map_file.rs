//! Hybrid-map JSON files round-trip, and malformed files give typed errors naming the field.

use objloc_core::{FormatError, Se2};
use objloc_hybrid::topological_map::{HybridMap, MAP_FORMAT_VERSION, MapArc};
use objloc_hybrid::{ModelFeature, Node, NodeObject};
use objloc_scanmatch::DepthMap360;
use std::path::Path;

fn tiny() -> HybridMap {
    let ranges: Vec<Option<f64>> = (0..360)
        .map(|h| (h % 7 != 0).then_some(2.0 + (h as f64).to_radians().sin()))
        .collect();
    let node = |k: u32| Node {
        id: k,
        name: format!("room {k}"),
        world_pose: Se2::new(k as f64, 0.5, 0.25),
        aligned_pose: Se2::new(k as f64 + 0.01, 0.5, 0.25),
        depth_map: DepthMap360::from_ranges(&ranges),
        objects: vec![NodeObject {
            id: 7,
            class: "sofa".into(),
            features: vec![
                ModelFeature {
                    descriptor: vec![0.1; 4],
                    point: [1.0, 2.0, 0.5],
                },
                ModelFeature {
                    descriptor: vec![-0.2; 4],
                    point: [1.1, 2.0, 0.6],
                },
            ],
        }],
    };
    HybridMap {
        version: MAP_FORMAT_VERSION,
        descriptor_dim: 4,
        node_radius_m: 3.5,
        nodes: vec![node(0), node(1)],
        arcs: vec![MapArc {
            from: 0,
            to: 1,
            distance_m: 1.0,
            transform: Se2::new(1.0, 0.0, 0.0),
        }],
    }
}

#[test]
fn a_map_survives_save_and_load() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("map.json");
    let map = tiny();
    map.save(&path).unwrap();
    let back = HybridMap::load(&path).unwrap();
    assert_eq!(back, map);
    assert_eq!(back.nodes[0].depth_map.get(7), None);
}

fn error_of(edit: impl Fn(&mut serde_json::Value)) -> String {
    let mut v = serde_json::to_value(tiny()).unwrap();
    edit(&mut v);
    let text = serde_json::to_string(&v).unwrap();
    match HybridMap::from_json(&text, Path::new("bad.json")) {
        Err(e @ FormatError::Invalid { .. }) => e.to_string(),
        other => panic!("expected an Invalid error, got {other:?}"),
    }
}

#[test]
fn malformed_maps_are_rejected_with_the_field_named() {
    let e = error_of(|v| v["version"] = 2.into());
    assert!(
        e.contains("bad.json") && e.contains("version") && e.contains("expected 1"),
        "{e}"
    );
    let e = error_of(|v| {
        v.as_object_mut().unwrap().remove("version");
    });
    assert!(e.contains("version") && e.contains("missing"), "{e}");
    let e = error_of(|v| {
        v["nodes"][1]["objects"][0]["features"][1]["descriptor"] = serde_json::json!([1.0, 2.0])
    });
    assert!(
        e.contains("nodes[1].objects[0].features[1].descriptor")
            && e.contains("expected 4 values, got 2"),
        "{e}"
    );
    let e = error_of(|v| v["arcs"][0]["to"] = 5.into());
    assert!(e.contains("arcs[0]") && e.contains("below 2"), "{e}");
    let e = error_of(|v| v["arcs"][0]["to"] = 0.into());
    assert!(e.contains("arcs[0]"), "{e}");
    let e = error_of(|v| v["nodes"][0]["depth_map"] = serde_json::json!([1.0, 2.0]));
    assert!(e.contains("360"), "{e}");
    let e = error_of(|v| v["nodes"][0]["depth_map"][3] = (-1.0).into());
    assert!(e.contains("bin 3"), "{e}");
    let e = error_of(|v| v["descriptor_dim"] = 0.into());
    assert!(e.contains("descriptor_dim"), "{e}");
    // Broken JSON gets a line and column.
    let err =
        HybridMap::from_json("{\"version\": 1,\n \"nodes\": [", Path::new("cut.json")).unwrap_err();
    assert!(err.to_string().starts_with("cut.json:2:"), "{err}");
    // A missing file is an I/O error, not a panic.
    assert!(matches!(
        HybridMap::load(Path::new("/nonexistent/map.json")),
        Err(FormatError::Io { .. })
    ));
}
