//! Shared helpers of the footstep tests: map builders and an independent
//! plan checker (step limits, free feet, free cells between the feet, goal
//! tolerance).
#![allow(dead_code, clippy::unwrap_used)]

use nbv_core::nalgebra::Point2;
use nbv_core::{geom::wrap_angle, FeetPose, Grid2D};
use nbv_kin::footstep::{foot_of, step_offset, FootstepMap, FootstepParams, FootstepPlan, Leg};

/// An all-free grid of `w x h` metres at `cell` metres.
pub fn floor(w: f64, h: f64, cell: f64) -> Grid2D<bool> {
    let nx = (w / cell).round() as usize;
    let ny = (h / cell).round() as usize;
    Grid2D::filled(Point2::origin(), cell, nx, ny, false).unwrap()
}

/// Marks every cell whose centre lies in `[x0, x1] x [y0, y1]` occupied.
pub fn block(g: &mut Grid2D<bool>, x0: f64, y0: f64, x1: f64, y1: f64) {
    for j in 0..g.height {
        for i in 0..g.width {
            let c = g.cell_center(i, j);
            if c.x >= x0 && c.x <= x1 && c.y >= y0 && c.y <= y1 {
                g.data[j * g.width + i] = true;
            }
        }
    }
}

/// Dense-sampling foot check, independent of the planner's geometry code.
pub fn foot_free_sampled(g: &Grid2D<bool>, p: &FeetPose, params: &FootstepParams) -> bool {
    let (a, b) = (0.5 * params.foot_length, 0.5 * params.foot_width);
    let (s, c) = p.theta.sin_cos();
    let n = 24;
    for u in 0..=n {
        for v in 0..=n {
            // Points strictly inside the rectangle (a hair in from the edges).
            let lu = (-a + 2.0 * a * u as f64 / n as f64) * 0.999;
            let lv = (-b + 2.0 * b * v as f64 / n as f64) * 0.999;
            let x = p.x + c * lu - s * lv;
            let y = p.y + s * lu + c * lv;
            match g.at_world(x, y) {
                Some(false) => {}
                _ => return false,
            }
        }
    }
    true
}

/// Checks a plan against the step limits, the map and the goal; panics with
/// a message naming the first violation.
pub fn check_plan(
    g: &Grid2D<bool>,
    params: &FootstepParams,
    start: FeetPose,
    goal: FeetPose,
    plan: &FootstepPlan,
) {
    let sep = params.separation;
    let mut feet = [
        foot_of(&start, Leg::Left, sep),
        foot_of(&start, Leg::Right, sep),
    ];
    let map = FootstepMap::new(g, params).unwrap();
    let mut last: Option<Leg> = None;
    let mut cost = 0.0;
    for (k, st) in plan.steps.iter().enumerate() {
        if let Some(l) = last {
            assert_ne!(l, st.leg, "step {k}: legs must alternate");
        }
        let sw = if st.leg == Leg::Left { 0 } else { 1 };
        let support = feet[1 - sw];
        let o = step_offset(&support, &st.pose, st.leg);
        assert!(
            params.limits.contains(&o, 1e-9),
            "step {k} outside the limits: {o:?}"
        );
        assert!(
            map.foot_free(&st.pose),
            "step {k}: foot in collision {:?}",
            st.pose
        );
        assert!(
            foot_free_sampled(g, &st.pose, params),
            "step {k}: sampled foot overlaps an occupied cell {:?}",
            st.pose
        );
        assert!(
            map.segment_free(support.x, support.y, st.pose.x, st.pose.y),
            "step {k}: an occupied cell between the feet"
        );
        cost += params.step_cost_of(&o);
        feet[sw] = st.pose;
        last = Some(st.leg);
    }
    assert!(
        (cost - plan.cost).abs() < 1e-6 * (1.0 + cost),
        "reported cost {} differs from the recomputed {cost}",
        plan.cost
    );
    let gf = [
        foot_of(&goal, Leg::Left, sep),
        foot_of(&goal, Leg::Right, sep),
    ];
    for k in 0..2 {
        assert!(
            feet[k].distance(&gf[k]) <= params.goal_position_tolerance + 1e-9,
            "final foot {k} {:?} is {} m from its goal",
            feet[k],
            feet[k].distance(&gf[k])
        );
        assert!(
            wrap_angle(feet[k].theta - gf[k].theta).abs() <= params.goal_angle_tolerance + 1e-9,
            "final foot {k} heading off"
        );
    }
}
