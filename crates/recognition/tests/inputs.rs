//! Malformed inputs give typed errors that name the file.

mod common;

use objloc_core::FormatError;
use objloc_core::error::Location;
use objloc_mesh::DepthImage;
use objloc_mesh::LabelImage;
use objloc_mesh::png16::{write_depth_png, write_label_png};
use objloc_recognition::{
    FolderModelConfig, ObjectSource, PixelSelection, RecognitionError, ViewSource,
    build_model_from_folder,
};
use std::path::Path;

fn names(err: &RecognitionError, file: &Path) {
    let s = err.to_string();
    assert!(
        s.contains(&file.display().to_string()),
        "`{s}` does not name {}",
        file.display()
    );
}

fn depth_png(dir: &Path, name: &str) -> std::path::PathBuf {
    let p = dir.join(name);
    let mut d = DepthImage::new(160, 120);
    for v in 40..80 {
        for u in 60..100 {
            d.data[v * 160 + u] = 2.0;
        }
    }
    write_depth_png(&p, &d).unwrap();
    p
}

#[test]
fn a_missing_depth_file_is_an_io_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("nope.png");
    let e = ViewSource::from_path(&p).unwrap().load().unwrap_err();
    assert!(
        matches!(e, RecognitionError::Format(FormatError::Io { .. })),
        "{e:?}"
    );
    names(&e, &p);
    let e = ViewSource::from_path(&dir.path().join("view.xyz")).unwrap_err();
    names(&e, &dir.path().join("view.xyz"));
}

#[test]
fn an_empty_or_missized_mask_is_refused_naming_the_mask() {
    let dir = tempfile::tempdir().unwrap();
    let depth = depth_png(dir.path(), "d.png");
    let mask = dir.path().join("m.png");
    write_label_png(&mask, &LabelImage::new(160, 120)).unwrap();
    let src = |selection| ViewSource::DepthPng {
        depth: depth.clone(),
        intrinsics: None,
        selection,
    };
    let e = src(PixelSelection::Mask { file: mask.clone() })
        .load()
        .unwrap_err();
    assert!(
        matches!(e, RecognitionError::EmptyMask { label: None, .. }),
        "{e:?}"
    );
    names(&e, &mask);
    // A label image without the asked-for id selects nothing either.
    let mut labels = LabelImage::new(160, 120);
    labels.data[50 * 160 + 70] = 3;
    write_label_png(&mask, &labels).unwrap();
    let e = src(PixelSelection::Label {
        file: mask.clone(),
        id: 4,
    })
    .load()
    .unwrap_err();
    assert!(
        matches!(e, RecognitionError::EmptyMask { label: Some(4), .. }),
        "{e:?}"
    );
    let ok = src(PixelSelection::Label {
        file: mask.clone(),
        id: 3,
    })
    .load()
    .unwrap();
    assert_eq!(ok.valid_count(), 1);
    write_label_png(&mask, &LabelImage::new(80, 60)).unwrap();
    let e = src(PixelSelection::Mask { file: mask.clone() })
        .load()
        .unwrap_err();
    assert!(
        matches!(e, RecognitionError::MaskSize { mask: (80, 60), .. }),
        "{e:?}"
    );
    names(&e, &mask);
}

#[test]
fn a_view_without_a_usable_descriptor_names_its_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("tiny.png");
    let mut d = DepthImage::new(160, 120);
    d.data[60 * 160 + 80] = 2.0;
    write_depth_png(&p, &d).unwrap();
    let e = ViewSource::from_path(&p)
        .unwrap()
        .describe(&Default::default(), None)
        .unwrap_err();
    assert!(matches!(e, RecognitionError::Descriptor { .. }), "{e:?}");
    names(&e, &p);
    // A 5:4 image needs its intrinsics.
    let q = dir.path().join("odd.png");
    write_depth_png(&q, &DepthImage::new(100, 80)).unwrap();
    names(&ViewSource::from_path(&q).unwrap().load().unwrap_err(), &q);
}

fn listing_error(dir: &Path, json: &str) -> RecognitionError {
    std::fs::write(dir.join("views.json"), json).unwrap();
    build_model_from_folder(dir, &FolderModelConfig::default()).unwrap_err()
}

