//! What is known free near the simulated NAO (`nbv_nao::known_free`), on
//! a map where nothing was ever observed (every voxel unknown): the
//! footprint a straight walk swept is free in M2D and M'3D while a cell
//! beside it stays unknown; a primitive whose arm moves into the unseen space beside
//! the robot fails the collision check (it passed with the old blanket
//! ring); the robot's own cell at the start is free only by the start
//! clearance, and only within it.
#![allow(clippy::unwrap_used)]

#[path = "executor_common/mod.rs"]
#[allow(dead_code)] // the depth-PNG writer is for the qi tests
mod common;

use nalgebra::{Point2, Point3};
use nbv_core::{
    FeetPose, FreeRegion, Grid2D, GroundMapParams, GroundMaps, MotionExecutor, RobotRegions,
    VolumeMap, VoxelGrid,
};
use nbv_kin::footstep::FootstepPlanner;
use nbv_nao::known_free::BodyHull;
use nbv_nao::reach::NaoPlan;
use nbv_nao::sim_executor::{SimNaoConfig, SimulatedNao};
use nbv_nao::{NaoModel, NaoReachability, PrimitiveLibrary, WalkClearance};
use nbv_sim::{Scene, World};
use nbv_tsdf::{TsdfConfig, TsdfVolume};
use std::sync::{Arc, OnceLock};

fn robot() -> &'static (Arc<NaoModel>, Arc<PrimitiveLibrary>) {
    static R: OnceLock<(Arc<NaoModel>, Arc<PrimitiveLibrary>)> = OnceLock::new();
    R.get_or_init(|| {
        let m = NaoModel::load().unwrap();
        let lib = common::library(&m);
        (Arc::new(m), Arc::new(lib))
    })
}

const SCENE: &str = r#"
name = "empty"
[volume]
min = [-0.5, -0.5, -0.1]
max = [3.0, 2.5, 1.0]
[floor]
kind = "plane"
[start]
x = 0.5
y = 1.0
theta = 0.0
[poi]
center = [2.5, 1.0, 0.3]
radius = 0.2
"#;

/// A simulated NAO at (0.5, 1.0) facing +x in an empty room, with the
/// start clearance `clearance`, and a map of the room where every voxel is
/// unknown.
fn setup(clearance: f64) -> (SimulatedNao, TsdfVolume) {
    let (model, lib) = robot().clone();
    let scene = Scene::from_toml_str(SCENE).unwrap();
    let world = Arc::new(World::new(&scene).unwrap());
    let reach = NaoReachability::new(model.clone(), lib.clone()).unwrap();
    let cfg = SimNaoConfig {
        noise_coeff: 0.0,
        start_clearance: clearance,
        ..SimNaoConfig::default()
    };
    let nao = SimulatedNao::new(model, lib, reach, world, scene.start, cfg).unwrap();
    let map = TsdfVolume::new(TsdfConfig::with_bounds(scene.volume, 0.02, 3.0)).unwrap();
    (nao, map)
}

/// The executor's regions, as the planner passes them to the planning
/// maps (Algorithm 1 line 4; the map parameters are the defaults).
fn params(nao: &SimulatedNao) -> RobotRegions {
    RobotRegions {
        free: MotionExecutor::<TsdfVolume>::body_regions(nao),
        blind: MotionExecutor::<TsdfVolume>::blind_regions(nao),
    }
}

/// Table I's map parameters.
fn gp() -> GroundMapParams {
    GroundMapParams::default()
}

fn free_in_m2d(g: &GroundMaps, x: f64, y: f64) -> bool {
    !*g.m2d.at_world(x, y).unwrap()
}

#[test]
fn a_straight_walk_leaves_its_footprint_free_and_its_side_unknown() {
    let (mut nao, map) = setup(0.0);
    let start = FeetPose::new(0.5, 1.0, 0.0);
    let goal = FeetPose::new(1.7, 1.0, 0.0);
    let floor = Grid2D::filled(Point2::new(-0.5, -0.5), 0.05, 70, 60, false).unwrap();
    let footsteps = FootstepPlanner::default()
        .plan(&floor, start, goal)
        .unwrap();
    let (_, lib) = robot();
    let plan = NaoPlan {
        footsteps,
        primitive: lib.standard[0].id,
        feet_goal: goal,
    };
    MotionExecutor::<TsdfVolume>::execute(&mut nao, &plan).unwrap();
    let feet = MotionExecutor::<TsdfVolume>::feet_pose(&nao).unwrap();
    assert!((feet.x - goal.x).abs() < 0.1, "{feet:?}");

    let p = params(&nao);
    let g = map.ground_maps(&gp(), &p).unwrap();
    // The hull's half-width: the walking postures' widest shape.
    let (model, _) = robot();
    let hull = BodyHull::walking(model, Some(&WalkClearance::default())).unwrap();
    assert!(hull.max.y > 0.1 && hull.max.y < 0.2, "{hull:?}");
    // Every M2D cell along the walked line is free (the body swept it),
    // and so is M'3D there at every height.
    let m3 = map.collision_grid(&gp(), &p).unwrap();
    let mut x = start.x;
    while x <= goal.x {
        assert!(
            free_in_m2d(&g, x, 1.0),
            "swept cell at x = {x} not free in M2D"
        );
        for k in 0..m3.dims[2] {
            let z = m3.cell_center(0, 0, k).z;
            let [i, j, kk] = m3.cell_of(&Point3::new(x, 1.0, z)).unwrap();
            assert!(!m3.occupied(i, j, kk), "swept cell ({x}, 1.0, {z}) in M'3D");
        }
        x += 0.05;
    }
    // Beside the footprint (10 cm beyond the hull's side) nothing was
    // seen: M2D blocked, MU unknown, M'3D occupied at arm height.
    let side = 1.0 + hull.max.y + 0.1;
    for x in [0.8, 1.2, 1.6] {
        assert!(!free_in_m2d(&g, x, side), "beside the walk at x = {x}");
        assert!(*g.mu.at_world(x, side).unwrap(), "unknown beside the walk");
        let [i, j, k] = m3.cell_of(&Point3::new(x, side, 0.3)).unwrap();
        assert!(m3.occupied(i, j, k));
    }
    // Ahead of the goal, beyond the hull, nothing is free.
    let [i, j, k] = m3
        .cell_of(&Point3::new(goal.x + hull.max.x + 0.1, 1.0, 0.3))
        .unwrap();
    assert!(m3.occupied(i, j, k));
}

