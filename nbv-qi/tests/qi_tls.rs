//! TLS (`tcps://`, NAOqi 2.9; feature `tls`) against the real libqi and
//! against an in-process rustls server.
//!
//! libqi 4.0.3 (inside the PyPI `qi` 3.1.5 wheel) refuses to listen on
//! `tcps://` without a certificate ("SSL certificates/key missing") and its
//! Python bindings have no way to give it one, so the fake NAOqi puts
//! Python's ssl module (OpenSSL) in front of its libqi `tcp://` listener:
//! every call below still reaches libqi's ServiceDirectory and services,
//! over OpenSSL-terminated TLS. libqi's server accepts any credentials (its
//! default auth provider), so `auth_user` / `auth_token` are checked by a
//! rustls server in the test process that reads the handshake message.
//!
//! Certificates are made at test time with the `openssl` command (Debian:
//! package `openssl`); without it the tests skip, unless `NBV_REQUIRE_QI=1`.
#![cfg(feature = "tls")]
#![allow(clippy::unwrap_used)]

#[path = "fake_naoqi/mod.rs"]
mod fake;

use nbv_qi::message::{ACTION_AUTHENTICATE, SERVICE_SERVER};
use nbv_qi::{
    ClientConfig, Message, MessageType, QiError, Session, Signature, TlsVerification, Value,
};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

/// Test certificates, all with P-256 keys.
struct Certs {
    /// A CA (`CA:TRUE`).
    ca: PathBuf,
    /// A server certificate signed by `ca`, for `127.0.0.1` and `localhost`.
    server: PathBuf,
    server_key: PathBuf,
    /// A robot-like self-signed certificate (openssl's defaults: `CA:TRUE`,
    /// subject `CN=nao`, no subjectAltName), which webpki cannot accept as
    /// a server certificate: only pinning it works.
    robot: PathBuf,
    robot_key: PathBuf,
    /// An unrelated CA.
    other_ca: PathBuf,
}

