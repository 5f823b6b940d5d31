//! Every branch of Algorithm 1 as `Planner` runs it, driven by scripted
//! fake components: the order in which candidates are checked, the exact
//! event sequence, the counts of each iteration record and the reason the
//! run ended.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use nbv_core::{
    Behavior, CheckOutcome, ExecError, FeetPose, IterationOutcome, RunReport, Termination,
    UnreachablePolicy,
};

const T: Behavior = Behavior::Target;
const E: Behavior = Behavior::Exploration;

fn names(parts: &[&[&'static str]]) -> Vec<&'static str> {
    parts.iter().flat_map(|p| p.iter().copied()).collect()
}

fn checks(n: usize) -> Vec<&'static str> {
    vec!["check_candidate"; n]
}

const OBSERVED: &[&str] = &["walk_and_primitive", "observation", "iteration_end"];
const END: &[&str] = &["iteration_end"];
const SWITCH: &[&str] = &["iteration_end", "behavior_changed"];

#[test]
fn initial_scan_fuses_its_frames_and_starts_in_target() {
    let mut exec = FakeExec::default();
    exec.scan_frames = vec![frame(0.0, true), frame(0.1, false), frame(0.2, true)];
    let gen = FakeGen::new(vec![vec![]]);
    let mut p = planner(gen, FakeEval::default(), exec, config(1));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    assert_eq!(report.initial_frames, 2);
    assert_eq!(report.initial_rejected_frames, 1);
    assert_eq!(report.initial_scan_s, SCAN_S);
    // FakeMap: unknown = 99 - fused.
    assert_eq!(report.initial_unknown_poi_voxels, 97);
    assert_eq!(p.map().fused_stamps, vec![0.0, 0.2]);
    assert_eq!(rec.names[0], "initial_scan");
    assert_eq!(p.generator().behaviors(), vec![T]);
    assert_eq!(report.iterations[0].behavior, T);
}

#[test]
fn candidates_are_checked_by_decreasing_gain_until_one_is_feasible() {
    // Ids 0..6; gains make the order 1, 3 (tie with 1, higher index), 2, 0, then 5, 4 below g_th.
    let gains = [
        (0, 5600.0),
        (1, 9000.0),
        (2, 7000.0),
        (3, 9000.0),
        (4, 100.0),
        (5, 5499.0),
    ];
    let exec = FakeExec::new(&[
        (1, Reach::Collision),
        (3, Reach::NoWalk),
        (2, Reach::Feasible),
        (0, Reach::Feasible),
    ]);
    let gen = FakeGen::new(vec![batch(0..6)]);
    let mut p = planner(gen, FakeEval::new(&gains), exec, config(1));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();

    assert_eq!(p.executor().checked, vec![1, 3, 2]);
    assert_eq!(rec.checks, vec![1, 3, 2]);
    assert_eq!(p.executor().executed, vec![2]);
    assert_eq!(
        rec.names,
        names(&[
            &["initial_scan"],
            &head(T),
            &checks(3),
            OBSERVED,
            &["terminated"]
        ])
    );
    let r = &report.iterations[0];
    assert_eq!(
        (
            r.generated,
            r.filtered,
            r.evaluated,
            r.collision_checked,
            r.walk_planned
        ),
        (6, 6, 6, 3, 2)
    );
    assert_eq!(r.best_gain, Some(9000.0));
    let outcomes: Vec<_> = r.checks.iter().map(|c| c.outcome.clone()).collect();
    assert_eq!(
        outcomes,
        vec![
            CheckOutcome::PrimitiveCollision,
            CheckOutcome::WalkInfeasible {
                reason: "no path to 3".into()
            },
            CheckOutcome::Feasible
        ]
    );
    assert_eq!(
        r.checks.iter().map(|c| c.gain).collect::<Vec<_>>(),
        vec![9000.0, 9000.0, 7000.0]
    );
    let chosen = r.chosen.unwrap();
    assert_eq!((chosen.index, chosen.gain), (2, 7000.0));
    assert_eq!(chosen.candidate, cand(2));
    assert_eq!(r.outcome, IterationOutcome::Observed);
    assert_eq!(r.feet_before, FeetPose::new(-1.0, -1.0, 0.0));
    assert_eq!(p.executor().feet, cand(2).feet, "the robot stands at p_i");
    // Two observation frames fused: unknown 97 -> 95.
    assert_eq!((r.frames, r.rejected_frames), (2, 0));
    assert_eq!(r.unknown_poi_voxels, 95);
    assert_eq!(report.unknown_curve(), vec![97, 95]);
    let d = r.durations_s;
    assert_eq!(d.check_mov_primitive_collisions, 3.0 * COLLISION_S);
    assert_eq!(d.plan_walk_to, 2.0 * WALK_PLAN_S);
    assert_eq!(
        (d.walk_to, d.execute_mov_primitive, d.observation),
        (WALK_S, PRIMITIVE_S, OBSERVE_S)
    );
    assert_eq!(d.gen_exploration_view_poses, 0.0);
    assert_eq!(r.execution.unwrap().steps, 7);
    assert_eq!(report.termination, Termination::MaxIterations);
    assert_eq!(report.nbvs().count(), 1);
}

#[test]
fn indices_refer_to_the_filtered_batch() {
    // FilterPoses drops ids 0 and 2; the record's indices are positions after filtering.
    let mut gen = FakeGen::new(vec![batch(0..5)]);
    gen.drop = vec![vec![0, 2]];
    let gains = [(1, 6000.0), (3, 8000.0), (4, 7000.0)];
    let exec = FakeExec::new(&[(4, Reach::Feasible)]);
    let mut p = planner(gen, FakeEval::new(&gains), exec, config(1));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    let r = &report.iterations[0];
    assert_eq!((r.generated, r.filtered, r.evaluated), (5, 3, 3));
    assert_eq!(p.evaluator().calls.borrow()[0].1, vec![1, 3, 4]);
    // Filtered batch is [1, 3, 4]: 3 (index 1) then 4 (index 2).
    assert_eq!(p.executor().checked, vec![3, 4]);
    assert_eq!(rec.checks, vec![1, 2]);
    assert_eq!(r.chosen.unwrap().index, 2);
    assert_eq!(r.chosen.unwrap().candidate, cand(4));
    assert_eq!(
        (rec.generated.clone(), rec.kept.clone()),
        (vec![5], vec![3])
    );
}

#[test]
fn a_gain_equal_to_the_threshold_is_checked() {
    let gen = FakeGen::new(vec![batch(0..2)]);
    let exec = FakeExec::new(&[(0, Reach::Feasible)]);
    let eval = FakeEval::new(&[(0, 5500.0), (1, 5499.999)]);
    let mut p = planner(gen, eval, exec, config(1));
    let report = p.run(&mut ()).unwrap();
    assert_eq!(p.executor().checked, vec![0]);
    assert_eq!(report.iterations[0].outcome, IterationOutcome::Observed);
}

#[test]
fn low_gain_switches_to_exploration_and_an_exploration_view_switches_back() {
    // it 0 TARGET: best gain below g_th -> EXPLORATION, nothing checked.
    // it 1 EXPLORATION: id 11 reached -> TARGET.
    // it 2 TARGET: low gain -> EXPLORATION.
    // it 3 EXPLORATION: low gain -> the run ends (lines 14-15).
    let gen = FakeGen::new(vec![batch(0..3), batch(10..13), batch(0..3), batch(10..13)]);
    let eval = FakeEval::new(&[
        (0, 5000.0),
        (1, 10.0),
        (2, 0.0),
        (10, 6000.0),
        (11, 9000.0),
        (12, 1.0),
    ])
    .with_raw(vec![5000.0, 10.0, 0.0])
    .with_raw(vec![6000.0, 9000.0, 1.0])
    // Id 11 scored again right after its observation.
    .with_raw(vec![120.0])
    .with_raw(vec![5000.0, 10.0, 0.0])
    .with_raw(vec![5400.0, 20.0, 1.0]);
    let exec = FakeExec::new(&[(10, Reach::Feasible), (11, Reach::Feasible)]);
    let mut p = planner(gen, eval, exec, config(30));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();

    assert_eq!(p.generator().behaviors(), vec![T, E, T, E]);
    assert_eq!(
        p.evaluator()
            .calls
            .borrow()
            .iter()
            .map(|c| c.0)
            .collect::<Vec<_>>(),
        vec![T, E, E, T, E]
    );
    assert_eq!(p.evaluator().calls.borrow()[2].1, vec![11]);
    assert_eq!(p.executor().checked, vec![11]);
    assert_eq!(
        rec.names,
        names(&[
            &["initial_scan"],
            &head(T),
            SWITCH,
            &head(E),
            &checks(1),
            OBSERVED,
            &["behavior_changed"],
            &head(T),
            SWITCH,
            &head(E),
            END,
            &["terminated"],
        ])
    );
    assert_eq!(rec.behavior_changes, vec![(T, E), (E, T), (T, E)]);
    let outcomes: Vec<_> = report
        .iterations
        .iter()
        .map(|r| r.outcome.clone())
        .collect();
    assert_eq!(
        outcomes,
        vec![
            IterationOutcome::LowGainSwitch,
            IterationOutcome::Observed,
            IterationOutcome::LowGainSwitch,
            IterationOutcome::Terminated
        ]
    );
    let behaviors: Vec<_> = report.iterations.iter().map(|r| r.behavior).collect();
    assert_eq!(behaviors, vec![T, E, T, E]);
    assert_eq!(report.termination, Termination::LowGainInExploration);
    assert_eq!(report.iterations[0].collision_checked, 0);
    assert_eq!(report.iterations[0].best_gain, Some(5000.0));
    assert_eq!(report.iterations[3].best_gain, Some(5400.0));
    let r1 = &report.iterations[1];
    assert!(r1.durations_s.gen_exploration_view_poses >= 0.0);
    assert_eq!(r1.durations_s.gen_poi_view_poses, 0.0);
    assert_eq!(r1.chosen.unwrap().index, 1);
    // The exploration view moved the feet; the next iteration starts there.
    assert_eq!(report.iterations[2].feet_before, cand(11).feet);
    assert_eq!(p.generator().calls.borrow()[2].1, cand(11).feet);
    // Frontier counts reach the observer and Generate2DMap runs every iteration.
    assert_eq!(rec.frontiers, vec![3, 3, 3, 3]);
    assert_eq!(p.map().ground_calls(), 4);
}

#[test]
fn empty_candidate_sets_switch_in_target_and_end_in_exploration() {
    // it 0: nothing generated in TARGET; it 1: FilterPoses removes everything in EXPLORATION.
    let mut gen = FakeGen::new(vec![vec![], batch(0..2)]);
    gen.drop = vec![vec![], vec![0, 1]];
    let mut p = planner(gen, FakeEval::new(&[]), FakeExec::default(), config(30));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    assert_eq!(
        rec.names,
        names(&[
            &["initial_scan"],
            &head(T),
            SWITCH,
            // FakeExec stands outside FakeMap's grid: the planner says why
            // everything was filtered
            &[
                "iteration_start",
                "generate_2d_map",
                "gen_exploration_view_poses",
                "filter_poses",
                "robot_cell_blocked",
                "evaluate_poses"
            ],
            END,
            &["terminated"]
        ])
    );
    assert_eq!(report.termination, Termination::NoCandidates);
    let (a, b) = (&report.iterations[0], &report.iterations[1]);
    assert_eq!((a.generated, a.filtered, a.evaluated), (0, 0, 0));
    assert_eq!((b.generated, b.filtered, b.evaluated), (2, 0, 0));
    assert_eq!((a.best_gain, b.best_gain), (None, None));
    assert_eq!(a.outcome, IterationOutcome::LowGainSwitch);
    assert_eq!(b.outcome, IterationOutcome::Terminated);
    assert!(p.executor().checked.is_empty());
}

#[test]
fn unreachable_candidates_then_a_low_gain_take_the_low_gain_branch() {
    // Algorithm 1 as listed: the loop of line 12 meets id 3 below g_th after
    // three unreachable ones, so line 13 fires (TARGET -> EXPLORATION); the
    // "all unreachable" end is only for a loop that runs out of candidates.
    let gen = FakeGen::new(vec![batch(0..4)]);
    let eval = FakeEval::new(&[(0, 6000.0), (1, 8000.0), (2, 7000.0), (3, 10.0)]);
    let exec = FakeExec::new(&[(0, Reach::NoWalk), (3, Reach::Feasible)]);
    let mut p = planner(gen, eval, exec, config(1));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    // id 3 is feasible but below g_th: never checked.
    assert_eq!(p.executor().checked, vec![1, 2, 0]);
    assert_eq!(
        rec.names,
        names(&[
            &["initial_scan"],
            &head(T),
            &checks(3),
            SWITCH,
            &["terminated"]
        ])
    );
    let r = &report.iterations[0];
    assert_eq!((r.collision_checked, r.walk_planned), (3, 1));
    assert_eq!(r.chosen, None);
    assert_eq!(r.outcome, IterationOutcome::LowGainSwitch);
    assert_eq!(report.termination, Termination::MaxIterations);
    assert!(p.executor().executed.is_empty());
}

#[test]
fn every_candidate_unreachable_ends_the_run_by_default() {
    let gen = FakeGen::new(vec![batch(0..3)]);
    let eval = FakeEval::new(&[(0, 6000.0), (1, 6000.0), (2, 8000.0)]);
    let exec = FakeExec::new(&[(0, Reach::NoWalk)]);
    let mut p = planner(gen, eval, exec, config(30));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    assert_eq!(p.executor().checked, vec![2, 0, 1]);
    assert_eq!(
        rec.names,
        names(&[
            &["initial_scan"],
            &head(T),
            &checks(3),
            END,
            &["terminated"]
        ])
    );
    assert_eq!(
        report.termination,
        Termination::AllUnreachable { behavior: T }
    );
    let r = &report.iterations[0];
    assert_eq!((r.collision_checked, r.walk_planned), (3, 1));
    assert_eq!(r.chosen, None);
    assert_eq!(r.outcome, IterationOutcome::Terminated);
    assert!(p.executor().executed.is_empty());
}

#[test]
fn switch_to_exploration_policy_on_all_unreachable() {
    // TARGET: all unreachable -> EXPLORATION; EXPLORATION: all unreachable -> end.
    let gen = FakeGen::new(vec![batch(0..2), batch(10..12)]);
    let eval = FakeEval::new(&[(0, 6000.0), (1, 7000.0), (10, 6000.0), (11, 5600.0)]);
    let mut cfg = config(30);
    cfg.on_all_unreachable = UnreachablePolicy::SwitchToExploration;
    let mut p = planner(gen, eval, FakeExec::default(), cfg);
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    assert_eq!(p.executor().checked, vec![1, 0, 10, 11]);
    assert_eq!(
        rec.names,
        names(&[
            &["initial_scan"],
            &head(T),
            &checks(2),
            SWITCH,
            &head(E),
            &checks(2),
            END,
            &["terminated"]
        ])
    );
    assert_eq!(
        report.iterations[0].outcome,
        IterationOutcome::UnreachableSwitch
    );
    assert_eq!(
        report.termination,
        Termination::AllUnreachable { behavior: E }
    );
}

#[test]
fn execute_failure_is_recorded_and_the_loop_goes_on_from_the_new_state() {
    // it 0: walk to id 1 ends in a contact, the robot stops at `stuck`;
    // it 1: planned from `stuck`, id 1 is reached and observed.
    let stuck = FeetPose::new(0.3, 0.2, 1.0);
    let gen = FakeGen::repeat(batch(0..2), 2);
    let eval = FakeEval::new(&[(0, 6000.0), (1, 7000.0)]);
    let mut exec = FakeExec::feasible([0, 1]);
    exec.execute_script.push_back(Err((
        ExecError::Contact {
            what: "left foot vs chair".into(),
        },
        stuck,
    )));
    let mut p = planner(gen, eval, exec, config(2));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    assert_eq!(
        rec.names,
        names(&[
            &["initial_scan"],
            &head(T),
            &checks(1),
            &["execution_failed", "iteration_end"],
            &head(T),
            &checks(1),
            OBSERVED,
            &["terminated"]
        ])
    );
    assert_eq!(p.executor().executed, vec![1, 1]);
    assert_eq!(report.contacts, 1);
    assert_eq!(report.failures.len(), 1);
    assert!(report.failures[0].contains("left foot vs chair"));
    assert_eq!(rec.errors, report.failures);
    let (a, b) = (&report.iterations[0], &report.iterations[1]);
    assert!(matches!(
        &a.outcome,
        IterationOutcome::ExecutionFailed { error } if error.contains("chair")
    ));
    assert_eq!(a.execution, None);
    assert_eq!(a.frames, 0);
    assert_eq!(a.behavior, T);
    assert_eq!(b.behavior, T, "a failure keeps the behaviour");
    assert_eq!(b.feet_before, stuck);
    assert_eq!(p.generator().calls.borrow()[1].1, stuck);
    assert_eq!(b.outcome, IterationOutcome::Observed);
    assert_eq!(report.termination, Termination::MaxIterations);
}

#[test]
fn observe_failure_keeps_the_walk_and_the_frames_fused_before_it() {
    let gen = FakeGen::repeat(batch(0..1), 1);
    let eval = FakeEval::new(&[(0, 6000.0)]);
    let mut exec = FakeExec::feasible([0]);
    exec.observe_script.push_back(ObserveStep {
        frames: 3,
        nan_frames: 1,
        result: Err(ExecError::fall("tripped during head sweep")),
    });
    let mut p = planner(gen, eval, exec, config(1));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    assert_eq!(
        rec.names,
        names(&[
            &["initial_scan"],
            &head(T),
            &checks(1),
            &["walk_and_primitive", "execution_failed", "iteration_end"],
            &["terminated"]
        ])
    );
    let r = &report.iterations[0];
    assert_eq!(r.execution.unwrap().walk_s, WALK_S);
    assert_eq!((r.frames, r.rejected_frames), (3, 1));
    assert_eq!(r.durations_s.walk_to, WALK_S);
    assert_eq!(r.durations_s.observation, 0.0);
    assert_eq!(p.map().fused, 2 + 3);
    assert_eq!(r.unknown_poi_voxels, 99 - 5);
    assert_eq!(report.contacts, 0, "a fall is not a contact");
    assert!(matches!(
        r.outcome,
        IterationOutcome::ExecutionFailed { .. }
    ));
}

#[test]
fn too_many_consecutive_failures_end_the_run() {
    // max_consecutive_failures = 2: failures 1 and 2 are tolerated, 3 ends the run.
    let gen = FakeGen::repeat(batch(0..1), 10);
    let eval = FakeEval::new(&[(0, 6000.0)]);
    let mut exec = FakeExec::feasible([0]);
    let here = FeetPose::new(-1.0, -1.0, 0.0);
    exec.execute_script.push_back(Err((
        ExecError::Contact {
            what: "knee vs table".into(),
        },
        here,
    )));
    exec.observe_script.push_back(ObserveStep {
        frames: 0,
        nan_frames: 0,
        result: Err(ExecError::communication("camera stream dropped")),
    });
    exec.execute_script.push_back(Ok(()));
    exec.execute_script.push_back(Err((
        ExecError::Contact {
            what: "head vs shelf".into(),
        },
        here,
    )));
    let mut cfg = config(30);
    cfg.max_consecutive_failures = 2;
    let mut p = planner(gen, eval, exec, cfg);
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    assert_eq!(report.iterations.len(), 3);
    assert_eq!(report.failures.len(), 3);
    assert_eq!(report.contacts, 2);
    assert!(matches!(
        &report.termination,
        Termination::TooManyFailures { last_error } if last_error.contains("head vs shelf")
    ));
    // The last iteration keeps its failure outcome rather than `Terminated`.
    assert!(matches!(
        report.iterations[2].outcome,
        IterationOutcome::ExecutionFailed { .. }
    ));
    assert_eq!(rec.names.last(), Some(&"terminated"));
    assert_eq!(
        rec.names
            .iter()
            .filter(|n| **n == "execution_failed")
            .count(),
        3
    );
}

#[test]
fn a_success_resets_the_failure_count() {
    // fail, success, fail, success with max_consecutive_failures = 1: never two in a row.
    let gen = FakeGen::repeat(batch(0..1), 4);
    let eval = FakeEval::new(&[(0, 6000.0)]);
    let mut exec = FakeExec::feasible([0]);
    let here = FeetPose::new(-1.0, -1.0, 0.0);
    let fall = || Err((ExecError::fall("slipped"), here));
    exec.execute_script = [fall(), Ok(()), fall(), Ok(())].into_iter().collect();
    let mut cfg = config(4);
    cfg.max_consecutive_failures = 1;
    let mut p = planner(gen, eval, exec, cfg);
    let report = p.run(&mut ()).unwrap();
    assert_eq!(report.termination, Termination::MaxIterations);
    assert_eq!(report.failures.len(), 2);
    assert_eq!(report.nbvs().count(), 2);
}

#[test]
fn zero_tolerated_failures_end_the_run_on_the_first() {
    let gen = FakeGen::repeat(batch(0..1), 4);
    let eval = FakeEval::new(&[(0, 6000.0)]);
    let mut exec = FakeExec::feasible([0]);
    exec.execute_script
        .push_back(Err((ExecError::fall("fell"), FeetPose::default())));
    let mut cfg = config(4);
    cfg.max_consecutive_failures = 0;
    let mut p = planner(gen, eval, exec, cfg);
    let report = p.run(&mut ()).unwrap();
    assert_eq!(report.iterations.len(), 1);
    assert!(matches!(
        report.termination,
        Termination::TooManyFailures { .. }
    ));
}

#[test]
fn max_iterations_bounds_the_run() {
    let gen = FakeGen::repeat(batch(0..2), 100);
    let eval = FakeEval::new(&[(0, 6000.0), (1, 7000.0)]);
    let mut p = planner(gen, eval, FakeExec::feasible([0, 1]), config(5));
    let mut rec = Recorder::default();
    let report = p.run(&mut rec).unwrap();
    assert_eq!(report.iterations.len(), 5);
    assert_eq!(report.termination, Termination::MaxIterations);
    assert_eq!(
        report
            .iterations
            .iter()
            .map(|r| r.index)
            .collect::<Vec<_>>(),
        (0..5).collect::<Vec<_>>()
    );
    assert_eq!(p.executor().executed, vec![1; 5]);
    let mut expected = vec!["initial_scan"];
    for _ in 0..5 {
        expected.extend(head(T));
        expected.extend(checks(1));
        expected.extend(OBSERVED);
    }
    expected.push("terminated");
    assert_eq!(rec.names, expected);
    // 2 scan frames + 2 per observation.
    assert_eq!(report.unknown_curve(), vec![97, 95, 93, 91, 89, 87]);
}

#[test]
fn the_check_cap_counts_as_all_unreachable() {
    let gen = FakeGen::new(vec![batch(0..4)]);
    let eval = FakeEval::new(&[(0, 9000.0), (1, 8000.0), (2, 7000.0), (3, 6000.0)]);
    let mut cfg = config(30);
    cfg.max_checks_per_iteration = 2;
    let mut p = planner(gen, eval, FakeExec::feasible([2, 3]), cfg);
    let report = p.run(&mut ()).unwrap();
    assert_eq!(p.executor().checked, vec![0, 1]);
    assert_eq!(
        report.termination,
        Termination::AllUnreachable { behavior: T }
    );
}

#[test]
fn the_check_cap_is_not_reached_when_low_gain_comes_first() {
    // cap 1: id 0 unreachable, id 1 below g_th -> low gain, a switch in TARGET.
    let gen = FakeGen::new(vec![batch(0..2)]);
    let eval = FakeEval::new(&[(0, 9000.0), (1, 10.0)]);
    let mut cfg = config(1);
    cfg.max_checks_per_iteration = 1;
    let mut p = planner(gen, eval, FakeExec::default(), cfg);
    let report = p.run(&mut ()).unwrap();
    assert_eq!(
        report.iterations[0].outcome,
        IterationOutcome::LowGainSwitch
    );
}

#[test]
fn body_regions_reach_the_planning_context() {
    use nbv_core::nalgebra::Point2;
    let mut exec = FakeExec::feasible([0]);
    exec.body = vec![nbv_core::FreeRegion::Cylinder {
        center: Point2::new(-1.0, -1.0),
        radius: 0.2,
        z_min: 0.0,
        z_max: 0.6,
    }];
    exec.blind = vec![nbv_core::FreeRegion::Box(bounds())];
    let mut cfg = config(2);
    cfg.known_free.free = vec![nbv_core::FreeRegion::Box(bounds())];
    let gen = FakeGen::repeat(batch(0..1), 2);
    let mut p = planner(gen, FakeEval::new(&[(0, 6000.0)]), exec, cfg);
    p.run(&mut ()).unwrap();
    // Config region + body region, every iteration (never accumulated).
    assert_eq!(*p.generator().free_regions_seen.borrow(), vec![2, 2]);
    assert_eq!(p.config().known_free.free.len(), 1);
    // The map got the same regions as its own argument: the configured
    // and body regions free, the swept one blind.
    let seen = p.map().regions_seen.lock().unwrap().clone();
    assert_eq!(seen.len(), 2);
    for r in seen {
        assert_eq!((r.free.len(), r.blind.len()), (2, 1));
        assert_eq!(r.free[0], nbv_core::FreeRegion::Box(bounds()));
        assert_eq!(r.blind[0], nbv_core::FreeRegion::Box(bounds()));
    }
}

#[test]
fn run_report_round_trips_through_json() {
    // A run that touches every record field: a switch, a failure with a
    // contact, an exploration view, rejected frames.
    let gen = FakeGen::new(vec![batch(0..2), batch(10..13), batch(0..2), batch(0..2)]);
    let eval = FakeEval::new(&[(0, 10.0), (1, 20.0), (10, 6000.0), (11, 6500.0), (12, 0.0)])
        .with_raw(vec![10.0, 20.0])
        .with_raw(vec![6000.0, 6500.0, 0.0])
        // Id 10 scored again right after its observation.
        .with_raw(vec![300.0])
        .with_raw(vec![7000.0, 8000.0]);
    let mut exec = FakeExec::new(&[
        (10, Reach::Feasible),
        (11, Reach::NoWalk),
        (0, Reach::Feasible),
    ]);
    exec.observe_script.push_back(ObserveStep {
        frames: 2,
        nan_frames: 2,
        result: Ok(OBSERVE_S),
    });
    exec.execute_script.push_back(Ok(()));
    exec.execute_script.push_back(Err((
        ExecError::Contact {
            what: "arm vs door".into(),
        },
        FeetPose::new(0.5, 0.5, -0.5),
    )));
    let mut p = planner(gen, eval, exec, config(4));
    let report = p.run(&mut ()).unwrap();
    assert_eq!(report.contacts, 1);
    assert_eq!(report.iterations[1].rejected_frames, 2);
    assert_eq!(report.iterations[1].gain_after_observation, Some(300.0));
    let json = serde_json::to_string_pretty(&report).unwrap();
    let back: RunReport = serde_json::from_str(&json).unwrap();
    assert_eq!(back, report);
    // Tagged enums keep readable names.
    assert!(json.contains("\"kind\": \"low_gain_switch\""));
    assert!(json.contains("\"result\": \"walk_infeasible\""));
    assert!(json.contains("\"behavior\": \"exploration\""));
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert!(v["termination"]["reason"].is_string());
}

/// Regression: without serde_json's `float_roundtrip` a gain such as
/// 11149.100958912955 came back one ulp off and the report was not equal
/// to itself after a JSON round trip.
#[test]
fn report_gains_round_trip_exactly() {
    let g = 11149.100958912955;
    let gen = FakeGen::new(vec![batch(0..1)]);
    let mut p = planner(
        gen,
        FakeEval::new(&[(0, g)]),
        FakeExec::feasible([0]),
        config(1),
    );
    let report = p.run(&mut ()).unwrap();
    let back: RunReport = serde_json::from_str(&serde_json::to_string(&report).unwrap()).unwrap();
    assert_eq!(back.iterations[0].best_gain, Some(g));
    assert_eq!(back, report);
}
