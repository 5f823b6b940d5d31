//! nbv-qi: a client of the qi messaging protocol that NAOqi speaks.
//!
//! NAOqi (the middleware of SoftBank's NAO and Pepper robots) is reached
//! over TCP, port 9559, with libqi's binary protocol; this crate implements
//! the client side from libqi's wire format, cross-checked against libqi
//! 3.1.5 itself (the PyPI package `qi`) by the integration tests in
//! `tests/qi_*.rs`. It knows nothing of any robot application: the NBV
//! planner's NAO body (`nbv_nao::qi::NaoqiExecutor`) is one user of it.
//!
//! - [`message`]: the 28-byte header and message framing;
//! - [`signature`]: type signatures (`"(sI[f])"`, `"{sm}"`, ...);
//! - [`value`]: values and their (de)serialization driven by a signature,
//!   with every length validated before allocation;
//! - [`meta`]: meta-objects and overload resolution;
//! - [`client`]: [`Session`] (connection, authentication handshake,
//!   ServiceDirectory, reconnection) and [`ServiceProxy`] (calls by name with
//!   the signature checked before sending, per-call timeouts, typed errors);
//! - [`json`]: JSON <-> value conversion by signature (for the `qicli`
//!   example);
//! - [`transport`]: `tcp://` and `tcps://` endpoints.
//!
//! ```no_run
//! use nbv_qi::{ClientConfig, Session, Value};
//! # fn main() -> Result<(), nbv_qi::QiError> {
//! let session = Session::connect("tcp://127.0.0.1:9559", ClientConfig::default())?;
//! let motion = session.service("ALMotion")?;
//! motion.call("wakeUp", &[])?;
//! let pos = motion.call("getRobotPosition", &[Value::Bool(false)])?;
//! println!("odometry {:?}", pos);
//! # Ok(()) }
//! ```
//!
//! Blocking std::net sockets with one reader thread per connection; no
//! async runtime. TLS (NAOqi 2.9, `tcps://HOST:9503`) is behind the cargo
//! feature `tls` (rustls with the *ring* provider); the certificate check is
//! [`ClientConfig::tls`] ([`TlsVerification`]: Mozilla's roots by default, a
//! trusted PEM file, or any certificate), the credentials
//! [`ClientConfig::user`] / [`ClientConfig::token`] go into the capability
//! map of the authentication handshake as `auth_user` / `auth_token`.
//! Without the feature a `tcps://` URL is [`QiError::Tls`].
//!
//! ```no_run
//! # #[cfg(feature = "tls")]
//! # fn main() -> Result<(), nbv_qi::QiError> {
//! use nbv_qi::{ClientConfig, Session, TlsVerification};
//! let config = ClientConfig {
//!     user: Some("nao".into()),
//!     token: Some("the robot's password".into()),
//!     tls: TlsVerification::TrustPem("nao-cert.pem".into()),
//!     ..ClientConfig::default()
//! };
//! let session = Session::connect("tcps://192.168.1.12:9503", config)?;
//! # let _ = session; Ok(()) }
//! # #[cfg(not(feature = "tls"))]
//! # fn main() {}
//! ```

#![cfg_attr(test, allow(clippy::unwrap_used))]

pub mod client;
pub mod error;
pub mod json;
pub mod message;
pub mod meta;
pub mod signature;
#[cfg(feature = "tls")]
mod tls;
pub mod transport;
pub mod value;

pub use client::{ClientConfig, Connection, ServiceInfo, ServiceProxy, Session};
pub use error::QiError;
pub use json::{json_to_value, value_to_json};
pub use message::{Header, Message, MessageType};
pub use meta::{MetaMethod, MetaObject};
pub use signature::Signature;
pub use transport::{Endpoint, TlsVerification};
pub use value::{ObjectRef, Reader, Value};
