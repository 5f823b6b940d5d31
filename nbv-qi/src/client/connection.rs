//! One open, authenticated socket to a qi peer: the reader thread that
//! routes replies to the pending calls' channels, and the calls themselves.

use super::{lock, secs, ClientConfig};
use crate::error::QiError;
use crate::message::{Message, MessageType, ACTION_META_OBJECT, FLAG_DYNAMIC_PAYLOAD};
use crate::meta::{meta_object_signature, MetaObject};
use crate::signature::Signature;
use crate::transport::{self, Endpoint, TlsOptions};
use crate::value::Value;
use std::collections::HashMap;
use std::io::Write;
use std::net::TcpStream;
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
use std::sync::mpsc;
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

pub(super) type Pending = Arc<Mutex<HashMap<u32, mpsc::Sender<Message>>>>;

/// One open, authenticated socket to a qi peer.
pub struct Connection {
    pub(super) url: String,
    pub(super) writer: Mutex<Box<dyn Write + Send>>,
    pub(super) socket: TcpStream,
    pub(super) pending: Pending,
    pub(super) alive: Arc<AtomicBool>,
    pub(super) close_reason: Arc<Mutex<String>>,
    pub(super) next_id: AtomicU32,
    pub(super) reader: Mutex<Option<JoinHandle<()>>>,
    pub(super) capabilities: Mutex<Vec<(String, Value)>>,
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

    pub(super) fn disconnected(&self) -> QiError {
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
