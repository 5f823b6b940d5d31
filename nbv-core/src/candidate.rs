//! Behaviours, movement primitives as core data, and candidate triplets
//! `(V_i, p_i, J_l(i))` (Section III-B).

use crate::geom::{isometry_is_finite, FeetPose};
use nalgebra::{Isometry3, Point3};
use serde::{Deserialize, Serialize};

/// The two behaviours of Algorithm 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Behavior {
    /// Look at the primary POI (GenPOIViewPoses).
    Target,
    /// Look at the frontier of unknown space (GenExplorationViewPoses).
    Exploration,
}

impl std::fmt::Display for Behavior {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Behavior::Target => "target",
            Behavior::Exploration => "exploration",
        })
    }
}

/// Identifier of a movement primitive `J_l` in the robot's library.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct PrimitiveId(pub u32);

/// What view generation needs to know of a movement primitive: its id and
/// the final camera pose (optical frame) in the feet frame, `F_T_C` from
/// forward kinematics of the last sample `j_{l,K_l}` (Section III-B).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PrimitiveView {
    /// The primitive.
    pub id: PrimitiveId,
    /// Camera-to-feet pose at the end of the primitive.
    pub camera_in_feet: Isometry3<f64>,
    /// Duration of the primitive, seconds.
    pub duration: f64,
}

/// A candidate triplet `(V_i, p_i, J_l(i))` of eq. (6).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Candidate {
    /// `V_i`: camera-to-world pose of the optical frame.
    pub view: Isometry3<f64>,
    /// `p_i`: where the feet must stand.
    pub feet: FeetPose,
    /// `J_l(i)`: the primitive to play there.
    pub primitive: PrimitiveId,
    /// The point the view was aimed at (the POI or a secondary POI), world.
    pub aim: Point3<f64>,
}

impl Candidate {
    /// Whether the view pose, the feet pose and the aim point are finite.
    pub fn is_finite(&self) -> bool {
        isometry_is_finite(&self.view)
            && self.feet.is_finite()
            && self.aim.iter().all(|v| v.is_finite())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn candidate() -> Candidate {
        Candidate {
            view: Isometry3::translation(1.0, 2.0, 0.5),
            feet: FeetPose::new(1.0, 1.5, 0.3),
            primitive: PrimitiveId(4),
            aim: Point3::new(1.0, 3.0, 0.4),
        }
    }

    #[test]
    fn candidate_finiteness_covers_view_feet_and_aim() {
        assert!(candidate().is_finite());
        let mut c = candidate();
        c.view.translation.vector.z = f64::NAN;
        assert!(!c.is_finite());
        let mut c = candidate();
        c.feet.x = f64::INFINITY;
        assert!(!c.is_finite());
        let mut c = candidate();
        c.aim.y = f64::NAN;
        assert!(!c.is_finite());
    }

    #[test]
    fn behavior_names_match_serde_and_display() {
        for (b, s) in [
            (Behavior::Target, "target"),
            (Behavior::Exploration, "exploration"),
        ] {
            assert_eq!(b.to_string(), s);
            assert_eq!(serde_json::to_string(&b).unwrap(), format!("\"{s}\""));
        }
        let c = candidate();
        let back: Candidate = serde_json::from_str(&serde_json::to_string(&c).unwrap()).unwrap();
        assert_eq!(back, c);
    }
}
