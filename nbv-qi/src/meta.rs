//! Meta-objects: the description of a remote object's methods, signals and
//! properties that action 2 (`metaObject`) returns, and the overload
//! resolution that turns `Service.method(args)` into an action id.

use super::error::QiError;
use super::signature::Signature;
use super::value::Value;
use std::sync::OnceLock;

/// libqi's signature of `qi::MetaObject`.
pub const META_OBJECT_SIGNATURE: &str = "({I(Issss[(ss)<MetaMethodParameter,name,description>]s)<MetaMethod,uid,returnSignature,name,parametersSignature,description,parameters,returnDescription>}{I(Iss)<MetaSignal,uid,name,signature>}{I(Iss)<MetaProperty,uid,name,signature>}s)<MetaObject,methods,signals,properties,description>";

/// The parsed [`META_OBJECT_SIGNATURE`].
pub fn meta_object_signature() -> Signature {
    static SIG: OnceLock<Signature> = OnceLock::new();
    SIG.get_or_init(|| {
        // The constant is a valid signature (checked by a unit test); fall
        // back to void rather than panic should it ever be edited badly.
        Signature::parse(META_OBJECT_SIGNATURE).unwrap_or(Signature::Void)
    })
    .clone()
}

/// One method of a meta-object.
#[derive(Debug, Clone, PartialEq)]
pub struct MetaMethod {
    /// Action id (user methods start at 100).
    pub uid: u32,
    /// Return signature text.
    pub return_signature: String,
    /// Method name (overloads share it).
    pub name: String,
    /// Parameter signature text, a tuple such as `(sfb)`.
    pub parameters_signature: String,
    /// Documentation.
    pub description: String,
    /// Parameter names and descriptions.
    pub parameters: Vec<(String, String)>,
    /// Documentation of the return value.
    pub return_description: String,
    /// The parsed parameter signature.
    pub params: Signature,
    /// The parsed return signature.
    pub returns: Signature,
}

impl MetaMethod {
    /// Number of parameters, or `None` for "any arguments" (`m` or `#m`).
    pub fn arity(&self) -> Option<usize> {
        match &self.params {
            Signature::Tuple { elements, .. } => Some(elements.len()),
            _ => None,
        }
    }
}

/// One signal of a meta-object.
#[derive(Debug, Clone, PartialEq)]
pub struct MetaSignal {
    /// Event id.
    pub uid: u32,
    /// Signal name.
    pub name: String,
    /// Signature of the values it carries.
    pub signature: String,
}

/// One property of a meta-object.
#[derive(Debug, Clone, PartialEq)]
pub struct MetaProperty {
    /// Property id.
    pub uid: u32,
    /// Property name.
    pub name: String,
    /// Signature of its value.
    pub signature: String,
}

/// A remote object's interface.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct MetaObject {
    /// Methods in ascending uid order.
    pub methods: Vec<MetaMethod>,
    /// Signals in ascending uid order.
    pub signals: Vec<MetaSignal>,
    /// Properties in ascending uid order.
    pub properties: Vec<MetaProperty>,
    /// Documentation of the object.
    pub description: String,
}

fn field<'a>(v: &'a [Value], i: usize, what: &str) -> Result<&'a Value, QiError> {
    v.get(i).ok_or_else(|| QiError::Protocol {
        reason: format!("meta-object {what} lacks field {i}"),
    })
}

fn u32_of(v: &Value, what: &str) -> Result<u32, QiError> {
    match v.unwrap_dynamic() {
        Value::UInt32(x) => Ok(*x),
        other => Err(QiError::Protocol {
            reason: format!(
                "meta-object {what} is {} instead of uint32",
                other.kind_name()
            ),
        }),
    }
}

fn str_of(v: &Value, what: &str) -> Result<String, QiError> {
    v.as_str()
        .map(str::to_string)
        .ok_or_else(|| QiError::Protocol {
            reason: format!("meta-object {what} is {} instead of string", v.kind_name()),
        })
}

fn tuple_of<'a>(v: &'a Value, what: &str) -> Result<&'a [Value], QiError> {
    match v.unwrap_dynamic() {
        Value::Tuple(t) => Ok(t),
        other => Err(QiError::Protocol {
            reason: format!(
                "meta-object {what} is {} instead of tuple",
                other.kind_name()
            ),
        }),
    }
}

fn map_of<'a>(v: &'a Value, what: &str) -> Result<&'a [(Value, Value)], QiError> {
    match v.unwrap_dynamic() {
        Value::Map(m) => Ok(m),
        other => Err(QiError::Protocol {
            reason: format!("meta-object {what} is {} instead of map", other.kind_name()),
        }),
    }
}

