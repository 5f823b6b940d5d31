//! Derived maps (Section III-C, III-E) against brute-force definitions that
//! read every voxel through `state`, on a fused scene with free and blind
//! regions (the rule written out here, not through `FreeRegion`), and
//! a hand-built map with known cells.
#![allow(clippy::unwrap_used)]

mod common;

use common::{frame, intr, look_at, Shape};
use nbv_core::nalgebra::{Point2, Point3, Vector3};
use nbv_core::{Aabb, FreeRegion, Fusion, GroundMapParams, RobotRegions, VolumeMap, VoxelState};
use nbv_tsdf::{TsdfConfig, TsdfVolume, Voxel};

fn fused() -> TsdfVolume {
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
        // A step 10 cm high, under Table I's z_min: only the low-obstacle
        // layer sees it.
        Shape::Box {
            min: Point3::new(1.15, -0.1, 0.0),
            max: Point3::new(1.3, 0.1, 0.1),
        },
    ];
    let k = intr(160, 120);
    for (eye, at) in [
        ([0.0, 0.0, 0.6], [1.5, 0.0, 0.3]),
        ([0.1, 0.5, 0.7], [1.2, -0.3, 0.2]),
        ([0.0, -0.5, 0.5], [1.0, 0.4, 0.3]),
    ] {
        map.integrate(&frame(
            &scene,
            look_at(Point3::from(eye), Point3::from(at)),
            &k,
        ))
        .unwrap();
    }
    map
}

fn regions() -> RobotRegions {
    RobotRegions {
        free: vec![
            FreeRegion::Cylinder {
                center: Point2::new(0.0, 0.0),
                radius: 0.2,
                z_min: 0.0,
                z_max: 1.0,
            },
            FreeRegion::Box(
                Aabb::new(Point3::new(0.3, 0.3, 0.2), Point3::new(0.6, 0.8, 0.5)).unwrap(),
            ),
        ],
        // What the body swept: over the box obstacle (observed, so it still
        // counts) and over unknown space behind it (which does not), and
        // turned so that its axis-aligned bound holds voxels it does not.
        blind: vec![
            FreeRegion::OrientedBox {
                center: Point2::new(0.95, -0.35),
                yaw: 0.6,
                half: nbv_core::nalgebra::Vector2::new(0.3, 0.08),
                z_min: 0.1,
                z_max: 0.7,
            },
            FreeRegion::Cylinder {
                center: Point2::new(1.3, 0.6),
                radius: 0.15,
                z_min: 0.0,
                z_max: 1.0,
            },
        ],
    }
}

/// Whether `c` lies in the oriented box or cylinder, written out here
/// (not through `FreeRegion::contains`).
fn inside(r: &FreeRegion, c: &Point3<f64>) -> bool {
    match *r {
        FreeRegion::OrientedBox {
            center,
            yaw,
            half,
            z_min,
            z_max,
        } => {
            let d = c.xy() - center;
            let (u, v) = (
                d.x * yaw.cos() + d.y * yaw.sin(),
                -d.x * yaw.sin() + d.y * yaw.cos(),
            );
            u.abs() <= half.x && v.abs() <= half.y && c.z >= z_min && c.z <= z_max
        }
        FreeRegion::Cylinder {
            center,
            radius,
            z_min,
            z_max,
        } => (c.xy() - center).norm() <= radius && c.z >= z_min && c.z <= z_max,
        FreeRegion::Box(b) => b.contains(c),
    }
}

/// Every voxel centre of the grid with its state: free regions count as
/// empty, unknown voxels of blind regions count as empty.
fn voxels(map: &TsdfVolume, p: &RobotRegions) -> Vec<(Point3<f64>, VoxelState)> {
    let d = map.dims();
    let mut out = Vec::new();
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                let c = map.voxel_center(i as i64, j as i64, k as i64);
                let s = map.state(c);
                let s = if p.free.iter().any(|r| inside(r, &c))
                    || (s == VoxelState::Unknown && p.blind.iter().any(|r| inside(r, &c)))
                {
                    VoxelState::Empty
                } else {
                    s
                };
                out.push((c, s));
            }
        }
    }
    out
}

