//! qi message framing: a 28-byte header followed by the body.
//!
//! | offset | size | field |
//! |---|---|---|
//! | 0 | 4 | magic 0x42dead42 (big-endian) |
//! | 4 | 4 | message id (u32 LE) |
//! | 8 | 4 | body size (u32 LE) |
//! | 12 | 2 | version (u16 LE, 0) |
//! | 14 | 1 | type ([`MessageType`]) |
//! | 15 | 1 | flags ([`FLAG_DYNAMIC_PAYLOAD`], [`FLAG_RETURN_TYPE`]) |
//! | 16 | 4 | service id |
//! | 20 | 4 | object id |
//! | 24 | 4 | action id |

use super::error::QiError;
use std::io::Read;

/// The magic that starts every header, big-endian on the wire.
pub const MAGIC: u32 = 0x42de_ad42;
/// Header length, bytes.
pub const HEADER_SIZE: usize = 28;
/// Protocol version sent (libqi 2.x and 3.x send 0).
pub const VERSION: u16 = 0;
/// Flag: the body is a dynamic value (signature + value) rather than the
/// method's declared type.
pub const FLAG_DYNAMIC_PAYLOAD: u8 = 0x01;
/// Flag: a call carries the expected return signature after its arguments.
pub const FLAG_RETURN_TYPE: u8 = 0x02;
/// Default largest body accepted, bytes (64 MiB).
pub const DEFAULT_MAX_BODY: u32 = 64 << 20;

/// Service id of the server itself (the authentication call).
pub const SERVICE_SERVER: u32 = 0;
/// Service id of the ServiceDirectory.
pub const SERVICE_DIRECTORY: u32 = 1;
/// Object id "none" (server-level calls).
pub const OBJECT_NONE: u32 = 0;
/// Object id of a service's main object.
pub const OBJECT_MAIN: u32 = 1;
/// Server action: authenticate with a capability map.
pub const ACTION_AUTHENTICATE: u32 = 8;
/// Object action: fetch the meta-object.
pub const ACTION_META_OBJECT: u32 = 2;
/// ServiceDirectory action: `service(name)`.
pub const ACTION_SD_SERVICE: u32 = 100;
/// ServiceDirectory action: `services()`.
pub const ACTION_SD_SERVICES: u32 = 101;

/// The message type byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum MessageType {
    /// A method call expecting a reply.
    Call = 1,
    /// The successful answer to a call.
    Reply = 2,
    /// The failed answer to a call (body: a dynamic string).
    Error = 3,
    /// A call without reply.
    Post = 4,
    /// A signal emission.
    Event = 5,
    /// Capability exchange.
    Capability = 6,
    /// Cancel a pending call (body: the call's message id, u32).
    Cancel = 7,
    /// The answer to a cancelled call.
    Canceled = 8,
}

impl MessageType {
    /// From the wire byte.
    pub fn from_u8(b: u8) -> Result<Self, QiError> {
        Ok(match b {
            1 => Self::Call,
            2 => Self::Reply,
            3 => Self::Error,
            4 => Self::Post,
            5 => Self::Event,
            6 => Self::Capability,
            7 => Self::Cancel,
            8 => Self::Canceled,
            kind => return Err(QiError::UnknownMessageType { kind }),
        })
    }
}

/// A decoded header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    /// Message id: a reply carries the id of its call.
    pub id: u32,
    /// Body size, bytes.
    pub size: u32,
    /// Protocol version.
    pub version: u16,
    /// Message type.
    pub kind: MessageType,
    /// Flags.
    pub flags: u8,
    /// Service id.
    pub service: u32,
    /// Object id.
    pub object: u32,
    /// Action id (method, signal or property uid).
    pub action: u32,
}

impl Header {
    /// Decodes a header and checks the magic, the type and `size <= max_body`.
    pub fn decode(b: &[u8; HEADER_SIZE], max_body: u32) -> Result<Self, QiError> {
        let u32le = |o: usize| u32::from_le_bytes([b[o], b[o + 1], b[o + 2], b[o + 3]]);
        let magic = u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
        if magic != MAGIC {
            return Err(QiError::BadMagic { found: magic });
        }
        let size = u32le(8);
        if size > max_body {
            return Err(QiError::MessageTooLarge {
                size: u64::from(size),
                limit: u64::from(max_body),
            });
        }
        Ok(Header {
            id: u32le(4),
            size,
            version: u16::from_le_bytes([b[12], b[13]]),
            kind: MessageType::from_u8(b[14])?,
            flags: b[15],
            service: u32le(16),
            object: u32le(20),
            action: u32le(24),
        })
    }

    /// Encodes the header.
    pub fn encode(&self) -> [u8; HEADER_SIZE] {
        let mut b = [0u8; HEADER_SIZE];
        b[0..4].copy_from_slice(&MAGIC.to_be_bytes());
        b[4..8].copy_from_slice(&self.id.to_le_bytes());
        b[8..12].copy_from_slice(&self.size.to_le_bytes());
        b[12..14].copy_from_slice(&self.version.to_le_bytes());
        b[14] = self.kind as u8;
        b[15] = self.flags;
        b[16..20].copy_from_slice(&self.service.to_le_bytes());
        b[20..24].copy_from_slice(&self.object.to_le_bytes());
        b[24..28].copy_from_slice(&self.action.to_le_bytes());
        b
    }
}

