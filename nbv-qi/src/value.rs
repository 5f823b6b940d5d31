//! qi values and their binary encoding, driven by a [`Signature`].
//!
//! Layout (libqi's `BinaryEncoder` / `BinaryDecoder`): everything little-endian;
//! `b` one byte; strings and raw buffers as u32 length and bytes; lists and
//! maps as u32 count and elements; tuples as the elements back to back;
//! optionals as a set byte followed by the value; dynamic values as their
//! signature string followed by the value; objects as their meta-object,
//! service id and object id.
//!
//! The decoder never trusts a length field: a count is checked against the
//! bytes that remain (times the smallest wire size of one element) before
//! anything is allocated, and nesting is bounded by [`MAX_VALUE_DEPTH`].

use super::error::QiError;
use super::meta::MetaObject;
use super::signature::Signature;

/// Deepest nesting of values the decoder accepts (dynamic values inside
/// dynamic values, lists of lists ...).
pub const MAX_VALUE_DEPTH: usize = 64;

/// Values a decoder may produce beyond one per payload byte. Every value
/// but `v` and `()` consumes at least one byte, so a legitimate payload of
/// `n` bytes decodes to at most about `n` values; this budget stops hostile
/// ones (lists of tuples of voids) that would otherwise expand quadratically.
pub const VALUE_BUDGET_SLACK: usize = 4096;

/// A reference to a remote object (what a `o` value carries).
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectRef {
    /// The object's methods, signals and properties.
    pub meta: MetaObject,
    /// Service that owns the object.
    pub service: u32,
    /// Object id within that service (1 is the service's main object).
    pub object: u32,
}

/// A qi value.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    /// Nothing (`v`).
    Void,
    /// `b`.
    Bool(bool),
    /// `c`.
    Int8(i8),
    /// `C`.
    UInt8(u8),
    /// `w`.
    Int16(i16),
    /// `W`.
    UInt16(u16),
    /// `i`.
    Int32(i32),
    /// `I`.
    UInt32(u32),
    /// `l`.
    Int64(i64),
    /// `L`.
    UInt64(u64),
    /// `f`.
    Float(f32),
    /// `d`.
    Double(f64),
    /// `s`. A string that is not UTF-8 on the wire decodes as [`Value::Raw`]
    /// (libqi strings are byte strings; `ServiceInfo::objectUid` is binary).
    String(String),
    /// `r`.
    Raw(Vec<u8>),
    /// `[T]`.
    List(Vec<Value>),
    /// `{KV}`, in wire order.
    Map(Vec<(Value, Value)>),
    /// `(T...)`.
    Tuple(Vec<Value>),
    /// `+T`.
    Optional(Option<Box<Value>>),
    /// `m`: a value with its own signature. Decoded dynamics keep the exact
    /// signature they were sent with; [`Value::dynamic`] infers one.
    Dynamic(Signature, Box<Value>),
    /// `o`.
    Object(Box<ObjectRef>),
}

impl Value {
    /// Wraps `v` in a dynamic value whose signature is inferred by [`Value::signature`].
    pub fn dynamic(v: Value) -> Value {
        let s = v.signature();
        Value::Dynamic(s, Box::new(v))
    }

    /// A string value.
    pub fn str(s: impl Into<String>) -> Value {
        Value::String(s.into())
    }

