//! The NAOqi executor against the fake NAOqi (real libqi): a whole stand,
//! initial scan, walk, primitive and observation sequence, checking every
//! call the fake recorded and the odometry it integrated.
#![allow(clippy::unwrap_used)]

#[path = "executor_common/mod.rs"]
mod common;
#[path = "../../nbv-qi/tests/fake_naoqi/mod.rs"]
mod fake;

use common::{library, write_depth_png};

use nbv_core::{CameraIntrinsics, ExecError, FeetPose, FreeRegion, Localizer, MotionExecutor};
use nbv_kin::footstep::{Footstep, FootstepPlan, Leg};
use nbv_nao::qi::{ClientConfig, NaoqiConfig, NaoqiExecutor, Session, TumDepthPlayback, Value};
use nbv_nao::reach::NaoPlan;
use nbv_nao::{HeadSweep, NaoModel};
use serde_json::Value as Json;
use std::sync::Arc;

type Map = nbv_tsdf::TsdfVolume;

fn compose(a: &FeetPose, b: (f64, f64, f64)) -> FeetPose {
    let (s, c) = a.theta.sin_cos();
    FeetPose::new(
        a.x + c * b.0 - s * b.1,
        a.y + s * b.0 + c * b.1,
        a.theta + b.2,
    )
}

fn tum_dir(intr: &CameraIntrinsics, tag: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("nbv-qi-tum-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("depth")).unwrap();
    write_depth_png(
        &dir.join("depth/1.png"),
        intr.width as u32,
        intr.height as u32,
        5000,
    );
    write_depth_png(
        &dir.join("depth/2.png"),
        intr.width as u32,
        intr.height as u32,
        10000,
    );
    std::fs::write(
        dir.join("depth.txt"),
        "# depth maps\n# timestamp filename\n1.0 depth/1.png\n2.0 depth/2.png\n",
    )
    .unwrap();
    dir
}

fn calls(session: &Session) -> Vec<(String, String, Json)> {
    let s = session
        .service("FakeNaoqi")
        .unwrap()
        .call("calls", &[])
        .unwrap();
    let j: Json = serde_json::from_str(s.as_str().unwrap()).unwrap();
    j.as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c[0].as_str().unwrap().to_string(),
                c[1].as_str().unwrap().to_string(),
                c[2].clone(),
            )
        })
        .collect()
}

fn assert_floats(j: &Json, want: &[f64], tol: f64, what: &str) {
    let got: Vec<f64> = j
        .as_array()
        .unwrap_or_else(|| panic!("{what}: {j}"))
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(got.len(), want.len(), "{what}: {got:?} vs {want:?}");
    for (g, w) in got.iter().zip(want) {
        assert!((g - w).abs() <= tol, "{what}: {got:?} vs {want:?}");
    }
}

/// Whether one of `regions` contains the point `(x, y, z)`.
fn contains(regions: &[FreeRegion], x: f64, y: f64, z: f64) -> bool {
    regions
        .iter()
        .any(|r| r.contains(&nalgebra::Point3::new(x, y, z)))
}

/// The point `fwd` ahead and `left` to the left of the feet pose `f`.
fn at(f: &FeetPose, fwd: f64, left: f64) -> (f64, f64) {
    let (s, c) = f.theta.sin_cos();
    (f.x + c * fwd - s * left, f.y + s * fwd + c * left)
}

