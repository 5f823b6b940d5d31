//! Gains against analytic ground truth, the TARGET fast path against the
//! plain per-ray cast, and determinism across thread counts.
#![allow(clippy::unwrap_used)]
mod common;

use common::{aabb, look_at, view_along_x, ContextMaps};
use nbv_core::nalgebra::{Point3, Vector3};
use nbv_core::{
    Behavior, Candidate, FeetPose, GainEvaluator, PrimitiveId, RayStop, Sphere, StopRule,
    VolumeMap, VoxelState,
};
use nbv_views::{
    DenseStateMap, GainConfig, OcclusionAwareGain, PerRayGain, RayCastGain, RaySample,
    RearSideEntropyGain, RearSideVoxelGain, UnobservedVoxelGain,
};

/// A cluttered map: boxes, an unknown region behind them, empty elsewhere.
fn cluttered() -> DenseStateMap {
    DenseStateMap::from_fn(aabb([-0.2, -1.2, 0.0], [2.6, 1.2, 1.2]), 0.02, |p| {
        let in_box = |c: [f64; 3], h: [f64; 3]| (0..3).all(|a| (p[a] - c[a]).abs() < h[a]);
        if in_box([1.1, 0.2, 0.3], [0.1, 0.15, 0.3]) || in_box([1.4, -0.4, 0.2], [0.05, 0.3, 0.2]) {
            VoxelState::Occupied
        } else if p.x > 1.25 || (p - Point3::new(0.9, -0.5, 0.5)).norm() < 0.15 {
            VoxelState::Unknown
        } else {
            VoxelState::Empty
        }
    })
    .unwrap()
}

fn candidates() -> Vec<Candidate> {
    let mut v = Vec::new();
    for k in 0..12 {
        let a = -0.9 + 0.15 * k as f64;
        let eye = Point3::new(1.5 - 1.3 * a.cos(), 1.3 * a.sin(), 0.5 + 0.01 * k as f64);
        v.push(Candidate {
            view: look_at(eye, Point3::new(1.5, 0.0, 0.35)),
            feet: FeetPose::new(eye.x, eye.y, 0.0),
            primitive: PrimitiveId(k),
            aim: Point3::new(1.5, 0.0, 0.35),
        });
    }
    v
}

/// The POI of the test maps, and the paper's gain at 64 x 48 both as
/// `RayCastGain` (its TARGET fast path and culling) and as the plain cast of
/// every ray (`PerRayGain` scoring `delta^2` at unknown stops that the
/// sensor can resolve: no unknown or occupied voxel nearer than its
/// `min_range`, z-depth).
fn paper_gain_and_plain_cast() -> (Sphere, RayCastGain, PerRayGain<impl nbv_views::RayScore>) {
    let poi = Sphere {
        center: Point3::new(1.5, 0.0, 0.35),
        radius: 0.4,
    };
    let cfg = GainConfig {
        width: 64,
        height: 48,
        ..Default::default()
    };
    let fast = RayCastGain::new(cfg).unwrap();
    let k = cfg.virtual_intrinsics();
    let plain = PerRayGain::new(cfg, move |s: &RaySample| {
        let near = k.min_range / k.pixel_ray(s.pixel.0, s.pixel.1).normalize().z;
        let hidden = matches!(
            s.ctx
                .map
                .cast(s.ray, near, &StopRule::OccupiedOrUnknown)
                .stop,
            RayStop::Unknown | RayStop::Occupied
        );
        if s.hit.is_unknown() && !hidden {
            s.hit.distance * s.hit.distance
        } else {
            0.0
        }
    })
    .unwrap();
    (poi, fast, plain)
}

