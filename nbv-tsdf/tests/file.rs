//! Saving and loading a TSDF volume (module `nbv_tsdf::file`): round trips
//! of random maps and of a fused depth frame, and every kind of bad file is
//! a typed error naming the file.

use nbv_core::nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use nbv_core::{Aabb, CameraIntrinsics, DepthFrame, DepthImage, Fusion};
use nbv_tsdf::{TsdfConfig, TsdfError, TsdfVolume, Voxel};
use proptest::prelude::*;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("nbv-tsdf-file-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

fn config(voxel: f64) -> TsdfConfig {
    TsdfConfig::with_bounds(
        Aabb {
            min: Point3::new(-0.4, -0.3, 0.0),
            max: Point3::new(0.5, 0.3, 0.3),
        },
        voxel,
        3.0,
    )
}

/// A map fused from one frame of a fronto-parallel wall.
fn fused() -> TsdfVolume {
    let mut cfg = config(0.02);
    cfg.bounds.max.x = 1.5;
    let mut map = TsdfVolume::new(cfg).expect("config");
    let k = CameraIntrinsics::xtion().scaled(80, 60);
    let look_x = UnitQuaternion::face_towards(&Vector3::x(), &-Vector3::z());
    let pose = Isometry3::from_parts(Vector3::new(-0.3, 0.0, 0.15).into(), look_x);
    let mut image = DepthImage::zeros(k.width, k.height);
    image.data.iter_mut().for_each(|d| *d = 1.2);
    map.integrate(&DepthFrame {
        image,
        intrinsics: k,
        pose,
        stamp: 0.0,
    })
    .expect("integrate");
    map
}

fn names(e: &TsdfError, p: &Path) {
    assert!(
        e.to_string().contains(&p.display().to_string()),
        "the error names the file: {e}"
    );
}

#[test]
fn a_fused_map_round_trips() {
    let map = fused();
    assert!(map.observed_voxels() > 1000 && map.occupied_voxels() > 100);
    let p = tmp("fused.tsdf");
    map.save(&p).expect("save");
    let back = TsdfVolume::load_expecting(&p, map.config()).expect("load");
    assert!(back == map);
    assert_eq!(back.observed_voxels(), map.observed_voxels());
    let (a, b) = (map.mesh(None), back.mesh(None));
    assert_eq!(a.vertices, b.vertices);
    assert_eq!(a.triangles, b.triangles);
    // No temporary file is left beside it.
    assert!(!p.with_extension("tsdf.part").exists());
}

#[test]
fn another_voxel_size_or_config_is_refused() {
    let map = fused();
    let p = tmp("voxel.tsdf");
    map.save(&p).expect("save");
    let mut other = map.config().clone();
    other.voxel_size = 0.011;
    match TsdfVolume::load_expecting(&p, &other) {
        Err(e @ TsdfError::VoxelSizeMismatch { file, expected, .. }) => {
            assert_eq!((file, expected), (0.02, 0.011));
            names(&e, &p);
        }
        other => panic!("{other:?}"),
    }
    let mut other = map.config().clone();
    other.truncation *= 2.0;
    match TsdfVolume::load_expecting(&p, &other) {
        Err(e @ TsdfError::ConfigMismatch { field, .. }) => {
            assert_eq!(field, "truncation");
            names(&e, &p);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn wrong_version_magic_and_missing_file() {
    let p = tmp("version.tsdf");
    fused().save(&p).expect("save");
    let mut bytes = std::fs::read(&p).expect("read");
    bytes[8] = 2;
    std::fs::write(&p, &bytes).expect("write");
    match TsdfVolume::load(&p) {
        Err(
            e @ TsdfError::UnsupportedVersion {
                found: 2,
                supported: 1,
                ..
            },
        ) => names(&e, &p),
        other => panic!("{other:?}"),
    }
    let q = tmp("notes.tsdf");
    std::fs::write(&q, b"ply\nformat binary_little_endian 1.0\n").expect("write");
    match TsdfVolume::load(&q) {
        Err(e @ TsdfError::NotTsdfFile { .. }) => names(&e, &q),
        other => panic!("{other:?}"),
    }
    let r = tmp("absent.tsdf");
    match TsdfVolume::load(&r) {
        Err(e @ TsdfError::Io { .. }) => names(&e, &r),
        other => panic!("{other:?}"),
    }
}

/// A file whose checksum is right but whose content is inconsistent (as a
/// buggy writer would make): a block outside the grid, a weight above the
/// cap.
#[test]
fn consistent_checksum_inconsistent_content() {
    let p = tmp("inconsistent.tsdf");
    let mut map = TsdfVolume::new(config(0.05)).expect("config");
    map.set_voxel(
        1,
        1,
        1,
        Voxel {
            tsdf: -5,
            weight: 3,
        },
    );
    map.save(&p).expect("save");
    let bytes = std::fs::read(&p).expect("read");
    let header = 12 + 48 + 8 + 8 + 4 + 1 + 1 + 8 + 24 + 8;
    let reseal = |mut b: Vec<u8>| {
        let n = b.len() - 4;
        let crc = crc(&b[..n]);
        b[n..].copy_from_slice(&crc.to_le_bytes());
        b
    };
    let mut b = bytes.clone();
    b[header..header + 4].copy_from_slice(&u32::MAX.to_le_bytes());
    std::fs::write(&p, reseal(b)).expect("write");
    match TsdfVolume::load(&p) {
        Err(e @ TsdfError::CorruptFile { .. }) => {
            assert!(e.to_string().contains("outside the grid"), "{e}");
            names(&e, &p);
        }
        other => panic!("{other:?}"),
    }
    let mut b = bytes.clone();
    // The first weight of the block: header, coordinate, 512 i16 values.
    b[header + 4 + 1024] = 255;
    std::fs::write(&p, reseal(b)).expect("write");
    match TsdfVolume::load(&p) {
        Err(e @ TsdfError::CorruptFile { .. }) => {
            assert!(e.to_string().contains("max_weight"), "{e}");
        }
        other => panic!("{other:?}"),
    }
}

/// CRC-32 (IEEE 802.3, reflected, polynomial 0xEDB88320), bit by bit: an
/// independent implementation to reseal edited files.
fn crc(bytes: &[u8]) -> u32 {
    let mut c = !0u32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ 0xEDB8_8320
            } else {
                c >> 1
            };
        }
    }
    !c
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Any map of random voxels round trips exactly.
    #[test]
    fn random_maps_round_trip(
        voxels in prop::collection::vec((0usize..20, 0usize..14, 0usize..7, any::<i16>(), 1u8..=128), 0..300),
        voxel in prop::sample::select(vec![0.045, 0.05, 0.06]),
    ) {
        let mut map = TsdfVolume::new(config(voxel)).expect("config");
        for (i, j, k, tsdf, weight) in voxels {
            map.set_voxel(i, j, k, Voxel { tsdf, weight });
        }
        let p = tmp(&format!("random-{voxel}.tsdf"));
        map.save(&p).expect("save");
        let back = TsdfVolume::load(&p).expect("load");
        prop_assert!(back == map);
    }

    /// Changing any one byte of a saved map, or cutting the file anywhere,
    /// is an error naming the file, never a (wrong) map.
    #[test]
    fn any_corruption_or_truncation_is_an_error(at in 0.0f64..1.0, xor in 1u8..=255, cut in any::<bool>()) {
        let mut map = TsdfVolume::new(config(0.05)).expect("config");
        map.set_voxel(3, 2, 1, Voxel { tsdf: -300, weight: 7 });
        map.set_voxel(17, 9, 5, Voxel { tsdf: 900, weight: 2 });
        let p = tmp("corrupt.tsdf");
        map.save(&p).expect("save");
        let mut bytes = std::fs::read(&p).expect("read");
        let i = ((bytes.len() as f64 * at) as usize).min(bytes.len() - 1);
        if cut {
            bytes.truncate(i);
        } else {
            bytes[i] ^= xor;
        }
        let q = tmp(&format!("corrupt-{i}-{cut}.tsdf"));
        std::fs::write(&q, &bytes).expect("write");
        match TsdfVolume::load(&q) {
            Ok(_) => prop_assert!(false, "byte {} ({}) gave a map", i, if cut { "cut" } else { "changed" }),
            Err(e) => {
                prop_assert!(e.to_string().contains(&q.display().to_string()), "{}", e);
                if cut {
                    prop_assert!(matches!(e, TsdfError::TruncatedFile { .. }), "{:?}", e);
                }
            }
        }
        let _ = std::fs::remove_file(&q);
    }
}
