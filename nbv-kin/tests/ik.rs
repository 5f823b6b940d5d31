//! Whole-body IK on the test humanoid: feet stay put, the CoM stays in the
//! support polygon, the head reaches its orientation, limits and held joints
//! hold, unreachable targets are reported.
#![allow(clippy::unwrap_used)] // tests: a failed unwrap is a failed test

use nalgebra::{Isometry3, Point2, Translation3, UnitQuaternion, Vector3};
use nbv_kin::{
    Configuration, IkProblem, IkWorkspace, KinError, KinWorkspace, LinkTarget, RobotModel,
    WholeBodyIk,
};

fn humanoid() -> RobotModel {
    RobotModel::from_urdf_file(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/humanoid.urdf"
    ))
    .expect("test humanoid loads")
}

/// Knees bent, arms down, soles flat on z = 0.
fn standing(m: &RobotModel) -> Configuration {
    let named = [
        ("LHipPitch", -0.45),
        ("RHipPitch", -0.45),
        ("LKneePitch", 0.9),
        ("RKneePitch", 0.9),
        ("LAnklePitch", -0.45),
        ("RAnklePitch", -0.45),
        ("LShoulderPitch", 1.4),
        ("RShoulderPitch", 1.4),
        ("LShoulderRoll", 0.2),
        ("RShoulderRoll", -0.2),
        ("LElbowRoll", -0.5),
        ("RElbowRoll", 0.5),
    ];
    let q = m.q_from_named(named).unwrap();
    let mut ws = KinWorkspace::default();
    m.forward_kinematics(&q, &mut ws).unwrap();
    let sole = ws.link_pose(m.link_index("LSole").unwrap());
    Configuration {
        base: Isometry3::translation(0.0, 0.0, -sole.translation.z),
        q,
    }
}

struct Setup {
    m: RobotModel,
    seed: Configuration,
    problem: IkProblem,
    head: usize,
}

fn setup() -> Setup {
    let m = humanoid();
    let seed = standing(&m);
    let mut ws = KinWorkspace::default();
    m.forward_kinematics(&seed.q, &mut ws).unwrap();
    let ls = m.link_index("LSole").unwrap();
    let rs = m.link_index("RSole").unwrap();
    let lp = seed.base * ws.link_pose(ls);
    let rp = seed.base * ws.link_pose(rs);
    // Both soles' outline (nao.md: x -0.047..0.110, y -0.038..0.050 left, mirrored right).
    let (x0, x1) = (lp.translation.x - 0.047, lp.translation.x + 0.110);
    let (y0, y1) = (rp.translation.y - 0.050, lp.translation.y + 0.050);
    let support_polygon = vec![
        Point2::new(x0, y0),
        Point2::new(x1, y0),
        Point2::new(x1, y1),
        Point2::new(x0, y1),
    ];
    let arms: Vec<usize> = m
        .joint_names()
        .iter()
        .enumerate()
        .filter(|(_, n)| {
            n.contains("Shoulder")
                || n.contains("Elbow")
                || n.contains("Wrist")
                || n.ends_with("Hand")
        })
        .map(|(i, _)| i)
        .collect();
    let head = m.link_index("head").unwrap();
    Setup {
        problem: IkProblem {
            fixed_links: vec![(ls, lp), (rs, rp)],
            support_polygon,
            target: None,
            held_joints: arms,
        },
        m,
        seed,
        head,
    }
}

fn check_solution(s: &Setup, sol: &Configuration, target: &UnitQuaternion<f64>, margin: f64) {
    let m = &s.m;
    let mut ws = KinWorkspace::default();
    m.forward_kinematics(&sol.q, &mut ws)
        .expect("solution within limits");
    for (l, p) in &s.problem.fixed_links {
        let w = sol.base * ws.link_pose(*l);
        assert!(
            (w.translation.vector - p.translation.vector).norm() < 2e-4,
            "foot moved"
        );
        assert!(w.rotation.angle_to(&p.rotation) < 2e-3, "foot turned");
    }
    let c = sol.base * m.center_of_mass(&ws);
    let poly = &s.problem.support_polygon;
    let (x0, x1, y0, y1) = (poly[0].x, poly[1].x, poly[0].y, poly[2].y);
    assert!(
        c.x >= x0 + margin - 2e-4 && c.x <= x1 - margin + 2e-4,
        "com x {}",
        c.x
    );
    assert!(
        c.y >= y0 + margin - 2e-4 && c.y <= y1 - margin + 2e-4,
        "com y {}",
        c.y
    );
    let h = sol.base * ws.link_pose(s.head);
    assert!(
        h.rotation.angle_to(target) < 2e-3,
        "head off by {}",
        h.rotation.angle_to(target)
    );
    for &j in &s.problem.held_joints {
        assert_eq!(
            sol.q[j],
            s.seed.q[j],
            "held joint {} moved",
            m.joint_names()[j]
        );
    }
}

fn head_target(yaw: f64, pitch: f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), yaw)
        * UnitQuaternion::from_axis_angle(&Vector3::y_axis(), pitch)
}