#[test]
fn target_fast_path_equals_the_plain_cast() {
    let map = cluttered();
    let (poi, fast, plain) = paper_gain_and_plain_cast();
    let mut nonzero = 0;
    for b in [Behavior::Target, Behavior::Exploration] {
        for c in candidates() {
            let f = fast.view_gain(&map, &poi, b, &c.view);
            let p = plain.view_gain(&map, &poi, b, &c.view);
            assert!((f - p).abs() <= 1e-9 * p.abs().max(1.0), "{b}: {f} vs {p}");
            nonzero += usize::from(f > 0.0);
        }
    }
    assert!(
        nonzero > 10,
        "the test views must see something ({nonzero})"
    );
}

/// A POI sphere that is mostly observed: two solid boxes (occupied shell
/// one voxel thick, unknown inside) and small unknown pockets in empty
/// space around them, 4 cm voxels.
fn mostly_observed(p: &Point3<f64>) -> VoxelState {
    let in_box =
        |c: [f64; 3], h: [f64; 3], pad: f64| (0..3).all(|a| (p[a] - c[a]).abs() < h[a] + pad);
    let boxes = [
        ([1.5, 0.1, 0.3], [0.15, 0.1, 0.3]),
        ([1.3, -0.3, 0.15], [0.1, 0.1, 0.15]),
    ];
    let pockets = [
        [1.7, -0.2, 0.6],
        [1.25, 0.2, 0.5],
        [1.45, -0.1, 0.7],
        [1.6, 0.3, 0.15],
        [1.2, -0.05, 0.2],
    ];
    if boxes.iter().any(|(c, h)| in_box(*c, *h, -0.04)) {
        VoxelState::Unknown
    } else if boxes.iter().any(|(c, h)| in_box(*c, *h, 0.0)) {
        VoxelState::Occupied
    } else if pockets.iter().any(|c| (p - Point3::from(*c)).norm() < 0.07) {
        VoxelState::Unknown
    } else {
        VoxelState::Empty
    }
}

/// TARGET gains with the cover culling against the plain cast of every
/// ray, on a map (the dense reference, and a TSDF volume with the same
/// states) where the cover is a small part of the sphere.
#[test]
fn target_culling_by_the_unknown_cover_changes_no_gain() {
    let bounds = aabb([0.6, -0.8, -0.1], [2.4, 0.8, 1.0]);
    let vs = 0.04;
    let dense = DenseStateMap::from_fn(bounds, vs, mostly_observed).unwrap();
    let mut tsdf =
        nbv_tsdf::TsdfVolume::new(nbv_tsdf::TsdfConfig::with_bounds(bounds, vs, 3.0)).unwrap();
    let d = tsdf.dims();
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                let c = tsdf.voxel_center(i as i64, j as i64, k as i64);
                let v = match mostly_observed(&c) {
                    VoxelState::Unknown => continue,
                    VoxelState::Occupied => nbv_tsdf::Voxel {
                        tsdf: -1000,
                        weight: 1,
                    },
                    VoxelState::Empty => nbv_tsdf::Voxel {
                        tsdf: 1000,
                        weight: 1,
                    },
                };
                tsdf.set_voxel(i, j, k, v);
            }
        }
    }
    let (poi, fast, plain) = paper_gain_and_plain_cast();
    fn check<M: VolumeMap>(
        map: &M,
        poi: &Sphere,
        fast: &RayCastGain,
        plain: &PerRayGain<impl nbv_views::RayScore>,
    ) {
        let mut boxes = Vec::new();
        map.unknown_cover(poi, &mut boxes);
        let volume: f64 = boxes.iter().map(|b| b.extent().product()).sum();
        let cube = (2.0 * poi.radius).powi(3);
        assert!(
            !boxes.is_empty() && volume < 0.2 * cube,
            "the cover ({} boxes, {volume:.4} m^3) must be a small part of the sphere",
            boxes.len()
        );
        let mut nonzero = 0;
        for c in candidates() {
            let f = fast.view_gain(map, poi, Behavior::Target, &c.view);
            let p = plain.view_gain(map, poi, Behavior::Target, &c.view);
            assert_eq!(f, p, "culled {f} vs plain {p}");
            nonzero += usize::from(f > 0.0);
        }
        assert!(
            nonzero > 6,
            "the test views must see the unknown pocket or a gap ({nonzero})"
        );
    }
    check(&dense, &poi, &fast, &plain);
    check(&tsdf, &poi, &fast, &plain);
}

