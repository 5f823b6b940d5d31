//! Byte streams under a qi connection: plain TCP, or TLS (feature `tls`).

use super::error::QiError;
use std::io::{Read, Write};
use std::net::{Shutdown, TcpStream, ToSocketAddrs};
use std::path::PathBuf;
use std::time::Duration;

/// How the certificate of a `tcps://` server is checked (feature `tls`).
///
/// NAOqi 2.9 robots serve a self-signed certificate, which the default
/// refuses: save the robot's certificate once (`openssl s_client -connect
/// NAO:9503 -showcerts`, the first `BEGIN CERTIFICATE` block) and trust it
/// with [`TlsVerification::TrustPem`], or give up authenticating the robot
/// with [`TlsVerification::AcceptAny`].
#[derive(Debug, Clone, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TlsVerification {
    /// The certificate chain must lead to one of Mozilla's root CAs
    /// (webpki-roots) and name the host (default).
    #[default]
    WebPkiRoots,
    /// Trust the certificates of this PEM file: a server certificate equal
    /// to one of them is accepted as it is (a pinned self-signed robot
    /// certificate: no name, expiry or CA checks), any other must chain to
    /// one of them as a CA and name the host (or
    /// [`ClientConfig::tls_server_name`](super::ClientConfig::tls_server_name)).
    TrustPem(PathBuf),
    /// Accept any certificate. The link is still encrypted and the server
    /// must hold the key of the certificate it shows, but anyone on the
    /// network path can pose as the robot: use on a trusted network only.
    AcceptAny,
}

/// TLS settings of one connection.
#[derive(Debug, Clone, Copy)]
pub(crate) struct TlsOptions<'a> {
    pub verification: &'a TlsVerification,
    pub server_name: Option<&'a str>,
}

/// A parsed `tcp://HOST:PORT` or `tcps://HOST:PORT`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Endpoint {
    /// Whether TLS is used (`tcps://`).
    pub tls: bool,
    /// Host name or address.
    pub host: String,
    /// TCP port.
    pub port: u16,
}

impl Endpoint {
    /// Parses a qi URL. A missing scheme means `tcp://`; a missing port means
    /// 9559 (9503 for `tcps://`), NAOqi's defaults.
    pub fn parse(url: &str) -> Result<Self, QiError> {
        let bad = |reason: &str| QiError::InvalidUrl {
            url: url.to_string(),
            reason: reason.to_string(),
        };
        let (tls, rest) = if let Some(r) = url.strip_prefix("tcp://") {
            (false, r)
        } else if let Some(r) = url.strip_prefix("tcps://") {
            (true, r)
        } else if url.contains("://") {
            return Err(bad("only tcp:// and tcps:// are supported"));
        } else {
            (false, url)
        };
        let rest = rest.trim_end_matches('/');
        let (host, port) = match rest.rsplit_once(':') {
            Some((h, p)) if !h.ends_with(']') || h.starts_with('[') => {
                let port = p
                    .parse::<u16>()
                    .map_err(|_| bad("the port is not a number in 0..=65535"))?;
                (h.trim_start_matches('[').trim_end_matches(']'), port)
            }
            _ => (rest, if tls { 9503 } else { 9559 }),
        };
        if host.is_empty() {
            return Err(bad("no host"));
        }
        Ok(Endpoint {
            tls,
            host: host.to_string(),
            port,
        })
    }
}

impl std::fmt::Display for Endpoint {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}://{}:{}",
            if self.tls { "tcps" } else { "tcp" },
            self.host,
            self.port
        )
    }
}

/// The two halves of an open stream and a way to shut it down.
pub(crate) struct Streams {
    pub reader: Box<dyn Read + Send>,
    pub writer: Box<dyn Write + Send>,
    pub socket: TcpStream,
}

pub(crate) fn open(
    ep: &Endpoint,
    connect_timeout: Duration,
    tls: TlsOptions<'_>,
) -> Result<Streams, QiError> {
    let url = ep.to_string();
    let addrs: Vec<_> = (ep.host.as_str(), ep.port)
        .to_socket_addrs()
        .map_err(|source| QiError::Io {
            context: format!("resolving {url}"),
            source,
        })?
        .collect();
    let mut last = None;
    let mut stream = None;
    for a in addrs {
        match TcpStream::connect_timeout(&a, connect_timeout) {
            Ok(s) => {
                stream = Some(s);
                break;
            }
            Err(e) => last = Some(e),
        }
    }
    let socket = stream.ok_or_else(|| QiError::Io {
        context: format!("connecting to {url}"),
        source: last.unwrap_or_else(|| std::io::Error::other("no address")),
    })?;
    let io = |source| QiError::Io {
        context: format!("setting up the socket to {url}"),
        source,
    };
    socket.set_nodelay(true).map_err(io)?;
    if ep.tls {
        return tls_open(ep, socket, tls, connect_timeout);
    }
    let r = socket.try_clone().map_err(io)?;
    let w = socket.try_clone().map_err(io)?;
    Ok(Streams {
        reader: Box::new(r),
        writer: Box::new(w),
        socket,
    })
}

pub(crate) fn shutdown(socket: &TcpStream) {
    let _ = socket.shutdown(Shutdown::Both);
}

#[cfg(feature = "tls")]
fn tls_open(
    ep: &Endpoint,
    socket: TcpStream,
    tls: TlsOptions<'_>,
    timeout: Duration,
) -> Result<Streams, QiError> {
    super::tls::open(ep, socket, tls.verification, tls.server_name, timeout)
}

#[cfg(not(feature = "tls"))]
fn tls_open(
    ep: &Endpoint,
    _socket: TcpStream,
    tls: TlsOptions<'_>,
    _timeout: Duration,
) -> Result<Streams, QiError> {
    // the settings only matter to the TLS build
    let _ = (tls.verification, tls.server_name);
    Err(QiError::Tls {
        url: ep.to_string(),
        reason: "this build has no TLS support; rebuild with the cargo feature `tls` of nbv-qi \
                 (nbv-nao and the facade forward it: `cargo run -p nbv-qi --features tls --example qicli`)"
            .into(),
    })
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn parses_urls() {
        let e = Endpoint::parse("tcp://127.0.0.1:9559").unwrap();
        assert_eq!((e.tls, e.host.as_str(), e.port), (false, "127.0.0.1", 9559));
        assert_eq!(Endpoint::parse("nao.local").unwrap().port, 9559);
        assert_eq!(Endpoint::parse("tcps://nao.local").unwrap().port, 9503);
        assert!(Endpoint::parse("udp://x:1").is_err());
        assert!(Endpoint::parse("tcp://x:99999").is_err());
        assert!(Endpoint::parse("tcp://:1").is_err());
    }

    #[cfg(not(feature = "tls"))]
    #[test]
    fn tcps_without_the_feature_is_a_tls_error() {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let ep = Endpoint::parse(&format!(
            "tcps://127.0.0.1:{}",
            l.local_addr().unwrap().port()
        ))
        .unwrap();
        let v = TlsVerification::AcceptAny;
        let tls = TlsOptions {
            verification: &v,
            server_name: None,
        };
        match open(&ep, Duration::from_secs(2), tls) {
            Err(QiError::Tls { reason, .. }) => {
                assert!(reason.contains("feature `tls`"), "{reason}")
            }
            Err(e) => panic!("expected QiError::Tls, got {e:?}"),
            Ok(_) => panic!("expected QiError::Tls, got a connection"),
        }
    }
}
