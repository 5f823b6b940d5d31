//! The extension that ends EXPLORATION once no TARGET view is left
//! (`PlannerConfig::explore_only_for_target_views`), driven by scripted
//! fakes on hand-made ground maps: which TARGET views count (feet reachable
//! through cells not known to be blocked), when the run ends, and that the
//! paper's listing is kept when the extension is off.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use nalgebra::Point2;
use nbv_core::{Behavior, Grid2D, IterationOutcome, PlannerConfig, Termination};

const T: Behavior = Behavior::Target;
const E: Behavior = Behavior::Exploration;

/// 20 x 20 cells of 0.1 m from (-1, -1): the robot (feet at the origin)
/// and the candidates (feet at x = id / 100) inside.
fn grid(value: bool) -> Grid2D<bool> {
    Grid2D::filled(Point2::new(-1.0, -1.0), 0.1, 20, 20, value).unwrap()
}

/// M2D and MU with a closed ring of cells around the feet of candidate
/// `id` (Chebyshev distance 2 in cells); the ring is observed occupied
/// when `observed`, else unknown (blocked in M2D and unknown in MU).
fn ring_around(id: u32, observed: bool) -> (Grid2D<bool>, Grid2D<bool>) {
    let (mut m2d, mut mu) = (grid(false), grid(false));
    let f = cand(id).feet;
    let ci = ((f.x + 1.0) / 0.1).floor() as i64;
    let cj = ((f.y + 1.0) / 0.1).floor() as i64;
    for j in cj - 2..=cj + 2 {
        for i in ci - 2..=ci + 2 {
            if (i - ci).abs().max((j - cj).abs()) == 2 {
                let k = j as usize * 20 + i as usize;
                m2d.data[k] = true;
                mu.data[k] = !observed;
            }
        }
    }
    (m2d, mu)
}

fn planner_on(
    ground: (Grid2D<bool>, Grid2D<bool>),
    gen: FakeGen,
    eval: FakeEval,
    exec: FakeExec,
    cfg: PlannerConfig,
) -> FakePlanner {
    let mut map = FakeMap::default();
    map.ground_override = Some(ground);
    nbv_core::Planner::new(map, gen, eval, exec, poi(), cfg).unwrap()
}

fn with_check(max_iterations: usize) -> PlannerConfig {
    PlannerConfig {
        explore_only_for_target_views: true,
        ..config(max_iterations)
    }
}

#[test]
fn exploration_ends_when_no_target_view_reaches_the_threshold() {
    // it 0 TARGET: best 100 < g_th -> EXPLORATION.
    // it 1 EXPLORATION: the TARGET views (ids 50, 60) are open but score
    // 100 and 5499: the run ends before any EXPLORATION view is generated.
    let gen = FakeGen::new(vec![batch([50, 60]), batch([50, 60]), batch(10..13)]);
    let eval = FakeEval::new(&[(50, 100.0), (60, 5499.0), (11, 9000.0)]);
    let exec = FakeExec::new(&[(11, Reach::Feasible)]);
    let mut p = planner_on((grid(false), grid(false)), gen, eval, exec, with_check(30));
    let report = p.run(&mut ()).unwrap();
    assert_eq!(report.termination, Termination::NoTargetViewLeft);
    assert!(report.termination.is_algorithm_end());
    assert_eq!(report.iterations.len(), 2);
    let r1 = &report.iterations[1];
    assert_eq!(r1.behavior, E);
    assert_eq!(r1.outcome, IterationOutcome::Terminated);
    let left = r1.target_views_left.unwrap();
    assert_eq!((left.generated, left.open), (2, 2));
    assert!(!left.found);
    assert_eq!(left.best_gain, 5499.0);
    // GenPOIViewPoses twice (line 5, then the check); no EXPLORATION views.
    assert_eq!(p.generator().behaviors(), vec![T, T]);
    assert!(p.executor().checked.is_empty());
    assert_eq!(report.iterations[0].target_views_left, None);
}

#[test]
fn an_open_target_view_above_the_threshold_keeps_exploration_going() {
    // it 1: TARGET view 60 (whether it is feasible does not matter to the
    // check) scores 9000: EXPLORATION goes on and reaches view 11; the cap
    // of 2 iterations ends the run.
    let gen = FakeGen::new(vec![batch([50]), batch([50, 60]), batch(10..13)]);
    let eval = FakeEval::new(&[(50, 100.0), (60, 9000.0), (11, 9000.0)]);
    let exec = FakeExec::new(&[(11, Reach::Feasible)]);
    let mut p = planner_on((grid(false), grid(false)), gen, eval, exec, with_check(2));
    let report = p.run(&mut ()).unwrap();
    let r1 = &report.iterations[1];
    assert_eq!(r1.behavior, E);
    assert_eq!(r1.outcome, IterationOutcome::Observed);
    let left = r1.target_views_left.unwrap();
    assert!(left.found);
    assert_eq!(left.best_gain, 9000.0);
    assert_eq!(p.generator().behaviors(), vec![T, T, E]);
    assert_eq!(p.executor().checked, vec![11]);
    assert_eq!(report.termination, Termination::MaxIterations);
}

