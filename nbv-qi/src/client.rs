//! The blocking qi client: a connection with a reader thread and one channel
//! per pending call, the authentication handshake, ServiceDirectory look-ups
//! and service proxies that call methods by name.

use super::error::QiError;
use super::message::{
    Message, MessageType, ACTION_AUTHENTICATE, ACTION_META_OBJECT, DEFAULT_MAX_BODY,
    FLAG_DYNAMIC_PAYLOAD, OBJECT_MAIN, OBJECT_NONE, SERVICE_DIRECTORY, SERVICE_SERVER,
};
use super::meta::{encode_args, meta_object_signature, MetaMethod, MetaObject};
use super::signature::Signature;
use super::transport::{self, Endpoint, TlsOptions, TlsVerification};
use super::value::Value;
use std::collections::HashMap;
use std::io::Write;
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::Duration;

/// Key of the authentication state in the capability map.
pub const AUTH_STATE_KEY: &str = "__qi_auth_state";
/// Key of the refusal reason in the capability map.
pub const AUTH_ERROR_KEY: &str = "__qi_auth_err_reason";
/// `__qi_auth_state`: refused.
pub const AUTH_STATE_ERROR: i64 = 1;
/// `__qi_auth_state`: send more credentials.
pub const AUTH_STATE_CONTINUE: i64 = 2;
/// `__qi_auth_state`: authenticated.
pub const AUTH_STATE_DONE: i64 = 3;

/// How the client connects and how long it waits.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClientConfig {
    /// Default timeout of one call, seconds (default 10). `angleInterpolation`
    /// and `moveTo` block until the motion ends: pass a longer timeout to
    /// [`ServiceProxy::call_with_timeout`] for long motions.
    pub call_timeout_s: f64,
    /// TCP connect timeout, seconds (default 5).
    pub connect_timeout_s: f64,
    /// Largest message body accepted, bytes (default 64 MiB). Larger
    /// announced sizes close the connection with [`QiError::MessageTooLarge`].
    pub max_message_size: u32,
    /// Reconnect once, transparently, when a call finds the connection
    /// already lost (default true). A call that is in flight when the
    /// connection drops is never retried: it fails with
    /// [`QiError::Disconnected`].
    pub auto_reconnect: bool,
    /// `auth_user` sent in the capability map of the authentication
    /// handshake, for NAOqi 2.9 (default none: NAOqi 2.8 and older need no
    /// credentials).
    pub user: Option<String>,
    /// `auth_token` sent with `auth_user` (NAOqi 2.9: the robot's password)
    /// (default none).
    pub token: Option<String>,
    /// With `tcps://` (feature `tls`): how the server certificate is checked
    /// (default [`TlsVerification::WebPkiRoots`]; a NAO's self-signed
    /// certificate needs [`TlsVerification::TrustPem`] or
    /// [`TlsVerification::AcceptAny`]).
    #[serde(default)]
    pub tls: TlsVerification,
    /// With `tcps://`: the name the certificate must carry, when it is not
    /// the URL's host (a robot reached by IP address whose certificate names
    /// `nao.local`) (default none: the URL's host).
    #[serde(default)]
    pub tls_server_name: Option<String>,
}

impl Default for ClientConfig {
    fn default() -> Self {
        Self {
            call_timeout_s: 10.0,
            connect_timeout_s: 5.0,
            max_message_size: DEFAULT_MAX_BODY,
            auto_reconnect: true,
            user: None,
            token: None,
            tls: TlsVerification::WebPkiRoots,
            tls_server_name: None,
        }
    }
}

impl ClientConfig {
    /// Checks the timeouts: finite and > 0 (at most 10^6 s), so that `0` or
    /// NaN are refused rather than read as 1 ms. [`Session::connect`] calls it.
    pub fn validate(&self) -> Result<(), QiError> {
        for (field, v) in [
            ("call_timeout_s", self.call_timeout_s),
            ("connect_timeout_s", self.connect_timeout_s),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= 1.0e6) {
                return Err(QiError::InvalidConfig {
                    field,
                    value: v.to_string(),
                    reason: "must be a number of seconds in (0, 1e6]",
                });
            }
        }
        if self.max_message_size == 0 {
            return Err(QiError::InvalidConfig {
                field: "max_message_size",
                value: "0".into(),
                reason: "must be > 0 bytes",
            });
        }
        Ok(())
    }
}