    /// The signature this value would naturally be sent with. Lists whose
    /// elements disagree (or are empty) become `[m]`, maps likewise `{mm}`.
    pub fn signature(&self) -> Signature {
        match self {
            Value::Void => Signature::Void,
            Value::Bool(_) => Signature::Bool,
            Value::Int8(_) => Signature::Int8,
            Value::UInt8(_) => Signature::UInt8,
            Value::Int16(_) => Signature::Int16,
            Value::UInt16(_) => Signature::UInt16,
            Value::Int32(_) => Signature::Int32,
            Value::UInt32(_) => Signature::UInt32,
            Value::Int64(_) => Signature::Int64,
            Value::UInt64(_) => Signature::UInt64,
            Value::Float(_) => Signature::Float,
            Value::Double(_) => Signature::Double,
            Value::String(_) => Signature::String,
            Value::Raw(_) => Signature::Raw,
            Value::List(items) => Signature::List(Box::new(common_signature(items.iter()))),
            Value::Map(pairs) => Signature::Map(
                Box::new(common_signature(pairs.iter().map(|p| &p.0))),
                Box::new(common_signature(pairs.iter().map(|p| &p.1))),
            ),
            Value::Tuple(items) => Signature::tuple(items.iter().map(Value::signature).collect()),
            Value::Optional(Some(v)) => Signature::Optional(Box::new(v.signature())),
            Value::Optional(None) => Signature::Optional(Box::new(Signature::Dynamic)),
            Value::Dynamic(..) => Signature::Dynamic,
            Value::Object(_) => Signature::Object,
        }
    }

    /// A short name of the value's kind, for messages.
    pub fn kind_name(&self) -> &'static str {
        match self {
            Value::Void => "void",
            Value::Bool(_) => "bool",
            Value::Int8(_) => "int8",
            Value::UInt8(_) => "uint8",
            Value::Int16(_) => "int16",
            Value::UInt16(_) => "uint16",
            Value::Int32(_) => "int32",
            Value::UInt32(_) => "uint32",
            Value::Int64(_) => "int64",
            Value::UInt64(_) => "uint64",
            Value::Float(_) => "float",
            Value::Double(_) => "double",
            Value::String(_) => "string",
            Value::Raw(_) => "raw",
            Value::List(_) => "list",
            Value::Map(_) => "map",
            Value::Tuple(_) => "tuple",
            Value::Optional(_) => "optional",
            Value::Dynamic(..) => "dynamic",
            Value::Object(_) => "object",
        }
    }

    /// Removes any number of dynamic wrappers.
    pub fn unwrap_dynamic(&self) -> &Value {
        let mut v = self;
        while let Value::Dynamic(_, inner) = v {
            v = inner;
        }
        v
    }

    /// The value as an `i64` if it is an integer of any width (through dynamics).
    pub fn as_i64(&self) -> Option<i64> {
        match self.unwrap_dynamic() {
            Value::Int8(x) => Some(i64::from(*x)),
            Value::UInt8(x) => Some(i64::from(*x)),
            Value::Int16(x) => Some(i64::from(*x)),
            Value::UInt16(x) => Some(i64::from(*x)),
            Value::Int32(x) => Some(i64::from(*x)),
            Value::UInt32(x) => Some(i64::from(*x)),
            Value::Int64(x) => Some(*x),
            Value::UInt64(x) => i64::try_from(*x).ok(),
            _ => None,
        }
    }

    /// The value as an `f64` if it is a number (through dynamics).
    pub fn as_f64(&self) -> Option<f64> {
        match self.unwrap_dynamic() {
            Value::Float(x) => Some(f64::from(*x)),
            Value::Double(x) => Some(*x),
            Value::UInt64(x) => Some(*x as f64),
            v => v.as_i64().map(|i| i as f64),
        }
    }

    /// The value as a string slice (through dynamics).
    pub fn as_str(&self) -> Option<&str> {
        match self.unwrap_dynamic() {
            Value::String(s) => Some(s),
            _ => None,
        }
    }

    /// The value as a bool (through dynamics).
    pub fn as_bool(&self) -> Option<bool> {
        match self.unwrap_dynamic() {
            Value::Bool(b) => Some(*b),
            _ => None,
        }
    }

    /// Elements of a list or tuple (through dynamics).
    pub fn as_slice(&self) -> Option<&[Value]> {
        match self.unwrap_dynamic() {
            Value::List(v) | Value::Tuple(v) => Some(v),
            _ => None,
        }
    }

    /// Encodes `self` as signature `sig`, appending to `out`. Numbers are
    /// converted between widths when the value fits exactly (an integer into a
    /// narrower integer type within range, an integer or double into a float
    /// type); anything else that does not match is a [`QiError::TypeMismatch`].
    pub fn encode(&self, sig: &Signature, out: &mut Vec<u8>) -> Result<(), QiError> {
        let mut path = String::from("$");
        encode_at(self, sig, out, &mut path, 0)
    }

    /// Encodes to a fresh buffer.
    pub fn to_bytes(&self, sig: &Signature) -> Result<Vec<u8>, QiError> {
        let mut out = Vec::new();
        self.encode(sig, &mut out)?;
        Ok(out)
    }

    /// Decodes exactly one value of signature `sig` spanning all of `bytes`.
    pub fn from_bytes(bytes: &[u8], sig: &Signature) -> Result<Value, QiError> {
        let mut r = Reader::new(bytes);
        let v = r.read_value(sig)?;
        if r.remaining() != 0 {
            return Err(QiError::TrailingBytes {
                count: r.remaining(),
                signature: sig.to_string(),
            });
        }
        Ok(v)
    }

    /// Checks that `self` can be encoded as `sig` without encoding it.
    pub fn conforms(&self, sig: &Signature) -> Result<(), QiError> {
        let mut sink = Vec::new();
        self.encode(sig, &mut sink)
    }
}

