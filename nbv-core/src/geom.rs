//! Small geometric value types: boxes, rays, spheres, feet poses, the POI.

use crate::error::CoreError;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

/// Axis-aligned box in world coordinates, metres. `min <= max` componentwise.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Aabb {
    /// Lower corner, metres.
    pub min: Point3<f64>,
    /// Upper corner, metres.
    pub max: Point3<f64>,
}

impl Aabb {
    /// A box from two corners; errors when a coordinate is not finite or `min > max`.
    pub fn new(min: Point3<f64>, max: Point3<f64>) -> Result<Self, CoreError> {
        for i in 0..3 {
            if !min[i].is_finite() {
                return Err(CoreError::NotFinite {
                    what: "aabb min",
                    value: min[i],
                });
            }
            if !max[i].is_finite() {
                return Err(CoreError::NotFinite {
                    what: "aabb max",
                    value: max[i],
                });
            }
            if min[i] > max[i] {
                return Err(CoreError::OutOfRange {
                    what: "aabb extent",
                    value: max[i] - min[i],
                    expected: "min <= max on every axis",
                });
            }
        }
        Ok(Self { min, max })
    }

    /// Whether `p` lies inside or on the box.
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        (0..3).all(|i| p[i] >= self.min[i] && p[i] <= self.max[i])
    }

    /// Edge lengths, metres.
    pub fn extent(&self) -> Vector3<f64> {
        self.max - self.min
    }

    /// Entry and exit ray parameters `(t0, t1)` of `ray` through the box, or
    /// `None` when it misses. `t0` may be negative when the origin is inside.
    pub fn ray_interval(&self, ray: &Ray) -> Option<(f64, f64)> {
        let mut t0 = f64::NEG_INFINITY;
        let mut t1 = f64::INFINITY;
        for i in 0..3 {
            let o = ray.origin[i];
            let d = ray.dir[i];
            if d.abs() < 1e-300 {
                if o < self.min[i] || o > self.max[i] {
                    return None;
                }
            } else {
                let inv = 1.0 / d;
                let mut a = (self.min[i] - o) * inv;
                let mut b = (self.max[i] - o) * inv;
                if a > b {
                    std::mem::swap(&mut a, &mut b);
                }
                t0 = t0.max(a);
                t1 = t1.min(b);
                if t0 > t1 {
                    return None;
                }
            }
        }
        Some((t0, t1))
    }
}

/// A ray with a unit direction, world coordinates.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ray {
    /// Origin, metres.
    pub origin: Point3<f64>,
    /// Unit direction.
    pub dir: Vector3<f64>,
}

impl Ray {
    /// A ray from an origin and any non-zero finite direction (normalised here).
    pub fn new(origin: Point3<f64>, dir: Vector3<f64>) -> Result<Self, CoreError> {
        for i in 0..3 {
            if !origin[i].is_finite() {
                return Err(CoreError::NotFinite {
                    what: "ray origin",
                    value: origin[i],
                });
            }
            if !dir[i].is_finite() {
                return Err(CoreError::NotFinite {
                    what: "ray direction",
                    value: dir[i],
                });
            }
        }
        let n = dir.norm();
        if n < 1e-12 {
            return Err(CoreError::OutOfRange {
                what: "ray direction norm",
                value: n,
                expected: "> 0",
            });
        }
        Ok(Self {
            origin,
            dir: dir / n,
        })
    }

    /// The point at parameter `t` (metres along the ray).
    pub fn at(&self, t: f64) -> Point3<f64> {
        self.origin + self.dir * t
    }
}

/// A sphere, metres.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sphere {
    /// Centre, world coordinates, metres.
    pub center: Point3<f64>,
    /// Radius, metres.
    pub radius: f64,
}

impl Sphere {
    /// Whether `p` is strictly inside the sphere (`|p - c| < r`, eq. 10).
    #[inline]
    pub fn contains(&self, p: &Point3<f64>) -> bool {
        (p - self.center).norm_squared() < self.radius * self.radius
    }
}

/// The primary point of interest and the radius of the region to reconstruct
/// (`r_poi`; the paper uses 0.5 m in Scenario 1 and 0.4 m in Scenario 2).
pub type Poi = Sphere;

