//! The NAOqi executor's safety against the fake NAOqi (real
//! libqi) with injected faults: nothing moves before the first motion and
//! bad settings are refused with nothing sent; a fall on a walk, a refused
//! primitive, a frozen and a killed server stop the motion; faults refuse
//! every later motion; the run ends with a safe posture.
#![allow(clippy::unwrap_used)]

#[path = "executor_common/mod.rs"]
mod common;
#[path = "../../nbv-qi/tests/fake_naoqi/mod.rs"]
mod fake;

use common::{library, write_depth_png};

use nbv_core::{CameraIntrinsics, ExecError, FeetPose, MotionExecutor};
use nbv_kin::footstep::{Footstep, FootstepPlan, Leg};
use nbv_nao::qi::{ClientConfig, NaoqiConfig, NaoqiExecutor, Session, TumDepthPlayback, Value};
use nbv_nao::reach::NaoPlan;
use nbv_nao::{HeadSweep, NaoModel, PrimitiveLibrary};
use serde_json::Value as Json;
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

type Map = nbv_tsdf::TsdfVolume;

/// Calls that move the robot (or change its stiffness).
const MOTION: [&str; 8] = [
    "wakeUp",
    "rest",
    "goToPosture",
    "angleInterpolation",
    "setFootSteps",
    "moveTo",
    "stopMove",
    "killMove",
];

/// A TUM directory of two frames of `w` x `h`.
fn tum_dir(w: u32, h: u32, tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nbv-qi-faults-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(dir.join("depth")).unwrap();
    write_depth_png(&dir.join("depth/1.png"), w, h, 5000);
    write_depth_png(&dir.join("depth/2.png"), w, h, 10000);
    std::fs::write(dir.join("depth.txt"), "1.0 depth/1.png\n2.0 depth/2.png\n").unwrap();
    dir
}

fn fake(session: &Session, method: &str, args: &[Value]) -> Value {
    session
        .service("FakeNaoqi")
        .unwrap()
        .call(method, args)
        .unwrap()
}

fn calls(session: &Session) -> Vec<(String, Json)> {
    let s = fake(session, "calls", &[]);
    let j: Json = serde_json::from_str(s.as_str().unwrap()).unwrap();
    j.as_array()
        .unwrap()
        .iter()
        .map(|c| (c[1].as_str().unwrap().to_string(), c[2].clone()))
        .collect()
}

fn motion_calls(session: &Session) -> Vec<String> {
    calls(session)
        .into_iter()
        .map(|c| c.0)
        .filter(|m| MOTION.contains(&m.as_str()))
        .collect()
}

fn inject(session: &Session, method: &str, kind: &str, skip: i32) {
    fake(
        session,
        "inject",
        &[Value::str(method), Value::str(kind), Value::Int32(skip)],
    );
}

struct Rig {
    _fake: fake::FakeNaoqi,
    session: Session,
    model: Arc<NaoModel>,
    lib: Arc<PrimitiveLibrary>,
    intr: CameraIntrinsics,
}

fn rig(test: &str) -> Option<Rig> {
    let f = fake::FakeNaoqi::start(test)?;
    let session = Session::connect(
        &f.url,
        ClientConfig {
            call_timeout_s: 5.0,
            ..ClientConfig::default()
        },
    )
    .unwrap();
    fake(&session, "reset", &[]);
    let model = Arc::new(NaoModel::load().unwrap());
    let lib = Arc::new(library(&model));
    Some(Rig {
        _fake: f,
        session,
        model,
        lib,
        intr: CameraIntrinsics::xtion().scaled(8, 6),
    })
}

/// Short timeouts and a two-stop sweep, for the fault tests.
fn config() -> NaoqiConfig {
    NaoqiConfig {
        motion_timeout_margin: 1.0,
        stop_timeout_s: 1.0,
        sweep: HeadSweep {
            scan_yaws: vec![-0.5, 0.5],
            scan_pitches: vec![0.1],
            observe_pitch_offsets: vec![-0.1, 0.1],
            ..HeadSweep::default()
        },
        ..NaoqiConfig::default()
    }
}

fn executor(r: &Rig, tag: &str) -> NaoqiExecutor<TumDepthPlayback> {
    let depth = TumDepthPlayback::open(tum_dir(8, 6, tag), r.intr).unwrap();
    NaoqiExecutor::new(
        &r.session,
        r.model.clone(),
        r.lib.clone(),
        depth,
        config(),
        FeetPose::default(),
    )
    .unwrap()
}

