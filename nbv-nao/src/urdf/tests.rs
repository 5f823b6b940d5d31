//! Unit tests of the URDF writer: the cylinder orientation, the drives
//! against the velocity table, and the file against the URDF specification.

use super::drives::{ARM_A, ARM_B};
use super::tables::{ARM, LEG};
use super::xml::rpy_z_onto;
use super::*;

#[test]
fn cylinder_rpy_maps_z_onto_the_axis() {
    for d in [
        [0.338, -0.094, -0.936],
        [-0.172, 0.172, -0.97],
        [0.0, 1.0, 0.0],
        [1.0, 0.0, 0.0],
    ] {
        let [r, p, y] = rpy_z_onto(d);
        let q = nalgebra::UnitQuaternion::from_euler_angles(r, p, y);
        let z = q * nalgebra::Vector3::z();
        let n = nalgebra::Vector3::from(d).normalize();
        assert!((z - n).norm() < 1e-9, "{d:?} -> {z:?}");
    }
}

#[test]
fn velocity_limits_are_the_drives_no_load_speeds() {
    let mut joints: Vec<(&str, f64, Drive)> =
        vec![("HeadYaw", 8.26797, ARM_A), ("HeadPitch", 7.19407, ARM_B)];
    for j in ARM.iter().chain(LEG.iter()) {
        joints.push((j.name, j.vmax, j.drive));
    }
    for (name, vmax, drive) in joints {
        let rel = (drive.no_load_speed() - vmax).abs() / vmax;
        assert!(
            rel < 0.005,
            "{name}: vmax {vmax} vs no-load {} ({rel})",
            drive.no_load_speed()
        );
    }
}

/// The URDF spec requires `effort` and `velocity` on every revolute
/// joint's `<limit>` (and `lower` / `upper` for a bounded one); urdf-rs
/// fills missing attributes with 0, so "strict" here is: urdf-rs parses
/// the file, every `<limit>` element carries the four attributes in the
/// text, and the parsed values are meaningful (effort, velocity > 0,
/// lower < upper). Nothing refers to a file.
#[test]
fn urdf_is_standard_strictly() {
    let xml = nao_urdf(&CameraMount::default());
    let robot = urdf_rs::read_from_string(&xml).expect("the generated URDF parses");
    let limits: Vec<&str> = xml.split("<limit ").skip(1).collect();
    assert_eq!(limits.len(), 24);
    for l in &limits {
        let tag = &l[..l.find("/>").expect("closed")];
        for attr in ["lower=", "upper=", "effort=", "velocity="] {
            assert!(tag.contains(attr), "<limit {tag}/> lacks {attr}");
        }
    }
    for j in &robot.joints {
        if matches!(j.joint_type, urdf_rs::JointType::Revolute) {
            let l = &j.limit;
            assert!(l.lower < l.upper, "{}: {l:?}", j.name);
            assert!(l.effort > 0.0 && l.effort.is_finite(), "{}: {l:?}", j.name);
            assert!(l.velocity > 0.0 && l.velocity.is_finite(), "{}", j.name);
        }
    }
    for forbidden in ["package://", "filename", "file:", "shared/", "<mesh", ".md"] {
        assert!(!xml.contains(forbidden), "the URDF mentions {forbidden}");
    }
    let effort = |n: &str| {
        robot
            .joints
            .iter()
            .find(|j| j.name == n)
            .map(|j| j.limit.effort)
            .expect("joint exists")
    };
    // RE-max 24 x 201.3 and RE-max 17 x 150.27, N m.
    // Written to 0.1 mN m.
    assert!((effort("LHipRoll") - 11.97735).abs() < 1e-4);
    assert!((effort("HeadYaw") - 2.269077).abs() < 1e-4);
}

#[test]
fn urdf_parses_with_the_expected_joints() {
    let xml = nao_urdf(&CameraMount::default());
    let robot = urdf_rs::read_from_string(&xml).expect("the generated URDF parses");
    let revolute: Vec<_> = robot
        .joints
        .iter()
        .filter(|j| matches!(j.joint_type, urdf_rs::JointType::Revolute))
        .collect();
    assert_eq!(revolute.len(), 24, "HeadYaw..RAnkleRoll");
    let mimic: Vec<_> = revolute.iter().filter(|j| j.mimic.is_some()).collect();
    assert_eq!(mimic.len(), 1);
    assert_eq!(mimic[0].name, "RHipYawPitch");
    let mut names: Vec<_> = robot.links.iter().map(|l| l.name.clone()).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), robot.links.len(), "link names are unique");
    assert!(names.iter().any(|n| n == "l_sole") && names.iter().any(|n| n == "r_sole"));
    let mass: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
    assert!((mass - 5.35975).abs() < 1e-5, "total mass {mass}");
}
