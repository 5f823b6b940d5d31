//! The IK query and its answer: the floating-base configuration, the link
//! targets, the problem (fixed links, support polygon, view target, held
//! joints) and the solved posture.

use crate::fk::KinWorkspace;
use crate::model::RobotModel;
use nalgebra::{Isometry3, Point2, Point3, UnitQuaternion};
use serde::{Deserialize, Serialize};

/// Floating-base configuration: the root link's pose in the world plus the
/// independent joints (`RobotModel::joint_names` order).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Configuration {
    /// Pose of the root link in the world (maps root coordinates into world).
    pub base: Isometry3<f64>,
    /// Independent joint positions, rad or m.
    pub q: Vec<f64>,
}

impl Configuration {
    /// The root at the world origin and every joint at 0 clamped into its limits.
    pub fn zero(model: &RobotModel) -> Self {
        Self {
            base: Isometry3::identity(),
            q: (0..model.dof())
                .map(|j| model.joint_limits(j).clamp(0.0))
                .collect(),
        }
    }

    /// World pose of `link` after `model.forward_kinematics(&self.q, ws)`.
    pub fn link_world_pose(&self, ws: &KinWorkspace, link: usize) -> Isometry3<f64> {
        self.base * ws.link_pose(link)
    }
}

/// A pose target for one link (world frame).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LinkTarget {
    /// Link index.
    pub link: usize,
    /// Desired world orientation of the link frame, or `None`.
    pub orientation: Option<UnitQuaternion<f64>>,
    /// Desired world position of the link origin, metres, or `None`.
    pub position: Option<Point3<f64>>,
}

/// One IK query.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct IkProblem {
    /// Links (the soles) held at world poses (highest priority).
    pub fixed_links: Vec<(usize, Isometry3<f64>)>,
    /// Convex support polygon, world xy, either orientation, at least 3
    /// vertices; the CoM must project inside it shrunk by
    /// `IkConfig::com_margin`. Empty: no balance constraint.
    pub support_polygon: Vec<Point2<f64>>,
    /// The view target (lower priority than feet and balance).
    pub target: Option<LinkTarget>,
    /// Independent joints kept at their seed value (the arms).
    pub held_joints: Vec<usize>,
}

/// A solved posture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IkSolution {
    /// The configuration (base and joints).
    pub config: Configuration,
    /// Target residual at the end: `sqrt(|e_pos|^2 + |e_rot|^2)` (m, rad); 0 without target.
    pub residual: f64,
    /// Iterations used.
    pub iterations: usize,
}
