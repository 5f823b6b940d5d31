//! The loaded NAO: kinematic model, collision model, the link and joint ids
//! the primitives need, the standing posture, the feet frame and the support
//! polygon.

use crate::error::NaoError;
use crate::head_limits::head_pitch_limits;
use crate::urdf::{
    self, nao_urdf, CameraMount, SOLE_X_MAX, SOLE_X_MIN, SOLE_Y_MAX_LEFT, SOLE_Y_MIN_LEFT,
};
use nalgebra::{Isometry3, Point2, Translation3, UnitQuaternion, Vector3};
use nbv_kin::{CollisionModel, Configuration, KinWorkspace, PosedShape, RobotModel};

/// Link indices of the frames the NAO code uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NaoLinks {
    /// `torso` (the root link).
    pub torso: usize,
    /// `Head` (the HeadPitch link, whose orientation the Euler targets set).
    pub head: usize,
    /// `l_sole`.
    pub l_sole: usize,
    /// `r_sole`.
    pub r_sole: usize,
    /// `depth_camera_link` (sensor body).
    pub camera: usize,
    /// `depth_camera_optical_frame` (z forward, x right, y down).
    pub camera_optical: usize,
}

/// Independent-joint indices (into `q`) the NAO code uses.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct NaoJoints {
    /// HeadYaw.
    pub head_yaw: usize,
    /// HeadPitch.
    pub head_pitch: usize,
    /// The ten arm joints (held during the whole-body primitives).
    pub arms: Vec<usize>,
    /// The leg joints (LHipYawPitch drives RHipYawPitch, which has no index).
    pub legs: Vec<usize>,
}

/// The standing posture, by joint name, rad (arms close to the torso, knees
/// bent so that the legs can lower and lean the torso; the pitch joints sum
/// to zero so the torso and head are upright). Joints not named are 0.
pub const STANDING_POSTURE: [(&str, f64); 18] = [
    ("LShoulderPitch", 1.40),
    ("LShoulderRoll", 0.15),
    ("LElbowYaw", -1.40),
    ("LElbowRoll", -1.00),
    ("RShoulderPitch", 1.40),
    ("RShoulderRoll", -0.15),
    ("RElbowYaw", 1.40),
    ("RElbowRoll", 1.00),
    ("LHipPitch", -0.40),
    ("LKneePitch", 0.80),
    ("LAnklePitch", -0.40),
    ("RHipPitch", -0.40),
    ("RKneePitch", 0.80),
    ("RAnklePitch", -0.40),
    ("LHipRoll", 0.0),
    ("RHipRoll", 0.0),
    ("LAnkleRoll", 0.0),
    ("RAnkleRoll", 0.0),
];

/// The NAO H25 with its depth camera: kinematic and collision models.
#[derive(Debug, Clone)]
pub struct NaoModel {
    /// The kinematic tree of [`nao_urdf`].
    pub robot: RobotModel,
    /// Collision primitives; `self_pairs` holds the self-collision pairs.
    pub collision: CollisionModel,
    /// The camera mount the URDF was generated with.
    pub mount: CameraMount,
    /// Link ids.
    pub links: NaoLinks,
    /// Joint ids.
    pub joints: NaoJoints,
    /// Standing joint vector.
    standing_q: Vec<f64>,
    /// Torso pose in the feet frame at standing.
    standing_base: Isometry3<f64>,
}

fn link(robot: &RobotModel, name: &str) -> Result<usize, NaoError> {
    robot
        .link_index(name)
        .ok_or_else(|| NaoError::MissingElement {
            kind: "link",
            name: name.into(),
        })
}

fn joint(robot: &RobotModel, name: &str) -> Result<usize, NaoError> {
    robot
        .joint_index(name)
        .ok_or_else(|| NaoError::MissingElement {
            kind: "joint",
            name: name.into(),
        })
}

/// The feet frame of two sole poses: the midpoint, z up, heading the mean
/// of the soles' headings.
pub fn feet_frame(l_sole: &Isometry3<f64>, r_sole: &Isometry3<f64>) -> Isometry3<f64> {
    let p = (l_sole.translation.vector + r_sole.translation.vector) * 0.5;
    let heading = |iso: &Isometry3<f64>| {
        let x = iso.rotation * Vector3::x();
        x.y.atan2(x.x)
    };
    let (hl, hr) = (heading(l_sole), heading(r_sole));
    let d = nbv_core::geom::wrap_angle(hr - hl);
    let h = hl + 0.5 * d;
    Isometry3::from_parts(
        Translation3::from(p),
        UnitQuaternion::from_axis_angle(&Vector3::z_axis(), h),
    )
}

