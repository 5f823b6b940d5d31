//! The authentication handshake (action 8 on the server object): the
//! client's capabilities and credentials, the peer's answer, continued
//! while the peer asks for more.

use super::{
    lock, secs, ClientConfig, Connection, AUTH_ERROR_KEY, AUTH_STATE_CONTINUE, AUTH_STATE_DONE,
    AUTH_STATE_ERROR, AUTH_STATE_KEY,
};
use crate::error::QiError;
use crate::message::{ACTION_AUTHENTICATE, OBJECT_NONE, SERVICE_SERVER};
use crate::signature::Signature;
use crate::value::Value;

impl Connection {
    pub(super) fn authenticate(&self, config: &ClientConfig) -> Result<(), QiError> {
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
}
