//! `TsdfVolume`'s overrides of the derived maps (M2D, MU, frontier, M2D^e,
//! M'3D, the unknown count and the unknown cover) give exactly what the
//! provided versions of `nbv_core::derived` give on the same voxels: the
//! provided ones run on a view of the volume that answers the four
//! required methods only (`state` voxel by voxel, no block summaries).
//! Random maps (unallocated, allocated-unknown, all-empty and mixed
//! blocks, grids cut mid-block, an origin off the cell lattice), random
//! map parameters, free and blind regions of every kind and random
//! spheres (proptest), and a fused scene.
#![allow(clippy::unwrap_used)]

mod common;

use common::{frame, intr, look_at, Shape};
use nbv_core::derived::{self, RayEntry};
use nbv_core::nalgebra::{Point2, Point3, Vector2, Vector3};
use nbv_core::{
    Aabb, FreeRegion, Fusion, GroundMapParams, Ray, RayHit, RobotRegions, Sphere, StopRule,
    VolumeMap, VoxelState,
};
use nbv_tsdf::{TsdfConfig, TsdfVolume, Voxel};
use proptest::prelude::*;
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// The volume seen through the four required methods only: every other
/// method is the provided one.
struct Provided<'a>(&'a TsdfVolume);

impl VolumeMap for Provided<'_> {
    fn voxel_size(&self) -> f64 {
        self.0.voxel_size()
    }
    fn bounds(&self) -> Aabb {
        self.0.bounds()
    }
    fn state(&self, p: Point3<f64>) -> VoxelState {
        self.0.state(p)
    }
    fn cast(&self, ray: &Ray, max_range: f64, stop: &StopRule<'_>) -> RayHit {
        self.0.cast(ray, max_range, stop)
    }
}

/// A random map of 0.02 m voxels over a box that ends mid-block, from an
/// origin off the 0.05 m cell lattice: per block unallocated, allocated
/// but unknown, all empty, or mixed at a density of its own.
fn random_map(rng: &mut StdRng) -> TsdfVolume {
    let o = Point3::new(-0.37, 0.113, -0.05);
    let b = Aabb::new(o, o + Vector3::new(0.61, 0.47, 0.93)).unwrap();
    let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, 0.02, 2.0)).unwrap();
    let d = map.dims();
    let nb = d.map(|n| n.div_ceil(8));
    let empty = Voxel {
        tsdf: 1000,
        weight: 2,
    };
    for bk in 0..nb[2] {
        for bj in 0..nb[1] {
            for bi in 0..nb[0] {
                let kind = rng.random_range(0..5);
                if kind == 0 {
                    continue;
                }
                let (p_unknown, p_occ) = (rng.random::<f64>() * 0.5, rng.random::<f64>() * 0.2);
                for k in bk * 8..(bk * 8 + 8).min(d[2]) {
                    for j in bj * 8..(bj * 8 + 8).min(d[1]) {
                        for i in bi * 8..(bi * 8 + 8).min(d[0]) {
                            let r: f64 = rng.random();
                            let v = match kind {
                                1 => Voxel::default(),
                                2 => empty,
                                _ if r < p_unknown => Voxel::default(),
                                _ if r < p_unknown + p_occ => Voxel {
                                    tsdf: -700,
                                    weight: 1,
                                },
                                _ => Voxel { tsdf: 0, weight: 3 },
                            };
                            map.set_voxel(i, j, k, v);
                        }
                    }
                }
            }
        }
    }
    map
}

/// A random region of one of the three kinds, somewhere over the map.
fn random_region(rng: &mut StdRng, b: &Aabb) -> FreeRegion {
    let at = |rng: &mut StdRng, a: usize| b.min[a] + rng.random::<f64>() * (b.max[a] - b.min[a]);
    let (z0, z1) = (at(rng, 2), at(rng, 2));
    let (z_min, z_max) = (z0.min(z1), z0.max(z1) + 0.1);
    let center = Point2::new(at(rng, 0), at(rng, 1));
    match rng.random_range(0..3) {
        0 => FreeRegion::Cylinder {
            center,
            radius: rng.random::<f64>() * 0.2,
            z_min,
            z_max,
        },
        1 => {
            let c = Point3::new(center.x, center.y, z_min);
            let h = Vector3::new(rng.random(), rng.random(), 0.0) * 0.15;
            FreeRegion::Box(Aabb {
                min: c - h,
                max: c + h + Vector3::new(0.0, 0.0, z_max - z_min),
            })
        }
        _ => FreeRegion::OrientedBox {
            center,
            yaw: rng.random::<f64>() * 6.3 - 3.15,
            half: Vector2::new(rng.random(), rng.random()) * 0.15,
            z_min,
            z_max,
        },
    }
}

