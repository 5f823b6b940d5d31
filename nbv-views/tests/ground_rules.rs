//! The derived maps' region rules are one rule: M2D, MU, M2D^e and M'3D of
//! the dense reference map and of a TSDF volume holding the same voxel
//! states are equal, with free regions (the body now: empty whatever was
//! observed) and blind regions (what the body swept: unknown counts as
//! empty, observed occupied still counts) of every kind, turned and
//! overlapping observed and unknown voxels (the dense map once ignored
//! blind regions).
#![allow(clippy::unwrap_used)]

use nalgebra::{Point2, Point3, Vector2};
use nbv_core::{Aabb, FreeRegion, GroundMapParams, RobotRegions, VolumeMap, VoxelState};
use nbv_views::DenseStateMap;

/// Occupied posts and a wall, unknown in a band and behind the wall,
/// empty elsewhere.
fn world(c: &Point3<f64>) -> VoxelState {
    let post = |x: f64, y: f64| (c.x - x).hypot(c.y - y) < 0.08 && c.z < 0.6;
    if post(0.6, 0.5) || post(1.3, -0.2) || (c.x > 1.6 && c.x < 1.66) {
        VoxelState::Occupied
    } else if c.x > 1.66 || (c.y > 0.3 && c.y < 0.45 && c.z < 0.5) {
        VoxelState::Unknown
    } else {
        VoxelState::Empty
    }
}

#[test]
fn dense_and_tsdf_maps_apply_the_same_region_rule() {
    let bounds = Aabb::new(Point3::new(0.0, -0.8, -0.1), Point3::new(2.0, 0.8, 1.0)).unwrap();
    let vs = 0.02;
    let dense = DenseStateMap::from_fn(bounds, vs, world).unwrap();
    let mut tsdf =
        nbv_tsdf::TsdfVolume::new(nbv_tsdf::TsdfConfig::with_bounds(bounds, vs, 3.0)).unwrap();
    let d = tsdf.dims();
    assert_eq!(d, dense.dims());
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                let c = tsdf.voxel_center(i as i64, j as i64, k as i64);
                let (tsdf_value, weight) = match world(&c) {
                    VoxelState::Unknown => continue,
                    VoxelState::Occupied => (-1000, 1),
                    VoxelState::Empty => (1000, 1),
                };
                tsdf.set_voxel(
                    i,
                    j,
                    k,
                    nbv_tsdf::Voxel {
                        tsdf: tsdf_value,
                        weight,
                    },
                );
            }
        }
    }
    let turned = |x: f64, y: f64, yaw: f64| FreeRegion::OrientedBox {
        center: Point2::new(x, y),
        yaw,
        half: Vector2::new(0.25, 0.1),
        z_min: 0.0,
        z_max: 3.0,
    };
    let p = GroundMapParams::default();
    let cases = [
        RobotRegions::none(),
        RobotRegions {
            free: vec![turned(0.6, 0.45, 0.4)],
            blind: Vec::new(),
        },
        RobotRegions {
            blind: vec![
                turned(0.6, 0.45, 0.4),
                turned(1.3, -0.2, -1.0),
                FreeRegion::Cylinder {
                    center: Point2::new(1.75, 0.0),
                    radius: 0.2,
                    z_min: 0.0,
                    z_max: 0.5,
                },
            ],
            free: vec![FreeRegion::Box(
                Aabb::new(Point3::new(0.2, -0.6, 0.0), Point3::new(0.4, -0.4, 0.7)).unwrap(),
            )],
        },
    ];
    let mut counts = Vec::new();
    for r in &cases {
        let (a, b) = (
            dense.ground_maps(&p, r).unwrap(),
            tsdf.ground_maps(&p, r).unwrap(),
        );
        assert_eq!(a, b, "ground maps differ for {r:?}");
        let (a, b) = (
            dense.collision_grid(&p, r).unwrap(),
            tsdf.collision_grid(&p, r).unwrap(),
        );
        assert_eq!(a, b, "collision grids differ for {r:?}");
        counts.push((dense.ground_maps(&p, r).unwrap().m2d.count(), a.count()));
    }
    // The regions change the maps: a free region frees the post under it,
    // blind regions free unknown cells but keep the observed posts.
    assert!(
        counts[1].0 < counts[0].0 && counts[2].0 < counts[0].0,
        "{counts:?}"
    );
    let g = dense.ground_maps(&p, &cases[2]).unwrap();
    assert!(
        *g.m2d.at_world(0.6, 0.5).unwrap(),
        "an observed post under a blind region"
    );
    assert!(*g.m2d.at_world(1.3, -0.2).unwrap());
    let g1 = dense.ground_maps(&p, &cases[1]).unwrap();
    assert!(
        !*g1.m2d.at_world(0.6, 0.5).unwrap(),
        "a post under a free region"
    );
}
