//! The client's settings: timeouts, reconnection, credentials, TLS.

use crate::error::QiError;
use crate::message::DEFAULT_MAX_BODY;
use crate::transport::TlsVerification;

/// How the client connects and how long it waits.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ClientConfig {
    /// Default timeout of one call, seconds (default 10). `angleInterpolation`
    /// and `moveTo` block until the motion ends: pass a longer timeout to
    /// [`ServiceProxy::call_with_timeout`](super::ServiceProxy::call_with_timeout) for long motions.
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
    /// NaN are refused rather than read as 1 ms. [`Session::connect`](super::Session::connect) calls it.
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
