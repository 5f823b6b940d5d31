//! Properties of the footstep planner on random maps: every step within the
//! step limits, every foot placement free (checked by independent dense
//! sampling), the goal tolerance met, and the output deterministic (the same
//! input gives the same plan, with a fresh or a reused workspace).
#![allow(clippy::unwrap_used)]

mod footstep_common;

use footstep_common::{block, check_plan, floor};
use nbv_core::FeetPose;
use nbv_kin::footstep::{
    FootstepError, FootstepMap, FootstepParams, FootstepPlanner, FootstepWorkspace,
};
use proptest::prelude::*;

fn boxes() -> impl Strategy<Value = Vec<(f64, f64, f64, f64)>> {
    prop::collection::vec((0.0f64..3.0, 0.0f64..2.0, 0.05f64..0.6, 0.05f64..0.6), 0..7)
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn plans_on_random_maps_are_valid_and_deterministic(
        obstacles in boxes(),
        sx in 0.3f64..2.7, sy in 0.3f64..1.7, st in -3.1f64..3.1,
        gx in 0.3f64..2.7, gy in 0.3f64..1.7, gt in -3.1f64..3.1,
    ) {
        let mut g = floor(3.0, 2.0, 0.05);
        for (x, y, w, h) in &obstacles {
            block(&mut g, *x, *y, x + w, y + h);
        }
        let params = FootstepParams { max_expansions: 10_000, ..Default::default() };
        let planner = FootstepPlanner::new(params.clone());
        let (s, t) = (FeetPose::new(sx, sy, st), FeetPose::new(gx, gy, gt));
        let map = FootstepMap::new(&g, &params).unwrap();
        // `plan` adds the bound; `plan_on` is the search alone.
        let a = planner.plan_on(&map, s, t, &mut FootstepWorkspace::default());
        let mut ws = FootstepWorkspace::default();
        // Dirty the workspace with another query first.
        let _ = planner.plan_on(&map, t, s, &mut ws);
        let b = planner.plan_on(&map, s, t, &mut ws);
        prop_assert_eq!(&a, &b);
        match a {
            Ok(plan) => check_plan(&g, &params, s, t, &plan),
            Err(FootstepError::StartInCollision) => prop_assert!(!planner.feet_free(&map, &s)),
            Err(FootstepError::GoalInCollision) => prop_assert!(!planner.feet_free(&map, &t)),
            Err(FootstepError::NoPath) | Err(FootstepError::BudgetExhausted { .. }) => {}
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }
}
