//! Footstep planner scenarios (Section III-E): open floor, around a wall, a
//! passage the body fits through and one it does not, a goal behind a closed
//! wall, bad inputs.
#![allow(clippy::unwrap_used)]

mod footstep_common;

use footstep_common::{block, check_plan, floor};
use nbv_core::FeetPose;
use nbv_kin::footstep::{
    FootstepError, FootstepMap, FootstepParams, FootstepPlanner, FootstepWorkspace, Leg,
};

#[test]
fn open_floor_walks_straight() {
    let g = floor(3.0, 2.0, 0.05);
    let planner = FootstepPlanner::default();
    let (s, t) = (FeetPose::new(0.5, 1.0, 0.0), FeetPose::new(2.5, 1.0, 0.0));
    let plan = planner.plan(&g, s, t).unwrap();
    check_plan(&g, &planner.params, s, t, &plan);
    // 2 m at most 0.08 m of midpoint travel per step: at least 25 steps, and
    // a near-straight walk should not need many more.
    assert!(plan.steps.len() >= 25, "{} steps", plan.steps.len());
    assert!(plan.steps.len() <= 40, "{} steps", plan.steps.len());
    // It stays near the straight line.
    for st in &plan.steps {
        assert!((st.pose.y - 1.0).abs() < 0.2, "{:?}", st.pose);
    }
    assert!(plan.expanded > 0);
}

#[test]
fn open_floor_turns_and_walks_sideways_and_backwards() {
    let g = floor(3.0, 3.0, 0.05);
    let planner = FootstepPlanner::default();
    for (s, t) in [
        (FeetPose::new(1.5, 1.5, 0.0), FeetPose::new(1.5, 1.5, 2.0)),
        (FeetPose::new(1.5, 1.0, 0.0), FeetPose::new(1.5, 1.6, 0.0)),
        (FeetPose::new(2.0, 1.5, 0.0), FeetPose::new(1.5, 1.5, 0.0)),
        (FeetPose::new(0.6, 0.6, 0.7), FeetPose::new(2.3, 2.1, -2.5)),
    ] {
        let plan = planner.plan(&g, s, t).unwrap();
        check_plan(&g, &planner.params, s, t, &plan);
    }
}

#[test]
fn start_at_goal_is_an_empty_plan() {
    let g = floor(2.0, 2.0, 0.05);
    let planner = FootstepPlanner::default();
    let s = FeetPose::new(1.0, 1.0, 0.3);
    let plan = planner.plan(&g, s, FeetPose::new(1.01, 1.0, 0.35)).unwrap();
    assert!(plan.steps.is_empty());
    assert_eq!(plan.cost, 0.0);
}

#[test]
fn around_a_wall() {
    // 4 x 3 m; a wall across x = 2 from y = 0 to 2.2 m; go round its end.
    let mut g = floor(4.0, 3.0, 0.05);
    block(&mut g, 1.9, 0.0, 2.1, 2.2);
    let planner = FootstepPlanner::default();
    let (s, t) = (FeetPose::new(1.0, 1.0, 0.0), FeetPose::new(3.0, 1.0, 0.0));
    let plan = planner.plan(&g, s, t).unwrap();
    check_plan(&g, &planner.params, s, t, &plan);
    // It must pass above the wall's end.
    let max_y = plan
        .steps
        .iter()
        .map(|s| s.pose.y)
        .fold(f64::NEG_INFINITY, f64::max);
    assert!(max_y > 2.2, "max y {max_y}");
}

/// A `w x 1.6` m room at 5 cm cells with a 0.1 m thick wall across
/// `x = wall_x` that leaves a gap of `gap` metres of free cells at `y = 0.8`.
fn gap_map(w: f64, wall_x: f64, gap: f64) -> nbv_core::Grid2D<bool> {
    let mut g = floor(w, 1.6, 0.05);
    let c = 0.8;
    block(
        &mut g,
        wall_x - 0.05,
        0.0,
        wall_x + 0.05,
        c - gap / 2.0 - 0.01,
    );
    block(
        &mut g,
        wall_x - 0.05,
        c + gap / 2.0 + 0.01,
        wall_x + 0.05,
        1.6,
    );
    g
}

#[test]
fn a_passage_the_body_fits_through() {
    // 0.30 m of free cells: the feet (0.183 m side by side) fit.
    let g = gap_map(2.4, 1.2, 0.30);
    let planner = FootstepPlanner::default();
    let (s, t) = (FeetPose::new(0.5, 0.8, 0.0), FeetPose::new(1.9, 0.8, 0.0));
    let plan = planner.plan(&g, s, t).unwrap();
    check_plan(&g, &planner.params, s, t, &plan);
    // It goes through the gap.
    assert!(plan
        .steps
        .iter()
        .any(|st| (st.pose.x - 1.2).abs() < 0.06 && (st.pose.y - 0.8).abs() < 0.15));
}