fn eval_all(map: &DenseStateMap, poi: &Sphere, b: Behavior) -> Vec<Vec<f64>> {
    let maps = ContextMaps::of(map);
    let ctx = maps.context(map, poi, FeetPose::new(0.0, 0.0, 0.0));
    let views = candidates();
    let cfg = GainConfig {
        width: 64,
        height: 48,
        ..Default::default()
    };
    let evals: Vec<Box<dyn GainEvaluator<DenseStateMap>>> = vec![
        Box::new(RayCastGain::new(cfg).unwrap()),
        Box::new(UnobservedVoxelGain::with_config(cfg).unwrap()),
        Box::new(OcclusionAwareGain::new(cfg, Default::default()).unwrap()),
        Box::new(RearSideVoxelGain::new(cfg, Default::default()).unwrap()),
        Box::new(RearSideEntropyGain::new(cfg, Default::default()).unwrap()),
        Box::new(PerRayGain::new(cfg, |s: &RaySample| s.hit.distance).unwrap()),
    ];
    evals
        .iter()
        .map(|e| {
            let mut g = vec![f64::NAN; 3];
            e.evaluate(&ctx, b, &views, &mut g);
            assert_eq!(g.len(), views.len());
            assert!(g.iter().all(|x| x.is_finite() && *x >= 0.0));
            g
        })
        .collect()
}

#[test]
fn one_and_two_threads_give_identical_gains() {
    let map = cluttered();
    let poi = Sphere {
        center: Point3::new(1.5, 0.0, 0.35),
        radius: 0.4,
    };
    for b in [Behavior::Target, Behavior::Exploration] {
        let pool = |n| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build()
                .unwrap()
        };
        let one = pool(1).install(|| eval_all(&map, &poi, b));
        let two = pool(2).install(|| eval_all(&map, &poi, b));
        assert_eq!(one, two, "{b}");
        for (i, g) in one.iter().enumerate() {
            assert!(
                g.iter().any(|&x| x > 0.0),
                "evaluator {i} scored nothing in {b}"
            );
        }
    }
}

/// An exact world: an unknown ball in empty space; `cast` intersects the
/// sphere analytically (no voxels).
struct BallWorld(Sphere);

impl VolumeMap for BallWorld {
    fn voxel_size(&self) -> f64 {
        1e-6
    }
    fn bounds(&self) -> nbv_core::Aabb {
        aabb([-10.0; 3], [10.0; 3])
    }
    fn state(&self, p: Point3<f64>) -> VoxelState {
        if self.0.contains(&p) {
            VoxelState::Unknown
        } else {
            VoxelState::Empty
        }
    }
    /// The ball's bounding cube grown by a voxel: every unknown point is in
    /// the ball (the provided cover would read the sphere's 1e-6 m voxels).
    fn unknown_cover(&self, _sphere: &Sphere, out: &mut Vec<nbv_core::Aabb>) {
        out.clear();
        let h = Vector3::repeat(self.0.radius + self.voxel_size());
        out.push(nbv_core::Aabb {
            min: self.0.center - h,
            max: self.0.center + h,
        });
    }
    fn cast(
        &self,
        ray: &nbv_core::Ray,
        max_range: f64,
        stop: &nbv_core::StopRule<'_>,
    ) -> nbv_core::RayHit {
        use nbv_core::{RayHit, RayStop, StopRule};
        let oc = ray.origin - self.0.center;
        let b = ray.dir.dot(&oc);
        let disc = b * b - (oc.norm_squared() - self.0.radius.powi(2));
        let counts = match stop {
            StopRule::Occupied => false,
            StopRule::OccupiedOrUnknown => true,
            StopRule::OccupiedOrUnknownInside(s) => s.contains(&self.0),
        };
        if counts && disc > 0.0 {
            let t = (-b - disc.sqrt()).max(0.0);
            if t <= max_range && -b + disc.sqrt() > 0.0 {
                return RayHit {
                    distance: t,
                    stop: RayStop::Unknown,
                };
            }
        }
        RayHit {
            distance: max_range,
            stop: RayStop::MaxRange,
        }
    }
}

