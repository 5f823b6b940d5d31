//! NbvViewGenerator through the ViewGenerator trait: picks the generator by
//! behaviour, reports counts, and filters with M2D^e.
#![allow(clippy::unwrap_used)]
mod common;

use common::{aabb, prim_set};
use nbv_core::nalgebra::{Point3, Vector3};
use nbv_core::{
    Behavior, FeetPose, GroundMapParams, PlanningContext, Sphere, ViewGenerator, VolumeMap,
    VoxelState,
};
use nbv_views::{DenseStateMap, NbvViewGenerator, ViewParams, ViewsError};

#[test]
fn generates_by_behaviour_and_filters() {
    // A 4 x 4 m room, empty up to 1.2 m high, with a pillar and an unknown
    // region for x > 3; 5 cm voxels.
    let map = DenseStateMap::from_fn(aabb([0.0, 0.0, 0.0], [4.0, 4.0, 1.2]), 0.05, |p| {
        if (p.x - 1.5).abs() < 0.2 && (p.y - 2.0).abs() < 0.2 {
            VoxelState::Occupied
        } else if p.x > 3.0 {
            VoxelState::Unknown
        } else {
            VoxelState::Empty
        }
    })
    .unwrap();
    let params = GroundMapParams::default();
    let ground = map
        .ground_maps(&params, &nbv_core::RobotRegions::none())
        .unwrap();
    let collision = map
        .collision_grid(&params, &nbv_core::RobotRegions::none())
        .unwrap();
    let poi = Sphere {
        center: Point3::new(1.5, 2.0, 0.35),
        radius: 0.4,
    };
    let ctx = PlanningContext {
        map: &map,
        poi: &poi,
        feet: FeetPose::new(0.5, 0.5, 0.0),
        ground: &ground,
        collision: &collision,
        ground_params: &params,
        regions: &nbv_core::RobotRegions::none(),
    };
    let prims = prim_set();
    let generator =
        NbvViewGenerator::new(prims.clone(), prims[..5].to_vec(), ViewParams::default()).unwrap();
    let mut out = Vec::new();
    generator.generate(&ctx, Behavior::Target, &mut out);
    let c = generator.last_counts();
    assert_eq!(c.behavior, Some(Behavior::Target));
    assert_eq!(c.generated, out.len());
    assert_eq!(c.target.views, out.len());
    assert!(out.len() >= 192);
    for v in &out {
        let z = v.view.rotation * Vector3::z();
        let w = poi.center - Point3::from(v.view.translation.vector);
        assert!((w - z * w.dot(&z)).norm() < 1e-3);
    }
    ViewGenerator::<DenseStateMap>::filter(&generator, &ctx, &mut out);
    let f = generator.last_counts().filter;
    assert_eq!(f.kept, out.len());
    assert!(f.occupied > 0 && f.kept > 0, "{f:?}");
    for v in &out {
        assert_eq!(ground.m2d_e.at_world(v.feet.x, v.feet.y), Some(&false));
    }

    out.clear();
    generator.generate(&ctx, Behavior::Exploration, &mut out);
    let c = generator.last_counts();
    assert_eq!(c.behavior, Some(Behavior::Exploration));
    assert!(c.exploration.frontier_cells > 0);
    assert_eq!(c.generated, out.len());
    assert!(
        out.iter().all(|v| v.aim.x < 3.1 && v.aim.x > 2.9),
        "aims sit on the frontier x = 3"
    );
}

#[test]
fn bad_parameters_and_primitives_are_typed_errors() {
    let e = NbvViewGenerator::new(
        vec![],
        vec![],
        ViewParams {
            r_min: -1.0,
            ..Default::default()
        },
    )
    .unwrap_err();
    assert!(
        matches!(e, ViewsError::InvalidParameter { name: "r_min", .. }),
        "{e}"
    );
    let mut p = prim_set()[0];
    p.camera_in_feet.translation.vector.x = f64::NAN;
    let e = NbvViewGenerator::new(vec![], vec![p], ViewParams::default()).unwrap_err();
    assert!(
        matches!(
            e,
            ViewsError::NonFinitePrimitive {
                set: "exploration",
                ..
            }
        ),
        "{e}"
    );
}
