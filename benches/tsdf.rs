//! Criterion benchmarks of nbv-tsdf's hot paths on the reference map
//! (6 x 5 x 1.5 m, the paper's 4 x 3 m arena with a margin, at the paper's
//! e_3D = 1.1 cm, truncation 3 voxels; the paper gives no map volume):
//!
//! * integration of one 640 x 480 frame, near-surface band only and with
//!   full free-space carving (steady state: the frame is fused into a map
//!   that already holds the scene);
//! * cast images (one ray per pixel, rayon over rows, as the gain evaluator
//!   does) at 160 x 120 and 640 x 480 with the TARGET rule (unknown counts
//!   only inside the POI sphere) and the EXPLORATION rule, and depth
//!   rendering of the surface at 640 x 480;
//! * ground maps (M2D, MU, frontier, M2D^e) and the collision grid M'3D at
//!   Table I's parameters;
//! * meshing (surface nets) of the whole map.
//!
//! The scene is analytic (floor, walls, boxes and spheres) and ray cast here.
use criterion::{criterion_group, criterion_main, Criterion};
use nbv::core::nalgebra::{Isometry3, Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};
use nbv::core::{
    CameraIntrinsics, DepthFrame, DepthImage, Fusion, GroundMapParams, Ray, Sphere, StopRule,
    VolumeMap,
};
use nbv::tsdf::{TsdfConfig, TsdfVolume};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Duration;

#[derive(Clone, Copy)]
enum Shape {
    /// Plane `n . x = c` (n unit).
    Plane(Vector3<f64>, f64),
    Box(Point3<f64>, Point3<f64>),
    Ball(Point3<f64>, f64),
}

fn hit(s: &Shape, o: &Point3<f64>, d: &Vector3<f64>) -> Option<f64> {
    match *s {
        Shape::Plane(n, c) => {
            let den = n.dot(d);
            if den.abs() < 1e-12 {
                return None;
            }
            let t = (c - n.dot(&o.coords)) / den;
            (t > 1e-9).then_some(t)
        }
        Shape::Ball(c, r) => {
            let oc = o - c;
            let b = oc.dot(d);
            let disc = b * b - (oc.norm_squared() - r * r);
            if disc < 0.0 {
                return None;
            }
            let t = -b - disc.sqrt();
            (t > 1e-9).then_some(t)
        }
        Shape::Box(lo, hi) => {
            let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
            for a in 0..3 {
                let inv = 1.0 / d[a];
                let (mut x, mut y) = ((lo[a] - o[a]) * inv, (hi[a] - o[a]) * inv);
                if x > y {
                    std::mem::swap(&mut x, &mut y);
                }
                t0 = t0.max(x);
                t1 = t1.min(y);
            }
            (t0 <= t1 && t0 > 1e-9).then_some(t0)
        }
    }
}

/// The paper-like room: floor, four walls, two boxes (one a low obstacle),
/// a panel and two balls.
fn scene() -> Vec<Shape> {
    vec![
        Shape::Plane(Vector3::z(), 0.0),
        Shape::Plane(Vector3::x(), 2.9),
        Shape::Plane(Vector3::x(), -2.9),
        Shape::Plane(Vector3::y(), 2.4),
        Shape::Plane(Vector3::y(), -2.4),
        Shape::Box(Point3::new(1.0, -0.6, 0.0), Point3::new(1.4, 0.2, 0.7)),
        Shape::Box(Point3::new(0.2, 0.6, 0.0), Point3::new(0.8, 1.2, 0.3)),
        Shape::Box(Point3::new(1.8, 0.3, 0.0), Point3::new(1.9, 1.6, 1.2)),
        Shape::Ball(Point3::new(2.2, -0.8, 0.4), 0.3),
        Shape::Ball(Point3::new(1.2, 1.0, 0.9), 0.15),
    ]
}

fn look_at(eye: Point3<f64>, target: Point3<f64>) -> Isometry3<f64> {
    let z = (target - eye).normalize();
    let x = z.cross(&Vector3::z()).normalize();
    let y = z.cross(&x);
    let r = Rotation3::from_matrix_unchecked(Matrix3::from_columns(&[x, y, z]));
    Isometry3::from_parts(eye.coords.into(), UnitQuaternion::from_rotation_matrix(&r))
}

fn render(pose: &Isometry3<f64>, k: &CameraIntrinsics) -> DepthImage {
    let shapes = scene();
    let o = Point3::from(pose.translation.vector);
    let mut img = DepthImage::zeros(k.width, k.height);
    img.data
        .par_chunks_mut(k.width)
        .enumerate()
        .for_each(|(v, row)| {
            for (u, px) in row.iter_mut().enumerate() {
                let dc = k.pixel_ray(u, v);
                let n = dc.norm();
                let d = pose.rotation * (dc / n);
                let t = shapes
                    .iter()
                    .filter_map(|s| hit(s, &o, &d))
                    .fold(f64::INFINITY, f64::min);
                let z = t / n;
                if z.is_finite() && z >= k.min_range && z <= k.max_range {
                    *px = z as f32;
                }
            }
        });
    img
}

