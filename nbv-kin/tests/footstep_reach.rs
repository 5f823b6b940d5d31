//! The admissible infeasibility test of PlanWalkTo ([`FootstepReach`]):
//! on analytic maps it rejects what no plan can reach (a closed wall, a
//! channel narrower than a foot through a thick wall) and accepts what a
//! plan reaches (a passage wider than the feet; a one-cell gap in a
//! one-cell wall, which a step's chain of cells could cross, is left to the
//! search); on random maps, whenever
//! it rejects a goal the full search (a large budget, no bound) finds no
//! plan either.
#![allow(clippy::unwrap_used)]

mod footstep_common;

use footstep_common::{block, check_plan, floor};
use nbv_core::{FeetPose, Grid2D};
use nbv_kin::footstep::{
    FootstepError, FootstepMap, FootstepParams, FootstepPlanner, FootstepReach, FootstepWorkspace,
};
use proptest::prelude::*;

/// Parameters whose search runs until the reachable lattice is exhausted on
/// the small maps of these tests (so that its failure is a proof).
fn exhaustive() -> FootstepParams {
    FootstepParams {
        max_expansions: 3_000_000,
        time_cap: 600.0,
        ..Default::default()
    }
}

/// A `w x h` m room at `cell` metres with a wall `thick` metres thick
/// across `x = wall_x`, leaving a gap of `gap` metres at `y = h / 2` (no
/// gap when `gap` is 0).
fn wall_map(w: f64, h: f64, cell: f64, wall_x: f64, thick: f64, gap: f64) -> Grid2D<bool> {
    let mut g = floor(w, h, cell);
    let (a, b) = (wall_x - 0.5 * thick, wall_x + 0.5 * thick);
    if gap <= 0.0 {
        block(&mut g, a, 0.0, b, h);
    } else {
        let c = 0.5 * h;
        block(&mut g, a, 0.0, b, c - 0.5 * gap - 1e-6);
        block(&mut g, a, c + 0.5 * gap + 1e-6, b, h);
    }
    g
}

fn query(g: &Grid2D<bool>, params: &FootstepParams, s: FeetPose, t: FeetPose) -> bool {
    let map = FootstepMap::new(g, params).unwrap();
    FootstepReach::new(&map, params).unwrap().may_reach(&s, &t)
}

#[test]
fn a_closed_wall_splits_the_room() {
    let g = wall_map(2.0, 1.2, 0.05, 1.0, 0.1, 0.0);
    let params = exhaustive();
    let (s, t) = (FeetPose::new(0.4, 0.6, 0.0), FeetPose::new(1.6, 0.6, 0.0));
    assert!(!query(&g, &params, s, t));
    let planner = FootstepPlanner::new(params.clone());
    assert_eq!(planner.plan(&g, s, t), Err(FootstepError::NotConnected));
    // Within one side, the bound does not object.
    assert!(query(&g, &params, s, FeetPose::new(0.6, 0.3, 1.0)));
    // The search alone agrees (the wall disconnects the free cells).
    let map = FootstepMap::new(&g, &params).unwrap();
    let r = planner.plan_on(&map, s, t, &mut FootstepWorkspace::default());
    assert_eq!(r, Err(FootstepError::NoPath));
}

#[test]
fn a_channel_narrower_than_a_foot_through_a_thick_wall_is_rejected_without_a_search() {
    // A 0.3 m thick wall with a 0.06 m channel: free cells connect the two
    // sides, so the search's heuristic does not prune, but no foot (0.088 m
    // wide) stands in the channel and it is longer than a step.
    let g = wall_map(1.6, 1.2, 0.02, 0.8, 0.3, 0.06);
    let params = exhaustive();
    let (s, t) = (FeetPose::new(0.3, 0.6, 0.0), FeetPose::new(1.3, 0.6, 0.0));
    assert!(!query(&g, &params, s, t));
    let planner = FootstepPlanner::new(params.clone());
    assert_eq!(planner.plan(&g, s, t), Err(FootstepError::NotConnected));
    let map = FootstepMap::new(&g, &params).unwrap();
    match planner.plan_on(&map, s, t, &mut FootstepWorkspace::default()) {
        Err(FootstepError::NoPath) => {}
        other => panic!("the exhaustive search should fail too, got {other:?}"),
    }
}

