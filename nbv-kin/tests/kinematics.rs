//! Forward kinematics, Jacobians and centre of mass of the test humanoid,
//! checked against finite differences and analytic values.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use nalgebra::{DMatrix, Isometry3, Point3, Vector3};
use nbv_kin::{JointKind, KinError, KinWorkspace, RobotModel};
use rand::{Rng, SeedableRng};

fn humanoid() -> RobotModel {
    RobotModel::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/humanoid.urdf"
    ))
    .expect("test humanoid loads")
}

fn random_q(model: &RobotModel, rng: &mut impl Rng) -> Vec<f64> {
    (0..model.dof())
        .map(|j| {
            let l = model.effective_limits(j);
            if l.lower.is_finite() {
                rng.random_range(l.lower..=l.upper)
            } else {
                rng.random_range(-3.0..3.0)
            }
        })
        .collect()
}

#[test]
fn humanoid_has_26_joints_25_dof() {
    let m = humanoid();
    let movable = m
        .joints()
        .iter()
        .filter(|j| j.kind != JointKind::Fixed)
        .count();
    assert_eq!(movable, 26);
    assert_eq!(m.dof(), 25);
    assert!(m.joint_index("RHipYawPitch").is_none());
    assert!(m.joint_index("LHipYawPitch").is_some());
    assert_eq!(m.link_names()[m.root_link()], "torso");
    assert!((m.total_mass() - 5.32016).abs() < 0.1, "{}", m.total_mass());
    let kinds: Vec<_> = m.joints().iter().map(|j| j.kind).collect();
    for k in [
        JointKind::Revolute,
        JointKind::Continuous,
        JointKind::Prismatic,
        JointKind::Fixed,
    ] {
        assert!(kinds.contains(&k));
    }
}

#[test]
fn zero_posture_sole_height_matches_nao() {
    let m = humanoid();
    let mut ws = KinWorkspace::default();
    let q = nbv_kin::Configuration::zero(&m).q;
    m.forward_kinematics(&q, &mut ws).unwrap();
    let sole = ws.link_pose(m.link_index("LSole").unwrap());
    // nao.md: the sole is 333.01 mm below the Torso origin at zero.
    assert!(
        (sole.translation.z + 0.33301).abs() < 1e-9,
        "{}",
        sole.translation.z
    );
    assert!((sole.translation.y - 0.05).abs() < 1e-12);
    assert_eq!(*ws.link_pose(m.root_link()), Isometry3::identity());
}

#[test]
fn mimic_joint_follows_its_source() {
    let m = humanoid();
    let mut ws = KinWorkspace::default();
    let mut q = nbv_kin::Configuration::zero(&m).q;
    let i = m.joint_index("LHipYawPitch").unwrap();
    q[i] = -0.5;
    m.forward_kinematics(&q, &mut ws).unwrap();
    let l = ws.link_pose(m.link_index("LPelvis").unwrap());
    let r = ws.link_pose(m.link_index("RPelvis").unwrap());
    // Mirror symmetry about the xz plane: the right pelvis turns as the left one mirrored.
    let (ql, qr) = (l.rotation, r.rotation);
    assert!((ql.angle() - 0.5).abs() < 1e-12 && (qr.angle() - 0.5).abs() < 1e-12);
    let al = ql.axis().unwrap();
    let ar = qr.axis().unwrap();
    // Rotation axes are pseudo-vectors: mirroring y maps (x, y, z) to (-x, y, -z).
    assert!(
        (al.x + ar.x).abs() < 1e-12 && (al.y - ar.y).abs() < 1e-12 && (al.z + ar.z).abs() < 1e-12
    );
}

fn rot_log(a: &Isometry3<f64>, b: &Isometry3<f64>) -> Vector3<f64> {
    (b.rotation * a.rotation.inverse()).scaled_axis()
}