#[test]
fn a_passage_the_body_does_not_fit_through() {
    // 0.10 m of free cells: one foot (0.088 m wide) fits, two feet never.
    // The gap is connected on the map, so only an exhaustive search of the
    // (small) start room proves it: NoPath, not a spent budget.
    let g = gap_map(1.4, 0.7, 0.10);
    let planner = FootstepPlanner::default();
    let (s, t) = (FeetPose::new(0.3, 0.8, 0.0), FeetPose::new(1.1, 0.8, 0.0));
    match planner.plan(&g, s, t) {
        Err(FootstepError::NoPath) => {}
        other => panic!("expected NoPath, got {other:?}"),
    }
    // The same room with a 0.30 m gap is passable.
    let g = gap_map(1.4, 0.7, 0.30);
    let plan = planner.plan(&g, s, t).unwrap();
    check_plan(&g, &planner.params, s, t, &plan);
}

#[test]
fn goal_behind_a_closed_wall_fails_fast() {
    let mut g = floor(20.0, 20.0, 0.05);
    block(&mut g, 9.9, 0.0, 10.1, 20.0);
    let planner = FootstepPlanner::default();
    let r = planner.plan(
        &g,
        FeetPose::new(5.0, 10.0, 0.0),
        FeetPose::new(15.0, 10.0, 0.0),
    );
    // The bound of `plan` rejects it before the search; the search alone
    // (`plan_on`) proves it too, from the heuristic, without expanding.
    assert_eq!(r, Err(FootstepError::NotConnected));
    let map = FootstepMap::new(&g, &planner.params).unwrap();
    let r = planner.plan_on(
        &map,
        FeetPose::new(5.0, 10.0, 0.0),
        FeetPose::new(15.0, 10.0, 0.0),
        &mut FootstepWorkspace::default(),
    );
    assert_eq!(r, Err(FootstepError::NoPath));
}

#[test]
fn goal_in_a_closed_room_fails_without_expanding() {
    // A closed box around the goal in the middle of a 4 x 4 m room.
    let mut g = floor(4.0, 4.0, 0.05);
    block(&mut g, 2.5, 2.5, 3.5, 2.6);
    block(&mut g, 2.5, 3.4, 3.5, 3.5);
    block(&mut g, 2.5, 2.5, 2.6, 3.5);
    block(&mut g, 3.4, 2.5, 3.5, 3.5);
    let planner = FootstepPlanner::default();
    let r = planner.plan(
        &g,
        FeetPose::new(1.0, 1.0, 0.0),
        FeetPose::new(3.0, 3.0, 0.0),
    );
    assert_eq!(r, Err(FootstepError::NotConnected));
    let map = FootstepMap::new(&g, &planner.params).unwrap();
    let r = planner.plan_on(
        &map,
        FeetPose::new(1.0, 1.0, 0.0),
        FeetPose::new(3.0, 3.0, 0.0),
        &mut FootstepWorkspace::default(),
    );
    assert_eq!(r, Err(FootstepError::NoPath));
}

#[test]
fn bad_inputs_are_typed_errors() {
    let mut g = floor(2.0, 2.0, 0.05);
    block(&mut g, 1.4, 1.4, 1.6, 1.6);
    let planner = FootstepPlanner::default();
    let ok = FeetPose::new(0.5, 0.5, 0.0);
    assert!(matches!(
        planner.plan(&g, FeetPose::new(f64::NAN, 0.5, 0.0), ok),
        Err(FootstepError::InvalidPose { .. })
    ));
    assert!(matches!(
        planner.plan(&g, ok, FeetPose::new(0.5, 0.5, f64::INFINITY)),
        Err(FootstepError::InvalidPose { .. })
    ));
    assert!(matches!(
        planner.plan(&g, FeetPose::new(-1.0, 0.5, 0.0), ok),
        Err(FootstepError::OutOfMap { what: "start", .. })
    ));
    assert!(matches!(
        planner.plan(&g, ok, FeetPose::new(0.5, 2.5, 0.0)),
        Err(FootstepError::OutOfMap { what: "goal", .. })
    ));
    assert_eq!(
        planner.plan(&g, FeetPose::new(1.5, 1.5, 0.0), ok),
        Err(FootstepError::StartInCollision)
    );
    assert_eq!(
        planner.plan(&g, ok, FeetPose::new(1.5, 1.5, 0.0)),
        Err(FootstepError::GoalInCollision)
    );
    // A foot hanging over the map's edge is a collision.
    assert_eq!(
        planner.plan(&g, FeetPose::new(0.03, 1.0, 0.0), ok),
        Err(FootstepError::StartInCollision)
    );
    let bad = FootstepPlanner::new(FootstepParams {
        lattice_resolution: -1.0,
        ..Default::default()
    });
    assert!(matches!(
        bad.plan(&g, ok, FeetPose::new(1.0, 0.5, 0.0)),
        Err(FootstepError::InvalidParams { .. })
    ));
    let empty = nbv_core::Grid2D {
        origin: nbv_core::nalgebra::Point2::origin(),
        cell: 0.05,
        width: 0,
        height: 0,
        data: vec![],
    };
    assert!(matches!(
        planner.plan(&empty, ok, ok),
        Err(FootstepError::InvalidMap { .. })
    ));
}