fn openssl(dir: &Path, args: &[&str]) {
    let out = Command::new("openssl")
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run openssl");
    assert!(
        out.status.success(),
        "openssl {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn certs(test: &str) -> Option<Certs> {
    let have = Command::new("openssl")
        .arg("version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !have {
        if std::env::var("NBV_REQUIRE_QI").is_ok_and(|v| v == "1") {
            panic!("{test}: NBV_REQUIRE_QI=1 but no `openssl` command to make test certificates (apt-get install openssl)");
        }
        eprintln!("SKIPPED {test}: no `openssl` command to make test certificates");
        return None;
    }
    let dir = std::env::temp_dir().join(format!("nbv-qi-tls-{test}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ec = ["-newkey", "ec", "-pkeyopt", "ec_paramgen_curve:prime256v1"];
    for (name, cn) in [("ca", "nbv test CA"), ("other_ca", "another CA")] {
        let key = format!("{name}.key");
        let pem = format!("{name}.pem");
        let subj = format!("/CN={cn}");
        let mut args = vec!["req", "-x509"];
        args.extend(ec);
        args.extend([
            "-nodes",
            "-keyout",
            &key,
            "-out",
            &pem,
            "-days",
            "2",
            "-subj",
            &subj,
            "-addext",
            "basicConstraints=critical,CA:TRUE",
            "-addext",
            "keyUsage=critical,keyCertSign,cRLSign",
        ]);
        openssl(&dir, &args);
    }
    let mut args = vec!["req"];
    args.extend(ec);
    args.extend([
        "-nodes",
        "-keyout",
        "server.key",
        "-out",
        "server.csr",
        "-subj",
        "/CN=localhost",
    ]);
    openssl(&dir, &args);
    std::fs::write(
        dir.join("server.ext"),
        "subjectAltName=IP:127.0.0.1,DNS:localhost\nbasicConstraints=critical,CA:FALSE\n\
         keyUsage=critical,digitalSignature\nextendedKeyUsage=serverAuth\n",
    )
    .unwrap();
    openssl(
        &dir,
        &[
            "x509",
            "-req",
            "-in",
            "server.csr",
            "-CA",
            "ca.pem",
            "-CAkey",
            "ca.key",
            "-CAcreateserial",
            "-out",
            "server.pem",
            "-days",
            "2",
            "-extfile",
            "server.ext",
        ],
    );
    let mut args = vec!["req", "-x509"];
    args.extend(ec);
    args.extend([
        "-nodes",
        "-keyout",
        "robot.key",
        "-out",
        "robot.pem",
        "-days",
        "2",
        "-subj",
        "/CN=nao",
    ]);
    openssl(&dir, &args);
    Some(Certs {
        ca: dir.join("ca.pem"),
        server: dir.join("server.pem"),
        server_key: dir.join("server.key"),
        robot: dir.join("robot.pem"),
        robot_key: dir.join("robot.key"),
        other_ca: dir.join("other_ca.pem"),
    })
}

fn config(tls: TlsVerification) -> ClientConfig {
    ClientConfig {
        call_timeout_s: 5.0,
        connect_timeout_s: 3.0,
        tls,
        ..ClientConfig::default()
    }
}

fn tls_reason(r: Result<Session, QiError>) -> String {
    match r {
        Err(QiError::Tls { reason, .. }) => {
            eprintln!("refused as expected: {reason}");
            reason
        }
        other => panic!("expected a TLS error, got {other:?}"),
    }
}

/// Services, calls, a multi-record payload, concurrent calls and a
/// reconnection, all over one TLS session.
fn exercise(session: &Session) {
    let names: Vec<String> = session
        .services()
        .unwrap()
        .into_iter()
        .map(|s| s.name)
        .collect();
    for n in ["ServiceDirectory", "ALMotion", "QiTest"] {
        assert!(names.iter().any(|x| x == n), "{n} missing from {names:?}");
    }
    let t = session.service("QiTest").unwrap();
    assert_eq!(
        t.call("echoString", &[Value::str("über tls")]).unwrap(),
        Value::str("über tls")
    );
    // 200 000 bytes: many TLS records each way
    let big = Value::List((0..50_000).map(Value::Int32).collect());
    assert_eq!(
        t.call("echoListInt", std::slice::from_ref(&big)).unwrap(),
        big
    );
    // calls from several threads share the TLS connection
    let t = Arc::new(t);
    let handles: Vec<_> = (0..4)
        .map(|k| {
            let t = t.clone();
            std::thread::spawn(move || {
                for i in 0..10 {
                    let r = t.call("add", &[Value::Int32(k), Value::Int32(i)]).unwrap();
                    assert_eq!(r, Value::Int32(k + i));
                }
            })
        })
        .collect();
    for h in handles {
        h.join().unwrap();
    }
    let motion = session.service("ALMotion").unwrap();
    motion.call("wakeUp", &[]).unwrap();
    let p = motion
        .call("getRobotPosition", &[Value::Bool(true)])
        .unwrap();
    assert_eq!(p.as_slice().map(<[Value]>::len), Some(3), "{p:?}");
    // a new TLS connection, the proxies re-resolve
    session.reconnect().unwrap();
    assert_eq!(
        t.call("add", &[Value::Int32(40), Value::Int32(2)]).unwrap(),
        Value::Int32(42)
    );
}

#[test]
fn tls_to_libqi_with_a_trusted_ca() {
    let Some(c) = certs("tls_to_libqi_with_a_trusted_ca") else {
        return;
    };
    let Some(f) =
        fake::FakeNaoqi::start_tls("tls_to_libqi_with_a_trusted_ca", &c.server, &c.server_key)
    else {
        return;
    };
    let url = f.tls_url.clone().unwrap();

    let session = Session::connect(&url, config(TlsVerification::TrustPem(c.ca.clone()))).unwrap();
    exercise(&session);
    session.close();

    // the name in the certificate is checked
    let named = |name: &str| ClientConfig {
        tls_server_name: Some(name.into()),
        ..config(TlsVerification::TrustPem(c.ca.clone()))
    };
    Session::connect(&url, named("localhost")).unwrap();
    let r = tls_reason(Session::connect(&url, named("nao.local")));
    assert!(r.contains("certificate was refused"), "{r}");

    // Mozilla's roots (the default) and an unrelated CA refuse it, with advice
    let r = tls_reason(Session::connect(&url, config(TlsVerification::WebPkiRoots)));
    assert!(
        r.contains("TrustPem") && r.contains("AcceptAny") && r.contains("openssl s_client"),
        "{r}"
    );
    let r = tls_reason(Session::connect(
        &url,
        config(TlsVerification::TrustPem(c.other_ca.clone())),
    ));
    assert!(r.contains("certificate was refused"), "{r}");

    // accepting any certificate works too
    let any = Session::connect(&url, config(TlsVerification::AcceptAny)).unwrap();
    assert!(any.services().unwrap().len() >= 4);

    // a PEM file that is missing or holds no certificate
    let r = tls_reason(Session::connect(
        &url,
        config(TlsVerification::TrustPem("/nonexistent/nao.pem".into())),
    ));
    assert!(r.contains("/nonexistent/nao.pem"), "{r}");
    let r = tls_reason(Session::connect(
        &url,
        config(TlsVerification::TrustPem(c.server_key.clone())),
    ));
    assert!(r.contains("no `BEGIN CERTIFICATE`"), "{r}");
}

#[test]
fn tls_to_libqi_with_a_pinned_self_signed_certificate() {
    let test = "tls_to_libqi_with_a_pinned_self_signed_certificate";
    let Some(c) = certs(test) else {
        return;
    };
    let Some(f) = fake::FakeNaoqi::start_tls(test, &c.robot, &c.robot_key) else {
        return;
    };
    let url = f.tls_url.clone().unwrap();
    // the robot's own certificate, pinned: no name or CA checks apply
    let session =
        Session::connect(&url, config(TlsVerification::TrustPem(c.robot.clone()))).unwrap();
    exercise(&session);
    // the same certificate is not trusted by default, nor through another one
    tls_reason(Session::connect(&url, config(TlsVerification::WebPkiRoots)));
    tls_reason(Session::connect(
        &url,
        config(TlsVerification::TrustPem(c.ca.clone())),
    ));
}

#[test]
fn tls_and_plain_endpoints_mixed_up_fail_fast() {
    let test = "tls_and_plain_endpoints_mixed_up_fail_fast";
    let Some(c) = certs(test) else {
        return;
    };
    let Some(f) = fake::FakeNaoqi::start_tls(test, &c.server, &c.server_key) else {
        return;
    };
    // tcps:// to libqi's plain port: libqi reads the ClientHello as a bad
    // message and drops the connection
    let plain_as_tls = f.url.replace("tcp://", "tcps://");
    let t0 = Instant::now();
    let r = tls_reason(Session::connect(
        &plain_as_tls,
        config(TlsVerification::AcceptAny),
    ));
    assert!(t0.elapsed() < Duration::from_secs(5), "{:?}", t0.elapsed());
    assert!(r.contains("tcps://"), "{r}");
    // tcp:// to the TLS port: OpenSSL refuses the qi bytes as a handshake
    let tls_as_plain = f.tls_url.clone().unwrap().replace("tcps://", "tcp://");
    let t0 = Instant::now();
    let e = Session::connect(&tls_as_plain, config(TlsVerification::AcceptAny)).unwrap_err();
    assert!(t0.elapsed() < Duration::from_secs(7), "{:?}", t0.elapsed());
    assert!(
        matches!(
            e,
            QiError::Disconnected { .. } | QiError::Io { .. } | QiError::Timeout { .. }
        ),
        "{e:?}"
    );
}

/// What the in-process server saw in one handshake.
#[derive(Debug)]
struct Seen {
    service: u32,
    action: u32,
    caps: Vec<(String, Value)>,
}

/// A rustls server that answers the authentication call of each of
/// `connections` clients: done when `auth_token` is "secret", refused with
/// "wrong token" otherwise.
#[allow(deprecated)] // rustls' ring provider, as in the client
fn auth_server(c: &Certs, connections: usize) -> (String, mpsc::Receiver<Seen>) {
    use rustls::pki_types::pem::PemObject;
    use rustls::pki_types::{CertificateDer, PrivateKeyDer};
    let chain: Vec<CertificateDer<'static>> = CertificateDer::pem_file_iter(&c.server)
        .unwrap()
        .map(Result::unwrap)
        .collect();
    let key = PrivateKeyDer::from_pem_file(&c.server_key).unwrap();
    let provider = Arc::new(rustls::crypto::ring::default_provider());
    let server = Arc::new(
        rustls::ServerConfig::builder_with_provider(provider)
            .with_safe_default_protocol_versions()
            .unwrap()
            .with_no_client_auth()
            .with_single_cert(chain, key)
            .unwrap(),
    );
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let url = format!("tcps://127.0.0.1:{}", listener.local_addr().unwrap().port());
    let (tx, rx) = mpsc::channel();
    std::thread::spawn(move || {
        let sig = Signature::parse("{sm}").unwrap();
        for _ in 0..connections {
            let (sock, _) = listener.accept().unwrap();
            let conn = rustls::ServerConnection::new(server.clone()).unwrap();
            let mut tls = rustls::StreamOwned::new(conn, sock);
            let m = Message::read_from(&mut tls, 1 << 20).unwrap();
            let Value::Map(pairs) = Value::from_bytes(&m.body, &sig).unwrap() else {
                panic!("the handshake body is not a map");
            };
            let caps: Vec<(String, Value)> = pairs
                .iter()
                .map(|(k, v)| (k.as_str().unwrap().to_string(), v.unwrap_dynamic().clone()))
                .collect();
            let ok = caps
                .iter()
                .any(|(k, v)| k == "auth_token" && v.as_str() == Some("secret"));
            let mut reply = vec![(
                Value::str("__qi_auth_state"),
                Value::dynamic(Value::UInt32(if ok { 3 } else { 1 })),
            )];
            if !ok {
                reply.push((
                    Value::str("__qi_auth_err_reason"),
                    Value::dynamic(Value::str("wrong token")),
                ));
            }
            let body = Value::Map(reply).to_bytes(&sig).unwrap();
            let r = Message::new(
                m.header.id,
                MessageType::Reply,
                0,
                (m.header.service, m.header.object, m.header.action),
                body,
            )
            .unwrap();
            use std::io::Write;
            tls.write_all(&r.to_bytes()).unwrap();
            tls.flush().unwrap();
            tx.send(Seen {
                service: m.header.service,
                action: m.header.action,
                caps,
            })
            .unwrap();
            // keep the connection open until the client is done with it
            let _ = Message::read_from(&mut tls, 1 << 20);
        }
    });
    (url, rx)
}

#[test]
fn credentials_go_into_the_tls_handshake() {
    let Some(c) = certs("credentials_go_into_the_tls_handshake") else {
        return;
    };
    let (url, seen) = auth_server(&c, 2);
    let creds = |token: &str| ClientConfig {
        user: Some("nao".into()),
        token: Some(token.into()),
        ..config(TlsVerification::TrustPem(c.ca.clone()))
    };

    let session = Session::connect(&url, creds("secret")).unwrap();
    let s = seen.recv_timeout(Duration::from_secs(5)).unwrap();
    assert_eq!((s.service, s.action), (SERVICE_SERVER, ACTION_AUTHENTICATE));
    let cap = |k: &str| s.caps.iter().find(|(n, _)| n == k).map(|(_, v)| v.clone());
    assert_eq!(cap("auth_user"), Some(Value::str("nao")), "{:?}", s.caps);
    assert_eq!(
        cap("auth_token"),
        Some(Value::str("secret")),
        "{:?}",
        s.caps
    );
    assert_eq!(cap("ClientServerSocket"), Some(Value::Bool(true)));
    session.close();

    let e = Session::connect(&url, creds("guess")).unwrap_err();
    assert!(
        matches!(&e, QiError::AuthFailed { reason, .. } if reason == "wrong token"),
        "{e:?}"
    );
    let s = seen.recv_timeout(Duration::from_secs(5)).unwrap();
    assert!(s
        .caps
        .iter()
        .any(|(k, v)| k == "auth_token" && v.as_str() == Some("guess")));
}
