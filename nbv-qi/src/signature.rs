//! qi type signatures: the compact strings (`"(sI[f])"`, `"{sm}"`, ...) that
//! describe how a value is laid out on the wire.
//!
//! The grammar is libqi's (`qi/signature.hpp`): one character per scalar, `[T]`
//! lists, `{KV}` maps, `(T...)` tuples optionally followed by an annotation
//! `<Name,field1,field2>`, `+T` optionals, `#T` variadic arguments, `m`
//! dynamic values and `o` object references.

use super::error::QiError;
use std::fmt;

/// Deepest nesting a signature may have; deeper ones are rejected (hostile
/// input would otherwise overflow the stack of the recursive parser).
pub const MAX_SIGNATURE_DEPTH: usize = 32;

/// Longest signature text accepted, bytes.
pub const MAX_SIGNATURE_LEN: usize = 64 * 1024;

/// A parsed qi type signature.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Signature {
    /// `v`: nothing (a method without return value).
    Void,
    /// `b`: one byte, 0 or 1.
    Bool,
    /// `c`: signed 8-bit integer.
    Int8,
    /// `C`: unsigned 8-bit integer.
    UInt8,
    /// `w`: signed 16-bit integer.
    Int16,
    /// `W`: unsigned 16-bit integer.
    UInt16,
    /// `i`: signed 32-bit integer.
    Int32,
    /// `I`: unsigned 32-bit integer.
    UInt32,
    /// `l`: signed 64-bit integer.
    Int64,
    /// `L`: unsigned 64-bit integer.
    UInt64,
    /// `f`: IEEE 754 single precision.
    Float,
    /// `d`: IEEE 754 double precision.
    Double,
    /// `s`: u32 byte count and UTF-8 bytes.
    String,
    /// `r`: u32 byte count and raw bytes (a `qi::Buffer`).
    Raw,
    /// `m`: a dynamic value: its signature (as a string) followed by the value.
    Dynamic,
    /// `o`: an object reference (meta-object, service id, object id).
    Object,
    /// `X`: a value of a type the peer could not describe.
    Unknown,
    /// `[T]`: u32 count and that many `T`.
    List(Box<Signature>),
    /// `{KV}`: u32 count and that many key / value pairs.
    Map(Box<Signature>, Box<Signature>),
    /// `(T...)`: the elements back to back, no count.
    Tuple {
        /// Element types in order.
        elements: Vec<Signature>,
        /// The `<Name,field,...>` annotation libqi appends to structs.
        annotation: Option<TupleAnnotation>,
    },
    /// `+T`: one byte (set or not) followed by the value when set.
    Optional(Box<Signature>),
    /// `#T`: variadic arguments, serialized like a list of `T`.
    VarArgs(Box<Signature>),
}

/// The `<Name,field1,field2>` annotation of a tuple (a C++ struct).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct TupleAnnotation {
    /// Struct name (may be empty).
    pub name: String,
    /// Field names, one per element when present.
    pub fields: Vec<String>,
}

impl Signature {
    /// Parses a signature text; errors name the offending position.
    pub fn parse(text: &str) -> Result<Self, QiError> {
        if text.len() > MAX_SIGNATURE_LEN {
            return Err(QiError::InvalidSignature {
                signature: text.chars().take(64).collect(),
                position: MAX_SIGNATURE_LEN,
                reason: "signature too long".into(),
            });
        }
        let mut p = Parser {
            text,
            bytes: text.as_bytes(),
            pos: 0,
        };
        let sig = p.parse_one(0)?;
        if p.pos != p.bytes.len() {
            return Err(p.err("trailing characters after a complete signature"));
        }
        Ok(sig)
    }

    /// Parses a method's parameter signature: a tuple, or a single type
    /// (libqi writes `m` for "any arguments"), or the empty string (no argument).
    pub fn parse_params(text: &str) -> Result<Self, QiError> {
        if text.is_empty() {
            return Ok(Signature::tuple(Vec::new()));
        }
        Self::parse(text)
    }