#[test]
fn tiny_budget_is_budget_exhausted() {
    let g = floor(6.0, 2.0, 0.05);
    let planner = FootstepPlanner::new(FootstepParams {
        max_expansions: 5,
        ..Default::default()
    });
    let r = planner.plan(
        &g,
        FeetPose::new(0.5, 1.0, 0.0),
        FeetPose::new(5.5, 1.0, 0.0),
    );
    assert!(
        matches!(r, Err(FootstepError::BudgetExhausted { expanded: 5, .. })),
        "{r:?}"
    );
}

#[test]
fn refinement_never_makes_the_plan_worse() {
    let mut g = floor(4.0, 3.0, 0.05);
    block(&mut g, 1.9, 0.0, 2.1, 2.2);
    let (s, t) = (FeetPose::new(1.0, 1.0, 0.0), FeetPose::new(3.0, 1.0, 0.0));
    let greedy = FootstepPlanner::new(FootstepParams {
        refine_expansions: 0,
        ..Default::default()
    })
    .plan(&g, s, t)
    .unwrap();
    let refined = FootstepPlanner::new(FootstepParams {
        refine_expansions: 50_000,
        ..Default::default()
    })
    .plan(&g, s, t)
    .unwrap();
    assert!(refined.cost <= greedy.cost + 1e-9);
    assert!(refined.weight <= greedy.weight);
}

#[test]
fn first_steps_alternate_from_either_leg() {
    let g = floor(2.0, 2.0, 0.05);
    let planner = FootstepPlanner::default();
    // A pure side step to the left should start with the left foot.
    let plan = planner
        .plan(
            &g,
            FeetPose::new(1.0, 0.8, 0.0),
            FeetPose::new(1.0, 0.9, 0.0),
        )
        .unwrap();
    assert_eq!(plan.steps.first().map(|s| s.leg), Some(Leg::Left));
    let plan = planner
        .plan(
            &g,
            FeetPose::new(1.0, 0.9, 0.0),
            FeetPose::new(1.0, 0.8, 0.0),
        )
        .unwrap();
    assert_eq!(plan.steps.first().map(|s| s.leg), Some(Leg::Right));
}

#[test]
#[ignore = "timing probe, run by hand with --nocapture"]
fn timing_probe() {
    let g = gap_map(1.4, 0.7, 0.10);
    let planner = FootstepPlanner::default();
    let (s, t) = (FeetPose::new(0.3, 0.8, 0.0), FeetPose::new(1.1, 0.8, 0.0));
    let t0 = std::time::Instant::now();
    let r = planner.plan(&g, s, t);
    println!(
        "narrow: {:?} in {:?}",
        r.as_ref().map(|p| p.expanded),
        t0.elapsed()
    );
    let mut g = floor(20.0, 20.0, 0.05);
    block(&mut g, 8.0, 5.0, 8.5, 15.0);
    block(&mut g, 12.0, 0.0, 12.5, 9.0);
    let t0 = std::time::Instant::now();
    let r = planner.plan(
        &g,
        FeetPose::new(5.0, 10.0, 0.0),
        FeetPose::new(15.0, 10.0, 0.0),
    );
    println!(
        "20m: {:?} in {:?}",
        r.as_ref()
            .map(|p| (p.expanded, p.steps.len(), p.cost, p.weight)),
        t0.elapsed()
    );
    // The admissible bound alone (included in `plan` above).
    let map = FootstepMap::new(&g, &planner.params).unwrap();
    let t0 = std::time::Instant::now();
    let reach = nbv_kin::footstep::FootstepReach::new(&map, &planner.params).unwrap();
    println!(
        "20m bound: {} components in {:?}",
        reach.components(),
        t0.elapsed()
    );
}