/// The rule of the derived maps, written out here: an unknown or occupied
/// voxel with its centre in `[z_min, z_max]`, or an occupied one in the
/// low-obstacle layer `[z_low, z_min)`.
fn counts(p: &GroundMapParams, c: &Point3<f64>, s: VoxelState) -> bool {
    match s {
        VoxelState::Empty => false,
        VoxelState::Unknown => c.z >= p.z_min && c.z <= p.z_max,
        VoxelState::Occupied => c.z >= p.z_low.min(p.z_min) && c.z <= p.z_max,
    }
}

#[test]
fn ground_maps_match_their_definition() {
    let map = fused();
    let (p, r) = (GroundMapParams::default(), regions());
    let g = map.ground_maps(&p, &r).unwrap();
    let (w, h) = (g.m2d.width, g.m2d.height);
    let mut unk = vec![false; w * h];
    let mut occ = vec![false; w * h];
    for (c, s) in voxels(&map, &r) {
        if !counts(&p, &c, s) {
            continue;
        }
        let (i, j) = g.m2d.cell_of(c.x, c.y).unwrap();
        match s {
            VoxelState::Unknown => unk[j * w + i] = true,
            VoxelState::Occupied => occ[j * w + i] = true,
            VoxelState::Empty => {}
        }
    }
    let m2d: Vec<bool> = (0..w * h).map(|c| unk[c] || occ[c]).collect();
    let mu: Vec<bool> = (0..w * h).map(|c| unk[c] && !occ[c]).collect();
    assert_eq!(g.m2d.data, m2d);
    assert_eq!(g.mu.data, mu);
    assert_eq!(g.m2d_e, g.m2d.dilated(p.dilation));
    // The scene has all three kinds of cells, and a frontier.
    assert!(m2d.iter().any(|&b| !b) && mu.iter().any(|&b| b) && occ.iter().any(|&b| b));
    assert!(!g.frontier.is_empty());
    // The robot's cylinder is free.
    let (ci, cj) = g.m2d.cell_of(0.0, 0.0).unwrap();
    assert!(!g.m2d.get(ci, cj).unwrap());
    // The blind regions matter both ways: the observed box obstacle under
    // the oriented box stays occupied, and unknown cells there became free.
    let (bi, bj) = g.m2d.cell_of(0.95, -0.35).unwrap();
    assert!(occ[bj * w + bi] && *g.m2d.get(bi, bj).unwrap());
    let bare = RobotRegions {
        blind: Vec::new(),
        ..r.clone()
    };
    let g0 = map.ground_maps(&p, &bare).unwrap();
    let freed = (0..w * h)
        .filter(|&c| g0.m2d.data[c] && !g.m2d.data[c])
        .count();
    assert!(freed > 0, "the blind regions freed no cell");
    // The low step is blocked and known (M2D, not MU); the paper's maps
    // (layer off) do not see it.
    let (si, sj) = g.m2d.cell_of(1.22, 0.0).unwrap();
    assert!(*g.m2d.get(si, sj).unwrap() && !*g.mu.get(si, sj).unwrap());
    let paper = GroundMapParams {
        z_low: p.z_min,
        ..p.clone()
    };
    let gp = map.ground_maps(&paper, &r).unwrap();
    assert!(
        !*gp.m2d.get(si, sj).unwrap() || *gp.mu.get(si, sj).unwrap(),
        "the step is under z_min: the paper's maps cannot know it is there"
    );
}

#[test]
fn collision_grid_matches_its_definition() {
    let map = fused();
    let (p, r) = (GroundMapParams::default(), regions());
    let cg = map.collision_grid(&p, &r).unwrap();
    let mut want = vec![false; cg.data.len()];
    for (c, s) in voxels(&map, &r) {
        if !counts(&p, &c, s) {
            continue;
        }
        // A voxel centred on the grid's top face (z = z_max exactly) lies
        // in no cell (cells are half-open).
        if let Some(ijk) = cg.cell_of(&c) {
            want[cg.index(ijk[0], ijk[1], ijk[2])] = true;
        } else {
            assert!((c.z - p.z_max).abs() < 1e-9, "voxel {c} outside M'3D");
        }
    }
    assert_eq!(cg.data, want);
    assert!(cg.count() > 0 && cg.count() < cg.data.len());
    // Three cells below z_min reach down to z_low = 0.04: the band keeps
    // the cells of the paper's grid.
    assert!(cg.origin.z.abs() < 1e-12);
}

