//! The robot model: links, joints, mimic coupling, limits, inertials and
//! collision geometry, loaded from a URDF with urdf-rs (Section III-A: the
//! whole-body movement primitives are computed on this tree).
//!
//! Conventions. Links keep the URDF's declaration order (`link_names`).
//! Joints are stored in a topological order (parents before children) for
//! forward kinematics. The joint vector `q` holds only the *independent*
//! movable joints (revolute, continuous, prismatic without `<mimic>`), in the
//! URDF's declaration order (`joint_names`); a mimic joint's position is
//! `multiplier * q[source] + offset` (the NAO's two HipYawPitch joints share
//! one motor). Fixed joints carry no coordinate. Floating, planar and
//! spherical joints are rejected: the floating base of a humanoid is
//! [`crate::Configuration::base`], not a joint.

use crate::error::KinError;
use nalgebra::{Isometry3, Matrix3, Unit, Vector3};
use std::collections::HashMap;
use std::path::Path;

mod urdf;

/// Limits of an independent joint: position (rad or m) and speed (rad/s or m/s).
/// A continuous joint has infinite position limits.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct JointLimits {
    /// Lower position limit, rad (revolute) or m (prismatic).
    pub lower: f64,
    /// Upper position limit, rad or m.
    pub upper: f64,
    /// Maximum speed, rad/s or m/s (0 when the URDF gives none).
    pub velocity: f64,
}

impl JointLimits {
    /// Whether `x` lies in `[lower - tol, upper + tol]`.
    pub fn contains(&self, x: f64, tol: f64) -> bool {
        x >= self.lower - tol && x <= self.upper + tol
    }
    /// `x` clamped into the limits.
    pub fn clamp(&self, x: f64) -> f64 {
        x.max(self.lower).min(self.upper)
    }
}

/// Joint types the model supports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Rotation about `axis` within limits.
    Revolute,
    /// Rotation about `axis` without limits.
    Continuous,
    /// Translation along `axis` within limits.
    Prismatic,
    /// Rigid attachment, no coordinate.
    Fixed,
}

/// Collision geometry of a link, in the URDF's conventions (cylinders and
/// capsules along their local z axis). urdf-rs 0.10 parses `<capsule
/// radius length>` (the urdfdom extension: `length` is the distance between
/// the two hemisphere centres) so capsules are supported directly.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Geometry {
    /// Box with full edge lengths, metres.
    Box {
        /// Edge lengths along x, y, z, metres.
        size: [f64; 3],
    },
    /// Cylinder along z, centred on the origin.
    Cylinder {
        /// Radius, metres.
        radius: f64,
        /// Full length along z, metres.
        length: f64,
    },
    /// Sphere centred on the origin.
    Sphere {
        /// Radius, metres.
        radius: f64,
    },
    /// Capsule along z, centred on the origin.
    Capsule {
        /// Radius, metres.
        radius: f64,
        /// Distance between the hemisphere centres, metres.
        length: f64,
    },
}

impl Geometry {
    /// Radius of the smallest origin-centred sphere enclosing the geometry, metres.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Geometry::Box { size } => {
                0.5 * (size[0].powi(2) + size[1].powi(2) + size[2].powi(2)).sqrt()
            }
            Geometry::Cylinder { radius, length } => {
                (radius * radius + 0.25 * length * length).sqrt()
            }
            Geometry::Sphere { radius } => radius,
            Geometry::Capsule { radius, length } => radius + 0.5 * length,
        }
    }
}

/// One collision element of a link: geometry placed at `origin` in the link frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CollisionGeometry {
    /// Pose of the geometry in the link frame.
    pub origin: Isometry3<f64>,
    /// The primitive.
    pub geometry: Geometry,
}

/// A link of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Link {
    /// URDF name.
    pub name: String,
    /// The joint whose child this link is (index into [`RobotModel::joints`]); `None` for the root.
    pub parent_joint: Option<usize>,
    /// Mass, kg (0 without `<inertial>`).
    pub mass: f64,
    /// Centre of mass in the link frame, metres.
    pub com: Vector3<f64>,
    /// Inertia tensor about the centre of mass, expressed in the link frame, kg m^2.
    pub inertia: Matrix3<f64>,
    /// Collision elements.
    pub collisions: Vec<CollisionGeometry>,
}

