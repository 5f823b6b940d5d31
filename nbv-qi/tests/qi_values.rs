//! Every qi value kind, in both directions, against the real libqi (the
//! fake NAOqi of `tests/fake_naoqi`).
#![allow(clippy::unwrap_used)]

#[path = "fake_naoqi/mod.rs"]
mod fake;

use nbv_qi::{ClientConfig, Session, Signature, Value};

fn session(test: &str) -> Option<(fake::FakeNaoqi, Session)> {
    let f = fake::FakeNaoqi::start(test)?;
    let s = Session::connect(&f.url, ClientConfig::default()).expect("connect to the fake NAOqi");
    Some((f, s))
}

fn s(x: &str) -> Value {
    Value::str(x)
}

#[test]
fn every_value_kind_round_trips_through_libqi() {
    let Some((_f, session)) = session("every_value_kind_round_trips_through_libqi") else {
        return;
    };
    let t = session.service("QiTest").unwrap();
    let cases: Vec<(&str, Value)> = vec![
        ("echoBool", Value::Bool(true)),
        ("echoBool", Value::Bool(false)),
        ("echoInt8", Value::Int8(-128)),
        ("echoUInt8", Value::UInt8(255)),
        ("echoInt16", Value::Int16(-32768)),
        ("echoUInt16", Value::UInt16(65535)),
        ("echoInt32", Value::Int32(i32::MIN)),
        ("echoUInt32", Value::UInt32(u32::MAX)),
        ("echoInt64", Value::Int64(i64::MIN)),
        // Python ints above i64::MAX do not convert back to L in the binding
        ("echoUInt64", Value::UInt64(i64::MAX as u64)),
        ("echoFloat", Value::Float(-0.15625)),
        ("echoDouble", Value::Double(std::f64::consts::PI)),
        ("echoString", s("grüße, NAO")),
        ("echoString", s("")),
        ("echoRaw", Value::Raw(vec![0, 1, 2, 0xfe, 0xff])),
        (
            "echoListInt",
            Value::List(vec![Value::Int32(3), Value::Int32(-1)]),
        ),
        ("echoListInt", Value::List(vec![])),
        (
            "echoListString",
            Value::List(vec![s("HeadYaw"), s("HeadPitch")]),
        ),
        (
            "echoMap",
            Value::Map(vec![(s("a"), Value::Int32(1)), (s("b"), Value::Int32(-7))]),
        ),
        (
            "echoMapIntList",
            Value::Map(vec![(
                Value::Int32(5),
                Value::List(vec![Value::Double(0.25), Value::Double(-1.0)]),
            )]),
        ),
        (
            "echoTuple",
            Value::Tuple(vec![Value::Int32(9), s("nine"), Value::Double(9.5)]),
        ),
        (
            "echoStruct",
            Value::Tuple(vec![s("steps"), Value::UInt32(12)]),
        ),
        (
            "echoOptional",
            Value::Optional(Some(Box::new(Value::Int32(-3)))),
        ),
        ("echoOptional", Value::Optional(None)),
        (
            "echoOptionalString",
            Value::Optional(Some(Box::new(s("x")))),
        ),
        ("echoOptionalString", Value::Optional(None)),
        (
            "echoNested",
            Value::List(vec![Value::Map(vec![(
                s("k"),
                Value::Tuple(vec![
                    Value::Int32(1),
                    Value::List(vec![Value::Float(0.5), Value::Float(2.0)]),
                ]),
            )])]),
        ),
    ];
    for (method, v) in cases {
        let got = t
            .call(method, std::slice::from_ref(&v))
            .unwrap_or_else(|e| panic!("{method}: {e}"));
        assert_eq!(got, v, "{method} round trip");
    }
}

