//! The OctoMap export read back by OctoMap itself (PyPI `octomap-python`
//! in `.venv-formats`, made by `.ci/setup`): counts of occupied and free
//! cells and a sample of cells against the map. Skips with a message when
//! the environment is missing, unless `NBV_REQUIRE_FORMATS=1` (CI).

use nbv_core::nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use nbv_core::{Aabb, CameraIntrinsics, DepthFrame, DepthImage, Fusion, VoxelState};
use nbv_tsdf::{TsdfConfig, TsdfError, TsdfVolume};
use std::path::PathBuf;
use std::process::Command;

fn python() -> Option<PathBuf> {
    let p = PathBuf::from(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../.venv-formats/bin/python"
    ));
    let ok = p.exists()
        && Command::new(&p)
            .args(["-c", "import octomap"])
            .status()
            .is_ok_and(|s| s.success());
    if ok {
        return Some(p);
    }
    if std::env::var("NBV_REQUIRE_FORMATS").as_deref() == Ok("1") {
        panic!(
            "NBV_REQUIRE_FORMATS=1 but {} cannot import octomap; run .ci/setup",
            p.display()
        );
    }
    eprintln!(
        "skipping: no OctoMap reader ({} with octomap-python); run .ci/setup",
        p.display()
    );
    None
}

/// Two frames of a room corner (a wall ahead, a box on the floor), on a
/// grid whose lower corner is not a multiple of the voxel size.
fn fused(voxel: f64) -> TsdfVolume {
    let cfg = TsdfConfig::with_bounds(
        Aabb {
            min: Point3::new(-0.413, -0.731, -0.057),
            max: Point3::new(1.6, 0.8, 0.9),
        },
        voxel,
        3.0,
    );
    let mut map = TsdfVolume::new(cfg).expect("config");
    let k = CameraIntrinsics::xtion().scaled(96, 72);
    for (n, yaw) in [0.0f64, 0.35].into_iter().enumerate() {
        let dir = Vector3::new(yaw.cos(), yaw.sin(), -0.15).normalize();
        let rot = UnitQuaternion::face_towards(&dir, &-Vector3::z());
        let origin = Vector3::new(-0.3, -0.1, 0.45);
        let pose = Isometry3::from_parts(origin.into(), rot);
        let mut image = DepthImage::zeros(k.width, k.height);
        for v in 0..k.height {
            for u in 0..k.width {
                // Ray in the optical frame, then the world.
                let d = Vector3::new(
                    (u as f64 + 0.5 - k.cx) / k.fx,
                    (v as f64 + 0.5 - k.cy) / k.fy,
                    1.0,
                );
                let w = rot * d;
                // The wall x = 1.4, the floor z = 0, a box [0.5, 0.8] x [-0.3, 0.0] x [0, 0.25].
                let mut t = f64::INFINITY;
                if w.x > 1e-9 {
                    t = t.min((1.4 - origin.x) / w.x);
                }
                if w.z < -1e-9 {
                    t = t.min(-origin.z / w.z);
                }
                let (lo, hi) = (Vector3::new(0.5, -0.3, 0.0), Vector3::new(0.8, 0.0, 0.25));
                let (mut t0, mut t1) = (0.0f64, f64::INFINITY);
                for a in 0..3 {
                    let (p, q) = ((lo[a] - origin[a]) / w[a], (hi[a] - origin[a]) / w[a]);
                    t0 = t0.max(p.min(q));
                    t1 = t1.min(p.max(q));
                }
                if t0 <= t1 {
                    t = t.min(t0);
                }
                image.data[v * k.width + u] = if t.is_finite() { t as f32 } else { 0.0 };
            }
        }
        map.integrate(&DepthFrame {
            image,
            intrinsics: k,
            pose,
            stamp: n as f64,
        })
        .expect("integrate");
    }
    map
}

#[test]
fn octomap_reads_the_export() {
    let voxel = 0.02;
    let map = fused(voxel);
    let dir = std::env::temp_dir().join(format!("nbv-octomap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let bt = dir.join("map.bt");
    let e = map.write_octomap(&bt).expect("export");
    assert_eq!(e.occupied_voxels, map.occupied_voxels());
    assert_eq!(e.occupied_voxels + e.free_voxels, map.observed_voxels());
    assert!(e.occupied_voxels > 500 && e.free_voxels > 20_000, "{e:?}");
    assert!(
        e.leaves < e.occupied_voxels + e.free_voxels,
        "free space was pruned"
    );
    assert!(
        e.shift.iter().all(|s| s.abs() <= voxel / 2.0 + 1e-12),
        "{:?}",
        e.shift
    );
    // Every 37th voxel of the grid (all three states), at its exported cell's centre.
    let d = map.dims();
    let mut samples = Vec::new();
    let mut states = [0usize; 3];
    let mut n = 0usize;
    for kz in 0..d[2] {
        for jy in 0..d[1] {
            for ix in 0..d[0] {
                n += 1;
                if !n.is_multiple_of(37) {
                    continue;
                }
                let c = map.voxel_center(ix as i64, jy as i64, kz as i64) + e.shift;
                let state = match map
                    .voxel(ix as i64, jy as i64, kz as i64)
                    .expect("in grid")
                    .state()
                {
                    VoxelState::Occupied => 0,
                    VoxelState::Empty => 1,
                    VoxelState::Unknown => 2,
                };
                states[state] += 1;
                let name = ["occupied", "free", "unknown"][state];
                samples.push(serde_json::json!([c.x, c.y, c.z, name]));
            }
        }
    }
    assert!(
        states.iter().all(|&s| s > 10),
        "every state sampled: {states:?}"
    );
    let expected = serde_json::json!({
        "res": voxel,
        "occupied": e.occupied_voxels,
        "free": e.free_voxels,
        "nodes": e.nodes,
        "samples": samples,
    });
    let json = dir.join("expected.json");
    std::fs::write(&json, expected.to_string()).expect("write");
    let Some(py) = python() else { return };
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/octomap/check.py");
    let out = Command::new(py)
        .arg(script)
        .arg(&bt)
        .arg(&json)
        .output()
        .expect("python runs");
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    eprintln!("{text}");
    assert!(out.status.success(), "OctoMap disagrees:\n{text}");
    std::fs::remove_dir_all(&dir).expect("clean up");
}

#[test]
fn a_map_beyond_octomaps_keys_is_an_error() {
    let cfg = TsdfConfig::with_bounds(
        Aabb {
            min: Point3::new(-1.0, 0.0, 0.0),
            max: Point3::new(700.0, 0.2, 0.2),
        },
        0.02,
        1.0,
    );
    let map = TsdfVolume::new(cfg).expect("config");
    match map.octomap() {
        Err(e @ TsdfError::OctomapRange { axis: "x", .. }) => {
            assert!(e.to_string().contains("655.36"), "{e}")
        }
        other => panic!("{other:?}"),
    }
}
