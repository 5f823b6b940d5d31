//! Reachability (Algorithm 1, line 20): a primitive that sweeps the body
//! through an occupied cell of M'3D is a `PrimitiveCollision`, a free one
//! goes on to the footstep planner, a walled-in goal is `WalkInfeasible`,
//! and an unknown primitive id is an error. A goal whose walking posture
//! touches a post is rejected before any footstep search; the search goes
//! around a post that only the arms meet; walks the plan-then-check path
//! accepted are accepted with the same footsteps.
#![allow(clippy::unwrap_used)]

use nalgebra::{Point2, Point3};
use nbv_core::{
    Aabb, Candidate, FeetPose, Grid2D, GroundMapParams, GroundMaps, PlanOutcome, PlanningContext,
    Poi, PrimitiveId, Ray, RayHit, RayStop, StopRule, VolumeMap, VoxelGrid, VoxelState,
};
use nbv_nao::euler::EulerSampling;
use nbv_nao::{NaoModel, NaoReachability, PrimitiveLibrary, PrimitiveParams, PrimitiveSet};
use std::f64::consts::PI;
use std::sync::{Arc, OnceLock};

/// A map that is never read by `plan` (only the grids in the context are).
struct NoMap;

impl VolumeMap for NoMap {
    fn voxel_size(&self) -> f64 {
        0.011
    }
    fn bounds(&self) -> Aabb {
        Aabb::new(Point3::origin(), Point3::new(4.0, 3.0, 1.0)).unwrap()
    }
    fn state(&self, _p: Point3<f64>) -> VoxelState {
        VoxelState::Unknown
    }
    fn cast(&self, _r: &Ray, max_range: f64, _s: &StopRule<'_>) -> RayHit {
        RayHit {
            distance: max_range,
            stop: RayStop::MaxRange,
        }
    }
}

fn reach() -> &'static NaoReachability {
    static R: OnceLock<NaoReachability> = OnceLock::new();
    R.get_or_init(|| {
        let model = NaoModel::load().unwrap();
        // A small library is enough here: a few whole-body targets.
        let mut p = PrimitiveParams::default();
        p.full = EulerSampling {
            s_alpha: PI / 6.0,
            s_beta: PI / 6.0,
            ..EulerSampling::default()
        };
        p.exploration = p.full;
        p.standard.yaw_step = PI / 4.0;
        let (lib, _) = PrimitiveLibrary::generate(&model, &p).unwrap();
        NaoReachability::new(Arc::new(model), Arc::new(lib)).unwrap()
    })
}

/// A 4 m x 3 m floor at 5 cm cells; `walls` are occupied (x0, y0, x1, y1) boxes.
fn maps(walls: &[(f64, f64, f64, f64)]) -> (GroundMaps, VoxelGrid) {
    let mut m2d = Grid2D::filled(Point2::origin(), 0.05, 80, 60, false).unwrap();
    let mut grid = VoxelGrid::new(Point3::new(0.0, 0.0, 0.15), 0.05, [80, 60, 14]).unwrap();
    for &(x0, y0, x1, y1) in walls {
        for j in 0..60 {
            for i in 0..80 {
                let c = m2d.cell_center(i, j);
                if c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1 {
                    *m2d.get_mut(i, j).unwrap() = true;
                    for k in 0..14 {
                        grid.set(i, j, k, true);
                    }
                }
            }
        }
    }
    let mu = Grid2D::like(&m2d, false);
    (GroundMaps::from_m2d_mu(m2d, mu, 2), grid)
}

fn candidate(feet: FeetPose, id: PrimitiveId) -> Candidate {
    Candidate {
        view: feet.to_isometry(),
        feet,
        primitive: id,
        aim: Point3::new(feet.x + 1.0, feet.y, 0.3),
    }
}

/// The full-set primitive whose camera goes farthest forward.
fn forward_leaner(r: &NaoReachability) -> PrimitiveId {
    r.library
        .full
        .iter()
        .max_by(|a, b| {
            a.camera_in_feet
                .translation
                .x
                .total_cmp(&b.camera_in_feet.translation.x)
        })
        .unwrap()
        .id
}

