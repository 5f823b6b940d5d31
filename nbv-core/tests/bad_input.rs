//! Bad input never panics the planner: each case is a typed error (or a
//! reported outcome) whose message names what was wrong.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use nbv_core::nalgebra::{Point2, Point3};
use nbv_core::{
    ExecError, FeetPose, FreeRegion, IterationOutcome, MapError, Planner, PlannerConfig,
    PlannerError, Poi, Termination,
};

fn run_err(gen: FakeGen, eval: FakeEval, exec: FakeExec) -> PlannerError {
    let mut p = planner(gen, eval, exec, config(5));
    p.run(&mut ()).expect_err("the run must fail")
}

fn new_err(cfg: PlannerConfig, poi: Poi) -> PlannerError {
    match Planner::new(
        FakeMap::default(),
        FakeGen::default(),
        FakeEval::default(),
        FakeExec::default(),
        poi,
        cfg,
    ) {
        Ok(_) => panic!("Planner::new must refuse this input"),
        Err(e) => e,
    }
}

#[test]
fn nan_or_negative_gain_threshold_is_invalid_config() {
    for g in [f64::NAN, -1.0, f64::INFINITY, f64::NEG_INFINITY] {
        let cfg = PlannerConfig {
            gain_threshold: g,
            ..PlannerConfig::default()
        };
        let e = new_err(cfg, poi());
        assert!(
            matches!(
                &e,
                PlannerError::InvalidConfig {
                    parameter: "gain_threshold",
                    ..
                }
            ) && e.to_string().contains("gain_threshold"),
            "{g}: {e}"
        );
    }
    // 0 is allowed: every candidate is then checked.
    let cfg = PlannerConfig {
        gain_threshold: 0.0,
        ..PlannerConfig::default()
    };
    assert!(cfg.validate().is_ok());
}

#[test]
fn other_bad_config_values_are_invalid_config() {
    let bad = [
        PlannerConfig {
            max_iterations: 0,
            ..PlannerConfig::default()
        },
        PlannerConfig {
            max_checks_per_iteration: 0,
            ..PlannerConfig::default()
        },
        {
            let mut c = PlannerConfig::default();
            c.ground.cell = 0.0;
            c
        },
        {
            let mut c = PlannerConfig::default();
            c.ground.z_min = 1.0;
            c.ground.z_max = 0.5;
            c
        },
        {
            let mut c = PlannerConfig::default();
            c.known_free.blind.push(FreeRegion::Cylinder {
                center: Point2::new(0.0, f64::NAN),
                radius: 0.2,
                z_min: 0.0,
                z_max: 1.0,
            });
            c
        },
    ];
    for cfg in bad {
        assert!(matches!(
            new_err(cfg.clone(), poi()),
            PlannerError::InvalidConfig { .. }
        ));
    }
}

#[test]
fn bad_poi_is_invalid_poi() {
    let c = Point3::new(1.0, 1.0, 0.5);
    let bad = [
        Poi {
            center: Point3::new(f64::NAN, 1.0, 0.5),
            radius: 0.5,
        },
        Poi {
            center: c,
            radius: 0.0,
        },
        Poi {
            center: c,
            radius: -0.5,
        },
        Poi {
            center: c,
            radius: f64::NAN,
        },
        Poi {
            center: c,
            radius: f64::INFINITY,
        },
        // Outside the map bounds (-5..5, -5..5, 0..3).
        Poi {
            center: Point3::new(6.0, 0.0, 0.5),
            radius: 0.5,
        },
        Poi {
            center: Point3::new(0.0, 0.0, -0.1),
            radius: 0.5,
        },
    ];
    for p in bad {
        let e = new_err(PlannerConfig::default(), p);
        assert!(matches!(e, PlannerError::InvalidPoi { .. }), "{p:?}: {e}");
    }
    let e = new_err(
        PlannerConfig::default(),
        Poi {
            center: Point3::new(6.0, 0.0, 0.5),
            radius: 0.5,
        },
    );
    assert!(e.to_string().contains("outside the map bounds"), "{e}");
}

