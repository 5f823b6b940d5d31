//! What is known free near the NAO (the regions that the executors hand
//! the planner through `MotionExecutor::body_regions` and
//! `MotionExecutor::blind_regions`, freed in M2D, MU, M2D^e and M'3D;
//! Section III-C and III-E of the paper, which leaves the robot's own
//! footprint unsaid).
//!
//! Two things are known free, both taken from the robot model's collision
//! shapes rather than a hand-picked radius:
//!
//! - **The body now** ([`body_regions`]): each collision shape of the
//!   current posture, bounded by a box in the feet frame. The body occupies
//!   that space, so no obstacle can: its voxels count as empty whatever the
//!   map holds (`RobotRegions::free`).
//! - **What the body has swept** ([`BodyHull`], [`swept_regions`]): the box
//!   in the feet frame around every shape of the walking postures (the
//!   standing posture and both extremes of the arm swing,
//!   [`WalkClearance::postures`]), placed at every feet pose the robot
//!   passed through without a contact (the walked midpoints, interpolated
//!   as the whole-body walking check interpolates them), and at the pose
//!   it stands at now, extended upward above the maps' `z_max` (no
//!   primitive raises a link above the standing body, so what is above a
//!   footprint the robot walked cannot obstruct it there). The hull is
//!   larger than the body (the air between the legs and beside the knees),
//!   so only *unknown* voxels there count as empty; an observed obstacle
//!   still counts
//!   (`RobotRegions::blind`), also where the executor's belief
//!   of where it walked is off.
//!
//! Nothing else is: space next to the body that the camera has not seen
//! stays unknown, so a primitive whose arm would move there fails
//! CheckMovPrimitiveCollisions, and M2D and MU keep it unknown. The one
//! exception is the start (see [`start_region`]): the robot has never
//! walked into the place it starts at and a head camera cannot see the
//! floor next to its own feet (the head pitches at most 29.5 deg down and
//! the body hides the rest; leaning the torso brings the floor inside the
//! sensor's `min_range`), so without an assumption the robot's cell is an
//! island of known free space in unknown space and nothing is connected to
//! it. The start clearance is that assumption, made once, at the start
//! pose only, with the blind rule (observed obstacles still count).

use crate::error::NaoError;
use crate::model::NaoModel;
use crate::walk::WalkClearance;
use nalgebra::{Point2, Point3, Vector2};
use nbv_core::{FeetPose, FreeRegion};
use nbv_kin::{Configuration, KinWorkspace, PosedShape};

/// The bounding box of a posture's collision shapes in the feet frame
/// (x forward, y left, z up from the soles), metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyHull {
    /// Lower corner in the feet frame, metres.
    pub min: Point3<f64>,
    /// Upper corner in the feet frame, metres.
    pub max: Point3<f64>,
}

impl BodyHull {
    /// The box around every collision shape of `postures` (each a
    /// configuration with its base in the feet frame, as
    /// [`NaoModel::standing`]). Errors when a posture is outside the
    /// model's joint limits or `postures` is empty.
    pub fn of(model: &NaoModel, postures: &[Configuration]) -> Result<Self, NaoError> {
        let mut ws = KinWorkspace::default();
        let mut shapes = Vec::new();
        let mut hull: Option<BodyHull> = None;
        for c in postures {
            model.posed_shapes(c, &mut ws, &mut shapes)?;
            for s in &shapes {
                let b = shape_box(s);
                hull = Some(match hull {
                    None => b,
                    Some(h) => BodyHull {
                        min: h.min.inf(&b.min),
                        max: h.max.sup(&b.max),
                    },
                });
            }
        }
        hull.ok_or(NaoError::InvalidParameter {
            field: "body hull postures",
            value: 0.0,
            expected: "at least one posture with collision shapes",
        })
    }

    /// The hull of the walking postures ([`WalkClearance::postures`] of
    /// `walk`, or the standing posture alone when `walk` is `None`).
    pub fn walking(model: &NaoModel, walk: Option<&WalkClearance>) -> Result<Self, NaoError> {
        match walk {
            Some(w) => Self::of(model, &w.postures(model)),
            None => Self::of(model, &[model.standing()]),
        }
    }

