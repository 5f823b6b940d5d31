//! Gains against analytic ground truth on dense maps: the unknown half
//! space and its hand counts, the TARGET sphere, rear-side gains, and
//! unknown space nearer than the minimum range.
#![allow(clippy::unwrap_used)]
mod common;

use common::{aabb, look_at, view_along_x, ContextMaps};
use nbv_core::nalgebra::{Point3, Vector3};
use nbv_core::{Behavior, Sphere, VoxelState};
use nbv_views::{
    DenseStateMap, GainConfig, OcclusionAwareGain, RayCastGain, RearSideEntropyGain,
    RearSideVoxelGain, UnobservedVoxelGain,
};

/// Empty for x < 1 m, unknown beyond (2 cm voxels, a boundary at x = 1).
fn unknown_beyond_one_metre() -> DenseStateMap {
    DenseStateMap::from_fn(aabb([-0.5, -1.0, -1.0], [2.0, 1.0, 1.0]), 0.02, |p| {
        if p.x < 1.0 {
            VoxelState::Empty
        } else {
            VoxelState::Unknown
        }
    })
    .unwrap()
}

/// Continuous eq. (11) for a camera 1 m in front of an unknown half-space:
/// fx fy times the integral of (1 + x^2 + y^2) over the normalised image plane.
fn analytic_plane_gain() -> f64 {
    let k = nbv_core::CameraIntrinsics::xtion();
    let (x, y) = (320.0 / k.fx, 240.0 / k.fy);
    k.fx * k.fy * (4.0 * x * y + 4.0 / 3.0 * x.powi(3) * y + 4.0 / 3.0 * x * y.powi(3))
}

#[test]
fn unknown_half_space_gets_the_analytic_gain() {
    let map = unknown_beyond_one_metre();
    let poi = Sphere {
        center: Point3::new(1.5, 0.0, 0.0),
        radius: 0.3,
    };
    let truth = analytic_plane_gain();
    for (w, h) in [(160, 120), (80, 60), (32, 24)] {
        let gain = RayCastGain::new(GainConfig {
            width: w,
            height: h,
            ..Default::default()
        })
        .unwrap();
        let g = gain.view_gain(&map, &poi, Behavior::Exploration, &view_along_x());
        let rel = (g - truth).abs() / truth;
        assert!(
            rel < 0.02,
            "{w}x{h}: {g} vs analytic {truth} ({:.3}%)",
            rel * 100.0
        );
    }
    // Looking away sees only empty space and the map's edge: no gain.
    let gain = RayCastGain::default();
    let back = look_at(Point3::origin(), Point3::new(-1.0, 0.0, 0.0));
    assert_eq!(
        gain.view_gain(&map, &poi, Behavior::Exploration, &back),
        0.0
    );
}

#[test]
fn target_counts_only_the_unknown_poi_sphere() {
    // Everything empty but an unknown ball of radius 0.3 m at 1.2 m; 5 mm voxels.
    let poi = Sphere {
        center: Point3::new(1.2, 0.0, 0.0),
        radius: 0.3,
    };
    let map = DenseStateMap::from_fn(aabb([0.8, -0.4, -0.4], [1.6, 0.4, 0.4]), 0.005, |p| {
        if poi.contains(p) {
            VoxelState::Unknown
        } else {
            VoxelState::Empty
        }
    })
    .unwrap();
    let gain = RayCastGain::default();
    let view = view_along_x();
    // Ground truth: the exact ray-sphere entry distance of every virtual pixel.
    let k = gain.config().virtual_intrinsics();
    let mut truth = 0.0;
    for v in 0..k.height {
        for u in 0..k.width {
            let d = view.rotation * k.pixel_ray(u, v).normalize();
            let b = d.dot(&(Point3::origin() - poi.center));
            let c = poi.center.coords.norm_squared() - poi.radius * poi.radius;
            let disc = b * b - c;
            if disc > 0.0 {
                let t = -b - disc.sqrt();
                truth += t * t;
            }
        }
    }
    truth *= gain.config().pixel_weight();
    let g = gain.view_gain(&map, &poi, Behavior::Target, &view);
    // The voxelised ball (5 mm voxels, counted by centre) is not the
    // sphere: its silhouette is about half a voxel wider.
    assert!((g - truth).abs() / truth < 0.03, "{g} vs {truth}");
    // Moving the POI sphere off the unknown ball leaves nothing to see in TARGET.
    let elsewhere = Sphere {
        center: Point3::new(1.2, 0.0, 0.39),
        radius: 0.05,
    };
    assert_eq!(
        gain.view_gain(&map, &elsewhere, Behavior::Target, &view),
        0.0
    );
}

