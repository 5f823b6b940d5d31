//! Scene files: the shipped scenarios parse and validate; broken files get
//! errors naming the line and the field.

#![allow(clippy::unwrap_used)]

use nbv_sim::{Geometry, Scene, SimError};
use std::path::PathBuf;

fn scenes_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../scenes")
}

const BASE: &str = r#"
name = "t"
[volume]
min = [-1.0, -1.0, -0.1]
max = [3.0, 3.0, 1.5]
[floor]
kind = "plane"
[start]
x = 0.0
y = 0.0
[poi]
center = [2.0, 2.0, 0.5]
radius = 0.3
"#;

fn with(extra: &str) -> String {
    format!("{BASE}{extra}")
}

#[test]
fn scenario1_parses_with_the_papers_layout() {
    let s = Scene::from_file(scenes_dir().join("scenario1.toml")).unwrap();
    assert_eq!(s.name, "scenario1");
    assert_eq!(s.poi.radius, 0.5);
    assert!(s.object("panel").is_some());
    match &s.object("panel").unwrap().geometry {
        Geometry::Box { size } => assert!((size.z - 0.85).abs() < 1e-12),
        g => panic!("panel is {g:?}"),
    }
    // The POI lies outside the 4 x 3 arena, beyond the north wall.
    assert!(s.poi.center.y > 3.0);
    assert_eq!(s.sensor.intrinsics.width, 640);
    assert_eq!(s.sensor.noise_coeff, 1.425e-3);
}

#[test]
fn scenario2_parses() {
    let s = Scene::from_file(scenes_dir().join("scenario2.toml")).unwrap();
    assert_eq!(s.name, "scenario2");
    assert_eq!(s.poi.radius, 0.4);
    // The POI lies inside the arena.
    assert!(s.poi.center.x > 0.0 && s.poi.center.x < 4.0);
    assert!(s.poi.center.y > 0.0 && s.poi.center.y < 3.0);
}

#[test]
fn base_scene_is_valid_and_sensor_defaults_to_the_xtion() {
    let s = Scene::from_toml_str(BASE).unwrap();
    assert_eq!(s.sensor.intrinsics, nbv_core::CameraIntrinsics::xtion());
    assert_eq!(s.footprint.radius, 0.15);
}

#[test]
fn unknown_field_names_line_and_field() {
    let e = Scene::from_toml_str(&with(
        "[[object]]\nname = \"a\"\nkind = \"box\"\ncenter = [1.0, 1.0, 0.1]\nsize = [0.1, 0.1, 0.1]\ncolour = \"red\"\n",
    ))
    .unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SimError::Parse { .. }), "{msg}");
    assert!(msg.contains("line 19"), "{msg}");
    assert!(msg.contains("colour"), "{msg}");
}

#[test]
fn wrong_type_names_line_and_field() {
    let e = Scene::from_toml_str(&with(
        "[[object]]\nname = \"a\"\nkind = \"box\"\ncenter = [1.0, 1.0, 0.1]\nsize = \"big\"\n",
    ))
    .unwrap_err();
    let msg = e.to_string();
    assert!(matches!(e, SimError::Parse { .. }), "{msg}");
    assert!(msg.contains("line 18"), "{msg}");
    assert!(msg.contains("size"), "{msg}");
}

#[test]
fn unknown_kind_is_a_parse_error_on_its_line() {
    let e = Scene::from_toml_str(&with(
        "[[object]]\nname = \"a\"\nkind = \"torus\"\ncenter = [1.0, 1.0, 0.1]\n",
    ))
    .unwrap_err();
    let msg = e.to_string();
    assert!(msg.contains("line 16") && msg.contains("torus"), "{msg}");
}

#[test]
fn negative_size_names_object_field_and_value() {
    let e = Scene::from_toml_str(&with(
        "[[object]]\nname = \"panel\"\nkind = \"box\"\ncenter = [1.0, 1.0, 0.1]\nsize = [0.0, 0.1, 0.85]\n",
    ))
    .unwrap_err();
    let msg = e.to_string();
    match &e {
        SimError::Invalid {
            line, what, field, ..
        } => {
            assert_eq!(*line, 18, "the line of `size = ...`");
            assert_eq!(what, "object 'panel'");
            assert_eq!(field, "size");
        }
        other => panic!("{other:?}"),
    }
    assert!(
        msg.contains("size must be positive, got [0.0, 0.1, 0.85]"),
        "{msg}"
    );
}