#[test]
fn free_space_is_feasible_with_a_walk_plan() {
    let r = reach();
    let (ground, grid) = maps(&[]);
    let params = GroundMapParams::default();
    let poi = Poi {
        center: Point3::new(3.0, 1.5, 0.5),
        radius: 0.5,
    };
    let ctx = PlanningContext {
        map: &NoMap,
        poi: &poi,
        feet: FeetPose::new(1.0, 1.5, 0.0),
        ground: &ground,
        collision: &grid,
        ground_params: &params,
        regions: &nbv_core::RobotRegions::none(),
    };
    let id = forward_leaner(r);
    let a = r
        .plan(&ctx, &candidate(FeetPose::new(2.0, 1.5, 0.0), id))
        .unwrap();
    match a.outcome {
        PlanOutcome::Feasible(p) => {
            assert_eq!(p.primitive, id);
            assert!(p.footsteps.steps.len() >= 2, "1 m walk needs steps");
            assert_eq!(p.feet_goal, FeetPose::new(2.0, 1.5, 0.0));
        }
        other => panic!("expected feasible, got {other:?}"),
    }
    assert!(a.collision_s >= 0.0 && a.walk_plan_s > 0.0);
}

#[test]
fn a_box_in_front_of_the_leaning_camera_is_a_primitive_collision() {
    let r = reach();
    let id = forward_leaner(r);
    let prim = r.library.get(id).unwrap();
    let feet = FeetPose::new(2.0, 1.5, 0.0);
    // A single occupied cell where the final camera is.
    let cam = feet.to_isometry() * prim.camera_in_feet;
    let (ground, mut grid) = maps(&[]);
    let c = grid.cell_of(&Point3::from(cam.translation.vector)).unwrap();
    grid.set(c[0], c[1], c[2], true);
    let params = GroundMapParams::default();
    let poi = Poi {
        center: Point3::new(3.0, 1.5, 0.5),
        radius: 0.5,
    };
    let ctx = PlanningContext {
        map: &NoMap,
        poi: &poi,
        feet: FeetPose::new(1.0, 1.5, 0.0),
        ground: &ground,
        collision: &grid,
        ground_params: &params,
        regions: &nbv_core::RobotRegions::none(),
    };
    let a = r.plan(&ctx, &candidate(feet, id)).unwrap();
    assert_eq!(a.outcome, PlanOutcome::PrimitiveCollision);
    assert_eq!(a.walk_plan_s, 0.0, "no walk planned after a collision");
    // The standing robot (the standard set's motionless view) placed 0.5 m
    // behind the same cell does not touch it.
    let still = r
        .library
        .standard
        .iter()
        .min_by_key(|p| p.len())
        .unwrap()
        .id;
    let contact = r
        .check_primitive(
            still,
            FeetPose::new(cam.translation.x - 0.5, 1.5, 0.0),
            &grid,
        )
        .unwrap();
    assert!(!contact.hit);
}

#[test]
fn a_walled_in_goal_is_walk_infeasible() {
    let r = reach();
    // A wall across the room at x in [1.8, 2.0], with the goal behind it.
    let (ground, grid) = maps(&[(1.8, -1.0, 2.0, 4.0)]);
    let params = GroundMapParams::default();
    let poi = Poi {
        center: Point3::new(3.5, 1.5, 0.5),
        radius: 0.5,
    };
    let ctx = PlanningContext {
        map: &NoMap,
        poi: &poi,
        feet: FeetPose::new(1.0, 1.5, 0.0),
        ground: &ground,
        collision: &grid,
        ground_params: &params,
        regions: &nbv_core::RobotRegions::none(),
    };
    let id = r.library.standard[0].id;
    let a = r
        .plan(&ctx, &candidate(FeetPose::new(3.0, 1.5, 0.0), id))
        .unwrap();
    // The footstep planner's bound rejects it without a search, and says so.
    match &a.outcome {
        PlanOutcome::WalkInfeasible { reason } => assert!(
            reason.contains("goal not connected to start in M2D^e"),
            "{reason}"
        ),
        other => panic!("{other:?}"),
    }
}

#[test]
fn the_walk_bound_follows_the_map() {
    // The bound is cached per M2D^e: a query on another map must not reuse it.
    let r = reach();
    let (walled, _) = maps(&[(1.8, -1.0, 2.0, 4.0)]);
    let (open, _) = maps(&[]);
    let (s, t) = (FeetPose::new(1.0, 1.5, 0.0), FeetPose::new(3.0, 1.5, 0.0));
    for _ in 0..2 {
        assert_eq!(
            r.plan_walk(&walled.m2d_e, s, t),
            Err(nbv_kin::footstep::FootstepError::NotConnected)
        );
        let plan = r.plan_walk(&open.m2d_e, s, t).unwrap();
        assert!(!plan.steps.is_empty());
        assert_eq!(plan, r.planner.plan(&open.m2d_e, s, t).unwrap());
    }
}