impl NaoModel {
    /// The NAO with the default camera mount ([`CameraMount::default`]).
    pub fn load() -> Result<Self, NaoError> {
        Self::with_mount(CameraMount::default())
    }

    /// The NAO with the depth camera at `mount`.
    pub fn with_mount(mount: CameraMount) -> Result<Self, NaoError> {
        if !mount.is_valid() {
            return Err(NaoError::InvalidMount {
                reason: format!(
                    "{mount:?}: every number must be finite and the box sizes positive"
                ),
            });
        }
        let robot = RobotModel::from_urdf_str(&nao_urdf(&mount))?;
        let links = NaoLinks {
            torso: link(&robot, urdf::TORSO_LINK)?,
            head: link(&robot, urdf::HEAD_LINK)?,
            l_sole: link(&robot, urdf::L_SOLE_LINK)?,
            r_sole: link(&robot, urdf::R_SOLE_LINK)?,
            camera: link(&robot, urdf::CAMERA_LINK)?,
            camera_optical: link(&robot, urdf::CAMERA_OPTICAL_LINK)?,
        };
        let mut arms = Vec::new();
        for side in ["L", "R"] {
            for j in [
                "ShoulderPitch",
                "ShoulderRoll",
                "ElbowYaw",
                "ElbowRoll",
                "WristYaw",
            ] {
                arms.push(joint(&robot, &format!("{side}{j}"))?);
            }
        }
        let mut legs = vec![joint(&robot, "LHipYawPitch")?];
        for side in ["L", "R"] {
            for j in [
                "HipRoll",
                "HipPitch",
                "KneePitch",
                "AnklePitch",
                "AnkleRoll",
            ] {
                legs.push(joint(&robot, &format!("{side}{j}"))?);
            }
        }
        let joints = NaoJoints {
            head_yaw: joint(&robot, "HeadYaw")?,
            head_pitch: joint(&robot, "HeadPitch")?,
            arms,
            legs,
        };
        let standing_q = robot.q_from_named(STANDING_POSTURE.iter().copied())?;
        let mut ws = KinWorkspace::default();
        robot.forward_kinematics(&standing_q, &mut ws)?;
        let f_in_torso = feet_frame(ws.link_pose(links.l_sole), ws.link_pose(links.r_sole));
        let standing_base = f_in_torso.inverse();
        let mut collision = CollisionModel::from_model(&robot)?;
        let standing = Configuration {
            base: standing_base,
            q: standing_q.clone(),
        };
        // Self-collision pairs: the MoveIt-style "free at standing" pairs,
        // minus those inside the upper body that the held arms keep rigid
        // with the torso (their distance never changes in a primitive).
        let rigid: Vec<usize> = {
            let mut v = vec![links.torso];
            for side in ["L", "R"] {
                for l in ["Shoulder", "Bicep", "Elbow", "ForeArm", "Wrist"] {
                    v.push(link(&robot, &format!("{side}{l}"))?);
                }
            }
            v
        };
        let pairs = collision.pairs_free_at(&robot, &standing, &mut ws)?;
        collision.self_pairs = pairs
            .into_iter()
            .filter(|(a, b)| !(rigid.contains(a) && rigid.contains(b)))
            .collect();
        Ok(Self {
            robot,
            collision,
            mount,
            links,
            joints,
            standing_q,
            standing_base,
        })
    }

    /// The standing posture with the feet frame as the world: soles on the
    /// ground, their midpoint at the origin, heading along x.
    ///
    /// (The contract sketched `standing()` without `self`; the joint order
    /// belongs to the loaded model, hence the method.)
    pub fn standing(&self) -> Configuration {
        Configuration {
            base: self.standing_base,
            q: self.standing_q.clone(),
        }
    }

    /// The sole poses (left, right) in the feet frame at standing.
    pub fn standing_soles(&self) -> (Isometry3<f64>, Isometry3<f64>) {
        let mut ws = KinWorkspace::default();
        // The standing posture was validated at load.
        let _ = self.robot.forward_kinematics(&self.standing_q, &mut ws);
        (
            self.standing_base * ws.link_pose(self.links.l_sole),
            self.standing_base * ws.link_pose(self.links.r_sole),
        )
    }

