//! EvaluatePoses on a map of the project's reference size (Section III-D).
//!
//! A `nbv_tsdf::TsdfVolume` of 6 x 5 x 1.5 m (the paper's 4 x 3 m arena with
//! a margin; the paper gives no map volume) at 1.1 cm is filled with 24
//! synthetic depth frames (an initial look-around from the start pose) of a
//! scene of walls and boxes around the POI; then 577 TARGET candidates (the
//! paper's Scenario 1 count) from `NbvViewGenerator` are scored with
//! `RayCastGain` at 160 x 120, 320 x 240 and 640 x 480. The throughput is
//! in virtual-image pixels (one ray each before the TARGET fast path prunes
//! the rays that miss the POI sphere or the map's unknown cover); the
//! number of rays actually cast is printed once. Results: BENCHMARKS.md.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use nbv_core::nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use nbv_core::{
    Aabb, Behavior, CameraIntrinsics, Candidate, DepthFrame, DepthImage, FeetPose, Fusion,
    GainEvaluator, GroundMapParams, MapError, PlanningContext, PrimitiveId, PrimitiveView, Sphere,
    ViewGenerator, VolumeMap,
};
use nbv_tsdf::{TsdfConfig, TsdfVolume};
use nbv_views::{GainConfig, NbvViewGenerator, RayCastGain, UnobservedVoxelGain, ViewParams};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

/// The scene: walls of the default TSDF bounds and boxes around the POI.
fn scene() -> Vec<Aabb> {
    let b = |a: [f64; 3], c: [f64; 3]| Aabb {
        min: Point3::from(a),
        max: Point3::from(c),
    };
    vec![
        b([2.85, -2.5, 0.0], [2.95, 2.5, 1.5]),   // far wall
        b([-3.0, 2.35, 0.0], [3.0, 2.45, 1.5]),   // side wall
        b([-3.0, -2.45, 0.0], [3.0, -2.35, 1.5]), // side wall
        b([0.6, 0.1, 0.0], [1.0, 0.5, 0.3]),      // the table the POI stands on
        b([0.75, 0.25, 0.3], [0.85, 0.35, 0.45]), // the object of interest
        b([0.1, -0.3, 0.0], [0.3, 0.9, 1.2]),     // tall occluder
        b([1.3, -0.6, 0.0], [1.6, 0.2, 0.5]),     // low box behind
        b([-1.0, 1.0, 0.0], [-0.4, 1.6, 0.8]),    // clutter
        b([1.8, 1.0, 0.0], [2.2, 1.5, 1.0]),      // clutter
        b([-3.0, -2.5, -0.05], [3.0, 2.5, 0.0]),  // floor
    ]
}

/// Exact depth image of the boxes (slab test), z-depth along the optical axis.
fn render(boxes: &[Aabb], pose: &Isometry3<f64>, k: &CameraIntrinsics) -> DepthImage {
    let mut img = DepthImage::zeros(k.width, k.height);
    let o = Point3::from(pose.translation.vector);
    for v in 0..k.height {
        for u in 0..k.width {
            let r = k.pixel_ray(u, v);
            let ray = nbv_core::Ray {
                origin: o,
                dir: pose.rotation * r.normalize(),
            };
            let t = boxes
                .iter()
                .filter_map(|b| b.ray_interval(&ray))
                .filter(|&(_, t1)| t1 > 0.0)
                .map(|(t0, _)| t0.max(0.0))
                .fold(f64::INFINITY, f64::min);
            let z = t / r.norm();
            if z.is_finite() && z >= k.min_range && z <= k.max_range {
                img.data[v * k.width + u] = z as f32;
            }
        }
    }
    img
}

/// A camera at `eye` with heading `yaw` and downward `pitch` (optical frame).
fn camera(eye: Point3<f64>, yaw: f64, pitch: f64) -> Isometry3<f64> {
    let level = UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), -Vector3::z(), Vector3::x()]);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch)
        * level;
    Isometry3::from_parts(Translation3::from(eye.coords), rot)
}