    /// A tuple without annotation.
    pub fn tuple(elements: Vec<Signature>) -> Self {
        Signature::Tuple {
            elements,
            annotation: None,
        }
    }

    /// Smallest number of bytes a value of this type occupies on the wire;
    /// used to validate element counts before allocating.
    pub fn min_wire_size(&self) -> usize {
        match self {
            Signature::Void => 0,
            Signature::Bool | Signature::Int8 | Signature::UInt8 | Signature::Optional(_) => 1,
            Signature::Int16 | Signature::UInt16 => 2,
            Signature::Int32 | Signature::UInt32 | Signature::Float => 4,
            Signature::Int64 | Signature::UInt64 | Signature::Double => 8,
            Signature::String
            | Signature::Raw
            | Signature::List(_)
            | Signature::Map(..)
            | Signature::VarArgs(_) => 4,
            // the signature string's length at least
            Signature::Dynamic => 4,
            // meta-object (3 map counts + description) + 2 ids
            Signature::Object => 24,
            Signature::Unknown => 0,
            Signature::Tuple { elements, .. } => elements
                .iter()
                .fold(0usize, |a, e| a.saturating_add(e.min_wire_size())),
        }
    }

    /// Whether this is a tuple (the shape of a parameter list).
    pub fn is_tuple(&self) -> bool {
        matches!(self, Signature::Tuple { .. })
    }

    fn write(&self, out: &mut String) {
        let c = match self {
            Signature::Void => 'v',
            Signature::Bool => 'b',
            Signature::Int8 => 'c',
            Signature::UInt8 => 'C',
            Signature::Int16 => 'w',
            Signature::UInt16 => 'W',
            Signature::Int32 => 'i',
            Signature::UInt32 => 'I',
            Signature::Int64 => 'l',
            Signature::UInt64 => 'L',
            Signature::Float => 'f',
            Signature::Double => 'd',
            Signature::String => 's',
            Signature::Raw => 'r',
            Signature::Dynamic => 'm',
            Signature::Object => 'o',
            Signature::Unknown => 'X',
            Signature::List(e) => {
                out.push('[');
                e.write(out);
                out.push(']');
                return;
            }
            Signature::Map(k, v) => {
                out.push('{');
                k.write(out);
                v.write(out);
                out.push('}');
                return;
            }
            Signature::Tuple {
                elements,
                annotation,
            } => {
                out.push('(');
                for e in elements {
                    e.write(out);
                }
                out.push(')');
                if let Some(a) = annotation {
                    out.push('<');
                    out.push_str(&a.name);
                    for f in &a.fields {
                        out.push(',');
                        out.push_str(f);
                    }
                    out.push('>');
                }
                return;
            }
            Signature::Optional(e) => {
                out.push('+');
                e.write(out);
                return;
            }
            Signature::VarArgs(e) => {
                out.push('#');
                e.write(out);
                return;
            }
        };
        out.push(c);
    }
}

impl fmt::Display for Signature {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut s = String::new();
        self.write(&mut s);
        f.write_str(&s)
    }
}

impl std::str::FromStr for Signature {
    type Err = QiError;
    fn from_str(s: &str) -> Result<Self, QiError> {
        Signature::parse(s)
    }
}

struct Parser<'a> {
    text: &'a str,
    bytes: &'a [u8],
    pos: usize,
}

