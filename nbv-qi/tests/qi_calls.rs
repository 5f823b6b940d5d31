//! Calls by name against the real libqi: overloads, signature checks, typed
//! errors for every fault (unknown method, wrong arguments, remote error,
//! no reply, server gone mid-call) and reconnection.
#![allow(clippy::unwrap_used)]

#[path = "fake_naoqi/mod.rs"]
mod fake;

use nbv_qi::{ClientConfig, QiError, Session, Value};
use std::time::{Duration, Instant};

fn config() -> ClientConfig {
    ClientConfig {
        call_timeout_s: 5.0,
        ..ClientConfig::default()
    }
}

#[test]
fn services_and_calls_by_name() {
    let Some(f) = fake::FakeNaoqi::start("services_and_calls_by_name") else {
        return;
    };
    let session = Session::connect(&f.url, config()).unwrap();
    let names: Vec<String> = session
        .services()
        .unwrap()
        .into_iter()
        .map(|s| s.name)
        .collect();
    for n in ["ServiceDirectory", "ALMotion", "ALRobotPosture", "QiTest"] {
        assert!(names.iter().any(|x| x == n), "{n} missing from {names:?}");
    }
    let info = session.service_info("ALMotion").unwrap();
    assert!(
        info.endpoints.iter().any(|e| e.contains("127.0.0.1")),
        "{info:?}"
    );
    assert!(matches!(
        session.service("NoSuchThing"),
        Err(QiError::NoSuchService { name }) if name == "NoSuchThing"
    ));

    let t = session.service("QiTest").unwrap();
    // overloads: picked by argument count, then by signature
    assert_eq!(
        t.call("add", &[Value::Int32(2), Value::Int32(3)]).unwrap(),
        Value::Int32(5)
    );
    assert_eq!(
        t.call("add", &[Value::Int32(1), Value::Int32(2), Value::Int32(3)])
            .unwrap(),
        Value::Int32(6)
    );
    assert_eq!(
        t.call("add", &[Value::str("ab"), Value::str("cd")])
            .unwrap(),
        Value::str("abcd")
    );
    // integer widths convert when the value fits
    assert_eq!(
        t.call("add", &[Value::Int64(2), Value::UInt8(3)]).unwrap(),
        Value::Int32(5)
    );

    // NAOqi-style methods with dynamic parameters
    let motion = session.service("ALMotion").unwrap();
    motion.call("wakeUp", &[]).unwrap();
    let a = motion
        .call("getAngles", &[Value::str("HeadYaw"), Value::Bool(true)])
        .unwrap();
    assert_eq!(a, Value::List(vec![Value::Float(0.0)]));
    let posture = session.service("ALRobotPosture").unwrap();
    assert_eq!(
        posture
            .call("goToPosture", &[Value::str("StandInit"), Value::Float(0.5)])
            .unwrap(),
        Value::Bool(true)
    );

    // JSON calls, converted by the chosen overload's signature
    let j = t
        .call_json("add", &serde_json::json!([40, 2]), Duration::from_secs(5))
        .unwrap();
    assert_eq!(j, serde_json::json!(42));
    let j = t
        .call_json(
            "echoStruct",
            &serde_json::json!([{"name": "n", "count": 3}]),
            Duration::from_secs(5),
        )
        .unwrap();
    assert_eq!(j, serde_json::json!(["n", 3]));
    assert!(matches!(
        t.call_json(
            "echoUInt8",
            &serde_json::json!([300]),
            Duration::from_secs(5)
        ),
        Err(QiError::SignatureMismatch { .. })
    ));
}

