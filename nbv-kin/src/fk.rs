//! Forward kinematics, geometric Jacobians, centre of mass and its Jacobian
//! (the kinematic quantities under the whole-body primitives of Section III-A).
//!
//! All quantities are expressed in the root link's frame (the root is the
//! identity). A geometric Jacobian has 6 rows, linear velocity of the link
//! origin first, then angular velocity, and one column per independent joint
//! (a mimic joint's column is added, times its multiplier, to its source's).

use crate::error::KinError;
use crate::model::{JointKind, RobotModel};
use nalgebra::{DMatrix, Isometry3, Point3, Translation3, UnitQuaternion, Vector3};

/// Scratch space of forward kinematics: link poses, joint axes and origins.
/// Reuse one per thread; it is sized on first use and never allocates again
/// for the same model.
#[derive(Debug, Clone, Default)]
pub struct KinWorkspace {
    pub(crate) poses: Vec<Isometry3<f64>>,
    /// Joint axis in the root frame, per joint (topological order).
    pub(crate) axes: Vec<Vector3<f64>>,
    /// Joint frame origin in the root frame, per joint.
    pub(crate) origins: Vec<Vector3<f64>>,
}

impl KinWorkspace {
    /// Pose of `link` in the root frame after [`RobotModel::forward_kinematics`].
    /// An index out of range returns the identity.
    pub fn link_pose(&self, link: usize) -> &Isometry3<f64> {
        static IDENTITY: std::sync::OnceLock<Isometry3<f64>> = std::sync::OnceLock::new();
        self.poses
            .get(link)
            .unwrap_or_else(|| IDENTITY.get_or_init(Isometry3::identity))
    }
    /// All link poses (link index order) in the root frame.
    pub fn link_poses(&self) -> &[Isometry3<f64>] {
        &self.poses
    }
}

impl RobotModel {
    /// Poses of every link relative to the root link (root = identity), into
    /// `ws`. Errors on a wrong length, NaN, or a joint outside its limits
    /// (mimic joints checked too).
    pub fn forward_kinematics(&self, q: &[f64], ws: &mut KinWorkspace) -> Result<(), KinError> {
        self.check_joints(q)?;
        self.fk_unchecked(q, ws);
        Ok(())
    }

    /// Forward kinematics without the limit check (the length must match;
    /// a shorter `q` reads missing joints as 0). Used by the IK, which keeps
    /// its iterate inside the limits itself.
    pub(crate) fn fk_unchecked(&self, q: &[f64], ws: &mut KinWorkspace) {
        let nl = self.links().len();
        let nj = self.joints().len();
        if ws.poses.len() != nl {
            ws.poses.resize(nl, Isometry3::identity());
        }
        if ws.axes.len() != nj {
            ws.axes.resize(nj, Vector3::zeros());
            ws.origins.resize(nj, Vector3::zeros());
        }
        ws.poses[self.root_link()] = Isometry3::identity();
        for (ji, j) in self.joints().iter().enumerate() {
            let frame = ws.poses[j.parent] * j.origin;
            let x = j
                .coordinate
                .map(|c| c.multiplier * q.get(c.index).copied().unwrap_or(0.0) + c.offset)
                .unwrap_or(0.0);
            ws.axes[ji] = frame.rotation * j.axis.into_inner();
            ws.origins[ji] = frame.translation.vector;
            ws.poses[j.child] = match j.kind {
                JointKind::Fixed => frame,
                JointKind::Revolute | JointKind::Continuous => {
                    frame * UnitQuaternion::from_axis_angle(&j.axis, x)
                }
                JointKind::Prismatic => frame * Translation3::from(j.axis.into_inner() * x),
            };
        }
    }

    /// Geometric Jacobian (6 x dof; linear rows first) of `link`'s origin,
    /// root frame, at the configuration of the last forward kinematics in
    /// `ws`. `out` is resized when its shape differs (only then it allocates).
    /// An unknown link gives a zero matrix.
    pub fn jacobian(&self, ws: &KinWorkspace, link: usize, out: &mut DMatrix<f64>) {
        if out.shape() != (6, self.dof()) {
            *out = DMatrix::zeros(6, self.dof());
        } else {
            out.fill(0.0);
        }
        if link >= ws.poses.len() {
            return;
        }
        let p = ws.poses[link].translation.vector;
        self.accumulate_point_jacobian(ws, link, &p, 1.0, out, true);
    }

    /// Adds `weight` times the Jacobian of the point `p` (root frame) rigidly
    /// attached to `link` into `out` (rows 0..3 linear, 3..6 angular when
    /// `angular`).
    pub(crate) fn accumulate_point_jacobian(
        &self,
        ws: &KinWorkspace,
        link: usize,
        p: &Vector3<f64>,
        weight: f64,
        out: &mut DMatrix<f64>,
        angular: bool,
    ) {
        let joints = self.joints();
        let links = self.links();
        let mut cur = links[link].parent_joint;
        while let Some(ji) = cur {
            let j = &joints[ji];
            if let Some(c) = j.coordinate {
                let a = ws.axes[ji] * (c.multiplier * weight);
                let col = c.index;
                match j.kind {
                    JointKind::Revolute | JointKind::Continuous => {
                        let v = a.cross(&(p - ws.origins[ji]));
                        out[(0, col)] += v.x;
                        out[(1, col)] += v.y;
                        out[(2, col)] += v.z;
                        if angular {
                            out[(3, col)] += a.x;
                            out[(4, col)] += a.y;
                            out[(5, col)] += a.z;
                        }
                    }
                    JointKind::Prismatic => {
                        out[(0, col)] += a.x;
                        out[(1, col)] += a.y;
                        out[(2, col)] += a.z;
                    }
                    JointKind::Fixed => {}
                }
            }
            cur = links[j.parent].parent_joint;
        }
    }

    /// Centre of mass in the root frame, metres, at the last forward kinematics.
    /// A massless model gives the root origin.
    pub fn center_of_mass(&self, ws: &KinWorkspace) -> Point3<f64> {
        let m = self.total_mass();
        if m <= 0.0 || ws.poses.len() != self.links().len() {
            return Point3::origin();
        }
        let mut s = Vector3::zeros();
        for (l, pose) in self.links().iter().zip(&ws.poses) {
            if l.mass > 0.0 {
                s += (pose * Point3::from(l.com)).coords * l.mass;
            }
        }
        Point3::from(s / m)
    }

    /// Jacobian of the centre of mass (3 x dof, root frame) at the last
    /// forward kinematics. `out` is resized when its shape differs.
    pub fn com_jacobian(&self, ws: &KinWorkspace, out: &mut DMatrix<f64>) {
        if out.shape() != (3, self.dof()) {
            *out = DMatrix::zeros(3, self.dof());
        } else {
            out.fill(0.0);
        }
        let m = self.total_mass();
        if m <= 0.0 || ws.poses.len() != self.links().len() {
            return;
        }
        for (li, (l, pose)) in self.links().iter().zip(&ws.poses).enumerate() {
            if l.mass > 0.0 {
                let c = (pose * Point3::from(l.com)).coords;
                self.accumulate_point_jacobian(ws, li, &c, l.mass / m, out, false);
            }
        }
    }
}