impl Parser<'_> {
    fn err(&self, reason: &str) -> QiError {
        QiError::InvalidSignature {
            signature: self.text.chars().take(256).collect(),
            position: self.pos,
            reason: reason.into(),
        }
    }

    fn parse_one(&mut self, depth: usize) -> Result<Signature, QiError> {
        if depth > MAX_SIGNATURE_DEPTH {
            return Err(self.err("signature nested too deeply"));
        }
        let Some(&c) = self.bytes.get(self.pos) else {
            return Err(self.err("unexpected end of signature"));
        };
        self.pos += 1;
        Ok(match c {
            b'v' => Signature::Void,
            b'b' => Signature::Bool,
            b'c' => Signature::Int8,
            b'C' => Signature::UInt8,
            b'w' => Signature::Int16,
            b'W' => Signature::UInt16,
            b'i' => Signature::Int32,
            b'I' => Signature::UInt32,
            b'l' => Signature::Int64,
            b'L' => Signature::UInt64,
            b'f' => Signature::Float,
            b'd' => Signature::Double,
            b's' => Signature::String,
            b'r' => Signature::Raw,
            b'm' => Signature::Dynamic,
            b'o' => Signature::Object,
            b'X' => Signature::Unknown,
            b'[' => {
                let e = self.parse_one(depth + 1)?;
                self.expect(b']')?;
                Signature::List(Box::new(e))
            }
            b'{' => {
                let k = self.parse_one(depth + 1)?;
                let v = self.parse_one(depth + 1)?;
                self.expect(b'}')?;
                Signature::Map(Box::new(k), Box::new(v))
            }
            b'(' => {
                let mut elements = Vec::new();
                loop {
                    match self.bytes.get(self.pos) {
                        Some(b')') => {
                            self.pos += 1;
                            break;
                        }
                        Some(_) => elements.push(self.parse_one(depth + 1)?),
                        None => return Err(self.err("unterminated tuple, expected ')'")),
                    }
                }
                let annotation = if self.bytes.get(self.pos) == Some(&b'<') {
                    Some(self.parse_annotation()?)
                } else {
                    None
                };
                Signature::Tuple {
                    elements,
                    annotation,
                }
            }
            b'+' => Signature::Optional(Box::new(self.parse_one(depth + 1)?)),
            b'#' => Signature::VarArgs(Box::new(self.parse_one(depth + 1)?)),
            _ => {
                self.pos -= 1;
                return Err(self.err("unknown type character"));
            }
        })
    }

    fn parse_annotation(&mut self) -> Result<TupleAnnotation, QiError> {
        // at '<'
        self.pos += 1;
        let start = self.pos;
        let mut nest = 0usize;
        while let Some(&c) = self.bytes.get(self.pos) {
            match c {
                b'<' => nest += 1,
                b'>' if nest == 0 => break,
                b'>' => nest -= 1,
                _ => {}
            }
            self.pos += 1;
        }
        if self.pos >= self.bytes.len() {
            return Err(self.err("unterminated annotation, expected '>'"));
        }
        let body = &self.text[start..self.pos];
        self.pos += 1; // '>'
        let mut parts = body.split(',');
        let name = parts.next().unwrap_or("").to_string();
        let fields = parts.map(str::to_string).collect();
        Ok(TupleAnnotation { name, fields })
    }

    fn expect(&mut self, c: u8) -> Result<(), QiError> {
        if self.bytes.get(self.pos) == Some(&c) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err(match c {
                b']' => "expected ']' closing a list",
                b'}' => "expected '}' closing a map",
                _ => "unexpected character",
            }))
        }
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn round_trips_libqi_signatures() {
        for s in [
            "v",
            "(sIsI[s]ss)<ServiceInfo,name,serviceId,machineId,processId,endpoints,sessionId,objectUid>",
            "({I(Issss[(ss)<MetaMethodParameter,name,description>]s)<MetaMethod,uid,returnSignature,name,parametersSignature,description,parameters,returnDescription>}{I(Iss)<MetaSignal,uid,name,signature>}{I(Iss)<MetaProperty,uid,name,signature>}s)<MetaObject,methods,signals,properties,description>",
            "{sm}",
            "+[d]",
            "#m",
            "()",
            "(cCwWiIlLfdbsrmo)",
        ] {
            let sig = Signature::parse(s).unwrap();
            assert_eq!(sig.to_string(), s);
        }
    }

    #[test]
    fn rejects_malformed() {
        for s in ["", "[", "[i", "{i}", "(ii", "q", "ii", "(i)<a", "]"] {
            assert!(Signature::parse(s).is_err(), "{s}");
        }
        let deep = "[".repeat(100) + "i" + &"]".repeat(100);
        assert!(Signature::parse(&deep).is_err());
    }
}