fn secs(s: f64) -> Duration {
    if s.is_finite() && s > 0.0 {
        Duration::from_secs_f64(s.min(1.0e6))
    } else {
        Duration::from_millis(1)
    }
}

type Pending = Arc<Mutex<HashMap<u32, mpsc::Sender<Message>>>>;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

/// One open, authenticated socket to a qi peer.
pub struct Connection {
    url: String,
    writer: Mutex<Box<dyn Write + Send>>,
    socket: TcpStream,
    pending: Pending,
    alive: Arc<AtomicBool>,
    close_reason: Arc<Mutex<String>>,
    next_id: AtomicU32,
    reader: Mutex<Option<JoinHandle<()>>>,
    capabilities: Mutex<Vec<(String, Value)>>,
}

impl std::fmt::Debug for Connection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Connection")
            .field("url", &self.url)
            .field("alive", &self.is_alive())
            .finish()
    }
}

impl Connection {
    /// Opens the socket, starts the reader thread and authenticates.
    pub fn open(url: &str, config: &ClientConfig) -> Result<Arc<Self>, QiError> {
        let ep = Endpoint::parse(url)?;
        let url = ep.to_string();
        let streams = transport::open(
            &ep,
            secs(config.connect_timeout_s),
            TlsOptions {
                verification: &config.tls,
                server_name: config.tls_server_name.as_deref(),
            },
        )?;
        let pending: Pending = Arc::default();
        let alive = Arc::new(AtomicBool::new(true));
        let close_reason = Arc::new(Mutex::new(String::new()));
        let conn = Arc::new(Connection {
            url: url.clone(),
            writer: Mutex::new(streams.writer),
            socket: streams.socket,
            pending: pending.clone(),
            alive: alive.clone(),
            close_reason: close_reason.clone(),
            next_id: AtomicU32::new(1),
            reader: Mutex::new(None),
            capabilities: Mutex::new(Vec::new()),
        });
        let max = config.max_message_size;
        let mut reader = streams.reader;
        let handle = std::thread::Builder::new()
            .name("qi-reader".into())
            .spawn(move || {
                let why = loop {
                    match Message::read_from(&mut reader, max) {
                        Ok(m) => match m.header.kind {
                            MessageType::Reply | MessageType::Error | MessageType::Canceled => {
                                if let Some(tx) = lock(&pending).remove(&m.header.id) {
                                    let _ = tx.send(m);
                                }
                            }
                            // events, capabilities and calls from the peer are not used
                            _ => {}
                        },
                        Err(QiError::Io { source, .. })
                            if source.kind() == std::io::ErrorKind::UnexpectedEof =>
                        {
                            break "the peer closed the connection".to_string()
                        }
                        Err(e) => break e.to_string(),
                    }
                };
                *lock(&close_reason) = why;
                alive.store(false, Ordering::SeqCst);
                // dropping the senders wakes every waiting call
                lock(&pending).clear();
            })
            .map_err(|source| QiError::Io {
                context: "starting the qi reader thread".into(),
                source,
            })?;
        *lock(&conn.reader) = Some(handle);
        conn.authenticate(config)?;
        Ok(conn)
    }

    /// The peer's URL.
    pub fn url(&self) -> &str {
        &self.url
    }

    /// Whether the socket is still open.
    pub fn is_alive(&self) -> bool {
        self.alive.load(Ordering::SeqCst)
    }

    /// The capability map the peer answered the handshake with.
    pub fn capabilities(&self) -> Vec<(String, Value)> {
        lock(&self.capabilities).clone()
    }

    fn capability(&self, key: &str) -> bool {
        lock(&self.capabilities)
            .iter()
            .any(|(k, v)| k == key && v.as_bool() == Some(true))
    }

    fn disconnected(&self) -> QiError {
        let r = lock(&self.close_reason).clone();
        QiError::Disconnected {
            url: self.url.clone(),
            reason: if r.is_empty() {
                "connection closed".into()
            } else {
                r
            },
        }
    }

    /// Closes the socket; pending calls fail with [`QiError::Disconnected`].
    pub fn close(&self) {
        transport::shutdown(&self.socket);
        if let Some(h) = lock(&self.reader).take() {
            let _ = h.join();
        }
    }

    fn send(&self, m: &Message) -> Result<(), QiError> {
        let bytes = m.to_bytes();
        let mut w = lock(&self.writer);
        w.write_all(&bytes)
            .and_then(|_| w.flush())
            .map_err(|source| QiError::Io {
                context: format!("sending a message to {}", self.url),
                source,
            })
    }

