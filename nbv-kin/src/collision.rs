//! Collision model of the robot body: the URDF's collision primitives posed by
//! forward kinematics, tested against the collision grid M'3D
//! (CheckMovPrimitiveCollisions, Section III-E) and against each other
//! (self-collision of chosen link pairs).
//!
//! This is the only module that touches parry3d-f64 (see dependencies.md: a
//! later move to a glam-based parry changes this file only).
//!
//! The grid test is fast and conservative: for each shape, the occupied cells
//! inside its world AABB grown by `horizon` are visited; a cheap lower bound
//! of the shape-to-cell distance (the larger of the bounding-sphere distance
//! and the AABB-to-cell distance, both from parry and both containing the
//! shape) discards the cells that cannot touch it or improve the clearance;
//! only the remaining (borderline) cells get an exact parry distance and
//! intersection test against the cell's cuboid. Since every lower bound is a
//! true lower bound, a cell that parry finds in contact is never discarded:
//! `hit` is never false where the exact test finds contact.

use crate::error::KinError;
use crate::fk::KinWorkspace;
use crate::ik::Configuration;
use crate::model::{Geometry, RobotModel};
use nalgebra::{Isometry3, Point3, UnitQuaternion, Vector3};
use nbv_core::VoxelGrid;
use parry3d_f64::bounding_volume::Aabb;
use parry3d_f64::query;
use parry3d_f64::shape::{Cuboid, SharedShape};

/// A collision shape posed in the world.
#[derive(Clone)]
pub struct PosedShape {
    /// The link it belongs to.
    pub link: usize,
    /// World pose of the shape in parry's conventions (a parry cylinder's axis
    /// is its local y, a capsule here is built along its local z; the URDF
    /// axis fix is already folded in, see [`shape_of`]).
    pub pose: Isometry3<f64>,
    /// The shape.
    pub shape: SharedShape,
}

impl std::fmt::Debug for PosedShape {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PosedShape")
            .field("link", &self.link)
            .field("pose", &self.pose)
            .field("shape", &self.shape.shape_type())
            .finish()
    }
}

/// Result of [`CollisionModel::check_grid`].
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GridContact {
    /// Whether any shape touches an occupied cell (distance <= `margin`).
    pub hit: bool,
    /// Smallest distance between a shape and an occupied cell, metres
    /// (0 on contact); `f64::INFINITY` when no occupied cell lies within
    /// `horizon` of any shape.
    pub min_clearance: f64,
    /// The link of the shape in contact (or closest), if any.
    pub link: Option<usize>,
}

#[derive(Clone)]
struct Element {
    link: usize,
    local: Isometry3<f64>,
    shape: SharedShape,
}

/// Collision primitives of every link.
#[derive(Clone)]
pub struct CollisionModel {
    elements: Vec<Element>,
    /// Cells farther than this from every shape are not visited; bounds
    /// `min_clearance`, metres (default 0.05 = one cell of M'3D at e_d).
    pub horizon: f64,
    /// A shape closer than this to an occupied cell is a hit, metres (default 0).
    pub margin: f64,
    /// Link pairs tested by [`Self::self_collision`] (default none).
    pub self_pairs: Vec<(usize, usize)>,
}

impl std::fmt::Debug for CollisionModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("CollisionModel")
            .field("shapes", &self.elements.len())
            .field("horizon", &self.horizon)
            .field("margin", &self.margin)
            .field("self_pairs", &self.self_pairs)
            .finish()
    }
}

/// The parry shape of a URDF geometry and the local rotation that maps parry's
/// axis convention onto the URDF's: parry cylinders are along y, URDF
/// cylinders along z, so cylinders get a +90 degree rotation about x;
/// capsules are built along z directly.
pub fn shape_of(g: &Geometry) -> (SharedShape, Isometry3<f64>) {
    match *g {
        Geometry::Box { size } => (
            SharedShape::cuboid(0.5 * size[0], 0.5 * size[1], 0.5 * size[2]),
            Isometry3::identity(),
        ),
        Geometry::Sphere { radius } => (SharedShape::ball(radius), Isometry3::identity()),
        Geometry::Cylinder { radius, length } => (
            SharedShape::cylinder(0.5 * length, radius),
            Isometry3::from_parts(
                nalgebra::Translation3::identity(),
                UnitQuaternion::from_axis_angle(&Vector3::x_axis(), std::f64::consts::FRAC_PI_2),
            ),
        ),
        Geometry::Capsule { radius, length } => (
            SharedShape::capsule_z(0.5 * length, radius),
            Isometry3::identity(),
        ),
    }
}