/// A whole message.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Message {
    /// The header (its `size` equals `body.len()` once encoded).
    pub header: Header,
    /// The body.
    pub body: Vec<u8>,
}

impl Message {
    /// A message with the given addressing and body.
    pub fn new(
        id: u32,
        kind: MessageType,
        flags: u8,
        (service, object, action): (u32, u32, u32),
        body: Vec<u8>,
    ) -> Result<Self, QiError> {
        let size = u32::try_from(body.len()).map_err(|_| QiError::MessageTooLarge {
            size: body.len() as u64,
            limit: u64::from(u32::MAX),
        })?;
        Ok(Message {
            header: Header {
                id,
                size,
                version: VERSION,
                kind,
                flags,
                service,
                object,
                action,
            },
            body,
        })
    }

    /// Header and body in one buffer.
    pub fn to_bytes(&self) -> Vec<u8> {
        let mut h = self.header;
        h.size = self.body.len() as u32;
        let mut out = Vec::with_capacity(HEADER_SIZE + self.body.len());
        out.extend_from_slice(&h.encode());
        out.extend_from_slice(&self.body);
        out
    }

    /// Decodes one message from the front of `bytes`; returns it and the
    /// bytes consumed, or `Ok(None)` when more bytes are needed.
    pub fn decode(bytes: &[u8], max_body: u32) -> Result<Option<(Self, usize)>, QiError> {
        let Some(hb) = bytes.first_chunk::<HEADER_SIZE>() else {
            return Ok(None);
        };
        let header = Header::decode(hb, max_body)?;
        let end = HEADER_SIZE + header.size as usize;
        if bytes.len() < end {
            return Ok(None);
        }
        Ok(Some((
            Message {
                header,
                body: bytes[HEADER_SIZE..end].to_vec(),
            },
            end,
        )))
    }

    /// Reads one message from a blocking stream.
    pub fn read_from(r: &mut impl std::io::Read, max_body: u32) -> Result<Self, QiError> {
        let mut hb = [0u8; HEADER_SIZE];
        r.read_exact(&mut hb).map_err(|source| QiError::Io {
            context: "reading a message header".into(),
            source,
        })?;
        let header = Header::decode(&hb, max_body)?;
        // grow with the bytes that actually arrive rather than trusting the
        // announced size up front
        let mut body = Vec::with_capacity((header.size as usize).min(1 << 16));
        (&mut *r)
            .take(u64::from(header.size))
            .read_to_end(&mut body)
            .map_err(|source| QiError::Io {
                context: "reading a message body".into(),
                source,
            })?;
        if body.len() != header.size as usize {
            return Err(QiError::Io {
                context: "reading a message body".into(),
                source: std::io::Error::new(
                    std::io::ErrorKind::UnexpectedEof,
                    format!("body ended after {} of {} bytes", body.len(), header.size),
                ),
            });
        }
        Ok(Message { header, body })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn header_layout() {
        let m = Message::new(
            7,
            MessageType::Call,
            FLAG_RETURN_TYPE,
            (1, 2, 100),
            vec![9, 9],
        )
        .unwrap();
        let b = m.to_bytes();
        assert_eq!(&b[0..4], &[0x42, 0xde, 0xad, 0x42]);
        assert_eq!(&b[4..8], &[7, 0, 0, 0]);
        assert_eq!(&b[8..12], &[2, 0, 0, 0]);
        assert_eq!(b[14], 1);
        assert_eq!(b[15], 2);
        assert_eq!(&b[24..28], &[100, 0, 0, 0]);
        let (d, n) = Message::decode(&b, DEFAULT_MAX_BODY).unwrap().unwrap();
        assert_eq!(n, b.len());
        assert_eq!(d, m);
        assert!(Message::decode(&b[..27], DEFAULT_MAX_BODY)
            .unwrap()
            .is_none());
        assert!(Message::decode(&b[..29], DEFAULT_MAX_BODY)
            .unwrap()
            .is_none());
    }

    #[test]
    fn rejects_bad_headers() {
        let mut b = Message::new(1, MessageType::Reply, 0, (0, 0, 0), vec![])
            .unwrap()
            .to_bytes();
        b[14] = 9;
        assert!(matches!(
            Message::decode(&b, 10),
            Err(QiError::UnknownMessageType { kind: 9 })
        ));
        b[14] = 2;
        b[8..12].copy_from_slice(&100u32.to_le_bytes());
        assert!(matches!(
            Message::decode(&b, 10),
            Err(QiError::MessageTooLarge { .. })
        ));
        b[0] = 0;
        assert!(matches!(
            Message::decode(&b, 10),
            Err(QiError::BadMagic { .. })
        ));
    }
}