fn common_signature<'a>(mut it: impl Iterator<Item = &'a Value>) -> Signature {
    let Some(first) = it.next() else {
        return Signature::Dynamic;
    };
    let s = first.signature();
    for v in it {
        if v.signature() != s {
            return Signature::Dynamic;
        }
    }
    s
}

fn mismatch(v: &Value, sig: &Signature, path: &str) -> QiError {
    QiError::TypeMismatch {
        expected: sig.to_string(),
        found: format!("{} ({})", v.kind_name(), v.signature()),
        path: path.to_string(),
    }
}

fn int_of(v: &Value) -> Option<i128> {
    match v {
        Value::Int8(x) => Some(i128::from(*x)),
        Value::UInt8(x) => Some(i128::from(*x)),
        Value::Int16(x) => Some(i128::from(*x)),
        Value::UInt16(x) => Some(i128::from(*x)),
        Value::Int32(x) => Some(i128::from(*x)),
        Value::UInt32(x) => Some(i128::from(*x)),
        Value::Int64(x) => Some(i128::from(*x)),
        Value::UInt64(x) => Some(i128::from(*x)),
        _ => None,
    }
}

fn put_u32(
    out: &mut Vec<u8>,
    n: usize,
    v: &Value,
    sig: &Signature,
    path: &str,
) -> Result<(), QiError> {
    let n = u32::try_from(n).map_err(|_| QiError::TypeMismatch {
        expected: sig.to_string(),
        found: format!("{} with more than 2^32-1 elements", v.kind_name()),
        path: path.to_string(),
    })?;
    out.extend_from_slice(&n.to_le_bytes());
    Ok(())
}

fn encode_at(
    v: &Value,
    sig: &Signature,
    out: &mut Vec<u8>,
    path: &mut String,
    depth: usize,
) -> Result<(), QiError> {
    if depth > MAX_VALUE_DEPTH {
        return Err(QiError::TooDeep {
            limit: MAX_VALUE_DEPTH,
        });
    }
    // A dynamic value offered where a concrete type is expected: unwrap it.
    if let (Value::Dynamic(_, inner), false) = (v, matches!(sig, Signature::Dynamic)) {
        return encode_at(inner, sig, out, path, depth + 1);
    }
    match sig {
        Signature::Void
        | Signature::Bool
        | Signature::Int8
        | Signature::UInt8
        | Signature::Int16
        | Signature::UInt16
        | Signature::Int32
        | Signature::UInt32
        | Signature::Int64
        | Signature::UInt64
        | Signature::Float
        | Signature::Double
        | Signature::String
        | Signature::Raw => encode_scalar(v, sig, out, path)?,
        Signature::List(e) | Signature::VarArgs(e) => encode_list(v, sig, e, out, path, depth)?,
        Signature::Map(k, val) => encode_map(v, sig, (k, val), out, path, depth)?,
        Signature::Tuple { elements, .. } => encode_tuple(v, sig, elements, out, path, depth)?,
        Signature::Optional(e) => match v {
            Value::Optional(None) | Value::Void => out.push(0),
            Value::Optional(Some(inner)) => {
                out.push(1);
                encode_at(inner, e, out, path, depth + 1)?;
            }
            other => {
                out.push(1);
                encode_at(other, e, out, path, depth + 1)?;
            }
        },
        Signature::Dynamic => {
            let (s, inner) = match v {
                Value::Dynamic(s, inner) => (s.clone(), inner.as_ref()),
                other => (other.signature(), other),
            };
            let text = s.to_string();
            put_u32(out, text.len(), v, sig, path)?;
            out.extend_from_slice(text.as_bytes());
            encode_at(inner, &s, out, path, depth + 1)?;
        }
        Signature::Object => match v {
            Value::Object(o) => {
                o.meta
                    .to_value()
                    .encode(&super::meta::meta_object_signature(), out)?;
                out.extend_from_slice(&o.service.to_le_bytes());
                out.extend_from_slice(&o.object.to_le_bytes());
            }
            _ => return Err(mismatch(v, sig, path)),
        },
        Signature::Unknown => {
            return Err(QiError::TypeMismatch {
                expected: sig.to_string(),
                found: "a value (the unknown type X cannot be sent)".into(),
                path: path.clone(),
            })
        }
    }
    Ok(())
}