/// Three steps forward, then a whole-body primitive.
fn plan(r: &Rig) -> NaoPlan {
    let at = |x: f64, y: f64| FeetPose::new(x, y, 0.0);
    let prim = r.lib.full.iter().find(|p| p.samples.len() > 3).unwrap();
    NaoPlan {
        footsteps: FootstepPlan {
            steps: vec![
                Footstep {
                    leg: Leg::Left,
                    pose: at(0.04, 0.05),
                },
                Footstep {
                    leg: Leg::Right,
                    pose: at(0.08, -0.05),
                },
                Footstep {
                    leg: Leg::Left,
                    pose: at(0.08, 0.05),
                },
            ],
            cost: 0.0,
            expanded: 0,
            weight: 1.0,
        },
        primitive: prim.id,
        feet_goal: at(0.08, 0.0),
    }
}

fn scan(exec: &mut NaoqiExecutor<TumDepthPlayback>) -> Result<f64, ExecError> {
    MotionExecutor::<Map>::initial_scan(exec, &mut |_| {})
}

fn execute(exec: &mut NaoqiExecutor<TumDepthPlayback>, p: &NaoPlan) -> Result<(), ExecError> {
    MotionExecutor::<Map>::execute(exec, p).map(|_| ())
}

#[test]
fn nothing_moves_before_the_first_motion_and_bad_settings_send_nothing() {
    let Some(r) = rig("nothing_moves_before_the_first_motion") else {
        return;
    };
    // a 16x12 recording for 8x6 intrinsics: refused, naming the file
    let depth = TumDepthPlayback::open(tum_dir(16, 12, "size"), r.intr).unwrap();
    let err = NaoqiExecutor::new(
        &r.session,
        r.model.clone(),
        r.lib.clone(),
        depth,
        config(),
        FeetPose::default(),
    )
    .expect_err("a recording of the wrong size is refused");
    let text = err.to_string();
    assert!(
        text.contains("depth/1.png") && text.contains("16x12") && text.contains("8x6"),
        "{text}"
    );
    // a start pose that is not finite
    let depth = TumDepthPlayback::open(tum_dir(8, 6, "start"), r.intr).unwrap();
    let err = NaoqiExecutor::new(
        &r.session,
        r.model.clone(),
        r.lib.clone(),
        depth,
        config(),
        FeetPose::new(f64::NAN, 0.0, 0.0),
    )
    .expect_err("a NaN start is refused");
    assert!(err.to_string().contains("start"), "{err}");
    // neither refusal sent anything
    assert!(
        motion_calls(&r.session).is_empty(),
        "{:?}",
        calls(&r.session)
    );

    // a good executor: connected, checked, and still nothing moved
    let mut exec = executor(&r, "good");
    assert!(!exec.is_awake());
    assert!(
        motion_calls(&r.session).is_empty(),
        "{:?}",
        calls(&r.session)
    );
    // the first motion wakes it and stands it up, once
    scan(&mut exec).unwrap();
    let m = motion_calls(&r.session);
    assert_eq!(&m[..2], ["wakeUp", "goToPosture"], "{m:?}");
    assert_eq!(m.iter().filter(|c| *c == "wakeUp").count(), 1);
    // finishing: crouch, then rest
    exec.finish().unwrap();
    let c = calls(&r.session);
    let n = c.len();
    assert_eq!(c[n - 2].0, "goToPosture");
    assert_eq!(c[n - 2].1[0], "Crouch");
    assert_eq!(c[n - 1].0, "rest");
    // once only, and not again on drop
    exec.finish().unwrap();
    drop(exec);
    assert_eq!(calls(&r.session).len(), n);
}

#[test]
fn an_out_of_limits_primitive_is_refused_before_it_is_sent() {
    let Some(r) = rig("an_out_of_limits_primitive_is_refused") else {
        return;
    };
    let mut lib = (*r.lib).clone();
    let hp = r.model.joints.head_pitch;
    let prim = lib.full.iter_mut().find(|p| p.samples.len() > 3).unwrap();
    let id = prim.id;
    prim.samples[2][hp] = 0.9;
    let depth = TumDepthPlayback::open(tum_dir(8, 6, "limits"), r.intr).unwrap();
    let mut exec = NaoqiExecutor::new(
        &r.session,
        r.model.clone(),
        Arc::new(lib),
        depth,
        config(),
        FeetPose::default(),
    )
    .unwrap();
    scan(&mut exec).unwrap();
    let before = calls(&r.session).len();
    let mut p = plan(&r);
    p.primitive = id;
    p.footsteps.steps.clear();
    let err = execute(&mut exec, &p).expect_err("HeadPitch 0.9 rad is refused");
    let text = err.to_string();
    assert!(
        text.contains(&format!("{id:?}")) && text.contains("HeadPitch") && text.contains("0.9"),
        "{text}"
    );
    assert!(
        calls(&r.session)[before..]
            .iter()
            .all(|c| c.0 != "angleInterpolation"),
        "{:?}",
        &calls(&r.session)[before..]
    );
    assert!(exec.fault().is_none(), "nothing moved: not a fault");
}