    /// One box per collision shape of `posture` (its base in the feet
    /// frame), each the shape's bounding box in the feet frame. Errors when
    /// the posture is outside the joint limits.
    pub fn shapes(model: &NaoModel, posture: &Configuration) -> Result<Vec<Self>, NaoError> {
        let mut ws = KinWorkspace::default();
        let mut shapes = Vec::new();
        model.posed_shapes(posture, &mut ws, &mut shapes)?;
        Ok(shapes.iter().map(shape_box).collect())
    }

    /// The hull placed at `feet` (world), as a region.
    pub fn at(&self, feet: &FeetPose) -> FreeRegion {
        feet_box(feet, &self.min, &self.max)
    }
}

/// The box in the feet frame around one posed shape.
fn shape_box(s: &PosedShape) -> BodyHull {
    let b = s.shape.compute_aabb(&s.pose);
    BodyHull {
        min: b.mins,
        max: b.maxs,
    }
}

/// The feet-frame box `[min, max]` placed at `feet` (world).
fn feet_box(feet: &FeetPose, min: &Point3<f64>, max: &Point3<f64>) -> FreeRegion {
    let (s, c) = feet.theta.sin_cos();
    let (mx, my) = (0.5 * (min.x + max.x), 0.5 * (min.y + max.y));
    FreeRegion::OrientedBox {
        center: Point2::new(feet.x + c * mx - s * my, feet.y + s * mx + c * my),
        yaw: feet.theta,
        half: Vector2::new(0.5 * (max.x - min.x), 0.5 * (max.y - min.y)),
        z_min: min.z,
        z_max: max.z,
    }
}

/// The body now: one region per collision shape of `posture` (its base in
/// the feet frame, as [`NaoModel::standing`]) with the feet at `feet`
/// (world), each the shape's bounding box in the feet frame. Errors when
/// the posture is outside the joint limits.
pub fn body_regions(
    model: &NaoModel,
    posture: &Configuration,
    feet: &FeetPose,
) -> Result<Vec<FreeRegion>, NaoError> {
    Ok(BodyHull::shapes(model, posture)?
        .iter()
        .map(|b| b.at(feet))
        .collect())
}

/// Top of the swept regions, metres: above every map's `z_max`.
pub const SWEPT_TOP: f64 = 3.0;

/// The swept volume: `hull` at each of `poses` (world), extended upward to
/// [`SWEPT_TOP`]: no primitive raises a link above the standing body (the
/// camera is its highest point), so unknown space above a footprint the
/// robot walked cannot obstruct walking it again or any primitive there.
pub fn swept_regions(hull: &BodyHull, poses: &[FeetPose]) -> Vec<FreeRegion> {
    let up = BodyHull {
        min: hull.min,
        max: Point3::new(hull.max.x, hull.max.y, hull.max.z.max(SWEPT_TOP)),
    };
    poses.iter().map(|p| up.at(p)).collect()
}

/// The start clearance: a vertical cylinder of `radius` metres around the
/// start feet pose, from the floor to `top` metres; none when `radius` is
/// 0. Applied with the blind rule (unknown counts as empty, observed
/// obstacles still count).
pub fn start_region(start: &FeetPose, radius: f64, top: f64) -> Option<FreeRegion> {
    (radius > 0.0).then(|| FreeRegion::Cylinder {
        center: Point2::new(start.x, start.y),
        radius,
        z_min: -1.0,
        z_max: top,
    })
}

/// Appends to `out` the feet poses a walk passed through, from `from`
/// through each midpoint of `mids` (the midpoint after each step),
/// interpolated no farther apart than `walk`'s limits (the poses the
/// whole-body walking check tests).
pub(crate) fn walked_poses(
    from: FeetPose,
    mids: &[FeetPose],
    walk: &WalkClearance,
    out: &mut Vec<FeetPose>,
) {
    let mut prev = from;
    let mut seg = Vec::new();
    for m in mids {
        crate::walk::interpolate(&prev, m, walk.max_translation, walk.max_rotation, &mut seg);
        out.extend_from_slice(&seg);
        prev = *m;
    }
}