/// Encodes a value of a scalar signature (void, bool, the integers, the
/// floats, string and raw), converting integers and floats where lossless
/// or as the wire type does.
fn encode_scalar(v: &Value, sig: &Signature, out: &mut Vec<u8>, path: &str) -> Result<(), QiError> {
    macro_rules! int {
        ($t:ty) => {{
            let x = int_of(v).ok_or_else(|| mismatch(v, sig, path))?;
            let y = <$t>::try_from(x).map_err(|_| QiError::TypeMismatch {
                expected: sig.to_string(),
                found: format!("integer {x} out of range"),
                path: path.to_string(),
            })?;
            out.extend_from_slice(&y.to_le_bytes());
        }};
    }
    match sig {
        Signature::Void => match v {
            Value::Void => {}
            _ => return Err(mismatch(v, sig, path)),
        },
        Signature::Bool => match v {
            Value::Bool(b) => out.push(u8::from(*b)),
            _ => return Err(mismatch(v, sig, path)),
        },
        Signature::Int8 => int!(i8),
        Signature::UInt8 => int!(u8),
        Signature::Int16 => int!(i16),
        Signature::UInt16 => int!(u16),
        Signature::Int32 => int!(i32),
        Signature::UInt32 => int!(u32),
        Signature::Int64 => int!(i64),
        Signature::UInt64 => int!(u64),
        Signature::Float => {
            let x = match v {
                Value::Float(f) => *f,
                Value::Double(d) => *d as f32,
                _ => int_of(v).ok_or_else(|| mismatch(v, sig, path))? as f32,
            };
            out.extend_from_slice(&x.to_le_bytes());
        }
        Signature::Double => {
            let x = match v {
                Value::Float(f) => f64::from(*f),
                Value::Double(d) => *d,
                _ => int_of(v).ok_or_else(|| mismatch(v, sig, path))? as f64,
            };
            out.extend_from_slice(&x.to_le_bytes());
        }
        Signature::String => match v {
            Value::String(s) => {
                put_u32(out, s.len(), v, sig, path)?;
                out.extend_from_slice(s.as_bytes());
            }
            Value::Raw(b) => {
                put_u32(out, b.len(), v, sig, path)?;
                out.extend_from_slice(b);
            }
            _ => return Err(mismatch(v, sig, path)),
        },
        Signature::Raw => match v {
            Value::Raw(b) => {
                put_u32(out, b.len(), v, sig, path)?;
                out.extend_from_slice(b);
            }
            Value::String(s) => {
                put_u32(out, s.len(), v, sig, path)?;
                out.extend_from_slice(s.as_bytes());
            }
            _ => return Err(mismatch(v, sig, path)),
        },
        _ => return Err(mismatch(v, sig, path)),
    }
    Ok(())
}

