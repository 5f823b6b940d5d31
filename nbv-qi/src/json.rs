//! JSON <-> qi value conversion driven by a signature (what `qicli` uses).
//!
//! | qi | JSON |
//! |---|---|
//! | `b` | `true` / `false` |
//! | integers, `f`, `d` | numbers (integers checked against the type's range) |
//! | `s` | string |
//! | `r` | array of byte values 0..=255 (a string is accepted as its UTF-8 bytes) |
//! | `[T]`, `#T` | array |
//! | `{KV}` | object when the key type is `s`, else an array of `[key, value]` pairs |
//! | `(T...)` | array; an annotated tuple also accepts an object keyed by field name |
//! | `+T` | `null` when unset, else the value |
//! | `m` | inferred: bool, integer (`i` when it fits, else `l` / `L`), float (`d`), string, array (`[T]` when all elements agree, else `[m]`), object (`{sT}` / `{sm}`) |
//! | `v` | `null` |
//! | `o` | `{"service": id, "object": id, "methods": [names]}` (to JSON only) |

use super::error::QiError;
use super::signature::Signature;
use super::value::Value;
use serde_json::Value as Json;

/// Converts `j` to a value of signature `sig`.
pub fn json_to_value(j: &Json, sig: &Signature) -> Result<Value, QiError> {
    json_to_value_at(j, sig, "$")
}

fn err(sig: &Signature, path: &str, reason: impl Into<String>) -> QiError {
    QiError::Json {
        signature: sig.to_string(),
        path: path.to_string(),
        reason: reason.into(),
    }
}

fn json_kind(j: &Json) -> &'static str {
    match j {
        Json::Null => "null",
        Json::Bool(_) => "a boolean",
        Json::Number(_) => "a number",
        Json::String(_) => "a string",
        Json::Array(_) => "an array",
        Json::Object(_) => "an object",
    }
}