/// The same map, or the same error (`MapError` has no `PartialEq`: its
/// causes have none; their `Debug` shows every field).
#[track_caller]
fn assert_same_result<T: PartialEq + std::fmt::Debug>(
    a: &Result<T, nbv_core::MapError>,
    b: &Result<T, nbv_core::MapError>,
    what: &str,
) {
    match (a, b) {
        (Ok(x), Ok(y)) => assert_eq!(x, y, "{what}"),
        (Err(x), Err(y)) => assert_eq!(format!("{x:?}"), format!("{y:?}"), "{what}"),
        _ => panic!("{what}: {a:?} vs {b:?}"),
    }
}

/// Every derived map of `map` under `p` and `regions`, and the unknown
/// count and cover of `sphere`, by the override and by the provided
/// version.
fn assert_same(map: &TsdfVolume, p: &GroundMapParams, regions: &RobotRegions, sphere: &Sphere) {
    let slow = Provided(map);
    assert_eq!(slow.voxel_dims(), map.dims());
    let g = map.ground_maps(p, regions);
    assert_same_result(
        &g,
        &slow.ground_maps(p, regions),
        &format!("M2D / MU / M2D^e, {p:?}"),
    );
    let c = map.collision_grid(p, regions);
    assert_same_result(
        &c,
        &slow.collision_grid(p, regions),
        &format!("M'3D, {p:?}"),
    );
    assert_eq!(
        map.unknown_in_sphere(sphere.center, sphere.radius),
        slow.unknown_in_sphere(sphere.center, sphere.radius),
        "unknown voxels in {sphere:?}"
    );
    let (mut fast, mut want) = (Vec::new(), Vec::new());
    map.unknown_cover(sphere, &mut fast);
    derived::unknown_cover(&slow, sphere, RayEntry::FaceNeighbours, &mut want);
    assert_eq!(fast, want, "unknown cover of {sphere:?}");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(40))]

    #[test]
    fn overrides_equal_the_provided_derived_maps(
        seed in any::<u64>(),
        cell in prop::sample::select(vec![0.02, 0.03, 0.05, 0.07]),
        z in (-0.1f64..0.5, 0.05f64..0.6),
        low in -0.1f64..0.4,
        dilation in 0usize..3,
        free in 0usize..3,
        blind in 0usize..5,
        radius in 0.01f64..0.4,
    ) {
        let mut rng = StdRng::seed_from_u64(seed);
        let map = random_map(&mut rng);
        let b = map.bounds();
        // The low-obstacle layer from `z.0 - low` (off when low <= 0).
        let p = GroundMapParams { cell, z_min: z.0, z_max: z.0 + z.1, dilation, z_low: z.0 - low };
        let regions = RobotRegions {
            free: (0..free).map(|_| random_region(&mut rng, &b)).collect(),
            blind: (0..blind).map(|_| random_region(&mut rng, &b)).collect(),
        };
        let c = Point3::from(b.min.coords + b.extent().component_mul(&Vector3::new(
            rng.random(), rng.random(), rng.random())));
        assert_same(&map, &p, &regions, &Sphere { center: c, radius });
        // Voxel states by index (one past the grid included), both ways.
        let slow = Provided(&map);
        let d = map.dims();
        for _ in 0..200 {
            let v = [0, 1, 2].map(|a| rng.random_range(0..d[a] + 1));
            prop_assert_eq!(map.voxel_state(v), slow.voxel_state(v), "{:?}", v);
        }
    }
}