#[test]
fn nan_candidate_from_the_generator_is_invalid_candidate() {
    let mut b = batch(0..3);
    b[1].view.translation.vector.y = f64::NAN;
    let e = run_err(
        FakeGen::new(vec![b]),
        FakeEval::default(),
        FakeExec::default(),
    );
    assert!(
        matches!(e, PlannerError::InvalidCandidate { index: 1 }),
        "{e}"
    );
    assert!(e.to_string().contains("candidate 1"));

    let mut b = batch(0..2);
    b[0].aim.z = f64::INFINITY;
    let e = run_err(
        FakeGen::new(vec![b]),
        FakeEval::default(),
        FakeExec::default(),
    );
    assert!(
        matches!(e, PlannerError::InvalidCandidate { index: 0 }),
        "{e}"
    );

    let mut b = batch(0..2);
    b[1].view.rotation = nbv_core::nalgebra::UnitQuaternion::new_unchecked(
        nbv_core::nalgebra::Quaternion::new(f64::NAN, 0.0, 0.0, 0.0),
    );
    let e = run_err(
        FakeGen::new(vec![b]),
        FakeEval::default(),
        FakeExec::default(),
    );
    assert!(
        matches!(e, PlannerError::InvalidCandidate { index: 1 }),
        "{e}"
    );
}

#[test]
fn nan_candidate_from_the_filter_is_invalid_candidate() {
    let mut gen = FakeGen::new(vec![batch(0..3)]);
    gen.drop = vec![vec![0]];
    gen.poison_filter_at = Some(0);
    let e = run_err(gen, FakeEval::default(), FakeExec::default());
    assert!(
        matches!(e, PlannerError::InvalidCandidate { index: 0 }),
        "{e}"
    );
}

#[test]
fn evaluator_with_wrong_count_or_bad_gains_is_an_evaluator_error() {
    let cases: [(Vec<f64>, &str); 6] = [
        (vec![6000.0, 6000.0], "2 gains for 3 candidates"),
        (vec![6000.0; 4], "4 gains for 3 candidates"),
        (vec![6000.0, f64::NAN, 1.0], "candidate 1"),
        (vec![6000.0, 1.0, f64::INFINITY], "candidate 2"),
        (vec![-1.0, 1.0, 1.0], "candidate 0"),
        (vec![], "0 gains for 3 candidates"),
    ];
    for (raw, msg) in cases {
        let eval = FakeEval::default().with_raw(raw.clone());
        let e = run_err(
            FakeGen::new(vec![batch(0..3)]),
            eval,
            FakeExec::feasible([0]),
        );
        assert!(
            matches!(&e, PlannerError::Evaluator { .. }) && e.to_string().contains(msg),
            "{raw:?}: {e}"
        );
    }
}

#[test]
fn executor_errors_outside_execution_end_the_run_with_the_step() {
    // initial_scan
    let mut exec = FakeExec::default();
    exec.scan_result = Err(ExecError::communication("no robot"));
    let e = run_err(FakeGen::default(), FakeEval::default(), exec);
    assert!(matches!(
        e,
        PlannerError::Executor {
            step: "initial_scan",
            source: ExecError::Communication { .. }
        }
    ));
    assert!(e.to_string().contains("initial_scan"));

    // plan (second reachability check)
    let mut exec = FakeExec::default();
    exec.plan_fail_at = Some(1);
    let eval = FakeEval::new(&[(0, 7000.0), (1, 6000.0)]);
    let mut p = planner(FakeGen::new(vec![batch(0..2)]), eval, exec, config(5));
    let e = p.run(&mut ()).unwrap_err();
    assert!(matches!(e, PlannerError::Executor { step: "plan", .. }));
    assert_eq!(p.executor().checked, vec![0]);

    // feet_pose, first and later iterations
    for at in [0, 1] {
        let mut exec = FakeExec::feasible([0]);
        exec.feet_fail_at = Some(at);
        let gen = FakeGen::repeat(batch(0..1), 3);
        let e = run_err(gen, FakeEval::new(&[(0, 6000.0)]), exec);
        assert!(
            matches!(
                e,
                PlannerError::Executor {
                    step: "feet_pose",
                    source: ExecError::Localization(_)
                }
            ),
            "{e}"
        );
    }
}