/// [`json_to_value`] with the path used in error messages.
pub fn json_to_value_at(j: &Json, sig: &Signature, path: &str) -> Result<Value, QiError> {
    let want = |what: &str| {
        err(
            sig,
            path,
            format!("expected {what}, found {}", json_kind(j)),
        )
    };
    macro_rules! int {
        ($t:ty, $variant:ident) => {{
            let n = j
                .as_i64()
                .map(i128::from)
                .or_else(|| j.as_u64().map(i128::from));
            let n = match n {
                Some(n) => n,
                None => match j.as_f64() {
                    Some(f) if f.fract() == 0.0 && f.abs() < 9.0e18 => f as i128,
                    _ => return Err(want("an integer")),
                },
            };
            Value::$variant(
                <$t>::try_from(n).map_err(|_| err(sig, path, format!("{n} is out of range")))?,
            )
        }};
    }
    Ok(match sig {
        Signature::Void => match j {
            Json::Null => Value::Void,
            _ => return Err(want("null")),
        },
        Signature::Bool => Value::Bool(j.as_bool().ok_or_else(|| want("true or false"))?),
        Signature::Int8 => int!(i8, Int8),
        Signature::UInt8 => int!(u8, UInt8),
        Signature::Int16 => int!(i16, Int16),
        Signature::UInt16 => int!(u16, UInt16),
        Signature::Int32 => int!(i32, Int32),
        Signature::UInt32 => int!(u32, UInt32),
        Signature::Int64 => int!(i64, Int64),
        Signature::UInt64 => int!(u64, UInt64),
        Signature::Float => Value::Float(j.as_f64().ok_or_else(|| want("a number"))? as f32),
        Signature::Double => Value::Double(j.as_f64().ok_or_else(|| want("a number"))?),
        Signature::String => Value::String(j.as_str().ok_or_else(|| want("a string"))?.to_string()),
        Signature::Raw => match j {
            Json::String(s) => Value::Raw(s.as_bytes().to_vec()),
            Json::Array(a) => Value::Raw(
                a.iter()
                    .map(|b| {
                        b.as_u64()
                            .and_then(|x| u8::try_from(x).ok())
                            .ok_or_else(|| err(sig, path, "raw bytes must be integers 0..=255"))
                    })
                    .collect::<Result<_, _>>()?,
            ),
            _ => return Err(want("an array of bytes or a string")),
        },
        Signature::List(e) | Signature::VarArgs(e) => match j {
            Json::Array(a) => Value::List(
                a.iter()
                    .enumerate()
                    .map(|(i, x)| json_to_value_at(x, e, &format!("{path}[{i}]")))
                    .collect::<Result<_, _>>()?,
            ),
            _ => return Err(want("an array")),
        },
        Signature::Map(k, v) => match j {
            Json::Object(o) => Value::Map(
                o.iter()
                    .map(|(key, x)| {
                        let kv = json_to_value_at(
                            &Json::String(key.clone()),
                            k,
                            &format!("{path}.{key}"),
                        )?;
                        Ok((kv, json_to_value_at(x, v, &format!("{path}.{key}"))?))
                    })
                    .collect::<Result<_, QiError>>()?,
            ),
            Json::Array(a) => Value::Map(
                a.iter()
                    .enumerate()
                    .map(|(i, pair)| match pair {
                        Json::Array(p) if p.len() == 2 => Ok((
                            json_to_value_at(&p[0], k, &format!("{path}[{i}][0]"))?,
                            json_to_value_at(&p[1], v, &format!("{path}[{i}][1]"))?,
                        )),
                        _ => Err(err(
                            sig,
                            &format!("{path}[{i}]"),
                            "map entries must be [key, value] pairs",
                        )),
                    })
                    .collect::<Result<_, QiError>>()?,
            ),
            _ => return Err(want("an object or an array of [key, value] pairs")),
        },
        Signature::Tuple {
            elements,
            annotation,
        } => match j {
            Json::Array(a) if a.len() == elements.len() => Value::Tuple(
                a.iter()
                    .zip(elements)
                    .enumerate()
                    .map(|(i, (x, e))| json_to_value_at(x, e, &format!("{path}[{i}]")))
                    .collect::<Result<_, _>>()?,
            ),
            Json::Array(a) => {
                return Err(err(
                    sig,
                    path,
                    format!("expected {} elements, found {}", elements.len(), a.len()),
                ))
            }
            Json::Object(o) => {
                let fields = annotation
                    .as_ref()
                    .filter(|a| a.fields.len() == elements.len())
                    .ok_or_else(|| want("an array (the tuple has no field names)"))?;
                Value::Tuple(
                    fields
                        .fields
                        .iter()
                        .zip(elements)
                        .map(|(f, e)| {
                            let x = o
                                .get(f)
                                .ok_or_else(|| err(sig, path, format!("missing field {f:?}")))?;
                            json_to_value_at(x, e, &format!("{path}.{f}"))
                        })
                        .collect::<Result<_, _>>()?,
                )
            }
            _ => return Err(want("an array")),
        },
        Signature::Optional(e) => match j {
            Json::Null => Value::Optional(None),
            x => Value::Optional(Some(Box::new(json_to_value_at(x, e, path)?))),
        },
        Signature::Dynamic => {
            let v = infer(j, path)?;
            Value::dynamic(v)
        }
        Signature::Object | Signature::Unknown => {
            return Err(err(sig, path, "objects cannot be built from JSON"))
        }
    })
}

fn infer(j: &Json, path: &str) -> Result<Value, QiError> {
    Ok(match j {
        Json::Null => Value::Void,
        Json::Bool(b) => Value::Bool(*b),
        Json::Number(n) => {
            if let Some(i) = n.as_i64() {
                match i32::try_from(i) {
                    Ok(x) => Value::Int32(x),
                    Err(_) => Value::Int64(i),
                }
            } else if let Some(u) = n.as_u64() {
                Value::UInt64(u)
            } else {
                Value::Double(n.as_f64().unwrap_or(f64::NAN))
            }
        }
        Json::String(s) => Value::String(s.clone()),
        Json::Array(a) => {
            let items: Vec<Value> = a
                .iter()
                .enumerate()
                .map(|(i, x)| infer(x, &format!("{path}[{i}]")))
                .collect::<Result<_, _>>()?;
            homogenize_list(items)
        }
        Json::Object(o) => {
            let items: Vec<(Value, Value)> = o
                .iter()
                .map(|(k, x)| Ok((Value::String(k.clone()), infer(x, &format!("{path}.{k}"))?)))
                .collect::<Result<_, QiError>>()?;
            let sigs: Vec<Signature> = items.iter().map(|p| p.1.signature()).collect();
            if !sigs.is_empty() && sigs.iter().all(|s| *s == sigs[0]) {
                Value::Map(items)
            } else {
                Value::Map(
                    items
                        .into_iter()
                        .map(|(k, v)| (k, Value::dynamic(v)))
                        .collect(),
                )
            }
        }
    })
}

