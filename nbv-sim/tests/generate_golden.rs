//! Pins the scene generator's output: the TOML text and the mesh files of
//! seeds 0..40 under the default parameters, and of seeds 0..10 under
//! parameters that force every clutter family, hash to the values recorded
//! here. Guards against a refactor (or a change of the draw order) silently
//! changing the generated scenes: the same seed and parameters must give
//! the same bytes.

use nbv_sim::{generate, GeneratorParams};

/// FNV-1a, 64 bit: a fixed, dependency-free hash of the files' bytes.
fn fnv1a(h: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *h ^= u64::from(*b);
        *h = h.wrapping_mul(0x0100_0000_01b3);
    }
}

/// Hash of everything [`nbv_sim::GeneratedScene::write`] writes for `seed`
/// (the scene file, then each mesh file in name order), plus the POI objects.
fn scene_hash(params: &GeneratorParams, seed: u64, dir: &std::path::Path) -> u64 {
    let mut g = generate(params, seed).unwrap_or_else(|e| panic!("seed {seed}: {e}"));
    let mut h = 0xcbf2_9ce4_8422_2325_u64;
    fnv1a(&mut h, g.to_toml().as_bytes());
    let sub = dir.join(format!("s{seed}"));
    g.write(&sub).expect("write");
    let mut meshes: Vec<_> = std::fs::read_dir(sub.join("meshes"))
        .expect("meshes dir")
        .map(|e| e.expect("entry").path())
        .collect();
    meshes.sort();
    for m in meshes {
        fnv1a(&mut h, m.file_name().expect("name").as_encoded_bytes());
        fnv1a(&mut h, &std::fs::read(&m).expect("read mesh"));
    }
    for name in &g.poi_objects {
        fnv1a(&mut h, name.as_bytes());
    }
    h
}

fn hashes(params: &GeneratorParams, seeds: std::ops::Range<u64>, tag: &str) -> Vec<u64> {
    let dir = std::env::temp_dir().join(format!("nbv_gen_golden_{tag}_{}", std::process::id()));
    let out = seeds.map(|s| scene_hash(params, s, &dir)).collect();
    let _ = std::fs::remove_dir_all(&dir);
    out
}

/// Parameters that place at least one object of every clutter family.
fn crowded() -> GeneratorParams {
    GeneratorParams {
        arena_width: [4.5, 5.0],
        arena_depth: [3.5, 4.0],
        openings: [1, 2],
        panels: [1, 2],
        benches: [1, 2],
        tables: [1, 1],
        screens: [1, 1],
        ..GeneratorParams::default()
    }
}

#[test]
fn default_scenes_are_byte_identical_to_the_recorded_ones() {
    let got = hashes(&GeneratorParams::default(), 0..40, "default");
    assert_eq!(got, DEFAULT_HASHES);
}

#[test]
fn crowded_scenes_are_byte_identical_to_the_recorded_ones() {
    let got = hashes(&crowded(), 0..10, "crowded");
    assert_eq!(got, CROWDED_HASHES);
}

/// Recorded from the generator as it was before its split into a module
/// directory (the same draws in the same order).
const DEFAULT_HASHES: [u64; 40] = [
    0xfd22610afedbcb31,
    0xe11390d1792d1aca,
    0x0da90ebd4894324b,
    0xb56e455869fc016e,
    0x447409f6603199b3,
    0x30b3062e5fee0e79,
    0x52a49069814717ec,
    0x194a46fb3a2f0b5e,
    0xa1b4ab508a780525,
    0x7638292fc07fa7e5,
    0x0b3e43bccd351a2a,
    0x724cf5e739e7c923,
    0xd36b46c0bdde73d5,
    0x056e0a49d6f5376c,
    0xfc17c9b762bf424c,
    0xe3ba52852dfa25b5,
    0xbe0283d9cdb1bf16,
    0x09ac68b1f8a0f5c5,
    0xfc87a0dfb3f14413,
    0xdc7572b11052198a,
    0x8c426fbd92b65fee,
    0x73886cd8a3fba057,
    0x7f990e2a0a082f77,
    0x09817afd971839fd,
    0x8848fb20d0b6fd46,
    0xdf08a5df2a761474,
    0x494b6a8f08ec4061,
    0x9fc7c1fb46d32c4c,
    0xe8bc18510f0fe36c,
    0x841f88be3ff0c5af,
    0x509956500a535d9c,
    0x78ae1cbb8ce8313d,
    0x60125d6a7f24bf7c,
    0x46af64536d78ae7f,
    0xe2c5d48fb75ef109,
    0x6066f8277ab6c14d,
    0xacf9072822142d89,
    0xb27ea7a664eea5cd,
    0xd05521f1504ab260,
    0x068edf7cfec59bcd,
];

/// As [`DEFAULT_HASHES`], for [`crowded`].
const CROWDED_HASHES: [u64; 10] = [
    0xf58c908d23caf568,
    0x1f31d0d6a64565af,
    0xf36251ceb50b1deb,
    0x9172492ac5cabba9,
    0x0fd736e17c8bb07a,
    0x8d45645be3a63bae,
    0x119f98bf5a708d39,
    0x90327ff2426b56f1,
    0x66a8ad1e70f7a9f7,
    0x2393f26f85edcc79,
];
