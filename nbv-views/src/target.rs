//! GenPOIViewPoses: view poses aimed at the primary POI (Section III-B,
//! eq. (3)-(6)).
//!
//! For a primitive `J_l` with final camera pose `F_T_C` (optical frame, in
//! the feet frame), let `t` be the camera origin and `a` the unit optical
//! axis, both in F. The feet frame is placed in the POI's ground frame O by
//! a rotation `theta` about z and a translation `(x, y, 0)`, neither of which
//! changes z, so the third row of eq. (4) reads (eq. 5)
//!
//! ```text
//! t_z + d_l a_z = z_poi   =>   d_l = (z_poi - t_z) / a_z
//! ```
//!
//! When `d_l` is outside `(r_min, r_max)` (or `a_z` is 0) the primitive gives
//! no view. Otherwise the first two rows give, for every sampled heading
//! `theta_h = h s_theta`,
//!
//! ```text
//! (x, y) = -R_z(theta_h) (t_xy + d_l a_xy)
//! ```
//!
//! a circle around the POI's ground projection; the feet pose in W is that
//! plus `(x_poi, y_poi)`, and the view is `V_i = W_T_O O_T_F F_T_C` (eq. 6).
//! By construction the optical axis of `V_i` passes through the POI at
//! distance `d_l`.

use crate::params::ViewParams;
use nalgebra::{Isometry3, Point3, Vector2, Vector3};
use nbv_core::{Candidate, FeetPose, PrimitiveView};

/// What one GenPOIViewPoses call did.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct TargetStats {
    /// Primitives considered.
    pub primitives: usize,
    /// Primitives whose `d_l` fell outside `(r_min, r_max)` or whose axis
    /// is horizontal (no views).
    pub out_of_range: usize,
    /// Views generated.
    pub views: usize,
}

/// Camera origin `t` and unit optical axis `a` of a primitive, in the feet frame.
#[inline]
pub(crate) fn camera_origin_axis(camera_in_feet: &Isometry3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let t = camera_in_feet.translation.vector;
    let a = camera_in_feet.rotation * Vector3::z();
    (t, a)
}

/// Solves eq. (5): the distance `d_l` along the optical axis at which the
/// camera reaches height `z`; `None` when the axis is (nearly) horizontal or
/// `d_l` is outside the sensor range.
#[inline]
pub(crate) fn solve_distance(
    t: &Vector3<f64>,
    a: &Vector3<f64>,
    z: f64,
    params: &ViewParams,
) -> Option<f64> {
    if a.z.abs() <= params.min_axis_z {
        return None;
    }
    let d = (z - t.z) / a.z;
    (d.is_finite() && params.in_range(d)).then_some(d)
}

/// The feet pose that puts `target` on the optical axis at distance `d`
/// with heading `theta` (the first two rows of eq. (4), then W = O + target).
#[inline]
pub(crate) fn feet_for(
    t: &Vector3<f64>,
    a: &Vector3<f64>,
    d: f64,
    theta: f64,
    target: &Point3<f64>,
) -> FeetPose {
    let h = Vector2::new(t.x + d * a.x, t.y + d * a.y);
    let (s, c) = theta.sin_cos();
    let rx = c * h.x - s * h.y;
    let ry = s * h.x + c * h.y;
    FeetPose::new(target.x - rx, target.y - ry, theta)
}

/// GenPOIViewPoses (eq. (3)-(6)): appends to `out` one candidate per
/// primitive and sampled heading whose optical axis passes through `poi`.
/// Primitives with a non-finite pose are skipped (counted as out of range).
pub fn target_views(
    primitives: &[PrimitiveView],
    poi: &Point3<f64>,
    params: &ViewParams,
    out: &mut Vec<Candidate>,
) -> TargetStats {
    let mut stats = TargetStats {
        primitives: primitives.len(),
        ..Default::default()
    };
    if !poi.iter().all(|v| v.is_finite()) {
        stats.out_of_range = primitives.len();
        return stats;
    }
    let n = params.heading_count();
    for prim in primitives {
        let (t, a) = camera_origin_axis(&prim.camera_in_feet);
        let Some(d) = t
            .iter()
            .chain(a.iter())
            .all(|v| v.is_finite())
            .then(|| solve_distance(&t, &a, poi.z, params))
            .flatten()
        else {
            stats.out_of_range += 1;
            continue;
        };
        for h in 0..n {
            let theta = nbv_core::geom::wrap_angle(h as f64 * params.s_theta);
            let feet = feet_for(&t, &a, d, theta, poi);
            out.push(Candidate {
                view: feet.to_isometry() * prim.camera_in_feet,
                feet,
                primitive: prim.id,
                aim: *poi,
            });
            stats.views += 1;
        }
    }
    stats
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};
    use nbv_core::PrimitiveId;

    /// A camera at height `h`, `fwd` ahead of the feet, pitched down by `pitch`.
    pub(crate) fn prim(id: u32, h: f64, fwd: f64, pitch: f64, yaw: f64) -> PrimitiveView {
        // Optical frame looking along +x of F: z_C = x_F, x_C = -y_F, y_C = -z_F.
        let level =
            UnitQuaternion::from_basis_unchecked(&[-Vector3::y(), -Vector3::z(), Vector3::x()]);
        let rot = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
            * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch)
            * level;
        PrimitiveView {
            id: PrimitiveId(id),
            camera_in_feet: Isometry3::from_parts(Translation3::new(fwd, 0.02, h), rot),
            duration: 1.0,
        }
    }

    #[test]
    fn every_optical_axis_passes_through_the_poi() {
        let poi = Point3::new(1.3, -0.4, 0.35);
        let prims: Vec<_> = (0..12)
            .map(|k| {
                prim(
                    k,
                    0.45 + 0.01 * k as f64,
                    0.05,
                    0.05 + 0.04 * k as f64,
                    0.1 * k as f64 - 0.5,
                )
            })
            .collect();
        let params = ViewParams::default();
        let mut out = Vec::new();
        let stats = target_views(&prims, &poi, &params, &mut out);
        assert_eq!(stats.views, out.len());
        assert_eq!(stats.views, (stats.primitives - stats.out_of_range) * 192);
        assert!(stats.views > 0 && stats.out_of_range > 0, "{stats:?}");
        for c in &out {
            let o = c.view.translation.vector;
            let z = c.view.rotation * Vector3::z();
            let w = poi.coords - o;
            let along = w.dot(&z);
            let off = (w - z * along).norm();
            assert!(off < 1e-3, "axis misses the POI by {off} m");
            assert!(along > params.r_min && along < params.r_max);
            assert_eq!(c.aim, poi);
        }
    }

    #[test]
    fn a_level_camera_gives_no_view() {
        let mut out = Vec::new();
        let s = target_views(
            &[prim(0, 0.5, 0.0, 0.0, 0.0)],
            &Point3::new(0.0, 0.0, 0.3),
            &ViewParams::default(),
            &mut out,
        );
        assert_eq!((s.views, s.out_of_range), (0, 1));
        assert!(out.is_empty());
    }
}