/// Encodes a list (or varargs) of elements of signature `e`.
fn encode_list(
    v: &Value,
    sig: &Signature,
    e: &Signature,
    out: &mut Vec<u8>,
    path: &mut String,
    depth: usize,
) -> Result<(), QiError> {
    match v {
        Value::List(items) | Value::Tuple(items) => {
            put_u32(out, items.len(), v, sig, path)?;
            let base = path.len();
            for (i, it) in items.iter().enumerate() {
                path.push_str(&format!("[{i}]"));
                encode_at(it, e, out, path, depth + 1)?;
                path.truncate(base);
            }
        }
        _ => return Err(mismatch(v, sig, path)),
    }
    Ok(())
}

/// Encodes a map with keys of signature `k` and values of signature `val`.
fn encode_map(
    v: &Value,
    sig: &Signature,
    (k, val): (&Signature, &Signature),
    out: &mut Vec<u8>,
    path: &mut String,
    depth: usize,
) -> Result<(), QiError> {
    match v {
        Value::Map(pairs) => {
            put_u32(out, pairs.len(), v, sig, path)?;
            let base = path.len();
            for (i, (a, b)) in pairs.iter().enumerate() {
                path.push_str(&format!("{{key {i}}}"));
                encode_at(a, k, out, path, depth + 1)?;
                path.truncate(base);
                path.push_str(&format!("{{value {i}}}"));
                encode_at(b, val, out, path, depth + 1)?;
                path.truncate(base);
            }
        }
        _ => return Err(mismatch(v, sig, path)),
    }
    Ok(())
}

/// Encodes a tuple of the signatures `elements` (a list of as many values
/// is accepted too).
fn encode_tuple(
    v: &Value,
    sig: &Signature,
    elements: &[Signature],
    out: &mut Vec<u8>,
    path: &mut String,
    depth: usize,
) -> Result<(), QiError> {
    match v {
        Value::Tuple(items) | Value::List(items) if items.len() == elements.len() => {
            let base = path.len();
            for (i, (it, e)) in items.iter().zip(elements).enumerate() {
                path.push_str(&format!(".{i}"));
                encode_at(it, e, out, path, depth + 1)?;
                path.truncate(base);
            }
        }
        Value::Tuple(items) | Value::List(items) => {
            return Err(QiError::TypeMismatch {
                expected: sig.to_string(),
                found: format!("{} of {} elements", v.kind_name(), items.len()),
                path: path.clone(),
            })
        }
        _ => return Err(mismatch(v, sig, path)),
    }
    Ok(())
}

/// A cursor over a payload that decodes values by signature.
#[derive(Debug, Clone)]
pub struct Reader<'a> {
    bytes: &'a [u8],
    pos: usize,
    depth: usize,
    budget: usize,
}

impl<'a> Reader<'a> {
    /// A reader at the start of `bytes`.
    pub fn new(bytes: &'a [u8]) -> Self {
        Self {
            bytes,
            pos: 0,
            depth: 0,
            budget: bytes
                .len()
                .saturating_mul(2)
                .saturating_add(VALUE_BUDGET_SLACK),
        }
    }

    /// Bytes not yet consumed.
    pub fn remaining(&self) -> usize {
        self.bytes.len() - self.pos
    }

