//! Fusion of analytic scenes (plane, sphere, box) at voxel sizes from 1 to
//! 5 cm: the mesh lies on the true surface (RMS under half a voxel), space in
//! front of the surface is empty, space behind it is unknown, and the
//! rendered depth matches the analytic depth.
#![allow(clippy::unwrap_used)]

mod common;

use common::{frame, intr, look_at, Shape};
use nbv_core::nalgebra::{Point3, Vector3};
use nbv_core::{Aabb, Fusion, VolumeMap, VoxelState};
use nbv_tsdf::{TsdfConfig, TsdfVolume};

const VOXEL_SIZES: [f64; 3] = [0.01, 0.02, 0.05];
/// Voxels between the box's edges and the pixels its render check keeps
/// (the truncation is 3 voxels).
const EDGE_MARGIN: f64 = 3.0;

fn volume(min: [f64; 3], max: [f64; 3], vs: f64) -> TsdfVolume {
    let b = Aabb::new(Point3::from(min), Point3::from(max)).unwrap();
    TsdfVolume::new(TsdfConfig::with_bounds(b, vs, 3.0)).unwrap()
}

fn camera_for(vs: f64) -> nbv_core::CameraIntrinsics {
    if vs < 0.015 {
        intr(320, 240)
    } else {
        intr(160, 120)
    }
}

/// Ring of cameras at `dist` around `c` plus one above.
fn ring(c: Point3<f64>, dist: f64) -> Vec<nbv_core::nalgebra::Isometry3<f64>> {
    let mut poses: Vec<_> = (0..6)
        .map(|i| {
            let a = i as f64 * std::f64::consts::TAU / 6.0;
            let eye = c + Vector3::new(a.cos() * dist, a.sin() * dist, 0.3);
            look_at(eye, c)
        })
        .collect();
    poses.push(look_at(c + Vector3::new(0.1, 0.0, dist), c));
    poses
}

fn rms_to(shape: &Shape, map: &TsdfVolume) -> (f64, usize) {
    let mesh = map.mesh(None);
    assert!(!mesh.vertices.is_empty(), "no surface was meshed");
    assert!(!mesh.triangles.is_empty(), "no triangles");
    let s: f64 = mesh
        .vertices
        .iter()
        .map(|v| {
            shape
                .distance(&Point3::new(v[0] as f64, v[1] as f64, v[2] as f64))
                .powi(2)
        })
        .sum();
    ((s / mesh.vertices.len() as f64).sqrt(), mesh.vertices.len())
}

/// RMS error (metres) of the rendered depth against the analytic depth
/// over the pixels whose true surface is smooth there (the pixel and its
/// 4-neighbours see a surface within `vs` of each other: no silhouettes
/// and no box edges), and the number of those pixels; every one of them
/// must render a surface.
fn rendered_rmse(
    map: &TsdfVolume,
    shapes: &[Shape],
    pose: &nbv_core::nalgebra::Isometry3<f64>,
    k: &nbv_core::CameraIntrinsics,
    keep: impl Fn(&Point3<f64>) -> bool,
) -> (f64, usize) {
    let vs = map.config().voxel_size as f32;
    let img = map.render_depth(pose, k);
    let truth = common::render(shapes, pose, k);
    let (w, h) = (k.width, k.height);
    let (mut n, mut se) = (0usize, 0.0f64);
    for v in 1..h - 1 {
        for u in 1..w - 1 {
            let t = truth.data[v * w + u];
            let near = [(u - 1, v), (u + 1, v), (u, v - 1), (u, v + 1)]
                .iter()
                .all(|&(a, b)| {
                    let q = truth.data[b * w + a];
                    q > 0.0 && (q - t).abs() < vs
                });
            if t <= 0.0 || !near {
                continue;
            }
            let dc = k.pixel_ray(u, v);
            let o = Point3::from(pose.translation.vector);
            if !keep(&(o + pose.rotation * (dc * t as f64))) {
                continue;
            }
            let a = img.data[v * w + u];
            assert!(a > 0.0, "vs {vs}: pixel ({u}, {v}) rendered no surface");
            se += ((a - t) as f64).powi(2);
            n += 1;
        }
    }
    ((se / n.max(1) as f64).sqrt(), n)
}

#[test]
fn plane_mesh_is_on_the_plane_and_space_in_front_is_empty() {
    for vs in VOXEL_SIZES {
        let wall = Shape::Plane {
            p: Point3::new(1.2, 0.0, 0.0),
            n: -Vector3::x(),
        };
        let mut map = volume([-0.2, -0.8, -0.5], [1.6, 0.8, 0.9], vs);
        let k = camera_for(vs);
        for eye in [[0.0, 0.0, 0.2], [0.0, 0.3, 0.2], [0.0, -0.3, 0.1]] {
            let eye = Point3::from(eye);
            let f = frame(
                &[wall],
                look_at(eye, Point3::new(1.2, eye.y * 0.5, 0.2)),
                &k,
            );
            let st = map.integrate(&f).unwrap();
            assert!(st.valid_pixels > 0 && st.updated_voxels > 0);
        }
        let (rms, n) = rms_to(&wall, &map);
        assert!(rms < 0.5 * vs, "vs {vs}: plane RMS {rms} over {n} vertices");
        let trunc = map.config().truncation;
        // In front: empty all the way from the camera to the band.
        let mut x = 0.05;
        while x < 1.2 - trunc - vs {
            assert_eq!(
                map.state(Point3::new(x, 0.0, 0.2)),
                VoxelState::Empty,
                "vs {vs} x {x}"
            );
            x += vs;
        }
        // Just behind the surface: occupied; beyond the band: unknown.
        assert_eq!(
            map.state(Point3::new(1.2 + 0.5 * trunc, 0.0, 0.2)),
            VoxelState::Occupied
        );
        for x in [1.2 + trunc + 1.5 * vs, 1.5] {
            assert_eq!(
                map.state(Point3::new(x, 0.0, 0.2)),
                VoxelState::Unknown,
                "vs {vs} x {x}"
            );
        }
        // The rendered depth is the analytic one.
        let pose = look_at(Point3::new(0.1, 0.1, 0.2), Point3::new(1.2, 0.0, 0.25));
        let img = map.render_depth(&pose, &k);
        let truth = common::render(&[wall], &pose, &k);
        let (mut n, mut se) = (0usize, 0.0f64);
        for v in k.height / 4..3 * k.height / 4 {
            for u in k.width / 4..3 * k.width / 4 {
                let (a, b) = (img.data[v * k.width + u], truth.data[v * k.width + u]);
                assert!(
                    a > 0.0,
                    "vs {vs}: centre pixel ({u}, {v}) rendered no surface"
                );
                se += ((a - b) as f64).powi(2);
                n += 1;
            }
        }
        let rmse = (se / n as f64).sqrt();
        assert!(rmse < 0.5 * vs, "vs {vs}: rendered depth RMSE {rmse}");
    }
}

