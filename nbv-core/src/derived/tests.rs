//! The provided derived maps on small maps given by their voxel states
//! alone (the four required methods), against counts written from the
//! definitions.

use super::*;
use crate::geom::Ray;
use crate::grid::FreeRegion;
use crate::voxel::{RayHit, RayStop, StopRule};

/// A map of `dims` voxels of `voxel` metres from `origin` whose states are
/// `f(i, j, k)`: only the required methods.
struct Fn3<F> {
    origin: Point3<f64>,
    voxel: f64,
    dims: [usize; 3],
    f: F,
}

impl<F: Fn([usize; 3]) -> VoxelState + Sync> VolumeMap for Fn3<F> {
    fn voxel_size(&self) -> f64 {
        self.voxel
    }
    fn bounds(&self) -> Aabb {
        Aabb {
            min: self.origin,
            max: self.origin + Vector3::from(self.dims.map(|n| n as f64)) * self.voxel,
        }
    }
    fn state(&self, p: Point3<f64>) -> VoxelState {
        let mut v = [0usize; 3];
        for a in 0..3 {
            let f = ((p[a] - self.origin[a]) / self.voxel).floor();
            if !(f >= 0.0 && f < self.dims[a] as f64) {
                return VoxelState::Unknown;
            }
            v[a] = f as usize;
        }
        (self.f)(v)
    }
    fn cast(&self, _ray: &Ray, max_range: f64, _stop: &StopRule<'_>) -> RayHit {
        RayHit {
            distance: max_range,
            stop: RayStop::MaxRange,
        }
    }
}

fn map<F: Fn([usize; 3]) -> VoxelState + Sync>(dims: [usize; 3], f: F) -> Fn3<F> {
    Fn3 {
        origin: Point3::new(-0.3, 0.2, 0.0),
        voxel: 0.05,
        dims,
        f,
    }
}

#[test]
fn the_grid_and_voxel_states_come_from_the_required_methods() {
    let m = map([7, 5, 3], |v| {
        if v == [6, 4, 2] {
            VoxelState::Occupied
        } else {
            VoxelState::Empty
        }
    });
    assert_eq!(m.voxel_dims(), [7, 5, 3]);
    assert_eq!(m.voxel_state([6, 4, 2]), VoxelState::Occupied);
    assert_eq!(m.voxel_state([5, 4, 2]), VoxelState::Empty);
    assert_eq!(m.voxel_state([7, 0, 0]), VoxelState::Unknown, "outside");
    assert_eq!(center_range(0.0, 1.0, 10, 2.5, 4.5), 2..5);
    assert_eq!(center_range(0.0, 1.0, 10, 2.6, 2.9), 0..0);
}

