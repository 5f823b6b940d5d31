//! Fuzzes the qi message framing and the signature-driven value decoder.
//!
//! Run with `cargo +nightly fuzz run qi_decode` from `nbv-qi/` (the stable
//! property test `nbv-qi/tests/qi_decode_fuzz.rs` covers the same entry
//! points, with an allocation bound).
#![no_main]

use libfuzzer_sys::fuzz_target;
use nbv_qi::meta::META_OBJECT_SIGNATURE;
use nbv_qi::{Message, Signature, Value};

const SIGNATURES: &[&str] = &[
    "m",
    "{sm}",
    META_OBJECT_SIGNATURE,
    "(sIsI[s]ss)<ServiceInfo,name,serviceId,machineId,processId,endpoints,sessionId,objectUid>",
    "[m]",
    "[[v]]",
    "[(vv)]",
    "{i[d]}",
    "+[s]",
    "o",
];

fuzz_target!(|data: &[u8]| {
    // framing: one message from the front, and a blocking read
    if let Ok(Some((m, used))) = Message::decode(data, 1 << 20) {
        assert!(used <= data.len());
        assert_eq!(m.body.len(), m.header.size as usize);
        // a decoded message re-encodes to the same bytes
        assert_eq!(&m.to_bytes()[..], &data[..used]);
    }
    let _ = Message::read_from(&mut &data[..], 1 << 20);
    // values of the signatures the client decodes from a peer
    for s in SIGNATURES {
        if let Ok(sig) = Signature::parse(s) {
            let _ = Value::from_bytes(data, &sig);
        }
    }
    // a signature taken from the input, then a value of it; a decoded value
    // re-encodes to the same bytes
    let split = data.first().map_or(0, |b| (*b as usize).min(data.len()));
    if let Ok(text) = std::str::from_utf8(&data[..split]) {
        if let Ok(sig) = Signature::parse(text) {
            assert_eq!(Signature::parse(&sig.to_string()).ok(), Some(sig.clone()));
            if let Ok(v) = Value::from_bytes(&data[split..], &sig) {
                if let Ok(b) = v.to_bytes(&sig) {
                    assert_eq!(&b[..], &data[split..]);
                }
            }
        }
    }
});