#[test]
fn walk_primitive_observation_sequence() {
    let Some(f) = fake::FakeNaoqi::start("walk_primitive_observation_sequence") else {
        return;
    };
    let session = Session::connect(&f.url, ClientConfig::default()).unwrap();
    let model = Arc::new(NaoModel::load().unwrap());
    let lib = Arc::new(library(&model));
    let intr = CameraIntrinsics::xtion().scaled(8, 6);
    let depth = TumDepthPlayback::open(tum_dir(&intr, "sequence"), intr).unwrap();
    assert_eq!(depth.len(), 2);
    session
        .service("FakeNaoqi")
        .unwrap()
        .call("reset", &[])
        .unwrap();

    let start = FeetPose::new(1.0, 2.0, 0.5);
    let config = NaoqiConfig {
        start_clearance: 0.55,
        sweep: HeadSweep {
            scan_yaws: vec![-0.5, 0.5],
            scan_pitches: vec![0.1],
            observe_pitch_offsets: vec![-0.1, 0.1],
            ..HeadSweep::default()
        },
        ..NaoqiConfig::default()
    };
    let mut exec =
        NaoqiExecutor::new(&session, model.clone(), lib.clone(), depth, config, start).unwrap();
    let feet0 = MotionExecutor::<Map>::feet_pose(&exec).unwrap();
    assert!(
        (feet0.x - 1.0).abs() < 1e-6
            && (feet0.y - 2.0).abs() < 1e-6
            && (feet0.theta - 0.5).abs() < 1e-6
    );
    // the body's shapes and the walking hull sit on the odometry feet
    // pose; the start clearance on the start pose
    let body = MotionExecutor::<Map>::body_regions(&exec);
    let blind = MotionExecutor::<Map>::blind_regions(&exec);
    // the torso, 0.35 m above the feet, is body; 0.3 m in front is not
    let (tx, ty) = at(&start, 0.0, 0.0);
    assert!(contains(&body, tx, ty, 0.35), "{body:?}");
    let (fx, fy) = at(&start, 0.3, 0.0);
    assert!(!contains(&body, fx, fy, 0.35));
    // 0.3 m in front is within the 0.55 m start clearance, 0.6 m is not
    assert!(contains(&blind, fx, fy, 0.35));
    let (gx, gy) = at(&start, 0.6, 0.0);
    assert!(!contains(&blind, gx, gy, 0.35));

    // initial scan: two head stops, one frame each, from the playback
    let mut frames = Vec::new();
    MotionExecutor::<Map>::initial_scan(&mut exec, &mut |fr| frames.push(fr)).unwrap();
    assert_eq!(frames.len(), 2);
    assert!((frames[0].image.data[0] - 1.0).abs() < 1e-6);
    assert!((frames[1].image.data[0] - 2.0).abs() < 1e-6);
    assert_eq!(frames[0].intrinsics, intr);

    let (prim, goal) = walk_and_play(&mut exec, &lib, &start);
    // observation: two frames at the primitive's final posture
    let mut obs = Vec::new();
    MotionExecutor::<Map>::observe(&mut exec, &mut |fr| obs.push(fr)).unwrap();
    assert_eq!(obs.len(), 2);
    assert!(obs
        .iter()
        .all(|f| f.pose.translation.vector.iter().all(|v| v.is_finite())));

    // the odometry localizer agrees with the executor and the fake's joints
    let loc = exec.odometry();
    let lf = loc.feet_pose().unwrap();
    assert!((lf.x - goal.x).abs() < 1e-5 && (lf.y - goal.y).abs() < 1e-5);
    let cam = loc.sensor_pose(0.0).unwrap();
    let mut ws = nbv_kin::KinWorkspace::default();
    let standing = model.standing();
    let expect = model
        .camera_pose(
            &nbv_kin::Configuration {
                base: goal.to_isometry() * standing.base,
                q: prim.samples[0].clone(),
            },
            &mut ws,
        )
        .unwrap();
    assert!(
        (cam.translation.vector - expect.translation.vector).norm() < 1e-4,
        "{cam:?} vs {expect:?}"
    );

    check_recorded_calls(&session, &model, &lib, &prim);
    // the fake's joints are back at the primitive's first sample
    let motion = session.service("ALMotion").unwrap();
    let q = motion
        .call(
            "getAngles",
            &[
                Value::List(
                    lib.joint_names
                        .iter()
                        .map(|s| Value::str(s.clone()))
                        .collect(),
                ),
                Value::Bool(true),
            ],
        )
        .unwrap();
    let q: Vec<f64> = q
        .as_slice()
        .unwrap()
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    for (a, b) in q.iter().zip(&prim.samples[0]) {
        assert!((a - b).abs() < 1e-6);
    }
}