#[test]
fn unknown_primitives_and_bad_candidates_are_errors() {
    let r = reach();
    let (ground, grid) = maps(&[]);
    let params = GroundMapParams::default();
    let poi = Poi {
        center: Point3::new(3.0, 1.5, 0.5),
        radius: 0.5,
    };
    let ctx = PlanningContext {
        map: &NoMap,
        poi: &poi,
        feet: FeetPose::new(1.0, 1.5, 0.0),
        ground: &ground,
        collision: &grid,
        ground_params: &params,
        regions: &nbv_core::RobotRegions::none(),
    };
    assert!(r
        .plan(
            &ctx,
            &candidate(FeetPose::new(2.0, 1.5, 0.0), PrimitiveId(77_777))
        )
        .is_err());
    let mut c = candidate(FeetPose::new(2.0, 1.5, 0.0), r.library.full[0].id);
    c.feet.x = f64::NAN;
    assert!(r.plan(&ctx, &c).is_err());
    // Views of each set carry the library's ids and camera poses.
    for set in [
        PrimitiveSet::Full,
        PrimitiveSet::Standard,
        PrimitiveSet::Exploration,
    ] {
        let v = r.views(set);
        assert_eq!(v.len(), r.library.set(set).len());
        assert!(v.iter().all(|v| r.library.get(v.id).is_some()));
    }
}

/// A 4 m x 3 m room: M2D^e free (the soles can go anywhere), M'3D at 2 cm
/// cells from z = 0.15 m with the boxes `posts` (x0, y0, x1, y1, at arm
/// height z in [0.2, 0.5]) occupied: obstacles only the arms can meet.
fn arm_height_posts(posts: &[(f64, f64, f64, f64)]) -> (GroundMaps, VoxelGrid) {
    let m2d = Grid2D::filled(Point2::origin(), 0.05, 80, 60, false).unwrap();
    let mut grid = VoxelGrid::new(Point3::new(0.0, 0.0, 0.15), 0.02, [200, 150, 20]).unwrap();
    for k in 0..20 {
        for j in 0..150 {
            for i in 0..200 {
                let c = grid.cell_center(i, j, k);
                if c.z >= 0.2
                    && c.z <= 0.5
                    && posts
                        .iter()
                        .any(|&(x0, y0, x1, y1)| c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1)
                {
                    grid.set(i, j, k, true);
                }
            }
        }
    }
    let mu = Grid2D::like(&m2d, false);
    (GroundMaps::from_m2d_mu(m2d, mu, 2), grid)
}

/// The motionless view of the standard set (the body stays in the standing
/// posture).
fn motionless(r: &NaoReachability) -> PrimitiveId {
    r.library
        .standard
        .iter()
        .min_by_key(|p| p.len())
        .unwrap()
        .id
}

/// What the reachability gave before the goal's walking posture was tested
/// first: the footstep plan, then the whole-body check of that plan.
fn plan_then_check(
    r: &NaoReachability,
    ctx: &PlanningContext<'_, NoMap>,
    goal: FeetPose,
) -> Result<nbv_kin::footstep::FootstepPlan, String> {
    let plan = r
        .plan_walk(&ctx.ground.m2d_e, ctx.feet, goal)
        .map_err(|e| e.to_string())?;
    let w = r.walk_clearance.unwrap();
    match w.check(&r.model, ctx.feet, &plan, ctx.collision).unwrap() {
        Some(o) => Err(o.to_string()),
        None => Ok(plan),
    }
}

