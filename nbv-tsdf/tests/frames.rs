//! Integration edge cases: frames without returns change nothing, a NaN
//! pose is an error that leaves the map unchanged, results do not depend on
//! the number of threads, band mode versus full carving, carving of
//! no-return pixels, the weight cap, and memory.
#![allow(clippy::unwrap_used)]

mod common;

use common::{frame, intr, look_at, Shape};
use nbv_core::nalgebra::{Isometry3, Point3, Quaternion, Translation3, UnitQuaternion, Vector3};
use nbv_core::{Aabb, DepthImage, Fusion, GroundMapParams, MapError, VolumeMap, VoxelState};
use nbv_tsdf::{TsdfConfig, TsdfVolume};

fn scene() -> Vec<Shape> {
    vec![
        Shape::Plane {
            p: Point3::new(1.5, 0.0, 0.0),
            n: -Vector3::x(),
        },
        Shape::Sphere {
            c: Point3::new(1.0, 0.2, 0.3),
            r: 0.15,
        },
        Shape::Box {
            min: Point3::new(0.8, -0.5, -0.1),
            max: Point3::new(1.1, -0.2, 0.2),
        },
    ]
}

fn cfg() -> TsdfConfig {
    let b = Aabb::new(Point3::new(-0.3, -1.0, -0.5), Point3::new(1.8, 1.0, 1.0)).unwrap();
    TsdfConfig::with_bounds(b, 0.02, 3.0)
}

fn poses() -> Vec<Isometry3<f64>> {
    vec![
        look_at(Point3::new(0.0, 0.0, 0.3), Point3::new(1.5, 0.0, 0.2)),
        look_at(Point3::new(0.1, 0.4, 0.5), Point3::new(1.2, -0.2, 0.0)),
        look_at(Point3::new(0.0, -0.4, 0.2), Point3::new(1.0, 0.3, 0.3)),
    ]
}

fn fused(cfg: TsdfConfig) -> TsdfVolume {
    let k = intr(160, 120);
    let mut map = TsdfVolume::new(cfg).unwrap();
    for p in poses() {
        map.integrate(&frame(&scene(), p, &k)).unwrap();
    }
    map
}

#[test]
fn frames_without_returns_change_nothing() {
    let k = intr(160, 120);
    let base = fused(cfg());
    for fill in [
        0.0f32,
        f32::NAN,
        -1.0,
        f32::NEG_INFINITY,
        f32::INFINITY,
        100.0,
    ] {
        let mut map = base.clone();
        let mut f = frame(&scene(), poses()[0], &k);
        f.image = DepthImage {
            data: vec![fill; k.pixels()],
            ..f.image
        };
        let st = map.integrate(&f).unwrap();
        assert_eq!(st.valid_pixels, 0, "fill {fill}");
        assert_eq!(st.updated_voxels, 0, "fill {fill}");
        assert!(map == base, "a frame filled with {fill} changed the map");
    }
    // Also on an empty map: nothing gets allocated.
    let mut empty = TsdfVolume::new(cfg()).unwrap();
    let f = nbv_core::DepthFrame {
        image: DepthImage::zeros(k.width, k.height),
        intrinsics: k,
        pose: poses()[0],
        stamp: 0.0,
    };
    empty.integrate(&f).unwrap();
    assert_eq!(empty.allocated_blocks(), 0);
}

#[test]
fn nan_pose_is_an_error_and_leaves_the_map_unchanged() {
    let k = intr(160, 120);
    let base = fused(cfg());
    let good = frame(&scene(), poses()[1], &k);
    let bad_poses = [
        Isometry3::from_parts(Translation3::new(f64::NAN, 0.0, 0.0), good.pose.rotation),
        Isometry3::from_parts(
            good.pose.translation,
            UnitQuaternion::new_unchecked(Quaternion::new(f64::NAN, 0.0, 0.0, 1.0)),
        ),
        Isometry3::from_parts(
            Translation3::new(0.0, f64::INFINITY, 0.0),
            good.pose.rotation,
        ),
    ];
    for pose in bad_poses {
        let mut map = base.clone();
        let f = nbv_core::DepthFrame {
            pose,
            ..good.clone()
        };
        assert!(matches!(map.integrate(&f), Err(MapError::NonFinitePose)));
        assert!(map == base);
    }
    // A malformed image is an error too.
    let mut map = base.clone();
    let mut f = good.clone();
    f.image.data.pop();
    assert!(matches!(map.integrate(&f), Err(MapError::InvalidFrame(_))));
    assert!(map == base);
}