#[test]
fn sphere_mesh_is_on_the_sphere_and_its_inside_stays_unknown() {
    for vs in VOXEL_SIZES {
        let c = Point3::new(0.0, 0.0, 0.0);
        let ball = Shape::Sphere { c, r: 0.35 };
        let mut map = volume([-0.9, -0.9, -0.9], [0.9, 0.9, 0.9], vs);
        let k = camera_for(vs);
        for pose in ring(c, 1.2) {
            map.integrate(&frame(&[ball], pose, &k)).unwrap();
        }
        let (rms, n) = rms_to(&ball, &map);
        assert!(
            rms < 0.5 * vs,
            "vs {vs}: sphere RMS {rms} over {n} vertices"
        );
        // Rendered from between two of the fusing cameras: the depth of
        // the curved surface within half a voxel.
        let a = std::f64::consts::TAU / 12.0;
        let view = look_at(c + Vector3::new(a.cos(), a.sin(), 0.4), c);
        let (rmse, px) = rendered_rmse(&map, &[ball], &view, &k, |_| true);
        assert!(px > 1000, "vs {vs}: {px} pixels");
        println!("sphere vs {vs}: rendered depth RMSE {rmse} over {px} pixels");
        assert!(
            rmse < 0.5 * vs,
            "vs {vs}: sphere rendered depth RMSE {rmse} over {px} pixels"
        );
        let trunc = map.config().truncation;
        assert_eq!(map.state(c), VoxelState::Unknown, "vs {vs}: the centre");
        for i in 0..6 {
            let a = i as f64 * std::f64::consts::TAU / 6.0;
            let dir = Vector3::new(a.cos(), a.sin(), 0.0);
            let out = c + dir * (0.35 + trunc + 1.5 * vs);
            assert_eq!(
                map.state(out),
                VoxelState::Empty,
                "vs {vs}: outside at {out}"
            );
            let inside = c + dir * (0.35 - 0.5 * trunc.min(0.1));
            assert_eq!(
                map.state(inside),
                VoxelState::Occupied,
                "vs {vs}: shell at {inside}"
            );
        }
    }
}

#[test]
fn box_mesh_is_on_the_box() {
    for vs in VOXEL_SIZES {
        let c = Point3::new(0.0, 0.0, 0.0);
        let b = Shape::Box {
            min: Point3::new(-0.3, -0.2, -0.25),
            max: Point3::new(0.3, 0.2, 0.25),
        };
        let mut map = volume([-0.9, -0.9, -0.9], [0.9, 0.9, 0.9], vs);
        let k = camera_for(vs);
        for pose in ring(c, 1.3) {
            map.integrate(&frame(&[b], pose, &k)).unwrap();
        }
        let (rms, n) = rms_to(&b, &map);
        assert!(rms < 0.5 * vs, "vs {vs}: box RMS {rms} over {n} vertices");
        let a = std::f64::consts::TAU / 12.0;
        let view = look_at(c + Vector3::new(1.1 * a.cos(), 1.1 * a.sin(), 0.5), c);
        // At least a truncation distance away from the box's edges, which
        // the projective TSDF rounds off (the mesh check above measures
        // that, not the renderer: within 2 voxels of the edges the rendered
        // depth is 0.9 voxel off at 5 cm voxels, with either crossing rule).
        let (lo, hi) = (Point3::new(-0.3, -0.2, -0.25), Point3::new(0.3, 0.2, 0.25));
        let m = EDGE_MARGIN * vs;
        let face_interior = |p: &Point3<f64>| {
            (0..3)
                .filter(|&a| p[a] - lo[a] < m || hi[a] - p[a] < m)
                .count()
                <= 1
        };
        let (rmse, px) = rendered_rmse(&map, &[b], &view, &k, face_interior);
        assert!(px > 100, "vs {vs}: {px} pixels");
        // Half a voxel, and one at 5 cm, where the box is 8 to 12 voxels
        // across and its faces' interiors are within two truncation
        // distances of three other faces (0.55 voxel with either crossing
        // rule).
        let bound = if vs < 0.03 { 0.5 * vs } else { vs };
        println!("box vs {vs}: rendered depth RMSE {rmse} over {px} pixels");
        assert!(
            rmse < bound,
            "vs {vs}: box rendered depth RMSE {rmse} over {px} pixels"
        );
        assert_eq!(map.state(c), VoxelState::Unknown);
        assert_eq!(map.state(Point3::new(0.6, 0.0, 0.0)), VoxelState::Empty);
    }
}