/// Distance from a point to an axis-aligned box (0 inside).
fn point_box_distance(p: &Point3<f64>, lo: &Point3<f64>, hi: &Point3<f64>) -> f64 {
    let mut s = 0.0;
    for a in 0..3 {
        let d = (lo[a] - p[a]).max(p[a] - hi[a]).max(0.0);
        s += d * d;
    }
    s.sqrt()
}

/// Distance between two axis-aligned boxes (0 when they overlap).
fn box_box_distance(a: &Aabb, lo: &Point3<f64>, hi: &Point3<f64>) -> f64 {
    let mut s = 0.0;
    for k in 0..3 {
        let d = (lo[k] - a.maxs[k]).max(a.mins[k] - hi[k]).max(0.0);
        s += d * d;
    }
    s.sqrt()
}

/// Rounding allowance of the lower bounds, metres.
const BOUND_EPS: f64 = 1e-9;

impl CollisionModel {
    /// Collision primitives of every link of `model` (box, cylinder, sphere,
    /// capsule). Mesh geometry is already rejected when the model loads
    /// ([`KinError::MeshGeometry`]).
    pub fn from_model(model: &RobotModel) -> Result<Self, KinError> {
        let mut elements = Vec::new();
        for (li, l) in model.links().iter().enumerate() {
            for c in &l.collisions {
                let (shape, fix) = shape_of(&c.geometry);
                elements.push(Element {
                    link: li,
                    local: c.origin * fix,
                    shape,
                });
            }
        }
        Ok(Self {
            elements,
            horizon: 0.05,
            margin: 0.0,
            self_pairs: Vec::new(),
        })
    }

    /// Number of collision shapes.
    pub fn len(&self) -> usize {
        self.elements.len()
    }

    /// Whether the model has no collision shape.
    pub fn is_empty(&self) -> bool {
        self.elements.is_empty()
    }

    /// World poses of every collision shape for a configuration (base pose
    /// applied), into `out` (cleared first). Runs forward kinematics in `ws`.
    pub fn posed_shapes(
        &self,
        model: &RobotModel,
        config: &Configuration,
        ws: &mut KinWorkspace,
        out: &mut Vec<PosedShape>,
    ) -> Result<(), KinError> {
        if !config.base.translation.vector.iter().all(|x| x.is_finite())
            || !config.base.rotation.coords.iter().all(|x| x.is_finite())
        {
            return Err(KinError::InvalidValue {
                name: "configuration".into(),
                what: "base pose",
                value: f64::NAN,
                expected: "finite",
            });
        }
        model.forward_kinematics(&config.q, ws)?;
        out.clear();
        for e in &self.elements {
            out.push(PosedShape {
                link: e.link,
                pose: config.base * ws.link_pose(e.link) * e.local,
                shape: e.shape.clone(),
            });
        }
        Ok(())
    }

