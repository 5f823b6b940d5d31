//! Property test of the qi decoders against hostile bytes (the stable-Rust
//! companion of the cargo-fuzz target in `nbv-qi/fuzz`): random and mutated
//! messages and payloads never panic, and decoding allocates at most a
//! linear amount of memory in the input size, whatever the length fields say.
#![allow(clippy::unwrap_used)]

use nbv_qi::meta::META_OBJECT_SIGNATURE;
use nbv_qi::{Message, Signature, Value};
use proptest::prelude::*;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

/// Counts live heap bytes and their peak, per thread-agnostic totals.
struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), Ordering::SeqCst) + l.size();
            PEAK.fetch_max(now, Ordering::SeqCst);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        LIVE.fetch_sub(l.size(), Ordering::SeqCst);
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// Serializes the tests of this file: the allocation counters are global.
static SERIAL: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// Signatures the decoder is driven with.
fn signatures() -> Vec<Signature> {
    [
        "m",
        "{sm}",
        META_OBJECT_SIGNATURE,
        "(sIsI[s]ss)<ServiceInfo,name,serviceId,machineId,processId,endpoints,sessionId,objectUid>",
        "[m]",
        "[[v]]",
        "[()]",
        "[(vv)]",
        "{i[d]}",
        "+[s]",
        "r",
        "o",
        "(bcCwWiIlLfdsr[i]{si}(is)+i+s[[d]])",
    ]
    .iter()
    .map(|s| Signature::parse(s).unwrap())
    .collect()
}

/// Decodes `data` every way the client would; returns the peak extra heap bytes.
fn decode_all(data: &[u8], sigs: &[Signature]) -> usize {
    let base = LIVE.load(Ordering::SeqCst);
    PEAK.store(base, Ordering::SeqCst);
    let _ = Message::decode(data, 1 << 20);
    let _ = Message::read_from(&mut &data[..], u32::MAX);
    for s in sigs {
        let _ = Value::from_bytes(data, s);
    }
    // the input as a signature text, then the rest as a value of it
    if let Some(split) = data.first().map(|b| (*b as usize).min(data.len())) {
        if let Ok(text) = std::str::from_utf8(&data[..split]) {
            if let Ok(s) = Signature::parse(text) {
                let _ = Value::from_bytes(&data[split..], &s);
            }
        }
    }
    PEAK.load(Ordering::SeqCst).saturating_sub(base)
}

/// Allowed peak: a few hundred bytes per input byte (a `Value` is 40 bytes
/// and each list element may carry a `Vec` header) plus a constant.
fn bound(n: usize) -> usize {
    400 * n + (256 << 10)
}

/// Valid payloads to mutate: what libqi really sends.
fn seeds() -> Vec<(Vec<u8>, usize)> {
    let mut v = Vec::new();
    let caps = Value::Map(vec![
        (
            Value::str("ClientServerSocket"),
            Value::dynamic(Value::Bool(true)),
        ),
        (
            Value::str("__qi_auth_state"),
            Value::dynamic(Value::UInt32(3)),
        ),
    ]);
    v.push((
        caps.to_bytes(&Signature::parse("{sm}").unwrap()).unwrap(),
        1,
    ));
    let nested = Value::dynamic(Value::List(vec![Value::Map(vec![(
        Value::str("k"),
        Value::Tuple(vec![Value::Int32(1), Value::List(vec![Value::Float(0.5)])]),
    )])]));
    v.push((nested.to_bytes(&Signature::Dynamic).unwrap(), 0));
    let msg = Message::new(
        3,
        nbv_qi::MessageType::Reply,
        0,
        (1, 1, 100),
        v[1].0.clone(),
    )
    .unwrap();
    v.push((msg.to_bytes(), 0));
    v
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic_and_stay_bounded(data in proptest::collection::vec(any::<u8>(), 0..512)) {
        let _g = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
        let sigs = signatures();
        let peak = decode_all(&data, &sigs);
        prop_assert!(peak <= bound(data.len()), "peak {} for {} bytes", peak, data.len());
    }

    #[test]
    fn mutated_valid_payloads_never_panic_and_stay_bounded(
        which in 0usize..3,
        edits in proptest::collection::vec((any::<usize>(), any::<u8>()), 1..8),
        big in any::<bool>(),
    ) {
        let _g = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
        let sigs = signatures();
        let (mut data, _) = seeds().swap_remove(which);
        for (pos, b) in edits {
            let i = pos % data.len();
            data[i] = b;
        }
        if big {
            // a hostile length field: 0xffffffff at a random count position
            let i = (data.len() / 2).min(data.len().saturating_sub(4));
            data[i..i + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        }
        let peak = decode_all(&data, &sigs);
        prop_assert!(peak <= bound(data.len()), "peak {} for {} bytes", peak, data.len());
    }
}

#[test]
fn huge_counts_and_voids_are_refused_cheaply() {
    let _g = SERIAL.lock().unwrap_or_else(|p| p.into_inner());
    let sigs = signatures();
    // list of 2^32-1 lists of voids in 4 bytes, and the quadratic attack:
    // a list whose elements are wide tuples of voids
    let mut cases: Vec<Vec<u8>> = vec![u32::MAX.to_le_bytes().to_vec()];
    let wide = format!("[({})]", "v".repeat(30));
    let mut quad = Vec::new();
    quad.extend_from_slice(&(wide.len() as u32).to_le_bytes());
    quad.extend_from_slice(wide.as_bytes());
    quad.extend_from_slice(&60_000u32.to_le_bytes());
    quad.extend(std::iter::repeat_n(0u8, 60_000));
    cases.push(quad.clone());
    for c in &cases {
        let peak = decode_all(c, &sigs);
        assert!(peak <= bound(c.len()), "peak {peak} for {} bytes", c.len());
    }
    assert!(Value::from_bytes(&quad, &Signature::Dynamic).is_err());
    // and the header's size field is checked against the limit
    let mut h = Message::new(1, nbv_qi::MessageType::Reply, 0, (0, 0, 0), vec![])
        .unwrap()
        .to_bytes();
    h[8..12].copy_from_slice(&u32::MAX.to_le_bytes());
    assert!(Message::decode(&h, 1 << 20).is_err());
    let peak = decode_all(&h, &sigs);
    assert!(peak <= bound(h.len()), "peak {peak}");
}