/// Pose of the feet frame F on the ground: the midpoint between the soles,
/// `(x, y)` in metres and heading `theta` in radians about world z.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct FeetPose {
    /// x, metres.
    pub x: f64,
    /// y, metres.
    pub y: f64,
    /// Heading about world z, radians.
    pub theta: f64,
}

impl FeetPose {
    /// A feet pose.
    pub const fn new(x: f64, y: f64, theta: f64) -> Self {
        Self { x, y, theta }
    }

    /// Whether all three components are finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }

    /// Errors when a component is not finite.
    pub fn validate(&self) -> Result<(), CoreError> {
        for (what, v) in [
            ("feet pose x", self.x),
            ("feet pose y", self.y),
            ("feet pose theta", self.theta),
        ] {
            if !v.is_finite() {
                return Err(CoreError::NotFinite { what, value: v });
            }
        }
        Ok(())
    }

    /// The feet frame F in the world, `W_T_F` (z = 0).
    pub fn to_isometry(&self) -> Isometry3<f64> {
        Isometry3::from_parts(
            Translation3::new(self.x, self.y, 0.0),
            UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.theta),
        )
    }

    /// Heading difference `other.theta - self.theta` wrapped to `(-pi, pi]`.
    pub fn heading_to(&self, other: &FeetPose) -> f64 {
        wrap_angle(other.theta - self.theta)
    }

    /// Planar distance to another pose, metres.
    pub fn distance(&self, other: &FeetPose) -> f64 {
        (self.x - other.x).hypot(self.y - other.y)
    }

    /// `other`, given in this pose's frame, in the world: the planar
    /// composition `self * other` (heading wrapped to `(-pi, pi]`).
    pub fn compose(&self, other: &FeetPose) -> FeetPose {
        let (s, c) = self.theta.sin_cos();
        FeetPose::new(
            self.x + c * other.x - s * other.y,
            self.y + s * other.x + c * other.y,
            wrap_angle(self.theta + other.theta),
        )
    }

    /// `other` expressed in this pose's frame: `self^-1 * other`, the
    /// inverse of [`FeetPose::compose`] (`a.compose(&a.relative(&b)) == b`
    /// up to rounding and heading wrap).
    pub fn relative(&self, other: &FeetPose) -> FeetPose {
        let (s, c) = self.theta.sin_cos();
        let (dx, dy) = (other.x - self.x, other.y - self.y);
        FeetPose::new(
            c * dx + s * dy,
            -s * dx + c * dy,
            wrap_angle(other.theta - self.theta),
        )
    }

    /// The planar part of a 3D pose: its translation's x and y and the
    /// heading of its x axis projected on the ground (a sole or feet frame
    /// from forward kinematics; the inverse of [`FeetPose::to_isometry`]
    /// for a pose without roll and pitch).
    pub fn from_isometry(iso: &Isometry3<f64>) -> FeetPose {
        let x = iso.rotation * Vector3::x();
        FeetPose::new(iso.translation.x, iso.translation.y, x.y.atan2(x.x))
    }

    /// The pose halfway between `self` and `other`: the mean position and
    /// the heading halfway along the shorter turn (the feet frame of two
    /// sole poses).
    pub fn midpoint(&self, other: &FeetPose) -> FeetPose {
        let d = wrap_angle(other.theta - self.theta);
        FeetPose::new(
            0.5 * (self.x + other.x),
            0.5 * (self.y + other.y),
            wrap_angle(self.theta + 0.5 * d),
        )
    }
}

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap_angle(a: f64) -> f64 {
    let two_pi = std::f64::consts::TAU;
    let mut r = a % two_pi;
    if r <= -std::f64::consts::PI {
        r += two_pi;
    } else if r > std::f64::consts::PI {
        r -= two_pi;
    }
    r
}