#[test]
fn unknown_in_sphere_matches_a_count_by_state() {
    let map = fused();
    for (c, r) in [
        ([1.0, 0.3, 0.5], 0.3),
        ([0.5, 0.0, 0.3], 0.25),
        ([1.7, 0.9, 0.9], 0.5),
        ([0.9, -0.35, 0.2], 0.07),
    ] {
        let c = Point3::from(c);
        let want = voxels(&map, &RobotRegions::none())
            .iter()
            .filter(|(v, s)| *s == VoxelState::Unknown && (v - c).norm_squared() < r * r)
            .count();
        assert_eq!(map.unknown_in_sphere(c, r), want, "sphere at {c} r {r}");
    }
    assert_eq!(
        map.unknown_in_sphere(Point3::new(f64::NAN, 0.0, 0.0), 1.0),
        0
    );
    assert_eq!(map.unknown_in_sphere(Point3::origin(), -1.0), 0);
}

/// Every unknown voxel inside the sphere that a ray can enter (a face
/// neighbour empty, unknown outside the sphere, or outside the grid) lies,
/// cube and 2 % margin, in one box of `unknown_cover`; every box holds
/// such a voxel; the unknown voxels that no ray can enter are left out.
#[test]
fn unknown_cover_holds_every_unknown_voxel_of_the_sphere() {
    let map = fused();
    let vs = map.config().voxel_size;
    let mut boxes = Vec::new();
    let (mut total, mut total_sealed) = (0, 0);
    for (c, r) in [
        ([1.0, 0.3, 0.5], 0.3),
        ([0.5, 0.0, 0.3], 0.25),
        ([1.7, 0.9, 0.9], 0.5),
        ([0.9, -0.35, 0.2], 0.07),
        ([-0.3, -1.0, 0.0], 0.2),
    ] {
        let sphere = nbv_core::Sphere {
            center: Point3::from(c),
            radius: r,
        };
        map.unknown_cover(&sphere, &mut boxes);
        // By state queries: a neighbour lets a ray in when it is empty,
        // unknown outside the sphere, or outside the grid.
        let passable = |p: Point3<f64>| {
            !map.grid_bounds().contains(&p)
                || match map.state(p) {
                    VoxelState::Empty => true,
                    VoxelState::Unknown => !sphere.contains(&p),
                    VoxelState::Occupied => false,
                }
        };
        let (mut unknown, mut sealed) = (Vec::new(), Vec::new());
        for (v, s) in voxels(&map, &RobotRegions::none()) {
            if s != VoxelState::Unknown || !sphere.contains(&v) {
                continue;
            }
            let enterable = (0..3).any(|a| {
                [-vs, vs].iter().any(|&d| {
                    let mut n = v;
                    n[a] += d;
                    passable(n)
                })
            });
            if enterable {
                unknown.push(v);
            } else {
                sealed.push(v);
            }
        }
        assert_eq!(unknown.is_empty(), boxes.is_empty(), "sphere at {c:?}");
        let h = vs * 0.52;
        for v in &unknown {
            assert!(
                boxes
                    .iter()
                    .any(|b| (0..3).all(|a| b.min[a] <= v[a] - h && v[a] + h <= b.max[a])),
                "unknown voxel at {v} of the sphere at {c:?} is in no box"
            );
        }
        for b in &boxes {
            assert!(
                unknown
                    .iter()
                    .any(|v| (0..3).all(|a| b.min[a] <= v[a] && v[a] <= b.max[a])),
                "box {b:?} holds no unknown voxel of the sphere at {c:?}"
            );
        }
        total += unknown.len();
        total_sealed += sealed.len();
    }
    assert!(
        total > 1000,
        "the spheres must hold enterable unknown voxels ({total})"
    );
    assert!(
        total_sealed > 100,
        "and unknown voxels that no ray enters ({total_sealed})"
    );
    map.unknown_cover(
        &nbv_core::Sphere {
            center: Point3::new(f64::NAN, 0.0, 0.0),
            radius: 1.0,
        },
        &mut boxes,
    );
    assert!(boxes.is_empty());
}

