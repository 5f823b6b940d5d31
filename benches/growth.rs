//! How the cost of EvaluatePoses and of integration grows.
//!
//! - EvaluatePoses (`RayCastGain`, 160 x 120, TARGET and the EXPLORATION
//!   rule) against the number of candidates: 144, 288 and 577 distinct
//!   TARGET views of the arena (1x, 2x, 4x);
//! - the same 144 views against the map's extent at 1.1 cm: the paper's
//!   arena (6 x 5 m), 2x and 4x its floor area (sides times sqrt 2 and 2),
//!   walls at the bounds, the same objects around the POI, the same
//!   initial look-around;
//! - integration of a fresh map against the number of frames fused (6, 12
//!   and 24 frames of 320 x 240 at 1.1 cm, full carving), the whole fusion
//!   timed.
//!
//! Results and the growth they show: BENCHMARKS.md.
use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use nbv_core::nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use nbv_core::{
    Aabb, Behavior, CameraIntrinsics, Candidate, DepthFrame, DepthImage, FeetPose, Fusion,
    GainEvaluator, GroundMapParams, PlanningContext, PrimitiveId, PrimitiveView, Sphere,
    ViewGenerator, VolumeMap,
};
use nbv_tsdf::{TsdfConfig, TsdfVolume};
use nbv_views::{GainConfig, NbvViewGenerator, RayCastGain, ViewParams};

/// The map's bounds for an area `scale` times the arena's (6 x 5 x 1.5 m).
fn bounds(scale: f64) -> Aabb {
    let s = scale.sqrt();
    Aabb {
        min: Point3::new(-3.0 * s, -2.5 * s, -0.1),
        max: Point3::new(3.0 * s, 2.5 * s, 1.5),
    }
}

/// Walls at the bounds, a floor, and the arena's objects around the POI.
fn scene(b: &Aabb) -> Vec<Aabb> {
    let bx = |a: [f64; 3], c: [f64; 3]| Aabb {
        min: Point3::from(a),
        max: Point3::from(c),
    };
    let (x0, x1, y0, y1) = (b.min.x, b.max.x, b.min.y, b.max.y);
    vec![
        bx([x1 - 0.15, y0, 0.0], [x1 - 0.05, y1, 1.5]),
        bx([x0 + 0.05, y0, 0.0], [x0 + 0.15, y1, 1.5]),
        bx([x0, y1 - 0.15, 0.0], [x1, y1 - 0.05, 1.5]),
        bx([x0, y0 + 0.05, 0.0], [x1, y0 + 0.15, 1.5]),
        bx([0.6, 0.1, 0.0], [1.0, 0.5, 0.3]),
        bx([0.75, 0.25, 0.3], [0.85, 0.35, 0.45]),
        bx([0.1, -0.3, 0.0], [0.3, 0.9, 1.2]),
        bx([1.3, -0.6, 0.0], [1.6, 0.2, 0.5]),
        bx([-1.0, 1.0, 0.0], [-0.4, 1.6, 0.8]),
        bx([1.8, 1.0, 0.0], [2.2, 1.5, 1.0]),
        bx([x0, y0, -0.05], [x1, y1, 0.0]),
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

fn camera(eye: Point3<f64>, yaw: f64, pitch: f64) -> Isometry3<f64> {
    let level = UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), -Vector3::z(), Vector3::x()]);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch)
        * level;
    Isometry3::from_parts(Translation3::from(eye.coords), rot)
}

/// The first `n` frames of the look-around from (-2, -1.5, 0.5): 12 yaws
/// at two pitches.
fn frames(b: &Aabb, n: usize) -> Vec<DepthFrame> {
    let boxes = scene(b);
    let k = CameraIntrinsics::xtion().scaled(320, 240);
    let eye = Point3::new(-2.0, -1.5, 0.5);
    (0..n)
        .map(|f| {
            let (i, pitch) = (f % 12, if f < 12 { 0.15 } else { 0.45 });
            let pose = camera(eye, i as f64 * std::f64::consts::TAU / 12.0, pitch);
            DepthFrame {
                image: render(&boxes, &pose, &k),
                intrinsics: k,
                pose,
                stamp: 0.0,
            }
        })
        .collect()
}

fn map_of(b: Aabb, frames: &[DepthFrame]) -> TsdfVolume {
    let mut map = TsdfVolume::new(TsdfConfig::with_bounds(b, 0.011, 3.0)).expect("TSDF config");
    for f in frames {
        map.integrate(f).expect("synthetic frame");
    }
    map
}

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

fn growth(c: &mut Criterion) {
    let poi = Sphere {
        center: Point3::new(0.8, 0.3, 0.3),
        radius: 0.5,
    };
    let params = GroundMapParams::default();
    let gain = RayCastGain::new(GainConfig::default()).expect("config");
    let generator =
        NbvViewGenerator::new(primitives(), primitives(), ViewParams::default()).expect("params");
    let mut group = c.benchmark_group("growth");
    group.sample_size(10);
    let mut gains = Vec::new();
    for scale in [1.0, 2.0, 4.0] {
        let b = bounds(scale);
        let map = map_of(b, &frames(&b, 24));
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
        let mut cands: Vec<Candidate> = Vec::new();
        ViewGenerator::<TsdfVolume>::generate(&generator, &ctx, Behavior::Target, &mut cands);
        assert!(cands.len() >= 577, "{} candidates", cands.len());
        eprintln!(
            "area x{scale}: {:?} voxels, {} MB",
            map.dims(),
            map.memory_bytes() / 1_000_000
        );
        // Candidates 1x, 2x, 4x on the arena; 1x on the larger maps.
        let counts: &[usize] = if scale == 1.0 {
            &[144, 288, 577]
        } else {
            &[144]
        };
        for &n in counts {
            // Every (577 / n)-th view: the subsets spread over the same ring.
            let step = 577 / n;
            let sub: Vec<Candidate> = cands.iter().step_by(step).take(n).copied().collect();
            for (name, behavior) in [
                ("target", Behavior::Target),
                ("exploration_rule", Behavior::Exploration),
            ] {
                group.bench_function(format!("evaluate_{name}/area_x{scale}/{n}_views"), |bch| {
                    bch.iter(|| gain.evaluate(&ctx, behavior, &sub, &mut gains))
                });
            }
        }
    }
    let b = bounds(1.0);
    let all = frames(&b, 24);
    for n in [6, 12, 24] {
        group.bench_function(format!("integrate_fresh_map/{n}_frames_320x240"), |bch| {
            bch.iter_batched(
                || TsdfVolume::new(TsdfConfig::with_bounds(b, 0.011, 3.0)).expect("config"),
                |mut map| {
                    for f in &all[..n] {
                        map.integrate(f).expect("synthetic frame");
                    }
                    map
                },
                BatchSize::LargeInput,
            )
        });
    }
    group.finish();
}

criterion_group!(benches, growth);
criterion_main!(benches);