#[test]
fn field_of_another_kind_is_rejected() {
    let e = Scene::from_toml_str(&with(
        "[[object]]\nname = \"s\"\nkind = \"sphere\"\ncenter = [1.0, 1.0, 0.5]\nradius = 0.1\nsize = [1.0, 1.0, 1.0]\n",
    ))
    .unwrap_err();
    assert!(
        matches!(&e, SimError::Invalid { field, .. } if field == "size"),
        "{e}"
    );
    let e = Scene::from_toml_str(&with(
        "[[object]]\nname = \"c\"\nkind = \"cylinder\"\ncenter = [1.0, 1.0, 0.5]\nradius = 0.1\n",
    ))
    .unwrap_err();
    assert!(
        matches!(&e, SimError::Invalid { field, .. } if field == "height"),
        "{e}"
    );
}

#[test]
fn no_floor_is_an_error() {
    let text = BASE.replace("[floor]\nkind = \"plane\"\n", "");
    let e = Scene::from_toml_str(&text).unwrap_err();
    assert!(matches!(e, SimError::NoFloor { .. }), "{e}");
    assert!(e.to_string().contains("floor"));
}

#[test]
fn poi_outside_the_volume_is_an_error() {
    let text = BASE.replace("center = [2.0, 2.0, 0.5]", "center = [2.9, 2.0, 0.5]");
    let e = Scene::from_toml_str(&text).unwrap_err();
    assert!(matches!(e, SimError::PoiOutsideVolume { .. }), "{e}");
}

#[test]
fn start_in_an_obstacle_is_an_error() {
    // A box whose edge is 0.1 m from the start: inside the 0.15 m footprint.
    let e = Scene::from_toml_str(&with(
        "[[object]]\nname = \"crate\"\nkind = \"box\"\ncenter = [0.3, 0.0, 0.2]\nsize = [0.4, 0.4, 0.4]\n",
    ))
    .unwrap_err();
    assert!(
        matches!(&e, SimError::StartInObstacle { object, .. } if object == "crate"),
        "{e}"
    );
    // 0.2 m away is fine.
    Scene::from_toml_str(&with(
        "[[object]]\nname = \"crate\"\nkind = \"box\"\ncenter = [0.4, 0.0, 0.2]\nsize = [0.4, 0.4, 0.4]\n",
    ))
    .unwrap();
    // An overhanging object above the robot's height is no obstacle.
    Scene::from_toml_str(&with(
        "[[object]]\nname = \"shelf\"\nkind = \"box\"\ncenter = [0.0, 0.0, 1.0]\nsize = [0.4, 0.4, 0.1]\n",
    ))
    .unwrap();
}

#[test]
fn zero_or_inverted_sensor_range_is_an_error() {
    for sensor in [
        "[sensor]\nmax_range = 0.0\n",
        "[sensor]\nmin_range = 2.0\nmax_range = 1.0\n",
    ] {
        let e = Scene::from_toml_str(&with(sensor)).unwrap_err();
        assert!(matches!(e, SimError::SensorRange { .. }), "{e}");
    }
}

#[test]
fn nan_values_are_errors() {
    let text = BASE.replace("x = 0.0", "x = nan");
    let e = Scene::from_toml_str(&text).unwrap_err();
    assert!(
        matches!(&e, SimError::NotFinite { field, .. } if field == "x"),
        "{e}"
    );
    let e = Scene::from_toml_str(&with("[[object]]\nname = \"b\"\nkind = \"ball\"\n")).unwrap_err();
    assert!(matches!(e, SimError::Parse { .. }));
}

#[test]
fn duplicate_and_reserved_names_are_errors() {
    let obj =
        "[[object]]\nname = \"a\"\nkind = \"sphere\"\ncenter = [1.0, 1.0, 0.5]\nradius = 0.1\n";
    let e = Scene::from_toml_str(&with(&format!("{obj}{obj}"))).unwrap_err();
    assert!(
        matches!(
            e,
            SimError::DuplicateName {
                line: 19,
                first_line: 14,
                ..
            }
        ),
        "{e}"
    );
    let e = Scene::from_toml_str(&with(&obj.replace("\"a\"", "\"floor\""))).unwrap_err();
    assert!(
        matches!(&e, SimError::Invalid { field, .. } if field == "name"),
        "{e}"
    );
}

#[test]
fn reduced_resolution_keeps_the_field_of_view() {
    let s = Scene::from_toml_str(&with("[sensor]\nwidth = 320\nheight = 240\n")).unwrap();
    let k = nbv_core::CameraIntrinsics::xtion().scaled(320, 240);
    assert_eq!(s.sensor.intrinsics, k);
}