#[test]
fn target_gain_of_an_exact_ball_is_the_solid_angle_integral() {
    // Camera at the origin looking at a ball that fits in the image: eq.
    // (11) in the continuum is fx fy times the integral, over the ball's
    // image on the normalised image plane (z = 1), of t_entry^2. Evaluated
    // by fine quadrature, independently of the evaluator's pixel grid.
    let poi = Sphere {
        center: Point3::new(1.2, 0.0, 0.0),
        radius: 0.25,
    };
    let world = BallWorld(poi);
    let k = nbv_core::CameraIntrinsics::xtion();
    let n = 1200;
    let half = 0.25f64; // ball's angular radius is asin(0.25 / 1.2) < 0.25 rad
    let h = 2.0 * half / n as f64;
    let mut truth = 0.0;
    for i in 0..n {
        for j in 0..n {
            let (x, y) = (-half + (i as f64 + 0.5) * h, -half + (j as f64 + 0.5) * h);
            let d = Vector3::new(1.0, x, y).normalize();
            let b = d.dot(&(Point3::origin() - poi.center));
            let disc = b * b - (poi.center.coords.norm_squared() - poi.radius.powi(2));
            if disc > 0.0 {
                let t = -b - disc.sqrt();
                truth += t * t * h * h;
            }
        }
    }
    truth *= k.fx * k.fy;
    for (w, hh) in [(160, 120), (320, 240)] {
        let gain = RayCastGain::new(GainConfig {
            width: w,
            height: hh,
            ..Default::default()
        })
        .unwrap();
        let g = gain.view_gain(&world, &poi, Behavior::Target, &view_along_x());
        assert!((g - truth).abs() / truth < 0.01, "{w}x{hh}: {g} vs {truth}");
    }
}

/// Empty space with a wall (occupied, z up to 0.6 m) at x in [1.0, 1.04]
/// across the map, unknown beyond it; `gap` opens the wall (and makes that
/// strip unknown) for |y| < 0.2 m. 4 cm voxels.
fn walled_off_unknown(gap: bool) -> DenseStateMap {
    DenseStateMap::from_fn(aabb([-0.5, -1.0, 0.0], [2.5, 1.0, 1.2]), 0.04, move |p| {
        let in_gap = gap && p.y.abs() < 0.2;
        if p.x >= 1.0 && p.x <= 1.04 && p.z <= 0.6 && !in_gap {
            VoxelState::Occupied
        } else if p.x > 1.0 {
            VoxelState::Unknown
        } else {
            VoxelState::Empty
        }
    })
    .unwrap()
}

#[test]
fn exploration_counts_only_unknown_space_the_robot_can_reach() {
    // A camera at 1 m height near the robot looks over the wall: the paper's
    // rule counts the unknown space behind it; behind a closed, observed
    // wall it can open no path, so the planner's EXPLORATION gain is 0
    // there, and positive once the wall has a gap.
    let poi = Sphere {
        center: Point3::new(2.0, 0.0, 0.3),
        radius: 0.2,
    };
    let gain = RayCastGain::new(GainConfig {
        width: 64,
        height: 48,
        ..Default::default()
    })
    .unwrap();
    let view = look_at(Point3::new(0.2, 0.0, 1.0), Point3::new(1.6, 0.0, 0.7));
    let cand = Candidate {
        view,
        feet: FeetPose::new(0.2, 0.0, 0.0),
        primitive: PrimitiveId(0),
        aim: Point3::new(1.6, 0.0, 0.7),
    };
    let evaluate = |map: &DenseStateMap| {
        let maps = ContextMaps::of(map);
        let ctx = maps.context(map, &poi, FeetPose::new(0.0, 0.0, 0.0));
        let mut g = Vec::new();
        gain.evaluate(
            &ctx,
            Behavior::Exploration,
            std::slice::from_ref(&cand),
            &mut g,
        );
        g[0]
    };
    let closed = walled_off_unknown(false);
    let anywhere = gain.view_gain(&closed, &poi, Behavior::Exploration, &view);
    assert!(anywhere > 5500.0, "the paper's rule counts it: {anywhere}");
    assert_eq!(evaluate(&closed), 0.0);
    assert!(evaluate(&walled_off_unknown(true)) > 0.0);
}

