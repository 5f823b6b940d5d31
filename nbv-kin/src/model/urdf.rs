//! Building a [`RobotModel`] from a parsed URDF (urdf-rs), one function
//! per step: the links (mass, inertia, collision shapes), the joints (kind,
//! axis, limits), the root, the topological order, the independent
//! coordinates with mimic chains resolved, the effective limits. Every
//! malformed value is a [`KinError`] naming the link or joint.

use super::{
    CollisionGeometry, Geometry, Joint, JointCoordinate, JointKind, JointLimits, Link, RobotModel,
};
use crate::error::KinError;
use nalgebra::{Isometry3, Matrix3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// The joints as declared, with what later steps need to look up.
struct RawJoints {
    /// Joints in declaration order.
    joints: Vec<Joint>,
    /// Per link: the joint (declaration index) whose child it is.
    child_of: Vec<Option<usize>>,
    /// Joint name -> declaration index.
    lookup: HashMap<String, usize>,
}

/// The independent coordinates and how every joint maps to them.
struct Coordinates {
    /// Declaration indices of the independent joints, in declaration order.
    independent: Vec<usize>,
    /// Their names.
    names: Vec<String>,
    /// Their own limits.
    limits: Vec<JointLimits>,
    /// Per joint (declaration index): its coordinate, `None` for fixed ones.
    of_joint: Vec<Option<JointCoordinate>>,
}

impl RobotModel {
    /// Builds the model from an already parsed urdf-rs robot.
    pub fn from_urdf(robot: &urdf_rs::Robot) -> Result<Self, KinError> {
        let (mut links, link_lookup) = parse_links(robot)?;
        let raw = parse_joints(robot, &link_lookup, links.len())?;
        let root = find_root(&links, &raw)?;
        let order = topological_order(&links, &raw.joints, root)?;
        let coords = coordinates(robot, &raw)?;
        let effective = effective_limits(&raw.joints, &coords)?;

        // Reorder joints topologically.
        let mut new_index = vec![0usize; raw.joints.len()];
        for (ni, &ji) in order.iter().enumerate() {
            new_index[ji] = ni;
        }
        let mut joints = Vec::with_capacity(raw.joints.len());
        for &ji in &order {
            let mut j = raw.joints[ji].clone();
            j.coordinate = coords.of_joint[ji];
            joints.push(j);
        }
        for (ni, j) in joints.iter().enumerate() {
            links[j.child].parent_joint = Some(ni);
        }
        let independent = coords.independent.iter().map(|&ji| new_index[ji]).collect();
        let joint_lookup = joints
            .iter()
            .enumerate()
            .map(|(i, j)| (j.name.clone(), i))
            .collect();
        let total_mass = links.iter().map(|l| l.mass).sum();
        let link_names = links.iter().map(|l| l.name.clone()).collect();
        Ok(Self {
            name: robot.name.clone(),
            links,
            joints,
            joint_names: coords.names,
            link_names,
            independent,
            limits: coords.limits,
            effective,
            root,
            total_mass,
            link_lookup,
            joint_lookup,
        })
    }
}

/// The links (mass, centre of mass, inertia in the link frame, collision
/// shapes) and the name -> index lookup; errors on a repeated name, a bad
/// mass or inertia, or no link at all.
fn parse_links(robot: &urdf_rs::Robot) -> Result<(Vec<Link>, HashMap<String, usize>), KinError> {
    let mut links = Vec::with_capacity(robot.links.len());
    let mut link_lookup = HashMap::new();
    for l in &robot.links {
        if link_lookup.insert(l.name.clone(), links.len()).is_some() {
            return Err(KinError::Cycle {
                joint: String::from("(none)"),
                link: l.name.clone(),
            });
        }
        links.push(parse_link(l)?);
    }
    if links.is_empty() {
        return Err(KinError::Root {
            count: 0,
            links: Vec::new(),
        });
    }
    Ok((links, link_lookup))
}

/// One link (its parent joint is set once the joints are ordered).
fn parse_link(l: &urdf_rs::Link) -> Result<Link, KinError> {
    let inertial = &l.inertial;
    let mass = inertial.mass.value;
    if !mass.is_finite() || mass < 0.0 {
        return Err(KinError::InvalidValue {
            name: l.name.clone(),
            what: "mass",
            value: mass,
            expected: "finite and >= 0",
        });
    }
    let frame = pose_of(&l.name, &inertial.origin)?;
    let i = &inertial.inertia;
    let local = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    if local.iter().any(|x| !x.is_finite()) {
        return Err(KinError::InvalidValue {
            name: l.name.clone(),
            what: "inertia",
            value: f64::NAN,
            expected: "finite entries",
        });
    }
    let r = frame.rotation.to_rotation_matrix();
    let inertia = r.matrix() * local * r.matrix().transpose();
    let mut collisions = Vec::with_capacity(l.collision.len());
    for c in &l.collision {
        collisions.push(CollisionGeometry {
            origin: pose_of(&l.name, &c.origin)?,
            geometry: geometry_of(&l.name, &c.geometry)?,
        });
    }
    Ok(Link {
        name: l.name.clone(),
        parent_joint: None,
        mass,
        com: frame.translation.vector,
        inertia,
        collisions,
    })
}

/// The joints in declaration order; errors on an unsupported kind, a
/// missing link, a link with two parents (or its own parent), a repeated
/// joint name, a bad axis, limits or origin.
fn parse_joints(
    robot: &urdf_rs::Robot,
    link_lookup: &HashMap<String, usize>,
    n_links: usize,
) -> Result<RawJoints, KinError> {
    let mut raw = RawJoints {
        joints: Vec::with_capacity(robot.joints.len()),
        child_of: vec![None; n_links],
        lookup: HashMap::new(),
    };
    for (ji, j) in robot.joints.iter().enumerate() {
        let kind = match j.joint_type {
            urdf_rs::JointType::Revolute => JointKind::Revolute,
            urdf_rs::JointType::Continuous => JointKind::Continuous,
            urdf_rs::JointType::Prismatic => JointKind::Prismatic,
            urdf_rs::JointType::Fixed => JointKind::Fixed,
            ref other => {
                return Err(KinError::UnsupportedJoint {
                    joint: j.name.clone(),
                    kind: format!("{other:?}").to_lowercase(),
                })
            }
        };
        let find = |name: &str| {
            link_lookup
                .get(name)
                .copied()
                .ok_or_else(|| KinError::MissingLink {
                    joint: j.name.clone(),
                    link: name.to_string(),
                })
        };
        let parent = find(&j.parent.link)?;
        let child = find(&j.child.link)?;
        if parent == child || raw.child_of[child].is_some() {
            return Err(KinError::Cycle {
                joint: j.name.clone(),
                link: j.child.link.clone(),
            });
        }
        raw.child_of[child] = Some(ji);
        if raw.lookup.insert(j.name.clone(), ji).is_some() {
            return Err(KinError::InvalidValue {
                name: j.name.clone(),
                what: "joint name (declared twice)",
                value: f64::NAN,
                expected: "unique joint names",
            });
        }
        raw.joints.push(Joint {
            name: j.name.clone(),
            kind,
            parent,
            child,
            origin: pose_of(&j.name, &j.origin)?,
            axis: axis_of(j, kind)?,
            limits: limits_of(j, kind)?,
            coordinate: None,
        });
    }
    Ok(raw)
}

/// The unit axis of a joint (any for a fixed joint with a zero axis).
fn axis_of(j: &urdf_rs::Joint, kind: JointKind) -> Result<Unit<Vector3<f64>>, KinError> {
    finite3(&j.name, "axis", &j.axis.xyz.0)?;
    let axis_v = Vector3::new(j.axis.xyz[0], j.axis.xyz[1], j.axis.xyz[2]);
    if kind == JointKind::Fixed {
        return Ok(Unit::try_new(axis_v, 1e-12).unwrap_or_else(Vector3::x_axis));
    }
    Unit::try_new(axis_v, 1e-12).ok_or_else(|| KinError::InvalidValue {
        name: j.name.clone(),
        what: "axis norm",
        value: axis_v.norm(),
        expected: "> 0",
    })
}

/// The limits of a joint: none for a continuous one, zero for a fixed one,
/// the declared ones otherwise (lower <= upper, a velocity >= 0).
fn limits_of(j: &urdf_rs::Joint, kind: JointKind) -> Result<JointLimits, KinError> {
    Ok(match kind {
        JointKind::Continuous => JointLimits {
            lower: f64::NEG_INFINITY,
            upper: f64::INFINITY,
            velocity: j.limit.velocity.max(0.0),
        },
        JointKind::Fixed => JointLimits {
            lower: 0.0,
            upper: 0.0,
            velocity: 0.0,
        },
        _ => {
            let (lo, hi) = (j.limit.lower, j.limit.upper);
            if lo.is_nan() || hi.is_nan() || lo > hi {
                return Err(KinError::InvalidValue {
                    name: j.name.clone(),
                    what: "limit upper - lower",
                    value: hi - lo,
                    expected: ">= 0 (lower <= upper)",
                });
            }
            JointLimits {
                lower: lo,
                upper: hi,
                velocity: if j.limit.velocity.is_finite() {
                    j.limit.velocity.max(0.0)
                } else {
                    0.0
                },
            }
        }
    })
}

/// The one link without a parent joint; errors on none (a loop) or several.
fn find_root(links: &[Link], raw: &RawJoints) -> Result<usize, KinError> {
    let roots: Vec<usize> = (0..links.len())
        .filter(|&l| raw.child_of[l].is_none())
        .collect();
    match roots.as_slice() {
        [root] => Ok(*root),
        [] => {
            // Every link has a parent: there is a loop.
            let j = &raw.joints[0];
            Err(KinError::Cycle {
                joint: j.name.clone(),
                link: links[j.child].name.clone(),
            })
        }
        _ => Err(KinError::Root {
            count: roots.len(),
            links: roots
                .iter()
                .take(8)
                .map(|&l| links[l].name.clone())
                .collect(),
        }),
    }
}

/// Joint declaration indices in topological order: depth-first from the
/// root, children in declaration order; errors on a joint not reached (a
/// loop).
fn topological_order(links: &[Link], raw: &[Joint], root: usize) -> Result<Vec<usize>, KinError> {
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); links.len()];
    for (ji, j) in raw.iter().enumerate() {
        children[j.parent].push(ji);
    }
    let mut order = Vec::with_capacity(raw.len());
    let mut stack: Vec<usize> = children[root].iter().rev().copied().collect();
    while let Some(ji) = stack.pop() {
        order.push(ji);
        stack.extend(children[raw[ji].child].iter().rev().copied());
    }
    if order.len() != raw.len() {
        let mut reached = vec![false; raw.len()];
        for &ji in &order {
            reached[ji] = true;
        }
        let ji = (0..raw.len()).find(|&ji| !reached[ji]).unwrap_or(0);
        return Err(KinError::Cycle {
            joint: raw[ji].name.clone(),
            link: links[raw[ji].child].name.clone(),
        });
    }
    Ok(order)
}