#[test]
fn meshes_load_relative_to_the_scene_file() {
    let dir = std::env::temp_dir().join(format!("nbv-sim-mesh-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("meshes")).unwrap();
    // A unit cube as an OBJ of quads.
    let obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n\
               f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
    std::fs::write(dir.join("meshes/cube.obj"), obj).unwrap();
    let scene = with("[[object]]\nname = \"cube\"\nkind = \"mesh\"\npath = \"meshes/cube.obj\"\ncenter = [1.0, 1.0, 0.0]\nscale = 0.5\n");
    std::fs::write(dir.join("s.toml"), &scene).unwrap();
    let s = Scene::from_file(dir.join("s.toml")).unwrap();
    match &s.object("cube").unwrap().geometry {
        Geometry::Mesh(m) => {
            assert_eq!(m.triangles.len(), 12);
            assert!((m.vertices[6].x - 0.5).abs() < 1e-12);
        }
        g => panic!("{g:?}"),
    }
    let w = nbv_sim::World::new(&s).unwrap();
    // Ray cast straight down onto the cube top (z = 0.5) from above.
    let hit = w
        .cast_ray(
            nalgebra::Point3::new(1.25, 1.25, 2.0),
            -nalgebra::Vector3::z(),
            5.0,
            &[],
        )
        .unwrap();
    assert!((hit.toi - 1.5).abs() < 1e-9);
    // The same cube as a binary PLY gives the same hit.
    let mut ply = b"ply\nformat binary_little_endian 1.0\nelement vertex 8\nproperty float x\nproperty float y\nproperty float z\nelement face 6\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    for v in [
        [0f32, 0., 0.],
        [1., 0., 0.],
        [1., 1., 0.],
        [0., 1., 0.],
        [0., 0., 1.],
        [1., 0., 1.],
        [1., 1., 1.],
        [0., 1., 1.],
    ] {
        for c in v {
            ply.extend_from_slice(&c.to_le_bytes());
        }
    }
    for f in [
        [0i32, 3, 2, 1],
        [4, 5, 6, 7],
        [0, 1, 5, 4],
        [1, 2, 6, 5],
        [2, 3, 7, 6],
        [3, 0, 4, 7],
    ] {
        ply.push(4);
        for i in f {
            ply.extend_from_slice(&i.to_le_bytes());
        }
    }
    std::fs::write(dir.join("meshes/cube.ply"), &ply).unwrap();
    std::fs::write(dir.join("s3.toml"), scene.replace("cube.obj", "cube.ply")).unwrap();
    let s3 = Scene::from_file(dir.join("s3.toml")).unwrap();
    let w3 = nbv_sim::World::new(&s3).unwrap();
    let hit3 = w3
        .cast_ray(
            nalgebra::Point3::new(1.25, 1.25, 2.0),
            -nalgebra::Vector3::z(),
            5.0,
            &[],
        )
        .unwrap();
    assert!((hit3.toi - 1.5).abs() < 1e-9);
    // A closed mesh knows its inside, for distances and for contacts.
    assert!(w3.signed_distance(nalgebra::Point3::new(1.25, 1.25, 0.25)) < 0.0);
    let inner = vec![(
        nalgebra::Isometry3::translation(1.25, 1.25, 0.25),
        parry3d_f64::shape::SharedShape::ball(0.05),
    )];
    assert_eq!(w3.first_contact(&inner).as_deref(), Some("cube"));
    let outer = vec![(
        nalgebra::Isometry3::translation(1.25, 1.25, 0.65),
        parry3d_f64::shape::SharedShape::ball(0.05),
    )];
    assert_eq!(w3.first_contact(&outer), None);
    // A broken mesh names the mesh line.
    std::fs::write(dir.join("meshes/bad.obj"), "v 0 0 0\nf 1 2 3\n").unwrap();
    std::fs::write(dir.join("s2.toml"), scene.replace("cube.obj", "bad.obj")).unwrap();
    let e = Scene::from_file(dir.join("s2.toml")).unwrap_err();
    assert!(matches!(e, SimError::Mesh { line: 2, .. }), "{e}");
    let e = Scene::from_file(dir.join("missing.toml")).unwrap_err();
    assert!(matches!(e, SimError::Io { .. }), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn messages_are_printable() {
    let e = Scene::from_toml_str(&with(
        "[[object]]\nname = \"a\"\nkind = \"box\"\ncenter = [1.0, 1.0, 0.1]\nsize = \"big\"\n",
    ))
    .unwrap_err();
    eprintln!("{e}");
}