#[test]
fn jacobians_match_finite_differences() {
    let m = humanoid();
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    let mut ws = KinWorkspace::default();
    let mut wp = KinWorkspace::default();
    let mut wm = KinWorkspace::default();
    let mut j = DMatrix::zeros(0, 0);
    let mut jc = DMatrix::zeros(0, 0);
    let h = 1e-6;
    for _ in 0..20 {
        let q = random_q(&m, &mut rng);
        m.forward_kinematics(&q, &mut ws).unwrap();
        m.com_jacobian(&ws, &mut jc);
        for link in 0..m.links().len() {
            m.jacobian(&ws, link, &mut j);
            for c in 0..m.dof() {
                let lim = m.effective_limits(c);
                let mut qp = q.clone();
                let mut qm = q.clone();
                qp[c] = (q[c] + h).min(lim.upper);
                qm[c] = (q[c] - h).max(lim.lower);
                let dh = qp[c] - qm[c];
                m.forward_kinematics(&qp, &mut wp).unwrap();
                m.forward_kinematics(&qm, &mut wm).unwrap();
                let dp = (wp.link_pose(link).translation.vector
                    - wm.link_pose(link).translation.vector)
                    / dh;
                let dw = rot_log(wm.link_pose(link), wp.link_pose(link)) / dh;
                for k in 0..3 {
                    assert!((j[(k, c)] - dp[k]).abs() < 1e-6, "lin link {link} col {c}");
                    assert!(
                        (j[(3 + k, c)] - dw[k]).abs() < 1e-6,
                        "ang link {link} col {c}"
                    );
                }
                if link == 0 {
                    let dc = (m.center_of_mass(&wp) - m.center_of_mass(&wm)) / dh;
                    for k in 0..3 {
                        assert!((jc[(k, c)] - dc[k]).abs() < 1e-6, "com col {c}");
                    }
                }
            }
        }
    }
}

#[test]
fn center_of_mass_is_mass_weighted_mean() {
    let m = humanoid();
    let mut ws = KinWorkspace::default();
    m.forward_kinematics(&nbv_kin::Configuration::zero(&m).q, &mut ws)
        .unwrap();
    let mut s = Vector3::zeros();
    for (i, l) in m.links().iter().enumerate() {
        s += (ws.link_pose(i) * Point3::from(l.com)).coords * l.mass;
    }
    let c = m.center_of_mass(&ws);
    assert!((c.coords - s / m.total_mass()).norm() < 1e-12);
    // Symmetric robot at zero: CoM near y = 0 (the tables' y asymmetry is small).
    assert!(c.y.abs() < 2e-3);
}

#[test]
fn forward_kinematics_rejects_bad_vectors() {
    let m = humanoid();
    let mut ws = KinWorkspace::default();
    assert!(matches!(
        m.forward_kinematics(&[0.0; 3], &mut ws),
        Err(KinError::DofMismatch {
            got: 3,
            expected: 25
        })
    ));
    let mut q = nbv_kin::Configuration::zero(&m).q;
    q[m.joint_index("HeadPitch").unwrap()] = 1.0;
    match m.forward_kinematics(&q, &mut ws) {
        Err(KinError::OutOfLimits { joint, .. }) => assert_eq!(joint, "HeadPitch"),
        other => panic!("{other:?}"),
    }
    q[m.joint_index("HeadPitch").unwrap()] = f64::NAN;
    assert!(m.forward_kinematics(&q, &mut ws).is_err());
}

#[test]
fn named_configurations() {
    let m = humanoid();
    let q = m
        .q_from_named([("HeadYaw", 0.3), ("LKneePitch", 0.5)])
        .unwrap();
    assert_eq!(q[m.joint_index("HeadYaw").unwrap()], 0.3);
    match m.q_from_named([("Nope", 0.0)]) {
        Err(KinError::UnknownJoint { joint }) => assert_eq!(joint, "Nope"),
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        m.q_from_named([("RHipYawPitch", 0.1)]),
        Err(KinError::BadMimic { .. })
    ));
    // ElbowRoll's range excludes 0: unnamed joints are clamped into their limits.
    let q = m.q_from_named([]).unwrap();
    assert!(q[m.joint_index("LElbowRoll").unwrap()] < 0.0);
}
