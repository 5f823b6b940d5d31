//! The error type of the qi client.

/// Everything that can go wrong talking qi: malformed bytes, type mismatches,
/// remote errors, timeouts and lost connections.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum QiError {
    /// A [`crate::ClientConfig`] value out of range.
    #[error("invalid qi client configuration: {field} = {value}: {reason}")]
    InvalidConfig {
        /// The field (`call_timeout_s`, ...).
        field: &'static str,
        /// Its value, as text.
        value: String,
        /// What it must be.
        reason: &'static str,
    },
    /// A socket operation failed.
    #[error("qi I/O error while {context}: {source}")]
    Io {
        /// What the client was doing.
        context: String,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The URL is not `tcp://HOST:PORT` (or `tcps://HOST:PORT` with the `tls` feature).
    #[error("invalid qi URL {url:?}: {reason}")]
    InvalidUrl {
        /// The URL given.
        url: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A message header does not start with the magic 0x42dead42.
    #[error("bad qi message magic 0x{found:08x} (expected 0x42dead42): not a qi peer, or the stream lost sync")]
    BadMagic {
        /// The four bytes found, read big-endian.
        found: u32,
    },
    /// A message announces a body larger than the configured limit.
    #[error("qi message body of {size} bytes exceeds the limit of {limit} bytes")]
    MessageTooLarge {
        /// Announced body size, bytes.
        size: u64,
        /// The limit (`ClientConfig::max_message_size`), bytes.
        limit: u64,
    },
    /// A message type byte outside 1..=8.
    #[error("unknown qi message type {kind}")]
    UnknownMessageType {
        /// The byte found.
        kind: u8,
    },
    /// A type signature that does not parse.
    #[error("invalid qi signature {signature:?} at byte {position}: {reason}")]
    InvalidSignature {
        /// The signature text (truncated to 256 characters).
        signature: String,
        /// Byte offset of the problem.
        position: usize,
        /// What is wrong.
        reason: String,
    },
    /// The bytes end before the value described by the signature does.
    #[error("qi payload truncated while reading {what}: need {needed} bytes, {remaining} left")]
    Truncated {
        /// What was being read.
        what: &'static str,
        /// Bytes needed.
        needed: u64,
        /// Bytes left in the payload.
        remaining: u64,
    },
    /// A length or count field larger than the bytes that follow can hold.
    #[error("qi {what} announces {count} elements of at least {min_size} bytes, only {remaining} bytes left")]
    LengthOverflow {
        /// What the count belongs to (string, list, map ...).
        what: &'static str,
        /// The count read.
        count: u64,
        /// Smallest wire size of one element, bytes.
        min_size: u64,
        /// Bytes left in the payload.
        remaining: u64,
    },
    /// Bytes left over after the value described by the signature.
    #[error("qi payload has {count} trailing bytes after a value of signature {signature}")]
    TrailingBytes {
        /// Bytes left over.
        count: usize,
        /// The signature that was decoded.
        signature: String,
    },
    /// Well-sized but invalid data (a bool that is not 0/1, bad UTF-8, ...).
    #[error("invalid qi data: {reason}")]
    InvalidData {
        /// What is wrong.
        reason: String,
    },
    /// Values nested deeper than the decoder allows.
    #[error("qi value nested deeper than {limit} levels")]
    TooDeep {
        /// The nesting limit.
        limit: usize,
    },
    /// A value does not have the type its signature requires.
    #[error("qi value at {path} does not match signature {expected}: found {found}")]
    TypeMismatch {
        /// The signature expected.
        expected: String,
        /// What the value is.
        found: String,
        /// Where inside the value (`$`, `$[2]`, `$.0` ...).
        path: String,
    },
    /// The ServiceDirectory does not know the service.
    #[error("qi service {name:?} is not registered (see `qicli services`)")]
    NoSuchService {
        /// The service asked for.
        name: String,
    },
    /// The service has no method of that name.
    #[error("qi service {service:?} has no method {method:?}; methods: {available}")]
    NoSuchMethod {
        /// The service.
        service: String,
        /// The method asked for.
        method: String,
        /// The service's method names, comma separated.
        available: String,
    },
    /// No overload of the method accepts the arguments given.
    #[error(
        "qi method {service}.{method} does not accept arguments {given}; it takes {candidates}"
    )]
    SignatureMismatch {
        /// The service.
        service: String,
        /// The method.
        method: String,
        /// Signature inferred from the arguments given.
        given: String,
        /// The parameter signatures of its overloads, ` or ` separated.
        candidates: String,
        /// Why the closest overload refused them.
        detail: String,
    },
    /// The remote side answered with an error message.
    #[error("qi call {target} failed remotely: {message}")]
    Remote {
        /// `Service.method` (or the numeric address).
        target: String,
        /// The error text sent by the peer.
        message: String,
    },
    /// No reply within the call's timeout.
    #[error("qi call {target} timed out after {timeout_ms} ms")]
    Timeout {
        /// `Service.method` (or the numeric address).
        target: String,
        /// The timeout, milliseconds.
        timeout_ms: u64,
    },
    /// The call was cancelled by the peer.
    #[error("qi call {target} was cancelled by the peer")]
    Canceled {
        /// `Service.method` (or the numeric address).
        target: String,
    },
    /// The connection was lost (before or while waiting for a reply).
    #[error("qi connection to {url} lost: {reason}; call `reconnect()` to continue")]
    Disconnected {
        /// The peer.
        url: String,
        /// What happened.
        reason: String,
    },
    /// The authentication handshake failed.
    #[error("qi authentication with {url} failed: {reason}")]
    AuthFailed {
        /// The peer.
        url: String,
        /// The peer's reason, or what was unexpected in its reply.
        reason: String,
    },
    /// A reply of an unexpected shape (wrong message type, missing field).
    #[error("unexpected qi reply: {reason}")]
    Protocol {
        /// What was unexpected.
        reason: String,
    },
    /// JSON that cannot be converted to the signature (or a value that has no JSON form).
    #[error("JSON value at {path} cannot be converted to qi signature {signature}: {reason}")]
    Json {
        /// The signature expected.
        signature: String,
        /// Where inside the JSON.
        path: String,
        /// Why.
        reason: String,
    },
    /// TLS set-up or handshake failure (feature `tls`).
    #[error("qi TLS error with {url}: {reason}")]
    Tls {
        /// The peer.
        url: String,
        /// What failed.
        reason: String,
    },
}

impl QiError {
    /// Whether the error means the connection is gone (a `reconnect` may help).
    pub fn is_disconnect(&self) -> bool {
        matches!(self, QiError::Disconnected { .. } | QiError::Io { .. })
    }
}