/// The independent coordinates in declaration order (every joint that is
/// neither fixed nor a mimic), then every mimic joint's coordinate through
/// its chain.
fn coordinates(robot: &urdf_rs::Robot, raw: &RawJoints) -> Result<Coordinates, KinError> {
    let mut c = Coordinates {
        independent: Vec::new(),
        names: Vec::new(),
        limits: Vec::new(),
        of_joint: vec![None; raw.joints.len()],
    };
    for (ji, (j, uj)) in raw.joints.iter().zip(&robot.joints).enumerate() {
        if j.kind != JointKind::Fixed && uj.mimic.is_none() {
            c.of_joint[ji] = Some(JointCoordinate {
                index: c.independent.len(),
                multiplier: 1.0,
                offset: 0.0,
            });
            c.independent.push(ji);
            c.names.push(j.name.clone());
            c.limits.push(j.limits);
        }
    }
    for (ji, uj) in robot.joints.iter().enumerate() {
        if uj.mimic.is_none() || raw.joints[ji].kind == JointKind::Fixed {
            continue;
        }
        let coord = resolve_mimic(robot, raw, &c.of_joint, ji)?;
        c.of_joint[ji] = Some(coord);
    }
    Ok(c)
}

/// The coordinate of mimic joint `ji`: its chain followed to an
/// independent joint, multipliers and offsets composed; errors on a fixed
/// or unknown source, non-finite factors, or a loop.
fn resolve_mimic(
    robot: &urdf_rs::Robot,
    raw: &RawJoints,
    of_joint: &[Option<JointCoordinate>],
    ji: usize,
) -> Result<JointCoordinate, KinError> {
    let uj = &robot.joints[ji];
    let first = uj.mimic.as_ref().map_or("", |m| m.joint.as_str());
    let (mut mult, mut off) = (1.0, 0.0);
    let mut cur = ji;
    let mut hops = 0;
    loop {
        let Some(mm) = &robot.joints[cur].mimic else {
            let c = of_joint[cur].ok_or_else(|| KinError::BadMimic {
                joint: uj.name.clone(),
                source_joint: robot.joints[cur].name.clone(),
                reason: "the source is a fixed joint".into(),
            })?;
            return Ok(JointCoordinate {
                index: c.index,
                multiplier: mult,
                offset: off,
            });
        };
        let a = mm.multiplier.unwrap_or(1.0);
        let b = mm.offset.unwrap_or(0.0);
        if !a.is_finite() || !b.is_finite() {
            return Err(KinError::BadMimic {
                joint: uj.name.clone(),
                source_joint: mm.joint.clone(),
                reason: "multiplier and offset must be finite".into(),
            });
        }
        // pos(cur) = a * pos(src) + b; pos(ji) = mult * pos(cur) + off
        off += mult * b;
        mult *= a;
        let src = *raw
            .lookup
            .get(&mm.joint)
            .ok_or_else(|| KinError::UnknownJoint {
                joint: mm.joint.clone(),
            })?;
        if raw.joints[src].kind == JointKind::Fixed {
            return Err(KinError::BadMimic {
                joint: uj.name.clone(),
                source_joint: first.to_string(),
                reason: "the source is a fixed joint".into(),
            });
        }
        cur = src;
        hops += 1;
        if hops > raw.joints.len() {
            return Err(KinError::BadMimic {
                joint: uj.name.clone(),
                source_joint: first.to_string(),
                reason: "the mimic chain loops".into(),
            });
        }
    }
}

