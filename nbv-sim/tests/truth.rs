//! Ground-truth metrics against analytic cases: a cube on a plane.

use nalgebra::{Isometry3, Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};
use nbv_core::{DepthFrame, Fusion, Poi, VolumeMap};
use nbv_sim::{mesh_accuracy, PoiTruth, Scene, World};
use nbv_tsdf::{Crop, TsdfConfig, TsdfVolume};

const A: f64 = 0.3; // cube edge
const E: f64 = 0.02; // voxel edge

fn cube_scene() -> Scene {
    Scene::from_toml_str(
        r#"
[volume]
min = [-1.5, -1.5, -0.3]
max = [1.5, 1.5, 1.2]
[floor]
kind = "plane"
[start]
x = 0.0
y = -1.0
[poi]
center = [0.0, 0.0, 0.15]
radius = 0.4
[sensor]
noise_coeff = 0.0
[[object]]
name = "cube"
kind = "box"
center = [0.0, 0.0, 0.15]
size = [0.3, 0.3, 0.3]
"#,
    )
    .expect("scene")
}

fn poi() -> Poi {
    Poi {
        center: Point3::new(0.0, 0.0, 0.15),
        radius: 0.4,
    }
}

/// Optical frame (z forward, x right, y down) at `eye` looking at `target`.
fn look_at(eye: Point3<f64>, target: Point3<f64>) -> Isometry3<f64> {
    let f = (target - eye).normalize();
    let r = f.cross(&Vector3::z()).normalize();
    let d = f.cross(&r);
    let rot = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[r, d, f]));
    Isometry3::from_parts(eye.into(), UnitQuaternion::from_rotation_matrix(&rot))
}

fn fuse(world: &World, scene: &Scene, eyes: &[Point3<f64>]) -> TsdfVolume {
    let mut map = TsdfVolume::new(TsdfConfig::with_bounds(scene.volume, E, 3.0)).expect("map");
    let k = scene.sensor.intrinsics.scaled(320, 240);
    for eye in eyes {
        let pose = look_at(*eye, Point3::new(0.0, 0.0, 0.15));
        let (image, _) = world.render_depth(&pose, &k, &[], None).expect("render");
        map.integrate(&DepthFrame {
            image,
            intrinsics: k,
            pose,
            stamp: 0.0,
        })
        .expect("integrate");
    }
    map
}

#[test]
fn samples_cover_the_exposed_faces_and_nothing_hidden() {
    let scene = cube_scene();
    let world = World::new(&scene).expect("world");
    let t = PoiTruth::new(&world, poi(), E, scene.volume.min);
    assert_eq!(t.spacing, E / 2.0);
    let h = t.spacing;
    let on_cube: Vec<_> = t.samples.iter().filter(|s| s.object == Some(0)).collect();
    // Exposed cube area: the top and four sides (the bottom stands on the floor).
    let area = on_cube.len() as f64 * h * h;
    assert!(
        (area - 5.0 * A * A).abs() < 0.1 * 5.0 * A * A,
        "sampled area {area} vs {}",
        5.0 * A * A
    );
    for s in &t.samples {
        assert!((s.point - poi().center).norm() <= poi().radius + 1e-9);
        assert!(
            world.signed_distance(s.point).abs() < 1e-9,
            "{s:?} not on the surface"
        );
        // No sample on the hidden bottom face or under the cube.
        if s.point.z.abs() < 1e-9 {
            assert!(s.point.x.abs() >= A / 2.0 - 1e-9 || s.point.y.abs() >= A / 2.0 - 1e-9);
        }
    }
    // Every exposed point has a sample within one spacing: a grid of probes
    // on the top face and the south face.
    let mut worst: f64 = 0.0;
    for i in 0..=12 {
        for j in 0..=12 {
            let u = -A / 2.0 + A * i as f64 / 12.0;
            let v = A * j as f64 / 12.0;
            for p in [Point3::new(u, -A / 2.0 + v, A), Point3::new(u, -A / 2.0, v)] {
                let d = t
                    .samples
                    .iter()
                    .map(|s| (s.point - p).norm())
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(d);
            }
        }
    }
    assert!(
        worst <= h + 1e-9,
        "a surface point is {worst} m from every sample"
    );
}