/// How a movable joint's position follows the joint vector `q`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointCoordinate {
    /// Index into `q` (the independent joint; itself for a non-mimic joint).
    pub index: usize,
    /// Position = `multiplier * q[index] + offset` (1 for a non-mimic joint).
    pub multiplier: f64,
    /// Offset, rad or m (0 for a non-mimic joint).
    pub offset: f64,
}

/// A joint of the model.
#[derive(Debug, Clone, PartialEq)]
pub struct Joint {
    /// URDF name.
    pub name: String,
    /// Type.
    pub kind: JointKind,
    /// Parent link index.
    pub parent: usize,
    /// Child link index.
    pub child: usize,
    /// Pose of the joint frame in the parent link frame (`<origin>`).
    pub origin: Isometry3<f64>,
    /// Unit axis in the joint frame.
    pub axis: Unit<Vector3<f64>>,
    /// The joint's own URDF limits.
    pub limits: JointLimits,
    /// Coordinate in `q` (`None` for a fixed joint).
    pub coordinate: Option<JointCoordinate>,
}

/// A robot loaded from a URDF: the kinematic tree, masses and collision
/// primitives. Immutable after loading; share it by reference.
#[derive(Debug, Clone)]
pub struct RobotModel {
    name: String,
    links: Vec<Link>,
    /// Topological order (parent link's joint before child's).
    joints: Vec<Joint>,
    joint_names: Vec<String>,
    link_names: Vec<String>,
    /// Independent joint index -> index into `joints`.
    independent: Vec<usize>,
    /// Own limits of each independent joint.
    limits: Vec<JointLimits>,
    /// Limits of each independent joint intersected with those its mimic followers impose.
    effective: Vec<JointLimits>,
    root: usize,
    total_mass: f64,
    link_lookup: HashMap<String, usize>,
    joint_lookup: HashMap<String, usize>,
}

impl RobotModel {
    /// Parses a URDF document.
    pub fn from_urdf_str(xml: &str) -> Result<Self, KinError> {
        if xml.trim().is_empty() {
            return Err(KinError::Parse {
                message: "the text is empty".into(),
            });
        }
        let robot = urdf_rs::read_from_string(xml).map_err(|e| KinError::Parse {
            message: e.to_string(),
        })?;
        check_limits_present(xml)?;
        Self::from_urdf(&robot)
    }