#[test]
fn dynamic_values_keep_their_signature() {
    let Some((_f, session)) = session("dynamic_values_keep_their_signature") else {
        return;
    };
    let t = session.service("QiTest").unwrap();
    let cases = vec![
        Value::dynamic(Value::Int32(-5)),
        Value::dynamic(s("dyn")),
        Value::dynamic(Value::Double(1.25)),
        Value::dynamic(Value::Bool(true)),
        Value::dynamic(Value::List(vec![s("a"), s("b")])),
        Value::dynamic(Value::List(vec![Value::List(vec![Value::Float(0.5)])])),
        Value::dynamic(Value::Map(vec![(s("x"), Value::Double(1.0))])),
        Value::dynamic(Value::Tuple(vec![Value::Int32(1), s("one")])),
    ];
    for v in cases {
        let got = t.call("echoDynamic", std::slice::from_ref(&v)).unwrap();
        // Python turns the value into a Python object and back: libqi then
        // chooses the signature, so compare the payload, not the wrapper.
        let (Value::Dynamic(_, want), Value::Dynamic(gs, g)) = (&v, &got) else {
            panic!("echoDynamic returned {got:?}");
        };
        assert_eq!(g.unwrap_dynamic().as_f64(), want.as_f64(), "{v:?} -> {gs}");
        match want.as_ref() {
            Value::String(x) => assert_eq!(g.as_str(), Some(x.as_str())),
            Value::Bool(b) => assert_eq!(g.as_bool(), Some(*b)),
            Value::List(items) | Value::Tuple(items) => {
                assert_eq!(g.as_slice().map(<[Value]>::len), Some(items.len()), "{gs}")
            }
            Value::Map(m) => {
                let Value::Map(gm) = g.unwrap_dynamic() else {
                    panic!("{gs}")
                };
                assert_eq!(gm.len(), m.len());
                assert_eq!(gm[0].0.as_str(), Some("x"));
                assert_eq!(gm[0].1.as_f64(), Some(1.0));
            }
            _ => {}
        }
    }
    // the server sees the Python types the signature implies
    let ty = |v: Value| t.call("typeOfDynamic", &[Value::dynamic(v)]).unwrap();
    assert_eq!(ty(Value::Int32(1)).as_str(), Some("int"));
    assert_eq!(ty(Value::Double(1.0)).as_str(), Some("float"));
    assert_eq!(ty(s("a")).as_str(), Some("str"));
    assert_eq!(
        ty(Value::List(vec![Value::Int32(1)])).as_str(),
        Some("list")
    );
    assert_eq!(
        ty(Value::Map(vec![(s("a"), Value::Int32(1))])).as_str(),
        Some("dict")
    );
}

fn constants() -> Value {
    Value::Tuple(vec![
        Value::Bool(true),
        Value::Int8(-128),
        Value::UInt8(255),
        Value::Int16(-32768),
        Value::UInt16(65535),
        Value::Int32(i32::MIN),
        Value::UInt32(u32::MAX),
        Value::Int64(i64::MIN),
        Value::UInt64(i64::MAX as u64),
        Value::Float(0.5),
        Value::Double(-2.25),
        s("naö"),
        Value::Raw(vec![0, 1, 0xfe, 0xff]),
        Value::List(vec![Value::Int32(1), Value::Int32(-2), Value::Int32(3)]),
        Value::Map(vec![(s("a"), Value::Int32(1)), (s("b"), Value::Int32(-2))]),
        Value::Tuple(vec![Value::Int32(7), s("seven")]),
        Value::Optional(Some(Box::new(Value::Int32(42)))),
        Value::Optional(None),
        Value::List(vec![
            Value::List(vec![Value::Double(1.5)]),
            Value::List(vec![]),
            Value::List(vec![Value::Double(2.5), Value::Double(3.5)]),
        ]),
    ])
}

#[test]
fn fixed_values_decode_and_encode_independently() {
    let Some((_f, session)) = session("fixed_values_decode_and_encode_independently") else {
        return;
    };
    let t = session.service("QiTest").unwrap();
    // server -> client: libqi encodes Python constants, we decode
    let got = t.call("constants", &[]).unwrap();
    assert_eq!(got, constants());
    let m = t.resolve("constants", &[]).unwrap();
    assert_eq!(
        m.returns,
        Signature::parse("(bcCwWiIlLfdsr[i]{si}(is)+i+s[[d]])").unwrap()
    );
    // client -> server: we encode, libqi decodes and Python compares
    let diff = t.call("checkConstants", &[constants()]).unwrap();
    assert_eq!(diff.as_str(), Some(""), "server saw: {diff:?}");
    // and a deliberately different value is noticed (the check can fail)
    let Value::Tuple(mut c) = constants() else {
        unreachable!()
    };
    c[5] = Value::Int32(0);
    let diff = t.call("checkConstants", &[Value::Tuple(c)]).unwrap();
    assert!(
        diff.as_str().is_some_and(|d| d.contains("field 5")),
        "{diff:?}"
    );
}

#[test]
fn void_and_object_values() {
    let Some((_f, session)) = session("void_and_object_values") else {
        return;
    };
    let t = session.service("QiTest").unwrap();
    assert_eq!(t.call("nothing", &[]).unwrap(), Value::Void);
    let Value::Object(o) = t.call("getObject", &[]).unwrap() else {
        panic!("getObject did not return an object");
    };
    assert!(
        o.meta.method_names().contains(&"ping"),
        "{:?}",
        o.meta.method_names()
    );
    let ping = o.meta.methods_named("ping").next().unwrap();
    assert_eq!(ping.parameters_signature, "(s)");
    assert_eq!(ping.return_signature, "s");
    assert!(
        o.object > 1,
        "a returned object gets its own object id, got {}",
        o.object
    );
}