/// One occupied column, one unknown column and one unknown voxel above an
/// occupied one, at 0.05 m voxels and cells: M2D, MU and M'3D by hand.
#[test]
fn ground_maps_and_collision_grid_follow_the_rules() {
    let p = GroundMapParams {
        cell: 0.05,
        z_min: 0.05,
        z_max: 0.2,
        dilation: 0,
        z_low: 0.05, // no low-obstacle layer here; see the next test
    };
    // z centres 0.025, 0.075, ... : voxels k = 1..=3 count.
    let m = map([6, 4, 6], |[i, j, k]| match (i, j, k) {
        (1, 1, 2) => VoxelState::Occupied,
        (3, 1, 1..=4) => VoxelState::Unknown,
        (4, 2, 3) => VoxelState::Unknown,
        (4, 2, 2) => VoxelState::Occupied,
        (5, 3, 0) | (5, 3, 5) => VoxelState::Unknown, // below / above the band
        _ => VoxelState::Empty,
    });
    let none = RobotRegions::none();
    let g = m.ground_maps(&p, &none).unwrap();
    let set = |grid: &Grid2D<bool>| {
        let mut v: Vec<_> = (0..grid.height)
            .flat_map(|j| (0..grid.width).map(move |i| (i, j)))
            .filter(|&(i, j)| grid.data[grid.index(i, j)])
            .collect();
        v.sort();
        v
    };
    assert_eq!((g.m2d.width, g.m2d.height), (6, 4));
    assert_eq!(set(&g.m2d), vec![(1, 1), (3, 1), (4, 2)]);
    assert_eq!(
        set(&g.mu),
        vec![(3, 1)],
        "(4, 2) also holds an occupied voxel"
    );
    let c = m.collision_grid(&p, &none).unwrap();
    assert_eq!(c.dims, [6, 4, 3]);
    let mut occ = Vec::new();
    for k in 0..3 {
        for j in 0..4 {
            for i in 0..6 {
                if c.occupied(i, j, k) {
                    occ.push((i, j, k));
                }
            }
        }
    }
    // Voxel k has centre 0.05 k + 0.025: cell floor((z - 0.05) / 0.05) = k - 1.
    assert_eq!(
        occ,
        vec![
            (3, 1, 0),
            (1, 1, 1),
            (3, 1, 1),
            (4, 2, 1),
            (3, 1, 2),
            (4, 2, 2)
        ]
    );
    // The body over the occupied column frees it; a swept region frees only
    // the unknown voxel of (4, 2), not the occupied one.
    let cube = |i: usize, j: usize| {
        FreeRegion::Box(Aabb {
            min: Point3::new(-0.3 + 0.05 * i as f64, 0.2 + 0.05 * j as f64, 0.0),
            max: Point3::new(-0.25 + 0.05 * i as f64, 0.25 + 0.05 * j as f64, 0.3),
        })
    };
    let r = RobotRegions {
        free: vec![cube(1, 1)],
        blind: vec![cube(4, 2), cube(3, 1)],
    };
    let g = m.ground_maps(&p, &r).unwrap();
    assert_eq!(set(&g.m2d), vec![(4, 2)]);
    assert!(set(&g.mu).is_empty());
    assert_eq!(m.collision_grid(&p, &r).unwrap().count(), 1);
}

/// The low-obstacle layer `[z_low, z_min)` by hand: an occupied voxel in it
/// sets M2D and M'3D (not MU), an unknown one sets nothing, a voxel under
/// `z_low` nothing; M'3D gains whole cells below `z_min` down to `z_low`;
/// `z_low >= z_min` is the paper's maps.
#[test]
fn the_low_layer_sees_observed_obstacles_only() {
    let p = GroundMapParams {
        cell: 0.05,
        z_min: 0.15,
        z_max: 0.3,
        dilation: 0,
        z_low: 0.05,
    };
    // z centres 0.025, 0.075, 0.125, 0.175, ...: k = 1, 2 in the layer,
    // k = 3..=5 in the band.
    let m = map([5, 2, 7], |[i, j, k]| match (i, j, k) {
        (0, 0, 1) => VoxelState::Occupied, // a 10 cm step
        (1, 0, 2) => VoxelState::Unknown,  // unseen, in the layer
        (2, 0, 0) => VoxelState::Occupied, // under z_low (the floor)
        (3, 0, 2) | (3, 0, 4) => VoxelState::Occupied,
        (4, 0, 2) => VoxelState::Occupied, // with an unknown voxel above
        (4, 0, 3) => VoxelState::Unknown,
        _ => VoxelState::Empty,
    });
    let none = RobotRegions::none();
    let g = m.ground_maps(&p, &none).unwrap();
    let row = |grid: &Grid2D<bool>| (0..5).map(|i| grid.data[i]).collect::<Vec<_>>();
    assert_eq!(row(&g.m2d), vec![true, false, false, true, true]);
    assert_eq!(row(&g.mu), vec![false; 5], "an observed obstacle is known");
    let c = m.collision_grid(&p, &none).unwrap();
    assert!((c.origin.z - 0.05).abs() < 1e-12);
    assert_eq!(c.dims, [5, 2, 5]);
    // M'3D keeps the band's cells: a layer from 0.04 adds three whole cells
    // below z_min, not a grid shifted to start at 0.04.
    let q = GroundMapParams {
        z_low: 0.04,
        ..p.clone()
    };
    assert!(q.collision_floor().abs() < 1e-12);
    let mut occ = Vec::new();
    for k in 0..5 {
        for i in 0..5 {
            if c.occupied(i, 0, k) {
                occ.push((i, k));
            }
        }
    }
    // Cell k holds voxel centres in [0.05 + 0.05 k, 0.1 + 0.05 k).
    assert_eq!(occ, vec![(0, 0), (3, 1), (4, 1), (4, 2), (3, 3)]);
    // Off: the paper's maps see only the band.
    let paper = GroundMapParams {
        z_low: 0.15,
        ..p.clone()
    };
    let g = m.ground_maps(&paper, &none).unwrap();
    assert_eq!(row(&g.m2d), vec![false, false, false, true, true]);
    assert_eq!(row(&g.mu), vec![false, false, false, false, true]);
    assert!((m.collision_grid(&paper, &none).unwrap().origin.z - 0.15).abs() < 1e-12);
    // The body frees a step it stands on.
    let body = RobotRegions {
        free: vec![FreeRegion::Box(Aabb {
            min: Point3::new(-0.3, 0.2, 0.0),
            max: Point3::new(-0.25, 0.25, 0.3),
        })],
        blind: Vec::new(),
    };
    assert!(!m.ground_maps(&p, &body).unwrap().m2d.data[0]);
    let nan = GroundMapParams {
        z_low: f64::NAN,
        ..p.clone()
    };
    assert!(matches!(
        m.ground_maps(&nan, &none),
        Err(MapError::InvalidParameter { .. })
    ));
}