    /// Reads and parses a URDF file.
    pub fn from_urdf_file(path: impl AsRef<Path>) -> Result<Self, KinError> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path).map_err(|e| KinError::Io {
            path: path.display().to_string(),
            message: e.to_string(),
        })?;
        Self::from_urdf_str(&xml).map_err(|e| match e {
            KinError::Parse { message } => KinError::Parse {
                message: format!("{}: {message}", path.display()),
            },
            e => e,
        })
    }

    /// The URDF's robot name.
    pub fn name(&self) -> &str {
        &self.name
    }
    /// Number of independent joints (the length of `q`; mimic and fixed joints excluded).
    pub fn dof(&self) -> usize {
        self.independent.len()
    }
    /// Names of the independent joints, in `q` order.
    pub fn joint_names(&self) -> &[String] {
        &self.joint_names
    }
    /// Index in `q` of an independent joint; `None` for unknown, fixed or mimic joints.
    pub fn joint_index(&self, name: &str) -> Option<usize> {
        self.joint_names.iter().position(|n| n == name)
    }
    /// The URDF limits of independent joint `j` (panics never: out of range gives
    /// an empty interval `[NaN, NaN]`).
    pub fn joint_limits(&self, j: usize) -> JointLimits {
        self.limits.get(j).copied().unwrap_or(JointLimits {
            lower: f64::NAN,
            upper: f64::NAN,
            velocity: 0.0,
        })
    }
    /// Limits of independent joint `j` intersected with the limits of the mimic
    /// joints that follow it (what the IK enforces).
    pub fn effective_limits(&self, j: usize) -> JointLimits {
        self.effective.get(j).copied().unwrap_or(JointLimits {
            lower: f64::NAN,
            upper: f64::NAN,
            velocity: 0.0,
        })
    }
    /// Link names, URDF declaration order (the link index order).
    pub fn link_names(&self) -> &[String] {
        &self.link_names
    }
    /// Index of a link by name.
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.link_lookup.get(name).copied()
    }
    /// Index of the root link (the one without a parent joint).
    pub fn root_link(&self) -> usize {
        self.root
    }
    /// Sum of the link masses, kg.
    pub fn total_mass(&self) -> f64 {
        self.total_mass
    }
    /// All links, in link index order.
    pub fn links(&self) -> &[Link] {
        &self.links
    }
    /// All joints (fixed and mimic included), in topological order.
    pub fn joints(&self) -> &[Joint] {
        &self.joints
    }
    /// A joint (any kind) by name.
    pub fn joint(&self, name: &str) -> Option<&Joint> {
        self.joint_lookup.get(name).map(|&i| &self.joints[i])
    }
    /// The index into [`Self::joints`] of independent joint `j`.
    pub fn independent_joint(&self, j: usize) -> Option<&Joint> {
        self.independent.get(j).map(|&i| &self.joints[i])
    }

    /// Checks the length, finiteness and limits of a joint vector (tolerance
    /// [`LIMIT_TOLERANCE`]; mimic joints are checked against their own limits).
    pub fn check_joints(&self, q: &[f64]) -> Result<(), KinError> {
        if q.len() != self.dof() {
            return Err(KinError::DofMismatch {
                got: q.len(),
                expected: self.dof(),
            });
        }
        for j in &self.joints {
            let Some(c) = j.coordinate else { continue };
            let x = c.multiplier * q[c.index] + c.offset;
            if x.is_nan() || !j.limits.contains(x, LIMIT_TOLERANCE) || x.is_infinite() {
                return Err(KinError::OutOfLimits {
                    joint: j.name.clone(),
                    position: x,
                    lower: j.limits.lower,
                    upper: j.limits.upper,
                });
            }
        }
        Ok(())
    }

    /// A joint vector from `(name, position)` pairs; joints not named are 0
    /// (clamped into their limits when 0 lies outside). Unknown names, fixed
    /// joints and mimic joints (set their source instead) are errors, and so
    /// is a position outside the limits.
    pub fn q_from_named<'a>(
        &self,
        named: impl IntoIterator<Item = (&'a str, f64)>,
    ) -> Result<Vec<f64>, KinError> {
        let mut q: Vec<f64> = self.limits.iter().map(|l| l.clamp(0.0)).collect();
        for (name, x) in named {
            match self.joint_index(name) {
                Some(i) => q[i] = x,
                None => {
                    if let Some(j) = self.joint(name) {
                        if let Some(c) = j.coordinate {
                            return Err(KinError::BadMimic {
                                joint: name.to_string(),
                                source_joint: self.joint_names[c.index].clone(),
                                reason:
                                    "a mimic joint has no coordinate of its own: set its source"
                                        .into(),
                            });
                        }
                    }
                    return Err(KinError::UnknownJoint {
                        joint: name.to_string(),
                    });
                }
            }
        }
        self.check_joints(&q)?;
        Ok(q)
    }
}

/// Tolerance of the limit checks, rad or m (1e-9).
pub const LIMIT_TOLERANCE: f64 = 1e-9;

/// Errors with [`KinError::MissingLimit`] on the first `<joint>` (a child
/// of `<robot>`) of type revolute or prismatic without a `<limit>` child.
/// urdf-rs gives such a joint the limits [0, 0] silently.
fn check_limits_present(xml: &str) -> Result<(), KinError> {
    use xml::reader::{EventReader, XmlEvent};
    let mut depth = 0usize;
    // (name, type, seen a <limit>) of the joint being read
    let mut joint: Option<(String, String, bool)> = None;
    for ev in EventReader::from_str(xml) {
        match ev.map_err(|e| KinError::Parse {
            message: e.to_string(),
        })? {
            XmlEvent::StartElement {
                name, attributes, ..
            } => {
                depth += 1;
                let attr = |k: &str| {
                    attributes
                        .iter()
                        .find(|a| a.name.local_name == k)
                        .map(|a| a.value.clone())
                };
                if depth == 2 && name.local_name == "joint" {
                    joint = Some((
                        attr("name").unwrap_or_default(),
                        attr("type").unwrap_or_default(),
                        false,
                    ));
                } else if depth == 3 && name.local_name == "limit" {
                    if let Some(j) = joint.as_mut() {
                        j.2 = true;
                    }
                }
            }
            XmlEvent::EndElement { .. } => {
                if depth == 2 {
                    if let Some((name, kind, seen)) = joint.take() {
                        if !seen && (kind == "revolute" || kind == "prismatic") {
                            return Err(KinError::MissingLimit { joint: name, kind });
                        }
                    }
                }
                depth = depth.saturating_sub(1);
            }
            _ => {}
        }
    }
    Ok(())
}