/// The limits of each independent coordinate with its mimics' limits
/// mapped back onto it (intersected); errors when nothing is left.
fn effective_limits(raw: &[Joint], c: &Coordinates) -> Result<Vec<JointLimits>, KinError> {
    let mut effective = c.limits.clone();
    for (ji, j) in raw.iter().enumerate() {
        let Some(jc) = c.of_joint[ji] else { continue };
        if jc.multiplier == 1.0 && jc.offset == 0.0 && c.independent[jc.index] == ji {
            continue;
        }
        if j.kind == JointKind::Continuous || jc.multiplier == 0.0 {
            continue;
        }
        let a = (j.limits.lower - jc.offset) / jc.multiplier;
        let b = (j.limits.upper - jc.offset) / jc.multiplier;
        let e = &mut effective[jc.index];
        e.lower = e.lower.max(a.min(b));
        e.upper = e.upper.min(a.max(b));
        if e.lower > e.upper {
            return Err(KinError::BadMimic {
                joint: j.name.clone(),
                source_joint: raw[c.independent[jc.index]].name.clone(),
                reason: "the mimic's limits leave no admissible source position".into(),
            });
        }
    }
    Ok(effective)
}

fn finite3(name: &str, what: &'static str, v: &[f64; 3]) -> Result<(), KinError> {
    for &x in v {
        if !x.is_finite() {
            return Err(KinError::InvalidValue {
                name: name.to_string(),
                what,
                value: x,
                expected: "a finite number",
            });
        }
    }
    Ok(())
}

