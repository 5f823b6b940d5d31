//! A client session: the ServiceDirectory's connection, reconnected when
//! allowed, its look-ups (services, service info) and the proxies it hands out.

use super::{lock, secs, ClientConfig, Connection, ServiceProxy};
use crate::error::QiError;
use crate::message::{OBJECT_MAIN, SERVICE_DIRECTORY};
use crate::meta::{encode_args, MetaObject};
use crate::transport::Endpoint;
use crate::value::Value;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// A ServiceDirectory entry (`qi::ServiceInfo`).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ServiceInfo {
    /// Service name.
    pub name: String,
    /// Service id.
    pub service_id: u32,
    /// Machine id of the hosting process.
    pub machine_id: String,
    /// Process id of the hosting process.
    pub process_id: u32,
    /// Endpoints where the service is reachable.
    pub endpoints: Vec<String>,
    /// Session id of the hosting session.
    pub session_id: String,
}

impl ServiceInfo {
    /// From the decoded `(sIsI[s]s...)` tuple.
    pub fn from_value(v: &Value) -> Result<Self, QiError> {
        let bad = |what: &str| QiError::Protocol {
            reason: format!("ServiceInfo {what} missing or of the wrong type"),
        };
        let t = v.as_slice().ok_or_else(|| bad("tuple"))?;
        let s = |i: usize, what: &str| -> Result<String, QiError> {
            match t.get(i).map(Value::unwrap_dynamic) {
                Some(Value::String(s)) => Ok(s.clone()),
                Some(Value::Raw(b)) => Ok(String::from_utf8_lossy(b).into_owned()),
                _ => Err(bad(what)),
            }
        };
        let u = |i: usize, what: &str| -> Result<u32, QiError> {
            t.get(i)
                .and_then(Value::as_i64)
                .and_then(|x| u32::try_from(x).ok())
                .ok_or_else(|| bad(what))
        };
        let endpoints = t
            .get(4)
            .and_then(Value::as_slice)
            .ok_or_else(|| bad("endpoints"))?
            .iter()
            .filter_map(|e| e.as_str().map(str::to_string))
            .collect();
        Ok(ServiceInfo {
            name: s(0, "name")?,
            service_id: u(1, "serviceId")?,
            machine_id: s(2, "machineId")?,
            process_id: u(3, "processId")?,
            endpoints,
            session_id: s(5, "sessionId")?,
        })
    }
}

pub(super) struct SessionInner {
    pub(super) url: String,
    pub(super) config: ClientConfig,
    pub(super) conn: Mutex<Option<Arc<Connection>>>,
    pub(super) generation: AtomicU64,
    pub(super) directory: Mutex<Option<(u64, MetaObject)>>,
}

impl SessionInner {
    /// The live connection, reconnecting once when allowed.
    pub(super) fn connection(&self) -> Result<(Arc<Connection>, u64), QiError> {
        let mut g = lock(&self.conn);
        if let Some(c) = g.as_ref() {
            if c.is_alive() {
                return Ok((c.clone(), self.generation.load(Ordering::SeqCst)));
            }
            if !self.config.auto_reconnect {
                return Err(c.disconnected());
            }
        } else if !self.config.auto_reconnect {
            return Err(QiError::Disconnected {
                url: self.url.clone(),
                reason: "the session was closed".into(),
            });
        }
        let c = Connection::open(&self.url, &self.config)?;
        *g = Some(c.clone());
        let gen = self.generation.fetch_add(1, Ordering::SeqCst) + 1;
        Ok((c, gen))
    }

    pub(super) fn reconnect(&self) -> Result<(), QiError> {
        let mut g = lock(&self.conn);
        if let Some(old) = g.take() {
            old.close();
        }
        let c = Connection::open(&self.url, &self.config)?;
        *g = Some(c);
        self.generation.fetch_add(1, Ordering::SeqCst);
        Ok(())
    }

    pub(super) fn timeout(&self) -> Duration {
        secs(self.config.call_timeout_s)
    }

