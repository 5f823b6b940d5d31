//! Errors caused by another error keep it as their `source()`: the
//! original error, downcast to its own type, and its message in theirs
//! (the parameter or the context named in front of it).
#![allow(clippy::unwrap_used)]

use std::error::Error;

use nalgebra::{Point2, Point3};
use nbv_core::planner::lazy::SelectError;
use nbv_core::{
    derived, CoreError, ErrorSource, ExecError, FreeRegion, GroundMapParams, LocalizationError,
    MapError, PlannerConfig, PlannerError, RobotRegions,
};

/// The source of `e`, as a `T`.
fn source_as<T: Error + 'static>(e: &dyn Error) -> &T {
    e.source()
        .expect("a source")
        .downcast_ref::<T>()
        .expect("the source is the original error")
}

#[test]
fn map_invalid_parameter_keeps_the_failed_check() {
    let bad = GroundMapParams {
        cell: 0.0,
        ..GroundMapParams::default()
    };
    let e = derived::check_inputs(&bad, &RobotRegions::none()).unwrap_err();
    assert!(matches!(
        e,
        MapError::InvalidParameter {
            parameter: "ground map parameters",
            ..
        }
    ));
    let cause = bad.validate().unwrap_err();
    assert_eq!(source_as::<CoreError>(&e), &cause);
    assert_eq!(
        e.to_string(),
        format!("invalid map parameter ground map parameters: {cause}")
    );
    assert!(e.to_string().contains("ground map cell"), "{e}");

    let regions = RobotRegions {
        free: vec![],
        blind: vec![FreeRegion::Cylinder {
            center: Point2::new(f64::NAN, 0.0),
            radius: 1.0,
            z_min: 0.0,
            z_max: 1.0,
        }],
    };
    let e = derived::check_inputs(&GroundMapParams::default(), &regions).unwrap_err();
    assert_eq!(source_as::<CoreError>(&e), &regions.validate().unwrap_err());
    assert!(e.to_string().contains("robot regions"), "{e}");
}

#[test]
fn map_invalid_parameter_without_a_cause_says_why() {
    let e = MapError::invalid_parameter("cell", "must be > 0, got -1");
    assert!(e.source().is_none());
    assert_eq!(
        e.to_string(),
        "invalid map parameter cell: must be > 0, got -1"
    );
}

#[test]
fn planner_invalid_config_keeps_the_fields_own_check() {
    let cfg = PlannerConfig {
        ground: GroundMapParams {
            z_min: 2.0,
            z_max: 1.0,
            ..GroundMapParams::default()
        },
        ..PlannerConfig::default()
    };
    let e = cfg.validate().unwrap_err();
    assert!(matches!(
        e,
        PlannerError::InvalidConfig {
            parameter: "ground",
            ..
        }
    ));
    let cause = cfg.ground.validate().unwrap_err();
    assert_eq!(source_as::<CoreError>(&e), &cause);
    assert_eq!(
        e.to_string(),
        format!("invalid planner configuration: ground: {cause}")
    );

    let cfg = PlannerConfig {
        max_iterations: 0,
        ..PlannerConfig::default()
    };
    let e = cfg.validate().unwrap_err();
    assert!(e.source().is_none());
    assert_eq!(
        e.to_string(),
        "invalid planner configuration: max_iterations: must be at least 1"
    );
}

#[test]
fn planner_evaluator_error_keeps_the_selection_error() {
    let cause = SelectError::GainCount {
        expected: 3,
        got: 0,
    };
    let e = PlannerError::from(cause.clone());
    assert!(matches!(e, PlannerError::Evaluator { .. }));
    assert_eq!(source_as::<SelectError>(&e), &cause);
    assert_eq!(
        e.to_string(),
        "gain evaluator misbehaved: 0 gains for 3 candidates"
    );
}

#[test]
fn invalid_poi_names_centre_radius_and_reason() {
    let e = PlannerError::InvalidPoi {
        center: Point3::new(6.0, 0.0, 0.5),
        radius: 0.5,
        reason: "the centre is outside the map bounds".into(),
    };
    let text = e.to_string();
    assert!(text.contains("(6.000, 0.000, 0.500)"), "{text}");
    assert!(text.contains("radius 0.5 m"), "{text}");
    assert!(text.contains("outside the map bounds"), "{text}");
}

#[test]
fn exec_errors_keep_their_cause_through_context_and_stops() {
    let cause = CoreError::OutOfRange {
        what: "feet pose theta",
        value: 7.0,
        expected: "in [-pi, pi]",
    };
    for (e, prefix) in [
        (ExecError::other_from("", cause.clone()), String::new()),
        (
            ExecError::invalid_request_from("start pose", cause.clone()),
            "invalid request: start pose: ".to_owned(),
        ),
        (
            ExecError::communication_from("ALMotion.move", cause.clone()),
            "robot communication failed: ALMotion.move: ".to_owned(),
        ),
        (
            ExecError::fall_from("ALMotion.move", cause.clone()),
            "the robot fell: ALMotion.move: ".to_owned(),
        ),
    ] {
        assert_eq!(source_as::<CoreError>(&e), &cause, "{e}");
        assert_eq!(e.to_string(), format!("{prefix}{cause}"));
        // The motion in front, the cause kept.
        let e = e.in_context("primitive 3 sample 2");
        assert_eq!(source_as::<CoreError>(&e), &cause, "{e}");
        assert!(e.to_string().contains("primitive 3 sample 2"), "{e}");
        assert!(e.to_string().ends_with(&cause.to_string()), "{e}");
        // A stopped robot: the fault keeps its cause.
        let stopped = ExecError::Stopped(Box::new(e.clone()));
        assert_eq!(source_as::<CoreError>(stopped.cause()), &cause);
    }
    assert_eq!(
        ExecError::other("no body model").to_string(),
        "no body model"
    );
    assert!(ExecError::invalid_request("x").source().is_none());
}

#[test]
fn localization_errors_keep_their_cause() {
    let cause = ExecError::communication("ALMotion.getRobotPosition");
    let e = LocalizationError::lost_from(cause.clone());
    let inner = source_as::<ExecError>(&e);
    assert!(
        matches!(inner, ExecError::Communication { what, .. } if what == "ALMotion.getRobotPosition")
    );
    assert_eq!(e.to_string(), format!("localization lost: {cause}"));

    let e = LocalizationError::unavailable_from(1.5, ErrorSource::new(cause.clone()));
    assert_eq!(source_as::<ExecError>(&e).to_string(), cause.to_string());
    assert_eq!(
        e.to_string(),
        format!("no pose available for stamp 1.5 s: {cause}")
    );
    // Wrapped by the executor (transparently): its source is the cause.
    let outer = ExecError::Localization(e);
    assert_eq!(
        source_as::<ExecError>(&outer).to_string(),
        cause.to_string()
    );
}

#[test]
fn error_source_downcasts_and_prints_the_original() {
    let cause = CoreError::Empty {
        what: "depth image",
        width: 0,
        height: 4,
    };
    let s = ErrorSource::from(cause.clone());
    assert_eq!(s.downcast_ref::<CoreError>(), Some(&cause));
    assert!(s.downcast_ref::<SelectError>().is_none());
    assert_eq!(s.to_string(), cause.to_string());
    assert_eq!(format!("{s:?}"), format!("{cause:?}"));
}
