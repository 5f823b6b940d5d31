//! Test harness: runs `fake_naoqi.py` (the real libqi, PyPI package `qi`)
//! as a subprocess on a free loopback port.
//!
//! The Python interpreter is `$NBV_QI_PYTHON`, else `<repo>/.venv-qi/bin/python`
//! (made by `.ci/snippets/qi.sh`). When it is missing the tests print why and
//! pass without running, unless `NBV_REQUIRE_QI=1` (then they fail).
#![allow(dead_code)]

use std::io::{BufRead, BufReader};
use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc;
use std::time::{Duration, Instant};

/// A running fake NAOqi.
pub struct FakeNaoqi {
    child: Option<Child>,
    /// Its loopback port.
    pub port: u16,
    /// `tcp://127.0.0.1:PORT`.
    pub url: String,
    /// `tcps://127.0.0.1:TLS_PORT` when started with [`FakeNaoqi::start_tls`].
    pub tls_url: Option<String>,
}

/// Whether the libqi venv is there; panics when it is not and
/// `NBV_REQUIRE_QI=1`, prints why the test is skipped otherwise.
pub fn qi_available(test: &str) -> bool {
    if python().is_some() {
        return true;
    }
    if std::env::var("NBV_REQUIRE_QI").is_ok_and(|v| v == "1") {
        panic!("{test}: NBV_REQUIRE_QI=1 but no libqi venv (run .ci/snippets/qi.sh)");
    }
    eprintln!(
        "SKIPPED {test}: no libqi Python venv at .venv-qi (run .ci/snippets/qi.sh, or set NBV_QI_PYTHON)"
    );
    false
}

/// The nbv-qi package directory: the harness is also included by
/// nbv-nao's and the facade's tests (`CARGO_MANIFEST_DIR` is then
/// `nbv-nao/` or the workspace root).
fn qi_dir() -> PathBuf {
    let here = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    [here.clone(), here.join("nbv-qi"), here.join("../nbv-qi")]
        .into_iter()
        .find(|d| d.join("tests/fake_naoqi/fake_naoqi.py").exists())
        .unwrap_or(here)
}

fn python() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("NBV_QI_PYTHON") {
        return Some(PathBuf::from(p));
    }
    let p = qi_dir().join("../.venv-qi/bin/python");
    p.exists().then_some(p)
}

fn script() -> PathBuf {
    qi_dir().join("tests/fake_naoqi/fake_naoqi.py")
}

/// A port that was free a moment ago.
pub fn free_port() -> u16 {
    let l = TcpListener::bind("127.0.0.1:0").expect("bind an ephemeral loopback port");
    l.local_addr().expect("local addr").port()
}

impl FakeNaoqi {
    /// Starts the fake on a free port; `None` (with a message) when the
    /// venv is missing and `NBV_REQUIRE_QI` is not set.
    pub fn start(test: &str) -> Option<Self> {
        if !qi_available(test) {
            return None;
        }
        for _ in 0..3 {
            if let Some(f) = Self::start_on(free_port()) {
                return Some(f);
            }
        }
        panic!("{test}: the fake NAOqi did not start (see its stderr above)");
    }

    /// Starts the fake on a free port, plus a TLS front (Python's ssl module
    /// with `cert` / `key`, PEM files) on another that forwards to it.
    pub fn start_tls(test: &str, cert: &Path, key: &Path) -> Option<Self> {
        if !qi_available(test) {
            return None;
        }
        for _ in 0..3 {
            let tls_port = free_port();
            let extra = [
                tls_port.to_string(),
                cert.display().to_string(),
                key.display().to_string(),
            ];
            if let Some(mut f) = Self::spawn(free_port(), &extra) {
                f.tls_url = Some(format!("tcps://127.0.0.1:{tls_port}"));
                return Some(f);
            }
        }
        panic!("{test}: the fake NAOqi with TLS did not start (see its stderr above)");
    }

    /// Starts the fake on `port`; `None` when it does not report READY within 30 s.
    pub fn start_on(port: u16) -> Option<Self> {
        Self::spawn(port, &[])
    }

    fn spawn(port: u16, extra: &[String]) -> Option<Self> {
        let py = python()?;
        let mut child = Command::new(py)
            .arg(script())
            .arg(port.to_string())
            .args(extra)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("spawn the fake NAOqi");
        let out = child.stdout.take().expect("piped stdout");
        let (tx, rx) = mpsc::channel();
        std::thread::spawn(move || {
            for line in BufReader::new(out).lines() {
                let Ok(line) = line else { break };
                if line.starts_with("READY") {
                    let _ = tx.send(());
                }
            }
        });
        let ok = rx.recv_timeout(Duration::from_secs(30)).is_ok();
        let mut f = FakeNaoqi {
            child: Some(child),
            port,
            url: format!("tcp://127.0.0.1:{port}"),
            tls_url: None,
        };
        if !ok {
            f.kill();
            return None;
        }
        Some(f)
    }

    /// Kills the process and waits for it.
    pub fn kill(&mut self) {
        if let Some(mut c) = self.child.take() {
            let _ = c.kill();
            let _ = c.wait();
        }
    }

    /// Waits (bounded) for the process to exit by itself; returns its code.
    pub fn wait_exit(&mut self, timeout: Duration) -> Option<i32> {
        let t0 = Instant::now();
        while t0.elapsed() < timeout {
            if let Some(c) = self.child.as_mut() {
                if let Ok(Some(st)) = c.try_wait() {
                    self.child = None;
                    return st.code();
                }
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        None
    }
}

impl Drop for FakeNaoqi {
    fn drop(&mut self) {
        self.kill();
    }
}