#[test]
fn a_fall_on_a_walk_stops_the_robot_and_refuses_every_later_motion() {
    let Some(r) = rig("a_fall_on_a_walk_stops_the_robot") else {
        return;
    };
    let mut exec = executor(&r, "fall");
    scan(&mut exec).unwrap();
    inject(&r.session, "setFootSteps", "fall", 0);
    let p = plan(&r);
    let err = execute(&mut exec, &p).expect_err("the fall is reported");
    match &err {
        ExecError::Stopped(cause) => {
            assert!(matches!(**cause, ExecError::Fall { .. }), "{cause:?}");
            // The server's error is kept as the source, named by the call.
            let qi = std::error::Error::source(&**cause)
                .and_then(|s| s.downcast_ref::<nbv_nao::qi::QiError>())
                .expect("the NAOqi error is the source");
            assert!(
                cause.to_string().contains("ALMotion.setFootSteps"),
                "{cause}"
            );
            assert!(cause.to_string().ends_with(&qi.to_string()), "{cause}");
        }
        other => panic!("{other:?}"),
    }
    assert!(err.to_string().contains("fell"), "{err}");
    let c = calls(&r.session);
    let k = c.iter().rposition(|c| c.0 == "setFootSteps").unwrap();
    let after: Vec<&str> = c[k + 1..]
        .iter()
        .map(|c| c.0.as_str())
        .filter(|m| MOTION.contains(m))
        .collect();
    assert_eq!(after, ["stopMove"], "{c:?}");
    // everything later is refused with nothing sent
    let n = c.len();
    assert!(matches!(execute(&mut exec, &p), Err(ExecError::Stopped(_))));
    assert!(matches!(
        MotionExecutor::<Map>::observe(&mut exec, &mut |_| {}),
        Err(ExecError::Stopped(_))
    ));
    assert!(matches!(scan(&mut exec), Err(ExecError::Stopped(_))));
    let later: Vec<String> = calls(&r.session)[n..]
        .iter()
        .map(|c| c.0.clone())
        .filter(|m| MOTION.contains(&m.as_str()))
        .collect();
    assert!(later.is_empty(), "{later:?}");
    // a fallen robot is not made to crouch: rest only
    exec.finish().unwrap();
    let end: Vec<String> = calls(&r.session)[n..]
        .iter()
        .map(|c| c.0.clone())
        .filter(|m| MOTION.contains(&m.as_str()))
        .collect();
    assert_eq!(end, ["rest"]);
}

#[test]
fn a_refused_primitive_stops_it_and_stands_the_robot_again() {
    let Some(r) = rig("a_refused_primitive_stops_it") else {
        return;
    };
    let mut exec = executor(&r, "refuse");
    scan(&mut exec).unwrap();
    let n = calls(&r.session).len();
    inject(&r.session, "angleInterpolation", "refuse", 0);
    let p = plan(&r);
    let err = execute(&mut exec, &p).expect_err("the refusal is reported");
    assert!(!matches!(err, ExecError::Stopped(_)), "{err:?}");
    assert!(
        err.to_string().contains("refused") && err.to_string().contains("collision protection"),
        "{err}"
    );
    let qi = std::error::Error::source(&err)
        .and_then(|s| s.downcast_ref::<nbv_nao::qi::QiError>())
        .expect("the NAOqi error is the source");
    assert!(qi.to_string().contains("collision protection"), "{qi}");
    assert!(
        err.to_string()
            .contains("ALMotion.angleInterpolation refused"),
        "{err}"
    );
    let m: Vec<String> = calls(&r.session)[n..]
        .iter()
        .map(|c| c.0.clone())
        .filter(|m| MOTION.contains(&m.as_str()))
        .collect();
    assert_eq!(
        m,
        [
            "setFootSteps",
            "angleInterpolation",
            "stopMove",
            "goToPosture"
        ]
    );
    assert_eq!(calls(&r.session).last().unwrap().1[0], "StandInit");
    assert!(exec.fault().is_none());
    // the run can go on: the next plan is played
    execute(&mut exec, &p).unwrap();
    MotionExecutor::<Map>::observe(&mut exec, &mut |_| {}).unwrap();
}

