//! The project's NAO H25 URDF, generated from a Rust template.
//!
//! Every number below was retyped from the public NAO documentation
//! (Aldebaran's link, joint, mass and motor tables: link offsets, joint axes
//! and limits, masses and centres of mass of the V6, the collision primitives
//! of the robot's own self-collision model, the sole outline); no
//! third-party model file was copied. The depth camera (the ASUS
//! Xtion Pro of the paper, Section IV-A) sits on top of the head with a mount
//! that is a parameter ([`CameraMount`]).
//!
//! Conventions (REP-103): x forward, y left, z up; at the zero posture every
//! joint frame is aligned with the `torso` frame, which is the root link.
//! The right side mirrors y (positions, centres of mass, collision axes) and
//! the roll limits, exactly as nao.md states.
//!
//! Frames beyond the joint frames:
//! - `l_sole` / `r_sole`: on the sole plane, [`FOOT_HEIGHT`] below the ankle
//!   (AnkleRoll) axis, aligned with the foot.
//! - `depth_camera_link`: the sensor body (x forward), posed by the mount.
//! - `depth_camera_optical_frame`: the optical frame (z forward, x right, y down).
//!
//! Joint limits are complete per the URDF specification (`lower`, `upper`,
//! `effort`, `velocity` on every revolute joint), so that urdfdom (ROS,
//! MoveIt, Pinocchio) loads the file as written. The efforts follow from the
//! NAO H25's actuators as Aldebaran's motor tables give them ([`Drive`]):
//! each joint is driven by a Maxon RE-max 17 (stall torque 15.1 mNm, no-load
//! speed 11 900 rpm) or RE-max 24 (59.5 mNm, 8 000 rpm) through one of the
//! reduction ratios 150.27, 173.22, 50.61 (RE-max 17) or 201.3, 130.85
//! (RE-max 24); `effort` is the stall torque at the joint, motor stall torque
//! times ratio without the gearbox's efficiency, an upper bound (N m,
//! written to 0.1 mN m). The
//! velocity limits are the reference values of the joint table; they are
//! the no-load speed over the same ratio to within 0.5 % (a unit test checks
//! this, which ties each joint to its drive).
//!
//! What the model does not carry: true inertia tensors: each link gets the
//! isotropic inertia of a solid sphere of its mass and radius
//! [`INERTIA_RADIUS`]; only masses and centres of mass are used (static
//! balance of the movement primitives). Nor does it refer to any file: no
//! meshes, no `package://` paths; every collision shape is a URDF primitive
//! (sphere, cylinder, box).
//!
//! The files: `drives` (the motors and reduction ratios), `tables` (the
//! joint, mass and collision tables of the limbs, torso and head) and
//! `xml` (the URDF elements and the limbs written from the tables); this
//! file holds the frame names, the sole outline, the camera mount and
//! [`nao_urdf`], which writes the whole robot.

mod drives;
mod tables;
mod xml;

pub use drives::{Drive, Motor, RE_MAX_17, RE_MAX_24};

use drives::{ARM_A, ARM_B};
use serde::{Deserialize, Serialize};
use tables::{
    ARM, HEAD_COM, HEAD_CYLINDER, HEAD_MASS, HEAD_PITCH_LIMITS, HEAD_YAW_LIMIT, LEG, NECK_COM,
    NECK_MASS, NECK_OFFSET_Z, TORSO_COM, TORSO_MASS, TORSO_SPHERES,
};
use xml::{
    collision, fixed, inertial, limb, link_close, link_open, revolute, rpy_z_onto, v3, Side,
};

/// Name of the root link.
pub const TORSO_LINK: &str = "torso";
/// Name of the head link (child of HeadPitch).
pub const HEAD_LINK: &str = "Head";
/// Name of the left sole frame.
pub const L_SOLE_LINK: &str = "l_sole";
/// Name of the right sole frame.
pub const R_SOLE_LINK: &str = "r_sole";
/// Name of the depth sensor body link (x forward).
pub const CAMERA_LINK: &str = "depth_camera_link";
/// Name of the depth camera's optical frame (z forward, x right, y down).
pub const CAMERA_OPTICAL_LINK: &str = "depth_camera_optical_frame";

/// Sole below the ankle (AnkleRoll) axis, metres (FootHeight, 45.11 mm).
pub const FOOT_HEIGHT: f64 = 0.04511;
/// Sole outline of the left foot in its sole frame, metres: x from
/// [`SOLE_X_MIN`] to [`SOLE_X_MAX`], y from [`SOLE_Y_MIN_LEFT`] to
/// [`SOLE_Y_MAX_LEFT`] (0.157 x 0.088; the right foot mirrors y).
pub const SOLE_X_MIN: f64 = -0.047;
/// See [`SOLE_X_MIN`].
pub const SOLE_X_MAX: f64 = 0.110;
/// See [`SOLE_X_MIN`].
pub const SOLE_Y_MIN_LEFT: f64 = -0.038;
/// See [`SOLE_X_MIN`].
pub const SOLE_Y_MAX_LEFT: f64 = 0.050;
/// Thickness of the collision box under each foot, metres (its bottom face is
/// the sole plane, so it never reaches below the ground).
pub const SOLE_BOX_THICKNESS: f64 = 0.015;
/// Radius of the solid sphere whose inertia every link gets, metres.
pub const INERTIA_RADIUS: f64 = 0.03;
/// HipOffsetY: lateral offset of each hip from the torso, metres.
pub const HIP_OFFSET_Y: f64 = 0.050;