    /// Sends a call and waits for its answer. Returns the reply message;
    /// an error answer is [`QiError::Remote`], no answer within `timeout`
    /// is [`QiError::Timeout`] (the call is then cancelled on the peer when
    /// it supports remote cancellation), a lost connection is
    /// [`QiError::Disconnected`].
    pub fn call_raw(
        &self,
        target: &str,
        addr: (u32, u32, u32),
        flags: u8,
        body: Vec<u8>,
        timeout: Duration,
    ) -> Result<Message, QiError> {
        if !self.is_alive() {
            return Err(self.disconnected());
        }
        let id = self.next_id.fetch_add(1, Ordering::Relaxed);
        let msg = Message::new(id, MessageType::Call, flags, addr, body)?;
        let (tx, rx) = mpsc::channel();
        lock(&self.pending).insert(id, tx);
        if !self.is_alive() {
            lock(&self.pending).remove(&id);
            return Err(self.disconnected());
        }
        if let Err(e) = self.send(&msg) {
            lock(&self.pending).remove(&id);
            return Err(if self.is_alive() {
                e
            } else {
                self.disconnected()
            });
        }
        match rx.recv_timeout(timeout) {
            Ok(reply) => match reply.header.kind {
                MessageType::Reply => Ok(reply),
                MessageType::Error => Err(QiError::Remote {
                    target: target.to_string(),
                    message: error_text(&reply.body),
                }),
                _ => Err(QiError::Canceled {
                    target: target.to_string(),
                }),
            },
            Err(mpsc::RecvTimeoutError::Timeout) => {
                lock(&self.pending).remove(&id);
                if self.capability("RemoteCancelableCalls") {
                    if let Ok(c) = Message::new(
                        self.next_id.fetch_add(1, Ordering::Relaxed),
                        MessageType::Cancel,
                        0,
                        addr,
                        id.to_le_bytes().to_vec(),
                    ) {
                        let _ = self.send(&c);
                    }
                }
                Err(QiError::Timeout {
                    target: target.to_string(),
                    timeout_ms: timeout.as_millis() as u64,
                })
            }
            Err(mpsc::RecvTimeoutError::Disconnected) => Err(self.disconnected()),
        }
    }

    /// Calls and decodes the reply as `returns` (or as a dynamic value when
    /// the reply is flagged so).
    pub fn call_value(
        &self,
        target: &str,
        addr: (u32, u32, u32),
        body: Vec<u8>,
        returns: &Signature,
        timeout: Duration,
    ) -> Result<Value, QiError> {
        let reply = self.call_raw(target, addr, 0, body, timeout)?;
        let sig = if reply.header.flags & FLAG_DYNAMIC_PAYLOAD != 0 {
            &Signature::Dynamic
        } else {
            returns
        };
        Value::from_bytes(&reply.body, sig)
    }

    fn authenticate(&self, config: &ClientConfig) -> Result<(), QiError> {
        let t = |b: bool| Value::dynamic(Value::Bool(b));
        let mut caps = vec![
            (Value::str("ClientServerSocket"), t(true)),
            (Value::str("MessageFlags"), t(true)),
            (Value::str("MetaObjectCache"), t(false)),
            (Value::str("RemoteCancelableCalls"), t(true)),
        ];
        if let Some(u) = &config.user {
            caps.push((
                Value::str("auth_user"),
                Value::dynamic(Value::str(u.clone())),
            ));
        }
        if let Some(tok) = &config.token {
            caps.push((
                Value::str("auth_token"),
                Value::dynamic(Value::str(tok.clone())),
            ));
        }
        let sig = Signature::Map(Box::new(Signature::String), Box::new(Signature::Dynamic));
        let timeout = secs(config.call_timeout_s);
        for _round in 0..4 {
            let body = Value::Map(caps.clone()).to_bytes(&sig)?;
            let reply = self
                .call_value(
                    "authenticate",
                    (SERVICE_SERVER, OBJECT_NONE, ACTION_AUTHENTICATE),
                    body,
                    &sig,
                    timeout,
                )
                .map_err(|e| match e {
                    QiError::Remote { message, .. } => QiError::AuthFailed {
                        url: self.url.clone(),
                        reason: message,
                    },
                    e => e,
                })?;
            let Value::Map(pairs) = reply.unwrap_dynamic() else {
                return Err(QiError::AuthFailed {
                    url: self.url.clone(),
                    reason: "the handshake reply is not a capability map".into(),
                });
            };
            let mut state = None;
            let mut reason = String::new();
            let mut server = Vec::new();
            for (k, v) in pairs {
                let Some(k) = k.as_str() else { continue };
                match k {
                    AUTH_STATE_KEY => state = v.as_i64(),
                    AUTH_ERROR_KEY => reason = v.as_str().unwrap_or_default().to_string(),
                    _ => server.push((k.to_string(), v.unwrap_dynamic().clone())),
                }
            }
            *lock(&self.capabilities) = server;
            match state {
                Some(AUTH_STATE_DONE) => return Ok(()),
                Some(AUTH_STATE_CONTINUE) => continue,
                Some(AUTH_STATE_ERROR) => {
                    return Err(QiError::AuthFailed {
                        url: self.url.clone(),
                        reason: if reason.is_empty() {
                            "credentials refused (set ClientConfig::user / token)".into()
                        } else {
                            reason
                        },
                    })
                }
                other => {
                    return Err(QiError::AuthFailed {
                        url: self.url.clone(),
                        reason: format!("unexpected {AUTH_STATE_KEY} {other:?}"),
                    })
                }
            }
        }
        Err(QiError::AuthFailed {
            url: self.url.clone(),
            reason: "the peer kept asking for more credentials".into(),
        })
    }

