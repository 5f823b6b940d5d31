//! A remote service called by name: its meta-object fetched once per
//! connection, the overload resolved from the arguments, the reply decoded.

use super::session::SessionInner;
use super::{lock, Connection};
use crate::error::QiError;
use crate::message::OBJECT_MAIN;
use crate::meta::{encode_args, MetaMethod, MetaObject};
use crate::signature::Signature;
use crate::value::Value;
use std::sync::{Arc, Mutex};
use std::time::Duration;

#[derive(Clone)]
pub(super) struct ProxyState {
    generation: u64,
    conn: Arc<Connection>,
    service_id: u32,
    meta: Arc<MetaObject>,
}

/// A remote service: call its methods by name.
pub struct ServiceProxy {
    pub(super) session: Arc<SessionInner>,
    pub(super) name: String,
    pub(super) state: Mutex<Option<ProxyState>>,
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

    pub(super) fn state(&self) -> Result<ProxyState, QiError> {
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
                    .map(|(i, (j, sig))| crate::json::json_to_value_at(j, sig, &format!("$[{i}]")))
                    .collect(),
                _ => list
                    .iter()
                    .map(|j| crate::json::json_to_value(j, &Signature::Dynamic))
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
                    return Ok(crate::json::value_to_json(&v));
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