    /// The support polygon in the feet frame at standing: the convex hull of
    /// both sole outlines (counter-clockwise), metres.
    pub fn support_polygon(&self) -> Vec<Point2<f64>> {
        let (l, r) = self.standing_soles();
        let mut pts = Vec::with_capacity(8);
        for (sole, flip) in [(l, 1.0), (r, -1.0)] {
            for (x, y) in [
                (SOLE_X_MIN, SOLE_Y_MIN_LEFT),
                (SOLE_X_MAX, SOLE_Y_MIN_LEFT),
                (SOLE_X_MAX, SOLE_Y_MAX_LEFT),
                (SOLE_X_MIN, SOLE_Y_MAX_LEFT),
            ] {
                let p = sole * nalgebra::Point3::new(x, flip * y, 0.0);
                pts.push(Point2::new(p.x, p.y));
            }
        }
        convex_hull(pts)
    }

    /// Camera optical frame in the world for a configuration (FK in `ws`).
    pub fn camera_pose(
        &self,
        config: &Configuration,
        ws: &mut KinWorkspace,
    ) -> Result<Isometry3<f64>, NaoError> {
        self.robot.forward_kinematics(&config.q, ws)?;
        Ok(config.base * ws.link_pose(self.links.camera_optical))
    }

    /// Whether HeadPitch is inside its yaw-dependent limits (nao.md table)
    /// within `tol` rad.
    pub fn head_within_limits(&self, q: &[f64], tol: f64) -> bool {
        let (lo, hi) = head_pitch_limits(q[self.joints.head_yaw]);
        let p = q[self.joints.head_pitch];
        p >= lo - tol && p <= hi + tol
    }

    /// Posed collision shapes of a configuration into `out`.
    pub fn posed_shapes(
        &self,
        config: &Configuration,
        ws: &mut KinWorkspace,
        out: &mut Vec<PosedShape>,
    ) -> Result<(), NaoError> {
        self.collision
            .posed_shapes(&self.robot, config, ws, out)
            .map_err(NaoError::from)
    }
}

/// Convex hull (Andrew's monotone chain), counter-clockwise, no collinear points.
pub fn convex_hull(mut pts: Vec<Point2<f64>>) -> Vec<Point2<f64>> {
    pts.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: &Point2<f64>, a: &Point2<f64>, b: &Point2<f64>| {
        (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
    };
    let mut lower: Vec<Point2<f64>> = Vec::with_capacity(pts.len());
    for p in &pts {
        while lower.len() >= 2
            && cross(&lower[lower.len() - 2], &lower[lower.len() - 1], p) <= 1e-12
        {
            lower.pop();
        }
        lower.push(*p);
    }
    let mut upper: Vec<Point2<f64>> = Vec::with_capacity(pts.len());
    for p in pts.iter().rev() {
        while upper.len() >= 2
            && cross(&upper[upper.len() - 2], &upper[upper.len() - 1], p) <= 1e-12
        {
            upper.pop();
        }
        upper.push(*p);
    }
    lower.pop();
    upper.pop();
    lower.extend(upper);
    lower
}

/// Whether `p` lies inside the convex counter-clockwise polygon shrunk by
/// `margin` (distance to every edge at least `margin`), metres.
pub fn inside_shrunk(poly: &[Point2<f64>], p: &Point2<f64>, margin: f64) -> bool {
    signed_edge_distance(poly, p) >= margin
}

/// Smallest signed distance from `p` to the edges of a convex
/// counter-clockwise polygon (positive inside), metres.
pub fn signed_edge_distance(poly: &[Point2<f64>], p: &Point2<f64>) -> f64 {
    let n = poly.len();
    let mut d = f64::INFINITY;
    for i in 0..n {
        let a = poly[i];
        let b = poly[(i + 1) % n];
        let e = b - a;
        let len = e.norm();
        if len < 1e-15 {
            continue;
        }
        let s = (e.x * (p.y - a.y) - e.y * (p.x - a.x)) / len;
        d = d.min(s);
    }
    d
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_two_rectangles_is_their_bounding_rectangle() {
        let mut pts = Vec::new();
        for (y0, y1) in [(0.012, 0.1), (-0.1, -0.012)] {
            for (x, y) in [(-0.047, y0), (0.11, y0), (0.11, y1), (-0.047, y1)] {
                pts.push(Point2::new(x, y));
            }
        }
        let h = convex_hull(pts);
        assert_eq!(h.len(), 4, "{h:?}");
        let area: f64 = (0..4)
            .map(|i| {
                let (a, b) = (h[i], h[(i + 1) % 4]);
                a.x * b.y - b.x * a.y
            })
            .sum::<f64>()
            * 0.5;
        assert!((area - 0.157 * 0.2).abs() < 1e-12, "ccw area {area}");
        assert!((signed_edge_distance(&h, &Point2::new(0.0, 0.0)) - 0.047).abs() < 1e-12);
        assert!(signed_edge_distance(&h, &Point2::new(0.2, 0.0)) < 0.0);
    }
}