/// Views around and inside the POI region, aimed near it or away from it
/// (a fixed xorshift sequence).
fn varied_views(poi: &Sphere, n: usize) -> Vec<Candidate> {
    let mut s = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|k| {
            let (a, r, z) = (
                rnd() * std::f64::consts::TAU,
                0.2 + 1.6 * rnd(),
                0.1 + 0.8 * rnd(),
            );
            let eye = Point3::new(poi.center.x + r * a.cos(), poi.center.y + r * a.sin(), z);
            let off = Vector3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 1.5;
            // One view in four looks away from the POI.
            let at = if k % 4 == 3 {
                eye + (eye - poi.center)
            } else {
                poi.center + off
            };
            Candidate {
                view: look_at(eye, at),
                feet: FeetPose::new(eye.x, eye.y, 0.0),
                primitive: PrimitiveId(k as u32),
                aim: poi.center,
            }
        })
        .collect()
}

/// TARGET bounds are admissible (never below the exact gain) on the dense
/// and the TSDF maps, with the unknown cover masking or not, and
/// informative (well below the trivial bound, 0 where no unknown POI voxel
/// is in view).
#[test]
fn target_bounds_are_admissible_and_informative() {
    fn check<M: VolumeMap>(map: &M, poi: &Sphere, what: &str) {
        let maps = ContextMaps::of(map);
        let ctx = maps.context(map, poi, FeetPose::new(0.0, 0.0, 0.0));
        let cfg = GainConfig {
            width: 64,
            height: 48,
            ..Default::default()
        };
        let gain = RayCastGain::new(cfg).unwrap();
        let views = varied_views(poi, 150);
        let (mut g, mut b) = (Vec::new(), Vec::new());
        gain.evaluate(&ctx, Behavior::Target, &views, &mut g);
        gain.bounds(&ctx, Behavior::Target, &views, &mut b);
        assert_eq!(b.len(), views.len());
        let trivial = (64 * 48) as f64 * cfg.pixel_weight() * cfg.max_range.powi(2);
        let (mut scoring, mut zero_bounds, mut tight) = (0, 0, 0);
        for (i, (&g, &b)) in g.iter().zip(&b).enumerate() {
            assert!(
                b.is_finite() && b >= g,
                "{what}: view {i}: bound {b} < gain {g}"
            );
            scoring += usize::from(g > 0.0);
            zero_bounds += usize::from(b == 0.0);
            tight += usize::from(b < 0.25 * trivial);
        }
        assert!(scoring > 20, "{what}: {scoring} views score");
        assert!(zero_bounds > 5, "{what}: {zero_bounds} views bounded by 0");
        assert!(
            tight > 100,
            "{what}: {tight} bounds below a quarter of the trivial one"
        );
    }
    let (poi, _, _) = paper_gain_and_plain_cast();
    // Mostly observed (the cover masks), dense and TSDF.
    let bounds = aabb([0.6, -0.8, -0.1], [2.4, 0.8, 1.0]);
    let vs = 0.04;
    let dense = DenseStateMap::from_fn(bounds, vs, mostly_observed).unwrap();
    check(&dense, &poi, "mostly observed, dense");
    let mut tsdf =
        nbv_tsdf::TsdfVolume::new(nbv_tsdf::TsdfConfig::with_bounds(bounds, vs, 3.0)).unwrap();
    let d = tsdf.dims();
    for k in 0..d[2] {
        for j in 0..d[1] {
            for i in 0..d[0] {
                let c = tsdf.voxel_center(i as i64, j as i64, k as i64);
                let v = match mostly_observed(&c) {
                    VoxelState::Unknown => continue,
                    VoxelState::Occupied => nbv_tsdf::Voxel {
                        tsdf: -1000,
                        weight: 1,
                    },
                    VoxelState::Empty => nbv_tsdf::Voxel {
                        tsdf: 1000,
                        weight: 1,
                    },
                };
                tsdf.set_voxel(i, j, k, v);
            }
        }
    }
    check(&tsdf, &poi, "mostly observed, TSDF");
    // Mostly unknown around the POI (the cover fills the sphere: no mask).
    let poi2 = Sphere {
        center: Point3::new(1.5, 0.0, 0.35),
        radius: 0.4,
    };
    check(&cluttered(), &poi2, "cluttered, dense");
}