#[test]
fn head_orientations_reached_with_feet_fixed_and_balance() {
    let mut s = setup();
    let ik = WholeBodyIk::default();
    let mut ws = IkWorkspace::default();
    for &(yaw, pitch) in &[
        (0.0, 0.3),
        (0.6, 0.4),
        (-0.8, 0.7),
        (0.3, 0.9),
        (1.2, -0.3),
        (0.0, 1.1),
    ] {
        let t = head_target(yaw, pitch);
        s.problem.target = Some(LinkTarget {
            link: s.head,
            orientation: Some(t),
            position: None,
        });
        let sol = ik
            .solve(&s.m, &s.problem, &s.seed, &mut ws)
            .unwrap_or_else(|e| panic!("yaw {yaw} pitch {pitch}: {e}"));
        check_solution(&s, &sol.config, &t, ik.config.com_margin);
        assert!(sol.residual < 2e-3);
    }
}

#[test]
fn warm_start_converges_in_few_iterations() {
    let mut s = setup();
    let ik = WholeBodyIk::default();
    let mut ws = IkWorkspace::default();
    let mut seed = s.seed.clone();
    // A trajectory of small increments, each warm-started from the previous.
    let mut worst = 0;
    for k in 1..=30 {
        let t = head_target(0.02 * k as f64, 0.03 * k as f64);
        s.problem.target = Some(LinkTarget {
            link: s.head,
            orientation: Some(t),
            position: None,
        });
        let sol = ik.solve(&s.m, &s.problem, &seed, &mut ws).unwrap();
        check_solution(&s, &sol.config, &t, ik.config.com_margin);
        worst = worst.max(sol.iterations);
        seed = sol.config;
    }
    assert!(worst <= 10, "{worst} iterations");
}

#[test]
fn impossible_orientation_is_unreachable_with_residual() {
    let mut s = setup();
    let ik = WholeBodyIk::default();
    let mut ws = IkWorkspace::default();
    // Upside down.
    let t = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 3.0);
    s.problem.target = Some(LinkTarget {
        link: s.head,
        orientation: Some(t),
        position: None,
    });
    match ik.solve(&s.m, &s.problem, &s.seed, &mut ws) {
        Err(KinError::Unreachable { residual, task, .. }) => {
            assert!(residual > 0.1, "{residual} {task}");
            assert!(task.contains("head"), "{task}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn position_target_and_moved_feet() {
    let mut s = setup();
    let ik = WholeBodyIk::default();
    let mut ws = IkWorkspace::default();
    // Shift the whole robot: the feet targets 0.5 m away and turned: the
    // floating base follows.
    let shift = Isometry3::from_parts(
        Translation3::new(0.5, -0.2, 0.0),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 0.7),
    );
    for f in &mut s.problem.fixed_links {
        f.1 = shift * f.1;
    }
    s.problem.support_polygon.clear();
    let mut ws_k = KinWorkspace::default();
    s.m.forward_kinematics(&s.seed.q, &mut ws_k).unwrap();
    let p0 = (shift * s.seed.base * ws_k.link_pose(s.head))
        .translation
        .vector;
    let p = nalgebra::Point3::from(p0 + Vector3::new(0.02, 0.0, -0.03));
    s.problem.target = Some(LinkTarget {
        link: s.head,
        orientation: None,
        position: Some(p),
    });
    let sol = ik.solve(&s.m, &s.problem, &s.seed, &mut ws).unwrap();
    s.m.forward_kinematics(&sol.config.q, &mut ws_k).unwrap();
    let h = sol.config.base * ws_k.link_pose(s.head);
    assert!((h.translation.vector - p.coords).norm() < 2e-4);
    for (l, f) in &s.problem.fixed_links {
        let w = sol.config.base * ws_k.link_pose(*l);
        assert!((w.translation.vector - f.translation.vector).norm() < 2e-4);
    }
}

#[test]
fn mimic_coupling_holds_in_solutions() {
    let mut s = setup();
    let ik = WholeBodyIk::default();
    let mut ws = IkWorkspace::default();
    let t = head_target(0.9, 0.6);
    s.problem.target = Some(LinkTarget {
        link: s.head,
        orientation: Some(t),
        position: None,
    });
    let sol = ik.solve(&s.m, &s.problem, &s.seed, &mut ws).unwrap();
    // The right pelvis pose must equal the mirrored left one: the yaw-pitch
    // coupling is in the parametrisation, so both soles stay fixed only
    // through the shared coordinate.
    let mut wk = KinWorkspace::default();
    s.m.forward_kinematics(&sol.config.q, &mut wk).unwrap();
    let l = wk.link_pose(s.m.link_index("LPelvis").unwrap()).rotation;
    let r = wk.link_pose(s.m.link_index("RPelvis").unwrap()).rotation;
    assert!((l.angle() - r.angle()).abs() < 1e-12);
}

#[test]
fn bad_problems_are_typed_errors() {
    let mut s = setup();
    let ik = WholeBodyIk::default();
    let mut ws = IkWorkspace::default();
    s.problem.support_polygon.truncate(2);
    assert!(matches!(
        ik.solve(&s.m, &s.problem, &s.seed, &mut ws),
        Err(KinError::InvalidProblem { .. })
    ));
    let mut s = setup();
    s.problem.fixed_links[0].0 = 999;
    assert!(matches!(
        ik.solve(&s.m, &s.problem, &s.seed, &mut ws),
        Err(KinError::InvalidProblem { .. })
    ));
    let mut s = setup();
    s.seed.q[0] = 10.0;
    assert!(matches!(
        ik.solve(&s.m, &s.problem, &s.seed, &mut ws),
        Err(KinError::OutOfLimits { .. })
    ));
}
