//! The collision model: shapes posed by FK, the grid test against analytic
//! cases and (proptest) never "free" where parry's exact test finds contact.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use nbv_core::VoxelGrid;
use nbv_kin::{CollisionModel, Configuration, KinWorkspace, PosedShape, RobotModel};
use parry3d_f64::query;
use parry3d_f64::shape::{Cuboid, SharedShape};
use proptest::prelude::*;

fn humanoid() -> RobotModel {
    RobotModel::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/humanoid.urdf"
    ))
    .expect("test humanoid loads")
}

fn sphere(link: usize, c: Point3<f64>, r: f64) -> PosedShape {
    PosedShape {
        link,
        pose: Isometry3::translation(c.x, c.y, c.z),
        shape: SharedShape::ball(r),
    }
}

#[test]
fn sphere_against_one_cell_analytic_clearance() {
    let mut g = VoxelGrid::new(Point3::origin(), 0.05, [20, 20, 20]).unwrap();
    g.set(10, 10, 10, true); // cell [0.5, 0.55]^3
    let m = CollisionModel::from_model(&humanoid()).unwrap();
    // Sphere centre 0.03 m from the face x = 0.5, radius 0.01: clearance 0.02.
    let s = sphere(3, Point3::new(0.47, 0.525, 0.525), 0.01);
    let c = m.check_grid(std::slice::from_ref(&s), &g);
    assert!(!c.hit);
    assert!((c.min_clearance - 0.02).abs() < 1e-9, "{}", c.min_clearance);
    assert_eq!(c.link, Some(3));
    let s = sphere(4, Point3::new(0.47, 0.525, 0.525), 0.031);
    let c = m.check_grid(&[s], &g);
    assert!(c.hit && c.min_clearance == 0.0 && c.link == Some(4));
    // Far away: nothing within the horizon.
    let s = sphere(3, Point3::new(0.1, 0.1, 0.1), 0.01);
    let c = m.check_grid(&[s], &g);
    assert!(!c.hit && c.min_clearance.is_infinite() && c.link.is_none());
}

#[test]
fn posed_shapes_follow_the_base_and_fk() {
    let model = humanoid();
    let cm = CollisionModel::from_model(&model).unwrap();
    let mut ws = KinWorkspace::default();
    let mut out = Vec::new();
    let mut cfg = Configuration::zero(&model);
    cfg.base = Isometry3::from_parts(
        Translation3::new(1.0, 2.0, 0.3),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.5),
    );
    cm.posed_shapes(&model, &cfg, &mut ws, &mut out).unwrap();
    assert_eq!(out.len(), cm.len());
    // The head cylinder: URDF z axis along the head's y after rpy (pi/2, 0, 0);
    // parry's cylinder axis (local y) must map to the URDF cylinder's z axis.
    let head = model.link_index("head").unwrap();
    let s = out.iter().find(|s| s.link == head).unwrap();
    let head_pose = cfg.base * ws.link_pose(head);
    let urdf_axis = head_pose.rotation
        * (UnitQuaternion::from_euler_angles(std::f64::consts::FRAC_PI_2, 0.0, 0.0) * Vector3::z());
    let parry_axis = s.pose.rotation * Vector3::y();
    assert!((urdf_axis - parry_axis).norm() < 1e-12);
    let centre = head_pose * Point3::new(0.0, 0.0, 0.053);
    assert!((s.pose.translation.vector - centre.coords).norm() < 1e-12);
}

#[test]
fn standing_robot_in_free_space_and_touching_a_wall() {
    let model = humanoid();
    let cm = CollisionModel::from_model(&model).unwrap();
    let mut ws = KinWorkspace::default();
    let mut out = Vec::new();
    let mut cfg = Configuration::zero(&model);
    cfg.base = Isometry3::translation(1.0, 1.0, 0.4);
    cm.posed_shapes(&model, &cfg, &mut ws, &mut out).unwrap();
    let mut g = VoxelGrid::new(Point3::origin(), 0.05, [40, 40, 20]).unwrap();
    assert!(!cm.check_grid(&out, &g).hit);
    // A wall at x = 1.05..1.10 crosses the torso's spheres (radius 0.064).
    for j in 0..40 {
        for k in 0..20 {
            g.set(21, j, k, true);
        }
    }
    let c = cm.check_grid(&out, &g);
    assert!(c.hit);
    assert_eq!(c.min_clearance, 0.0);
}