#[test]
fn volumetric_gains_match_hand_counts_on_the_half_space() {
    let map = unknown_beyond_one_metre();
    let poi = Sphere {
        center: Point3::new(1.5, 0.0, 0.0),
        radius: 0.3,
    };
    let cfg = GainConfig {
        width: 64,
        height: 48,
        ..Default::default()
    };
    let view = view_along_x();
    let w = cfg.pixel_weight();
    // Unobserved voxels: each ray walks through unknown from x = 1 to x = 2
    // (the map's end) or to 2 m of range, one sample per 2 cm.
    let k = cfg.virtual_intrinsics();
    let mut truth = 0.0;
    for v in 0..k.height {
        for u in 0..k.width {
            let d = (view.rotation * k.pixel_ray(u, v)).normalize();
            let t0 = 1.0 / d.x;
            let t1 = (2.0 / d.x).min(2.0);
            truth += ((t1 - t0) / 0.02).max(0.0);
        }
    }
    let g = UnobservedVoxelGain::with_config(cfg).unwrap().view_gain(
        &map,
        &poi,
        Behavior::Exploration,
        &view,
    ) / w;
    assert!((g - truth).abs() / truth < 0.02, "{g} vs {truth}");
    // Occlusion-aware: visibility halves per unknown voxel, 1 bit each,
    // so every ray into unknown space gets about 2 bits.
    let g = OcclusionAwareGain::new(cfg, Default::default())
        .unwrap()
        .view_gain(&map, &poi, Behavior::Exploration, &view)
        / w;
    let rays = (k.width * k.height) as f64;
    assert!(
        (g - 2.0 * rays).abs() / (2.0 * rays) < 0.01,
        "{g} vs {}",
        2.0 * rays
    );
}

#[test]
fn rear_side_gains_reward_surfaces_with_an_unknown_back() {
    // A wall at x in [1.0, 1.04); behind it unknown for y > 0, empty for y < 0.
    let map = DenseStateMap::from_fn(aabb([-0.5, -1.0, -1.0], [2.0, 1.0, 1.0]), 0.02, |p| {
        if p.x >= 1.0 && p.x < 1.04 {
            VoxelState::Occupied
        } else if p.x >= 1.04 && p.y > 0.0 {
            VoxelState::Unknown
        } else {
            VoxelState::Empty
        }
    })
    .unwrap();
    let poi = Sphere {
        center: Point3::new(1.5, 0.0, 0.0),
        radius: 0.3,
    };
    let cfg = GainConfig {
        width: 64,
        height: 48,
        ..Default::default()
    };
    let view = view_along_x();
    let k = cfg.virtual_intrinsics();
    let mut truth = 0.0;
    for v in 0..k.height {
        for u in 0..k.width {
            let d: Vector3<f64> = (view.rotation * k.pixel_ray(u, v)).normalize();
            truth += f64::from(u8::from(d.y * (1.05 / d.x) > 0.0));
        }
    }
    let g = RearSideVoxelGain::new(cfg, Default::default())
        .unwrap()
        .view_gain(&map, &poi, Behavior::Exploration, &view)
        / cfg.pixel_weight();
    assert!((g - truth).abs() / truth < 0.02, "{g} vs {truth}");
    let e = RearSideEntropyGain::new(cfg, Default::default())
        .unwrap()
        .view_gain(&map, &poi, Behavior::Exploration, &view);
    assert!(
        e > 2.0 * g * cfg.pixel_weight(),
        "several unknown voxels behind each such hit: {e}"
    );
}

/// Empty space with an unknown POI ball 1.2 m ahead of a camera at the
/// origin looking along +x, and an unknown slab `x in [x0, x0 + 0.06]`
/// across the whole view (none when `x0` is `None`); 2 cm voxels.
fn ball_behind_slab(x0: Option<f64>) -> DenseStateMap {
    DenseStateMap::from_fn(aabb([-0.3, -1.0, -1.0], [2.0, 1.0, 1.0]), 0.02, move |p| {
        let in_slab = x0.is_some_and(|x0| p.x >= x0 && p.x <= x0 + 0.06);
        if in_slab || (p - Point3::new(1.2, 0.0, 0.0)).norm() < 0.25 {
            VoxelState::Unknown
        } else {
            VoxelState::Empty
        }
    })
    .unwrap()
}