#[test]
fn bad_view_listings_are_refused_with_file_and_place() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("views.json");
    // No listing at all.
    let e = build_model_from_folder(dir.path(), &FolderModelConfig::default()).unwrap_err();
    assert!(
        matches!(e, RecognitionError::Format(FormatError::Io { .. })),
        "{e:?}"
    );
    names(&e, &json);
    // Not JSON.
    let e = listing_error(dir.path(), "{ \"version\": 1, \"views\": [ }");
    assert!(
        matches!(
            e,
            RecognitionError::Format(FormatError::Invalid {
                location: Location::Line(1, _),
                ..
            })
        ),
        "{e:?}"
    );
    // Another version.
    let e = listing_error(dir.path(), r#"{ "version": 2, "views": [] }"#);
    assert!(e.to_string().contains("field `version`"), "{e}");
    // Unknown field, too few views, half a label.
    names(
        &listing_error(dir.path(), r#"{ "version": 1, "views": [], "colour": 3 }"#),
        &json,
    );
    let one = r#"{ "version": 1, "views": [ { "file": "a.png", "view_angle_deg": 0 } ] }"#;
    assert!(
        listing_error(dir.path(), one)
            .to_string()
            .contains("at least 2 views")
    );
    let half = r#"{ "version": 1, "views": [ { "file": "a.png", "view_angle_deg": 0, "label": "l.png" },
                                         { "file": "b.png", "view_angle_deg": 9 } ] }"#;
    assert!(
        listing_error(dir.path(), half)
            .to_string()
            .contains("views[0].label")
    );
    // A listed file that does not exist is named.
    let missing = r#"{ "version": 1, "views": [ { "file": "a.png", "view_angle_deg": 0 },
                                            { "file": "b.png", "view_angle_deg": 9 } ] }"#;
    names(
        &listing_error(dir.path(), missing),
        &dir.path().join("a.png"),
    );
}

#[test]
fn bad_csv_rows_are_refused_with_their_line() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("views.csv");
    std::fs::write(&csv, "file,view_angle_deg\na.png,0\nb.png,ten\n").unwrap();
    let e = build_model_from_folder(dir.path(), &FolderModelConfig::default()).unwrap_err();
    assert!(
        e.to_string().starts_with(&format!("{}:3", csv.display())),
        "{e}"
    );
    std::fs::write(&csv, "name,angle\na.png,0\n").unwrap();
    let e = build_model_from_folder(dir.path(), &FolderModelConfig::default()).unwrap_err();
    assert!(
        e.to_string().starts_with(&format!("{}:1", csv.display())),
        "{e}"
    );
}

#[test]
fn unknown_builtins_and_unreadable_meshes_are_typed() {
    let e = ObjectSource::builtin("armchair").unwrap_err();
    assert!(
        matches!(e, RecognitionError::UnknownBuiltin { .. }),
        "{e:?}"
    );
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("broken.ply");
    std::fs::write(&p, "ply\nformat ascii 1.0\nelement vertex 99\n").unwrap();
    names(&ObjectSource::from_mesh_file(&p, None).unwrap_err(), &p);
}

#[test]
fn an_8_bit_mask_selects_the_object() {
    let dir = tempfile::tempdir().unwrap();
    let depth = depth_png(dir.path(), "d.png");
    let mask = dir.path().join("m8.png");
    let mut pixels = vec![0u8; 160 * 120];
    for v in 50..60 {
        for u in 70..90 {
            pixels[v * 160 + u] = 255;
        }
    }
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, 160, 120);
        enc.set_color(png::ColorType::Grayscale);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()
            .unwrap()
            .write_image_data(&pixels)
            .unwrap();
    }
    std::fs::write(&mask, bytes).unwrap();
    let src = ViewSource::DepthPng {
        depth,
        intrinsics: None,
        selection: PixelSelection::Mask { file: mask },
    };
    let cloud = src.load().unwrap();
    assert_eq!(cloud.valid_count(), 200);
    // The depth square is 60..100 × 40..80; the mask keeps 70..90 × 50..60 of it.
    assert!(cloud.at(70, 50).is_some() && cloud.at(69, 50).is_none() && cloud.at(70, 60).is_none());
}