#[test]
fn self_collision_pairs() {
    let model = humanoid();
    let mut cm = CollisionModel::from_model(&model).unwrap();
    let mut ws = KinWorkspace::default();
    let cfg = Configuration::zero(&model);
    let pairs = cm.pairs_free_at(&model, &cfg, &mut ws).unwrap();
    assert!(!pairs.is_empty());
    cm.self_pairs = pairs;
    let mut out = Vec::new();
    cm.posed_shapes(&model, &cfg, &mut ws, &mut out).unwrap();
    assert_eq!(cm.self_collision(&out), None);
    // Right leg rolled inwards by 0.379 rad: the right foot (0.33 m below the
    // hip) moves 0.12 m to the left, into the left foot (2.4 cm apart at zero).
    let q = model.q_from_named([("RHipRoll", 0.379)]).unwrap();
    let cfg = Configuration {
        base: Isometry3::identity(),
        q,
    };
    cm.posed_shapes(&model, &cfg, &mut ws, &mut out).unwrap();
    assert!(cm.self_collision(&out).is_some());
}

fn arb_shape() -> impl Strategy<Value = SharedShape> {
    prop_oneof![
        (0.005f64..0.12).prop_map(SharedShape::ball),
        (0.005f64..0.1, 0.005f64..0.1, 0.005f64..0.1)
            .prop_map(|(a, b, c)| SharedShape::cuboid(a, b, c)),
        (0.005f64..0.1, 0.005f64..0.08).prop_map(|(h, r)| SharedShape::cylinder(h, r)),
        (0.005f64..0.1, 0.005f64..0.08).prop_map(|(h, r)| SharedShape::capsule_z(h, r)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, .. ProptestConfig::default() })]
    #[test]
    fn grid_test_is_never_free_where_parry_finds_contact(
        shape in arb_shape(),
        pos in (0.1f64..0.4, 0.1f64..0.4, 0.1f64..0.4),
        rot in (-3.2f64..3.2, -1.6f64..1.6, -3.2f64..3.2),
        cells in proptest::collection::vec((0usize..10, 0usize..10, 0usize..10), 1..40),
        cell in 0.03f64..0.06,
    ) {
        let mut g = VoxelGrid::new(Point3::new(0.0, 0.0, 0.0), cell, [10, 10, 10]).unwrap();
        for &(i, j, k) in &cells {
            g.set(i, j, k, true);
        }
        let pose = Isometry3::from_parts(
            Translation3::new(pos.0, pos.1, pos.2),
            UnitQuaternion::from_euler_angles(rot.0, rot.1, rot.2),
        );
        let posed = PosedShape { link: 0, pose, shape: shape.clone() };
        let cm = CollisionModel::from_model(&humanoid()).unwrap();
        let fast = cm.check_grid(&[posed], &g);
        let half = Cuboid::new(Vector3::repeat(0.5 * cell));
        let mut exact_hit = false;
        let mut exact_min = f64::INFINITY;
        for &(i, j, k) in &cells {
            let c = g.cell_center(i, j, k);
            let cp = Isometry3::translation(c.x, c.y, c.z);
            if query::intersection_test(&pose, &*shape, &cp, &half).unwrap() {
                exact_hit = true;
            }
            exact_min = exact_min.min(query::distance(&pose, &*shape, &cp, &half).unwrap());
        }
        if exact_hit {
            prop_assert!(fast.hit, "parry finds contact, the fast test says free");
        }
        // The reported clearance never exceeds the exact one (within the
        // horizon), up to GJK's convergence on curved shapes: the two sides
        // place the cell cuboids by sums that differ in the last bit, and
        // parry's distances then differ by up to about 1e-9 m (a cylinder
        // case gave 1.2e-9 m).
        if exact_min <= cm.horizon {
            prop_assert!(fast.min_clearance <= exact_min + 1e-7, "{} > {}", fast.min_clearance, exact_min);
        } else {
            prop_assert!(!fast.hit);
        }
    }
}