    pub(super) fn directory_meta(
        &self,
        conn: &Connection,
        gen: u64,
    ) -> Result<MetaObject, QiError> {
        if let Some((g, m)) = lock(&self.directory).as_ref() {
            if *g == gen {
                return Ok(m.clone());
            }
        }
        let m = conn.meta_object(SERVICE_DIRECTORY, OBJECT_MAIN, self.timeout())?;
        *lock(&self.directory) = Some((gen, m.clone()));
        Ok(m)
    }

    pub(super) fn directory_call(&self, method: &str, args: &[Value]) -> Result<Value, QiError> {
        let (conn, gen) = self.connection()?;
        let meta = self.directory_meta(&conn, gen)?;
        let m = meta.resolve("ServiceDirectory", method, args)?;
        conn.call_value(
            &format!("ServiceDirectory.{method}"),
            (SERVICE_DIRECTORY, OBJECT_MAIN, m.uid),
            encode_args(m, args)?,
            &m.returns,
            self.timeout(),
        )
    }

    pub(super) fn service_info(&self, name: &str) -> Result<ServiceInfo, QiError> {
        match self.directory_call("service", &[Value::str(name)]) {
            Ok(v) => ServiceInfo::from_value(&v),
            // libqi answers "Cannot find service '...' in index"
            Err(QiError::Remote { .. }) => Err(QiError::NoSuchService {
                name: name.to_string(),
            }),
            Err(e) => Err(e),
        }
    }
}

/// A client session with a NAOqi (or any libqi) ServiceDirectory.
///
/// Every service is reached through the ServiceDirectory's own socket, which
/// is where NAOqi hosts ALMotion, ALRobotPosture and the other core modules.
/// Cloning a session shares its connection.
#[derive(Clone)]
pub struct Session {
    pub(super) inner: Arc<SessionInner>,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("url", &self.inner.url)
            .field("connected", &self.is_connected())
            .finish()
    }
}

impl Session {
    /// Connects to `url` (`tcp://HOST:PORT`, or `tcps://HOST:PORT` with the
    /// feature `tls`: see [`ClientConfig::tls`]) and authenticates with
    /// [`ClientConfig::user`] / [`ClientConfig::token`] when given.
    pub fn connect(url: &str, config: ClientConfig) -> Result<Self, QiError> {
        config.validate()?;
        let ep = Endpoint::parse(url)?;
        let url = ep.to_string();
        let conn = Connection::open(&url, &config)?;
        Ok(Session {
            inner: Arc::new(SessionInner {
                url,
                config,
                conn: Mutex::new(Some(conn)),
                generation: AtomicU64::new(1),
                directory: Mutex::new(None),
            }),
        })
    }

    /// The peer's URL.
    pub fn url(&self) -> &str {
        &self.inner.url
    }

    /// The configuration.
    pub fn config(&self) -> &ClientConfig {
        &self.inner.config
    }

    /// Whether the connection is up.
    pub fn is_connected(&self) -> bool {
        lock(&self.inner.conn)
            .as_ref()
            .is_some_and(|c| c.is_alive())
    }

    /// Drops the current connection (if any) and opens a new one. Service
    /// proxies made before re-resolve their service on their next call.
    pub fn reconnect(&self) -> Result<(), QiError> {
        self.inner.reconnect()
    }

    /// Closes the connection.
    pub fn close(&self) {
        if let Some(c) = lock(&self.inner.conn).take() {
            c.close();
        }
    }

    /// Every registered service.
    pub fn services(&self) -> Result<Vec<ServiceInfo>, QiError> {
        let v = self.inner.directory_call("services", &[])?;
        v.as_slice()
            .ok_or_else(|| QiError::Protocol {
                reason: "ServiceDirectory.services did not return a list".into(),
            })?
            .iter()
            .map(ServiceInfo::from_value)
            .collect()
    }

    /// One service's directory entry.
    pub fn service_info(&self, name: &str) -> Result<ServiceInfo, QiError> {
        self.inner.service_info(name)
    }

    /// A proxy for a service: looks it up and fetches its meta-object.
    pub fn service(&self, name: &str) -> Result<ServiceProxy, QiError> {
        let p = ServiceProxy {
            session: self.inner.clone(),
            name: name.to_string(),
            state: Mutex::new(None),
        };
        p.state()?;
        Ok(p)
    }
}
