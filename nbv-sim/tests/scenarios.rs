//! The paper's scenarios have the visibility structure Section IV-B
//! describes: in Scenario 1 the panel hides most of the cone from the start, the cone
//! is seen through an opening from standing positions beside the low
//! obstacles, and leaning sideways there sees more; in Scenario 2 the
//! barrier hides the POI from the start and its other side is open.

#![allow(clippy::unwrap_used)]

use nalgebra::{Point3, Vector3};
use nbv_sim::{HitTarget, Scene, World};

fn load(name: &str) -> (Scene, World) {
    let s = Scene::from_file(format!("{}/../scenes/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap();
    let w = World::new(&s).unwrap();
    (s, w)
}

/// Surface points of the named objects: first hits of rays shot at them
/// from a ring of directions around and above.
fn surface_points(s: &Scene, w: &World, names: &[&str]) -> Vec<(usize, Point3<f64>)> {
    let mut out = Vec::new();
    for (i, o) in s.objects.iter().enumerate() {
        if !names.contains(&o.name.as_str()) {
            continue;
        }
        let c = Point3::from(o.pose.translation.vector);
        for k in 0..300 {
            let z = 1.0 - (k as f64 + 0.5) / 300.0 * 1.2;
            let phi = k as f64 * 2.399963;
            let r = (1.0 - z * z).max(0.0).sqrt();
            let d = Vector3::new(r * phi.cos(), r * phi.sin(), z);
            let from = c + d * 1.0;
            if let Some(h) = w.cast_ray(from, -d, 2.0, &[]) {
                if h.target == HitTarget::Object(i) {
                    out.push((i, from - d * h.toi));
                }
            }
        }
    }
    assert!(out.len() > 100);
    out
}

fn visible(w: &World, eye: Point3<f64>, pts: &[(usize, Point3<f64>)]) -> f64 {
    let n = pts
        .iter()
        .filter(|(i, p)| {
            let d = p - eye;
            let dist = d.norm();
            w.cast_ray(eye, d / dist, dist + 0.01, &[])
                .is_some_and(|h| h.target == HitTarget::Object(*i) && (h.toi - dist).abs() < 1e-3)
        })
        .count();
    n as f64 / pts.len() as f64
}

/// Fraction of points on a grid inside the sphere with a clear line of sight.
fn sphere_visible(w: &World, eye: Point3<f64>, poi: &nbv_core::Poi) -> f64 {
    let (mut seen, mut all) = (0, 0);
    let n = 8;
    for i in 0..n {
        for j in 0..n {
            for k in 0..n {
                let o = Vector3::new(i as f64, j as f64, k as f64) * (2.0 / (n - 1) as f64)
                    - Vector3::repeat(1.0);
                if o.norm() > 1.0 {
                    continue;
                }
                let p = poi.center + o * poi.radius;
                if p.z < 0.01 {
                    continue;
                }
                all += 1;
                let d = p - eye;
                if w.cast_ray(eye, d.normalize(), d.norm() - 1e-6, &[])
                    .is_none()
                {
                    seen += 1;
                }
            }
        }
    }
    seen as f64 / all as f64
}

/// The camera of a standing robot at feet (x, y) facing the POI: 0.5 m up,
/// 5 cm ahead of the feet; `lean` metres sideways (left positive).
fn eye(s: &Scene, x: f64, y: f64, lean: f64) -> Point3<f64> {
    let f = Vector3::new(s.poi.center.x - x, s.poi.center.y - y, 0.0).normalize();
    let side = Vector3::new(-f.y, f.x, 0.0);
    Point3::new(x, y, 0.5) + f * 0.05 + side * lean
}

#[test]
fn scenario1_panel_hides_the_cone_from_the_start_and_openings_show_it() {
    let (s, w) = load("scenario1.toml");
    let pts = surface_points(&s, &w, &["cone", "table"]);
    // From the start the panel hides nearly all of the cone and the table...
    let f = visible(&w, eye(&s, s.start.x, s.start.y, 0.0), &pts);
    assert!(f < 0.1, "cone and table in view from the start: {f}");
    // ... but not the whole POI sphere: its east part is seen past the
    // panel's edge, over the wall.
    let e = eye(&s, s.start.x, s.start.y, 0.0);
    let f = sphere_visible(&w, e, &s.poi);
    assert!(
        f > 0.05 && f < 0.6,
        "fraction of the POI sphere in view from the start: {f}"
    );
    // Standing beside the low obstacles, near the west opening, the cone is
    // seen through the opening; leaning towards the opening sees much more.
    let stand = visible(&w, eye(&s, 0.75, 2.35, 0.0), &pts);
    let lean = visible(&w, eye(&s, 0.75, 2.35, 0.12), &pts).max(visible(
        &w,
        eye(&s, 0.75, 2.35, -0.12),
        &pts,
    ));
    assert!(stand > 0.1, "standing near the opening sees {stand}");
    assert!(lean > stand + 0.1, "leaning sees {lean}, standing {stand}");
    // One step further east, standing sees almost nothing and leaning a lot.
    let stand = visible(&w, eye(&s, 0.95, 2.35, 0.0), &pts);
    let lean = visible(&w, eye(&s, 0.95, 2.35, 0.12), &pts).max(visible(
        &w,
        eye(&s, 0.95, 2.35, -0.12),
        &pts,
    ));
    assert!(stand < 0.05 && lean > 0.05, "stand {stand}, lean {lean}");
    // The low obstacles stop the robot from walking up to the openings.
    let foot = parry3d_f64::shape::SharedShape::ball(0.1);
    for x in [1.05, 2.95] {
        let at = nalgebra::Isometry3::translation(x, 2.9, 0.1);
        assert!(w.first_contact(&[(at, foot.clone())]).is_some());
    }
}

#[test]
fn scenario2_barrier_hides_the_poi_from_the_start_and_its_far_side_is_open() {
    let (s, w) = load("scenario2.toml");
    let pts = surface_points(&s, &w, &["jug", "pedestal"]);
    assert!(visible(&w, eye(&s, s.start.x, s.start.y, 0.0), &pts) < 0.01);
    assert!(visible(&w, eye(&s, 2.4, 2.2, 0.0), &pts) > 0.3);
}