#[test]
fn a_frozen_server_times_out_and_stops_the_run() {
    let Some(r) = rig("a_frozen_server_times_out") else {
        return;
    };
    let mut exec = executor(&r, "freeze");
    scan(&mut exec).unwrap();
    inject(&r.session, "setFootSteps", "freeze", 0);
    let t = Instant::now();
    let err = execute(&mut exec, &plan(&r)).expect_err("the timeout is reported");
    match &err {
        ExecError::Stopped(cause) => {
            assert!(matches!(**cause, ExecError::Timeout { .. }), "{cause:?}")
        }
        other => panic!("{other:?}"),
    }
    // 3 steps + 1 s margin, then 1 s for stopMove and 1 s for killMove
    assert!(t.elapsed() < Duration::from_secs(15), "{:?}", t.elapsed());
    let t = Instant::now();
    let e = exec
        .finish()
        .expect_err("a frozen robot cannot be set to rest");
    assert!(e.to_string().contains("does not answer"), "{e}");
    assert!(t.elapsed() < Duration::from_secs(5), "{:?}", t.elapsed());
}

#[test]
fn a_killed_server_stops_the_run() {
    let Some(r) = rig("a_killed_server_stops_the_run") else {
        return;
    };
    let mut exec = executor(&r, "crash");
    scan(&mut exec).unwrap();
    inject(&r.session, "setFootSteps", "crash", 0);
    let err = execute(&mut exec, &plan(&r)).expect_err("the lost connection is reported");
    match &err {
        ExecError::Stopped(cause) => assert!(
            matches!(
                **cause,
                ExecError::Communication { .. } | ExecError::Timeout { .. }
            ),
            "{cause:?}"
        ),
        other => panic!("{other:?}"),
    }
    assert!(exec.fault().is_some());
    assert!(exec.finish().is_err());
}

#[test]
fn zero_or_nan_timeouts_are_refused_before_connecting() {
    for (t, c) in [(0.0, 5.0), (f64::NAN, 5.0), (-1.0, 5.0), (10.0, 0.0)] {
        let config = ClientConfig {
            call_timeout_s: t,
            connect_timeout_s: c,
            ..ClientConfig::default()
        };
        // port 9 (discard) is never dialled: the check comes first
        match Session::connect("tcp://127.0.0.1:9", config) {
            Err(e @ nbv_nao::qi::QiError::InvalidConfig { .. }) => {
                let field = if c == 0.0 {
                    "connect_timeout_s"
                } else {
                    "call_timeout_s"
                };
                assert!(e.to_string().contains(field), "{e}");
            }
            other => panic!("{t} {c}: {:?}", other.map(|_| ())),
        }
    }
}

#[test]
fn a_depth_png_beyond_the_size_limit_is_refused_from_its_header() {
    // 57 bytes claiming 100000 x 100000 16-bit pixels (20 GB decoded)
    fn chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
        out.extend_from_slice(&(data.len() as u32).to_be_bytes());
        let start = out.len();
        out.extend_from_slice(kind);
        out.extend_from_slice(data);
        let mut c = 0xffff_ffffu32;
        for &b in &out[start..] {
            c ^= u32::from(b);
            for _ in 0..8 {
                c = if c & 1 != 0 {
                    0xedb8_8320 ^ (c >> 1)
                } else {
                    c >> 1
                };
            }
        }
        out.extend_from_slice(&(!c).to_be_bytes());
    }
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&100_000u32.to_be_bytes());
    ihdr.extend_from_slice(&100_000u32.to_be_bytes());
    ihdr.extend_from_slice(&[16, 0, 0, 0, 0]);
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    chunk(&mut png, b"IHDR", &ihdr);
    chunk(&mut png, b"IDAT", &[]);
    chunk(&mut png, b"IEND", &[]);
    let dir = std::env::temp_dir().join(format!("nbv-qi-faults-huge-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("huge.png"), &png).unwrap();
    std::fs::write(dir.join("depth.txt"), "1.0 huge.png\n").unwrap();
    let intr = CameraIntrinsics::xtion();
    let mut t = TumDepthPlayback::open(&dir, intr).unwrap();
    let e = t.check_frames().unwrap_err().to_string();
    assert!(
        e.contains("huge.png") && e.contains("MAX_DEPTH_PIXELS"),
        "{e}"
    );
    let e = nbv_nao::qi::DepthSource::capture(&mut t)
        .unwrap_err()
        .to_string();
    assert!(e.contains("MAX_DEPTH_PIXELS"), "{e}");
}
