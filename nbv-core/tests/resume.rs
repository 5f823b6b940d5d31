//! Saving the planner's state between iterations and going on from it
//! (`Planner::start`, `step`, `resume`, `PlannerState`): a run stepped,
//! its state saved as JSON and read back, then resumed, gives the report
//! of the run made in one go, and the events of both are the same.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use nbv_core::{Behavior, Event, PlannerConfig, PlannerState, RunReport, Termination};

fn without_wall(r: RunReport) -> RunReport {
    r.without_wall_times()
}

/// Three views whose observations reveal nothing: each executed one is
/// remembered, so the run depends on the memory carried across iterations.
fn fruitless_planner() -> FakePlanner {
    let gen = FakeGen::repeat(batch(0..3), 4);
    let eval = FakeEval::new(&[(0, 6000.0), (1, 7000.0), (2, 8000.0)]);
    let exec = FakeExec::feasible([0, 1, 2]);
    let cfg = PlannerConfig {
        max_iterations: 10,
        ..PlannerConfig::default()
    };
    planner(gen, eval, exec, cfg)
}

#[test]
fn a_run_resumed_from_a_saved_state_ends_as_the_run_in_one_go() {
    let mut names_whole = Vec::new();
    let whole = fruitless_planner()
        .run(&mut |e: &Event<'_>| names_whole.push(e.name()))
        .unwrap();
    assert_eq!(whole.iterations.len(), 4);

    for k in 0..=4 {
        let mut p = fruitless_planner();
        let mut names = Vec::new();
        let mut obs = |e: &Event<'_>| names.push(e.name());
        let mut state = p.start(&mut obs).unwrap();
        for _ in 0..k {
            assert!(!p.step(&mut state, &mut obs).unwrap() || k == 4);
        }
        assert_eq!(state.next_iteration(), k);
        if k == 2 {
            assert_eq!(state.remembered(), 2);
            assert_eq!(state.behavior(), Behavior::Target);
        }
        let json = serde_json::to_string(&state).unwrap();
        let back: PlannerState = serde_json::from_str(&json).unwrap();
        assert_eq!(back, state);
        let report = p.resume(back, &mut obs).unwrap();
        assert_eq!(
            without_wall(report.clone()),
            without_wall(whole.clone()),
            "k = {k}"
        );
        assert_eq!(names, names_whole, "k = {k}");
        assert_eq!(p.executor().executed, vec![2, 1, 0]);
        assert!(report.wall_s >= 0.0);
    }
}

#[test]
fn the_memory_is_part_of_the_state() {
    // The planner keeps nothing of its own across iterations: stepped from
    // a state that remembers nothing, it executes the fruitless view again;
    // stepped from the state that remembers it, it goes on to the next.
    let mut p = fruitless_planner();
    let fresh = p.start(&mut ()).unwrap();
    let mut state = fresh.clone();
    p.step(&mut state, &mut ()).unwrap();
    assert_eq!(state.remembered(), 1);
    p.step(&mut fresh.clone(), &mut ()).unwrap();
    assert_eq!(p.executor().executed, vec![2, 2]);
    p.step(&mut state, &mut ()).unwrap();
    assert_eq!(p.executor().executed, vec![2, 2, 1]);
}

#[test]
fn a_finished_state_is_not_stepped_again() {
    let mut p = fruitless_planner();
    let mut state = p.start(&mut ()).unwrap();
    while !p.step(&mut state, &mut ()).unwrap() {}
    let done = state.clone();
    assert!(p.step(&mut state, &mut ()).unwrap());
    assert_eq!(state, done);
    let report = p.finish(state, &mut ());
    assert_eq!(
        report.termination,
        Termination::AllUnreachable {
            behavior: Behavior::Target
        }
    );
}

#[test]
fn the_iteration_cap_ends_a_resumed_run() {
    let mut p = planner(
        FakeGen::repeat(batch(0..3), 10),
        FakeEval::new(&[(0, 6000.0), (1, 7000.0), (2, 8000.0)]),
        FakeExec::feasible([0, 1, 2]),
        config(2),
    );
    let mut state = p.start(&mut ()).unwrap();
    assert!(!p.step(&mut state, &mut ()).unwrap());
    assert!(p.step(&mut state, &mut ()).unwrap());
    assert_eq!(state.report().termination, Termination::MaxIterations);
    assert_eq!(state.next_iteration(), 2);
}