#[test]
fn a_goal_whose_walking_posture_touches_a_post_is_rejected_without_a_search() {
    let r = reach();
    // A post beside the goal, to its left: the soles are free (M2D^e is
    // empty); the nearest offset at which the swinging arm is within the
    // walking margin while the standing robot's primitive is clear.
    let goal = FeetPose::new(2.5, 1.5, 0.0);
    let w = r.walk_clearance.unwrap();
    let id = motionless(r);
    let (ground, grid, link, y) = (0..20)
        .find_map(|k| {
            let y = 1.6 + 0.01 * f64::from(k);
            let (ground, grid) = arm_height_posts(&[(2.4, y, 2.6, y + 0.06)]);
            let link = w.check_pose(&r.model, goal, &grid).unwrap()?;
            (!r.check_primitive(id, goal, &grid).unwrap().hit).then_some((ground, grid, link, y))
        })
        .expect("a post offset between the primitive's and the walk's margins");
    let link = Some(link);
    let params = GroundMapParams::default();
    let poi = Poi {
        center: Point3::new(3.5, 1.5, 0.5),
        radius: 0.3,
    };
    let ctx = PlanningContext {
        map: &NoMap,
        poi: &poi,
        feet: FeetPose::new(1.0, 1.5, 0.0),
        ground: &ground,
        collision: &grid,
        ground_params: &params,
        regions: &nbv_core::RobotRegions::none(),
    };
    let a = r.plan(&ctx, &candidate(goal, id)).unwrap();
    match &a.outcome {
        PlanOutcome::WalkInfeasible { reason } => {
            assert!(reason.contains("no footstep search"), "{reason}");
            assert!(reason.contains(link.as_deref().unwrap()), "{reason}");
        }
        other => panic!("{other:?}"),
    }
    // The search and the full check agree: a plan exists for the soles,
    // and the whole body fails along it.
    let old = plan_then_check(r, &ctx, goal);
    assert!(
        old.as_ref()
            .is_err_and(|e| e.contains("whole-body clearance")),
        "{old:?}"
    );
    // The same goal with the post moved 0.2 m away is feasible.
    let (ground, grid) = arm_height_posts(&[(2.4, y + 0.2, 2.6, y + 0.26)]);
    let ctx = PlanningContext {
        ground: &ground,
        collision: &grid,
        ..ctx
    };
    assert!(matches!(
        r.plan(&ctx, &candidate(goal, id)).unwrap().outcome,
        PlanOutcome::Feasible(_)
    ));
}

#[test]
fn accepted_walks_are_the_plans_that_passed_the_full_check_before() {
    // Goals on a lattice around two posts at arm height: some are clear,
    // some have a post within the walking margin at the goal, some only
    // along the way. Wherever the plan-then-check path accepted, the
    // reachability accepts the very same footsteps; where it rejected, the
    // reachability rejects too or finds a plan around the post that the
    // full check accepts; it never rejects a walk the old path accepted.
    let r = reach();
    let (ground, grid) = arm_height_posts(&[(1.9, 0.95, 2.1, 1.05), (2.6, 1.9, 2.7, 2.3)]);
    let params = GroundMapParams::default();
    let poi = Poi {
        center: Point3::new(3.5, 1.5, 0.5),
        radius: 0.3,
    };
    let ctx = PlanningContext {
        map: &NoMap,
        poi: &poi,
        feet: FeetPose::new(1.0, 1.5, 0.0),
        ground: &ground,
        collision: &grid,
        ground_params: &params,
        regions: &nbv_core::RobotRegions::none(),
    };
    let id = motionless(r);
    let (mut accepted, mut at_goal, mut around, mut rejected) = (0, 0, 0, 0);
    for gx in [1.6, 2.0, 2.4, 2.7] {
        for gy in [0.8, 1.2, 1.5, 2.1] {
            for th in [0.0, 1.5] {
                let goal = FeetPose::new(gx, gy, th);
                if r.check_primitive(id, goal, &grid).unwrap().hit {
                    continue;
                }
                let old = plan_then_check(r, &ctx, goal);
                let new = r.plan(&ctx, &candidate(goal, id)).unwrap().outcome;
                match (&old, &new) {
                    (Ok(p), PlanOutcome::Feasible(q)) => {
                        assert_eq!(*p, q.footsteps, "goal {goal:?}");
                        accepted += 1;
                    }
                    (Err(_), PlanOutcome::WalkInfeasible { reason }) => {
                        if reason.contains("no footstep search") {
                            at_goal += 1;
                        } else {
                            rejected += 1;
                        }
                    }
                    (Err(_), PlanOutcome::Feasible(q)) => {
                        // The search went around what the old plan hit;
                        // the full check accepts the new plan.
                        let w = r.walk_clearance.unwrap();
                        let o = w.check(&r.model, ctx.feet, &q.footsteps, &grid).unwrap();
                        assert_eq!(o, None, "goal {goal:?}");
                        around += 1;
                    }
                    _ => panic!("goal {goal:?}: before {old:?}, now {new:?}"),
                }
            }
        }
    }
    eprintln!(
        "accepted as before {accepted}, rejected at the goal {at_goal}, \
         found around {around}, rejected after a search {rejected}"
    );
    assert!(accepted >= 4, "accepted {accepted}");
    assert!(at_goal >= 2, "rejected at the goal {at_goal}");
    assert!(around >= 1, "found around {around}");
}
