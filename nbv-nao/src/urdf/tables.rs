//! The tables the URDF is written from, retyped from the NAO documentation:
//! each limb joint's origin, axis, limits, velocity, drive, link mass, centre
//! of mass and collision shapes (left side; the right mirrors it), and the
//! torso's and head's masses and shapes.

use super::drives::{Drive, ARM_A, ARM_B, LEG_A, LEG_B, WRIST};
use super::HIP_OFFSET_Y;

/// Axis of a joint.
#[derive(Clone, Copy)]
pub(super) enum Ax {
    X,
    Y,
    Z,
    /// Left HipYawPitch (0, 0.7071, -0.7071); mirrored it is (0, 0.7071, 0.7071).
    HipYawPitch,
}

/// A collision shape in the joint's frame (left side; mirrored for the right).
#[derive(Clone, Copy)]
pub(super) enum Shape {
    Sphere {
        r: f64,
        at: [f64; 3],
    },
    /// Cylinder along a (not necessarily unit) direction.
    Cylinder {
        r: f64,
        len: f64,
        axis: [f64; 3],
        at: [f64; 3],
    },
}

/// One revolute joint of a limb and the link it moves.
pub(super) struct JointSpec {
    /// Joint name without the side prefix (e.g. "HipRoll").
    pub(super) name: &'static str,
    /// Child link name without the side prefix.
    pub(super) link: &'static str,
    /// Origin in the parent joint frame, left side, metres.
    pub(super) origin: [f64; 3],
    pub(super) axis: Ax,
    /// Left-side limits (lower, upper), rad.
    pub(super) limits: (f64, f64),
    /// Right-side limits when they are not the mirror (-upper, -lower) or equal.
    pub(super) right: Limits,
    /// Velocity limit, rad/s.
    pub(super) vmax: f64,
    /// Motor and reduction ratio (gives the effort limit).
    pub(super) drive: Drive,
    /// Mass, kg, and CoM in the joint frame (left side), metres.
    pub(super) mass: f64,
    pub(super) com: [f64; 3],
    pub(super) shapes: &'static [Shape],
}

#[derive(Clone, Copy)]
pub(super) enum Limits {
    /// The right joint has the same limits as the left.
    Same,
    /// The right joint's limits are (-upper, -lower) of the left.
    Mirror,
    /// Explicit right limits.
    Explicit(f64, f64),
}

pub(super) const MM: f64 = 1e-3;

pub(super) const HEAD_YAW_LIMIT: f64 = 2.08567;
/// HeadPitch limits at zero yaw from the joint table, rad.
pub(super) const HEAD_PITCH_LIMITS: (f64, f64) = (-0.671952, 0.514872);

pub(super) const ARM: [JointSpec; 5] = [
    JointSpec {
        name: "ShoulderPitch",
        link: "Shoulder",
        origin: [0.0, 98.0 * MM, 100.0 * MM],
        axis: Ax::Y,
        limits: (-2.08567, 2.08567),
        right: Limits::Same,
        vmax: 8.26797,
        drive: ARM_A,
        mass: 0.09304,
        com: [-1.65 * MM, -26.63 * MM, 0.14 * MM],
        shapes: &[],
    },
    JointSpec {
        name: "ShoulderRoll",
        link: "Bicep",
        origin: [0.0, 0.0, 0.0],
        axis: Ax::Z,
        limits: (-0.314159, 1.32645),
        right: Limits::Mirror,
        vmax: 7.19407,
        drive: ARM_B,
        mass: 0.15777,
        com: [24.55 * MM, 5.63 * MM, 3.30 * MM],
        shapes: &[],
    },
    JointSpec {
        name: "ElbowYaw",
        link: "Elbow",
        origin: [105.0 * MM, 15.0 * MM, 0.0],
        axis: Ax::X,
        limits: (-2.08567, 2.08567),
        right: Limits::Same,
        vmax: 8.26797,
        drive: ARM_A,
        mass: 0.06483,
        com: [-27.44 * MM, 0.0, -0.14 * MM],
        shapes: &[],
    },
    JointSpec {
        name: "ElbowRoll",
        link: "ForeArm",
        origin: [0.0, 0.0, 0.0],
        axis: Ax::Z,
        limits: (-1.54462, -0.0349066),
        right: Limits::Mirror,
        vmax: 7.19407,
        drive: ARM_B,
        mass: 0.07761,
        com: [25.56 * MM, 2.81 * MM, 0.76 * MM],
        shapes: &[
            Shape::Cylinder {
                r: 0.036,
                len: 0.1743,
                axis: [1.0, 0.0, 0.0],
                at: [0.0648, 0.0, 0.0],
            },
            Shape::Sphere {
                r: 0.04,
                at: [0.116, 0.0, 0.0],
            },
        ],
    },
    JointSpec {
        name: "WristYaw",
        link: "Wrist",
        origin: [55.95 * MM, 0.0, 0.0],
        axis: Ax::X,
        limits: (-1.82387, 1.82387),
        right: Limits::Same,
        vmax: 24.6229,
        drive: WRIST,
        mass: 0.18533,
        com: [34.34 * MM, -0.88 * MM, 3.08 * MM],
        shapes: &[],
    },
];