/// The full-set primitive whose posed shapes reach farthest sideways from
/// the feet frame over its samples.
fn widest_primitive() -> nbv_core::PrimitiveId {
    let (model, lib) = robot();
    let mut ws = nbv_kin::KinWorkspace::default();
    let mut shapes = Vec::new();
    let mut best = (0.0, lib.full[0].id);
    for p in &lib.full {
        let mut w = 0.0f64;
        for (q, base) in p.samples.iter().zip(&p.base_in_feet) {
            let c = nbv_kin::Configuration {
                base: *base,
                q: q.clone(),
            };
            model.posed_shapes(&c, &mut ws, &mut shapes).unwrap();
            for s in &shapes {
                let b = s.shape.compute_aabb(&s.pose);
                if b.maxs.z > 0.15 {
                    w = w.max(b.maxs.y.abs()).max(b.mins.y.abs());
                }
            }
        }
        if w > best.0 {
            best = (w, p.id);
        }
    }
    best.1
}

#[test]
fn a_primitive_reaching_into_unseen_space_beside_the_robot_is_rejected() {
    let (nao, map) = setup(0.0);
    let feet = MotionExecutor::<TsdfVolume>::feet_pose(&nao).unwrap();
    let id = widest_primitive();
    let reach = nao.reachability();
    // Known free is the body and its hull only: the arm leaves it into
    // space never seen, which M'3D counts as occupied.
    let grid: VoxelGrid = map.collision_grid(&gp(), &params(&nao)).unwrap();
    let c = reach.check_primitive(id, feet, &grid).unwrap();
    assert!(c.hit, "{id:?} moves into unseen space and passed: {c:?}");
    // The old blanket ring (unknown within 0.6 m counts as empty) let it pass.
    let ring = RobotRegions {
        blind: vec![FreeRegion::Cylinder {
            center: Point2::new(feet.x, feet.y),
            radius: 0.6,
            z_min: -1.0,
            z_max: 3.0,
        }],
        ..params(&nao)
    };
    let grid = map.collision_grid(&gp(), &ring).unwrap();
    let c = reach.check_primitive(id, feet, &grid).unwrap();
    assert!(!c.hit, "with the ring the same primitive is clear: {c:?}");
}

#[test]
fn the_robot_cell_is_free_at_start_up_only_by_the_start_clearance() {
    // No start clearance: the body and its hull are known free, so the
    // robot's own cell is free in M2D, but the floor next to the feet was
    // never seen, and within M2D^e's dilation (r_e = 2 cells) of the hull
    // it is unknown: the robot's cell is blocked in M2D^e and FilterPoses
    // would keep no candidate.
    let (nao, map) = setup(0.0);
    let p = params(&nao);
    let g = map.ground_maps(&gp(), &p).unwrap();
    assert!(free_in_m2d(&g, 0.5, 1.0));
    assert!(*g.m2d_e.at_world(0.5, 1.0).unwrap());
    assert!(!free_in_m2d(&g, 0.5, 1.3));
    // The torso is free in M'3D (the body occupies it); 0.3 m beside it is not.
    let m3 = map.collision_grid(&gp(), &p).unwrap();
    let [i, j, k] = m3.cell_of(&Point3::new(0.5, 1.0, 0.3)).unwrap();
    assert!(!m3.occupied(i, j, k));
    let [i, j, k] = m3.cell_of(&Point3::new(0.5, 1.3, 0.3)).unwrap();
    assert!(m3.occupied(i, j, k));

    // With the default start clearance (0.6 m), the robot's cell is
    // connected to the space around it; beyond it everything is unknown.
    let (nao, map) = setup(SimNaoConfig::default().start_clearance);
    let g = map.ground_maps(&gp(), &params(&nao)).unwrap();
    assert!(!*g.m2d_e.at_world(0.5, 1.0).unwrap());
    let conn = nbv_core::Connectivity::new(&g.m2d_e);
    assert!(conn.connected((0.5, 1.0), (0.85, 1.0)));
    assert!(*g.mu.at_world(0.5, 1.8).unwrap());
    assert!(*g.mu.at_world(1.3, 1.0).unwrap());
}