    /// Fetches the meta-object of `(service, object)` (action 2).
    pub fn meta_object(
        &self,
        service: u32,
        object: u32,
        timeout: Duration,
    ) -> Result<MetaObject, QiError> {
        let v = self.call_value(
            &format!("metaObject of service {service}"),
            (service, object, ACTION_META_OBJECT),
            object.to_le_bytes().to_vec(),
            &meta_object_signature(),
            timeout,
        )?;
        MetaObject::from_value(&v)
    }
}

impl Drop for Connection {
    fn drop(&mut self) {
        transport::shutdown(&self.socket);
    }
}

fn error_text(body: &[u8]) -> String {
    match Value::from_bytes(body, &Signature::Dynamic) {
        Ok(v) => match v.unwrap_dynamic() {
            Value::String(s) => s.clone(),
            other => format!("{other:?}"),
        },
        Err(_) => String::from_utf8_lossy(body).into_owned(),
    }
}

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

struct SessionInner {
    url: String,
    config: ClientConfig,
    conn: Mutex<Option<Arc<Connection>>>,
    generation: AtomicU64,
    directory: Mutex<Option<(u64, MetaObject)>>,
}

impl SessionInner {
    /// The live connection, reconnecting once when allowed.
    fn connection(&self) -> Result<(Arc<Connection>, u64), QiError> {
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

    fn reconnect(&self) -> Result<(), QiError> {
        let mut g = lock(&self.conn);
        if let Some(old) = g.take() {
            old.close();
        }
        let c = Connection::open(&self.url, &self.config)?;
        *g = Some(c);
        self.generation.fetch_add(1, Ordering::SeqCst);
        Ok(())
    }

    fn timeout(&self) -> Duration {
        secs(self.config.call_timeout_s)
    }

    fn directory_meta(&self, conn: &Connection, gen: u64) -> Result<MetaObject, QiError> {
        if let Some((g, m)) = lock(&self.directory).as_ref() {
            if *g == gen {
                return Ok(m.clone());
            }
        }
        let m = conn.meta_object(SERVICE_DIRECTORY, OBJECT_MAIN, self.timeout())?;
        *lock(&self.directory) = Some((gen, m.clone()));
        Ok(m)
    }

    fn directory_call(&self, method: &str, args: &[Value]) -> Result<Value, QiError> {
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

    fn service_info(&self, name: &str) -> Result<ServiceInfo, QiError> {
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
    inner: Arc<SessionInner>,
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

#[derive(Clone)]
struct ProxyState {
    generation: u64,
    conn: Arc<Connection>,
    service_id: u32,
    meta: Arc<MetaObject>,
}

/// A remote service: call its methods by name.
pub struct ServiceProxy {
    session: Arc<SessionInner>,
    name: String,
    state: Mutex<Option<ProxyState>>,
}

impl std::fmt::Debug for ServiceProxy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ServiceProxy")
            .field("name", &self.name)
            .finish()
    }
}

impl ServiceProxy {
    /// The service name.
    pub fn name(&self) -> &str {
        &self.name
    }

    fn state(&self) -> Result<ProxyState, QiError> {
        let (conn, gen) = self.session.connection()?;
        let mut g = lock(&self.state);
        if let Some(s) = g.as_ref() {
            if s.generation == gen {
                return Ok(s.clone());
            }
        }
        let info = self.session.service_info(&self.name)?;
        let meta = conn.meta_object(info.service_id, OBJECT_MAIN, self.session.timeout())?;
        let s = ProxyState {
            generation: gen,
            conn,
            service_id: info.service_id,
            meta: Arc::new(meta),
        };
        *g = Some(s.clone());
        Ok(s)
    }

    /// The service's meta-object (fetched again after a reconnection).
    pub fn meta(&self) -> Result<Arc<MetaObject>, QiError> {
        Ok(self.state()?.meta)
    }

    /// The overload of `method` that `args` select (see [`MetaObject::resolve`]).
    pub fn resolve(&self, method: &str, args: &[Value]) -> Result<MetaMethod, QiError> {
        let s = self.state()?;
        s.meta.resolve(&self.name, method, args).cloned()
    }

    /// Calls `method` with the session's default timeout.
    pub fn call(&self, method: &str, args: &[Value]) -> Result<Value, QiError> {
        self.call_with_timeout(method, args, self.session.timeout())
    }

    /// Calls `method`: picks the overload by argument count and signature,
    /// checks and serializes the arguments before anything is sent, waits at
    /// most `timeout` for the reply and decodes it by the return signature.
    pub fn call_with_timeout(
        &self,
        method: &str,
        args: &[Value],
        timeout: Duration,
    ) -> Result<Value, QiError> {
        let s = self.state()?;
        let m = s.meta.resolve(&self.name, method, args)?;
        let body = encode_args(m, args)?;
        let target = format!("{}.{}", self.name, method);
        s.conn.call_value(
            &target,
            (s.service_id, OBJECT_MAIN, m.uid),
            body,
            &m.returns,
            timeout,
        )
    }

    /// Calls `method` with JSON arguments (a JSON array), converting them to
    /// the parameter signature of the overload with that many parameters;
    /// the reply comes back as JSON.
    pub fn call_json(
        &self,
        method: &str,
        args: &serde_json::Value,
        timeout: Duration,
    ) -> Result<serde_json::Value, QiError> {
        let s = self.state()?;
        let list = match args {
            serde_json::Value::Array(a) => a.clone(),
            serde_json::Value::Null => Vec::new(),
            other => vec![other.clone()],
        };
        let cands: Vec<&MetaMethod> = s.meta.methods_named(method).collect();
        if cands.is_empty() {
            return Err(QiError::NoSuchMethod {
                service: self.name.clone(),
                method: method.to_string(),
                available: s.meta.method_names().join(", "),
            });
        }
        let mut first_err = None;
        for m in cands
            .iter()
            .filter(|m| m.arity() == Some(list.len()) || m.arity().is_none())
        {
            let converted: Result<Vec<Value>, QiError> = match &m.params {
                Signature::Tuple { elements, .. } => list
                    .iter()
                    .zip(elements)
                    .enumerate()
                    .map(|(i, (j, sig))| super::json::json_to_value_at(j, sig, &format!("$[{i}]")))
                    .collect(),
                _ => list
                    .iter()
                    .map(|j| super::json::json_to_value(j, &Signature::Dynamic))
                    .collect(),
            };
            match converted {
                Ok(args) => {
                    let body = encode_args(m, &args)?;
                    let target = format!("{}.{}", self.name, method);
                    let v = s.conn.call_value(
                        &target,
                        (s.service_id, OBJECT_MAIN, m.uid),
                        body,
                        &m.returns,
                        timeout,
                    )?;
                    return Ok(super::json::value_to_json(&v));
                }
                Err(e) => {
                    if first_err.is_none() {
                        first_err = Some(e.to_string());
                    }
                }
            }
        }
        Err(QiError::SignatureMismatch {
            service: self.name.clone(),
            method: method.to_string(),
            given: format!("JSON {args}"),
            candidates: cands
                .iter()
                .map(|m| m.parameters_signature.as_str())
                .collect::<Vec<_>>()
                .join(" or "),
            detail: first_err.unwrap_or_else(|| {
                format!(
                    "{} arguments given, no overload takes that many",
                    list.len()
                )
            }),
        })
    }
}
