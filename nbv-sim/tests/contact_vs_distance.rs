//! Two independent parry paths agree: a ball of radius r at p touches the
//! scene exactly when the signed distance at p is below r (checked away from
//! the boundary), on the paper's Scenario 1.

#![allow(clippy::unwrap_used)]

use nalgebra::{Isometry3, Point3};
use nbv_sim::{Scene, World};
use parry3d_f64::shape::SharedShape;
use proptest::prelude::*;
use std::sync::OnceLock;

fn world() -> &'static World {
    static W: OnceLock<World> = OnceLock::new();
    W.get_or_init(|| {
        let s = Scene::from_file(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scenes/scenario1.toml"
        ))
        .unwrap();
        let mut w = World::new(&s).unwrap();
        w.set_floor_tolerance(0.0);
        w
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn ball_contact_iff_distance_below_radius(
        x in -0.5f64..4.5, y in -0.5f64..4.4, z in 0.0f64..1.2, r in 0.02f64..0.3,
    ) {
        let w = world();
        let p = Point3::new(x, y, z);
        let d = w.signed_distance(p);
        prop_assume!((d - r).abs() > 1e-6);
        let ball = vec![(Isometry3::translation(x, y, z), SharedShape::ball(r))];
        let hit = w.first_contact(&ball);
        prop_assert_eq!(hit.is_some(), d < r, "d = {}, r = {}, hit = {:?}", d, r, hit);
    }
}