/// A list whose elements all have the same signature stays as is; integers
/// mixed with floats become doubles; anything else is wrapped as dynamics.
fn homogenize_list(items: Vec<Value>) -> Value {
    let sigs: Vec<Signature> = items.iter().map(Value::signature).collect();
    if sigs.is_empty() || sigs.iter().all(|s| *s == sigs[0]) {
        return Value::List(items);
    }
    if items.iter().all(|v| {
        matches!(
            v,
            Value::Int32(_) | Value::Int64(_) | Value::UInt64(_) | Value::Double(_)
        )
    }) {
        return Value::List(
            items
                .iter()
                .map(|v| Value::Double(v.as_f64().unwrap_or(f64::NAN)))
                .collect(),
        );
    }
    Value::List(items.into_iter().map(Value::dynamic).collect())
}

/// Converts a value to JSON (see the module table). Non-finite floats become
/// `null`; dynamic wrappers disappear.
pub fn value_to_json(v: &Value) -> Json {
    match v {
        Value::Void => Json::Null,
        Value::Bool(b) => Json::Bool(*b),
        Value::Int8(x) => Json::from(*x),
        Value::UInt8(x) => Json::from(*x),
        Value::Int16(x) => Json::from(*x),
        Value::UInt16(x) => Json::from(*x),
        Value::Int32(x) => Json::from(*x),
        Value::UInt32(x) => Json::from(*x),
        Value::Int64(x) => Json::from(*x),
        Value::UInt64(x) => Json::from(*x),
        Value::Float(x) => {
            serde_json::Number::from_f64(f64::from(*x)).map_or(Json::Null, Json::Number)
        }
        Value::Double(x) => serde_json::Number::from_f64(*x).map_or(Json::Null, Json::Number),
        Value::String(s) => Json::String(s.clone()),
        Value::Raw(b) => Json::Array(b.iter().map(|x| Json::from(*x)).collect()),
        Value::List(items) | Value::Tuple(items) => {
            Json::Array(items.iter().map(value_to_json).collect())
        }
        Value::Map(pairs) => {
            if pairs.iter().all(|(k, _)| k.as_str().is_some()) {
                Json::Object(
                    pairs
                        .iter()
                        .map(|(k, v)| {
                            (k.as_str().unwrap_or_default().to_string(), value_to_json(v))
                        })
                        .collect(),
                )
            } else {
                Json::Array(
                    pairs
                        .iter()
                        .map(|(k, v)| Json::Array(vec![value_to_json(k), value_to_json(v)]))
                        .collect(),
                )
            }
        }
        Value::Optional(None) => Json::Null,
        Value::Optional(Some(x)) => value_to_json(x),
        Value::Dynamic(_, x) => value_to_json(x),
        Value::Object(o) => serde_json::json!({
            "service": o.service,
            "object": o.object,
            "methods": o.meta.method_names(),
        }),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn converts_by_signature() {
        let s = Signature::parse("([s][[f]][f]b)").unwrap();
        let v = json_to_value(&json!([["HeadYaw"], [[0.5]], [1.0], true]), &s).unwrap();
        assert!(v.conforms(&s).is_ok());
        assert_eq!(
            value_to_json(&v),
            json!([["HeadYaw"], [[0.5]], [1.0], true])
        );
        assert!(json_to_value(&json!(300), &Signature::UInt8).is_err());
        assert!(json_to_value(&json!("x"), &Signature::Int32).is_err());
        let d = json_to_value(&json!([1, 2.5]), &Signature::Dynamic).unwrap();
        assert_eq!(d.signature(), Signature::Dynamic);
        if let Value::Dynamic(s, _) = &d {
            assert_eq!(s.to_string(), "[d]");
        }
    }
}