#[test]
fn one_and_two_threads_give_identical_maps() {
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut c = cfg();
            c.carve_no_return = Some(1.0);
            let map = fused(c);
            let gp = GroundMapParams {
                z_min: -0.4,
                z_max: 0.8,
                ..Default::default()
            };
            let g = map
                .ground_maps(&gp, &nbv_core::RobotRegions::none())
                .unwrap();
            let cg = map
                .collision_grid(&gp, &nbv_core::RobotRegions::none())
                .unwrap();
            let mesh = map.mesh(None);
            let img = map.render_depth(&poses()[2], &intr(80, 60));
            let u = map.unknown_in_sphere(Point3::new(1.0, 0.0, 0.2), 0.4);
            (map, g, cg, mesh, img, u)
        })
    };
    let a = run(1);
    let b = run(2);
    assert!(a.0 == b.0, "volumes differ between 1 and 2 threads");
    assert_eq!(a.1, b.1);
    assert_eq!(a.2, b.2);
    assert_eq!(a.3, b.3);
    assert_eq!(a.4, b.4);
    assert_eq!(a.5, b.5);
    assert!(a.3.triangles.len() > 100);
}

#[test]
fn full_carving_observes_far_more_free_space_than_the_band() {
    let full = fused(cfg());
    let mut c = cfg();
    c.carve_free_space = false;
    let band = fused(c);
    // Half-way between the camera and the wall: empty with carving, unknown in band mode.
    let p = Point3::new(0.5, 0.0, 0.3);
    assert_eq!(full.state(p), VoxelState::Empty);
    assert_eq!(band.state(p), VoxelState::Unknown);
    // Both see the wall.
    let q = Point3::new(1.5 + 0.02, 0.0, 0.25);
    assert_eq!(full.state(q), VoxelState::Occupied);
    assert_eq!(band.state(q), VoxelState::Occupied);
    let (nf, nb) = (full.observed_voxels(), band.observed_voxels());
    // The band updates whole blocks near the surfaces (Open3D's rule), full
    // carving every block up to them: 2.6x here.
    assert!(nf > 2 * nb, "full carving {nf} observed voxels, band {nb}");
    assert!(full.memory_bytes() > band.memory_bytes());
}

#[test]
fn no_return_pixels_carve_only_when_asked() {
    let k = intr(160, 120);
    let pose = look_at(Point3::new(0.0, 0.0, 0.3), Point3::new(1.0, 0.0, 0.3));
    let f = nbv_core::DepthFrame {
        image: DepthImage::zeros(k.width, k.height),
        intrinsics: k,
        pose,
        stamp: 0.0,
    };
    let mut plain = TsdfVolume::new(cfg()).unwrap();
    plain.integrate(&f).unwrap();
    assert_eq!(plain.observed_voxels(), 0);
    let mut c = cfg();
    c.carve_no_return = Some(1.0);
    let mut carved = TsdfVolume::new(c).unwrap();
    let st = carved.integrate(&f).unwrap();
    assert_eq!(st.valid_pixels, 0);
    assert!(st.updated_voxels > 0);
    assert_eq!(carved.state(Point3::new(0.6, 0.0, 0.3)), VoxelState::Empty);
    assert_eq!(
        carved.state(Point3::new(1.2, 0.0, 0.3)),
        VoxelState::Unknown
    );
    assert_eq!(carved.occupied_voxels(), 0);
}

#[test]
fn weight_is_capped() {
    let mut c = cfg();
    c.max_weight = 3.0;
    let k = intr(80, 60);
    let mut map = TsdfVolume::new(c).unwrap();
    let f = frame(&scene(), poses()[0], &k);
    for _ in 0..6 {
        map.integrate(&f).unwrap();
    }
    let (_, w) = map.tsdf_at(&Point3::new(0.5, 0.0, 0.3)).unwrap();
    assert_eq!(w, 3.0);
    // Once capped and converged, re-integrating the same frame changes nothing.
    let before = map.clone();
    let st = map.integrate(&f).unwrap();
    assert_eq!(st.updated_voxels, 0);
    assert!(map == before);
}

#[test]
fn bad_configurations_are_errors() {
    let mut c = cfg();
    c.voxel_size = 0.0;
    assert!(TsdfVolume::new(c).is_err());
    let mut c = cfg();
    c.truncation = 0.001;
    assert!(TsdfVolume::new(c).is_err());
    let mut c = cfg();
    c.max_weight = f32::NAN;
    assert!(TsdfVolume::new(c).is_err());
    let mut c = cfg();
    c.carve_no_return = Some(-1.0);
    assert!(TsdfVolume::new(c).is_err());
    let mut c = cfg();
    c.bounds.max.x = f64::NAN;
    assert!(TsdfVolume::new(c).is_err());
    let mut c = cfg();
    c.voxel_size = 1e-6;
    c.truncation = 1e-5;
    let e = TsdfVolume::new(c).unwrap_err();
    assert!(e.to_string().contains("too large"), "{e}");
}