#[test]
fn non_finite_feet_pose_is_an_executor_error() {
    let mut exec = FakeExec::default();
    exec.feet_override = Some(FeetPose::new(0.0, f64::NAN, 0.0));
    let e = run_err(FakeGen::default(), FakeEval::default(), exec);
    assert!(
        matches!(
            e,
            PlannerError::Executor {
                step: "feet_pose",
                ..
            }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("not finite"), "{e}");
}

#[test]
fn non_finite_executor_times_are_executor_errors() {
    // initial scan
    let mut exec = FakeExec::default();
    exec.scan_result = Ok(f64::NAN);
    let e = run_err(FakeGen::default(), FakeEval::default(), exec);
    assert!(matches!(
        e,
        PlannerError::Executor {
            step: "initial_scan",
            ..
        }
    ));
    // plan
    let mut exec = FakeExec::feasible([0]);
    exec.collision_s = -1.0;
    let e = run_err(
        FakeGen::new(vec![batch(0..1)]),
        FakeEval::new(&[(0, 6000.0)]),
        exec,
    );
    assert!(matches!(e, PlannerError::Executor { step: "plan", .. }));
    // execute
    let mut exec = FakeExec::feasible([0]);
    exec.walk_s = f64::INFINITY;
    let e = run_err(
        FakeGen::new(vec![batch(0..1)]),
        FakeEval::new(&[(0, 6000.0)]),
        exec,
    );
    assert!(matches!(
        e,
        PlannerError::Executor {
            step: "execute",
            ..
        }
    ));
    // observe
    let mut exec = FakeExec::feasible([0]);
    exec.observe_s = Some(f64::NAN);
    let e = run_err(
        FakeGen::new(vec![batch(0..1)]),
        FakeEval::new(&[(0, 6000.0)]),
        exec,
    );
    assert!(matches!(
        e,
        PlannerError::Executor {
            step: "observe",
            ..
        }
    ));
    assert!(e.to_string().contains("finite"), "{e}");
}

#[test]
fn bad_body_region_is_an_executor_error() {
    let mut exec = FakeExec::default();
    exec.body = vec![FreeRegion::Cylinder {
        center: Point2::new(0.0, 0.0),
        radius: -0.1,
        z_min: 0.0,
        z_max: 0.6,
    }];
    let e = run_err(FakeGen::default(), FakeEval::default(), exec);
    assert!(
        matches!(
            e,
            PlannerError::Executor {
                step: "body_regions",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn map_failure_is_a_map_error() {
    let mut map = FakeMap::default();
    map.ground_fail_at = Some(1);
    let gen = FakeGen::repeat(batch(0..1), 3);
    let mut p = Planner::new(
        map,
        gen,
        FakeEval::new(&[(0, 6000.0)]),
        FakeExec::feasible([0]),
        poi(),
        config(5),
    )
    .unwrap();
    let e = p.run(&mut ()).unwrap_err();
    assert!(
        matches!(e, PlannerError::Map(MapError::InvalidParameter { .. })),
        "{e}"
    );
}

#[test]
fn empty_candidate_set_is_a_reported_outcome_not_an_error() {
    let mut p = planner(
        FakeGen::default(),
        FakeEval::default(),
        FakeExec::default(),
        config(5),
    );
    let report = p.run(&mut ()).unwrap();
    assert_eq!(report.termination, Termination::NoCandidates);
    assert_eq!(
        report.iterations[0].outcome,
        IterationOutcome::LowGainSwitch
    );
}

#[test]
fn frames_with_nan_pose_are_rejected_and_counted() {
    let mut exec = FakeExec::feasible([0]);
    exec.scan_frames = vec![frame(0.0, false), frame(0.1, false), frame(0.2, true)];
    exec.observe_script.push_back(ObserveStep {
        frames: 1,
        nan_frames: 3,
        result: Ok(OBSERVE_S),
    });
    let mut p = planner(
        FakeGen::new(vec![batch(0..1)]),
        FakeEval::new(&[(0, 6000.0)]),
        exec,
        config(1),
    );
    let report = p.run(&mut ()).unwrap();
    assert_eq!(
        (report.initial_frames, report.initial_rejected_frames),
        (1, 2)
    );
    let r = &report.iterations[0];
    assert_eq!((r.frames, r.rejected_frames), (1, 3));
    assert_eq!(r.outcome, IterationOutcome::Observed);
    // The map saw only the valid frames.
    assert_eq!(p.map().fused, 2);
    assert_eq!(p.map().rejected, 5);
}

/// Regression: `total_cmp` orders -0.0 before +0.0, so a -0.0 gain (which
/// passes the ">= 0" check) broke the "ties by lower index" rule.
#[test]
fn negative_zero_gain_ties_with_zero_by_index() {
    let mut cfg = config(1);
    cfg.gain_threshold = 0.0;
    let eval = FakeEval::default().with_raw(vec![-0.0, 0.0]);
    let mut p = planner(
        FakeGen::new(vec![batch(0..2)]),
        eval,
        FakeExec::feasible([0, 1]),
        cfg,
    );
    let report = p.run(&mut ()).unwrap();
    assert_eq!(p.executor().checked, vec![0]);
    assert_eq!(report.iterations[0].chosen.unwrap().index, 0);
}
