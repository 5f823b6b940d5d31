//! Shared helpers of the integration tests: synthetic primitives and maps.
#![allow(dead_code)]

use nbv_core::nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use nbv_core::{Aabb, PrimitiveId, PrimitiveView};

/// A primitive whose final camera sits `fwd` ahead of the feet at height
/// `h`, pitched down by `pitch` and turned left by `yaw` (radians).
pub fn prim(id: u32, h: f64, fwd: f64, pitch: f64, yaw: f64) -> PrimitiveView {
    // Optical frame looking along +x of F: z_C = x_F, x_C = -y_F, y_C = -z_F.
    let level = UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), -Vector3::z(), Vector3::x()]);
    let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch)
        * level;
    PrimitiveView {
        id: PrimitiveId(id),
        camera_in_feet: Isometry3::from_parts(Translation3::new(fwd, 0.01, h), rot),
        duration: 1.0,
    }
}

/// A NAO-like set: head height 0.45 to 0.55 m, pitches 0.1 to 0.9 rad, yaws -0.6 to 0.6 rad.
pub fn prim_set() -> Vec<PrimitiveView> {
    let mut v = Vec::new();
    let mut id = 0;
    for hi in 0..3 {
        for pi in 0..5 {
            for yi in 0..3 {
                v.push(prim(
                    id,
                    0.45 + 0.05 * hi as f64,
                    0.03,
                    0.1 + 0.2 * pi as f64,
                    -0.6 + 0.6 * yi as f64,
                ));
                id += 1;
            }
        }
    }
    v
}

/// A camera at `eye` looking at `at` (optical frame: z forward, y down).
pub fn look_at(eye: Point3<f64>, at: Point3<f64>) -> Isometry3<f64> {
    let z = (at - eye).normalize();
    let rot = UnitQuaternion::face_towards(&z, &-Vector3::z());
    Isometry3::from_parts(Translation3::from(eye.coords), rot)
}

pub fn aabb(a: [f64; 3], b: [f64; 3]) -> Aabb {
    Aabb::new(Point3::from(a), Point3::from(b)).unwrap()
}

/// A camera at the origin looking along +x.
pub fn view_along_x() -> Isometry3<f64> {
    look_at(Point3::origin(), Point3::new(1.0, 0.0, 0.0))
}

/// The derived maps a planning context borrows, built from a map with the
/// default ground-map parameters and no robot regions.
pub struct ContextMaps {
    pub params: nbv_core::GroundMapParams,
    pub regions: nbv_core::RobotRegions,
    pub ground: nbv_core::GroundMaps,
    pub collision: nbv_core::VoxelGrid,
}

impl ContextMaps {
    pub fn of<M: nbv_core::VolumeMap>(map: &M) -> Self {
        let params = nbv_core::GroundMapParams::default();
        let regions = nbv_core::RobotRegions::none();
        let ground = map.ground_maps(&params, &regions).unwrap();
        let collision = map.collision_grid(&params, &regions).unwrap();
        Self {
            params,
            regions,
            ground,
            collision,
        }
    }

    /// A planning context over `map` (the one these maps were built from)
    /// with the feet at `feet`.
    pub fn context<'a, M>(
        &'a self,
        map: &'a M,
        poi: &'a nbv_core::Poi,
        feet: nbv_core::FeetPose,
    ) -> nbv_core::PlanningContext<'a, M> {
        nbv_core::PlanningContext {
            map,
            poi,
            feet,
            ground: &self.ground,
            collision: &self.collision,
            ground_params: &self.params,
            regions: &self.regions,
        }
    }
}