fn poses() -> Vec<Isometry3<f64>> {
    vec![
        look_at(Point3::new(-0.5, 0.0, 0.5), Point3::new(1.5, 0.0, 0.3)),
        look_at(Point3::new(-0.5, 0.3, 0.5), Point3::new(1.5, 1.2, 0.3)),
        look_at(Point3::new(-0.5, -0.3, 0.5), Point3::new(1.5, -1.2, 0.3)),
        look_at(Point3::new(-0.2, 0.0, 0.6), Point3::new(-2.0, 0.5, 0.2)),
    ]
}

fn frame(pose: Isometry3<f64>) -> DepthFrame {
    let k = CameraIntrinsics::xtion();
    DepthFrame {
        image: render(&pose, &k),
        intrinsics: k,
        pose,
        stamp: 0.0,
    }
}

fn fused_map(carve: bool) -> TsdfVolume {
    let mut cfg = TsdfConfig::default();
    cfg.truncation = 3.0 * cfg.voxel_size;
    cfg.carve_free_space = carve;
    let mut map = TsdfVolume::new(cfg).expect("valid config");
    for p in poses() {
        map.integrate(&frame(p)).expect("valid frame");
    }
    map
}

/// One ray per pixel of a virtual camera, rayon over rows; returns the eq.
/// (11) gain so that nothing is optimised away.
fn cast_image(
    map: &TsdfVolume,
    pose: &Isometry3<f64>,
    k: &CameraIntrinsics,
    rule: &StopRule<'_>,
) -> f64 {
    let o = Point3::from(pose.translation.vector);
    (0..k.height)
        .into_par_iter()
        .map(|v| {
            let mut g = 0.0;
            for u in 0..k.width {
                let dc = k.pixel_ray(u, v);
                let ray = Ray {
                    origin: o,
                    dir: pose.rotation * dc.normalize(),
                };
                let h = map.cast(&ray, k.max_range, rule);
                if h.is_unknown() {
                    g += h.distance * h.distance;
                }
            }
            g
        })
        .sum()
}

fn benches(c: &mut Criterion) {
    let f0 = frame(poses()[0]);
    let mut g = c.benchmark_group("tsdf");
    g.sample_size(10);

    for (name, carve) in [("band", false), ("full_carving", true)] {
        let mut map = fused_map(carve);
        g.bench_function(format!("integrate_640x480_{name}"), |b| {
            b.iter(|| black_box(map.integrate(&f0).expect("valid frame")))
        });
        println!(
            "{name}: {} blocks, {} observed voxels, {:.1} MB",
            map.allocated_blocks(),
            map.observed_voxels(),
            map.memory_bytes() as f64 / 1e6
        );
    }

    let map = fused_map(true);
    let poi = [Sphere {
        center: Point3::new(1.6, -0.2, 0.3),
        radius: 0.5,
    }];
    let view = look_at(Point3::new(0.0, 1.0, 0.6), Point3::new(1.6, -0.2, 0.3));
    let full = CameraIntrinsics::xtion();
    for (w, h) in [(160usize, 120usize), (640, 480)] {
        let k = full.scaled(w, h);
        g.bench_function(format!("cast_{w}x{h}_target"), |b| {
            b.iter(|| {
                black_box(cast_image(
                    &map,
                    &view,
                    &k,
                    &StopRule::OccupiedOrUnknownInside(&poi),
                ))
            })
        });
        g.bench_function(format!("cast_{w}x{h}_exploration"), |b| {
            b.iter(|| black_box(cast_image(&map, &view, &k, &StopRule::OccupiedOrUnknown)))
        });
    }
    g.bench_function("render_depth_640x480", |b| {
        b.iter(|| black_box(map.render_depth(&poses()[0], &full)))
    });
    let gp = GroundMapParams::default();
    g.bench_function("ground_maps", |b| {
        b.iter(|| {
            black_box(
                map.ground_maps(&gp, &nbv_core::RobotRegions::none())
                    .expect("valid params"),
            )
        })
    });
    g.bench_function("collision_grid", |b| {
        b.iter(|| {
            black_box(
                map.collision_grid(&gp, &nbv_core::RobotRegions::none())
                    .expect("valid params"),
            )
        })
    });
    g.bench_function("mesh", |b| b.iter(|| black_box(map.mesh(None))));
    // The first cast after a change pays for the block distance field
    // (computed lazily, see nbv-tsdf's `cast` docs): one voxel set, then one
    // ray, against one ray on an unchanged map.
    let ray = nbv_core::Ray {
        origin: Point3::new(0.0, 1.0, 0.6),
        dir: (Point3::new(1.6, -0.2, 0.3) - Point3::new(0.0, 1.0, 0.6)).normalize(),
    };
    let occ = StopRule::Occupied;
    let mut changed = map.clone();
    let vox = changed.voxel(10, 10, 10).expect("in the grid");
    g.bench_function("first_cast_after_a_change", |b| {
        b.iter(|| {
            changed.set_voxel(10, 10, 10, vox);
            black_box(changed.cast(&ray, 3.0, &occ))
        })
    });
    g.bench_function("one_cast_unchanged", |b| {
        b.iter(|| black_box(map.cast(&ray, 3.0, &occ)))
    });
    g.bench_function("unknown_in_sphere_r0.5", |b| {
        b.iter(|| black_box(map.unknown_in_sphere(poi[0].center, poi[0].radius)))
    });
    g.finish();
}

criterion_group! {
    name = tsdf;
    config = Criterion::default().measurement_time(Duration::from_secs(3)).warm_up_time(Duration::from_secs(1));
    targets = benches
}
criterion_main!(tsdf);