#[test]
fn bad_parameters_and_regions_are_errors() {
    let m = map([4, 4, 4], |_| VoxelState::Empty);
    let bad = GroundMapParams {
        cell: 0.0,
        ..GroundMapParams::default()
    };
    let none = RobotRegions::none();
    assert!(matches!(
        m.ground_maps(&bad, &none),
        Err(MapError::InvalidParameter { .. })
    ));
    assert!(matches!(
        m.collision_grid(&bad, &none),
        Err(MapError::InvalidParameter { .. })
    ));
    let r = RobotRegions {
        free: vec![],
        blind: vec![FreeRegion::Cylinder {
            center: Point2::new(f64::NAN, 0.0),
            radius: 1.0,
            z_min: 0.0,
            z_max: 1.0,
        }],
    };
    let p = GroundMapParams::default();
    assert!(matches!(
        m.ground_maps(&p, &r),
        Err(MapError::InvalidParameter { .. })
    ));
    let tiny = GroundMapParams {
        cell: 1e-6,
        ..GroundMapParams::default()
    };
    assert!(matches!(
        m.ground_maps(&tiny, &none),
        Err(MapError::Memory(_))
    ));
    assert!(matches!(
        m.collision_grid(&tiny, &none),
        Err(MapError::Memory(_))
    ));
}

#[test]
fn unknown_in_sphere_counts_centres_strictly_inside() {
    // All unknown: the count is the number of centres inside.
    let m = map([20, 20, 20], |_| VoxelState::Unknown);
    let c = Point3::new(0.2, 0.7, 0.5);
    let r = 0.17;
    let mut want = 0;
    for k in 0..20 {
        for j in 0..20 {
            for i in 0..20 {
                if (voxel_center(&m.origin, 0.05, [i, j, k]) - c).norm() < r {
                    want += 1;
                }
            }
        }
    }
    assert!(want > 100);
    assert_eq!(m.unknown_in_sphere(c, r), want);
    assert_eq!(m.unknown_in_sphere(c, 0.0), 0);
    assert_eq!(m.unknown_in_sphere(Point3::new(f64::NAN, 0.0, 0.0), 1.0), 0);
    let empty = map([20, 20, 20], |_| VoxelState::Empty);
    assert_eq!(empty.unknown_in_sphere(c, r), 0);
}