    /// Reads `n` bytes.
    pub fn take(&mut self, n: usize, what: &'static str) -> Result<&'a [u8], QiError> {
        if n > self.remaining() {
            return Err(QiError::Truncated {
                what,
                needed: n as u64,
                remaining: self.remaining() as u64,
            });
        }
        let s = &self.bytes[self.pos..self.pos + n];
        self.pos += n;
        Ok(s)
    }

    fn arr<const N: usize>(&mut self, what: &'static str) -> Result<[u8; N], QiError> {
        let s = self.take(N, what)?;
        let mut a = [0u8; N];
        a.copy_from_slice(s);
        Ok(a)
    }

    /// Reads a little-endian u32.
    pub fn read_u32(&mut self, what: &'static str) -> Result<u32, QiError> {
        Ok(u32::from_le_bytes(self.arr(what)?))
    }

    /// Reads a count and checks that `count * min_size` bytes remain.
    fn read_count(&mut self, what: &'static str, min_size: usize) -> Result<usize, QiError> {
        let n = u64::from(self.read_u32(what)?);
        let rem = self.remaining() as u64;
        // zero-size elements are charged one byte each: no real payload sends
        // long lists of voids, and this keeps every count checkable
        let ok = n
            .checked_mul(min_size.max(1) as u64)
            .is_some_and(|b| b <= rem);
        if !ok {
            return Err(QiError::LengthOverflow {
                what,
                count: n,
                min_size: min_size as u64,
                remaining: rem,
            });
        }
        usize::try_from(n).map_err(|_| QiError::LengthOverflow {
            what,
            count: n,
            min_size: min_size as u64,
            remaining: rem,
        })
    }

    /// Reads a u32-length-prefixed UTF-8 string.
    pub fn read_string(&mut self) -> Result<String, QiError> {
        let n = self.read_count("string", 1)?;
        let b = self.take(n, "string")?;
        String::from_utf8(b.to_vec()).map_err(|e| QiError::InvalidData {
            reason: format!("string is not UTF-8: {e}"),
        })
    }

    /// Reads one value of signature `sig`.
    pub fn read_value(&mut self, sig: &Signature) -> Result<Value, QiError> {
        if self.depth >= MAX_VALUE_DEPTH {
            return Err(QiError::TooDeep {
                limit: MAX_VALUE_DEPTH,
            });
        }
        if self.budget == 0 {
            return Err(QiError::InvalidData {
                reason: format!(
                    "payload of {} bytes expands to more values than it can hold",
                    self.bytes.len()
                ),
            });
        }
        self.budget -= 1;
        self.depth += 1;
        let r = self.read_inner(sig);
        self.depth -= 1;
        r
    }

    fn read_inner(&mut self, sig: &Signature) -> Result<Value, QiError> {
        Ok(match sig {
            Signature::Void => Value::Void,
            Signature::Bool => match self.arr::<1>("bool")?[0] {
                0 => Value::Bool(false),
                1 => Value::Bool(true),
                b => {
                    return Err(QiError::InvalidData {
                        reason: format!("bool byte {b} is neither 0 nor 1"),
                    })
                }
            },
            Signature::Int8 => Value::Int8(i8::from_le_bytes(self.arr("int8")?)),
            Signature::UInt8 => Value::UInt8(u8::from_le_bytes(self.arr("uint8")?)),
            Signature::Int16 => Value::Int16(i16::from_le_bytes(self.arr("int16")?)),
            Signature::UInt16 => Value::UInt16(u16::from_le_bytes(self.arr("uint16")?)),
            Signature::Int32 => Value::Int32(i32::from_le_bytes(self.arr("int32")?)),
            Signature::UInt32 => Value::UInt32(u32::from_le_bytes(self.arr("uint32")?)),
            Signature::Int64 => Value::Int64(i64::from_le_bytes(self.arr("int64")?)),
            Signature::UInt64 => Value::UInt64(u64::from_le_bytes(self.arr("uint64")?)),
            Signature::Float => Value::Float(f32::from_le_bytes(self.arr("float")?)),
            Signature::Double => Value::Double(f64::from_le_bytes(self.arr("double")?)),
            Signature::String => {
                // libqi strings are byte strings; keep non-UTF-8 ones as raw bytes
                let n = self.read_count("string", 1)?;
                let b = self.take(n, "string")?;
                match std::str::from_utf8(b) {
                    Ok(s) => Value::String(s.to_string()),
                    Err(_) => Value::Raw(b.to_vec()),
                }
            }
            Signature::Raw => {
                let n = self.read_count("raw buffer", 1)?;
                Value::Raw(self.take(n, "raw buffer")?.to_vec())
            }
            Signature::List(e) | Signature::VarArgs(e) => {
                let n = self.read_count("list", e.min_wire_size())?;
                let mut items = Vec::with_capacity(n);
                for _ in 0..n {
                    items.push(self.read_value(e)?);
                }
                Value::List(items)
            }
            Signature::Map(k, v) => {
                let min = k.min_wire_size().saturating_add(v.min_wire_size());
                let n = self.read_count("map", min)?;
                let mut pairs = Vec::with_capacity(n);
                for _ in 0..n {
                    let a = self.read_value(k)?;
                    let b = self.read_value(v)?;
                    pairs.push((a, b));
                }
                Value::Map(pairs)
            }
            Signature::Tuple { elements, .. } => {
                let mut items = Vec::with_capacity(elements.len());
                for e in elements {
                    items.push(self.read_value(e)?);
                }
                Value::Tuple(items)
            }
            Signature::Optional(e) => match self.arr::<1>("optional flag")?[0] {
                0 => Value::Optional(None),
                1 => Value::Optional(Some(Box::new(self.read_value(e)?))),
                b => {
                    return Err(QiError::InvalidData {
                        reason: format!("optional flag byte {b} is neither 0 nor 1"),
                    })
                }
            },
            Signature::Dynamic => {
                let text = self.read_string()?;
                let s = Signature::parse(&text)?;
                let v = self.read_value(&s)?;
                Value::Dynamic(s, Box::new(v))
            }
            Signature::Object => {
                let mv = self.read_value(&super::meta::meta_object_signature())?;
                let meta = MetaObject::from_value(&mv)?;
                let service = self.read_u32("object service id")?;
                let object = self.read_u32("object id")?;
                Value::Object(Box::new(ObjectRef {
                    meta,
                    service,
                    object,
                }))
            }
            Signature::Unknown => {
                return Err(QiError::InvalidData {
                    reason: "a value of unknown type X cannot be decoded".into(),
                })
            }
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    fn rt(v: Value, sig: &str) {
        let s = Signature::parse(sig).unwrap();
        let b = v.to_bytes(&s).unwrap();
        assert_eq!(Value::from_bytes(&b, &s).unwrap(), v, "{sig}");
    }

    #[test]
    fn scalars_and_containers_round_trip() {
        rt(Value::Int8(-3), "c");
        rt(Value::UInt64(u64::MAX), "L");
        rt(Value::Double(-1.5), "d");
        rt(Value::str("héllo"), "s");
        rt(Value::Raw(vec![0, 255, 7]), "r");
        rt(Value::List(vec![Value::Int32(1), Value::Int32(-2)]), "[i]");
        rt(
            Value::Map(vec![(Value::str("a"), Value::Float(1.0))]),
            "{sf}",
        );
        rt(
            Value::Tuple(vec![Value::Bool(true), Value::str("x")]),
            "(bs)<S,a,b>",
        );
        rt(Value::Optional(None), "+i");
        rt(Value::Optional(Some(Box::new(Value::Int32(4)))), "+i");
        rt(Value::dynamic(Value::List(vec![Value::str("q")])), "m");
    }

    #[test]
    fn wire_layout_matches_libqi() {
        // bytes captured from libqi 3.1.5: a dynamic string "hey"
        let b = Value::dynamic(Value::str("hey"))
            .to_bytes(&Signature::Dynamic)
            .unwrap();
        assert_eq!(b, b"\x01\x00\x00\x00s\x03\x00\x00\x00hey");
    }

    #[test]
    fn coerces_numbers_but_not_kinds() {
        let s = Signature::UInt8;
        assert_eq!(Value::Int64(200).to_bytes(&s).unwrap(), vec![200]);
        assert!(Value::Int64(300).to_bytes(&s).is_err());
        assert!(Value::str("1").to_bytes(&Signature::Int32).is_err());
        assert!(Value::Int32(1).to_bytes(&Signature::String).is_err());
    }

    #[test]
    fn hostile_counts_are_rejected_before_allocation() {
        let b = [0xff, 0xff, 0xff, 0xff];
        assert!(matches!(
            Value::from_bytes(&b, &Signature::parse("[d]").unwrap()),
            Err(QiError::LengthOverflow { .. })
        ));
        assert!(Value::from_bytes(&b, &Signature::parse("[v]").unwrap()).is_err());
        assert!(Value::from_bytes(&b, &Signature::String).is_err());
    }
}