/// Walks three steps forward and plays a whole-body primitive; checks the
/// report, the odometry and the regions known free after the walk. Returns
/// the primitive and the feet goal.
fn walk_and_play(
    exec: &mut NaoqiExecutor<TumDepthPlayback>,
    lib: &nbv_nao::PrimitiveLibrary,
    start: &FeetPose,
) -> (nbv_nao::MovementPrimitive, FeetPose) {
    let start = *start;
    let steps = vec![
        Footstep {
            leg: Leg::Left,
            pose: compose(&start, (0.04, 0.05, 0.0)),
        },
        Footstep {
            leg: Leg::Right,
            pose: compose(&start, (0.08, -0.05, 0.0)),
        },
        Footstep {
            leg: Leg::Left,
            pose: compose(&start, (0.08, 0.05, 0.0)),
        },
    ];
    let goal = compose(&start, (0.08, 0.0, 0.0));
    let prim = lib
        .full
        .iter()
        .find(|p| p.samples.len() > 3)
        .unwrap()
        .clone();
    let plan = NaoPlan {
        footsteps: FootstepPlan {
            steps,
            cost: 0.0,
            expanded: 0,
            weight: 1.0,
        },
        primitive: prim.id,
        feet_goal: goal,
    };
    let report = MotionExecutor::<Map>::execute(exec, &plan).unwrap();
    assert_eq!(report.steps, 3);
    assert!((report.walk_s - 3.0).abs() < 1e-9);
    assert!(
        (report.primitive_s - prim.duration).abs() < 1e-6,
        "{} vs {}",
        report.primitive_s,
        prim.duration
    );
    let feet = MotionExecutor::<Map>::feet_pose(exec).unwrap();
    assert!(
        (feet.x - goal.x).abs() < 1e-5
            && (feet.y - goal.y).abs() < 1e-5
            && (feet.theta - goal.theta).abs() < 1e-5,
        "odometry {feet:?} vs goal {goal:?}"
    );
    // the body now sits on the odometry feet; the walk's footprint (the
    // hull along the commanded steps) stays known free behind it
    let body = MotionExecutor::<Map>::body_regions(exec);
    let (tx, ty) = at(&goal, 0.0, 0.0);
    assert!(contains(&body, tx, ty, 0.35), "body at the goal");
    // the hull at the feet now, the start clearance, and the hull at
    // (at least) each of the three footsteps' midpoints
    let swept = MotionExecutor::<Map>::blind_regions(exec);
    assert!(swept.len() >= 2 + 3, "{} regions", swept.len());
    let (mx, my) = at(&start, 0.04, 0.0);
    assert!(contains(&swept, mx, my, 0.35), "swept midway");

    (prim, goal)
}