#[test]
fn a_gap_wider_than_a_foot_is_reachable() {
    let params = FootstepParams::default();
    let planner = FootstepPlanner::new(params.clone());
    for (cell, gap) in [(0.05, 0.30), (0.02, 0.30), (0.05, 0.25)] {
        let g = wall_map(2.4, 1.6, cell, 1.2, 0.1, gap);
        let (s, t) = (FeetPose::new(0.5, 0.8, 0.0), FeetPose::new(1.9, 0.8, 0.0));
        assert!(query(&g, &params, s, t), "cell {cell} gap {gap}");
        let plan = planner.plan(&g, s, t).unwrap();
        check_plan(&g, &params, s, t, &plan);
    }
}

#[test]
fn a_one_cell_gap_in_a_one_cell_wall_is_left_to_the_search() {
    // No foot stands in the gap, but a step's chain of free cells could pass
    // it, so the bound links the two sides (it does not model the order of
    // the feet across the step: the swing foot always lands on its own side
    // of the support foot). The exhaustive search then proves that this
    // step set cannot cross: the bound is a relaxation, not the answer.
    // Cells of 5 cm: the wall is the column of centres x = 0.825, the gap
    // the one cell centred at (0.825, 0.625).
    let g = wall_map(1.6, 1.25, 0.05, 0.81, 0.04, 0.04);
    let params = exhaustive();
    let (s, t) = (
        FeetPose::new(0.4, 0.625, 0.0),
        FeetPose::new(1.2, 0.625, 0.0),
    );
    assert!(query(&g, &params, s, t));
    let map = FootstepMap::new(&g, &params).unwrap();
    let reach = FootstepReach::new(&map, &params).unwrap();
    let gap_cell = g.cell_of(0.825, 0.625).unwrap();
    let free = |i: usize, j: usize| !g.get(i, j).unwrap();
    assert!(free(gap_cell.0, gap_cell.1));
    assert!(!free(gap_cell.0, gap_cell.1 + 1) && !free(gap_cell.0, gap_cell.1 - 1));
    assert!(free(gap_cell.0 - 1, gap_cell.1) && free(gap_cell.0 + 1, gap_cell.1));
    assert!(!reach.standable(gap_cell.0, gap_cell.1));
    assert_eq!(reach.components(), 1);
    let planner = FootstepPlanner::new(params.clone());
    let r = planner.plan_on_bounded(&map, &reach, s, t, &mut FootstepWorkspace::default());
    assert_eq!(r, Err(FootstepError::NoPath));
}

#[test]
fn a_bound_for_another_map_is_an_error() {
    let params = FootstepParams::default();
    let a = wall_map(2.0, 1.2, 0.05, 1.0, 0.1, 0.0);
    let b = floor(2.0, 1.2, 0.05);
    let (ma, mb) = (
        FootstepMap::new(&a, &params).unwrap(),
        FootstepMap::new(&b, &params).unwrap(),
    );
    let reach = FootstepReach::new(&ma, &params).unwrap();
    assert!(reach.matches(&ma) && !reach.matches(&mb));
    let r = FootstepPlanner::new(params).plan_on_bounded(
        &mb,
        &reach,
        FeetPose::new(0.4, 0.6, 0.0),
        FeetPose::new(1.6, 0.6, 0.0),
        &mut FootstepWorkspace::default(),
    );
    assert!(matches!(r, Err(FootstepError::InvalidMap { .. })), "{r:?}");
}