#[test]
fn faults_are_typed_errors_within_the_timeout() {
    let Some(f) = fake::FakeNaoqi::start("faults_are_typed_errors_within_the_timeout") else {
        return;
    };
    let session = Session::connect(&f.url, config()).unwrap();
    let t = session.service("QiTest").unwrap();

    // unknown method: refused locally, nothing sent
    match t.call("noSuchMethod", &[]) {
        Err(QiError::NoSuchMethod {
            service,
            method,
            available,
        }) => {
            assert_eq!(
                (service.as_str(), method.as_str()),
                ("QiTest", "noSuchMethod")
            );
            assert!(available.contains("echoInt32"), "{available}");
        }
        other => panic!("expected NoSuchMethod, got {other:?}"),
    }
    // wrong-signature argument: refused before sending
    match t.call("echoInt32", &[Value::str("not a number")]) {
        Err(QiError::SignatureMismatch {
            method, candidates, ..
        }) => {
            assert_eq!(method, "echoInt32");
            assert_eq!(candidates, "(i)");
        }
        other => panic!("expected SignatureMismatch, got {other:?}"),
    }
    // out of range counts as a mismatch too
    assert!(matches!(
        t.call("echoUInt8", &[Value::Int32(256)]),
        Err(QiError::SignatureMismatch { .. })
    ));
    // wrong argument count
    assert!(matches!(
        t.call("echoInt32", &[Value::Int32(1), Value::Int32(2)]),
        Err(QiError::SignatureMismatch { .. })
    ));
    // a remote error carries the peer's message
    match t.call("fail", &[Value::str("deliberate failure 17")]) {
        Err(QiError::Remote { target, message }) => {
            assert_eq!(target, "QiTest.fail");
            assert!(message.contains("deliberate failure 17"), "{message}");
        }
        other => panic!("expected Remote, got {other:?}"),
    }
    // a reply that does not come in time
    let t0 = Instant::now();
    match t.call_with_timeout("sleep", &[Value::Double(3.0)], Duration::from_millis(300)) {
        Err(QiError::Timeout { target, timeout_ms }) => {
            assert_eq!((target.as_str(), timeout_ms), ("QiTest.sleep", 300));
        }
        other => panic!("expected Timeout, got {other:?}"),
    }
    let dt = t0.elapsed();
    assert!(
        dt >= Duration::from_millis(300) && dt < Duration::from_millis(1500),
        "{dt:?}"
    );
    // the connection is still usable after each of those
    assert_eq!(
        t.call("echoInt32", &[Value::Int32(8)]).unwrap(),
        Value::Int32(8)
    );
    assert!(session.is_connected());
}

#[test]
fn server_gone_mid_call_then_reconnect() {
    let Some(mut f) = fake::FakeNaoqi::start("server_gone_mid_call_then_reconnect") else {
        return;
    };
    let port = f.port;
    let session = Session::connect(
        &f.url,
        ClientConfig {
            auto_reconnect: false,
            ..config()
        },
    )
    .unwrap();
    let t = session.service("QiTest").unwrap();
    let pid0 = t.call("pid", &[]).unwrap();

    let t0 = Instant::now();
    match t.call_with_timeout("crash", &[Value::Double(0.2)], Duration::from_secs(10)) {
        Err(QiError::Disconnected { url, .. }) => assert_eq!(url, f.url),
        other => panic!("expected Disconnected, got {other:?}"),
    }
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    assert_eq!(f.wait_exit(Duration::from_secs(5)), Some(3));
    assert!(!session.is_connected());
    // without auto-reconnect, further calls fail fast and typed
    assert!(matches!(
        t.call("echoInt32", &[Value::Int32(1)]),
        Err(QiError::Disconnected { .. })
    ));
    // nobody listening: reconnect fails with an I/O error, not a panic
    assert!(matches!(session.reconnect(), Err(QiError::Io { .. })));

    // a new server on the same port; the old proxy works again
    let mut f2 = None;
    for _ in 0..50 {
        if let Some(x) = fake::FakeNaoqi::start_on(port) {
            f2 = Some(x);
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    let _f2 = f2.expect("restart the fake NAOqi on the same port");
    session.reconnect().unwrap();
    assert!(session.is_connected());
    assert_eq!(
        t.call("echoInt32", &[Value::Int32(11)]).unwrap(),
        Value::Int32(11)
    );
    assert_ne!(
        t.call("pid", &[]).unwrap(),
        pid0,
        "a different server process answers"
    );
}

#[test]
fn auto_reconnect_after_the_peer_restarts() {
    let Some(mut f) = fake::FakeNaoqi::start("auto_reconnect_after_the_peer_restarts") else {
        return;
    };
    let port = f.port;
    let session = Session::connect(&f.url, config()).unwrap();
    let motion = session.service("ALMotion").unwrap();
    motion.call("wakeUp", &[]).unwrap();
    f.kill();
    // the reader notices the close; wait for it (bounded)
    let t0 = Instant::now();
    while session.is_connected() && t0.elapsed() < Duration::from_secs(5) {
        std::thread::sleep(Duration::from_millis(10));
    }
    assert!(!session.is_connected());
    let _f2 = fake::FakeNaoqi::start_on(port).expect("restart on the same port");
    // the next call reconnects by itself
    motion.call("wakeUp", &[]).unwrap();
    assert!(session.is_connected());
}