/// Every unknown voxel with its centre in the sphere lies, cube and pad,
/// in a box; with face-neighbour entry the hidden inside of an unknown
/// ball (a whole 8^3 block of it) is left out.
#[test]
fn the_unknown_cover_holds_the_unknown_voxels_of_the_sphere() {
    // Ball of 10 voxels around the corner shared by blocks 1 and 2 (voxel
    // coordinate 20): block 2's voxels 16..24 and their neighbours are
    // all inside it.
    let origin = Point3::new(-0.3, 0.2, 0.0);
    let ball = origin + Vector3::repeat(20.0 * 0.05);
    let m = map([40, 40, 40], |v| {
        if (voxel_center(&origin, 0.05, v) - ball).norm() < 0.5 {
            VoxelState::Unknown
        } else {
            VoxelState::Empty
        }
    });
    let sphere = Sphere {
        center: ball,
        radius: 0.6,
    };
    let (mut any, mut face) = (Vec::new(), Vec::new());
    m.unknown_cover(&sphere, &mut any);
    unknown_cover(&m, &sphere, RayEntry::FaceNeighbours, &mut face);
    assert!(!any.is_empty() && !face.is_empty());
    let inside = |boxes: &[Aabb], v: [usize; 3]| {
        let lo = voxel_center(&origin, 0.05, v) - Vector3::repeat(0.026);
        let hi = voxel_center(&origin, 0.05, v) + Vector3::repeat(0.026);
        boxes.iter().any(|b| b.contains(&lo) && b.contains(&hi))
    };
    let (mut hidden, mut shell) = (0, 0);
    for k in 0..40 {
        for j in 0..40 {
            for i in 0..40 {
                let v = [i, j, k];
                if m.voxel_state(v) != VoxelState::Unknown {
                    continue;
                }
                assert!(sphere.contains(&voxel_center(&origin, 0.05, v)));
                assert!(inside(&any, v), "{v:?}");
                if inside(&face, v) {
                    shell += 1;
                } else {
                    assert!(!enterable(&m, v, &sphere), "{v:?}");
                    hidden += 1;
                }
            }
        }
    }
    assert!(shell > 0 && hidden >= 512, "shell {shell}, hidden {hidden}");
    m.unknown_cover(
        &Sphere {
            center: ball,
            radius: f64::NAN,
        },
        &mut any,
    );
    assert!(any.is_empty());
}

#[test]
fn merging_keeps_the_union_and_joins_only_exact_neighbours() {
    let vb = |lo, hi| VoxelBox { lo, hi };
    let boxes = vec![
        vb([0, 0, 0], [7, 7, 7]),
        vb([8, 0, 0], [15, 7, 7]),
        vb([16, 0, 0], [20, 7, 7]), // abuts: joins the row
        vb([24, 0, 0], [31, 7, 7]), // a gap: stays
        vb([0, 8, 0], [7, 15, 7]),
        vb([8, 8, 0], [15, 14, 7]), // other y extent: stays
    ];
    let x = merge_voxel_boxes(boxes.clone(), 0);
    assert_eq!(
        x,
        vec![
            vb([0, 0, 0], [20, 7, 7]),
            vb([24, 0, 0], [31, 7, 7]),
            vb([0, 8, 0], [7, 15, 7]),
            vb([8, 8, 0], [15, 14, 7]),
        ]
    );
    let xy = merge_voxel_boxes(x, 1);
    assert_eq!(
        xy.len(),
        4,
        "no two boxes share x and z extents and abut in y"
    );
    let col = merge_voxel_boxes(vec![vb([0, 0, 0], [7, 7, 7]), vb([0, 8, 0], [7, 15, 7])], 1);
    assert_eq!(col, vec![vb([0, 0, 0], [7, 15, 7])]);
    let stack = merge_voxel_boxes(vec![vb([0, 0, 0], [7, 7, 7]), vb([0, 0, 8], [7, 7, 15])], 2);
    assert_eq!(stack, vec![vb([0, 0, 0], [7, 7, 15])]);
    // The union, voxel by voxel.
    let inside = |bs: &[VoxelBox], p: [usize; 3]| {
        bs.iter()
            .any(|b| (0..3).all(|a| b.lo[a] <= p[a] && p[a] <= b.hi[a]))
    };
    let merged = merge_voxel_boxes(merge_voxel_boxes(merge_voxel_boxes(boxes.clone(), 0), 1), 2);
    for x in 0..34 {
        for y in 0..17 {
            for z in 0..9 {
                assert_eq!(inside(&boxes, [x, y, z]), inside(&merged, [x, y, z]));
            }
        }
    }
}