/// EXPLORATION bounds (tiles of rays, `VolumeMap::stops_every_ray_within`)
/// are admissible on a TSDF map at two voxel sizes, with the robot where
/// unknown space matters, and informative: many below half the trivial
/// bound `pixels * weight * max_range^2`.
#[test]
fn exploration_bounds_are_admissible_and_informative() {
    let (poi, _, _) = paper_gain_and_plain_cast();
    let bounds = aabb([0.6, -0.8, -0.1], [2.4, 0.8, 1.0]);
    for vs in [0.04, 0.02] {
        let mut tsdf =
            nbv_tsdf::TsdfVolume::new(nbv_tsdf::TsdfConfig::with_bounds(bounds, vs, 3.0)).unwrap();
        let d = tsdf.dims();
        for k in 0..d[2] {
            for j in 0..d[1] {
                for i in 0..d[0] {
                    let c = tsdf.voxel_center(i as i64, j as i64, k as i64);
                    let v = match mostly_observed(&c) {
                        VoxelState::Unknown => continue,
                        VoxelState::Occupied => nbv_tsdf::Voxel {
                            tsdf: -1000,
                            weight: 1,
                        },
                        VoxelState::Empty => nbv_tsdf::Voxel {
                            tsdf: 1000,
                            weight: 1,
                        },
                    };
                    tsdf.set_voxel(i, j, k, v);
                }
            }
        }
        let maps = ContextMaps::of(&tsdf);
        let ctx = maps.context(&tsdf, &poi, FeetPose::new(1.0, 0.0, 0.0));
        let cfg = GainConfig {
            width: 64,
            height: 48,
            ..Default::default()
        };
        let gain = RayCastGain::new(cfg).unwrap();
        let views = varied_views(&poi, 150);
        let (mut g, mut b) = (Vec::new(), Vec::new());
        gain.evaluate(&ctx, Behavior::Exploration, &views, &mut g);
        gain.bounds(&ctx, Behavior::Exploration, &views, &mut b);
        assert_eq!(b.len(), views.len());
        let trivial = (64 * 48) as f64 * cfg.pixel_weight() * cfg.max_range.powi(2);
        let (mut scoring, mut tight) = (0, 0);
        for (i, (&g, &b)) in g.iter().zip(&b).enumerate() {
            assert!(
                b.is_finite() && b >= g,
                "voxel {vs}: view {i}: bound {b} < gain {g}"
            );
            scoring += usize::from(g > 0.0);
            tight += usize::from(b < 0.5 * trivial);
        }
        assert!(scoring > 20, "voxel {vs}: {scoring} views score");
        assert!(
            tight > 30,
            "voxel {vs}: {tight} bounds below half the trivial one"
        );
    }
}