#[test]
fn hand_built_cells() {
    let b = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.5, 1.0)).unwrap();
    let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, 0.01, 3.0)).unwrap();
    let d = map.dims();
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                map.set_voxel(
                    i,
                    j,
                    k,
                    Voxel {
                        tsdf: 32767,
                        weight: 1,
                    },
                );
            }
        }
    }
    let set = |map: &mut TsdfVolume, p: [f64; 3], v: Voxel| {
        let c = map.voxel_of(&Point3::from(p)).unwrap();
        map.set_voxel(c[0] as usize, c[1] as usize, c[2] as usize, v);
    };
    set(
        &mut map,
        [0.27, 0.12, 0.5],
        Voxel {
            tsdf: -100,
            weight: 1,
        },
    );
    set(&mut map, [0.62, 0.33, 0.4], Voxel::default());
    set(
        &mut map,
        [0.17, 0.17, 0.1],
        Voxel {
            tsdf: -100,
            weight: 1,
        },
    ); // below z_min, in the low-obstacle layer
    set(&mut map, [0.87, 0.37, 0.9], Voxel::default()); // above z_max
    let mut r = RobotRegions::none();
    // With the low-obstacle layer (the default) the voxel at 0.1 m counts,
    // blocked and known; M'3D gets three cells below z_min (down to 0.0).
    let p = GroundMapParams::default();
    let g = map.ground_maps(&p, &r).unwrap();
    assert_eq!(g.m2d.count(), 3);
    assert!(*g.m2d.get(3, 3).unwrap() && !*g.mu.get(3, 3).unwrap());
    let cg = map.collision_grid(&p, &r).unwrap();
    assert!(cg.origin.z.abs() < 1e-12);
    assert_eq!(cg.count(), 3);
    assert!(
        cg.occupied(3, 3, 2),
        "centre 0.105 m: cell floor(0.105 / 0.05)"
    );
    assert!(
        cg.occupied(5, 2, 10) && cg.occupied(12, 6, 8),
        "the band's cells, three up"
    );
    // The paper's maps (layer off) from here on.
    let mut p = GroundMapParams {
        z_low: 0.15,
        ..GroundMapParams::default()
    };
    let g = map.ground_maps(&p, &r).unwrap();
    assert_eq!((g.m2d.width, g.m2d.height), (20, 10));
    assert_eq!(g.m2d.count(), 2);
    assert!(*g.m2d.get(5, 2).unwrap() && !*g.mu.get(5, 2).unwrap());
    assert!(*g.m2d.get(12, 6).unwrap() && *g.mu.get(12, 6).unwrap());
    assert_eq!(g.mu.count(), 1);
    assert_eq!(g.frontier, vec![(12, 6)]);
    assert_eq!(g.m2d_e.count(), 26);
    let cg = map.collision_grid(&p, &r).unwrap();
    assert_eq!(cg.count(), 2);
    assert!(cg.occupied(5, 2, 7) && cg.occupied(12, 6, 5));
    // A free region over the occupied voxel removes it from both maps.
    r.free.push(FreeRegion::Cylinder {
        center: Point2::new(0.27, 0.12),
        radius: 0.02,
        z_min: 0.4,
        z_max: 0.6,
    });
    let g = map.ground_maps(&p, &r).unwrap();
    assert_eq!(g.m2d.count(), 1);
    assert_eq!(map.collision_grid(&p, &r).unwrap().count(), 1);
    // Bad parameters are errors.
    p.z_min = 2.0;
    assert!(map.ground_maps(&p, &r).is_err());
    let bad = GroundMapParams {
        cell: 0.0,
        ..Default::default()
    };
    assert!(map.collision_grid(&bad, &r).is_err());
    let tiny = GroundMapParams {
        cell: 1e-7,
        ..Default::default()
    };
    assert!(map.ground_maps(&tiny, &r).is_err());
}

/// A free or blind region with a NaN is refused by both derived maps.
#[test]
fn non_finite_regions_are_errors() {
    use nbv_core::MapError;
    let map = fused();
    let bad = FreeRegion::Cylinder {
        center: Point2::new(f64::NAN, 0.0),
        radius: 0.2,
        z_min: 0.0,
        z_max: 1.0,
    };
    for blind in [false, true] {
        let p = GroundMapParams::default();
        let mut r = RobotRegions::none();
        if blind {
            r.blind.push(bad);
        } else {
            r.free.push(bad);
        }
        assert!(matches!(
            map.ground_maps(&p, &r),
            Err(MapError::InvalidParameter { .. })
        ));
        assert!(matches!(
            map.collision_grid(&p, &r),
            Err(MapError::InvalidParameter { .. })
        ));
    }
}