impl MetaObject {
    /// Reads a meta-object from its decoded [`META_OBJECT_SIGNATURE`] value.
    pub fn from_value(v: &Value) -> Result<Self, QiError> {
        let t = tuple_of(v, "")?;
        let mut methods = Vec::new();
        for (_, m) in map_of(field(t, 0, "")?, "methods")? {
            let f = tuple_of(m, "method")?;
            let name = str_of(field(f, 2, "method")?, "method name")?;
            let parameters_signature = str_of(field(f, 3, "method")?, "parameter signature")?;
            let return_signature = str_of(field(f, 1, "method")?, "return signature")?;
            let mut parameters = Vec::new();
            if let Value::List(ps) = field(f, 5, "method")?.unwrap_dynamic() {
                for p in ps {
                    let pt = tuple_of(p, "method parameter")?;
                    parameters.push((
                        str_of(field(pt, 0, "parameter")?, "parameter name")?,
                        str_of(field(pt, 1, "parameter")?, "parameter description")?,
                    ));
                }
            }
            methods.push(MetaMethod {
                uid: u32_of(field(f, 0, "method")?, "method uid")?,
                params: Signature::parse_params(&parameters_signature)?,
                returns: Signature::parse(&return_signature)?,
                return_signature,
                name,
                parameters_signature,
                description: str_of(field(f, 4, "method")?, "method description")?,
                parameters,
                return_description: str_of(field(f, 6, "method")?, "return description")?,
            });
        }
        let mut signals = Vec::new();
        for (_, s) in map_of(field(t, 1, "")?, "signals")? {
            let f = tuple_of(s, "signal")?;
            signals.push(MetaSignal {
                uid: u32_of(field(f, 0, "signal")?, "signal uid")?,
                name: str_of(field(f, 1, "signal")?, "signal name")?,
                signature: str_of(field(f, 2, "signal")?, "signal signature")?,
            });
        }
        let mut properties = Vec::new();
        for (_, s) in map_of(field(t, 2, "")?, "properties")? {
            let f = tuple_of(s, "property")?;
            properties.push(MetaProperty {
                uid: u32_of(field(f, 0, "property")?, "property uid")?,
                name: str_of(field(f, 1, "property")?, "property name")?,
                signature: str_of(field(f, 2, "property")?, "property signature")?,
            });
        }
        Ok(MetaObject {
            methods,
            signals,
            properties,
            description: str_of(field(t, 3, "")?, "description")?,
        })
    }

    /// The value form (for sending an object reference back).
    pub fn to_value(&self) -> Value {
        let s = |x: &str| Value::String(x.to_string());
        Value::Tuple(vec![
            Value::Map(
                self.methods
                    .iter()
                    .map(|m| {
                        (
                            Value::UInt32(m.uid),
                            Value::Tuple(vec![
                                Value::UInt32(m.uid),
                                s(&m.return_signature),
                                s(&m.name),
                                s(&m.parameters_signature),
                                s(&m.description),
                                Value::List(
                                    m.parameters
                                        .iter()
                                        .map(|(a, b)| Value::Tuple(vec![s(a), s(b)]))
                                        .collect(),
                                ),
                                s(&m.return_description),
                            ]),
                        )
                    })
                    .collect(),
            ),
            Value::Map(
                self.signals
                    .iter()
                    .map(|x| {
                        (
                            Value::UInt32(x.uid),
                            Value::Tuple(vec![Value::UInt32(x.uid), s(&x.name), s(&x.signature)]),
                        )
                    })
                    .collect(),
            ),
            Value::Map(
                self.properties
                    .iter()
                    .map(|x| {
                        (
                            Value::UInt32(x.uid),
                            Value::Tuple(vec![Value::UInt32(x.uid), s(&x.name), s(&x.signature)]),
                        )
                    })
                    .collect(),
            ),
            s(&self.description),
        ])
    }

    /// All overloads named `name`.
    pub fn methods_named<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a MetaMethod> + 'a {
        self.methods.iter().filter(move |m| m.name == name)
    }

    /// The distinct method names, sorted.
    pub fn method_names(&self) -> Vec<&str> {
        let mut v: Vec<&str> = self.methods.iter().map(|m| m.name.as_str()).collect();
        v.sort_unstable();
        v.dedup();
        v
    }

    /// Picks the overload of `name` that accepts `args`: first those whose
    /// parameter count matches, in uid order, the first whose signature the
    /// arguments conform to (see [`Value::encode`] for the numeric
    /// conversions allowed); then "any arguments" methods.
    pub fn resolve(
        &self,
        service: &str,
        name: &str,
        args: &[Value],
    ) -> Result<&MetaMethod, QiError> {
        let cands: Vec<&MetaMethod> = self.methods.iter().filter(|m| m.name == name).collect();
        if cands.is_empty() {
            return Err(QiError::NoSuchMethod {
                service: service.to_string(),
                method: name.to_string(),
                available: self.method_names().join(", "),
            });
        }
        let tuple = Value::Tuple(args.to_vec());
        let mut detail = String::new();
        for m in cands.iter().filter(|m| m.arity() == Some(args.len())) {
            match tuple.conforms(&m.params) {
                Ok(()) => return Ok(m),
                Err(e) if detail.is_empty() => {
                    detail = format!("{}{}: {e}", m.name, m.parameters_signature)
                }
                Err(_) => {}
            }
        }
        for m in cands.iter().filter(|m| m.arity().is_none()) {
            if encode_args(m, args).is_ok() {
                return Ok(m);
            }
        }
        if detail.is_empty() {
            detail = format!(
                "{} arguments given, no overload takes that many",
                args.len()
            );
        }
        Err(QiError::SignatureMismatch {
            service: service.to_string(),
            method: name.to_string(),
            given: tuple.signature().to_string(),
            candidates: cands
                .iter()
                .map(|m| m.parameters_signature.as_str())
                .collect::<Vec<_>>()
                .join(" or "),
            detail,
        })
    }
}

/// Serializes `args` as the payload of a call to `m`.
pub fn encode_args(m: &MetaMethod, args: &[Value]) -> Result<Vec<u8>, QiError> {
    match &m.params {
        Signature::Tuple { .. } => Value::Tuple(args.to_vec()).to_bytes(&m.params),
        // "any arguments": libqi sends them as a list of dynamics
        Signature::Dynamic | Signature::VarArgs(_) => {
            Value::List(args.iter().cloned().map(Value::dynamic).collect())
                .to_bytes(&Signature::VarArgs(Box::new(Signature::Dynamic)))
        }
        other => Value::Tuple(args.to_vec()).to_bytes(&Signature::tuple(vec![other.clone()])),
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::*;

    #[test]
    fn meta_object_signature_parses() {
        assert_eq!(meta_object_signature().to_string(), META_OBJECT_SIGNATURE);
    }
}