#[test]
fn unknown_space_nearer_than_min_range_hides_the_target() {
    // The Xtion measures nothing nearer than 0.5 m (z-depth): an unknown
    // slab 0.2 m ahead may be a surface the sensor cannot see, and then
    // nothing behind it is revealed. The same slab 0.7 m ahead is passed
    // through, as eq. 10 says for unknown voxels outside the POI sphere.
    let poi = Sphere {
        center: Point3::new(1.2, 0.0, 0.0),
        radius: 0.25,
    };
    let gain = RayCastGain::new(GainConfig {
        width: 64,
        height: 48,
        ..Default::default()
    })
    .unwrap();
    let view = view_along_x();
    let clear = gain.view_gain(&ball_behind_slab(None), &poi, Behavior::Target, &view);
    let near = gain.view_gain(&ball_behind_slab(Some(0.2)), &poi, Behavior::Target, &view);
    let far = gain.view_gain(&ball_behind_slab(Some(0.7)), &poi, Behavior::Target, &view);
    assert!(clear > 5500.0, "the ball must be worth a view: {clear}");
    assert_eq!(near, 0.0);
    assert!((far - clear).abs() <= 1e-9 * clear, "{far} vs {clear}");
    // EXPLORATION: the near slab is the first unknown voxel of every ray,
    // nearer than min_range: nothing to reveal; the far slab scores.
    let near_e = gain.view_gain(
        &ball_behind_slab(Some(0.2)),
        &poi,
        Behavior::Exploration,
        &view,
    );
    let far_e = gain.view_gain(
        &ball_behind_slab(Some(0.7)),
        &poi,
        Behavior::Exploration,
        &view,
    );
    assert_eq!(near_e, 0.0);
    assert!(far_e > 0.0);
}

/// Empty space with the unknown POI ball of [`ball_behind_slab`] and an
/// *occupied* slab `x in [0.2, 0.26]` across the view.
fn ball_behind_occupied_slab() -> DenseStateMap {
    DenseStateMap::from_fn(aabb([-0.3, -1.0, -1.0], [2.0, 1.0, 1.0]), 0.02, |p| {
        if p.x >= 0.2 && p.x <= 0.26 {
            VoxelState::Occupied
        } else if (p - Point3::new(1.2, 0.0, 0.0)).norm() < 0.25 {
            VoxelState::Unknown
        } else {
            VoxelState::Empty
        }
    })
    .unwrap()
}

#[test]
fn the_prospective_target_score_leaves_near_unknown_space_to_be_seen() {
    // What the planner's check for TARGET views left scores: unknown space
    // within min_range (the slab 0.2 m ahead) may turn out empty once seen,
    // so the view keeps the gain it has without the slab; a known surface
    // there hides the ball for good. Every score lies between the TARGET
    // gain and its bound.
    use nbv_core::{Candidate, FeetPose, GainEvaluator};
    let poi = Sphere {
        center: Point3::new(1.2, 0.0, 0.0),
        radius: 0.25,
    };
    let gain = RayCastGain::new(GainConfig {
        width: 64,
        height: 48,
        ..Default::default()
    })
    .unwrap();
    let view = Candidate {
        view: view_along_x(),
        feet: FeetPose::new(0.0, 0.0, 0.0),
        primitive: nbv_core::PrimitiveId(0),
        aim: poi.center,
    };
    let score = |map: &DenseStateMap| {
        let maps = ContextMaps::of(map);
        let ctx = maps.context(map, &poi, FeetPose::new(0.0, 0.0, 0.0));
        let views = [view];
        let (mut t, mut p, mut b) = (Vec::new(), Vec::new(), Vec::new());
        gain.evaluate(&ctx, Behavior::Target, &views, &mut t);
        gain.prospective_target(&ctx, &views, &mut p);
        gain.bounds(&ctx, Behavior::Target, &views, &mut b);
        assert!(t[0] <= p[0] && p[0] <= b[0], "{t:?} <= {p:?} <= {b:?}");
        (t[0], p[0])
    };
    let (clear_t, clear_p) = score(&ball_behind_slab(None));
    assert!(clear_t > 5500.0, "the ball must be worth a view: {clear_t}");
    assert_eq!(clear_p, clear_t);
    let (near_t, near_p) = score(&ball_behind_slab(Some(0.2)));
    assert_eq!(near_t, 0.0);
    assert!(
        (near_p - clear_t).abs() <= 1e-9 * clear_t,
        "{near_p} vs {clear_t}"
    );
    assert_eq!(score(&ball_behind_occupied_slab()), (0.0, 0.0));
}