fn arena_map() -> TsdfVolume {
    let mut map = TsdfVolume::new(TsdfConfig::default()).expect("default TSDF config");
    let boxes = scene();
    let k = CameraIntrinsics::xtion().scaled(320, 240);
    let eye = Point3::new(-2.0, -1.5, 0.5);
    for i in 0..12 {
        for pitch in [0.15, 0.45] {
            let pose = camera(eye, i as f64 * std::f64::consts::TAU / 12.0, pitch);
            let frame = DepthFrame {
                image: render(&boxes, &pose, &k),
                intrinsics: k,
                pose,
                stamp: 0.0,
            };
            map.integrate(&frame).expect("synthetic frame");
        }
    }
    map
}

/// Four primitives: head at 0.5 m, pitched 0.15 to 0.3 rad (d_l 1.33 to 0.68 m at z = 0.3).
fn primitives() -> Vec<PrimitiveView> {
    [0.15, 0.2, 0.25, 0.3]
        .iter()
        .enumerate()
        .map(|(i, &p)| PrimitiveView {
            id: PrimitiveId(i as u32),
            camera_in_feet: camera(Point3::new(0.03, 0.0, 0.5), 0.0, p),
            duration: 2.0,
        })
        .collect()
}

fn views(c: &mut Criterion) {
    let t = Instant::now();
    let map = arena_map();
    eprintln!(
        "arena map: {:?} voxels, {} MB, built in {:.1} s",
        map.dims(),
        map.memory_bytes() / 1_000_000,
        t.elapsed().as_secs_f64()
    );
    let poi = Sphere {
        center: Point3::new(0.8, 0.3, 0.3),
        radius: 0.5,
    };
    let params = GroundMapParams::default();
    let ground = map
        .ground_maps(&params, &nbv_core::RobotRegions::none())
        .expect("ground maps");
    let collision = map
        .collision_grid(&params, &nbv_core::RobotRegions::none())
        .expect("collision grid");
    let ctx = PlanningContext {
        map: &map,
        poi: &poi,
        feet: FeetPose::new(-2.0, -1.5, 0.0),
        ground: &ground,
        collision: &collision,
        ground_params: &params,
        regions: &nbv_core::RobotRegions::none(),
    };
    let generator =
        NbvViewGenerator::new(primitives(), primitives(), ViewParams::default()).expect("params");
    let mut cands: Vec<Candidate> = Vec::new();
    ViewGenerator::<TsdfVolume>::generate(&generator, &ctx, Behavior::Target, &mut cands);
    cands.truncate(577);
    assert_eq!(cands.len(), 577);
    eprintln!(
        "unknown voxels in the POI sphere: {}",
        map.unknown_in_sphere(poi.center, poi.radius)
    );

    let mut group = c.benchmark_group("views");
    group.sample_size(10);
    let mut gains = Vec::new();
    // 577 views at 160 x 120; at the higher resolutions a subset (every
    // 9th or 36th view: 64 or 16 views) to keep the run within minutes on
    // 2 cores. Views are independent, so the time scales linearly to 577.
    for (w, h, every) in [(160, 120, 1), (320, 240, 9), (640, 480, 36)] {
        let sub: Vec<Candidate> = cands.iter().step_by(every).copied().collect();
        let gain = RayCastGain::new(GainConfig {
            width: w,
            height: h,
            ..Default::default()
        })
        .expect("config");
        let n = sub.len();
        group.throughput(Throughput::Elements((n * w * h) as u64));
        let mut printed = false;
        group.bench_function(format!("raycast_gain_target_{n}_views/{w}x{h}"), |b| {
            if !printed {
                printed = true;
                let near = near_sphere_rays(&gain, &map, &poi, &sub);
                let counting = Counting {
                    map: &map,
                    casts: AtomicUsize::new(0),
                };
                let cctx = PlanningContext {
                    map: &counting,
                    poi: &poi,
                    feet: ctx.feet,
                    ground: ctx.ground,
                    collision: ctx.collision,
                    ground_params: ctx.ground_params,
                    regions: ctx.regions,
                };
                gain.evaluate(&cctx, Behavior::Target, &sub, &mut gains);
                let cast = counting.casts.load(Ordering::Relaxed);
                let t = Instant::now();
                gain.evaluate(&ctx, Behavior::Target, &sub, &mut gains);
                let s = t.elapsed().as_secs_f64();
                let best = gains.iter().copied().fold(0.0, f64::max);
                let above = gains.iter().filter(|&&g| g >= 5500.0).count();
                eprintln!(
                    "{w}x{h}, {n} views: {} pixel rays, {near} within a voxel of the POI sphere, \
                     {cast} cast after the unknown-cover mask; one evaluation {s:.2} s; \
                     best gain {best:.0}, {above} views >= g_th",
                    n * w * h
                );
            }
            b.iter(|| gain.evaluate(&ctx, Behavior::Target, &sub, &mut gains))
        });
    }
    let cfg = GainConfig::default();
    group.throughput(Throughput::Elements((577 * cfg.width * cfg.height) as u64));
    let gain = RayCastGain::new(cfg).expect("config");
    group.bench_function("raycast_gain_exploration_rule_577_views/160x120", |b| {
        b.iter(|| gain.evaluate(&ctx, Behavior::Exploration, &cands, &mut gains))
    });
    let sub: Vec<Candidate> = cands.iter().step_by(36).copied().collect();
    group.throughput(Throughput::Elements(
        (sub.len() * cfg.width * cfg.height) as u64,
    ));
    let unobserved = UnobservedVoxelGain::with_config(cfg).expect("config");
    group.bench_function(
        format!("unobserved_voxel_gain_target_{}_views/160x120", sub.len()),
        |b| b.iter(|| unobserved.evaluate(&ctx, Behavior::Target, &sub, &mut gains)),
    );
    group.throughput(Throughput::Elements(1));
    group.bench_function("generate_and_filter_target", |b| {
        b.iter(|| {
            let mut out = Vec::new();
            ViewGenerator::<TsdfVolume>::generate(&generator, &ctx, Behavior::Target, &mut out);
            ViewGenerator::<TsdfVolume>::filter(&generator, &ctx, &mut out);
            out.len()
        })
    });
    group.finish();
}