/// Where the depth sensor sits on the head, relative to the HeadPitch joint
/// frame (the `Head` link).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CameraMount {
    /// Position of the sensor's optical centre in the head frame, metres
    /// (default `[0.0, 0.0, 0.11]`: on top of the head, 110 mm above the
    /// HeadPitch axis; the touch sensor on the top of the head is at
    /// (1.0, 0, 109.9) mm).
    pub position: [f64; 3],
    /// Orientation of the sensor body (x forward, z up) relative to the head
    /// as roll, pitch, yaw about the head's fixed x, y, z axes (URDF `rpy`),
    /// radians. A positive pitch tilts the sensor down. Default `[0, 0, 0]`
    /// (looking forward, level with the head).
    pub rpy: [f64; 3],
    /// Collision box of the sensor body, metres, centred at the optical
    /// centre offset by `box_offset` in the sensor body frame (default
    /// `[0.04, 0.18, 0.03]`, the Xtion Pro's depth x width x height).
    pub box_size: [f64; 3],
    /// Centre of the collision box in the sensor body frame, metres (default
    /// `[-0.02, 0.0, 0.0]`: the optical centre is at the front face).
    pub box_offset: [f64; 3],
}

impl Default for CameraMount {
    fn default() -> Self {
        Self {
            position: [0.0, 0.0, 0.11],
            rpy: [0.0, 0.0, 0.0],
            box_size: [0.04, 0.18, 0.03],
            box_offset: [-0.02, 0.0, 0.0],
        }
    }
}

impl CameraMount {
    /// Whether every number is finite and the box sizes are positive.
    pub fn is_valid(&self) -> bool {
        self.position.iter().all(|v| v.is_finite())
            && self.rpy.iter().all(|v| v.is_finite())
            && self.box_size.iter().all(|v| v.is_finite() && *v > 0.0)
            && self.box_offset.iter().all(|v| v.is_finite())
    }
}

/// The NAO H25 URDF with the depth camera at `mount`.
///
/// 24 revolute joints (HeadYaw, HeadPitch, 5 per arm, 6 per leg; the hands'
/// grippers are left out; RHipYawPitch is a `mimic` of LHipYawPitch, so the
/// independent joints are 23), the links `torso` (root), the sole frames `l_sole` / `r_sole`,
/// and the camera frames [`CAMERA_LINK`] and [`CAMERA_OPTICAL_LINK`]. A mount
/// with non-finite numbers or non-positive box sizes is written as given: use
/// [`crate::NaoModel::with_mount`], which validates it.
pub fn nao_urdf(mount: &CameraMount) -> String {
    let mut out = String::with_capacity(24 * 1024);
    out.push_str("<?xml version=\"1.0\"?>\n");
    out.push_str(
        "<!-- NAO H25 (V6 masses) with a depth camera on the head, generated by \
         nbv_nao::nao_urdf (nbv-nao/src/urdf.rs, which states the sources of its numbers). -->\n",
    );
    out.push_str("<robot name=\"nao_h25_nbv\">\n");

    link_open(&mut out, TORSO_LINK);
    inertial(&mut out, TORSO_MASS, TORSO_COM);
    for (k, (r, at)) in TORSO_SPHERES.iter().enumerate() {
        collision(
            &mut out,
            &format!("torso_{k}"),
            *at,
            [0.0; 3],
            &format!("<sphere radius=\"{r}\"/>"),
        );
    }
    link_close(&mut out);

    // Head chain.
    revolute(
        &mut out,
        "HeadYaw",
        TORSO_LINK,
        "Neck",
        [0.0, 0.0, NECK_OFFSET_Z],
        [0.0, 0.0, 1.0],
        (-HEAD_YAW_LIMIT, HEAD_YAW_LIMIT),
        8.26797,
        ARM_A,
        None,
    );
    link_open(&mut out, "Neck");
    inertial(&mut out, NECK_MASS, NECK_COM);
    link_close(&mut out);
    revolute(
        &mut out,
        "HeadPitch",
        "Neck",
        HEAD_LINK,
        [0.0; 3],
        [0.0, 1.0, 0.0],
        HEAD_PITCH_LIMITS,
        7.19407,
        ARM_B,
        None,
    );
    link_open(&mut out, HEAD_LINK);
    inertial(&mut out, HEAD_MASS, HEAD_COM);
    let (hr, hl, hat) = HEAD_CYLINDER;
    collision(
        &mut out,
        "Head_0",
        hat,
        rpy_z_onto([0.0, 1.0, 0.0]),
        &format!("<cylinder radius=\"{hr}\" length=\"{hl}\"/>"),
    );
    link_close(&mut out);

    // Depth camera: sensor body, then the optical frame.
    fixed(
        &mut out,
        "depth_camera_mount",
        HEAD_LINK,
        CAMERA_LINK,
        mount.position,
        mount.rpy,
    );
    link_open(&mut out, CAMERA_LINK);
    collision(
        &mut out,
        "depth_camera_0",
        mount.box_offset,
        [0.0; 3],
        &format!("<box size=\"{}\"/>", v3(mount.box_size)),
    );
    link_close(&mut out);
    let h = std::f64::consts::FRAC_PI_2;
    fixed(
        &mut out,
        "depth_camera_optical_joint",
        CAMERA_LINK,
        CAMERA_OPTICAL_LINK,
        [0.0; 3],
        [-h, 0.0, -h],
    );
    link_open(&mut out, CAMERA_OPTICAL_LINK);
    link_close(&mut out);

    limb(&mut out, &ARM, Side::Left);
    limb(&mut out, &ARM, Side::Right);
    limb(&mut out, &LEG, Side::Left);
    limb(&mut out, &LEG, Side::Right);

    out.push_str("</robot>\n");
    out
}

#[cfg(test)]
mod tests;