/// Invalid parameters and regions, and degenerate spheres, give the same
/// answers both ways.
#[test]
fn overrides_and_provided_versions_agree_on_bad_input() {
    let mut rng = StdRng::seed_from_u64(7);
    let map = random_map(&mut rng);
    let slow = Provided(&map);
    let ok = GroundMapParams::default();
    let nan_region = RobotRegions {
        free: Vec::new(),
        blind: vec![FreeRegion::Cylinder {
            center: Point2::new(f64::NAN, 0.0),
            radius: 0.1,
            z_min: 0.0,
            z_max: 1.0,
        }],
    };
    let none = RobotRegions::none();
    for (p, r) in [
        (
            GroundMapParams {
                cell: 0.0,
                ..ok.clone()
            },
            &none,
        ),
        (
            GroundMapParams {
                z_min: 1.0,
                z_max: 0.5,
                ..ok.clone()
            },
            &none,
        ),
        (
            GroundMapParams {
                cell: 1e-6,
                ..ok.clone()
            },
            &none,
        ),
        (ok.clone(), &nan_region),
    ] {
        let fast = map.ground_maps(&p, r);
        assert!(fast.is_err(), "{p:?}");
        assert_same_result(&fast, &slow.ground_maps(&p, r), "ground maps");
        assert_same_result(
            &map.collision_grid(&p, r),
            &slow.collision_grid(&p, r),
            "collision grid",
        );
    }
    for s in [
        Sphere {
            center: Point3::new(f64::NAN, 0.0, 0.0),
            radius: 0.2,
        },
        Sphere {
            center: Point3::origin(),
            radius: 0.0,
        },
        Sphere {
            center: Point3::new(5.0, 5.0, 5.0),
            radius: 0.3,
        },
    ] {
        assert_same(&map, &ok, &none, &s);
    }
}

/// A fused scene (walls, a box and a ball seen from three poses) with the
/// robot's regions: the overrides equal the provided versions, and the
/// maps are not trivial.
#[test]
fn overrides_equal_the_provided_derived_maps_on_a_fused_scene() {
    let b = Aabb::new(Point3::new(-0.3, -1.0, 0.0), Point3::new(1.8, 1.0, 1.0)).unwrap();
    let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, 0.02, 3.0)).unwrap();
    let scene = [
        Shape::Plane {
            p: Point3::new(1.5, 0.0, 0.0),
            n: -Vector3::x(),
        },
        Shape::Plane {
            p: Point3::new(0.0, 0.0, 0.0),
            n: Vector3::z(),
        },
        Shape::Box {
            min: Point3::new(0.8, -0.5, 0.0),
            max: Point3::new(1.1, -0.2, 0.4),
        },
        Shape::Sphere {
            c: Point3::new(1.0, 0.3, 0.5),
            r: 0.15,
        },
    ];
    let k = intr(160, 120);
    for (eye, at) in [
        ([0.0, 0.0, 0.6], [1.5, 0.0, 0.3]),
        ([0.1, 0.5, 0.7], [1.2, -0.3, 0.2]),
        ([0.0, -0.5, 0.5], [1.0, 0.4, 0.3]),
    ] {
        let f = frame(&scene, look_at(Point3::from(eye), Point3::from(at)), &k);
        map.integrate(&f).unwrap();
    }
    let regions = RobotRegions {
        free: vec![FreeRegion::Cylinder {
            center: Point2::new(0.0, 0.0),
            radius: 0.2,
            z_min: 0.0,
            z_max: 1.0,
        }],
        blind: vec![FreeRegion::OrientedBox {
            center: Point2::new(0.95, -0.35),
            yaw: 0.6,
            half: Vector2::new(0.3, 0.08),
            z_min: 0.1,
            z_max: 0.7,
        }],
    };
    let p = GroundMapParams::default();
    let g = map.ground_maps(&p, &regions).unwrap();
    assert!(g.m2d.count() > 0 && g.mu.count() > 0 && !g.frontier.is_empty());
    for (c, r) in [([1.0, 0.3, 0.5], 0.3), ([1.7, 0.9, 0.9], 0.5)] {
        let sphere = Sphere {
            center: Point3::from(c),
            radius: r,
        };
        assert!(map.unknown_in_sphere(sphere.center, r) > 100);
        assert_same(&map, &p, &regions, &sphere);
        assert_same(&map, &p, &RobotRegions::none(), &sphere);
    }
}
