//! Saving a scenario run after each iteration and resuming it
//! (`nbv::scenario::run_scenario_checkpointed`, `scenario --resume`), at
//! the coarse set-up of `tests/scenarios.rs` (2 cm voxels, 320 x 240
//! frames, 80 x 60 gain images) and two iterations: a run stopped after
//! its first iteration and resumed ends with the report (every field but
//! wall times), the map and the walks of the run made in one go with the
//! same seed; a checkpoint of another scene, seed or options, a map that is
//! not the state's, and a damaged state file are typed errors.

use nbv::checkpoint::{CheckpointError, STATE_FILE};
use nbv::core::RunReport;
use nbv::scenario::{
    load_robot, load_scene, run_scenario, run_scenario_checkpointed, CheckpointedRun,
    Checkpointing, Method, ScenarioError, ScenarioOptions, ScenarioRun,
};
use std::path::{Path, PathBuf};

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("scenes")
        .join(name)
}

fn options() -> ScenarioOptions {
    let mut o = ScenarioOptions {
        method: Method::Proposed,
        seed: 7,
        voxel_size: 0.02,
        capture_scale: 0.5,
        gain_size: (80, 60),
        ..ScenarioOptions::default()
    };
    o.planner.max_iterations = 2;
    o
}

/// The report without wall-clock times (robot times and everything else stay).
fn without_wall_times(r: &RunReport) -> RunReport {
    r.without_wall_times()
}

fn checkpointed(
    scene: &str,
    opts: &ScenarioOptions,
    dir: &Path,
    resume: bool,
    stop_after: Option<usize>,
) -> Result<CheckpointedRun, ScenarioError> {
    let (scene, world) = load_scene(&scene_path(scene)).expect("scene loads");
    let (model, library) = load_robot().expect("the NAO loads");
    run_scenario_checkpointed(
        &scene,
        world,
        model,
        library,
        opts,
        &Checkpointing {
            dir: dir.to_path_buf(),
            resume,
            stop_after,
        },
        &mut (),
    )
}

fn checkpoint_error(r: Result<CheckpointedRun, ScenarioError>) -> CheckpointError {
    match r {
        Err(ScenarioError::Checkpoint(e)) => e,
        Err(e) => panic!("another error than a checkpoint error: {e}"),
        Ok(_) => panic!("resumed a checkpoint that does not fit"),
    }
}

/// Replaces `path`'s bytes by `f(bytes)`, runs `check`, puts them back.
fn with_changed(path: &Path, f: impl FnOnce(&mut Vec<u8>), check: impl FnOnce()) {
    let good = std::fs::read(path).expect("the file is there");
    let mut bad = good.clone();
    f(&mut bad);
    std::fs::write(path, &bad).expect("writable");
    check();
    std::fs::write(path, &good).expect("writable");
}

#[test]
fn a_run_stopped_and_resumed_ends_as_the_run_made_in_one_go() {
    let dir = std::env::temp_dir().join(format!("nbv-resume-test-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let opts = options();

    let whole: ScenarioRun = {
        let (scene, world) = load_scene(&scene_path("scenario1.toml")).expect("scene loads");
        let (model, library) = load_robot().expect("the NAO loads");
        run_scenario(&scene, world, model, library, &opts, &mut ()).expect("the run completes")
    };
    assert_eq!(
        whole.report.iterations.len(),
        2,
        "{:?}",
        whole.report.termination
    );

    // Nothing saved yet: resuming is an error naming the file.
    let e = checkpoint_error(checkpointed("scenario1.toml", &opts, &dir, true, None));
    assert!(matches!(e, CheckpointError::Missing { .. }), "{e}");
    assert!(e.to_string().contains(STATE_FILE), "{e}");

    match checkpointed("scenario1.toml", &opts, &dir, false, Some(1)).expect("runs") {
        CheckpointedRun::Stopped { iterations } => assert_eq!(iterations, 1),
        CheckpointedRun::Finished(_) => panic!("the run did not stop after one iteration"),
    }
    assert!(dir.join("nbv_00.png").is_file());
    assert!(!dir.join("nbv_01.png").exists());

    // What does not fit the saved run is refused before anything runs.
    let other_seed = ScenarioOptions {
        seed: 8,
        ..opts.clone()
    };
    let e = checkpoint_error(checkpointed(
        "scenario1.toml",
        &other_seed,
        &dir,
        true,
        None,
    ));
    assert!(
        matches!(
            e,
            CheckpointError::SeedMismatch {
                saved: 7,
                given: 8,
                ..
            }
        ),
        "{e}"
    );
    let e = checkpoint_error(checkpointed("scenario2.toml", &opts, &dir, true, None));
    assert!(matches!(e, CheckpointError::SceneMismatch { .. }), "{e}");
    let mut fewer = opts.clone();
    fewer.planner.max_iterations = 3;
    let e = checkpoint_error(checkpointed("scenario1.toml", &fewer, &dir, true, None));
    match &e {
        CheckpointError::OptionsMismatch { field, .. } => {
            assert_eq!(field, "planner.max_iterations")
        }
        _ => panic!("{e}"),
    }
    let ck = dir.join("checkpoint");
    let state = ck.join(STATE_FILE);
    let resume_err = || checkpoint_error(checkpointed("scenario1.toml", &opts, &dir, true, None));
    with_changed(
        &state,
        |b| b.truncate(b.len() / 2),
        || {
            let e = resume_err();
            assert!(matches!(e, CheckpointError::Truncated { .. }), "{e}");
        },
    );
    with_changed(
        &state,
        |b| b[40] ^= 1,
        || {
            let e = resume_err();
            assert!(matches!(e, CheckpointError::ChecksumMismatch { .. }), "{e}");
        },
    );
    with_changed(
        &state,
        |b| b[8] = 9,
        || {
            let e = resume_err();
            assert!(
                matches!(e, CheckpointError::UnsupportedVersion { found: 9, .. }),
                "{e}"
            );
        },
    );
    // The map of the initial scan in place of the map of iteration 0.
    let map0 = std::fs::read(ck.join("map_0.tsdf")).expect("the scan's map is saved");
    with_changed(
        &ck.join("map_1.tsdf"),
        |b| *b = map0,
        || {
            let e = resume_err();
            assert!(matches!(e, CheckpointError::MapMismatch { .. }), "{e}");
        },
    );

    let resumed = match checkpointed("scenario1.toml", &opts, &dir, true, None).expect("resumes") {
        CheckpointedRun::Finished(run) => run,
        CheckpointedRun::Stopped { .. } => panic!("a resumed run without a stop stopped"),
    };
    assert_eq!(
        without_wall_times(&resumed.report),
        without_wall_times(&whole.report)
    );
    assert!(resumed.map == whole.map, "the final maps differ");
    assert_eq!(resumed.walks, whole.walks);
    assert_eq!(
        resumed
            .snapshots
            .iter()
            .map(|s| s.iteration)
            .collect::<Vec<_>>(),
        vec![1]
    );
    for k in 0..2 {
        assert!(dir.join(format!("nbv_{k:02}.png")).is_file(), "picture {k}");
    }
    // A finished run resumes to its report at once.
    match checkpointed("scenario1.toml", &opts, &dir, true, None).expect("resumes") {
        CheckpointedRun::Finished(again) => assert_eq!(
            without_wall_times(&again.report),
            without_wall_times(&whole.report)
        ),
        CheckpointedRun::Stopped { .. } => panic!("a finished run stopped"),
    }
    let _ = std::fs::remove_dir_all(&dir);
}