fn pose_of(name: &str, p: &urdf_rs::Pose) -> Result<Isometry3<f64>, KinError> {
    finite3(name, "origin xyz", &p.xyz.0)?;
    finite3(name, "origin rpy", &p.rpy.0)?;
    Ok(Isometry3::from_parts(
        Translation3::new(p.xyz[0], p.xyz[1], p.xyz[2]),
        UnitQuaternion::from_euler_angles(p.rpy[0], p.rpy[1], p.rpy[2]),
    ))
}

fn positive(name: &str, what: &'static str, v: f64) -> Result<f64, KinError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(KinError::InvalidValue {
            name: name.to_string(),
            what,
            value: v,
            expected: "finite and > 0",
        })
    }
}

fn geometry_of(link: &str, g: &urdf_rs::Geometry) -> Result<Geometry, KinError> {
    Ok(match g {
        urdf_rs::Geometry::Box { size } => Geometry::Box {
            size: [
                positive(link, "box size", size[0])?,
                positive(link, "box size", size[1])?,
                positive(link, "box size", size[2])?,
            ],
        },
        urdf_rs::Geometry::Cylinder { radius, length } => Geometry::Cylinder {
            radius: positive(link, "cylinder radius", *radius)?,
            length: positive(link, "cylinder length", *length)?,
        },
        urdf_rs::Geometry::Sphere { radius } => Geometry::Sphere {
            radius: positive(link, "sphere radius", *radius)?,
        },
        urdf_rs::Geometry::Capsule { radius, length } => {
            let length = if length.is_finite() && *length >= 0.0 {
                *length
            } else {
                return Err(KinError::InvalidValue {
                    name: link.to_string(),
                    what: "capsule length",
                    value: *length,
                    expected: "finite and >= 0",
                });
            };
            Geometry::Capsule {
                radius: positive(link, "capsule radius", *radius)?,
                length,
            }
        }
        urdf_rs::Geometry::Mesh { filename, .. } => {
            return Err(KinError::MeshGeometry {
                link: link.to_string(),
                filename: filename.clone(),
            })
        }
    })
}
