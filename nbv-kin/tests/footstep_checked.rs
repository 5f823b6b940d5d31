//! The footstep search with a check of its steps
//! (`FootstepPlanner::plan_on_checked`): a check that accepts everything
//! gives the plain planner's plan; a check that rejects midpoints near a
//! post (an obstacle the soles never meet) gives a plan around it whose
//! every step passes; a check that rejects every step leaves no plan.
#![allow(clippy::unwrap_used)]

use nalgebra::Point2;
use nbv_core::{FeetPose, Grid2D};
use nbv_kin::footstep::{
    midpoint, FootstepError, FootstepMap, FootstepPlanner, FootstepReach, FootstepWorkspace, Leg,
    StepCheck,
};

/// Rejects a step whose end midpoint lies within `radius` of `post`, and
/// counts the calls.
struct Post {
    post: (f64, f64),
    radius: f64,
    calls: usize,
}

impl StepCheck for Post {
    fn step_clear(&mut self, _from: &FeetPose, to: &FeetPose) -> bool {
        self.calls += 1;
        (to.x - self.post.0).hypot(to.y - self.post.1) > self.radius
    }
}

struct Nothing;

impl StepCheck for Nothing {
    fn step_clear(&mut self, _from: &FeetPose, _to: &FeetPose) -> bool {
        false
    }
}

/// The feet midpoints after each step of `plan` from `start`.
fn midpoints(
    p: &FootstepPlanner,
    start: FeetPose,
    steps: &[nbv_kin::footstep::Footstep],
) -> Vec<FeetPose> {
    let s = p.params.separation;
    let mut left = nbv_kin::footstep::foot_of(&start, Leg::Left, s);
    let mut right = nbv_kin::footstep::foot_of(&start, Leg::Right, s);
    steps
        .iter()
        .map(|st| {
            match st.leg {
                Leg::Left => left = st.pose,
                Leg::Right => right = st.pose,
            }
            midpoint(&left, &right)
        })
        .collect()
}

#[test]
fn the_checked_search_goes_around_what_the_check_rejects() {
    let floor = Grid2D::filled(Point2::origin(), 0.02, 150, 100, false).unwrap();
    let p = FootstepPlanner::default();
    let map = FootstepMap::new(&floor, &p.params).unwrap();
    let reach = FootstepReach::new(&map, &p.params).unwrap();
    let (start, goal) = (FeetPose::new(0.4, 1.0, 0.0), FeetPose::new(2.4, 1.0, 0.0));
    let mut ws = FootstepWorkspace::default();
    let plain = p
        .plan_on_bounded(&map, &reach, start, goal, &mut ws)
        .unwrap();
    // Accepting everything: the same plan.
    let mut all = Post {
        post: (-10.0, -10.0),
        radius: 0.0,
        calls: 0,
    };
    let same = p
        .plan_on_checked(&map, Some(&reach), start, goal, &mut ws, &mut all)
        .unwrap();
    assert_eq!(same, plain);
    assert!(all.calls >= plain.steps.len());
    // A post on the straight line: the plain plan passes within 0.15 m of
    // it, the checked one keeps every midpoint farther.
    let mut post = Post {
        post: (1.4, 1.0),
        radius: 0.15,
        calls: 0,
    };
    let near = midpoints(&p, start, &plain.steps)
        .iter()
        .any(|m| (m.x - 1.4).hypot(m.y - 1.0) <= 0.15);
    assert!(near, "the plain plan walks through the post");
    let around = p
        .plan_on_checked(&map, Some(&reach), start, goal, &mut ws, &mut post)
        .unwrap();
    for m in midpoints(&p, start, &around.steps) {
        assert!((m.x - 1.4).hypot(m.y - 1.0) > 0.15, "{m:?}");
    }
    let last = around.steps.len();
    assert!(last >= plain.steps.len());
    // A check that rejects every step: no plan, but an empty walk is still
    // a walk.
    let r = p.plan_on_checked(&map, Some(&reach), start, goal, &mut ws, &mut Nothing);
    assert!(
        matches!(
            r,
            Err(FootstepError::NoPath) | Err(FootstepError::BudgetExhausted { .. })
        ),
        "{r:?}"
    );
    let here = p
        .plan_on_checked(&map, Some(&reach), start, start, &mut ws, &mut Nothing)
        .unwrap();
    assert!(here.steps.is_empty());
}

#[test]
fn a_post_at_the_goal_leaves_no_plan() {
    // The goal midpoint itself is rejected: no goal state passes.
    let floor = Grid2D::filled(Point2::origin(), 0.02, 100, 80, false).unwrap();
    let p = FootstepPlanner::default();
    let map = FootstepMap::new(&floor, &p.params).unwrap();
    let (start, goal) = (FeetPose::new(0.4, 0.8, 0.0), FeetPose::new(1.2, 0.8, 0.0));
    let mut post = Post {
        post: (1.2, 0.8),
        radius: 0.05,
        calls: 0,
    };
    let mut ws = FootstepWorkspace::default();
    let r = p.plan_on_checked(&map, None, start, goal, &mut ws, &mut post);
    assert!(
        matches!(
            r,
            Err(FootstepError::NoPath) | Err(FootstepError::BudgetExhausted { .. })
        ),
        "{r:?}"
    );
}