#[test]
fn a_ring_of_views_covers_the_visible_faces() {
    let scene = cube_scene();
    let world = World::new(&scene).expect("world");
    let t = PoiTruth::new(&world, poi(), E, scene.volume.min);
    let empty = TsdfVolume::new(TsdfConfig::with_bounds(scene.volume, E, 3.0)).expect("map");
    assert_eq!(t.coverage(&empty).covered, 0);
    assert_eq!(t.observable_unknown(&empty), t.observable.len());

    let eyes: Vec<Point3<f64>> = (0..8)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 8.0;
            Point3::new(1.2 * a.cos(), 1.2 * a.sin(), 0.8)
        })
        .collect();
    let map = fuse(&world, &scene, &eyes);
    let c = t.coverage(&map);
    // Top and four sides are all in view of the ring.
    assert!(c.objects_fraction >= 0.95, "{c:?}");
    assert!(c.fraction >= 0.9, "{c:?}");
    // The reconstruction is accurate to well under a voxel.
    let mesh = map.mesh(Some(Crop::Sphere(poi())));
    let verts: Vec<Point3<f64>> = mesh
        .vertices
        .iter()
        .map(|v| Point3::new(v[0] as f64, v[1] as f64, v[2] as f64))
        .collect();
    let acc = mesh_accuracy(&world, &verts);
    assert!(
        acc.vertices > 1000 && acc.mean < 0.5 * E && acc.rms < 0.6 * E,
        "{acc:?}"
    );
    // Little observable space is left unknown.
    let left = t.observable_unknown(&map) as f64 / t.observable.len() as f64;
    assert!(left < 0.15, "{left}");
    assert!(map.unknown_in_sphere(poi().center, poi().radius) > t.observable_unknown(&map));
}

#[test]
fn one_view_covers_the_faces_it_sees() {
    let scene = cube_scene();
    let world = World::new(&scene).expect("world");
    let t = PoiTruth::new(&world, poi(), E, scene.volume.min);
    // From the south: the south face and the top (2 of 5 faces), plus the
    // one-voxel strips of the side faces next to their edges.
    let map = fuse(&world, &scene, &[Point3::new(0.0, -1.2, 0.8)]);
    let c = t.coverage(&map);
    assert!(
        c.objects_fraction > 0.38 && c.objects_fraction < 0.6,
        "{c:?}"
    );
}

#[test]
fn observable_voxels_match_an_independent_count() {
    let scene = cube_scene();
    let world = World::new(&scene).expect("world");
    let t = PoiTruth::new(&world, poi(), E, scene.volume.min);
    // Voxel centres in the sphere, not deeper than one voxel below the
    // floor, not deeper than one voxel inside the cube.
    let min = scene.volume.min;
    let mut n = 0usize;
    for k in 0..75 {
        for j in 0..150 {
            for i in 0..150 {
                let c = min + Vector3::new(i as f64 + 0.5, j as f64 + 0.5, k as f64 + 0.5) * E;
                if (c - poi().center).norm_squared() >= 0.16 {
                    continue;
                }
                let deep_floor = c.z <= -E;
                let inset = A / 2.0 - E;
                let deep_cube =
                    c.x.abs() < inset && c.y.abs() < inset && (c.z - 0.15).abs() < inset;
                if !deep_floor && !deep_cube {
                    n += 1;
                }
            }
        }
    }
    let got = t.observable.len();
    assert!(
        (got as f64 - n as f64).abs() <= 0.005 * n as f64,
        "{got} vs {n}"
    );
}
