//! The ray cast and the renderer's traversal as they were before the
//! traversal was shared between them (module `traverse`) and restructured
//! for speed, kept verbatim (only renamed) as the bit-exact references of
//! the tests: the planner's choices depend on every bit of a cast's
//! distance, and the rendered depth on every bit of the renderer's entry
//! parameter, so the new code must return exactly what this returns.
//! Compiled for tests only. `march_reference` (about 320 lines) and
//! `first_occupied_reference` (about 180) exceed the length limit because
//! they are the old kernels unchanged.

mod cast;
mod render;

pub(crate) use render::OldGridRay;

#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod tests {
    use super::OldGridRay;
    use crate::traverse::{GridRay, Scaled};
    use crate::{TsdfConfig, TsdfVolume, Voxel};
    use nbv_core::nalgebra::{Point3, Vector3};
    use nbv_core::{Aabb, Ray, Sphere, StopRule};
    use proptest::prelude::*;
    use std::sync::OnceLock;

    /// Random maps of the kinds the casts meet (grids not multiples of the
    /// block side): per block unallocated, all empty, or mixed (random
    /// unknown and occupied voxels), with an occupied floor and a wall;
    /// maps 4 to 7 mostly of wholly empty blocks (the distance fields'
    /// cubes), as observed free space is.
    fn maps() -> &'static Vec<TsdfVolume> {
        static MAPS: OnceLock<Vec<TsdfVolume>> = OnceLock::new();
        MAPS.get_or_init(|| (0..8u64).map(map).collect())
    }

    fn map(seed: u64) -> TsdfVolume {
        let b = Aabb::new(Point3::new(-0.5, -0.4, 0.0), Point3::new(0.9, 0.62, 0.61)).unwrap();
        let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, 0.02, 2.0)).unwrap();
        let mut next = crate::test_rng(0x9e37_79b9_7f4a_7c15 ^ (seed * 0x1234_5678_9abc));
        let d = map.dims();
        let (empty, occupied) = (
            Voxel {
                tsdf: 1000,
                weight: 2,
            },
            Voxel {
                tsdf: -500,
                weight: 1,
            },
        );
        let (p_unknown, p_occ) =
            [(0.0, 0.0), (0.02, 0.005), (0.2, 0.05), (0.01, 0.0)][seed as usize % 4];
        let nb = [d[0].div_ceil(8), d[1].div_ceil(8), d[2].div_ceil(8)];
        for bk in 0..nb[2] {
            for bj in 0..nb[1] {
                for bi in 0..nb[0] {
                    let r = next() % 40;
                    let kind = if seed >= 4 {
                        [0, 2, 1][(r as usize).min(2)]
                    } else {
                        r % 4
                    };
                    if kind == 0 {
                        continue; // unallocated: unknown
                    }
                    for k in bk * 8..(bk * 8 + 8).min(d[2]) {
                        for j in bj * 8..(bj * 8 + 8).min(d[1]) {
                            for i in bi * 8..(bi * 8 + 8).min(d[0]) {
                                let r = (next() % 1_000_000) as f64 / 1e6;
                                let v = if kind == 1 || k < 2 || i == 40 && j % 9 < 5 {
                                    if k < 2 || i == 40 {
                                        occupied
                                    } else {
                                        empty
                                    }
                                } else if r < p_unknown {
                                    Voxel::default()
                                } else if r < p_unknown + p_occ {
                                    occupied
                                } else {
                                    Voxel { tsdf: 0, weight: 1 }
                                };
                                map.set_voxel(i, j, k, v);
                            }
                        }
                    }
                }
            }
        }
        map.check_summaries().unwrap();
        map
    }

    fn component() -> impl Strategy<Value = f64> {
        prop_oneof![6 => -1.0..1.0f64, 1 => Just(0.0), 1 => Just(1.0), 1 => Just(-1.0)]
    }

    /// A point on a grid plane now and then (grid units 0.02 m apart from
    /// the corner at (-0.5, -0.4, 0)).
    fn coordinate(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
        prop_oneof![
            4 => lo..hi,
            1 => (0..100i32).prop_map(move |k| lo + (hi - lo) * k as f64 / 100.0),
        ]
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(6000))]
        /// The cast returns exactly (stop and every bit of the distance)
        /// what the old cast returns, under every rule, from inside and
        /// outside the grid, along and across the grid's planes.
        #[test]
        fn cast_is_bit_identical_to_the_old_cast(
            m in 0usize..8,
            ox in coordinate(-0.7, 1.1), oy in coordinate(-0.6, 0.8), oz in coordinate(-0.2, 0.8),
            dx in component(), dy in component(), dz in component(),
            max_range in prop_oneof![4 => 0.01..3.0f64, 1 => Just(2.0)],
            rule in 0usize..5,
            sx in -0.5..0.9f64, sy in -0.4..0.6f64, sz in 0.0..0.6f64, sr in 0.02..0.4f64,
        ) {
            let dir = Vector3::new(dx, dy, dz);
            prop_assume!(dir.norm() > 1e-3);
            let map = &maps()[m];
            let ray = Ray { origin: Point3::new(ox, oy, oz), dir: dir.normalize() };
            let spheres: Vec<Sphere> = (0..10)
                .map(|i| Sphere {
                    center: Point3::new(sx - 0.07 * i as f64, sy + 0.03 * i as f64, sz),
                    radius: sr / (1.0 + i as f64),
                })
                .collect();
            let rule = match rule {
                0 => StopRule::Occupied,
                1 | 2 => StopRule::OccupiedOrUnknown,
                3 => StopRule::OccupiedOrUnknownInside(&spheres[..2]),
                _ => StopRule::OccupiedOrUnknownInside(&spheres),
            };
            let new = map.cast_ray(&ray, max_range, &rule);
            let old = map.cast_ray_reference(&ray, max_range, &rule);
            prop_assert_eq!(new.stop, old.stop, "new {:?} old {:?}", new, old);
            prop_assert_eq!(new.distance.to_bits(), old.distance.to_bits(), "new {:?} old {:?}", new, old);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(6000))]
        /// The renderer's traversal returns exactly what the old one
        /// returns, from any start and to any range.
        #[test]
        fn render_traversal_is_bit_identical_to_the_old_one(
            m in 0usize..8,
            ox in coordinate(-0.7, 1.1), oy in coordinate(-0.6, 0.8), oz in coordinate(-0.2, 0.8),
            dx in component(), dy in component(), dz in component(),
            t0 in prop_oneof![1 => Just(0.0f32), 3 => 0.0..80.0f32],
            tmax in 0.5..150.0f32,
        ) {
            let dir = Vector3::new(dx, dy, dz);
            prop_assume!(dir.norm() > 1e-3);
            let map = &maps()[m];
            let d = dir.normalize();
            let o = map.grid_point(&Point3::new(ox, oy, oz));
            let d = [d.x as f32, d.y as f32, d.z as f32];
            let new = map.first_occupied(&GridRay::<Scaled>::new(o, d), t0, tmax);
            let old = map.first_occupied_reference(&OldGridRay::new(o, d), t0, tmax);
            prop_assert_eq!(new.map(f32::to_bits), old.map(f32::to_bits), "new {:?} old {:?}", new, old);
        }
    }

    /// The maps above make rays stop in every way (at occupied and unknown
    /// voxels, at the map's bounds and at the range), so the proptests
    /// compare every kind of end.
    #[test]
    fn the_random_rays_stop_in_every_way() {
        let mut next = crate::test_rng(0x2545_f491_4f6c_dd1d);
        let mut unit = || (next() % 20_001) as f64 / 10_000.0 - 1.0;
        for map in maps() {
            let mut seen = [0usize; 4];
            for _ in 0..2000 {
                let o = Point3::new(0.2 + 0.7 * unit(), 0.11 + 0.5 * unit(), 0.3 + 0.3 * unit());
                let dir = Vector3::new(unit(), unit(), unit());
                if dir.norm() < 1e-3 {
                    continue;
                }
                let ray = Ray {
                    origin: o,
                    dir: dir.normalize(),
                };
                for rule in [StopRule::Occupied, StopRule::OccupiedOrUnknown] {
                    seen[map.cast_ray(&ray, 1.0, &rule).stop as usize] += 1;
                }
            }
            assert!(seen.iter().all(|&n| n > 0), "{seen:?}");
        }
    }
}