    /// Conservative test against an occupancy grid: never `hit == false`
    /// where an exact parry test of the same shapes against the occupied
    /// cells' cuboids finds contact. `min_clearance` is exact for cells within
    /// `horizon` (see [`GridContact`]).
    pub fn check_grid(&self, shapes: &[PosedShape], grid: &VoxelGrid) -> GridContact {
        let mut out = GridContact {
            hit: false,
            min_clearance: f64::INFINITY,
            link: None,
        };
        let cell = grid.cell;
        if cell.is_nan()
            || cell <= 0.0
            || grid.data.len() != grid.dims[0] * grid.dims[1] * grid.dims[2]
        {
            return out;
        }
        let half = Cuboid::new(Vector3::repeat(0.5 * cell));
        let horizon = self.horizon.max(self.margin).max(0.0);
        for s in shapes {
            let aabb = s.shape.compute_aabb(&s.pose);
            let bs = s.shape.compute_bounding_sphere(&s.pose);
            let (center, radius) = (bs.center, bs.radius);
            let mut range = [(0usize, 0usize); 3];
            let mut empty = false;
            for (a, r) in range.iter_mut().enumerate() {
                let lo = ((aabb.mins[a] - horizon - grid.origin[a]) / cell).floor();
                let hi = ((aabb.maxs[a] + horizon - grid.origin[a]) / cell).floor();
                if !lo.is_finite() || !hi.is_finite() || hi < 0.0 || lo >= grid.dims[a] as f64 {
                    empty = true;
                    break;
                }
                let lo = lo.max(0.0) as usize;
                let hi = (hi as usize).min(grid.dims[a] - 1);
                *r = (lo, hi);
            }
            if empty {
                continue;
            }
            for k in range[2].0..=range[2].1 {
                for j in range[1].0..=range[1].1 {
                    let row = (k * grid.dims[1] + j) * grid.dims[0];
                    for i in range[0].0..=range[0].1 {
                        if !grid.data[row + i] {
                            continue;
                        }
                        let lo = Point3::new(
                            grid.origin.x + i as f64 * cell,
                            grid.origin.y + j as f64 * cell,
                            grid.origin.z + k as f64 * cell,
                        );
                        let hi = lo + Vector3::repeat(cell);
                        let lb = (point_box_distance(&center, &lo, &hi) - radius)
                            .max(box_box_distance(&aabb, &lo, &hi))
                            - BOUND_EPS;
                        if lb > horizon {
                            continue;
                        }
                        if lb > self.margin && lb >= out.min_clearance {
                            continue;
                        }
                        let cpose = Isometry3::translation(
                            lo.x + 0.5 * cell,
                            lo.y + 0.5 * cell,
                            lo.z + 0.5 * cell,
                        );
                        let d = query::distance(&s.pose, &*s.shape, &cpose, &half).unwrap_or(0.0);
                        let contact = d <= self.margin
                            || (d < 1e-6
                                && query::intersection_test(&s.pose, &*s.shape, &cpose, &half)
                                    .unwrap_or(true));
                        if contact && !out.hit {
                            out.hit = true;
                            out.link = Some(s.link);
                        }
                        let d = if contact { 0.0 } else { d };
                        if d < out.min_clearance {
                            out.min_clearance = d;
                            if !out.hit {
                                out.link = Some(s.link);
                            }
                        }
                    }
                }
            }
        }
        out
    }

    /// First pair of `self_pairs` (link indices, as stored) whose shapes
    /// intersect, or `None`.
    pub fn self_collision(&self, shapes: &[PosedShape]) -> Option<(usize, usize)> {
        Self::pairs_in_contact(shapes, &self.self_pairs)
    }

    /// First of `pairs` whose shapes intersect (exact parry test).
    pub fn pairs_in_contact(
        shapes: &[PosedShape],
        pairs: &[(usize, usize)],
    ) -> Option<(usize, usize)> {
        for &(a, b) in pairs {
            for sa in shapes.iter().filter(|s| s.link == a) {
                for sb in shapes.iter().filter(|s| s.link == b) {
                    if query::intersection_test(&sa.pose, &*sa.shape, &sb.pose, &*sb.shape)
                        .unwrap_or(true)
                    {
                        return Some((a, b));
                    }
                }
            }
        }
        None
    }

    /// Link pairs worth testing for self-collision: both links have shapes,
    /// neither is the other's parent (through any chain of fixed joints), and
    /// they do not touch at the reference configuration `reference` (like
    /// MoveIt's "never/default in collision" pairs). Sorted, `a < b`.
    pub fn pairs_free_at(
        &self,
        model: &RobotModel,
        reference: &Configuration,
        ws: &mut KinWorkspace,
    ) -> Result<Vec<(usize, usize)>, KinError> {
        let mut shapes = Vec::new();
        self.posed_shapes(model, reference, ws, &mut shapes)?;
        let mut with_shapes: Vec<usize> = self.elements.iter().map(|e| e.link).collect();
        with_shapes.sort_unstable();
        with_shapes.dedup();
        let parent_of = |l: usize| {
            model.links()[l]
                .parent_joint
                .map(|j| model.joints()[j].parent)
        };
        let mut pairs = Vec::new();
        for (ia, &a) in with_shapes.iter().enumerate() {
            for &b in &with_shapes[ia + 1..] {
                if parent_of(a) == Some(b) || parent_of(b) == Some(a) {
                    continue;
                }
                if Self::pairs_in_contact(&shapes, &[(a, b)]).is_none() {
                    pairs.push((a, b));
                }
            }
        }
        Ok(pairs)
    }
}