/// Whether every component of an isometry is finite.
pub fn isometry_is_finite(iso: &Isometry3<f64>) -> bool {
    iso.translation.vector.iter().all(|v| v.is_finite())
        && iso.rotation.coords.iter().all(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn close(a: &FeetPose, b: &FeetPose) -> bool {
        (a.x - b.x).abs() < 1e-9
            && (a.y - b.y).abs() < 1e-9
            && wrap_angle(a.theta - b.theta).abs() < 1e-9
    }

    proptest! {
        /// The planar operations agree with nalgebra's 3D isometries of the
        /// same poses (composition, inverse), and relative inverts compose.
        #[test]
        fn planar_operations_agree_with_isometries(
            ax in -5.0..5.0f64, ay in -5.0..5.0f64, at in -7.0..7.0f64,
            bx in -5.0..5.0f64, by in -5.0..5.0f64, bt in -7.0..7.0f64,
        ) {
            let (a, b) = (FeetPose::new(ax, ay, at), FeetPose::new(bx, by, bt));
            let (ia, ib) = (a.to_isometry(), b.to_isometry());
            prop_assert!(close(&a.compose(&b), &FeetPose::from_isometry(&(ia * ib))));
            prop_assert!(close(&a.relative(&b), &FeetPose::from_isometry(&(ia.inverse() * ib))));
            prop_assert!(close(&a.compose(&a.relative(&b)), &b));
            prop_assert!(close(&FeetPose::from_isometry(&ia), &a));
            let m = a.midpoint(&b);
            prop_assert!((m.distance(&a) - m.distance(&b)).abs() < 1e-9);
            prop_assert!((wrap_angle(m.theta - a.theta).abs() - wrap_angle(b.theta - m.theta).abs()).abs() < 1e-9);
        }
    }

    #[test]
    fn midpoint_turns_the_short_way() {
        let a = FeetPose::new(0.0, 0.0, 3.0);
        let b = FeetPose::new(2.0, 0.0, -3.0);
        let m = a.midpoint(&b);
        assert!((m.x - 1.0).abs() < 1e-12 && m.y.abs() < 1e-12);
        // 3 and -3 rad are 0.283 rad apart across pi, not 6 rad through 0
        assert!((m.theta.abs() - std::f64::consts::PI).abs() < 1e-9, "{m:?}");
    }

    #[test]
    fn ray_box_interval_matches_hand_computation() {
        let b = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 2.0, 3.0)).unwrap();
        let r = Ray::new(Point3::new(-1.0, 1.0, 1.0), Vector3::new(1.0, 0.0, 0.0)).unwrap();
        let (t0, t1) = b.ray_interval(&r).unwrap();
        assert!((t0 - 1.0).abs() < 1e-12 && (t1 - 2.0).abs() < 1e-12);
        let miss = Ray::new(Point3::new(-1.0, 5.0, 1.0), Vector3::new(1.0, 0.0, 0.0)).unwrap();
        assert!(b.ray_interval(&miss).is_none());
    }

    #[test]
    fn bad_inputs_are_errors() {
        assert!(Ray::new(Point3::origin(), Vector3::zeros()).is_err());
        assert!(Ray::new(Point3::new(f64::NAN, 0.0, 0.0), Vector3::x()).is_err());
        assert!(Aabb::new(Point3::new(1.0, 0.0, 0.0), Point3::origin()).is_err());
        assert!(FeetPose::new(0.0, f64::NAN, 0.0).validate().is_err());
    }

    #[test]
    fn wrap_angle_stays_in_range() {
        for k in -20..20 {
            let a = k as f64 * 0.7;
            let w = wrap_angle(a);
            assert!(w > -std::f64::consts::PI - 1e-12 && w <= std::f64::consts::PI + 1e-12);
            assert!(
                ((a - w) / std::f64::consts::TAU).round() * std::f64::consts::TAU - (a - w) < 1e-9
            );
        }
    }
    #[test]
    fn ray_from_inside_has_negative_entry_and_unit_direction() {
        let b = Aabb::new(Point3::new(0.0, 0.0, 0.0), Point3::new(2.0, 2.0, 2.0)).unwrap();
        let r = Ray::new(Point3::new(1.0, 1.0, 1.0), Vector3::new(0.0, 0.0, 4.0)).unwrap();
        assert!((r.dir.norm() - 1.0).abs() < 1e-15);
        let (t0, t1) = b.ray_interval(&r).unwrap();
        assert!((t0 + 1.0).abs() < 1e-12 && (t1 - 1.0).abs() < 1e-12);
        assert_eq!(r.at(0.5), Point3::new(1.0, 1.0, 1.5));
        // Parallel to a slab and outside it: a miss, not a NaN interval.
        let p = Ray::new(Point3::new(3.0, 1.0, 1.0), Vector3::new(0.0, 1.0, 0.0)).unwrap();
        assert!(b.ray_interval(&p).is_none());
        // A diagonal through the corner region.
        let d = Ray::new(Point3::new(-1.0, -1.0, 1.0), Vector3::new(1.0, 1.0, 0.0)).unwrap();
        let (t0, t1) = b.ray_interval(&d).unwrap();
        let s2 = std::f64::consts::SQRT_2;
        assert!((t0 - s2).abs() < 1e-12 && (t1 - 3.0 * s2).abs() < 1e-12);
    }

    #[test]
    fn aabb_contains_its_boundary_and_reports_extent() {
        let b = Aabb::new(Point3::new(-1.0, 0.0, 0.0), Point3::new(1.0, 2.0, 3.0)).unwrap();
        assert!(b.contains(&Point3::new(-1.0, 2.0, 3.0)));
        assert!(!b.contains(&Point3::new(-1.0 - 1e-9, 1.0, 1.0)));
        assert!(!b.contains(&Point3::new(f64::NAN, 1.0, 1.0)));
        assert_eq!(b.extent(), Vector3::new(2.0, 2.0, 3.0));
        assert!(Aabb::new(Point3::new(0.0, f64::INFINITY, 0.0), Point3::origin()).is_err());
        // A flat box is allowed (min == max on one axis).
        assert!(Aabb::new(Point3::origin(), Point3::new(1.0, 0.0, 1.0)).is_ok());
    }

    #[test]
    fn sphere_contains_is_strict() {
        let s = Sphere {
            center: Point3::new(1.0, 0.0, 0.0),
            radius: 0.5,
        };
        assert!(s.contains(&Point3::new(1.4, 0.0, 0.0)));
        assert!(
            !s.contains(&Point3::new(1.5, 0.0, 0.0)),
            "eq. 10 uses |c - POI| < r"
        );
        assert!(!s.contains(&Point3::new(f64::NAN, 0.0, 0.0)));
    }

    #[test]
    fn feet_pose_maps_the_feet_frame_into_the_world() {
        let f = FeetPose::new(1.0, 2.0, std::f64::consts::FRAC_PI_2);
        let iso = f.to_isometry();
        // Feet x axis (forward) points along world y.
        let p = iso * Point3::new(1.0, 0.0, 0.0);
        assert!((p - Point3::new(1.0, 3.0, 0.0)).norm() < 1e-12);
        assert_eq!(iso.translation.vector.z, 0.0);
        let g = FeetPose::new(4.0, 6.0, -3.0);
        assert!((f.distance(&g) - 5.0).abs() < 1e-12);
        // -3 - pi/2 wraps to 2*pi - 3 - pi/2.
        let want = std::f64::consts::TAU - 3.0 - std::f64::consts::FRAC_PI_2;
        assert!((f.heading_to(&g) - want).abs() < 1e-12);
        assert!(f.validate().is_ok() && f.is_finite());
        assert!(!FeetPose::new(0.0, 0.0, f64::INFINITY).is_finite());
    }

    #[test]
    fn wrap_angle_maps_pi_and_minus_pi_to_pi() {
        use std::f64::consts::PI;
        assert_eq!(wrap_angle(PI), PI);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert_eq!(wrap_angle(0.25), 0.25);
    }

    #[test]
    fn isometry_finiteness_checks_rotation_and_translation() {
        let mut iso = Isometry3::translation(1.0, 2.0, 3.0);
        assert!(isometry_is_finite(&iso));
        iso.translation.vector.y = f64::NAN;
        assert!(!isometry_is_finite(&iso));
        let rot = UnitQuaternion::new_unchecked(nalgebra::Quaternion::new(f64::NAN, 0.0, 0.0, 0.0));
        assert!(!isometry_is_finite(&Isometry3::from_parts(
            Translation3::identity(),
            rot
        )));
    }
}
