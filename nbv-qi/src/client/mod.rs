//! The blocking qi client: a connection with a reader thread and one channel
//! per pending call, the authentication handshake, ServiceDirectory look-ups
//! and service proxies that call methods by name.

//!
//! One file per part: `config` (what the client is told), `connection`
//! (one socket, its reader thread and calls), `auth` (the handshake on a
//! new connection), `session` (the ServiceDirectory and reconnection) and
//! `proxy` (a service's methods by name).

mod auth;
mod config;
mod connection;
mod proxy;
mod session;

pub use config::ClientConfig;
pub use connection::Connection;
pub use proxy::ServiceProxy;
pub use session::{ServiceInfo, Session};

use std::sync::{Mutex, MutexGuard};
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

/// A duration of `s` seconds, at least 1 ms (non-finite or non-positive: 1 ms).
pub(crate) fn secs(s: f64) -> Duration {
    if s.is_finite() && s > 0.0 {
        Duration::from_secs_f64(s.min(1.0e6))
    } else {
        Duration::from_millis(1)
    }
}

/// Locks `m`, recovering the data of a poisoned lock.
pub(crate) fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}
