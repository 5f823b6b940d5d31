//! `cast` with block skipping agrees with a naive voxel-by-voxel march that
//! reads every voxel through `state` (proptest over random maps, rays, stop
//! rules and ranges), and `cast` on a fused scene stops where it should.
#![allow(clippy::unwrap_used)]

mod common;

use nbv_core::nalgebra::{Point3, Vector3};
use nbv_core::{Aabb, Fusion, Ray, RayHit, RayStop, Sphere, StopRule, VolumeMap, VoxelState};
use nbv_tsdf::{TsdfConfig, TsdfVolume, Voxel};
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use std::sync::OnceLock;

const VS: f64 = 0.02;

/// Random maps: per block, unallocated, all empty, or mixed.
fn maps() -> &'static Vec<TsdfVolume> {
    static MAPS: OnceLock<Vec<TsdfVolume>> = OnceLock::new();
    MAPS.get_or_init(|| {
        (0..8u64)
            .map(|seed| {
                let b =
                    Aabb::new(Point3::new(-0.5, -0.4, 0.0), Point3::new(0.52, 0.4, 0.61)).unwrap();
                let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, VS, 2.0)).unwrap();
                let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
                let d = map.dims();
                let nb = [d[0].div_ceil(8), d[1].div_ceil(8), d[2].div_ceil(8)];
                let (p_unknown, p_occ) =
                    [(0.0, 0.0), (0.02, 0.005), (0.2, 0.05), (0.01, 0.0)][seed as usize % 4];
                for bk in 0..nb[2] {
                    for bj in 0..nb[1] {
                        for bi in 0..nb[0] {
                            // Maps 6 and 7: mostly wholly empty blocks (the
                            // cubes the distance fields jump across).
                            let kind = if seed >= 6 {
                                match rng.random_range(0..40) {
                                    0 => 0,
                                    1 => 2,
                                    _ => 1,
                                }
                            } else {
                                rng.random_range(0..4)
                            };
                            if kind == 0 {
                                continue; // unallocated: unknown
                            }
                            for k in bk * 8..(bk * 8 + 8).min(d[2]) {
                                for j in bj * 8..(bj * 8 + 8).min(d[1]) {
                                    for i in bi * 8..(bi * 8 + 8).min(d[0]) {
                                        let r: f64 = rng.random();
                                        let v = if kind == 1 {
                                            Voxel {
                                                tsdf: 1000,
                                                weight: 2,
                                            }
                                        } else if r < p_unknown {
                                            Voxel::default()
                                        } else if r < p_unknown + p_occ {
                                            Voxel {
                                                tsdf: -500,
                                                weight: 1,
                                            }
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
                map
            })
            .collect()
    })
}

/// The reference: the same traversal without any skipping, every voxel read
/// through `VolumeMap::state` at its centre.
fn naive(map: &TsdfVolume, ray: &Ray, max_range: f64, rule: &StopRule<'_>) -> RayHit {
    let vs = map.voxel_size();
    let gb = map.bounds();
    let dims = map.dims();
    let o64 = (ray.origin - gb.min) / vs;
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for a in 0..3 {
        if ray.dir[a] == 0.0 {
            if o64[a] < 0.0 || o64[a] >= dims[a] as f64 {
                return RayHit {
                    distance: 0.0,
                    stop: RayStop::LeftMap,
                };
            }
        } else {
            let (mut x, mut y) = (-o64[a] / ray.dir[a], (dims[a] as f64 - o64[a]) / ray.dir[a]);
            if x > y {
                std::mem::swap(&mut x, &mut y);
            }
            t0 = t0.max(x);
            t1 = t1.min(y);
        }
    }
    if t1 <= t0.max(0.0) {
        return RayHit {
            distance: 0.0,
            stop: RayStop::LeftMap,
        };
    }
    let tmax = max_range / vs;
    let end = |t: f64| {
        if t > tmax {
            RayHit {
                distance: max_range,
                stop: RayStop::MaxRange,
            }
        } else {
            RayHit {
                distance: t * vs,
                stop: RayStop::LeftMap,
            }
        }
    };
    let o = [o64.x as f32, o64.y as f32, o64.z as f32];
    let d = [ray.dir.x as f32, ray.dir.y as f32, ray.dir.z as f32];
    let mut t = t0.max(0.0) as f32;
    if t as f64 > tmax {
        return end(t as f64);
    }
    let mut idx = [0i32; 3];
    let mut step = [0i32; 3];
    let mut tn = [f32::INFINITY; 3];
    for a in 0..3 {
        idx[a] = ((o[a] + d[a] * t).floor() as i32).clamp(0, dims[a] as i32 - 1);
        step[a] = if d[a] > 0.0 {
            1
        } else if d[a] < 0.0 {
            -1
        } else {
            0
        };
        if step[a] != 0 {
            tn[a] = ((idx[a] + (step[a] > 0) as i32) as f32 - o[a]) * (1.0 / d[a]);
        }
    }
    loop {
        if t as f64 > tmax {
            return end(t as f64);
        }
        let c = map.voxel_center(idx[0] as i64, idx[1] as i64, idx[2] as i64);
        let s = map.state(c);
        let stop = match (s, rule) {
            (VoxelState::Occupied, _) => true,
            (VoxelState::Empty, _) => false,
            (VoxelState::Unknown, StopRule::Occupied) => false,
            (VoxelState::Unknown, StopRule::OccupiedOrUnknown) => true,
            (VoxelState::Unknown, StopRule::OccupiedOrUnknownInside(sp)) => {
                sp.iter().any(|s| s.contains(&c))
            }
        };
        if stop {
            return RayHit {
                distance: t.max(0.0) as f64 * vs,
                stop: if s == VoxelState::Occupied {
                    RayStop::Occupied
                } else {
                    RayStop::Unknown
                },
            };
        }
        let a = if tn[0] <= tn[1] && tn[0] <= tn[2] {
            0
        } else if tn[1] <= tn[2] {
            1
        } else {
            2
        };
        t = tn[a];
        idx[a] += step[a];
        if idx[a] < 0 || idx[a] >= dims[a] as i32 {
            return end(t1);
        }
        tn[a] = ((idx[a] + (step[a] > 0) as i32) as f32 - o[a]) * (1.0 / d[a]);
    }
}

fn component() -> impl Strategy<Value = f64> {
    prop_oneof![3 => -1.0..1.0f64, 1 => Just(0.0)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    #[test]
    fn cast_agrees_with_a_naive_march(
        m in 0usize..8,
        ox in -0.8..0.8f64, oy in -0.7..0.7f64, oz in -0.3..0.9f64,
        dx in component(), dy in component(), dz in component(),
        max_range in 0.01..3.0f64,
        rule in 0usize..4,
        sx in -0.5..0.5f64, sy in -0.4..0.4f64, sz in 0.0..0.6f64, sr in 0.02..0.4f64,
    ) {
        let dir = Vector3::new(dx, dy, dz);
        prop_assume!(dir.norm() > 1e-3);
        let map = &maps()[m];
        let ray = Ray::new(Point3::new(ox, oy, oz), dir).unwrap();
        let spheres = [
            Sphere { center: Point3::new(sx, sy, sz), radius: sr },
            Sphere { center: Point3::new(-sx, sy * 0.5, 0.6 - sz), radius: 0.5 * sr },
        ];
        let rule = match rule {
            0 => StopRule::Occupied,
            1 => StopRule::OccupiedOrUnknown,
            2 => StopRule::OccupiedOrUnknownInside(&spheres[..1]),
            _ => StopRule::OccupiedOrUnknownInside(&spheres),
        };
        let fast = map.cast(&ray, max_range, &rule);
        let slow = naive(map, &ray, max_range, &rule);
        prop_assert_eq!(fast.stop, slow.stop, "fast {:?} slow {:?}", fast, slow);
        prop_assert!((fast.distance - slow.distance).abs() < 1e-4, "fast {:?} slow {:?}", fast, slow);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]
    /// Rays aimed through a sphere, so that most of them cross its shell:
    /// the TARGET rule's sphere intervals (grown and shrunk by half a voxel
    /// diagonal) must give exactly the per-voxel centre test's stops.
    #[test]
    fn cast_through_spheres_agrees_with_a_naive_march(
        m in 0usize..8,
        ox in -0.8..0.8f64, oy in -0.7..0.7f64, oz in -0.3..0.9f64,
        jx in -1.0..1.0f64, jy in -1.0..1.0f64, jz in -1.0..1.0f64,
        sx in -0.4..0.4f64, sy in -0.3..0.3f64, sz in 0.1..0.5f64, sr in 0.005..0.3f64,
        two in any::<bool>(),
        max_range in 0.05..3.0f64,
    ) {
        let map = &maps()[m];
        let center = Point3::new(sx, sy, sz);
        // Aim within about one radius (plus a voxel) of the centre.
        let aim = center + Vector3::new(jx, jy, jz) * (sr + VS);
        let dir = aim - Point3::new(ox, oy, oz);
        prop_assume!(dir.norm() > 1e-3);
        let ray = Ray::new(Point3::new(ox, oy, oz), dir).unwrap();
        let spheres = [
            Sphere { center, radius: sr },
            Sphere { center: Point3::new(sx + 0.1, sy - 0.05, sz), radius: 0.7 * sr },
        ];
        let rule = StopRule::OccupiedOrUnknownInside(if two { &spheres[..] } else { &spheres[..1] });
        let fast = map.cast(&ray, max_range, &rule);
        let slow = naive(map, &ray, max_range, &rule);
        prop_assert_eq!(fast.stop, slow.stop, "fast {:?} slow {:?}", fast, slow);
        prop_assert!((fast.distance - slow.distance).abs() < 1e-4, "fast {:?} slow {:?}", fast, slow);
    }
}

/// More spheres than the cast holds inline (eight): the heap path.
#[test]
fn cast_with_many_spheres() {
    let map = &maps()[2];
    let spheres: Vec<Sphere> = (0..12)
        .map(|i| Sphere {
            center: Point3::new(-0.4 + 0.07 * i as f64, 0.05 * (i % 3) as f64, 0.3),
            radius: 0.03 + 0.005 * i as f64,
        })
        .collect();
    let rule = StopRule::OccupiedOrUnknownInside(&spheres);
    let mut stops = 0;
    for k in 0..200 {
        let a = k as f64 * 0.031;
        let ray = Ray::new(
            Point3::new(-0.45, -0.35, 0.05),
            Vector3::new(
                a.cos().abs() + 0.2,
                0.5 + 0.3 * a.sin(),
                0.4 * (1.3 * a).cos(),
            ),
        )
        .unwrap();
        let fast = map.cast(&ray, 2.0, &rule);
        let slow = naive(map, &ray, 2.0, &rule);
        assert_eq!(fast.stop, slow.stop, "ray {k}: fast {fast:?} slow {slow:?}");
        assert!(
            (fast.distance - slow.distance).abs() < 1e-4,
            "ray {k}: {fast:?} {slow:?}"
        );
        stops += (fast.stop == RayStop::Unknown) as usize;
    }
    assert!(
        stops > 0,
        "no ray stopped at a counted unknown voxel: the test tests nothing"
    );
}

#[test]
fn cast_edge_cases() {
    let map = &maps()[1];
    let r = Ray::new(Point3::new(5.0, 5.0, 5.0), Vector3::x()).unwrap();
    assert_eq!(
        map.cast(&r, 10.0, &StopRule::Occupied).stop,
        RayStop::LeftMap
    );
    let r = Ray::new(Point3::new(0.0, 0.0, 0.3), Vector3::x()).unwrap();
    let h = map.cast(&r, 0.0, &StopRule::Occupied);
    assert_eq!(h.stop, RayStop::MaxRange);
    let h = map.cast(&r, f64::NAN, &StopRule::Occupied);
    assert_eq!(h.stop, RayStop::MaxRange);
    // A ray that starts outside and enters the map reports distances from its origin.
    let r = Ray::new(Point3::new(-1.0, 0.0, 0.3), Vector3::x()).unwrap();
    let h = map.cast(&r, 10.0, &StopRule::OccupiedOrUnknown);
    assert!(h.distance >= 0.5 - 1e-9, "{h:?}");
}

#[test]
fn cast_on_a_fused_wall() {
    use common::{frame, intr, look_at, Shape};
    let b = Aabb::new(Point3::new(-0.2, -1.0, -0.5), Point3::new(2.0, 1.0, 1.0)).unwrap();
    let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, 0.02, 3.0)).unwrap();
    let wall = Shape::Plane {
        p: Point3::new(1.5, 0.0, 0.0),
        n: -Vector3::x(),
    };
    let pose = look_at(Point3::new(0.0, 0.0, 0.2), Point3::new(1.5, 0.0, 0.2));
    map.integrate(&frame(&[wall], pose, &intr(160, 120)))
        .unwrap();
    // The voxels around the camera centre are outside the frustum: start just in front.
    let ray = Ray::new(Point3::new(0.05, 0.0, 0.2), Vector3::x()).unwrap();
    let h = map.cast(&ray, 3.0, &StopRule::OccupiedOrUnknown);
    assert_eq!(h.stop, RayStop::Occupied);
    assert!((h.distance - 1.45).abs() < 0.03, "{h:?}");
    let h = map.cast(&ray, 1.0, &StopRule::OccupiedOrUnknown);
    assert_eq!(h.stop, RayStop::MaxRange);
    assert_eq!(h.distance, 1.0);
    // Looking sideways from the camera into unobserved space: unknown at once.
    let side = Ray::new(Point3::new(0.0, 0.0, 0.2), -Vector3::x()).unwrap();
    let h = map.cast(&side, 3.0, &StopRule::OccupiedOrUnknown);
    assert_eq!(h.stop, RayStop::Unknown);
    assert!(h.distance < 0.03);
    // Unknown ignored outside the sphere: the ray goes on and leaves the map.
    let far = [Sphere {
        center: Point3::new(1.8, 0.9, 0.9),
        radius: 0.05,
    }];
    let h = map.cast(&side, 3.0, &StopRule::OccupiedOrUnknownInside(&far));
    assert_eq!(h.stop, RayStop::LeftMap);
    assert!((h.distance - 0.2).abs() < 1e-6, "{h:?}");
}

/// Many rays from outside an unobserved map into a sphere at the scale of
/// the reference map (1.1 cm voxels): every one agrees with the naive march
/// (a sample of them) and all of them return.
#[test]
fn cast_into_a_sphere_through_unobserved_space() {
    let b = Aabb::new(Point3::new(-1.5, -1.5, -0.1), Point3::new(1.5, 1.5, 1.2)).unwrap();
    let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, 0.011, 3.0)).unwrap();
    // An observed (empty) slab near the sphere, so both kinds of cube occur.
    for k in 20..40 {
        for j in 100..180 {
            for i in 60..140 {
                map.set_voxel(
                    i,
                    j,
                    k,
                    Voxel {
                        tsdf: 20000,
                        weight: 3,
                    },
                );
            }
        }
    }
    let poi = [Sphere {
        center: Point3::new(0.4, 0.2, 0.3),
        radius: 0.5,
    }];
    let rule = StopRule::OccupiedOrUnknownInside(&poi);
    let mut rng = rand::rngs::StdRng::seed_from_u64(11);
    let mut counted = 0;
    for n in 0..100_000 {
        let o = Point3::new(
            rng.random_range(-1.4..-0.6),
            rng.random_range(-1.4..1.4),
            rng.random_range(0.0..1.0),
        );
        let aim = poi[0].center
            + Vector3::new(
                rng.random_range(-0.6..0.6),
                rng.random_range(-0.6..0.6),
                rng.random_range(-0.6..0.6),
            );
        let ray = Ray::new(o, aim - o).unwrap();
        let fast = map.cast(&ray, 3.0, &rule);
        counted += (fast.stop == RayStop::Unknown) as usize;
        if n % 40 != 0 {
            continue;
        }
        let slow = naive(&map, &ray, 3.0, &rule);
        assert_eq!(fast.stop, slow.stop, "{ray:?}: fast {fast:?} slow {slow:?}");
        assert!(
            (fast.distance - slow.distance).abs() < 1e-4,
            "{ray:?}: {fast:?} {slow:?}"
        );
    }
    assert!(counted > 50_000, "{counted} rays counted");
}

/// A ray of the views bench that once never returned: it stood on a cube
/// boundary 8e-6 voxel before the grown POI sphere began, the partial jump
/// to the sphere's start rounded back to the voxel it had just left, and
/// the traversal went round forever. Here in a map where it meets the same
/// cubes; a watchdog turns a hang into a failure.
#[test]
fn cast_partial_jump_never_goes_back() {
    let map = TsdfVolume::new(TsdfConfig::default()).unwrap();
    let vs = map.voxel_size();
    let o = map.bounds().min;
    let origin = Point3::new(
        o.x + 351.3207957425513 * vs,
        o.y + 344.0471384058619 * vs,
        o.z + 45.45454545454546 * vs,
    );
    let ray = Ray::new(
        origin,
        Vector3::new(
            0.17585576395973426,
            -0.9820055136845012,
            -0.06884708690552785,
        ),
    )
    .unwrap();
    let poi = [Sphere {
        center: Point3::new(0.8, 0.3, 0.3),
        radius: 0.5,
    }];
    let (tx, rx) = std::sync::mpsc::channel();
    let expected = naive(&map, &ray, 1.4, &StopRule::OccupiedOrUnknownInside(&poi));
    std::thread::spawn(move || {
        let hit = map.cast(&ray, 1.4, &StopRule::OccupiedOrUnknownInside(&poi));
        let _ = tx.send(hit);
    });
    let hit = rx
        .recv_timeout(std::time::Duration::from_secs(20))
        .expect("cast did not return within 20 s");
    assert_eq!(hit.stop, expected.stop, "{hit:?} vs {expected:?}");
    assert!(
        (hit.distance - expected.distance).abs() < 1e-4,
        "{hit:?} vs {expected:?}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]
    /// `stops_every_ray_within` is admissible: when it holds for a ball
    /// that a ray passes through at parameter `t`, the EXPLORATION-rule
    /// cast has stopped (or left the map) by `t`.
    #[test]
    fn a_ball_that_stops_every_ray_is_never_passed(
        m in 0usize..8,
        ox in -0.8..0.8f64, oy in -0.7..0.7f64, oz in -0.3..0.9f64,
        dx in component(), dy in component(), dz in component(),
        t in 0.0..1.5f64,
        radius in 0.0..0.1f64,
        jx in -1.0..1.0f64, jy in -1.0..1.0f64, jz in -1.0..1.0f64,
    ) {
        let dir = Vector3::new(dx, dy, dz);
        prop_assume!(dir.norm() > 1e-3);
        let map = &maps()[m];
        let ray = Ray::new(Point3::new(ox, oy, oz), dir).unwrap();
        // A centre within `radius` of the ray's point at `t`.
        let j = Vector3::new(jx, jy, jz);
        let off = if j.norm() > 1.0 { j / j.norm() } else { j } * radius;
        let center = ray.at(t) + off;
        if map.stops_every_ray_within(ray.origin, center, radius) {
            let hit = map.cast(&ray, 3.0, &StopRule::OccupiedOrUnknown);
            prop_assert!(hit.distance <= t + 1e-6, "{:?} passed the ball at t = {}", hit, t);
        }
    }
}

/// The test above is not vacuous: on the random maps it holds for many
/// balls (never one whose centre is empty) and fails for many.
#[test]
fn balls_that_stop_every_ray_are_found_and_refused() {
    let (mut yes, mut no) = (0, 0);
    for map in maps() {
        let b = map.bounds();
        for k in 0..400 {
            let f = |a: usize| (k * (7 + 3 * a) % 97) as f64 / 97.0;
            let p = Point3::new(
                b.min.x + f(0) * (b.max.x - b.min.x),
                b.min.y + f(1) * (b.max.y - b.min.y),
                b.min.z + f(2) * (b.max.z - b.min.z),
            );
            let s = map.stops_every_ray_within(p, p, 0.01);
            if s {
                yes += 1;
                assert_ne!(map.state(p), VoxelState::Empty, "{p:?}");
            } else {
                no += 1;
            }
        }
    }
    assert!(
        yes > 100 && no > 100,
        "{yes} balls stop every ray, {no} do not"
    );
    // Outside the map a ray from inside has left it, one from outside may
    // yet enter.
    let (far, inside) = (Point3::new(10.0, 0.0, 0.0), Point3::new(0.0, 0.0, 0.3));
    assert!(maps()[0].stops_every_ray_within(inside, far, 0.5));
    assert!(!maps()[0].stops_every_ray_within(far + Vector3::x(), far, 0.5));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(3000))]
    /// The TSDF map's `first_stopping_ball` (which skips the stop field's
    /// empty cubes) gives exactly the provided loop's result.
    #[test]
    fn first_stopping_ball_is_the_loop(
        m in 0usize..8,
        ox in -0.8..0.8f64, oy in -0.7..0.7f64, oz in -0.3..0.9f64,
        dx in component(), dy in component(), dz in component(),
        chord in 0.0..0.05f64,
        step in 0.005..0.1f64,
        max in 0.0..3.0f64,
    ) {
        let dir = Vector3::new(dx, dy, dz);
        prop_assume!(dir.norm() > 1e-3);
        let dir = dir.normalize();
        let map = &maps()[m];
        let origin = Point3::new(ox, oy, oz);
        let mut want = None;
        let mut t = step;
        while t < max {
            if map.stops_every_ray_within(origin, origin + dir * t, t * chord) {
                want = Some(t);
                break;
            }
            t += step;
        }
        let got = map.first_stopping_ball(origin, dir, chord, step, max);
        prop_assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{:?} vs {:?}", got, want);
    }
}