/// On a map and candidates saved by `benches/scenario_cast.rs`
/// (`NBV_BENCH_CACHE`): the EXPLORATION rays of every 10th candidate (the
/// gain's 160 x 120 virtual Xtion, 2 m) cast with the new and the old
/// traversal, compared bit for bit, and timed in alternating rounds on this
/// thread (user + system CPU time from `/proc/thread-self/stat`, so that a
/// loaded machine's waits do not count). Run with
/// `NBV_CAST_PROBE=DIR cargo test --release -p nbv-tsdf --lib -- --ignored scenario_probe --nocapture`
/// (`NBV_CAST_PROBE_RULE=target` for the TARGET rule around the first
/// candidate's aim point).
#[cfg(test)]
#[allow(clippy::unwrap_used)]
mod probe {
    use crate::TsdfVolume;
    use nbv_core::{CameraIntrinsics, Candidate, Ray, RayHit, StopRule};

    /// This thread's CPU time, seconds (clock ticks of 10 ms).
    fn thread_cpu() -> f64 {
        let s = std::fs::read_to_string("/proc/thread-self/stat").unwrap();
        let rest = &s[s.rfind(')').unwrap() + 2..];
        let f: Vec<&str> = rest.split(' ').collect();
        // Fields 14 and 15 of stat(5) are the 12th and 13th after the name.
        (f[11].parse::<f64>().unwrap() + f[12].parse::<f64>().unwrap()) / 100.0
    }