fn walls() -> impl Strategy<Value = (f64, f64, f64, f64)> {
    // Wall position, thickness, gap width, gap centre.
    (0.5f64..0.9, 0.02f64..0.35, 0.0f64..0.2, 0.2f64..1.0)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, failure_persistence: None, ..ProptestConfig::default() })]

    /// Admissibility: whenever the bound rejects, the exhaustive search
    /// finds no plan. Small maps (1.4 x 1.2 m) so that the search can
    /// exhaust them; a wall with a random gap and random boxes, at a random
    /// cell size.
    #[test]
    fn the_bound_never_rejects_a_plannable_goal(
        (wx, thick, gap, gy) in walls(),
        boxes in prop::collection::vec((0.0f64..1.4, 0.0f64..1.2, 0.02f64..0.3, 0.02f64..0.3), 0..5),
        cell in prop::sample::select(vec![0.02, 0.03, 0.05]),
        sx in 0.15f64..0.45, sy in 0.15f64..1.05, st in -3.1f64..3.1,
        gx in 0.95f64..1.25, gyy in 0.15f64..1.05, gt in -3.1f64..3.1,
    ) {
        let mut g = floor(1.4, 1.2, cell);
        let (a, b) = (wx - 0.5 * thick, wx + 0.5 * thick);
        block(&mut g, a, 0.0, b, gy - 0.5 * gap - 1e-6);
        block(&mut g, a, gy + 0.5 * gap + 1e-6, b, 1.2);
        for (x, y, w, h) in &boxes {
            block(&mut g, *x, *y, x + w, y + h);
        }
        let params = FootstepParams { max_expansions: 400_000, ..exhaustive() };
        let planner = FootstepPlanner::new(params.clone());
        let (s, t) = (FeetPose::new(sx, sy, st), FeetPose::new(gx, gyy, gt));
        let map = FootstepMap::new(&g, &params).unwrap();
        let reach = FootstepReach::new(&map, &params).unwrap();
        let mut ws = FootstepWorkspace::default();
        let full = planner.plan_on(&map, s, t, &mut ws);
        let bounded = planner.plan_on_bounded(&map, &reach, s, t, &mut ws);
        if reach.may_reach(&s, &t) {
            // Accepted: the bounded planner is the plain one.
            prop_assert_eq!(&full, &bounded);
        } else {
            prop_assert!(full.is_err(), "bound rejected a plannable goal: {:?}", full);
            prop_assert!(
                matches!(
                    bounded,
                    Err(FootstepError::NotConnected)
                        | Err(FootstepError::StartInCollision)
                        | Err(FootstepError::GoalInCollision)
                ),
                "{:?}",
                bounded
            );
        }
        // Every foot a plan places stands on a standable cell.
        if let Ok(plan) = &full {
            for st in &plan.steps {
                let (i, j) = g.cell_of(st.pose.x, st.pose.y).unwrap();
                prop_assert!(reach.standable(i, j), "foot on an unstandable cell {:?}", st.pose);
            }
        }
    }
}

/// The bound is not vacuous on these random maps: over a fixed sweep of
/// narrow gaps it rejects some goals (each checked against the exhaustive
/// search) and accepts others that the search then plans.
#[test]
fn the_bound_rejects_and_accepts_on_a_sweep_of_gaps() {
    let params = FootstepParams {
        max_expansions: 400_000,
        ..exhaustive()
    };
    let planner = FootstepPlanner::new(params.clone());
    let (mut rejected, mut planned) = (0, 0);
    for k in 0..8 {
        let gap = 0.02 * k as f64;
        let g = wall_map(1.4, 1.2, 0.02, 0.7, 0.3, gap);
        let (s, t) = (FeetPose::new(0.3, 0.6, 0.0), FeetPose::new(1.1, 0.6, 0.0));
        let map = FootstepMap::new(&g, &params).unwrap();
        let reach = FootstepReach::new(&map, &params).unwrap();
        let full = planner.plan_on(&map, s, t, &mut FootstepWorkspace::default());
        if reach.may_reach(&s, &t) {
            planned += usize::from(full.is_ok());
        } else {
            assert!(full.is_err(), "gap {gap}: {full:?}");
            rejected += 1;
        }
    }
    assert!(rejected >= 3, "rejected {rejected}");
    let g = wall_map(1.4, 1.2, 0.02, 0.7, 0.3, 0.3);
    let s = FeetPose::new(0.3, 0.6, 0.0);
    let t = FeetPose::new(1.1, 0.6, 0.0);
    assert!(query(&g, &params, s, t));
    planned += usize::from(planner.plan(&g, s, t).is_ok());
    assert!(planned >= 1);
}