/// The map, counting the rays cast.
struct Counting<'a> {
    map: &'a TsdfVolume,
    casts: AtomicUsize,
}

impl VolumeMap for Counting<'_> {
    fn voxel_size(&self) -> f64 {
        self.map.voxel_size()
    }
    fn bounds(&self) -> Aabb {
        self.map.bounds()
    }
    fn state(&self, p: Point3<f64>) -> nbv_core::VoxelState {
        self.map.state(p)
    }
    fn cast(
        &self,
        ray: &nbv_core::Ray,
        max_range: f64,
        stop: &nbv_core::StopRule<'_>,
    ) -> nbv_core::RayHit {
        self.casts.fetch_add(1, Ordering::Relaxed);
        self.map.cast(ray, max_range, stop)
    }
    fn voxel_dims(&self) -> [usize; 3] {
        self.map.voxel_dims()
    }
    fn voxel_state(&self, v: [usize; 3]) -> nbv_core::VoxelState {
        self.map.voxel_state(v)
    }
    fn ground_maps(
        &self,
        p: &GroundMapParams,
        r: &nbv_core::RobotRegions,
    ) -> Result<nbv_core::GroundMaps, MapError> {
        self.map.ground_maps(p, r)
    }
    fn collision_grid(
        &self,
        p: &GroundMapParams,
        r: &nbv_core::RobotRegions,
    ) -> Result<nbv_core::VoxelGrid, MapError> {
        self.map.collision_grid(p, r)
    }
    fn unknown_in_sphere(&self, center: Point3<f64>, radius: f64) -> usize {
        self.map.unknown_in_sphere(center, radius)
    }
    fn unknown_cover(&self, sphere: &Sphere, out: &mut Vec<Aabb>) {
        self.map.unknown_cover(sphere, out)
    }
}

/// Rays that come within one voxel of the POI sphere (the TARGET fast path
/// casts at most these).
fn near_sphere_rays(
    gain: &RayCastGain,
    map: &TsdfVolume,
    poi: &Sphere,
    cands: &[Candidate],
) -> usize {
    let k = gain.config().virtual_intrinsics();
    let r = poi.radius + 0.87 * map.voxel_size();
    let mut n = 0;
    for c in cands {
        let o = c.view.translation.vector;
        for v in 0..k.height {
            for u in 0..k.width {
                let d = c.view.rotation * k.pixel_ray(u, v).normalize();
                let oc = o - poi.center.coords;
                let b = d.dot(&oc);
                let disc = b * b - (oc.norm_squared() - r * r);
                if disc > 0.0 && -b + disc.sqrt() > 0.0 {
                    n += 1;
                }
            }
        }
    }
    n
}

criterion_group!(benches, views);
criterion_main!(benches);
