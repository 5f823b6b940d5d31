//! Faults of the robot: an executor that stopped the robot
//! ([`ExecError::Stopped`]) ends the run with [`Termination::RobotFault`] at
//! once, whatever `max_consecutive_failures` allows, and says whether it
//! was a fall; and the diagnostic event when FilterPoses removes every
//! candidate because the robot's own cell is blocked.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use nbv_core::{ExecError, FeetPose, IterationOutcome, Termination};

#[test]
fn a_stopped_robot_ends_the_run_on_the_first_fault() {
    for (cause, fall) in [
        (ExecError::fall("fell on a walk"), true),
        (ExecError::communication("connection lost"), false),
    ] {
        let gen = FakeGen::repeat(batch(0..1), 10);
        let eval = FakeEval::new(&[(0, 6000.0)]);
        let mut exec = FakeExec::feasible([0]);
        exec.execute_script.push_back(Err((
            ExecError::Stopped(Box::new(cause.clone())),
            FeetPose::default(),
        )));
        let mut cfg = config(10);
        cfg.max_consecutive_failures = 5;
        let mut p = planner(gen, eval, exec, cfg);
        let mut rec = Recorder::default();
        let report = p.run(&mut rec).unwrap();
        assert_eq!(report.iterations.len(), 1, "{cause}");
        assert_eq!(p.executor().executed.len(), 1, "nothing after the fault");
        match &report.termination {
            Termination::RobotFault { error, fall: f } => {
                assert_eq!(*f, fall);
                assert!(error.contains(&cause.to_string()), "{error}");
                assert!(error.starts_with("the robot was stopped"), "{error}");
            }
            other => panic!("{other:?}"),
        }
        assert!(report.termination.is_fault());
        assert!(matches!(
            report.iterations[0].outcome,
            IterationOutcome::ExecutionFailed { .. }
        ));
        assert_eq!(rec.names.last(), Some(&"terminated"));
    }
}

#[test]
fn an_unstopped_fall_is_still_a_recorded_failure() {
    // a simulated robot's fall (not `Stopped`) keeps the old behaviour
    let gen = FakeGen::repeat(batch(0..1), 3);
    let eval = FakeEval::new(&[(0, 6000.0)]);
    let mut exec = FakeExec::feasible([0]);
    exec.execute_script
        .push_back(Err((ExecError::fall("slipped"), FeetPose::default())));
    let mut p = planner(gen, eval, exec, config(3));
    let report = p.run(&mut ()).unwrap();
    assert_eq!(report.termination, Termination::MaxIterations);
    assert!(!report.termination.is_fault());
    assert_eq!(report.failures.len(), 1);
}

#[test]
fn the_cause_of_a_stop_is_the_innermost_error() {
    let e = ExecError::Stopped(Box::new(ExecError::Stopped(Box::new(ExecError::fall("x")))));
    assert!(
        matches!(e.cause(), ExecError::Fall { what, source: None } if what == "x"),
        "{e:?}"
    );
    let c = ExecError::communication("y");
    assert!(std::ptr::eq(c.cause(), &c));
}

#[test]
fn a_blocked_robot_cell_is_reported_when_every_candidate_is_filtered() {
    // FakeMap's grid: 4x4 free cells from (-5, -5); the robot outside it.
    let mut gen = FakeGen::repeat(batch(0..3), 1);
    gen.drop = vec![vec![0, 1, 2]];
    let mut exec = FakeExec::feasible([0, 1, 2]);
    exec.feet = FeetPose::new(3.0, 3.0, 0.0);
    let mut p = planner(gen, FakeEval::default(), exec, config(1));
    let mut seen = Vec::new();
    let mut obs = |e: &nbv_core::Event<'_>| {
        if let nbv_core::Event::RobotCellBlocked {
            feet,
            removed,
            outside,
        } = e
        {
            seen.push((*feet, *removed, *outside));
        }
    };
    p.run(&mut obs).unwrap();
    assert_eq!(seen, vec![(FeetPose::new(3.0, 3.0, 0.0), 3, true)]);

    // the robot on a free cell: every candidate filtered, but no event
    let mut gen = FakeGen::repeat(batch(0..3), 1);
    gen.drop = vec![vec![0, 1, 2]];
    let mut exec = FakeExec::feasible([0, 1, 2]);
    let cell = nbv_core::GroundMapParams::default().cell;
    exec.feet = FeetPose::new(-5.0 + 1.5 * cell, -5.0 + 1.5 * cell, 0.0);
    let mut p = planner(gen, FakeEval::default(), exec, config(1));
    let mut names = Vec::new();
    p.run(&mut |e: &nbv_core::Event<'_>| names.push(e.name()))
        .unwrap();
    assert!(names.contains(&"filter_poses"));
    assert!(!names.contains(&"robot_cell_blocked"), "{names:?}");
}
