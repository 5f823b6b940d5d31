//! The NAO's errors that come from another error keep it as their
//! `source()` (downcast to its own type) and its message in theirs, with
//! what failed named in front: the library's errors as the executor's, a
//! bad start pose or capture, a bad saved state.
#![allow(clippy::unwrap_used)]

#[path = "executor_common/mod.rs"]
#[allow(dead_code)] // the depth-PNG writer is for the qi tests
mod common;

use nbv_core::{CoreError, ExecError, FeetPose};
use nbv_nao::sim_executor::{SimNaoConfig, SimulatedNao};
use nbv_nao::{NaoError, NaoModel, NaoReachability, PrimitiveLibrary};
use nbv_sim::{Scene, World};
use std::error::Error;
use std::sync::{Arc, OnceLock};

const SCENE: &str = r#"
name = "empty"
[volume]
min = [-0.5, -0.5, -0.1]
max = [3.0, 2.5, 1.0]
[floor]
kind = "plane"
[start]
x = 0.5
y = 1.0
theta = 0.0
[poi]
center = [2.5, 1.0, 0.3]
radius = 0.2
"#;

fn robot() -> &'static (Arc<NaoModel>, Arc<PrimitiveLibrary>) {
    static R: OnceLock<(Arc<NaoModel>, Arc<PrimitiveLibrary>)> = OnceLock::new();
    R.get_or_init(|| {
        let m = NaoModel::load().unwrap();
        let lib = common::library(&m);
        (Arc::new(m), Arc::new(lib))
    })
}

/// A simulated NAO in an empty room, standing at `start`.
fn nao(start: FeetPose, config: SimNaoConfig) -> Result<SimulatedNao, ExecError> {
    let (model, lib) = robot().clone();
    let scene = Scene::from_toml_str(SCENE).unwrap();
    let world = Arc::new(World::new(&scene).unwrap());
    let reach = NaoReachability::new(model.clone(), lib.clone()).unwrap();
    SimulatedNao::new(model, lib, reach, world, start, config)
}

/// The source of `e`, as a `T`.
fn source_as<T: Error + 'static>(e: &dyn Error) -> &T {
    e.source()
        .expect("a source")
        .downcast_ref::<T>()
        .expect("the source is the original error")
}

#[test]
fn nao_errors_become_exec_errors_with_their_source() {
    let e = ExecError::from(NaoError::UnknownPrimitive { id: 7 });
    assert!(matches!(e, ExecError::InvalidRequest { .. }), "{e:?}");
    assert!(matches!(
        source_as::<NaoError>(&e),
        NaoError::UnknownPrimitive { id: 7 }
    ));
    assert_eq!(
        e.to_string(),
        "invalid request: no movement primitive with id 7"
    );

    let e = ExecError::from(NaoError::Inconsistent {
        reason: "primitive 3 has no samples".into(),
    });
    assert!(matches!(e, ExecError::Other { .. }), "{e:?}");
    assert!(matches!(
        source_as::<NaoError>(&e),
        NaoError::Inconsistent { reason } if reason == "primitive 3 has no samples"
    ));
    assert_eq!(
        e.to_string(),
        "primitive library is inconsistent: primitive 3 has no samples"
    );
}

#[test]
fn a_bad_start_or_capture_names_it_and_keeps_the_check() {
    let start = FeetPose::new(f64::NAN, 1.0, 0.0);
    let e = nao(start, SimNaoConfig::default()).unwrap_err();
    assert!(matches!(e, ExecError::InvalidRequest { .. }), "{e:?}");
    assert!(matches!(
        source_as::<CoreError>(&e),
        CoreError::NotFinite {
            what: "feet pose x",
            ..
        }
    ));
    assert!(
        e.to_string()
            .starts_with("invalid request: start pose: feet pose x"),
        "{e}"
    );

    let mut config = SimNaoConfig::default();
    config.capture.fx = -1.0;
    let e = nao(FeetPose::new(0.5, 1.0, 0.0), config.clone()).unwrap_err();
    assert_eq!(
        source_as::<CoreError>(&e),
        &config.capture.validate().unwrap_err()
    );
    assert!(e.to_string().contains("capture intrinsics"), "{e}");
}

#[test]
fn a_bad_saved_state_names_it_and_keeps_the_check() {
    let mut nao = nao(FeetPose::new(0.5, 1.0, 0.0), SimNaoConfig::default()).unwrap();
    let mut state = nao.state();
    state.feet.theta = f64::INFINITY;
    let e = nao.restore(state).unwrap_err();
    assert!(matches!(
        source_as::<CoreError>(&e),
        CoreError::NotFinite {
            what: "feet pose theta",
            ..
        }
    ));
    assert!(e.to_string().contains("saved feet pose"), "{e}");
}