    #[test]
    #[ignore = "needs a saved Scenario 1 map (NBV_CAST_PROBE)"]
    fn scenario_probe() {
        let Some(dir) = std::env::var_os("NBV_CAST_PROBE") else {
            return;
        };
        let dir = std::path::PathBuf::from(dir);
        let map = TsdfVolume::load(dir.join("scenario1_exploration.tsdf")).unwrap();
        let bytes = std::fs::read(dir.join("scenario1_exploration.json")).unwrap();
        let cands: Vec<Candidate> = serde_json::from_slice(&bytes).unwrap();
        let k = CameraIntrinsics::xtion().scaled(160, 120);
        let dirs: Vec<_> = (0..k.height)
            .flat_map(|v| (0..k.width).map(move |u| (u, v)))
            .map(|(u, v)| k.pixel_ray(u, v).normalize())
            .collect();
        let rays: Vec<Ray> = cands
            .iter()
            .step_by(10)
            .flat_map(|c| {
                let rot = c.view.rotation.to_rotation_matrix();
                let origin = nbv_core::nalgebra::Point3::from(c.view.translation.vector);
                dirs.iter().map(move |d| Ray {
                    origin,
                    dir: rot * d,
                })
            })
            .collect();
        // `NBV_CAST_PROBE_RULE=target`: the TARGET rule, a 0.5 m sphere
        // around the first candidate's aim point.
        let sphere = [nbv_core::Sphere {
            center: cands[0].aim,
            radius: 0.5,
        }];
        let stop = match std::env::var("NBV_CAST_PROBE_RULE").as_deref() {
            Ok("target") => StopRule::OccupiedOrUnknownInside(&sphere),
            _ => StopRule::OccupiedOrUnknown,
        };
        let cast = |old: bool| -> (f64, Vec<RayHit>) {
            let t = thread_cpu();
            let hits: Vec<RayHit> = rays
                .iter()
                .map(|r| {
                    if old {
                        map.cast_ray_reference(r, 2.0, &stop)
                    } else {
                        map.cast_ray(r, 2.0, &stop)
                    }
                })
                .collect();
            (thread_cpu() - t, hits)
        };
        let (mut t_old, mut t_new) = (Vec::new(), Vec::new());
        for round in 0..6 {
            // ABBA order: a drift of the machine's load favours neither.
            let ((a, old), (b, new)) = if round % 2 == 0 {
                (cast(true), cast(false))
            } else {
                let new = cast(false);
                (cast(true), new)
            };
            t_old.push(a);
            t_new.push(b);
            if round == 0 {
                for (i, (o, n)) in old.iter().zip(&new).enumerate() {
                    assert_eq!(o.stop, n.stop, "ray {i}: {o:?} vs {n:?}");
                    assert_eq!(o.distance.to_bits(), n.distance.to_bits(), "ray {i}");
                }
            }
        }
        let per_ray = |t: &[f64]| {
            let mut t = t.to_vec();
            t.sort_by(f64::total_cmp);
            t[t.len() / 2] / rays.len() as f64 * 1e9
        };
        println!(
            "{} rays; CPU per round old {t_old:?} new {t_new:?}; median ns/ray old {:.1} new {:.1}; ratio {:.2}",
            rays.len(),
            per_ray(&t_old),
            per_ray(&t_new),
            per_ray(&t_old) / per_ray(&t_new)
        );
    }
}