/// Every call the fake recorded, in order: wake-up and posture, the scan's
/// head stops, the footsteps, the primitive's joint trajectories, the
/// observation's head pitches and the reverse play back to standing.
fn check_recorded_calls(
    session: &Session,
    model: &NaoModel,
    lib: &nbv_nao::PrimitiveLibrary,
    prim: &nbv_nao::MovementPrimitive,
) {
    let rec = calls(session);
    let names: Vec<String> = rec.iter().map(|c| format!("{}.{}", c.0, c.1)).collect();
    let mut i = 0;
    let mut expect_next = |want: &str| -> usize {
        while i < names.len() && names[i] != want {
            assert!(
                names[i] == "ALMotion.getRobotPosition" || names[i] == "ALMotion.getAngles",
                "unexpected call {} before {want}; all: {names:?}",
                names[i]
            );
            i += 1;
        }
        assert!(i < names.len(), "missing {want}; all: {names:?}");
        i += 1;
        i - 1
    };
    expect_next("ALMotion.wakeUp");
    let k = expect_next("ALRobotPosture.goToPosture");
    assert_eq!(rec[k].2[0], "StandInit");
    assert_floats(
        &Json::Array(vec![rec[k].2[1].clone()]),
        &[0.5],
        1e-6,
        "posture speed",
    );
    for (yaw, pitch) in [(-0.5, 0.1), (0.5, 0.1), (0.0, 0.0)] {
        let k = expect_next("ALMotion.angleInterpolation");
        assert_eq!(rec[k].2[0], serde_json::json!(["HeadYaw", "HeadPitch"]));
        assert_floats(&rec[k].2[1][0], &[yaw], 1e-6, "scan yaw");
        assert_floats(&rec[k].2[1][1], &[pitch], 1e-6, "scan pitch");
        assert_eq!(rec[k].2[3], true);
    }
    let k = expect_next("ALMotion.setFootSteps");
    assert_eq!(rec[k].2[0], serde_json::json!(["LLeg", "RLeg", "LLeg"]));
    // each step relative to the other foot (feet 0.1 m apart at standing)
    let (l0, r0) = model.standing_soles();
    let sep = l0.translation.y - r0.translation.y;
    assert!((sep - 0.1).abs() < 1e-3, "standing feet separation {sep}");
    let st = &rec[k].2[1];
    assert_floats(
        &st[0],
        &[0.04, 0.05 - r0.translation.y, 0.0],
        1e-5,
        "step 1",
    );
    assert_floats(&st[1], &[0.04, -0.1, 0.0], 1e-5, "step 2");
    assert_floats(&st[2], &[0.0, 0.1, 0.0], 1e-5, "step 3");
    assert_floats(&rec[k].2[2], &[1.0, 2.0, 3.0], 1e-6, "step times");
    assert_eq!(rec[k].2[3], true);
    expect_next("ALMotion.waitUntilMoveIsFinished");
    // the primitive: every joint, samples 1.. every T_sampling
    let k = expect_next("ALMotion.angleInterpolation");
    let joints: Vec<Json> = lib
        .joint_names
        .iter()
        .map(|n| Json::from(n.as_str()))
        .collect();
    assert_eq!(rec[k].2[0], Json::Array(joints.clone()));
    let n = prim.samples.len();
    let dt = prim.duration / (n - 1) as f64;
    let times: Vec<f64> = (1..n).map(|s| s as f64 * dt).collect();
    for j in 0..lib.joint_names.len() {
        let want: Vec<f64> = prim.samples[1..].iter().map(|q| q[j]).collect();
        assert_floats(&rec[k].2[1][j], &want, 1e-6, &format!("joint {j} angles"));
        assert_floats(&rec[k].2[2][j], &times, 1e-6, &format!("joint {j} times"));
    }
    // observation: head pitch offsets around the primitive's final pitch
    let q_end = prim.samples.last().unwrap();
    let (hy, hp) = (model.joints.head_yaw, model.joints.head_pitch);
    let (lo, hi) = nbv_nao::head_pitch_limits(q_end[hy]);
    for off in [-0.1, 0.1, 0.0] {
        let k = expect_next("ALMotion.angleInterpolation");
        assert_floats(
            &rec[k].2[1][1],
            &[(q_end[hp] + off).clamp(lo, hi)],
            1e-6,
            "observe pitch",
        );
    }
    // back to standing: the samples in reverse
    let k = expect_next("ALMotion.angleInterpolation");
    assert_eq!(rec[k].2[0], Json::Array(joints));
    let want: Vec<f64> = prim.samples[..n - 1].iter().rev().map(|q| q[0]).collect();
    assert_floats(&rec[k].2[1][0], &want, 1e-6, "reverse play");
    assert!(
        rec[i..]
            .iter()
            .all(|c| c.1 == "getRobotPosition" || c.1 == "getAngles"),
        "{:?}",
        &names[i..]
    );
}

#[test]
fn bad_config_is_rejected_before_any_call() {
    let Some(f) = fake::FakeNaoqi::start("bad_config_is_rejected_before_any_call") else {
        return;
    };
    let session = Session::connect(&f.url, ClientConfig::default()).unwrap();
    session
        .service("FakeNaoqi")
        .unwrap()
        .call("reset", &[])
        .unwrap();
    let model = Arc::new(NaoModel::load().unwrap());
    let lib = Arc::new(library(&model));
    let intr = CameraIntrinsics::xtion().scaled(8, 6);
    let depth = TumDepthPlayback::open(tum_dir(&intr, "bad-config"), intr).unwrap();
    let config = NaoqiConfig {
        start_clearance: -0.6,
        ..NaoqiConfig::default()
    };
    let err = NaoqiExecutor::new(&session, model, lib, depth, config, FeetPose::default())
        .expect_err("a negative start clearance is refused");
    assert!(
        matches!(&err, ExecError::InvalidRequest { what, .. } if what.contains("start_clearance")),
        "{err:?}"
    );
    assert!(calls(&session).is_empty(), "{:?}", calls(&session));
}

#[test]
fn tum_playback_rejects_bad_directories() {
    let intr = CameraIntrinsics::xtion().scaled(8, 6);
    assert!(TumDepthPlayback::open("/nonexistent-nbv-dir", intr).is_err());
    let dir = std::env::temp_dir().join(format!("nbv-qi-tum-bad-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("depth.txt"), "# nothing\n").unwrap();
    assert!(TumDepthPlayback::open(&dir, intr).is_err());
    std::fs::write(dir.join("depth.txt"), "abc depth/1.png\n").unwrap();
    assert!(TumDepthPlayback::open(&dir, intr).is_err());
}