pub(super) const LEG: [JointSpec; 6] = [
    JointSpec {
        name: "HipYawPitch",
        link: "Pelvis",
        origin: [0.0, HIP_OFFSET_Y, -85.0 * MM],
        axis: Ax::HipYawPitch,
        limits: (-1.14529, 0.740718),
        right: Limits::Same,
        vmax: 4.16174,
        drive: LEG_A,
        mass: 0.06981,
        com: [-7.81 * MM, -11.14 * MM, 26.61 * MM],
        shapes: &[Shape::Sphere {
            r: 0.035,
            at: [-0.0225, -0.0025, 0.008],
        }],
    },
    JointSpec {
        name: "HipRoll",
        link: "Hip",
        origin: [0.0, 0.0, 0.0],
        axis: Ax::X,
        limits: (-0.379435, 0.79046),
        right: Limits::Mirror,
        vmax: 4.16174,
        drive: LEG_A,
        mass: 0.14053,
        com: [-15.49 * MM, 0.29 * MM, -5.15 * MM],
        shapes: &[],
    },
    JointSpec {
        name: "HipPitch",
        link: "Thigh",
        origin: [0.0, 0.0, 0.0],
        axis: Ax::Y,
        limits: (-1.53589, 0.48398),
        right: Limits::Same,
        vmax: 6.40239,
        drive: LEG_B,
        mass: 0.38968,
        com: [1.38 * MM, 2.21 * MM, -53.73 * MM],
        shapes: &[
            Shape::Sphere {
                r: 0.05,
                at: [0.0, 0.006, -0.0435],
            },
            Shape::Cylinder {
                r: 0.045,
                len: 0.1327,
                axis: [0.338, -0.094, -0.936],
                at: [0.0022, 0.002, -0.04],
            },
        ],
    },
    JointSpec {
        name: "KneePitch",
        link: "Tibia",
        origin: [0.0, 0.0, -100.0 * MM],
        axis: Ax::Y,
        limits: (-0.0923279, 2.11255),
        right: Limits::Same,
        vmax: 6.40239,
        drive: LEG_B,
        mass: 0.30142,
        com: [4.53 * MM, 2.25 * MM, -49.36 * MM],
        shapes: &[Shape::Cylinder {
            r: 0.047,
            len: 0.1404,
            axis: [-0.172, 0.172, -0.97],
            at: [-0.004, 0.004, -0.0575],
        }],
    },
    JointSpec {
        name: "AnklePitch",
        link: "AnklePitch",
        origin: [0.0, 0.0, -102.9 * MM],
        axis: Ax::Y,
        limits: (-1.18944, 0.922581),
        right: Limits::Explicit(-1.1863, 0.932006),
        vmax: 6.40239,
        drive: LEG_B,
        mass: 0.13416,
        com: [0.45 * MM, 0.29 * MM, 6.85 * MM],
        shapes: &[Shape::Sphere {
            r: 0.05,
            at: [0.01, -0.005, 0.01],
        }],
    },
    JointSpec {
        name: "AnkleRoll",
        link: "Foot",
        origin: [0.0, 0.0, 0.0],
        axis: Ax::X,
        limits: (-0.397761, 0.768992),
        right: Limits::Mirror,
        vmax: 4.16174,
        drive: LEG_A,
        mass: 0.17184,
        com: [25.42 * MM, 3.30 * MM, -32.39 * MM],
        shapes: &[Shape::Cylinder {
            r: 0.02,
            len: 0.075,
            axis: [0.0, 1.0, 0.0],
            at: [0.0825, 0.0025, -0.03],
        }],
    },
];

/// Torso: mass, kg, CoM, metres, and four spheres (radius, centre).
pub(super) const TORSO_MASS: f64 = 1.04956;
pub(super) const TORSO_COM: [f64; 3] = [-4.13 * MM, 0.0, 43.42 * MM];
pub(super) const TORSO_SPHERES: [(f64, [f64; 3]); 4] = [
    (0.0642, [0.0019, 0.0, 0.056]),
    (0.06, [-0.01, 0.0, 0.0]),
    (0.0453, [0.0006, 0.0, -0.015]),
    (0.04, [-0.03, 0.0, -0.06]),
];
pub(super) const NECK_OFFSET_Z: f64 = 126.5 * MM;
pub(super) const NECK_MASS: f64 = 0.07842;
pub(super) const NECK_COM: [f64; 3] = [-0.01 * MM, 0.0, -27.42 * MM];
pub(super) const HEAD_MASS: f64 = 0.65973;
pub(super) const HEAD_COM: [f64; 3] = [1.09 * MM, 1.46 * MM, 57.19 * MM];
/// Head cylinder: radius, length, centre (axis y).
pub(super) const HEAD_CYLINDER: (f64, f64, [f64; 3]) = (0.053, 0.141, [0.0, 0.0, 0.053]);