#[test]
fn target_views_behind_observed_walls_do_not_count_unknown_ones_do() {
    let script = || {
        (
            FakeGen::new(vec![batch([50]), batch([50]), batch(10..13)]),
            FakeEval::new(&[(50, 9000.0), (11, 9000.0)]),
        )
    };
    // Observed walls all round view 50's feet: no path can reach it.
    let (gen, eval) = script();
    // it 0: view 50 (9000) is not feasible: every candidate unreachable
    // switches to EXPLORATION under this policy.
    let cfg = PlannerConfig {
        on_all_unreachable: nbv_core::UnreachablePolicy::SwitchToExploration,
        ..with_check(30)
    };
    let exec = FakeExec::new(&[(50, Reach::NoWalk), (11, Reach::Feasible)]);
    let mut p = planner_on(ring_around(50, true), gen, eval, exec, cfg.clone());
    let report = p.run(&mut ()).unwrap();
    let left = report.iterations[1].target_views_left.unwrap();
    assert_eq!((left.generated, left.open, left.evaluated), (1, 0, 0));
    assert_eq!(report.termination, Termination::NoTargetViewLeft);

    // The same ring unknown: exploring may yet open a way in.
    let (gen, eval) = script();
    let exec = FakeExec::new(&[(50, Reach::NoWalk), (11, Reach::Feasible)]);
    let cfg = PlannerConfig {
        max_iterations: 2,
        ..cfg
    };
    let mut p = planner_on(ring_around(50, false), gen, eval, exec, cfg);
    let report = p.run(&mut ()).unwrap();
    let left = report.iterations[1].target_views_left.unwrap();
    assert_eq!((left.generated, left.open), (1, 1));
    assert!(left.found);
    assert_eq!(report.iterations[1].outcome, IterationOutcome::Observed);
}

/// A view whose feet lie within `r_e` of an observed obstacle can never
/// pass FilterPoses (M2D^e keeps that cell blocked): it is not open; one
/// farther away is.
#[test]
fn target_views_beside_an_observed_obstacle_are_not_open() {
    // View 60's feet are in cell (16, 10); the obstacle in cell (18, 10).
    let ground = || {
        let (mut m2d, mu) = (grid(false), grid(false));
        m2d.data[10 * 20 + 18] = true;
        (m2d, mu)
    };
    let run = |dilation: usize| {
        let gen = FakeGen::new(vec![batch([50]), batch([60]), batch(10..13)]);
        let eval = FakeEval::new(&[(50, 100.0), (60, 9000.0), (11, 9000.0)]);
        let exec = FakeExec::new(&[(11, Reach::Feasible)]);
        let mut cfg = with_check(2);
        cfg.ground.dilation = dilation;
        let mut p = planner_on(ground(), gen, eval, exec, cfg);
        let report = p.run(&mut ()).unwrap();
        (
            report.iterations[1].target_views_left.unwrap(),
            report.termination,
        )
    };
    // r_e = 2 (Table I) reaches the feet cell.
    let (left, end) = run(2);
    assert_eq!((left.generated, left.open, left.evaluated), (1, 0, 0));
    assert_eq!(end, Termination::NoTargetViewLeft);
    // r_e = 1 does not.
    let (left, end) = run(1);
    assert_eq!((left.generated, left.open), (1, 1));
    assert!(left.found);
    assert_eq!(end, Termination::MaxIterations);
}

#[test]
fn a_robot_outside_the_ground_maps_has_no_target_view_left() {
    let gen = FakeGen::new(vec![batch([50]), batch([50]), batch(10..13)]);
    let eval = FakeEval::new(&[(50, 100.0), (11, 9000.0)]);
    let mut exec = FakeExec::new(&[(11, Reach::Feasible)]);
    exec.feet = nbv_core::FeetPose::new(4.0, 4.0, 0.0);
    let mut p = planner_on((grid(false), grid(false)), gen, eval, exec, with_check(30));
    let report = p.run(&mut ()).unwrap();
    let left = report.iterations[1].target_views_left.unwrap();
    assert_eq!((left.generated, left.open), (1, 0));
    assert_eq!(report.termination, Termination::NoTargetViewLeft);
}

#[test]
fn without_the_extension_exploration_follows_the_listing() {
    let gen = FakeGen::new(vec![batch([50, 60]), batch(10..13)]);
    let eval = FakeEval::new(&[(50, 100.0), (60, 5499.0), (11, 9000.0)]);
    let exec = FakeExec::new(&[(11, Reach::Feasible)]);
    let mut p = planner_on((grid(false), grid(false)), gen, eval, exec, config(2));
    let report = p.run(&mut ()).unwrap();
    assert_eq!(p.generator().behaviors(), vec![T, E]);
    assert_eq!(report.iterations[1].outcome, IterationOutcome::Observed);
    assert_eq!(report.iterations[1].target_views_left, None);
    assert_eq!(report.iterations[1].durations_s.target_views_left, 0.0);
}
