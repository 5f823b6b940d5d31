//! The NAO model: the URDF's documented heights and masses, the mimic
//! coupling of HipYawPitch, the camera's optical convention and mount, the
//! standing posture.
#![allow(clippy::unwrap_used)]

use nalgebra::{Point2, Point3, UnitQuaternion, Vector3};
use nbv_kin::{Configuration, KinWorkspace};
use nbv_nao::model::signed_edge_distance;
use nbv_nao::{head_pitch_limits, CameraMount, NaoError, NaoModel};

/// Every joint at 0 (the elbow rolls, whose range excludes 0, at their
/// nearest limit: they move no leg or head link).
fn zero_q(m: &NaoModel) -> Vec<f64> {
    Configuration::zero(&m.robot).q
}

#[test]
fn fk_at_zero_posture_gives_the_documented_heights() {
    let m = NaoModel::load().unwrap();
    let mut ws = KinWorkspace::default();
    let q = zero_q(&m);
    m.robot.forward_kinematics(&q, &mut ws).unwrap();
    let sole = ws.link_pose(m.links.l_sole).translation.vector;
    let rsole = ws.link_pose(m.links.r_sole).translation.vector;
    let head = ws.link_pose(m.links.head).translation.vector;
    // nao.md: the sole is 333.01 mm below the torso, the HeadPitch axis 459.51 mm above the sole.
    assert!((sole.z + 0.33301).abs() < 1e-9, "sole z {}", sole.z);
    assert!((rsole.z + 0.33301).abs() < 1e-9);
    assert!(
        (head.z - sole.z - 0.45951).abs() < 1e-9,
        "head {}",
        head.z - sole.z
    );
    assert!((sole.y - 0.05).abs() < 1e-12 && (rsole.y + 0.05).abs() < 1e-12);
    assert!(sole.x.abs() < 1e-12);
    // Camera: 110 mm above the HeadPitch axis by default.
    let cam = ws.link_pose(m.links.camera_optical).translation.vector;
    assert!((cam - head - Vector3::new(0.0, 0.0, 0.11)).norm() < 1e-12);
}

#[test]
fn masses_sum_to_the_v6_total() {
    let m = NaoModel::load().unwrap();
    assert!((m.robot.total_mass() - 5.35975).abs() < 1e-9);
    assert_eq!(m.robot.dof(), 23, "24 revolute joints, one of them a mimic");
    assert!(m.robot.joint_index("RHipYawPitch").is_none());
}

#[test]
fn right_hip_yaw_pitch_follows_the_left_about_its_mirrored_axis() {
    let m = NaoModel::load().unwrap();
    let mut q = zero_q(&m);
    let j = m.robot.joint_index("LHipYawPitch").unwrap();
    let mut ws = KinWorkspace::default();
    for a in [-0.9, -0.3, 0.4, 0.7] {
        q[j] = a;
        m.robot.forward_kinematics(&q, &mut ws).unwrap();
        let r = ws
            .link_pose(m.robot.link_index("RPelvis").unwrap())
            .rotation;
        let l = ws
            .link_pose(m.robot.link_index("LPelvis").unwrap())
            .rotation;
        let h = std::f64::consts::FRAC_1_SQRT_2;
        let rr = UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vector3::new(0.0, h, h)),
            a,
        );
        let ll = UnitQuaternion::from_axis_angle(
            &nalgebra::Unit::new_normalize(Vector3::new(0.0, h, -h)),
            a,
        );
        assert!(r.angle_to(&rr) < 1e-12, "right pelvis at {a}");
        assert!(l.angle_to(&ll) < 1e-12, "left pelvis at {a}");
    }
}

#[test]
fn camera_frame_is_optical_and_the_mount_is_a_parameter() {
    let m = NaoModel::load().unwrap();
    let mut ws = KinWorkspace::default();
    let st = m.standing();
    let cam = m.camera_pose(&st, &mut ws).unwrap();
    // z forward, x right, y down (the standing head is upright).
    assert!((cam.rotation * Vector3::z() - Vector3::x()).norm() < 1e-9);
    assert!((cam.rotation * Vector3::x() + Vector3::y()).norm() < 1e-9);
    assert!((cam.rotation * Vector3::y() + Vector3::z()).norm() < 1e-9);

    let mount = CameraMount {
        position: [0.03, 0.0, 0.12],
        rpy: [0.0, 0.2, 0.0],
        ..CameraMount::default()
    };
    let m2 = NaoModel::with_mount(mount).unwrap();
    let cam2 = m2.camera_pose(&m2.standing(), &mut ws).unwrap();
    let d = cam2.translation.vector - cam.translation.vector;
    assert!((d - Vector3::new(0.03, 0.0, 0.01)).norm() < 1e-9, "{d:?}");
    // Pitched 0.2 rad down: the optical axis points below the horizon.
    let z = cam2.rotation * Vector3::z();
    assert!((z.z + 0.2f64.sin()).abs() < 1e-9);

    let bad = CameraMount {
        position: [f64::NAN, 0.0, 0.1],
        ..CameraMount::default()
    };
    assert!(matches!(
        NaoModel::with_mount(bad),
        Err(NaoError::InvalidMount { .. })
    ));
}

#[test]
fn standing_has_soles_on_the_ground_and_the_com_inside() {
    let m = NaoModel::load().unwrap();
    let (l, r) = m.standing_soles();
    assert!((l.translation.vector - Vector3::new(0.0, 0.05, 0.0)).norm() < 1e-9);
    assert!((r.translation.vector - Vector3::new(0.0, -0.05, 0.0)).norm() < 1e-9);
    assert!(l.rotation.angle() < 1e-9 && r.rotation.angle() < 1e-9);
    let st: Configuration = m.standing();
    let mut ws = KinWorkspace::default();
    m.robot.forward_kinematics(&st.q, &mut ws).unwrap();
    let com = st.base * m.robot.center_of_mass(&ws);
    let poly = m.support_polygon();
    assert_eq!(poly.len(), 4);
    assert!(signed_edge_distance(&poly, &Point2::new(com.x, com.y)) > 0.02);
    // Head upright at standing.
    let head = st.base * ws.link_pose(m.links.head);
    assert!(head.rotation.angle() < 1e-9);
    assert!(head * Point3::origin() != Point3::origin());
    // No chosen self-collision pair touches at standing.
    let mut shapes = Vec::new();
    m.posed_shapes(&st, &mut ws, &mut shapes).unwrap();
    assert!(m.collision.self_collision(&shapes).is_none());
    assert!(!m.collision.self_pairs.is_empty());
}

#[test]
fn head_limit_table_is_applied_to_configurations() {
    let m = NaoModel::load().unwrap();
    let mut q = m.standing().q;
    q[m.joints.head_yaw] = 1.3;
    let (lo, hi) = head_pitch_limits(1.3);
    q[m.joints.head_pitch] = hi - 1e-6;
    assert!(m.head_within_limits(&q, 0.0));
    q[m.joints.head_pitch] = hi + 1e-3;
    assert!(!m.head_within_limits(&q, 0.0));
    q[m.joints.head_pitch] = lo - 1e-3;
    assert!(!m.head_within_limits(&q, 0.0));
    // The URDF's zero-yaw range is wider than the table's at yaw 1.3.
    assert!(m.robot.joint_limits(m.joints.head_pitch).upper > hi + 0.1);
}