/// Observes one voxel in every block of the lowest `layers` block layers
/// (allocating them all).
fn observe_block_layers(map: &mut TsdfVolume, layers: usize) {
    let d = map.dims();
    for k in (0..(layers * 8).min(d[2])).step_by(8) {
        for j in (0..d[1]).step_by(8) {
            for i in (0..d[0]).step_by(8) {
                let v = nbv_tsdf::Voxel {
                    tsdf: 100,
                    weight: 1,
                };
                assert!(map.set_voxel(i, j, k, v));
            }
        }
    }
}

#[test]
fn paper_map_fits_the_memory_budget() {
    // 6 x 5 x 1.5 m at 1.1 cm, every block observed (the worst case).
    let mut map = TsdfVolume::new(TsdfConfig::default()).unwrap();
    let empty = map.memory_bytes();
    assert!(empty < 1 << 20, "an unobserved map costs {empty} bytes");
    let layers = map.dims()[2].div_ceil(8);
    observe_block_layers(&mut map, layers);
    let full = map.memory_bytes();
    println!("a fully observed reference map costs {full} bytes");
    assert!(
        full < 140_000_000,
        "a fully observed reference map costs {full} bytes"
    );
}

#[test]
fn apartment_a_third_observed_fits_in_a_gigabyte() {
    // 10 x 10 x 2.5 m at 1.1 cm, the lowest third of its blocks observed.
    let b = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(10.0, 10.0, 2.5)).unwrap();
    let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, 0.011, 3.0)).unwrap();
    let empty = map.memory_bytes();
    assert!(
        empty < 4 << 20,
        "an unobserved apartment costs {empty} bytes"
    );
    let d = map.dims();
    let layers = d[2].div_ceil(8).div_ceil(3);
    observe_block_layers(&mut map, layers);
    let bdims = [d[0].div_ceil(8), d[1].div_ceil(8), d[2].div_ceil(8)];
    let all = bdims[0] * bdims[1] * bdims[2];
    assert!(
        3 * map.allocated_blocks() >= all,
        "{} of {all} blocks",
        map.allocated_blocks()
    );
    let cost = map.memory_bytes();
    println!(
        "an apartment with {} of {all} blocks observed costs {cost} bytes",
        map.allocated_blocks()
    );
    assert!(cost < 1_000_000_000, "{cost} bytes");
}

/// `render_depth` starts each ray at its tile's range-map depth; the image
/// is the one of marching every ray from the camera (`surface_along`), also
/// from poses inside the scene and with blocks behind the camera.
#[test]
fn range_map_rendering_equals_marching_from_the_camera() {
    let map = fused(cfg());
    let k = intr(160, 120);
    let mut views = poses();
    views.push(look_at(
        Point3::new(1.2, 0.0, 0.3),
        Point3::new(0.8, -0.3, 0.0),
    ));
    views.push(look_at(
        Point3::new(0.9, 0.6, 0.4),
        Point3::new(1.0, 0.2, 0.3),
    ));
    let mut surfaces = 0;
    for (i, pose) in views.iter().enumerate() {
        let img = map.render_depth(pose, &k);
        let o = Point3::from(pose.translation.vector);
        // The renderer's direction arithmetic: R (x, y, 1) / norm as
        // R_0 x + (R_1 y + R_2).
        let r = pose.rotation.to_rotation_matrix();
        let r = r.matrix();
        for v in 0..k.height {
            for u in 0..k.width {
                let dc = k.pixel_ray(u, v);
                let n = dc.norm();
                let ray = nbv_core::Ray {
                    origin: o,
                    dir: (r.column(0) * dc.x + (r.column(1) * dc.y + r.column(2))) * (1.0 / n),
                };
                let want = map
                    .surface_along(&ray, k.max_range * n)
                    .map_or(0.0, |t| (t / n) as f32);
                let got = img.data[v * k.width + u];
                assert!(
                    (got - want).abs() < 1e-5,
                    "view {i} pixel ({u}, {v}): range map {got}, march {want}"
                );
                surfaces += (want > 0.0) as usize;
            }
        }
    }
    assert!(surfaces > 40_000, "{surfaces} surface pixels");
}
